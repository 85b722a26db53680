//! Antipodal grasps and grasp selection under task constraints (thesis section 3.7).
//!
//! A grasp is the tuple (p_g, n_ap, n_ef) of section 3.7.1 plus the opening width it needs.
//! [`task`] scores a grasp against a step's task-constraint planes by eq. 3.7-3.10;
//! [`generate`] makes grasp sets by rotating a parallel grasp about the major axes (fig. 3.17).
//!
//! **Invariant:** `grasp` works on values in one frame (usually a part's); it knows nothing of
//! programs, files or spans.

pub mod criteria;
pub mod eigengrasp;
pub mod generate;
pub mod rank;
pub mod success;
pub mod task;

use crate::geom::{Dir3, Iso3, Pt3, Rot3};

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
    /// The tool frame (z the approach, y the closing direction, at p_g; docs/robots.md) in
    /// the grasp's frame. `flipped` turns the tool half round about the approach, y against
    /// the closing direction: the same grasp for a two-finger gripper.
    pub fn object_from_tcp(&self, flipped: bool) -> Iso3 {
        let z = self.approach.into_inner();
        let y = if flipped { -self.closing.into_inner() } else { self.closing.into_inner() };
        // Grasp sets keep the two perpendicular; re-orthogonalize against rounding in files.
        let y = (y - z * z.dot(&y)).normalize();
        let x = y.cross(&z);
        // An exact orthonormal basis: build the rotation from it directly (`from_matrix`
        // iterates from the identity and stalls on half turns).
        let rotation = Rot3::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]));
        Iso3::from_parts(self.position.coords.into(), rotation)
    }

    pub fn transformed(&self, to_from_object: &Iso3) -> Grasp {
        Grasp {
            position: to_from_object * self.position,
            approach: to_from_object.rotation * self.approach,
            closing: to_from_object.rotation * self.closing,
            width_m: self.width_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    #[test]
    fn the_tool_frame_points_along_the_grasp() {
        let g = Grasp {
            position: Pt3::new(0.1, 0.0, 0.02),
            approach: Dir3::new_normalize(Vec3::new(0.0, 0.0, -1.0)),
            closing: Dir3::new_normalize(Vec3::new(0.0, 1.0, 0.0)),
            width_m: 0.05,
        };
        // A half turn about y: the case `Rot3::from_matrix` gets wrong.
        for flipped in [false, true] {
            let t = g.object_from_tcp(flipped);
            assert!((t.rotation * Vec3::z() - g.approach.into_inner()).norm() < 1e-12);
            let y = t.rotation * Vec3::y();
            assert!((y.dot(&g.closing) - if flipped { -1.0 } else { 1.0 }).abs() < 1e-12);
            assert!((t.translation.vector - g.position.coords).norm() < 1e-15);
        }
    }
}
