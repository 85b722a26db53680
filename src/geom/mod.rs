//! The one math module: scalar and pose types every other module uses, and the few helpers
//! they share. No second quaternion type and no second rotation helper live anywhere else.

pub mod shape;
pub mod units;

pub use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

/// The scalar type of all geometry.
pub type Real = f64;
/// A free vector in some frame.
pub type Vec3 = Vector3<Real>;
/// A unit-length direction.
pub type Dir3 = Unit<Vector3<Real>>;
/// A point in some frame.
pub type Pt3 = Point3<Real>;
/// A rotation.
pub type Rot3 = UnitQuaternion<Real>;
/// A rigid transform. Name values after the frames they map: `world_from_part`.
pub type Iso3 = nalgebra::Isometry3<Real>;

/// World up: the table top is the plane z = height and gravity points along -z.
pub fn up() -> Dir3 {
    Vec3::z_axis()
}

/// `angle` in radians brought into (-pi, pi].
pub fn wrap_angle(angle: Real) -> Real {
    use std::f64::consts::{PI, TAU};
    let a = (angle + PI).rem_euclid(TAU) - PI;
    if a <= -PI { a + TAU } else { a }
}

/// Angle in radians between two directions, in [0, pi].
pub fn angle_between(a: &Dir3, b: &Dir3) -> Real {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

/// Angle in radians between two lines through the origin (a direction and its opposite are
/// the same line), in [0, pi/2].
pub fn angle_between_lines(a: &Dir3, b: &Dir3) -> Real {
    a.dot(b).abs().min(1.0).acos()
}

/// The shortest-arc rotation taking direction `from` onto direction `to`.
///
/// For opposite directions the arc is not unique: the rotation is then a half turn about an
/// axis perpendicular to `from`, chosen deterministically (the coordinate axis least aligned
/// with `from`, made perpendicular), so that the same input always gives the same frame.
pub fn rotation_between(from: &Dir3, to: &Dir3) -> Rot3 {
    if let Some(rot) = Rot3::rotation_between_axis(from, to)
        && from.dot(to) > -1.0 + 1e-9
    {
        return rot;
    }
    let axis = perpendicular(from);
    Rot3::from_axis_angle(&axis, std::f64::consts::PI)
}

/// The standard normal distribution's CDF Φ(x), by Abramowitz and Stegun 7.1.26 for erf
/// (absolute error under 1.5e-7).
pub fn normal_cdf(x: Real) -> Real {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly =
        t * (0.254_829_592 + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    if x >= 0.0 { 0.5 * (1.0 + erf) } else { 0.5 * (1.0 - erf) }
}

/// A unit vector perpendicular to `v`, chosen deterministically.
pub fn perpendicular(v: &Dir3) -> Dir3 {
    let candidates = [Vec3::x(), Vec3::y(), Vec3::z()];
    let least_aligned =
        candidates.iter().min_by(|a, b| a.dot(v).abs().total_cmp(&b.dot(v).abs())).copied().unwrap_or_else(Vec3::x);
    Dir3::new_normalize(least_aligned - v.into_inner() * least_aligned.dot(v))
}

/// The rotation of a body that rests on one of its faces: the face's outward normal (in the
/// body frame) points straight down in the world. Rotation about the vertical is left to the
/// caller (a yaw on top of this).
pub fn resting_rotation(outward_normal: &Dir3) -> Rot3 {
    rotation_between(outward_normal, &-up())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    #[test]
    fn wrapped_angles_lie_in_the_half_open_turn_and_keep_their_direction() {
        use std::f64::consts::PI;
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        let mut rng = StdRng::seed_from_u64(4);
        for _ in 0..1000 {
            let angle = rng.random_range(-50.0..50.0);
            let w = wrap_angle(angle);
            assert!(-PI < w && w <= PI, "{angle} -> {w}");
            assert!((w.sin() - angle.sin()).abs() < 1e-9 && (w.cos() - angle.cos()).abs() < 1e-9);
        }
    }

    fn random_dir(rng: &mut StdRng) -> Dir3 {
        loop {
            let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if v.norm() > 1e-3 {
                return Dir3::new_normalize(v);
            }
        }
    }

    #[test]
    fn normal_cdf_matches_known_values() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 2e-7);
        assert!((normal_cdf(-1.96) - 0.024_997_895).abs() < 2e-7);
        assert!(normal_cdf(-40.0) >= 0.0 && normal_cdf(40.0) <= 1.0);
    }

    #[test]
    fn rotation_between_maps_from_onto_to() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..2000 {
            let a = random_dir(&mut rng);
            let b = random_dir(&mut rng);
            for (from, to) in [(a, b), (a, -a), (a, a)] {
                let mapped = rotation_between(&from, &to) * from;
                assert!((mapped.into_inner() - to.into_inner()).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn resting_rotation_points_the_face_down() {
        for n in [Vec3::z(), -Vec3::z(), Vec3::x(), Vec3::new(1.0, 2.0, -0.5)] {
            let n = Dir3::new_normalize(n);
            let down = resting_rotation(&n) * n;
            assert!((down.into_inner() + Vec3::z()).norm() < 1e-9);
        }
    }

    #[test]
    fn line_angle_ignores_direction_sign() {
        let a = Vec3::x_axis();
        assert!((angle_between_lines(&a, &-a)).abs() < 1e-12);
        assert!((angle_between(&a, &-a) - std::f64::consts::PI).abs() < 1e-12);
        let b = Dir3::new_normalize(Vec3::new(1.0, 1.0, 0.0));
        assert!((angle_between_lines(&a, &b) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }
}
