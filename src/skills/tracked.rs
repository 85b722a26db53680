//! P.T, Pick Tracked (thesis chapter 5): a light upright roll whose radius and place are
//! known only through a noisy sensor, grasped by closing the loop (figure 5.1, Alg. 1).
//!
//! - Estimate object: the head camera finds the roll and cuts its depth image to a scan at
//!   half the roll's height; the EKF of section 5.5.1 starts from that.
//! - Plan pre-grasp: the circle synthesis of section 5.5.2 (eq. 5.15) on the posterior gives
//!   a pre-touch pinch from the robot's side; the pre-grasp pose lies 10 cm back along the
//!   approach, reached by base and arm together.
//! - Grasp motion phase: the arm alone follows a Cartesian DMP (section 5.4.1) from the
//!   pre-grasp to the pre-touch pose, through redundancy resolution (eq. 5.7). In the closed
//!   loop every control cycle takes a hand-camera scan, runs the EKF's prediction (the
//!   sensor's own motion) and update, refines the pinch on the new posterior (Alg. 1: u_i* =
//!   argmax φ_i(u_i, u_{i-1}*), warm-started from u_{i-1}*) and moves the DMP's goal to it;
//!   the fingers follow the refined opening. The two open-loop methods of figure 5.15 plan
//!   the pinch once at the pre-grasp (one with the same uncertainty-aware synthesis, one from
//!   a random approach direction) and follow the DMP without updates.
//! - Force closure phase: arm and gripper together (section 5.4.3) on a coupled DMP whose
//!   two channels, the fingers' width and a 1 cm lift, share one phase; the lift through
//!   eq. 5.7, the finger group through command allocation, stopped once its tactile pressure
//!   passes the threshold. Held means both pads squeeze the roll. Then lift, place back,
//!   release and back off, as P.U does.
//!
//! Every failure ends the skill with the robot stopped and a reason: the roll out of the
//! hand camera's view, a scan with no segment, an EKF whose covariance stops being positive
//! definite, a pre-touch the arm cannot follow.

use super::gripper::PRESSURE_THRESHOLD_KPA;
use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::{self, raised, tool_pose};
use super::object::{back_off, camera_index, lift_held, place_held_back, release_held, world_from_camera};
use super::{Env, PRE_GRASP_M, infeasible};
use crate::assembly::ObjectId;
use crate::backend::Grip;
use crate::bayes;
use crate::control::dmp::{CartesianDmp, CoupledDmp, DmpConfig, STEP_S, approach_reference};
use crate::control::redundancy::{
    AllocationOptions, ControlError, FingerCommand, FingerGroup, RedundancyOptions, Twist, allocate, resolve,
};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Rot3, Vec3};
use crate::grasp::criteria::SuccessModel;
use crate::kinematics::{Cost, JointLimitAvoidance, Manipulability, Mode};
use crate::perception::tracker::{self, CircleTracker, ProcessNoise, ScanPlane, SegmentRules, TofNoise};
use crate::perception::{DepthCamera, DepthImage};
use crate::placement::sample::Constraints;
use crate::planning::{self, ObjectKind, Trajectory};
use crate::synthesis::circle::{
    self, CircleModel, CirclePosterior, FingerPair, IntegrationGrid, NelderMeadOptions, ParallelGripper2d,
    SynthesisOptions, Tipping,
};
use nalgebra::{Matrix2, Matrix3, Point2};
use rand::Rng;

/// How P.T chooses its pre-touch (the three methods of figure 5.15).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tracking {
    /// Closed loop with uncertainty: the pinch follows the posterior every control cycle.
    ClosedLoop,
    /// Open loop: the same uncertainty-aware pinch, computed once at the pre-grasp.
    OpenLoop,
    /// Open loop from a random approach direction, the fingers open wide round the mean.
    OpenLoopRandom,
}

impl Tracking {
    pub const ALL: [Tracking; 3] = [Tracking::ClosedLoop, Tracking::OpenLoop, Tracking::OpenLoopRandom];

    pub fn label(self) -> &'static str {
        match self {
            Tracking::ClosedLoop => "closed loop, uncertainty-aware",
            Tracking::OpenLoop => "open loop, uncertainty-aware",
            Tracking::OpenLoopRandom => "open loop, random approach",
        }
    }
}

/// The pinch being headed for: fingertip centres in the world's x-y plane at `height_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinch {
    pub fingers: FingerPair,
    pub height_m: f64,
    /// P(S|G, Z) by eq. 5.15 on the posterior it was computed on.
    pub probability: f64,
    /// That posterior's mean centre: the pinch moves with the estimate.
    pub about: Point2<f64>,
}

/// What the states of one P.T share.
#[derive(Clone, Debug)]
pub struct TrackedContext {
    pub object: ObjectId,
    pub lift_m: f64,
    /// Where the roll stands: its foot, and its height over the table.
    pub foot: Option<Pt3>,
    pub height_m: Option<f64>,
    /// The EKF, in the planar sensor frame of its last scan (`sensor`, in the world).
    pub tracker: Option<CircleTracker>,
    pub sensor: Option<Iso3>,
    pub pinch: Option<Pinch>,
    pub goal: Option<Vec<f64>>,
    pub pre_grasp: Option<Iso3>,
    /// The estimate in the planning scene.
    pub in_scene: Option<planning::ObjectId>,
    /// The configurations the grasp motion went through, every sub-step: the way back out.
    pub approach_path: Vec<Vec<f64>>,
    /// Goal updates the grasp motion made, and scans that found no segment.
    pub updates: u32,
    pub missed_scans: u32,
    /// How far apart the fingers were last sent, and how high the force-closure motion
    /// lifted the roll.
    pub width_m: f64,
    pub lifted_m: f64,
}

impl TrackedContext {
    pub fn new(object: ObjectId, lift_m: f64) -> TrackedContext {
        TrackedContext {
            object,
            lift_m,
            foot: None,
            height_m: None,
            tracker: None,
            sensor: None,
            pinch: None,
            goal: None,
            pre_grasp: None,
            in_scene: None,
            approach_path: Vec::new(),
            updates: 0,
            missed_scans: 0,
            width_m: 0.0,
            lifted_m: 0.0,
        }
    }
}

/// The seconds of one control cycle: a scan, an EKF step and a refined pinch each.
const CYCLE_S: f64 = 0.1;
/// The grasp motion's reference lasts this long; the DMP may take up to three times as long.
const APPROACH_S: f64 = 2.5;
/// The arm follows the DMP in sub-steps of this length (eq. 5.7 at each).
const SUB_STEP_S: f64 = 0.01;
/// Gain of the feedback that pulls the tool back onto the DMP's pose (1/s).
const TRACKING_GAIN: f64 = 5.0;
/// The pre-touch counts as reached within these.
const REACHED_M: f64 = 0.002;
const REACHED_RAD: f64 = 0.035;
/// Inside the hand camera's near range plus this, the roll is no longer tracked.
const NEAR_MARGIN_M: f64 = 0.02;
/// Scans in a row without the roll before the grasp motion gives up.
const MAX_MISSED_SCANS: u32 = 5;
/// The search box around the detected foot where the head camera's points count as the roll.
const NEAR_FOOT_M: f64 = 0.08;
/// The force-closure motion's reference: the fingers close over its first 60%, the lift
/// rises by `PRE_LIFT_M` over the rest.
const CLOSE_S: f64 = 1.2;
const CLOSING_SHARE: f64 = 0.6;
const PRE_LIFT_M: f64 = 0.01;
/// The fingers are sent this far past the narrowest roll the posterior allows (3 sigma): the
/// pressure stop ends the closing where the roll really is.
const CLOSE_PAST_M: f64 = 0.01;
/// How fast the fingers open or close (m/s of their distance apart).
const FINGER_SPEED_M_S: f64 = 0.1;
/// The Coulomb friction P.T assumes between a roll and the table: pushed from higher than
/// r / mu, a roll tilts rather than slides.
const TABLE_FRICTION: f64 = 0.5;

/// How high over the table the fingers take (and the scan cuts) a roll `height_m` tall: the
/// thesis takes half its height; we go up to 3 cm below its top (at most three quarters of
/// it), which keeps the wrist and the hand camera clear of the table on a side grasp. The
/// roll is a cylinder, so the height does not change the pinch.
fn grasp_height(height_m: f64) -> f64 {
    (height_m - 0.03).clamp(0.5 * height_m, 0.75 * height_m)
}

/// The time-of-flight noise the EKF assumes for `camera`: its depth noise as the floor (which
/// also covers the tangent points' bias, see `perception::tracker`), growing with the square
/// of the range, and two pixels of bearing.
fn noise_of(env: &Env, camera: usize) -> TofNoise {
    let c = &env.model.cameras[camera];
    TofNoise { range_sigma_m: c.noise_m + 0.002, range_sigma_per_m2: c.noise_m, bearing_sigma_rad: 2.0 / c.fx }
}

const PROCESS: ProcessNoise =
    ProcessNoise { position_sigma_m: 0.0005, position_sigma_per_m: 0.01, radius_sigma_m: 0.0 };

/// A scan of `image` at the roll's half height, in the planar frame of `camera`.
fn scan_of(env: &Env, cx: &TrackedContext, camera: usize, image: &DepthImage) -> Result<tracker::Scan, Failure> {
    let (foot, height) = (cx.foot.unwrap_or_default(), cx.height_m.unwrap_or(0.1));
    let sensor = DepthCamera::of(&env.model.cameras[camera]);
    let plane = ScanPlane::for_camera(&sensor, foot.z + grasp_height(height), 0.004);
    Ok(tracker::scan(image, &sensor, &world_from_camera(env, camera), &plane)?)
}

/// Estimate object: the head camera's detection, the roll's height from its depth image, and
/// the EKF started on the head's scan at half that height.
pub fn estimate_object(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let head = camera_index(env, false, "P.T")?;
    let camera_from_foot = env.robot.detect_object(cx.object, head)?;
    let world_from_head = world_from_camera(env, head);
    let foot = world_from_head * camera_from_foot;
    let image = env.robot.depth_image(head)?;
    let sensor = DepthCamera::of(&env.model.cameras[head]);
    let mut top = f64::NEG_INFINITY;
    for j in 0..image.height {
        for i in 0..image.width {
            let d = f64::from(image.at(i, j));
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            let p = world_from_head * Pt3::from(sensor.pixel_ray(i, j) * d);
            if (p.x - foot.x).hypot(p.y - foot.y) < NEAR_FOOT_M && p.z > foot.z + 0.005 {
                top = top.max(p.z);
            }
        }
    }
    if !top.is_finite() {
        return Err(Failure::new(
            FailureKind::NotDetected,
            format!("the head camera sees nothing standing where `{}` was detected", env.asm.object(cx.object).name),
        ));
    }
    cx.foot = Some(foot);
    cx.height_m = Some(top - foot.z);
    let scan = scan_of(env, cx, head, &image)?;
    let sensor_from_world = scan.world_from_sensor.inverse();
    let prior_centre = sensor_from_world * foot;
    let prior = tracker::Circle { x_m: prior_centre.x, y_m: prior_centre.y, r_m: 0.025 };
    let p0 = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.03f64.powi(2), 0.03f64.powi(2), 0.015f64.powi(2)));
    let mut ekf = CircleTracker::new(&prior, &p0, PROCESS, noise_of(env, head))?;
    // A head scan with no segment leaves the detection's prior.
    match ekf.track(&scan, &SegmentRules::default()) {
        Ok(_) | Err(tracker::TrackerError::NoSegment) | Err(tracker::TrackerError::TooFewPoints { .. }) => {}
        Err(e) => return Err(e.into()),
    }
    cx.tracker = Some(ekf);
    cx.sensor = Some(scan.world_from_sensor);
    Ok(())
}

/// The posterior in the world frame: the EKF's state moved out of its sensor frame.
fn posterior(cx: &TrackedContext) -> Result<CirclePosterior, Failure> {
    let (ekf, sensor) = (cx.tracker.as_ref(), cx.sensor.as_ref());
    let (Some(ekf), Some(sensor)) = (ekf, sensor) else { return Err(infeasible("the roll was not estimated")) };
    let c = ekf.circle();
    let centre = sensor * Pt3::new(c.x_m, c.y_m, 0.0);
    let yaw = {
        let x = sensor.rotation * Vec3::x();
        x.y.atan2(x.x)
    };
    let r = Matrix2::new(yaw.cos(), -yaw.sin(), yaw.sin(), yaw.cos());
    let p = ekf.covariance();
    let xy = r * p.fixed_view::<2, 2>(0, 0) * r.transpose();
    let xr = r * p.fixed_view::<2, 1>(0, 2);
    let mut covariance = Matrix3::zeros();
    covariance.fixed_view_mut::<2, 2>(0, 0).copy_from(&xy);
    covariance.fixed_view_mut::<2, 1>(0, 2).copy_from(&xr);
    covariance.fixed_view_mut::<1, 2>(2, 0).copy_from(&xr.transpose());
    covariance[(2, 2)] = p[(2, 2)];
    // Exactly symmetric: the rotation leaves rounding in the off-diagonal pairs.
    let covariance = 0.5 * (covariance + covariance.transpose());
    CirclePosterior::new([centre.x, centre.y, c.r_m], covariance)
        .map_err(|e| infeasible(format!("the posterior is not usable: {e}")))
}

/// The circle synthesis's model of the gripper and of the roll: once the head camera has
/// measured the roll's height, a pinch that would push it over fails (`circle::Tipping`).
fn circle_model(env: &Env, cx: &TrackedContext) -> CircleModel {
    let max_opening_m = env.model.gripper.as_ref().map_or(0.0, |g| g.max_width_m);
    let fingertip_radius_m = 0.5 * crate::synthesis::oracle::Fingers::default().thickness_m;
    let tipping = cx.height_m.map(|height_m| Tipping {
        height_m,
        push_height_m: grasp_height(height_m),
        friction: TABLE_FRICTION,
    });
    CircleModel {
        gripper: ParallelGripper2d { max_opening_m, fingertip_radius_m },
        criteria: SuccessModel::default(),
        tipping,
    }
}

/// The tool pose of a pinch: between the fingertips at the pinch's height, closing along the
/// tool's y, approaching horizontally (z) from the side `from` is on, the tool's x up (the
/// hand camera rides on the palm's +x, so it looks at the roll from above its middle instead
/// of scraping the table). Returns the pose and the opening.
fn tool_of(pinch: &Pinch, model: &CircleModel, from: &Pt3) -> (Iso3, f64) {
    let mid = pinch.fingers.midpoint();
    let closing = pinch.fingers.right - pinch.fingers.left;
    let across = Vec3::new(closing.x, closing.y, 0.0).normalize();
    let mut z = Vec3::z().cross(&across);
    if z.dot(&Vec3::new(mid.x - from.x, mid.y - from.y, 0.0)) < 0.0 {
        z = -z;
    }
    // x = y × z = up: y = z × x.
    let x = Vec3::z();
    let y = z.cross(&x);
    let rotation = Rot3::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]));
    let pose = Iso3::from_parts(Vec3::new(mid.x, mid.y, pinch.height_m).into(), rotation);
    (pose, pinch.fingers.opening_m(&model.gripper).clamp(0.0, model.gripper.max_opening_m))
}

/// The pinch by the method: eq. 5.15 maximized on the posterior, or a random approach
/// direction with the fingers wide open round the mean.
fn plan_pinch(env: &mut Env, cx: &TrackedContext, height_m: f64) -> Result<Pinch, Failure> {
    let model = circle_model(env, cx);
    let posterior = posterior(cx)?;
    match env.tracking {
        Tracking::OpenLoopRandom => {
            let mean = posterior.mean();
            let angle = env.rng.random_range(0.0..std::f64::consts::PI);
            let half = 0.5 * model.gripper.max_opening_m + model.gripper.fingertip_radius_m;
            let fingers = FingerPair::centred(mean.center, angle, half);
            let grid = IntegrationGrid::new(&posterior, 8)?;
            let probability = circle::marginal_success(&model, &grid, &fingers).unwrap_or(0.0);
            Ok(Pinch { fingers, height_m, probability, about: mean.center })
        }
        Tracking::ClosedLoop | Tracking::OpenLoop => {
            let options = SynthesisOptions { nodes_per_axis: 8, ..SynthesisOptions::default() };
            let found = circle::synthesize(&model, &posterior, &options)
                .map_err(|e| infeasible(format!("no pinch for the roll: {e}")))?;
            Ok(Pinch { fingers: found.best, height_m, probability: found.probability, about: posterior.mean().center })
        }
    }
}

/// Plan pre-grasp: the pinch on the head camera's posterior, and a configuration of base and
/// arm at the pre-grasp pose from which the arm alone reaches the pre-touch pose; the estimate
/// joins the planning scene.
pub fn plan_pre_grasp(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let foot = cx.foot.ok_or_else(|| infeasible("the roll was not estimated"))?;
    let height = cx.height_m.unwrap_or(0.1);
    let pinch = plan_pinch(env, cx, foot.z + grasp_height(height))?;
    let model = circle_model(env, cx);
    let start = env.robot.configuration();
    let base = Pt3::new(start[0], start[1], 0.0);
    let (pre_touch, _) = tool_of(&pinch, &model, &base);
    let pre_grasp = pre_touch * Iso3::translation(0.0, 0.0, -PRE_GRASP_M);
    // The estimate, two sigma wide, as an obstacle on the way to the pre-grasp.
    let posterior = posterior(cx)?;
    let mean = posterior.mean();
    let sigma = posterior.std_m();
    let shape = Shape::Cylinder {
        radius_m: (mean.radius_m + 2.0 * sigma[0].max(sigma[1]) + 2.0 * sigma[2]).max(0.005),
        half_height_m: 0.5 * height,
    };
    if let Some(id) = cx.in_scene.take() {
        env.belief.scene.remove(id);
    }
    let name = format!("{} (estimate)", env.asm.object(cx.object).name);
    let centre = Iso3::translation(mean.center.x, mean.center.y, foot.z + 0.5 * height);
    cx.in_scene = Some(env.belief.scene.add(&name, ObjectKind::Part, &shape, planning::lifted(centre))?);
    // Best where the arm alone also reaches the pre-touch, the fingers round the estimate
    // (the grasp motion then ends near a configuration known to be free); else any.
    let scene = near_roll_scene(env, cx);
    let mut found = Err(Default::default());
    for approach in [Some(pre_touch), None] {
        let constraints =
            Constraints { world_from_tcp: pre_grasp, look_at: foot, scene: &scene, approach, clearance_m: 0.0 };
        env.sampler.reseed(env.rng.random());
        found = env.sampler.sample(&constraints, &start, &mut env.rng);
        if found.is_ok() {
            break;
        }
    }
    let q = found.map_err(|why: crate::placement::sample::Rejections| {
        infeasible(format!("no configuration at the pre-grasp of the roll ({why})"))
    })?;
    cx.goal = Some(q);
    cx.pre_grasp = Some(pre_grasp);
    cx.pinch = Some(pinch);
    Ok(())
}

/// The belief's scene with the hand allowed to touch the roll's estimate: it closes round
/// it, and the estimate is wider than the roll by two sigma. (What really touches the roll
/// the simulator decides, pushing or tipping it.)
fn near_roll_scene(env: &Env, cx: &TrackedContext) -> planning::Scene {
    let mut scene = env.belief.scene.clone();
    if let Some(id) = cx.in_scene {
        for link in hand_links(env.model) {
            scene.allow(planning::Entity::Link(link), planning::Entity::Object(id), env.model);
        }
    }
    scene
}

/// The hand: the links rigidly joined to the arm's tip (palm, camera, tool frame) and the
/// fingers with what rides on them.
fn hand_links(model: &crate::robot::Robot) -> Vec<crate::robot::LinkId> {
    let mut hand = model.finger_links();
    let mut root = model.chain.arm.tip;
    while let Some(j) = model.joints.iter().find(|j| j.child == root && !j.kind.is_movable()) {
        root = j.parent;
    }
    let mut rigid = vec![root];
    let mut k = 0;
    while k < rigid.len() {
        let parent = rigid[k];
        for j in model.joints.iter().filter(|j| j.parent == parent && !j.kind.is_movable()) {
            if !rigid.contains(&j.child) {
                rigid.push(j.child);
            }
        }
        k += 1;
    }
    for link in rigid {
        if !hand.contains(&link) {
            hand.push(link);
        }
    }
    hand
}

/// Pre-grasp phase: base and arm together to the pre-grasp, the hand allowed near the
/// roll's (widened) estimate.
pub fn pre_grasp_phase(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let goal = cx.goal.clone().ok_or_else(|| infeasible("no pre-grasp configuration was planned"))?;
    move_near_roll(env, cx, &goal)
}

/// A planned joint motion to `goal` in the scene where the hand may touch the roll's
/// estimate; the belief's own scene is left as it was.
fn move_near_roll(env: &mut Env, cx: &TrackedContext, goal: &[f64]) -> Outcome {
    let near = near_roll_scene(env, cx);
    let kept = std::mem::replace(&mut env.belief.scene, near);
    let moved = motion::move_to(env, goal);
    env.belief.scene = kept;
    moved
}

/// Control gripper pre-touch: the fingers to the pinch's opening.
pub fn control_gripper_pre_touch(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let pinch = cx.pinch.ok_or_else(|| infeasible("no pinch was planned"))?;
    let (_, width_m) = tool_of(&pinch, &circle_model(env, cx), &Pt3::origin());
    env.robot.grip(Grip::Preshape { width_m })?;
    cx.width_m = width_m;
    Ok(())
}

/// One EKF step on a hand-camera scan: the prediction by the sensor's motion since the last
/// scan, the update with the roll's tangent points. Once the roll is predicted nearer than
/// the camera's near range (plus a margin), the estimate is kept as it is: the camera no
/// longer sees it.
fn track(env: &mut Env, cx: &mut TrackedContext, hand: usize) -> Outcome {
    let image = env.robot.depth_image(hand)?;
    let scan = scan_of(env, cx, hand, &image)?;
    let near_m = env.model.cameras[hand].range_m.0 + NEAR_MARGIN_M;
    let (Some(ekf), Some(previous)) = (cx.tracker.as_mut(), cx.sensor) else {
        return Err(infeasible("the roll was not estimated"));
    };
    let ego = tracker::ego_motion(&previous, &scan.world_from_sensor);
    ekf.predict(&ego)?;
    cx.sensor = Some(scan.world_from_sensor);
    let c = ekf.circle();
    if c.x_m.hypot(c.y_m) - c.r_m < near_m {
        return Ok(());
    }
    ekf.noise = noise_of(env, hand);
    match ekf.track(&scan, &SegmentRules::default()) {
        Ok(_) => {
            cx.missed_scans = 0;
            Ok(())
        }
        Err(tracker::TrackerError::NoSegment | tracker::TrackerError::TooFewPoints { .. })
            if cx.missed_scans + 1 < MAX_MISSED_SCANS =>
        {
            cx.missed_scans += 1;
            Ok(())
        }
        Err(e @ (tracker::TrackerError::NoSegment | tracker::TrackerError::TooFewPoints { .. })) => Err(Failure::new(
            FailureKind::NotDetected,
            format!("the hand camera lost the roll ({MAX_MISSED_SCANS} scans in a row: {e})"),
        )),
        Err(e) => Err(e.into()),
    }
}

/// Alg. 1's step, u_i* = argmax φ_i(u_i, u_{i-1}*): the pinch refined on the current
/// posterior by Nelder-Mead from the last one, first moved as far as the estimate moved
/// (the hand camera's first scans may find the roll centimetres from where the head camera
/// and odometry had it, where the old pinch scores nothing and gives the search no slope).
/// φ_i ties u_i to u_{i-1}: the pinch may move and open or close, but keeps its closing
/// direction, since turning the fingers while they close in on the roll sweeps them through
/// it (and the hand camera off it).
fn refine(env: &Env, cx: &mut TrackedContext) -> Outcome {
    let Some(pinch) = cx.pinch else { return Err(infeasible("no pinch was planned")) };
    let model = circle_model(env, cx);
    let posterior = posterior(cx)?;
    let about = posterior.mean().center;
    let grid = IntegrationGrid::new(&posterior, 8)?;
    let angle = pinch.fingers.closing_rad();
    let fingers_of = |g: &[f64; 3]| FingerPair::centred(Point2::new(g[0], g[1]), angle, g[2]);
    model.check()?;
    // φ_i of eq. 2.23, the factor eq. 2.24 multiplies: the posterior after this cycle's scan
    // carries P(z_i|u_{i-1}, X) P(X); P.T has no task constraint, so P(C=1|u_i, t) = 1.
    let p_of = |g: &[f64; 3]| {
        let success = |c: &circle::Circle, f: &FingerPair| circle::success_probability(&model, c, f);
        bayes::temporal_factor(&grid, success, |_| 1.0, &fingers_of(g))
    };
    let mid = pinch.fingers.midpoint() + (about - pinch.about);
    let start = [mid.x, mid.y, 0.5 * pinch.fingers.span_m()];
    let options = NelderMeadOptions { max_evaluations: 60, ..NelderMeadOptions::default() };
    let found = circle::nelder_mead(|g| -p_of(g), start, [0.003; 3], &options);
    let (best, probability) =
        if -found.value >= p_of(&start) { (found.x, -found.value) } else { (start, p_of(&start)) };
    cx.pinch = Some(Pinch { fingers: fingers_of(&best), probability, about, ..pinch });
    Ok(())
}

/// Grasp motion phase: the arm alone along the DMP to the pre-touch pose; in the closed loop
/// with a scan, an EKF step and a refined goal every control cycle.
pub fn grasp_motion_phase(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let hand = camera_index(env, true, "P.T")?;
    let model = circle_model(env, cx);
    let pinch = cx.pinch.ok_or_else(|| infeasible("no pinch was planned"))?;
    let start = env.robot.configuration();
    let base = Pt3::new(start[0], start[1], 0.0);
    let (pre_touch, _) = tool_of(&pinch, &model, &base);
    let here = tool_pose(env);
    let via = Iso3::from_parts(
        ((here.translation.vector + pre_touch.translation.vector) * 0.5).into(),
        here.rotation.slerp(&pre_touch.rotation, 0.5),
    );
    let reference = approach_reference(&here, &via, &pre_touch, APPROACH_S, STEP_S)?;
    let mut dmp = CartesianDmp::learn(&reference, STEP_S, &DmpConfig::default())?;
    let limits = JointLimitAvoidance { alpha: 1.0, soft_fraction: 0.1 };
    let comfort = Manipulability { weight: 0.5 };
    let costs: Vec<&dyn Cost> = vec![&limits, &comfort];
    let options = RedundancyOptions { mode: Mode::ArmOnly, ..RedundancyOptions::default() };
    let allocation = AllocationOptions { step_s: SUB_STEP_S, pressure_threshold_kpa: f64::INFINITY };
    let scene = near_roll_scene(env, cx);
    let mut checker = scene.checker(env.model);
    let mut values = crate::placement::open_hand_values(env.model);
    let mut q = start;
    let mut elapsed = 0.0;
    let steps_per_sub = (SUB_STEP_S / STEP_S).round() as usize;
    let subs_per_cycle = (CYCLE_S / SUB_STEP_S).round() as usize;
    loop {
        // The fingers follow the refined pinch's opening, as fast as they go.
        let mut width_rate = 0.0;
        if env.tracking == Tracking::ClosedLoop {
            track(env, cx, hand)?;
            refine(env, cx)?;
            let pinch = cx.pinch.expect("refined above");
            let (goal, width_m) = tool_of(&pinch, &model, &base);
            dmp.set_goal(&goal)?;
            width_rate = ((width_m - cx.width_m) / CYCLE_S).clamp(-FINGER_SPEED_M_S, FINGER_SPEED_M_S);
            cx.updates += 1;
        }
        let mut waypoints = vec![q.clone()];
        for _ in 0..subs_per_cycle {
            for _ in 0..steps_per_sub {
                dmp.step(STEP_S)?;
            }
            let feed = (dmp.linear_velocity(), dmp.angular_velocity());
            let step = control_step(env, &q, &dmp.pose(), feed, &costs, &options, &[], &allocation)
                .map_err(|e| infeasible(format!("the arm cannot follow the approach: {e}")))?;
            // A clamp means the approach asks for more than a joint has.
            if step.clamped {
                return Err(infeasible("the pre-touch pose moved out of the arm's reach (a joint limit) mid-motion"));
            }
            q = step.q;
            waypoints.push(q.clone());
        }
        // Resolved rates know nothing of the table: a cycle that would touch it is not sent.
        env.model.set_chain_config(&mut values, &q);
        if let Some(contact) = checker.first_contact(&values) {
            return Err(infeasible(format!(
                "the approach to the pre-touch would bring {} against {}",
                scene.name(contact.a, env.model),
                scene.name(contact.b, env.model)
            )));
        }
        let felt = env.robot.squeeze(&Trajectory::sampled(waypoints.clone(), SUB_STEP_S), width_rate)?;
        cx.width_m = felt.width_m;
        cx.approach_path.extend(waypoints);
        elapsed += CYCLE_S;
        let (distance, angle) = dmp.distance_to_goal();
        let at = tool_pose(env);
        let off = (at.translation.vector - dmp.goal().translation.vector).norm();
        if distance < REACHED_M && angle < REACHED_RAD && off < 2.0 * REACHED_M {
            return Ok(());
        }
        if elapsed > 3.0 * APPROACH_S {
            return Err(infeasible(format!(
                "the pre-touch pose was not reached in {:.1} s ({:.1} mm off)",
                elapsed,
                off * 1e3
            )));
        }
    }
}

/// One control step on the arm (section 5.4): the twist that follows `target` from where the
/// tool stands at `q` (the feed-forward linear and angular velocity, plus `TRACKING_GAIN`
/// times the error), resolved by eq. 5.7 and split by command allocation (section 5.4.3:
/// the base's command by eq. 3.12, the arm's next positions clamped into its limits, the
/// finger groups' commands), integrated over `SUB_STEP_S`.
#[allow(clippy::too_many_arguments)]
fn control_step(
    env: &Env,
    q: &[f64],
    target: &Iso3,
    (v, w): (Vec3, Vec3),
    costs: &[&dyn Cost],
    options: &RedundancyOptions,
    fingers: &[FingerGroup],
    allocation: &AllocationOptions,
) -> Result<ControlStep, ControlError> {
    let chain = &env.model.chain;
    let at = chain.tip(q);
    let error = target.translation.vector - at.translation.vector;
    let turn = (target.rotation * at.rotation.inverse()).scaled_axis();
    let (v, w) = (v + error * TRACKING_GAIN, w + turn * TRACKING_GAIN);
    let resolution = resolve(chain, q, &Twist::new(v.x, v.y, v.z, w.x, w.y, w.z), costs, options)?;
    let command = allocate(chain, q, &resolution.q_dot, fingers, allocation)?;
    let clamped = (3..q.len())
        .zip(&command.arm_positions_clamped)
        .any(|(k, c)| (q[k] + resolution.q_dot[k] * SUB_STEP_S - c).abs() > 1e-12);
    let b = &command.base;
    let base = crate::robot::virtual_velocity(q[2], [b.v_x_m_s, b.v_y_m_s, b.omega_rad_s]);
    let mut next = q.to_vec();
    for (k, v) in base.iter().enumerate() {
        next[k] += v * SUB_STEP_S;
    }
    next[3..].copy_from_slice(&command.arm_positions_clamped);
    Ok(ControlStep { q: next, gripper: command.gripper, clamped })
}

/// What [`control_step`] sends: the next configuration, the finger groups' commands, and
/// whether a joint's position was clamped at its limit.
struct ControlStep {
    q: Vec<f64>,
    gripper: Vec<FingerCommand>,
    clamped: bool,
}

/// Force closure phase (section 5.4.1 and 5.4.3): arm and gripper together on one coupled
/// DMP, the fingers' width and a small lift sharing its phase. Every sub-step the lift goes
/// through eq. 5.7 (the arm alone), and command allocation sends the finger group its rate
/// unless its tactile pressure has passed the threshold. The roll is held when both pads
/// squeeze it at the end.
pub fn force_closure_phase(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let p = cx.pinch.map_or(0.0, |p| p.probability);
    let max_width_m = circle_model(env, cx).gripper.max_opening_m;
    let posterior = posterior(cx)?;
    let (r, sigma_r) = (posterior.mean().radius_m, posterior.covariance()[(2, 2)].sqrt());
    let shut = (2.0 * (r - 3.0 * sigma_r) - CLOSE_PAST_M).clamp(0.0, cx.width_m);
    let mut dmp = CoupledDmp::learn(&closure_reference(cx.width_m, shut), STEP_S, &DmpConfig::default())?;
    let start_pose = tool_pose(env);
    let limits = JointLimitAvoidance { alpha: 1.0, soft_fraction: 0.1 };
    let costs: Vec<&dyn Cost> = vec![&limits];
    let options = RedundancyOptions { mode: Mode::ArmOnly, ..RedundancyOptions::default() };
    let allocation = AllocationOptions { step_s: SUB_STEP_S, pressure_threshold_kpa: PRESSURE_THRESHOLD_KPA };
    let steps_per_sub = (SUB_STEP_S / STEP_S).round() as usize;
    let mut q = env.robot.configuration();
    let mut pressure_kpa = 0.0;
    let mut tactile = None;
    let mut elapsed = 0.0;
    while elapsed < 2.0 * CLOSE_S && (elapsed < CLOSE_S || dmp.distance_to_goal() > 1e-4) {
        let width_before = dmp.positions()[0];
        for _ in 0..steps_per_sub {
            dmp.step(STEP_S)?;
        }
        let (positions, velocities) = (dmp.positions(), dmp.velocities());
        let (width, lift, lift_rate) = (positions[0], positions[1], velocities[1]);
        // The gripper's one finger group: its eigengrasp coordinate alpha = 1 - width / the
        // widest opening closes it (eq. 4.18 for a parallel gripper). The motion only closes:
        // the DMP's small wobbles about its goal would open a stopped group again.
        let closing_rate = (-(width - width_before) / SUB_STEP_S / max_width_m).max(0.0);
        let group = FingerGroup { alpha_rate_per_s: closing_rate, pressure_kpa };
        // The arm: straight up to the lift.
        let feed = (Vec3::new(0.0, 0.0, lift_rate), Vec3::zeros());
        let step = control_step(env, &q, &raised(&start_pose, lift), feed, &costs, &options, &[group], &allocation)
            .map_err(|e| infeasible(format!("the arm cannot lift the roll: {e}")))?;
        let from = std::mem::replace(&mut q, step.q);
        let width_rate = -step.gripper[0].alpha_rate_per_s() * max_width_m;
        let felt = env.robot.squeeze(&Trajectory::sampled(vec![from, q.clone()], SUB_STEP_S), width_rate)?;
        // A group moves both fingers: it stops once both are pressed.
        pressure_kpa = felt.pressure_kpa[0].min(felt.pressure_kpa[1]);
        tactile = Some(felt);
        elapsed += SUB_STEP_S;
    }
    cx.lifted_m = tool_pose(env).translation.z - start_pose.translation.z;
    let felt = tactile.ok_or_else(|| infeasible("the force-closure motion took no step"))?;
    cx.width_m = felt.width_m;
    let squeezed = super::gripper::both_pressed(&felt);
    if squeezed {
        return Ok(());
    }
    Err(Failure::new(
        FailureKind::Slipped,
        format!(
            "the fingers closed to {:.0} mm without squeezing the roll (the pads read {:.1} and {:.1} kPa; the pinch had P(S)={p:.2})",
            felt.width_m * 1e3,
            felt.pressure_kpa[0],
            felt.pressure_kpa[1]
        ),
    ))
}

/// The force-closure motion's two channels, sampled every DMP step: the fingers' width from
/// `open_m` to `shut_m` over the first `CLOSING_SHARE` of `CLOSE_S`, then the lift from 0 to
/// `PRE_LIFT_M`, each rest to rest (smoothstep).
fn closure_reference(open_m: f64, shut_m: f64) -> [Vec<f64>; 2] {
    let n = (CLOSE_S / STEP_S).round() as usize + 1;
    let smooth = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    };
    let closing_s = CLOSING_SHARE * CLOSE_S;
    let width = (0..n).map(|i| open_m + (shut_m - open_m) * smooth(i as f64 * STEP_S / closing_s)).collect();
    let lift = (0..n).map(|i| PRE_LIFT_M * smooth((i as f64 * STEP_S - closing_s) / (CLOSE_S - closing_s))).collect();
    [width, lift]
}

/// Lift object: up to the step's `lift` over where the roll stood (the force-closure motion
/// has lifted it a little already).
pub fn lift_object(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    lift_held(env, cx.in_scene, (cx.lift_m - cx.lifted_m).max(0.0))
}

/// How far above where it stood P.T lets a roll go: none. The pinch closed on the tracked
/// estimate and lifted the roll straight up, so it hangs where it stood and goes back down onto
/// its foot; a tall light roll let go even 3 mm up lands on its rim and falls (5 of 6 2 cm
/// rolls, measured, against 1 of 6 let go on the table).
const LET_GO_ABOVE_M: f64 = 0.0;

pub fn place_back(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    place_held_back(env, cx.in_scene, cx.lift_m.max(cx.lifted_m), LET_GO_ABOVE_M)
}

/// Release object: the fingers first part slowly, both together, until neither pad presses
/// the roll (what the tactile sensors read), then open all the way (a pinch refined on an
/// estimate smaller than the roll may be narrower than the roll; opening to it would push
/// the roll over). Opened at once, the pad that leaves last springs the light roll over:
/// squeezed with 20 N, a pad stands 1 mm into a 5 g roll and pushed it with 2 N as it left.
pub fn release_object(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    let here = env.robot.configuration();
    let still = Trajectory::sampled(vec![here.clone(), here], SUB_STEP_S);
    let mut unloading_s = 0.0;
    while unloading_s < UNLOAD_MAX_S {
        let felt = env.robot.squeeze(&still, UNLOAD_RATE_M_S)?;
        unloading_s += SUB_STEP_S;
        if felt.pressure_kpa.iter().all(|p| *p < UNLOADED_KPA) {
            break;
        }
    }
    let width_m = circle_model(env, cx).gripper.max_opening_m;
    release_held(env, cx.in_scene, width_m)
}

/// How fast the fingers part to unload the pads before a release, m/s; at most how long; and
/// the pressure under which a pad no longer presses, kPa (the sensors' 50 kPa is the
/// gripper's 20 N).
const UNLOAD_RATE_M_S: f64 = 0.005;
const UNLOAD_MAX_S: f64 = 0.5;
const UNLOADED_KPA: f64 = 0.5;

/// Move to pre-grasp: back out the way the grasp motion came in (its configurations in
/// reverse, which were checked free on the way in), from where the arm stands now.
pub fn move_to_pre_grasp_linear(env: &mut Env, cx: &mut TrackedContext) -> Outcome {
    if cx.approach_path.is_empty() {
        return back_off(env, cx.in_scene, cx.pre_grasp);
    }
    let here = env.robot.configuration();
    let end = cx.approach_path.last().cloned().unwrap_or_else(|| here.clone());
    // Lifting and putting back may leave the arm a little off the path's end: join it first.
    if here.iter().zip(&end).any(|(a, b)| (a - b).abs() > 1e-3) {
        // The hand starts round the roll's estimate: the join may touch it.
        move_near_roll(env, cx, &end)?;
    }
    let path: Vec<Vec<f64>> = cx.approach_path.iter().rev().cloned().collect();
    motion::follow(env, &Trajectory::sampled(path, SUB_STEP_S))
}
