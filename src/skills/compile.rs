//! From a checked program to one hierarchical state machine per step, in program order, with
//! the states and transitions of thesis figures 3.10 (P.R), 3.12 (P.I), 3.14 (Move and
//! locate) and 3.15 (Grasp object), under the state names DESIGN.md lists.
//!
//! Recoveries, all bounded: Plan platform locations draws again when it found nothing; Plan
//! camera pose tries another viewing pose when the move there or the detection fails; Compute
//! pick condition falls back to the next-ranked grasp, and when none can be approached from
//! where the robot stands, platform locations are planned again from what was seen; a grasp
//! that closes on nothing locates the part again; an insert out of reach from where the robot
//! stands moves to another place location and locates the base part from there; a jammed
//! insert locates the base part again and retries. A motion whose planning runs out of budget
//! is replanned inside Move joint goal.

use super::hsm::{FailureKind, Machine, On, State};
use super::{Skill, Target};
use crate::assembly::{Assembly, StepOp};

/// Why a step has no machine.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CompileError {
    #[error("step {0} did not resolve; check the program first")]
    Unresolved(usize),
}

fn skill(s: Skill) -> (String, State<Skill>) {
    (s.name().to_string(), State::Skill(s))
}

fn machine(name: &str, m: Machine<Skill>) -> (String, State<Skill>) {
    (name.to_string(), State::Machine(m))
}

/// Move and locate (fig. 3.14).
pub fn move_and_locate(target: Target) -> Machine<Skill> {
    Machine::sequence(
        "MoveAndLocate",
        vec![
            skill(Skill::GetInitialLocation(target)),
            skill(Skill::PlanCameraPose(target)),
            skill(Skill::MoveJointGoal),
            skill(Skill::LocateObject(target)),
        ],
    )
    .recover("MoveJointGoal", On::AnyFailure, "PlanCameraPose", 3)
    .recover("LocateObject", On::Failure(FailureKind::NotDetected), "PlanCameraPose", 3)
}

/// Grasp object (fig. 3.15); `candidates` bounds the fall-backs to the next-ranked grasp.
pub fn grasp_object(candidates: u32) -> Machine<Skill> {
    Machine::sequence(
        "GraspObject",
        vec![
            skill(Skill::VerifyObject),
            machine("LocateObject", move_and_locate(Target::Picked)),
            skill(Skill::ComputePickCondition),
            skill(Skill::ControlGripperPreGrasp),
            skill(Skill::MoveJointGoal),
            skill(Skill::GraspStrategy),
            skill(Skill::LiftObject),
        ],
    )
    .recover("ComputePickCondition", On::Failure(FailureKind::Infeasible), "ComputePickCondition", candidates)
    .recover("MoveJointGoal", On::AnyFailure, "ComputePickCondition", 2)
    .recover("GraspStrategy", On::Failure(FailureKind::Slipped), "LocateObject", 3)
    .recover("GraspStrategy", On::Failure(FailureKind::Infeasible), "ComputePickCondition", 2)
}

/// Fall-backs to the next-ranked grasp allowed in one Grasp object.
const GRASP_FALLBACKS: u32 = 8;

/// P.U (thesis chapter 4). A grasp that does not hold observes and synthesizes again; a
/// pre-grasp out of reach synthesizes again (with another seed); a failed motion to the
/// viewing location plans another; a failed detection looks again. All bounded.
fn pick_unknown(name: String) -> Machine<Skill> {
    Machine::sequence(
        name,
        vec![
            skill(Skill::DetectObject),
            skill(Skill::PlanViewLocation),
            skill(Skill::MoveJointGoal),
            skill(Skill::ObserveObject),
            skill(Skill::SynthesizeGrasp),
            skill(Skill::ComputePreGraspIK),
            skill(Skill::ControlGripperPreTouch),
            ("MoveToPreGrasp".to_string(), State::Skill(Skill::MoveJointGoal)),
            skill(Skill::MoveToPreTouch),
            skill(Skill::CloseGripper),
            skill(Skill::LiftObject),
            skill(Skill::PlaceBack),
            skill(Skill::ReleaseObject),
            skill(Skill::MoveToPreGraspLinear),
        ],
    )
    .recover("DetectObject", On::Failure(FailureKind::NotDetected), "DetectObject", 3)
    .recover("PlanViewLocation", On::Failure(FailureKind::Infeasible), "PlanViewLocation", 2)
    .recover("ObserveObject", On::Failure(FailureKind::Infeasible), "PlanViewLocation", 2)
    .recover("ComputePreGraspIK", On::Failure(FailureKind::Infeasible), "SynthesizeGrasp", 2)
    .recover("CloseGripper", On::Failure(FailureKind::Slipped), "ObserveObject", 2)
}

/// P.T (thesis chapter 5, fig. 5.1): the grasp phases of the closed loop. No recoveries: a
/// light roll pushed over stays down, and every failure stops the robot with its reason.
fn pick_tracked(name: String) -> Machine<Skill> {
    Machine::sequence(
        name,
        vec![
            skill(Skill::EstimateObject),
            skill(Skill::PlanPreGrasp),
            skill(Skill::ControlGripperPreTouch),
            ("PreGraspPhase".to_string(), State::Skill(Skill::MoveJointGoal)),
            skill(Skill::GraspMotionPhase),
            skill(Skill::ForceClosurePhase),
            skill(Skill::LiftObject),
            skill(Skill::PlaceBack),
            skill(Skill::ReleaseObject),
            skill(Skill::MoveToPreGraspLinear),
        ],
    )
    .recover("EstimateObject", On::Failure(FailureKind::NotDetected), "EstimateObject", 3)
    .recover("PlanPreGrasp", On::Failure(FailureKind::Infeasible), "PlanPreGrasp", 2)
}

/// The machine of one step; `number` counts from 1.
pub fn compile_step(asm: &Assembly, number: usize) -> Result<Machine<Skill>, CompileError> {
    let step = &asm.steps[number - 1];
    let name = format!("step {number} {} {}", step.keyword, picked_name(asm, number));
    match &step.op {
        StepOp::Reconfigure { .. } => Ok(Machine::sequence(
            name,
            vec![
                skill(Skill::PlanPlatformLocations),
                machine("GraspObject", grasp_object(GRASP_FALLBACKS)),
                skill(Skill::MoveToPrePlace),
                skill(Skill::PlaceDown),
                skill(Skill::ReleaseObject),
                skill(Skill::DetachObject),
                skill(Skill::UpdateObjectPose),
                skill(Skill::MoveToPrePlaceLinear),
            ],
        )
        .recover("PlanPlatformLocations", On::Failure(FailureKind::Infeasible), "PlanPlatformLocations", 2)
        .recover("GraspObject", On::Failure(FailureKind::Exhausted), "PlanPlatformLocations", 2)),
        StepOp::Insert { .. } => Ok(Machine::sequence(
            name,
            vec![
                skill(Skill::PlanPlatformLocations),
                machine("PickObjectA", grasp_object(GRASP_FALLBACKS)),
                skill(Skill::ComputePreInsertIK),
                machine("LocateObjectB", move_and_locate(Target::Base)),
                skill(Skill::ComputeInsertPose),
                skill(Skill::MoveToPreInsert),
                skill(Skill::MoveToInsert),
                skill(Skill::ReleaseObject),
                skill(Skill::DetachObject),
                skill(Skill::RemoveParts),
                skill(Skill::UpdateSubProduct),
                skill(Skill::Lift),
            ],
        )
        .recover("PlanPlatformLocations", On::Failure(FailureKind::Infeasible), "PlanPlatformLocations", 2)
        .recover("PickObjectA", On::Failure(FailureKind::Exhausted), "PlanPlatformLocations", 2)
        .recover("ComputeInsertPose", On::Failure(FailureKind::Exhausted), "LocateObjectB", 2)
        .recover("MoveToInsert", On::Failure(FailureKind::Jammed), "LocateObjectB", 3)),
        StepOp::PickUnknown { .. } => Ok(pick_unknown(name)),
        StepOp::PickTracked { .. } => Ok(pick_tracked(name)),
        StepOp::Unresolved { .. } => Err(CompileError::Unresolved(number)),
    }
}

/// One machine per step, in program order.
pub fn compile(asm: &Assembly) -> Result<Vec<Machine<Skill>>, CompileError> {
    (1..=asm.steps.len()).map(|n| compile_step(asm, n)).collect()
}

fn picked_name(asm: &Assembly, number: usize) -> String {
    match &asm.steps[number - 1].op {
        StepOp::Reconfigure { node, .. } => asm.node_name(node.node).to_string(),
        StepOp::Insert { inserted, .. } => asm.node_name(inserted.node).to_string(),
        StepOp::PickUnknown { object, .. } | StepOp::PickTracked { object, .. } => asm.object(*object).name.clone(),
        StepOp::Unresolved { .. } => String::new(),
    }
}
