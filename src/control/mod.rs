//! Control for closed-loop grasping (thesis chapter 5): dynamic movement primitives that adapt
//! the approach online (`dmp`, section 5.4.1) and the arm-platform redundancy resolution that
//! turns a tool velocity into whole-body joint velocities (`redundancy`, section 5.4.2-5.4.3).

pub mod dmp;
pub mod redundancy;
