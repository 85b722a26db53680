//! Whether a grip holds: the part between two pads squeezing it with the gripper's force,
//! lifted, on rigid-body physics (`physics`), instead of being assumed held once the fingers
//! close on it. The simulator asks this at every closing on a part; the held part then rides
//! with the tool on its stage (`stage`), so the transport's accelerations never test it.
//!
//! The pads are 2 cm square and 1 cm thick, the fingers' mass each (the sidecar's
//! `gripper.finger_mass`), on sliders of the sidecar's `gripper.max_force`, with friction
//! [`PAD_FRICTION`]; the part is its shape (a product: all its parts, their masses summed)
//! at its true pose, of its part file's friction and mass, on the table it stands on. The pads
//! close for [`SQUEEZE_S`], the palm rises [`LIFT_M`] in [`LIFT_S`] and waits [`HOLD_S`]: the
//! grip holds when the part rose with it. Gravity alone loads it: the transport's
//! accelerations are not simulated.

use super::physics::{Material, Motion, PhysicsError, World};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Vec3};

/// Coulomb friction of the pads (rubber-like on plastic is 0.5 to 1; the lower end).
pub const PAD_FRICTION: f64 = 0.5;
/// How long the pads close before the lift, how far and how fast it goes, and how long the
/// part must stay up after it.
pub const SQUEEZE_S: f64 = 0.3;
pub const LIFT_M: f64 = 0.05;
pub const LIFT_S: f64 = 0.5;
pub const HOLD_S: f64 = 0.3;
/// Pad size along the tool's x and z, and thickness along its y.
const PAD_M: f64 = 0.02;
const PAD_THICKNESS_M: f64 = 0.01;
/// How far from the part the pads start.
const PAD_GAP_M: f64 = 0.002;

/// What is gripped: where the tool is, the solid between the fingers and what it rests on.
pub struct Grip<'a> {
    pub world_from_tcp: Iso3,
    /// The part (or product) and its pose, mass and friction.
    pub solid: (&'a Shape, Iso3),
    pub mass_kg: f64,
    pub friction: f64,
    /// Where the solid's faces are along the tool's y (its closing axis), from the tool.
    pub faces_y_m: (f64, f64),
    /// The table as a solid: its pose and shape.
    pub table: &'a (Iso3, Shape),
    /// The gripper: each finger's force and mass.
    pub max_force_n: f64,
    pub finger_mass_kg: f64,
}

/// How a grip on physics ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    /// Whether the part rose with the palm (within a tenth of the lift).
    pub holds: bool,
    /// How far it rose.
    pub rose_m: f64,
}

/// Squeezes, lifts and holds `grip` on physics.
pub fn lift(grip: &Grip) -> Result<Held, PhysicsError> {
    let mut world = World::new();
    let tcp = grip.world_from_tcp;
    let (table_pose, table) = grip.table;
    world.add(table_pose, table, Motion::Static, Material::new(0.5, 0.0))?;
    let (shape, pose) = grip.solid;
    let part = world.add(&pose, shape, Motion::Dynamic { mass_kg: grip.mass_kg }, Material::new(grip.friction, 0.0))?;
    // The palm behind the pads along the approach (the tool's -z), out of the part's way.
    let mut palm_pose = tcp * Iso3::translation(0.0, 0.0, -0.08);
    let palm =
        world.add(&palm_pose, &Shape::Sphere { radius_m: 0.005 }, Motion::Kinematic, Material::frictionless())?;
    let pad = Shape::Box { half_extents_m: Vec3::new(0.5 * PAD_M, 0.5 * PAD_THICKNESS_M, 0.5 * PAD_M) };
    let (lo, hi) = grip.faces_y_m;
    for (y, inward) in [(hi + PAD_GAP_M + 0.5 * PAD_THICKNESS_M, -1.0), (lo - PAD_GAP_M - 0.5 * PAD_THICKNESS_M, 1.0)] {
        let at = tcp * Iso3::translation(0.0, y, 0.0);
        let finger = Motion::Dynamic { mass_kg: grip.finger_mass_kg };
        let finger = world.add(&at, &pad, finger, Material::new(PAD_FRICTION, 0.0))?;
        // Along the palm's y (the tool's), towards the part: positive travel closes.
        let axis = Vec3::new(0.0, inward, 0.0);
        let travel = [0.0, hi - lo + 2.0 * PAD_GAP_M];
        let slider = world.add_slider(palm, finger, axis, travel, grip.max_force_n)?;
        world.drive(slider, 0.1);
    }
    world.run(SQUEEZE_S)?;
    let from = world.pose(part).translation.vector.z;
    let steps = (LIFT_S / super::physics::STEP_S).round() as usize;
    for _ in 0..steps {
        palm_pose.translation.vector.z += LIFT_M / steps as f64;
        world.set_target(palm, &palm_pose);
        world.step()?;
    }
    world.run(HOLD_S)?;
    let rose_m = world.pose(part).translation.vector.z - from;
    Ok(Held { holds: rose_m > 0.9 * LIFT_M, rose_m })
}
