//! Drawing whole-body configurations under the constraints of eq. 3.1: "computeIK" of Alg. 2.
//!
//! The IK (eq. 3.3-3.5) reaches the tool pose, g(c) = p; its null space pulls the part onto
//! the camera's optical axis (the quadratic cost the thesis names for the proj constraints)
//! and away from joint limits and singularities. A converged solution is a valid sample when
//! the part projects inside the camera image and within its range, the arm's manipulability
//! is at least ε, and nothing collides; otherwise the search restarts from a random
//! configuration, up to a number of attempts.

use super::{PlacementError, PlacementOptions};
use crate::geom::{Iso3, Pt3};
use crate::kinematics::{
    BaseNear, Budget, CameraAxis, Cost, IkDatabase, IkOptions, JointLimitAvoidance, Manipulability, Mode, Solver,
};
use crate::planning::Scene;
use crate::robot::{Attachment, JointValues, Robot, manipulability};
use rand::Rng;

/// Draws of a base pose per restart until one stands clear.
const BASE_TRIES: usize = 20;

/// How far restarts of [`Sampler::sample_near`] scatter the base around the pose it is
/// drawn to.
const NEAR_SCATTER_M: f64 = 0.3;
const NEAR_SCATTER_RAD: f64 = 0.5;

/// What a sample must satisfy.
pub struct Constraints<'a> {
    /// The tool pose, world frame.
    pub world_from_tcp: Iso3,
    /// The point the camera must see (p_3 or p_4 of eq. 3.1), world frame.
    pub look_at: Pt3,
    pub scene: &'a Scene,
    /// A tool pose the arm alone must also reach, collision-free, from the sample's base: the
    /// pre-grasp, pre-place or pre-insert pose the skill approaches from.
    pub approach: Option<Iso3>,
    /// How far the robot and what it holds must stay from everything they may not touch (0:
    /// not touching is enough). Places and inserts keep [`super::HAND_CLEARANCE_M`].
    pub clearance_m: f64,
}

/// Why samples were rejected, counted over the attempts of one search.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rejections {
    pub attempts: usize,
    pub no_ik: usize,
    pub collision: usize,
    /// The contacts seen, (robot link or held part, what it touched) with how often.
    pub contacts: Vec<((String, String), usize)>,
    pub low_manipulability: usize,
    pub out_of_view: usize,
    /// Valid, but the approach pose was out of the arm's reach from there.
    pub no_approach: usize,
    /// Free of collisions, but nearer than the constraints' clearance to something.
    pub too_close: usize,
}

impl Rejections {
    fn count_contact(&mut self, pair: (String, String), n: usize) {
        match self.contacts.iter_mut().find(|(p, _)| *p == pair) {
            Some((_, count)) => *count += n,
            None => self.contacts.push((pair, n)),
        }
    }

    pub fn absorb(&mut self, other: &Rejections) {
        self.attempts += other.attempts;
        self.no_ik += other.no_ik;
        self.collision += other.collision;
        self.low_manipulability += other.low_manipulability;
        self.out_of_view += other.out_of_view;
        self.no_approach += other.no_approach;
        self.too_close += other.too_close;
        for (pair, n) in &other.contacts {
            self.count_contact(pair.clone(), *n);
        }
    }
}

impl std::fmt::Display for Rejections {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut parts = Vec::new();
        if self.no_ik > 0 {
            parts.push(format!("no IK solution {}x", self.no_ik));
        }
        if self.collision > 0 {
            // The three commonest contacts: the one that matters (a part under a hood, say)
            // is often not the first, which random base samples hitting the table take.
            let mut contacts: Vec<_> = self.contacts.iter().collect();
            contacts.sort_by(|x, y| y.1.cmp(&x.1).then_with(|| x.0.cmp(&y.0)));
            let with: Vec<String> = contacts.iter().take(3).map(|((a, b), n)| format!("{a} with {b} {n}x")).collect();
            let with = if with.is_empty() { String::new() } else { format!(" ({})", with.join(", ")) };
            parts.push(format!("in collision {}x{with}", self.collision));
        }
        if self.low_manipulability > 0 {
            parts.push(format!("too near a singularity {}x", self.low_manipulability));
        }
        if self.out_of_view > 0 {
            parts.push(format!("part out of the camera's view {}x", self.out_of_view));
        }
        if self.no_approach > 0 {
            parts.push(format!("approach pose out of reach {}x", self.no_approach));
        }
        if self.too_close > 0 {
            parts.push(format!("within the hand's clearance of something {}x", self.too_close));
        }
        if parts.is_empty() {
            return write!(f, "no attempt made");
        }
        write!(f, "{} attempts: {}", self.attempts, parts.join(", "))
    }
}

/// A camera rigidly on the base, as the chain sees it.
#[derive(Clone, Debug)]
pub struct BaseCamera {
    pub index: usize,
    pub attachment: Attachment,
}

/// Draws constrained configurations for one robot. Holds the IK solver and the IK database.
pub struct Sampler<'r> {
    pub robot: &'r Robot,
    solver: Solver<'r>,
    camera: Option<BaseCamera>,
    options: PlacementOptions,
    /// Joint values outside the chain (the open gripper) for collision checks.
    template: JointValues,
    pub database: IkDatabase,
}

impl<'r> Sampler<'r> {
    pub fn new(robot: &'r Robot, options: &PlacementOptions) -> Result<Sampler<'r>, PlacementError> {
        let camera = base_camera(robot, options.camera.as_deref())?;
        Ok(Sampler {
            robot,
            solver: Solver::new(&robot.chain),
            camera,
            options: options.clone(),
            template: super::open_hand_values(robot),
            database: IkDatabase::new(0.05),
        })
    }

    pub fn camera(&self) -> Option<&BaseCamera> {
        self.camera.as_ref()
    }

    pub fn options(&self) -> &PlacementOptions {
        &self.options
    }

    /// Draws further samples from `seed` (selection seeds its generator from the options).
    pub fn reseed(&mut self, seed: u64) {
        self.options.seed = seed;
    }

    /// A configuration satisfying `c`, searched from `seed` (whole body) and then from random
    /// restarts around it; or why none was found.
    pub fn sample(&mut self, c: &Constraints, seed: &[f64], rng: &mut impl Rng) -> Result<Vec<f64>, Rejections> {
        self.search(c, seed, Mode::WholeBody, None, rng)
    }

    /// [`Sampler::sample`] moving only the coordinates `mode` moves.
    pub fn sample_in(
        &mut self,
        c: &Constraints,
        seed: &[f64],
        mode: Mode,
        rng: &mut impl Rng,
    ) -> Result<Vec<f64>, Rejections> {
        self.search(c, seed, mode, None, rng)
    }

    /// A configuration satisfying `c` with its base as near `base` (x, y, theta) as the IK's
    /// null space can bring it (the [`BaseNear`] cost), restarts scattered around `base`.
    pub fn sample_near(
        &mut self,
        c: &Constraints,
        base: [f64; 3],
        seed: &[f64],
        rng: &mut impl Rng,
    ) -> Result<Vec<f64>, Rejections> {
        self.search(c, seed, Mode::WholeBody, Some(base), rng)
    }

    fn search(
        &mut self,
        c: &Constraints,
        seed: &[f64],
        mode: Mode,
        near: Option<[f64; 3]>,
        rng: &mut impl Rng,
    ) -> Result<Vec<f64>, Rejections> {
        let robot = self.robot;
        let mut rejections = Rejections::default();
        let limits = JointLimitAvoidance { alpha: 1.0, soft_fraction: 0.1 };
        let manip = Manipulability { weight: 0.5 };
        let axis =
            self.camera.as_ref().map(|cam| CameraAxis { attachment: cam.attachment, point: c.look_at, weight: 1.0 });
        let pull = near.map(|base| BaseNear { base, weight: 2.0 });
        let mut costs: Vec<&dyn Cost> = vec![&limits, &manip];
        if let Some(a) = &axis {
            costs.push(a);
        }
        if let Some(p) = &pull {
            costs.push(p);
        }
        let ik = IkOptions { mode, budget: Budget::Attempts(1), ..IkOptions::default() };
        // Section 3.6: the first attempt starts from a stored solution picked at random. (The
        // nearest stored target would be a better seed for one query, but Alg. 2 draws many
        // samples for one pose, and from the nearest they would all be the same solution.)
        let mut start = seed.to_vec();
        if let Some(base) = near {
            start[..3].copy_from_slice(&base);
        } else if self.options.use_database
            && mode == Mode::WholeBody
            && let Some(stored) = self.database.random(rng)
        {
            start.copy_from_slice(stored);
        }
        let mut checker = c.scene.checker(robot);
        let mut values = self.template.clone();
        let mut attempt_seed = start.clone();
        let arm_only = IkOptions { mode: Mode::ArmOnly, ..ik };
        // Directed samples are probes near a known good base: a few restarts tell whether
        // anything is valid there.
        let attempts = if near.is_some() { (self.options.attempts / 4).max(1) } else { self.options.attempts.max(1) };
        for attempt in 0..attempts {
            if attempt > 0 {
                // Restarts put the base where it stands clear of everything (a few tries).
                for _ in 0..BASE_TRIES {
                    self.solver.restart(&mut attempt_seed, seed, &c.world_from_tcp, mode, rng);
                    if mode.moves(0) {
                        // From any side of the target: the robot may walk around the table.
                        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                        let fraction = rng.random_range(0.2..0.8);
                        attempt_seed[..3].copy_from_slice(&self.solver.base_facing(
                            &c.world_from_tcp,
                            heading,
                            fraction,
                        ));
                    }
                    if let Some(base) = near {
                        attempt_seed[0] = base[0] + rng.random_range(-NEAR_SCATTER_M..NEAR_SCATTER_M);
                        attempt_seed[1] = base[1] + rng.random_range(-NEAR_SCATTER_M..NEAR_SCATTER_M);
                        attempt_seed[2] = base[2] + rng.random_range(-NEAR_SCATTER_RAD..NEAR_SCATTER_RAD);
                    }
                    robot.set_chain_config(&mut values, &attempt_seed);
                    if !mode.moves(0) || checker.base_contact(&values).is_none() {
                        break;
                    }
                }
            }
            rejections.attempts += 1;
            // Whole-body IK slides the base wherever the tool pulls it, often into the table;
            // every other restart keeps the base where the restart put it (facing the target
            // from within reach) and moves the arm alone.
            let options = if mode == Mode::WholeBody && attempt % 2 == 1 { &arm_only } else { &ik };
            let Ok(solution) = self.solver.solve(&c.world_from_tcp, &attempt_seed, options, &costs, rng) else {
                rejections.no_ik += 1;
                continue;
            };
            let q = solution.q;
            if arm_manipulability(robot, &q) < self.options.min_manipulability {
                rejections.low_manipulability += 1;
                continue;
            }
            if let Some(cam) = &self.camera
                && !sees(robot, cam, &q, &c.look_at)
            {
                rejections.out_of_view += 1;
                continue;
            }
            robot.set_chain_config(&mut values, &q);
            if let Some(contact) = checker.first_contact(&values) {
                rejections.collision += 1;
                rejections.count_contact(checker.describe(&contact), 1);
                continue;
            }
            if c.clearance_m > 0.0 && checker.clearance(&values) < c.clearance_m {
                rejections.too_close += 1;
                continue;
            }
            if let Some(approach) = &c.approach
                && !self.reaches(approach, &q, &mut checker, &mut values, rng)
            {
                rejections.no_approach += 1;
                continue;
            }
            if self.options.use_database {
                self.database.insert(c.world_from_tcp, q.clone());
            }
            return Ok(q);
        }
        Err(rejections)
    }
}

impl Sampler<'_> {
    /// Whether the arm alone, from `q`, reaches `target` without collision.
    fn reaches(
        &mut self,
        target: &Iso3,
        q: &[f64],
        checker: &mut crate::planning::Checker,
        values: &mut JointValues,
        rng: &mut impl Rng,
    ) -> bool {
        let options =
            IkOptions { mode: Mode::ArmOnly, budget: Budget::Attempts(APPROACH_ATTEMPTS), ..IkOptions::default() };
        let Ok(solution) = self.solver.solve(target, q, &options, &[], rng) else { return false };
        self.robot.set_chain_config(values, &solution.q);
        checker.first_contact(values).is_none()
    }
}

/// IK attempts for an approach pose (the first from the sample itself, which is close).
const APPROACH_ATTEMPTS: usize = 4;

/// The camera named `name`, or the first camera fixed to the base; `None` when the robot has
/// no camera on its base and none was named.
pub fn base_camera(robot: &Robot, name: Option<&str>) -> Result<Option<BaseCamera>, PlacementError> {
    let on_base = |index: usize| {
        robot
            .chain
            .attachment(robot, robot.cameras[index].link)
            .filter(|a| a.after == 3)
            .map(|attachment| BaseCamera { index, attachment })
    };
    match name {
        Some(name) => {
            let index = robot
                .cameras
                .iter()
                .position(|c| c.name == name)
                .ok_or_else(|| PlacementError::UnknownCamera(name.to_string()))?;
            on_base(index).map(Some).ok_or_else(|| PlacementError::CameraNotOnBase(name.to_string()))
        }
        None => Ok((0..robot.cameras.len()).find_map(on_base)),
    }
}

/// Manipulability of the arm (eq. 3.2) at a whole-body configuration: the arm's columns of
/// the Jacobian.
pub fn arm_manipulability(robot: &Robot, q: &[f64]) -> f64 {
    let j = robot.chain.jacobian(q);
    manipulability(&j.columns(3, robot.chain.dof() - 3).into_owned())
}

/// Whether the camera sees `point` (world) at configuration `q`: eq. 3.1's proj(p, c) <= w,
/// and within the camera's depth range.
pub fn sees(robot: &Robot, camera: &BaseCamera, q: &[f64], point: &Pt3) -> bool {
    let frames = robot.chain.frames(q);
    let world_from_camera = robot.chain.attached_pose(&frames, &camera.attachment);
    robot.cameras[camera.index].sees(&world_from_camera.inverse_transform_point(point))
}
