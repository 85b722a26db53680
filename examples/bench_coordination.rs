//! The comparison of thesis section 3.9.1: a program run on the simulated robot over several
//! seeds with base and arm moving together (coordinated, ours) and with the base first, then
//! the arm (sequential, the traditional approach, the peer), same planners and same limits.
//!
//! The thesis compares "the duration of all the trajectories" accumulated over the task (85 s
//! against 108 s, medians over 10 runs); that is the `moving` column and the last line. The
//! `total` column adds gripping and looking, which take the same time in both modes.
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
        let mut sim = SimRobot::new(&robot, &asm, &arm_start(&robot), options)?;
        let exec = ExecOptions::new(coordination, seed, "", "");
        execute(&robot, &asm, &texts, &mut sim, &exec, &AtomicBool::new(false), &mut |_| {}).map_err(|e| e.to_string())
    };
    let jobs: Vec<(Coordination, u64)> = [Coordination::Coordinated, Coordination::Sequential]
        .into_iter()
        .flat_map(|c| (1..=runs as u64).map(move |seed| (c, seed)))
        .collect();
    let results: Vec<_> = jobs.par_iter().map(|&(c, seed)| (c, seed, run(c, seed))).collect();

    println!("{}: {runs} seeds coordinated, {runs} sequential", program.display());
    println!("{:>4}  {:<11}  {:>9}  {:>9}  outcome", "seed", "mode", "moving s", "total s");
    let mut moving = [Vec::new(), Vec::new()];
    let mut total = [Vec::new(), Vec::new()];
    for (c, seed, result) in &results {
        let (name, slot) = match c {
            Coordination::Coordinated => ("coordinated", 0),
            Coordination::Sequential => ("sequential", 1),
        };
        match result {
            Ok(report) => {
                let outcome = match report.failure() {
                    None => "ok".to_string(),
                    Some(f) => format!("failed: {f}"),
                };
                println!("{seed:>4}  {name:<11}  {:>9.1}  {:>9.1}  {outcome}", report.moving_s, report.total_s);
                if report.failure().is_none() {
                    moving[slot].push(report.moving_s);
                    total[slot].push(report.total_s);
                }
            }
            Err(e) => println!("{seed:>4}  {name:<11}  {:>9}  {:>9}  cannot run: {e}", "-", "-"),
        }
    }
    if moving.iter().any(Vec::is_empty) {
        eprintln!("error: no run of one of the modes completed; nothing to compare");
        return ExitCode::from(2);
    }
    let (ours, peer) = (median(&moving[0]), median(&moving[1]));
    let (ours_total, peer_total) = (median(&total[0]), median(&total[1]));
    println!(
        "completed: {} of {runs} coordinated, {} of {runs} sequential (medians over completed runs)",
        moving[0].len(),
        moving[1].len()
    );
    println!(
        "median total (with gripping and looking): coordinated {ours_total:.1} s, sequential {peer_total:.1} s, {:.0}% less",
        100.0 * (1.0 - ours_total / peer_total)
    );
    println!(
        "median time in motion (thesis: 85 s against 108 s, 21% less): coordinated {ours:.1} s, sequential {peer:.1} s, {:.0}% less",
        100.0 * (1.0 - ours / peer)
    );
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
