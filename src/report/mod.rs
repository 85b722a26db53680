//! Traces of runs and the reports made from them: `trace` is the format a run writes,
//! `summary` the numbers computed from a trace (what `skillasm run` prints), `html` a
//! self-contained page that draws them.

pub mod html;
pub mod summary;
pub mod trace;

pub use html::render_html;
pub use summary::{
    Failure, RunOutcome, StateInterval, StateSummary, StepOutcome, StepSummary, Summary, SummaryError, Traverse,
};
pub use trace::{Event, Outcome, PartState, Rect, StepInfo, TraceError};
