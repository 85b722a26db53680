//! How the libraries' errors become the failures of the skills that met them: one `From` per
//! error type, so a skill writes `?` and every site that meets the same error fails with the
//! same kind (the kind is what recovery transitions name, so it is policy, kept in one place).
//! The reason is the error's own text.

use super::belief::{MergeError, TaskError};
use super::hsm::{Failure, FailureKind};
use crate::backend::Fault;
use crate::control::dmp::DmpError;
use crate::perception::PsdfError;
use crate::perception::tracker::TrackerError;
use crate::placement::PlacementError;
use crate::planning::{BadLimit, PlanError, SceneError};
use crate::synthesis::circle::CircleError;
use crate::synthesis::unknown::UnknownError;

pub(super) fn infeasible(reason: impl Into<String>) -> Failure {
    Failure::new(FailureKind::Infeasible, reason)
}

/// A backend fault fails the skill that met it, with the kind its recoveries expect: a jam
/// locates the base part again.
impl From<Fault> for Failure {
    fn from(f: Fault) -> Failure {
        let kind = match f {
            Fault::Jammed { .. } => FailureKind::Jammed,
            Fault::NotDetected { .. } => FailureKind::NotDetected,
            Fault::Collision { .. } => FailureKind::Collision,
            Fault::NoScan { .. } => FailureKind::Lost,
            Fault::BadTrajectory { .. } | Fault::BadCommand(_) | Fault::NoCamera(_) | Fault::Simulation(_) => {
                FailureKind::Unsupported
            }
        };
        Failure::new(kind, f.to_string())
    }
}

/// A planner that ran out of budget may find a path with another; anything else it rejects
/// before planning has no path to find.
impl From<PlanError> for Failure {
    fn from(e: PlanError) -> Failure {
        let kind = match e {
            PlanError::Exhausted { .. } => FailureKind::NoPath,
            _ => FailureKind::Infeasible,
        };
        Failure::new(kind, e.to_string())
    }
}

/// A lost roll (no segment, too few points) is a detection that failed; a filter that cannot
/// update has nothing to go on.
impl From<TrackerError> for Failure {
    fn from(e: TrackerError) -> Failure {
        let kind = match e {
            TrackerError::NoSegment | TrackerError::TooFewPoints { .. } => FailureKind::NotDetected,
            _ => FailureKind::Infeasible,
        };
        Failure::new(kind, format!("the tracker: {e}"))
    }
}

/// The program's own data no longer fits the step: a bug or a broken belief, not something a
/// retry changes.
impl From<MergeError> for Failure {
    fn from(e: MergeError) -> Failure {
        Failure::new(FailureKind::Unsupported, e.to_string())
    }
}

/// Errors with no solution for what was asked: the step cannot go on this way.
macro_rules! infeasible_from {
    ($($error:ty),* $(,)?) => {$(
        impl From<$error> for Failure {
            fn from(e: $error) -> Failure {
                infeasible(e.to_string())
            }
        }
    )*};
}

infeasible_from!(BadLimit, SceneError, PlacementError, TaskError, PsdfError, UnknownError, CircleError, DmpError);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_follow_what_recoveries_expect() {
        let exhausted = Failure::from(PlanError::Exhausted { nodes: 10 });
        assert_eq!(exhausted.kind, FailureKind::NoPath);
        assert_eq!(Failure::from(PlanError::EmptyGroup).kind, FailureKind::Infeasible);
        let jam = Failure::from(Fault::Jammed { short_mm: 4.0, force_n: 8.2 });
        assert_eq!(
            (jam.kind, jam.reason.as_str()),
            (FailureKind::Jammed, "the insert jammed 4.0 mm short of its depth, the part pushed back with 8 N")
        );
        let lost = Failure::from(TrackerError::NoSegment);
        assert_eq!(lost.kind, FailureKind::NotDetected);
        assert!(lost.reason.starts_with("the tracker: "));
        assert_eq!(Failure::from(MergeError::Unshaped).kind, FailureKind::Unsupported);
        let scene = Failure::from(SceneError::NoVolume { name: "box".into() });
        assert_eq!(
            (scene.kind, scene.reason.as_str()),
            (FailureKind::Infeasible, "`box` has no volume to collide with")
        );
    }
}
