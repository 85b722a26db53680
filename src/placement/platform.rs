//! Plan platform locations, thesis Alg. 2 for the problem of eq. 3.1: a configuration c1
//! for the pick pose p1 (the part p3 in view), then n configurations c2 for the place or
//! insert pose p2 (p4 in view), keeping the c2 whose base is nearest c1's.
//!
//! The cost |h(c1) - h(c2)| is the norm of the difference of the virtual joints (x, y,
//! theta) as eq. 3.1 writes it, theta wrapped to (-π, π] and counted in radians (one radian
//! weighs as much as a metre).
//!
//! Alg. 2 keeps c1 as first drawn and draws its c2 samples blindly; with a 10-DOF robot the
//! nearest of n blind samples is rarely near c1, and c1 itself may stand where few c2 are
//! near. We draw blind samples on both sides (n/2 each, c1 of Alg. 2 among them) and take the
//! nearest pair, then improve the best pairs with directed samples, using the null-space
//! machinery the thesis uses for the other constraints: each side solved with the base kept
//! where the other side's base stands (arm only: zero cost when the arm reaches both poses
//! from one spot), and samples whose IK carries |h - h(other)|^2 in its null space. Every
//! sample satisfies every constraint of eq. 3.1; only how they are drawn differs.

use super::sample::{Constraints, Rejections, Sampler};
use crate::geom::wrap_angle;
use crate::kinematics::Mode;
use rand::Rng;

/// Two platform locations: the configurations c1 (pick) and c2 (place or insert).
#[derive(Clone, Debug, PartialEq)]
pub struct PlatformPlan {
    pub pick: Vec<f64>,
    pub place: Vec<f64>,
    /// |h(c1) - h(c2)|.
    pub cost: f64,
    /// Valid c2 samples drawn (of n, plus the one at c1's base).
    pub valid_samples: usize,
}

/// Why no pair of platform locations was found.
#[derive(Clone, Debug, PartialEq)]
pub enum NoPlatform {
    Pick(Rejections),
    Place(Rejections),
}

impl std::fmt::Display for NoPlatform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoPlatform::Pick(r) => write!(f, "no valid configuration at the pick pose ({r})"),
            NoPlatform::Place(r) => write!(f, "no valid configuration at the place pose ({r})"),
        }
    }
}

/// The cost of eq. 3.1 between two whole-body configurations.
pub fn base_distance(c1: &[f64], c2: &[f64]) -> f64 {
    let dtheta = wrap_angle(c2[2] - c1[2]);
    ((c2[0] - c1[0]).powi(2) + (c2[1] - c1[1]).powi(2) + dtheta * dtheta).sqrt()
}

/// Alg. 2. `start` is the robot's configuration before the step: the seed of every search.
/// `known` holds valid configurations found already (the selection of section 3.7 finds a
/// pick and a place configuration); they are among the samples.
pub fn plan_platform_locations(
    sampler: &mut Sampler,
    pick: &Constraints,
    place: &Constraints,
    start: &[f64],
    known: Option<(Vec<f64>, Vec<f64>)>,
    rng: &mut impl Rng,
) -> Result<PlatformPlan, NoPlatform> {
    let per_side = (sampler.options().samples / 2).max(1);
    let (mut picks, mut places) = match known {
        Some((c1, c2)) => (vec![c1], vec![c2]),
        None => (Vec::new(), Vec::new()),
    };
    let (mut pick_rejections, mut place_rejections) = (Rejections::default(), Rejections::default());
    draw(sampler, pick, start, per_side, rng, &mut picks, &mut pick_rejections);
    if picks.is_empty() {
        return Err(NoPlatform::Pick(pick_rejections));
    }
    draw(sampler, place, start, per_side, rng, &mut places, &mut place_rejections);
    if places.is_empty() {
        return Err(NoPlatform::Place(place_rejections));
    }
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(picks.len() * places.len());
    for (i, c1) in picks.iter().enumerate() {
        for (j, c2) in places.iter().enumerate() {
            pairs.push((base_distance(c1, c2), i, j));
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (cost, i, j) = pairs[0];
    let mut best = PlatformPlan { pick: picks[i].clone(), place: places[j].clone(), cost, valid_samples: 0 };
    let mut valid = picks.len() + places.len();
    let mut ignored = Rejections::default();
    for &(_, i, j) in pairs.iter().take(REFINED_PAIRS) {
        if best.cost < 1e-12 {
            break; // Nothing beats standing still.
        }
        // The place from the pick's base, and the pick from the place's base.
        if let Some((c2, cost)) = nearest(sampler, place, &picks[i], per_side / 2, rng, &mut valid, &mut ignored)
            && cost < best.cost
        {
            best = PlatformPlan { pick: picks[i].clone(), place: c2, cost, valid_samples: 0 };
        }
        if let Some((c1, cost)) = nearest(sampler, pick, &places[j], per_side / 2, rng, &mut valid, &mut ignored)
            && cost < best.cost
        {
            best = PlatformPlan { pick: c1, place: places[j].clone(), cost, valid_samples: 0 };
        }
    }
    best.valid_samples = valid;
    Ok(best)
}

/// How many of the nearest blind pairs get directed samples.
const REFINED_PAIRS: usize = 3;

/// Appends `n` blind samples (Alg. 2's computeIK) for `c`.
fn draw(
    sampler: &mut Sampler,
    c: &Constraints,
    start: &[f64],
    n: usize,
    rng: &mut impl Rng,
    out: &mut Vec<Vec<f64>>,
    rejections: &mut Rejections,
) {
    for _ in 0..n {
        match sampler.sample(c, start, rng) {
            Ok(q) => out.push(q),
            Err(r) => rejections.absorb(&r),
        }
    }
}

/// The valid sample for `c` with the base nearest `anchor`'s: first with the base at the
/// anchor's (arm only), then `n` samples drawn toward it.
fn nearest(
    sampler: &mut Sampler,
    c: &Constraints,
    anchor: &[f64],
    n: usize,
    rng: &mut impl Rng,
    valid: &mut usize,
    rejections: &mut Rejections,
) -> Option<(Vec<f64>, f64)> {
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut consider = |result: Result<Vec<f64>, Rejections>, best: &mut Option<(Vec<f64>, f64)>| match result {
        Ok(q) => {
            *valid += 1;
            let cost = base_distance(anchor, &q);
            if best.as_ref().is_none_or(|b| cost < b.1) {
                *best = Some((q, cost));
            }
        }
        Err(r) => rejections.absorb(&r),
    };
    consider(sampler.sample_in(c, anchor, Mode::ArmOnly, rng), &mut best);
    for _ in 0..n {
        if best.as_ref().is_some_and(|b| b.1 < 1e-12) {
            break;
        }
        consider(sampler.sample_near(c, base_of(anchor), anchor, rng), &mut best);
    }
    best
}

fn base_of(q: &[f64]) -> [f64; 3] {
    [q[0], q[1], q[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cost_wraps_the_heading() {
        let a = [0.0, 0.0, 3.1, 0.0];
        let b = [0.3, 0.4, -3.1, 0.0];
        let d = base_distance(&a, &b);
        let dtheta = std::f64::consts::TAU - 6.2;
        assert!((d - (0.25 + dtheta * dtheta).sqrt()).abs() < 1e-12, "{d}");
        assert_eq!(base_distance(&a, &a), 0.0);
    }
}
