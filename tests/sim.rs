//! The simulated robot's fingers against light rolls (`object NAME : cylinder`, bodies on
//! physics): squeezing in control cycles, what the pads read, and the pushes that knock a roll
//! over; and the base running into the table, which the simulator records.

use skillasm::assembly::Assembly;
use skillasm::backend::sim::{Noise, SimOptions, SimRobot};
use skillasm::backend::{Fault, Grip, Robot as _, Tactile};
use skillasm::exec::arm_start;
use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Rot3, Vec3};
use skillasm::kinematics::{Budget, IkOptions, Mode, Solver};
use skillasm::planning::Trajectory;
use skillasm::robot::Robot;
use std::path::Path;

const ROLL_AT: [f64; 2] = [0.85, 0.1];
const ROLL_HEIGHT_M: f64 = 0.12;
const GRASP_HEIGHT_M: f64 = 0.09;

/// The roll program with its roll `diameter_m` wide.
fn roll_program(diameter_m: f64) -> (Robot, Assembly) {
    let mut checked = skillasm::pipeline::check_file(Path::new("programs/roll.asm"));
    let robot = checked.robot().expect("the robot loads");
    let mut asm = checked.checked().cloned().expect("roll.asm checks");
    let world = asm.world.as_mut().expect("a world");
    let roll = world.objects.first_mut().expect("the roll");
    roll.shape = Shape::Cylinder { radius_m: 0.5 * diameter_m, half_height_m: 0.5 * ROLL_HEIGHT_M };
    roll.pose.xy_m = ROLL_AT;
    (robot, asm)
}

/// The dry robot with its tool at the side pinch of the roll, `off_m` off the roll's axis
/// along the closing direction (the tool's y, which is the world's -y here): the tool
/// approaches along +x, its x up, the fingers wide open.
fn at_the_roll(robot: &Robot, asm: &Assembly, off_m: f64) -> SimRobot {
    let top = asm.world.as_ref().expect("a world").table.top_z_m();
    let basis = nalgebra::Rotation3::from_basis_unchecked(&[Vec3::z(), -Vec3::y(), Vec3::x()]);
    let rotation = Rot3::from_rotation_matrix(&basis);
    let tool = |back_m: f64| {
        Iso3::from_parts(Vec3::new(ROLL_AT[0] - back_m, ROLL_AT[1] - off_m, top + GRASP_HEIGHT_M).into(), rotation)
    };
    let mut solver = Solver::new(&robot.chain);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Attempts(60), ..IkOptions::default() };
    let mut sim = SimRobot::dry(robot, asm, &arm_start(robot)).expect("sim");
    let start = sim.configuration();
    let grasp = solver.solve(&tool(0.0), &start, &options, &[], &mut rng).expect("the pinch is in reach").q;
    let arm_only = IkOptions { mode: Mode::ArmOnly, ..options };
    let pre = solver.solve(&tool(0.1), &grasp, &arm_only, &[], &mut rng).expect("the pre-grasp is in reach").q;
    sim.follow(&Trajectory::sampled(vec![start, pre.clone()], 10.0)).expect("to the pre-grasp");
    sim.follow(&Trajectory::sampled(vec![pre, grasp], 2.0)).expect("in to the roll");
    sim
}

/// Closes the fingers at 5 cm/s in 10 ms cycles, the arm still, until they stop moving;
/// every cycle's reading.
fn close(sim: &mut SimRobot) -> Vec<Tactile> {
    close_watching(sim).0
}

/// [`close`], and the most the roll leaned from upright (radians) at the end of a cycle.
fn close_watching(sim: &mut SimRobot) -> (Vec<Tactile>, f64) {
    let q = sim.configuration();
    let still = Trajectory::sampled(vec![q.clone(), q], 0.01);
    let mut felt: Vec<Tactile> = Vec::new();
    let mut leaned = 0.0f64;
    for _ in 0..400 {
        let t = sim.squeeze(&still, -0.05).expect("a squeeze cycle");
        leaned = leaned.max(roll_state(sim).0);
        let stalled =
            felt.len() > 5 && felt[felt.len() - 5..].iter().all(|last| (last.width_m - t.width_m).abs() < 1e-5);
        felt.push(t);
        if stalled {
            break;
        }
    }
    (felt, leaned)
}

/// The roll's tilt from upright, its axis' distance from where it stood across the closing
/// direction (the world's y), and whether it is held.
fn roll_state(sim: &SimRobot) -> (f64, f64, bool) {
    let truth = sim.truth().expect("truth");
    let (_, pose, held) = truth.objects[0];
    let tilt = (pose.rotation * Vec3::z()).angle(&Vec3::z());
    (tilt, (pose.translation.y - (ROLL_AT[1])).abs(), held)
}

/// What a pad reads stalled on something while closing at `width_m_s`, kPa: a finger's motor
/// pushes with its speed error times its gain and mass (`physics::MOTOR_GAIN`), at most the
/// gripper's force, over a 2 cm pad.
fn squeeze_kpa(robot: &Robot, width_m_s: f64) -> f64 {
    let gripper = robot.gripper.as_ref().expect("a gripper");
    let motor_n = gripper.finger_mass_kg * skillasm::backend::physics::MOTOR_GAIN * 0.5 * width_m_s.abs();
    motor_n.min(gripper.max_force_n) / skillasm::backend::stage::PAD_AREA_M2 * 1e-3
}

#[test]
fn a_centred_roll_is_squeezed_held_and_let_go() {
    let (robot, asm) = roll_program(0.04);
    let mut sim = at_the_roll(&robot, &asm, 0.0);
    let felt = close(&mut sim);
    let last = felt.last().expect("cycles");
    // The fingers stop on the 40 mm roll (the contacts sink a fraction of a millimetre) and
    // squeeze it with what their motors give at 2.5 cm/s each: 15 N over a 2 cm pad. The
    // solver's contact impulses read up to 10% over the force they hold (a resting 1 kg box
    // reads 10.6 N).
    assert!((last.width_m - 0.04).abs() < 1e-3, "stalled at {:.2} mm", last.width_m * 1e3);
    let full = squeeze_kpa(&robot, -0.05);
    for p in last.pressure_kpa {
        assert!(p > 0.95 * full && p < 1.1 * full, "{last:?} against {full:.1} kPa");
    }
    // Until both pads touch they read nothing.
    let touched = felt.iter().position(|t| t.pressure_kpa.iter().all(|p| *p >= 1.0)).expect("both pressed");
    assert!(felt[..touched].iter().all(|t| t.pressure_kpa.iter().all(|p| *p < 1.0)));
    let (tilt, off, held) = roll_state(&sim);
    assert!(held && tilt < 1f64.to_radians() && off < 1e-3, "{tilt} {off} {held}");
    // Opening past the roll lets it go, standing where it stood.
    let q = sim.configuration();
    let opened = sim.squeeze(&Trajectory::sampled(vec![q.clone(), q], 0.2), 0.1).expect("opening");
    assert_eq!(opened.pressure_kpa, [0.0; 2]);
    let (tilt, off, held) = roll_state(&sim);
    assert!(!held && tilt < 1f64.to_radians() && off < 1e-3, "{tilt} {off} {held}");
}

#[test]
fn closing_off_centre_pushes_the_roll_onto_the_tool_s_centre_line() {
    // Off-centre, the near finger pushes the roll along the table until the far one meets it.
    // Pushed by a pad whose lower edge stands h = 8 cm up, a light roll pivots on its far
    // edge rather than slide: that takes a push of r m g / (h - 2 mu r) (mu the pad's 0.5),
    // less than the m g mu / (1 - mu^2) that slides it. Pushed a distance s, it leans by
    // about atan(s / h). The far pad then squeezes the 4 cm roll back upright: pushed 1 cm
    // and 3 cm, it ends upright on the tool's centre line, squeezed and held.
    for off_m in [0.01, 0.03] {
        let (robot, asm) = roll_program(0.04);
        let mut sim = at_the_roll(&robot, &asm, off_m);
        let (felt, leaned) = close_watching(&mut sim);
        assert_pushed_first(&felt, 0.04, off_m);
        let expected = (off_m / PAD_LOWER_EDGE_M).atan();
        assert!((leaned - expected).abs() < 0.2 * expected, "leaned {leaned} rad pushed {off_m} m, about {expected}");
        let last = felt.last().expect("cycles");
        assert!(last.pressure_kpa.iter().all(|p| *p > 0.95 * squeeze_kpa(&robot, -0.05)), "squeezed: {last:?}");
        let (tilt, off, held) = roll_state(&sim);
        assert!(held && tilt < 1f64.to_radians(), "{} deg, held {held}", tilt.to_degrees());
        assert!((off - off_m).abs() < 1e-3, "pushed onto the tool's centre line: {off} m of {off_m}");
    }
    // The 5 g roll 2 cm across leans as far, and the squeeze leaves it leaning (17 degrees,
    // measured), held between the pads' edges.
    let (robot, asm) = roll_program(0.02);
    let mut sim = at_the_roll(&robot, &asm, 0.03);
    let (felt, leaned) = close_watching(&mut sim);
    assert_pushed_first(&felt, 0.02, 0.03);
    let expected = (0.03 / PAD_LOWER_EDGE_M).atan();
    assert!((leaned - expected).abs() < 0.2 * expected, "leaned {leaned} rad pushed 3 cm, about {expected}");
    let (tilt, _, held) = roll_state(&sim);
    assert!(held && tilt > 5f64.to_radians(), "{} deg, held {held}", tilt.to_degrees());
}

/// How high the fingers' lower edge stands over the table at the pinch: the tool at
/// [`GRASP_HEIGHT_M`], the finger 2 cm tall about it (the built-in robot's URDF).
const PAD_LOWER_EDGE_M: f64 = GRASP_HEIGHT_M - 0.01;

/// The near finger met the roll first and pushed it along, reading next to nothing: one pad
/// pushes a roll of a few grams.
fn assert_pushed_first(felt: &[Tactile], diameter_m: f64, off_m: f64) {
    let pushing: Vec<&Tactile> = felt
        .iter()
        .filter(|t| {
            let [a, b] = t.pressure_kpa;
            a.min(b) < 1.0 && a.max(b) > 0.0
        })
        .collect();
    assert!(!pushing.is_empty(), "{diameter_m} m, {off_m} m off: the near finger pushes first");
    for t in &pushing {
        let [a, b] = t.pressure_kpa;
        assert!(a.max(b) < 2.0, "{t:?}");
    }
}

#[test]
fn a_finger_speed_that_is_not_a_number_is_refused() {
    let (robot, asm) = roll_program(0.04);
    let mut sim = SimRobot::dry(&robot, &asm, &arm_start(&robot)).expect("sim");
    let q = sim.configuration();
    let before = sim.now_s();
    let refused = sim.squeeze(&Trajectory::sampled(vec![q.clone(), q], 0.01), f64::NAN);
    assert!(matches!(refused, Err(Fault::BadCommand(_))), "{refused:?}");
    assert_eq!(sim.now_s(), before, "a refused command takes no time");
}

#[test]
fn the_base_driven_into_the_table_is_stopped_there_and_the_bump_recorded() {
    let (robot, asm) = roll_program(0.04);
    let mut sim = SimRobot::dry(&robot, &asm, &arm_start(&robot)).expect("sim");
    let start = sim.configuration();
    assert!(sim.truth().expect("truth").base_bumps.is_empty());
    // Toward 5 cm past the table's near edge at x = 0.6 (the base's front is 0.3 m ahead of its
    // centre), 1.25 m in 4 s: the bumpers stop it within a control cycle (20 ms, 6.25 mm of
    // travel) of being 1 mm in.
    let mut into = start.clone();
    into[0] = 0.35;
    let fault = sim.follow(&Trajectory::sampled(vec![start.clone(), into], 4.0)).expect_err("the table stops it");
    assert!(
        matches!(&fault, skillasm::backend::Fault::Collision { into, depth_mm, .. }
        if into == "the table" && *depth_mm > 1.0 && *depth_mm < 7.3),
        "{fault:?}"
    );
    let bumps = sim.truth().expect("truth").base_bumps;
    assert_eq!(bumps.len(), 1, "{bumps:?}");
    // Backing out from where it stopped records nothing more, nor does driving clear of it.
    let stopped = sim.configuration();
    sim.follow(&Trajectory::sampled(vec![stopped, start.clone()], 4.0)).expect("out");
    let mut aside = start.clone();
    aside[1] = -0.3;
    sim.follow(&Trajectory::sampled(vec![start, aside], 2.0)).expect("aside");
    assert_eq!(sim.truth().expect("truth").base_bumps.len(), 1);
}

/// The simulated robot with every noise off but the map's error, `survey_m`.
fn surveyed(robot: &Robot, asm: &Assembly, survey_m: f64, seed: u64) -> SimRobot {
    let noise = Noise { survey_m, ..Noise::NONE };
    SimRobot::new(robot, asm, &arm_start(robot), SimOptions { seed, noise, ..SimOptions::default() }).expect("sim")
}

/// Where the base, driven slowly straight at the table, is stopped by its bumpers (x).
fn stopped_at_the_table(sim: &mut SimRobot) -> f64 {
    let start = sim.configuration();
    let mut into = start.clone();
    into[0] = 0.35;
    // 1.25 m in 40 s: 0.6 mm per control cycle.
    sim.follow(&Trajectory::sampled(vec![start, into], 40.0)).expect_err("the table stops it");
    sim.configuration()[0]
}

#[test]
fn a_map_error_moves_the_true_table_with_what_stands_on_it() {
    let (robot, asm) = roll_program(0.04);
    let roll_xy = |sim: &SimRobot| {
        let (_, pose, _) = sim.truth().expect("truth").objects[0];
        [pose.translation.vector.x, pose.translation.vector.y]
    };
    // No map error: the roll stands where the world file puts it.
    let mut exact = surveyed(&robot, &asm, 0.0, 5);
    let at = roll_xy(&exact);
    assert!((at[0] - ROLL_AT[0]).abs() < 1e-12 && (at[1] - ROLL_AT[1]).abs() < 1e-12, "{at:?}");
    let exact_stop = stopped_at_the_table(&mut exact);
    // 2 cm per axis: the roll moved by the table's draw, the same for the same seed and not
    // for another, and the bumpers meet the table where it really stands: the base stops
    // short of or past where it stopped by the same distance in x (within a control cycle).
    let mut off = surveyed(&robot, &asm, 0.02, 5);
    let moved = roll_xy(&off);
    let shift = [moved[0] - ROLL_AT[0], moved[1] - ROLL_AT[1]];
    assert!(shift[0].hypot(shift[1]) > 1e-4 && shift[0].abs().max(shift[1].abs()) < 0.1, "{shift:?}");
    assert_eq!(roll_xy(&surveyed(&robot, &asm, 0.02, 5)), moved);
    assert_ne!(roll_xy(&surveyed(&robot, &asm, 0.02, 6)), moved);
    let off_stop = stopped_at_the_table(&mut off);
    assert!(
        (off_stop - exact_stop - shift[0]).abs() < 1e-3,
        "stopped {off_stop} against {exact_stop}, the table moved {shift:?}"
    );
}

#[test]
fn closing_on_nothing_is_a_reading_not_a_fault() {
    // The gripper says how far apart its fingers stand and what its pads feel, never what it
    // holds: far from the roll, closing reads 0 mm and nothing; the truth says why.
    let (robot, asm) = roll_program(0.04);
    let mut sim = SimRobot::dry(&robot, &asm, &arm_start(&robot)).expect("sim");
    let opened = sim.grip(Grip::Open).expect("opens");
    assert!(opened.width_m > 0.05 && opened.pressure_kpa == [0.0; 2], "{opened:?}");
    let closed = sim.grip(Grip::Close).expect("closing on nothing is no fault");
    assert_eq!(closed, Tactile { width_m: 0.0, pressure_kpa: [0.0; 2] });
    assert_eq!(sim.truth().expect("truth").last_miss.as_deref(), Some("nothing was between the fingers"));
    // Squeezing the roll reads both pads pressed, the fingers stopped on it.
    let mut sim = at_the_roll(&robot, &asm, 0.0);
    let held = sim.grip(Grip::Close).expect("closes");
    assert!((held.width_m - 0.04).abs() < 1e-3 && held.pressure_kpa.iter().all(|p| *p > 5.0), "{held:?}");
    assert_eq!(sim.truth().expect("truth").last_miss, None);
}
