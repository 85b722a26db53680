//! Control gripper's closing (thesis section 3.6): what the fingers report holding once
//! closed, against what the step closed them on. P.R, P.I and P.U close on a part or an
//! object and fail the same way when they miss it.

use super::Env;
use crate::backend::{Fault, Grasped, Grip};

/// Why a closed gripper does not hold what it was closed on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotHeld {
    #[error("the gripper closed on `{name}` instead")]
    Other { name: String },
    #[error("the gripper closed on nothing")]
    Nothing,
    #[error(transparent)]
    Fault(#[from] Fault),
}

/// Closes the gripper; `Err` says why it does not hold what `meant` accepts.
pub(super) fn close_on(env: &mut Env, meant: impl Fn(Grasped) -> bool) -> Result<(), NotHeld> {
    match env.robot.grip(Grip::Close)? {
        Some(held) if meant(held) => Ok(()),
        Some(Grasped::Object(o)) => Err(NotHeld::Other { name: env.asm.object(o).name.clone() }),
        Some(Grasped::Part(p)) => Err(NotHeld::Other { name: env.asm.part(p).name.clone() }),
        None => Err(NotHeld::Nothing),
    }
}
