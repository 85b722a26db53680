//! Straight-line motion of the tool centre point (approach, lift, insert, retreat): the tip
//! pose is interpolated from where it is to the target (positions on a line, rotations by
//! slerp) in small steps, each solved by IK from the previous configuration, and every step
//! and the edge to it are checked against the scene.

use super::rrt::Path;
use super::space::Validator;
use crate::geom::Iso3;
use crate::kinematics::{Budget, IkOptions, Mode, Solver};
use rand::{SeedableRng, rngs::StdRng};

#[derive(Clone, Copy, Debug)]
pub struct CartesianOptions {
    pub mode: Mode,
    /// Largest translation of the tip between two IK steps.
    pub step_m: f64,
    /// Largest rotation of the tip between two IK steps.
    pub step_rad: f64,
    /// Largest change of one coordinate between two steps; more means IK jumped to another
    /// branch and the line would not be straight.
    pub max_jump: f64,
}

impl Default for CartesianOptions {
    fn default() -> Self {
        CartesianOptions { mode: Mode::ArmOnly, step_m: 0.005, step_rad: 0.02, max_jump: 0.25 }
    }
}

/// Why a straight line cannot be followed; steps count from 1.
#[derive(Clone, Debug, PartialEq)]
pub enum CartesianError {
    InvalidTarget,
    NoIk { step: usize, steps: usize, position_error_m: f64, rotation_error_rad: f64 },
    Jump { step: usize, steps: usize, coordinate: String, jump: f64 },
    Collision { step: usize, steps: usize, a: String, b: String },
}

impl std::fmt::Display for CartesianError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CartesianError::InvalidTarget => write!(f, "the target pose has a NaN or infinite value"),
            CartesianError::NoIk { step, steps, position_error_m, rotation_error_rad } => write!(
                f,
                "no IK solution at step {step} of {steps} of the line (closest: {:.1} mm, {:.2} deg off)",
                position_error_m * 1000.0,
                rotation_error_rad.to_degrees()
            ),
            CartesianError::Jump { step, steps, coordinate, jump } => write!(
                f,
                "`{coordinate}` would jump {jump:.2} at step {step} of {steps} of the line: the arm cannot follow it without flipping"
            ),
            CartesianError::Collision { step, steps, a, b } => {
                write!(f, "{a} hits {b} at step {step} of {steps} of the line")
            }
        }
    }
}

impl std::error::Error for CartesianError {}

/// The path that moves the tip in a straight line from its pose at `start` to `target`.
pub fn straight_line(
    v: &mut Validator,
    solver: &mut Solver,
    start: &[f64],
    target: &Iso3,
    options: &CartesianOptions,
) -> Result<Path, CartesianError> {
    if !target.translation.vector.iter().chain(target.rotation.coords.iter()).all(|c| c.is_finite()) {
        return Err(CartesianError::InvalidTarget);
    }
    let chain = v.space.chain;
    let from = chain.tip(start);
    let distance = (target.translation.vector - from.translation.vector).norm();
    let angle = from.rotation.angle_to(&target.rotation);
    let steps = ((distance / options.step_m).max(angle / options.step_rad).ceil() as usize).max(1);
    let ik = IkOptions { mode: options.mode, budget: Budget::Attempts(1), max_iterations: 50, ..IkOptions::default() };
    let mut rng = StdRng::seed_from_u64(0);
    let mut waypoints = vec![start.to_vec()];
    let mut previous = start.to_vec();
    for step in 1..=steps {
        let s = step as f64 / steps as f64;
        let pose = Iso3::from_parts(
            from.translation.vector.lerp(&target.translation.vector, s).into(),
            from.rotation.slerp(&target.rotation, s),
        );
        let q = match solver.solve(&pose, &previous, &ik, &[], &mut rng) {
            Ok(solution) => solution.q,
            Err(f) => {
                return Err(CartesianError::NoIk {
                    step,
                    steps,
                    position_error_m: f.position_error_m,
                    rotation_error_rad: f.rotation_error_rad,
                });
            }
        };
        let mut delta = vec![0.0; q.len()];
        v.space.difference(&previous, &q, &mut delta);
        if let Some((i, jump)) = delta.iter().enumerate().map(|(i, d)| (i, d.abs())).max_by(|a, b| a.1.total_cmp(&b.1))
            && jump > options.max_jump
        {
            let coordinate = v.coordinate_name(i);
            return Err(CartesianError::Jump { step, steps, coordinate, jump });
        }
        if let Some(contact) = v.edge_contact(&previous, &q) {
            let (a, b) = v.describe(&contact);
            return Err(CartesianError::Collision { step, steps, a, b });
        }
        waypoints.push(q.clone());
        previous = q;
    }
    Ok(Path { waypoints })
}
