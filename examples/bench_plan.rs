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

use skillasm::exec::ExecOptions;
use skillasm::kinematics::bench::percentile;
use skillasm::pipeline::On;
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
        let checked = match skillasm::pipeline::check_file(&program).into_program() {
            Ok((checked, _)) => checked,
            Err(failed) => {
                eprint!("{}", skillasm::diag::render_text(&failed.diagnostics, &failed.sources));
                return ExitCode::from(1);
            }
        };
        let options = ExecOptions::new(Coordination::Coordinated, 1, "dry", "");
        let result = checked
            .setup(On::DryRun)
            .and_then(|dry| skillasm::pipeline::run(&checked, dry, &options, &AtomicBool::new(false), &mut |_| {}));
        let report = match result {
            Ok(run) => run.report,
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
