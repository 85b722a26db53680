//! Inverse kinematics of the whole-body chain (thesis section 3.6, eq. 3.3-3.5): a damped
//! pseudo-inverse step toward the target plus a null-space step that lowers the caller's
//! costs, joint limits respected, random restarts within a budget; and the IK database that
//! seeds new queries from earlier solutions.
//!
//! **Invariant:** IK calls the robot's one forward kinematics
//! ([`crate::robot::WholeBodyChain::frames_into`]); it never has its own.

pub mod bench;
mod costs;
mod db;
mod ik;

pub use costs::{BaseNear, BaseRegion, CameraAxis, Cost, JointLimitAvoidance, Manipulability};
pub use db::IkDatabase;
pub use ik::{Budget, IkFailure, IkOptions, IkSolution, Mode, Solver, Tolerance, pose_error};
