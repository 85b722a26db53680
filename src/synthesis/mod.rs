//! Grasp synthesis for unknown objects, thesis section 4.6.3: the pre-touch configuration of
//! a pinch that maximizes P(S|g_n, f) on a p-SDF f, found coarse to fine.
//!
//! 1. Coarse: top grasps (the table-top case the thesis starts from), the tool's position
//!    over the object's bounding box and its yaw about the table normal drawn uniformly, the
//!    fingers fully open.
//! 2. Fine: around the best, poses drawn uniformly in the plane of the fingertips (fig. 4.12:
//!    the pads' plane, the tool's x and z) and a little yaw.
//! 3. Simulated annealing over the same four parameters from the best so far.
//! 4. The posture loop: close the fingers step by step and shift the tool by half the
//!    difference of the two fingertips' distances, until both stand the pre-touch offset
//!    from the surface (so the object is not pushed as the fingers close).
//!
//! Every candidate is scored by the proximity sensors of fig. 4.10 and the success model of
//! eq. 4.5-4.9, times the chance that both fingers come down to the pre-touch pose without
//! touching anything (beyond the thesis, which leaves the approach to its real fingers'
//! sensors: the least Φ(μ/σ) of the p-SDF over points of the volume each finger sweeps on its
//! way in from the pre-grasp pose, points never observed carrying no evidence); the objective is eq. 2.18's expected force closure, the p-SDF's uncertainty
//! entering through eq. 4.8 (the posterior over the surface is the p-SDF itself), and the
//! maximum is taken with `bayes::maximize`.

pub mod circle;
pub mod oracle;
pub mod page;
pub mod unknown;

use crate::geom::{Dir3, Iso3, Pt3, Rot3, Vec3};
use crate::grasp::criteria::{Contact, ObjectBox as BoxForCriteria, Success, SuccessModel, evaluate_pinch};
use crate::perception::proximity::{Fingertips, sense_pinch};
use crate::perception::{ObjectBox, Psdf};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

/// How the search runs.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOptions {
    pub coarse_samples: usize,
    pub fine_samples: usize,
    pub annealing_steps: usize,
    /// The gripper's largest opening.
    pub max_width_m: f64,
    /// How far below the object's top the pads' centre may go in a top grasp: the fingers'
    /// usable length (and never below the pad's half height over the table).
    pub depth_m: f64,
    pub tips: Fingertips,
    /// How far a finger reaches out from its pad, away from the other finger, and how far
    /// back along the approach the pre-grasp pose lies: the volume a finger sweeps on its way
    /// in. `approach_m = 0` leaves the approach unchecked.
    pub finger_thickness_m: f64,
    pub approach_m: f64,
    /// How far the approach may tilt from straight down, about the closing direction (which
    /// stays level): 0 searches top grasps only, the table-top case the thesis starts from;
    /// up to pi/2, oblique and side pinches too, from any side (section 4.6.3's approach
    /// directions over the half-space above the table).
    pub max_tilt_rad: f64,
    pub model: SuccessModel,
    pub seed: u64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            coarse_samples: 120,
            fine_samples: 60,
            annealing_steps: 20,
            max_width_m: 0.1,
            depth_m: 0.05,
            tips: Fingertips::default(),
            finger_thickness_m: 0.01,
            approach_m: oracle::Fingers::default().approach_m,
            max_tilt_rad: 0.0,
            model: SuccessModel::default(),
            seed: 1,
        }
    }
}

/// A pre-touch configuration of the pinch and how good it is.
#[derive(Clone, Debug, PartialEq)]
pub struct PreTouch {
    /// The tool frame (z the approach, y the closing direction, between the fingertips).
    pub world_from_tool: Iso3,
    pub width_m: f64,
    /// P(S|g_n, f), eq. 4.9.
    pub probability: f64,
    /// The two fingertips' contacts as the sensors found them.
    pub contacts: [Contact; 2],
}

/// The search's result: the best pre-touch and how many candidates it scored.
#[derive(Clone, Debug, PartialEq)]
pub struct Synthesis {
    pub best: PreTouch,
    pub evaluated: usize,
    /// The best probability after each stage: coarse, fine, annealing, posture.
    pub stages: [f64; 4],
}

/// Why no grasp was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NoGrasp {
    #[error("no candidate pinch had a feasible contact patch on both fingers ({evaluated} tried)")]
    NoFeasiblePatch { evaluated: usize },
    #[error(
        "the arm reaches none of the pinches with feasible contact patches ({unreached} of the best tried, of {evaluated})"
    )]
    NoneReached { evaluated: usize, unreached: usize },
    #[error("the object's box is not usable: {0}")]
    BadBox(String),
}

/// The searched parameters of a pinch, in the box's frame (its centre, z up the table's
/// normal): the tool's position (x, y, z), its yaw about the normal, and the tilt of its
/// approach from straight down about the closing direction (0: a top grasp).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    x: f64,
    y: f64,
    z: f64,
    yaw: f64,
    tilt: f64,
}

impl Pose {
    /// The tool frame in the world: approach down the box's z tilted by `tilt` toward the
    /// yawed x, closing along the yawed y.
    fn tool(&self, object: &ObjectBox) -> Iso3 {
        object.world_from_box * Iso3::from_parts(Vec3::new(self.x, self.y, self.z).into(), self.rotation())
    }

    fn rotation(&self) -> Rot3 {
        let down = Rot3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI);
        Rot3::from_axis_angle(&Vec3::z_axis(), self.yaw) * down * Rot3::from_axis_angle(&Vec3::y_axis(), self.tilt)
    }

    /// Whether a tilted pinch can stand here (a top grasp's range is set by its heights): the
    /// palm, `depth_m` back along the approach from the pads' centre, outside the box (the
    /// fingers reach no deeper), and every corner of the pads at least 3 mm above the table.
    fn placeable(&self, h: &Vec3, width_m: f64, options: &SearchOptions) -> bool {
        let r = self.rotation();
        let centre = Vec3::new(self.x, self.y, self.z);
        let palm = centre - r * Vec3::z() * options.depth_m;
        let outside = (0..3).any(|i| palm[i].abs() >= h[i]);
        let half_pad = 0.5 * options.tips.pad_m;
        let out = 0.5 * width_m + options.finger_thickness_m;
        let lowest = [-1.0, 1.0]
            .iter()
            .flat_map(|&a| [-1.0, 1.0].map(move |b| (a, b)))
            .flat_map(|(a, b)| [-1.0, 1.0].map(move |c| Vec3::new(a * half_pad, b * out, c * half_pad)))
            .map(|corner| (centre + r * corner).z)
            .fold(f64::INFINITY, f64::min);
        outside && lowest >= -h.z + 0.003
    }

    /// A coarse top grasp over the footprint at heights `[bottom_z, top_z]`, any yaw (a top
    /// pinch is symmetric under a half turn).
    fn draw_top(h: &Vec3, (bottom_z, top_z): (f64, f64), rng: &mut StdRng) -> Pose {
        Pose {
            x: rng.random_range(-h.x..=h.x),
            y: rng.random_range(-h.y..=h.y),
            z: rng.random_range(bottom_z..=top_z),
            yaw: rng.random_range(0.0..std::f64::consts::PI),
            tilt: 0.0,
        }
    }

    /// A coarse tilted pinch from any side, drawn until it is placeable (`None` after 100
    /// draws).
    fn draw_tilted(h: &Vec3, top_z: f64, width_m: f64, options: &SearchOptions, rng: &mut StdRng) -> Option<Pose> {
        let low = (-h.z + 0.5 * options.tips.pad_m + 0.003).min(top_z);
        (0..100).find_map(|_| {
            let pose = Pose {
                x: rng.random_range(-h.x..=h.x),
                y: rng.random_range(-h.y..=h.y),
                z: rng.random_range(low..=top_z),
                yaw: rng.random_range(0.0..std::f64::consts::TAU),
                tilt: rng.random_range(0.0..=options.max_tilt_rad.min(std::f64::consts::FRAC_PI_2)),
            };
            pose.placeable(h, width_m, options).then_some(pose)
        })
    }

    /// `self` moved by a neighbour's steps, its height and tilt kept in range: a top grasp's
    /// height within `[bottom_z, top_z]`, a tilted one's placeable (else `None`).
    fn nudged(
        &self,
        step: [f64; 4],
        h: &Vec3,
        (bottom_z, top_z): (f64, f64),
        width_m: f64,
        options: &SearchOptions,
    ) -> Option<Pose> {
        let (c, s) = (self.yaw.cos(), self.yaw.sin());
        let [along, up, yaw, tilt] = step;
        let tilted = options.max_tilt_rad > 0.0 && self.tilt > 0.0;
        let mut next = Pose {
            x: self.x + along * c,
            y: self.y + along * s,
            z: self.z + up,
            yaw: self.yaw + yaw,
            tilt: if tilted { (self.tilt + tilt).clamp(0.0, options.max_tilt_rad) } else { 0.0 },
        };
        if next.tilt == 0.0 {
            next.z = next.z.clamp(bottom_z, top_z);
            return Some(next);
        }
        next.z = next.z.min(top_z);
        next.placeable(h, width_m, options).then_some(next)
    }
}

/// Scores one pinch: P(S) by eq. 4.9, 0 where a patch is infeasible or missing.
fn score(
    f: &Psdf,
    object: &ObjectBox,
    tool: &Iso3,
    width: f64,
    options: &SearchOptions,
    seed: u64,
) -> Option<PreTouch> {
    let mut rng = StdRng::seed_from_u64(seed);
    let [a, b] = sense_pinch(f, tool, width, &options.tips, &mut rng);
    let contacts = [a.contact?, b.contact?];
    let criteria_box = BoxForCriteria { center: object.center(), largest_side_m: object.largest_side_m() };
    match evaluate_pinch(&contacts, &criteria_box, &options.model) {
        Ok(Success::Feasible(s)) => {
            let probability = s.probability * approach_free(f, tool, width, options);
            (probability > 0.0).then_some(PreTouch { world_from_tool: *tool, width_m: width, probability, contacts })
        }
        _ => None,
    }
}

/// Sample spacing of a finger's swept volume along the approach.
const SWEEP_STEP_M: f64 = 0.003;

/// The chance that neither finger meets the surface on its way in: the least Φ(μ/σ) over a
/// grid of points of each finger's box (the pad's side across, `finger_thickness_m` out)
/// swept from `approach_m` back along the approach to the pre-touch pose. A point inside
/// the surface (μ < 0) with certainty gives 0; one the model never observed is skipped.
fn approach_free(f: &Psdf, world_from_tool: &Iso3, width_m: f64, options: &SearchOptions) -> f64 {
    if options.approach_m <= 0.0 {
        return 1.0;
    }
    let half_pad = 0.5 * options.tips.pad_m;
    let steps = (options.approach_m / SWEEP_STEP_M).ceil() as usize;
    let mut free: f64 = 1.0;
    for side in [1.0, -1.0] {
        for across in [-half_pad, 0.0, half_pad] {
            for out in [0.0, 0.5, 1.0] {
                let y = side * (0.5 * width_m + out * options.finger_thickness_m);
                for k in 0..=steps {
                    let z = half_pad - k as f64 * (options.approach_m + options.tips.pad_m) / steps as f64;
                    let p = match f.sample(&(world_from_tool * Pt3::new(across, y, z))) {
                        Some((mu, sigma)) if sigma > 0.0 => crate::geom::normal_cdf(mu / sigma),
                        Some((mu, _)) => f64::from(mu > 0.0),
                        // Never observed: no evidence either way. (Counting it as even odds
                        // halves P(S) of nearly every pinch, for the shadow under an object's
                        // sides and the table's inside, and picks no better grasps.)
                        None => continue,
                    };
                    free = free.min(p);
                }
            }
        }
    }
    free
}

/// Section 4.6.3 on the p-SDF `f` of one object standing in `object` (its box from the
/// table's plane fit).
pub fn synthesize(f: &Psdf, object: &ObjectBox, options: &SearchOptions) -> Result<Synthesis, NoGrasp> {
    synthesize_reaching(f, object, options, &mut |_| true)
}

/// How many of a stage's best candidates are tried for reach before it gives up on finding a
/// better one that the arm reaches (each try is an IK query).
const REACH_TRIES: usize = 12;

/// [`synthesize`], P(S) times the arm's reach: `reaches` says whether the arm can take a
/// pre-touch (for `P.U`, whether the approach's IK from the platform location solves), so
/// that the pinch found maximizes P(S) R with R in {0, 1}. The reach is asked lazily, only of
/// a candidate that would be the best so far, most probable first ([`REACH_TRIES`] per stage
/// at most): the IK then runs a few dozen times a search, not once per sample. With a
/// `reaches` that is always true, the search is [`synthesize`]'s, candidate for candidate.
pub fn synthesize_reaching(
    f: &Psdf,
    object: &ObjectBox,
    options: &SearchOptions,
    reaches: &mut dyn FnMut(&PreTouch) -> bool,
) -> Result<Synthesis, NoGrasp> {
    let h = object.half_extents;
    if !h.iter().all(|e| e.is_finite() && *e > 0.0) {
        return Err(NoGrasp::BadBox(format!("half extents {h:?}")));
    }
    let mut rng = StdRng::seed_from_u64(options.seed);
    // The tool (between the fingertips, at the pads' centre) from just under the top down to
    // `depth_m` below it, and never so low that a pad touches the table. The box's frame is at
    // its centre; the table is at -h.z.
    let top_z = h.z - 0.005;
    let bottom_z = (h.z - options.depth_m).max(-h.z + 0.5 * options.tips.pad_m + 0.003).min(top_z);
    let width = options.max_width_m;
    let evaluate = |poses: &[Pose], seeds: &[u64]| -> Vec<Option<PreTouch>> {
        poses.par_iter().zip(seeds).map(|(p, s)| score(f, object, &p.tool(object), width, options, *s)).collect()
    };
    let mut evaluated = 0;
    let mut unreached = 0;
    let mut best: Option<(Pose, PreTouch)> = None;
    let mut consider = |poses: Vec<Pose>, rng: &mut StdRng, best: &mut Option<(Pose, PreTouch)>| {
        let seeds: Vec<u64> = poses.iter().map(|_| rng.random()).collect();
        evaluated += poses.len();
        let scored = evaluate(&poses, &seeds);
        // Most probable first, the first of equals first (as `bayes::maximize` takes it); NaN
        // never wins.
        let mut ranked: Vec<(Pose, PreTouch)> = poses
            .into_iter()
            .zip(scored)
            .filter_map(|(p, s)| s.filter(|s| !s.probability.is_nan()).map(|s| (p, s)))
            .collect();
        ranked.sort_by(|a, b| b.1.probability.total_cmp(&a.1.probability));
        let better =
            ranked.into_iter().take_while(|(_, s)| best.as_ref().is_none_or(|b| s.probability > b.1.probability));
        for (pose, pre) in better.take(REACH_TRIES) {
            if reaches(&pre) {
                *best = Some((pose, pre));
                return;
            }
            unreached += 1;
        }
    };
    // 1. Coarse: top grasps over the box's footprint, then, when tilts are allowed, as many
    // tilted pinches from any side (so that the top grasps found are those of a top search).
    let heights = (bottom_z, top_z);
    let top: Vec<Pose> = (0..options.coarse_samples).map(|_| Pose::draw_top(&h, heights, &mut rng)).collect();
    consider(top, &mut rng, &mut best);
    if options.max_tilt_rad > 0.0 {
        let tilted: Vec<Pose> = (0..options.coarse_samples)
            .filter_map(|_| Pose::draw_tilted(&h, top_z, width, options, &mut rng))
            .collect();
        consider(tilted, &mut rng, &mut best);
    }
    let mut stages = [0.0; 4];
    stages[0] = best.as_ref().map_or(0.0, |b| b.1.probability);
    // 2. Fine: in the fingertips' plane (the tool's x and z) around the best, and a little yaw.
    if let Some((centre, _)) = best.clone() {
        let fine: Vec<Pose> = (0..options.fine_samples)
            .filter_map(|_| {
                let step = [
                    rng.random_range(-0.01..=0.01),
                    rng.random_range(-0.01..=0.01),
                    rng.random_range(-0.15..=0.15),
                    if options.max_tilt_rad > 0.0 { rng.random_range(-0.15..=0.15) } else { 0.0 },
                ];
                centre.nudged(step, &h, heights, width, options)
            })
            .collect();
        consider(fine, &mut rng, &mut best);
    }
    stages[1] = best.as_ref().map_or(0.0, |b| b.1.probability);
    // 3. Simulated annealing from the best, one neighbour at a time, cooling geometrically.
    if let Some((mut current, mut current_pre)) = best.clone() {
        let mut temperature = 0.1;
        for _ in 0..options.annealing_steps {
            let step = [
                rng.random_range(-0.004..=0.004),
                rng.random_range(-0.004..=0.004),
                rng.random_range(-0.05..=0.05),
                if options.max_tilt_rad > 0.0 { rng.random_range(-0.05..=0.05) } else { 0.0 },
            ];
            let Some(next) = current.nudged(step, &h, heights, width, options) else {
                temperature *= 0.85;
                continue;
            };
            evaluated += 1;
            let seed = rng.random();
            if let Some(pre) = score(f, object, &next.tool(object), width, options, seed) {
                let delta = pre.probability - current_pre.probability;
                if delta >= 0.0 || rng.random::<f64>() < (delta / temperature).exp() {
                    current = next;
                    current_pre = pre.clone();
                    if best.as_ref().is_none_or(|b| pre.probability > b.1.probability) {
                        if reaches(&pre) {
                            best = Some((next, pre));
                        } else {
                            unreached += 1;
                        }
                    }
                }
            }
            temperature *= 0.85;
        }
    }
    stages[2] = best.as_ref().map_or(0.0, |b| b.1.probability);
    let Some((_, mut pre)) = best else {
        return Err(if unreached > 0 {
            NoGrasp::NoneReached { evaluated, unreached }
        } else {
            NoGrasp::NoFeasiblePatch { evaluated }
        });
    };
    // 4. The posture loop: equalize the two fingertips' distances, then close to the offset.
    for _ in 0..8 {
        let (d0, d1) = (pre.contacts[0].distance_m, pre.contacts[1].distance_m);
        let target = options.model.offset_m;
        if (d0 - target).abs() < 5e-4 && (d1 - target).abs() < 5e-4 {
            break;
        }
        // Finger 0 sits at +y and closes along -y: moving the tool by -y (d0 - d1)/2 evens them.
        let y = pre.world_from_tool.rotation * Vec3::y();
        let shift = y * (-(d0 - d1) / 2.0);
        let tool =
            Iso3::from_parts((pre.world_from_tool.translation.vector + shift).into(), pre.world_from_tool.rotation);
        let closed = (pre.width_m - (d0 + d1) + 2.0 * target).clamp(0.0, options.max_width_m);
        evaluated += 1;
        let seed = rng.random();
        match score(f, object, &tool, closed, options, seed) {
            Some(next) if reaches(&next) => pre = next,
            _ => break,
        }
    }
    stages[3] = pre.probability;
    Ok(Synthesis { best: pre, evaluated, stages })
}

/// The closing direction of a pre-touch, for reports.
pub fn closing(pre: &PreTouch) -> Dir3 {
    Dir3::new_normalize(pre.world_from_tool.rotation * Vec3::y())
}

/// The point between the fingertips.
pub fn grasp_point(pre: &PreTouch) -> Pt3 {
    Pt3::from(pre.world_from_tool.translation.vector)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(z: f64, tilt: f64) -> Pose {
        Pose { x: 0.0, y: 0.0, z, yaw: 0.3, tilt }
    }

    #[test]
    fn a_tilt_turns_the_approach_from_down_to_level_and_keeps_the_closing_level() {
        for tilt in [0.0, 0.4, std::f64::consts::FRAC_PI_2] {
            let r = pose(0.0, tilt).rotation();
            let (approach, closing) = (r * Vec3::z(), r * Vec3::y());
            assert!((approach.z + tilt.cos()).abs() < 1e-12, "{tilt}: {approach:?}");
            assert!(closing.z.abs() < 1e-12, "{tilt}: {closing:?}");
        }
    }

    #[test]
    fn a_pinch_is_placeable_with_its_palm_outside_the_box_and_its_pads_over_the_table() {
        // A 4 x 4 x 12 cm box: fingers 5 cm long, 16 mm pads, opening 10 cm.
        let h = Vec3::new(0.02, 0.02, 0.06);
        let options = SearchOptions::default();
        let level = std::f64::consts::FRAC_PI_2;
        // From the side, level: the palm 5 cm out, past the 2 cm half side.
        assert!(pose(0.0, level).placeable(&h, 0.1, &options));
        // Low on the side, the pads' corners stand above the table only from 11 mm up.
        assert!(pose(-h.z + 0.012, level).placeable(&h, 0.1, &options));
        assert!(!pose(-h.z + 0.005, level).placeable(&h, 0.1, &options));
        // From above, the palm must clear the top: 5 cm of finger reaches 5 cm down.
        assert!(pose(h.z - 0.04, 0.0).placeable(&h, 0.1, &options));
        assert!(!pose(h.z - 0.06, 0.0).placeable(&h, 0.1, &options));
    }
}
