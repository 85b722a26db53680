//! The robot model and IK: kinematics properties, robots the project did not write for
//! itself, broken robot descriptions (golden diagnostics), and IK that fails cleanly.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::diag::{Code, SourceMap, render_text};
use skillasm::kinematics::bench::{random_config, random_rotation};
use skillasm::kinematics::{
    Budget, CameraAxis, Cost, IkDatabase, IkOptions, JointLimitAvoidance, Manipulability, Mode, Solver, Tolerance,
    pose_error,
};
use skillasm::robot::{self, LoadOptions, Robot, base_command, manipulability, virtual_velocity};
use std::path::{Path, PathBuf};

mod golden;

/// Eq. 5.8's gradient of a link-distance cost at `q` against central differences of its
/// value (to 1e-4 of 1 + the slope), and the base's entries under `base_tolerance`: moving the
/// whole robot changes no distance between its links.
fn assert_distance_gradient(cost: &dyn Cost, chain: &skillasm::robot::WholeBodyChain, q: &[f64], base_tolerance: f64) {
    let frames = chain.frames(q);
    let mut grad = vec![0.0; q.len()];
    cost.gradient(chain, q, &frames, &mut grad);
    for i in 0..q.len() {
        let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
        plus[i] += 1e-5;
        minus[i] -= 1e-5;
        let central = (cost.value(chain, &plus, &frames) - cost.value(chain, &minus, &frames)) / 2e-5;
        assert!((grad[i] - central).abs() < 1e-4 * (1.0 + central.abs()), "{i}: {} vs {central}", grad[i]);
        if i < 3 {
            assert!(grad[i].abs() < base_tolerance, "moving the whole robot changes no link distance");
        }
    }
}

fn builtin() -> Robot {
    let mut sources = SourceMap::new();
    let (robot, diagnostics) = robot::load_builtin(&mut sources);
    assert!(diagnostics.is_empty(), "{}", render_text(&diagnostics, &sources));
    robot.expect("the built-in robot loads")
}

fn load(path: &str, package_paths: &[&str]) -> Robot {
    let mut sources = SourceMap::new();
    let options = LoadOptions { package_paths: package_paths.iter().map(PathBuf::from).collect() };
    let (robot, diagnostics) = robot::load(Path::new(path), &options, &mut sources);
    let errors: Vec<_> = diagnostics.iter().filter(|d| d.is_error()).cloned().collect();
    assert!(errors.is_empty(), "{}", render_text(&errors, &sources));
    robot.unwrap_or_else(|| panic!("{path} loads"))
}

/// The robots of the tests: the built-in one, its SDH variant, and three written in other
/// conventions (a six-axis arm with rpy origins, skewed axes with a prismatic and a
/// continuous joint, collision meshes through package://).
fn robots() -> Vec<(&'static str, Robot)> {
    vec![
        ("built-in", builtin()),
        ("sdh", load("robots/default/robot_sdh.yaml", &[])),
        ("six_axis", load("tests/data/robot/ok/six_axis.yaml", &[])),
        ("skewed", load("tests/data/robot/ok/skewed.yaml", &[])),
        ("demo_arm", load("tests/data/robot/pkg/demo_arm/robot.yaml", &["tests/data/robot/packages"])),
    ]
}

const ATTEMPTS: Budget = Budget::Attempts(60);

#[test]
fn fk_of_ik_lands_on_the_target() {
    for (name, robot) in robots() {
        let chain = &robot.chain;
        let mut solver = Solver::new(chain);
        let mut rng = StdRng::seed_from_u64(11);
        let start: Vec<f64> = vec![0.0; chain.dof()];
        for mode in [Mode::ArmOnly, Mode::BaseOnly, Mode::WholeBody] {
            let options = IkOptions { mode, budget: ATTEMPTS, ..IkOptions::default() };
            let mut solved = 0;
            let trials = 60;
            for _ in 0..trials {
                let truth = random_config(chain, mode, &start, &mut rng);
                let target = chain.tip(&truth);
                match solver.solve(&target, &start, &options, &[], &mut rng) {
                    Ok(s) => {
                        let (dp, dr) = pose_error(&target, &chain.tip(&s.q));
                        assert!(
                            dp.norm() <= 1e-5 && dr.norm() <= 1e-4,
                            "{name}: reported converged but misses by {dp:?} {dr:?}"
                        );
                        for (i, v) in s.q.iter().enumerate() {
                            assert!(v.is_finite());
                            assert!(
                                chain.wraps(i) || chain.limits(i).contains(*v),
                                "{name}: coordinate {i} at {v} is outside its limits"
                            );
                            if !mode.moves(i) {
                                assert_eq!(*v, start[i], "{name}: {mode:?} moved coordinate {i}");
                            }
                        }
                        solved += 1;
                    }
                    Err(f) => assert!(f.best.iter().all(|v| v.is_finite())),
                }
            }
            // Six joints reach any reachable pose; fewer (the five-joint demo arm) most.
            let needed = if chain.arm.joints.len() >= 6 || mode == Mode::BaseOnly { trials } else { trials * 9 / 10 };
            assert!(solved >= needed, "{name} {mode:?}: {solved} of {trials} reachable targets solved");
        }
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    for (name, robot) in robots() {
        let chain = &robot.chain;
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..20 {
            let q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
            let j = chain.jacobian(&q);
            let h = 1e-6;
            for i in 0..chain.dof() {
                let (mut plus, mut minus) = (q.clone(), q.clone());
                plus[i] += h;
                minus[i] -= h;
                let (a, b) = (chain.tip(&plus), chain.tip(&minus));
                let dv = (a.translation.vector - b.translation.vector) / (2.0 * h);
                let dw = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * h);
                for r in 0..3 {
                    assert!((j[(r, i)] - dv[r]).abs() < 1e-5, "{name}: dv/dq{i} row {r}: {} vs {}", j[(r, i)], dv[r]);
                    assert!(
                        (j[(r + 3, i)] - dw[r]).abs() < 1e-5,
                        "{name}: dw/dq{i} row {r}: {} vs {}",
                        j[(r + 3, i)],
                        dw[r]
                    );
                }
            }
        }
    }
}

#[test]
fn manipulability_vanishes_at_a_singularity() {
    let robot = builtin();
    let chain = &robot.chain;
    // The arm stretched straight up: joints 1, 3, 5 and 7 share one axis.
    let stretched = vec![0.0; chain.dof()];
    let arm_jacobian = |q: &[f64]| chain.jacobian(q).columns(3, chain.dof() - 3).into_owned();
    assert!(manipulability(&arm_jacobian(&stretched)) < 1e-9);
    let bent: Vec<f64> = [0.0, 0.0, 0.0, 0.3, 0.8, -0.2, -1.2, 0.4, 0.9, 0.1].to_vec();
    assert!(manipulability(&arm_jacobian(&bent)) > 1e-3);
    // The base cannot lift the tip: stretched straight up, the whole body is singular too.
    assert!(manipulability(&chain.jacobian(&stretched)) < 1e-9);
}

#[test]
fn manipulability_gradient_matches_central_differences_and_ignores_the_base() {
    let cost = Manipulability { weight: 1.0 };
    let mut rng = StdRng::seed_from_u64(11);
    let mut compared = 0;
    for (name, robot) in robots() {
        let chain = &robot.chain;
        for _ in 0..50 {
            let mut q = random_config(chain, Mode::ArmOnly, &vec![0.0; chain.dof()], &mut rng);
            q[0] = rng.random_range(-3.0..3.0);
            q[1] = rng.random_range(-3.0..3.0);
            q[2] = rng.random_range(-3.0..3.0);
            let frames = chain.frames(&q);
            let mut grad = vec![0.0; q.len()];
            cost.gradient(chain, &q, &frames, &mut grad);
            if chain.dof() - 3 < 6 {
                // J J^T is singular: M is zero but for rounding, and so is its slope.
                assert!(cost.value(chain, &q, &frames).abs() < 1e-8, "{name}: M of a short arm");
                assert!(grad.iter().all(|g| *g == 0.0), "{name}: {grad:?}");
                continue;
            }
            let h = 1e-5;
            for i in 0..q.len() {
                let (mut plus, mut minus) = (q.clone(), q.clone());
                plus[i] += h;
                minus[i] -= h;
                let central = (cost.value(chain, &plus, &chain.frames(&plus))
                    - cost.value(chain, &minus, &chain.frames(&minus)))
                    / (2.0 * h);
                let scale = 1.0 + central.abs();
                assert!(
                    (grad[i] - central).abs() < 1e-5 * scale,
                    "{name}, coordinate {i}: {} against {central}",
                    grad[i]
                );
                compared += usize::from(central.abs() > 1e-3);
                if i < 3 {
                    assert!(
                        grad[i] == 0.0 && central.abs() < 1e-6,
                        "{name}: the base changes manipulability: {central}"
                    );
                }
            }
        }
    }
    assert!(compared > 500, "only {compared} slopes were not flat");
}

#[test]
fn one_frame_alone_is_bit_for_bit_the_frame_of_the_whole_chain() {
    let mut rng = StdRng::seed_from_u64(5);
    for (name, robot) in robots() {
        let chain = &robot.chain;
        for _ in 0..20 {
            let mut q = random_config(chain, Mode::ArmOnly, &vec![0.0; chain.dof()], &mut rng);
            q[..3].copy_from_slice(&[
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ]);
            let frames = chain.frames(&q);
            for after in 1..=chain.dof() {
                assert_eq!(chain.frame_after(&q, after), frames.after[after - 1], "{name}, after {after}");
            }
        }
    }
}

#[test]
fn base_velocity_map_round_trips() {
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..1000 {
        let theta = rng.random_range(-10.0..10.0);
        let qdot = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let back = virtual_velocity(theta, base_command(theta, qdot));
        for k in 0..3 {
            assert!((back[k] - qdot[k]).abs() < 1e-12);
        }
    }
    // Heading along world y: world x motion is a sideways (negative y) command.
    let c = base_command(std::f64::consts::FRAC_PI_2, [1.0, 0.0, 0.5]);
    assert!((c[0]).abs() < 1e-12 && (c[1] + 1.0).abs() < 1e-12 && (c[2] - 0.5).abs() < 1e-12);
}

#[test]
fn one_forward_kinematics_for_links_chain_and_attachments() {
    for (name, robot) in robots() {
        let chain = &robot.chain;
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..20 {
            let q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
            let mut values = robot.zero_values();
            robot.set_chain_config(&mut values, &q);
            assert_eq!(robot.chain_config(&values), q);
            let poses = robot.link_poses(&values);
            let frames = chain.frames(&q);
            let close = |a: &skillasm::geom::Iso3, b: &skillasm::geom::Iso3| {
                (a.translation.vector - b.translation.vector).norm() < 1e-9 && a.rotation.angle_to(&b.rotation) < 1e-9
            };
            assert!(close(&poses[chain.arm.tip.0 as usize], &frames.world_from_tip), "{name}: tip");
            for (link, pose) in poses.iter().enumerate() {
                let id = robot::LinkId(link as u32);
                if let Some(a) = chain.attachment(&robot, id) {
                    // Links off the chain behind movable joints are held at 0; compare only
                    // those whose path to the chain is fixed (or whose joints are at 0).
                    let attached = chain.attached_pose(&frames, &a);
                    let off_chain_moving = {
                        let mut l = id;
                        let mut moving = false;
                        while let Some(j) = robot.link(l).parent_joint {
                            let joint = robot.joint(j);
                            if chain.arm.joints.iter().any(|c| c.joint == j) {
                                break;
                            }
                            moving |= joint.kind.is_movable() && values.joints[j.0 as usize] != 0.0;
                            l = joint.parent;
                        }
                        moving
                    };
                    if !off_chain_moving {
                        assert!(close(&attached, pose), "{name}: attachment of {}", robot.links[link].name);
                    }
                }
            }
        }
    }
}

#[test]
fn unreachable_and_invalid_targets_fail_cleanly() {
    let robot = builtin();
    let chain = &robot.chain;
    let mut solver = Solver::new(chain);
    let mut rng = StdRng::seed_from_u64(1);
    let start = vec![0.0; chain.dof()];
    let options = IkOptions { mode: Mode::ArmOnly, budget: Budget::Attempts(5), ..IkOptions::default() };
    let far = skillasm::geom::Iso3::translation(10.0, 0.0, 1.0);
    let failure = solver.solve(&far, &start, &options, &[], &mut rng).expect_err("10 m is out of reach");
    assert!(failure.position_error_m > 8.0 && failure.position_error_m.is_finite());
    assert!(failure.best.iter().all(|v| v.is_finite()));
    assert!(!failure.invalid_input);
    assert!(failure.to_string().contains("misses by"));
    let nan = skillasm::geom::Iso3::translation(f64::NAN, 0.0, 1.0);
    let failure = solver.solve(&nan, &start, &options, &[], &mut rng).expect_err("NaN target");
    assert!(failure.invalid_input);
    assert!(failure.best.iter().all(|v| v.is_finite()));
    let failure =
        solver.solve(&chain.tip(&start), &[f64::INFINITY; 10], &options, &[], &mut rng).expect_err("bad seed");
    assert!(failure.invalid_input);
    let failure = solver.solve(&chain.tip(&start), &[0.0; 4], &options, &[], &mut rng).expect_err("short seed");
    assert!(failure.invalid_input);
}

#[test]
fn null_space_costs_are_lowered_without_leaving_the_target() {
    let robot = builtin();
    let chain = &robot.chain;
    let mut solver = Solver::new(chain);
    let mut rng = StdRng::seed_from_u64(21);
    let head = robot.cameras.iter().find(|c| c.name == "head").expect("head camera");
    let attachment = chain.attachment(&robot, head.link).expect("the head camera rides on the base");
    let start = vec![0.0; chain.dof()];
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Attempts(40), ..IkOptions::default() };
    let mut better = 0;
    for _ in 0..10 {
        let target = skillasm::geom::Iso3::from_parts(
            skillasm::geom::Vec3::new(rng.random_range(0.8..1.2), rng.random_range(-0.3..0.3), 0.85).into(),
            skillasm::geom::Rot3::from_axis_angle(&skillasm::geom::Vec3::y_axis(), std::f64::consts::PI),
        );
        let part = skillasm::geom::Pt3::from(target.translation.vector);
        let camera = CameraAxis { attachment, point: part, weight: 1.0 };
        let plain = solver.solve(&target, &start, &options, &[], &mut StdRng::seed_from_u64(1)).expect("reachable");
        let steered = solver
            .solve(&target, &start, &options, &[&camera], &mut StdRng::seed_from_u64(1))
            .expect("reachable with the camera cost");
        let (dp, dr) = pose_error(&target, &chain.tip(&steered.q));
        assert!(dp.norm() <= 1e-5 && dr.norm() <= 1e-4);
        let cost = |q: &[f64]| camera.value(chain, q, &chain.frames(q));
        if cost(&steered.q) < cost(&plain.q) {
            better += 1;
        }
    }
    assert!(better >= 8, "the camera cost was lowered in only {better} of 10 solves");

    // Eq. 5.10 near a limit: positive inside the soft band, zero in the middle, gradient away
    // from the limit.
    let limits = JointLimitAvoidance { alpha: 1.0, soft_fraction: 0.1 };
    let mut q = vec![0.0; chain.dof()];
    assert_eq!(limits.value(chain, &q, &chain.frames(&q)), 0.0);
    q[4] = chain.limits(4).upper - 0.01;
    let mut grad = vec![0.0; chain.dof()];
    limits.gradient(chain, &q, &chain.frames(&q), &mut grad);
    assert!(limits.value(chain, &q, &chain.frames(&q)) > 0.0 && grad[4] > 0.0);
}

#[test]
fn ik_database_returns_the_nearest_solution() {
    let robot = builtin();
    let chain = &robot.chain;
    let mut db = IkDatabase::new(0.1);
    let mut rng = StdRng::seed_from_u64(4);
    let mut stored = Vec::new();
    for _ in 0..300 {
        let q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
        let pose = chain.tip(&q);
        db.insert(pose, q.clone());
        stored.push((pose, q));
    }
    for (pose, q) in stored.iter().take(50) {
        assert_eq!(db.nearest(pose), Some(q.as_slice()));
    }
    let far =
        skillasm::geom::Iso3::from_parts(skillasm::geom::Vec3::new(50.0, 0.0, 0.0).into(), random_rotation(&mut rng));
    assert!(db.nearest(&far).is_none());
    assert!(db.random(&mut rng).is_some());
    let _ = Tolerance::default();
}

/// The gripper's squeeze and its fingers' mass: as the built-in sidecars write them, the
/// defaults when a sidecar leaves them out, and what a sidecar gives, in its units.
#[test]
fn gripper_force_and_finger_mass() {
    let values = |robot: &Robot| {
        let g = robot.gripper.as_ref().expect("a gripper");
        (g.max_force_n, g.finger_mass_kg)
    };
    assert_eq!(values(&builtin()), (20.0, 0.06));
    assert_eq!(values(&load("robots/default/robot_sdh.yaml", &[])), (20.0, 0.06));
    let defaults = load("tests/data/robot/ok/gripper_defaults.yaml", &[]);
    assert_eq!(values(&defaults), (robot::DEFAULT_MAX_FORCE_N, robot::DEFAULT_FINGER_MASS_KG));
    assert_eq!((robot::DEFAULT_MAX_FORCE_N, robot::DEFAULT_FINGER_MASS_KG), (20.0, 0.06));
    assert_eq!(values(&load("tests/data/robot/ok/strong_gripper.yaml", &[])), (80.0, 0.25));
}

/// Broken robot descriptions: every problem is a diagnostic naming the joint or link, at its
/// place in the URDF or the sidecar, and the robot does not load.
#[test]
fn broken_robots_golden() {
    let mut failures = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir("tests/data/robot/err")
        .expect("test data")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10);
    let mut seen = std::collections::HashSet::new();
    for file in files {
        let mut sources = SourceMap::new();
        let (robot, diagnostics) = robot::load(&file, &LoadOptions::default(), &mut sources);
        assert!(robot.is_none(), "{} should not load", file.display());
        assert!(diagnostics.iter().any(|d| d.is_error()));
        seen.extend(diagnostics.iter().map(|d| d.code));
        let rendered = render_text(&diagnostics, &sources);
        failures.extend(golden::mismatch(file.with_extension("stderr"), &rendered));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    for code in
        [Code::UrdfSyntax, Code::KinematicTree, Code::Chain, Code::JointDefinition, Code::Mesh, Code::UnknownName]
    {
        assert!(seen.contains(&code), "no broken robot produces {}", code.as_str());
    }
}

#[test]
fn package_paths_are_resolved() {
    let mut sources = SourceMap::new();
    let (without, diagnostics) =
        robot::load(Path::new("tests/data/robot/pkg/demo_arm/robot.yaml"), &LoadOptions::default(), &mut sources);
    assert!(without.is_none());
    let text = render_text(&diagnostics, &sources);
    assert!(text.contains("package `shared_meshes` was not found") && text.contains("link `tool`"), "{text}");
    let robot = load("tests/data/robot/pkg/demo_arm/robot.yaml", &["tests/data/robot/packages"]);
    let base = robot.link(robot.root);
    assert!(matches!(base.collisions[0].shape, skillasm::geom::shape::Shape::Mesh(_)));
    // The scale attribute shrinks the 30 cm link mesh to 24 cm.
    let upper = robot.link(robot.link_id("upper").unwrap());
    let height = upper.collisions[0].shape.width_along(&skillasm::geom::Vec3::z_axis());
    assert!((height - 0.24).abs() < 1e-6, "{height}");
}

#[test]
fn cameras_project_points_in_their_optical_frame() {
    let robot = builtin();
    let head = robot.cameras.iter().find(|c| c.name == "head").expect("head camera");
    let centre = head.project(&skillasm::geom::Pt3::new(0.0, 0.0, 2.0)).expect("in front");
    assert_eq!(centre, (320.0, 240.0));
    assert!(head.sees(&skillasm::geom::Pt3::new(0.1, -0.1, 1.0)));
    assert!(!head.sees(&skillasm::geom::Pt3::new(0.0, 0.0, -1.0)), "behind");
    assert!(!head.sees(&skillasm::geom::Pt3::new(0.0, 0.0, 0.1)), "nearer than the range");
    assert!(!head.sees(&skillasm::geom::Pt3::new(5.0, 0.0, 1.0)), "outside the image");
    // The head camera looks forward and down: a point on the floor in front is in view.
    let poses = robot.link_poses(&robot.zero_values());
    let world_from_camera = poses[head.link.0 as usize];
    let floor_point = world_from_camera.inverse_transform_point(&skillasm::geom::Pt3::new(1.5, 0.0, 0.0));
    assert!(head.sees(&floor_point), "{floor_point:?}");
}

/// Thesis sections 5.4.2-5.4.3: redundancy resolution (eq. 5.7) with the costs of eq. 5.8,
/// 5.10 and 5.11 on the built-in robot, and whole-body command allocation.
mod redundancy {
    use super::builtin;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use skillasm::control::redundancy::{
        AllocationOptions, ControlError, FingerCommand, FingerGroup, RedundancyOptions, SelfCollision, Twist, allocate,
        finger_command, gripper_joint_rates, resolve,
    };
    use skillasm::grasp::eigengrasp::Eigengrasp;
    use skillasm::kinematics::bench::random_config;
    use skillasm::kinematics::{Cost, JointLimitAvoidance, Manipulability, Mode};
    use skillasm::robot::{Robot, virtual_velocity};

    /// A stand-in for the planning scene's link distances: spheres of 8 cm about the
    /// origins of link pairs that can meet (hand and forearm against base and mast).
    fn sphere_distances(robot: &Robot) -> impl Fn(&[f64], &mut Vec<f64>) + '_ {
        let id = |name: &str| robot.link_id(name).unwrap_or_else(|| panic!("link {name}")).0 as usize;
        let pairs: Vec<(usize, usize)> = [
            ("gripper_palm", "base_link"),
            ("link6", "base_link"),
            ("gripper_palm", "mast_link"),
            ("link4", "mast_link"),
        ]
        .iter()
        .map(|(a, b)| (id(a), id(b)))
        .collect();
        move |q: &[f64], out: &mut Vec<f64>| {
            let mut values = robot.zero_values();
            robot.set_chain_config(&mut values, q);
            let poses = robot.link_poses(&values);
            out.clear();
            out.extend(
                pairs.iter().map(|&(a, b)| (poses[a].translation.vector - poses[b].translation.vector).norm() - 0.16),
            );
        }
    }

    fn random_twist(rng: &mut StdRng) -> Twist {
        Twist::from_fn(|r, _| if r < 3 { rng.random_range(-0.2..0.2) } else { rng.random_range(-0.5..0.5) })
    }

    /// Eq. 5.7: J q_dot = x_dot exactly away from singularities, the null-space part alone
    /// leaves the tool still, and a small step along it lowers the summed cost.
    #[test]
    fn the_tool_velocity_is_kept_while_the_null_space_lowers_the_cost() {
        let robot = builtin();
        let chain = &robot.chain;
        let limits = JointLimitAvoidance { alpha: 10.0, soft_fraction: 0.2 };
        let manipulability = Manipulability { weight: 1.0 };
        let collision = SelfCollision { distances: sphere_distances(&robot), activation_m: 0.9, weight: 1.0 };
        let costs: [&dyn Cost; 3] = [&limits, &manipulability, &collision];
        let total = |q: &[f64]| costs.iter().map(|c| c.value(chain, q, &chain.frames(q))).sum::<f64>();
        let mut rng = StdRng::seed_from_u64(17);
        let (mut exact, mut lowered) = (0, 0);
        for mode in [Mode::WholeBody, Mode::ArmOnly] {
            let options = RedundancyOptions { mode, ..RedundancyOptions::default() };
            for _ in 0..40 {
                let q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
                let x_dot = random_twist(&mut rng);
                let r = resolve(chain, &q, &x_dot, &costs, &options).expect("valid input");
                let j = chain.jacobian(&q);
                for k in (0..chain.dof()).filter(|&k| !mode.moves(k)) {
                    assert_eq!(r.q_dot[k], 0.0, "{mode:?} moved coordinate {k}");
                }
                if r.damping > 0.0 {
                    continue;
                }
                exact += 1;
                let miss = (&j * nalgebra::DVector::from_column_slice(&r.q_dot) - x_dot).amax();
                assert!(miss < 1e-9, "J q_dot misses x_dot by {miss}");
                let still = &j * nalgebra::DVector::from_column_slice(&r.null_space);
                assert!(still.amax() < 1e-9, "the null-space part moves the tool by {}", still.amax());
                let largest = r.null_space.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if largest < 1e-6 {
                    continue;
                }
                let step = 1e-4 / largest;
                let moved: Vec<f64> = q.iter().zip(&r.null_space).map(|(a, n)| a + step * n).collect();
                let (before, after) = (total(&q), total(&moved));
                assert!(after < before, "{mode:?}: the null-space step raised the cost from {before} to {after}");
                lowered += 1;
            }
        }
        assert!(exact >= 60 && lowered >= 60, "{exact} undamped, {lowered} lowered of 80");
    }

    /// Eq. 5.8's chain rule through numeric distance gradients against differences of the cost.
    #[test]
    fn the_self_collision_gradient_is_the_chain_rule_of_eq_5_8() {
        let robot = builtin();
        let chain = &robot.chain;
        let collision = SelfCollision { distances: sphere_distances(&robot), activation_m: 0.9, weight: 2.0 };
        let mut rng = StdRng::seed_from_u64(23);
        let mut active = 0;
        for _ in 0..30 {
            let q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
            active += usize::from(collision.value(chain, &q, &chain.frames(&q)) > 0.0);
            super::assert_distance_gradient(&collision, chain, &q, 1e-6);
        }
        assert!(active >= 20, "only {active} configurations had a pair within the activation distance");
    }

    /// Section 5.4.3: the base command is eq. 3.12 of the base's part, and maps back; the
    /// arm integrates over the cycle, clamped at its limits.
    #[test]
    fn allocation_round_trips_through_eq_3_12() {
        let robot = builtin();
        let chain = &robot.chain;
        let options = AllocationOptions { step_s: 0.01, pressure_threshold_kpa: 20.0 };
        let mut rng = StdRng::seed_from_u64(29);
        for _ in 0..200 {
            let mut q = random_config(chain, Mode::WholeBody, &vec![0.0; chain.dof()], &mut rng);
            q[2] = rng.random_range(-7.0..7.0);
            let q_dot: Vec<f64> = (0..chain.dof()).map(|_| rng.random_range(-1.0..1.0)).collect();
            let command = allocate(chain, &q, &q_dot, &[], &options).expect("valid input");
            let b = command.base;
            let back = virtual_velocity(q[2], [b.v_x_m_s, b.v_y_m_s, b.omega_rad_s]);
            for k in 0..3 {
                assert!((back[k] - q_dot[k]).abs() < 1e-12, "{k}: {} vs {}", back[k], q_dot[k]);
            }
            // Eq. 3.12 turns the world velocity into the base frame: same speed, same turn rate.
            assert!((b.v_x_m_s.hypot(b.v_y_m_s) - q_dot[0].hypot(q_dot[1])).abs() < 1e-12);
            assert_eq!(command.arm_positions_clamped.len(), chain.dof() - 3);
            for (i, p) in command.arm_positions_clamped.iter().enumerate() {
                let expected = chain.limits(3 + i).clamp(q[3 + i] + options.step_s * q_dot[3 + i]);
                assert_eq!(*p, expected);
            }
        }
        // At the upper limit, pushing further stays there.
        let mut q = vec![0.0; chain.dof()];
        q[4] = chain.limits(4).upper;
        let mut q_dot = vec![0.0; chain.dof()];
        q_dot[4] = 1.0;
        let command = allocate(chain, &q, &q_dot, &[], &options).expect("valid input");
        assert_eq!(command.arm_positions_clamped[1], chain.limits(4).upper);
    }

    #[test]
    fn a_closing_finger_stops_past_the_pressure_threshold() {
        let threshold = 20.0;
        let closing = |pressure_kpa| FingerGroup { alpha_rate_per_s: 0.5, pressure_kpa };
        assert_eq!(finger_command(&closing(5.0), threshold), FingerCommand::Move { alpha_rate_per_s: 0.5 });
        assert_eq!(finger_command(&closing(20.0), threshold), FingerCommand::Move { alpha_rate_per_s: 0.5 });
        assert_eq!(finger_command(&closing(20.5), threshold), FingerCommand::Stopped { pressure_kpa: 20.5 });
        // Opening is never stopped, so the gripper can let go.
        let opening = FingerGroup { alpha_rate_per_s: -0.5, pressure_kpa: 80.0 };
        assert_eq!(finger_command(&opening, threshold), FingerCommand::Move { alpha_rate_per_s: -0.5 });

        // Through allocation and eq. 4.18 to the joints: the stopped group's joints stand still.
        let robot = builtin();
        let chain = &robot.chain;
        let options = AllocationOptions { step_s: 0.01, pressure_threshold_kpa: threshold };
        let (q, q_dot) = (vec![0.0; chain.dof()], vec![0.0; chain.dof()]);
        let gripper = robot.gripper.as_ref().expect("the built-in robot has a gripper");
        let eigengrasp = Eigengrasp::of_type(gripper, "pinch").expect("the pinch grasp type");
        for (pressure, expected) in [(5.0, 0.5 * (0.0 - 0.05)), (30.0, 0.0)] {
            let command = allocate(chain, &q, &q_dot, &[closing(pressure)], &options).expect("valid input");
            let rates = gripper_joint_rates(&eigengrasp, &command.gripper).expect("one group");
            assert_eq!(rates.len(), 1);
            assert!((rates[0] - expected).abs() < 1e-12, "pressure {pressure}: {rates:?}");
        }
        assert!(matches!(gripper_joint_rates(&eigengrasp, &[]), Err(ControlError::WrongLength { .. })));
    }

    #[test]
    fn bad_input_is_an_error() {
        let robot = builtin();
        let chain = &robot.chain;
        let n = chain.dof();
        let options = RedundancyOptions::default();
        let mut q = vec![0.1; n];
        let x_dot = Twist::zeros();
        assert!(matches!(resolve(chain, &q[..4], &x_dot, &[], &options), Err(ControlError::WrongLength { .. })));
        q[5] = f64::NAN;
        assert!(matches!(resolve(chain, &q, &x_dot, &[], &options), Err(ControlError::NotFinite { what: "q", .. })));
        q[5] = 0.1;
        let nan_twist = Twist::from_element(f64::NAN);
        assert!(matches!(resolve(chain, &q, &nan_twist, &[], &options), Err(ControlError::NotFinite { .. })));
        let bad = RedundancyOptions { max_damping: 0.0, ..options };
        assert!(matches!(
            resolve(chain, &q, &x_dot, &[], &bad),
            Err(ControlError::BadOption { name: "max_damping", .. })
        ));
        // At the stretched singularity the inverse is damped, not infinite.
        let stretched = vec![0.0; n];
        let r = resolve(chain, &stretched, &Twist::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0), &[], &options).expect("damped");
        assert!(r.damping > 0.0 && r.q_dot.iter().all(|v| v.is_finite()));
        let allocation = AllocationOptions { step_s: 0.0, pressure_threshold_kpa: 1.0 };
        assert!(matches!(
            allocate(chain, &q, &q, &[], &allocation),
            Err(ControlError::BadOption { name: "step_s", .. })
        ));
        let allocation = AllocationOptions { step_s: 0.01, ..allocation };
        let nan_finger = FingerGroup { alpha_rate_per_s: f64::NAN, pressure_kpa: 0.0 };
        assert!(matches!(allocate(chain, &q, &q, &[nan_finger], &allocation), Err(ControlError::NotFinite { .. })));
    }
}

/// Thesis eq. 5.8 on the real planning scene: the self-collision distances of the built-in
/// robot's `planning::Scene` (parry between its link shapes), and redundancy resolution that
/// lowers the self-collision cost they give.
mod scene_self_distances {
    use super::builtin;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use skillasm::control::redundancy::{LinkDistances, RedundancyOptions, SelfCollision, Twist, resolve};
    use skillasm::kinematics::{Cost, Mode};
    use skillasm::placement::open_hand_values;
    use skillasm::planning::{Contact, Entity, Scene, SceneSelfDistances};
    use skillasm::robot::{LinkId, Robot};

    /// The arm's seven joints bent so that the forearm folds back over the shoulder and the
    /// hand comes back beside the mast and the head, 4 to 5 cm from them, touching nothing.
    const FOLDED: [f64; 7] = [0.0, 0.5, 0.0, 2.0, 0.0, 1.0, 0.0];
    /// Folded the other way, deep into the mast.
    const INTO_THE_MAST: [f64; 7] = [0.0, -1.5, 0.0, -2.0, 0.0, -1.5, 0.0];

    fn whole_body(robot: &Robot, base: [f64; 3], arm: &[f64; 7]) -> Vec<f64> {
        let mut q = base.to_vec();
        q.extend_from_slice(arm);
        assert_eq!(q.len(), robot.chain.dof());
        q
    }

    fn distance_of(robot: &Robot, scene: &Scene, q: &[f64], a: &str, b: &str) -> f64 {
        let id = |name: &str| robot.link_id(name).unwrap_or_else(|| panic!("link {name}"));
        let (a, b) = (id(a).min(id(b)), id(a).max(id(b)));
        let adapter = SceneSelfDistances::new(robot, scene, open_hand_values(robot));
        let k = adapter.pairs().iter().position(|&p| p == (a, b)).expect("a checked pair");
        let mut out = Vec::new();
        adapter.distances(q, &mut out);
        out[k]
    }

    /// CP is exactly the link pairs with shapes that the scene does not allow to touch, in
    /// increasing order; at the zero configuration every one is apart, some by distances
    /// worked out by hand from the URDF.
    #[test]
    fn the_pairs_are_the_checked_ones_and_all_apart_at_zero() {
        let robot = builtin();
        let scene = Scene::new(&robot);
        let pairs = scene.self_pairs();
        let mut checker = scene.checker(&robot);
        assert_eq!(checker.self_pairs(), pairs);
        assert!(pairs.windows(2).all(|w| w[0] < w[1]), "the pairs are sorted and distinct");
        let shaped: Vec<LinkId> = (0..robot.links.len())
            .map(|i| LinkId(i as u32))
            .filter(|&l| !robot.link(l).collisions.is_empty())
            .collect();
        for (k, &a) in shaped.iter().enumerate() {
            for &b in &shaped[k + 1..] {
                let allowed = scene.is_allowed(Entity::Link(a), Entity::Link(b));
                assert_eq!(pairs.contains(&(a, b)), !allowed, "{} and {}", robot.link(a).name, robot.link(b).name);
            }
        }
        for (a, b) in [("link1", "link2"), ("link6", "link7"), ("finger_left", "finger_right"), ("base_link", "link1")]
        {
            let (a, b) = (robot.link_id(a).expect("link"), robot.link_id(b).expect("link"));
            assert!(!pairs.contains(&(a.min(b), a.max(b))), "joined links are not measured");
        }

        let values = open_hand_values(&robot);
        let mut out = Vec::new();
        checker.self_distances(&values, &mut out);
        assert_eq!(out.len(), pairs.len());
        for (&(a, b), d) in pairs.iter().zip(&out) {
            assert!(d.is_finite() && *d > 0.0, "{} and {} at {d}", robot.link(a).name, robot.link(b).name);
        }
        assert_eq!(checker.first_contact(&values), None);
        // Same buffer again: refilled in place, not reallocated.
        let before = out.as_ptr();
        checker.self_distances(&values, &mut out);
        assert_eq!(out.as_ptr(), before);

        // The arm stands upright at x = 0.2 m on the pedestal (top at 0.55 m); link2's
        // cylinder (radius 0.065 m) starts at z = 0.8605 m; the mast's face is at x = -0.15 m;
        // the base's box top at 0.3 m.
        let zero = vec![0.0; robot.chain.dof()];
        for (a, b, expected) in [
            ("mast_link", "link2", 0.2 - 0.065 + 0.15),
            ("pedestal_link", "link2", 0.8605 - 0.55),
            ("base_link", "link2", 0.8605 - 0.3),
        ] {
            let d = distance_of(&robot, &scene, &zero, a, b);
            assert!((d - expected).abs() < 1e-9, "{a} to {b}: {d} vs {expected}");
        }
        let adapter = SceneSelfDistances::new(&robot, &scene, values);
        let mut through = Vec::new();
        adapter.distances(&zero, &mut through);
        assert_eq!(through, out, "the adapter measures what the checker does");
    }

    /// Folding the arm brings the hand toward the base's rigid body (base, mast, head,
    /// pedestal); moving the whole robot changes no distance; folded into the mast, the pair
    /// the collision checker reports touching is at distance 0.
    #[test]
    fn the_distances_shrink_as_the_arm_folds_toward_the_base() {
        let robot = builtin();
        let scene = Scene::new(&robot);
        let adapter = SceneSelfDistances::new(&robot, &scene, open_hand_values(&robot));
        let base_body = robot.rigid_group(robot.root);
        let hand = robot.rigid_group(robot.chain.arm.tip);
        let hand_to_base = |out: &[f64]| {
            adapter
                .pairs()
                .iter()
                .zip(out)
                .filter(|((a, b), _)| base_body.contains(a) && hand.contains(b))
                .map(|(_, d)| *d)
                .fold(f64::INFINITY, f64::min)
        };
        let (mut upright, mut folded) = (Vec::new(), Vec::new());
        adapter.distances(&whole_body(&robot, [0.0; 3], &[0.0; 7]), &mut upright);
        adapter.distances(&whole_body(&robot, [0.0; 3], &FOLDED), &mut folded);
        let (from, to) = (hand_to_base(&upright), hand_to_base(&folded));
        assert!(from > 0.35 && to < 0.1 && to > 0.0, "the hand comes from {from} m to {to} m of the base");
        assert!(folded.iter().all(|d| *d > 0.0), "folded, nothing touches");
        let mast_palm = |q: &[f64]| distance_of(&robot, &scene, q, "mast_link", "gripper_palm");
        let halfway: Vec<f64> = FOLDED.iter().map(|v| 0.5 * v).collect();
        let halfway = whole_body(&robot, [0.0; 3], &halfway.try_into().expect("seven joints"));
        let steps = [whole_body(&robot, [0.0; 3], &[0.0; 7]), halfway, whole_body(&robot, [0.0; 3], &FOLDED)];
        let along: Vec<f64> = steps.iter().map(|q| mast_palm(q)).collect();
        assert!(along.windows(2).all(|w| w[1] < w[0]), "palm to mast along the fold: {along:?}");

        let mut moved = Vec::new();
        adapter.distances(&whole_body(&robot, [1.0, -2.0, 0.7], &FOLDED), &mut moved);
        for (m, f) in moved.iter().zip(&folded) {
            assert!((m - f).abs() < 1e-9, "moving the whole robot changed a distance: {m} vs {f}");
        }

        let q = whole_body(&robot, [0.0; 3], &INTO_THE_MAST);
        let mut values = open_hand_values(&robot);
        robot.set_chain_config(&mut values, &q);
        let mut checker = scene.checker(&robot);
        let Some(Contact { a: Entity::Link(a), b: Entity::Link(b) }) = checker.first_contact(&values) else {
            panic!("folded into the mast, two links touch");
        };
        let mut into = Vec::new();
        adapter.distances(&q, &mut into);
        let k = adapter.pairs().iter().position(|&p| p == (a.min(b), a.max(b))).expect("a checked pair touches");
        assert_eq!(into[k], 0.0);
        assert!(into.iter().all(|d| *d >= 0.0));
    }

    /// Configurations about the folded one, seeded, none touching.
    fn near_folded(robot: &Robot, scene: &Scene, count: usize, seed: u64) -> Vec<Vec<f64>> {
        let adapter = SceneSelfDistances::new(robot, scene, open_hand_values(robot));
        let mut rng = StdRng::seed_from_u64(seed);
        let mut out = Vec::new();
        let mut found = Vec::new();
        while found.len() < count {
            let base = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-3.0..3.0)];
            let arm = FOLDED.map(|v| v + rng.random_range(-0.3..0.3));
            let q = whole_body(robot, base, &arm);
            adapter.distances(&q, &mut out);
            if out.iter().all(|d| *d > 1e-3) {
                found.push(q);
            }
        }
        found
    }

    /// Eq. 5.8's chain rule through numeric gradients of parry's distances against
    /// differences of the cost itself.
    #[test]
    fn the_scene_self_collision_gradient_is_the_chain_rule_of_eq_5_8() {
        let robot = builtin();
        let chain = &robot.chain;
        let scene = Scene::new(&robot);
        let collision = SelfCollision {
            distances: SceneSelfDistances::new(&robot, &scene, open_hand_values(&robot)),
            activation_m: 0.15,
            weight: 2.0,
        };
        let mut active = 0;
        for q in near_folded(&robot, &scene, 12, 31) {
            active += usize::from(collision.value(chain, &q, &chain.frames(&q)) > 0.0);
            // The base's entries to the accuracy of parry's distances between curved shapes
            // (~1e-9 m).
            super::assert_distance_gradient(&collision, chain, &q, 1e-5);
        }
        assert!(active >= 10, "only {active} of 12 configurations had a pair within the activation distance");
    }

    /// Eq. 5.7 with the scene's self-collision cost: J q_dot = x_dot, the null-space part
    /// leaves the tool still, and a step along it lowers the cost; holding the tool still
    /// for a while moves the arm away from the mast.
    #[test]
    fn redundancy_resolution_lowers_the_scene_self_collision_cost() {
        let robot = builtin();
        let chain = &robot.chain;
        let scene = Scene::new(&robot);
        let collision = SelfCollision {
            distances: SceneSelfDistances::new(&robot, &scene, open_hand_values(&robot)),
            activation_m: 0.15,
            weight: 2.0,
        };
        let costs: [&dyn Cost; 1] = [&collision];
        let cost = |q: &[f64]| collision.value(chain, q, &chain.frames(q));
        let options = RedundancyOptions { mode: Mode::WholeBody, ..RedundancyOptions::default() };
        let mut rng = StdRng::seed_from_u64(37);
        for q in near_folded(&robot, &scene, 2, 41) {
            let x_dot =
                Twist::from_fn(|r, _| if r < 3 { rng.random_range(-0.2..0.2) } else { rng.random_range(-0.5..0.5) });
            let r = resolve(chain, &q, &x_dot, &costs, &options).expect("valid input");
            assert_eq!(r.damping, 0.0, "away from singularities");
            let j = chain.jacobian(&q);
            let miss = (&j * nalgebra::DVector::from_column_slice(&r.q_dot) - x_dot).amax();
            assert!(miss < 1e-9, "J q_dot misses x_dot by {miss}");
            let still = (&j * nalgebra::DVector::from_column_slice(&r.null_space)).amax();
            assert!(still < 1e-9, "the null-space part moves the tool by {still}");
            let largest = r.null_space.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(largest > 1e-6, "the cost is active here, so the null space moves");
            let step = 1e-4 / largest;
            let moved: Vec<f64> = q.iter().zip(&r.null_space).map(|(a, n)| a + step * n).collect();
            let (before, after) = (cost(&q), cost(&moved));
            assert!(after < before, "the null-space step raised the cost from {before} to {after}");
        }

        // The tool held still (x_dot = 0) for 0.5 s at 100 Hz: the cost falls every cycle and
        // the tool drifts by the integration error only.
        let mut q = whole_body(&robot, [0.0; 3], &FOLDED);
        let (start_cost, start_tip) = (cost(&q), chain.tip(&q));
        let mut last = start_cost;
        for _ in 0..50 {
            let r = resolve(chain, &q, &Twist::zeros(), &costs, &options).expect("valid input");
            q.iter_mut().zip(&r.q_dot).for_each(|(a, v)| *a += 0.01 * v);
            let now = cost(&q);
            assert!(now < last, "the cost rose from {last} to {now}");
            last = now;
        }
        let drift = (chain.tip(&q).translation.vector - start_tip.translation.vector).norm();
        assert!(last < 0.8 * start_cost, "the cost fell only from {start_cost} to {last}");
        assert!(drift < 1e-3, "the tool drifted {drift} m");
    }
}
