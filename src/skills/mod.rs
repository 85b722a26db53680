//! The skills of thesis section 3.6 as states of hierarchical state machines: the low-level
//! skills (Move joint goal, Move cartesian goal, Control gripper, Plan IK, Detach object,
//! Merge assembly parts, Remove part, Update object), the hierarchical ones (Plan platform
//! locations, Move and locate, Grasp object; figures 3.14 and 3.15) and the assembly skills
//! P.R and P.I (figures 3.10 and 3.12), P.U (chapter 4: observe, fuse, synthesize, pick,
//! place back) and P.T (chapter 5: track, pick in the closed loop, place back). Each step kind
//! has its own skill enum ([`KnownSkill`], [`UnknownSkill`], [`TrackedSkill`]) with its own
//! context, so a skill compiled into the wrong kind of step does not compile.
//! [`compile`](mod@compile) turns a checked program into one machine per step; a [`Step`] is
//! such a machine with its context, and [`StepRunner`] runs it against a
//! [`crate::backend::Robot`].
//!
//! **Invariant:** skills command the robot only through the backend trait and decide only on
//! what they believe ([`Belief`]); the simulator's ground truth never reaches them.

mod belief;
pub mod compile;
mod failure;
mod gripper;
pub mod hsm;
mod insert;
pub mod localize;
mod locate;
mod motion;
mod object;
mod pick;
mod place;
pub mod tracked;
pub mod unknown;

pub use belief::{Belief, BeliefError, MergeError, TaskError};
pub use compile::{StepMachine, compile};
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
use hsm::{Machine, Outcome};
use rand::rngs::StdRng;

/// Which node a Move and locate looks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The node the step picks (object A of a P.I).
    Picked,
    /// The node it is inserted into (object B).
    Base,
}

/// A step kind's skills: what its states share while a step runs, and what each skill does.
/// Each step kind has its own skill enum, so a machine of one kind cannot hold another's
/// skill: `Machine<KnownSkill>` is a P.R or P.I, and a P.T state is a [`TrackedSkill`].
///
/// ```compile_fail,E0308
/// use skillasm::skills::hsm::{Machine, State};
/// use skillasm::skills::{KnownSkill, TrackedSkill};
/// let _: Machine<KnownSkill> =
///     Machine::sequence("step 1", vec![("PreGraspPhase".into(), State::Skill(TrackedSkill::PreGraspPhase))]);
/// ```
pub trait Skill: Copy {
    /// What the states of one step of this kind share.
    type Context;
    /// The name of the state that runs the skill, as the thesis and DESIGN.md give it.
    fn name(self) -> &'static str;
    fn run(self, env: &mut Env, cx: &mut Self::Context) -> Outcome;
}

/// The skills of P.R and P.I (figures 3.10, 3.12, 3.14, 3.15): on parts the program describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KnownSkill {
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
}

impl Skill for KnownSkill {
    type Context = StepContext;

    fn name(self) -> &'static str {
        match self {
            KnownSkill::PlanPlatformLocations => "PlanPlatformLocations",
            KnownSkill::VerifyObject => "VerifyObject",
            KnownSkill::GetInitialLocation(_) => "GetInitialLocation",
            KnownSkill::PlanCameraPose(_) => "PlanCameraPose",
            KnownSkill::MoveJointGoal => "MoveJointGoal",
            KnownSkill::LocateObject(_) => "LocateObject",
            KnownSkill::ComputePickCondition => "ComputePickCondition",
            KnownSkill::ControlGripperPreGrasp => "ControlGripperPreGrasp",
            KnownSkill::GraspStrategy => "GraspStrategy",
            KnownSkill::LiftObject => "LiftObject",
            KnownSkill::MoveToPrePlace => "MoveToPrePlace",
            KnownSkill::PlaceDown => "PlaceDown",
            KnownSkill::ReleaseObject => "ReleaseObject",
            KnownSkill::DetachObject => "DetachObject",
            KnownSkill::UpdateObjectPose => "UpdateObjectPose",
            KnownSkill::MoveToPrePlaceLinear => "MoveToPrePlaceLinear",
            KnownSkill::ComputePreInsertIK => "ComputePreInsertIK",
            KnownSkill::ComputeInsertPose => "ComputeInsertPose",
            KnownSkill::MoveToPreInsert => "MoveToPreInsert",
            KnownSkill::MoveToInsert => "MoveToInsert",
            KnownSkill::RemoveParts => "RemoveParts",
            KnownSkill::UpdateSubProduct => "UpdateSubProduct",
            KnownSkill::Lift => "Lift",
        }
    }

    fn run(self, env: &mut Env, cx: &mut StepContext) -> Outcome {
        match self {
            KnownSkill::PlanPlatformLocations => pick::plan_platform_locations(env, cx),
            KnownSkill::VerifyObject => pick::verify_object(env, cx),
            KnownSkill::GetInitialLocation(t) => locate::get_initial_location(env, cx, t),
            KnownSkill::PlanCameraPose(t) => locate::plan_camera_pose(env, cx, t),
            KnownSkill::MoveJointGoal => motion::move_joint_goal(env, cx),
            KnownSkill::LocateObject(t) => locate::locate_object(env, cx, t),
            KnownSkill::ComputePickCondition => pick::compute_pick_condition(env, cx),
            KnownSkill::ControlGripperPreGrasp => pick::control_gripper_pre_grasp(env),
            KnownSkill::GraspStrategy => pick::grasp_strategy(env, cx),
            KnownSkill::LiftObject => pick::lift_object(env, cx),
            KnownSkill::MoveToPrePlace => place::move_to_pre_place(env, cx),
            KnownSkill::PlaceDown => place::place_down(env, cx),
            KnownSkill::ReleaseObject => place::release_object(env),
            KnownSkill::DetachObject => place::detach_object(env, cx),
            KnownSkill::UpdateObjectPose => place::update_object_pose(env, cx),
            KnownSkill::MoveToPrePlaceLinear => place::move_to_pre_place_linear(env, cx),
            KnownSkill::ComputePreInsertIK => insert::compute_pre_insert_ik(env, cx),
            KnownSkill::ComputeInsertPose => insert::compute_insert_pose(env, cx),
            KnownSkill::MoveToPreInsert => motion::move_joint_goal(env, cx),
            KnownSkill::MoveToInsert => insert::move_to_insert(env, cx),
            KnownSkill::RemoveParts => insert::remove_parts(env, cx),
            KnownSkill::UpdateSubProduct => insert::update_sub_product(env, cx),
            KnownSkill::Lift => insert::lift(env, cx),
        }
    }
}

/// The skills of P.U (chapter 4): on an object known only through the cameras.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnknownSkill {
    DetectObject,
    PlanViewLocation,
    MoveJointGoal,
    ObserveObject,
    SynthesizeGrasp,
    ComputePreGraspIK,
    ControlGripperPreTouch,
    MoveToPreGrasp,
    MoveToPreTouch,
    CloseGripper,
    LiftObject,
    PlaceBack,
    ReleaseObject,
    MoveToPreGraspLinear,
}

impl Skill for UnknownSkill {
    type Context = unknown::UnknownContext;

    fn name(self) -> &'static str {
        match self {
            UnknownSkill::DetectObject => "DetectObject",
            UnknownSkill::PlanViewLocation => "PlanViewLocation",
            UnknownSkill::MoveJointGoal => "MoveJointGoal",
            UnknownSkill::ObserveObject => "ObserveObject",
            UnknownSkill::SynthesizeGrasp => "SynthesizeGrasp",
            UnknownSkill::ComputePreGraspIK => "ComputePreGraspIK",
            UnknownSkill::ControlGripperPreTouch => "ControlGripperPreTouch",
            UnknownSkill::MoveToPreGrasp => "MoveToPreGrasp",
            UnknownSkill::MoveToPreTouch => "MoveToPreTouch",
            UnknownSkill::CloseGripper => "CloseGripper",
            UnknownSkill::LiftObject => "LiftObject",
            UnknownSkill::PlaceBack => "PlaceBack",
            UnknownSkill::ReleaseObject => "ReleaseObject",
            UnknownSkill::MoveToPreGraspLinear => "MoveToPreGraspLinear",
        }
    }

    fn run(self, env: &mut Env, cx: &mut unknown::UnknownContext) -> Outcome {
        match self {
            UnknownSkill::DetectObject => unknown::detect_object(env, cx),
            UnknownSkill::PlanViewLocation => unknown::plan_view_location(env, cx),
            // To the view location, and later to the pre-grasp: wherever the last plan said.
            UnknownSkill::MoveJointGoal | UnknownSkill::MoveToPreGrasp => unknown::move_joint_goal(env, cx),
            UnknownSkill::ObserveObject => unknown::observe_object(env, cx),
            UnknownSkill::SynthesizeGrasp => unknown::synthesize_grasp(env, cx),
            UnknownSkill::ComputePreGraspIK => unknown::compute_pre_grasp_ik(env, cx),
            UnknownSkill::ControlGripperPreTouch => unknown::control_gripper_pre_touch(env, cx),
            UnknownSkill::MoveToPreTouch => unknown::move_to_pre_touch(env, cx),
            UnknownSkill::CloseGripper => unknown::close_gripper(env, cx),
            UnknownSkill::LiftObject => unknown::lift_object(env, cx),
            UnknownSkill::PlaceBack => unknown::place_back(env, cx),
            UnknownSkill::ReleaseObject => unknown::release_object(env, cx),
            UnknownSkill::MoveToPreGraspLinear => unknown::move_to_pre_grasp_linear(env, cx),
        }
    }
}

/// The skills of P.T (chapter 5, fig. 5.1): on a roll known through a tracked estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackedSkill {
    EstimateObject,
    PlanPreGrasp,
    ControlGripperPreTouch,
    PreGraspPhase,
    GraspMotionPhase,
    ForceClosurePhase,
    LiftObject,
    PlaceBack,
    ReleaseObject,
    MoveToPreGraspLinear,
}

impl Skill for TrackedSkill {
    type Context = tracked::TrackedContext;

    fn name(self) -> &'static str {
        match self {
            TrackedSkill::EstimateObject => "EstimateObject",
            TrackedSkill::PlanPreGrasp => "PlanPreGrasp",
            TrackedSkill::ControlGripperPreTouch => "ControlGripperPreTouch",
            TrackedSkill::PreGraspPhase => "PreGraspPhase",
            TrackedSkill::GraspMotionPhase => "GraspMotionPhase",
            TrackedSkill::ForceClosurePhase => "ForceClosurePhase",
            TrackedSkill::LiftObject => "LiftObject",
            TrackedSkill::PlaceBack => "PlaceBack",
            TrackedSkill::ReleaseObject => "ReleaseObject",
            TrackedSkill::MoveToPreGraspLinear => "MoveToPreGraspLinear",
        }
    }

    fn run(self, env: &mut Env, cx: &mut tracked::TrackedContext) -> Outcome {
        match self {
            TrackedSkill::EstimateObject => tracked::estimate_object(env, cx),
            TrackedSkill::PlanPreGrasp => tracked::plan_pre_grasp(env, cx),
            TrackedSkill::ControlGripperPreTouch => tracked::control_gripper_pre_touch(env, cx),
            TrackedSkill::PreGraspPhase => tracked::pre_grasp_phase(env, cx),
            TrackedSkill::GraspMotionPhase => tracked::grasp_motion_phase(env, cx),
            TrackedSkill::ForceClosurePhase => tracked::force_closure_phase(env, cx),
            TrackedSkill::LiftObject => tracked::lift_object(env, cx),
            TrackedSkill::PlaceBack => tracked::place_back(env, cx),
            TrackedSkill::ReleaseObject => tracked::release_object(env, cx),
            TrackedSkill::MoveToPreGraspLinear => tracked::move_to_pre_grasp_linear(env, cx),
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
    /// The map the base localizes against, and what it localized.
    pub localizer: localize::Localizer,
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
    /// Where the base was (as localized) when a part was last located.
    pub located_from: Option<[f64; 3]>,
    /// Whether the held part may have moved in the hand since it was grasped (an insert
    /// jammed, pushing on it): the next insert pose locates it in the hand first.
    pub held_disturbed: bool,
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
            located_from: None,
            held_disturbed: false,
        }
    }

    pub fn picked(&self) -> NodeId {
        self.planned.picked
    }
}

/// A step ready to run: its machine with the context its states share, made together, so that
/// no step runs without its context or with another kind's.
#[derive(Clone, Debug)]
pub enum Step {
    Known(Machine<KnownSkill>, StepContext),
    Unknown(Machine<UnknownSkill>, unknown::UnknownContext),
    Tracked(Machine<TrackedSkill>, tracked::TrackedContext),
}

/// Runs the states of one step of skill kind `S`: [`hsm::Execute`] for the skills.
pub struct StepRunner<'e, 'a, S: Skill, F: FnMut(&mut Env, &[String], Option<&Outcome>)> {
    pub env: &'e mut Env<'a>,
    pub cx: S::Context,
    /// Hears every state entered (`None`) and left (`Some(outcome)`).
    pub listen: F,
    pub interrupt: &'e std::sync::atomic::AtomicBool,
}

impl<S: Skill, F: FnMut(&mut Env, &[String], Option<&Outcome>)> hsm::Execute<S> for StepRunner<'_, '_, S, F> {
    fn execute(&mut self, skill: &S) -> Outcome {
        skill.run(self.env, &mut self.cx)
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
