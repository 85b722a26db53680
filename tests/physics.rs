//! The simulator's physics (`backend::physics`, rapier) against closed forms: a box on an
//! incline stays where tan(angle) < mu and slides with a = g (sin - mu cos) where not; two
//! pads squeezing with force F hold a mass m when 2 mu F > m g and let it slip when not; a
//! light roll pushed above r / mu from its foot tips over, below it slides; a roll let go
//! inside its critical angle rights itself, past it falls. And the same bodies give the same
//! motion, bit for bit.

use skillasm::backend::physics::{GRAVITY_M_S2, Material, Motion, PhysicsError, World};
use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Rot3, Vec3};

fn cuboid(x: f64, y: f64, z: f64) -> Shape {
    Shape::Box { half_extents_m: Vec3::new(0.5 * x, 0.5 * y, 0.5 * z) }
}

/// A 10 cm, 1 kg box on a plank tilted `angle_deg` about y (down towards +x), both of
/// friction `mu`, after `seconds`: how far it has moved down the slope after the first 0.1 s
/// (its contacts settling) and the world's final pose of it.
fn down_the_slope(angle_deg: f64, mu: f64, seconds: f64) -> (f64, Iso3) {
    let mut world = World::new();
    let tilt = Rot3::from_axis_angle(&Vec3::y_axis(), angle_deg.to_radians());
    let plank = Iso3::from_parts(Vec3::new(0.0, 0.0, 1.0).into(), tilt);
    world.add(&plank, &cuboid(4.0, 1.0, 0.1), Motion::Static, Material::new(mu, 0.0)).expect("plank");
    // Resting on the plank's top face, 5 cm (half the box) above it along its normal.
    let on_top = plank * Iso3::translation(0.0, 0.0, 0.05 + 0.05);
    let boxed = world.add(&on_top, &cuboid(0.1, 0.1, 0.1), Motion::Dynamic { mass_kg: 1.0 }, Material::new(mu, 0.0));
    let boxed = boxed.expect("box");
    world.run(0.1).expect("settles");
    let slope = tilt * Vec3::x();
    let from = world.pose(boxed).translation.vector;
    world.run(seconds).expect("runs");
    let pose = world.pose(boxed);
    ((pose.translation.vector - from).dot(&slope), pose)
}

#[test]
fn a_box_stays_on_a_20_degree_incline_and_slides_down_a_30_degree_one_at_mu_one_half() {
    // tan 20 deg = 0.36 < 0.5: static friction holds it.
    let (moved, _) = down_the_slope(20.0, 0.5, 1.0);
    assert!(moved.abs() < 2e-3, "moved {moved} m on 20 degrees");
    // tan 30 deg = 0.58 > 0.5: it slides, from rest, s = a t^2 / 2 with a = g (sin - mu cos).
    let (moved, _) = down_the_slope(30.0, 0.5, 1.0);
    let a = GRAVITY_M_S2 * (30f64.to_radians().sin() - 0.5 * 30f64.to_radians().cos());
    // The first 0.1 s already moved it: s(1.1) - s(0.1).
    let expected = 0.5 * a * (1.1f64.powi(2) - 0.1f64.powi(2));
    assert!((moved - expected).abs() < 0.1 * expected, "slid {moved} m on 30 degrees, closed form {expected} m");
}

#[test]
fn the_same_bodies_give_the_same_motion_bit_for_bit() {
    let (a, pose_a) = down_the_slope(30.0, 0.5, 0.5);
    let (b, pose_b) = down_the_slope(30.0, 0.5, 0.5);
    assert_eq!(a.to_bits(), b.to_bits());
    assert_eq!(pose_a, pose_b);
}

/// A palm with two 60 g fingers on sliders squeezing at `force_n` a 4 cm cube of `mass_kg`
/// standing on a table, both of friction `mu`; the palm then lifts 10 cm in 1 s and holds 1 s.
/// How high the cube ends above where it stood.
fn lifted(mass_kg: f64, force_n: f64, mu: f64) -> f64 {
    let mut world = World::new();
    let top = 0.75;
    let table = Iso3::translation(0.0, 0.0, 0.5 * top);
    world.add(&table, &cuboid(1.0, 1.0, top), Motion::Static, Material::new(mu, 0.0)).expect("table");
    let centre = top + 0.02;
    let cube = world.add(
        &Iso3::translation(0.0, 0.0, centre),
        &cuboid(0.04, 0.04, 0.04),
        Motion::Dynamic { mass_kg },
        Material::new(mu, 0.0),
    );
    let cube = cube.expect("cube");
    // The palm 6 cm above the cube's centre, the fingers hanging from it 1 cm clear of the cube.
    let mut palm_pose = Iso3::translation(0.0, 0.0, centre + 0.06);
    let palm = world.add(&palm_pose, &cuboid(0.04, 0.14, 0.02), Motion::Kinematic, Material::new(mu, 0.0));
    let palm = palm.expect("palm");
    let mut sliders = Vec::new();
    for side in [-1.0, 1.0] {
        let at = Iso3::translation(0.0, side * 0.035, centre);
        let finger =
            world.add(&at, &cuboid(0.03, 0.01, 0.03), Motion::Dynamic { mass_kg: 0.06 }, Material::new(mu, 0.0));
        let finger = finger.expect("finger");
        // Positive travel closes: towards the cube.
        let slider = world.add_slider(palm, finger, Vec3::new(0.0, -side, 0.0), [0.0, 0.03], force_n).expect("slider");
        sliders.push(slider);
    }
    world.run(0.1).expect("settles");
    for &slider in &sliders {
        world.drive(slider, 0.05);
    }
    world.run(0.5).expect("squeezes");
    let steps = 500;
    for _ in 0..steps {
        palm_pose.translation.vector.z += 0.1 / steps as f64;
        world.set_target(palm, &palm_pose);
        world.step().expect("lifts");
    }
    world.run(1.0).expect("holds");
    world.pose(cube).translation.vector.z - centre
}

#[test]
fn two_pads_hold_what_twice_mu_times_their_force_carries_and_drop_the_rest() {
    // 2 mu F = 20 N against m g: 9.8 N for 1 kg (held), 29.4 N for 3 kg (slips).
    let held = lifted(1.0, 20.0, 0.5);
    assert!(held > 0.09, "1 kg at 20 N rose {held} m");
    let dropped = lifted(3.0, 20.0, 0.5);
    assert!(dropped < 0.02, "3 kg at 20 N rose {dropped} m");
    // 0.5 kg (4.9 N): 2 mu F = 4 N lets it go, 10 N holds it.
    let dropped = lifted(0.5, 4.0, 0.5);
    assert!(dropped < 0.02, "0.5 kg at 4 N rose {dropped} m");
    let held = lifted(0.5, 10.0, 0.5);
    assert!(held > 0.09, "0.5 kg at 10 N rose {held} m");
}

/// A 10 g roll of radius 2 cm and height 12 cm standing on a table of friction 0.5, pushed
/// along x at 5 cm/s for 1.5 s by a frictionless pusher at `height_m` above its foot. How far
/// its axis ends from the vertical (radians) and how far its foot moved.
fn pushed_roll(height_m: f64) -> (f64, f64) {
    let mut world = World::new();
    let top = 0.75;
    world
        .add(&Iso3::translation(0.0, 0.0, 0.5 * top), &cuboid(1.0, 1.0, top), Motion::Static, Material::new(0.5, 0.0))
        .expect("table");
    let standing = Iso3::translation(0.0, 0.0, top + 0.06);
    let roll = Shape::Cylinder { radius_m: 0.02, half_height_m: 0.06 };
    let roll = world.add(&standing, &roll, Motion::Dynamic { mass_kg: 0.01 }, Material::new(0.5, 0.0)).expect("roll");
    let mut pusher_pose = Iso3::translation(-0.02 - 0.006, 0.0, top + height_m);
    let pusher = world.add(&pusher_pose, &cuboid(0.01, 0.01, 0.01), Motion::Kinematic, Material::frictionless());
    let pusher = pusher.expect("pusher");
    world.run(0.1).expect("settles");
    let steps = (1.5 / skillasm::backend::physics::STEP_S) as usize;
    for _ in 0..steps {
        pusher_pose.translation.vector.x += 0.05 * skillasm::backend::physics::STEP_S;
        world.set_target(pusher, &pusher_pose);
        world.step().expect("pushes");
    }
    world.run(0.5).expect("comes to rest");
    let pose = world.pose(roll);
    let tilt = (pose.rotation * Vec3::z()).angle(&Vec3::z());
    let foot = pose * skillasm::geom::Pt3::new(0.0, 0.0, -0.06);
    (tilt, foot.x)
}

#[test]
fn a_roll_pushed_above_r_over_mu_tips_and_below_it_slides() {
    // r / mu = 4 cm.
    let (tilt, _) = pushed_roll(0.06);
    assert!(tilt > 1.0, "pushed at 6 cm the roll tilted {tilt} rad");
    let (tilt, foot) = pushed_roll(0.02);
    assert!(tilt < 0.1, "pushed at 2 cm the roll tilted {tilt} rad");
    assert!(foot > 0.03, "pushed at 2 cm the roll's foot moved {foot} m");
}

/// A roll of radius `radius_m`, 12 cm tall and of `mass_kg`, on a table of friction 0.5, let
/// go at rest tilted `tilt_deg` about the edge of its foot. How far its axis stands from the
/// vertical (degrees) after 1 s and after 2 s.
fn let_go_tilted(radius_m: f64, mass_kg: f64, tilt_deg: f64) -> (f64, f64) {
    let mut world = World::new();
    let top = 0.75;
    world
        .add(&Iso3::translation(0.0, 0.0, 0.5 * top), &cuboid(1.0, 1.0, top), Motion::Static, Material::new(0.5, 0.0))
        .expect("table");
    // Turned about the foot's edge at x = r, the centre swung over towards it.
    let edge = Vec3::new(radius_m, 0.0, top);
    let turn = Rot3::from_axis_angle(&Vec3::y_axis(), tilt_deg.to_radians());
    let centre = edge + turn * Vec3::new(-radius_m, 0.0, 0.06);
    let roll = Shape::Cylinder { radius_m, half_height_m: 0.06 };
    let at = Iso3::from_parts(centre.into(), turn);
    let roll = world.add(&at, &roll, Motion::Dynamic { mass_kg }, Material::new(0.5, 0.0)).expect("roll");
    let tilt = |world: &World| (world.pose(roll).rotation * Vec3::z()).angle(&Vec3::z()).to_degrees();
    world.run(1.0).expect("runs");
    let after_1 = tilt(&world);
    world.run(1.0).expect("runs");
    (after_1, tilt(&world))
}

/// A rigid roll let go at rest with its centre of mass over its foot rights itself; one let
/// go past its critical angle atan(2 r / H) falls (9.5 degrees for the roll 2 cm across, 18.4
/// for the one 4 cm across). These are fig. 5.15's rolls, 5 and 11 g: their contacts' stiffness
/// scales with their mass, and contacts damped far above critical let such a roll creep over
/// from 2 degrees, which a rigid roll never does.
#[test]
fn a_roll_let_go_inside_its_critical_angle_rights_itself_and_one_past_it_falls() {
    for (radius_m, mass_kg) in [(0.01, 0.005), (0.02, 0.011)] {
        for tilt_deg in [0.0, 1.0, 2.0] {
            let (after_1, after_2) = let_go_tilted(radius_m, mass_kg, tilt_deg);
            assert!(
                after_1 < 0.1 && after_2 < 0.1,
                "a roll {radius_m} m in radius let go at {tilt_deg} degrees stands {after_1}, then {after_2} degrees off"
            );
        }
    }
    let (_, fallen) = let_go_tilted(0.01, 0.005, 12.0);
    assert!(fallen > 80.0, "the roll 2 cm across let go at 12 degrees stands {fallen} degrees off");
}

#[test]
fn bodies_without_a_mass_or_with_a_bad_material_are_refused() {
    let mut world = World::new();
    let unit = cuboid(0.1, 0.1, 0.1);
    let at = Iso3::identity();
    for mass_kg in [0.0, -1.0, f64::NAN] {
        let added = world.add(&at, &unit, Motion::Dynamic { mass_kg }, Material::new(0.5, 0.0));
        assert!(matches!(added, Err(PhysicsError::BadMass(_))), "{mass_kg}: {added:?}");
    }
    for (friction, restitution) in [(-0.1, 0.0), (f64::NAN, 0.0), (0.5, 1.5)] {
        let added = world.add(&at, &unit, Motion::Static, Material::new(friction, restitution));
        assert!(matches!(added, Err(PhysicsError::BadMaterial { .. })), "{friction} {restitution}: {added:?}");
    }
}

#[test]
fn a_body_driven_faster_than_anything_real_stops_the_simulation() {
    let mut world = World::new();
    let at = Iso3::identity();
    let body = world.add(&at, &cuboid(0.1, 0.1, 0.1), Motion::Kinematic, Material::new(0.5, 0.0)).expect("body");
    // 1 m in one 2 ms step: 500 m/s.
    world.set_target(body, &Iso3::translation(1.0, 0.0, 0.0));
    let stepped = world.step();
    assert!(matches!(&stepped, Err(PhysicsError::Exploded { why, .. }) if why.contains("m/s")), "{stepped:?}");
}
