//! A table like the thesis's table 4.1: grasping unknown objects, over the project's own 15
//! irregular test objects (`perception::objects::test_objects`), 20 attempts each with a
//! random turn about the vertical and its own seed, let go on the table to come to rest
//! (`backend::trial::at_rest`: an object stood where it cannot stand falls over before anyone
//! looks at it), judged by the oracle on the true shape:
//! success and success with precision. Next to it the ablations: without the uncertainty
//! criterion (w4 = 0, eq. 4.8) and from a single view (no fusion), and the search over every
//! approach (oblique and side pinches too) where the others try top grasps only; and last the
//! fused grasps of the first and of the last judged on physics instead (`backend::trial`: closed with the built-in gripper's 20 N,
//! lifted 10 cm, held 2 s; the object solid ABS, friction 0.5).
//!
//! Run: `cargo run --release --example table_4_1 [-- --attempts N]`. The last line is
//! `table_4_1: ours <success %> | peer <success % from one view> | ratio <ours/peer>` (here the
//! "peer" is the single-view ablation, the method without fusion).

#[path = "common/trial.rs"]
mod trial;

use rand::{Rng, SeedableRng, rngs::StdRng};
use rayon::prelude::*;
use skillasm::backend::trial::Outcome;
use skillasm::grasp::criteria::Weights;
use skillasm::perception::{DepthCamera, objects};
use skillasm::synthesis::SearchOptions;
use skillasm::synthesis::oracle::Verdict;
use skillasm::synthesis::unknown::{UnknownOptions, grasp_unknown};

fn main() {
    let attempts = trial::attempts(20);
    let mut sources = skillasm::diag::SourceMap::new();
    let robot = skillasm::robot::load_builtin(&mut sources).0.expect("the built-in robot");
    let sensors: Vec<(String, DepthCamera)> =
        robot.cameras.iter().map(|c| (c.name.clone(), DepthCamera::of(c))).collect();
    let full = UnknownOptions::with_sensors(sensors);
    let no_uncertainty = UnknownOptions {
        search: SearchOptions {
            model: skillasm::grasp::criteria::SuccessModel {
                weights: Weights::normalized([0.6, 0.1, 0.2, 0.0]).expect("weights"),
                ..Default::default()
            },
            ..SearchOptions::default()
        },
        ..full.clone()
    };
    let single_view = UnknownOptions { views: 1, ..full.clone() };
    let any_approach = UnknownOptions {
        search: SearchOptions { max_tilt_rad: std::f64::consts::FRAC_PI_2, ..full.search.clone() },
        ..full.clone()
    };
    let methods = [
        ("fused, all criteria", &full),
        ("w4 = 0", &no_uncertainty),
        ("one view", &single_view),
        ("any approach", &any_approach),
    ];
    // The methods judged on physics too, and the columns those go in.
    let on_physics = [(0, 4), (3, 5)];
    let gripper = robot.gripper.clone().expect("the built-in gripper");
    let header =
        ["object", methods[0].0, methods[1].0, methods[2].0, methods[3].0, "fused, on physics", "any, on physics"];
    print!("{:<18}", header[0]);
    header[1..].iter().for_each(|h| print!(" {h:>22}"));
    println!();
    let column = "success / precise";
    print!("{:<18}", "");
    header[1..].iter().for_each(|_| print!(" {column:>22}"));
    println!();
    let mut totals = [[0usize; 2]; 6];
    let mut count = 0;
    for (name, mesh) in objects::test_objects() {
        let mut cells = Vec::new();
        for (m, (_, options)) in methods.iter().enumerate() {
            // Per attempt: the oracle's (success, precise), and on physics for the fused grasps.
            let results: Vec<[(bool, bool); 2]> = (0..attempts)
                .into_par_iter()
                .map(|k| {
                    let mut rng = StdRng::seed_from_u64(1000 + k);
                    let yaw = rng.random_range(0.0..std::f64::consts::TAU);
                    let scaled = trial::turned_at_rest(&mesh, yaw, 0.12);
                    let options = UnknownOptions { seed: 17 * k + 1, ..(*options).clone() };
                    let Ok(r) = grasp_unknown(&scaled, &options) else { return [(false, false); 2] };
                    let oracle = match r.evaluation.verdict {
                        Verdict::SuccessWithPrecision => (true, true),
                        Verdict::Success => (true, false),
                        Verdict::Failure(_) => (false, false),
                    };
                    if !on_physics.iter().any(|(method, _)| *method == m) {
                        return [oracle, (false, false)];
                    }
                    let physics = match trial::on_physics(&scaled, &r, &options, &gripper) {
                        Outcome::SuccessWithPrecision => (true, true),
                        Outcome::Success => (true, false),
                        Outcome::Failure(_) => (false, false),
                    };
                    [oracle, physics]
                })
                .collect();
            let mut judged = vec![(m, 0)];
            judged.extend(on_physics.iter().filter(|(method, _)| *method == m).map(|(_, column)| (*column, 1)));
            for (total, judge) in judged {
                let success = results.iter().filter(|r| r[judge].0).count();
                let precise = results.iter().filter(|r| r[judge].1).count();
                totals[total][0] += success;
                totals[total][1] += precise;
                cells.push((
                    total,
                    format!(
                        "{:>3.0}% / {:>3.0}%",
                        100.0 * success as f64 / attempts as f64,
                        100.0 * precise as f64 / attempts as f64
                    ),
                ));
            }
        }
        cells.sort_by_key(|(total, _)| *total);
        let cells: Vec<String> = cells.into_iter().map(|(_, cell)| cell).collect();
        count += attempts as usize;
        print!("{name:<18}");
        cells.iter().for_each(|cell| print!(" {cell:>22}"));
        println!();
    }
    let pct = |x: usize| 100.0 * x as f64 / count as f64;
    let all: Vec<String> = totals.iter().map(|t| format!("{:>3.0}% / {:>3.0}%", pct(t[0]), pct(t[1]))).collect();
    print!("{:<18}", "all");
    all.iter().for_each(|cell| print!(" {cell:>22}"));
    println!();
    let (ours, peer) = (pct(totals[0][0]), pct(totals[2][0]));
    println!(
        "table_4_1: ours {ours:.1} | peer {peer:.1} | ratio {:.2}",
        if peer > 0.0 { ours / peer } else { f64::INFINITY }
    );
}
