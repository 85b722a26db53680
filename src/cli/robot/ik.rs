//! `skillasm robot ik`: IK success and solve times on random reachable targets.

use super::super::args::IkArgs;
use super::super::{CliError, progress};
use super::load_robot_or_fail;
use skillasm::kinematics::{Budget, IkOptions, Mode, bench::Benchmark};
use std::process::ExitCode;

pub fn ik(args: &IkArgs) -> Result<ExitCode, CliError> {
    let IkArgs { samples, seed, arm_only, budget_ms, .. } = *args;
    let (robot, _) = load_robot_or_fail(&args.robot)?;
    if !(budget_ms.is_finite() && budget_ms > 0.0) {
        let message = "`--budget-ms` must be a positive number of milliseconds";
        return Err(CliError::flag("--budget-ms", message).help("the default is 5"));
    }
    if samples == 0 {
        return Err(CliError::flag("--samples", "`--samples` must be at least 1").help("the default is 1000"));
    }
    let budget = Budget::Time(std::time::Duration::from_secs_f64(budget_ms / 1000.0));
    let mut modes = vec![(Mode::ArmOnly, "arm only")];
    if !arm_only {
        modes.push((Mode::WholeBody, "whole body"));
    }
    for (mode, label) in modes {
        let options = IkOptions { mode, budget, ..IkOptions::default() };
        let bench = Benchmark::new(&robot.chain, mode, samples, seed);
        let bar = progress(Some(samples as u64), "{msg} [{bar:30}] {pos}/{len}");
        bar.set_message(label.to_string());
        let report = bench.run(&options, seed, || bar.inc(1));
        bar.finish_and_clear();
        let joints = if mode == Mode::ArmOnly { robot.chain.arm.joints.len() } else { robot.chain.dof() };
        println!(
            "{label} ({joints} joints{}): {samples} targets, {budget_ms} ms budget each, tolerance 1e-5 m and 1e-4 rad",
            if mode == Mode::ArmOnly { ", base frozen" } else { "" }
        );
        println!("  {}", report.summary());
    }
    Ok(ExitCode::SUCCESS)
}
