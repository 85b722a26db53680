//! Plan platform locations and the states of Grasp object (thesis fig. 3.15): Verify object,
//! Compute pick condition, Control gripper pre-grasp, Grasp strategy, Lift object. (Locate
//! object and Move joint goal are in `locate` and `motion`.)

use super::gripper::{Meant, close_on};
use super::hsm::{Failure, FailureKind, Outcome};
use super::motion::{self, approach_config, line, raised, tool_pose};
use super::{Chosen, Env, LIFT_M, PRE_GRASP_M, StepContext, Target, infeasible};
use crate::backend::Grip;
use crate::geom::Iso3;
use crate::placement::select::{Verdict, select};
use crate::planning::Entity;
use rand::Rng;

/// Plan platform locations (Alg. 2 with the grasp selection of section 3.7) on what the
/// robot believes now.
pub fn plan_platform_locations(env: &mut Env, cx: &mut StepContext) -> Outcome {
    cx.task = env.belief.current_task(env.asm, &cx.planned)?;
    let start = env.robot.configuration();
    // Every planning (and every retry) draws its own samples.
    env.sampler.reseed(env.rng.random());
    let selection = select(&mut env.sampler, env.asm, &cx.task, &start)?;
    cx.candidates = selection.ranked.iter().filter(|r| r.passes).map(|r| (r.index, r.score.p)).collect();
    let name = env.asm.node_name(cx.picked()).to_string();
    let Some((index, flipped, plan)) = selection.chosen else {
        let why = selection
            .evaluated
            .first()
            .map(|c| match &c.verdict {
                Verdict::Infeasible(why) => format!("; the best, grasp {}, has {why}", c.ranked.index + 1),
                Verdict::TooWide { width_m, max_m } => {
                    format!(
                        "; the best, grasp {}, needs {:.1} cm and the gripper opens {:.1} cm",
                        c.ranked.index + 1,
                        width_m * 100.0,
                        max_m * 100.0
                    )
                }
                Verdict::Feasible { .. } => String::new(),
            })
            .unwrap_or_default();
        return Err(infeasible(format!(
            "no grasp of `{name}` has valid robot configurations at both the pick and the place pose ({} candidates){why}",
            cx.candidates.len()
        )));
    };
    cx.cursor = cx.candidates.iter().position(|c| c.0 == index).unwrap_or(0);
    cx.grasp = Some(chosen(env, cx, index, flipped));
    cx.platform = Some(plan);
    Ok(())
}

fn chosen(env: &Env, cx: &StepContext, index: usize, flipped: bool) -> Chosen {
    let ty = env.asm.part_type(env.asm.owner(cx.picked())).expect("checked programs have part types");
    let p_task = cx.candidates.iter().find(|c| c.0 == index).map_or(0.0, |c| c.1);
    Chosen { index, flipped, object_from_tcp: ty.grasps[index].object_from_tcp(flipped), p_task }
}

/// Verify object: the picked node is in the planning scene and not held.
pub fn verify_object(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let node = cx.picked();
    match env.belief.object(node) {
        Some(id) if !env.belief.scene.is_held(id) => Ok(()),
        Some(_) => {
            Err(Failure::new(FailureKind::Unsupported, format!("`{}` is already held", env.asm.node_name(node))))
        }
        None => Err(Failure::new(
            FailureKind::Unsupported,
            format!("`{}` is not in the planning scene", env.asm.node_name(node)),
        )),
    }
}

/// Compute pick condition: IK for the pre-grasp pose, 10 cm back from the grasp along the
/// approach, from where the robot stands (the base may shift a little if the arm alone
/// cannot reach). On failure the next-ranked grasp is taken for the next try.
pub fn compute_pick_condition(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let Some(&(index, p)) = cx.candidates.get(cx.cursor) else {
        return Err(Failure::new(
            FailureKind::Exhausted,
            format!(
                "none of the {} ranked grasps of `{}` can be approached from where the robot stands",
                cx.candidates.len(),
                env.asm.node_name(cx.picked())
            ),
        ));
    };
    if cx.grasp.as_ref().is_none_or(|g| g.index != index) {
        cx.grasp = Some(chosen(env, cx, index, false));
    }
    let node = cx.picked();
    let world_from_node = env.belief.pose(node).ok_or_else(|| infeasible("the part has no believed pose"))?;
    let current = env.robot.configuration();
    let scene = env.belief.scene.clone();
    let mut at_grasp = scene.clone();
    if let Some(object) = env.belief.object(node) {
        for link in env.model.finger_links() {
            at_grasp.allow(Entity::Link(link), Entity::Object(object), env.model);
        }
    }
    let grasp = cx.grasp.clone().expect("set above");
    for flipped in [grasp.flipped, !grasp.flipped] {
        let ty = env.asm.part_type(env.asm.owner(node)).expect("checked");
        let object_from_tcp = ty.grasps[index].object_from_tcp(flipped);
        let world_from_grasp = world_from_node * object_from_tcp;
        let pre_grasp = world_from_grasp * Iso3::translation(0.0, 0.0, -PRE_GRASP_M);
        let q = approach_config(env, &world_from_grasp, &pre_grasp, &current, (&at_grasp, &scene), 0.0);
        if let Some(q) = q {
            cx.grasp = Some(Chosen { index, flipped, object_from_tcp, p_task: p });
            cx.goal = Some(q);
            cx.tool_target = Some(world_from_grasp);
            return Ok(());
        }
    }
    cx.cursor += 1;
    Err(infeasible(format!(
        "no IK for the pre-grasp of grasp {} ({} of {} candidates, P(C)={p:.2})",
        index + 1,
        cx.cursor,
        cx.candidates.len()
    )))
}

/// Control gripper: open to the pre-grasp posture.
pub fn control_gripper_pre_grasp(env: &mut Env) -> Outcome {
    env.robot.grip(Grip::Open)?;
    Ok(())
}

/// Grasp strategy: move straight to the grasp pose, close the gripper. When it closes on
/// nothing, open it and back off to the pre-grasp pose, so that another try starts clear.
pub fn grasp_strategy(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let node = cx.picked();
    let mut target = cx.tool_target.ok_or_else(|| infeasible("no grasp pose was computed"))?;
    super::localize::localized(env)?;
    if super::locate::locate_again(env, cx, Target::Picked)
        && let (Some(world_from_node), Some(grasp)) = (env.belief.pose(node), &cx.grasp)
    {
        target = world_from_node * grasp.object_from_tcp;
        cx.tool_target = Some(target);
    }
    let object = env.belief.object(node).ok_or_else(|| infeasible("the part is not in the scene"))?;
    let allow: Vec<(Entity, Entity)> =
        env.model.finger_links().into_iter().map(|l| (Entity::Link(l), Entity::Object(object))).collect();
    let pre_grasp = tool_pose(env);
    let approach = line(env, &target, &allow)?;
    motion::follow(env, &approach)?;
    // The fingers stand on the picked part as wide as its grasp says (5 mm or a tenth either
    // way: a grasp's width is the part's own, and detections are millimetres off).
    let owner = env.asm.owner(node);
    let index = cx.grasp.as_ref().map(|g| g.index).ok_or_else(|| infeasible("no grasp was chosen"))?;
    let width_m = env.asm.part_type(owner).and_then(|ty| ty.grasps.get(index)).map_or(0.0, |g| g.width_m);
    let name = env.asm.part(owner).name.clone();
    let meant = Meant { name: &name, width_m: Some(width_m), tolerance_m: (0.1 * width_m).max(0.005) };
    let Err(why) = close_on(env, meant) else {
        return Ok(());
    };
    env.robot.grip(Grip::Open)?;
    let back = line(env, &pre_grasp, &allow)?;
    motion::follow(env, &back)?;
    Err(Failure::new(FailureKind::Slipped, why.to_string()))
}

/// Lift object: the part now moves with the gripper (in the belief too); lift it straight up.
pub fn lift_object(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let node = cx.picked();
    let grasp = cx.grasp.clone().ok_or_else(|| infeasible("no grasp was chosen"))?;
    // The fingers stand where they stopped on the part.
    let width_m = env.robot.gripper().width_m;
    env.belief.attach(env.model, node, grasp.object_from_tcp.inverse(), width_m);
    let object = env.belief.object(node).ok_or_else(|| infeasible("the part is not in the scene"))?;
    let before = tool_pose(env) * grasp.object_from_tcp.inverse();
    let up = raised(&tool_pose(env), LIFT_M);
    let trajectory = line(env, &up, &[(Entity::Object(object), Entity::Object(env.belief.table))])?;
    motion::follow(env, &trajectory)?;
    // Lifted, the gripper tells whether the part came along: fingers collapsed, pads free,
    // and it stayed where it stood.
    if let Err(slipped) = super::gripper::held_after_lift(&env.robot.gripper(), "part") {
        env.belief.detach(node, before);
        env.robot.grip(Grip::Open)?;
        return Err(slipped);
    }
    Ok(())
}
