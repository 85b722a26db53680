//! Grasp decisions: the thesis's own numbers (fig. 4.6), grasp ranking and selection for the
//! steps of the example programs, and platform placement against eq. 3.1.

use skillasm::bayes::Gaussian1;
use skillasm::grasp::success::ParallelGripper1d;

/// Fig. 4.6: the best pre-touch configuration of the 1-D example reaches P(S) = 0.13 under
/// N(0, 0.3²) and 0.76 under N(0, 0.03²), wide open and centred on the posterior's mean.
#[test]
fn figure_4_6_optima() {
    let gripper = ParallelGripper1d { object_width_m: 0.2, max_opening_m: 0.4 };
    for (std, expected) in [(0.3, 0.13), (0.03, 0.76)] {
        let (u1, u2, p) = gripper.best_pre_touch(&Gaussian1 { mean: 0.0, std }, (-0.3, 0.3), 60);
        assert_eq!(format!("{p:.2}"), format!("{expected:.2}"), "std {std}: P(S) = {p}");
        assert!((u1 - 0.4).abs() < 1e-12 && u2.abs() < 1e-12, "std {std}: optimum at ({u1}, {u2})");
    }
    // A posterior off-centre moves the optimum with it.
    let (_, u2, _) = gripper.best_pre_touch(&Gaussian1 { mean: 0.05, std: 0.03 }, (-0.3, 0.3), 60);
    assert!((u2 - 0.05).abs() < 1e-12, "{u2}");
}

mod radio {
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use skillasm::assembly::tasks::{StepTask, replay};
    use skillasm::geom::{Iso3, Pt3};
    use skillasm::placement::platform::base_distance;
    use skillasm::placement::sample::Sampler;
    use skillasm::placement::select::{Poses, Verdict, select};
    use skillasm::placement::{PlacementOptions, StepScene, open_hand_values};
    use skillasm::robot::Robot;

    fn program() -> (skillasm::assembly::Assembly, Robot) {
        let mut checked = skillasm::pipeline::check_file(std::path::Path::new("programs/radio.asm"));
        let robot = checked.robot().expect("built-in robot");
        (checked.checked().expect("radio checks").clone(), robot)
    }

    pub fn start(robot: &Robot, asm: &skillasm::assembly::Assembly) -> Vec<f64> {
        let mut q = robot.chain_config(&robot.zero_values());
        let s = asm.world.as_ref().unwrap().robot_start;
        q[..3].copy_from_slice(&[s.xy_m[0], s.xy_m[1], s.yaw_rad]);
        q
    }

    /// The tool pose at `q`, by composing the URDF joint transforms link by link (not the
    /// chain's forward kinematics).
    fn tool_pose(robot: &Robot, q: &[f64]) -> Iso3 {
        let mut values = robot.zero_values();
        robot.set_chain_config(&mut values, q);
        robot.link_poses(&values)[robot.chain.arm.tip.0 as usize]
    }

    /// sqrt(det(J J^T)) of the arm by finite differences of the tool pose.
    fn manipulability_fd(robot: &Robot, q: &[f64]) -> f64 {
        let h = 1e-6;
        let n = q.len() - 3;
        let mut j = nalgebra::DMatrix::<f64>::zeros(6, n);
        let base = tool_pose(robot, q);
        for k in 0..n {
            let mut qp = q.to_vec();
            qp[3 + k] += h;
            let moved = tool_pose(robot, &qp);
            let dp = (moved.translation.vector - base.translation.vector) / h;
            let dr = (moved.rotation * base.rotation.inverse()).scaled_axis() / h;
            for r in 0..3 {
                j[(r, k)] = dp[r];
                j[(3 + r, k)] = dr[r];
            }
        }
        (&j * j.transpose()).determinant().max(0.0).sqrt()
    }

    /// Pinhole projection by hand: inside the image and the depth range.
    fn in_view(robot: &Robot, q: &[f64], point: &Pt3) -> bool {
        let mut values = robot.zero_values();
        robot.set_chain_config(&mut values, q);
        let poses = robot.link_poses(&values);
        robot.cameras.iter().filter(|c| c.name == "head").all(|c| {
            let p = poses[c.link.0 as usize].inverse_transform_point(point);
            let (u, v) = (c.fx * p.x / p.z + c.cx, c.fy * p.y / p.z + c.cy);
            p.z >= c.range_m.0
                && p.z <= c.range_m.1
                && (0.0..=f64::from(c.width_px)).contains(&u)
                && (0.0..=f64::from(c.height_px)).contains(&v)
        })
    }

    /// What a configuration must satisfy: the tool at `pose`, `point` in the head camera's
    /// view, and, at the place, the part held with the tool at `held`.
    struct Expected<'a> {
        pose: &'a Iso3,
        point: &'a Pt3,
        held: Option<Iso3>,
    }

    fn check_constraints(
        robot: &Robot,
        asm: &skillasm::assembly::Assembly,
        task: &StepTask,
        q: &[f64],
        expected: &Expected,
        options: &PlacementOptions,
    ) {
        let Expected { pose, point, held } = expected;
        let at = tool_pose(robot, q);
        assert!((at.translation.vector - pose.translation.vector).norm() < 1e-4, "g(c) = p: {at} vs {pose}");
        assert!(at.rotation.angle_to(&pose.rotation) < 1e-3);
        assert!(manipulability_fd(robot, q) >= options.min_manipulability * 0.99, "manip(c) >= eps");
        assert!(in_view(robot, q, point), "proj(p, c) <= w");
        for (i, l) in robot.chain.arm.joints.iter().enumerate() {
            let limits = robot.joint(l.joint).limits;
            assert!(q[3 + i] >= limits.lower - 1e-9 && q[3 + i] <= limits.upper + 1e-9);
        }
        let scene = StepScene::new(robot, asm, task).unwrap();
        let scene = match held {
            None => scene.at_pick(robot),
            Some(object_from_tcp) => scene.at_place(robot, object_from_tcp),
        };
        let mut values = open_hand_values(robot);
        robot.set_chain_config(&mut values, q);
        let mut checker = scene.checker(robot);
        let contact = checker.first_contact(&values);
        assert!(contact.is_none(), "collision: {:?}", contact.map(|c| checker.describe(&c)));
    }

    /// Every step of the radio: a grasp is chosen, and both platform locations satisfy every
    /// constraint of eq. 3.1, checked here without the library's own checks.
    #[test]
    fn every_step_gets_locations_that_satisfy_eq_3_1() {
        let (asm, robot) = program();
        let tasks = replay(&asm).unwrap();
        assert_eq!(tasks.len(), 6);
        let options = PlacementOptions::default();
        let mut sampler = Sampler::new(&robot, &options).unwrap();
        let start = start(&robot, &asm);
        for task in &tasks {
            let selection = select(&mut sampler, &asm, task, &start).unwrap();
            let (index, flipped, plan) = selection
                .chosen
                .clone()
                .unwrap_or_else(|| panic!("step {}: no grasp chosen: {:?}", task.step.number(), selection.evaluated));
            let ty = asm.part_type(asm.owner(task.picked)).unwrap();
            let grasp = &ty.grasps[index];
            let first_feasible =
                selection.evaluated.iter().find(|c| matches!(c.verdict, Verdict::Feasible { .. })).unwrap();
            assert_eq!(first_feasible.ranked.index, index, "the first feasible grasp in ranked order is chosen");
            let poses = Poses::of(task, grasp, flipped);
            let at_pick = Expected { pose: &poses.world_from_tcp_pick, point: &poses.p3, held: None };
            check_constraints(&robot, &asm, task, &plan.pick, &at_pick, &options);
            let at_place = Expected {
                pose: &poses.world_from_tcp_place,
                point: &poses.p4,
                held: Some(grasp.object_from_tcp(flipped)),
            };
            check_constraints(&robot, &asm, task, &plan.place, &at_place, &options);
            let d = base_distance(&plan.pick, &plan.place);
            assert!((d - plan.cost).abs() < 1e-12);
            // Alg. 2 against ten times as many blind samples on both sides, same grasp.
            let step_scene = StepScene::new(&robot, &asm, task).unwrap();
            let (pick_scene, place_scene) =
                (step_scene.at_pick(&robot), step_scene.at_place(&robot, &grasp.object_from_tcp(flipped)));
            let (pick, place) = poses.constraints(&pick_scene, &place_scene);
            let mut blind = Sampler::new(&robot, &PlacementOptions { use_database: false, ..options.clone() }).unwrap();
            let mut rng = StdRng::seed_from_u64(99 + u64::from(task.step.0));
            let draws = 10 * options.samples / 2;
            let picks: Vec<_> = (0..draws).filter_map(|_| blind.sample(&pick, &start, &mut rng).ok()).collect();
            let places: Vec<_> = (0..draws).filter_map(|_| blind.sample(&place, &start, &mut rng).ok()).collect();
            let brute = picks
                .iter()
                .flat_map(|a| places.iter().map(move |b| base_distance(a, b)))
                .fold(f64::INFINITY, f64::min);
            assert!(
                plan.cost <= brute + 0.02,
                "step {}: Alg. 2 cost {:.3}, {} x {} blind samples {:.3}",
                task.step.number(),
                plan.cost,
                picks.len(),
                places.len(),
                brute
            );
        }
    }
}
