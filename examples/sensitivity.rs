//! The sensitivity experiment of thesis section 4.7 (figures 4.14 and 4.15): objects observed
//! with depth noise of 0, 1, 2 and 3 cm on every camera, fused, and a grasp synthesized.
//!
//! 1. As the thesis does it, one object at a time (our `bunny` test object, four metaballs, and
//!    our `duck`; 12 cm, 8 views): for each level, whether a grasp is found, its P(S), the
//!    oracle's verdict on the true shape, and how far its grasp point and closing direction
//!    are from the noise-free grasp.
//! 2. Over the 15 generated test objects (table 4.1's, each turned at random and come to rest
//!    on the table, `--attempts` each, searched over every approach): at each noise level, how often the grasp holds on
//!    physics (`backend::trial`, as table 4.1 judges it) and how far the grasp point lies from
//!    the same attempt's noise-free grasp, as quartiles.
//!
//! Run: `cargo run --release --example sensitivity [-- --attempts N]` (default 10). The last
//! line is `sensitivity: ours <% held on physics at 1 cm> | peer 80 | ratio <ours/peer>`, the
//! peer figure being the share the issue asks for at 1 cm (the thesis gives no rate).

#[path = "common/trial.rs"]
mod trial;

use rand::{Rng, SeedableRng, rngs::StdRng};
use rayon::prelude::*;
use skillasm::backend::trial::Outcome;
use skillasm::geom::shape::Mesh;
use skillasm::perception::{DepthCamera, objects};
use skillasm::synthesis::unknown::{UnknownOptions, UnknownReport, grasp_unknown};
use skillasm::synthesis::{SearchOptions, closing, grasp_point};

const LEVELS_M: [f64; 4] = [0.0, 0.01, 0.02, 0.03];

fn main() {
    let attempts = trial::attempts(10);
    let mut sources = skillasm::diag::SourceMap::new();
    let robot = skillasm::robot::load_builtin(&mut sources).0.expect("the built-in robot");
    let sensors: Vec<(String, DepthCamera)> =
        robot.cameras.iter().map(|c| (c.name.clone(), DepthCamera::of(c))).collect();
    let gripper = robot.gripper.clone().expect("the built-in gripper");
    let base = UnknownOptions::with_sensors(sensors);
    one_object_at_a_time(&base);

    let any = UnknownOptions {
        search: SearchOptions { max_tilt_rad: std::f64::consts::FRAC_PI_2, ..base.search.clone() },
        ..base
    };
    println!();
    println!("15 test objects x {attempts} attempts, every approach, judged on physics:");
    println!("  {:>8} {:>10} {:>10} {:>36}", "noise", "held", "precise", "grasp point from noise-free, mm");
    println!("  {:>8} {:>10} {:>10} {:>36}", "", "", "", "quartiles (within 10 mm)");
    let mut held_at_1cm = 0.0;
    // Each attempt's object as it lies and its noise-free grasp, once for every level.
    let tries: Vec<(u64, Mesh)> = objects::test_objects()
        .into_iter()
        .flat_map(|(_, mesh)| (0..attempts).map(move |k| (k, mesh.clone())))
        .collect();
    let prepared: Vec<Option<(Mesh, UnknownOptions, UnknownReport)>> = tries
        .par_iter()
        .map(|(k, mesh)| {
            let mut rng = StdRng::seed_from_u64(1000 + k);
            let yaw = rng.random_range(0.0..std::f64::consts::TAU);
            let scaled = trial::turned_at_rest(mesh, yaw, 0.12);
            let options = UnknownOptions { seed: 17 * k + 1, ..any.clone() };
            let clean = grasp_unknown(&scaled, &UnknownOptions { noise_m: Some(0.0), ..options.clone() }).ok()?;
            Some((scaled, options, clean))
        })
        .collect();
    for noise in LEVELS_M {
        let results: Vec<Option<(Outcome, f64)>> = prepared
            .par_iter()
            .map(|prepared| {
                let (scaled, options, clean) = prepared.as_ref()?;
                let found;
                let noisy = if noise == 0.0 {
                    clean
                } else {
                    found = grasp_unknown(scaled, &UnknownOptions { noise_m: Some(noise), ..options.clone() }).ok()?;
                    &found
                };
                let offset = (grasp_point(&noisy.synthesis.best) - grasp_point(&clean.synthesis.best)).norm();
                Some((trial::on_physics(scaled, noisy, options, &gripper), offset))
            })
            .collect();
        let count = results.len() as f64;
        let held = results.iter().flatten().filter(|(o, _)| !matches!(o, Outcome::Failure(_))).count();
        let precise = results.iter().flatten().filter(|(o, _)| *o == Outcome::SuccessWithPrecision).count();
        let mut offsets: Vec<f64> = results.iter().flatten().map(|(_, d)| d * 1e3).collect();
        offsets.sort_by(f64::total_cmp);
        let quartile =
            |q: f64| offsets.get(((offsets.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(f64::NAN);
        let within = offsets.iter().filter(|d| **d <= 10.0).count();
        let pct = |n: usize| 100.0 * n as f64 / count;
        println!(
            "  {:>6.0}cm {:>9.0}% {:>9.0}% {:>36}",
            noise * 100.0,
            pct(held),
            pct(precise),
            format!(
                "{:.1} / {:.1} / {:.1} ({:.0}% of {})",
                quartile(0.25),
                quartile(0.5),
                quartile(0.75),
                100.0 * within as f64 / offsets.len().max(1) as f64,
                offsets.len()
            )
        );
        if noise == 0.01 {
            held_at_1cm = pct(held);
        }
    }
    println!("sensitivity: ours {held_at_1cm:.1} | peer 80 | ratio {:.2}", held_at_1cm / 80.0);
}

/// Part 1: the thesis's bunny and duck at each noise level.
fn one_object_at_a_time(base: &UnknownOptions) {
    for name in ["bunny", "duck"] {
        let mesh = objects::test_object(name).expect("a test object");
        let mesh = trial::turned_at_rest(&mesh, 0.0, 0.12);
        println!("{name}, 12 cm, 8 views:");
        println!(
            "  {:>8} {:>7} {:>8} {:>26} {:>12} {:>12}",
            "noise", "found", "P(S)", "oracle", "offset mm", "turn deg"
        );
        let mut reference = None;
        for noise in LEVELS_M {
            let options = UnknownOptions { noise_m: Some(noise), ..base.clone() };
            match grasp_unknown(&mesh, &options) {
                Ok(r) => {
                    let b = &r.synthesis.best;
                    let (p, c) = (grasp_point(b), closing(b));
                    if noise == 0.0 {
                        reference = Some((p, c));
                    }
                    let (offset, turn) = reference.map_or((f64::NAN, f64::NAN), |(p0, c0)| {
                        ((p - p0).norm() * 1e3, c.dot(&c0).abs().clamp(0.0, 1.0).acos().to_degrees())
                    });
                    println!(
                        "  {:>6.0}cm {:>7} {:>8.3} {:>26} {:>12.1} {:>12.1}",
                        noise * 100.0,
                        "yes",
                        b.probability,
                        format!("{:?}", r.evaluation.verdict).chars().take(26).collect::<String>(),
                        offset,
                        turn
                    );
                }
                Err(e) => println!("  {:>6.0}cm {:>7} {:>8} {e}", noise * 100.0, "no", "-"),
            }
        }
    }
}
