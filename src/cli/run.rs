//! `skillasm run`: the program on the simulated robot, with a progress line, Ctrl-C, the
//! trace, the summary and the HTML report.

use super::args::RunArgs;
use super::outputs::{files_read, named, refuse_overwrite};
use super::plan::{exec_options, run_error};
use super::{CliError, load_program, progress};
use skillasm::backend::sim::{Faults, Noise, SimOptions};
use skillasm::diag;
use skillasm::pipeline::{self, On};
use skillasm::report::trace::{self, Event};
use skillasm::report::{Summary, SummaryError};
use std::io::Write;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pub fn run(args: &RunArgs) -> Result<ExitCode, CliError> {
    let sim_options = sim_options(args)?;
    let (program, sources) = load_program(&args.file)?;
    let (trace_path, report_path) = (args.trace.as_deref(), args.report.as_deref());
    let outputs = named(&[("--trace", trace_path), ("--report", report_path)]);
    let inputs: Vec<_> = files_read(&sources).into_iter().chain([args.file.clone()]).collect();
    refuse_overwrite(&outputs, &inputs).map_err(|e| e.help("name another file"))?;
    let sim = program.setup(On::Simulator(sim_options));
    let sim = sim.map_err(run_error)?;
    let mut trace_file = match trace_path.map(std::fs::File::create).transpose() {
        Ok(file) => file.map(std::io::BufWriter::new),
        Err(e) => {
            let path = trace_path.map_or(String::new(), |t| t.display().to_string());
            return Err(CliError::input(format!("cannot write the trace `{path}`: {}", diag::io_reason(&e))));
        }
    };
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));

    let mode = if args.sequential { "sequential" } else { "coordinated" };
    let options = exec_options(args.sequential, args.seed, mode, &faults_label(args));
    let bar = progress(None, "{spinner} {msg}");
    let steps = program.asm.steps.len();
    let mut write_failed = None;
    let started = std::time::Instant::now();
    let result = pipeline::run(&program, sim, &options, &interrupt, &mut |event| {
        if let Event::Enter { t_s, path } = event {
            bar.set_message(format!("{}  ({t_s:.1} s)", state_line(path, steps)));
            bar.tick();
        }
        if let Some(out) = trace_file.as_mut()
            && let Err(e) = writeln!(out, "{}", trace::to_line(event))
        {
            write_failed.get_or_insert(e);
        }
    });
    bar.finish_and_clear();
    if let Some(mut out) = trace_file
        && let Err(e) = out.flush()
    {
        write_failed.get_or_insert(e);
    }
    let run = result.map_err(run_error)?;
    let wall_s = started.elapsed().as_secs_f64();
    // Computed once, for the text and the page.
    let summary = run.summary();
    match &summary {
        Ok(summary) => print!("{}", summary.render_text()),
        Err(e) => println!("(no summary: {e}); total {:.1} s", run.report.total_s),
    }
    // On standard error: the wall time differs from run to run, the rest of the output not.
    eprintln!(
        "simulated {:.1} s in {wall_s:.1} s of wall time: {:.0}x real time",
        run.report.total_s,
        run.report.total_s / wall_s.max(1e-9)
    );
    if let Some(e) = write_failed {
        return Err(CliError::failed(format!("cannot write the trace: {}", diag::io_reason(&e))));
    }
    if let Some(path) = report_path {
        write_report(&run, &summary, path)?;
    }
    if let Some(path) = trace_path {
        println!("trace: {}", path.display());
    }
    if run.report.interrupted {
        eprintln!("stopped: the robot was halted; the trace holds everything up to here");
        return Ok(ExitCode::from(130));
    }
    finish(&run, &summary)
}

/// How a run that was not stopped exits: 0 when every step succeeded and the simulator saw
/// every insert seat; 2 with why otherwise. The skills cannot tell an insert that went to its
/// depth but did not seat (a real robot would need to look), and a user trusting `run` must
/// not read "done" for a product that is not assembled.
fn finish(run: &pipeline::Run, summary: &Result<Summary, SummaryError>) -> Result<ExitCode, CliError> {
    if let Some(f) = run.report.failure() {
        return Err(CliError::failed(format!("the run failed at {f}")));
    }
    let unseated = summary.as_ref().map_or(&[][..], |s| s.unseated.as_slice());
    match unseated {
        [] => Ok(ExitCode::SUCCESS),
        [why, more @ ..] => Err(CliError::failed(format!(
            "every step succeeded, but the product is not assembled: {why}{}",
            if more.is_empty() { String::new() } else { format!(" (and {} more)", more.len()) }
        ))),
    }
}

/// The simulated robot's options from `--seed`, `--faults` and `--survey`.
fn sim_options(args: &RunArgs) -> Result<SimOptions, CliError> {
    let faults = Faults::parse(&args.faults).map_err(|e| {
        CliError::flag("--faults", format!("`--faults {}`: {e}", args.faults))
            .help("for example `--faults grasp_slip=0.1,detect_fail=0.1,base_drift=0.01,lidar_off`")
    })?;
    let noise = Noise { survey_m: super::survey_m(args.survey)?, ..Noise::default() };
    Ok(SimOptions { seed: args.seed, faults, noise, ..SimOptions::default() })
}

/// The faults as the summary and the trace's start line tell them: `--faults`, and the map's
/// error (`--survey`), which is the world's.
fn faults_label(args: &RunArgs) -> String {
    match (args.faults.is_empty(), args.survey > 0.0) {
        (_, false) => args.faults.clone(),
        (true, true) => format!("survey={}", args.survey),
        (false, true) => format!("{},survey={}", args.faults, args.survey),
    }
}

/// Writes the one-page HTML report of `run` to `path` (or says why there is none).
fn write_report(
    run: &pipeline::Run,
    summary: &Result<skillasm::report::Summary, skillasm::report::SummaryError>,
    path: &std::path::Path,
) -> Result<(), CliError> {
    match summary {
        Ok(summary) => {
            std::fs::write(path, run.html(summary)).map_err(|e| {
                CliError::failed(format!("cannot write the report `{}`: {}", path.display(), diag::io_reason(&e)))
            })?;
            println!("report: {}", path.display());
        }
        Err(e) => eprintln!("error: no report: {e}"),
    }
    Ok(())
}

/// The progress line of a state entered: `step 3/9 P.I ... > PickObjectA > GraspObject`.
fn state_line(path: &[String], steps: usize) -> String {
    let (step, rest) = path.split_first().map_or(("", &[][..]), |(s, r)| (s.as_str(), r));
    let number = step.split_whitespace().nth(1).unwrap_or("?");
    let label = step.splitn(3, ' ').nth(2).unwrap_or(step);
    let mut line = format!("step {number}/{steps} {label}");
    for state in rest {
        line.push_str(" > ");
        line.push_str(state);
    }
    line
}
