//! The IK solver: thesis eq. 3.3 q <- q + q_t + q_p, with q_t = J+ e (eq. 3.4) and the
//! null-space term q_p = (I - J+ J) xi (eq. 3.5), xi the negative gradient of the costs.
//!
//! Made robust as follows. J+ is the damped pseudo-inverse J^T (J J^T + lambda I)^-1 with
//! lambda = 0.5 |e|^2 + lambda_0 (Sugihara's Levenberg-Marquardt damping): large far from the
//! target and near singularities, vanishing as the error does, so the last steps are
//! Gauss-Newton and converge fast. Steps are bounded per joint, positions clamped into their
//! limits (angles without limits wrapped), and an attempt that stops improving is restarted
//! from a random configuration until the budget is spent.

use super::costs::Cost;
use crate::geom::{Iso3, Vec3, wrap_angle};
use crate::robot::{ChainFrames, WholeBodyChain};
use nalgebra::{DMatrix, Matrix6, Vector6};
use rand::Rng;
use std::time::{Duration, Instant};

/// Which coordinates of the whole-body chain IK may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The arm joints; the base stays where the seed has it.
    ArmOnly,
    /// The virtual base joints; the arm stays where the seed has it.
    BaseOnly,
    /// Base and arm together (the thesis's whole-body IK).
    WholeBody,
}

impl Mode {
    pub fn moves(self, coordinate: usize) -> bool {
        match self {
            Mode::ArmOnly => coordinate >= 3,
            Mode::BaseOnly => coordinate < 3,
            Mode::WholeBody => true,
        }
    }
}

/// How close the tip must come to the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub position_m: f64,
    pub rotation_rad: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { position_m: 1e-5, rotation_rad: 1e-4 }
    }
}

/// When to give up: after a wall-clock time, or after a number of attempts (deterministic,
/// for tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    Time(Duration),
    Attempts(usize),
}

#[derive(Clone, Copy, Debug)]
pub struct IkOptions {
    pub mode: Mode,
    pub tolerance: Tolerance,
    pub budget: Budget,
    /// Iterations of one attempt before it counts as stuck.
    pub max_iterations: usize,
    /// Scale of the null-space step (xi = -gain * gradient of the costs).
    pub cost_gain: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            mode: Mode::WholeBody,
            tolerance: Tolerance::default(),
            budget: Budget::Time(Duration::from_millis(5)),
            max_iterations: 100,
            cost_gain: 1.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct IkSolution {
    /// The whole-body configuration [x, y, theta, arm joints...].
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub rotation_error_rad: f64,
    pub attempts: usize,
    pub iterations: usize,
}

/// IK did not reach the target within the budget. `best` is the configuration that came
/// closest (always finite and within limits), with its residual.
#[derive(Clone, Debug, PartialEq)]
pub struct IkFailure {
    pub best: Vec<f64>,
    pub position_error_m: f64,
    pub rotation_error_rad: f64,
    pub attempts: usize,
    pub iterations: usize,
    pub invalid_input: bool,
}

impl std::fmt::Display for IkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.invalid_input {
            return write!(f, "the target or the seed has a NaN or infinite value");
        }
        write!(
            f,
            "no IK solution in {} attempts: the closest misses by {:.2e} m and {:.2e} rad",
            self.attempts, self.position_error_m, self.rotation_error_rad
        )
    }
}

/// The error from `current` to `target`: translation, and rotation as a scaled axis (both in
/// the world frame), thesis eq. 3.4's e.
pub fn pose_error(target: &Iso3, current: &Iso3) -> (Vec3, Vec3) {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    (dp, dr)
}

/// Damping floor lambda_0 of the pseudo-inverse.
const DAMPING_FLOOR: f64 = 1e-9;
/// Largest change of one coordinate in one iteration (rad or m).
const MAX_STEP: f64 = 0.4;
/// An attempt is stuck when its error has not dropped by this factor in `STALL_WINDOW`
/// iterations.
const STALL_FACTOR: f64 = 0.98;
const STALL_WINDOW: usize = 8;

/// Reusable IK state for one chain: buffers are allocated once, so solving allocates only
/// the returned configuration.
pub struct Solver<'c> {
    chain: &'c WholeBodyChain,
    frames: ChainFrames,
    jacobian: DMatrix<f64>,
    gradient: Vec<f64>,
    step: Vec<f64>,
    xi: Vec<f64>,
    /// Rough reach of the arm (sum of its link offsets), for base restarts.
    reach_m: f64,
}

impl<'c> Solver<'c> {
    pub fn new(chain: &'c WholeBodyChain) -> Self {
        let n = chain.dof();
        let reach_m = chain.arm.joints.iter().map(|j| j.prev_from_origin.translation.vector.norm()).sum::<f64>()
            + chain.arm.last_to_tip.translation.vector.norm();
        Solver {
            chain,
            frames: ChainFrames::with_capacity(n),
            jacobian: DMatrix::zeros(6, n),
            gradient: vec![0.0; n],
            step: vec![0.0; n],
            xi: vec![0.0; n],
            reach_m,
        }
    }

    pub fn chain(&self) -> &'c WholeBodyChain {
        self.chain
    }

    /// Solves for the tip at `target` (world frame), starting at `seed` (which also holds the
    /// coordinates the mode does not move), lowering `costs` in the null space.
    pub fn solve(
        &mut self,
        target: &Iso3,
        seed: &[f64],
        options: &IkOptions,
        costs: &[&dyn Cost],
        rng: &mut impl Rng,
    ) -> Result<IkSolution, IkFailure> {
        let n = self.chain.dof();
        let finite_target =
            target.translation.vector.iter().chain(target.rotation.coords.iter()).all(|c| c.is_finite());
        if seed.len() != n || !finite_target || !seed.iter().all(|c| c.is_finite()) {
            let best = if seed.len() == n && seed.iter().all(|c| c.is_finite()) { seed.to_vec() } else { vec![0.0; n] };
            return Err(IkFailure {
                best,
                position_error_m: f64::INFINITY,
                rotation_error_rad: f64::INFINITY,
                attempts: 0,
                iterations: 0,
                invalid_input: true,
            });
        }
        let start = Instant::now();
        let mut q = seed.to_vec();
        self.clamp(&mut q, options.mode);
        let mut best = (f64::INFINITY, q.clone(), f64::INFINITY, f64::INFINITY);
        let mut attempts = 0;
        let mut iterations = 0;
        loop {
            attempts += 1;
            match self.attempt(target, &mut q, options, costs, &mut iterations) {
                Ok((p, r)) => {
                    return Ok(IkSolution { q, position_error_m: p, rotation_error_rad: r, attempts, iterations });
                }
                Err((score, p, r)) => {
                    if score < best.0 {
                        best = (score, q.clone(), p, r);
                    }
                }
            }
            let spent = match options.budget {
                Budget::Time(limit) => start.elapsed() >= limit,
                Budget::Attempts(limit) => attempts >= limit,
            };
            if spent {
                return Err(IkFailure {
                    best: best.1,
                    position_error_m: best.2,
                    rotation_error_rad: best.3,
                    attempts,
                    iterations,
                    invalid_input: false,
                });
            }
            self.restart(&mut q, seed, target, options.mode, rng);
        }
    }

    /// One descent from `q`. Ok with the final errors on convergence; Err with the best
    /// error score reached (and `q` left at that configuration) when stuck.
    fn attempt(
        &mut self,
        target: &Iso3,
        q: &mut [f64],
        options: &IkOptions,
        costs: &[&dyn Cost],
        iterations: &mut usize,
    ) -> Result<(f64, f64), (f64, f64, f64)> {
        let chain = self.chain;
        let n = chain.dof();
        let tol = options.tolerance;
        let mut history = [f64::INFINITY; STALL_WINDOW];
        let mut best_score = f64::INFINITY;
        let mut best_q = q.to_vec();
        let mut best_errors = (f64::INFINITY, f64::INFINITY);
        for it in 0..options.max_iterations {
            *iterations += 1;
            chain.frames_into(q, &mut self.frames);
            let (dp, dr) = pose_error(target, &self.frames.world_from_tip);
            let (p_err, r_err) = (dp.norm(), dr.norm());
            if p_err <= tol.position_m && r_err <= tol.rotation_rad {
                return Ok((p_err, r_err));
            }
            let e = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            let score = e.norm_squared();
            if score < best_score {
                best_score = score;
                best_q.copy_from_slice(q);
                best_errors = (p_err, r_err);
            }
            if history[it % STALL_WINDOW] * STALL_FACTOR * STALL_FACTOR < score && it >= STALL_WINDOW {
                break;
            }
            history[it % STALL_WINDOW] = score;

            chain.jacobian_into(&self.frames, &mut self.jacobian);
            let mut a = Matrix6::<f64>::zeros();
            for k in (0..n).filter(|&k| options.mode.moves(k)) {
                let col = self.jacobian.fixed_view::<6, 1>(0, k);
                a += col * col.transpose();
            }
            let lambda = 0.5 * score + DAMPING_FLOOR;
            for d in 0..6 {
                a[(d, d)] += lambda;
            }
            let Some(cholesky) = a.cholesky() else { break };
            let y = cholesky.solve(&e);
            let step = &mut self.step;
            for (k, s) in step.iter_mut().enumerate() {
                *s = if options.mode.moves(k) { self.jacobian.fixed_view::<6, 1>(0, k).dot(&y) } else { 0.0 };
            }
            if !costs.is_empty() {
                // q_p = (I - J+ J) xi (eq. 3.5), with xi = -gain * grad(sum of costs).
                self.gradient.iter_mut().for_each(|g| *g = 0.0);
                for c in costs {
                    c.gradient(chain, q, &self.frames, &mut self.gradient);
                }
                let xi = &mut self.xi;
                let mut jxi = Vector6::zeros();
                for k in (0..n).filter(|&k| options.mode.moves(k)) {
                    xi[k] = -options.cost_gain * self.gradient[k];
                    jxi += self.jacobian.fixed_view::<6, 1>(0, k) * xi[k];
                }
                let y2 = cholesky.solve(&jxi);
                for k in (0..n).filter(|&k| options.mode.moves(k)) {
                    step[k] += xi[k] - self.jacobian.fixed_view::<6, 1>(0, k).dot(&y2);
                }
            }
            let largest = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
            let scale = if largest > MAX_STEP { MAX_STEP / largest } else { 1.0 };
            for k in 0..n {
                q[k] += scale * step[k];
            }
            self.clamp(q, options.mode);
            if !q.iter().all(|v| v.is_finite()) {
                break;
            }
        }
        q.copy_from_slice(&best_q);
        Err((best_score, best_errors.0, best_errors.1))
    }

    /// Keeps coordinates within their limits; angles without limits are wrapped to (-pi, pi].
    fn clamp(&self, q: &mut [f64], mode: Mode) {
        for (i, v) in q.iter_mut().enumerate() {
            if !mode.moves(i) {
                continue;
            }
            if self.chain.wraps(i) {
                *v = wrap_angle(*v);
            } else {
                *v = self.chain.limits(i).clamp(*v);
            }
        }
    }

    /// A random restart of a search for `target` into `q`: the coordinates `mode` moves drawn
    /// at random (arm joints within limits; the base, when it moves, facing the target from a
    /// random fraction of the arm's reach, its heading within a radian of the line from the
    /// seed's base to the target), the others from `seed`.
    pub fn restart(&self, q: &mut [f64], seed: &[f64], target: &Iso3, mode: Mode, rng: &mut impl Rng) {
        q.copy_from_slice(seed);
        for (i, v) in q.iter_mut().enumerate().skip(3) {
            if mode.moves(i) {
                let l = self.chain.limits(i);
                *v = if l.lower.is_finite() && l.upper.is_finite() {
                    rng.random_range(l.lower..=l.upper)
                } else {
                    rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)
                };
            }
        }
        if mode.moves(0) {
            let t = target.translation.vector;
            let heading = (t.y - seed[1]).atan2(t.x - seed[0]) + rng.random_range(-1.0..1.0);
            q[..3].copy_from_slice(&self.base_facing(target, heading, rng.random_range(0.2..0.8)));
        }
    }

    /// A base pose (x, y, theta) heading along `heading` toward `target`, with the arm's
    /// mount `fraction` of the arm's reach short of the target (horizontally).
    pub fn base_facing(&self, target: &Iso3, heading: f64, fraction: f64) -> [f64; 3] {
        let t = target.translation.vector;
        let distance = fraction * self.reach_m;
        let mount = self.chain.base_from_arm_root.translation.vector;
        let (s, c) = heading.sin_cos();
        let mount_world = Vec3::new(c * mount.x - s * mount.y, s * mount.x + c * mount.y, 0.0);
        [t.x - distance * c - mount_world.x, t.y - distance * s - mount_world.y, wrap_angle(heading)]
    }
}
