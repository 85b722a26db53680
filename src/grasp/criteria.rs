//! The conditional grasp success model P(S|x, g_n) of a pinch, thesis section 4.4.3: four
//! criteria (eq. 4.5-4.8) and their weighted sum (eq. 4.9), on the contact patches that a
//! surface query finds for the two fingertips of a pre-touch configuration g_n (section
//! 4.6.2, fig. 4.7 and 4.10).
//!
//! Each fingertip carries a grid of simulated proximity sensors; their rays hit the object's
//! surface in a patch, a RANSAC plane fit of the hits gives the desired contact point and
//! normal, and the p-SDF gives the surface's uncertainty there. A [`Contact`] holds what that
//! query yields for one finger, so that any surface representation can fill it; this module
//! knows no perception code. Every value is in one frame (usually the object's), lengths in
//! metres, angles in radians.
//!
//! Readings of the thesis (where it is vague or does not hold as printed):
//! - Feasibility (section 4.6.2): a patch with under 80% plane inliers is not a contact region
//!   at all, and a fingertip behind the surface (d_i < 0) collides with the object, which
//!   section 4.4.3's first condition (and the 1-D example of 4.4.2) rules out. Either makes
//!   P(S|x, g_n) = 0 ([`Success::Infeasible`]) before any criterion is scored; above the
//!   threshold the inlier fraction does not change the score.
//! - Eq. 4.5 compares |β| with θ/2, so θ is the friction cone's full apex angle and θ/2 its
//!   half-angle, atan μ: the cutoff is then exactly the cone's boundary. The model takes the
//!   half-angle ([`SuccessModel::friction_half_angle_rad`]), and 1 - |β|/(0.5 θ) is
//!   1 - β/half-angle. The condition is printed once outside the product; it is read per
//!   finger, as a factor max(0, 1 - β_i/(θ/2)), so one finger outside its cone zeroes P1. The
//!   same goes for the condition of eq. 4.8.
//! - Eq. 4.6 as printed, exp(-Σ (d_i - h)/σ_h²), is not a probability (above 1 for d_i < h),
//!   has units of 1/m in the exponent, and h only scales it by a constant. With h "the desired
//!   offset" and σ_h² a Gaussian's shaping factor the sound reading is the squared deviation,
//!   exp(-Σ (d_i - h)²/σ_h²): 1 at the desired offset, decreasing as a finger stands off
//!   further (the thesis's "the closer the better", for d_i ≥ h) and also as it comes closer
//!   than the pre-touch offset.
//! - Eq. 4.8 calls ⟨σ(c_i)⟩ an "average variance", but eq. 4.10 writes the p-SDF's belief as
//!   N(μ, σ²): σ is taken as the standard deviation (m), averaged over the patch by whoever
//!   fills [`Contact::sigma_m`], and σ_max is in metres too.
//! - Eq. 4.7's "line connecting two contact points" is the infinite line through them; if
//!   they coincide, d_cg is the distance to that point.
//! - Eq. 4.9 requires Σ w_i = 1: [`Weights::normalized`] divides by the sum (and rejects
//!   negative, non-finite or all-zero weights), so that an ablation can switch a criterion off
//!   by its weight alone, as fig. 4.19 does. With w4 = 0 the uncertainty criterion is not
//!   evaluated and σ is not read, so a representation without uncertainty can pass anything.

use crate::geom::{Dir3, Pt3, angle_between};
use std::f64::consts::PI;

/// The thesis's feasibility threshold on a patch's plane inliers (section 4.6.2).
pub const MIN_INLIER_FRACTION: f64 = 0.8;

/// What a surface query gives for one fingertip of a pre-touch configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The desired contact point: where the fingertip's patch plane is hit (m).
    pub point: Pt3,
    /// c_i of eq. 4.5: the normal of the patch's plane fit, pointing out of the object
    /// (towards the finger; orient a plane fit's normal so).
    pub normal: Dir3,
    /// Fraction of the patch's proximity-sensor hits that are inliers of the plane fit, in
    /// [0, 1] (25 rays per fingertip in fig. 4.10).
    pub inlier_fraction: f64,
    /// ⟨σ(c_i)⟩ of eq. 4.8: the p-SDF's standard deviation, averaged over the patch (m).
    pub sigma_m: f64,
    /// n_i of eq. 4.5: the fingertip's normal, the direction the finger closes in (pointing
    /// from the fingertip towards the object).
    pub closing: Dir3,
    /// d_i of eq. 4.6: distance from the fingertip to the contact patch along `closing` (m);
    /// negative when the fingertip is behind the surface.
    pub distance_m: f64,
}

/// The bounding box fitted to the reconstructed object, standing in for its unknown mass
/// distribution (eq. 4.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectBox {
    /// The box's center: the estimate of the center of gravity.
    pub center: Pt3,
    /// l_bb: the box's largest side (m).
    pub largest_side_m: f64,
}

/// The weights w1..w4 of eq. 4.9, not negative and summing to one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights([f64; 4]);

impl Weights {
    /// Weights proportional to `raw` (w1 contact angle, w2 finger placement, w3 center of
    /// gravity, w4 surface uncertainty), divided by their sum so that Σ w_i = 1 (eq. 4.9).
    pub fn normalized(raw: [f64; 4]) -> Result<Weights, CriteriaError> {
        if let Some(index) = raw.iter().position(|w| !w.is_finite() || *w < 0.0) {
            return Err(CriteriaError::BadWeight { index: index + 1, value: raw[index] });
        }
        let sum: f64 = raw.iter().sum();
        if sum <= 0.0 {
            return Err(CriteriaError::ZeroWeights);
        }
        Ok(Weights(raw.map(|w| w / sum)))
    }

    /// [w1, w2, w3, w4].
    pub fn get(&self) -> [f64; 4] {
        self.0
    }
}

impl Default for Weights {
    /// The thesis's trade-off, tuned on the bunny (section 4.8): w1 = 0.6, w2 = 0.1,
    /// w3 = 0.2, w4 = 0.1.
    fn default() -> Self {
        Weights([0.6, 0.1, 0.2, 0.1])
    }
}

/// The parameters of eq. 4.5-4.9.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuccessModel {
    pub weights: Weights,
    /// θ/2 of eq. 4.5: the friction cone's half-angle, atan μ (rad).
    pub friction_half_angle_rad: f64,
    /// h of eq. 4.6: the desired fingertip-to-surface offset of a pre-touch configuration (m).
    pub offset_m: f64,
    /// σ_h of eq. 4.6: how fast P2 falls as a finger leaves the offset (m).
    pub offset_shaping_m: f64,
    /// σ_max of eq. 4.8: the largest surface uncertainty a contact may have (m).
    pub sigma_max_m: f64,
    /// Patches with a smaller inlier fraction are infeasible (section 4.6.2).
    pub min_inlier_fraction: f64,
}

impl Default for SuccessModel {
    /// The thesis's weights and inlier threshold. It gives no values for θ, h, σ_h and σ_max;
    /// these are ours: μ = 0.5 (θ/2 = atan 0.5, about 27°), a 1 cm pre-touch offset with a
    /// 1 cm shaping factor, and σ_max = 1 cm, the built-in head camera's single-frame noise.
    fn default() -> Self {
        SuccessModel {
            weights: Weights::default(),
            friction_half_angle_rad: 0.5f64.atan(),
            offset_m: 0.01,
            offset_shaping_m: 0.01,
            sigma_max_m: 0.01,
            min_inlier_fraction: MIN_INLIER_FRACTION,
        }
    }
}

/// Invalid input: a parameter, contact or box value that is not a usable number.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CriteriaError {
    #[error("weight w{index} is {value}, not a finite number at least 0")]
    BadWeight { index: usize, value: f64 },
    #[error("the weights are all zero")]
    ZeroWeights,
    #[error("`{name}` is {value}, not a finite number greater than 0")]
    BadParameter { name: &'static str, value: f64 },
    #[error("`min_inlier_fraction` is {0}, not a number in [0, 1]")]
    BadInlierThreshold(f64),
    #[error("the contact of finger {finger} has `{field}` {value}, {expected}")]
    BadContact { finger: usize, field: &'static str, value: f64, expected: &'static str },
    #[error("the object box has `{field}` {value}, {expected}")]
    BadObject { field: &'static str, value: f64, expected: &'static str },
}

/// P(S|x, g_n) of a pre-touch configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Success {
    /// Both patches are contact regions: the criteria and their weighted sum.
    Feasible(Score),
    /// A patch rules the configuration out: P(S|x, g_n) = 0.
    Infeasible(Infeasible),
}

impl Success {
    /// P(S|x, g_n), in [0, 1].
    pub fn probability(&self) -> f64 {
        match self {
            Success::Feasible(score) => score.probability,
            Success::Infeasible(_) => 0.0,
        }
    }
}

/// Why a pre-touch configuration cannot succeed; `finger` indexes the contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Infeasible {
    /// Too few of the patch's hits lie on one plane: the surface is not smooth there.
    RoughPatch { finger: usize, inlier_fraction: f64 },
    /// The fingertip is behind the surface, inside the object.
    Penetrating { finger: usize, distance_m: f64 },
}

/// The four criteria of a feasible pinch, each in [0, 1], and eq. 4.9's weighted sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// P1, eq. 4.5.
    pub contact_angle: f64,
    /// P2, eq. 4.6 (squared, see the module doc).
    pub finger_placement: f64,
    /// P3, eq. 4.7.
    pub center_of_gravity: f64,
    /// P4, eq. 4.8; `None` when w4 = 0 switches it off and σ is not read.
    pub surface_uncertainty: Option<f64>,
    /// P(S|x, g_n) = Σ w_i P_i, eq. 4.9.
    pub probability: f64,
}

/// P(S|x, g_n) of a pinch (eq. 4.9) from the contacts of its two fingertips.
pub fn evaluate_pinch(
    contacts: &[Contact; 2],
    object: &ObjectBox,
    model: &SuccessModel,
) -> Result<Success, CriteriaError> {
    let [w1, w2, w3, w4] = model.weights.get();
    let uses_sigma = w4 > 0.0;
    check_model(model, uses_sigma)?;
    for (finger, contact) in contacts.iter().enumerate() {
        check_contact(finger, contact, uses_sigma)?;
    }
    check_object(object)?;

    for (finger, c) in contacts.iter().enumerate() {
        if c.inlier_fraction < model.min_inlier_fraction {
            return Ok(Success::Infeasible(Infeasible::RoughPatch { finger, inlier_fraction: c.inlier_fraction }));
        }
        if c.distance_m < 0.0 {
            return Ok(Success::Infeasible(Infeasible::Penetrating { finger, distance_m: c.distance_m }));
        }
    }

    let p1 = contact_angle(contacts, model.friction_half_angle_rad);
    let p2 = finger_placement(contacts, model.offset_m, model.offset_shaping_m);
    let p3 = center_of_gravity(&contacts[0].point, &contacts[1].point, object);
    let p4 = uses_sigma.then(|| surface_uncertainty(contacts, model.sigma_max_m));
    let probability = w1 * p1 + w2 * p2 + w3 * p3 + p4.map_or(0.0, |p| w4 * p);
    Ok(Success::Feasible(Score {
        contact_angle: p1,
        finger_placement: p2,
        center_of_gravity: p3,
        surface_uncertainty: p4,
        probability: probability.clamp(0.0, 1.0),
    }))
}

/// β of eq. 4.5: π - ∠(n_i, c_i), 0 when the fingertip's normal meets the surface head-on and
/// growing to π as it turns away (rad).
pub fn contact_angle_rad(contact: &Contact) -> f64 {
    PI - angle_between(&contact.closing, &contact.normal)
}

/// P1, eq. 4.5: Π_i max(0, 1 - β_i/(θ/2)) over the fingertips, with `friction_half_angle_rad`
/// = θ/2 (see the module doc). 1 for normals meeting head-on, 0 once any contact leaves its
/// friction cone.
pub fn contact_angle(contacts: &[Contact], friction_half_angle_rad: f64) -> f64 {
    contacts
        .iter()
        .map(|c| {
            let beta = contact_angle_rad(c).abs();
            if beta < friction_half_angle_rad { 1.0 - beta / friction_half_angle_rad } else { 0.0 }
        })
        .product()
}

/// P2, eq. 4.6 with the squared deviation (see the module doc): exp(-Σ_i (d_i - h)²/σ_h²),
/// with h = `offset_m` and σ_h = `offset_shaping_m`. 1 when every fingertip stands at the
/// desired offset.
pub fn finger_placement(contacts: &[Contact], offset_m: f64, offset_shaping_m: f64) -> f64 {
    let exponent: f64 = contacts.iter().map(|c| (c.distance_m - offset_m).powi(2)).sum::<f64>();
    (-exponent / (offset_shaping_m * offset_shaping_m)).exp()
}

/// d_cg of eq. 4.7: the distance from the box center to the line through the two contact
/// points (to the point itself if they coincide) (m).
pub fn center_of_gravity_distance_m(a: &Pt3, b: &Pt3, object: &ObjectBox) -> f64 {
    let along = b - a;
    let offset = object.center - a;
    let length = along.norm();
    if length < 1e-12 { offset.norm() } else { offset.cross(&along).norm() / length }
}

/// P3, eq. 4.7: 1 - d_cg/(0.5 l_bb) for d_cg < 0.5 l_bb, else 0; 1 when the line through the
/// contacts crosses the box center.
pub fn center_of_gravity(a: &Pt3, b: &Pt3, object: &ObjectBox) -> f64 {
    let d_cg = center_of_gravity_distance_m(a, b, object);
    let half = 0.5 * object.largest_side_m;
    if d_cg < half { 1.0 - d_cg / half } else { 0.0 }
}

/// P4, eq. 4.8: Π_i max(0, 1 - ⟨σ(c_i)⟩/σ_max); 1 on certain surfaces, 0 once any contact's
/// uncertainty reaches σ_max.
pub fn surface_uncertainty(contacts: &[Contact], sigma_max_m: f64) -> f64 {
    contacts.iter().map(|c| if c.sigma_m < sigma_max_m { 1.0 - c.sigma_m / sigma_max_m } else { 0.0 }).product()
}

fn check_model(model: &SuccessModel, uses_sigma: bool) -> Result<(), CriteriaError> {
    let mut positive =
        vec![("friction_half_angle_rad", model.friction_half_angle_rad), ("offset_shaping_m", model.offset_shaping_m)];
    if uses_sigma {
        positive.push(("sigma_max_m", model.sigma_max_m));
    }
    for (name, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(CriteriaError::BadParameter { name, value });
        }
    }
    // h may be 0 (fingers touching at pre-touch) but not negative.
    if !(model.offset_m.is_finite() && model.offset_m >= 0.0) {
        return Err(CriteriaError::BadParameter { name: "offset_m", value: model.offset_m });
    }
    if !(0.0..=1.0).contains(&model.min_inlier_fraction) {
        return Err(CriteriaError::BadInlierThreshold(model.min_inlier_fraction));
    }
    Ok(())
}

fn check_contact(finger: usize, c: &Contact, uses_sigma: bool) -> Result<(), CriteriaError> {
    let bad = |field, value, expected| Err(CriteriaError::BadContact { finger, field, value, expected });
    let finite = "not a finite number";
    for (field, v) in [("point", &c.point.coords), ("normal", c.normal.as_ref()), ("closing", c.closing.as_ref())] {
        if let Some(&value) = v.iter().find(|x| !x.is_finite()) {
            return bad(field, value, finite);
        }
    }
    for (field, v) in [("normal", c.normal.as_ref()), ("closing", c.closing.as_ref())] {
        if (v.norm() - 1.0).abs() > 1e-6 {
            return bad(field, v.norm(), "a direction's length should be 1");
        }
    }
    if !(0.0..=1.0).contains(&c.inlier_fraction) {
        return bad("inlier_fraction", c.inlier_fraction, "not a fraction in [0, 1]");
    }
    if !c.distance_m.is_finite() {
        return bad("distance_m", c.distance_m, finite);
    }
    if uses_sigma && !(c.sigma_m.is_finite() && c.sigma_m >= 0.0) {
        return bad("sigma_m", c.sigma_m, "not a finite number at least 0");
    }
    Ok(())
}

fn check_object(object: &ObjectBox) -> Result<(), CriteriaError> {
    if let Some(&value) = object.center.coords.iter().find(|x| !x.is_finite()) {
        return Err(CriteriaError::BadObject { field: "center", value, expected: "not a finite number" });
    }
    let side = object.largest_side_m;
    if !(side.is_finite() && side > 0.0) {
        return Err(CriteriaError::BadObject {
            field: "largest_side_m",
            value: side,
            expected: "not a finite number greater than 0",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Rot3, Vec3};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const HALF_WIDTH_M: f64 = 0.03;

    /// A perfect antipodal pinch across a 6 cm box centred at the origin: patches on x = ±3 cm
    /// with outward normals, fingers closing along ∓x from the desired offset, certain surface.
    fn perfect(model: &SuccessModel) -> ([Contact; 2], ObjectBox) {
        let contact = |side: f64| Contact {
            point: Pt3::new(side * HALF_WIDTH_M, 0.0, 0.0),
            normal: Dir3::new_normalize(Vec3::new(side, 0.0, 0.0)),
            inlier_fraction: 1.0,
            sigma_m: 0.0,
            closing: Dir3::new_normalize(Vec3::new(-side, 0.0, 0.0)),
            distance_m: model.offset_m,
        };
        ([contact(1.0), contact(-1.0)], ObjectBox { center: Pt3::origin(), largest_side_m: 2.0 * HALF_WIDTH_M })
    }

    fn score(contacts: &[Contact; 2], object: &ObjectBox, model: &SuccessModel) -> Score {
        match evaluate_pinch(contacts, object, model) {
            Ok(Success::Feasible(s)) => s,
            other => panic!("expected a feasible pinch, got {other:?}"),
        }
    }

    fn probability(contacts: &[Contact; 2], object: &ObjectBox, model: &SuccessModel) -> f64 {
        evaluate_pinch(contacts, object, model).expect("valid input").probability()
    }

    /// `normal` turned by `angle_rad` about z.
    fn tilted(normal: Dir3, angle_rad: f64) -> Dir3 {
        Rot3::from_axis_angle(&Vec3::z_axis(), angle_rad) * normal
    }

    fn strictly_decreasing(values: &[f64]) -> bool {
        values.windows(2).all(|w| w[1] < w[0])
    }

    #[test]
    fn perfect_antipodal_contacts_score_the_maximum() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let s = score(&contacts, &object, &model);
        assert_eq!(
            (s.contact_angle, s.finger_placement, s.center_of_gravity, s.surface_uncertainty),
            (1.0, 1.0, 1.0, Some(1.0))
        );
        assert!((s.probability - 1.0).abs() < 1e-12);

        // No perturbation of the perfect pinch scores higher.
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..500 {
            let mut c = contacts;
            for contact in &mut c {
                contact.normal = tilted(contact.normal, rng.random_range(-0.6..0.6));
                contact.point.y += rng.random_range(-0.02..0.02);
                contact.distance_m += rng.random_range(-0.01..0.01);
                contact.sigma_m = rng.random_range(0.0..0.02);
            }
            let p = probability(&c, &object, &model);
            assert!((0.0..=s.probability + 1e-12).contains(&p), "{p}");
        }
    }

    #[test]
    fn a_normal_outside_the_friction_cone_zeroes_the_contact_angle_criterion() {
        let model = SuccessModel::default();
        let half = model.friction_half_angle_rad;
        let (mut contacts, object) = perfect(&model);
        let upright = contacts[0].normal;
        contacts[0].normal = tilted(upright, half + 1e-3);
        assert_eq!(score(&contacts, &object, &model).contact_angle, 0.0);
        contacts[0].normal = tilted(upright, -(half + 0.2));
        assert_eq!(score(&contacts, &object, &model).contact_angle, 0.0);
        // Just inside: 1 - β/(θ/2) of that finger, times 1 for the other.
        contacts[0].normal = tilted(upright, 0.5 * half);
        let p1 = score(&contacts, &object, &model).contact_angle;
        assert!((p1 - 0.5).abs() < 1e-9, "{p1}");
        // Both fingers tilted: the factors multiply.
        contacts[1].normal = tilted(contacts[1].normal, 0.75 * half);
        let p1 = score(&contacts, &object, &model).contact_angle;
        assert!((p1 - 0.5 * 0.25).abs() < 1e-9, "{p1}");
    }

    #[test]
    fn the_contact_angle_criterion_falls_with_the_angle_and_rises_with_friction() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let at = |angle: f64, half: f64| {
            let mut c = contacts;
            c[1].normal = tilted(c[1].normal, angle);
            let m = SuccessModel { friction_half_angle_rad: half, ..model };
            (score(&c, &object, &m).contact_angle, probability(&c, &object, &m))
        };
        let half = model.friction_half_angle_rad;
        let by_angle: Vec<_> = (0..10).map(|i| at(f64::from(i) * 0.1 * half, half)).collect();
        assert!(strictly_decreasing(&by_angle.iter().map(|v| v.0).collect::<Vec<_>>()));
        assert!(strictly_decreasing(&by_angle.iter().map(|v| v.1).collect::<Vec<_>>()));
        let by_friction: Vec<_> = (1..10).map(|i| at(0.2, 0.2 + f64::from(i) * 0.1)).collect();
        assert!(strictly_decreasing(&by_friction.iter().rev().map(|v| v.0).collect::<Vec<_>>()));
    }

    #[test]
    fn the_placement_criterion_peaks_at_the_offset_and_falls_away_from_it() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let at = |distance_m: f64, shaping_m: f64| {
            let mut c = contacts;
            c[0].distance_m = distance_m;
            let m = SuccessModel { offset_shaping_m: shaping_m, ..model };
            (score(&c, &object, &m).finger_placement, probability(&c, &object, &m))
        };
        let h = model.offset_m;
        let sigma_h = model.offset_shaping_m;
        // Farther than the offset: the closer the better (section 4.4.3).
        let farther: Vec<_> = (0..10).map(|i| at(h + f64::from(i) * 0.004, sigma_h)).collect();
        assert!(strictly_decreasing(&farther.iter().map(|v| v.0).collect::<Vec<_>>()));
        assert!(strictly_decreasing(&farther.iter().map(|v| v.1).collect::<Vec<_>>()));
        // Closer than the pre-touch offset also falls, and never exceeds 1.
        let closer: Vec<_> = (0..10).map(|i| at(h - f64::from(i) * 0.001, sigma_h).0).collect();
        assert!(strictly_decreasing(&closer));
        assert!(closer.iter().all(|p| (0.0..=1.0).contains(p)));
        // The closed form: exp(-(d - h)² / σ_h²).
        let p2 = at(h + 0.005, sigma_h).0;
        assert!((p2 - (-0.25f64).exp()).abs() < 1e-12, "{p2}");
        // A wider shaping factor forgives more.
        let by_shaping: Vec<_> = (1..10).map(|i| at(h + 0.01, f64::from(i) * 0.005).0).collect();
        assert!(strictly_decreasing(&by_shaping.iter().rev().copied().collect::<Vec<_>>()));
    }

    #[test]
    fn the_center_of_gravity_criterion_falls_as_the_contact_line_misses_the_center() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let at = |offset_m: f64, side_m: f64| {
            let o = ObjectBox { center: Pt3::new(0.0, offset_m, 0.0), largest_side_m: side_m };
            (score(&contacts, &o, &model).center_of_gravity, probability(&contacts, &o, &model))
        };
        let side = object.largest_side_m;
        let by_offset: Vec<_> = (0..10).map(|i| at(f64::from(i) * 0.003, side)).collect();
        assert!(strictly_decreasing(&by_offset.iter().map(|v| v.0).collect::<Vec<_>>()));
        assert!(strictly_decreasing(&by_offset.iter().map(|v| v.1).collect::<Vec<_>>()));
        assert!((at(0.015, side).0 - 0.5).abs() < 1e-12);
        assert_eq!(at(0.03, side).0, 0.0);
        assert_eq!(at(-0.05, side).0, 0.0);
        // Along the line is on the line.
        let along = ObjectBox { center: Pt3::new(0.02, 0.0, 0.0), ..object };
        assert_eq!(score(&contacts, &along, &model).center_of_gravity, 1.0);
        // A larger box tolerates a larger miss.
        let by_side: Vec<_> = (1..10).map(|i| at(0.01, f64::from(i) * 0.03).0).collect();
        assert!(strictly_decreasing(&by_side.iter().rev().copied().collect::<Vec<_>>()));
    }

    #[test]
    fn the_uncertainty_criterion_falls_with_sigma_and_rises_with_sigma_max() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let at = |sigma_m: f64, sigma_max_m: f64| {
            let mut c = contacts;
            c[1].sigma_m = sigma_m;
            let m = SuccessModel { sigma_max_m, ..model };
            (score(&c, &object, &m).surface_uncertainty.expect("w4 > 0"), probability(&c, &object, &m))
        };
        let max = model.sigma_max_m;
        let by_sigma: Vec<_> = (0..10).map(|i| at(f64::from(i) * 0.1 * max, max)).collect();
        assert!(strictly_decreasing(&by_sigma.iter().map(|v| v.0).collect::<Vec<_>>()));
        assert!(strictly_decreasing(&by_sigma.iter().map(|v| v.1).collect::<Vec<_>>()));
        assert_eq!(at(max, max).0, 0.0);
        assert_eq!(at(3.0 * max, max).0, 0.0);
        assert!((at(0.25 * max, max).0 - 0.75).abs() < 1e-12);
        let by_max: Vec<_> = (1..10).map(|i| at(0.005, 0.005 + f64::from(i) * 0.002).0).collect();
        assert!(strictly_decreasing(&by_max.iter().rev().copied().collect::<Vec<_>>()));
    }

    #[test]
    fn a_zero_uncertainty_weight_ignores_sigma() {
        let model = SuccessModel {
            weights: Weights::normalized([0.6, 0.1, 0.2, 0.0]).expect("valid weights"),
            ..SuccessModel::default()
        };
        let (mut contacts, object) = perfect(&model);
        contacts[0].normal = tilted(contacts[0].normal, 0.1);
        contacts[1].distance_m += 0.004;
        let reference = score(&contacts, &object, &model);
        assert_eq!(reference.surface_uncertainty, None);
        for sigma in [0.0, 0.003, 0.01, 1.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut c = contacts;
            c[0].sigma_m = sigma;
            c[1].sigma_m = sigma;
            assert_eq!(score(&c, &object, &model), reference, "sigma {sigma}");
        }
        // σ_max is not read either.
        let unset = SuccessModel { sigma_max_m: f64::NAN, ..model };
        assert_eq!(score(&contacts, &object, &unset), reference);
    }

    #[test]
    fn weights_are_normalized_to_sum_to_one_and_bad_ones_rejected() {
        assert_eq!(Weights::normalized([6.0, 1.0, 2.0, 1.0]), Ok(Weights::default()));
        let w = Weights::normalized([1.0, 1.0, 1.0, 1.0]).expect("valid weights").get();
        assert_eq!(w, [0.25; 4]);
        let w = Weights::normalized([0.6, 0.1, 0.2, 0.0]).expect("valid weights").get();
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((w[0] / w[2] - 3.0).abs() < 1e-12);
        assert_eq!(Weights::normalized([0.0; 4]), Err(CriteriaError::ZeroWeights));
        assert_eq!(Weights::normalized([0.5, -0.1, 0.3, 0.3]), Err(CriteriaError::BadWeight { index: 2, value: -0.1 }));
        assert!(matches!(
            Weights::normalized([0.5, 0.1, f64::NAN, 0.3]),
            Err(CriteriaError::BadWeight { index: 3, .. })
        ));
        assert!(matches!(
            Weights::normalized([f64::INFINITY, 0.1, 0.1, 0.3]),
            Err(CriteriaError::BadWeight { index: 1, .. })
        ));
        // A single criterion, as in fig. 4.19: the score is that criterion.
        let only_cg = SuccessModel {
            weights: Weights::normalized([0.0, 0.0, 5.0, 0.0]).expect("valid weights"),
            ..SuccessModel::default()
        };
        let (contacts, _) = perfect(&only_cg);
        let off = ObjectBox { center: Pt3::new(0.0, 0.015, 0.0), largest_side_m: 0.06 };
        assert!((probability(&contacts, &off, &only_cg) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_patch_under_eighty_percent_inliers_is_infeasible() {
        let model = SuccessModel::default();
        let (mut contacts, object) = perfect(&model);
        contacts[1].inlier_fraction = 0.79;
        let result = evaluate_pinch(&contacts, &object, &model).expect("valid input");
        assert_eq!(result, Success::Infeasible(Infeasible::RoughPatch { finger: 1, inlier_fraction: 0.79 }));
        assert_eq!(result.probability(), 0.0);
        // "At least 80%" is feasible, and above the threshold the fraction does not count.
        contacts[1].inlier_fraction = 0.8;
        let at_threshold = probability(&contacts, &object, &model);
        assert!((at_threshold - 1.0).abs() < 1e-12);
        contacts[1].inlier_fraction = 0.95;
        assert_eq!(probability(&contacts, &object, &model), at_threshold);
    }

    #[test]
    fn a_fingertip_behind_the_surface_is_infeasible() {
        let model = SuccessModel::default();
        let (mut contacts, object) = perfect(&model);
        contacts[0].distance_m = -0.001;
        let result = evaluate_pinch(&contacts, &object, &model).expect("valid input");
        assert_eq!(result, Success::Infeasible(Infeasible::Penetrating { finger: 0, distance_m: -0.001 }));
        contacts[0].distance_m = 0.0;
        assert!(probability(&contacts, &object, &model) > 0.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let model = SuccessModel::default();
        let (contacts, object) = perfect(&model);
        let with = |f: &dyn Fn(&mut [Contact; 2])| {
            let mut c = contacts;
            f(&mut c);
            evaluate_pinch(&c, &object, &model)
        };
        assert!(matches!(
            with(&|c| c[0].inlier_fraction = 1.2),
            Err(CriteriaError::BadContact { finger: 0, field: "inlier_fraction", .. })
        ));
        assert!(matches!(
            with(&|c| c[1].inlier_fraction = f64::NAN),
            Err(CriteriaError::BadContact { finger: 1, field: "inlier_fraction", .. })
        ));
        assert!(matches!(
            with(&|c| c[1].distance_m = f64::NAN),
            Err(CriteriaError::BadContact { finger: 1, field: "distance_m", .. })
        ));
        assert!(matches!(
            with(&|c| c[0].point.x = f64::INFINITY),
            Err(CriteriaError::BadContact { finger: 0, field: "point", .. })
        ));
        assert!(matches!(
            with(&|c| c[0].normal = Dir3::new_unchecked(Vec3::new(f64::NAN, 0.0, 0.0))),
            Err(CriteriaError::BadContact { finger: 0, field: "normal", .. })
        ));
        assert!(matches!(
            with(&|c| c[1].closing = Dir3::new_unchecked(Vec3::new(2.0, 0.0, 0.0))),
            Err(CriteriaError::BadContact { finger: 1, field: "closing", .. })
        ));
        assert!(matches!(
            with(&|c| c[0].sigma_m = -0.001),
            Err(CriteriaError::BadContact { finger: 0, field: "sigma_m", .. })
        ));
        assert!(matches!(
            with(&|c| c[0].sigma_m = f64::NAN),
            Err(CriteriaError::BadContact { finger: 0, field: "sigma_m", .. })
        ));

        let bad_box = ObjectBox { largest_side_m: 0.0, ..object };
        assert!(matches!(
            evaluate_pinch(&contacts, &bad_box, &model),
            Err(CriteriaError::BadObject { field: "largest_side_m", .. })
        ));
        let bad_box = ObjectBox { center: Pt3::new(f64::NAN, 0.0, 0.0), ..object };
        assert!(matches!(
            evaluate_pinch(&contacts, &bad_box, &model),
            Err(CriteriaError::BadObject { field: "center", .. })
        ));

        for (m, name) in [
            (SuccessModel { friction_half_angle_rad: 0.0, ..model }, "friction_half_angle_rad"),
            (SuccessModel { offset_shaping_m: f64::NAN, ..model }, "offset_shaping_m"),
            (SuccessModel { sigma_max_m: -1.0, ..model }, "sigma_max_m"),
            (SuccessModel { offset_m: -0.01, ..model }, "offset_m"),
        ] {
            assert!(
                matches!(evaluate_pinch(&contacts, &object, &m), Err(CriteriaError::BadParameter { name: n, .. }) if n == name),
                "{name}"
            );
        }
        let m = SuccessModel { min_inlier_fraction: 1.5, ..model };
        assert_eq!(evaluate_pinch(&contacts, &object, &m), Err(CriteriaError::BadInlierThreshold(1.5)));
    }

    #[test]
    fn coincident_contacts_measure_to_the_point() {
        let a = Pt3::new(0.01, 0.0, 0.0);
        let object = ObjectBox { center: Pt3::new(0.01, 0.03, 0.04), largest_side_m: 0.2 };
        assert!((center_of_gravity_distance_m(&a, &a, &object) - 0.05).abs() < 1e-12);
        assert!((center_of_gravity(&a, &a, &object) - 0.5).abs() < 1e-12);
    }
}
