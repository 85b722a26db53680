//! The states P.R adds after Grasp object (thesis fig. 3.10): Move to pre-place, Place down,
//! Release object, Detach object, Update object pose, Move to pre-place linear.

use super::hsm::Outcome;
use super::motion::{self, approach_config, line, move_to, raised, tool_pose};
use super::{Env, LIFT_M, StepContext, infeasible};
use crate::assembly::NodeId;
use crate::backend::Grip;
use crate::geom::Iso3;
use crate::placement::HAND_CLEARANCE_M;
use crate::planning::Entity;

/// Move to pre-place: to a configuration 10 cm above the place pose, from the planned place
/// location (the base there, the arm solved; the base nearby if the arm cannot reach).
pub fn move_to_pre_place(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let grasp = cx.grasp.clone().ok_or_else(|| infeasible("no grasp was chosen"))?;
    let place = cx.task.world_from_placed * grasp.object_from_tcp;
    let pre_place = raised(&place, LIFT_M);
    let seed = cx.platform.as_ref().map(|p| p.place.clone()).unwrap_or_else(|| env.robot.configuration());
    let scene = env.belief.scene.clone();
    let mut on_table = scene.clone();
    if let Some(object) = env.belief.object(cx.picked()) {
        on_table.allow(Entity::Object(object), Entity::Object(env.belief.table), env.model);
    }
    let q = approach_config(env, &place, &pre_place, &seed, (&on_table, &scene), HAND_CLEARANCE_M)
        .ok_or_else(|| infeasible("no IK for the place and pre-place poses from the place location"))?;
    cx.tool_target = Some(place);
    move_to(env, &q)
}

/// Place down: straight down onto the table.
pub fn place_down(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let target = cx.tool_target.ok_or_else(|| infeasible("no place pose was computed"))?;
    let object = env.belief.object(cx.picked()).ok_or_else(|| infeasible("the part is not in the scene"))?;
    let trajectory = line(env, &target, &[(Entity::Object(object), Entity::Object(env.belief.table))])?;
    motion::follow(env, &trajectory)
}

/// Release object: open the gripper.
pub fn release_object(env: &mut Env) -> Outcome {
    env.robot.grip(Grip::Open)?;
    Ok(())
}

/// Detach object: the part stays where the tool let it go.
pub fn detach_object(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let (node, tcp_from_node) = env.belief.held.ok_or_else(|| infeasible("nothing is held"))?;
    debug_assert_eq!(node, cx.picked());
    let pose = tool_pose(env) * tcp_from_node;
    env.belief.detach(node, pose);
    Ok(())
}

/// Update object pose: the part is where the step meant to put it.
pub fn update_object_pose(env: &mut Env, cx: &mut StepContext) -> Outcome {
    env.belief.set_pose(cx.picked(), cx.task.world_from_placed);
    Ok(())
}

/// Move to pre-place linear: straight back up to the pre-place pose.
pub fn move_to_pre_place_linear(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let place = cx.tool_target.ok_or_else(|| infeasible("no place pose was computed"))?;
    retreat(env, cx.picked(), &raised(&place, LIFT_M))
}

/// Back along a straight line to `target` (the pose the tool came down from, which platform
/// placement made sure the arm reaches), away from `node`, which the fingers may still touch.
pub fn retreat(env: &mut Env, node: NodeId, target: &Iso3) -> Outcome {
    let allow: Vec<(Entity, Entity)> = match env.belief.object(node) {
        Some(object) => {
            env.model.finger_links().into_iter().map(|l| (Entity::Link(l), Entity::Object(object))).collect()
        }
        None => Vec::new(),
    };
    let trajectory = line(env, target, &allow)?;
    motion::follow(env, &trajectory)
}
