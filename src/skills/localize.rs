//! Localize: where the base is, from its laser scans matched to the map of the world file
//! (`crate::localize`), written back into the robot's odometry. The skills localize after
//! every base motion (and every 0.4 m of one: [`LOCALIZE_EVERY_M`]), so that what they
//! believe of the base, and of every part they see from it, follows the truth as a real base's
//! localization does; the thesis assumes a localized base throughout (section 3.8) and never
//! says how, so this is ours.
//!
//! A robot with no laser scanner runs on odometry alone: each localization is then a record
//! of the odometry pose only. A robot whose scanners fail, or whose scans match nothing, is
//! lost: the skill fails (`FailureKind::Lost`) rather than go on on an odometry pose nobody
//! checked.

use super::Env;
use super::hsm::{Failure, FailureKind};
use crate::geom::Vec3;
use crate::localize::{self, FloorMap, LocalizeError, Scan};
use crate::parts::World;
use crate::robot::Robot;

/// How far the base travels (metres, or radians turned at 1 m) between localizations within
/// one motion.
pub const LOCALIZE_EVERY_M: f64 = 0.4;

/// One localization, as the skills saw it: for the trace and the summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Localized {
    pub t_s: f64,
    /// The base pose odometry reported before.
    pub odometry: [f64; 3],
    /// What localization found (the pose odometry reports from then on); `None` when the
    /// robot has no scanner and runs on odometry, or when localization failed.
    pub estimate: Option<[f64; 3]>,
    /// Beams that matched the map, of the beams with a return.
    pub matched: usize,
    pub beams: usize,
    /// Why the estimate is partial or missing: a degenerate view, a failure, no scanner.
    pub note: Option<String>,
    /// The robot has no laser scanner: odometry stood, as it always will.
    pub odometry_only: bool,
}

/// The map the base localizes against, and how long localizing took (wall clock; never in
/// a trace, which must be the same on every machine).
#[derive(Clone, Debug)]
pub struct Localizer {
    /// `None` when the robot has no laser scanner.
    map: Option<FloorMap>,
    pub options: localize::Options,
    /// What the skills localized, oldest first; the executor drains it into the trace.
    pub log: Vec<Localized>,
    /// Whether the base has localized (or taken its odometry) at all: a pick or an insert
    /// before any base motion localizes first.
    pub once: bool,
    /// Localizations run and the wall-clock seconds they took, for benchmarks.
    pub count: usize,
    pub wall_s: f64,
}

impl Localizer {
    pub fn new(model: &Robot, world: Option<&World>) -> Localizer {
        let map = match (model.lidars.is_empty(), world) {
            (false, Some(world)) => Some(floor_map(model, world)),
            _ => None,
        };
        Localizer { map, options: localize::Options::default(), log: Vec::new(), once: false, count: 0, wall_s: 0.0 }
    }
}

impl Localized {
    /// A localization that gave no estimate: odometry stood, for the reason `note`.
    fn without_estimate(t_s: f64, odometry: [f64; 3], note: String) -> Localized {
        Localized { t_s, odometry, estimate: None, matched: 0, beams: 0, note: Some(note), odometry_only: false }
    }
}

/// The map at the scanners' height: the footprint of every solid of the world file that
/// stands across a height some scanner scans at (the table, the obstacles), and the room's
/// walls. Footprints are the solids' outlines seen from above, which is their section for
/// solids that stand upright (a box, a standing cylinder); a tilted solid's section at the
/// scanners' height would be smaller.
pub fn floor_map(model: &Robot, world: &World) -> FloorMap {
    let values = crate::placement::open_hand_values(model);
    let poses = model.link_poses(&values);
    let root = poses[model.root.0 as usize];
    let heights: Vec<f64> =
        model.lidars.iter().map(|l| (root.inverse() * poses[l.link.0 as usize]).translation.z).collect();
    let t = &world.table;
    let table = crate::geom::shape::Shape::Box { half_extents_m: t.size_m * 0.5 };
    let table_pose = crate::geom::Iso3::translation(t.center_xy_m[0], t.center_xy_m[1], 0.5 * t.size_m.z);
    let mut segments = Vec::new();
    for (pose, shape) in
        std::iter::once((&table_pose, &table)).chain(world.obstacles.iter().map(|o| (&o.world_from_obstacle, &o.shape)))
    {
        let up = crate::geom::Dir3::new_normalize(pose.rotation.inverse() * Vec3::z());
        let (lo, hi) = shape.support_interval(&up);
        let (lo, hi) = (lo + pose.translation.z, hi + pose.translation.z);
        if heights.iter().any(|h| (lo..=hi).contains(h)) {
            segments.extend(FloorMap::polygon(&crate::geom::shape::footprint(shape, pose)));
        }
    }
    if let Some(room) = &world.room {
        segments.extend(FloorMap::polygon(&room.corners));
    }
    FloorMap::from_segments(segments)
}

/// Localize: the robot's scans matched to the map from where odometry puts the base; the
/// estimate becomes the odometry pose. A degenerate view (one straight wall) corrects what it
/// can and says so; a failed one fails the skill.
pub fn localize(env: &mut Env) -> Result<(), Failure> {
    let q = env.robot.configuration();
    let odometry = [q[0], q[1], q[2]];
    let t_s = env.robot.now_s();
    let Some(map) = &env.localizer.map else {
        env.localizer.once = true;
        let record = Localized::without_estimate(t_s, odometry, "no laser scanner: odometry only".into());
        env.localizer.log.push(Localized { odometry_only: true, ..record });
        return Ok(());
    };
    let lost = |env: &mut Env, why: String| {
        let failure = Failure::new(FailureKind::Lost, format!("the base cannot localize: {why}"));
        env.localizer.log.push(Localized::without_estimate(t_s, odometry, why));
        failure
    };
    let readings = match env.robot.scans() {
        Ok(s) => s,
        Err(fault) => return Err(lost(env, fault.to_string())),
    };
    let scans = scans_in_base(env.model, &q, &readings);
    let started = std::time::Instant::now();
    let result = localize::localize(map, &scans, odometry, &env.localizer.options);
    env.localizer.wall_s += started.elapsed().as_secs_f64();
    env.localizer.count += 1;
    let (estimate, note) = match result {
        Ok(e) => (e, None),
        Err(LocalizeError::Degenerate { partial, along }) => (*partial, Some(format!("degenerate along {along}"))),
        Err(e) => return Err(lost(env, e.to_string())),
    };
    env.robot.set_odometry(estimate.pose);
    env.localizer.once = true;
    env.localizer.log.push(Localized {
        t_s,
        odometry,
        estimate: Some(estimate.pose),
        matched: estimate.matched,
        beams: estimate.beams,
        note,
        odometry_only: false,
    });
    env.belief.fit_base_clearance(env.model, &env.robot.configuration());
    Ok(())
}

/// Localizes unless the base already has (after every base motion it does): what a pick or
/// an insert calls first.
pub fn localized(env: &mut Env) -> Result<(), Failure> {
    if env.localizer.once { Ok(()) } else { localize(env) }
}

/// The readings as scans from scanners placed on the base: each scanner's planar pose in the
/// base frame at configuration `q` (a scanner on the arm moves with it), its beams with a
/// return.
fn scans_in_base(model: &Robot, q: &[f64], readings: &[crate::backend::LaserScan]) -> Vec<Scan> {
    let mut at_origin = q.to_vec();
    at_origin[..3].copy_from_slice(&[0.0; 3]);
    let mut values = model.zero_values();
    model.set_chain_config(&mut values, &at_origin);
    let poses = model.link_poses(&values);
    readings
        .iter()
        .filter_map(|reading| {
            let lidar = model.lidars.get(reading.lidar)?;
            let pose = poses[lidar.link.0 as usize];
            let x_axis = pose.rotation * Vec3::x();
            let beams =
                reading.ranges.iter().enumerate().filter_map(|(i, r)| r.map(|r| (lidar.beam_angle(i), r))).collect();
            Some(Scan {
                base_from_scanner: [pose.translation.x, pose.translation.y, x_axis.y.atan2(x_axis.x)],
                beams,
                noise_m: lidar.noise_m,
            })
        })
        .collect()
}
