//! IK of the built-in robot's 7-DOF arm, base frozen: ours against the `k` crate's
//! `JacobianIkSolver` on the same URDF chain, the same 1000 seeded targets (tip poses of
//! random arm configurations), the same tolerance (1e-5 m, 1e-4 rad) and the same 5 ms
//! budget per target. Both start every target from the arm's mid-range configuration and
//! restart from random configurations until the budget is spent.
//!
//! Also: whole-body (10 DOF) success on random targets in front of the robot, and what the
//! IK database of thesis section 3.6 buys (seeding from a random stored solution, as the
//! thesis does, and from the nearest stored target).
//!
//! Run: `cargo run --release --example bench_ik [-- --samples N --seed S]`. The last line is
//! `ik_arm: ours <success %> <median us> | peer <success %> <median us> | ratio <peer/ours>`.

use k::InverseKinematicsSolver;
use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::geom::Iso3;
use skillasm::kinematics::bench::{Benchmark, percentile, random_config};
use skillasm::kinematics::{Budget, IkDatabase, IkOptions, Mode, Solver, pose_error};
use std::time::{Duration, Instant};

const BUDGET: Duration = Duration::from_millis(5);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str, default: u64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let samples = arg("--samples", 1000) as usize;
    let seed = arg("--seed", 1);

    let mut sources = skillasm::diag::SourceMap::new();
    let (robot, _) = skillasm::robot::load_builtin(&mut sources);
    let robot = robot.expect("the built-in robot loads");
    let chain = &robot.chain;

    // Whole body, and the IK database.
    let whole = Benchmark::new(chain, Mode::WholeBody, samples, seed);
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Time(BUDGET), ..IkOptions::default() };
    let report = whole.run(&options, seed, || {});
    println!("whole body (10 DOF), {samples} random targets in front of the robot: {}", report.summary());
    ik_database(chain, samples, seed);

    // Arm only: ours.
    let arm = Benchmark::new(chain, Mode::ArmOnly, samples, seed);
    let options = IkOptions { mode: Mode::ArmOnly, budget: Budget::Time(BUDGET), ..IkOptions::default() };
    let ours = arm.run(&options, seed, || {});
    println!("arm only (7 DOF), ours: {}", ours.summary());

    // Arm only: k on the same URDF chain.
    let k_chain = k::Chain::<f64>::from_urdf_file("robots/default/robot.urdf").expect("k loads the URDF");
    let end = k_chain.find("tcp_joint").expect("the tcp joint");
    let k_arm = k::SerialChain::from_end(end);
    assert_eq!(k_arm.dof(), 7, "k's chain is the 7-DOF arm");
    check_same_kinematics(chain, &k_arm, seed);
    let mut best_peer: Option<(f64, Peer)> = None;
    for multiplier in [0.1, 0.5, 1.0] {
        let peer = run_k(&k_arm, &arm, multiplier, seed, chain);
        println!(
            "arm only (7 DOF), k JacobianIkSolver (jacobian_multiplier {multiplier}): success {:.1} %, solve time p50 {:.0} us, p90 {:.0} us, p99 {:.0} us",
            peer.success_percent,
            percentile(&peer.times_us, 50.0),
            percentile(&peer.times_us, 90.0),
            percentile(&peer.times_us, 99.0)
        );
        let score = peer.success_percent * 1e6 - percentile(&peer.times_us, 50.0);
        if best_peer.as_ref().is_none_or(|(s, _)| score > *s) {
            best_peer = Some((score, peer));
        }
    }
    let peer = best_peer.expect("k ran").1;
    let (ours_median, peer_median) = (ours.percentile_us(50.0), percentile(&peer.times_us, 50.0));
    println!(
        "ik_arm: ours {:.1}% {:.1} | peer {:.1}% {:.1} | ratio {:.2}",
        ours.success_percent(),
        ours_median,
        peer.success_percent,
        peer_median,
        peer_median / ours_median
    );
}

/// What the IK database buys on whole-body queries: reachable targets (tip poses of random
/// whole-body configurations, the base within a metre of the origin) solved after storing
/// the solutions of as many other such targets, each started from the fixed start (no
/// database), from a random stored solution (the thesis), or from the nearest stored target.
fn ik_database(chain: &skillasm::robot::WholeBodyChain, samples: usize, seed: u64) {
    let options = IkOptions { mode: Mode::WholeBody, budget: Budget::Time(BUDGET), ..IkOptions::default() };
    let start = Benchmark::new(chain, Mode::ArmOnly, 0, seed).start;
    let mut rng = StdRng::seed_from_u64(seed.wrapping_add(1000));
    let mut reachable = |n: usize| -> Vec<Iso3> {
        (0..n).map(|_| chain.tip(&random_config(chain, Mode::WholeBody, &start, &mut rng))).collect()
    };
    let (fill, queries) = (reachable(samples), reachable(samples));
    let mut solver = Solver::new(chain);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut db = IkDatabase::new(0.15);
    for t in &fill {
        if let Ok(s) = solver.solve(t, &start, &options, &[], &mut rng) {
            db.insert(*t, s.q);
        }
    }
    for (label, pick) in [("no database", 0), ("random stored seed (thesis)", 1), ("nearest stored target", 2)] {
        let mut times = Vec::new();
        let mut solved = 0;
        let mut iterations = 0;
        for t in &queries {
            let seed_q = match pick {
                1 => db.random(&mut rng).map(<[f64]>::to_vec),
                2 => db.nearest(t).map(<[f64]>::to_vec),
                _ => None,
            }
            .unwrap_or_else(|| start.clone());
            let began = Instant::now();
            let result = solver.solve(t, &seed_q, &options, &[], &mut rng);
            times.push(began.elapsed().as_secs_f64() * 1e6);
            match result {
                Ok(s) => {
                    solved += 1;
                    iterations += s.iterations;
                }
                Err(f) => iterations += f.iterations,
            }
        }
        println!(
            "IK database ({} stored), whole body, {label}: success {:.1} %, p50 {:.1} us, p90 {:.1} us, mean {:.1} us, {:.1} iterations per query",
            db.len(),
            100.0 * solved as f64 / samples as f64,
            percentile(&times, 50.0),
            percentile(&times, 90.0),
            times.iter().sum::<f64>() / times.len() as f64,
            iterations as f64 / samples as f64
        );
    }
}

struct Peer {
    success_percent: f64,
    times_us: Vec<f64>,
}

/// k's solver with random restarts within the budget, judged by our tolerance on the result.
fn run_k(
    k_arm: &k::SerialChain<f64>,
    bench: &Benchmark,
    multiplier: f64,
    seed: u64,
    chain: &skillasm::robot::WholeBodyChain,
) -> Peer {
    let solver = k::JacobianIkSolver::new(1e-5, 1e-4, multiplier, 100);
    let mut rng = StdRng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let start: Vec<f64> = bench.start[3..].to_vec();
    let mut times = Vec::with_capacity(bench.targets.len());
    let mut solved = 0;
    for target in &bench.targets {
        let k_target = to_k(target);
        let began = Instant::now();
        let mut seed_q = start.clone();
        let ok = loop {
            k_arm.set_joint_positions_clamped(&seed_q);
            if solver.solve(k_arm, &k_target).is_ok() {
                let mut q = vec![0.0; 3];
                q.extend(k_arm.joint_positions());
                let (dp, dr) = pose_error(target, &chain.tip(&q));
                if dp.norm() <= 1e-5 && dr.norm() <= 1e-4 {
                    break true;
                }
            }
            if began.elapsed() >= BUDGET {
                break false;
            }
            seed_q = random_config(chain, Mode::ArmOnly, &bench.start, &mut rng)[3..].to_vec();
        };
        times.push(began.elapsed().as_secs_f64() * 1e6);
        solved += usize::from(ok);
    }
    Peer { success_percent: 100.0 * solved as f64 / bench.targets.len() as f64, times_us: times }
}

/// The k crate is on nalgebra 0.30: poses cross over as plain arrays.
fn to_k(pose: &Iso3) -> k::nalgebra::Isometry3<f64> {
    let t = pose.translation.vector;
    let q = pose.rotation.into_inner();
    k::nalgebra::Isometry3::from_parts(
        k::nalgebra::Translation3::new(t.x, t.y, t.z),
        k::nalgebra::UnitQuaternion::from_quaternion(k::nalgebra::Quaternion::new(q.w, q.i, q.j, q.k)),
    )
}

/// Both libraries must agree on the arm's forward kinematics, or the comparison means nothing.
fn check_same_kinematics(chain: &skillasm::robot::WholeBodyChain, k_arm: &k::SerialChain<f64>, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..20 {
        let arm: Vec<f64> =
            (3..chain.dof()).map(|i| rng.random_range(chain.limits(i).lower..chain.limits(i).upper)).collect();
        let mut q = vec![0.0; 3];
        q.extend(&arm);
        k_arm.set_joint_positions(&arm).expect("within limits");
        let k_tip = k_arm.end_transform();
        let ours = chain.tip(&q);
        let d = (ours.translation.vector
            - skillasm::geom::Vec3::new(k_tip.translation.x, k_tip.translation.y, k_tip.translation.z))
        .norm();
        assert!(d < 1e-9, "forward kinematics differ by {d} m");
    }
}
