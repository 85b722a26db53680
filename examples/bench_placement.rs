//! Grasp ranking throughput and platform placement time (thesis sections 3.6 and 3.7).
//!
//! Ranking: 100,000 grasps (random antipodal directions) scored by P(C=1|u,t) (eq. 3.7-3.10)
//! against 4 task planes and sorted, repeated; grasps per second.
//!
//! Placement: grasp selection and Alg. 2 for every step of programs/radio.asm, run after run
//! with different seeds, once with the IK database of section 3.6 (solutions stored as they
//! are found, a stored one seeding the next search) and once without; milliseconds per step.
//! The database persists over the steps of a run, as it does while a program runs. Selection
//! stops at the first feasible grasp, as a skill does (the `grasps` command checks more).
//!
//! Run: `cargo run --release --example bench_placement [-- --runs N]`. The last line is
//! `placement: ours <ms/step with database> | peer <ms/step without> | ratio <peer/ours>`.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::assembly::tasks::replay;
use skillasm::geom::{Dir3, Pt3, Vec3};
use skillasm::grasp::Grasp;
use skillasm::grasp::rank::rank;
use skillasm::grasp::task::TaskWeights;
use skillasm::kinematics::bench::percentile;
use skillasm::placement::PlacementOptions;
use skillasm::placement::sample::Sampler;
use skillasm::placement::select::select;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs: u64 = args
        .iter()
        .position(|a| a == "--runs")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(10);

    // Ranking.
    let mut rng = StdRng::seed_from_u64(7);
    let random_dir = |rng: &mut StdRng| loop {
        let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return Dir3::new_normalize(v);
        }
    };
    let grasps: Vec<Grasp> = (0..100_000)
        .map(|_| {
            let approach = random_dir(&mut rng);
            let closing = Dir3::new_normalize(skillasm::geom::perpendicular(&approach).into_inner());
            Grasp { position: Pt3::origin(), approach, closing, width_m: 0.05 }
        })
        .collect();
    let planes: Vec<Dir3> = (0..4).map(|_| random_dir(&mut rng)).collect();
    let mut times = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..20 {
        let began = Instant::now();
        let ranked = rank(&grasps, &planes, TaskWeights::default());
        times.push(began.elapsed().as_secs_f64());
        checksum += ranked[0].score.p;
    }
    let median_s = percentile(&times, 50.0);
    println!(
        "ranking: 100000 grasps against 4 planes, scored and sorted in {:.1} ms (median of 20): {:.1} million grasps/s (best P {:.3})",
        median_s * 1e3,
        1e-6 * grasps.len() as f64 / median_s,
        checksum / 20.0
    );

    // Placement.
    let mut checked = skillasm::pipeline::check_file(std::path::Path::new("programs/radio.asm"));
    let robot = checked.robot().expect("built-in robot");
    let asm = checked.checked().expect("radio checks").clone();
    let tasks = replay(&asm).expect("steps replay");
    let mut start = robot.chain_config(&robot.zero_values());
    let s = asm.world.as_ref().expect("world").robot_start;
    start[..3].copy_from_slice(&[s.xy_m[0], s.xy_m[1], s.yaw_rad]);
    let mut per_mode = Vec::new();
    for use_database in [true, false] {
        let mut step_ms = Vec::new();
        let (mut solved, mut cost) = (0, 0.0);
        for run in 0..runs {
            let options =
                PlacementOptions { use_database, seed: 100 + run, report_top: 1, ..PlacementOptions::default() };
            let mut sampler = Sampler::new(&robot, &options).expect("sampler");
            for task in &tasks {
                let began = Instant::now();
                let selection = select(&mut sampler, &asm, task, &start).expect("selection");
                step_ms.push(began.elapsed().as_secs_f64() * 1e3);
                if let Some((_, _, plan)) = &selection.chosen {
                    solved += 1;
                    cost += plan.cost;
                }
            }
        }
        let total = (runs as usize * tasks.len()) as f64;
        let mean = step_ms.iter().sum::<f64>() / step_ms.len() as f64;
        println!(
            "placement {}: {:.1} ms/step mean, {:.1} median, {:.1} p90 over {} steps; {:.0} % placed, mean cost {:.3}",
            if use_database { "with the IK database" } else { "without a database " },
            mean,
            percentile(&step_ms, 50.0),
            percentile(&step_ms, 90.0),
            step_ms.len(),
            100.0 * solved as f64 / total,
            cost / solved.max(1) as f64
        );
        per_mode.push(mean);
    }
    println!("placement: ours {:.1} | peer {:.1} | ratio {:.2}", per_mode[0], per_mode[1], per_mode[1] / per_mode[0]);
}
