//! `skillasm plan`: every step on the dry-run robot; feasible or the failing state path.

use super::args::PlanArgs;
use super::{CliError, load_program};
use skillasm::diag;
use skillasm::exec::{ExecOptions, RunReport};
use skillasm::pipeline::{self, On, RunError};
use skillasm::skills::Coordination;
use std::process::ExitCode;

pub fn plan(args: &PlanArgs) -> Result<ExitCode, CliError> {
    let (program, _) = load_program(&args.file)?;
    let options = exec_options(args.sequential, args.seed, "dry", "");
    let started = std::time::Instant::now();
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let dry = program.setup(On::DryRun).map_err(run_error)?;
    let run = pipeline::run(&program, dry, &options, &interrupt, &mut |_| {}).map_err(run_error)?;
    print_steps(&program.asm, &run.report);
    let wall = started.elapsed().as_secs_f64();
    let name = diag::display_name(&args.file);
    if let Some(f) = run.report.failure() {
        let step = run.report.steps.last().map_or(0, |s| s.number);
        let mut error = CliError::failed(format!("step {step} of `{name}` is not feasible: {}", f.reason))
            .help(format!("`skillasm grasps {name} --step {step}` explains the grasp and platform decisions"));
        if let Some(other) = other_order(&program) {
            error = error.help(format!(
                "another order of these steps passes every rule: {other} (`skillasm sequence {name}` plans the \
                 best orders on this robot)"
            ));
        }
        return Err(error);
    }
    println!(
        "{name}: all {} steps feasible; estimated {:.1} s on the robot ({}; planned in {wall:.1} s)",
        run.report.steps.len(),
        run.report.total_s,
        if args.sequential { "base, then arm" } else { "base and arm together" }
    );
    Ok(ExitCode::SUCCESS)
}

/// The search's best order of the program's steps (`skillasm sequence`, without planning) that
/// is not the program's own, as program lines joined by `; `.
fn other_order(program: &skillasm::pipeline::Program) -> Option<String> {
    use skillasm::sequence::{self, SearchOptions, TimeModel};
    let asm = &program.asm;
    let product = skillasm::assembly::product::Product::of(asm).ok()?;
    let own = sequence::own_order(asm);
    let options = SearchOptions { sequences: 4, max_expansions: 20_000 };
    let found = sequence::search(asm, &product, &TimeModel::of(&program.robot), options);
    let other = found.sequences.iter().find(|s| s.steps != own)?;
    Some(sequence::text::step_lines(asm, &product, other).join("; "))
}

/// Per step: feasible or not, the grasp, the pinch of a P.U, the platform locations.
fn print_steps(asm: &skillasm::assembly::Assembly, report: &RunReport) {
    for s in &report.steps {
        match &s.outcome {
            Ok(()) => println!("step {} {}: feasible, {:.1} s", s.number, s.text, s.duration_s),
            Err(f) => println!("step {} {}: not feasible\n  {f}", s.number, s.text),
        }
        if let Some(g) = &s.grasp
            && let Some(ty) = asm.steps[s.number - 1].picked().and_then(|n| asm.part_type(asm.owner(n)))
        {
            println!("  grasp {} of {} of `{}`, P(C) = {:.2}", g.index + 1, ty.grasps.len(), ty.name, g.p_task);
        }
        if let Some(pinch) = &s.pinch {
            let at = pinch.world_from_tool.translation;
            println!(
                "  pinch synthesized on the fused model: P(S) = {:.2}, {:.1} cm wide, at (x {:.3} m, y {:.3} m, z {:.3} m)",
                pinch.probability,
                pinch.width_m * 100.0,
                at.x,
                at.y,
                at.z
            );
        }
        if let Some(p) = &s.platform {
            println!(
                "  platform: pick from (x {:.2} m, y {:.2} m, θ {:.0}°), place from (x {:.2} m, y {:.2} m, θ {:.0}°), cost {:.3}",
                p.pick[0],
                p.pick[1],
                p.pick[2].to_degrees(),
                p.place[0],
                p.place[1],
                p.place[2].to_degrees(),
                p.cost
            );
        }
    }
}

/// The options of a `plan` or `run`: base and arm together or in turn, the skills' seed, and
/// the labels the trace carries.
pub(super) fn exec_options(sequential: bool, seed: u64, mode: &str, faults: &str) -> ExecOptions {
    let coordination = if sequential { Coordination::Sequential } else { Coordination::Coordinated };
    ExecOptions::new(coordination, seed, mode, faults)
}

/// A program that cannot run at all: a broken setup (exit 1).
pub(super) fn run_error(e: RunError) -> CliError {
    match e {
        RunError::Exec(e) => setup_failed(&e),
        other => CliError::input(other.to_string()),
    }
}

/// The machines could not be compiled or the steps replayed (exit 1).
pub(super) fn setup_failed(e: &skillasm::exec::ExecError) -> CliError {
    CliError::input(e.to_string()).help("`skillasm check` and `skillasm grasps` work on this program")
}
