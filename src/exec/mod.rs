//! Runs a compiled program: each step's machine in program order against a robot, with the
//! trace of every state entered and left, the base's path and where the parts are after every
//! step. `plan` runs it on the dry-run robot, `run` on the simulated one.

use crate::assembly::tasks::{ReplayError, StepTask, replay};
use crate::assembly::{Assembly, PartId};
use crate::backend::Robot as Backend;
use crate::geom::shape::{convex_hull, footprint};
use crate::kinematics::{IkDatabase, Solver};
use crate::placement::PlacementError;
use crate::placement::PlacementOptions;
use crate::placement::platform::PlatformPlan;
use crate::placement::sample::Sampler;
use crate::planning::{BadLimit, MotionLimits};
use crate::report::trace::{self, Event, PartState, Rect, StepInfo};
use crate::robot::Robot;
use crate::skills::hsm::{self, Failure, FailureKind};
use crate::skills::localize::Localizer;
use crate::skills::tracked::{TrackedContext, Tracking};
use crate::skills::unknown::UnknownContext;
use crate::skills::{
    Belief, BeliefError, Chosen, Coordination, Env, Skill, Step, StepContext, StepMachine, StepRunner, compile,
};
use crate::synthesis::PreTouch;
use rand::SeedableRng;
use rand::rngs::StdRng;
use std::sync::atomic::AtomicBool;

/// What a run is asked to do.
#[derive(Clone, Debug)]
pub struct ExecOptions {
    pub coordination: Coordination,
    pub placement: PlacementOptions,
    /// Seeds the skills' own sampling (IK restarts, planners).
    pub seed: u64,
    /// Written into the trace: `coordinated`, `sequential` or `dry`, and the faults.
    pub mode_name: String,
    pub faults: String,
    /// How P.T steps choose their pre-touch (the closed loop unless an experiment says).
    pub tracking: Tracking,
}

impl ExecOptions {
    /// Options of a run with `coordination`, its sampling seeded with `seed`; `mode_name` and
    /// `faults` only label the trace.
    pub fn new(coordination: Coordination, seed: u64, mode_name: &str, faults: &str) -> ExecOptions {
        ExecOptions {
            coordination,
            placement: PlacementOptions { report_top: 1, seed, ..PlacementOptions::default() },
            seed,
            mode_name: mode_name.to_string(),
            faults: faults.to_string(),
            tracking: Tracking::ClosedLoop,
        }
    }
}

/// Where the arm starts a run: the robot's zero configuration, each joint clamped into its
/// limits.
pub fn arm_start(model: &Robot) -> Vec<f64> {
    model.chain_config(&model.zero_values())[3..].to_vec()
}

/// How one step went.
#[derive(Clone, Debug)]
pub struct StepReport {
    pub number: usize,
    pub text: String,
    pub outcome: Result<(), Failure>,
    pub grasp: Option<Chosen>,
    pub platform: Option<PlatformPlan>,
    /// The pinch a P.U synthesized (the last one, when it tried more than once).
    pub pinch: Option<PreTouch>,
    pub duration_s: f64,
}

/// How the run went.
#[derive(Clone, Debug)]
pub struct RunReport {
    pub steps: Vec<StepReport>,
    pub total_s: f64,
    /// Of `total_s`, the time spent following trajectories (thesis section 3.9.1).
    pub moving_s: f64,
    /// Of `moving_s`, the time on planned joint-space motions (not straight tool lines).
    pub planned_s: f64,
    pub interrupted: bool,
    /// How often the base matched its scans to the map, and the wall-clock seconds that took
    /// (for benchmarks; never in a trace).
    pub localizations: usize,
    pub localize_wall_s: f64,
}

impl RunReport {
    pub fn failure(&self) -> Option<&Failure> {
        self.steps.iter().find_map(|s| s.outcome.as_ref().err())
    }
}

/// Why a program cannot run at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExecError {
    #[error(transparent)]
    Compile(#[from] crate::skills::compile::CompileError),
    #[error("cannot replay the steps: {0}")]
    Replay(#[from] ReplayError),
    /// A P.R or P.I that replaying the program gave no task (replaying gives every one).
    #[error("cannot replay the steps: step {0} has no task")]
    NoTask(usize),
    #[error("cannot set up the run: {0}")]
    Placement(#[from] PlacementError),
    #[error("cannot set up the run: {0}")]
    Belief(#[from] BeliefError),
    #[error("cannot set up the run: {0}")]
    Limits(#[from] BadLimit),
    #[error(
        "cannot set up the run: the robot starts in collision ({a} touches {b}): move its start (`robot: {{ at: ... }}`) in {world}"
    )]
    StartsInCollision { a: String, b: String, world: String },
}

/// Runs every step of `asm` (whose step texts are `texts`) on `robot`; `sink` hears every
/// trace event as it happens.
pub fn execute(
    model: &Robot,
    asm: &Assembly,
    texts: &[String],
    robot: &mut dyn Backend,
    options: &ExecOptions,
    interrupt: &AtomicBool,
    sink: &mut dyn FnMut(&Event),
) -> Result<RunReport, ExecError> {
    let steps = steps_of(asm)?;
    let mut carry = begin(model, asm, texts, robot, options, sink)?;
    for (k, step) in steps.into_iter().enumerate() {
        carry = run_one(carry, model, asm, (k, step), texts, robot, options, interrupt, sink);
        if carry.failed() {
            break;
        }
    }
    Ok(finish(carry, robot, sink))
}

/// A run between two of its steps: everything the next step starts from but the robot. A
/// carry cloned with a clone of its (simulated) robot goes on as a second run, the same as
/// the first up to here: so `sequence` plans candidates that begin with the same steps.
#[derive(Clone)]
pub struct Carry {
    skills: SkillState,
    /// The steps run so far.
    pub steps: Vec<StepReport>,
    interrupted: bool,
    misses_seen: usize,
    unseated_seen: usize,
}

/// What the skills' environment carries from step to step.
#[derive(Clone)]
struct SkillState {
    belief: Belief,
    /// The sampler's own state: its options (steps reseed it) and the IK solutions it stored.
    placement: PlacementOptions,
    database: IkDatabase,
    rng: StdRng,
    planned_s: f64,
    localizer: Localizer,
}

impl Carry {
    /// Whether the last step run failed (the run ends there).
    pub fn failed(&self) -> bool {
        self.steps.last().is_some_and(|s| s.outcome.is_err())
    }
}

/// A step's machine with its context, as `steps_of` gives them and `run_one` runs them.
pub use crate::skills::Step as StepToRun;

/// The machines of `asm`'s steps, each with its context.
pub fn steps_of(asm: &Assembly) -> Result<Vec<Step>, ExecError> {
    with_contexts(compile(asm)?, &replay(asm)?)
}

/// Sets up a run of `asm` on `robot`: the belief from the world file, the robot's start
/// checked for collisions, and the trace's first events.
pub fn begin(
    model: &Robot,
    asm: &Assembly,
    texts: &[String],
    robot: &mut dyn Backend,
    options: &ExecOptions,
    sink: &mut dyn FnMut(&Event),
) -> Result<Carry, ExecError> {
    // The sampler is made here for its errors (an unknown or misplaced camera) and its empty
    // IK database; each step makes its own from the carry.
    let database = Sampler::new(model, &options.placement)?.database;
    let mut belief = Belief::new(model, asm)?;
    MotionLimits::of(model, 1.0)?;
    // A start in collision fails the first motion with a planner's message; say where to fix it.
    let mut values = crate::placement::open_hand_values(model);
    model.set_chain_config(&mut values, &robot.configuration());
    let mut checker = belief.scene.checker(model);
    if let Some(contact) = checker.first_contact(&values) {
        let (a, b) = checker.describe(&contact);
        let world = asm.world_name.as_deref().unwrap_or("the world file").to_string();
        return Err(ExecError::StartsInCollision { a, b, world });
    }
    let start = robot.configuration();
    belief.fit_base_clearance(model, &start);
    let skills = SkillState {
        belief,
        placement: options.placement.clone(),
        database,
        rng: StdRng::seed_from_u64(options.seed),
        planned_s: 0.0,
        localizer: Localizer::new(model, asm.world.as_ref()),
    };
    sink(&start_event(model, asm, texts, options));
    let env = environment(skills, model, asm, robot, options);
    sink(&parts_event(&env, None));
    Ok(Carry { skills: skill_state(env), steps: Vec::new(), interrupted: false, misses_seen: 0, unseated_seen: 0 })
}

/// Runs step `k` (0-based, with its machine) of `asm` from `carry`.
#[allow(clippy::too_many_arguments)]
pub fn run_one(
    carry: Carry,
    model: &Robot,
    asm: &Assembly,
    (k, step): (usize, Step),
    texts: &[String],
    robot: &mut dyn Backend,
    options: &ExecOptions,
    interrupt: &AtomicBool,
    sink: &mut dyn FnMut(&Event),
) -> Carry {
    let Carry { skills, mut steps, interrupted, mut misses_seen, mut unseated_seen } = carry;
    let mut env = environment(skills, model, asm, robot, options);
    let number = k + 1;
    let began = env.robot.now_s();
    let (outcome, grasp, platform, pinch) = match step {
        Step::Known(machine, cx) => {
            let (outcome, cx) = run_step(&mut env, &machine, cx, interrupt, &mut misses_seen, sink);
            (outcome, cx.grasp, cx.platform, None)
        }
        Step::Unknown(machine, cx) => {
            let (outcome, cx) = run_step(&mut env, &machine, cx, interrupt, &mut misses_seen, sink);
            (outcome, None, None, cx.grasp)
        }
        Step::Tracked(machine, cx) => {
            (run_step(&mut env, &machine, cx, interrupt, &mut misses_seen, sink).0, None, None, None)
        }
    };
    let interrupted = interrupted || outcome.as_ref().is_err_and(|f| f.kind == FailureKind::Interrupted);
    emit_unseated(&env, &mut unseated_seen, sink);
    sink(&parts_event(&env, Some(number)));
    let duration_s = env.robot.now_s() - began;
    steps.push(StepReport {
        number,
        text: texts.get(k).cloned().unwrap_or_default(),
        duration_s,
        grasp,
        platform,
        pinch,
        outcome,
    });
    Carry { skills: skill_state(env), steps, interrupted, misses_seen, unseated_seen }
}

/// Ends the run: its report, and the trace's last events.
pub fn finish(carry: Carry, robot: &mut dyn Backend, sink: &mut dyn FnMut(&Event)) -> RunReport {
    let report = RunReport {
        total_s: robot.now_s(),
        moving_s: robot.moving_s(),
        planned_s: carry.skills.planned_s,
        steps: carry.steps,
        interrupted: carry.interrupted,
        localizations: carry.skills.localizer.count,
        localize_wall_s: carry.skills.localizer.wall_s,
    };
    let outcome = match report.failure() {
        None => trace::Outcome::Succeeded,
        Some(f) => trace::Outcome::Failed { reason: f.to_string() },
    };
    for (t_s, pose) in robot.base_samples() {
        sink(&Event::Base { t_s, pose });
    }
    for bump in robot.truth().map(|t| t.base_bumps).unwrap_or_default() {
        sink(&Event::Bump { t_s: report.total_s, began_s: bump.t_s, into: bump.into, depth_m: bump.depth_m });
    }
    sink(&Event::End {
        t_s: report.total_s,
        moving_s: Some(report.moving_s),
        outcome,
        interrupted: report.interrupted,
    });
    report
}

/// The skills' environment for one step: their state, the rest made anew (buffers, and what
/// the model and options fix).
fn environment<'a>(
    skills: SkillState,
    model: &'a Robot,
    asm: &'a Assembly,
    robot: &'a mut dyn Backend,
    options: &ExecOptions,
) -> Env<'a> {
    let mut sampler = Sampler::new(model, &skills.placement).expect("made once when the run began");
    sampler.database = skills.database;
    let arm_camera = (0..model.cameras.len())
        .find(|&i| model.chain.attachment(model, model.cameras[i].link).is_some_and(|a| a.after > 3));
    Env {
        model,
        asm,
        robot,
        belief: skills.belief,
        sampler,
        solver: Solver::new(&model.chain),
        limits: MotionLimits::of(model, 1.0).expect("made once when the run began"),
        coordination: options.coordination,
        rng: skills.rng,
        arm_camera,
        planned_s: skills.planned_s,
        tracking: options.tracking,
        localizer: skills.localizer,
    }
}

/// What `env` carries on to the next step.
fn skill_state(env: Env) -> SkillState {
    let placement = env.sampler.options().clone();
    SkillState {
        belief: env.belief,
        placement,
        database: env.sampler.database,
        rng: env.rng,
        planned_s: env.planned_s,
        localizer: env.localizer,
    }
}

/// Every step's machine with its context: a P.R or P.I with its replayed task, a P.U or P.T
/// with its object.
fn with_contexts(machines: Vec<StepMachine>, tasks: &[StepTask]) -> Result<Vec<Step>, ExecError> {
    let mut steps = Vec::with_capacity(machines.len());
    for (k, machine) in machines.into_iter().enumerate() {
        let number = k + 1;
        steps.push(match machine {
            StepMachine::Known(machine) => {
                let task = tasks.iter().find(|t| t.step.number() == number).ok_or(ExecError::NoTask(number))?;
                Step::Known(machine, StepContext::new(task.clone()))
            }
            StepMachine::Unknown { machine, object, lift_m } => {
                Step::Unknown(machine, UnknownContext::new(object, lift_m))
            }
            StepMachine::Tracked { machine, object, lift_m } => {
                Step::Tracked(machine, TrackedContext::new(object, lift_m))
            }
        });
    }
    Ok(steps)
}

fn run_step<S: Skill>(
    env: &mut Env,
    machine: &hsm::Machine<S>,
    cx: S::Context,
    interrupt: &AtomicBool,
    misses_seen: &mut usize,
    sink: &mut dyn FnMut(&Event),
) -> (Result<(), Failure>, S::Context) {
    let top = vec![machine.name.clone()];
    emit_base(env, sink);
    sink(&Event::Enter { t_s: env.robot.now_s(), path: top.clone() });
    let listen = |env: &mut Env, path: &[String], outcome: Option<&hsm::Outcome>| {
        emit_base(env, sink);
        let t_s = env.robot.now_s();
        if let Some(Err(_)) = outcome {
            emit_misses(env, misses_seen, t_s, sink);
        }
        sink(&match outcome {
            None => Event::Enter { t_s, path: path.to_vec() },
            Some(o) => Event::Leave { t_s, path: path.to_vec(), outcome: traced(o) },
        });
    };
    let mut runner = StepRunner { env, cx, listen, interrupt };
    let mut path = top.clone();
    let outcome = hsm::run(machine, &mut path, &mut runner);
    let cx = runner.cx;
    emit_base(env, sink);
    sink(&Event::Leave { t_s: env.robot.now_s(), path: top, outcome: traced(&outcome) });
    (outcome, cx)
}

fn traced(outcome: &hsm::Outcome) -> trace::Outcome {
    match outcome {
        Ok(()) => trace::Outcome::Succeeded,
        Err(f) => trace::Outcome::Failed { reason: f.reason.clone() },
    }
}

/// Writes every insert since the last call whose part did not seat, as the simulator knows it.
fn emit_unseated(env: &Env, seen: &mut usize, sink: &mut dyn FnMut(&Event)) {
    let Some(truth) = env.robot.truth() else { return };
    let t_s = env.robot.now_s();
    for why in truth.unseated.iter().skip(*seen) {
        sink(&Event::Unseated { t_s, why: why.clone() });
    }
    *seen = (*seen).max(truth.unseated.len());
}

/// Writes why the closings since the last call held nothing, as the simulator knows it (the
/// last miss only, should several have happened in one state).
fn emit_misses(env: &mut Env, seen: &mut usize, t_s: f64, sink: &mut dyn FnMut(&Event)) {
    let Some(truth) = env.robot.truth() else { return };
    if truth.misses > *seen {
        *seen = truth.misses;
        if let Some(why) = truth.last_miss {
            sink(&Event::Miss { t_s, why });
        }
    }
}

/// Writes the base's samples and the localizations since the last call, each localization
/// with the true base at its time: the last sample up to it (the skills localize only where a
/// motion piece ends, and the simulator samples the base there, so that sample is in the
/// same batch).
fn emit_base(env: &mut Env, sink: &mut dyn FnMut(&Event)) {
    let samples = env.robot.base_samples();
    let mut next = 0;
    let log = std::mem::take(&mut env.localizer.log);
    let has_truth = !log.is_empty() && env.robot.truth().is_some();
    for l in log {
        while next < samples.len() && samples[next].0 <= l.t_s + 1e-9 {
            let (t_s, pose) = samples[next];
            sink(&Event::Base { t_s, pose });
            next += 1;
        }
        let truth = next.checked_sub(1).map(|k| samples[k].1).filter(|_| has_truth);
        sink(&Event::Localized {
            t_s: l.t_s,
            odometry: l.odometry,
            estimate: l.estimate,
            truth,
            matched: l.matched,
            beams: l.beams,
            note: l.note,
            odometry_only: l.odometry_only,
        });
    }
    for &(t_s, pose) in &samples[next..] {
        sink(&Event::Base { t_s, pose });
    }
}

fn start_event(model: &Robot, asm: &Assembly, texts: &[String], options: &ExecOptions) -> Event {
    let (table, obstacles) = match &asm.world {
        Some(w) => {
            let t = &w.table;
            let half = [0.5 * t.size_m.x, 0.5 * t.size_m.y];
            (
                Rect {
                    min: [t.center_xy_m[0] - half[0], t.center_xy_m[1] - half[1]],
                    max: [t.center_xy_m[0] + half[0], t.center_xy_m[1] + half[1]],
                    top_z: t.top_z_m(),
                },
                w.obstacles.iter().map(|o| footprint(&o.shape, &o.world_from_obstacle)).collect(),
            )
        }
        None => (Rect { min: [0.0; 2], max: [0.0; 2], top_z: 0.0 }, Vec::new()),
    };
    let base = model.link(model.root);
    let mut corners = Vec::new();
    for c in &base.collisions {
        corners.extend(footprint(&c.shape, &c.link_from_shape));
    }
    Event::Start {
        program: asm.name.clone(),
        seed: options.seed,
        mode: options.mode_name.clone(),
        faults: options.faults.clone(),
        steps: texts.iter().enumerate().map(|(i, t)| StepInfo { number: i + 1, text: t.clone() }).collect(),
        table,
        obstacles,
        base_footprint: convex_hull(corners),
    }
}

/// Where the parts are: the robot's ground truth when it has one, else the belief.
fn parts_event(env: &Env, after_step: Option<usize>) -> Event {
    let asm = env.asm;
    let truth = env.robot.truth();
    let node_of_part = |p: PartId| -> String {
        // The topmost node standing that contains the part.
        let mut node = asm.part(p).leaf;
        while let Some(parent) = asm.tree.neighbors_directed(node.0, petgraph::Direction::Incoming).next() {
            let parent = crate::assembly::NodeId(parent);
            if env.belief.object(parent).is_none() && env.belief.pose(parent).is_none() {
                break;
            }
            node = parent;
        }
        asm.node_name(node).to_string()
    };
    let mut parts = Vec::new();
    for (i, part) in asm.parts.iter().enumerate() {
        let id = PartId(i as u32);
        let Some(ty) = asm.part_type(id) else { continue };
        // A part that neither the truth nor the belief places is left out, not drawn at a made-up
        // pose. None is today: the simulator keeps every part in a body, and the belief has
        // every leaf's pose from the world file on.
        let (pose, held) = match &truth {
            Some(t) => match t.parts.iter().find(|(p, _, _)| *p == id) {
                Some((_, pose, held)) => (*pose, *held),
                None => continue,
            },
            None => {
                let leaf = part.leaf;
                match env.belief.pose(leaf) {
                    Some(p) => (p, env.belief.held.is_some_and(|(h, _)| h == leaf)),
                    None => continue,
                }
            }
        };
        let q = pose.rotation.coords;
        parts.push(PartState {
            name: part.name.clone(),
            pose: [pose.translation.x, pose.translation.y, pose.translation.z, q.x, q.y, q.z, q.w],
            footprint: footprint(&ty.shape, &pose),
            node: node_of_part(id),
            held,
        });
    }
    // Objects nobody described: only the robot's ground truth knows where they are.
    let world = asm.world.as_ref();
    for (id, pose, held) in truth.iter().flat_map(|t| t.objects.iter()) {
        let object = asm.object(*id);
        let Some(shape) = world.and_then(|w| w.objects.iter().find(|o| o.name == object.name)).map(|o| &o.shape) else {
            continue;
        };
        let q = pose.rotation.coords;
        parts.push(PartState {
            name: object.name.clone(),
            pose: [pose.translation.x, pose.translation.y, pose.translation.z, q.x, q.y, q.z, q.w],
            footprint: footprint(shape, pose),
            node: object.name.clone(),
            held: *held,
        });
    }
    Event::Parts { t_s: env.robot.now_s(), after_step, parts }
}
