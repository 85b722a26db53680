//! The trace of a run: one JSON object per line, in time order. `skillasm run --trace FILE`
//! writes it; the report is computed from it alone, so a trace written by an interrupted run,
//! or by another tool, gives a report too.
//!
//! Times are simulated seconds since the run began. Poses are in the world frame: a base pose
//! is [x, y, theta]; a part pose is [x, y, z, qx, qy, qz, qw] (unit quaternion).

use serde::{Deserialize, Serialize};

/// One line of a trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// The first line: what runs, and the fixed world for drawing.
    Start {
        program: String,
        seed: u64,
        /// `coordinated`, `sequential` or `dry`.
        mode: String,
        /// The faults as given (`grasp_slip=0.1,...`), empty when none.
        faults: String,
        steps: Vec<StepInfo>,
        table: Rect,
        /// Footprints (convex polygons, top view) of the obstacles.
        obstacles: Vec<Vec<[f64; 2]>>,
        /// The robot base's footprint in its own frame (a polygon, top view).
        base_footprint: Vec<[f64; 2]>,
    },
    /// A state is entered. `path` runs from the step's machine down to the state, e.g.
    /// `["step 3 P.R body", "GraspObject", "MoveJointGoal"]`.
    Enter { t_s: f64, path: Vec<String> },
    /// A state is left with its outcome.
    Leave { t_s: f64, path: Vec<String>, outcome: Outcome },
    /// Where the base truly is (sampled during motions, and at every state change).
    Base { t_s: f64, pose: [f64; 3] },
    /// Where every part truly is: at the start and after every step.
    Parts { t_s: f64, after_step: Option<usize>, parts: Vec<PartState> },
    /// The true base ran into the table or an obstacle (its odometry had drifted from where
    /// it truly was): from `began_s`, into what, how deep at the deepest. Written before `end`.
    Bump { t_s: f64, began_s: f64, into: String, depth_m: f64 },
    /// Why a closing of the gripper held nothing, as the simulator knows it (a finger hit the
    /// object on its way in, the part slipped out lifting it): ground truth beside the skill's
    /// failure, which knows only what the gripper measured. Absent from a real robot's trace.
    Miss { t_s: f64, why: String },
    /// An insert went to its depth but its part, released, did not seat (the simulator's
    /// seating rule): ground truth of why the product is short of it. Written after the step.
    /// Absent from a real robot's trace.
    Unseated { t_s: f64, why: String },
    /// The base localized (or, with no scanner, took its odometry as it was): what odometry
    /// said before, what localization found (absent when it failed or there is no scanner),
    /// where the base truly was (absent on a real robot), the beams that matched the map of
    /// those with a return, and why the estimate is partial or missing.
    Localized {
        t_s: f64,
        odometry: [f64; 3],
        #[serde(default, skip_serializing_if = "Option::is_none")]
        estimate: Option<[f64; 3]>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        truth: Option<[f64; 3]>,
        matched: usize,
        beams: usize,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        note: Option<String>,
        /// The robot has no laser scanner: odometry stood (absent when false).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        odometry_only: bool,
    },
    /// The last line. `moving_s`: the seconds spent following trajectories (absent in traces
    /// of older versions).
    End {
        t_s: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moving_s: Option<f64>,
        outcome: Outcome,
        interrupted: bool,
    },
}

/// A step of the program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// From 1, in program order.
    pub number: usize,
    /// As written, e.g. `P.R case rest Back`.
    pub text: String,
}

/// An axis-aligned rectangle, top view: the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Height of the top surface.
    pub top_z: f64,
}

/// A part at one moment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartState {
    pub name: String,
    pub pose: [f64; 7],
    /// Its outline seen from above (a convex polygon in world x, y).
    pub footprint: Vec<[f64; 2]>,
    /// The node it belongs to (the part itself, or the subproduct it was inserted into).
    pub node: String,
    /// Whether the gripper holds it.
    pub held: bool,
}

/// How a state, a step or the run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Succeeded,
    Failed { reason: String },
}

impl Outcome {
    pub fn is_success(&self) -> bool {
        matches!(self, Outcome::Succeeded)
    }
}

/// A line of a trace that is not an event.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {source}")]
pub struct TraceError {
    /// From 1.
    pub line: usize,
    pub source: serde_json::Error,
}

/// Parses a trace, line by line.
pub fn parse(text: &str) -> Result<Vec<Event>, TraceError> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|source| TraceError { line: i + 1, source }))
        .collect()
}

/// One event as a line of JSON (no newline).
pub fn to_line(event: &Event) -> String {
    serde_json::to_string(event).expect("trace events serialize")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_line_is_named_counting_blank_lines() {
        let good = to_line(&Event::Base { t_s: 0.5, pose: [1.0, 2.0, 0.0] });
        let text = format!("{good}\n\n{{\"kind\":\"base\",\"t_s\":\n{good}\n");
        let error = parse(&text).unwrap_err();
        assert_eq!(error.line, 3);
        assert!(error.to_string().starts_with("line 3: "), "{error}");
        assert_eq!(parse(&format!("{good}\n\n{good}\n")).unwrap().len(), 2);
    }
}
