//! `skillasm experiment closed-loop`: thesis fig. 5.15 on the simulated robot, with a
//! progress bar, the success table, why trials failed, the CSV and the bar chart.

use super::args::ClosedLoopArgs;
use super::outputs::{refuse_missing_folders, same_file};
use super::{CliError, progress};
use skillasm::backend::sim::Noise;
use skillasm::diag;
use skillasm::experiment::{self, Trial};
use skillasm::skills::tracked::Tracking;
use std::process::ExitCode;

pub fn closed_loop(args: &ClosedLoopArgs) -> Result<ExitCode, CliError> {
    let ClosedLoopArgs { trials, seed, odometry, survey, csv, svg } = args;
    if *trials == 0 {
        return Err(CliError::flag("--trials", "`--trials` must be at least 1").help("the thesis ran 100 per cell"));
    }
    if same_file(csv, svg) {
        return Err(CliError::input(format!("--csv and --svg name the same file `{}`", csv.display())));
    }
    refuse_missing_folders(&[("--csv", csv), ("--svg", svg)])?;
    let model = super::builtin_robot()?;
    let Some((base_scale, base_heading_per_m)) = odometry
        .split_once(',')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite() && *a >= 0.0 && *b >= 0.0)
    else {
        return Err(CliError::flag(
            "--odometry",
            format!("`--odometry {odometry}` must be SCALE,HEADING: two numbers of 0 or more"),
        )
        .help("the default is 0.03,0.02; `run` uses 0.01,0.005"));
    };
    let survey = super::survey_m(*survey)?;
    let total = 3 * experiment::DIAMETERS_M.len() * trials;
    let bar = progress(Some(total as u64), "closed loop [{bar:30}] {pos}/{len} trials, {elapsed} (eta {eta})");
    let started = std::time::Instant::now();
    let noise = Noise { base_scale, base_heading_per_m, survey_m: survey, ..Default::default() };
    let result = experiment::closed_loop(&model, *trials, *seed, noise, &|| bar.inc(1));
    bar.finish_and_clear();
    let results = result.map_err(|e| CliError::input(e.to_string()))?;
    let rates = experiment::rates(&results);
    println!(
        "closed-loop grasping, {trials} trials per cell, seed {seed}, odometry error {:.0}% and {base_heading_per_m} rad/sqrt(m), map error {:.0} mm ({:.0} s)",
        base_scale * 100.0,
        survey * 1e3,
        started.elapsed().as_secs_f64()
    );
    if let Some(line) = localization_line(&results) {
        println!("{line}");
    }
    print!("{:<34}", "method");
    for d in experiment::DIAMETERS_M {
        print!("{:>15}", format!("{:.0} cm", d * 100.0));
    }
    println!();
    for method in Tracking::ALL {
        print!("{:<34}", method.label());
        for (_, _, ok, n) in rates.iter().filter(|r| r.0 == method) {
            print!("{:>15}", format!("{:.0}% ({ok}/{n})", 100.0 * *ok as f64 / (*n).max(1) as f64));
        }
        println!();
    }
    print_reasons(&results);
    for (path, text) in [(csv, experiment::csv(&results)), (svg, experiment::svg(&rates))] {
        std::fs::write(path, text)
            .map_err(|e| CliError::input(format!("cannot write `{}`: {}", path.display(), diag::io_reason(&e))))?;
    }
    println!("trials: {}\nchart: {}", csv.display(), svg.display());
    Ok(ExitCode::SUCCESS)
}

/// The base's localization error over every trial's localizations: median, 99th percentile
/// and worst, in the plane.
fn localization_line(results: &[Trial]) -> Option<String> {
    let mut errors: Vec<f64> = results.iter().flat_map(|t| t.localization_errors_m.iter().copied()).collect();
    if errors.is_empty() {
        return None;
    }
    errors.sort_by(f64::total_cmp);
    let at = |q: f64| errors[((errors.len() - 1) as f64 * q).round() as usize] * 1e3;
    Some(format!(
        "the base localized {} times, {:.1} mm from the truth (median), {:.1} mm (99th percentile), {:.1} mm at worst",
        errors.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    ))
}

/// The six commonest reasons trials failed, their numbers masked so that one reason counts
/// once whatever its figures.
fn print_reasons(results: &[Trial]) {
    let mut reasons: Vec<(String, usize)> = Vec::new();
    for t in results.iter().filter(|t| !t.success) {
        let failure = t.failure.as_deref().unwrap_or("");
        // "step 1 P.T roll > State: reason" reads as its reason.
        let why = failure.split_once(": ").filter(|(path, _)| path.contains(" > ")).map_or(failure, |(_, r)| r);
        let mut key: String = why.split(" (").next().unwrap_or("").to_string();
        key = key.split(' ').map(|w| if w.parse::<f64>().is_ok() { "N" } else { w }).collect::<Vec<_>>().join(" ");
        if t.knocked_over {
            key.push_str(", the roll knocked over");
        }
        match reasons.iter_mut().find(|(k, _)| *k == key) {
            Some((_, n)) => *n += 1,
            None => reasons.push((key, 1)),
        }
    }
    reasons.sort_by_key(|r| std::cmp::Reverse(r.1));
    if !reasons.is_empty() {
        println!("why trials failed:");
        for (why, n) in reasons.iter().take(6) {
            println!("  {n:>4}  {why}");
        }
    }
}
