//! Grasp synthesis for circular objects under a Gaussian posterior (thesis section 5.5.2,
//! eq. 5.15, fig. 5.11): a parallel gripper pinches a circle, the cross-section of an upright
//! cylinder at the gripper's height, whose state x_o = (x_c, y_c, r_c) the EKF of section
//! 5.5.1 knows only as N(μ, Σ).
//!
//! The gripper configuration G ∈ R⁴ is the 2-D positions of the left and right fingertips
//! ([`FingerPair`]); each fingertip is a disc of radius ρ, the fingers close towards each
//! other along the line through them at equal speed, and the gap between the fingertips may
//! not exceed the gripper's largest opening ([`ParallelGripper2d`]).
//!
//! # The conditional model P(S|x_o, G)
//!
//! Section 5.5.2 uses "the same grasp success model proposed in 4.4.3": the four criteria of
//! eq. 4.5-4.8 and their weighted sum eq. 4.9, here scored by
//! [`crate::grasp::criteria::evaluate_pinch`] (so eq. 4.6 has its squared deviation, and the
//! weights default to the thesis's (0.6, 0.1, 0.2, 0.1)). What is new is the contact
//! geometry, [`pinch_geometry`]. In the closing frame, u the unit vector from the left
//! fingertip to the right one, v perpendicular to it, L the distance between the fingertip
//! centres, c the circle's centre and R = r + ρ:
//!
//! - A fingertip disc touches the circle exactly when its centre is at distance R from c, so
//!   a fingertip meets the circle where its centre's closing line meets the circle of radius
//!   R. With s₀ = (c - left)·u and e = (c - left)·v (the centre's offset from the closing
//!   line), the line meets it for |e| < R, at s = s₀ ∓ w with the half chord w = √(R² - e²).
//! - Feasibility, before any criterion: the gap L - 2ρ within [0, opening_max]; neither
//!   fingertip inside the circle (|finger - c| ≥ R, section 4.4.3's first condition and the
//!   zero of eq. 4.4); the closing line meeting the circle (|e| < R); and the circle between
//!   the fingers (0 ≤ s₀ - w and s₀ + w ≤ L). Otherwise P(S|x_o, G) = 0.
//! - d_i of eq. 4.6, each fingertip's travel to its touch: d_left = s₀ - w and
//!   d_right = L - s₀ - w.
//! - Object displacement: the finger with the shorter d touches first and pushes the circle
//!   along u until the other touches; closing at equal speeds, the circle moves by
//!   δ = (d_right - d_left)/2 along u and both fingers travel d̄ = (d_left + d_right)/2. The
//!   push keeps the circle on the closing line's side it was (e is unchanged), so the final
//!   contacts on the displaced circle c' = c + δ u are at c' + (r/R)(∓w u - e v), with
//!   outward normals (∓w u - e v)/R. (Pushing along u presumes the first contact holds
//!   within its friction cone; when it does not, P1 below is already 0.)
//! - P1, eq. 4.5: n_i = ±u and c_i the normals above give β_i = asin(|e|/R) for both
//!   fingers, P1 = (1 - β/(θ/2))² for β < θ/2.
//! - P2, eq. 4.6: with d_i as above, Σ (d_i - h)² = 2(d̄ - h)² + 2δ², so P2 =
//!   exp(-2(d̄ - h)²/σ_h²) · exp(-2δ²/σ_h²): one factor for standing off the surface and
//!   one for the displacement, the 2-D counterpart of eq. 4.4's d = |u₂ - x|.
//! - P3, eq. 4.7: the box of a circle is its bounding square, l_bb = 2r, centred on c'; the
//!   contacts lie on a line parallel to u at distance d_cg = |e| r/R from c', so P3 =
//!   1 - |e|/R.
//! - P4, eq. 4.8: a circle of known state x_o has a certain surface, ⟨σ(c_i)⟩ = 0, so P4 = 1
//!   and w4 adds a constant to every feasible grasp; the state's uncertainty enters through
//!   eq. 5.15 instead. (Set w4 = 0 to drop it.)
//! - A light roll (section 5.5.3's paper rolls, [`Tipping`]): the push δ must stay within
//!   the distance that tips the roll over, else P(S|x_o, G) = 0. Section 4.4.3's model
//!   weighs the displacement only through P2 (weight 0.1), which lets an optimum stand one
//!   finger near the roll and the other far; closing at equal speeds, that pinch pushes a
//!   small roll over before the far finger touches.
//!
//! # The marginal P(S|G, Z), eq. 5.15
//!
//! [`IntegrationGrid`] integrates P(S|x_o, G) N(μ, Σ) by the midpoint rule on a grid of n
//! nodes per axis over the box μ_i ± 3σ_i, σ_i = √Σ_ii. The midpoint rule rather than
//! Simpson or Gauss nodes because the integrand jumps (to 0 where a finger starts inside the
//! circle or the closing line misses it); a fixed grid also makes P(S|G, Z) a deterministic
//! function of G for the optimizer. Readings of the thesis:
//!
//! - Eq. 5.15 prints the limits μ_i ± σ_i and calls σ_i the diagonal elements of Σ (the
//!   variances); its text says "the ±3σ interval". We take three standard deviations,
//!   μ_i ± 3√Σ_ii: the printed limits would cover a third of a standard deviation when
//!   Σ_ii < 1 and miss most of the mass.
//! - The sum is normalized by the Gaussian mass of the nodes it keeps (the same quadrature of
//!   the density alone), so P(S|G, Z) is the expectation under the posterior truncated to the
//!   box. The box holds less than all the mass (0.9973³ ≈ 0.992 for independent axes, a
//!   little more with correlation), and unnormalized the value would be biased low by that constant; dividing
//!   by the quadrature's own mass also cancels its error on the density. The normalization
//!   is a constant for a given posterior, so it never moves the optimum.
//! - States with r ≤ 0 are not circles: the grid's radius axis is cut at r = 0, so the
//!   cells cover the part of the box with r > 0 and the Gaussian is truncated to r > 0, as
//!   the true posterior over radii is. [`IntegrationGrid::physical_fraction`] reports the box
//!   mass kept; P(S) × that fraction is the value that counts the r ≤ 0 mass as failure
//!   instead.
//!
//! # The optimum, eq. 4.2
//!
//! [`synthesize`] maximizes P(S|G, Z) over G ∈ R⁴ with [`nelder_mead`], from the seeds of
//! [`initial_configurations`]. The thesis uses Subplex (NLopt). Subplex runs Nelder-Mead on
//! low-dimensional subspaces so that the simplex does not degenerate in many dimensions; in
//! four dimensions one simplex spans the whole space and the subspace split buys nothing, so
//! plain Nelder-Mead, with restarts from several seeds for its locality, is the simpler
//! equivalent. Both need no derivatives, which matters here: the integrand is piecewise
//! linear with jumps, and P(S|G, Z) on a fixed grid is only piecewise smooth in G.
//!
//! The optimum's value on the search grid is biased upwards: the search can tuck a finger
//! in between nodes, where the grid does not see it land inside some circles. Score the
//! optimum again on a finer grid ([`marginal_success`]) to report it, as `examples/fig_5_11`
//! does.
//!
//! # Fig. 5.11's posterior
//!
//! The thesis gives it twice. The text: μ = (0, 0, 0.01) and Σ = [[0.01, 0.008, 0], [0.008,
//! 0.01, 0], [0, 0, 0.01]]; the caption: μ = (0.01, 0, 0), σ_x = σ_y = σ_r = 0.01,
//! σ_xy = 0.008. A radius of 0 is no circle, so 0.01 is the radius in both (the caption lists
//! the mean radius first, as eq. 5.15's "x_1, x_2, x_3 represent the radius and the
//! positions" does). Taken literally, Σ's 0.01 are variances: standard deviations of 10 cm
//! about a 1 cm radius, 46% of the mass at negative radii, and a box no gripper of the
//! thesis's size could cover (P(S) ≈ 0.01 with a 10 cm opening). What both print agrees on
//! is the correlation, 0.008/0.01 = 0.8. We read σ = 0.01 m as standard deviations (the
//! caption's symbols, and the centimetre scale the hand camera tracks at in section 5.5.1)
//! with ρ_xy = 0.8: Σ = 10⁻⁴ [[1, 0.8, 0], [0.8, 1, 0], [0, 0, 1]], built by
//! [`CirclePosterior::from_deviations`]. `examples/fig_5_11` runs both readings.
//!
//! **Invariant:** this module knows no robot and no perception: gripper parameters and the
//! posterior are arguments.

use crate::bayes::{Posterior, Weighted};
use crate::geom::{Dir3, Pt3, Vec3};
use crate::grasp::criteria::{self, Contact, CriteriaError, ObjectBox, Score, Success, SuccessModel, evaluate_pinch};
use nalgebra::{Matrix3, Point2, Vector2, Vector3};
use rayon::prelude::*;

/// x_o of section 5.5.1: a circle's centre and radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    pub center: Point2<f64>,
    pub radius_m: f64,
}

/// A parallel gripper seen from above: two fingertip discs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParallelGripper2d {
    /// The largest gap between the two fingertips' surfaces.
    pub max_opening_m: f64,
    /// ρ: the radius of a fingertip's cross-section (0 for point fingers).
    pub fingertip_radius_m: f64,
}

/// G ∈ R⁴ of section 5.5.2: the centres of the left and right fingertips. The fingers close
/// along the line from one to the other.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FingerPair {
    pub left: Point2<f64>,
    pub right: Point2<f64>,
}

impl FingerPair {
    /// From G = (x_left, y_left, x_right, y_right).
    pub fn from_coordinates(g: [f64; 4]) -> FingerPair {
        FingerPair { left: Point2::new(g[0], g[1]), right: Point2::new(g[2], g[3]) }
    }

    /// G = (x_left, y_left, x_right, y_right).
    pub fn coordinates(&self) -> [f64; 4] {
        [self.left.x, self.left.y, self.right.x, self.right.y]
    }

    /// Fingertips at `center` ∓ `half_span_m` along the direction `closing_rad` (the left one
    /// on the minus side).
    pub fn centred(center: Point2<f64>, closing_rad: f64, half_span_m: f64) -> FingerPair {
        let (s, c) = closing_rad.sin_cos();
        let along = Vector2::new(c, s) * half_span_m;
        FingerPair { left: center - along, right: center + along }
    }

    /// The point between the fingertips.
    pub fn midpoint(&self) -> Point2<f64> {
        nalgebra::center(&self.left, &self.right)
    }

    /// L: the distance between the fingertip centres.
    pub fn span_m(&self) -> f64 {
        (self.right - self.left).norm()
    }

    /// The gap between the fingertips' surfaces: L - 2ρ.
    pub fn opening_m(&self, gripper: &ParallelGripper2d) -> f64 {
        self.span_m() - 2.0 * gripper.fingertip_radius_m
    }

    /// The direction from the left fingertip to the right one (rad).
    pub fn closing_rad(&self) -> f64 {
        let d = self.right - self.left;
        d.y.atan2(d.x)
    }
}

/// The success model of a circle pinch: the gripper and the criteria of eq. 4.5-4.9.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleModel {
    pub gripper: ParallelGripper2d,
    pub criteria: SuccessModel,
    /// For a light roll that a push knocks over (section 5.5.3): a pinch whose first finger
    /// pushes it past its tipping point fails. `None` for an object that only slides.
    pub tipping: Option<Tipping>,
}

/// A light upright roll, `height_m` tall, pushed by a finger `push_height_m` over its foot,
/// standing on a table of Coulomb friction `friction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tipping {
    pub height_m: f64,
    pub push_height_m: f64,
    pub friction: f64,
}

impl Tipping {
    /// How far a push may carry a roll of radius `radius_m` before it falls. It slides
    /// (any distance) when mu h <= r: its foot gives way before the push's moment beats its
    /// weight. Otherwise it tilts about its far foot edge and falls once its centre of mass
    /// passes over that edge, at the tilt t = atan(r / (H/2)); the push point has then
    /// travelled 2r (1 - cos t) + h sin t.
    pub fn push_limit_m(&self, radius_m: f64) -> f64 {
        let h = self.push_height_m;
        if h * self.friction <= radius_m {
            return f64::INFINITY;
        }
        let tilt = (radius_m / (0.5 * self.height_m)).atan();
        2.0 * radius_m * (1.0 - tilt.cos()) + h * tilt.sin()
    }
}

impl CircleModel {
    /// Rejects unusable gripper or criteria parameters.
    pub fn check(&self) -> Result<(), CircleError> {
        let g = &self.gripper;
        if !(g.max_opening_m.is_finite() && g.max_opening_m > 0.0) {
            return Err(CircleError::BadGripper { name: "max_opening_m", value: g.max_opening_m });
        }
        if !(g.fingertip_radius_m.is_finite() && g.fingertip_radius_m >= 0.0) {
            return Err(CircleError::BadGripper { name: "fingertip_radius_m", value: g.fingertip_radius_m });
        }
        if let Some(t) = &self.tipping {
            for (name, value) in
                [("height_m", t.height_m), ("push_height_m", t.push_height_m), ("friction", t.friction)]
            {
                if !(value.is_finite() && value > 0.0) {
                    return Err(CircleError::BadTipping { name, value });
                }
            }
        }
        // The criteria's own checks, on a pinch that is valid whatever the parameters.
        let contact = |side: f64| Contact {
            point: Pt3::new(side, 0.0, 0.0),
            normal: Dir3::new_unchecked(Vec3::new(side, 0.0, 0.0)),
            inlier_fraction: 1.0,
            sigma_m: 0.0,
            closing: Dir3::new_unchecked(Vec3::new(-side, 0.0, 0.0)),
            distance_m: 0.0,
        };
        let object = ObjectBox { center: Pt3::origin(), largest_side_m: 2.0 };
        evaluate_pinch(&[contact(-1.0), contact(1.0)], &object, &self.criteria)?;
        Ok(())
    }
}

/// Invalid input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CircleError {
    #[error("gripper `{name}` is {value}, not a usable length")]
    BadGripper { name: &'static str, value: f64 },
    #[error("the roll's `{name}` is {value}, not a number greater than 0")]
    BadTipping { name: &'static str, value: f64 },
    #[error(transparent)]
    Criteria(#[from] CriteriaError),
    #[error("{what} holds {value}, not a finite number")]
    NotFinite { what: &'static str, value: f64 },
    #[error("the circle's radius is {0}, not a length greater than 0")]
    BadRadius(f64),
    #[error("the covariance is not symmetric: entry ({row}, {column}) is {value}, its mirror {mirror}")]
    NotSymmetric { row: usize, column: usize, value: f64, mirror: f64 },
    #[error("the covariance is not positive definite")]
    NotPositiveDefinite,
    #[error("the correlation is {0}, not a number in (-1, 1)")]
    BadCorrelation(f64),
    #[error("a standard deviation is {0}, not a length greater than 0")]
    BadDeviation(f64),
    #[error("{0} nodes per axis is outside 1..={max}", max = MAX_NODES_PER_AXIS)]
    BadNodeCount(usize),
    #[error("the first simplex's step is {0}, not a length greater than 0")]
    BadStep(f64),
    #[error("no integration node has a radius above 0: the posterior puts no mass on circles")]
    NoCircles,
}

/// Why a configuration cannot succeed for a circle: P(S|x_o, G) = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Infeasible {
    /// The gap between the fingertips is negative (they overlap) or wider than the gripper
    /// opens.
    Opening { opening_m: f64 },
    /// A fingertip starts inside the circle, by `depth_m`.
    FingerInside { finger: usize, depth_m: f64 },
    /// The closing line passes the circle by: its centre lies `center_offset_m` off the line,
    /// at least r + ρ.
    Misses { center_offset_m: f64 },
    /// The circle lies on the closing line but not between the fingertips.
    NotBetween,
    /// The first finger pushes a light roll `push_m`, past the `limit_m` that tips it over.
    KnocksOver { push_m: f64, limit_m: f64 },
    /// The criteria ruled the contacts out (not reached by the geometry above).
    Contact(criteria::Infeasible),
}

/// The contact geometry of a feasible pinch of a circle (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinchGeometry {
    /// The two contacts on the displaced circle, left then right, as the criteria take them
    /// (in the plane z = 0; no inlier fraction to speak of, and a certain surface).
    pub contacts: [Contact; 2],
    /// The displaced circle's bounding square for eq. 4.7.
    pub object: ObjectBox,
    /// δ: how far the first touching finger pushes the circle along the closing direction
    /// (left to right; negative when the right finger touches first).
    pub displacement_m: f64,
    /// e: the circle centre's signed offset from the closing line.
    pub center_offset_m: f64,
}

impl PinchGeometry {
    /// d_i of eq. 4.6: how far each fingertip travels before it touches, left then right.
    pub fn travel_m(&self) -> [f64; 2] {
        self.contacts.map(|c| c.distance_m)
    }
}

/// Where the fingers of `fingers` meet `circle` as they close (see the module doc), or why
/// they do not make a pinch. Inputs are taken as valid; [`conditional_success`] checks them.
pub fn pinch_geometry(
    gripper: &ParallelGripper2d,
    circle: &Circle,
    fingers: &FingerPair,
) -> Result<PinchGeometry, Infeasible> {
    let rho = gripper.fingertip_radius_m;
    let (r, c) = (circle.radius_m, circle.center);
    let big_r = r + rho;
    let span = fingers.span_m();
    let opening = span - 2.0 * rho;
    if !(0.0..=gripper.max_opening_m).contains(&opening) || span <= 1e-12 {
        return Err(Infeasible::Opening { opening_m: opening });
    }
    for (finger, tip) in [fingers.left, fingers.right].iter().enumerate() {
        let gap = (tip - c).norm() - big_r;
        if gap < 0.0 {
            return Err(Infeasible::FingerInside { finger, depth_m: -gap });
        }
    }
    let u = (fingers.right - fingers.left) / span;
    let v = Vector2::new(-u.y, u.x);
    let to_center = c - fingers.left;
    let (s0, e) = (to_center.dot(&u), to_center.dot(&v));
    if e.abs() >= big_r {
        return Err(Infeasible::Misses { center_offset_m: e });
    }
    let w = (big_r * big_r - e * e).sqrt();
    let (d_left, d_right) = (s0 - w, span - s0 - w);
    if d_left < 0.0 || d_right < 0.0 {
        return Err(Infeasible::NotBetween);
    }
    let displacement = 0.5 * (d_right - d_left);
    let moved = c + u * displacement;
    let lift = |p: Vector2<f64>| Vec3::new(p.x, p.y, 0.0);
    let contact = |outward: Vector2<f64>, closing: Vector2<f64>, distance_m: f64| Contact {
        point: Pt3::from(lift(moved.coords + outward * (r / big_r))),
        normal: Dir3::new_normalize(lift(outward)),
        inlier_fraction: 1.0,
        sigma_m: 0.0,
        closing: Dir3::new_normalize(lift(closing)),
        distance_m,
    };
    let contacts = [contact(-u * w - v * e, u, d_left), contact(u * w - v * e, -u, d_right)];
    let object = ObjectBox { center: Pt3::new(moved.x, moved.y, 0.0), largest_side_m: 2.0 * r };
    Ok(PinchGeometry { contacts, object, displacement_m: displacement, center_offset_m: e })
}

/// P(S|x_o, G) of a circle pinch.
// Returned by value and never stored in bulk (the integral keeps only the probability), so
// the feasible variant's size costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CircleSuccess {
    /// The fingers pinch the circle: the criteria (eq. 4.5-4.9) on its contacts.
    Feasible {
        score: Score,
        geometry: PinchGeometry,
    },
    Infeasible(Infeasible),
}

impl CircleSuccess {
    /// P(S|x_o, G), in [0, 1].
    pub fn probability(&self) -> f64 {
        match self {
            CircleSuccess::Feasible { score, .. } => score.probability,
            CircleSuccess::Infeasible(_) => 0.0,
        }
    }
}

/// P(S|x_o, G) by eq. 4.9 on the contacts of [`pinch_geometry`].
pub fn conditional_success(
    model: &CircleModel,
    circle: &Circle,
    fingers: &FingerPair,
) -> Result<CircleSuccess, CircleError> {
    model.check()?;
    check_finite("the finger coordinates", &fingers.coordinates())?;
    check_finite("the circle", &[circle.center.x, circle.center.y, circle.radius_m])?;
    if circle.radius_m <= 0.0 {
        return Err(CircleError::BadRadius(circle.radius_m));
    }
    Ok(score(model, circle, fingers)?)
}

/// The conditional model on checked input.
fn score(model: &CircleModel, circle: &Circle, fingers: &FingerPair) -> Result<CircleSuccess, CriteriaError> {
    let geometry = match pinch_geometry(&model.gripper, circle, fingers) {
        Ok(g) => g,
        Err(why) => return Ok(CircleSuccess::Infeasible(why)),
    };
    if let Some(tipping) = &model.tipping {
        let (push_m, limit_m) = (geometry.displacement_m.abs(), tipping.push_limit_m(circle.radius_m));
        if push_m > limit_m {
            return Ok(CircleSuccess::Infeasible(Infeasible::KnocksOver { push_m, limit_m }));
        }
    }
    Ok(match evaluate_pinch(&geometry.contacts, &geometry.object, &model.criteria)? {
        Success::Feasible(score) => CircleSuccess::Feasible { score, geometry },
        Success::Infeasible(why) => CircleSuccess::Infeasible(Infeasible::Contact(why)),
    })
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), CircleError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(CircleError::NotFinite { what, value }),
        None => Ok(()),
    }
}

/// p(x_o|Z) = N(μ, Σ) over x_o = (x_c, y_c, r_c), the EKF's posterior (section 5.5.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CirclePosterior {
    mean: Vector3<f64>,
    covariance: Matrix3<f64>,
    inverse: Matrix3<f64>,
    /// (2π)^{-3/2} det(Σ)^{-1/2}.
    normalizer: f64,
}

impl CirclePosterior {
    /// N(μ, Σ) with μ = (x_c, y_c, r_c) and Σ in the same order. Σ must be finite, symmetric
    /// and positive definite; the mean's radius may be any finite number (only the mass at
    /// r > 0 is used, see the module doc).
    pub fn new(mean: [f64; 3], covariance: Matrix3<f64>) -> Result<CirclePosterior, CircleError> {
        check_finite("the mean", &mean)?;
        check_finite("the covariance", covariance.as_slice())?;
        for row in 0..3 {
            for column in row + 1..3 {
                let (value, mirror) = (covariance[(row, column)], covariance[(column, row)]);
                let scale = value.abs().max(mirror.abs()).max(f64::MIN_POSITIVE);
                if (value - mirror).abs() > 1e-12 * scale {
                    return Err(CircleError::NotSymmetric { row, column, value, mirror });
                }
            }
        }
        let cholesky = covariance.cholesky().ok_or(CircleError::NotPositiveDefinite)?;
        let diagonal = cholesky.l_dirty().diagonal();
        if !diagonal.iter().all(|d| d.is_finite() && *d > 0.0) {
            return Err(CircleError::NotPositiveDefinite);
        }
        let inverse = cholesky.inverse();
        let sqrt_det: f64 = diagonal.iter().product();
        let normalizer = 1.0 / ((2.0 * std::f64::consts::PI).powf(1.5) * sqrt_det);
        if !(inverse.iter().all(|v| v.is_finite()) && normalizer.is_finite()) {
            return Err(CircleError::NotPositiveDefinite);
        }
        Ok(CirclePosterior { mean: Vector3::from(mean), covariance, inverse, normalizer })
    }

    /// N(μ, Σ) from standard deviations (σ_x, σ_y, σ_r) and the x-y correlation ρ_xy, the
    /// radius uncorrelated with the position: Σ_xy = ρ_xy σ_x σ_y.
    pub fn from_deviations(
        mean: [f64; 3],
        std_m: [f64; 3],
        correlation_xy: f64,
    ) -> Result<CirclePosterior, CircleError> {
        check_finite("the standard deviations", &std_m)?;
        if let Some(&s) = std_m.iter().find(|s| **s <= 0.0) {
            return Err(CircleError::BadDeviation(s));
        }
        if !(correlation_xy > -1.0 && correlation_xy < 1.0) {
            return Err(CircleError::BadCorrelation(correlation_xy));
        }
        let [sx, sy, sr] = std_m;
        let xy = correlation_xy * sx * sy;
        CirclePosterior::new(mean, Matrix3::new(sx * sx, xy, 0.0, xy, sy * sy, 0.0, 0.0, 0.0, sr * sr))
    }

    /// The mean as a circle (its radius may be ≤ 0).
    pub fn mean(&self) -> Circle {
        Circle { center: Point2::new(self.mean.x, self.mean.y), radius_m: self.mean.z }
    }

    pub fn covariance(&self) -> Matrix3<f64> {
        self.covariance
    }

    /// The marginal standard deviations √Σ_ii.
    pub fn std_m(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.covariance[(i, i)].sqrt())
    }

    /// The density at x_o = (x_c, y_c, r_c).
    pub fn density(&self, x: [f64; 3]) -> f64 {
        let d = Vector3::from(x) - self.mean;
        self.normalizer * (-0.5 * d.dot(&(self.inverse * d))).exp()
    }
}

/// The finest grid [`IntegrationGrid::new`] builds: 256³ nodes, some 700 MB.
pub const MAX_NODES_PER_AXIS: usize = 256;

/// The midpoint-rule nodes of eq. 5.15 over μ ± 3σ (see the module doc): circles with r > 0,
/// weighted by density times cell volume.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegrationGrid {
    nodes: Weighted<Circle>,
    /// The Gaussian mass in the box (by the same quadrature, nodes with r ≤ 0 included).
    pub box_mass: f64,
    /// The part of `box_mass` at r > 0, the normalizer of the kept nodes.
    pub circle_mass: f64,
}

impl IntegrationGrid {
    /// `nodes_per_axis`³ cells over μ_i ± 3σ_i, the radius axis cut at r = 0: the cells
    /// cover the part of the box with r > 0, and the part with r ≤ 0 is integrated on a grid
    /// of its own only for its mass.
    pub fn new(posterior: &CirclePosterior, nodes_per_axis: usize) -> Result<IntegrationGrid, CircleError> {
        let n = nodes_per_axis;
        if !(1..=MAX_NODES_PER_AXIS).contains(&n) {
            return Err(CircleError::BadNodeCount(n));
        }
        let std = posterior.std_m();
        let range = |axis: usize| (posterior.mean[axis] - 3.0 * std[axis], posterior.mean[axis] + 3.0 * std[axis]);
        let (x, y, (r_lo, r_hi)) = (range(0), range(1), range(2));
        if r_hi <= 0.0 {
            return Err(CircleError::NoCircles);
        }
        let circles = midpoint_cells(posterior, [x, y, (r_lo.max(0.0), r_hi)], n);
        let circle_mass: f64 = circles.iter().map(|(_, m)| m).sum();
        let no_circles: f64 = if r_lo < 0.0 {
            midpoint_cells(posterior, [x, y, (r_lo, 0.0)], n).iter().map(|(_, m)| m).sum()
        } else {
            0.0
        };
        let samples: Vec<(Circle, f64)> = circles
            .into_iter()
            .filter(|(_, mass)| *mass > 0.0)
            .map(|(x, mass)| (Circle { center: Point2::new(x[0], x[1]), radius_m: x[2] }, mass))
            .collect();
        if samples.is_empty() || circle_mass.is_nan() || circle_mass <= 0.0 {
            return Err(CircleError::NoCircles);
        }
        Ok(IntegrationGrid { nodes: Weighted { samples }, box_mass: circle_mass + no_circles, circle_mass })
    }

    /// The fraction of the box's mass on circles (r > 0).
    pub fn physical_fraction(&self) -> f64 {
        self.circle_mass / self.box_mass
    }

    /// How many nodes are integrated.
    pub fn len(&self) -> usize {
        self.nodes.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.samples.is_empty()
    }
}

/// The midpoints of `n`³ equal cells of the box `ranges` and their mass (density times cell
/// volume).
fn midpoint_cells(posterior: &CirclePosterior, ranges: [(f64, f64); 3], n: usize) -> Vec<([f64; 3], f64)> {
    let cell = ranges.map(|(lo, hi)| (hi - lo) / n as f64);
    let volume: f64 = cell.iter().product();
    let at = |axis: usize, k: usize| ranges[axis].0 + (k as f64 + 0.5) * cell[axis];
    let mut out = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let x = [at(0, i), at(1, j), at(2, k)];
                out.push((x, posterior.density(x) * volume));
            }
        }
    }
    out
}

impl Posterior<Circle> for IntegrationGrid {
    /// E[f(x_o)] under the posterior truncated to the box and to r > 0.
    fn expect(&self, f: &mut dyn FnMut(&Circle) -> f64) -> f64 {
        self.nodes.expect(f)
    }
}

/// P(S|G, Z) of eq. 5.15: P(S|x_o, G) integrated over the grid's posterior.
pub fn marginal_success(model: &CircleModel, grid: &IntegrationGrid, fingers: &FingerPair) -> Result<f64, CircleError> {
    model.check()?;
    check_finite("the finger coordinates", &fingers.coordinates())?;
    Ok(marginal_checked(model, grid, fingers))
}

/// Eq. 5.15 on a checked model, as eq. 2.18 reads it (`bayes::expected_force_closure`).
fn marginal_checked(model: &CircleModel, grid: &IntegrationGrid, fingers: &FingerPair) -> f64 {
    crate::bayes::expected_force_closure(grid, |circle, fingers| success_probability(model, circle, fingers), fingers)
}

/// P(S|x_o, G) as a plain probability, on a model that passed [`CircleModel::check`] (0
/// where the pinch is infeasible; the criteria cannot fail on the geometry's contacts, and
/// would count as failure if they did). For objectives that build on it, like eq. 2.23's
/// factors in `bayes::temporal_factor`.
pub fn success_probability(model: &CircleModel, circle: &Circle, fingers: &FingerPair) -> f64 {
    score(model, circle, fingers).map_or(0.0, |s| s.probability())
}

/// When [`nelder_mead`] stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NelderMeadOptions {
    pub max_evaluations: usize,
    /// Stop once every vertex lies within this distance of the best, per coordinate ...
    pub x_tolerance: f64,
    /// ... and the values at the vertices differ by less than this.
    pub f_tolerance: f64,
}

impl Default for NelderMeadOptions {
    /// Tenth-of-a-millimetre vertices and 1e-6 in probability, at most 400 evaluations.
    fn default() -> Self {
        NelderMeadOptions { max_evaluations: 400, x_tolerance: 1e-4, f_tolerance: 1e-6 }
    }
}

/// The lowest point a minimizer found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Minimum<const N: usize> {
    pub x: [f64; N],
    pub value: f64,
    pub evaluations: usize,
}

/// Minimizes `f` by the Nelder-Mead simplex method (reflection 1, expansion 2, contraction
/// 1/2, shrink 1/2), from the simplex of `start` and `start` moved by `step` along each axis.
/// NaN counts as +∞. The result is never worse than `start`.
pub fn nelder_mead<const N: usize>(
    mut f: impl FnMut(&[f64; N]) -> f64,
    start: [f64; N],
    step: [f64; N],
    options: &NelderMeadOptions,
) -> Minimum<N> {
    let mut evaluations = 0;
    let mut eval = |x: &[f64; N], evaluations: &mut usize| {
        *evaluations += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let mut simplex: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
    let first = eval(&start, &mut evaluations);
    simplex.push((start, first));
    for (axis, &h) in step.iter().enumerate() {
        let mut x = start;
        x[axis] += h;
        let value = eval(&x, &mut evaluations);
        simplex.push((x, value));
    }
    let combine =
        |a: &[f64; N], b: &[f64; N], t: f64| -> [f64; N] { std::array::from_fn(|i| a[i] + t * (b[i] - a[i])) };
    loop {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (best, worst) = (simplex[0], simplex[N]);
        let spread =
            simplex.iter().flat_map(|(x, _)| x.iter().zip(&best.0).map(|(a, b)| (a - b).abs())).fold(0.0, f64::max);
        let converged = spread <= options.x_tolerance && (worst.1 - best.1).abs() <= options.f_tolerance;
        if converged || evaluations >= options.max_evaluations {
            return Minimum { x: best.0, value: best.1, evaluations };
        }
        let centroid: [f64; N] =
            std::array::from_fn(|i| simplex[..N].iter().map(|(x, _)| x[i]).sum::<f64>() / N as f64);
        // x_r = c + (c - x_worst).
        let reflected = combine(&centroid, &worst.0, -1.0);
        let fr = eval(&reflected, &mut evaluations);
        if fr < best.1 {
            let expanded = combine(&centroid, &worst.0, -2.0);
            let fe = eval(&expanded, &mut evaluations);
            simplex[N] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
            continue;
        }
        if fr < simplex[N - 1].1 {
            simplex[N] = (reflected, fr);
            continue;
        }
        // Contract towards the better of the worst and its reflection.
        let (toward, f_toward) = if fr < worst.1 { (reflected, fr) } else { (worst.0, worst.1) };
        let contracted = combine(&centroid, &toward, 0.5);
        let fc = eval(&contracted, &mut evaluations);
        if fc < f_toward {
            simplex[N] = (contracted, fc);
            continue;
        }
        for vertex in simplex.iter_mut().skip(1) {
            let x = combine(&best.0, &vertex.0, 0.5);
            *vertex = (x, eval(&x, &mut evaluations));
        }
    }
}

/// How [`synthesize`] searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthesisOptions {
    /// Midpoint nodes per axis of eq. 5.15's box.
    pub nodes_per_axis: usize,
    /// Closing directions of the seeds, spread evenly over a half turn.
    pub seed_directions: usize,
    /// The first simplex's edge along each finger coordinate.
    pub initial_step_m: f64,
    pub nelder_mead: NelderMeadOptions,
}

impl Default for SynthesisOptions {
    fn default() -> Self {
        SynthesisOptions {
            nodes_per_axis: 16,
            seed_directions: 4,
            initial_step_m: 0.005,
            nelder_mead: NelderMeadOptions::default(),
        }
    }
}

/// One start of the search and where Nelder-Mead took it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    pub initial: FingerPair,
    /// P(S|G, Z) at `initial`.
    pub initial_probability: f64,
    pub optimized: FingerPair,
    /// P(S|G, Z) at `optimized`, at least `initial_probability`.
    pub probability: f64,
    pub evaluations: usize,
}

/// The best pre-touch configuration found (eq. 4.2) and every start.
#[derive(Clone, Debug, PartialEq)]
pub struct CircleSynthesis {
    pub best: FingerPair,
    /// P(S|G, Z) at `best`.
    pub probability: f64,
    pub starts: Vec<Start>,
    pub grid: IntegrationGrid,
}

/// The seeds of the search: for each of `directions` closing directions over a half turn
/// (a pinch is the same pinch turned half round), fingertips centred on the mean circle, once
/// snug (the pre-touch offset h from the mean circle on both sides, the opening permitting)
/// and once wide open.
pub fn initial_configurations(model: &CircleModel, posterior: &CirclePosterior, directions: usize) -> Vec<FingerPair> {
    let mean = posterior.mean();
    let rho = model.gripper.fingertip_radius_m;
    let wide = 0.5 * model.gripper.max_opening_m + rho;
    let snug = (mean.radius_m.max(0.0) + rho + model.criteria.offset_m).min(wide);
    (0..directions)
        .flat_map(|k| {
            let angle = std::f64::consts::PI * k as f64 / directions as f64;
            [snug, wide].map(|half| FingerPair::centred(mean.center, angle, half))
        })
        .collect()
}

/// Eq. 4.2 for a circle: the G that maximizes eq. 5.15, by Nelder-Mead from each of
/// [`initial_configurations`] (in parallel), the best of them.
pub fn synthesize(
    model: &CircleModel,
    posterior: &CirclePosterior,
    options: &SynthesisOptions,
) -> Result<CircleSynthesis, CircleError> {
    model.check()?;
    if !(options.initial_step_m.is_finite() && options.initial_step_m > 0.0) {
        return Err(CircleError::BadStep(options.initial_step_m));
    }
    let grid = IntegrationGrid::new(posterior, options.nodes_per_axis)?;
    let seeds = initial_configurations(model, posterior, options.seed_directions.max(1));
    let starts: Vec<Start> = seeds
        .par_iter()
        .map(|initial| {
            let objective = |g: &[f64; 4]| -marginal_checked(model, &grid, &FingerPair::from_coordinates(*g));
            let found =
                nelder_mead(objective, initial.coordinates(), [options.initial_step_m; 4], &options.nelder_mead);
            let initial_probability = marginal_checked(model, &grid, initial);
            Start {
                initial: *initial,
                initial_probability,
                optimized: FingerPair::from_coordinates(found.x),
                probability: -found.value,
                evaluations: found.evaluations,
            }
        })
        .collect();
    let best = starts.iter().fold(&starts[0], |best, s| if s.probability > best.probability { s } else { best });
    Ok(CircleSynthesis { best: best.optimized, probability: best.probability, starts, grid })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const GRIPPER: ParallelGripper2d = ParallelGripper2d { max_opening_m: 0.1, fingertip_radius_m: 0.004 };

    fn model() -> CircleModel {
        CircleModel { gripper: GRIPPER, criteria: SuccessModel::default(), tipping: None }
    }

    fn feasible(s: CircleSuccess) -> (Score, PinchGeometry) {
        match s {
            CircleSuccess::Feasible { score, geometry } => (score, geometry),
            other => panic!("expected a feasible pinch, got {other:?}"),
        }
    }

    /// The closed forms of the module doc, on random configurations in random frames.
    #[test]
    fn criteria_follow_the_closed_forms_of_the_circle() {
        let model = model();
        let (h, sigma_h, half_angle) =
            (model.criteria.offset_m, model.criteria.offset_shaping_m, model.criteria.friction_half_angle_rad);
        let [w1, w2, w3, w4] = model.criteria.weights.get();
        let mut rng = StdRng::seed_from_u64(21);
        let mut checked = 0;
        while checked < 300 {
            let circle = Circle {
                center: Point2::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)),
                radius_m: rng.random_range(0.005..0.03),
            };
            let angle = rng.random_range(-4.0..4.0);
            let (s, c) = f64::sin_cos(angle);
            let (u, v) = (Vector2::new(c, s), Vector2::new(-s, c));
            let big_r = circle.radius_m + GRIPPER.fingertip_radius_m;
            let e = rng.random_range(-0.99..0.99) * big_r;
            let w = (big_r * big_r - e * e).sqrt();
            let (d_left, d_right) = (rng.random_range(0.0..0.03), rng.random_range(0.0..0.03));
            // The centre sits e off the closing line; each finger d_i short of its touch.
            let foot = circle.center - v * e;
            let fingers = FingerPair { left: foot - u * (w + d_left), right: foot + u * (w + d_right) };
            let Ok(result) = conditional_success(&model, &circle, &fingers) else { panic!("valid input") };
            if fingers.opening_m(&GRIPPER) > GRIPPER.max_opening_m {
                assert!(matches!(result, CircleSuccess::Infeasible(Infeasible::Opening { .. })));
                continue;
            }
            let (score, geometry) = feasible(result);
            assert!(
                (geometry.travel_m()[0] - d_left).abs() < 1e-12 && (geometry.travel_m()[1] - d_right).abs() < 1e-12
            );
            let delta = 0.5 * (d_right - d_left);
            assert!((geometry.displacement_m - delta).abs() < 1e-12);
            assert!((geometry.center_offset_m - e).abs() < 1e-12);
            let beta = (e.abs() / big_r).asin();
            let p1 = if beta < half_angle { (1.0 - beta / half_angle).powi(2) } else { 0.0 };
            assert!((score.contact_angle - p1).abs() < 1e-9, "{} vs {p1}", score.contact_angle);
            let mean = 0.5 * (d_left + d_right);
            let p2 = (-2.0 * (mean - h).powi(2) / (sigma_h * sigma_h)).exp()
                * (-2.0 * delta * delta / (sigma_h * sigma_h)).exp();
            assert!((score.finger_placement - p2).abs() < 1e-12);
            assert!((score.center_of_gravity - (1.0 - e.abs() / big_r)).abs() < 1e-9);
            assert_eq!(score.surface_uncertainty, Some(1.0));
            let p = w1 * p1 + w2 * p2 + w3 * (1.0 - e.abs() / big_r) + w4;
            assert!((score.probability - p).abs() < 1e-9);
            // The contacts lie on the displaced circle, under the fingertips at the touch.
            for (contact, tip, sign) in
                [(geometry.contacts[0], fingers.left, 1.0), (geometry.contacts[1], fingers.right, -1.0)]
            {
                let moved = circle.center + u * delta;
                let on = Vector2::new(contact.point.x, contact.point.y) - moved.coords;
                assert!((on.norm() - circle.radius_m).abs() < 1e-12);
                let touching = tip + u * (sign * mean);
                assert!(((touching - moved).norm() - big_r).abs() < 1e-12);
            }
            checked += 1;
        }
    }

    #[test]
    fn a_centred_pinch_at_the_offset_is_certain_and_misses_are_infeasible() {
        let model = model();
        let circle = Circle { center: Point2::new(0.3, -0.2), radius_m: 0.02 };
        let half = circle.radius_m + GRIPPER.fingertip_radius_m + model.criteria.offset_m;
        let fingers = FingerPair::centred(circle.center, 0.7, half);
        let (score, geometry) = feasible(conditional_success(&model, &circle, &fingers).unwrap());
        assert!((score.probability - 1.0).abs() < 1e-12, "{score:?}");
        assert!(geometry.displacement_m.abs() < 1e-12);
        // Swapping the fingers is the same pinch.
        let swapped = FingerPair { left: fingers.right, right: fingers.left };
        let p = conditional_success(&model, &circle, &swapped).unwrap().probability();
        assert!((p - 1.0).abs() < 1e-12);
        // Slid sideways off the circle: the closing line misses it.
        let side = Vector2::new(-(0.7f64).sin(), 0.7f64.cos()) * 0.025;
        let off = FingerPair { left: fingers.left + side, right: fingers.right + side };
        assert!(matches!(
            conditional_success(&model, &circle, &off).unwrap(),
            CircleSuccess::Infeasible(Infeasible::Misses { .. })
        ));
        // Both fingers on one side of the circle.
        let beyond = FingerPair::centred(circle.center + Vector2::new(0.3f64.cos(), 0.3f64.sin()) * 0.1, 0.3, 0.02);
        assert_eq!(
            conditional_success(&model, &circle, &beyond).unwrap(),
            CircleSuccess::Infeasible(Infeasible::NotBetween)
        );
        // Wider than the gripper opens.
        let wide = FingerPair::centred(circle.center, 0.0, 0.06);
        assert!(matches!(
            conditional_success(&model, &circle, &wide).unwrap(),
            CircleSuccess::Infeasible(Infeasible::Opening { .. })
        ));
    }

    #[test]
    fn the_grid_integrates_the_gaussian() {
        let posterior = CirclePosterior::from_deviations([0.1, -0.2, 0.5], [0.01, 0.02, 0.03], 0.6).unwrap();
        let grid = IntegrationGrid::new(&posterior, 24).unwrap();
        // Far from r = 0 every node is a circle; the box holds about 0.9973³ less correlation.
        assert_eq!(grid.len(), 24 * 24 * 24);
        assert!((grid.physical_fraction() - 1.0).abs() < 1e-15);
        assert!((0.97..0.995).contains(&grid.box_mass), "{}", grid.box_mass);
        let mean_x = grid.expect(&mut |c| c.center.x);
        let mean_r = grid.expect(&mut |c| c.radius_m);
        assert!((mean_x - 0.1).abs() < 1e-12 && (mean_r - 0.5).abs() < 1e-12, "symmetric box: {mean_x}, {mean_r}");
        let cov_xy = grid.expect(&mut |c| (c.center.x - 0.1) * (c.center.y + 0.2));
        assert!((cov_xy / (0.01 * 0.02) - 0.6).abs() < 0.05, "{cov_xy}");
        // Half the mass at r <= 0 when the mean radius is 0.
        let half = CirclePosterior::from_deviations([0.0, 0.0, 0.0], [0.01; 3], 0.0).unwrap();
        let grid = IntegrationGrid::new(&half, 10).unwrap();
        assert!((grid.physical_fraction() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn nelder_mead_finds_the_minimum_of_rosenbrock() {
        let rosenbrock = |x: &[f64; 2]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let options = NelderMeadOptions { max_evaluations: 2000, x_tolerance: 1e-8, f_tolerance: 1e-14 };
        let found = nelder_mead(rosenbrock, [-1.2, 1.0], [0.1, 0.1], &options);
        assert!((found.x[0] - 1.0).abs() < 1e-4 && (found.x[1] - 1.0).abs() < 1e-4, "{found:?}");
        assert!(found.evaluations <= 2000);
        // NaN is never taken for a better value.
        let holes = |x: &[f64; 2]| if x[0] > 0.5 { f64::NAN } else { (x[0] - 2.0).powi(2) + x[1] * x[1] };
        let found = nelder_mead(holes, [0.0, 0.3], [0.1, 0.1], &options);
        assert!(found.value.is_finite() && found.x[0] <= 0.5 && found.value <= holes(&[0.0, 0.3]));
    }
}
