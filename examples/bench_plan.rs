//! Wall time of `skillasm plan`: read and check the program, then run every step's machine on
//! the dry-run robot (placement, IK, motion planning, all of it), as the command does, minus
//! the printing. Repeated in one process; the first run includes nothing cached that later
//! runs lack (each run loads and checks again).
//!
//! Run: `cargo run --release --example bench_plan [-- PROGRAM] [--runs N]` (default
//! `programs/radio.asm`, 10 runs). There is no other planner of `.asm` programs to race, so
//! the peer figure is the target the project set itself: 2 s. The last line is
//! `plan: ours <median s> | peer 2.00 | ratio <2 / ours>`.

mod common;

use skillasm::backend::sim::SimRobot;
use skillasm::exec::{ExecOptions, arm_start, execute};
use skillasm::kinematics::bench::percentile;
use skillasm::skills::Coordination;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

const TARGET_S: f64 = 2.0;

fn main() -> ExitCode {
    let (program, runs) = match common::program_and_runs(10) {
        Ok(args) => args,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mut times = Vec::new();
    for run in 0..runs {
        let began = Instant::now();
        let mut checked = skillasm::pipeline::check_file(&program);
        let (Some(robot), Some(asm)) = (checked.robot(), checked.checked().cloned()) else {
            eprint!("{}", skillasm::diag::render_text(&checked.diagnostics, &checked.sources));
            return ExitCode::from(1);
        };
        let texts = checked.step_texts();
        let mut dry = match SimRobot::dry(&robot, &asm, &arm_start(&robot)) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        let options = ExecOptions::new(Coordination::Coordinated, 1, "dry", "");
        let report = match execute(&robot, &asm, &texts, &mut dry, &options, &AtomicBool::new(false), &mut |_| {}) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        let wall = began.elapsed().as_secs_f64();
        let verdict = match report.failure() {
            None => "all feasible".to_string(),
            Some(f) => format!("not feasible: {f}"),
        };
        println!("run {:>2}: {:.3} s wall, {} steps, {verdict}", run + 1, wall, report.steps.len());
        times.push(wall);
    }
    let median = percentile(&times, 50.0);
    println!(
        "{}: plan wall time median {median:.3} s, p90 {:.3} s, max {:.3} s over {runs} runs (target {TARGET_S:.1} s)",
        program.display(),
        percentile(&times, 90.0),
        percentile(&times, 100.0)
    );
    println!("plan: ours {median:.3} | peer {TARGET_S:.2} | ratio {:.2}", TARGET_S / median);
    ExitCode::SUCCESS
}
