//! The comparison of thesis section 3.9.1: a program run on the simulated robot over several
//! seeds with base and arm moving together (coordinated, ours) and with the base first, then
//! the arm (sequential, the traditional approach, the peer), same planners and same limits.
//!
//! The thesis compares "the duration of all the trajectories" accumulated over the task (85 s
//! against 108 s, medians over 10 runs, 21% less). Three measures are printed, each the
//! median over the completed runs: `planned`, the planned joint-space motions (where the two
//! modes differ); `moving`, every trajectory including the straight tool lines of approach,
//! lift and insert; `total`, the simulated time with gripping and looking too. The last line
//! is the total, the measure the project's target is set on.
//!
//! Run: `cargo run --release --example bench_coordination [-- PROGRAM] [--runs N]` (default
//! `programs/radio.asm`, 10 seeds each). The last line is
//! `coordination: ours <median s coordinated> | peer <median s sequential> | ratio <peer/ours>`.

mod common;

use rayon::prelude::*;
use skillasm::backend::sim::{SimOptions, SimRobot};
use skillasm::exec::{ExecOptions, RunReport, arm_start, execute};
use skillasm::skills::Coordination;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

fn main() -> ExitCode {
    let (program, runs) = match common::program_and_runs(10) {
        Ok(args) => args,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mut checked = skillasm::pipeline::check_file(&program);
    let Some(robot) = checked.robot() else {
        eprint!("{}", skillasm::diag::render_text(&checked.diagnostics, &checked.sources));
        return ExitCode::from(1);
    };
    let Some(asm) = checked.checked().cloned() else {
        eprint!("{}", skillasm::diag::render_text(&checked.diagnostics, &checked.sources));
        return ExitCode::from(1);
    };
    let texts = checked.step_texts();

    let run = |coordination: Coordination, seed: u64| -> Result<RunReport, String> {
        let options = SimOptions { seed, ..SimOptions::default() };
        let mut sim = SimRobot::new(&robot, &asm, &arm_start(&robot), options).map_err(|e| e.to_string())?;
        let exec = ExecOptions::new(coordination, seed, "", "");
        execute(&robot, &asm, &texts, &mut sim, &exec, &AtomicBool::new(false), &mut |_| {}).map_err(|e| e.to_string())
    };
    let jobs: Vec<(Coordination, u64)> = [Coordination::Coordinated, Coordination::Sequential]
        .into_iter()
        .flat_map(|c| (1..=runs as u64).map(move |seed| (c, seed)))
        .collect();
    let results: Vec<_> = jobs.par_iter().map(|&(c, seed)| (c, seed, run(c, seed))).collect();

    println!("{}: {runs} seeds coordinated, {runs} sequential", program.display());
    println!("{:>4}  {:<11}  {:>9}  {:>9}  {:>9}  outcome", "seed", "mode", "planned s", "moving s", "total s");
    // Per mode: planned, moving and total seconds of the completed runs.
    let mut measures = [[Vec::new(), Vec::new(), Vec::new()], [Vec::new(), Vec::new(), Vec::new()]];
    for (c, seed, result) in &results {
        let (name, slot) = match c {
            Coordination::Coordinated => ("coordinated", 0),
            Coordination::Sequential => ("sequential", 1),
        };
        match result {
            Ok(r) => {
                let outcome = match r.failure() {
                    None => "ok".to_string(),
                    Some(f) => format!("failed: {f}"),
                };
                println!(
                    "{seed:>4}  {name:<11}  {:>9.1}  {:>9.1}  {:>9.1}  {outcome}",
                    r.planned_s, r.moving_s, r.total_s
                );
                if r.failure().is_none() {
                    for (m, v) in measures[slot].iter_mut().zip([r.planned_s, r.moving_s, r.total_s]) {
                        m.push(v);
                    }
                }
            }
            Err(e) => println!("{seed:>4}  {name:<11}  {:>9}  {:>9}  {:>9}  cannot run: {e}", "-", "-", "-"),
        }
    }
    if measures.iter().any(|m| m[0].is_empty()) {
        eprintln!("error: no run of one of the modes completed; nothing to compare");
        return ExitCode::from(2);
    }
    println!(
        "completed: {} of {runs} coordinated, {} of {runs} sequential; medians (the thesis: 85 s against 108 s, 21% less):",
        measures[0][0].len(),
        measures[1][0].len()
    );
    let labels = ["planned joint-space motions", "all motions (with straight lines)", "total (with gripping, looking)"];
    let mut medians = [(0.0, 0.0); 3];
    for (k, label) in labels.iter().enumerate() {
        let (ours, peer) = (median(&measures[0][k]), median(&measures[1][k]));
        medians[k] = (ours, peer);
        println!(
            "  {label:<34} coordinated {ours:6.1} s, sequential {peer:6.1} s, {:3.0}% less",
            100.0 * (1.0 - ours / peer)
        );
    }
    let (ours, peer) = medians[2];
    println!("coordination: ours {ours:.1} | peer {peer:.1} | ratio {:.2}", peer / ours);
    ExitCode::SUCCESS
}

/// The middle value, or the mean of the two middle values of an even count.
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) }
}
