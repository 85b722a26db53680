//! The simulated robot's world on physics: parts are bodies that fall, settle, are pushed and
//! slide between the fingers that hold them; a finger pushed into the table is a fault naming
//! both, and a finger opened into it stalls there; an insert goes in as far as the part's
//! shapes let it, and a part released off its seat stays a part of its own.

use skillasm::assembly::{Assembly, PartId, StepOp, TreeNode};
use skillasm::backend::sim::SimRobot;
use skillasm::backend::{Fault, Grip, Mate, Robot as _};
use skillasm::exec::arm_start;
use skillasm::geom::{Iso3, Rot3, Vec3};
use skillasm::kinematics::{Budget, IkOptions, Mode, Solver};
use skillasm::planning::Trajectory;
use skillasm::robot::Robot;
use std::path::Path;

/// The radio's case: where the world file puts it (resting on its Bottom, 8 cm tall).
const CASE: PartId = PartId(0);
const CASE_AT: [f64; 3] = [1.0, 0.25, 0.79];

fn radio() -> (Robot, Assembly) {
    let mut checked = skillasm::pipeline::check_file(Path::new("programs/radio.asm"));
    let robot = checked.robot().expect("the robot loads");
    (robot, checked.checked().cloned().expect("radio.asm checks"))
}

/// The tool pointing down, its fingers closing along the world's y, at `at`.
fn down_at(at: [f64; 3]) -> Iso3 {
    let basis = nalgebra::Rotation3::from_basis_unchecked(&[-Vec3::x(), Vec3::y(), -Vec3::z()]);
    Iso3::from_parts(Vec3::new(at[0], at[1], at[2]).into(), Rot3::from_rotation_matrix(&basis))
}

/// Moves the tool to `to` through `waypoints` arm-only IK solutions on the straight line from
/// where it is, in `duration_s`.
fn tool_line(robot: &Robot, sim: &mut SimRobot, to: [f64; 3], waypoints: usize, duration_s: f64) -> Result<(), Fault> {
    let mut solver = Solver::new(&robot.chain);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(7);
    let options = IkOptions { mode: Mode::ArmOnly, budget: Budget::Attempts(60), ..IkOptions::default() };
    let start = sim.configuration();
    let from = robot.chain.tip(&start).translation.vector;
    let mut path = vec![start];
    for k in 1..=waypoints {
        let s = k as f64 / waypoints as f64;
        let p = from + (Vec3::new(to[0], to[1], to[2]) - from) * s;
        let seed = path.last().expect("a start").clone();
        let q = solver.solve(&down_at([p.x, p.y, p.z]), &seed, &options, &[], &mut rng).expect("in reach").q;
        path.push(q);
    }
    let steps = path.len() - 1;
    for pair in path.windows(2) {
        sim.follow(&Trajectory::sampled(pair.to_vec(), duration_s / steps as f64))?;
    }
    Ok(())
}

/// The dry robot with its tool pointing down at `at` (through a pose 20 cm above it), the
/// base placed by whole-body IK.
fn tool_down_at(robot: &Robot, asm: &Assembly, at: [f64; 3]) -> SimRobot {
    let mut sim = SimRobot::dry(robot, asm, &arm_start(robot)).expect("sim");
    let mut solver = Solver::new(&robot.chain);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Attempts(60), ..IkOptions::default() };
    let start = sim.configuration();
    let above = solver.solve(&down_at([at[0], at[1], at[2] + 0.2]), &start, &options, &[], &mut rng).expect("reach").q;
    sim.follow(&Trajectory::sampled(vec![start, above], 10.0)).expect("above the spot");
    tool_line(robot, &mut sim, at, 8, 4.0).expect("down to the spot");
    sim
}

fn case_pose(sim: &SimRobot) -> (Iso3, bool) {
    let truth = sim.truth().expect("truth");
    let (_, pose, held) = truth.parts[CASE.0 as usize];
    (pose, held)
}

fn tilt_deg(pose: &Iso3) -> f64 {
    (pose.rotation * Vec3::z()).angle(&Vec3::z()).to_degrees()
}

#[test]
fn fingers_lowered_into_the_table_stop_there_with_a_collision_naming_the_finger() {
    let (robot, asm) = radio();
    // A free spot of the table (its top at z = 0.75), the tool 10 cm over it.
    let mut sim = tool_down_at(&robot, &asm, [0.75, 0.0, 0.85]);
    // Down to 1 cm below the top in 4 s: the fingertips, 8 mm past the tool, meet it first.
    // The fingers are bodies on physics: the table holds them up, and once the arm pushes them
    // into it with more than the 50 N a collision counts from, it stops at the end of that
    // control cycle (20 ms, about 1 mm of travel here).
    let fault = tool_line(&robot, &mut sim, [0.75, 0.0, 0.74], 10, 4.0).expect_err("the table is in the way");
    let Fault::Collision { link, into, depth_mm, force_n, t_s } = fault else { panic!("{fault:?}") };
    assert!(link.starts_with("finger_"), "{link}");
    assert_eq!(into, "the table");
    assert!(force_n > 50.0 && depth_mm < 1.0, "{depth_mm} mm, {force_n} N");
    assert_eq!(sim.now_s(), t_s, "the clock stops with the arm");
    // The arm stopped within a cycle of the fingertips meeting the table.
    let fingertip_z = robot.chain.tip(&sim.configuration()).translation.z - 0.008;
    let stopped_mm = (0.75 - fingertip_z) * 1e3;
    assert!(stopped_mm > -0.5 && stopped_mm < 2.0, "the fingertips' place stopped {stopped_mm} mm deep");
    // Backing out of the table is no collision.
    tool_line(&robot, &mut sim, [0.75, 0.0, 0.85], 4, 2.0).expect("back out");
}

#[test]
fn a_part_pressed_into_the_table_slides_in_the_fingers_and_let_go_in_the_air_falls_back_upright() {
    let (robot, asm) = radio();
    // The tool 1 cm above the case's centre, the fingers across its 7 cm.
    let grasp = [CASE_AT[0], CASE_AT[1], CASE_AT[2] + 0.01];
    let mut sim = tool_down_at(&robot, &asm, grasp);
    let closed = sim.grip(Grip::Close).expect("closes");
    assert!((closed.width_m - 0.07).abs() < 1e-3, "{closed:?}");
    // Pressed 2.4 cm into the table, the case slides up between the fingers (their squeeze's
    // friction, 2 mu F = 20 N, is what holds it): no fault, and it stands on the table.
    tool_line(&robot, &mut sim, [grasp[0], grasp[1], grasp[2] - 0.024], 8, 4.0).expect("it slides");
    let (pressed, held) = case_pose(&sim);
    assert!(held && (pressed.translation.z - CASE_AT[2]).abs() < 1e-3, "{pressed:?}");
    let tool_z = robot.chain.tip(&sim.configuration()).translation.z;
    assert!((pressed.translation.z - tool_z - 0.014).abs() < 2e-3, "slid 2.4 cm: the tool at {tool_z}");
    // Lifted 6 cm and let go, it falls onto the table and stands upright where it fell.
    let here = robot.chain.tip(&sim.configuration()).translation.vector;
    tool_line(&robot, &mut sim, [here.x, here.y, here.z + 0.06], 6, 3.0).expect("up");
    let (up, _) = case_pose(&sim);
    assert!(up.translation.z > CASE_AT[2] + 0.05, "{up:?}");
    sim.grip(Grip::Open).expect("opens");
    let (landed, held) = case_pose(&sim);
    assert!(!held, "the case is let go");
    assert!((landed.translation.z - CASE_AT[2]).abs() < 5e-4, "it rests on the table: {landed:?}");
    assert!(tilt_deg(&landed) < 0.5, "upright: {} deg", tilt_deg(&landed));
    // The pads let go of it as they open, not both at the same instant: it lands near below
    // where it hung (1.2 cm aside today), not on the spot.
    let drift = (landed.translation.vector - up.translation.vector).xy().norm();
    assert!(drift < 0.02, "it fell near straight down: {drift} m aside");
}

#[test]
fn a_finger_pushes_a_part_that_stands_in_its_way_and_the_camera_sees_it_where_it_went() {
    let (robot, asm) = radio();
    // The open fingers' inner faces stand 10 cm apart along y, each 1.5 cm thick: with the
    // tool 10.5 cm on the case's +y side at its mid-height, the -y finger is 5 mm off the
    // case's +y face (3.5 cm from its centre).
    let mut sim = tool_down_at(&robot, &asm, [CASE_AT[0], CASE_AT[1] + 0.105, CASE_AT[2]]);
    let (before, _) = case_pose(&sim);
    assert!((before.translation.y - CASE_AT[1]).abs() < 1e-3, "{before:?}");
    // 2.5 cm toward -y in 5 s: the finger meets the case after 5 mm and pushes it 2 cm, a
    // 120 g part sliding on the table (0.6 N) far under the force a collision counts from.
    tool_line(&robot, &mut sim, [CASE_AT[0], CASE_AT[1] + 0.08, CASE_AT[2]], 10, 5.0).expect("a push is no fault");
    let (after, held) = case_pose(&sim);
    let moved = after.translation.vector - before.translation.vector;
    assert!(!held && (moved.y + 0.02).abs() < 3e-3 && moved.x.abs() < 3e-3, "moved {moved:?}");
    assert!((after.translation.z - CASE_AT[2]).abs() < 5e-4 && tilt_deg(&after) < 1.0, "{after:?}");
    // The head camera sees it where it now stands (the dry robot's detections are exact).
    let world_from_camera = {
        let mut values = robot.zero_values();
        robot.set_chain_config(&mut values, &sim.configuration());
        robot.link_poses(&values)[robot.cameras[0].link.0 as usize]
    };
    let seen = world_from_camera * sim.detect(CASE, 0).expect("in view");
    assert!((seen.translation.vector - after.translation.vector).norm() < 1e-9, "{seen:?}");
}

#[test]
fn fingers_opened_into_the_table_stall_there_and_the_command_s_time_still_passes() {
    let (robot, asm) = radio();
    // The tool tilted 30 degrees about x over a free spot, its closed fingers about 2 cm above
    // the table: opening, the lower finger travels 5 cm along the tilted closing axis, 2.5 cm
    // of it downwards, into the table.
    let mut sim = SimRobot::dry(&robot, &asm, &arm_start(&robot)).expect("sim");
    let tilt = Rot3::from_axis_angle(&Vec3::x_axis(), 30f64.to_radians());
    let tool = |z: f64| {
        let down = down_at([0.75, 0.0, z]);
        Iso3::from_parts(down.translation, tilt * down.rotation)
    };
    let mut solver = Solver::new(&robot.chain);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Attempts(60), ..IkOptions::default() };
    let start = sim.configuration();
    let q = solver.solve(&tool(0.85), &start, &options, &[], &mut rng).expect("reach").q;
    sim.follow(&Trajectory::sampled(vec![start, q.clone()], 10.0)).expect("over the spot");
    sim.grip(Grip::Close).expect("closes on nothing");
    let arm_only = IkOptions { mode: Mode::ArmOnly, ..options };
    let low = solver.solve(&tool(0.778), &q, &arm_only, &[], &mut rng).expect("reach").q;
    sim.follow(&Trajectory::sampled(vec![q, low], 2.0)).expect("down, the fingers clear of the table");
    let before = sim.now_s();
    // The lower finger stalls on the table with the gripper's force (20 N, under the 50 N of a
    // collision), and the other stops with it: the width stops short of the open 10 cm, and
    // the command's 0.8 s pass.
    let felt = sim.grip(Grip::Open).expect("a stalled opening is no fault");
    assert!(felt.width_m < 0.09, "{felt:?}");
    assert!((sim.now_s() - before - 0.8).abs() < 1e-9, "{before} -> {}", sim.now_s());
}

/// The radio's front panel, lying on its Back with its spindles up, and its left knob.
const FRONT: PartId = PartId(2);
const KNOB_L: PartId = PartId(3);
/// Where the tool holds the left knob: 4 mm above its centre (its grasps' height).
const KNOB_GRASP: [f64; 3] = [1.05, -0.25, 0.764];

/// The radio with its front panel moved beside the left knob (lying on its Back, square to
/// the table, its left spindle 12 cm from the knob), both within the arm's reach from one
/// base pose.
fn radio_with_the_panel_by_the_knob() -> (Robot, Assembly) {
    let (robot, mut asm) = radio();
    let world = asm.world.as_mut().expect("a world");
    let front = world.parts.iter_mut().find(|p| p.name == "front").expect("the panel");
    front.pose.xy_m = [0.95, -0.25];
    front.pose.yaw_rad = 0.0;
    (robot, asm)
}

/// The mate of the radio's step 4 (`knob_l.shaft into front.hole_l`), as the skills hand it
/// to the robot.
fn knob_mate(asm: &Assembly) -> Mate {
    let StepOp::Insert { base, base_feature, result, .. } = &asm.steps[3].op else { panic!("step 4 inserts") };
    let TreeNode::Subproduct { mate, .. } = &asm.tree[result.0] else { panic!("a subproduct") };
    let (axis, _) = asm.feature_in(base.node, base_feature).expect("the hole");
    Mate { held: KNOB_L, base: FRONT, base_from_held: mate.base_from_inserted, axis_in_base: axis }
}

/// The dry robot holding the left knob 3 cm above where its insert ends, moved `off_m` across
/// (the world's x and y); returns it and the insert's motion, straight down those 3 cm in 3 s.
fn knob_over_its_spindle(robot: &Robot, asm: &Assembly, mate: &Mate, off_m: [f64; 2]) -> (SimRobot, Trajectory) {
    let mut sim = tool_down_at(robot, asm, KNOB_GRASP);
    sim.grip(Grip::Close).expect("closes on the knob");
    let up = [KNOB_GRASP[0], KNOB_GRASP[1], KNOB_GRASP[2] + 0.1];
    tool_line(robot, &mut sim, up, 5, 2.0).expect("up");
    let truth = sim.truth().expect("truth");
    let world_from = |p: PartId| truth.parts[p.0 as usize].1;
    assert!(truth.parts[KNOB_L.0 as usize].2, "the knob is held");
    // The tool where it stands with the knob at its mate (the knob sits in the fingers as it
    // does, a little off the grasp).
    let tool_from_knob = robot.chain.tip(&sim.configuration()).inverse() * world_from(KNOB_L);
    let end = (world_from(FRONT) * mate.base_from_held * tool_from_knob.inverse()).translation.vector;
    let end = [end.x + off_m[0], end.y + off_m[1], end.z];
    tool_line(robot, &mut sim, [end[0], end[1], end[2] + 0.03], 6, 3.0).expect("over the spindle");
    let mut solver = Solver::new(&robot.chain);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(5);
    let arm_only = IkOptions { mode: Mode::ArmOnly, budget: Budget::Attempts(60), ..IkOptions::default() };
    let mut path = vec![sim.configuration()];
    for k in 1..=6 {
        let z = end[2] + 0.03 * (1.0 - k as f64 / 6.0);
        let seed = path.last().expect("a start").clone();
        path.push(solver.solve(&down_at([end[0], end[1], z]), &seed, &arm_only, &[], &mut rng).expect("reach").q);
    }
    (sim, Trajectory::sampled(path, 0.5))
}

/// How far the knob stands from its mate on the panel: along the spindle, across it (m), and
/// whether the two are one body.
fn knob_off_its_mate(sim: &SimRobot, mate: &Mate) -> (f64, f64, bool) {
    let truth = sim.truth().expect("truth");
    let world_from = |p: PartId| truth.parts[p.0 as usize].1;
    let error = (world_from(FRONT) * mate.base_from_held).inverse() * world_from(KNOB_L);
    let e = error.translation.vector;
    let joined = truth.bodies.iter().any(|b| b.contains(&KNOB_L) && b.contains(&FRONT));
    (e.z, e.xy().norm(), joined)
}

#[test]
fn a_knob_arriving_2_mm_off_its_spindle_is_led_on_by_the_lead_in_and_seats() {
    let (robot, asm) = radio_with_the_panel_by_the_knob();
    let mate = knob_mate(&asm);
    // 2 mm off: the spindle (6 mm across) meets the knob's 3 mm lead-in, not its 8 mm bore.
    let (mut sim, insert) = knob_over_its_spindle(&robot, &asm, &mate, [0.002, 0.0]);
    sim.insert(&insert, &mate).expect("the lead-in pushes the hand over and the knob goes on");
    // The compliant hand gave way: it ends within the bore's 1 mm clearance of the spindle.
    let (along, across, joined) = knob_off_its_mate(&sim, &mate);
    assert!(!joined && along.abs() < 1e-3 && across < 1.2e-3, "{along} {across} {joined}");
    // Released, the knob rests on the panel around its spindle and joins it where it stands.
    sim.grip(Grip::Open).expect("opens");
    let (along, across, joined) = knob_off_its_mate(&sim, &mate);
    assert!(joined && along.abs() < 0.3e-3 && across < 1.2e-3, "{along} {across} {joined}");
    assert!(sim.truth().expect("truth").unseated.is_empty());
}

#[test]
fn a_knob_arriving_6_mm_off_its_spindle_jams_on_it_and_the_arm_backs_out() {
    let (robot, asm) = radio_with_the_panel_by_the_knob();
    let mate = knob_mate(&asm);
    // 6 mm off: the knob's rim (7 mm from its axis at the mouth) lands on the spindle's top.
    let (mut sim, insert) = knob_over_its_spindle(&robot, &asm, &mate, [0.006, 0.0]);
    let start = robot.chain.tip(&sim.configuration()).translation.vector;
    let fault = sim.insert(&insert, &mate).expect_err("the spindle is in the way");
    let Fault::Jammed { short_mm, force_n } = fault else { panic!("{fault:?}") };
    // The spindle stands 7 mm proud: it stopped some 7 mm short, pushed back with about the
    // insert's 8 N.
    assert!((short_mm - 7.0).abs() < 1.5 && (force_n - 8.0).abs() < 3.0, "{short_mm} mm short, {force_n} N");
    let back = robot.chain.tip(&sim.configuration()).translation.vector;
    assert!((back - start).norm() < 1e-3, "the arm is back where the insert began: {back:?} {start:?}");
    let truth = sim.truth().expect("truth");
    assert!(truth.parts[KNOB_L.0 as usize].2, "still held");
    assert_eq!(truth.bodies.len(), asm.parts.len(), "nothing joined");
}

#[test]
fn a_part_released_off_its_mate_stays_a_part_of_its_own_and_the_truth_says_why() {
    let (robot, asm) = radio_with_the_panel_by_the_knob();
    // The mate as the skills would hand it for a panel whose hole stood 3 mm off its spindle:
    // the knob goes onto the spindle, where the shapes put it, 3 mm from that mate.
    let true_mate = knob_mate(&asm);
    let shifted = Mate { base_from_held: Iso3::translation(0.003, 0.0, 0.0) * true_mate.base_from_held, ..true_mate };
    let (mut sim, insert) = knob_over_its_spindle(&robot, &asm, &true_mate, [0.0, 0.0]);
    sim.insert(&insert, &shifted).expect("it goes on its spindle");
    sim.grip(Grip::Open).expect("opens");
    let (_, across, joined) = knob_off_its_mate(&sim, &true_mate);
    assert!(!joined && across < 1.2e-3, "on its spindle, apart from the panel: {across} {joined}");
    let unseated = sim.truth().expect("truth").unseated;
    assert_eq!(unseated.len(), 1, "{unseated:?}");
    assert!(unseated[0].starts_with("`knob_l` did not seat in `front`: "), "{}", unseated[0]);
    assert!(unseated[0].contains(" mm across it off its mate"), "{}", unseated[0]);
}
