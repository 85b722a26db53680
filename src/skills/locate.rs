//! Move and locate (thesis fig. 3.14): Get initial location, Plan camera pose, Move joint
//! goal, Locate object. A camera on the arm looks at the part from above, the base at the
//! planned platform location; without one, the base camera looks from the platform location
//! itself (which Plan platform locations chose so that it sees the part).

use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::solve;
use super::object::world_from_camera;
use super::{Env, StepContext, Target, infeasible};
use crate::assembly::NodeId;
use crate::assembly::tasks::Placing;
use crate::geom::{Iso3, Rot3, Vec3};
use crate::kinematics::Mode;
use crate::placement::open_hand_values;

fn node_of(cx: &StepContext, target: Target) -> Result<NodeId, Failure> {
    match (target, &cx.task.placing) {
        (Target::Picked, _) => Ok(cx.picked()),
        (Target::Base, Placing::Insert { base, .. }) => Ok(*base),
        (Target::Base, Placing::Reconfigure { .. }) => Err(infeasible("a P.R has no base part")),
    }
}

/// Get initial location: where the belief has the part before looking.
pub fn get_initial_location(env: &mut Env, cx: &mut StepContext, target: Target) -> Outcome {
    let node = node_of(cx, target)?;
    cx.view_tries = 0;
    env.belief.pose(node).map(|_| ()).ok_or_else(|| {
        Failure::new(FailureKind::Unsupported, format!("`{}` has no known location", env.asm.node_name(node)))
    })
}

/// Heights and turns of the viewing poses, tried in this order.
const VIEW_HEIGHTS_M: [f64; 3] = [0.30, 0.24, 0.36];
const VIEW_TURNS_RAD: [f64; 4] = [0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, std::f64::consts::PI];

/// Plan camera pose: a configuration from which the camera sees the part; each try takes
/// another viewing pose.
pub fn plan_camera_pose(env: &mut Env, cx: &mut StepContext, target: Target) -> Outcome {
    let node = node_of(cx, target)?;
    let world_from_node = env.belief.pose(node).ok_or_else(|| infeasible("the part has no believed pose"))?;
    let platform = cx.platform.as_ref().ok_or_else(|| infeasible("no platform locations were planned"))?;
    let at = match target {
        Target::Picked => platform.pick.clone(),
        Target::Base => platform.place.clone(),
    };
    let tries = cx.view_tries;
    cx.view_tries += 1;
    let Some(camera) = env.arm_camera else {
        // The base camera sees the part from the platform location by construction.
        if tries > 0 {
            return Err(infeasible("the base camera has only the platform location to look from"));
        }
        cx.goal = Some(at);
        return Ok(());
    };
    let model = env.model;
    let link = model.cameras[camera].link;
    let poses = model.link_poses(&open_hand_values(model));
    let tcp_from_camera = poses[model.chain.arm.tip.0 as usize].inverse() * poses[link.0 as usize];
    let scene = env.belief.scene.clone();
    let part = world_from_node.translation.vector;
    let heading = (part.y - at[1]).atan2(part.x - at[0]);
    // First the hand turned as it will be next (at the grasp, or at the pre-insert), the
    // camera's axis through the part: the arm then only slides from the view to the
    // approach. Then the optical axis straight down at the part, turned about the vertical.
    let mut cameras: Vec<Rot3> =
        next_tool_rotation(cx, target, &world_from_node).map(|r| r * tcp_from_camera.rotation).into_iter().collect();
    // The turned-as-next views are worth taking only from the platform location itself.
    let aligned = cameras.len() * VIEW_HEIGHTS_M.len();
    let down = Rot3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI);
    cameras.extend(VIEW_TURNS_RAD.iter().map(|turn| Rot3::from_axis_angle(&Vec3::z_axis(), heading + turn) * down));
    let poses: Vec<Iso3> = cameras
        .iter()
        .flat_map(|r| {
            VIEW_HEIGHTS_M.iter().map(move |d| {
                let origin = part - r * Vec3::z() * *d;
                Iso3::from_parts(origin.into(), *r) * tcp_from_camera.inverse()
            })
        })
        .collect();
    let mut tried = 0;
    for (k, tool) in poses.iter().enumerate().skip(tries as usize) {
        tried += 1;
        let q = solve(env, tool, &at, Mode::ArmOnly, &scene)
            .or_else(|| if k < aligned { None } else { solve(env, tool, &at, Mode::WholeBody, &scene) });
        if let Some(q) = q {
            cx.view_tries = k as u32 + 1;
            cx.goal = Some(q);
            return Ok(());
        }
    }
    Err(infeasible(format!("no viewing pose of `{}` is reachable ({tried} tried)", env.asm.node_name(node))))
}

/// How the tool will be turned after the look: at the grasp of the part to pick, or at the
/// pre-insert pose over the base part; `None` when not planned yet.
fn next_tool_rotation(cx: &StepContext, target: Target, world_from_node: &Iso3) -> Option<Rot3> {
    match target {
        Target::Picked => cx.grasp.as_ref().map(|g| (world_from_node * g.object_from_tcp).rotation),
        Target::Base => super::insert::insert_poses(cx).ok().map(|(_, pre)| pre.rotation),
    }
}

/// Locate object: a detection, turned into the part's world pose through where the robot
/// believes its camera is. The part rests on the table, so only its position on the table and
/// its heading are taken from the detection.
pub fn locate_object(env: &mut Env, cx: &mut StepContext, target: Target) -> Outcome {
    let camera = env
        .arm_camera
        .or_else(|| env.sampler.camera().map(|c| c.index))
        .ok_or_else(|| Failure::new(FailureKind::Unsupported, "the robot has no camera to locate parts with"))?;
    locate_with(env, cx, target, camera)
}

/// Locates the node again before a pick or an insert when the base has moved since it was
/// last located (the localization after that motion corrected the base, and with it where
/// the cameras are): with the arm's camera, else the base's, whichever sees it. Returns
/// whether the belief was updated; a part no camera sees from here keeps the pose it was
/// located at, which was measured from a localized base too.
pub fn locate_again(env: &mut Env, cx: &mut StepContext, target: Target) -> bool {
    let q = env.robot.configuration();
    let moved = cx.located_from.is_none_or(|b| (0..3).any(|i| (b[i] - q[i]).abs() > 1e-6));
    if !moved {
        return false;
    }
    let cameras = [env.arm_camera, env.sampler.camera().map(|c| c.index)];
    for camera in cameras.into_iter().flatten() {
        if locate_with(env, cx, target, camera).is_ok() {
            return true;
        }
    }
    false
}

/// Locates the held part in the hand: a detection with the arm's camera, else the base's,
/// turned into where the tool stands on the part (through the same kinematics for camera and
/// tool, so that the base's error cancels). The chosen grasp and the belief then hold the
/// part where it was seen. Returns whether a camera saw it; if none did, the part is
/// believed where the grasp put it.
///
/// Not done after every grasp: closing centres a part between the fingers to a few tenths of
/// a millimetre, along the pads it is off by the pick's own detection error, and a second
/// detection (1 mm of noise per axis in the simulator) would not better either; it is worth
/// taking once something has pushed the part in the hand.
pub fn locate_in_hand(env: &mut Env, cx: &mut StepContext) -> bool {
    let node = cx.picked();
    let part = env.asm.owner(node);
    // Tool and cameras from one set of link poses.
    let mut values = open_hand_values(env.model);
    env.model.set_chain_config(&mut values, &env.robot.configuration());
    let poses = env.model.link_poses(&values);
    let world_from_tcp = poses[env.model.chain.arm.tip.0 as usize];
    let cameras = [env.arm_camera, env.sampler.camera().map(|c| c.index)];
    for camera in cameras.into_iter().flatten() {
        let Ok(camera_from_part) = env.robot.detect(part, camera) else {
            continue;
        };
        let world_from_part = poses[env.model.cameras[camera].link.0 as usize] * camera_from_part;
        let node_from_tcp = world_from_part.inverse() * world_from_tcp;
        if let Some(grasp) = cx.grasp.as_mut() {
            grasp.object_from_tcp = node_from_tcp;
        }
        let width_m = env.robot.gripper().width_m;
        env.belief.attach(env.model, node, node_from_tcp.inverse(), width_m);
        return true;
    }
    false
}

fn locate_with(env: &mut Env, cx: &mut StepContext, target: Target, camera: usize) -> Outcome {
    let node = node_of(cx, target)?;
    let part = env.asm.owner(node);
    let camera_from_part = env.robot.detect(part, camera)?;
    let seen = world_from_camera(env, camera) * camera_from_part;
    // A part at rest on the table can only slide and turn on it: keep its height and tilt,
    // take the seen position and heading.
    let pose = match env.belief.pose(node) {
        Some(before) => {
            let turn = yaw_of(&(seen.rotation * before.rotation.inverse()));
            Iso3::from_parts(
                Vec3::new(seen.translation.x, seen.translation.y, before.translation.z).into(),
                Rot3::from_axis_angle(&Vec3::z_axis(), turn) * before.rotation,
            )
        }
        None => seen,
    };
    env.belief.set_pose(node, pose);
    let q = env.robot.configuration();
    cx.located_from = Some([q[0], q[1], q[2]]);
    Ok(())
}

/// The turn about the vertical in a rotation (its twist about z).
fn yaw_of(r: &Rot3) -> f64 {
    let q = r.quaternion();
    2.0 * q.k.atan2(q.w)
}
