//! The skills of thesis section 3.6 as states of hierarchical state machines: the low-level
//! skills (Move joint goal, Move cartesian goal, Control gripper, Plan IK, Detach object,
//! Merge assembly parts, Remove part, Update object), the hierarchical ones (Plan platform
//! locations, Move and locate, Grasp object; figures 3.14 and 3.15) and the assembly skills
//! P.R and P.I (figures 3.10 and 3.12), and P.U (chapter 4: observe, fuse, synthesize, pick,
//! place back). [`compile`](mod@compile) turns a checked program into one machine
//! per step; [`StepRunner`] runs one against a [`crate::backend::Robot`].
//!
//! **Invariant:** skills command the robot only through the backend trait and decide only on
//! what they believe ([`Belief`]); the simulator's ground truth never reaches them.

mod belief;
pub mod compile;
mod failure;
mod gripper;
pub mod hsm;
mod insert;
mod locate;
mod motion;
mod object;
mod pick;
mod place;
pub mod tracked;
pub mod unknown;

pub use belief::{Belief, BeliefError, MergeError, TaskError};
pub use compile::compile;
pub use gripper::NotHeld;

use crate::assembly::tasks::StepTask;
use crate::assembly::{Assembly, NodeId};
use crate::backend::Robot as Backend;
use crate::geom::Iso3;
use crate::kinematics::Solver;
use crate::placement::platform::PlatformPlan;
use crate::placement::sample::Sampler;
use crate::planning::MotionLimits;
use crate::robot::Robot;
use failure::infeasible;
use hsm::{Failure, FailureKind, Outcome};
use rand::rngs::StdRng;

/// Which node a Move and locate looks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The node the step picks (object A of a P.I).
    Picked,
    /// The node it is inserted into (object B).
    Base,
}

/// The skills, by the names the thesis and DESIGN.md give their states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skill {
    PlanPlatformLocations,
    VerifyObject,
    GetInitialLocation(Target),
    PlanCameraPose(Target),
    MoveJointGoal,
    LocateObject(Target),
    ComputePickCondition,
    ControlGripperPreGrasp,
    GraspStrategy,
    LiftObject,
    MoveToPrePlace,
    PlaceDown,
    ReleaseObject,
    DetachObject,
    UpdateObjectPose,
    MoveToPrePlaceLinear,
    ComputePreInsertIK,
    ComputeInsertPose,
    MoveToPreInsert,
    MoveToInsert,
    RemoveParts,
    UpdateSubProduct,
    Lift,
    DetectObject,
    PlanViewLocation,
    ObserveObject,
    SynthesizeGrasp,
    ComputePreGraspIK,
    ControlGripperPreTouch,
    MoveToPreTouch,
    CloseGripper,
    PlaceBack,
    MoveToPreGraspLinear,
    EstimateObject,
    PlanPreGrasp,
    GraspMotionPhase,
    ForceClosurePhase,
}

impl Skill {
    pub fn name(self) -> &'static str {
        match self {
            Skill::PlanPlatformLocations => "PlanPlatformLocations",
            Skill::VerifyObject => "VerifyObject",
            Skill::GetInitialLocation(_) => "GetInitialLocation",
            Skill::PlanCameraPose(_) => "PlanCameraPose",
            Skill::MoveJointGoal => "MoveJointGoal",
            Skill::LocateObject(_) => "LocateObject",
            Skill::ComputePickCondition => "ComputePickCondition",
            Skill::ControlGripperPreGrasp => "ControlGripperPreGrasp",
            Skill::GraspStrategy => "GraspStrategy",
            Skill::LiftObject => "LiftObject",
            Skill::MoveToPrePlace => "MoveToPrePlace",
            Skill::PlaceDown => "PlaceDown",
            Skill::ReleaseObject => "ReleaseObject",
            Skill::DetachObject => "DetachObject",
            Skill::UpdateObjectPose => "UpdateObjectPose",
            Skill::MoveToPrePlaceLinear => "MoveToPrePlaceLinear",
            Skill::ComputePreInsertIK => "ComputePreInsertIK",
            Skill::ComputeInsertPose => "ComputeInsertPose",
            Skill::MoveToPreInsert => "MoveToPreInsert",
            Skill::MoveToInsert => "MoveToInsert",
            Skill::RemoveParts => "RemoveParts",
            Skill::UpdateSubProduct => "UpdateSubProduct",
            Skill::Lift => "Lift",
            Skill::DetectObject => "DetectObject",
            Skill::PlanViewLocation => "PlanViewLocation",
            Skill::ObserveObject => "ObserveObject",
            Skill::SynthesizeGrasp => "SynthesizeGrasp",
            Skill::ComputePreGraspIK => "ComputePreGraspIK",
            Skill::ControlGripperPreTouch => "ControlGripperPreTouch",
            Skill::MoveToPreTouch => "MoveToPreTouch",
            Skill::CloseGripper => "CloseGripper",
            Skill::PlaceBack => "PlaceBack",
            Skill::MoveToPreGraspLinear => "MoveToPreGraspLinear",
            Skill::EstimateObject => "EstimateObject",
            Skill::PlanPreGrasp => "PlanPreGrasp",
            Skill::GraspMotionPhase => "GraspMotionPhase",
            Skill::ForceClosurePhase => "ForceClosurePhase",
        }
    }
}

/// How base and arm share a motion (thesis section 3.9.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coordination {
    /// Base and arm move together on one whole-body trajectory.
    Coordinated,
    /// The base moves first, then the arm: the "traditional approach".
    Sequential,
}

pub use crate::placement::{LIFT_M, PRE_GRASP_M, PRE_INSERT_M};

/// What the skills of a run share: the robot model and the program, the robot, the belief,
/// and the solvers.
pub struct Env<'a> {
    pub model: &'a Robot,
    pub asm: &'a Assembly,
    pub robot: &'a mut dyn Backend,
    pub belief: Belief,
    pub sampler: Sampler<'a>,
    pub solver: Solver<'a>,
    pub limits: MotionLimits,
    pub coordination: Coordination,
    pub rng: StdRng,
    /// Cameras: one on the arm (for Move and locate) and one on the base, by index.
    pub arm_camera: Option<usize>,
    /// Seconds of planned joint-space motion followed so far (Move joint goal): the motions
    /// the coordinated and the sequential mode plan differently.
    pub planned_s: f64,
    /// How P.T steps choose their pre-touch.
    pub tracking: tracked::Tracking,
}

/// The chosen grasp of a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Chosen {
    /// Index into the picked part type's grasps.
    pub index: usize,
    pub flipped: bool,
    pub object_from_tcp: Iso3,
    /// P(C=1|u,t).
    pub p_task: f64,
}

/// The typed context the states of one step share.
#[derive(Clone, Debug)]
pub struct StepContext {
    /// From replaying the program: planes and placing; poses as planned.
    pub planned: StepTask,
    /// The same with the poses the belief held when platform locations were planned.
    pub task: StepTask,
    /// Ranked candidate grasps (indices into the part type's grasps, best first) and the one
    /// being tried.
    pub candidates: Vec<(usize, f64)>,
    pub cursor: usize,
    pub grasp: Option<Chosen>,
    pub platform: Option<PlatformPlan>,
    /// How many viewing poses Move and locate has tried.
    pub view_tries: u32,
    /// Where the next Move joint goal goes.
    pub goal: Option<Vec<f64>>,
    /// Tool poses of the approach: grasp, place or insert.
    pub tool_target: Option<Iso3>,
    /// The tool pose the insert starts from.
    pub pre_insert: Option<Iso3>,
}

impl StepContext {
    pub fn new(planned: StepTask) -> StepContext {
        StepContext {
            task: planned.clone(),
            planned,
            candidates: Vec::new(),
            cursor: 0,
            grasp: None,
            platform: None,
            view_tries: 0,
            goal: None,
            tool_target: None,
            pre_insert: None,
        }
    }

    pub fn picked(&self) -> NodeId {
        self.planned.picked
    }
}

/// The context of one step: a P.R or P.I of known parts, or a P.U.
#[derive(Clone, Debug)]
pub enum Context {
    Known(StepContext),
    Unknown(unknown::UnknownContext),
    Tracked(tracked::TrackedContext),
}

/// Runs the states of one step: [`hsm::Execute`] for the skills.
pub struct StepRunner<'e, 'a, F: FnMut(&mut Env, &[String], Option<&Outcome>)> {
    pub env: &'e mut Env<'a>,
    pub cx: Context,
    /// Hears every state entered (`None`) and left (`Some(outcome)`).
    pub listen: F,
    pub interrupt: &'e std::sync::atomic::AtomicBool,
}

impl<F: FnMut(&mut Env, &[String], Option<&Outcome>)> hsm::Execute<Skill> for StepRunner<'_, '_, F> {
    fn execute(&mut self, skill: &Skill) -> Outcome {
        let env = &mut *self.env;
        match &mut self.cx {
            Context::Known(cx) => known(env, cx, *skill),
            Context::Unknown(cx) => pick_unknown(env, cx, *skill),
            Context::Tracked(cx) => pick_tracked(env, cx, *skill),
        }
    }

    fn entered(&mut self, path: &[String]) {
        (self.listen)(self.env, path, None);
    }

    fn left(&mut self, path: &[String], outcome: &Outcome) {
        (self.listen)(self.env, path, Some(outcome));
    }

    fn interrupted(&self) -> bool {
        self.interrupt.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// The skills of P.R and P.I.
fn known(env: &mut Env, cx: &mut StepContext, skill: Skill) -> Outcome {
    match skill {
        Skill::PlanPlatformLocations => pick::plan_platform_locations(env, cx),
        Skill::VerifyObject => pick::verify_object(env, cx),
        Skill::GetInitialLocation(t) => locate::get_initial_location(env, cx, t),
        Skill::PlanCameraPose(t) => locate::plan_camera_pose(env, cx, t),
        Skill::MoveJointGoal => motion::move_joint_goal(env, cx),
        Skill::LocateObject(t) => locate::locate_object(env, cx, t),
        Skill::ComputePickCondition => pick::compute_pick_condition(env, cx),
        Skill::ControlGripperPreGrasp => pick::control_gripper_pre_grasp(env),
        Skill::GraspStrategy => pick::grasp_strategy(env, cx),
        Skill::LiftObject => pick::lift_object(env, cx),
        Skill::MoveToPrePlace => place::move_to_pre_place(env, cx),
        Skill::PlaceDown => place::place_down(env, cx),
        Skill::ReleaseObject => place::release_object(env),
        Skill::DetachObject => place::detach_object(env, cx),
        Skill::UpdateObjectPose => place::update_object_pose(env, cx),
        Skill::MoveToPrePlaceLinear => place::move_to_pre_place_linear(env, cx),
        Skill::ComputePreInsertIK => insert::compute_pre_insert_ik(env, cx),
        Skill::ComputeInsertPose => insert::compute_insert_pose(env, cx),
        Skill::MoveToPreInsert => motion::move_joint_goal(env, cx),
        Skill::MoveToInsert => insert::move_to_insert(env, cx),
        Skill::RemoveParts => insert::remove_parts(env, cx),
        Skill::UpdateSubProduct => insert::update_sub_product(env, cx),
        Skill::Lift => insert::lift(env, cx),
        other => Err(not_in_step(other, "a P.R or P.I")),
    }
}

/// The skills of P.U.
fn pick_unknown(env: &mut Env, cx: &mut unknown::UnknownContext, skill: Skill) -> Outcome {
    match skill {
        Skill::DetectObject => unknown::detect_object(env, cx),
        Skill::PlanViewLocation => unknown::plan_view_location(env, cx),
        Skill::MoveJointGoal => {
            let goal = cx.goal.clone().ok_or_else(|| infeasible("no joint goal was planned"))?;
            motion::move_to(env, &goal)
        }
        Skill::ObserveObject => unknown::observe_object(env, cx),
        Skill::SynthesizeGrasp => unknown::synthesize_grasp(env, cx),
        Skill::ComputePreGraspIK => unknown::compute_pre_grasp_ik(env, cx),
        Skill::ControlGripperPreTouch => unknown::control_gripper_pre_touch(env, cx),
        Skill::MoveToPreTouch => unknown::move_to_pre_touch(env, cx),
        Skill::CloseGripper => unknown::close_gripper(env, cx),
        Skill::LiftObject => unknown::lift_object(env, cx),
        Skill::PlaceBack => unknown::place_back(env, cx),
        Skill::ReleaseObject => unknown::release_object(env, cx),
        Skill::MoveToPreGraspLinear => unknown::move_to_pre_grasp_linear(env, cx),
        other => Err(not_in_step(other, "a P.U")),
    }
}

/// The skills of P.T.
fn pick_tracked(env: &mut Env, cx: &mut tracked::TrackedContext, skill: Skill) -> Outcome {
    match skill {
        Skill::EstimateObject => tracked::estimate_object(env, cx),
        Skill::PlanPreGrasp => tracked::plan_pre_grasp(env, cx),
        Skill::ControlGripperPreTouch => tracked::control_gripper_pre_touch(env, cx),
        Skill::MoveJointGoal => tracked::pre_grasp_phase(env, cx),
        Skill::GraspMotionPhase => tracked::grasp_motion_phase(env, cx),
        Skill::ForceClosurePhase => tracked::force_closure_phase(env, cx),
        Skill::LiftObject => tracked::lift_object(env, cx),
        Skill::PlaceBack => tracked::place_back(env, cx),
        Skill::ReleaseObject => tracked::release_object(env, cx),
        Skill::MoveToPreGraspLinear => tracked::move_to_pre_grasp_linear(env, cx),
        other => Err(not_in_step(other, "a P.T")),
    }
}

/// A skill compiled into a step it does not belong to: a bug of the compiler, reported.
fn not_in_step(skill: Skill, step: &str) -> Failure {
    Failure::new(FailureKind::Unsupported, format!("the state {} has no meaning in {step}", skill.name()))
}
