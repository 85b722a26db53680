//! Localization over the shipped programs (issue 16): every program run on the simulated robot
//! over its seeds, with the built-in robot's laser scanners matched to the map (ours) and with
//! the same robot stripped of its scanners, running on odometry alone (the peer), each with
//! `run`'s default odometry error and with the closed-loop experiment's (3% of every
//! displacement, 0.02 rad of heading per square root of a metre).
//!
//! Printed: per program and odometry error, how many runs succeeded, failed cleanly (with
//! their reasons) and bumped into anything; then the belief's distance from the truth at every
//! localization of all runs (median, 99th percentile, worst; heading too) and the wall-clock
//! time per localization. The peer's errors are taken at the same moments of its own runs
//! (after every base motion), which end at their first bump.
//!
//! Run: `cargo run --release --example bench_localization [-- --quick]` (`--quick`: 5 radio
//! seeds and 2 of each other program). The last line is
//! `localization: ours <median mm> | peer <odometry-only median mm> | ratio <peer/ours>`.

use rayon::prelude::*;
use skillasm::backend::sim::{Noise, SimOptions};
use skillasm::exec::ExecOptions;
use skillasm::pipeline::{On, Program};
use skillasm::report::trace::Event;
use skillasm::skills::Coordination;
use std::collections::BTreeMap;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

/// The closed-loop experiment's odometry error.
const EXPERIMENT: Noise =
    Noise { base_scale: 0.03, base_heading_per_m: 0.02, detect_m: 0.001, detect_rad: 0.005, survey_m: 0.0 };

struct Outcome {
    success: bool,
    failure: Option<String>,
    bumps: usize,
    /// (planar m, heading rad) at every localization with the truth.
    errors: Vec<(f64, f64)>,
    localizations: usize,
    wall_s: f64,
}

fn run(program: &Program, seed: u64, noise: Noise) -> Result<Outcome, String> {
    let exec = ExecOptions::new(Coordination::Coordinated, seed, "", "");
    let sim = program.setup(On::Simulator(SimOptions { seed, noise, ..SimOptions::default() }));
    let mut errors = Vec::new();
    let mut bumps = 0;
    let mut listen = |e: &Event| match e {
        Event::Localized { estimate, odometry, truth: Some(t), .. } => {
            let b = estimate.unwrap_or(*odometry);
            let heading = (b[2] - t[2] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            errors.push(((b[0] - t[0]).hypot(b[1] - t[1]), heading.abs()));
        }
        Event::Bump { .. } => bumps += 1,
        _ => {}
    };
    let run = sim.and_then(|sim| skillasm::pipeline::run(program, sim, &exec, &AtomicBool::new(false), &mut listen));
    let report = run.map_err(|e| e.to_string())?.report;
    Ok(Outcome {
        success: report.failure().is_none(),
        failure: report.failure().map(|f| f.reason.clone()),
        bumps,
        errors,
        localizations: report.localizations,
        wall_s: report.localize_wall_s,
    })
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() -> ExitCode {
    let quick = std::env::args().any(|a| a == "--quick");
    let programs: [(&str, u64); 4] = if quick {
        [("programs/radio.asm", 5), ("programs/radio_seq2.asm", 2), ("programs/duck.asm", 2), ("programs/roll.asm", 2)]
    } else {
        [
            ("programs/radio.asm", 40),
            ("programs/radio_seq2.asm", 10),
            ("programs/duck.asm", 10),
            ("programs/roll.asm", 10),
        ]
    };
    let mut loaded = Vec::new();
    for (path, seeds) in programs {
        match skillasm::pipeline::check_file(std::path::Path::new(path)).into_program() {
            Ok((program, _)) => {
                let mut blind = program.clone();
                blind.robot.lidars.clear();
                loaded.push((path, seeds, program, blind));
            }
            Err(failed) => {
                eprint!("{}", skillasm::diag::render_text(&failed.diagnostics, &failed.sources));
                return ExitCode::from(1);
            }
        }
    }
    let noises = [("default", Noise::default()), ("experiment", EXPERIMENT)];
    let mut jobs = Vec::new();
    for (p, (_, seeds, _, _)) in loaded.iter().enumerate() {
        for n in 0..noises.len() {
            for seed in 1..=*seeds {
                for peer in [false, true] {
                    jobs.push((p, n, seed, peer));
                }
            }
        }
    }
    let results: Vec<_> = jobs
        .par_iter()
        .map(|&(p, n, seed, peer)| {
            let (_, _, program, blind) = &loaded[p];
            let result = run(if peer { blind } else { program }, seed, noises[n].1);
            (p, n, seed, peer, result)
        })
        .collect();

    let mut errors = [Vec::new(), Vec::new()];
    let mut headings = [Vec::new(), Vec::new()];
    let (mut count, mut wall_s) = (0, 0.0);
    let mut any_bump = false;
    println!(
        "{:<26} {:<10} {:<5} {:>4} {:>8} {:>6} {:>5}  clean failures",
        "program", "odometry", "robot", "runs", "success", "failed", "bumps"
    );
    for (p, (path, seeds, _, _)) in loaded.iter().enumerate() {
        for (n, (noise, _)) in noises.iter().enumerate() {
            for peer in [false, true] {
                let mine = results.iter().filter(|r| r.0 == p && r.1 == n && r.3 == peer);
                let (mut ok, mut failed, mut bumped) = (0, 0, 0);
                let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
                for (_, _, seed, _, result) in mine {
                    match result {
                        Ok(o) => {
                            let slot = usize::from(peer);
                            errors[slot].extend(o.errors.iter().map(|e| e.0));
                            headings[slot].extend(o.errors.iter().map(|e| e.1));
                            if !peer {
                                count += o.localizations;
                                wall_s += o.wall_s;
                                any_bump |= o.bumps > 0;
                            }
                            bumped += usize::from(o.bumps > 0);
                            if o.success {
                                ok += 1;
                            } else {
                                failed += 1;
                                let why = o.failure.clone().unwrap_or_default();
                                // The reason without its numbers, so that alike failures count together.
                                let kind: String =
                                    why.split(|c: char| c.is_ascii_digit()).next().unwrap_or("").trim().to_string();
                                *reasons.entry(kind).or_default() += 1;
                            }
                        }
                        Err(e) => {
                            failed += 1;
                            *reasons.entry(format!("seed {seed} cannot run: {e}")).or_default() += 1;
                        }
                    }
                }
                let robot = if peer { "odom" } else { "lidar" };
                let reasons: Vec<String> = reasons.iter().map(|(r, k)| format!("{k}x {r}")).collect();
                println!(
                    "{path:<26} {noise:<10} {robot:<5} {seeds:>4} {ok:>8} {failed:>6} {bumped:>5}  {}",
                    reasons.join("; ")
                );
            }
        }
    }
    for v in errors.iter_mut().chain(headings.iter_mut()) {
        v.sort_by(f64::total_cmp);
    }
    let mm = |v: &[f64], p: f64| percentile(v, p) * 1e3;
    let deg = |v: &[f64], p: f64| percentile(v, p).to_degrees();
    for (slot, name) in [(0, "ours (scans matched to the map)"), (1, "peer (odometry only)")] {
        println!(
            "{name}: {} localizations, error median {:.2} mm, p99 {:.2} mm, worst {:.2} mm; heading median {:.3} deg, p99 {:.3} deg",
            errors[slot].len(),
            mm(&errors[slot], 0.5),
            mm(&errors[slot], 0.99),
            mm(&errors[slot], 1.0),
            deg(&headings[slot], 0.5),
            deg(&headings[slot], 0.99)
        );
    }
    println!(
        "time per localization: {:.2} ms (wall clock, {count} localizations){}",
        if count > 0 { wall_s / count as f64 * 1e3 } else { f64::NAN },
        if any_bump { "; SOME RUN WITH SCANNERS BUMPED" } else { "; no run with scanners bumped" }
    );
    let (ours, peer) = (mm(&errors[0], 0.5), mm(&errors[1], 0.5));
    println!("localization: ours {ours:.2} mm | peer {peer:.2} mm | ratio {:.1}", peer / ours);
    ExitCode::SUCCESS
}
