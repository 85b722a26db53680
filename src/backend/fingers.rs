//! The simulated fingers against light rolls (thesis section 5.5.3's paper rolls) and what
//! their tactile sensors read. A kinematic model with the few forces that decide the outcome:
//!
//! - A finger pushing a standing roll at height h over its foot moves it away. The roll
//!   slides when mu h <= r (mu the table's friction: the foot gives way before the push's
//!   moment beats the weight); otherwise it tilts about its far foot edge, and falls over once
//!   the push has carried its centre of mass past that edge ([`push_limit_m`]). A smaller push
//!   shifts it and it stands again (the tilt itself is not modelled).
//! - The parallel gripper's two fingers close together (the built-in gripper's right finger
//!   mimics the left). Off-centre, the near finger pushes the roll until the far one touches:
//!   a small roll closed on far off-centre falls.
//! - Tactile pressure: a light roll being pushed weighs next to nothing on the pad
//!   ([`PUSH_KPA`]); squeezed between both fingers the pressure grows with the squeeze
//!   ([`SQUEEZE_KPA_PER_M`]) up to [`MAX_SQUEEZE_M`], where the fingers stall.

use crate::geom::{Iso3, Pt3, Vec3};
use crate::synthesis::circle::Tipping;
use crate::synthesis::oracle::Fingers;

/// What a pad reads while it pushes a light roll along the table: the roll's weight share
/// over the pad, far below any squeeze.
pub(super) const PUSH_KPA: f64 = 0.1;
/// Pad pressure per metre of squeeze once both fingers touch (a paper roll gives about
/// 2.5 N per millimetre over a 16 mm pad).
pub(super) const SQUEEZE_KPA_PER_M: f64 = 1.0e4;
/// The most the fingers squeeze a held roll before they stall.
pub(super) const MAX_SQUEEZE_M: f64 = 0.003;

/// A standing roll of radius `radius_m` and half height `half_height_m`, pushed at
/// `height_m` over its foot: how far the push may carry it before it falls (infinite when
/// it slides), by the model the circle synthesis plans with ([`Tipping`]), on this
/// simulator's table friction.
pub(super) fn push_limit_m(height_m: f64, radius_m: f64, half_height_m: f64) -> f64 {
    Tipping { height_m: 2.0 * half_height_m, push_height_m: height_m, friction: TABLE_FRICTION }.push_limit_m(radius_m)
}

/// Coulomb friction between a light roll and the table: a push from higher than r / mu
/// tilts the roll before its foot slides.
const TABLE_FRICTION: f64 = 0.5;
/// How far back from its pad a finger reaches, along the approach (the finger's length as far
/// as pushing goes).
const FINGER_LENGTH_M: f64 = 0.05;

/// A finger pushing a standing roll: how deep it stands in it, at what height over the roll's
/// foot, and which way (horizontal, from the finger into the roll).
pub(super) struct Push {
    pub depth_m: f64,
    pub height_m: f64,
    pub direction: Vec3,
}

/// Whether a finger of the open gripper at `world_from_tcp` (the fingers at +-`opening_m`/2
/// along the tool's y, pads of the oracle's fingers, reaching back `FINGER_LENGTH_M` along the
/// approach) stands inside the upright cylinder at `world_from_cylinder`; the deepest point.
pub(super) fn finger_push(
    world_from_tcp: &Iso3,
    opening_m: f64,
    world_from_cylinder: &Iso3,
    radius_m: f64,
    half_height_m: f64,
) -> Option<Push> {
    let fingers = Fingers::default();
    let half_pad = 0.5 * fingers.pad_m;
    let axis = world_from_cylinder.translation.vector;
    let mut deepest: Option<Push> = None;
    for side in [1.0, -1.0] {
        for i in 0..=4 {
            for k in 0..=3 {
                for l in 0..=12 {
                    let x = -half_pad + fingers.pad_m * i as f64 / 4.0;
                    let y = side * (0.5 * opening_m + fingers.thickness_m * k as f64 / 3.0);
                    let z = half_pad - (fingers.pad_m + FINGER_LENGTH_M) * l as f64 / 12.0;
                    let p = world_from_tcp * Pt3::new(x, y, z);
                    let radial = Vec3::new(p.x - axis.x, p.y - axis.y, 0.0);
                    let depth = radius_m - radial.norm();
                    let height = p.z - (axis.z - half_height_m);
                    if depth <= 0.0 || !(0.0..=2.0 * half_height_m).contains(&height) {
                        continue;
                    }
                    if deepest.as_ref().is_none_or(|d| depth > d.depth_m) {
                        // The roll gives way away from the finger.
                        let direction = if radial.norm() > 1e-9 { -radial.normalize() } else { Vec3::x() };
                        deepest = Some(Push { depth_m: depth, height_m: height, direction });
                    }
                }
            }
        }
    }
    deepest
}
