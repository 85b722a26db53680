//! P.U, Pick Unknown (thesis chapter 4) as states: detect the object, plan a platform location
//! to view it from, observe it from predefined hand-camera poses while fusing both cameras into
//! a p-SDF, synthesize a pinch (section 4.6.3), pre-grasp, a straight approach to the
//! pre-touch pose, close, lift by the step's `lift` length, place it back where it stood,
//! release and back off.
//!
//! The skills know only what the cameras give: a detection of where the object stands (a
//! point, no shape) and depth images. The fused object enters the planning scene as the box
//! around its surface points, so that motions to and from it keep clear of it.

use super::gripper::Meant;
use super::gripper::close_on;
use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::{self, approach_config, line, solve};
use super::object::{back_off, camera_index, lift_held, place_held_back, release_held, world_from_camera};
use super::{Env, PRE_GRASP_M, infeasible};
use crate::assembly::ObjectId;
use crate::backend::Grip;
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Vec3};
use crate::kinematics::Mode;
use crate::perception::{DepthCamera, ObjectBox, Psdf, looking_at};
use crate::placement::open_hand_values;
use crate::placement::sample::Constraints;
use crate::planning::{self, Entity, ObjectKind};
use crate::synthesis::unknown::object_on_table;
use crate::synthesis::{NoGrasp, PreTouch, SearchOptions, synthesize_reaching};

/// What the states of one P.U share.
#[derive(Clone, Debug)]
pub struct UnknownContext {
    pub object: ObjectId,
    pub lift_m: f64,
    /// Where the object's foot (the centre of its footprint on the table) is believed to be.
    pub foot: Option<Pt3>,
    /// The platform location the views and the grasp are taken from.
    pub platform: Option<Vec<f64>>,
    /// Tool poses from which the hand camera looks at the object.
    pub views: Vec<Iso3>,
    /// How many platform locations have been planned, and how many syntheses run.
    pub platform_tries: u32,
    pub syntheses: u32,
    pub model: Option<Psdf>,
    pub object_box: Option<ObjectBox>,
    pub grasp: Option<PreTouch>,
    /// The pre-grasp configuration the synthesis found for `grasp` as it asked its reach.
    pub reached: Option<Vec<f64>>,
    /// The fused object in the belief's planning scene.
    pub in_scene: Option<planning::ObjectId>,
    /// Where the next Move joint goal goes.
    pub goal: Option<Vec<f64>>,
    pub pre_grasp: Option<Iso3>,
}

impl UnknownContext {
    pub fn new(object: ObjectId, lift_m: f64) -> UnknownContext {
        UnknownContext {
            object,
            lift_m,
            foot: None,
            platform: None,
            views: Vec::new(),
            platform_tries: 0,
            syntheses: 0,
            model: None,
            object_box: None,
            grasp: None,
            reached: None,
            in_scene: None,
            goal: None,
            pre_grasp: None,
        }
    }
}

/// Half the side of the square the p-SDF covers around the object's foot, and its height:
/// an object the gripper can hold fits well inside.
const GRID_HALF_M: f64 = 0.15;
const GRID_HEIGHT_M: f64 = 0.28;
const VOXEL_M: f64 = 0.002;
const TRUNCATION_M: f64 = 0.008;
/// Hand-camera views: this far from the point looked at, which stands this high over the
/// foot; (elevation, turn from the robot's side) in degrees. Steep views see round the
/// object's far side, which a view from the robot's side cannot. The platform location is
/// chosen so that the arm reaches the first two (from straight above, and steeply from the
/// far side): from there it reaches most of the others too (a location chosen for the
/// robot's side reaches four or five of the ten, and grasps fail for want of the far side).
const VIEW_DISTANCE_M: f64 = 0.32;
const VIEW_TARGET_UP_M: f64 = 0.04;
const VIEWS_DEG: [(f64, f64); 10] = [
    (89.0, 0.0),
    (70.0, 180.0),
    (45.0, 0.0),
    (45.0, -45.0),
    (45.0, 45.0),
    (70.0, -90.0),
    (70.0, 90.0),
    (70.0, -150.0),
    (70.0, 150.0),
    (70.0, 0.0),
];
const VIEW_ROLLS_DEG: [f64; 4] = [0.0, 90.0, -90.0, 180.0];
/// Views needed before a model is worth synthesizing on.
const MIN_VIEWS: usize = 2;

/// Where camera `camera` sits in the tool frame (a camera on the arm).
fn tcp_from_camera(env: &Env, camera: usize) -> Iso3 {
    let model = env.model;
    let poses = model.link_poses(&open_hand_values(model));
    poses[model.chain.arm.tip.0 as usize].inverse() * poses[model.cameras[camera].link.0 as usize]
}

/// Detect object: the base camera finds where the object stands.
pub fn detect_object(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let camera = camera_index(env, false, "P.U")?;
    let camera_from_foot = env.robot.detect_object(cx.object, camera)?;
    cx.foot = Some(world_from_camera(env, camera) * camera_from_foot);
    Ok(())
}

/// Plan view location: a platform location from which the base camera sees the object and the
/// arm brings the hand camera to the view from above and, arm alone, to the view from the far
/// side; each try draws again.
pub fn plan_view_location(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let foot = cx.foot.ok_or_else(|| infeasible("the object was not detected"))?;
    let hand = camera_index(env, true, "P.U")?;
    cx.platform_tries += 1;
    let start = env.robot.configuration();
    let tcp_from_camera = tcp_from_camera(env, hand);
    let target = foot + Vec3::z() * VIEW_TARGET_UP_M;
    // The views face the robot's side of the object.
    let toward_robot = (start[1] - foot.y).atan2(start[0] - foot.x);
    cx.views = VIEWS_DEG
        .iter()
        .map(|(elevation, turn)| {
            let (elevation, a) = (elevation.to_radians(), toward_robot + turn.to_radians());
            let eye = target
                + Vec3::new(a.cos() * elevation.cos(), a.sin() * elevation.cos(), elevation.sin()) * VIEW_DISTANCE_M;
            looking_at(eye, target) * tcp_from_camera.inverse()
        })
        .collect();
    let scene = env.belief.scene.clone();
    let constraints = Constraints {
        world_from_tcp: cx.views[0],
        look_at: foot,
        scene: &scene,
        approach: cx.views.get(1).copied(),
        clearance_m: 0.0,
    };
    env.sampler.reseed(rand::Rng::random(&mut env.rng));
    let q = env.sampler.sample(&constraints, &start, &mut env.rng).map_err(|why| {
        infeasible(format!("no platform location views `{}` ({why})", env.asm.object(cx.object).name))
    })?;
    cx.platform = Some(q.clone());
    cx.goal = Some(q);
    // Views from another place are fused into a model of their own.
    cx.model = None;
    Ok(())
}

/// Move joint goal: to the configuration the last state planned (the view location, or the
/// pre-grasp).
pub fn move_joint_goal(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let goal = cx.goal.clone().ok_or_else(|| infeasible("no joint goal was planned"))?;
    motion::move_to(env, &goal)
}

/// Observe object: one image from the base camera, then one from the hand camera at every view
/// the arm reaches from the platform location, fused into a p-SDF around the object's foot.
/// Observing again (after a grasp that did not hold) fuses into the same model, as long as
/// the robot has not moved to another platform location.
pub fn observe_object(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let foot = cx.foot.ok_or_else(|| infeasible("the object was not detected"))?;
    let (head, hand) = (camera_index(env, false, "P.U")?, camera_index(env, true, "P.U")?);
    let mut model = match cx.model.take() {
        Some(model) => model,
        None => {
            let min = Pt3::new(foot.x - GRID_HALF_M, foot.y - GRID_HALF_M, foot.z - 0.02);
            let max = Pt3::new(foot.x + GRID_HALF_M, foot.y + GRID_HALF_M, foot.z + GRID_HEIGHT_M);
            Psdf::new(min, max, VOXEL_M, TRUNCATION_M)?
        }
    };
    let mut fuse = |env: &mut Env, camera: usize| -> Outcome {
        let image = env.robot.depth_image(camera)?;
        let sensor = DepthCamera::of(&env.model.cameras[camera]);
        model.integrate(&image, &sensor, &world_from_camera(env, camera));
        Ok(())
    };
    fuse(env, head)?;
    let at = cx.platform.clone().ok_or_else(|| infeasible("no platform location was planned"))?;
    let scene = env.belief.scene.clone();
    let tcp_from_camera = tcp_from_camera(env, hand);
    let mut seen = 0;
    for view in cx.views.clone() {
        // Any turn of the camera about its axis sees the same: the first the arm reaches.
        let Some(q) = VIEW_ROLLS_DEG.iter().find_map(|roll| {
            let rolled =
                view * tcp_from_camera * Iso3::rotation(Vec3::z() * roll.to_radians()) * tcp_from_camera.inverse();
            solve(env, &rolled, &at, Mode::ArmOnly, &scene)
        }) else {
            continue;
        };
        if motion::move_to(env, &q).is_err() {
            continue;
        }
        fuse(env, hand)?;
        seen += 1;
    }
    if seen < MIN_VIEWS {
        return Err(infeasible(format!(
            "the hand camera reached {seen} of {} views of `{}` from the platform location",
            cx.views.len(),
            env.asm.object(cx.object).name
        )));
    }
    cx.model = Some(model);
    Ok(())
}

/// Synthesize grasp: table removal, the object's box, and the pinch search of section 4.6.3 on
/// the fused model; the box enters the planning scene. Each try searches with another seed.
pub fn synthesize_grasp(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let model = cx.model.as_ref().ok_or_else(|| infeasible("the object was not observed"))?;
    let foot = cx.foot.ok_or_else(|| infeasible("the object was not detected"))?;
    cx.syntheses += 1;
    let max_width_m = env.model.gripper.as_ref().map_or(0.0, |g| g.max_width_m);
    let search = SearchOptions {
        max_width_m,
        max_tilt_rad: std::f64::consts::FRAC_PI_2,
        seed: rand::Rng::random(&mut env.rng),
        ..SearchOptions::default()
    };
    let object_box = object_on_table(model, &(foot + Vec3::z()), search.seed)?;
    // The fused box joins the planning scene first: the reach of every pinch is asked with it.
    if let Some(id) = cx.in_scene.take() {
        env.belief.scene.remove(id);
    }
    let shape = Shape::Box { half_extents_m: object_box.half_extents };
    let name = format!("{} (fused)", env.asm.object(cx.object).name);
    let id = env.belief.scene.add(&name, ObjectKind::Part, &shape, planning::lifted(object_box.world_from_box))?;
    cx.in_scene = Some(id);
    cx.object_box = Some(object_box);
    // P(S) times the arm's reach from the platform location (section 4.6.3's approach
    // directions, those the arm can take): a pinch counts only if the approach's IK solves,
    // and the configuration found is the one the robot goes to.
    let scene = env.belief.scene.clone();
    let mut at_grasp = scene.clone();
    for (a, b) in finger_contacts(env, cx) {
        at_grasp.allow(a, b, env.model);
    }
    let seed = cx.platform.clone().unwrap_or_else(|| env.robot.configuration());
    let mut reached: Option<(Iso3, Vec<f64>)> = None;
    let mut reaches = |pre: &PreTouch| {
        let q = approach_config(env, &pre.world_from_tool, &pre_grasp_of(pre), &seed, (&at_grasp, &scene), 0.0);
        if let Some(q) = &q {
            reached = Some((pre.world_from_tool, q.clone()));
        }
        q.is_some()
    };
    let synthesis = synthesize_reaching(model, &object_box, &search, &mut reaches).map_err(|e| match e {
        NoGrasp::NoneReached { .. } => infeasible(format!("{e} from this platform location")),
        other => infeasible(other.to_string()),
    })?;
    let best = synthesis.best;
    cx.reached = reached.filter(|(tool, _)| *tool == best.world_from_tool).map(|(_, q)| q);
    cx.grasp = Some(best);
    Ok(())
}

/// The fingers may touch the fused object's box: they close on it.
fn finger_contacts(env: &Env, cx: &UnknownContext) -> Vec<(Entity, Entity)> {
    let Some(id) = cx.in_scene else { return Vec::new() };
    env.model.finger_links().into_iter().map(|l| (Entity::Link(l), Entity::Object(id))).collect()
}

/// Compute pre-grasp IK: the pre-grasp pose 10 cm back from the pre-touch pose along the
/// approach, reached so that the arm alone runs straight from there to the pre-touch pose.
/// SynthesizeGrasp solved it as it asked the pinch's reach (a pinch counts only if it does),
/// so this takes the configuration found there.
pub fn compute_pre_grasp_ik(_env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let grasp = cx.grasp.as_ref().ok_or_else(|| infeasible("no grasp was synthesized"))?;
    let q = cx.reached.take().ok_or_else(|| {
        infeasible(format!("no IK for the pre-grasp of the synthesized pinch (P(S)={:.2})", grasp.probability))
    })?;
    cx.pre_grasp = Some(pre_grasp_of(grasp));
    cx.goal = Some(q);
    Ok(())
}

/// The pre-grasp pose of a pinch: [`PRE_GRASP_M`] back from its pre-touch along the approach.
fn pre_grasp_of(pre: &PreTouch) -> Iso3 {
    pre.world_from_tool * Iso3::translation(0.0, 0.0, -PRE_GRASP_M)
}

/// Control gripper pre-touch: the fingers open to the pre-touch width.
pub fn control_gripper_pre_touch(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let width_m = cx.grasp.as_ref().ok_or_else(|| infeasible("no grasp was synthesized"))?.width_m;
    env.robot.grip(Grip::Preshape { width_m })?;
    Ok(())
}

/// Move to pre-touch: the tool straight along the approach to the pre-touch pose.
pub fn move_to_pre_touch(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let target = cx.grasp.as_ref().ok_or_else(|| infeasible("no grasp was synthesized"))?.world_from_tool;
    let allow = finger_contacts(env, cx);
    let approach = line(env, &target, &allow)?;
    motion::follow(env, &approach)
}

/// Close gripper: the fingers close on the object. When they do not hold it, open them and
/// back off to the pre-grasp pose, so that another try starts clear.
pub fn close_gripper(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    // Its width is known only from the depth images (the true one was 15 mm off the sensed
    // contacts on the duck): whatever the fingers stop on is the object, the only one there.
    let name = env.asm.object(cx.object).name.clone();
    let meant = Meant { name: &name, width_m: None, tolerance_m: 0.0 };
    let Err(why) = close_on(env, meant) else { return Ok(()) };
    let width_m = cx.grasp.as_ref().map_or(0.0, |g| g.width_m);
    env.robot.grip(Grip::Preshape { width_m })?;
    if let Some(pre_grasp) = cx.pre_grasp {
        let back = line(env, &pre_grasp, &finger_contacts(env, cx))?;
        motion::follow(env, &back)?;
    }
    let p = cx.grasp.as_ref().map_or(0.0, |g| g.probability);
    Err(Failure::new(FailureKind::Slipped, format!("{why} (the synthesized pinch had P(S)={p:.2})")))
}

/// Lift object: the object now rides with the tool (in the belief too); up by `lift`.
pub fn lift_object(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    lift_held(env, cx.in_scene, cx.lift_m)
}

/// Place back: down by `lift`, to where the object stood.
/// How far above where it stood P.U lets an object go: the pinch is synthesized on a fused
/// model and the object slides and turns between the fingers as they close (1.5 cm along the
/// approach, measured on the duck); dropped 2 cm, a light object lands where it stood.
const LET_GO_ABOVE_M: f64 = 0.02;

pub fn place_back(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    place_held_back(env, cx.in_scene, cx.lift_m, LET_GO_ABOVE_M)
}

/// Release object: the fingers open to the pre-touch width; the object stays in the scene
/// where it was let go.
pub fn release_object(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    let width_m = cx.grasp.as_ref().map_or(0.0, |g| g.width_m);
    release_held(env, cx.in_scene, width_m)
}

/// Move to pre-grasp linear: back out along the approach.
pub fn move_to_pre_grasp_linear(env: &mut Env, cx: &mut UnknownContext) -> Outcome {
    back_off(env, cx.in_scene, cx.pre_grasp)
}
