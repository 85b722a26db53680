//! A pinch tried on physics, as table 4.1 judges a grasp of an unknown object (thesis section
//! 4.8): the object stands on a table, two pads close on it from the pre-touch width with the
//! gripper's force, the palm lifts it 10 cm and holds it 2 s.
//!
//! The outcomes are the thesis's (section 4.8): "S.w.P means the object is successfully
//! picked up [...] while the gripper does not displace the object more than 1 cm or more than
//! 30 degrees during force closure. An outcome is marked as S., when the object is
//! successfully picked up in spite of being displaced or rotates within the gripper. An
//! attempt is marked as failure if the object is not successfully picked up or slips out of
//! the gripper." Picked up: at the end of the hold both pads press on the object and nothing
//! else holds it up (it has left the table). An object that turns between the pads, its centre
//! of mass swinging under the pinch, is picked up: the thesis counts it a success. We read
//! precision strictly: displaced at most 1 cm and turned at most 30 degrees while the fingers
//! closed, and neither slid 1 cm nor turned 30 degrees between them while lifted and held
//! (the thesis names force closure only; "rotates within the gripper" is among what makes an
//! outcome a mere success).
//!
//! The pads are the grasp search's (`synthesis::oracle::Fingers`, given here by their size),
//! bodies of the gripper's finger mass on sliders of its force, with the stage's pad friction
//! and patch torsion; the object is its mesh's convex pieces with its mass and friction. The
//! approach is not simulated: the pads start at the pre-touch pose, and one that stands in the
//! object there fails the trial (the oracle's approach check says where a finger meets it on
//! the way in).

use super::physics::{BodyId, Material, Motion, PhysicsError, STEP_S, Touching, World};
use super::stage::{PAD_FRICTION, patch_torque_nm};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Vec3};

/// How long the pads close, how far and how fast the palm lifts, and how long it holds.
pub const CLOSE_S: f64 = 0.6;
pub const LIFT_M: f64 = 0.10;
pub const LIFT_S: f64 = 1.0;
pub const HOLD_S: f64 = 2.0;
/// Table 4.1's precision: displaced at most this far, turned at most this much, while the
/// fingers close.
pub const PRECISE_M: f64 = 0.01;
pub const PRECISE_RAD: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// How fast each pad closes, m/s.
const CLOSING_M_S: f64 = 0.1;
/// How long the object settles before the pads close.
const SETTLE_S: f64 = 0.2;
/// A pad deeper than this in the object at the pre-touch pose stands in it.
const INSIDE_M: f64 = 1e-3;

/// What is tried: the object and where it stands, the table, the pinch, the gripper.
pub struct Setup<'a> {
    pub object: (&'a Shape, Iso3),
    pub mass_kg: f64,
    pub friction: f64,
    /// The table as a solid: its pose and shape.
    pub table: (Iso3, &'a Shape),
    /// The tool at the grasp: z the approach, y the closing direction, the pads `width_m`
    /// apart across y.
    pub world_from_tool: Iso3,
    pub width_m: f64,
    /// Each pad's size across x and z, and its thickness along y.
    pub pad_m: f64,
    pub pad_thickness_m: f64,
    pub max_force_n: f64,
    pub finger_mass_kg: f64,
}

impl<'a> Setup<'a> {
    /// The pinch at `world_from_tool`, `width_m` apart, of pads `pad` (size, thickness) on
    /// `gripper`, on `object` of the default density and friction (an unknown object's
    /// mass and surface are unknown too: solid ABS) standing on `table`.
    pub fn unknown(
        object: (&'a Shape, Iso3),
        table: (Iso3, &'a Shape),
        world_from_tool: Iso3,
        width_m: f64,
        pad: (f64, f64),
        gripper: &crate::robot::Gripper,
    ) -> Setup<'a> {
        Setup {
            object,
            mass_kg: crate::parts::default_mass_kg(object.0),
            friction: crate::parts::DEFAULT_FRICTION,
            table,
            world_from_tool,
            width_m,
            pad_m: pad.0,
            pad_thickness_m: pad.1,
            max_force_n: gripper.max_force_n,
            finger_mass_kg: gripper.finger_mass_kg,
        }
    }
}

/// How a trial ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    SuccessWithPrecision,
    Success,
    Failure(String),
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::SuccessWithPrecision => write!(f, "success with precision"),
            Outcome::Success => write!(f, "success"),
            Outcome::Failure(why) => write!(f, "failure: {why}"),
        }
    }
}

/// A trial's outcome and what it measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Tried {
    pub outcome: Outcome,
    /// How far the object moved and turned while the fingers closed.
    pub displaced_m: f64,
    pub turned_rad: f64,
    /// How far its centre of mass rose by the end of the hold (less than the palm's 10 cm when
    /// it swung under the pinch).
    pub rose_m: f64,
    /// How far it slid and turned between the pads while lifted and held: the object's point
    /// at the pinch's centre against the palm, and its turn against the palm's.
    pub slid_in_hand_m: f64,
    pub turned_in_hand_rad: f64,
}

/// Closes, lifts and holds the pinch of `setup` on physics.
pub fn try_pinch(setup: &Setup) -> Result<Tried, PhysicsError> {
    let mut world = World::new();
    let (table_pose, table) = setup.table;
    world.add(&table_pose, table, Motion::Static, Material::new(crate::parts::DEFAULT_FRICTION, 0.0))?;
    let (shape, pose) = setup.object;
    let object =
        world.add(&pose, shape, Motion::Dynamic { mass_kg: setup.mass_kg }, Material::new(setup.friction, 0.0))?;
    let tool = setup.world_from_tool;
    let mut palm_pose = tool;
    let palm = world.add_anchor(&palm_pose);
    let pad =
        Shape::Box { half_extents_m: Vec3::new(0.5 * setup.pad_m, 0.5 * setup.pad_thickness_m, 0.5 * setup.pad_m) };
    let mut pads = Vec::new();
    for side in [1.0, -1.0] {
        let at = tool * Iso3::translation(0.0, side * (0.5 * setup.width_m + 0.5 * setup.pad_thickness_m), 0.0);
        let body = world.add(
            &at,
            &pad,
            Motion::Dynamic { mass_kg: setup.finger_mass_kg },
            Material::new(PAD_FRICTION, 0.0),
        )?;
        world.set_robot(body);
        let inward = Vec3::new(0.0, -side, 0.0);
        let slider = world.add_slider(palm, body, inward, [0.0, 0.5 * setup.width_m], setup.max_force_n)?;
        pads.push((body, slider));
    }
    let failed = |why: String| Tried {
        outcome: Outcome::Failure(why),
        displaced_m: 0.0,
        turned_rad: 0.0,
        rose_m: 0.0,
        slid_in_hand_m: 0.0,
        turned_in_hand_rad: 0.0,
    };
    // The object settles on the table first (its convex pieces meet it a hair off its mesh).
    world.run(SETTLE_S)?;
    if world.contacts().any(|t| touches(&t, object, &pads) && t.depth_m > INSIDE_M) {
        return Ok(failed("a finger stands in the object at the pre-touch pose".into()));
    }
    let before = world.pose(object);
    for _ in 0..steps(CLOSE_S) {
        for (_, slider) in &pads {
            world.drive(*slider, CLOSING_M_S);
        }
        twist(&mut world, object, palm, &pads, &tool);
        world.step()?;
    }
    let closed = world.pose(object);
    let com_closed = world.centre_of_mass(object);
    let displaced_m = (closed.translation.vector - before.translation.vector).norm();
    let turned_rad = closed.rotation.angle_to(&before.rotation);
    let both = pads.iter().all(|(pad, _)| world.contacts().any(|t| is_pair(&t, *pad, object)));
    if !both {
        return Ok(failed("the fingers closed without holding it between them".into()));
    }
    let lift_steps = steps(LIFT_S);
    for k in 1..=lift_steps + steps(HOLD_S) {
        palm_pose.translation.vector =
            tool.translation.vector + Vec3::z() * LIFT_M * (k.min(lift_steps) as f64 / lift_steps as f64);
        world.set_target(palm, &palm_pose);
        for (_, slider) in &pads {
            world.drive(*slider, CLOSING_M_S);
        }
        twist(&mut world, object, palm, &pads, &tool);
        world.step()?;
    }
    let end = world.pose(object);
    let rose_m = world.centre_of_mass(object).z - com_closed.z;
    // In the palm's frame, before the lift (the palm stood at the tool) and at the end.
    let (held_from, held_to) = (tool.inverse() * closed, palm_pose.inverse() * end);
    let centre = closed.inverse() * Pt3::from(tool.translation.vector);
    let slid_in_hand_m = (held_to * centre - held_from * centre).norm();
    let turned_in_hand_rad = held_to.rotation.angle_to(&held_from.rotation);
    let pressing = |t: &Touching| t.impulse_n_s > 0.0;
    let pads_holding =
        pads.iter().filter(|(pad, _)| world.contacts().any(|t| is_pair(&t, *pad, object) && pressing(&t))).count();
    let on_something =
        world.contacts().any(|t| (t.a == object || t.b == object) && !touches(&t, object, &pads) && pressing(&t));
    let outcome = if pads_holding < pads.len() {
        Outcome::Failure(format!(
            "it slipped out of the fingers: {} of {} pads held it at the end, its centre rose {:.0} mm of {:.0}",
            pads_holding,
            pads.len(),
            rose_m.max(0.0) * 1e3,
            LIFT_M * 1e3
        ))
    } else if on_something {
        Outcome::Failure(format!(
            "it did not come off the table: its centre rose {:.0} mm of {:.0}",
            rose_m.max(0.0) * 1e3,
            LIFT_M * 1e3
        ))
    } else if displaced_m <= PRECISE_M
        && turned_rad <= PRECISE_RAD
        && slid_in_hand_m <= PRECISE_M
        && turned_in_hand_rad <= PRECISE_RAD
    {
        Outcome::SuccessWithPrecision
    } else {
        Outcome::Success
    };
    Ok(Tried { outcome, displaced_m, turned_rad, rose_m, slid_in_hand_m, turned_in_hand_rad })
}

/// Whether a contact is between bodies `a` and `b`.
fn is_pair(t: &Touching, a: BodyId, b: BodyId) -> bool {
    (t.a == a && t.b == b) || (t.a == b && t.b == a)
}

/// How long an object let go on the table may take to come to rest, and what counts as at
/// rest: over [`REST_CHECK_S`] it moved less than [`REST_MOVE_M`] and turned less than
/// [`REST_TURN_RAD`].
pub const REST_MAX_S: f64 = 5.0;
const REST_CHECK_S: f64 = 0.1;
const REST_MOVE_M: f64 = 1e-4;
const REST_TURN_RAD: f64 = 1e-3;

/// `object` (standing on z = 0 of its frame) as it lies once let go on `table` at
/// `world_from_object` and come to rest on physics (solid ABS, as [`Setup::unknown`] has it):
/// its vertices turned and moved as it fell, and put back on z = 0 with the footprint's centre
/// at the origin. An object stood on a foot it cannot stand on falls over (the project's bunny
/// turns 59 degrees, its game pad 38): the cameras must see it as it lies, and the pads must
/// close on it there, not on it falling. Within [`REST_MAX_S`], else as it lies then. Returns
/// the mesh as it lies and the move from `object`'s frame to its frame: a vertex v of `object`
/// is the lying mesh's `lying_from_object * v`.
pub fn at_rest(
    object: &crate::geom::shape::Mesh,
    world_from_object: &Iso3,
    table: (Iso3, &Shape),
) -> Result<(crate::geom::shape::Mesh, Iso3), PhysicsError> {
    let mut world = World::new();
    world.add(&table.0, table.1, Motion::Static, Material::new(crate::parts::DEFAULT_FRICTION, 0.0))?;
    let shape = Shape::Mesh(object.clone());
    let mass_kg = crate::parts::default_mass_kg(&shape);
    let body = world.add(
        world_from_object,
        &shape,
        Motion::Dynamic { mass_kg },
        Material::new(crate::parts::DEFAULT_FRICTION, 0.0),
    )?;
    let mut before = world.pose(body);
    while world.time_s() < REST_MAX_S {
        world.run(REST_CHECK_S)?;
        let now = world.pose(body);
        let still = (now.translation.vector - before.translation.vector).norm() < REST_MOVE_M
            && now.rotation.angle_to(&before.rotation) < REST_TURN_RAD;
        before = now;
        if still {
            break;
        }
    }
    let moved = world_from_object.inverse() * before;
    let lying: Vec<Pt3> = object.vertices.iter().map(|v| moved * v).collect();
    let (lo, hi) = lying.iter().fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| {
        (lo.inf(&v.coords), hi.sup(&v.coords))
    });
    let origin = Vec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
    let mesh = crate::geom::shape::Mesh {
        vertices: lying.into_iter().map(|v| Pt3::from(v.coords - origin)).collect(),
        triangles: object.triangles.clone(),
    };
    Ok((mesh, Iso3::translation(-origin.x, -origin.y, -origin.z) * moved))
}

fn steps(duration_s: f64) -> usize {
    (duration_s / STEP_S).round() as usize
}

/// Whether a contact is between a pad and the object.
fn touches(t: &Touching, object: BodyId, pads: &[(BodyId, super::physics::Slider)]) -> bool {
    pads.iter().any(|(pad, _)| is_pair(t, *pad, object))
}

/// The pads' patch torsion on the object about the closing axis (`stage::patch_torque_nm`).
fn twist(world: &mut World, object: BodyId, palm: BodyId, pads: &[(BodyId, super::physics::Slider)], tool: &Iso3) {
    let squeeze: f64 = world.contacts().filter(|t| touches(t, object, pads)).map(|t| t.impulse_n_s / STEP_S).sum();
    let axis = tool.rotation * Vec3::y();
    world.resist_turn(object, palm, axis, patch_torque_nm(squeeze));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box of `mass_kg`, 6 cm across, on the table at the origin, pinched at its middle
    /// from above across its 6 cm, the pads 7 cm apart.
    fn box_trial(mass_kg: f64) -> Tried {
        let object = Shape::Box { half_extents_m: Vec3::new(0.03, 0.03, 0.04) };
        pinch_trial(&object, mass_kg, Vec3::new(0.0, 0.0, 0.79), 0.07)
    }

    /// `object` of `mass_kg` (8 cm tall) on the table, its centre at (0, 0, 0.79), pinched
    /// from above at `at`, closing along the world's y from `width_m`.
    fn pinch_trial(object: &Shape, mass_kg: f64, at: Vec3, width_m: f64) -> Tried {
        let table = Shape::Box { half_extents_m: Vec3::new(0.5, 0.5, 0.375) };
        // The tool pointing down (z to the world's -z), closing along the world's y.
        let down = nalgebra::Rotation3::from_basis_unchecked(&[-Vec3::x(), Vec3::y(), -Vec3::z()]);
        let tool = Iso3::from_parts(at.into(), crate::geom::Rot3::from_rotation_matrix(&down));
        let setup = Setup {
            object: (object, Iso3::translation(0.0, 0.0, 0.79)),
            mass_kg,
            friction: 0.5,
            table: (Iso3::translation(0.0, 0.0, 0.375), &table),
            world_from_tool: tool,
            width_m,
            pad_m: 0.016,
            pad_thickness_m: 0.01,
            max_force_n: 20.0,
            finger_mass_kg: 0.06,
        };
        try_pinch(&setup).expect("the trial runs")
    }

    #[test]
    fn a_pinch_lifts_what_friction_holds_and_drops_what_it_does_not() {
        // 2 mu F = 20 N: 0.5 kg (4.9 N) rises with the palm, undisturbed; 3 kg (29 N) slips
        // out. (1 kg, at half of what friction holds, lags 7 mm behind the palm: rapier's
        // friction acts on velocities and lets a steady load creep.)
        let light = box_trial(0.5);
        assert_eq!(light.outcome, Outcome::SuccessWithPrecision, "{light:?}");
        assert!((light.rose_m - LIFT_M).abs() < 0.05 * LIFT_M, "{light:?}");
        assert!(light.slid_in_hand_m < 2e-3 && light.turned_in_hand_rad < 0.02, "{light:?}");
        let heavy = box_trial(3.0);
        assert!(matches!(&heavy.outcome, Outcome::Failure(why) if why.starts_with("it slipped out")), "{heavy:?}");
    }

    /// A box of half extents `h` as a closed, outward mesh standing on z = 0.
    fn box_mesh(h: Vec3) -> crate::geom::shape::Mesh {
        let vertices = (0..8)
            .map(|k| {
                let pick = |bit: usize, e: f64| if k & bit == 0 { -e } else { e };
                Pt3::new(pick(1, h.x), pick(2, h.y), pick(4, h.z) + h.z)
            })
            .collect();
        let triangles = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        crate::geom::shape::Mesh { vertices, triangles }
    }

    #[test]
    fn an_object_stood_where_it_cannot_stand_comes_to_rest_lying() {
        use crate::geom::shape::Mesh;
        let table = (Iso3::translation(0.0, 0.0, 0.375), Shape::Box { half_extents_m: Vec3::new(0.5, 0.5, 0.375) });
        let on_table = Iso3::translation(0.0, 0.0, 0.75);
        // A 2 x 2 x 10 cm stick stood on an edge of its end, leaning 20 degrees, falls onto its
        // side: 2 cm tall as it lies.
        let stick = box_mesh(Vec3::new(0.01, 0.01, 0.05));
        let lean = crate::geom::Rot3::from_axis_angle(&Vec3::x_axis(), 20f64.to_radians());
        let leaning = Mesh { vertices: stick.vertices.iter().map(|v| lean * v).collect(), ..stick.clone() };
        let low = leaning.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
        let leaning =
            Mesh { vertices: leaning.vertices.iter().map(|v| v - Vec3::new(0.0, 0.0, low)).collect(), ..leaning };
        let (lying, turned) = at_rest(&leaning, &on_table, (table.0, &table.1)).expect("it settles");
        assert!(turned.rotation.angle() > 60f64.to_radians(), "it fell over: {turned:?}");
        for (a, b) in lying.vertices.iter().zip(&leaning.vertices) {
            assert!((a - turned * b).norm() < 1e-12);
        }
        let height = lying.vertices.iter().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max);
        assert!((height - 0.02).abs() < 2e-3, "lying on a side, 2 cm tall: {height}");
        let low = lying.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
        assert!(low.abs() < 1e-9, "standing on z = 0: {low}");
        // A 4 cm cube stood square stays as it stands.
        let cube = box_mesh(Vec3::repeat(0.02));
        let (rested, turned) = at_rest(&cube, &on_table, (table.0, &table.1)).expect("it settles");
        assert!(turned.rotation.angle() < 1e-3, "{turned:?}");
        for (a, b) in rested.vertices.iter().zip(&cube.vertices) {
            assert!((a - b).norm() < 1e-3, "{a} against {b}");
        }
    }

    #[test]
    fn a_bar_pinched_near_its_end_swings_between_the_pads_and_is_still_picked_up() {
        // A 16 x 2 x 8 cm bar of 800 g pinched across its 2 cm, 6 cm from its centre: gravity's
        // 0.47 N m about the pinch beats the pads' friction about it (their flat faces'
        // manifolds and the patch torsion, some 0.17 N m at 20 N),
        // so it turns until its centre hangs under the pinch, rising less than the palm; the
        // thesis counts an object that "rotates within the gripper" a success, not a precise one.
        let bar = Shape::Box { half_extents_m: Vec3::new(0.08, 0.01, 0.04) };
        let swung = pinch_trial(&bar, 0.8, Vec3::new(0.06, 0.0, 0.80), 0.03);
        assert_eq!(swung.outcome, Outcome::Success, "{swung:?}");
        assert!(swung.turned_in_hand_rad > PRECISE_RAD, "{swung:?}");
        assert!(swung.rose_m < 0.9 * LIFT_M, "its centre swung down as it rose: {swung:?}");
        // Pinched over its centre, it rises level.
        let level = pinch_trial(&bar, 0.8, Vec3::new(0.0, 0.0, 0.80), 0.03);
        assert_eq!(level.outcome, Outcome::SuccessWithPrecision, "{level:?}");
    }
}
