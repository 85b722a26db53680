//! Control for closed-loop grasping (thesis chapter 5): dynamic movement primitives (section
//! 5.4.1) reproduce their reference, reach goals moved mid-way, and keep orientations unit.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::control::dmp::{
    CartesianDmp, CoupledDmp, CubicSpline, Dmp, DmpConfig, DmpError, ForcingScale, PoseSpline, QuaternionDmp, STEP_S,
    approach_reference,
};
use skillasm::geom::{Iso3, Real, Rot3, Vec3};

/// A 1-D reference from a natural spline through three waypoints, as the thesis builds its
/// reference from the current pose, the pre-grasp and the pre-touch: 1.5 s at 1 ms.
fn reference_1d() -> Vec<Real> {
    let spline = CubicSpline::natural(&[0.0, 0.6, 1.0], &[0.10, 0.42, 0.35]).expect("valid knots");
    spline.sample_rest_to_rest(1.5, STEP_S).expect("valid timing")
}

fn max_deviation(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, Real::max)
}

fn approach() -> (Iso3, Iso3, Iso3) {
    let world_from_tcp = Iso3::new(Vec3::new(0.30, -0.20, 0.60), Vec3::new(0.0, 0.2, 0.1));
    let world_from_pre_grasp = Iso3::new(Vec3::new(0.55, 0.05, 0.35), Vec3::new(0.9, 0.5, -0.2));
    let world_from_pre_touch = Iso3::new(Vec3::new(0.62, 0.08, 0.28), Vec3::new(1.0, 0.6, -0.3));
    (world_from_tcp, world_from_pre_grasp, world_from_pre_touch)
}

#[test]
fn a_dmp_reproduces_its_reference() {
    let reference = reference_1d();
    let mut dmp = Dmp::learn(&reference, STEP_S, &DmpConfig::default()).expect("a valid reference");
    assert!((dmp.phase().tau_s() - 1.5).abs() < 1e-12, "tau is the reference's duration");
    let rollout = dmp.rollout(STEP_S, 1.5).expect("a valid step");
    let deviation = max_deviation(&rollout, &reference);
    println!("reproduction: max deviation {deviation:e} over an amplitude of 0.25");
    assert!(deviation < 5e-4, "{deviation}");
    // Having arrived, it stays: the forcing term has nothing left to push.
    let after = dmp.rollout(STEP_S, 3.0).expect("a valid step");
    let wander = after.iter().map(|x| (x - 0.35).abs()).fold(0.0, Real::max);
    println!("after the reference: within {wander:e} of the goal");
    assert!(wander < 5e-4, "{wander}");
    // The scaling of eq. 5.1 only matters once the goal moves.
    let config = DmpConfig { forcing_scale: ForcingScale::Unscaled, ..DmpConfig::default() };
    let unscaled = Dmp::learn(&reference, STEP_S, &config).expect("valid").rollout(STEP_S, 1.5).expect("valid");
    assert!(max_deviation(&rollout, &unscaled) < 1e-9);
}

#[test]
fn a_dmp_converges_to_a_goal_moved_mid_way() {
    let reference = reference_1d();
    for scale in [ForcingScale::GoalOffset, ForcingScale::Unscaled] {
        let config = DmpConfig { forcing_scale: scale, ..DmpConfig::default() };
        let mut dmp = Dmp::learn(&reference, STEP_S, &config).expect("a valid reference");
        for _ in 0..700 {
            dmp.step(STEP_S).expect("a valid step");
        }
        dmp.set_goal(0.5).expect("a finite goal");
        let mut steps = 700;
        while (dmp.position() - 0.5).abs() > 1e-4 || dmp.velocity().abs() > 1e-3 {
            dmp.step(STEP_S).expect("a valid step");
            steps += 1;
            assert!(steps < 4500, "{scale:?}: not at the new goal after 3 tau: {}", dmp.position());
        }
        println!("{scale:?}: at the new goal after {steps} steps");
    }
}

#[test]
fn a_slower_tau_traces_the_same_path_in_more_time() {
    let reference = reference_1d();
    let mut fast = Dmp::learn(&reference, STEP_S, &DmpConfig::default()).expect("a valid reference");
    let mut slow = fast.clone();
    slow.set_tau(3.0).expect("a positive tau");
    let fast_path = fast.rollout(STEP_S, 1.5).expect("valid");
    let slow_path = slow.rollout(STEP_S, 3.0).expect("valid");
    let deviation = fast_path.iter().enumerate().map(|(i, x)| (x - slow_path[2 * i]).abs()).fold(0.0, Real::max);
    println!("tau doubled: path deviation {deviation:e}");
    assert!(deviation < 5e-4, "{deviation}");
}

#[test]
fn coupled_channels_share_one_phase() {
    // The force-closure motion: a lift and four eigengrasp finger groups on one phase.
    let lift = reference_1d();
    let mut rng = StdRng::seed_from_u64(11);
    let mut channels = vec![lift];
    for _ in 0..4 {
        let close = rng.random_range(0.2..1.0);
        let spline = CubicSpline::natural(&[0.0, 0.4, 1.0], &[0.0, 0.6 * close, close]).expect("valid");
        channels.push(spline.sample_rest_to_rest(1.5, STEP_S).expect("valid"));
    }
    let config = DmpConfig::default();
    let mut coupled = CoupledDmp::learn(&channels, STEP_S, &config).expect("valid channels");
    let mut alone: Vec<Dmp> = channels.iter().map(|c| Dmp::learn(c, STEP_S, &config).expect("valid")).collect();
    let goals: Vec<Real> = coupled.goals().iter().map(|g| g + 0.05).collect();
    for step in 0..4500 {
        if step == 600 {
            coupled.set_goals(&goals).expect("one goal per channel");
            alone.iter_mut().zip(&goals).for_each(|(d, g)| d.set_goal(*g).expect("finite"));
        }
        coupled.step(STEP_S).expect("valid");
        alone.iter_mut().for_each(|d| d.step(STEP_S).expect("valid"));
        let positions = coupled.positions();
        for (x, d) in positions.iter().zip(&alone) {
            assert_eq!(*x, d.position(), "step {step}");
        }
        assert_eq!(coupled.phase().value(), alone[0].phase().value());
    }
    println!("coupled: {:e} from the goals", coupled.distance_to_goal());
    assert!(coupled.distance_to_goal() < 1e-6, "{}", coupled.distance_to_goal());
    assert_eq!(coupled.set_goals(&[0.0; 3]), Err(DmpError::ChannelCount { expected: 5, got: 3 }));
}

#[test]
fn the_quaternion_dmp_stays_unit_and_reaches_its_goal() {
    let mut rng = StdRng::seed_from_u64(5);
    let start = Rot3::from_scaled_axis(Vec3::new(0.3, -0.2, 0.1));
    // A large turn (about 150 degrees), splined through a via orientation.
    let via = Rot3::from_scaled_axis(Vec3::new(1.2, 0.8, -0.4)) * start;
    let goal = Rot3::from_scaled_axis(Vec3::new(2.0, 1.3, -0.9)) * start;
    let waypoints = [
        (0.0, Iso3::from_parts(Vec3::zeros().into(), start)),
        (0.4, Iso3::from_parts(Vec3::zeros().into(), via)),
        (1.0, Iso3::from_parts(Vec3::zeros().into(), goal)),
    ];
    let spline = PoseSpline::natural(&waypoints).expect("valid waypoints");
    let samples = spline.sample_rest_to_rest(2.0, STEP_S).expect("valid");
    let reference: Vec<Rot3> = samples.iter().map(|p| p.rotation).collect();
    let mut dmp = QuaternionDmp::learn(&reference, STEP_S, &DmpConfig::default()).expect("a valid reference");
    let mut worst_norm: Real = 0.0;
    let mut worst_tracking: Real = 0.0;
    for q in &reference[1..] {
        dmp.step(STEP_S).expect("valid");
        worst_tracking = worst_tracking.max(dmp.rotation().angle_to(q));
    }
    println!("orientation reproduction: {worst_tracking:e} rad");
    assert!(worst_tracking < 3e-3, "{worst_tracking}");
    // Then a random new goal every 10 s for 100 s (10^5 steps).
    for step in 0..100_000 {
        if step % 10_000 == 0 {
            let axis = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            dmp.set_goal(Rot3::from_scaled_axis(axis.normalize() * rng.random_range(0.0..3.0))).expect("finite");
        }
        dmp.step(STEP_S).expect("valid");
        worst_norm = worst_norm.max((dmp.rotation().quaternion().norm() - 1.0).abs());
        if step % 10_000 == 9_999 {
            assert!(dmp.angle_to_goal() < 1e-6, "step {step}: {} rad from the goal", dmp.angle_to_goal());
        }
    }
    println!("unit norm: worst deviation {worst_norm:e}");
    assert!(worst_norm < 1e-14, "{worst_norm}");
}

#[test]
fn the_cartesian_dmp_reaches_a_new_goal_pose() {
    let (world_from_tcp, world_from_pre_grasp, world_from_pre_touch) = approach();
    let reference =
        approach_reference(&world_from_tcp, &world_from_pre_grasp, &world_from_pre_touch, 2.0, STEP_S).expect("valid");
    assert_eq!(reference.len(), 2001);
    assert!((reference[0].translation.vector - world_from_tcp.translation.vector).norm() < 1e-12);
    assert!((reference[2000].translation.vector - world_from_pre_touch.translation.vector).norm() < 1e-12);
    assert!(reference[2000].rotation.angle_to(&world_from_pre_touch.rotation) < 1e-12);
    assert!(reference.iter().any(|p| (p.translation.vector - world_from_pre_grasp.translation.vector).norm() < 1e-3));
    let mut dmp = CartesianDmp::learn(&reference, STEP_S, &DmpConfig::default()).expect("a valid reference");
    let mut worst = (0.0, 0.0);
    for p in &reference[1..] {
        dmp.step(STEP_S).expect("valid");
        let pose = dmp.pose();
        worst.0 = Real::max(worst.0, (pose.translation.vector - p.translation.vector).norm());
        worst.1 = Real::max(worst.1, pose.rotation.angle_to(&p.rotation));
    }
    println!("cartesian reproduction: {:e} m, {:e} rad", worst.0, worst.1);
    assert!(worst.0 < 1e-3 && worst.1 < 2e-3, "{worst:?}");
    // Again, with the object seen elsewhere 0.8 s into the motion.
    dmp.restart(&world_from_tcp).expect("finite");
    dmp.set_goal(&world_from_pre_touch).expect("finite");
    let moved = Iso3::new(Vec3::new(0.05, -0.04, 0.03), Vec3::new(0.0, 0.0, 0.3)) * world_from_pre_touch;
    for step in 0..6000 {
        if step == 800 {
            dmp.set_goal(&moved).expect("finite");
        }
        dmp.step(STEP_S).expect("valid");
    }
    let (distance_m, angle_rad) = dmp.distance_to_goal();
    println!("after 3 tau: {distance_m:e} m, {angle_rad:e} rad from the moved goal");
    assert!(distance_m < 1e-6 && angle_rad < 1e-6, "{distance_m} {angle_rad}");
    assert!(dmp.linear_velocity().norm() < 1e-3 && dmp.angular_velocity().norm() < 1e-3);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let config = DmpConfig::default();
    let reference = reference_1d();
    assert_eq!(
        Dmp::learn(&reference[..10], STEP_S, &config),
        Err(DmpError::ReferenceTooShort { samples: 10, needed: 20 })
    );
    let mut broken = reference.clone();
    broken[7] = Real::NAN;
    assert_eq!(Dmp::learn(&broken, STEP_S, &config), Err(DmpError::NonFiniteSample { index: 7 }));
    assert!(matches!(Dmp::learn(&reference, 0.0, &config), Err(DmpError::NonPositive { .. })));
    assert!(matches!(
        Dmp::learn(&reference, STEP_S, &DmpConfig { basis_count: 1, ..config }),
        Err(DmpError::TooFewBasisFunctions { count: 1 })
    ));
    assert!(matches!(
        Dmp::learn(&reference, STEP_S, &DmpConfig::critically_damped(-1.0)),
        Err(DmpError::NonPositive { .. })
    ));
    for overlap in [0.0, 1.0, Real::NAN] {
        let bad = DmpConfig { overlap, ..config };
        assert!(matches!(Dmp::learn(&reference, STEP_S, &bad), Err(DmpError::OverlapOutOfRange { .. })));
    }
    let mut dmp = Dmp::learn(&reference, STEP_S, &config).expect("valid");
    assert_eq!(dmp.set_tau(0.0), Err(DmpError::NonPositiveTau { tau_s: 0.0 }));
    assert_eq!(dmp.set_tau(-1.0), Err(DmpError::NonPositiveTau { tau_s: -1.0 }));
    assert!(dmp.set_tau(Real::INFINITY).is_err());
    assert!(dmp.set_goal(Real::NAN).is_err());
    assert!(dmp.step(-STEP_S).is_err() && dmp.step(Real::NAN).is_err());
    // A channel that comes back where it started cannot be scaled by g - x0 (eq. 5.1) ...
    let there_and_back: Vec<Real> =
        (0..=1000).map(|i| 0.2 * (i as Real / 1000.0 * std::f64::consts::PI).sin().powi(2)).collect();
    assert!(matches!(Dmp::learn(&there_and_back, STEP_S, &config), Err(DmpError::NoNetMotion { channel: 0, .. })));
    // ... but can without the factor, and a constant one has nothing to learn.
    let unscaled = DmpConfig { forcing_scale: ForcingScale::Unscaled, ..config };
    let mut back = Dmp::learn(&there_and_back, STEP_S, &unscaled).expect("valid");
    assert!(max_deviation(&back.rollout(STEP_S, 1.0).expect("valid"), &there_and_back) < 0.01);
    let still = Dmp::learn(&[0.3; 100], STEP_S, &config).expect("valid");
    assert!(still.weights().iter().all(|w| *w == 0.0));
    assert_eq!(
        CubicSpline::clamped(&[0.0, 1.0, 1.0], &[0.0; 3], 0.0, 0.0),
        Err(DmpError::KnotOrder { previous: 1.0, next: 1.0 })
    );
    assert!(matches!(
        CoupledDmp::learn(&[vec![0.0; 50], vec![0.0; 40]], STEP_S, &config),
        Err(DmpError::ChannelLengths { channel: 1, samples: 40, expected: 50 })
    ));
    let pose = Iso3::identity();
    let nan = Iso3::translation(Real::NAN, 0.0, 0.0);
    assert!(approach_reference(&pose, &nan, &pose, 1.0, STEP_S).is_err());
    assert!(approach_reference(&pose, &pose, &pose, 0.0, STEP_S).is_err());
    // Already at the pre-touch: the reference stands still and the DMP with it.
    let still = approach_reference(&pose, &pose, &pose, 1.0, STEP_S).expect("valid");
    let mut dmp = CartesianDmp::learn(&still, STEP_S, &config).expect("valid");
    dmp.step(STEP_S).expect("valid");
    assert_eq!(dmp.distance_to_goal(), (0.0, 0.0));
}
