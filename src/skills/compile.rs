//! From a checked program to one hierarchical state machine per step, in program order, with
//! the states and transitions of thesis figures 3.10 (P.R), 3.12 (P.I), 3.14 (Move and
//! locate) and 3.15 (Grasp object), and the P.U and P.T pipelines of chapters 4 and 5, under
//! the state names DESIGN.md lists. A step's machine holds its step kind's skills only
//! ([`StepMachine`]), and every state is named for the skill it runs.
//!
//! Recoveries, all bounded: Plan platform locations draws again when it found nothing; Plan
//! camera pose tries another viewing pose when the move there or the detection fails; Compute
//! pick condition falls back to the next-ranked grasp, and when none can be approached from
//! where the robot stands, platform locations are planned again from what was seen; a grasp
//! that closes on nothing locates the part again; an insert out of reach from where the robot
//! stands moves to another place location and locates the base part from there; a jammed
//! insert locates the base part again, then the part in the hand (the jam may have turned it
//! there), and retries. A motion whose planning runs out of budget
//! is replanned inside Move joint goal.

use super::hsm::{Drawable, FailureKind, Machine, On, State};
use super::{KnownSkill, Skill, Target, TrackedSkill, UnknownSkill};
use crate::assembly::{Assembly, ObjectId, StepOp};

/// Why a step has no machine.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CompileError {
    #[error("step {0} did not resolve; check the program first")]
    Unresolved(usize),
}

/// One step's machine, of its step kind's skills.
#[derive(Clone, Debug, PartialEq)]
pub enum StepMachine {
    /// A P.R or P.I; its context comes from replaying the program (`assembly::tasks`).
    Known(Machine<KnownSkill>),
    /// A P.U of `object`, lifting it by `lift_m`.
    Unknown { machine: Machine<UnknownSkill>, object: ObjectId, lift_m: f64 },
    /// A P.T of `object`, lifting it by `lift_m`.
    Tracked { machine: Machine<TrackedSkill>, object: ObjectId, lift_m: f64 },
}

impl Drawable for StepMachine {
    fn outline(&self) -> Machine<()> {
        match self {
            StepMachine::Known(m) => m.outline(),
            StepMachine::Unknown { machine, .. } => machine.outline(),
            StepMachine::Tracked { machine, .. } => machine.outline(),
        }
    }
}

/// A state that runs `s`, under the skill's own name: states name what they run.
fn skill<S: Skill>(s: S) -> (String, State<S>) {
    (s.name().to_string(), State::Skill(s))
}

fn machine<S>(name: &str, m: Machine<S>) -> (String, State<S>) {
    (name.to_string(), State::Machine(m))
}

/// Move and locate (fig. 3.14).
pub fn move_and_locate(target: Target) -> Machine<KnownSkill> {
    Machine::sequence(
        "MoveAndLocate",
        vec![
            skill(KnownSkill::GetInitialLocation(target)),
            skill(KnownSkill::PlanCameraPose(target)),
            skill(KnownSkill::MoveJointGoal),
            skill(KnownSkill::LocateObject(target)),
        ],
    )
    .recover("MoveJointGoal", On::AnyFailure, "PlanCameraPose", 3)
    .recover("LocateObject", On::Failure(FailureKind::NotDetected), "PlanCameraPose", 3)
}

/// Grasp object (fig. 3.15); `candidates` bounds the fall-backs to the next-ranked grasp.
pub fn grasp_object(candidates: u32) -> Machine<KnownSkill> {
    Machine::sequence(
        "GraspObject",
        vec![
            skill(KnownSkill::VerifyObject),
            machine("LocateObject", move_and_locate(Target::Picked)),
            skill(KnownSkill::ComputePickCondition),
            skill(KnownSkill::ControlGripperPreGrasp),
            skill(KnownSkill::MoveJointGoal),
            skill(KnownSkill::GraspStrategy),
            skill(KnownSkill::LiftObject),
        ],
    )
    .recover("ComputePickCondition", On::Failure(FailureKind::Infeasible), "ComputePickCondition", candidates)
    .recover("MoveJointGoal", On::AnyFailure, "ComputePickCondition", 2)
    .recover("GraspStrategy", On::Failure(FailureKind::Slipped), "LocateObject", 3)
    .recover("GraspStrategy", On::Failure(FailureKind::Infeasible), "ComputePickCondition", 2)
    .recover("LiftObject", On::Failure(FailureKind::Slipped), "LocateObject", 1)
}

/// Fall-backs to the next-ranked grasp allowed in one Grasp object.
const GRASP_FALLBACKS: u32 = 8;

/// P.U (thesis chapter 4). A grasp that does not hold observes and synthesizes again (and
/// one that lets the object slip out as it lifts finds the object anew, where it fell); a
/// pre-grasp out of reach synthesizes again (with another seed); a failed motion to the
/// viewing location plans another; a failed detection looks again. All bounded.
fn pick_unknown(name: String) -> Machine<UnknownSkill> {
    Machine::sequence(
        name,
        vec![
            skill(UnknownSkill::DetectObject),
            skill(UnknownSkill::PlanViewLocation),
            skill(UnknownSkill::MoveJointGoal),
            skill(UnknownSkill::ObserveObject),
            skill(UnknownSkill::SynthesizeGrasp),
            skill(UnknownSkill::ComputePreGraspIK),
            skill(UnknownSkill::ControlGripperPreTouch),
            skill(UnknownSkill::MoveToPreGrasp),
            skill(UnknownSkill::MoveToPreTouch),
            skill(UnknownSkill::CloseGripper),
            skill(UnknownSkill::LiftObject),
            skill(UnknownSkill::PlaceBack),
            skill(UnknownSkill::ReleaseObject),
            skill(UnknownSkill::MoveToPreGraspLinear),
        ],
    )
    .recover("DetectObject", On::Failure(FailureKind::NotDetected), "DetectObject", 3)
    .recover("PlanViewLocation", On::Failure(FailureKind::Infeasible), "PlanViewLocation", 2)
    .recover("ObserveObject", On::Failure(FailureKind::Infeasible), "PlanViewLocation", 2)
    .recover("ComputePreGraspIK", On::Failure(FailureKind::Infeasible), "SynthesizeGrasp", 2)
    .recover("CloseGripper", On::Failure(FailureKind::Slipped), "ObserveObject", 2)
    .recover("LiftObject", On::Failure(FailureKind::Slipped), "DetectObject", 1)
}

/// P.T (thesis chapter 5, fig. 5.1): the grasp phases of the closed loop. No recoveries: a
/// light roll pushed over stays down, and every failure stops the robot with its reason.
fn pick_tracked(name: String) -> Machine<TrackedSkill> {
    Machine::sequence(
        name,
        vec![
            skill(TrackedSkill::EstimateObject),
            skill(TrackedSkill::PlanPreGrasp),
            skill(TrackedSkill::ControlGripperPreTouch),
            skill(TrackedSkill::PreGraspPhase),
            skill(TrackedSkill::GraspMotionPhase),
            skill(TrackedSkill::ForceClosurePhase),
            skill(TrackedSkill::LiftObject),
            skill(TrackedSkill::PlaceBack),
            skill(TrackedSkill::ReleaseObject),
            skill(TrackedSkill::MoveToPreGraspLinear),
        ],
    )
    .recover("EstimateObject", On::Failure(FailureKind::NotDetected), "EstimateObject", 3)
    .recover("PlanPreGrasp", On::Failure(FailureKind::Infeasible), "PlanPreGrasp", 2)
}

/// P.R (fig. 3.10).
fn reconfigure(name: String) -> Machine<KnownSkill> {
    Machine::sequence(
        name,
        vec![
            skill(KnownSkill::PlanPlatformLocations),
            machine("GraspObject", grasp_object(GRASP_FALLBACKS)),
            skill(KnownSkill::MoveToPrePlace),
            skill(KnownSkill::PlaceDown),
            skill(KnownSkill::ReleaseObject),
            skill(KnownSkill::DetachObject),
            skill(KnownSkill::UpdateObjectPose),
            skill(KnownSkill::MoveToPrePlaceLinear),
        ],
    )
    .recover("PlanPlatformLocations", On::Failure(FailureKind::Infeasible), "PlanPlatformLocations", 2)
    .recover("GraspObject", On::Failure(FailureKind::Exhausted), "PlanPlatformLocations", 2)
}

/// P.I (fig. 3.12).
fn insert(name: String) -> Machine<KnownSkill> {
    Machine::sequence(
        name,
        vec![
            skill(KnownSkill::PlanPlatformLocations),
            machine("PickObjectA", grasp_object(GRASP_FALLBACKS)),
            skill(KnownSkill::ComputePreInsertIK),
            machine("LocateObjectB", move_and_locate(Target::Base)),
            skill(KnownSkill::ComputeInsertPose),
            skill(KnownSkill::MoveToPreInsert),
            skill(KnownSkill::MoveToInsert),
            skill(KnownSkill::ReleaseObject),
            skill(KnownSkill::DetachObject),
            skill(KnownSkill::RemoveParts),
            skill(KnownSkill::UpdateSubProduct),
            skill(KnownSkill::Lift),
        ],
    )
    .recover("PlanPlatformLocations", On::Failure(FailureKind::Infeasible), "PlanPlatformLocations", 2)
    .recover("PickObjectA", On::Failure(FailureKind::Exhausted), "PlanPlatformLocations", 2)
    .recover("ComputeInsertPose", On::Failure(FailureKind::Exhausted), "LocateObjectB", 2)
    .recover("MoveToInsert", On::Failure(FailureKind::Jammed), "LocateObjectB", 3)
}

/// The machine of one step; `number` counts from 1.
pub fn compile_step(asm: &Assembly, number: usize) -> Result<StepMachine, CompileError> {
    let step = &asm.steps[number - 1];
    let name = format!("step {number} {} {}", step.keyword, picked_name(asm, number));
    match &step.op {
        StepOp::Reconfigure { .. } => Ok(StepMachine::Known(reconfigure(name))),
        StepOp::Insert { .. } => Ok(StepMachine::Known(insert(name))),
        &StepOp::PickUnknown { object, lift_m } => {
            Ok(StepMachine::Unknown { machine: pick_unknown(name), object, lift_m })
        }
        &StepOp::PickTracked { object, lift_m } => {
            Ok(StepMachine::Tracked { machine: pick_tracked(name), object, lift_m })
        }
        StepOp::Unresolved { .. } => Err(CompileError::Unresolved(number)),
    }
}

/// One machine per step, in program order.
pub fn compile(asm: &Assembly) -> Result<Vec<StepMachine>, CompileError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every state that runs a skill carries the skill's own name, down every sub-machine.
    fn named_for_their_skills<S: Skill>(m: &Machine<S>) -> Vec<String> {
        let mut wrong = Vec::new();
        for node in &m.nodes {
            match &node.state {
                State::Skill(s) if s.name() != node.name => wrong.push(format!("{} runs {}", node.name, s.name())),
                State::Skill(_) => {}
                State::Machine(sub) => wrong.extend(named_for_their_skills(sub)),
            }
        }
        wrong
    }

    #[test]
    fn states_say_what_they_run() {
        for m in [reconfigure("P.R".into()), insert("P.I".into())] {
            assert_eq!(named_for_their_skills(&m), Vec::<String>::new());
        }
        assert_eq!(named_for_their_skills(&pick_unknown("P.U".into())), Vec::<String>::new());
        let tracked = pick_tracked("P.T".into());
        assert_eq!(named_for_their_skills(&tracked), Vec::<String>::new());
        let phase = tracked.nodes.iter().find(|n| n.name == "PreGraspPhase").map(|n| &n.state);
        assert_eq!(phase, Some(&State::Skill(TrackedSkill::PreGraspPhase)));
    }
}
