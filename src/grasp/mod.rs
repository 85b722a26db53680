//! Antipodal grasps and grasp selection under task constraints (thesis section 3.7).
//!
//! A grasp is the tuple (p_g, n_ap, n_ef) of section 3.7.1 plus the opening width it needs.
//! [`task`] scores a grasp against a step's task-constraint planes by eq. 3.7-3.10;
//! [`generate`] makes grasp sets by rotating a parallel grasp about the major axes (fig. 3.17).
//!
//! **Invariant:** `grasp` works on values in one frame (usually a part's); it knows nothing of
//! programs, files or spans.

pub mod generate;
pub mod success;
pub mod task;

use crate::geom::{Dir3, Iso3, Pt3};

/// An antipodal grasp in some object's frame (thesis 3.7.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Grasp {
    /// p_g: the gripper's grasp point (between the fingertips).
    pub position: Pt3,
    /// n_ap: the direction the gripper moves in to reach the object.
    pub approach: Dir3,
    /// n_ef: the line along which the fingers close and establish the force.
    pub closing: Dir3,
    /// Opening the fingers need around the object at this grasp.
    pub width_m: f64,
}

impl Grasp {
    /// The same grasp seen from another frame: `to_from_object` maps the grasp's frame into it.
    pub fn transformed(&self, to_from_object: &Iso3) -> Grasp {
        Grasp {
            position: to_from_object * self.position,
            approach: to_from_object.rotation * self.approach,
            closing: to_from_object.rotation * self.closing,
            width_m: self.width_m,
        }
    }
}
