//! Arm-platform redundancy resolution and whole-body command allocation (thesis sections
//! 5.4.2, 5.4.3).
//!
//! [`resolve`] turns a desired tool velocity ẋ_d into whole-body joint velocities by eq. 5.7,
//!
//! ```text
//! q̇_d = J⁺ ẋ_d + (I - J⁺ J) ξ,   J⁺ = Jᵀ (J Jᵀ)⁻¹,   ξ = -k ∇ Σ_i E⁽ⁱ⁾(q)
//! ```
//!
//! on the [`WholeBodyChain`] (the virtual base joints x, y, θ, then the arm) and its
//! geometric Jacobian, the same forward kinematics IK and planning use. The costs E⁽ⁱ⁾ are
//! [`Cost`]s, the trait IK lowers in its null space: the thesis's three are
//! [`crate::kinematics::JointLimitAvoidance`] (eq. 5.9-5.10),
//! [`crate::kinematics::Manipulability`] (eq. 5.11, E = -w M) and [`SelfCollision`] here
//! (eq. 5.8); each carries its own weight, so their sum is the thesis's weighted sum.
//!
//! Readings of the thesis:
//! - J⁺ = Jᵀ (J Jᵀ)⁻¹ does not exist at a singularity and blows the joint speeds up near one.
//!   [`resolve`] uses the damped least-squares inverse Jᵀ (J Jᵀ + λ² I)⁻¹, with λ² = 0 while
//!   the manipulability √det(J Jᵀ) of the moving coordinates stays above a threshold w₀ and
//!   λ² = λ²_max (1 - w/w₀)² below it. Away from singularities this is eq. 5.7 exactly and
//!   J q̇ = ẋ_d; near one it trades tracking accuracy for bounded speeds, and I - J⁺ J is
//!   then no exact projector, so ξ leaks slightly into the tool's motion ([`Resolution`]
//!   reports the λ² used).
//! - Eq. 5.8 writes the self-collision gradient as Σ (dE/dD_(i,j)) (dD_(i,j)/dQ) with the
//!   link distances' gradients "computed numerically". [`SelfCollision`] does exactly that:
//!   E⁽¹⁾ = w Σ (D_act - D)² over pairs closer than D_act (the thesis gives no E(D); this one
//!   is the same shape as eq. 5.10's), and dD/dQ by central differences of the distances.
//!   The distances come from a [`LinkDistances`] source: for the robot, the planning
//!   scene's [`crate::planning::SceneSelfDistances`] (CP is the link pairs the scene checks
//!   for self-collision, measured with parry; the adapter lives in `planning`, which
//!   depends on this trait, so that `control` stays free of the scene); in tests, any model.
//!
//! [`allocate`] is the command allocation of section 5.4.3 (fig. 5.8): it splits one control
//! cycle's whole-body velocity into the base's command by eq. 3.12 ([`base_command`]), the
//! arm's positions (the arm controller integrates the velocities to positions), and the
//! gripper's finger-group commands, each finger group stopped once its tactile pressure
//! passes a threshold ([`finger_command`]).
//!
//! **Invariant:** `redundancy` works on chain configurations and velocities; it sees no
//! planning scene, program or file (distances arrive through [`LinkDistances`]).

use crate::grasp::eigengrasp::Eigengrasp;
use crate::kinematics::{Cost, Mode};
use crate::robot::{ChainFrames, WholeBodyChain, base_command, manipulability};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

/// A tool velocity in the world frame: linear (m/s) then angular (rad/s), the rows of
/// [`WholeBodyChain::jacobian`].
pub type Twist = Vector6<f64>;

/// Invalid input to redundancy resolution or command allocation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("`{what}` has {got} values where {expected} are needed")]
    WrongLength { what: &'static str, expected: usize, got: usize },
    #[error("`{what}` holds {value}, not a finite number")]
    NotFinite { what: &'static str, value: f64 },
    #[error("`{name}` is {value}, {expected}")]
    BadOption { name: &'static str, value: f64, expected: &'static str },
    #[error("J J^T + lambda^2 I cannot be inverted here (manipulability {manipulability}, lambda^2 {damping})")]
    Singular { manipulability: f64, damping: f64 },
}

/// How [`resolve`] resolves the redundancy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RedundancyOptions {
    /// Which chain coordinates move: the whole body for the arm-platform resolution of
    /// section 5.4.2, or the arm alone.
    pub mode: Mode,
    /// k in ξ = -k ∇ΣE (1/s per unit of cost gradient).
    pub null_space_gain: f64,
    /// w₀: below this manipulability the inverse is damped.
    pub damping_threshold: f64,
    /// λ²_max: the damping at a singularity.
    pub max_damping: f64,
}

impl Default for RedundancyOptions {
    /// The whole body, unit gain, damping below w₀ = 10⁻³ up to λ²_max = 10⁻² (λ = 0.1).
    fn default() -> Self {
        RedundancyOptions { mode: Mode::WholeBody, null_space_gain: 1.0, damping_threshold: 1e-3, max_damping: 1e-2 }
    }
}

/// Eq. 5.7 at one configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolution {
    /// q̇_d, per chain coordinate.
    pub q_dot: Vec<f64>,
    /// J⁺ ẋ_d: the part that moves the tool.
    pub task: Vec<f64>,
    /// (I - J⁺ J) ξ: the part that lowers the costs without moving the tool.
    pub null_space: Vec<f64>,
    /// ξ = -k ∇ΣE.
    pub xi: Vec<f64>,
    /// √det(J Jᵀ) of the moving coordinates.
    pub manipulability: f64,
    /// λ² of the damped inverse: 0 away from singularities, where J q̇ = ẋ_d holds exactly.
    pub damping: f64,
}

/// Eq. 5.7: the joint velocities that move the tool at `x_dot` and lower `costs` in the
/// Jacobian's null space.
pub fn resolve(
    chain: &WholeBodyChain,
    q: &[f64],
    x_dot: &Twist,
    costs: &[&dyn Cost],
    options: &RedundancyOptions,
) -> Result<Resolution, ControlError> {
    let n = chain.dof();
    check_vector("q", q, n)?;
    check_finite("x_dot", x_dot.as_slice())?;
    check_options(options)?;
    let frames = chain.frames(q);
    let mut j = DMatrix::zeros(6, n);
    chain.jacobian_into(&frames, &mut j);
    for k in (0..n).filter(|&k| !options.mode.moves(k)) {
        j.column_mut(k).fill(0.0);
    }
    let jjt = Matrix6::from_iterator((&j * j.transpose()).iter().copied());
    let w = manipulability(&j);
    let damping = if w < options.damping_threshold {
        options.max_damping * (1.0 - w / options.damping_threshold).powi(2)
    } else {
        0.0
    };
    let singular = ControlError::Singular { manipulability: w, damping };
    let a = jjt + Matrix6::identity() * damping;
    let cholesky = a.cholesky().ok_or(singular.clone())?;
    // J⁺ v = Jᵀ (J Jᵀ + λ² I)⁻¹ v.
    let pseudo_inverse =
        |v: &Vector6<f64>| -> DVector<f64> { j.transpose() * DVector::from_column_slice(cholesky.solve(v).as_slice()) };
    let task = pseudo_inverse(x_dot);

    let mut gradient = vec![0.0; n];
    for cost in costs {
        cost.gradient(chain, q, &frames, &mut gradient);
    }
    check_finite("the costs' gradient", &gradient)?;
    let xi = DVector::from_iterator(
        n,
        gradient
            .iter()
            .enumerate()
            .map(|(k, g)| if options.mode.moves(k) { -options.null_space_gain * g } else { 0.0 }),
    );
    let j_xi = Vector6::from_iterator((&j * &xi).iter().copied());
    let null_space = &xi - pseudo_inverse(&j_xi);
    let q_dot = &task + &null_space;
    if !q_dot.iter().all(|v| v.is_finite()) {
        return Err(singular);
    }
    Ok(Resolution {
        q_dot: q_dot.as_slice().to_vec(),
        task: task.as_slice().to_vec(),
        null_space: null_space.as_slice().to_vec(),
        xi: xi.as_slice().to_vec(),
        manipulability: w,
        damping,
    })
}

fn check_options(o: &RedundancyOptions) -> Result<(), ControlError> {
    let checks = [
        ("null_space_gain", o.null_space_gain, o.null_space_gain >= 0.0, "not a finite number at least 0"),
        ("damping_threshold", o.damping_threshold, o.damping_threshold > 0.0, "not a finite number above 0"),
        ("max_damping", o.max_damping, o.max_damping > 0.0, "not a finite number above 0"),
    ];
    for (name, value, ok, expected) in checks {
        if !(ok && value.is_finite()) {
            return Err(ControlError::BadOption { name, value, expected });
        }
    }
    Ok(())
}

fn check_vector(what: &'static str, v: &[f64], expected: usize) -> Result<(), ControlError> {
    if v.len() != expected {
        return Err(ControlError::WrongLength { what, expected, got: v.len() });
    }
    check_finite(what, v)
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), ControlError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(ControlError::NotFinite { what, value }),
        None => Ok(()),
    }
}

/// The distances D_(i,j) between the robot's link pairs that can collide (the set CP of
/// eq. 5.8), at a whole-body chain configuration. Each call returns the same pairs in the
/// same order.
pub trait LinkDistances {
    /// D_(i,j) for every pair of CP into `out` (cleared first), in metres; 0 or less for
    /// pairs that touch.
    fn distances(&self, q: &[f64], out: &mut Vec<f64>);
}

impl<F: Fn(&[f64], &mut Vec<f64>)> LinkDistances for F {
    fn distances(&self, q: &[f64], out: &mut Vec<f64>) {
        self(q, out)
    }
}

/// Self-collision avoidance, eq. 5.8: E⁽¹⁾ = w Σ_(i,j)∈CP (D_act - D_(i,j))² over the pairs
/// closer than D_act, zero for pairs farther apart.
pub struct SelfCollision<D> {
    pub distances: D,
    /// D_act: pairs closer than this cost.
    pub activation_m: f64,
    pub weight: f64,
}

impl<D: LinkDistances> SelfCollision<D> {
    /// dE/dD_(i,j) for one distance: -2 w (D_act - D) inside the activation distance.
    fn slope(&self, d: f64) -> f64 {
        if d < self.activation_m { -2.0 * self.weight * (self.activation_m - d) } else { 0.0 }
    }
}

impl<D: LinkDistances> Cost for SelfCollision<D> {
    fn value(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames) -> f64 {
        let mut d = Vec::new();
        self.distances.distances(q, &mut d);
        d.iter().map(|&d| if d < self.activation_m { self.weight * (self.activation_m - d).powi(2) } else { 0.0 }).sum()
    }

    /// Eq. 5.8: Σ (dE/dD) (dD/dQ), dD/dQ by central differences of the link distances.
    fn gradient(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames, grad: &mut [f64]) {
        // Distances between curved shapes come from an iterative method (GJK) that stops
        // about 1e-9 m from the exact value; a step of 1e-4 keeps that noise near 1e-5 of the
        // slope, where 1e-6 would make it 1e-3, and the truncation error stays near h² = 1e-8.
        let h = 1e-4;
        let mut here = Vec::new();
        self.distances.distances(q, &mut here);
        let slopes: Vec<f64> = here.iter().map(|&d| self.slope(d)).collect();
        if slopes.iter().all(|s| *s == 0.0) {
            return;
        }
        let (mut plus, mut minus) = (Vec::new(), Vec::new());
        let mut probe = q.to_vec();
        for (k, g) in grad.iter_mut().enumerate() {
            probe[k] = q[k] + h;
            self.distances.distances(&probe, &mut plus);
            probe[k] = q[k] - h;
            self.distances.distances(&probe, &mut minus);
            probe[k] = q[k];
            *g += slopes.iter().zip(plus.iter().zip(&minus)).map(|(s, (p, m))| s * (p - m) / (2.0 * h)).sum::<f64>();
        }
    }
}

/// The base's command, eq. 3.12: velocities in the base's own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseCommand {
    pub v_x_m_s: f64,
    pub v_y_m_s: f64,
    pub omega_rad_s: f64,
}

/// One finger group's state for the gripper controller: the velocity the posture generation
/// asks for (the group's eigengrasp coordinate α, eq. 4.18; positive closes) and the pressure
/// its tactile sensors measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FingerGroup {
    pub alpha_rate_per_s: f64,
    pub pressure_kpa: f64,
}

/// What the gripper controller sends a finger group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FingerCommand {
    Move {
        alpha_rate_per_s: f64,
    },
    /// Held still: its pressure passed the threshold while it was closing.
    Stopped {
        pressure_kpa: f64,
    },
}

impl FingerCommand {
    /// The α rate sent to the group's joints.
    pub fn alpha_rate_per_s(&self) -> f64 {
        match self {
            FingerCommand::Move { alpha_rate_per_s } => *alpha_rate_per_s,
            FingerCommand::Stopped { .. } => 0.0,
        }
    }
}

/// The gripper controller of section 5.4.3: a group whose pressure is above the threshold is
/// stopped. Only closing is stopped: a group asked to open (α rate ≤ 0) moves whatever it
/// feels, so that the gripper can always let go. The rule holds per control cycle (a group
/// that loses contact closes again), as the thesis states it.
pub fn finger_command(group: &FingerGroup, threshold_kpa: f64) -> FingerCommand {
    if group.pressure_kpa > threshold_kpa && group.alpha_rate_per_s > 0.0 {
        FingerCommand::Stopped { pressure_kpa: group.pressure_kpa }
    } else {
        FingerCommand::Move { alpha_rate_per_s: group.alpha_rate_per_s }
    }
}

/// The gripper's joint velocities for the groups' commands: the time derivative of eq. 4.18,
/// j̇ = M α̇ (in the order of the eigengrasp's joints).
pub fn gripper_joint_rates(eigengrasp: &Eigengrasp, commands: &[FingerCommand]) -> Result<Vec<f64>, ControlError> {
    let m = eigengrasp.matrix();
    if commands.len() != m.ncols() {
        return Err(ControlError::WrongLength {
            what: "the finger commands",
            expected: m.ncols(),
            got: commands.len(),
        });
    }
    let alpha_rate = DVector::from_iterator(commands.len(), commands.iter().map(FingerCommand::alpha_rate_per_s));
    Ok((m * alpha_rate).as_slice().to_vec())
}

/// How [`allocate`] runs one control cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationOptions {
    /// The cycle: the arm controller integrates the velocities over it.
    pub step_s: f64,
    /// A closing finger group stops above this tactile pressure.
    pub pressure_threshold_kpa: f64,
}

/// One control cycle's commands to the devices (fig. 5.8).
#[derive(Clone, Debug, PartialEq)]
pub struct WholeBodyCommand {
    pub base: BaseCommand,
    /// The arm joints' positions after the cycle, clamped into their limits.
    pub arm_positions_clamped: Vec<f64>,
    /// Per finger group.
    pub gripper: Vec<FingerCommand>,
}

/// Command allocation, section 5.4.3: splits the whole-body velocity `q_dot` at `q` (from
/// [`resolve`] or the joint-space planner) into the base's command (eq. 3.12 at the heading
/// `q[2]`), the arm's next positions (q + Δt q̇, clamped into the joint limits), and the
/// gripper's finger-group commands.
pub fn allocate(
    chain: &WholeBodyChain,
    q: &[f64],
    q_dot: &[f64],
    fingers: &[FingerGroup],
    options: &AllocationOptions,
) -> Result<WholeBodyCommand, ControlError> {
    let n = chain.dof();
    check_vector("q", q, n)?;
    check_vector("q_dot", q_dot, n)?;
    for f in fingers {
        check_finite("a finger group", &[f.alpha_rate_per_s, f.pressure_kpa])?;
    }
    if !(options.step_s.is_finite() && options.step_s > 0.0) {
        return Err(ControlError::BadOption { name: "step_s", value: options.step_s, expected: "not a time above 0" });
    }
    if options.pressure_threshold_kpa.is_nan() {
        return Err(ControlError::NotFinite { what: "pressure_threshold_kpa", value: options.pressure_threshold_kpa });
    }
    let [v_x_m_s, v_y_m_s, omega_rad_s] = base_command(q[2], [q_dot[0], q_dot[1], q_dot[2]]);
    let arm_positions_clamped = (3..n).map(|i| chain.limits(i).clamp(q[i] + options.step_s * q_dot[i])).collect();
    let gripper = fingers.iter().map(|f| finger_command(f, options.pressure_threshold_kpa)).collect();
    Ok(WholeBodyCommand { base: BaseCommand { v_x_m_s, v_y_m_s, omega_rad_s }, arm_positions_clamped, gripper })
}
