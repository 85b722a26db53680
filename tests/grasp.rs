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
        /// The grasp held at the place: the tool in the part's frame, the fingers' width.
        held: Option<(Iso3, f64)>,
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
            Some((object_from_tcp, width_m)) => scene.at_place(robot, object_from_tcp, *width_m),
        };
        let mut values = open_hand_values(robot);
        robot.set_chain_config(&mut values, q);
        let mut checker = scene.checker(robot);
        let contact = checker.first_contact(&values);
        assert!(contact.is_none(), "collision: {:?}", contact.map(|c| checker.describe(&c)));
        if held.is_some() {
            // The hand, closed on the part, keeps its clearance from what it may not touch.
            let clearance = checker.clearance(&values);
            assert!(clearance >= skillasm::placement::HAND_CLEARANCE_M, "{clearance} m from something");
        }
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
                held: Some((grasp.object_from_tcp(flipped), grasp.width_m)),
            };
            check_constraints(&robot, &asm, task, &plan.place, &at_place, &options);
            let d = base_distance(&plan.pick, &plan.place);
            assert!((d - plan.cost).abs() < 1e-12);
            // Alg. 2 against ten times as many blind samples on both sides, same grasp.
            let step_scene = StepScene::new(&robot, &asm, task).unwrap();
            let (pick_scene, place_scene) = (
                step_scene.at_pick(&robot),
                step_scene.at_place(&robot, &grasp.object_from_tcp(flipped), grasp.width_m),
            );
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

/// Thesis section 5.5.2: grasp synthesis for a circle known through a Gaussian posterior
/// (eq. 5.15, fig. 5.11), on the conditional model of section 4.4.3.
mod circle {
    use nalgebra::{Matrix3, Point2};
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use skillasm::grasp::criteria::SuccessModel;
    use skillasm::synthesis::circle::{
        Circle, CircleError, CircleModel, CirclePosterior, CircleSuccess, FingerPair, Infeasible, IntegrationGrid,
        NelderMeadOptions, ParallelGripper2d, SynthesisOptions, Tipping, conditional_success, marginal_success,
        synthesize,
    };

    fn model() -> CircleModel {
        CircleModel {
            gripper: ParallelGripper2d { max_opening_m: 0.1, fingertip_radius_m: 0.005 },
            criteria: SuccessModel::default(),
            tipping: None,
        }
    }

    /// Fig. 5.11's posterior as read in `synthesis::circle`: radius 1 cm at the origin,
    /// standard deviations 1 cm, x-y correlation 0.8.
    fn fig_5_11() -> CirclePosterior {
        CirclePosterior::from_deviations([0.0, 0.0, 0.01], [0.01; 3], 0.8).expect("a valid posterior")
    }

    /// Fig. 5.11: the thesis reports P(S) = 0.449 with parameters it calls conservative and
    /// does not list. With this model's (a 10 cm opening, 5 mm fingertips, the criteria's
    /// defaults) the optimum scores 0.481 on a fine grid, and 0.405 if the 16% of the box at
    /// r <= 0 counted as failure instead of being truncated. The bands hold ours with room
    /// for the coarse search grid's optimum (it moves the fine value by under 0.005 between 10
    /// and 30 nodes), and the thesis's value lies between our two readings; the literal
    /// covariance (10 cm deviations) would give about 0.01. Whatever the parameters, the optimum
    /// must respect the posterior's symmetries: centred on the mean, closing along the major
    /// axis of the position's covariance (45 degrees, where the offset across the closing
    /// line varies least), both fingers equally far out.
    #[test]
    fn figure_5_11_optimum() {
        let model = model();
        let options = SynthesisOptions { nodes_per_axis: 12, ..SynthesisOptions::default() };
        let posterior = fig_5_11();
        let found = synthesize(&model, &posterior, &options).expect("valid input");
        // The search grid's value is biased up: the optimizer tucks fingers between nodes.
        let fine = IntegrationGrid::new(&posterior, 40).expect("valid grid");
        let p = marginal_success(&model, &fine, &found.best).expect("valid input");
        assert!((0.44..=0.52).contains(&p), "P(S) = {p}");
        assert!(found.probability >= p - 0.01, "search grid {} vs fine {p}", found.probability);
        let unconditioned = p * fine.physical_fraction();
        assert!((0.37..=0.44).contains(&unconditioned), "{unconditioned}");
        let best = found.best;
        let mid = best.midpoint();
        assert!(mid.coords.norm() < 0.002, "centred: {mid}");
        let axis_deg = best.closing_rad().to_degrees().rem_euclid(180.0);
        assert!((axis_deg - 45.0).abs() < 5.0, "closing along {axis_deg} deg");
        let (l, r) = (best.left.coords.norm(), best.right.coords.norm());
        assert!((l - r).abs() < 0.002, "fingers {l} and {r} from the mean");
        let opening = best.opening_m(&model.gripper);
        assert!(opening <= model.gripper.max_opening_m + 1e-12 && opening > 0.06, "opening {opening}");
    }

    #[test]
    fn a_finger_inside_the_circle_fails() {
        let model = model();
        let circle = Circle { center: Point2::new(0.01, -0.02), radius_m: 0.02 };
        let rho = model.gripper.fingertip_radius_m;
        let mut rng = StdRng::seed_from_u64(5);
        for _ in 0..200 {
            let angle = rng.random_range(0.0..std::f64::consts::TAU);
            let half = circle.radius_m + rho + rng.random_range(0.0..0.02);
            let mut fingers = FingerPair::centred(circle.center, angle, half);
            let outside = conditional_success(&model, &circle, &fingers).expect("valid input");
            assert!(outside.probability() > 0.0, "{outside:?}");
            // The left fingertip pushed in, by up to the whole radius.
            let depth = rng.random_range(1e-6..circle.radius_m);
            let inward = (circle.center - fingers.left).normalize();
            fingers.left += inward * (half - circle.radius_m - rho + depth);
            let inside = conditional_success(&model, &circle, &fingers).expect("valid input");
            assert!(
                matches!(inside, CircleSuccess::Infeasible(Infeasible::FingerInside { finger: 0, .. })),
                "{inside:?}"
            );
            assert_eq!(inside.probability(), 0.0);
        }
    }

    /// The experiment's paper rolls (12 cm tall, pushed 9 cm up, table friction 0.5): how far
    /// a push may carry them, and the pinch that pushes a small one over.
    #[test]
    fn a_light_roll_pushed_past_its_tipping_point_fails() {
        let tipping = Tipping { height_m: 0.12, push_height_m: 0.09, friction: 0.5 };
        // 2r (1 - cos t) + h sin t with t = atan(2r / H), worked out by hand.
        for (r, limit) in [(0.01, 0.015068), (0.02, 0.030513), (0.03, 0.046584)] {
            let got = tipping.push_limit_m(r);
            assert!((got - limit).abs() < 1e-6, "r {r}: {got}");
        }
        // A roll wider than mu h slides however far it is pushed.
        assert_eq!(tipping.push_limit_m(0.05), f64::INFINITY);
        // A 2 cm roll, the left fingertip 1 cm off its surface and the right one 5 cm: closing
        // at equal speeds the left one pushes it 2 cm, past the 1.5 cm that tips it.
        let light = CircleModel { tipping: Some(tipping), ..model() };
        let circle = Circle { center: Point2::origin(), radius_m: 0.01 };
        let rho = light.gripper.fingertip_radius_m;
        let x = |gap: f64| circle.radius_m + rho + gap;
        let fingers = FingerPair::from_coordinates([-x(0.01), 0.0, x(0.05), 0.0]);
        assert!(conditional_success(&model(), &circle, &fingers).expect("valid input").probability() > 0.0);
        let pushed = conditional_success(&light, &circle, &fingers).expect("valid input");
        assert!(
            matches!(pushed, CircleSuccess::Infeasible(Infeasible::KnocksOver { push_m, .. }) if (push_m - 0.02).abs() < 1e-9),
            "{pushed:?}"
        );
        // Centred, the same opening holds it.
        let centred = FingerPair::from_coordinates([-x(0.03), 0.0, x(0.03), 0.0]);
        assert!(conditional_success(&light, &circle, &centred).expect("valid input").probability() > 0.0);
        let bad = CircleModel { tipping: Some(Tipping { friction: f64::NAN, ..tipping }), ..model() };
        assert!(matches!(
            conditional_success(&bad, &circle, &centred),
            Err(CircleError::BadTipping { name: "friction", .. })
        ));
    }

    /// With Σ -> 0 eq. 5.15 is the conditional model at the mean.
    #[test]
    fn a_tiny_covariance_integrates_to_the_conditional_model_at_the_mean() {
        let model = model();
        let mean = Circle { center: Point2::new(0.02, 0.01), radius_m: 0.015 };
        let posterior = CirclePosterior::from_deviations([0.02, 0.01, 0.015], [1e-9; 3], 0.5).expect("valid");
        let grid = IntegrationGrid::new(&posterior, 5).expect("valid grid");
        let mut rng = StdRng::seed_from_u64(3);
        let mut feasible = 0;
        for _ in 0..100 {
            let center =
                mean.center + nalgebra::Vector2::new(rng.random_range(-0.01..0.01), rng.random_range(-0.01..0.01));
            let fingers = FingerPair::centred(center, rng.random_range(0.0..3.2), rng.random_range(0.015..0.05));
            let at_mean = conditional_success(&model, &mean, &fingers).expect("valid input").probability();
            let integrated = marginal_success(&model, &grid, &fingers).expect("valid input");
            assert!((integrated - at_mean).abs() < 1e-6, "{integrated} vs {at_mean} at {fingers:?}");
            feasible += usize::from(at_mean > 0.0);
        }
        assert!(feasible > 20, "only {feasible} feasible configurations tried");
    }

    /// Nelder-Mead returns the best vertex it saw, and its first simplex holds the seed.
    #[test]
    fn the_optimizer_never_ends_below_its_start() {
        let model = model();
        let options = SynthesisOptions {
            nodes_per_axis: 8,
            nelder_mead: NelderMeadOptions { max_evaluations: 120, ..NelderMeadOptions::default() },
            ..SynthesisOptions::default()
        };
        let posterior = CirclePosterior::from_deviations([0.01, -0.005, 0.02], [0.004, 0.006, 0.003], -0.3).unwrap();
        let found = synthesize(&model, &posterior, &options).expect("valid input");
        assert_eq!(found.starts.len(), 2 * options.seed_directions);
        for s in &found.starts {
            assert!(s.probability >= s.initial_probability, "{s:?}");
            assert!(found.probability >= s.probability);
            let again = marginal_success(&model, &found.grid, &s.optimized).unwrap();
            assert!((again - s.probability).abs() < 1e-12, "the reported value is the value there");
        }
        assert!(found.starts.iter().any(|s| s.probability > s.initial_probability + 0.01), "the search moves");
    }

    #[test]
    fn nan_and_bad_covariances_are_errors() {
        let model = model();
        let bad = |m: Matrix3<f64>| CirclePosterior::new([0.0, 0.0, 0.01], m);
        let not_pd = Matrix3::new(1e-4, 2e-4, 0.0, 2e-4, 1e-4, 0.0, 0.0, 0.0, 1e-4);
        assert_eq!(bad(not_pd), Err(CircleError::NotPositiveDefinite));
        assert_eq!(bad(Matrix3::zeros()), Err(CircleError::NotPositiveDefinite));
        assert_eq!(bad(-Matrix3::identity()), Err(CircleError::NotPositiveDefinite));
        assert!(matches!(bad(Matrix3::from_element(f64::NAN)), Err(CircleError::NotFinite { .. })));
        let skew = Matrix3::new(1e-4, 1e-5, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4);
        assert!(matches!(bad(skew), Err(CircleError::NotSymmetric { row: 0, column: 1, .. })));
        assert!(matches!(
            CirclePosterior::new([f64::NAN, 0.0, 0.01], Matrix3::identity()),
            Err(CircleError::NotFinite { .. })
        ));
        assert_eq!(CirclePosterior::from_deviations([0.0; 3], [0.01; 3], 1.0), Err(CircleError::BadCorrelation(1.0)));
        // All the mass at negative radii.
        let negative = CirclePosterior::from_deviations([0.0, 0.0, -1.0], [0.01; 3], 0.0).unwrap();
        assert_eq!(IntegrationGrid::new(&negative, 6), Err(CircleError::NoCircles));
        assert_eq!(
            CirclePosterior::from_deviations([0.0; 3], [0.01, -0.01, 0.01], 0.0),
            Err(CircleError::BadDeviation(-0.01))
        );
        assert_eq!(IntegrationGrid::new(&fig_5_11(), 0), Err(CircleError::BadNodeCount(0)));
        assert_eq!(IntegrationGrid::new(&fig_5_11(), 100_000), Err(CircleError::BadNodeCount(100_000)));
        let grid = IntegrationGrid::new(&fig_5_11(), 6).unwrap();
        let nan = FingerPair::from_coordinates([f64::NAN, 0.0, 0.03, 0.0]);
        assert!(matches!(marginal_success(&model, &grid, &nan), Err(CircleError::NotFinite { .. })));
        let circle = Circle { center: Point2::origin(), radius_m: f64::NAN };
        let fingers = FingerPair::from_coordinates([-0.03, 0.0, 0.03, 0.0]);
        assert!(matches!(conditional_success(&model, &circle, &fingers), Err(CircleError::NotFinite { .. })));
        let no_opening =
            CircleModel { gripper: ParallelGripper2d { max_opening_m: f64::NAN, ..model.gripper }, ..model };
        assert!(matches!(
            synthesize(&no_opening, &fig_5_11(), &SynthesisOptions::default()),
            Err(CircleError::BadGripper { .. })
        ));
    }
}
