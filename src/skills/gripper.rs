//! Control gripper's closing (thesis section 3.6): closing on what the step meant to grasp,
//! and telling from what the gripper measures whether it holds it. A real gripper reports how
//! far apart its fingers stand and what its pads feel, not what they hold; so do the
//! simulated robot's. P.R, P.I and P.U close on a part or an object and fail the same way
//! when they miss it.

use super::Env;
use super::hsm::{Failure, FailureKind};
use crate::backend::{Fault, Grip, Tactile};

/// A pad reads more than this when it presses on something (section 5.4.3's threshold for
/// stopping a closing finger group).
pub(super) const PRESSURE_THRESHOLD_KPA: f64 = 5.0;
/// Fingers closer than this stand on nothing.
const EMPTY_WIDTH_M: f64 = 0.002;

/// Why a closed gripper does not hold what it was closed on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotHeld {
    #[error(
        "the gripper closed on something {width_mm:.0} mm across where `{name}` is {expected_mm:.0} mm: not what it was closed on"
    )]
    Other { name: String, width_mm: f64, expected_mm: f64 },
    #[error(
        "the gripper closed on nothing (the fingers closed to {width_mm:.0} mm, the pads read {left_kpa:.1} and {right_kpa:.1} kPa)"
    )]
    Nothing { width_mm: f64, left_kpa: f64, right_kpa: f64 },
    #[error(transparent)]
    Fault(#[from] Fault),
}

/// What the step closes on: its name, and how far apart the fingers stand on it (the
/// grasp's width) within `tolerance_m`, when the step knows that well enough to tell it from
/// something else (`width_m: None`, an unknown object: anything the fingers stop on counts).
pub(super) struct Meant<'a> {
    pub name: &'a str,
    pub width_m: Option<f64>,
    pub tolerance_m: f64,
}

/// Closes the gripper and reads it: held when both pads press and the fingers stopped short
/// of closing, on something of the width meant. `Err` says why it does not hold it.
pub(super) fn close_on(env: &mut Env, meant: Meant) -> Result<Tactile, NotHeld> {
    let felt = env.robot.grip(Grip::Close)?;
    held(&felt, &meant).map(|()| felt)
}

/// Whether both pads press on something.
pub(super) fn both_pressed(felt: &Tactile) -> bool {
    felt.pressure_kpa.iter().all(|k| *k > PRESSURE_THRESHOLD_KPA)
}

/// Whether the fingers still hold what they closed on: both pads pressed, not closed.
pub(super) fn still_held(felt: &Tactile) -> Result<(), NotHeld> {
    held(felt, &Meant { name: "", width_m: None, tolerance_m: 0.0 })
}

/// After a lift, `felt` the gripper's reading: `Ok` when the fingers still hold what they
/// lifted, else the `Slipped` failure that says the `what` slipped out and what the gripper
/// read. P.R, P.I, P.U and P.T all end their Lift object so.
pub(super) fn held_after_lift(felt: &Tactile, what: &str) -> Result<(), Failure> {
    still_held(felt).map_err(|_| {
        let [left, right] = felt.pressure_kpa;
        Failure::new(
            FailureKind::Slipped,
            format!(
                "the {what} slipped out lifting it (the fingers closed to {:.0} mm, the pads read {left:.1} and {right:.1} kPa)",
                felt.width_m * 1e3
            ),
        )
    })
}

/// Whether `felt` is a hold of what is `meant`.
fn held(felt: &Tactile, meant: &Meant) -> Result<(), NotHeld> {
    let [left_kpa, right_kpa] = felt.pressure_kpa;
    if !both_pressed(felt) || felt.width_m < EMPTY_WIDTH_M {
        return Err(NotHeld::Nothing { width_mm: felt.width_m * 1e3, left_kpa, right_kpa });
    }
    if let Some(width_m) = meant.width_m
        && (felt.width_m - width_m).abs() > meant.tolerance_m
    {
        return Err(NotHeld::Other {
            name: meant.name.to_string(),
            width_mm: felt.width_m * 1e3,
            expected_mm: width_m * 1e3,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hold_is_both_pads_pressed_short_of_closing_on_the_width_meant() {
        let meant = Meant { name: "knob", width_m: Some(0.024), tolerance_m: 0.005 };
        let felt = |width_m: f64, left: f64, right: f64| Tactile { width_m, pressure_kpa: [left, right] };
        assert_eq!(held(&felt(0.0241, 30.0, 30.0), &meant), Ok(()));
        // One pad only: pushing, not holding.
        assert!(matches!(held(&felt(0.024, 30.0, 0.1), &meant), Err(NotHeld::Nothing { .. })));
        // Closed all the way.
        assert!(matches!(held(&felt(0.0, 0.0, 0.0), &meant), Err(NotHeld::Nothing { .. })));
        // Something 6 cm across is not the knob.
        let other = held(&felt(0.06, 30.0, 30.0), &meant);
        assert!(matches!(other, Err(NotHeld::Other { width_mm, .. }) if (width_mm - 60.0).abs() < 1e-9), "{other:?}");
        // Of an unknown object, anything the fingers stop on.
        let unknown = Meant { name: "duck", width_m: None, tolerance_m: 0.0 };
        assert_eq!(held(&felt(0.06, 30.0, 30.0), &unknown), Ok(()));
        assert!(matches!(held(&felt(0.0, 0.0, 0.0), &unknown), Err(NotHeld::Nothing { .. })));
    }
}
