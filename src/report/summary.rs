//! What a run did, computed from its trace alone: total simulated time, how far the platform
//! travelled, per-step and per-state times, where every part ended up, and how the run ended.
//! `skillasm run` prints [`Summary::render_text`] at the end; the HTML report draws the same
//! numbers.

use super::trace::{Event, Outcome, PartState, StepInfo};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};
use std::fmt::Write;

/// Times may repeat but never go back by more than this (seconds).
const TIME_SLACK_S: f64 = 1e-9;

/// A run as its trace tells it.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub program: String,
    pub seed: u64,
    pub mode: String,
    /// As given to the run, empty when none.
    pub faults: String,
    /// Simulated seconds from the start to the last event (`End`, or the last line of a cut trace).
    pub total_s: f64,
    /// Of `total_s`, the time spent following trajectories, when the `End` event says.
    pub moving_s: Option<f64>,
    /// How far the base travelled over the whole run.
    pub traverse: Traverse,
    /// The steps the `Start` event lists, in program order, then any other top-level state
    /// the trace enters.
    pub steps: Vec<StepSummary>,
    /// Every nested state (depth 2 and more), by its own name, in order of first entry.
    pub states: Vec<StateSummary>,
    /// Every state entered, in order of entry: the timeline.
    pub timeline: Vec<StateInterval>,
    /// Where every part is at the last `Parts` event; empty when the trace has none.
    pub parts: Vec<PartState>,
    pub outcome: RunOutcome,
    /// Unless the run succeeded: the deepest state of the last chain of failures that no
    /// later success of it or an ancestor recovered.
    pub failure: Option<Failure>,
    /// Every time the true base ran into the table or an obstacle, in order.
    pub bumps: Vec<Bump>,
    /// Every localization, in order.
    pub localizations: Vec<Localization>,
    /// Why closings held nothing, as the simulator knew it (ground truth), in order.
    pub misses: Vec<String>,
    /// Every insert whose part did not seat, as the simulator knew it, in order.
    pub unseated: Vec<String>,
}

/// One localization as the trace tells it.
#[derive(Clone, Debug, PartialEq)]
pub struct Localization {
    pub t_s: f64,
    /// What the base then believed: the estimate, else odometry.
    pub believed: [f64; 3],
    /// Whether the scans gave the estimate (else it is odometry's).
    pub localized: bool,
    pub truth: Option<[f64; 3]>,
    pub note: Option<String>,
    /// The robot has no laser scanner: the base runs on odometry alone.
    pub odometry_only: bool,
}

impl Localization {
    /// How far the belief was from the truth, in the plane (metres) and in heading (radians).
    pub fn error(&self) -> Option<(f64, f64)> {
        let t = self.truth?;
        let b = self.believed;
        Some(((b[0] - t[0]).hypot(b[1] - t[1]), wrap_angle(b[2] - t[2]).abs()))
    }
}

/// The true base inside the table or an obstacle, once.
#[derive(Clone, Debug, PartialEq)]
pub struct Bump {
    pub began_s: f64,
    pub into: String,
    pub depth_m: f64,
}

/// Distance the base travelled: the sum over consecutive `Base` samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Traverse {
    /// Sum of the straight-line distances in x, y.
    pub translation_m: f64,
    /// Sum of |heading change|, each change wrapped into [-pi, pi).
    pub rotation_rad: f64,
}

/// One step of the program: the states under one top-level path element.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSummary {
    /// From 1 in program order; `None` for a top-level state the `Start` event does not list.
    pub number: Option<usize>,
    /// The step as written (`P.R case rest Back`), or the top-level state's name.
    pub text: String,
    /// The top-level path element (`step 1 P.R case`); empty when the step never ran.
    pub machine: String,
    /// First entry and last exit; `None` when the step never ran.
    pub span_s: Option<(f64, f64)>,
    /// Time the step's machine was active (the sum over its entries).
    pub duration_s: f64,
    pub outcome: StepOutcome,
    /// Nested states of the step that failed (retried or not).
    pub failures: usize,
    /// How far the base travelled while the step was active.
    pub traverse: Traverse,
}

/// How a step ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StepOutcome {
    Succeeded,
    Failed {
        reason: String,
    },
    /// The run was interrupted while the step was active.
    Interrupted,
    /// The trace stops while the step is active.
    Unfinished,
    NotRun,
}

/// One state name (the last element of its paths) over the whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSummary {
    pub name: String,
    /// Summed over its entries; a state nested in itself counts twice.
    pub total_s: f64,
    /// How often it was entered.
    pub count: usize,
    /// How often it was left with a failure.
    pub failures: usize,
}

/// One entry of one state, and how it was left.
#[derive(Clone, Debug, PartialEq)]
pub struct StateInterval {
    pub path: Vec<String>,
    pub start_s: f64,
    pub end_s: f64,
    /// `None` when it was never left on its own: its parent left first, the run ended, or the
    /// trace stops.
    pub outcome: Option<Outcome>,
}

/// How the run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunOutcome {
    Succeeded,
    Failed {
        reason: String,
    },
    Interrupted,
    /// The trace stops without an `End` event: the process was killed.
    Incomplete,
}

/// The state a run failed in.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub path: Vec<String>,
    pub reason: String,
    pub t_s: f64,
}

/// Why a trace gives no summary. Past the first, each names the event (counted from 1, so
/// event `n` is line `n` of a trace without blank lines) that makes no sense.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SummaryError {
    #[error("the trace is empty: it has no `start` event")]
    Empty,
    #[error("the trace does not begin with a `start` event")]
    NoStart,
    #[error("event 1: the `start` event has a non-finite coordinate")]
    NonFiniteStart,
    #[error("event {event}: an event after the `end` event")]
    AfterEnd { event: usize },
    #[error("event {event}: a second `start` event")]
    SecondStart { event: usize },
    #[error("event {event}: the time is not a finite number")]
    NonFiniteTime { event: usize },
    #[error("event {event}: time goes back from {from_s} s to {to_s} s")]
    TimeGoesBack { event: usize, from_s: f64, to_s: f64 },
    #[error("event {event}: `enter` with an empty path")]
    EmptyPath { event: usize },
    #[error("event {event}: `leave` of `{}`, which is not active", .path.join(" > "))]
    NotActive { event: usize, path: Vec<String> },
    #[error("event {event}: the base pose is not finite")]
    NonFiniteBase { event: usize },
    #[error("event {event}: part `{part}` has a non-finite coordinate")]
    NonFinitePart { event: usize, part: String },
    #[error("event {event}: the bump's time or depth is not finite")]
    NonFiniteBump { event: usize },
}

impl Summary {
    /// Summarizes a trace. It must begin with `Start`; it may stop anywhere after (the run is
    /// then [`RunOutcome::Incomplete`]). A second `Start`, time going back, a non-finite
    /// number, a `Leave` of a state that is not active or anything after `End` is an error.
    pub fn from_events(events: &[Event]) -> Result<Summary, SummaryError> {
        let Some(Event::Start { program, seed, mode, faults, steps, table, obstacles, base_footprint }) =
            events.first()
        else {
            return Err(if events.is_empty() { SummaryError::Empty } else { SummaryError::NoStart });
        };
        let geometry = [table.min, table.max].into_iter().chain(obstacles.iter().flatten().copied());
        if !geometry.chain(base_footprint.iter().copied()).flatten().all(f64::is_finite) || !table.top_z.is_finite() {
            return Err(SummaryError::NonFiniteStart);
        }
        let scan = scan(&events[1..])?;

        let outcome = match &scan.end {
            None => RunOutcome::Incomplete,
            Some((_, true)) => RunOutcome::Interrupted,
            Some((Outcome::Succeeded, false)) => RunOutcome::Succeeded,
            Some((Outcome::Failed { reason }, false)) => RunOutcome::Failed { reason: reason.clone() },
        };
        let interrupted = outcome == RunOutcome::Interrupted;
        let failure = if outcome == RunOutcome::Succeeded { None } else { scan.failure };

        Ok(Summary {
            program: program.clone(),
            seed: *seed,
            mode: mode.clone(),
            faults: faults.clone(),
            total_s: scan.last_t,
            moving_s: scan.moving_s,
            traverse: traverse(&scan.base, |_| true),
            steps: summarize_steps(steps, &scan.intervals, &scan.base, interrupted),
            states: summarize_states(&scan.intervals),
            timeline: scan.intervals,
            parts: scan.parts.map(<[PartState]>::to_vec).unwrap_or_default(),
            outcome,
            failure,
            bumps: scan.bumps,
            localizations: scan.localizations,
            misses: scan.misses,
            unseated: scan.unseated,
        })
    }

    /// One line on how the base knew where it was: how often it localized, how far its belief
    /// was from the truth (median and worst), and what failed; or that it ran on odometry.
    pub fn localization_text(&self) -> Option<String> {
        let all = &self.localizations;
        if all.is_empty() {
            return None;
        }
        let localized: Vec<&Localization> = all.iter().filter(|l| l.localized).collect();
        if all.iter().all(|l| l.odometry_only) {
            let worst = all.iter().filter_map(Localization::error).map(|e| e.0).reduce(f64::max);
            let worst = worst.map(|w| format!(" (belief up to {:.0} mm from the truth)", w * 1e3)).unwrap_or_default();
            return Some(format!("no laser scanner: the base ran on odometry alone{worst}"));
        }
        let mut text = format!("localized {}", times(localized.len()));
        let mut errors: Vec<(f64, f64)> = localized.iter().filter_map(|l| l.error()).collect();
        if !errors.is_empty() {
            let mut planar: Vec<f64> = errors.iter().map(|e| e.0).collect();
            planar.sort_by(f64::total_cmp);
            errors.sort_by(|a, b| a.1.total_cmp(&b.1));
            let median = planar[planar.len() / 2];
            let heading = errors[errors.len() / 2].1;
            let worst = planar[planar.len() - 1];
            let _ = write!(
                text,
                ": {:.1} mm and {:.2} deg from the truth (median), {:.1} mm at worst",
                median * 1e3,
                heading.to_degrees(),
                worst * 1e3
            );
        }
        let degenerate = localized.iter().filter(|l| l.note.is_some()).count();
        if degenerate > 0 {
            let _ = write!(text, "; {degenerate} partial (a view along one wall)");
        }
        let failed = all.iter().filter(|l| !l.localized).count();
        if failed > 0 {
            let _ = write!(text, "; failed {}", times(failed));
        }
        Some(text)
    }

    /// Time of the run outside every step (planning before the first, say); never negative.
    pub fn between_steps_s(&self) -> f64 {
        (self.total_s - self.steps.iter().map(|s| s.duration_s).sum::<f64>()).max(0.0)
    }

    /// The headline: `succeeded`, `failed at 61.2 s`, `interrupted at 42.0 s`, or
    /// `incomplete: ...`.
    pub fn outcome_text(&self) -> String {
        match &self.outcome {
            RunOutcome::Succeeded => "succeeded".to_string(),
            RunOutcome::Failed { .. } => match &self.failure {
                Some(f) => format!("failed at {:.1} s", f.t_s),
                None => format!("failed at {:.1} s", self.total_s),
            },
            RunOutcome::Interrupted => format!("interrupted at {:.1} s", self.total_s),
            RunOutcome::Incomplete => {
                format!("incomplete: the trace stops at {:.1} s without an `end` event", self.total_s)
            }
        }
    }

    /// What `skillasm run` prints at the end: the outcome, total time and traverse, a table of
    /// steps, and where every part is.
    pub fn render_text(&self) -> String {
        let mut out = String::new();
        let faults = if self.faults.is_empty() { "none" } else { &self.faults };
        let _ = writeln!(out, "run of {}: {}", self.program, self.outcome_text());
        let _ = writeln!(out, "  seed {}, mode {}, faults {}", self.seed, self.mode, faults);
        let moving = self.moving_s.map(|m| format!(" ({m:.1} s moving)")).unwrap_or_default();
        let _ = writeln!(
            out,
            "  total time {:.1} s{moving}, platform traverse {}",
            self.total_s,
            traverse_text(&self.traverse)
        );
        if let Some(deepest) = self.bumps.iter().max_by(|a, b| a.depth_m.total_cmp(&b.depth_m)) {
            let _ = writeln!(
                out,
                "  the base ran into something {} (deepest {:.1} mm into {} at {:.1} s)",
                times(self.bumps.len()),
                deepest.depth_m * 1e3,
                deepest.into,
                deepest.began_s
            );
        }
        if let Some(line) = self.localization_text() {
            let _ = writeln!(out, "  {line}");
        }
        if let Some(f) = &self.failure {
            let _ = writeln!(out, "  failed in {}: {}", f.path.join(" > "), f.reason);
            if let Some(why) = self.misses.last() {
                let _ = writeln!(out, "  (the simulator saw the last closing miss: {why})");
            }
        } else if let RunOutcome::Failed { reason } = &self.outcome {
            let _ = writeln!(out, "  failed: {reason}");
        }
        for why in &self.unseated {
            let _ = writeln!(out, "  (the simulator saw an insert not seat: {why})");
        }

        out.push('\n');
        let mut rows: Vec<[String; 6]> =
            vec![[String::new(), "step".into(), "time".into(), "moved".into(), "turned".into(), "outcome".into()]];
        let [moved, turned] = traverse_cells(&self.traverse);
        for s in &self.steps {
            let number = s.number.map(|n| n.to_string()).unwrap_or_default();
            let [m, t] = traverse_cells(&s.traverse);
            let row = if s.outcome == StepOutcome::NotRun {
                [number, s.text.clone(), "-".into(), String::new(), String::new(), step_outcome_text(s)]
            } else {
                [number, s.text.clone(), format!("{:.1} s", s.duration_s), m, t, step_outcome_text(s)]
            };
            rows.push(row);
        }
        let between = self.between_steps_s();
        if between >= 0.05 {
            let row = ["", "between steps", &format!("{between:.1} s"), "", "", ""];
            rows.push(row.map(String::from));
        }
        rows.push([String::new(), "total".into(), format!("{:.1} s", self.total_s), moved, turned, String::new()]);
        write_table(&mut out, &rows, &[true, false, true, true, true, false]);

        out.push('\n');
        if self.parts.is_empty() {
            out.push_str("no part positions in the trace\n");
        } else {
            let mut rows: Vec<[String; 6]> =
                vec![["part".into(), "node".into(), "x (m)".into(), "y (m)".into(), "z (m)".into(), String::new()]];
            for p in &self.parts {
                rows.push([
                    p.name.clone(),
                    p.node.clone(),
                    fixed(p.pose[0], 3),
                    fixed(p.pose[1], 3),
                    fixed(p.pose[2], 3),
                    if p.held { "held".into() } else { String::new() },
                ]);
            }
            write_table(&mut out, &rows, &[false, false, true, true, true, false]);
        }
        out
    }
}

/// `1.23 m, 95 deg`.
pub fn traverse_text(t: &Traverse) -> String {
    format!("{} m, {} deg", fixed(t.translation_m, 2), fixed(t.rotation_rad.to_degrees(), 0))
}

/// `[0.41 m, 9 deg]`: the cells of a traverse in a table.
fn traverse_cells(t: &Traverse) -> [String; 2] {
    [format!("{} m", fixed(t.translation_m, 2)), format!("{} deg", fixed(t.rotation_rad.to_degrees(), 0))]
}

/// `ok`, `ok, 1 recovered failure`, `failed: reason`, `interrupted`, `unfinished`, `not run`.
pub fn step_outcome_text(s: &StepSummary) -> String {
    match &s.outcome {
        StepOutcome::Succeeded if s.failures == 1 => "ok, 1 recovered failure".to_string(),
        StepOutcome::Succeeded if s.failures > 1 => format!("ok, {} recovered failures", s.failures),
        StepOutcome::Succeeded => "ok".to_string(),
        StepOutcome::Failed { reason } => format!("failed: {reason}"),
        StepOutcome::Interrupted => "interrupted".to_string(),
        StepOutcome::Unfinished => "unfinished".to_string(),
        StepOutcome::NotRun => "not run".to_string(),
    }
}

/// A number with `decimals` digits, without the sign of a negative zero.
pub(crate) fn fixed(value: f64, decimals: usize) -> String {
    let s = format!("{value:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// `angle` wrapped into [-pi, pi).
pub(crate) fn wrap_angle(angle: f64) -> f64 {
    (angle + PI).rem_euclid(TAU) - PI
}

/// Columns padded to their widest cell, right-aligned where `right`; trailing blanks trimmed.
fn write_table<const N: usize>(out: &mut String, rows: &[[String; N]], right: &[bool; N]) {
    let mut widths = [0; N];
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in rows {
        let mut line = String::new();
        for (i, cell) in row.iter().enumerate() {
            if i > 0 {
                line.push_str("  ");
            }
            let pad = widths[i] - cell.chars().count();
            if right[i] {
                line.extend(std::iter::repeat_n(' ', pad));
                line.push_str(cell);
            } else {
                line.push_str(cell);
                line.extend(std::iter::repeat_n(' ', pad));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
}

/// What one pass over the events after `Start` collects.
struct Scan<'a> {
    intervals: Vec<StateInterval>,
    base: Vec<(f64, [f64; 3])>,
    parts: Option<&'a [PartState]>,
    /// Outcome and `interrupted` of the `End` event.
    end: Option<(&'a Outcome, bool)>,
    moving_s: Option<f64>,
    last_t: f64,
    failure: Option<Failure>,
    bumps: Vec<Bump>,
    localizations: Vec<Localization>,
    misses: Vec<String>,
    unseated: Vec<String>,
}

/// Pairs every `Enter` with its `Leave` and checks the trace as it goes; `events` follow the
/// `Start` (so event `i` is line `i + 2` of a trace without blank lines).
fn scan(events: &[Event]) -> Result<Scan<'_>, SummaryError> {
    let mut s = Scan {
        intervals: Vec::new(),
        base: Vec::new(),
        parts: None,
        end: None,
        moving_s: None,
        last_t: 0.0,
        failure: None,
        bumps: Vec::new(),
        localizations: Vec::new(),
        misses: Vec::new(),
        unseated: Vec::new(),
    };
    // Indices into `s.intervals` of the states active now, outermost first.
    let mut open: Vec<usize> = Vec::new();
    for (i, event) in events.iter().enumerate() {
        let n = i + 2;
        if s.end.is_some() {
            return Err(SummaryError::AfterEnd { event: n });
        }
        let t = match event {
            Event::Start { .. } => return Err(SummaryError::SecondStart { event: n }),
            Event::Enter { t_s, .. }
            | Event::Leave { t_s, .. }
            | Event::Base { t_s, .. }
            | Event::Parts { t_s, .. }
            | Event::Bump { t_s, .. }
            | Event::Miss { t_s, .. }
            | Event::Unseated { t_s, .. }
            | Event::Localized { t_s, .. }
            | Event::End { t_s, .. } => *t_s,
        };
        if !t.is_finite() {
            return Err(SummaryError::NonFiniteTime { event: n });
        }
        if t < s.last_t - TIME_SLACK_S {
            return Err(SummaryError::TimeGoesBack { event: n, from_s: s.last_t, to_s: t });
        }
        s.last_t = s.last_t.max(t);
        match event {
            Event::Start { .. } => {}
            Event::Enter { path, .. } => {
                if path.is_empty() {
                    return Err(SummaryError::EmptyPath { event: n });
                }
                open.push(s.intervals.len());
                s.intervals.push(StateInterval { path: path.clone(), start_s: t, end_s: t, outcome: None });
            }
            Event::Leave { path, outcome, .. } => {
                let Some(depth) = open.iter().rposition(|&k| s.intervals[k].path == *path) else {
                    return Err(SummaryError::NotActive { event: n, path: path.clone() });
                };
                // States still active inside it end with it, without an outcome of their own.
                let k = open[depth];
                for &j in &open[depth..] {
                    s.intervals[j].end_s = t;
                }
                s.intervals[k].outcome = Some(outcome.clone());
                open.truncate(depth);
                track_failure(&mut s.failure, path, outcome, t);
            }
            Event::Base { pose, .. } => {
                if !pose.iter().all(|v| v.is_finite()) {
                    return Err(SummaryError::NonFiniteBase { event: n });
                }
                s.base.push((t, *pose));
            }
            Event::Parts { parts, .. } => {
                if let Some(p) =
                    parts.iter().find(|p| !p.pose.iter().chain(p.footprint.iter().flatten()).all(|v| v.is_finite()))
                {
                    return Err(SummaryError::NonFinitePart { event: n, part: p.name.clone() });
                }
                s.parts = Some(parts);
            }
            Event::Miss { why, .. } => s.misses.push(why.clone()),
            Event::Unseated { why, .. } => s.unseated.push(why.clone()),
            Event::Bump { began_s, into, depth_m, .. } => {
                if !(began_s.is_finite() && depth_m.is_finite()) {
                    return Err(SummaryError::NonFiniteBump { event: n });
                }
                s.bumps.push(Bump { began_s: *began_s, into: into.clone(), depth_m: *depth_m });
            }
            Event::Localized { odometry, estimate, truth, note, odometry_only, .. } => {
                let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
                if !finite(odometry) || !estimate.iter().chain(truth).all(finite) {
                    return Err(SummaryError::NonFiniteBase { event: n });
                }
                s.localizations.push(Localization {
                    t_s: t,
                    believed: estimate.unwrap_or(*odometry),
                    localized: estimate.is_some(),
                    truth: *truth,
                    note: note.clone(),
                    odometry_only: *odometry_only,
                });
            }
            Event::End { outcome, interrupted, moving_s, .. } => {
                s.end = Some((outcome, *interrupted));
                s.moving_s = moving_s.filter(|m| m.is_finite());
            }
        }
    }
    for k in open {
        s.intervals[k].end_s = s.last_t;
    }
    Ok(s)
}

/// Keeps the deepest state of the last chain of failures: a failure replaces the kept one
/// unless it is an ancestor of it (the failure propagating up); a success of the kept state
/// or of an ancestor (a retry that worked) forgets it.
fn track_failure(failure: &mut Option<Failure>, path: &[String], outcome: &Outcome, t_s: f64) {
    let kept_below = |f: &Failure| f.path.starts_with(path);
    match outcome {
        Outcome::Failed { reason } => {
            if !failure.as_ref().is_some_and(|f| f.path.len() > path.len() && kept_below(f)) {
                *failure = Some(Failure { path: path.to_vec(), reason: reason.clone(), t_s });
            }
        }
        Outcome::Succeeded => {
            if failure.as_ref().is_some_and(kept_below) {
                *failure = None;
            }
        }
    }
}

/// `once`, `twice`, `N times`.
fn times(n: usize) -> String {
    match n {
        1 => "once".to_string(),
        2 => "twice".to_string(),
        n => format!("{n} times"),
    }
}

/// The traverse over the consecutive pairs of base samples whose middle time `counts`.
fn traverse(base: &[(f64, [f64; 3])], counts: impl Fn(f64) -> bool) -> Traverse {
    let mut out = Traverse::default();
    for pair in base.windows(2) {
        let [(t0, a), (t1, b)] = pair else { continue };
        if counts(0.5 * (t0 + t1)) {
            out.translation_m += (b[0] - a[0]).hypot(b[1] - a[1]);
            out.rotation_rad += wrap_angle(b[2] - a[2]).abs();
        }
    }
    out
}

/// The step number in a top-level state's name like `step 3 P.R body`.
fn step_number(machine: &str) -> Option<usize> {
    let rest = machine.strip_prefix("step ")?;
    rest.split(' ').next()?.parse().ok()
}

/// One row per listed step, then one per other top-level state; each from the intervals
/// under its top-level path element. Its own intervals are those of least depth under it
/// (depth 1 in a trace that enters the step's machine itself).
fn summarize_steps(
    infos: &[StepInfo],
    intervals: &[StateInterval],
    base: &[(f64, [f64; 3])],
    interrupted: bool,
) -> Vec<StepSummary> {
    let mut steps: Vec<StepSummary> = infos
        .iter()
        .map(|info| StepSummary {
            number: Some(info.number),
            text: info.text.clone(),
            machine: String::new(),
            span_s: None,
            duration_s: 0.0,
            outcome: StepOutcome::NotRun,
            failures: 0,
            traverse: Traverse::default(),
        })
        .collect();

    let mut groups: Vec<(&str, Vec<&StateInterval>)> = Vec::new();
    for iv in intervals {
        let Some(top) = iv.path.first() else { continue };
        match groups.iter_mut().find(|(name, _)| *name == top) {
            Some((_, members)) => members.push(iv),
            None => groups.push((top, vec![iv])),
        }
    }

    for (machine, members) in groups {
        let listed =
            step_number(machine).and_then(|n| steps.iter().position(|s| s.number == Some(n) && s.machine.is_empty()));
        let slot = match listed {
            Some(slot) => slot,
            None => {
                let number = step_number(machine).filter(|n| !steps.iter().any(|s| s.number == Some(*n)));
                steps.push(StepSummary {
                    number,
                    text: machine.to_string(),
                    machine: String::new(),
                    span_s: None,
                    duration_s: 0.0,
                    outcome: StepOutcome::NotRun,
                    failures: 0,
                    traverse: Traverse::default(),
                });
                steps.len() - 1
            }
        };
        let own_depth = members.iter().map(|iv| iv.path.len()).min().unwrap_or(1);
        let own: Vec<(f64, f64)> =
            members.iter().filter(|iv| iv.path.len() == own_depth).map(|iv| (iv.start_s, iv.end_s)).collect();
        let last_outcome = members.iter().rev().find(|iv| iv.path.len() == own_depth).map(|iv| &iv.outcome);
        let step = &mut steps[slot];
        step.machine = machine.to_string();
        step.span_s = own.iter().copied().reduce(|(a0, b0), (a1, b1)| (a0.min(a1), b0.max(b1)));
        step.duration_s = own.iter().map(|(a, b)| b - a).sum();
        step.outcome = match last_outcome {
            Some(Some(Outcome::Succeeded)) => StepOutcome::Succeeded,
            Some(Some(Outcome::Failed { reason })) => StepOutcome::Failed { reason: reason.clone() },
            _ if interrupted => StepOutcome::Interrupted,
            _ => StepOutcome::Unfinished,
        };
        step.failures = members
            .iter()
            .filter(|iv| iv.path.len() > own_depth && matches!(iv.outcome, Some(Outcome::Failed { .. })))
            .count();
        step.traverse = traverse(base, |t| own.iter().any(|&(a, b)| a <= t && t <= b));
    }
    steps
}

/// Time, entries and failures per state name, for every state below a step. A state named
/// like one of the machines it runs in (the LocateObject state of the LocateObject machine)
/// is named with its parent, `LocateObject > LocateObject`: under the bare name its time would
/// count twice.
fn summarize_states(intervals: &[StateInterval]) -> Vec<StateSummary> {
    let mut states: Vec<StateSummary> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    for iv in intervals.iter().filter(|iv| iv.path.len() >= 2) {
        let Some((last, ancestors)) = iv.path.split_last() else { continue };
        let name = match ancestors.iter().any(|a| a == last) {
            true => format!("{} > {last}", ancestors[ancestors.len() - 1]),
            false => last.clone(),
        };
        let k = *index.entry(name.clone()).or_insert_with(|| {
            states.push(StateSummary { name, total_s: 0.0, count: 0, failures: 0 });
            states.len() - 1
        });
        let state = &mut states[k];
        state.total_s += iv.end_s - iv.start_s;
        state.count += 1;
        state.failures += usize::from(matches!(iv.outcome, Some(Outcome::Failed { .. })));
    }
    states
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::report::trace::{Rect, parse};
    use std::f64::consts::FRAC_PI_2;

    fn path(p: &[&str]) -> Vec<String> {
        p.iter().map(|s| s.to_string()).collect()
    }
    fn enter(t_s: f64, p: &[&str]) -> Event {
        Event::Enter { t_s, path: path(p) }
    }
    fn ok(t_s: f64, p: &[&str]) -> Event {
        Event::Leave { t_s, path: path(p), outcome: Outcome::Succeeded }
    }
    fn failed(t_s: f64, p: &[&str], reason: &str) -> Event {
        Event::Leave { t_s, path: path(p), outcome: Outcome::Failed { reason: reason.into() } }
    }
    fn base(t_s: f64, x: f64, y: f64, theta: f64) -> Event {
        Event::Base { t_s, pose: [x, y, theta] }
    }
    fn part(name: &str, x: f64, y: f64, node: &str, held: bool) -> PartState {
        let h = 0.03;
        PartState {
            name: name.into(),
            pose: [x, y, 0.78, 0.0, 0.0, 0.0, 1.0],
            footprint: vec![[x - h, y - h], [x + h, y - h], [x + h, y + h], [x - h, y + h]],
            node: node.into(),
            held,
        }
    }
    pub(crate) fn start() -> Event {
        Event::Start {
            program: "demo".into(),
            seed: 3,
            mode: "coordinated".into(),
            faults: String::new(),
            steps: vec![
                StepInfo { number: 1, text: "P.R a rest Back".into() },
                StepInfo { number: 2, text: "P.I b.peg into a.hole -> ab".into() },
            ],
            table: Rect { min: [0.6, -0.4], max: [1.8, 0.4], top_z: 0.75 },
            obstacles: vec![vec![[1.9, 0.5], [2.1, 0.5], [2.1, 0.7], [1.9, 0.7]]],
            base_footprint: vec![[-0.3, -0.25], [0.3, -0.25], [0.3, 0.25], [-0.3, 0.25]],
        }
    }

    const S1: &str = "step 1 P.R a";
    const S2: &str = "step 2 P.I b";

    /// Two steps: step 1 (0-6 s) drives a 1 m square and turns 90 deg, with a MoveJointGoal
    /// that fails and is retried; between the steps (6-7 s) the base turns from pi/2 to 3
    /// rad; step 2 (7-10 s) turns across +-pi (3 to -3 rad) and drives 0.5 m.
    pub(crate) fn synthetic(parts_a: &str) -> Vec<Event> {
        let parts0 = vec![part(parts_a, 1.0, 0.2, parts_a, false), part("b", 1.2, -0.2, "b", false)];
        let parts1 = vec![part(parts_a, 1.0, 0.1, parts_a, false), part("b", 1.2, -0.2, "b", false)];
        let parts2 = vec![part(parts_a, 1.0, 0.1, "ab", false), part("b", 1.0, 0.1, "ab", false)];
        vec![
            start(),
            base(0.0, 0.0, 0.0, 0.0),
            Event::Parts { t_s: 0.0, after_step: None, parts: parts0 },
            enter(0.0, &[S1]),
            enter(0.0, &[S1, "PlanPlatformLocations"]),
            base(1.0, 1.0, 0.0, 0.0),
            ok(1.0, &[S1, "PlanPlatformLocations"]),
            enter(1.0, &[S1, "GraspObject"]),
            enter(1.0, &[S1, "GraspObject", "MoveJointGoal"]),
            base(2.0, 1.0, 1.0, 0.0),
            failed(2.0, &[S1, "GraspObject", "MoveJointGoal"], "no path within 1.0 s"),
            enter(2.0, &[S1, "GraspObject", "MoveJointGoal"]),
            base(3.0, 0.0, 1.0, 0.0),
            base(4.0, 0.0, 0.0, 0.0),
            ok(4.0, &[S1, "GraspObject", "MoveJointGoal"]),
            enter(4.0, &[S1, "GraspObject", "GraspStrategy"]),
            base(5.0, 0.0, 0.0, FRAC_PI_2),
            base(6.0, 0.0, 0.0, FRAC_PI_2),
            ok(6.0, &[S1, "GraspObject", "GraspStrategy"]),
            ok(6.0, &[S1, "GraspObject"]),
            ok(6.0, &[S1]),
            Event::Parts { t_s: 6.0, after_step: Some(1), parts: parts1 },
            base(6.5, 0.0, 0.0, 3.0),
            base(7.0, 0.0, 0.0, 3.0),
            enter(7.0, &[S2]),
            enter(7.0, &[S2, "LocateObject"]),
            base(8.0, 0.0, 0.0, -3.0),
            ok(8.0, &[S2, "LocateObject"]),
            enter(8.0, &[S2, "MoveJointGoal"]),
            base(10.0, 0.5, 0.0, -3.0),
            ok(10.0, &[S2, "MoveJointGoal"]),
            ok(10.0, &[S2]),
            Event::Parts { t_s: 10.0, after_step: Some(2), parts: parts2 },
            Event::End { t_s: 10.5, moving_s: None, outcome: Outcome::Succeeded, interrupted: false },
        ]
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    fn state<'a>(s: &'a Summary, name: &str) -> &'a StateSummary {
        s.states.iter().find(|st| st.name == name).expect("state in summary")
    }

    #[test]
    fn bumps_are_counted_and_the_deepest_is_named() {
        let mut events = synthetic("a");
        let end = events.pop().expect("end");
        assert!(Summary::from_events(&events).expect("summary").bumps.is_empty());
        for (began_s, into, depth_m) in [(2.0, "the table", 0.012), (8.5, "obstacle 1", 0.031)] {
            events.push(Event::Bump { t_s: 10.0, began_s, into: into.to_string(), depth_m });
        }
        events.push(end);
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.bumps.len(), 2);
        let text = s.render_text();
        assert!(
            text.contains("the base ran into something twice (deepest 31.0 mm into obstacle 1 at 8.5 s)"),
            "{text}"
        );
        events.insert(events.len() - 1, Event::Bump { t_s: 10.0, began_s: f64::NAN, into: "x".into(), depth_m: 0.0 });
        assert_eq!(Summary::from_events(&events), Err(SummaryError::NonFiniteBump { event: events.len() - 1 }));
    }

    #[test]
    fn an_insert_that_did_not_seat_is_said_under_the_outcome() {
        let mut events = synthetic("a");
        let end = events.pop().expect("end");
        let why =
            "`knob_l` did not seat in `front`: 0.0 mm along the axis and 3.0 mm across it off its mate, tilted 0.1 deg";
        events.push(Event::Unseated { t_s: 10.0, why: why.to_string() });
        events.push(end);
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.unseated, vec![why.to_string()]);
        assert!(s.render_text().contains(&format!("\n  (the simulator saw an insert not seat: {why})\n")));
    }

    #[test]
    fn localizations_give_the_median_and_worst_error_and_count_the_failures() {
        let mut events = synthetic("a");
        let end = events.pop().expect("end");
        let located = |t_s: f64, off_mm: f64, estimate: bool| Event::Localized {
            t_s,
            odometry: [1.0, 0.0, 0.0],
            estimate: estimate.then_some([1.0 + off_mm * 1e-3, 0.0, 0.0]),
            truth: Some([1.0, 0.0, 0.0]),
            matched: 900,
            beams: 1000,
            note: (!estimate).then(|| "the scanners are switched off".to_string()),
            odometry_only: false,
        };
        events.extend([
            located(10.0, 1.0, true),
            located(10.0, 3.0, true),
            located(10.0, 2.0, true),
            located(10.0, 0.0, false),
        ]);
        events.push(end);
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.localizations.len(), 4);
        assert_eq!(
            s.localization_text().as_deref(),
            Some("localized 3 times: 2.0 mm and 0.00 deg from the truth (median), 3.0 mm at worst; failed once")
        );
        let mut blind = synthetic("a");
        let end = blind.pop().expect("end");
        blind.push(Event::Localized {
            t_s: 10.0,
            odometry: [1.0, 0.02, 0.0],
            estimate: None,
            truth: Some([1.0, 0.0, 0.0]),
            matched: 0,
            beams: 0,
            note: Some("no laser scanner: odometry only".into()),
            odometry_only: true,
        });
        blind.push(end);
        let text = Summary::from_events(&blind).expect("summary").render_text();
        assert!(
            text.contains("no laser scanner: the base ran on odometry alone (belief up to 20 mm from the truth)"),
            "{text}"
        );
    }

    #[test]
    fn steps_and_states_add_up_in_a_synthetic_run() {
        let s = Summary::from_events(&synthetic("a")).expect("summary");
        assert_eq!(s.outcome, RunOutcome::Succeeded);
        assert_eq!(s.failure, None);
        assert!(close(s.total_s, 10.5));
        assert_eq!(s.steps.len(), 2);
        let [one, two] = [&s.steps[0], &s.steps[1]];
        assert_eq!((one.number, one.machine.as_str(), one.text.as_str()), (Some(1), S1, "P.R a rest Back"));
        assert_eq!(one.span_s, Some((0.0, 6.0)));
        assert!(close(one.duration_s, 6.0) && close(two.duration_s, 3.0));
        assert_eq!((one.outcome.clone(), one.failures), (StepOutcome::Succeeded, 1));
        assert_eq!((two.outcome.clone(), two.failures), (StepOutcome::Succeeded, 0));
        assert!(close(s.between_steps_s(), 1.5));
        assert!(close(s.steps.iter().map(|st| st.duration_s).sum::<f64>() + s.between_steps_s(), s.total_s));

        // The direct children of each step fill it.
        for step in &s.steps {
            let children: f64 = s
                .timeline
                .iter()
                .filter(|iv| iv.path.len() == 2 && iv.path[0] == step.machine)
                .map(|iv| iv.end_s - iv.start_s)
                .sum();
            assert!(close(children, step.duration_s), "{}: {children} s of children", step.machine);
        }
        let mjg = state(&s, "MoveJointGoal");
        assert_eq!((mjg.count, mjg.failures), (3, 1));
        assert!(close(mjg.total_s, 1.0 + 2.0 + 2.0));
        assert!(close(state(&s, "GraspObject").total_s, 5.0));
        assert_eq!(
            s.states.iter().map(|st| st.name.as_str()).collect::<Vec<_>>(),
            ["PlanPlatformLocations", "GraspObject", "MoveJointGoal", "GraspStrategy", "LocateObject"]
        );
        // The final parts are the last `Parts` event's.
        assert_eq!(s.parts.iter().map(|p| p.node.as_str()).collect::<Vec<_>>(), ["ab", "ab"]);
    }

    #[test]
    fn a_state_named_like_its_machine_is_counted_apart() {
        let events = vec![
            start(),
            enter(0.0, &[S1]),
            enter(0.0, &[S1, "LocateObject"]),
            enter(0.0, &[S1, "LocateObject", "MoveJointGoal"]),
            ok(2.0, &[S1, "LocateObject", "MoveJointGoal"]),
            enter(2.0, &[S1, "LocateObject", "LocateObject"]),
            ok(2.5, &[S1, "LocateObject", "LocateObject"]),
            ok(2.5, &[S1, "LocateObject"]),
            ok(2.5, &[S1]),
        ];
        let s = Summary::from_events(&events).expect("summary");
        assert!(close(state(&s, "LocateObject").total_s, 2.5));
        assert!(close(state(&s, "LocateObject > LocateObject").total_s, 0.5));
        assert_eq!(state(&s, "LocateObject").count, 1);
    }

    #[test]
    fn traverse_of_a_unit_square_and_a_quarter_turn() {
        let s = Summary::from_events(&synthetic("a")).expect("summary");
        let one = &s.steps[0].traverse;
        assert!(close(one.translation_m, 4.0), "{one:?}");
        assert!(close(one.rotation_rad, FRAC_PI_2), "{one:?}");
        // Per-step traverses and the turn between the steps add up to the run's.
        let two = &s.steps[1].traverse;
        assert!(close(one.translation_m + two.translation_m, s.traverse.translation_m));
        assert!(close(s.traverse.translation_m, 4.5));
        assert!(close(one.rotation_rad + (3.0 - FRAC_PI_2) + two.rotation_rad, s.traverse.rotation_rad));
    }

    #[test]
    fn heading_changes_wrap_around_pi() {
        let s = Summary::from_events(&synthetic("a")).expect("summary");
        // From 3 rad to -3 rad is 2 pi - 6 rad through pi, not 6 rad the long way.
        assert!(close(s.steps[1].traverse.rotation_rad, TAU - 6.0), "{:?}", s.steps[1].traverse);
        assert!(close(s.traverse.rotation_rad, TAU - 3.0));
        assert!(close(wrap_angle(PI), -PI) && close(wrap_angle(-PI), -PI));
        assert!(close(wrap_angle(3.0 * PI / 2.0), -FRAC_PI_2));
        assert!(close(wrap_angle(-TAU - 0.25), -0.25));
    }

    #[test]
    fn a_trace_cut_off_still_summarizes_as_incomplete() {
        let events = synthetic("a");
        // Killed during step 2's MoveJointGoal, right after the base sample at 10 s.
        let cut = events.iter().position(|e| matches!(e, Event::Base { t_s, .. } if *t_s == 10.0)).expect("sample");
        let s = Summary::from_events(&events[..=cut]).expect("summary");
        assert_eq!(s.outcome, RunOutcome::Incomplete);
        assert!(close(s.total_s, 10.0));
        assert_eq!(s.steps[0].outcome, StepOutcome::Succeeded);
        assert_eq!(s.steps[1].outcome, StepOutcome::Unfinished);
        assert!(close(s.steps[1].duration_s, 3.0));
        let open: Vec<_> = s.timeline.iter().filter(|iv| iv.outcome.is_none()).map(|iv| iv.path.join(" > ")).collect();
        assert_eq!(open, [S2.to_string(), format!("{S2} > MoveJointGoal")]);
        assert!(s.outcome_text().starts_with("incomplete"));
        assert!(s.render_text().contains("unfinished"));

        // Cut before any step: every step is `not run`.
        let s = Summary::from_events(&events[..1]).expect("summary of a start alone");
        assert!(s.steps.iter().all(|st| st.outcome == StepOutcome::NotRun));
        assert_eq!((s.total_s, s.outcome.clone()), (0.0, RunOutcome::Incomplete));
    }

    #[test]
    fn an_interrupted_run_marks_its_active_step() {
        let mut events = synthetic("a");
        let cut = events.iter().position(|e| matches!(e, Event::Base { t_s, .. } if *t_s == 8.0)).expect("sample");
        events.truncate(cut + 1);
        events.push(Event::End {
            t_s: 8.5,
            moving_s: None,
            outcome: Outcome::Failed { reason: "interrupted".into() },
            interrupted: true,
        });
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.outcome, RunOutcome::Interrupted);
        assert_eq!(s.steps[1].outcome, StepOutcome::Interrupted);
        assert!(close(s.steps[1].duration_s, 1.5));
        assert_eq!(s.outcome_text(), "interrupted at 8.5 s");
    }

    #[test]
    fn the_failure_is_the_deepest_state_of_the_last_failure_chain() {
        let mut events = synthetic("a");
        // Step 2's MoveJointGoal fails, then the step, then the run.
        let at = events
            .iter()
            .position(|e| matches!(e, Event::Leave { path: p, .. } if p == &path(&[S2, "MoveJointGoal"])))
            .expect("leave");
        events.truncate(at);
        events.push(failed(10.0, &[S2, "MoveJointGoal"], "no collision-free path within 5.0 s"));
        events.push(failed(10.0, &[S2], "MoveJointGoal failed"));
        events.push(Event::End {
            t_s: 10.0,
            moving_s: None,
            outcome: Outcome::Failed { reason: "step 2 failed".into() },
            interrupted: false,
        });
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.outcome, RunOutcome::Failed { reason: "step 2 failed".into() });
        let f = s.failure.as_ref().expect("failure");
        assert_eq!(f.path, path(&[S2, "MoveJointGoal"]));
        assert_eq!((f.reason.as_str(), f.t_s), ("no collision-free path within 5.0 s", 10.0));
        assert_eq!(s.steps[1].outcome, StepOutcome::Failed { reason: "MoveJointGoal failed".into() });
        // Step 1's retried failure was recovered and is not the run's.
        assert_eq!(s.steps[0].outcome, StepOutcome::Succeeded);
        assert!(s.render_text().contains("failed in step 2 P.I b > MoveJointGoal: no collision-free path"));
    }

    #[test]
    fn a_failure_at_the_step_itself_after_a_recovered_one_is_the_steps() {
        let events = vec![
            start(),
            enter(0.0, &[S1]),
            enter(0.0, &[S1, "GraspObject"]),
            enter(0.0, &[S1, "GraspObject", "MoveJointGoal"]),
            failed(1.0, &[S1, "GraspObject", "MoveJointGoal"], "no path"),
            ok(2.0, &[S1, "GraspObject"]),
            failed(3.0, &[S1], "timed out"),
            Event::End {
                t_s: 3.0,
                moving_s: None,
                outcome: Outcome::Failed { reason: "step 1 failed".into() },
                interrupted: false,
            },
        ];
        let s = Summary::from_events(&events).expect("summary");
        assert_eq!(s.failure.map(|f| f.path), Some(path(&[S1])));
    }

    #[test]
    fn a_trace_without_start_is_an_error_naming_it() {
        let events = synthetic("a");
        let err = Summary::from_events(&events[1..]).expect_err("no start");
        assert_eq!(err.to_string(), "the trace does not begin with a `start` event");
        let err = Summary::from_events(&[]).expect_err("empty");
        assert_eq!(err.to_string(), "the trace is empty: it has no `start` event");
    }

    #[test]
    fn malformed_traces_are_errors_naming_the_event() {
        let leave_unentered = vec![start(), enter(0.0, &[S1]), ok(1.0, &[S1, "GraspObject"])];
        let err = Summary::from_events(&leave_unentered).expect_err("leave without enter");
        assert_eq!(err.to_string(), "event 3: `leave` of `step 1 P.R a > GraspObject`, which is not active");

        let back_in_time = vec![start(), base(2.0, 0.0, 0.0, 0.0), base(1.0, 0.0, 0.0, 0.0)];
        let err = Summary::from_events(&back_in_time).expect_err("time goes back");
        assert_eq!(err, SummaryError::TimeGoesBack { event: 3, from_s: 2.0, to_s: 1.0 });
        assert_eq!(err.to_string(), "event 3: time goes back from 2 s to 1 s");

        let after_end = vec![
            start(),
            Event::End { t_s: 1.0, moving_s: None, outcome: Outcome::Succeeded, interrupted: false },
            base(1.0, 0.0, 0.0, 0.0),
        ];
        let err = Summary::from_events(&after_end).expect_err("after end");
        assert_eq!(err.to_string(), "event 3: an event after the `end` event");

        let twice = vec![start(), start()];
        assert_eq!(Summary::from_events(&twice), Err(SummaryError::SecondStart { event: 2 }));

        let nan = vec![start(), base(1.0, f64::NAN, 0.0, 0.0)];
        let err = Summary::from_events(&nan).expect_err("nan");
        assert_eq!(err.to_string(), "event 2: the base pose is not finite");
    }

    #[test]
    fn a_state_left_by_its_parent_ends_with_it_without_an_outcome() {
        let events = vec![
            start(),
            enter(0.0, &[S1]),
            enter(0.0, &[S1, "GraspObject"]),
            enter(0.5, &[S1, "GraspObject", "LiftObject"]),
            failed(2.0, &[S1, "GraspObject"], "grasp slipped"),
            failed(2.0, &[S1], "grasp slipped"),
        ];
        let s = Summary::from_events(&events).expect("summary");
        let lift = s.timeline.iter().find(|iv| iv.path.last().is_some_and(|n| n == "LiftObject")).expect("lift");
        assert_eq!((lift.end_s, lift.outcome.clone()), (2.0, None));
        assert_eq!(s.failure.map(|f| f.path), Some(path(&[S1, "GraspObject"])));
    }

    pub(crate) fn sample_trace() -> Vec<Event> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/report/sample.trace.jsonl");
        let text = std::fs::read_to_string(path).expect("read the sample trace");
        parse(&text).expect("parse the sample trace")
    }

    #[test]
    fn numbers_print_without_negative_zero() {
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0, 0), "0");
        assert_eq!(fixed(-0.4, 0), "0");
        assert_eq!(fixed(-1.25, 1), "-1.2");
    }
}
