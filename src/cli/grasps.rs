//! `skillasm grasps`: why each pick step takes its grasp and where the robot stands (thesis
//! sections 3.6 and 3.7).

use super::args::GraspsArgs;
use super::{CliError, load_program};
use skillasm::assembly::{Assembly, tasks::StepTask};
use skillasm::diag;
use skillasm::placement::{PlacementOptions, explain, sample::Sampler, select};
use std::process::ExitCode;

pub fn grasps(args: &GraspsArgs) -> Result<ExitCode, CliError> {
    let default = PlacementOptions::default();
    let options = PlacementOptions {
        samples: args.samples,
        min_manipulability: args.epsilon,
        report_top: args.top,
        seed: args.seed,
        ..default.clone()
    };
    if !(options.min_manipulability.is_finite() && options.min_manipulability >= 0.0) {
        return Err(CliError::flag(
            "--epsilon",
            format!("`--epsilon` must be a manipulability of 0 or more, not {}", options.min_manipulability),
        )
        .help(format!("the default is {}", default.min_manipulability)));
    }
    if options.samples < 2 {
        return Err(CliError::flag(
            "--samples",
            format!("`--samples {}`: Alg. 2 needs at least 2 samples, one per side", options.samples),
        )
        .help(format!("the default is {}", default.samples)));
    }
    let file = &args.file;
    let name = diag::display_name(file);
    let (program, sources) = load_program(file)?;
    let (asm, robot) = (&program.asm, &program.robot);
    let tasks = skillasm::assembly::tasks::replay(asm)
        .map_err(|e| CliError::input(format!("cannot replay the steps of `{name}`: {e}")))?;
    if let Some(n) = args.step {
        refuse_step(asm, &tasks, n, &name)?;
    }
    if tasks.is_empty() {
        println!("`{name}` has no P.R or P.I step: there are no grasp or platform decisions to explain");
        println!("  (P.U and P.T find their grasps at run time; `skillasm grasp-unknown` shows how)");
        return Ok(ExitCode::SUCCESS);
    }
    let mut sampler = Sampler::new(robot, &options).map_err(|e| CliError::input(e.to_string()))?;
    let mut start = robot.chain_config(&robot.zero_values());
    if let Some(w) = &asm.world {
        start[..3].copy_from_slice(&[w.robot_start.xy_m[0], w.robot_start.xy_m[1], w.robot_start.yaw_rad]);
    }
    let mut failed = Vec::new();
    for (i, task) in tasks.iter().filter(|t| args.step.is_none_or(|n| t.step.number() == n)).enumerate() {
        let step = &asm.steps[task.step.0 as usize];
        let text = &sources.get(step.span.file).text[step.span.range()];
        let text = text.split("//").next().unwrap_or(text);
        let selection = select::select(&mut sampler, asm, task, &start)
            .map_err(|e| CliError::failed(format!("step {}: {e}", task.step.number())))?;
        let camera = sampler.camera();
        let cx = explain::Context { robot, asm, task, step_text: text, camera, options: &options };
        if i > 0 {
            println!();
        }
        print!("{}", explain::explain(&cx, &selection));
        if selection.chosen.is_none() {
            failed.push(task.step.number().to_string());
        }
    }
    if failed.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    Err(CliError::failed(format!("no grasp works for step {} of `{name}`", failed.join(", ")))
        .help("the lines above say what blocks each candidate; add grasps to the part file or move the part"))
}

/// Refuses a `--step` that is not a step of the program, or a step with no part model.
fn refuse_step(asm: &Assembly, tasks: &[StepTask], n: usize, name: &str) -> Result<(), CliError> {
    if n == 0 || n > asm.steps.len() {
        return Err(CliError::flag("--step", format!("`--step {n}`: `{name}` has steps 1 to {}", asm.steps.len()))
            .help("steps are numbered from 1 in program order"));
    }
    if !tasks.iter().any(|t| t.step.number() == n) {
        return Err(CliError::flag(
            "--step",
            format!(
                "step {n} is a `{}`, which picks an object with no part model: its grasp is found while it runs",
                asm.steps[n - 1].keyword
            ),
        )
        .help("`skillasm grasps` explains P.R and P.I steps"));
    }
    Ok(())
}
