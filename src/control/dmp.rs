//! Dynamic movement primitives (thesis section 5.4.1, eq. 5.1-5.6).
//!
//! A DMP is a critically damped spring towards a goal `g`, bent by a learned forcing term that
//! fades with a phase `s` (eq. 5.1-5.3). It is learned once from a reference trajectory (here a
//! cubic spline through the current pose, the pre-grasp and the pre-touch pose, as the thesis
//! has no human demonstration) and then integrated with Euler steps of 1 ms (eq. 5.5-5.6), while
//! the goal may move at any step (the online adaptation of the grasp motion).
//!
//! - [`Dmp`]: the 1-D system of eq. 5.1-5.4.
//! - [`CoupledDmp`]: several 1-D systems driven by one canonical system (one phase), e.g. the
//!   lift and the eigengrasp finger groups of the force-closure motion.
//! - [`QuaternionDmp`]: the orientation DMP of Pastor et al. / Ude et al. (thesis ref. \[105\]),
//!   integrated on the unit sphere with the exponential map.
//! - [`CartesianDmp`]: three position systems and one quaternion system on one phase, for the
//!   TCP pose `world_from_tcp`.
//! - [`CubicSpline`], [`PoseSpline`], [`approach_reference`]: the reference trajectories.
//!
//! Where the thesis leaves a choice open, the reading taken here (each also noted where it is
//! implemented):
//! - `v = tau x'` (eq. 5.2), `tau` is the duration of the reference, the phase starts at `s = 1`.
//! - Gains: `k = 156.25`, `d = 2 sqrt(k) = 25` (critical damping of `tau^2 x'' + d tau x' + k x`;
//!   the `alpha = 25, beta = alpha / 4` of Ijspeert et al.), `alpha = ln 100`: the phase has
//!   decayed to 1 % at the end of the reference.
//! - Basis: 20 normalized Gaussians in `s`, `f(s) = s sum(psi_i w_i) / sum(psi_i)`, centres
//!   evenly spaced in time over the reference (the placement of Ijspeert et al. and of
//!   movement-primitives), widths such that neighbours cross at 0.5. movement-primitives crosses
//!   at 0.8; so wide, the late basis functions (all scaled by `s ~ 0.01`) are so alike that the
//!   least-squares weights alternate in sign by hundreds, and as `f(s) ~ s w_last` beyond the
//!   reference the DMP wanders millimetres off its goal after arriving.
//! - Step (1) of the learning, the velocities, are central differences; the reference ends at
//!   rest (last velocity and acceleration zero). Step (4) is a global least-squares fit (SVD).
//! - The reference spline is natural, in a path parameter, traversed with minimum-jerk timing:
//!   a cubic in time that ends at rest still ends decelerating, which the forcing term cannot
//!   learn without leaving the goal again after arriving (see [`rest_to_rest_times`]).

use crate::geom::{Iso3, Real, Rot3, Vec3};
use nalgebra::{DMatrix, Translation3};

/// The integration step of eq. 5.5-5.6: "we choose delta t to be 1 ms".
pub const STEP_S: Real = 0.001;

/// Why a DMP or a reference could not be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DmpError {
    #[error("the reference has {samples} samples but needs at least {needed}")]
    ReferenceTooShort { samples: usize, needed: usize },
    #[error("sample {index} of the reference is not finite")]
    NonFiniteSample { index: usize },
    #[error("{what} is not finite")]
    NonFinite { what: &'static str },
    #[error("tau must be positive, got {tau_s} s")]
    NonPositiveTau { tau_s: Real },
    #[error("{what} must be positive, got {value}")]
    NonPositive { what: &'static str, value: Real },
    #[error("the basis overlap must lie strictly between 0 and 1, got {overlap}")]
    OverlapOutOfRange { overlap: Real },
    #[error("a forcing term needs at least 2 basis functions, got {count}")]
    TooFewBasisFunctions { count: usize },
    #[error(
        "channel {channel} of the reference ends {amplitude} from where it starts while it spans {range}, \
         so eq. 5.1 cannot scale its forcing term by g - x0 (learn it with ForcingScale::Unscaled)"
    )]
    NoNetMotion { channel: usize, amplitude: Real, range: Real },
    #[error("channel {channel} of the reference has {samples} samples, channel 0 has {expected}")]
    ChannelLengths { channel: usize, samples: usize, expected: usize },
    #[error("{got} values given for a DMP of {expected} channels")]
    ChannelCount { expected: usize, got: usize },
    #[error("a spline needs at least 2 waypoints, got {count}")]
    TooFewWaypoints { count: usize },
    #[error("spline knots must increase strictly: {previous} is followed by {next}")]
    KnotOrder { previous: Real, next: Real },
}

/// How the forcing term of a position system is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForcingScale {
    /// Eq. 5.1 as written: `(g - x0) f(s)`. Moving the goal stretches the learned shape with it;
    /// a reference channel that ends where it started cannot be learned (there is nothing to
    /// divide by), see [`DmpError::NoNetMotion`].
    GoalOffset,
    /// `f(s)` alone (Ijspeert et al. 2013 eq. 2.1 without the factor, the formulation of
    /// movement-primitives' `DMP`): a moved goal keeps the learned shape unstretched. Any reference
    /// can be learned.
    Unscaled,
}

/// The explicit Euler scheme of eq. 5.5-5.6, or the semi-implicit variant other libraries use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EulerScheme {
    /// Eq. 5.5 and 5.6: position and velocity both advance with the derivatives at `t`.
    Explicit,
    /// The velocity advances first and the position moves with the new velocity; the forcing
    /// term is read at the phase of the step's end, `s(t + dt)`. This is exactly the Euler step of
    /// movement-primitives (`dmp_step_euler`), kept so that `benches/dmp` can compare rollouts
    /// to rounding error. Both schemes are first order and agree to `O(dt)`.
    SemiImplicit,
}

/// Gains, phase, basis and integration of a DMP. `Default` is the reading described in the
/// module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DmpConfig {
    /// `k` of eq. 5.1 (per unit of normalized time squared).
    pub stiffness: Real,
    /// `d` of eq. 5.1; `2 sqrt(k)` is critical damping.
    pub damping: Real,
    /// `alpha` of eq. 5.3: the phase at the end of the reference is `exp(-alpha)`.
    pub alpha: Real,
    /// Number of radial basis functions of `f(s)` per channel.
    pub basis_count: usize,
    /// Value of a basis function at its neighbour's centre, in (0, 1).
    pub overlap: Real,
    pub forcing_scale: ForcingScale,
    pub scheme: EulerScheme,
}

impl Default for DmpConfig {
    fn default() -> Self {
        DmpConfig {
            stiffness: 156.25,
            damping: 25.0,
            alpha: 100.0_f64.ln(),
            basis_count: 20,
            overlap: 0.5,
            forcing_scale: ForcingScale::GoalOffset,
            scheme: EulerScheme::Explicit,
        }
    }
}

impl DmpConfig {
    /// The default with stiffness `k` and the damping `d = 2 sqrt(k)` that makes eq. 5.1
    /// (without forcing) critically damped: `tau^2 x'' + d tau x' + k x = k g`.
    pub fn critically_damped(stiffness: Real) -> Self {
        DmpConfig { stiffness, damping: 2.0 * stiffness.max(0.0).sqrt(), ..DmpConfig::default() }
    }

    fn validate(&self) -> Result<(), DmpError> {
        for (what, value) in [("stiffness k", self.stiffness), ("damping d", self.damping), ("alpha", self.alpha)] {
            positive(what, value)?;
        }
        if self.basis_count < 2 {
            return Err(DmpError::TooFewBasisFunctions { count: self.basis_count });
        }
        if self.overlap.is_nan() || self.overlap <= 0.0 || self.overlap >= 1.0 {
            return Err(DmpError::OverlapOutOfRange { overlap: self.overlap });
        }
        Ok(())
    }
}

fn positive(what: &'static str, value: Real) -> Result<(), DmpError> {
    if !value.is_finite() {
        return Err(DmpError::NonFinite { what });
    }
    if value <= 0.0 {
        return Err(DmpError::NonPositive { what, value });
    }
    Ok(())
}

fn finite(what: &'static str, value: Real) -> Result<(), DmpError> {
    if value.is_finite() { Ok(()) } else { Err(DmpError::NonFinite { what }) }
}

fn valid_tau(tau_s: Real) -> Result<(), DmpError> {
    finite("tau", tau_s)?;
    if tau_s <= 0.0 {
        return Err(DmpError::NonPositiveTau { tau_s });
    }
    Ok(())
}

/// The canonical system of eq. 5.3, `tau s' = -alpha s` with `s(0) = 1`, read in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    alpha: Real,
    tau_s: Real,
    time_s: Real,
}

impl Phase {
    /// The phase now, eq. 5.4.
    pub fn value(&self) -> Real {
        self.at(self.time_s)
    }

    /// Eq. 5.4: `s = exp(-alpha / tau * t)`.
    pub fn at(&self, time_s: Real) -> Real {
        (-self.alpha / self.tau_s * time_s).exp()
    }

    /// Time since the start of the rollout.
    pub fn time_s(&self) -> Real {
        self.time_s
    }

    /// The time scale `tau` of eq. 5.1-5.3.
    pub fn tau_s(&self) -> Real {
        self.tau_s
    }
}

/// Normalized Gaussian basis functions in the phase, shared by all channels of one primitive.
///
/// `psi_i(s) = exp(-h_i (s - c_i)^2)` and `f(s) = s sum(psi_i w_i) / sum(psi_i)`. The thesis only
/// says "a linear combination of a set of basis functions"; the centres here sit at the phase of
/// evenly spaced times, `c_i = exp(-alpha i / (N - 1))`, so each covers an equal share of the
/// motion, and `h_i = -ln(overlap) / (c_{i+1} - c_i)^2` (the last copies its neighbour's).
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    centres: Vec<Real>,
    widths: Vec<Real>,
}

impl Basis {
    fn new(count: usize, alpha: Real, overlap: Real) -> Self {
        let centres: Vec<Real> = (0..count).map(|i| (-alpha * i as Real / (count - 1) as Real).exp()).collect();
        let mut widths: Vec<Real> = centres.windows(2).map(|c| -overlap.ln() / (c[1] - c[0]).powi(2)).collect();
        widths.push(widths[widths.len() - 1]);
        Basis { centres, widths }
    }

    pub fn centres(&self) -> &[Real] {
        &self.centres
    }

    pub fn widths(&self) -> &[Real] {
        &self.widths
    }

    /// The regressors of `f` at phase `s`: `s psi_i(s) / sum_j psi_j(s)`, so that
    /// `f(s) = sum_i w_i r_i`. The exponents are shifted by their maximum before `exp`, which
    /// leaves the ratio unchanged and keeps the sum away from underflow for any basis count.
    fn regressors_into(&self, s: Real, out: &mut [Real]) {
        let mut top = Real::NEG_INFINITY;
        for ((r, c), h) in out.iter_mut().zip(&self.centres).zip(&self.widths) {
            *r = -h * (s - c) * (s - c);
            top = top.max(*r);
        }
        let mut sum = 0.0;
        for r in out.iter_mut() {
            *r = (*r - top).exp();
            sum += *r;
        }
        let scale = s / sum;
        for r in out.iter_mut() {
            *r *= scale;
        }
    }

    /// `f(s)` of eq. 5.1 for the given weights (one per basis function).
    pub fn forcing(&self, weights: &[Real], s: Real) -> Real {
        let mut r = vec![0.0; self.centres.len()];
        self.regressors_into(s, &mut r);
        dot(weights, &r)
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Step (1) of the learning: first and second time derivatives of a reference sampled every
/// `dt_s`, by central differences (one-sided at the ends). The reference ends at rest, so its
/// last velocity and acceleration are set to zero.
fn derivatives(samples: &[Real], dt_s: Real) -> (Vec<Real>, Vec<Real>) {
    let mut velocity = gradient(samples, dt_s);
    if let Some(last) = velocity.last_mut() {
        *last = 0.0;
    }
    let mut acceleration = gradient(&velocity, dt_s);
    if let Some(last) = acceleration.last_mut() {
        *last = 0.0;
    }
    (velocity, acceleration)
}

fn gradient(y: &[Real], dt_s: Real) -> Vec<Real> {
    let n = y.len();
    (0..n)
        .map(|i| match i {
            0 => (y[1] - y[0]) / dt_s,
            _ if i == n - 1 => (y[n - 1] - y[n - 2]) / dt_s,
            _ => (y[i + 1] - y[i - 1]) / (2.0 * dt_s),
        })
        .collect()
}

/// The canonical system and the basis it drives, shared by every transformation system of one
/// primitive, with a scratch buffer for the regressors of the current step.
#[derive(Debug, Clone, PartialEq)]
struct Canonical {
    config: DmpConfig,
    basis: Basis,
    phase: Phase,
    regressors: Vec<Real>,
}

/// What the learning of each channel needs: `tau` and the SVD of the regression matrix of step
/// (4) (one row of regressors per sample, at the sample's phase from eq. 5.4), factorized once
/// for all channels.
struct Regression {
    tau_s: Real,
    svd: nalgebra::SVD<Real, nalgebra::Dyn, nalgebra::Dyn>,
    eps: Real,
}

impl Canonical {
    /// Checks the config and the sampling, and sets `tau` to the reference's duration.
    fn learn(samples: usize, dt_s: Real, config: &DmpConfig) -> Result<(Canonical, Regression), DmpError> {
        config.validate()?;
        positive("time step dt_s", dt_s)?;
        let needed = config.basis_count.max(3);
        if samples < needed {
            return Err(DmpError::ReferenceTooShort { samples, needed });
        }
        let tau_s = (samples - 1) as Real * dt_s;
        let basis = Basis::new(config.basis_count, config.alpha, config.overlap);
        let phase = Phase { alpha: config.alpha, tau_s, time_s: 0.0 };
        let mut row = vec![0.0; config.basis_count];
        let mut design = DMatrix::zeros(samples, config.basis_count);
        for i in 0..samples {
            // Step (2), eq. 5.4.
            basis.regressors_into(phase.at(i as Real * dt_s), &mut row);
            for (j, r) in row.iter().enumerate() {
                design[(i, j)] = *r;
            }
        }
        let svd = design.svd(true, true);
        let eps = 1e-12 * svd.singular_values.max();
        let regressors = vec![0.0; config.basis_count];
        Ok((Canonical { config: *config, basis, phase, regressors }, Regression { tau_s, svd, eps }))
    }

    /// Fills the regressors for a step of `dt_s` from the current phase, per the scheme.
    fn begin_step(&mut self, dt_s: Real) -> Result<(), DmpError> {
        positive("time step dt_s", dt_s)?;
        let s = match self.config.scheme {
            EulerScheme::Explicit => self.phase.value(),
            EulerScheme::SemiImplicit => self.phase.at(self.phase.time_s + dt_s),
        };
        self.basis.regressors_into(s, &mut self.regressors);
        Ok(())
    }

    fn end_step(&mut self, dt_s: Real) {
        self.phase.time_s += dt_s;
    }

    fn set_tau(&mut self, tau_s: Real) -> Result<(), DmpError> {
        valid_tau(tau_s)?;
        // Keep the phase where it is: the elapsed time scales with tau.
        self.phase.time_s *= tau_s / self.phase.tau_s;
        self.phase.tau_s = tau_s;
        Ok(())
    }
}

impl Regression {
    /// Step (4): the least-squares weights of `f` for the targets of step (3).
    fn weights(&self, targets: &[Real]) -> Vec<Real> {
        let b = nalgebra::DVector::from_column_slice(targets);
        match self.svd.solve(&b, self.eps) {
            Ok(w) => w.iter().copied().collect(),
            // Unreachable: the SVD was computed with both singular vectors.
            Err(_) => vec![0.0; self.svd.singular_values.len()],
        }
    }
}

/// One transformation system, eq. 5.1-5.2: position `x`, scaled velocity `v = tau x'`.
#[derive(Debug, Clone, PartialEq)]
struct Spring {
    start: Real,
    goal: Real,
    position: Real,
    velocity: Real,
    weights: Vec<Real>,
    scale: ForcingScale,
}

impl Spring {
    /// Steps (1)-(4) of the learning for one channel of the reference.
    fn learn(
        samples: &[Real],
        channel: usize,
        dt_s: Real,
        config: &DmpConfig,
        fit: &Regression,
    ) -> Result<Spring, DmpError> {
        if let Some(index) = samples.iter().position(|x| !x.is_finite()) {
            return Err(DmpError::NonFiniteSample { index });
        }
        let (start, goal) = (samples[0], samples[samples.len() - 1]);
        let (k, d, tau) = (config.stiffness, config.damping, fit.tau_s);
        let (velocity, acceleration) = derivatives(samples, dt_s);
        // Step (3): eq. 5.1 with v = tau x' solved for the forcing term.
        let mut targets: Vec<Real> = (0..samples.len())
            .map(|i| tau * tau * acceleration[i] - k * (goal - samples[i]) + d * tau * velocity[i])
            .collect();
        let (lo, hi) = samples.iter().fold((Real::INFINITY, Real::NEG_INFINITY), |(l, h), x| (l.min(*x), h.max(*x)));
        let range = hi - lo;
        let weights = if range <= 1e-12 {
            // A constant reference: nothing to learn, and nothing to divide by.
            vec![0.0; config.basis_count]
        } else {
            if config.forcing_scale == ForcingScale::GoalOffset {
                let amplitude = goal - start;
                if amplitude.abs() < 1e-3 * range {
                    return Err(DmpError::NoNetMotion { channel, amplitude, range });
                }
                targets.iter_mut().for_each(|t| *t /= amplitude);
            }
            fit.weights(&targets)
        };
        Ok(Spring { start, goal, position: start, velocity: 0.0, weights, scale: config.forcing_scale })
    }

    /// One Euler step (eq. 5.5-5.6) of eq. 5.1-5.2 with the forcing term's regressors given.
    fn step(&mut self, regressors: &[Real], dt_s: Real, tau_s: Real, config: &DmpConfig) {
        let amplitude = match self.scale {
            ForcingScale::GoalOffset => self.goal - self.start,
            ForcingScale::Unscaled => 1.0,
        };
        // Eq. 5.1: tau v' = k (g - x) - d v + (g - x0) f(s).
        let tau_dv = config.stiffness * (self.goal - self.position) - config.damping * self.velocity
            + amplitude * dot(&self.weights, regressors);
        let dt_tau = dt_s / tau_s;
        match config.scheme {
            EulerScheme::Explicit => {
                // Eq. 5.5 with eq. 5.2, then eq. 5.6, both from the state at t.
                self.position += self.velocity * dt_tau;
                self.velocity += tau_dv * dt_tau;
            }
            EulerScheme::SemiImplicit => {
                self.velocity += tau_dv * dt_tau;
                self.position += self.velocity * dt_tau;
            }
        }
    }

    fn restart(&mut self, start: Real) {
        self.start = start;
        self.position = start;
        self.velocity = 0.0;
    }
}

/// Several 1-D DMPs (eq. 5.1-5.2) stepped by one canonical system (eq. 5.3), so that they stay
/// synchronized whatever their goals and `tau`: the thesis's force-closure motion is a lift
/// channel and one channel per eigengrasp finger group (four on the Schunk hand) sharing `s`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledDmp {
    canonical: Canonical,
    springs: Vec<Spring>,
}

impl CoupledDmp {
    /// Learns every channel (each a reference sampled every `dt_s`, all of one length) with one
    /// basis and one phase; `tau` becomes the reference's duration `(n - 1) dt_s`.
    pub fn learn<C: AsRef<[Real]>>(channels: &[C], dt_s: Real, config: &DmpConfig) -> Result<Self, DmpError> {
        let expected = channels.first().map_or(0, |c| c.as_ref().len());
        for (channel, c) in channels.iter().enumerate() {
            if c.as_ref().len() != expected {
                return Err(DmpError::ChannelLengths { channel, samples: c.as_ref().len(), expected });
            }
        }
        if channels.is_empty() {
            return Err(DmpError::ChannelCount { expected: 1, got: 0 });
        }
        let (canonical, fit) = Canonical::learn(expected, dt_s, config)?;
        let springs = channels
            .iter()
            .enumerate()
            .map(|(channel, c)| Spring::learn(c.as_ref(), channel, dt_s, config, &fit))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CoupledDmp { canonical, springs })
    }

    /// One Euler step of `dt_s` (eq. 5.5-5.6) for every channel, then of the shared phase.
    pub fn step(&mut self, dt_s: Real) -> Result<(), DmpError> {
        self.canonical.begin_step(dt_s)?;
        let c = &self.canonical;
        for spring in &mut self.springs {
            spring.step(&c.regressors, dt_s, c.phase.tau_s, &c.config);
        }
        self.canonical.end_step(dt_s);
        Ok(())
    }

    /// New goals, one per channel, taking effect at the next step ("plug it into eq. 5.1").
    pub fn set_goals(&mut self, goals: &[Real]) -> Result<(), DmpError> {
        self.check_count(goals.len())?;
        for g in goals {
            finite("goal", *g)?;
        }
        self.springs.iter_mut().zip(goals).for_each(|(s, g)| s.goal = *g);
        Ok(())
    }

    /// Back to phase 1 at rest at the given start positions (`x0` of eq. 5.1), goals kept.
    pub fn restart(&mut self, starts: &[Real]) -> Result<(), DmpError> {
        self.check_count(starts.len())?;
        for x in starts {
            finite("start", *x)?;
        }
        self.springs.iter_mut().zip(starts).for_each(|(s, x)| s.restart(*x));
        self.canonical.phase.time_s = 0.0;
        Ok(())
    }

    /// A new time scale: the motion takes `tau_s` instead of the reference's duration.
    pub fn set_tau(&mut self, tau_s: Real) -> Result<(), DmpError> {
        self.canonical.set_tau(tau_s)
    }

    fn check_count(&self, got: usize) -> Result<(), DmpError> {
        if got == self.springs.len() {
            Ok(())
        } else {
            Err(DmpError::ChannelCount { expected: self.springs.len(), got })
        }
    }

    pub fn channels(&self) -> usize {
        self.springs.len()
    }

    pub fn positions(&self) -> Vec<Real> {
        self.springs.iter().map(|s| s.position).collect()
    }

    /// Time derivatives `x' = v / tau` (eq. 5.2).
    pub fn velocities(&self) -> Vec<Real> {
        self.springs.iter().map(|s| s.velocity / self.canonical.phase.tau_s).collect()
    }

    pub fn goals(&self) -> Vec<Real> {
        self.springs.iter().map(|s| s.goal).collect()
    }

    pub fn starts(&self) -> Vec<Real> {
        self.springs.iter().map(|s| s.start).collect()
    }

    /// The largest `|g - x|` over the channels: the thesis rolls out until it is under a threshold.
    pub fn distance_to_goal(&self) -> Real {
        self.springs.iter().map(|s| (s.goal - s.position).abs()).fold(0.0, Real::max)
    }

    pub fn phase(&self) -> &Phase {
        &self.canonical.phase
    }

    pub fn basis(&self) -> &Basis {
        &self.canonical.basis
    }

    pub fn config(&self) -> &DmpConfig {
        &self.canonical.config
    }

    /// The learned weights of one channel's `f(s)`.
    pub fn weights(&self, channel: usize) -> Option<&[Real]> {
        self.springs.get(channel).map(|s| s.weights.as_slice())
    }
}

/// The 1-D DMP of eq. 5.1-5.4 with its own phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Dmp(CoupledDmp);

impl Dmp {
    /// Steps (1)-(4) of section 5.4.1 on a reference sampled every `dt_s`.
    pub fn learn(samples: &[Real], dt_s: Real, config: &DmpConfig) -> Result<Self, DmpError> {
        CoupledDmp::learn(&[samples], dt_s, config).map(Dmp)
    }

    /// One Euler step of `dt_s` (eq. 5.5-5.6).
    pub fn step(&mut self, dt_s: Real) -> Result<(), DmpError> {
        self.0.step(dt_s)
    }

    /// Steps `dt_s` until `duration_s` has passed; the positions after each step, the start first.
    pub fn rollout(&mut self, dt_s: Real, duration_s: Real) -> Result<Vec<Real>, DmpError> {
        positive("time step dt_s", dt_s)?;
        finite("duration", duration_s)?;
        let steps = (duration_s / dt_s).round().max(0.0) as usize;
        let mut out = Vec::with_capacity(steps + 1);
        out.push(self.position());
        for _ in 0..steps {
            self.step(dt_s)?;
            out.push(self.position());
        }
        Ok(out)
    }

    pub fn set_goal(&mut self, goal: Real) -> Result<(), DmpError> {
        self.0.set_goals(&[goal])
    }

    pub fn restart(&mut self, start: Real) -> Result<(), DmpError> {
        self.0.restart(&[start])
    }

    pub fn set_tau(&mut self, tau_s: Real) -> Result<(), DmpError> {
        self.0.set_tau(tau_s)
    }

    pub fn position(&self) -> Real {
        self.0.springs[0].position
    }

    /// `x' = v / tau` (eq. 5.2).
    pub fn velocity(&self) -> Real {
        self.0.springs[0].velocity / self.0.canonical.phase.tau_s
    }

    pub fn goal(&self) -> Real {
        self.0.springs[0].goal
    }

    pub fn start(&self) -> Real {
        self.0.springs[0].start
    }

    pub fn phase(&self) -> &Phase {
        self.0.phase()
    }

    pub fn basis(&self) -> &Basis {
        self.0.basis()
    }

    pub fn weights(&self) -> &[Real] {
        &self.0.springs[0].weights
    }

    /// The learned `f(s)`.
    pub fn forcing(&self, s: Real) -> Real {
        self.basis().forcing(self.weights(), s)
    }
}

/// The orientation system of [`QuaternionDmp`], also the rotation part of [`CartesianDmp`].
#[derive(Debug, Clone, PartialEq)]
struct Turn {
    start: Rot3,
    goal: Rot3,
    rotation: Rot3,
    velocity: Vec3,
    weights: [Vec<Real>; 3],
}

impl Turn {
    fn learn(samples: &[Rot3], dt_s: Real, config: &DmpConfig, fit: &Regression) -> Result<Turn, DmpError> {
        if let Some(index) = samples.iter().position(|q| !q.coords.iter().all(|c| c.is_finite())) {
            return Err(DmpError::NonFiniteSample { index });
        }
        let n = samples.len();
        let (start, goal) = (samples[0], samples[n - 1]);
        let (k, d, tau) = (config.stiffness, config.damping, fit.tau_s);
        // Step (1) on the sphere: angular velocities from the rotation between neighbours.
        let mut omega: Vec<Vec3> = (0..n)
            .map(|i| match i {
                0 => (samples[1] * samples[0].inverse()).scaled_axis() / dt_s,
                _ if i == n - 1 => Vec3::zeros(),
                _ => (samples[i + 1] * samples[i - 1].inverse()).scaled_axis() / (2.0 * dt_s),
            })
            .collect();
        omega[n - 1] = Vec3::zeros();
        let mut weights: [Vec<Real>; 3] = Default::default();
        for (axis, w) in weights.iter_mut().enumerate() {
            let component: Vec<Real> = omega.iter().map(|o| o[axis]).collect();
            let mut alpha = gradient(&component, dt_s);
            alpha[n - 1] = 0.0;
            // Step (3) for the orientation system.
            let targets: Vec<Real> = (0..n)
                .map(|i| {
                    let error = (goal * samples[i].inverse()).scaled_axis()[axis];
                    tau * tau * alpha[i] - k * error + d * tau * component[i]
                })
                .collect();
            *w = if targets.iter().all(|t| t.abs() <= 1e-12) {
                vec![0.0; config.basis_count]
            } else {
                fit.weights(&targets)
            };
        }
        Ok(Turn { start, goal, rotation: start, velocity: Vec3::zeros(), weights })
    }

    fn step(&mut self, regressors: &[Real], dt_s: Real, tau_s: Real, config: &DmpConfig) {
        let f = Vec3::new(
            dot(&self.weights[0], regressors),
            dot(&self.weights[1], regressors),
            dot(&self.weights[2], regressors),
        );
        let error = (self.goal * self.rotation.inverse()).scaled_axis();
        let tau_deta = error * config.stiffness - self.velocity * config.damping + f;
        let dt_tau = dt_s / tau_s;
        // tau q' = 1/2 eta * q integrates exactly over a step with eta held: q <- exp(dt/(2 tau) eta) q,
        // a unit quaternion times a unit quaternion, so q never leaves the sphere.
        match config.scheme {
            EulerScheme::Explicit => {
                self.rotation = Rot3::from_scaled_axis(self.velocity * dt_tau) * self.rotation;
                self.velocity += tau_deta * dt_tau;
            }
            EulerScheme::SemiImplicit => {
                self.velocity += tau_deta * dt_tau;
                self.rotation = Rot3::from_scaled_axis(self.velocity * dt_tau) * self.rotation;
            }
        }
        // Products of unit quaternions drift from norm 1 by rounding alone; undo it each step.
        self.rotation.renormalize_fast();
    }

    fn restart(&mut self, start: Rot3) {
        self.start = start;
        self.rotation = start;
        self.velocity = Vec3::zeros();
    }
}

fn finite_rotation(what: &'static str, q: &Rot3) -> Result<(), DmpError> {
    if q.coords.iter().all(|c| c.is_finite()) { Ok(()) } else { Err(DmpError::NonFinite { what }) }
}

/// A DMP for a rotation, after Pastor et al. 2011 and Ude et al. 2014 (thesis ref. \[105\]):
/// `tau eta' = k 2 log(g * conj(q)) - d eta + f(s)` and `tau q' = 1/2 eta * q`, with `eta` the
/// scaled angular velocity in the world frame and `2 log(g * conj(q))` the rotation vector from
/// `q` to `g`.
///
/// The forcing term is never scaled by the start-to-goal rotation: Ude et al. multiply it by
/// `diag(2 log(g * conj(q0)))`, which vanishes on every axis the reference does not turn about
/// and is not invariant to the choice of frame, so the orientation always uses the
/// [`ForcingScale::Unscaled`] form whatever the config says.
///
/// Learned from unit quaternions (angular velocities from the rotation between neighbouring
/// samples), and stepped on the unit sphere: each Euler step (eq. 5.5 read on the sphere) is
/// `q <- exp(dt / (2 tau) eta) * q`, a product of unit quaternions, renormalized against rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct QuaternionDmp {
    canonical: Canonical,
    turn: Turn,
}

impl QuaternionDmp {
    pub fn learn(samples: &[Rot3], dt_s: Real, config: &DmpConfig) -> Result<Self, DmpError> {
        let (canonical, fit) = Canonical::learn(samples.len(), dt_s, config)?;
        let turn = Turn::learn(samples, dt_s, config, &fit)?;
        Ok(QuaternionDmp { canonical, turn })
    }

    pub fn step(&mut self, dt_s: Real) -> Result<(), DmpError> {
        self.canonical.begin_step(dt_s)?;
        let c = &self.canonical;
        self.turn.step(&c.regressors, dt_s, c.phase.tau_s, &c.config);
        self.canonical.end_step(dt_s);
        Ok(())
    }

    pub fn set_goal(&mut self, goal: Rot3) -> Result<(), DmpError> {
        finite_rotation("goal", &goal)?;
        self.turn.goal = goal;
        Ok(())
    }

    pub fn restart(&mut self, start: Rot3) -> Result<(), DmpError> {
        finite_rotation("start", &start)?;
        self.turn.restart(start);
        self.canonical.phase.time_s = 0.0;
        Ok(())
    }

    pub fn set_tau(&mut self, tau_s: Real) -> Result<(), DmpError> {
        self.canonical.set_tau(tau_s)
    }

    pub fn rotation(&self) -> Rot3 {
        self.turn.rotation
    }

    /// Angular velocity in the world frame, `eta / tau`, rad/s.
    pub fn angular_velocity(&self) -> Vec3 {
        self.turn.velocity / self.canonical.phase.tau_s
    }

    pub fn goal(&self) -> Rot3 {
        self.turn.goal
    }

    /// The angle left to turn to the goal, rad.
    pub fn angle_to_goal(&self) -> Real {
        self.turn.rotation.angle_to(&self.turn.goal)
    }

    pub fn phase(&self) -> &Phase {
        &self.canonical.phase
    }
}

/// The TCP pose DMP of section 5.4.1: three position systems (eq. 5.1-5.2, one per axis of the
/// world frame) and one orientation system, all on one phase.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianDmp {
    canonical: Canonical,
    position: [Spring; 3],
    turn: Turn,
}

impl CartesianDmp {
    /// Learns from `world_from_tcp` poses sampled every `dt_s`.
    pub fn learn(reference: &[Iso3], dt_s: Real, config: &DmpConfig) -> Result<Self, DmpError> {
        let (canonical, fit) = Canonical::learn(reference.len(), dt_s, config)?;
        if let Some(index) = reference.iter().position(|p| !p.translation.vector.iter().all(|c| c.is_finite())) {
            return Err(DmpError::NonFiniteSample { index });
        }
        let axis = |a: usize| -> Result<Spring, DmpError> {
            let samples: Vec<Real> = reference.iter().map(|p| p.translation.vector[a]).collect();
            Spring::learn(&samples, a, dt_s, config, &fit)
        };
        let position = [axis(0)?, axis(1)?, axis(2)?];
        let rotations: Vec<Rot3> = reference.iter().map(|p| p.rotation).collect();
        let turn = Turn::learn(&rotations, dt_s, config, &fit)?;
        Ok(CartesianDmp { canonical, position, turn })
    }

    pub fn step(&mut self, dt_s: Real) -> Result<(), DmpError> {
        self.canonical.begin_step(dt_s)?;
        let c = &self.canonical;
        for spring in &mut self.position {
            spring.step(&c.regressors, dt_s, c.phase.tau_s, &c.config);
        }
        self.turn.step(&c.regressors, dt_s, c.phase.tau_s, &c.config);
        self.canonical.end_step(dt_s);
        Ok(())
    }

    /// A new goal pose, e.g. a pre-touch pose from a newer object estimate.
    pub fn set_goal(&mut self, world_from_goal: &Iso3) -> Result<(), DmpError> {
        check_pose("goal", world_from_goal)?;
        for (spring, g) in self.position.iter_mut().zip(world_from_goal.translation.vector.iter()) {
            spring.goal = *g;
        }
        self.turn.goal = world_from_goal.rotation;
        Ok(())
    }

    /// Back to phase 1 at rest at `world_from_tcp`, goal kept.
    pub fn restart(&mut self, world_from_tcp: &Iso3) -> Result<(), DmpError> {
        check_pose("start", world_from_tcp)?;
        for (spring, x) in self.position.iter_mut().zip(world_from_tcp.translation.vector.iter()) {
            spring.restart(*x);
        }
        self.turn.restart(world_from_tcp.rotation);
        self.canonical.phase.time_s = 0.0;
        Ok(())
    }

    pub fn set_tau(&mut self, tau_s: Real) -> Result<(), DmpError> {
        self.canonical.set_tau(tau_s)
    }

    /// The commanded `world_from_tcp`.
    pub fn pose(&self) -> Iso3 {
        let p = &self.position;
        Iso3::from_parts(Translation3::new(p[0].position, p[1].position, p[2].position), self.turn.rotation)
    }

    pub fn goal(&self) -> Iso3 {
        let p = &self.position;
        Iso3::from_parts(Translation3::new(p[0].goal, p[1].goal, p[2].goal), self.turn.goal)
    }

    /// TCP linear velocity in the world frame, m/s.
    pub fn linear_velocity(&self) -> Vec3 {
        let p = &self.position;
        Vec3::new(p[0].velocity, p[1].velocity, p[2].velocity) / self.canonical.phase.tau_s
    }

    /// TCP angular velocity in the world frame, rad/s.
    pub fn angular_velocity(&self) -> Vec3 {
        self.turn.velocity / self.canonical.phase.tau_s
    }

    /// Distance (m) and angle (rad) left to the goal.
    pub fn distance_to_goal(&self) -> (Real, Real) {
        let pose = self.pose();
        let goal = self.goal();
        ((goal.translation.vector - pose.translation.vector).norm(), pose.rotation.angle_to(&goal.rotation))
    }

    pub fn phase(&self) -> &Phase {
        &self.canonical.phase
    }
}

fn check_pose(what: &'static str, pose: &Iso3) -> Result<(), DmpError> {
    if pose.translation.vector.iter().chain(pose.rotation.coords.iter()).all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(DmpError::NonFinite { what })
    }
}

/// A cubic spline through knots `(u_i, y_i)`, C2 inside, natural or clamped at its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    knots: Vec<Real>,
    values: Vec<Real>,
    /// Second derivatives at the knots.
    curvature: Vec<Real>,
}

/// What a spline does at its two end knots.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ends {
    /// Zero second derivative.
    Natural,
    /// Prescribed first derivatives.
    Clamped { start_slope: Real, end_slope: Real },
}

impl CubicSpline {
    /// The cubic spline with zero curvature at both ends.
    pub fn natural(knots: &[Real], values: &[Real]) -> Result<Self, DmpError> {
        Self::new(knots, values, Ends::Natural)
    }

    /// The cubic spline with slopes `start_slope` and `end_slope` at the ends.
    pub fn clamped(knots: &[Real], values: &[Real], start_slope: Real, end_slope: Real) -> Result<Self, DmpError> {
        finite("spline end slope", start_slope)?;
        finite("spline end slope", end_slope)?;
        Self::new(knots, values, Ends::Clamped { start_slope, end_slope })
    }

    fn new(knots: &[Real], values: &[Real], ends: Ends) -> Result<Self, DmpError> {
        let n = knots.len();
        if n < 2 {
            return Err(DmpError::TooFewWaypoints { count: n });
        }
        if values.len() != n {
            return Err(DmpError::ChannelCount { expected: n, got: values.len() });
        }
        for &v in knots.iter().chain(values) {
            finite("spline knot", v)?;
        }
        if let Some(w) = knots.windows(2).find(|w| w[1] <= w[0]) {
            return Err(DmpError::KnotOrder { previous: w[0], next: w[1] });
        }
        let h: Vec<Real> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        let slope: Vec<Real> = (0..n - 1).map(|i| (values[i + 1] - values[i]) / h[i]).collect();
        // The tridiagonal system for the knot curvatures M: slope continuity at the inner knots,
        // and the end conditions in the first and last rows.
        let (mut lower, mut diag, mut upper, mut rhs) = (vec![0.0; n], vec![1.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 1..n - 1 {
            lower[i] = h[i - 1];
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            upper[i] = h[i];
            rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
        }
        if let Ends::Clamped { start_slope, end_slope } = ends {
            (diag[0], upper[0], rhs[0]) = (2.0 * h[0], h[0], 6.0 * (slope[0] - start_slope));
            (lower[n - 1], diag[n - 1], rhs[n - 1]) = (h[n - 2], 2.0 * h[n - 2], 6.0 * (end_slope - slope[n - 2]));
        }
        // Thomas algorithm; the system is strictly diagonally dominant.
        for i in 1..n {
            let m = lower[i] / diag[i - 1];
            diag[i] -= m * upper[i - 1];
            rhs[i] -= m * rhs[i - 1];
        }
        let mut curvature = vec![0.0; n];
        curvature[n - 1] = rhs[n - 1] / diag[n - 1];
        for i in (0..n - 1).rev() {
            curvature[i] = (rhs[i] - upper[i] * curvature[i + 1]) / diag[i];
        }
        Ok(CubicSpline { knots: knots.to_vec(), values: values.to_vec(), curvature })
    }

    /// The value at `u`, held at the end values outside the knots.
    pub fn value(&self, u: Real) -> Real {
        let n = self.knots.len();
        let u = u.clamp(self.knots[0], self.knots[n - 1]);
        let i = self.knots.partition_point(|k| *k <= u).clamp(1, n - 1) - 1;
        let h = self.knots[i + 1] - self.knots[i];
        let b = (u - self.knots[i]) / h;
        let a = 1.0 - b;
        a * self.values[i]
            + b * self.values[i + 1]
            + ((a * a * a - a) * self.curvature[i] + (b * b * b - b) * self.curvature[i + 1]) * h * h / 6.0
    }

    /// The first and last knot.
    pub fn span(&self) -> (Real, Real) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    /// A reference: the spline traversed from its first to its last knot in `duration_s`, with
    /// minimum-jerk timing (see [`rest_to_rest_times`]), sampled every `dt_s`.
    pub fn sample_rest_to_rest(&self, duration_s: Real, dt_s: Real) -> Result<Vec<Real>, DmpError> {
        Ok(rest_to_rest_times(self.span(), duration_s, dt_s)?.into_iter().map(|u| self.value(u)).collect())
    }
}

/// The spline parameter at each sample of a reference that goes from `start` to `end` in
/// `duration_s`, sampled every `dt_s` (`round(duration / dt) + 1` samples), with the
/// minimum-jerk time scaling `u = start + (end - start) (10 r^3 - 15 r^4 + 6 r^5)`, `r = t / T`.
///
/// Why not the spline's knots as times: a cubic spline in time that starts and ends at rest
/// (clamped) still ends decelerating, so its last samples ask the forcing term for a large
/// acceleration at a phase where the basis is scaled by `s ~ 0.01`; the fit answers with huge
/// late weights, and as `f(s) ~ s w_last` beyond the reference the DMP drifts centimetres off its
/// goal after arriving, before `s` dies out. With this timing the reference starts and ends with
/// zero velocity and zero acceleration, and `f` can vanish where the reference ends.
pub fn rest_to_rest_times((start, end): (Real, Real), duration_s: Real, dt_s: Real) -> Result<Vec<Real>, DmpError> {
    positive("duration", duration_s)?;
    positive("time step dt_s", dt_s)?;
    finite("spline knot", start)?;
    finite("spline knot", end)?;
    let steps = (duration_s / dt_s).round() as usize;
    if steps == 0 {
        return Err(DmpError::ReferenceTooShort { samples: 1, needed: 2 });
    }
    Ok((0..=steps)
        .map(|i| {
            let r = i as Real / steps as Real;
            start + (end - start) * r * r * r * (10.0 - 15.0 * r + 6.0 * r * r)
        })
        .collect())
}

/// A pose curve through waypoints: a natural cubic spline per position axis, and per component
/// of the rotation vector from the first waypoint's orientation (`world_from_tcp(u) =
/// exp(r(u)) * R_0`, one rotation type for everything, no Euler angles). The rotation vectors are
/// well defined for turns under a half turn from the first waypoint, which an approach motion is.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSpline {
    first_rotation: Rot3,
    position: [CubicSpline; 3],
    rotation: [CubicSpline; 3],
}

impl PoseSpline {
    /// Through `(u, world_from_tcp)` waypoints with strictly increasing `u`.
    pub fn natural(waypoints: &[(Real, Iso3)]) -> Result<Self, DmpError> {
        if waypoints.len() < 2 {
            return Err(DmpError::TooFewWaypoints { count: waypoints.len() });
        }
        for (_, pose) in waypoints {
            check_pose("waypoint", pose)?;
        }
        let knots: Vec<Real> = waypoints.iter().map(|(u, _)| *u).collect();
        let first_rotation = waypoints[0].1.rotation;
        let turn: Vec<Vec3> =
            waypoints.iter().map(|(_, p)| (p.rotation * first_rotation.inverse()).scaled_axis()).collect();
        let spline = |values: Vec<Real>| CubicSpline::natural(&knots, &values);
        let along = |a: usize| spline(waypoints.iter().map(|(_, p)| p.translation.vector[a]).collect());
        let about = |a: usize| spline(turn.iter().map(|r| r[a]).collect());
        Ok(PoseSpline {
            first_rotation,
            position: [along(0)?, along(1)?, along(2)?],
            rotation: [about(0)?, about(1)?, about(2)?],
        })
    }

    /// `world_from_tcp` at `u` (held at the ends outside the waypoints).
    pub fn pose(&self, u: Real) -> Iso3 {
        let [x, y, z] = &self.position;
        let [rx, ry, rz] = &self.rotation;
        let turn = Rot3::from_scaled_axis(Vec3::new(rx.value(u), ry.value(u), rz.value(u)));
        Iso3::from_parts(Translation3::new(x.value(u), y.value(u), z.value(u)), turn * self.first_rotation)
    }

    /// The curve traversed from its first to its last waypoint in `duration_s`, with minimum-jerk
    /// timing ([`rest_to_rest_times`]), sampled every `dt_s`.
    pub fn sample_rest_to_rest(&self, duration_s: Real, dt_s: Real) -> Result<Vec<Iso3>, DmpError> {
        let times = rest_to_rest_times(self.position[0].span(), duration_s, dt_s)?;
        Ok(times.into_iter().map(|u| self.pose(u)).collect())
    }
}

/// Metres of travel that one radian of turning counts as when the spline's parameter is split
/// between its segments.
const TURN_M_PER_RAD: Real = 0.1;

/// The reference of the grasp motion (section 5.4.1): a natural cubic spline from the current
/// TCP pose through the pre-grasp to the pre-touch pose, its knots at the cumulative segment
/// lengths (travel plus 0.1 m per radian of turning), traversed in `duration_s` with
/// minimum-jerk timing and sampled every `dt_s`. A waypoint that repeats the previous one is
/// dropped; if all three coincide the reference stands still.
pub fn approach_reference(
    world_from_tcp: &Iso3,
    world_from_pre_grasp: &Iso3,
    world_from_pre_touch: &Iso3,
    duration_s: Real,
    dt_s: Real,
) -> Result<Vec<Iso3>, DmpError> {
    let poses = [world_from_tcp, world_from_pre_grasp, world_from_pre_touch];
    for p in poses {
        check_pose("waypoint", p)?;
    }
    let length = |a: &Iso3, b: &Iso3| {
        (b.translation.vector - a.translation.vector).norm() + TURN_M_PER_RAD * a.rotation.angle_to(&b.rotation)
    };
    let mut kept = vec![(0.0, *world_from_tcp)];
    for p in &poses[1..] {
        let (along, last) = kept[kept.len() - 1];
        let l = length(&last, p);
        if l > 1e-9 {
            kept.push((along + l, **p));
        }
    }
    if kept.len() < 2 {
        let samples = rest_to_rest_times((0.0, 1.0), duration_s, dt_s)?.len();
        return Ok(vec![*world_from_tcp; samples]);
    }
    PoseSpline::natural(&kept)?.sample_rest_to_rest(duration_s, dt_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_basis_functions_cross_at_the_overlap() {
        let basis = Basis::new(12, 100.0_f64.ln(), 0.8);
        assert!((basis.centres[0] - 1.0).abs() < 1e-15 && (basis.centres[11] - 0.01).abs() < 1e-15);
        for i in 0..11 {
            let psi = (-basis.widths[i] * (basis.centres[i + 1] - basis.centres[i]).powi(2)).exp();
            assert!((psi - 0.8).abs() < 1e-12, "{psi}");
        }
    }

    #[test]
    fn regressors_are_a_partition_of_the_phase() {
        let basis = Basis::new(500, 100.0_f64.ln(), 0.8);
        let mut r = vec![0.0; 500];
        for s in [1.0, 0.5, 0.01, 1e-6] {
            basis.regressors_into(s, &mut r);
            let sum: Real = r.iter().sum();
            assert!((sum - s).abs() < 1e-12 * s.max(1e-300), "{s}: {sum}");
        }
    }

    #[test]
    fn a_clamped_spline_passes_its_knots_and_rests_at_its_ends() {
        let times = [0.0, 0.4, 1.0, 1.5];
        let values = [0.2, -0.1, 0.5, 0.3];
        let spline = CubicSpline::clamped(&times, &values, 0.0, 0.0).expect("valid knots");
        for (t, y) in times.iter().zip(&values) {
            assert!((spline.value(*t) - y).abs() < 1e-12);
        }
        let h = 1e-6;
        assert!(((spline.value(h) - spline.value(0.0)) / h).abs() < 1e-4);
        assert!(((spline.value(1.5) - spline.value(1.5 - h)) / h).abs() < 1e-4);
        // C1 at an inner knot.
        let left = (spline.value(0.4) - spline.value(0.4 - h)) / h;
        let right = (spline.value(0.4 + h) - spline.value(0.4)) / h;
        assert!((left - right).abs() < 1e-4, "{left} {right}");
        // A cubic with those end slopes is reproduced exactly.
        let cubic = |t: Real| 3.0 * t * t - 2.0 * t * t * t;
        let ts = [0.0, 0.3, 0.7, 1.0];
        let s = CubicSpline::clamped(&ts, &ts.map(cubic), 0.0, 0.0).expect("valid knots");
        for k in 0..=20 {
            let t = k as Real / 20.0;
            assert!((s.value(t) - cubic(t)).abs() < 1e-12);
        }
    }

    #[test]
    fn a_natural_spline_has_no_curvature_at_its_ends() {
        let knots = [0.0, 0.3, 1.0];
        let spline = CubicSpline::natural(&knots, &[0.1, 0.5, 0.2]).expect("valid knots");
        assert_eq!((spline.curvature[0], spline.curvature[2]), (0.0, 0.0));
        assert!((spline.value(0.3) - 0.5).abs() < 1e-15);
        // A straight line is its own natural spline.
        let line = CubicSpline::natural(&knots, &knots.map(|u| 2.0 * u - 1.0)).expect("valid knots");
        assert!((0..=10).all(|k| (line.value(k as Real / 10.0) - (0.2 * k as Real - 1.0)).abs() < 1e-14));
    }

    #[test]
    fn rest_to_rest_timing_starts_and_ends_still() {
        let u = rest_to_rest_times((0.0, 2.0), 1.0, 0.001).expect("valid");
        assert_eq!((u.len(), u[0], u[1000]), (1001, 0.0, 2.0));
        // Velocity and acceleration vanish at both ends (the quintic's first two derivatives).
        assert!(u[1] < 1e-7 && (2.0 - u[999]) < 1e-7);
        assert!(u.windows(2).all(|w| w[1] >= w[0]));
    }

    #[test]
    fn derivatives_of_a_parabola_are_exact_inside() {
        let dt = 0.01;
        let y: Vec<Real> = (0..50).map(|i| (i as Real * dt).powi(2)).collect();
        let (v, a) = derivatives(&y, dt);
        for i in 2..47 {
            assert!((v[i] - 2.0 * i as Real * dt).abs() < 1e-9 && (a[i] - 2.0).abs() < 1e-6);
        }
        assert_eq!((v[49], a[49]), (0.0, 0.0));
    }
}
