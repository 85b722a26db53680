//! The grasping Bayesian network of thesis chapter 2 and the three objectives the skills
//! maximize.
//!
//! The network (fig. 2.1, variables of table 2.1) factorizes the joint distribution as eq.
//! 2.1: P(S,F,C,X,Z,U,T) = P(S|F,C) P(F|X,U) P(C|U,T) P(Z|X) P(X) P(U) P(T). A grasping
//! problem is the query u* = argmax_u P(S=1|z,u,t) (eq. 2.3); which evidence is fixed decides
//! what is left to maximize:
//!
//! - known objects under task constraints, F = 1 (section 2.4.1): P(C=1|u,t), eq. 2.11;
//! - unknown objects, C = 1 (section 2.4.2): Σ_X P(F=1|X,u) P(X|z), eq. 2.18;
//! - grasping with continuous sensing (section 2.4.3): the product of the factors φ_i of eq.
//!   2.23-2.24, maximized one step at a time (Alg. 1).
//!
//! [`Objective`] names them, so that a skill says which one it maximizes. The CPDs themselves
//! (P(C|u,t) of eq. 3.7, P(F|x,u) of chapter 4) live with the grasp models; this module only
//! combines them, and [`Discrete`] checks the derivations by exact inference.
//!
//! **Invariant:** `bayes` knows no grasps, parts or robots: controls, states and
//! measurements are type parameters or indices.

/// The variables of table 2.1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variable {
    /// S: the outcome of a grasping process.
    S,
    /// F: force closure is achieved.
    F,
    /// C: the task constraints are satisfied.
    C,
    /// X: the object state.
    X,
    /// Z: the sensor measurement.
    Z,
    /// U: the robot control (a grasp, a pre-touch configuration, a trajectory).
    U,
    /// T: the task specification.
    T,
}

impl Variable {
    pub const ALL: [Variable; 7] =
        [Variable::S, Variable::F, Variable::C, Variable::X, Variable::Z, Variable::U, Variable::T];

    /// The parents in fig. 2.1, as eq. 2.1 conditions on them.
    pub fn parents(self) -> &'static [Variable] {
        match self {
            Variable::S => &[Variable::F, Variable::C],
            Variable::F => &[Variable::X, Variable::U],
            Variable::C => &[Variable::U, Variable::T],
            Variable::Z => &[Variable::X],
            Variable::X | Variable::U | Variable::T => &[],
        }
    }

    /// The boxed variables of fig. 2.1 are binary; the others may be continuous.
    pub fn is_binary(self) -> bool {
        matches!(self, Variable::S | Variable::F | Variable::C)
    }
}

/// P(S=s|F=f,C=c), table 2.2: a grasp succeeds if and only if it reaches force closure and
/// satisfies the task.
pub fn p_outcome(s: bool, f: bool, c: bool) -> f64 {
    if s == (f && c) { 1.0 } else { 0.0 }
}

/// The quantity a skill maximizes over its controls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// Eq. 2.11: P(C=1|u,t). Known objects with given force-closure grasps (chapter 3).
    TaskSatisfaction,
    /// Eq. 2.18: Σ_X P(F=1|X,u) P(X|z). Unknown objects, any placement satisfies the task
    /// (chapter 4).
    ExpectedForceClosure,
    /// Eq. 2.24: Π_i φ_i(u_i, u_{i-1}), maximized step by step (Alg. 1, chapter 5).
    TemporalProduct,
}

impl Objective {
    /// The equation, for traces and explanations.
    pub fn equation(self) -> &'static str {
        match self {
            Objective::TaskSatisfaction => "eq. 2.11: P(C=1|u,t)",
            Objective::ExpectedForceClosure => "eq. 2.18: sum over X of P(F=1|X,u) P(X|z)",
            Objective::TemporalProduct => "eq. 2.24: product of phi_i(u_i, u_i-1)",
        }
    }
}

/// A belief over object states X, which expectations can be taken under: P(X|z).
pub trait Posterior<X> {
    /// E[f(X)] under the posterior.
    fn expect(&self, f: &mut dyn FnMut(&X) -> f64) -> f64;
}

/// A one-dimensional Gaussian N(mean, std²), integrated by composite Simpson's rule over
/// ±8 standard deviations (the tails beyond carry less than 1e-15 of the mass). Integrands
/// may have kinks (success models are piecewise linear), so a fine fixed grid serves better
/// than Gauss-Hermite nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian1 {
    pub mean: f64,
    pub std: f64,
}

impl Gaussian1 {
    /// Intervals of the Simpson grid (even).
    const INTERVALS: usize = 4000;

    pub fn density(&self, x: f64) -> f64 {
        let u = (x - self.mean) / self.std;
        (-0.5 * u * u).exp() / (self.std * (2.0 * std::f64::consts::PI).sqrt())
    }
}

impl Posterior<f64> for Gaussian1 {
    fn expect(&self, f: &mut dyn FnMut(&f64) -> f64) -> f64 {
        if !(self.std.is_finite() && self.std > 0.0 && self.mean.is_finite()) {
            return if self.mean.is_finite() { f(&self.mean) } else { f64::NAN };
        }
        let (a, b) = (self.mean - 8.0 * self.std, self.mean + 8.0 * self.std);
        let n = Self::INTERVALS;
        let h = (b - a) / n as f64;
        let mut sum = 0.0;
        for i in 0..=n {
            let x = a + i as f64 * h;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += w * f(&x) * self.density(x);
        }
        sum * h / 3.0
    }
}

/// A posterior given by weighted samples (particles); weights need not sum to one.
#[derive(Clone, Debug, PartialEq)]
pub struct Weighted<X> {
    pub samples: Vec<(X, f64)>,
}

impl<X> Posterior<X> for Weighted<X> {
    fn expect(&self, f: &mut dyn FnMut(&X) -> f64) -> f64 {
        let total: f64 = self.samples.iter().map(|(_, w)| w).sum();
        if total.is_nan() || total <= 0.0 {
            return f64::NAN;
        }
        self.samples.iter().map(|(x, w)| w * f(x)).sum::<f64>() / total
    }
}

/// Eq. 2.18: Σ_X P(F=1|X,u) P(X|z), the expected force closure of control `u`.
pub fn expected_force_closure<X, U>(
    posterior: &dyn Posterior<X>,
    p_force_closure: impl Fn(&X, &U) -> f64,
    u: &U,
) -> f64 {
    posterior.expect(&mut |x| p_force_closure(x, u))
}

/// One factor of eq. 2.23, φ_i(u_i, u_{i-1}) = Σ_X P(F=1|X,u_i) P(C=1|u_i,t) P(z_i|u_{i-1},X)
/// P(X), up to the constant P(z_i|u_{i-1}): the posterior after measuring z_i from where
/// u_{i-1} took the sensor carries P(z_i|u_{i-1},X) P(X), so φ_i is P(C=1|u_i,t) times the
/// expected force closure under it.
pub fn temporal_factor<X, U>(
    posterior_i: &dyn Posterior<X>,
    p_force_closure: impl Fn(&X, &U) -> f64,
    p_task: impl Fn(&U) -> f64,
    u: &U,
) -> f64 {
    p_task(u) * expected_force_closure(posterior_i, p_force_closure, u)
}

/// The control with the largest objective; NaN values never win. `None` when there are no
/// candidates or all are NaN.
pub fn maximize<U>(candidates: impl IntoIterator<Item = U>, objective: impl Fn(&U) -> f64) -> Option<(U, f64)> {
    let mut best: Option<(U, f64)> = None;
    for u in candidates {
        let v = objective(&u);
        if v.is_nan() {
            continue;
        }
        if best.as_ref().is_none_or(|b| v > b.1) {
            best = Some((u, v));
        }
    }
    best
}

/// A network with finite domains for X, Z, U and T, for exact inference by enumeration over
/// eq. 2.1 and the conditional of eq. 2.2. The priors P(U) and P(T) are uniform (they are
/// constants in every derivation of chapter 2).
pub struct Discrete<'a> {
    /// P(X=x), indexed by x.
    pub p_x: Vec<f64>,
    /// P(Z=z|X=x) as `(z, x)`.
    pub p_z_given_x: &'a dyn Fn(usize, usize) -> f64,
    /// P(F=1|X=x,U=u) as `(x, u)`.
    pub p_f_given_xu: &'a dyn Fn(usize, usize) -> f64,
    /// P(C=1|U=u,T=t) as `(u, t)`.
    pub p_c_given_ut: &'a dyn Fn(usize, usize) -> f64,
}

/// Evidence for a query of P(S=1|...): the measurement, control and task, and optionally F or
/// C (sections 2.4.1 and 2.4.2 condition on one of them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evidence {
    pub z: usize,
    pub u: usize,
    pub t: usize,
    pub f: Option<bool>,
    pub c: Option<bool>,
}

/// A value for every variable of a [`Discrete`] network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assignment {
    pub s: bool,
    pub f: bool,
    pub c: bool,
    pub x: usize,
    pub z: usize,
    pub u: usize,
    pub t: usize,
}

impl Discrete<'_> {
    /// The joint of eq. 2.1 at one assignment, up to the constant P(U) P(T).
    pub fn joint(&self, a: &Assignment) -> f64 {
        let bern = |p: f64, v: bool| if v { p } else { 1.0 - p };
        p_outcome(a.s, a.f, a.c)
            * bern((self.p_f_given_xu)(a.x, a.u), a.f)
            * bern((self.p_c_given_ut)(a.u, a.t), a.c)
            * (self.p_z_given_x)(a.z, a.x)
            * self.p_x[a.x]
    }

    /// P(S=1|evidence) by eq. 2.2, summing the joint over every variable not in the evidence.
    pub fn p_success(&self, e: &Evidence) -> f64 {
        let (mut numerator, mut denominator) = (0.0, 0.0);
        let values = |fixed: Option<bool>| match fixed {
            Some(v) => vec![v],
            None => vec![false, true],
        };
        for x in 0..self.p_x.len() {
            for &f in &values(e.f) {
                for &c in &values(e.c) {
                    for s in [false, true] {
                        let p = self.joint(&Assignment { s, f, c, x, z: e.z, u: e.u, t: e.t });
                        denominator += p;
                        if s {
                            numerator += p;
                        }
                    }
                }
            }
        }
        numerator / denominator
    }

    /// P(X=x|Z=z) by Bayes' rule, as a weighted posterior.
    pub fn posterior(&self, z: usize) -> Weighted<usize> {
        Weighted { samples: (0..self.p_x.len()).map(|x| (x, (self.p_z_given_x)(z, x) * self.p_x[x])).collect() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small network with three object states, two measurements, four controls, two tasks.
    fn network<'a>(
        pz: &'a dyn Fn(usize, usize) -> f64,
        pf: &'a dyn Fn(usize, usize) -> f64,
        pc: &'a dyn Fn(usize, usize) -> f64,
    ) -> Discrete<'a> {
        Discrete { p_x: vec![0.5, 0.3, 0.2], p_z_given_x: pz, p_f_given_xu: pf, p_c_given_ut: pc }
    }

    fn pz(z: usize, x: usize) -> f64 {
        let p1 = [0.9, 0.4, 0.1][x];
        if z == 1 { p1 } else { 1.0 - p1 }
    }

    fn pf(x: usize, u: usize) -> f64 {
        [[0.9, 0.2, 0.5, 0.6], [0.1, 0.8, 0.5, 0.3], [0.3, 0.3, 0.9, 0.4]][x][u]
    }

    fn pc(u: usize, t: usize) -> f64 {
        [[0.2, 0.9], [0.7, 0.1], [0.5, 0.5], [0.95, 0.3]][u][t]
    }

    #[test]
    fn the_structure_is_figure_2_1() {
        let edges: usize = Variable::ALL.iter().map(|v| v.parents().len()).sum();
        assert_eq!(edges, 7);
        assert_eq!(Variable::S.parents(), &[Variable::F, Variable::C]);
        assert!(Variable::ALL.iter().filter(|v| v.is_binary()).count() == 3);
    }

    #[test]
    fn table_2_2_succeeds_only_with_both() {
        for f in [false, true] {
            for c in [false, true] {
                assert_eq!(p_outcome(true, f, c), if f && c { 1.0 } else { 0.0 });
                assert_eq!(p_outcome(true, f, c) + p_outcome(false, f, c), 1.0);
            }
        }
    }

    /// Section 2.4.1: with F = 1, P(S=1|z,u,t,F=1) equals P(C=1|u,t), eq. 2.10-2.11 (the
    /// thesis's η'''' is exactly one here).
    #[test]
    fn known_objects_reduce_to_task_satisfaction() {
        let net = network(&pz, &pf, &pc);
        for z in 0..2 {
            for u in 0..4 {
                for t in 0..2 {
                    let exact = net.p_success(&Evidence { z, u, t, f: Some(true), c: None });
                    assert!((exact - pc(u, t)).abs() < 1e-12, "{exact} vs {}", pc(u, t));
                }
            }
        }
    }

    /// Section 2.4.2: with C = 1, P(S=1|z,u,t,C=1) equals Σ_X P(F=1|X,u) P(X|z), eq.
    /// 2.17-2.18, and the argmax over u agrees.
    #[test]
    fn unknown_objects_reduce_to_expected_force_closure() {
        let net = network(&pz, &pf, &pc);
        for z in 0..2 {
            let posterior = net.posterior(z);
            for u in 0..4 {
                let exact = net.p_success(&Evidence { z, u, t: 0, f: None, c: Some(true) });
                let objective = expected_force_closure(&posterior, |&x: &usize, &u: &usize| pf(x, u), &u);
                assert!((exact - objective).abs() < 1e-12, "z={z} u={u}: {exact} vs {objective}");
            }
            let best_exact =
                maximize(0..4, |&u| net.p_success(&Evidence { z, u, t: 0, f: None, c: Some(true) })).unwrap().0;
            let best = maximize(0..4, |&u| expected_force_closure(&posterior, |&x: &usize, &u: &usize| pf(x, u), &u));
            assert_eq!(best.unwrap().0, best_exact);
        }
    }

    /// With no evidence on F or C, P(S=1|z,u,t) = P(C=1|u,t) Σ_X P(F=1|X,u) P(X|z): the
    /// temporal factor of eq. 2.23 for one step.
    #[test]
    fn the_full_query_is_the_temporal_factor() {
        let net = network(&pz, &pf, &pc);
        for z in 0..2 {
            let posterior = net.posterior(z);
            for u in 0..4 {
                for t in 0..2 {
                    let exact = net.p_success(&Evidence { z, u, t, f: None, c: None });
                    let phi = temporal_factor(&posterior, |&x: &usize, &u: &usize| pf(x, u), |&u| pc(u, t), &u);
                    assert!((exact - phi).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn gaussian_expectations_match_closed_forms() {
        let g = Gaussian1 { mean: 0.3, std: 0.05 };
        assert!((g.expect(&mut |_| 1.0) - 1.0).abs() < 1e-12);
        assert!((g.expect(&mut |x| *x) - 0.3).abs() < 1e-12);
        assert!((g.expect(&mut |x| (x - 0.3).powi(2)) - 0.0025).abs() < 1e-12);
        // E|X - μ| = σ sqrt(2/π), a kinked integrand.
        let mad = g.expect(&mut |x| (x - 0.3).abs());
        assert!((mad - 0.05 * (2.0 / std::f64::consts::PI).sqrt()).abs() < 1e-9, "{mad}");
        let point = Gaussian1 { mean: 0.1, std: 0.0 };
        assert_eq!(point.expect(&mut |x| 2.0 * x), 0.2);
    }

    #[test]
    fn maximize_skips_nan_and_handles_nothing() {
        assert_eq!(maximize([1.0, f64::NAN, 3.0, 2.0], |&u| u), Some((3.0, 3.0)));
        assert_eq!(maximize([f64::NAN], |&u| u), None);
        assert_eq!(maximize(Vec::<f64>::new(), |&u| u), None);
        let empty = Weighted::<f64> { samples: vec![] };
        assert!(empty.expect(&mut |_| 1.0).is_nan());
    }
}
