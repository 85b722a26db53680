//! The back half of the pipeline: a checked program run on the dry-run or the simulated robot,
//! every trace event collected, the run's report, and the summary and HTML page computed from
//! the events alone (as `report` computes them from a trace file).

use crate::assembly::Assembly;
use crate::backend::sim::{SimError, SimOptions, SimRobot};
use crate::exec::{self, ExecError, ExecOptions, RunReport};
use crate::report::html;
use crate::report::summary::{Summary, SummaryError};
use crate::report::trace::Event;
use crate::robot::Robot;
use std::sync::atomic::AtomicBool;

/// A program that checked clean, with the robot it names and the text of every step (how
/// traces name steps).
#[derive(Clone, Debug)]
pub struct Program {
    pub asm: Assembly,
    pub robot: Robot,
    pub texts: Vec<String>,
}

/// The robot a program runs on.
#[derive(Clone, Debug)]
pub enum On {
    /// Every motion exact, every detection true: is the program feasible?
    DryRun,
    /// The simulated robot, with its noise, faults and seed.
    Simulator(SimOptions),
}

/// A finished (or interrupted) run: its report, every event in order, and the robot, whose
/// ground truth tests and experiments judge by.
pub struct Run {
    pub report: RunReport,
    pub events: Vec<Event>,
    pub robot: SimRobot,
}

impl Run {
    /// The summary of the run's events (what `run` prints), or why the events give none.
    pub fn summary(&self) -> Result<Summary, SummaryError> {
        Summary::from_events(&self.events)
    }

    /// The one-page HTML report of the run's events and their `summary` ([`Run::summary`]).
    pub fn html(&self, summary: &Summary) -> String {
        html::render_html(&self.events, summary)
    }
}

/// Why a program could not run at all (a step that fails is a [`RunReport`] outcome, not this).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("cannot set up the dry run: {0}")]
    DryRun(#[source] SimError),
    #[error("cannot set up the simulation: {0}")]
    Simulator(#[source] SimError),
    #[error(transparent)]
    Exec(#[from] ExecError),
}

impl Program {
    /// The robot `on` names, set up for this program: the world's bodies where the world file
    /// puts them, the arm at its start ([`exec::arm_start`]). Refused when the robot starts in
    /// collision or the world has no collision model.
    pub fn setup(&self, on: On) -> Result<SimRobot, RunError> {
        let arm = exec::arm_start(&self.robot);
        match on {
            On::DryRun => SimRobot::dry(&self.robot, &self.asm, &arm).map_err(RunError::DryRun),
            On::Simulator(options) => SimRobot::new(&self.robot, &self.asm, &arm, options).map_err(RunError::Simulator),
        }
    }
}

/// Runs `program` on `robot` (from [`Program::setup`]); every event goes to `listen` as it
/// happens and into [`Run::events`]. `interrupt` stops the robot between states (Ctrl-C).
pub fn run(
    program: &Program,
    mut robot: SimRobot,
    options: &ExecOptions,
    interrupt: &AtomicBool,
    listen: &mut dyn FnMut(&Event),
) -> Result<Run, RunError> {
    let Program { asm, robot: model, texts } = program;
    let mut events = Vec::new();
    let report = exec::execute(model, asm, texts, &mut robot, options, interrupt, &mut |event| {
        listen(event);
        events.push(event.clone());
    })?;
    Ok(Run { report, events, robot })
}

/// What a program's text gave on the dry-run robot (`skillasm sequence` plans its candidates so).
#[derive(Clone, Debug)]
pub enum Verdict {
    /// `check` refused it: its first error.
    DoesNotCheck(String),
    /// The program could not be set up or compiled.
    CannotRun(String),
    /// Planned: every step feasible (`failure()` is `None`) or the first that is not.
    Planned(crate::exec::RunReport),
}

impl Verdict {
    /// The predicted time of a sequence every step of which is feasible.
    pub fn feasible_s(&self) -> Option<f64> {
        match self {
            Verdict::Planned(report) if report.failure().is_none() => Some(report.total_s),
            _ => None,
        }
    }
}

/// Checks the program `text` as if it were the file `path` (its library and world resolve
/// from there) and plans it on the dry-run robot with `options`.
pub fn plan_source(path: &std::path::Path, text: &str, options: &crate::exec::ExecOptions) -> Verdict {
    let checked = super::check_source(path, text.as_bytes().to_vec());
    if checked.has_errors() {
        let first = checked.diagnostics.iter().find(|d| d.is_error()).map_or(String::new(), |d| d.message.clone());
        return Verdict::DoesNotCheck(first);
    }
    let program = match checked.into_program() {
        Ok((program, _)) => program,
        Err(_) => return Verdict::CannotRun("its robot does not load".to_string()),
    };
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let run = program.setup(On::DryRun).and_then(|dry| run(&program, dry, options, &interrupt, &mut |_| {}));
    match run {
        Ok(run) => Verdict::Planned(run.report),
        Err(e) => Verdict::CannotRun(e.to_string()),
    }
}
