//! `skillasm experiment runs` and `experiment merge`: batch runs of programs on worlds over
//! seeds (thesis figs. 3.24 to 3.27), their table, CSV and box plots, and shards joined.

use super::args::{MergeArgs, RunsArgs};
use super::outputs::{named, refuse_foreign, refuse_missing_folders, refuse_overwrite, same_file};
use super::{CliError, plural, progress};
use skillasm::diag;
use skillasm::experiment::runs::{self, Row};
use skillasm::pipeline::Program;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub fn runs(args: &RunsArgs) -> Result<ExitCode, CliError> {
    let seeds = seeds(&args.seeds)?;
    let shard = args.shard.as_deref().map(shard).transpose()?;
    refuse_twice("program", &args.programs)?;
    refuse_twice("--world", &args.worlds)?;
    let outputs = named(&[("--csv", args.csv.as_deref()), ("--svg", args.svg.as_deref())]);
    let mut inputs: Vec<PathBuf> = args.programs.iter().chain(&args.worlds).cloned().collect();
    refuse_missing_folders(&outputs)?;
    refuse_foreign(&outputs, &ours)?;
    // Every program on every world, checked before any run is made.
    let mut programs: Vec<Vec<Program>> = Vec::new();
    for path in &args.programs {
        let worlds: Vec<Option<&Path>> =
            if args.worlds.is_empty() { vec![None] } else { args.worlds.iter().map(|w| Some(w.as_path())).collect() };
        let mut on = Vec::new();
        for world in worlds {
            let (program, read) = runs::prepare(path, world).map_err(|e| {
                let on = world.map_or(String::new(), |w| {
                    format!(" on `{}` (its `world` line, below, names the --world file)", diag::display_name(w))
                });
                CliError::input(format!("`{}`{on} cannot run:\n{e}", diag::display_name(path)))
            })?;
            inputs.extend(read);
            on.push(program);
        }
        programs.push(on);
    }
    // No output over a program, a world or a part, robot or mesh file the programs read.
    refuse_overwrite(&outputs, &inputs)?;
    let all = runs::jobs(args.programs.len(), args.worlds.len(), &seeds);
    let of = all.len();
    let jobs = match shard {
        Some((i, n)) => runs::shard(all, i, n),
        None => all,
    };
    let program_names: Vec<String> = args.programs.iter().map(|p| diag::display_name(p)).collect();
    let world_names: Vec<String> = args.worlds.iter().map(|p| diag::display_name(p)).collect();
    let experiment = runs::fingerprint(&program_names, &world_names, &seeds);
    let bar = progress(Some(jobs.len() as u64), "runs [{bar:30}] {pos}/{len}, {elapsed} (eta {eta})");
    let started = std::time::Instant::now();
    let rows = runs::run(&jobs, &programs, (&program_names, &world_names), &experiment, of, &|| bar.inc(1));
    bar.finish_and_clear();
    let which = shard.map_or(String::new(), |(i, n)| format!(" (shard {i}/{n} of {of})"));
    println!("{}{which} in {:.0} s", plural(rows.len(), "run"), started.elapsed().as_secs_f64());
    report(&rows, args.csv.as_deref(), args.svg.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// Whether an existing output file is one `runs` or `merge` wrote: a table with its header,
/// or an SVG.
fn ours(flag: &str, text: &str) -> bool {
    if flag == "--csv" { runs::is_table(text) } else { text.starts_with("<svg") }
}

/// Refuses a program or world given twice: its runs would be counted twice.
fn refuse_twice(what: &str, paths: &[PathBuf]) -> Result<(), CliError> {
    for (i, a) in paths.iter().enumerate() {
        if let Some(b) = paths[..i].iter().find(|b| same_file(a, b)) {
            return Err(CliError::input(format!(
                "{what} `{}` is given twice (also as `{}`); its runs would count twice",
                a.display(),
                b.display()
            )));
        }
    }
    Ok(())
}

pub fn merge(args: &MergeArgs) -> Result<ExitCode, CliError> {
    let outputs = named(&[("--csv", args.csv.as_deref()), ("--svg", args.svg.as_deref())]);
    refuse_overwrite(&outputs, &args.tables)?;
    refuse_foreign(&outputs, &ours)?;
    let mut tables = Vec::new();
    for path in &args.tables {
        let name = diag::display_name(path);
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::input(format!("cannot read `{name}`: {}", diag::io_reason(&e))))?;
        tables.push((name.clone(), runs::parse(&text, &name).map_err(|e| CliError::input(e.to_string()))?));
    }
    let rows = runs::merge(tables).map_err(|e| CliError::input(e.to_string()))?;
    match &args.csv {
        Some(_) => report(&rows, args.csv.as_deref(), args.svg.as_deref())?,
        None => {
            print!("{}", runs::csv(&rows));
            if let Some(svg) = &args.svg {
                write(svg, &runs::svg(&runs::groups(&rows), "batch runs"))?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The table on standard output, and the CSV and plots where asked.
fn report(rows: &[Row], csv: Option<&Path>, svg: Option<&Path>) -> Result<(), CliError> {
    let groups = runs::groups(rows);
    println!(
        "{:<44} {:>7}  {:>23}  {:>20}  {:>20}",
        "program", "ok", "total s: median [IQR]", "translation m", "rotation deg"
    );
    for g in &groups {
        let cell = |q: [f64; 5], digits: usize| {
            if q[2].is_finite() {
                format!("{:.*} [{:.*}, {:.*}]", digits, q[2], digits, q[1], digits, q[3])
            } else {
                "-".to_string()
            }
        };
        println!(
            "{:<44} {:>7}  {:>23}  {:>20}  {:>20}",
            runs::group_label(g),
            format!("{}/{}", g.succeeded, g.runs),
            cell(g.total_s, 1),
            cell(g.translation_m, 2),
            cell(g.rotation_deg, 0)
        );
    }
    for r in rows.iter().filter(|r| r.failure.is_some()) {
        println!("  job {} ({}, seed {}) failed: {}", r.job, r.program, r.seed, r.failure.as_deref().unwrap_or(""));
    }
    if let Some(csv) = csv {
        write(csv, &runs::csv(rows))?;
        println!("table written to {}", csv.display());
    }
    if let Some(svg) = svg {
        write(svg, &runs::svg(&groups, "batch runs: total time and platform traverse (thesis figs. 3.24, 3.26)"))?;
        println!("box plots written to {}", svg.display());
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text)
        .map_err(|e| CliError::input(format!("cannot write `{}`: {}", path.display(), diag::io_reason(&e))))
}

/// `1-10`, `1,4,7-9`: the seeds in order, each once.
fn seeds(spec: &str) -> Result<Vec<u64>, CliError> {
    let bad = |why: String| {
        CliError::flag("--seeds", format!("`--seeds {spec}`: {why}"))
            .help("give numbers and ranges, like `1-10` or `1,4,7-9`")
    };
    let mut out: Vec<u64> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for part in spec.split(',').map(str::trim) {
        let number = |s: &str| {
            let s = s.trim();
            if s.is_empty() {
                return Err(bad(if part.is_empty() {
                    "an entry is empty".to_string()
                } else {
                    format!("`{part}` has a number missing")
                }));
            }
            match s.parse::<u64>() {
                Ok(n) => Ok(n),
                Err(_) if s.bytes().all(|b| b.is_ascii_digit()) => Err(bad(format!("`{s}` is too large for a seed"))),
                Err(_) => Err(bad(format!("`{s}` is not a whole number of 0 or more"))),
            }
        };
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (number(a)?, number(b)?),
            None => (number(part)?, number(part)?),
        };
        if a > b {
            return Err(bad(format!("the range `{part}` runs backwards")));
        }
        if b - a >= 100_000 {
            return Err(bad(format!("the range `{part}` holds more than 100000 seeds")));
        }
        out.extend((a..=b).filter(|s| seen.insert(*s)));
    }
    Ok(out)
}

/// `I/N` with 1 <= I <= N.
fn shard(spec: &str) -> Result<(usize, usize), CliError> {
    let parsed = spec
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<usize>().ok()?, n.trim().parse::<usize>().ok()?)));
    match parsed {
        Some((i, n)) if i >= 1 && i <= n => Ok((i, n)),
        Some((i, n)) => Err(CliError::flag("--shard", format!("`--shard {spec}`: shard {i} of {n} does not exist"))
            .help(if n == 0 {
                "there is at least one shard: `--shard 1/1` is the whole run".to_string()
            } else {
                format!("shards count from 1 to N: `--shard 1/{n}` to `--shard {n}/{n}`")
            })),
        None => Err(CliError::flag("--shard", format!("`--shard {spec}` is not I/N"))
            .help("give the shard's number and how many there are, like `--shard 2/3`")),
    }
}
