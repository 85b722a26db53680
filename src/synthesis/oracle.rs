//! The evaluation oracle for a synthesized pinch: what happens when the fingers close from
//! the pre-touch configuration on the object's true shape (never on the p-SDF). A kinematic
//! model, not a physics engine: no forces, masses or friction dynamics, only where the fingers
//! first touch and what the geometry then implies. Classified as the thesis's experiments do
//! (section 4.8, table 4.1):
//!
//! - failure: a finger hits the object on its way from the pre-grasp to the pre-touch pose;
//!   a finger closes on nothing; or the two contacts are not in force closure, the line
//!   between them leaving either friction cone (Coulomb, coefficient `friction`);
//! - success: force closure, but the object moves on the way: the finger that touches first
//!   pushes it until the other touches (it slides by half the difference of the two closing
//!   distances), and it turns until the line between the contacts lies along the closing
//!   direction;
//! - success with precision: the same, displaced by less than 1 cm and turned by less than
//!   30 degrees.

use crate::geom::{Iso3, Pt3, Vec3};
use crate::planning::RayCaster;

/// The fingers' geometry for the oracle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fingers {
    /// Side of the square pad, in the tool's x and z.
    pub pad_m: f64,
    /// How far a finger reaches out from its pad, away from the other finger.
    pub thickness_m: f64,
    /// The pre-grasp lies this far back along the approach from the pre-touch.
    pub approach_m: f64,
    /// Rays per side of the pad and of the finger's cross-section.
    pub rays: usize,
    /// Coulomb friction coefficient of the contacts.
    pub friction: f64,
}

impl Default for Fingers {
    fn default() -> Self {
        Fingers { pad_m: 0.016, thickness_m: 0.01, approach_m: 0.1, rays: 5, friction: 0.5 }
    }
}

/// How much farther than the first touching ray a ray of the pad may meet the surface and
/// still belong to the touching patch.
const TOUCH_M: f64 = 5e-4;

/// Why a grasp failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// Finger 0 or 1 hit the object before it reached the pre-touch pose.
    ApproachCollision { finger: usize },
    /// Finger 0 or 1 closed the whole way without touching anything.
    ClosedOnNothing { finger: usize },
    /// The contacts are not in force closure: the contact line leaves a friction cone by
    /// this much (degrees past the cone's half-angle).
    NoForceClosure { past_cone_deg: f64 },
}

/// The oracle's verdict.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    SuccessWithPrecision,
    Success,
    Failure(Failure),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::ApproachCollision { finger } => write!(f, "finger {finger} hits the object on the way in"),
            Failure::ClosedOnNothing { finger } => write!(f, "finger {finger} closes on nothing"),
            Failure::NoForceClosure { past_cone_deg } => {
                write!(f, "no force closure (the contact line leaves a friction cone by {past_cone_deg:.0} deg)")
            }
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::SuccessWithPrecision => write!(f, "success with precision"),
            Verdict::Success => write!(f, "success"),
            Verdict::Failure(failure) => write!(f, "failure: {failure}"),
        }
    }
}

/// What closing the fingers did.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub verdict: Verdict,
    /// Where each finger first touched, when both did.
    pub contacts: Option<[Pt3; 2]>,
    /// How far the object slid, and how far it turned, before both fingers held it.
    pub displacement_m: f64,
    pub rotation_rad: f64,
}

/// Closes a pinch whose tool frame is `world_from_tool` (z the approach, y the closing
/// direction; finger 0 at +y `width_m`/2) on the true shapes in `object`.
pub fn evaluate(object: &RayCaster, world_from_tool: &Iso3, width_m: f64, fingers: &Fingers) -> Evaluation {
    let failed = |f: Failure| Evaluation {
        verdict: Verdict::Failure(f),
        contacts: None,
        displacement_m: 0.0,
        rotation_rad: 0.0,
    };
    let Rays { x, y, z, n } = Rays::of(world_from_tool, fingers);
    let grid = |k: usize, extent: f64| Rays::grid(n, k, extent);
    // Approach: rays along z from the finger's cross-section at the pre-grasp pose, as far as
    // the pre-touch pose (and the pad's half height below it, where the fingertip ends).
    for (finger, side) in [(0usize, 1.0), (1, -1.0)] {
        for a in 0..n {
            for b in 0..n {
                let across = x * grid(a, fingers.pad_m);
                let out = y * side * (0.5 * width_m + b as f64 / (n - 1) as f64 * fingers.thickness_m);
                let tip = world_from_tool * Pt3::origin() + across + out + z * (0.5 * fingers.pad_m);
                let start = tip - z * fingers.approach_m;
                if object.cast(&start, &z, fingers.approach_m).is_some() {
                    return failed(Failure::ApproachCollision { finger });
                }
            }
        }
    }
    let touches = touches(object, world_from_tool, width_m, fingers);
    match closure(&touches, world_from_tool, fingers) {
        Ok(evaluation) => evaluation,
        Err(f) => failed(f),
    }
}

/// The tool's axes in the world and the rays per side of a finger's grid.
struct Rays {
    x: Vec3,
    y: Vec3,
    z: Vec3,
    n: usize,
}

impl Rays {
    fn of(world_from_tool: &Iso3, fingers: &Fingers) -> Rays {
        let axis = |a: Vec3| world_from_tool.rotation * a;
        Rays { x: axis(Vec3::x()), y: axis(Vec3::y()), z: axis(Vec3::z()), n: fingers.rays.max(2) }
    }

    /// Ray `k` of `n` spread over `extent`, centred on 0.
    fn grid(n: usize, k: usize, extent: f64) -> f64 {
        (k as f64 / (n - 1) as f64 - 0.5) * extent
    }
}

/// Where a finger first touches the object as it closes: how far it travels first, and the
/// touching patch's centre and mean normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    pub distance_m: f64,
    pub point: Pt3,
    pub normal: Vec3,
}

/// Closing alone: each pad's rays along its closing direction, as far as the other finger's
/// pad (`width_m`); a finger stops at its first touch, and its contact is the patch of the
/// pad that touches then (the rays within `TOUCH_M` of the first). `None` for a finger that
/// closes on nothing. Finger 0 stands at +y.
pub fn touches(object: &RayCaster, world_from_tool: &Iso3, width_m: f64, fingers: &Fingers) -> [Option<Touch>; 2] {
    let Rays { x, y, z, n } = Rays::of(world_from_tool, fingers);
    let grid = |k: usize, extent: f64| Rays::grid(n, k, extent);
    [1.0, -1.0].map(|side| {
        let closing = -y * side;
        let mut hits = Vec::new();
        for a in 0..n {
            for b in 0..n {
                let origin = world_from_tool * Pt3::origin()
                    + y * (side * 0.5 * width_m)
                    + x * grid(a, fingers.pad_m)
                    + z * grid(b, fingers.pad_m);
                if let Some((t, normal)) = object.cast_with_normal(&origin, &closing, width_m) {
                    hits.push((t, origin + closing * t, normal));
                }
            }
        }
        let first = hits.iter().map(|h| h.0).reduce(f64::min)?;
        let touching: Vec<_> = hits.iter().filter(|h| h.0 <= first + TOUCH_M).collect();
        let count = touching.len() as f64;
        let centre = touching.iter().fold(Vec3::zeros(), |s, h| s + h.1.coords) / count;
        let normal = touching.iter().fold(Vec3::zeros(), |s, h| s + h.2).normalize();
        Some(Touch { distance_m: first, point: Pt3::from(centre), normal })
    })
}

/// Whether the fingers' two touches hold the object (force closure), and how far it slides
/// and turns on the way: the finger that touches first pushes it until the other touches.
pub fn closure(touches: &[Option<Touch>; 2], world_from_tool: &Iso3, fingers: &Fingers) -> Result<Evaluation, Failure> {
    let [Some(a), Some(b)] = touches else {
        let finger = if touches[0].is_none() { 0 } else { 1 };
        return Err(Failure::ClosedOnNothing { finger });
    };
    let y = world_from_tool.rotation * Vec3::y();
    let line = b.point - a.point;
    let half_angle = fingers.friction.atan();
    let (along, length) = (line.normalize(), line.norm());
    // Finger 0's contact pushes along -normal_a; force closure wants the line a -> b inside
    // the cone around -n_a, and b -> a inside the cone around -n_b.
    let cone_a = if length > 1e-9 { (-a.normal).angle(&along) } else { std::f64::consts::PI };
    let cone_b = if length > 1e-9 { (-b.normal).angle(&-along) } else { std::f64::consts::PI };
    let worst = cone_a.max(cone_b);
    if worst > half_angle {
        return Err(Failure::NoForceClosure { past_cone_deg: (worst - half_angle).to_degrees() });
    }
    let displacement_m = 0.5 * (a.distance_m - b.distance_m).abs();
    let rotation_rad = if length > 1e-9 { along.angle(&-y).min(along.angle(&y)) } else { 0.0 };
    let precise = displacement_m < 0.01 && rotation_rad < 30f64.to_radians();
    Ok(Evaluation {
        verdict: if precise { Verdict::SuccessWithPrecision } else { Verdict::Success },
        contacts: Some([a.point, b.point]),
        displacement_m,
        rotation_rad,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Rot3;
    use crate::geom::shape::Shape;

    fn from_above(at: Vec3, yaw: f64) -> Iso3 {
        let down = Rot3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI);
        Iso3::from_parts(at.into(), Rot3::from_axis_angle(&Vec3::z_axis(), yaw) * down)
    }

    #[test]
    fn a_centred_pinch_across_a_block_holds_it_precisely() {
        let block = Shape::Box { half_extents_m: Vec3::new(0.03, 0.02, 0.04) };
        let scene = RayCaster::new(&[(Iso3::identity(), &block)]);
        let e = evaluate(&scene, &from_above(Vec3::new(0.0, 0.0, 0.02), 0.0), 0.07, &Fingers::default());
        assert_eq!(e.verdict, Verdict::SuccessWithPrecision, "{e:?}");
        assert!(e.displacement_m < 1e-9 && e.rotation_rad < 1e-6);
        // Off-centre by 1.2 cm along the closing direction (one pad 3 mm from a face, the other
        // 27 mm): the near finger pushes the block 1.2 cm before the far one touches.
        let e = evaluate(&scene, &from_above(Vec3::new(0.0, 0.012, 0.02), 0.0), 0.07, &Fingers::default());
        assert_eq!(e.verdict, Verdict::Success, "{e:?}");
        assert!((e.displacement_m - 0.012).abs() < 1e-9, "{}", e.displacement_m);
    }

    #[test]
    fn fingers_that_land_on_the_object_or_close_on_nothing_fail() {
        let block = Shape::Box { half_extents_m: Vec3::new(0.03, 0.02, 0.04) };
        let scene = RayCaster::new(&[(Iso3::identity(), &block)]);
        // Too narrow: the fingers come down on the block's top.
        let e = evaluate(&scene, &from_above(Vec3::new(0.0, 0.0, 0.02), 0.0), 0.03, &Fingers::default());
        assert!(matches!(e.verdict, Verdict::Failure(Failure::ApproachCollision { .. })), "{e:?}");
        // Beside the block: nothing between the fingers.
        let e = evaluate(&scene, &from_above(Vec3::new(0.2, 0.0, 0.02), 0.0), 0.07, &Fingers::default());
        assert!(matches!(e.verdict, Verdict::Failure(Failure::ClosedOnNothing { .. })), "{e:?}");
    }

    #[test]
    fn a_pinch_across_a_corner_is_not_in_force_closure() {
        // Closing across the block's diagonal meets two faces at 45 degrees, outside a
        // friction cone of atan 0.5 = 27 degrees.
        let block = Shape::Box { half_extents_m: Vec3::new(0.02, 0.02, 0.04) };
        let scene = RayCaster::new(&[(Iso3::identity(), &block)]);
        let e = evaluate(
            &scene,
            &from_above(Vec3::new(0.0, 0.0, 0.02), std::f64::consts::FRAC_PI_4),
            0.09,
            &Fingers::default(),
        );
        assert!(matches!(e.verdict, Verdict::Failure(Failure::NoForceClosure { .. })), "{e:?}");
    }
}
