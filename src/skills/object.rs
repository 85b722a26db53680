//! What P.U and P.T share: objects nobody described (declared `object` in the program), which
//! the skills know only through the cameras and a model of their own in the planning scene
//! (P.U's fused box, P.T's widened estimate). Finding the cameras and where they are, and the
//! states after the grasp: lift the held model with the tool, put it back down, let it go,
//! back off the way the hand came in.

use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::{self, line, raised, tool_pose};
use super::{Env, infeasible};
use crate::backend::Grip;
use crate::geom::Iso3;
use crate::placement::open_hand_values;
use crate::planning::{self, Entity};

/// The camera on the arm, or (`on_arm` false) the one on the base; `skill` names who asks.
pub(super) fn camera_index(env: &Env, on_arm: bool, skill: &str) -> Result<usize, Failure> {
    let found = if on_arm {
        env.arm_camera
    } else {
        env.sampler
            .camera()
            .map(|c| c.index)
            .or_else(|| (0..env.model.cameras.len()).find(|&i| Some(i) != env.arm_camera))
    };
    found.ok_or_else(|| {
        Failure::new(
            FailureKind::Unsupported,
            format!("{skill} needs a camera on the {}; the robot has none", if on_arm { "arm" } else { "base" }),
        )
    })
}

/// The world pose of camera `camera` at the configuration the robot reports.
pub(super) fn world_from_camera(env: &Env, camera: usize) -> Iso3 {
    let mut values = open_hand_values(env.model);
    env.model.set_chain_config(&mut values, &env.robot.configuration());
    env.model.link_poses(&values)[env.model.cameras[camera].link.0 as usize]
}

/// The object `in_scene` (the model of what the fingers hold) now rides with the tool, in the
/// belief too; the tool goes straight up by `lift_m`. Lifted, the gripper tells whether the
/// object came along (both pads pressed, the fingers apart): one that slipped out is a
/// `Slipped` failure, the fingers opened and the model left where the tool let it go, as the
/// known parts' Lift object does.
pub(super) fn lift_held(env: &mut Env, in_scene: Option<planning::ObjectId>, lift_m: f64) -> Outcome {
    let id = in_scene.ok_or_else(|| infeasible("the object is not in the planning scene"))?;
    let world_from_object = env.belief.scene.pose(id).ok_or_else(|| infeasible("the object has no pose"))?;
    env.belief.scene.attach_at(id, env.model.chain.arm.tip, tool_pose(env).inverse() * world_from_object);
    let up = raised(&tool_pose(env), lift_m);
    let allow = [(Entity::Object(id), Entity::Object(env.belief.table))];
    let trajectory = motion::line_reaching(env, &up, &allow)?;
    motion::follow(env, &trajectory)?;
    if let Err(slipped) = super::gripper::held_after_lift(&env.robot.gripper(), "object") {
        env.robot.grip(Grip::Open)?;
        if let Some(world_from_object) = env.belief.scene.pose(id) {
            env.belief.scene.release_at(id, world_from_object);
        }
        return Err(slipped);
    }
    Ok(())
}

/// The tool straight down by `lift_m`, with what it holds, to `above_m` above where it was
/// lifted from, where the fingers let it go: the skills know the object only as the cameras
/// saw it, and it may have slid or turned in the fingers as they closed, so an arm under
/// position control driven all the way down would press it into the table (squeezing it out
/// of the fingers, or stopping on the collision). A place by contact needs a force the robot
/// trait does not report.
pub(super) fn place_held_back(
    env: &mut Env,
    in_scene: Option<planning::ObjectId>,
    lift_m: f64,
    above_m: f64,
) -> Outcome {
    let id = in_scene.ok_or_else(|| infeasible("the object is not in the planning scene"))?;
    let down = raised(&tool_pose(env), -(lift_m - above_m).max(0.0));
    let allow = [(Entity::Object(id), Entity::Object(env.belief.table))];
    let trajectory = motion::line_reaching(env, &down, &allow)?;
    motion::follow(env, &trajectory)
}

/// The fingers open to `width_m`; the object stays in the scene where the tool let it go.
pub(super) fn release_held(env: &mut Env, in_scene: Option<planning::ObjectId>, width_m: f64) -> Outcome {
    env.robot.grip(Grip::Preshape { width_m })?;
    if let Some(id) = in_scene
        && let Some(world_from_object) = env.belief.scene.pose(id)
    {
        env.belief.scene.release_at(id, world_from_object);
    }
    Ok(())
}

/// The tool straight back to `pre_grasp`, out the way it came in: the hand may brush the
/// model of the object it let go (a box or an estimate, larger than the object).
pub(super) fn back_off(env: &mut Env, in_scene: Option<planning::ObjectId>, pre_grasp: Option<Iso3>) -> Outcome {
    let back = pre_grasp.ok_or_else(|| infeasible("no pre-grasp pose was computed"))?;
    let allow: Vec<(Entity, Entity)> = match in_scene {
        Some(id) => (0..env.model.links.len() as u32)
            .map(|l| (Entity::Link(crate::robot::LinkId(l)), Entity::Object(id)))
            .collect(),
        None => Vec::new(),
    };
    let trajectory = line(env, &back, &allow)?;
    motion::follow(env, &trajectory)
}
