//! The states P.I adds after Pick object A (thesis fig. 3.12): Compute pre-insert IK, Compute
//! insert pose, Move to pre-insert, Move to insert, Remove parts, Update sub-product, Lift.
//! (Locate object B is Move and locate; Release and Detach are shared with P.R.)

use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::{approach_config, line};
use super::{Env, PRE_INSERT_M, StepContext, infeasible};
use crate::assembly::tasks::Placing;
use crate::assembly::{StepOp, TreeNode};
use crate::backend::{Fault, Mate};
use crate::geom::Iso3;
use crate::placement::HAND_CLEARANCE_M;
use crate::placement::sample::Constraints;
use crate::planning::Entity;

/// The insert and pre-insert tool poses of the step as the belief stands.
pub(super) fn insert_poses(cx: &StepContext) -> Result<(Iso3, Iso3), Failure> {
    let grasp = cx.grasp.as_ref().ok_or_else(|| infeasible("no grasp was chosen"))?;
    let Placing::Insert { direction, .. } = &cx.task.placing else { return Err(infeasible("not an insert")) };
    let insert = cx.task.world_from_placed * grasp.object_from_tcp;
    let out = direction.into_inner() * PRE_INSERT_M;
    Ok((insert, Iso3::translation(out.x, out.y, out.z) * insert))
}

/// Compute pre-insert IK: the pre-insert pose, 5 cm out along the base feature's normal, must
/// be reachable from the planned place location.
pub fn compute_pre_insert_ik(env: &mut Env, cx: &mut StepContext) -> Outcome {
    cx.task = env.belief.current_task(env.asm, &cx.planned)?;
    let (insert, pre_insert) = insert_poses(cx)?;
    let seed = cx.platform.as_ref().map(|p| p.place.clone()).unwrap_or_else(|| env.robot.configuration());
    let scene = env.belief.scene.clone();
    let seated = seated_scene(env, cx)?;
    approach_config(env, &insert, &pre_insert, &seed, (&seated, &scene), HAND_CLEARANCE_M)
        .ok_or_else(|| infeasible("no IK for the insert and pre-insert poses from the place location"))?;
    Ok(())
}

/// The scene with the held part allowed to touch the base part it goes into.
fn seated_scene(env: &Env, cx: &StepContext) -> Result<crate::planning::Scene, Failure> {
    let (inserted, base) = nodes(env, cx)?;
    let mut scene = env.belief.scene.clone();
    if let (Some(a), Some(b)) = (env.belief.object(inserted), env.belief.object(base)) {
        scene.allow(Entity::Object(a), Entity::Object(b), env.model);
    }
    Ok(scene)
}

/// Compute insert pose: with the base part located (and, after a jam, the held part located
/// in the hand), the insert and pre-insert poses again, and IK for the pre-insert pose from
/// where the robot stands.
pub fn compute_insert_pose(env: &mut Env, cx: &mut StepContext) -> Outcome {
    cx.task = env.belief.current_task(env.asm, &cx.planned)?;
    if cx.held_disturbed && super::locate::locate_in_hand(env, cx) {
        cx.held_disturbed = false;
    }
    let (insert, pre_insert) = insert_poses(cx)?;
    let current = env.robot.configuration();
    let scene = env.belief.scene.clone();
    let seated = seated_scene(env, cx)?;
    let q = match approach_config(env, &insert, &pre_insert, &current, (&seated, &scene), HAND_CLEARANCE_M) {
        Some(q) => q,
        None => {
            // Out of reach from here: another place location, from which the base part is
            // located again.
            let look_at = cx.task.world_from_placed.translation.vector.into();
            let c = Constraints {
                world_from_tcp: insert,
                look_at,
                scene: &seated,
                approach: Some(pre_insert),
                clearance_m: HAND_CLEARANCE_M,
            };
            let elsewhere = env.sampler.sample(&c, &current, &mut env.rng).map_err(|r| {
                Failure::new(FailureKind::Infeasible, format!("no configuration reaches the insert pose ({r})"))
            })?;
            if let Some(platform) = cx.platform.as_mut() {
                platform.place = elsewhere;
            }
            return Err(Failure::new(
                FailureKind::Exhausted,
                "the insert is out of the arm's reach from here; moving to another place location",
            ));
        }
    };
    cx.goal = Some(q);
    cx.tool_target = Some(insert);
    cx.pre_insert = Some(pre_insert);
    Ok(())
}

/// Move to insert: straight along the insertion axis into the base, compliantly; a part that
/// does not go in jams (and the arm is back at the pre-insert pose).
pub fn move_to_insert(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let mut target = cx.tool_target.ok_or_else(|| infeasible("no insert pose was computed"))?;
    super::localize::localized(env)?;
    if super::locate::locate_again(env, cx, super::Target::Base) {
        cx.task = env.belief.current_task(env.asm, &cx.planned)?;
        target = insert_poses(cx)?.0;
        cx.tool_target = Some(target);
    }
    let (inserted, base) = nodes(env, cx)?;
    let (held_object, base_object) = (
        env.belief.object(inserted).ok_or_else(|| infeasible("the part is not in the scene"))?,
        env.belief.object(base).ok_or_else(|| infeasible("the base part is not in the scene"))?,
    );
    let trajectory = line(env, &target, &[(Entity::Object(held_object), Entity::Object(base_object))])?;
    let mate = mate(env, cx)?;
    let inserted = env.robot.insert(&trajectory, &mate);
    // Pushed back, the part may have turned in the fingers (a jam on a chamfer's edge twists
    // a part held 3 cm above its mating face by degrees): where it sits is measured again.
    cx.held_disturbed |= matches!(inserted, Err(Fault::Jammed { .. }));
    Ok(inserted?)
}

fn nodes(env: &Env, cx: &StepContext) -> Result<(crate::assembly::NodeId, crate::assembly::NodeId), Failure> {
    match &cx.task.placing {
        Placing::Insert { base, .. } => Ok((cx.picked(), *base)),
        Placing::Reconfigure { .. } => {
            let _ = env;
            Err(infeasible("not an insert"))
        }
    }
}

/// The mate the robot must achieve, between the two nodes' frame-owning parts.
fn mate(env: &Env, cx: &StepContext) -> Result<Mate, Failure> {
    let asm = env.asm;
    let step = asm.steps.iter().find(|s| s.id == cx.planned.step).ok_or_else(|| infeasible("unknown step"))?;
    let StepOp::Insert { inserted, base, base_feature, result, .. } = &step.op else {
        return Err(infeasible("not an insert"));
    };
    let TreeNode::Subproduct { mate, .. } = &asm.tree[result.0] else { return Err(infeasible("no mate")) };
    let (axis, _) = asm.feature_in(base.node, base_feature).ok_or_else(|| infeasible("no base feature"))?;
    Ok(Mate {
        held: asm.owner(inserted.node),
        base: asm.owner(base.node),
        base_from_held: mate.base_from_inserted,
        axis_in_base: axis,
    })
}

/// Remove parts: the inserted node's own object leaves the scene.
pub fn remove_parts(env: &mut Env, cx: &mut StepContext) -> Outcome {
    env.belief.remove(cx.picked());
    Ok(())
}

/// Update sub-product: the base node's object becomes the new node's, with both shapes.
pub fn update_sub_product(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let (_, base) = nodes(env, cx)?;
    let step = env.asm.steps.iter().find(|s| s.id == cx.planned.step).ok_or_else(|| infeasible("unknown step"))?;
    let StepOp::Insert { result, .. } = &step.op else { return Err(infeasible("not an insert")) };
    Ok(env.belief.merge(env.asm, *result, base)?)
}

/// Lift: back out along the insertion axis to the pre-insert pose, away from the new
/// sub-product.
pub fn lift(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let step = env.asm.steps.iter().find(|s| s.id == cx.planned.step).ok_or_else(|| infeasible("unknown step"))?;
    let StepOp::Insert { result, .. } = &step.op else { return Err(infeasible("not an insert")) };
    let target = cx.pre_insert.ok_or_else(|| infeasible("no pre-insert pose was computed"))?;
    super::place::retreat(env, *result, &target)
}
