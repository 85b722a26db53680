//! Grasp sets made by rotating a parallel grasp about the three major axes of an object, as
//! the thesis does for the cube of section 3.7.3 (fig. 3.17).

use super::Grasp;
use crate::geom::{Dir3, Pt3, Rot3, Vec3};
use std::f64::consts::TAU;

/// A major axis of the object's frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    pub fn dir(self) -> Dir3 {
        match self {
            Axis::X => Vec3::x_axis(),
            Axis::Y => Vec3::y_axis(),
            Axis::Z => Vec3::z_axis(),
        }
    }

    /// The approach at rotation angle zero. Chosen so that the angles match fig. 3.19a: the
    /// top grasp (approach -z) lies at 1.57 rad about x and at 0 rad about y.
    fn initial_approach(self) -> Dir3 {
        match self {
            Axis::X => -Vec3::y_axis(),
            Axis::Y => -Vec3::z_axis(),
            Axis::Z => -Vec3::x_axis(),
        }
    }
}

/// For each major axis a: the fingers close along a, across the two faces perpendicular to
/// it, and the approach turns about a in steps of `step_rad` over a full turn. `width_along`
/// gives the object's extent along a direction (the opening the grasp needs). Each grasp
/// comes with its axis and rotation angle, the coordinates of fig. 3.19.
pub fn rotated_parallel(center: Pt3, width_along: impl Fn(&Dir3) -> f64, step_rad: f64) -> Vec<(Axis, f64, Grasp)> {
    let step = if step_rad.is_finite() && step_rad > 1e-3 { step_rad } else { TAU };
    let count = ((TAU - 1e-9) / step).floor() as usize + 1;
    let mut grasps = Vec::with_capacity(3 * count);
    for axis in Axis::ALL {
        let closing = axis.dir();
        let width_m = width_along(&closing);
        for k in 0..count {
            let angle = k as f64 * step;
            let approach = Rot3::from_axis_angle(&closing, angle) * axis.initial_approach();
            grasps.push((axis, angle, Grasp { position: center, approach, closing, width_m }));
        }
    }
    grasps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grasps_are_antipodal_and_cover_a_full_turn() {
        let grasps = rotated_parallel(
            Pt3::origin(),
            |d| 0.1 * d.x.abs() + 0.2 * d.y.abs() + 0.3 * d.z.abs(),
            15f64.to_radians(),
        );
        assert_eq!(grasps.len(), 3 * 24);
        for (axis, _, g) in &grasps {
            assert!(g.approach.dot(&g.closing).abs() < 1e-12);
            let expected = match axis {
                Axis::X => 0.1,
                Axis::Y => 0.2,
                Axis::Z => 0.3,
            };
            assert!((g.width_m - expected).abs() < 1e-12);
        }
        let last = grasps.iter().filter(|g| g.0 == Axis::X).map(|g| g.1).fold(0.0, f64::max);
        assert!((last.to_degrees() - 345.0).abs() < 1e-9);
    }

    #[test]
    fn degenerate_steps_still_give_one_grasp_per_axis() {
        assert_eq!(rotated_parallel(Pt3::origin(), |_| 0.05, 0.0).len(), 3);
        assert_eq!(rotated_parallel(Pt3::origin(), |_| 0.05, f64::NAN).len(), 3);
    }
}
