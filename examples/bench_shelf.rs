//! The shelf benchmark of thesis section 3.9.3: the built-in robot in front of a shelf, four
//! goal poses of the gripper inside it, planned with the arm only and with arm and base.
//!
//! The shelf: 80 cm wide, 30 cm deep, four 2 cm boards at 0.50, 0.80, 1.10 and 1.40 m (three
//! compartments), side walls and a back wall, its front 1.0 m ahead of the robot. Goals: the
//! gripper pointing into the shelf, in the middle and upper compartments, 10 and 22 cm deep.
//! Each query gets one budget (1 s) for finding a collision-free goal configuration by IK and
//! planning to it from the robot's start; queries differ by seed. The peer is the `rrt`
//! crate's `dual_rrt_connect` (openrr's planner) on the same collision function, the same
//! goal configurations and the same budget; it checks only the configurations it adds, so it
//! extends in steps no longer than our edge-checking resolution, which checks its edges as
//! finely as ours.
//!
//! Run: `cargo run --release --example bench_shelf [-- --queries N]`. Prints a table like the
//! thesis's table 3.2, the cost of one collision check of the robot in the radio world, and
//! last `shelf: ours <arm+base success %> <median ms> | peer <success %> <median ms> | ratio <peer/ours>`.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Rot3, Vec3};
use skillasm::kinematics::bench::percentile;
use skillasm::kinematics::{Budget, IkOptions, Mode, Solver};
use skillasm::planning::{self, Group, ObjectKind, PlanOptions, RrtOptions, Scene};
use skillasm::robot::Robot;
use std::cell::RefCell;
use std::time::{Duration, Instant};

const BUDGET: Duration = Duration::from_secs(1);
const FRONT_X: f64 = 0.75;
/// Heights of the board centres (m).
const BOARDS: [f64; 4] = [0.45, 0.70, 0.95, 1.20];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let queries = args
        .iter()
        .position(|a| a == "--queries")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(10);
    let mut sources = skillasm::diag::SourceMap::new();
    let robot = skillasm::robot::load_builtin(&mut sources).0.expect("the built-in robot");
    let scene = shelf_scene(&robot);
    let start = start_config(&robot);
    assert!(scene.checker(&robot).first_contact(&values(&robot, &start)).is_none(), "the start is free");

    let (lower, middle) = ((BOARDS[0] + BOARDS[1]) / 2.0, (BOARDS[1] + BOARDS[2]) / 2.0);
    let goals = [(0.10, 0.15, lower), (0.10, -0.15, middle), (0.22, -0.15, lower), (0.22, 0.15, middle)];
    println!(
        "shelf: front at {FRONT_X} m, 30 cm deep; {queries} queries per goal and mode, {} s budget per query",
        BUDGET.as_secs_f64()
    );
    println!("{:<26} {:>16} {:>16} {:>22}", "goal (depth, y, z)", "arm only", "arm + base", "arm + base, peer");
    let mut all = [(0usize, Vec::new()), (0, Vec::new()), (0, Vec::new())];
    let (mut no_goal, mut no_path) = ([0usize; 3], [0usize; 3]);
    for (g, &(depth, y, z)) in goals.iter().enumerate() {
        let target = Iso3::from_parts(
            Vec3::new(FRONT_X + depth, y, z).into(),
            Rot3::from_axis_angle(&Vec3::y_axis(), std::f64::consts::FRAC_PI_2),
        );
        let mut cells = Vec::new();
        for (column, (mode, peer)) in
            [(Mode::ArmOnly, false), (Mode::WholeBody, false), (Mode::WholeBody, true)].into_iter().enumerate()
        {
            let mut times = Vec::new();
            let mut solved = 0;
            for query in 0..queries {
                let seed = 1000 * g as u64 + query as u64;
                let began = Instant::now();
                let outcome = run_query(&robot, &scene, &start, &target, mode, peer, seed, began + BUDGET);
                let ms = began.elapsed().as_secs_f64() * 1e3;
                match outcome {
                    Outcome::Solved => {
                        solved += 1;
                        times.push(ms);
                        all[column].1.push(ms);
                    }
                    Outcome::NoGoal => no_goal[column] += 1,
                    Outcome::NoPath => no_path[column] += 1,
                }
            }
            all[column].0 += solved;
            let median = if times.is_empty() { "-".to_string() } else { format!("{:.0} ms", percentile(&times, 50.0)) };
            cells.push(format!("{:>5.0} % {median:>8}", 100.0 * solved as f64 / queries as f64));
        }
        println!(
            "{:<26} {:>16} {:>16} {:>22}",
            format!("{}: ({depth:.2}, {y:+.2}, {z:.2})", g + 1),
            cells[0],
            cells[1],
            cells[2]
        );
    }
    let total = (goals.len() * queries) as f64;
    let summary = |(solved, times): &(usize, Vec<f64>)| {
        (100.0 * *solved as f64 / total, if times.is_empty() { f64::NAN } else { percentile(times, 50.0) })
    };
    let (arm, whole, peer) = (summary(&all[0]), summary(&all[1]), summary(&all[2]));
    let cause = |column: usize| format!("{} / {}", no_goal[column], no_path[column]);
    println!(
        "{:<26} {:>9.0} % {:>4.0} ms {:>9.0} % {:>4.0} ms {:>15.0} % {:>4.0} ms",
        "all goals", arm.0, arm.1, whole.0, whole.1, peer.0, peer.1
    );
    println!("{:<26} {:>16} {:>16} {:>22}", "failed: no goal / no path", cause(0), cause(1), cause(2));
    println!("(thesis, over three planners: 26 % arm only, 83 % arm and base)");
    collision_cost(&robot);
    println!(
        "shelf: ours {:.1}% {:.1} | peer {:.1}% {:.1} | ratio {:.2}",
        whole.0,
        whole.1,
        peer.0,
        peer.1,
        peer.1 / whole.1
    );
}

/// One query: a collision-free goal configuration by IK, then a path to it, all before the
/// deadline.
#[allow(clippy::too_many_arguments)]
fn run_query(
    robot: &Robot,
    scene: &Scene,
    start: &[f64],
    target: &Iso3,
    mode: Mode,
    peer: bool,
    seed: u64,
    deadline: Instant,
) -> Outcome {
    let mut rng = StdRng::seed_from_u64(seed);
    let Some(goal) = free_ik(robot, scene, start, target, mode, &mut rng, deadline) else { return Outcome::NoGoal };
    let left = deadline.saturating_duration_since(Instant::now());
    if left.is_zero() {
        return Outcome::NoPath;
    }
    let template = robot.zero_values();
    let found = if peer {
        peer_plan(robot, scene, start, &goal, seed, Instant::now() + left)
    } else {
        let options =
            PlanOptions { rrt: RrtOptions { budget: left, seed, ..RrtOptions::default() }, ..PlanOptions::default() };
        planning::plan(robot, scene, &template, start, &goal, Group::of_mode(&robot.chain, mode), &options).is_ok()
    };
    if found { Outcome::Solved } else { Outcome::NoPath }
}

/// How one query ended.
#[derive(Clone, Copy, PartialEq)]
enum Outcome {
    Solved,
    /// No collision-free configuration with the tip at the goal was found in the budget.
    NoGoal,
    /// A goal configuration was found, but no path to it.
    NoPath,
}

/// A goal configuration with the tip at `target` and nothing touching, by IK from random
/// restarts.
fn free_ik(
    robot: &Robot,
    scene: &Scene,
    start: &[f64],
    target: &Iso3,
    mode: Mode,
    rng: &mut StdRng,
    deadline: Instant,
) -> Option<Vec<f64>> {
    let mut solver = Solver::new(&robot.chain);
    let mut checker = scene.checker(robot);
    let options = IkOptions { mode, budget: Budget::Attempts(1), ..IkOptions::default() };
    let mut seed = start.to_vec();
    while Instant::now() < deadline {
        if let Ok(s) = solver.solve(target, &seed, &options, &[], rng)
            && checker.first_contact(&values(robot, &s.q)).is_none()
        {
            return Some(s.q);
        }
        seed = skillasm::kinematics::bench::random_config(&robot.chain, mode, start, rng);
        if mode.moves(0) {
            seed[0] = rng.random_range(-0.5..0.7);
            seed[1] = rng.random_range(-0.6..0.6);
        }
    }
    None
}

/// The peer: `rrt::dual_rrt_connect` with our collision function and sampling, stepping at
/// our edge resolution so that every edge it adds is checked as finely as ours.
fn peer_plan(robot: &Robot, scene: &Scene, start: &[f64], goal: &[f64], seed: u64, deadline: Instant) -> bool {
    let checker = RefCell::new(scene.checker(robot));
    let rng = RefCell::new(StdRng::seed_from_u64(seed));
    let chain = &robot.chain;
    let resolution = planning::Resolution::default();
    let step = resolution.translation_m.min(resolution.rotation_rad);
    // The crate has no time budget; past the deadline every configuration reads as free, so
    // that it ends at once, and the result is thrown away below.
    let is_free =
        |q: &[f64]| Instant::now() >= deadline || checker.borrow_mut().first_contact(&values(robot, q)).is_none();
    let sample = || {
        let mut rng = rng.borrow_mut();
        let mut q = skillasm::kinematics::bench::random_config(chain, Mode::WholeBody, start, &mut *rng);
        q[0] = rng.random_range(start[0].min(goal[0]) - 1.0..start[0].max(goal[0]) + 1.0);
        q[1] = rng.random_range(start[1].min(goal[1]) - 1.0..start[1].max(goal[1]) + 1.0);
        q
    };
    rrt::dual_rrt_connect(start, goal, is_free, sample, step, usize::MAX).is_ok() && Instant::now() < deadline
}

fn shelf_scene(robot: &Robot) -> Scene {
    let mut scene = Scene::new(robot);
    let (width, depth, thickness) = (0.8, 0.3, 0.02);
    let height = BOARDS[3] + thickness / 2.0;
    let centre_x = FRONT_X + depth / 2.0;
    let plank = |sx: f64, sy: f64, sz: f64| Shape::Box { half_extents_m: Vec3::new(sx / 2.0, sy / 2.0, sz / 2.0) };
    for (i, z) in BOARDS.into_iter().enumerate() {
        scene
            .add(
                &format!("board {}", i + 1),
                ObjectKind::Obstacle,
                &plank(depth, width, thickness),
                Iso3::translation(centre_x, 0.0, z),
            )
            .expect("board");
    }
    for (name, y) in [("left wall", width / 2.0), ("right wall", -width / 2.0)] {
        scene
            .add(
                name,
                ObjectKind::Obstacle,
                &plank(depth, thickness, height),
                Iso3::translation(centre_x, y, height / 2.0),
            )
            .expect("wall");
    }
    scene
        .add(
            "back wall",
            ObjectKind::Obstacle,
            &plank(thickness, width, height),
            Iso3::translation(FRONT_X + depth, 0.0, height / 2.0),
        )
        .expect("back");
    scene
}

/// The robot at the origin, its arm bent over the front of the base.
fn start_config(robot: &Robot) -> Vec<f64> {
    let mut q = vec![0.0; robot.chain.dof()];
    q[3..].copy_from_slice(&[0.0, -0.2, 0.0, -1.9, 0.0, -0.8, 0.0]);
    q
}

fn values(robot: &Robot, q: &[f64]) -> skillasm::robot::JointValues {
    let mut v = robot.zero_values();
    robot.set_chain_config(&mut v, q);
    v
}

/// The median cost of one full collision check of the robot in the radio world (table,
/// cabinet and the five parts), over random configurations.
fn collision_cost(robot: &Robot) {
    let checked = skillasm::pipeline::check_file(std::path::Path::new("programs/radio.asm"));
    let asm = checked.checked().expect("radio checks");
    let world = asm.world.as_ref().expect("world");
    let parts: Vec<_> = asm
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let ty = asm.part_type(skillasm::assembly::PartId(i as u32)).expect("type");
            let placement = world.parts.iter().find(|w| w.name == p.name).expect("placed");
            (p.name.as_str(), &ty.shape, ty.plane(ty.plane_id(&placement.rest).expect("plane")).normal, placement.pose)
        })
        .collect();
    let (scene, _) = planning::world_scene(robot, world, parts).expect("radio scene");
    let mut checker = scene.checker(robot);
    let mut rng = StdRng::seed_from_u64(3);
    let configs: Vec<_> = (0..2000)
        .map(|_| {
            let mut q = skillasm::kinematics::bench::random_config(
                &robot.chain,
                Mode::WholeBody,
                &vec![0.0; robot.chain.dof()],
                &mut rng,
            );
            q[0] = rng.random_range(-0.2..0.4);
            values(robot, &q)
        })
        .collect();
    // A check that finds a contact stops there; one that finds none tests every pair the
    // broad phase lets through, so the free configurations are the full cost.
    let (mut free, mut colliding) = (Vec::new(), Vec::new());
    for v in &configs {
        let began = Instant::now();
        let hit = checker.collides(v);
        let us = began.elapsed().as_secs_f64() * 1e6;
        if hit { colliding.push(us) } else { free.push(us) }
    }
    println!(
        "collision check, built-in robot in the radio world: free configurations (full check) median {:.1} us, p90 {:.1} us; \
         in collision median {:.1} us ({} of {} random configurations)",
        percentile(&free, 50.0),
        percentile(&free, 90.0),
        percentile(&colliding, 50.0),
        colliding.len(),
        configs.len()
    );
}
