//! The planning scene and the motion planners: collisions as expected, paths collision-free
//! when resampled ten times finer, exact endpoints, trajectories within limits, and clear
//! errors for bad requests.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::diag::SourceMap;
use skillasm::geom::shape::Shape;
use skillasm::geom::{Dir3, Iso3, Rot3, Vec3};
use skillasm::kinematics::{Mode, Solver};
use skillasm::parts::PlanarPose;
use skillasm::planning::{
    self, CartesianError, CartesianOptions, Entity, Group, MotionLimits, ObjectKind, PlanError, PlanOptions,
    Resolution, RrtOptions, Scene, Space, Trajectory, straight_line,
};
use skillasm::robot::{self, Robot};
use std::time::Duration;

fn robot() -> Robot {
    let mut sources = SourceMap::new();
    robot::load_builtin(&mut sources).0.expect("built-in robot")
}

/// The radio world: table, cabinet, the five parts.
fn radio_scene(robot: &Robot) -> Scene {
    let checked = skillasm::pipeline::check_file(std::path::Path::new("programs/radio.asm"));
    let asm = checked.checked().expect("radio checks");
    let world = asm.world.as_ref().expect("world");
    let parts: Vec<(&str, &Shape, Dir3, PlanarPose)> = asm
        .parts
        .iter()
        .map(|p| {
            let ty = asm
                .part_type(skillasm::assembly::PartId(asm.parts.iter().position(|q| q.name == p.name).unwrap() as u32))
                .unwrap();
            let placement = world.parts.iter().find(|w| w.name == p.name).unwrap();
            let rest = ty.plane(ty.plane_id(&placement.rest).unwrap()).normal;
            (p.name.as_str(), &ty.shape, rest, placement.pose)
        })
        .collect();
    planning::world_scene(robot, world, parts).expect("scene").0
}

/// The arm bent over the front of the base, the hand above the table's near edge: free.
fn home(robot: &Robot) -> Vec<f64> {
    let mut q = vec![0.0; robot.chain.dof()];
    q[3..].copy_from_slice(&[0.0, -0.2, 0.0, -1.9, 0.0, -0.8, 0.0]);
    q
}

fn values(robot: &Robot, q: &[f64]) -> robot::JointValues {
    let mut v = robot.zero_values();
    robot.set_chain_config(&mut v, q);
    v
}

#[test]
fn the_robot_is_free_at_home_and_hits_the_table_when_reaching_into_it() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let mut checker = scene.checker(&robot);
    let at_home = checker.first_contact(&values(&robot, &home(&robot)));
    assert!(at_home.is_none(), "{:?}", at_home.map(|c| checker.describe(&c)));
    // Drive the base into the table.
    let mut q = home(&robot);
    q[0] = 0.8;
    let contact = checker.first_contact(&values(&robot, &q)).expect("the base is inside the table");
    let (a, b) = checker.describe(&contact);
    assert!(a.contains("base_link") && b.contains("table"), "{a} {b}");
    // Fold the arm into the mast: a self-collision.
    let mut q = home(&robot);
    q[3..].copy_from_slice(&[std::f64::consts::PI * 0.95, 1.9, 0.0, -0.2, 0.0, 0.0, 0.0]);
    let contact = checker.first_contact(&values(&robot, &q)).expect("the arm hits the mast or the base");
    assert!(matches!((contact.a, contact.b), (Entity::Link(_), Entity::Link(_))), "{:?}", checker.describe(&contact));
    assert!(checker.clearance(&values(&robot, &home(&robot))) > 0.0);
}

#[test]
fn clearance_is_the_distance_to_the_nearest_object() {
    let robot = robot();
    let mut scene = Scene::new(&robot);
    let at_home = values(&robot, &home(&robot));
    assert_eq!(scene.checker(&robot).clearance(&at_home), f64::INFINITY, "nothing to be near");
    // A ball behind the base, level with the middle of its box (0.6 x 0.5 x 0.3 m, centred
    // on the base frame): nothing of the robot reaches further back than the box's back face.
    let ball = Shape::Sphere { radius_m: 0.1 };
    let id = scene.add("ball", ObjectKind::Obstacle, &ball, Iso3::translation(-1.0, 0.0, 0.15)).unwrap();
    let clearance = scene.checker(&robot).clearance(&at_home);
    assert!((clearance - 0.6).abs() < 1e-9, "{clearance}");
    // Backing up 20 cm, or turning half round (the box is symmetric, the arm high), too.
    let mut back = home(&robot);
    back[0] = -0.2;
    let nearer = scene.checker(&robot).clearance(&values(&robot, &back));
    assert!((nearer - 0.4).abs() < 1e-9, "{nearer}");
    let mut turned = home(&robot);
    turned[2] = std::f64::consts::PI;
    let turned = scene.checker(&robot).clearance(&values(&robot, &turned));
    assert!((turned - 0.6).abs() < 1e-9, "{turned}");
    scene.set_pose(id, Iso3::translation(-0.35, 0.0, 0.15));
    assert_eq!(scene.checker(&robot).clearance(&at_home), 0.0, "the ball touches the base");
}

#[test]
fn attach_detach_and_merge_change_what_collides() {
    let robot = robot();
    let mut scene = Scene::new(&robot);
    let q = home(&robot);
    let v = values(&robot, &q);
    let tip = robot.chain.tip(&q);
    let cube = Shape::Box { half_extents_m: Vec3::new(0.02, 0.02, 0.02) };
    // A cube between the fingertips: the hand touches it.
    let part = scene.add("cube", ObjectKind::Part, &cube, tip).unwrap();
    let mut checker = scene.checker(&robot);
    let contact = checker.first_contact(&v).expect("the fingers touch the cube");
    assert!(checker.describe(&contact).1.contains("cube") || checker.describe(&contact).0.contains("cube"));
    drop(checker);
    // Held, it may touch the hand.
    scene.attach(part, robot.chain.arm.tip, &robot, &v);
    assert!(scene.is_held(part));
    assert!(scene.checker(&robot).first_contact(&v).is_none());
    // Held, it counts against the world. A rod held 15 cm out of the hand: a block at its far
    // end touches the rod and nothing else.
    let rod = Shape::Box { half_extents_m: Vec3::new(0.01, 0.01, 0.1) };
    let rod_pose = tip * Iso3::translation(0.0, 0.0, 0.15);
    let held_rod = scene.add("rod", ObjectKind::Part, &rod, rod_pose).unwrap();
    scene.attach(held_rod, robot.chain.arm.tip, &robot, &v);
    let block = scene.add("block", ObjectKind::Obstacle, &cube, rod_pose * Iso3::translation(0.0, 0.0, 0.11)).unwrap();
    let contact = scene.checker(&robot).first_contact(&v).expect("the held rod touches the block");
    assert_eq!((contact.a, contact.b), (Entity::Object(held_rod), Entity::Object(block)), "{contact:?}");
    scene.remove(block);
    scene.remove(held_rod);
    let mut moved = q.clone();
    moved[1] = 0.2; // the base slides along y, carrying the cube
    assert!(scene.checker(&robot).first_contact(&values(&robot, &moved)).is_none());
    // Let go where it is now: a free object the hand touches again.
    scene.detach(part, &robot, &values(&robot, &moved));
    assert!(!scene.is_held(part));
    let after = scene.pose(part).unwrap();
    assert!((after.translation.vector - robot.chain.tip(&moved).translation.vector).norm() < 1e-9);
    assert!(scene.checker(&robot).first_contact(&values(&robot, &moved)).is_some());
    // Merge a second cube onto the first: one object, the second one gone, still colliding.
    let lid = scene.add("lid", ObjectKind::Part, &cube, after * Iso3::translation(0.0, 0.0, 0.2)).unwrap();
    let merged = scene.merge(part, lid).unwrap();
    assert_eq!(merged, part);
    assert!(scene.kind(lid).is_none());
    assert_eq!(scene.objects().count(), 1);
    // The merged shape covers the lid's place: a small held ball there touches the merged part.
    let ball = Shape::Sphere { radius_m: 0.005 };
    let lid_place = after * Iso3::translation(0.0, 0.0, 0.2);
    let marker = scene.add("marker", ObjectKind::Part, &ball, lid_place).unwrap();
    let far_away = {
        let mut q = moved.clone();
        q[0] = -3.0;
        q
    };
    // Hold the ball, and let the hand touch the merged part, so that only the ball can.
    scene.attach(marker, robot.chain.arm.tip, &robot, &values(&robot, &moved));
    for l in 0..robot.links.len() {
        scene.allow(Entity::Link(robot::LinkId(l as u32)), Entity::Object(part), &robot);
    }
    let contact =
        scene.checker(&robot).first_contact(&values(&robot, &moved)).expect("the merged part fills the lid's place");
    assert_eq!((contact.a, contact.b), (Entity::Object(marker), Entity::Object(part)));
    // Allowed pairs are not reported.
    scene.allow(Entity::Object(marker), Entity::Object(part), &robot);
    assert!(scene.checker(&robot).first_contact(&values(&robot, &moved)).is_none());
    scene.forbid(Entity::Object(part), Entity::Object(marker), &robot);
    assert!(scene.checker(&robot).first_contact(&values(&robot, &moved)).is_some());
    assert!(scene.checker(&robot).first_contact(&values(&robot, &far_away)).is_none(), "the ball moves with the hand");
}

/// Free random configurations of a group, seeded.
fn free_config(robot: &Robot, scene: &Scene, mode: Mode, start: &[f64], rng: &mut StdRng) -> Vec<f64> {
    let mut checker = scene.checker(robot);
    loop {
        let mut q = skillasm::kinematics::bench::random_config(&robot.chain, mode, start, rng);
        if mode.moves(0) {
            q[0] = rng.random_range(-1.5..0.2);
            q[1] = rng.random_range(-1.0..1.0);
        }
        if checker.first_contact(&values(robot, &q)).is_none() {
            return q;
        }
    }
}

#[test]
fn planned_paths_are_free_ten_times_finer_and_end_exactly() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let template = robot.zero_values();
    let mut rng = StdRng::seed_from_u64(17);
    let options = PlanOptions {
        rrt: RrtOptions { budget: Duration::from_secs(2), seed: 5, ..RrtOptions::default() },
        ..PlanOptions::default()
    };
    let limits = MotionLimits::of(&robot, 1.0).unwrap();
    for mode in [Mode::ArmOnly, Mode::BaseOnly, Mode::WholeBody] {
        for _ in 0..4 {
            let start = free_config(&robot, &scene, mode, &home(&robot), &mut rng);
            let goal = free_config(&robot, &scene, mode, &start, &mut rng);
            let group = Group::of_mode(&robot.chain, mode);
            let path = planning::plan(&robot, &scene, &template, &start, &goal, group.clone(), &options)
                .unwrap_or_else(|e| panic!("{mode:?}: {e}"));
            assert_eq!(path.waypoints.first().unwrap(), &start);
            assert_eq!(path.waypoints.last().unwrap(), &goal);
            // Resample at ten times the planner's resolution.
            let fine = PlanOptions { resolution: options.resolution.finer(10.0), ..options };
            let mut v = planning::validator(&robot, &scene, &template, group.clone(), &fine).unwrap();
            for pair in path.waypoints.windows(2) {
                for (i, (a, b)) in pair[0].iter().zip(&pair[1]).enumerate() {
                    if !group.moves(i) {
                        assert_eq!(a, b, "{mode:?} moved coordinate {i}");
                    }
                }
                let hit = v.edge_contact(&pair[0], &pair[1]);
                assert!(hit.is_none(), "{mode:?}: {:?}", hit.map(|c| v.describe(&c)));
            }
            // And timed within the limits.
            let space = Space::new(&robot.chain, group, options.metric);
            check_limits(&Trajectory::from_path(&space, &path, &limits), &limits);
        }
    }
}

/// Samples a trajectory finely: no velocity or acceleration above its limit, and positions
/// whose differences match the velocities.
fn check_limits(trajectory: &Trajectory, limits: &MotionLimits) {
    let duration = trajectory.duration_s();
    let dt = (duration / 4000.0).max(1e-4);
    let mut t = 0.0;
    let mut previous = trajectory.sample(0.0);
    while t < duration {
        t += dt;
        let s = trajectory.sample(t);
        let tol = 1e-9;
        assert!(s.velocity[0].hypot(s.velocity[1]) <= limits.base_speed.0 * (1.0 + tol) + tol);
        assert!(s.velocity[2].abs() <= limits.base_speed.1 * (1.0 + tol) + tol);
        assert!(s.acceleration[0].hypot(s.acceleration[1]) <= limits.base_acceleration.0 * (1.0 + tol) + tol);
        assert!(s.acceleration[2].abs() <= limits.base_acceleration.1 * (1.0 + tol) + tol);
        for k in 3..s.q.len() {
            assert!(
                s.velocity[k].abs() <= limits.velocity[k - 3] * (1.0 + tol) + tol,
                "joint {k} at {}",
                s.velocity[k]
            );
            assert!(s.acceleration[k].abs() <= limits.acceleration[k - 3] * (1.0 + tol) + tol);
        }
        // Numerical velocity between samples stays within the limits too.
        for k in 3..s.q.len() {
            let numeric = (s.q[k] - previous.q[k]) / dt;
            assert!(numeric.abs() <= limits.velocity[k - 3] * 1.001 + 1e-6, "joint {k}: {numeric}");
        }
        previous = s;
    }
    assert_eq!(trajectory.sample(duration + 1.0).velocity.iter().map(|v| v.abs()).sum::<f64>(), 0.0);
}

#[test]
fn trajectories_respect_limits_on_long_and_short_edges() {
    let robot = robot();
    let chain = &robot.chain;
    let limits = MotionLimits::of(&robot, 0.5).unwrap();
    let space = Space::new(chain, Group::of_mode(chain, Mode::WholeBody), Default::default());
    let mut a = home(&robot);
    let mut path = vec![a.clone()];
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..6 {
        for (i, q) in a.iter_mut().enumerate() {
            let span = if rng.random_bool(0.3) { 1e-3 } else { 1.5 };
            *q += rng.random_range(-span..span) * if i < 3 { 1.0 } else { 0.5 };
        }
        path.push(a.clone());
    }
    path.push(a.clone()); // a zero-length edge
    let trajectory = Trajectory::from_path(&space, &planning::Path { waypoints: path.clone() }, &limits);
    check_limits(&trajectory, &limits);
    assert_eq!(trajectory.sample(trajectory.duration_s()).q, *path.last().unwrap());
    assert_eq!(trajectory.sample(0.0).q, path[0]);
}

#[test]
fn bad_requests_fail_before_planning() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let template = robot.zero_values();
    let chain = &robot.chain;
    let options = PlanOptions::default();
    let group = Group::of_mode(chain, Mode::WholeBody);
    let start = home(&robot);
    let plan = |s: &[f64], g: &[f64], group: Group, options: &PlanOptions| {
        planning::plan(&robot, &scene, &template, s, g, group, options)
    };
    let mut in_table = start.clone();
    in_table[0] = 0.9;
    assert!(matches!(
        plan(&in_table, &start, group.clone(), &options),
        Err(PlanError::InCollision { which: "start", .. })
    ));
    assert!(matches!(
        plan(&start, &in_table, group.clone(), &options),
        Err(PlanError::InCollision { which: "goal", .. })
    ));
    let mut beyond = start.clone();
    beyond[4] = 3.0;
    let err = plan(&start, &beyond, group.clone(), &options).unwrap_err();
    assert!(matches!(&err, PlanError::OutsideLimits { coordinate, .. } if coordinate == "a2"), "{err}");
    assert!(err.to_string().contains("outside its limits"));
    let mut nan = start.clone();
    nan[5] = f64::NAN;
    assert!(matches!(plan(&start, &nan, group.clone(), &options), Err(PlanError::NotFinite { which: "goal" })));
    assert!(matches!(plan(&start, &start[..4], group.clone(), &options), Err(PlanError::WrongLength { .. })));
    let mut moved_base = start.clone();
    moved_base[0] = -0.5;
    let err = plan(&start, &moved_base, Group::of_mode(chain, Mode::ArmOnly), &options).unwrap_err();
    assert!(matches!(&err, PlanError::OutsideGroup { coordinate } if coordinate == "x"), "{err}");
    assert!(Group::new(chain, vec![]).is_none());
    assert!(Group::new(chain, vec![42]).is_none());
    let coarse = PlanOptions { resolution: Resolution { translation_m: 0.0, rotation_rad: 0.01 }, ..options };
    assert!(matches!(plan(&start, &start, group.clone(), &coarse), Err(PlanError::BadResolution)));
    let hasty = PlanOptions { rrt: RrtOptions { budget: Duration::ZERO, ..options.rrt }, ..options };
    assert!(matches!(plan(&start, &start, group.clone(), &hasty), Err(PlanError::BadBudget)));
    let mut slow = robot.clone();
    slow.base.v_m_s = 0.0;
    let err = MotionLimits::of(&slow, 1.0).unwrap_err();
    assert_eq!(err.coordinate, "x");
    assert!(err.to_string().contains("must be positive"));
}

#[test]
fn an_enclosed_goal_exhausts_the_budget_with_a_reason() {
    let robot = robot();
    let mut scene = Scene::new(&robot);
    // Four walls around (4, 0): the base fits inside but cannot get in.
    for (x, y, hx, hy) in [(4.0, 1.2, 1.3, 0.05), (4.0, -1.2, 1.3, 0.05), (2.8, 0.0, 0.05, 1.3), (5.2, 0.0, 0.05, 1.3)]
    {
        scene
            .add(
                "wall",
                ObjectKind::Obstacle,
                &Shape::Box { half_extents_m: Vec3::new(hx, hy, 1.5) },
                Iso3::translation(x, y, 1.5),
            )
            .unwrap();
    }
    let start = home(&robot);
    let mut goal = start.clone();
    goal[0] = 4.0;
    let rrt = |budget: Duration, nodes: usize| PlanOptions {
        rrt: RrtOptions { budget, nodes, ..RrtOptions::default() },
        ..PlanOptions::default()
    };
    let into_the_box = |options: &PlanOptions| {
        let base = Group::of_mode(&robot.chain, Mode::BaseOnly);
        planning::plan(&robot, &scene, &robot.zero_values(), &start, &goal, base, options)
    };
    let err = into_the_box(&rrt(Duration::from_millis(300), usize::MAX)).unwrap_err();
    assert!(matches!(err, PlanError::Exhausted { nodes, .. } if nodes > 1), "{err}");
    assert!(err.to_string().contains("no collision-free path"));
    // Bounded by a count instead, the search explores exactly that many configurations,
    // however much time it is given: the same answer on any machine under any load.
    for budget in [Duration::from_secs(30), Duration::from_secs(300)] {
        let err = into_the_box(&rrt(budget, 400)).unwrap_err();
        assert_eq!(err, PlanError::Exhausted { nodes: 400 });
        assert_eq!(err.to_string(), "no collision-free path found (400 configurations explored)");
    }
    assert!(matches!(into_the_box(&rrt(Duration::from_secs(1), 0)), Err(PlanError::BadBudget)));
}

#[test]
fn straight_lines_stay_on_the_line_or_say_why_not() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let chain = &robot.chain;
    let options = PlanOptions::default();
    let mut v =
        planning::validator(&robot, &scene, &robot.zero_values(), Group::of_mode(chain, Mode::WholeBody), &options)
            .unwrap();
    let mut solver = Solver::new(chain);
    // Put the gripper above the table, pointing down, by IK.
    let above = Iso3::from_parts(
        Vec3::new(0.75, 0.0, 1.05).into(),
        Rot3::from_axis_angle(&Vec3::y_axis(), std::f64::consts::PI),
    );
    let ik = skillasm::kinematics::IkOptions {
        mode: Mode::ArmOnly,
        budget: skillasm::kinematics::Budget::Attempts(50),
        ..Default::default()
    };
    let start = solver.solve(&above, &home(&robot), &ik, &[], &mut StdRng::seed_from_u64(1)).expect("reachable").q;
    assert!(v.contact(&start).is_none(), "{:?}", v.contact(&start).map(|c| v.describe(&c)));
    // Down 15 cm: a straight line.
    let down = Iso3::translation(0.0, 0.0, -0.15) * above;
    let line = CartesianOptions { mode: Mode::ArmOnly, ..CartesianOptions::default() };
    let path = straight_line(&mut v, &mut solver, &start, &down, &line).expect("the line is free");
    assert!(path.waypoints.len() >= 30);
    for q in &path.waypoints {
        let p = chain.tip(q).translation.vector;
        assert!((p.x - 0.75).abs() < 1e-4 && p.y.abs() < 1e-4, "{p:?} is off the line");
        assert!(q[..3] == start[..3], "arm-only lines keep the base still");
    }
    assert!((chain.tip(path.waypoints.last().unwrap()).translation.vector - down.translation.vector).norm() < 1e-4);
    // Down 40 cm runs into the table.
    let into_table = Iso3::translation(0.0, 0.0, -0.4) * above;
    let err = straight_line(&mut v, &mut solver, &start, &into_table, &line).unwrap_err();
    assert!(matches!(&err, CartesianError::Collision { b, .. } if b.contains("table")), "{err}");
    assert!(err.to_string().contains("hits"));
    // Two metres away is out of the arm's reach: the line stops where the arm gives out.
    let far = Iso3::translation(2.0, 0.0, 0.0) * above;
    let err = straight_line(&mut v, &mut solver, &start, &far, &line).unwrap_err();
    assert!(err.to_string().contains("of the line"), "{err}");
    assert!(!matches!(err, CartesianError::InvalidTarget));
    let nan = Iso3::translation(f64::NAN, 0.0, 0.0);
    assert_eq!(straight_line(&mut v, &mut solver, &start, &nan, &line).unwrap_err(), CartesianError::InvalidTarget);
}

/// The arm's travel along a path: the sum over edges of its joints' largest change.
fn arm_travel(path: &planning::Path) -> f64 {
    path.waypoints.windows(2).map(|w| (3..w[0].len()).map(|i| (w[1][i] - w[0][i]).abs()).fold(0.0, f64::max)).sum()
}

fn base_length(path: &planning::Path) -> f64 {
    path.waypoints.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
}

#[test]
fn shortcuts_take_out_the_arms_swinging_while_the_base_goes_round_the_table() {
    // The base on a half circle round the table's near end, the arm swinging its first joint
    // to and fro at every waypoint; the straight whole-body edge crosses the table.
    let robot = robot();
    let scene = radio_scene(&robot);
    let group = Group::of_mode(&robot.chain, Mode::WholeBody);
    let mut v = planning::validator(&robot, &scene, &robot.zero_values(), group, &PlanOptions::default()).unwrap();
    let count = 24;
    let waypoints: Vec<Vec<f64>> = (0..=count)
        .map(|k| {
            let phi = std::f64::consts::PI * k as f64 / count as f64;
            let mut q = home(&robot);
            q[0] = 0.9 - 1.1 * phi.sin();
            q[1] = -1.1 * phi.cos();
            q[3] = match k {
                0 => -0.3,
                k if k == count => 0.3,
                k => 0.5 * if k % 2 == 0 { 1.0 } else { -1.0 },
            };
            q
        })
        .collect();
    let mut path = planning::Path { waypoints };
    assert!(path.waypoints.windows(2).all(|w| v.edge_free(&w[0], &w[1])), "the test's path is free");
    assert!(!v.edge_free(&path.waypoints[0], &path.waypoints[count]), "the table is in the way");
    let (arm_before, base_before) = (arm_travel(&path), base_length(&path));
    let (start, goal) = (path.waypoints[0].clone(), path.waypoints[count].clone());
    planning::rrt::shortcut(&mut v, &mut path, 300, &mut StdRng::seed_from_u64(3));
    assert_eq!((path.waypoints.first(), path.waypoints.last()), (Some(&start), Some(&goal)));
    assert!(path.waypoints.windows(2).all(|w| v.edge_free(&w[0], &w[1])));
    let (arm_after, base_after) = (arm_travel(&path), base_length(&path));
    assert!(base_after <= base_before + 1e-9, "base {base_before:.3} m became {base_after:.3} m");
    // The first joint turns 0.6 rad from start to goal; it swung 23 rad before.
    assert!(arm_after < 1.0, "the arm still travels {arm_after:.2} rad (from {arm_before:.2})");
}

#[test]
fn the_sequential_mode_moves_the_base_then_the_arm() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let mut rng = StdRng::seed_from_u64(8);
    let start = home(&robot);
    let goal = free_config(&robot, &scene, Mode::WholeBody, &start, &mut rng);
    let paths = planning::plan_sequential(&robot, &scene, &robot.zero_values(), &start, &goal, &PlanOptions::default())
        .expect("planned");
    let [(first, base), (second, arm)] = &paths[..] else { panic!("two motions, not {}", paths.len()) };
    assert_eq!(
        (first, second),
        (&Group::of_mode(&robot.chain, Mode::BaseOnly), &Group::of_mode(&robot.chain, Mode::ArmOnly))
    );
    assert_eq!(base.waypoints[0], start);
    assert_eq!(arm.waypoints.last().unwrap(), &goal);
    assert_eq!(base.waypoints.last(), arm.waypoints.first());
    for q in &base.waypoints {
        assert_eq!(q[3..], start[3..], "the arm waits while the base moves");
    }
    for q in &arm.waypoints {
        assert_eq!(q[..3], goal[..3], "the base waits while the arm moves");
    }
}

#[test]
fn the_sequential_mode_moves_the_arm_first_when_the_arm_as_it_is_would_hit_something_there() {
    let robot = robot();
    let scene = radio_scene(&robot);
    let mut checker = scene.checker(&robot);
    let mut values = robot.zero_values();
    let mut collides = |q: &[f64]| {
        robot.set_chain_config(&mut values, q);
        checker.first_contact(&values).is_some()
    };
    // Free starts and goals whose "goal base, start arm" touches something.
    let mut rng = StdRng::seed_from_u64(21);
    let home = home(&robot);
    let (start, goal) = (0..400)
        .find_map(|_| {
            let start = free_config(&robot, &scene, Mode::WholeBody, &home, &mut rng);
            let goal = free_config(&robot, &scene, Mode::WholeBody, &home, &mut rng);
            let mut via = start.clone();
            via[..3].copy_from_slice(&goal[..3]);
            collides(&via).then_some((start, goal))
        })
        .expect("a start whose arm collides at the goal's base");
    let paths = planning::plan_sequential(&robot, &scene, &robot.zero_values(), &start, &goal, &PlanOptions::default())
        .expect("planned");
    let [(first, arm), (second, base)] = &paths[..] else { panic!("two motions, not {}", paths.len()) };
    assert_eq!(
        (first, second),
        (&Group::of_mode(&robot.chain, Mode::ArmOnly), &Group::of_mode(&robot.chain, Mode::BaseOnly))
    );
    assert_eq!(arm.waypoints[0], start);
    assert_eq!(base.waypoints.last().unwrap(), &goal);
    assert_eq!(arm.waypoints.last(), base.waypoints.first());
    for q in &arm.waypoints {
        assert_eq!(q[..3], start[..3], "the base waits while the arm moves");
    }
    for q in &base.waypoints {
        assert_eq!(q[3..], goal[3..], "the arm waits while the base moves");
    }
}

#[test]
fn dense_paths_run_on_one_profile_within_the_limits() {
    let robot = robot();
    let limits = MotionLimits::of(&robot, 0.5).unwrap();
    let space = Space::new(&robot.chain, Group::of_mode(&robot.chain, Mode::ArmOnly), planning::Metric::default());
    // A smooth arc in joint space, sampled densely.
    let start = home(&robot);
    let waypoints: Vec<Vec<f64>> = (0..=60)
        .map(|i| {
            let s = i as f64 / 60.0;
            let mut q = start.clone();
            q[3] += 0.6 * s;
            q[4] += 0.3 * (std::f64::consts::PI * s).sin();
            q[8] -= 0.4 * s * s;
            q
        })
        .collect();
    let path = planning::Path { waypoints: waypoints.clone() };
    let along = Trajectory::along(&space, &path, &limits);
    let stopping = Trajectory::from_path(&space, &path, &limits);
    assert!(along.duration_s() < 0.25 * stopping.duration_s(), "{} vs {}", along.duration_s(), stopping.duration_s());
    assert_eq!(along.sample(0.0).q, waypoints[0]);
    assert_eq!(along.sample(along.duration_s()).q, *waypoints.last().unwrap());
    let times: Vec<f64> = along.waypoints().iter().map(|w| w.0).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    let dt = along.duration_s() / 5000.0;
    let mut previous = along.sample(0.0);
    for i in 1..=5000 {
        let s = along.sample(i as f64 * dt);
        for k in 3..s.q.len() {
            assert!(s.velocity[k].abs() <= limits.velocity[k - 3] * (1.0 + 1e-9), "joint {k} at {}", s.velocity[k]);
            assert!(s.acceleration[k].abs() <= limits.acceleration[k - 3] * (1.0 + 1e-9));
            let numeric = (s.q[k] - previous.q[k]) / dt;
            assert!(numeric.abs() <= limits.velocity[k - 3] * 1.001 + 1e-6, "joint {k}: {numeric}");
        }
        previous = s;
    }
}

#[test]
fn blended_paths_keep_the_limits_and_the_ends_and_only_cut_corners() {
    let robot = robot();
    let limits = MotionLimits::of(&robot, 1.0).unwrap();
    let space = Space::new(&robot.chain, Group::of_mode(&robot.chain, Mode::WholeBody), planning::Metric::default());
    let a = home(&robot);
    let mut b = a.clone();
    b[0] += 0.8;
    b[2] += 1.0;
    b[4] += 0.5;
    let mut c = b.clone();
    c[1] -= 0.6;
    c[5] -= 0.7;
    let mut d = c.clone();
    d[3] += 0.9;
    d[2] -= 0.4;
    let path = planning::Path { waypoints: vec![a.clone(), b.clone(), c.clone(), d.clone()] };
    let blended = Trajectory::blended(&space, &path, &limits);
    let stopping = Trajectory::from_path(&space, &path, &limits);
    assert!(blended.duration_s() < stopping.duration_s(), "{} vs {}", blended.duration_s(), stopping.duration_s());
    assert_eq!(blended.sample(0.0).q, a);
    assert_eq!(blended.sample(blended.duration_s()).q, d);
    check_limits(&blended, &limits);
    // Away from the corners it runs on the path's lines; near them it passes close by.
    let nearest = |q: &[f64]| {
        [&b, &c].iter().map(|w| (0..q.len()).map(|i| (q[i] - w[i]).abs()).fold(0.0, f64::max)).fold(f64::MAX, f64::min)
    };
    let times = blended.check_times(&limits, 0.01);
    let closest = times.iter().map(|t| nearest(&blended.sample(*t).q)).fold(f64::MAX, f64::min);
    assert!(closest < 0.5, "passes within {closest} of a corner");
    assert!(times.windows(2).all(|w| w[1] >= w[0]) && *times.last().unwrap() == blended.duration_s());
}

#[test]
fn a_sampled_trajectory_passes_its_waypoints_at_their_times_and_stays_at_the_end() {
    let waypoints = vec![vec![0.0, 0.0], vec![0.1, -0.2], vec![0.3, -0.2]];
    let t = Trajectory::sampled(waypoints.clone(), 0.5);
    assert!((t.duration_s() - 1.0).abs() < 1e-12);
    for (k, w) in waypoints.iter().enumerate() {
        let q = t.sample(0.5 * k as f64).q;
        assert!(q.iter().zip(w).all(|(a, b)| (a - b).abs() < 1e-12), "waypoint {k}: {q:?}");
    }
    let half = t.sample(0.75);
    assert!((half.q[0] - 0.2).abs() < 1e-12 && (half.velocity[0] - 0.4).abs() < 1e-12, "{half:?}");
    assert_eq!(t.sample(5.0).q, waypoints[2]);
    // Too few waypoints or a step that is not positive: the trajectory stays where it ends.
    let still = Trajectory::sampled(vec![vec![1.0, 2.0]], 0.5);
    assert_eq!((still.duration_s(), still.sample(0.3).q), (0.0, vec![1.0, 2.0]));
    assert_eq!(Trajectory::sampled(waypoints.clone(), f64::NAN).duration_s(), 0.0);
}
