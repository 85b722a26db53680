//! The configuration space planners search: which coordinates of the whole-body chain move
//! (a joint group), how far apart two configurations are, how edges are interpolated, and
//! checking configurations and edges against the scene.

use super::scene::{Checker, Contact};
use crate::geom::wrap_angle;
use crate::kinematics::Mode;
use crate::robot::{JointKind, JointValues, Robot, WholeBodyChain};

/// The coordinates of the whole-body chain [x, y, theta, arm joints...] a motion moves.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Group {
    coordinates: Vec<usize>,
}

impl Group {
    /// The coordinates `mode` moves (arm, base, or both).
    pub fn of_mode(chain: &WholeBodyChain, mode: Mode) -> Group {
        Group { coordinates: (0..chain.dof()).filter(|&i| mode.moves(i)).collect() }
    }

    /// Any set of coordinates; `None` when empty or out of range.
    pub fn new(chain: &WholeBodyChain, mut coordinates: Vec<usize>) -> Option<Group> {
        coordinates.sort_unstable();
        coordinates.dedup();
        (!coordinates.is_empty() && coordinates.iter().all(|&c| c < chain.dof())).then_some(Group { coordinates })
    }

    pub fn coordinates(&self) -> &[usize] {
        &self.coordinates
    }

    pub fn moves(&self, coordinate: usize) -> bool {
        self.coordinates.binary_search(&coordinate).is_ok()
    }

    pub fn is_empty(&self) -> bool {
        self.coordinates.is_empty()
    }
}

/// How finely edges are checked: the largest step of a linear or prismatic coordinate (m)
/// and of an angular one (rad) between two checked configurations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    pub translation_m: f64,
    pub rotation_rad: f64,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution { translation_m: 0.01, rotation_rad: 0.01 }
    }
}

impl Resolution {
    pub fn is_valid(&self) -> bool {
        self.translation_m.is_finite()
            && self.translation_m > 0.0
            && self.rotation_rad.is_finite()
            && self.rotation_rad > 0.0
    }

    /// `factor` times finer.
    pub fn finer(&self, factor: f64) -> Resolution {
        Resolution { translation_m: self.translation_m / factor, rotation_rad: self.rotation_rad / factor }
    }
}

/// Weights of the distance between configurations, per unit of each coordinate: base
/// translation per metre, base rotation per radian (a turn of the base sweeps its footprint,
/// so a radian weighs about as much as half a metre), arm joints per radian (or per metre for
/// prismatic joints).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metric {
    pub base_translation: f64,
    pub base_rotation: f64,
    pub arm_revolute: f64,
    pub arm_prismatic: f64,
}

impl Default for Metric {
    fn default() -> Self {
        Metric { base_translation: 1.0, base_rotation: 0.5, arm_revolute: 0.4, arm_prismatic: 1.0 }
    }
}

/// A chain, its group and metric: distances, differences and interpolation (angles without
/// limits wrap around).
pub struct Space<'a> {
    pub chain: &'a WholeBodyChain,
    pub group: Group,
    weights: Vec<f64>,
    wraps: Vec<bool>,
    angular: Vec<bool>,
}

impl<'a> Space<'a> {
    pub fn new(chain: &'a WholeBodyChain, group: Group, metric: Metric) -> Space<'a> {
        let n = chain.dof();
        let kind = |i: usize| if i < 3 { None } else { Some(chain.arm.joints[i - 3].kind) };
        let weights = (0..n)
            .map(|i| match (i, kind(i)) {
                (0 | 1, _) => metric.base_translation,
                (2, _) => metric.base_rotation,
                (_, Some(JointKind::Prismatic)) => metric.arm_prismatic,
                _ => metric.arm_revolute,
            })
            .collect();
        let wraps = (0..n).map(|i| chain.wraps(i)).collect();
        let angular = (0..n).map(|i| i == 2 || (i >= 3 && kind(i) != Some(JointKind::Prismatic))).collect();
        Space { chain, group, weights, wraps, angular }
    }

    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// b - a per coordinate, the short way round for wrapping angles.
    pub fn difference(&self, a: &[f64], b: &[f64], out: &mut [f64]) {
        for i in 0..a.len() {
            let mut d = b[i] - a[i];
            if self.wraps[i] {
                d = wrap_angle(d);
            }
            out[i] = d;
        }
    }

    /// The weighted distance over the group's coordinates.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.distance_over(a, b, self.group.coordinates())
    }

    /// The weighted distance over `coordinates` alone.
    pub fn distance_over(&self, a: &[f64], b: &[f64], coordinates: &[usize]) -> f64 {
        self.squared_distance_over(a, b, coordinates).sqrt()
    }

    /// The square of [`Space::distance`]: what a search for the nearest compares, without a
    /// root per candidate.
    pub fn squared_distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.squared_distance_over(a, b, self.group.coordinates())
    }

    fn squared_distance_over(&self, a: &[f64], b: &[f64], coordinates: &[usize]) -> f64 {
        let mut sum = 0.0;
        for &i in coordinates {
            let mut d = b[i] - a[i];
            if self.wraps[i] {
                d = wrap_angle(d);
            }
            sum += (self.weights[i] * d).powi(2);
        }
        sum
    }

    /// The configuration a fraction `s` of the way from `a` to `b`.
    pub fn interpolate(&self, a: &[f64], b: &[f64], s: f64, out: &mut [f64]) {
        self.difference(a, b, out);
        for i in 0..a.len() {
            out[i] = a[i] + s * out[i];
        }
        self.wrap(out);
    }

    /// Brings the wrapping angles of `q` into [-pi, pi).
    pub fn wrap(&self, q: &mut [f64]) {
        for (x, wraps) in q.iter_mut().zip(&self.wraps) {
            if *wraps {
                *x = wrap_angle(*x);
            }
        }
    }

    /// How many equal steps an edge from `a` to `b` needs at `resolution`.
    pub fn steps(&self, a: &[f64], b: &[f64], resolution: &Resolution, scratch: &mut [f64]) -> usize {
        self.difference(a, b, scratch);
        let mut steps = 1.0f64;
        for (i, d) in scratch.iter().enumerate() {
            let r = if self.angular[i] { resolution.rotation_rad } else { resolution.translation_m };
            steps = steps.max((d.abs() / r).ceil());
        }
        steps as usize
    }
}

/// Checks configurations and edges of a space against a scene. The joints outside the chain
/// (the gripper's, say) stay as in `template`.
pub struct Validator<'a> {
    pub space: Space<'a>,
    checker: Checker<'a>,
    robot: &'a Robot,
    values: JointValues,
    resolution: Resolution,
    scratch: Vec<f64>,
    probe: Vec<f64>,
    /// Configurations checked so far (for reports).
    pub checks: usize,
}

impl<'a> Validator<'a> {
    pub fn new(
        space: Space<'a>,
        checker: Checker<'a>,
        robot: &'a Robot,
        template: JointValues,
        resolution: Resolution,
    ) -> Self {
        let n = space.dof();
        Validator {
            space,
            checker,
            robot,
            values: template,
            resolution,
            scratch: vec![0.0; n],
            probe: vec![0.0; n],
            checks: 0,
        }
    }

    pub fn resolution(&self) -> Resolution {
        self.resolution
    }

    /// The first contact at configuration `q`, if any.
    pub fn contact(&mut self, q: &[f64]) -> Option<Contact> {
        self.checks += 1;
        self.robot.set_chain_config(&mut self.values, q);
        self.checker.first_contact(&self.values)
    }

    /// Whether the straight edge from `a` to `b` is free, checked at the resolution (`a`
    /// itself is assumed checked; `b` is checked).
    pub fn edge_free(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.edge_contact(a, b).is_none()
    }

    /// The first contact along the straight edge from `a` (excluded) to `b` (included).
    pub fn edge_contact(&mut self, a: &[f64], b: &[f64]) -> Option<Contact> {
        let steps = self.space.steps(a, b, &self.resolution, &mut self.scratch);
        for k in 1..=steps {
            let mut probe = std::mem::take(&mut self.probe);
            self.space.interpolate(a, b, k as f64 / steps as f64, &mut probe);
            let hit = self.contact(&probe);
            self.probe = probe;
            if hit.is_some() {
                return hit;
            }
        }
        None
    }

    /// The two things of a contact, as a message names them.
    pub fn describe(&self, contact: &Contact) -> (String, String) {
        self.checker.describe(contact)
    }

    /// The name of chain coordinate `i`.
    pub fn coordinate_name(&self, i: usize) -> String {
        self.space.chain.coordinate_name(self.robot, i).to_string()
    }
}
