//! Batch runs on the simulated robot (thesis section 3.9, experiments II and III: figs. 3.24
//! to 3.27): every program on every world for every seed, one row each with the total time
//! and the platform's traverse in translation and rotation, as the thesis's box plots draw
//! them.
//!
//! The jobs are numbered in the order program, world, seed; a shard `I/N` runs the jobs whose
//! number leaves `I - 1` divided by `N` (every N-th, so that each shard gets some of every
//! program), and [`merge`] joins shards back into exactly the rows of one whole run: each run
//! depends on its job alone (its seed), never on which shard or thread ran it.

use crate::backend::sim::SimOptions;
use crate::exec::ExecOptions;
use crate::pipeline::{On, Program};
use crate::skills::Coordination;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// One run to make: the program and world as the user named them (their indices into the
/// lists of [`jobs`]) and the seed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    pub index: usize,
    pub program: usize,
    pub world: usize,
    pub seed: u64,
}

/// One run's row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// What identifies the experiment: a hash of its programs, worlds and seeds as named
    /// ([`fingerprint`]), the same in every shard of it.
    pub experiment: String,
    pub job: usize,
    /// How many jobs the whole experiment has.
    pub of: usize,
    pub program: String,
    /// The world file as named, or `-` for the program's own.
    pub world: String,
    pub seed: u64,
    /// Why it failed (a step's failure, an insert that did not seat); `None`: it succeeded.
    pub failure: Option<String>,
    pub total_s: f64,
    pub moving_s: f64,
    pub translation_m: f64,
    pub rotation_deg: f64,
}

/// Why the runs cannot be made or the tables joined.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunsError {
    #[error("{0}")]
    Program(String),
    #[error("{file}: {why}")]
    Csv { file: String, why: String },
}

/// Every job: each program on each world (`worlds` programs' own world when 0) for each seed.
pub fn jobs(programs: usize, worlds: usize, seeds: &[u64]) -> Vec<Job> {
    let mut out = Vec::new();
    for program in 0..programs {
        for world in 0..worlds.max(1) {
            for &seed in seeds {
                out.push(Job { index: out.len(), program, world, seed });
            }
        }
    }
    out
}

/// The experiment's name in its tables: FNV-1a (64 bits, hex) of its programs, worlds and
/// seeds as the user named them, so that shards of one command join and shards of another do
/// not.
pub fn fingerprint(programs: &[String], worlds: &[String], seeds: &[u64]) -> String {
    let text = format!("{}\n{}\n{seeds:?}", programs.join("\0"), worlds.join("\0"));
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    format!("{hash:016x}")
}

/// The jobs of shard `i` of `n` (1-based `i`).
pub fn shard(jobs: Vec<Job>, i: usize, n: usize) -> Vec<Job> {
    jobs.into_iter().filter(|j| j.index % n == i - 1).collect()
}

/// A program checked for running, with `world` (a world file) in place of its own when given.
/// Its errors, rendered, when it does not check.
pub fn prepare(path: &Path, world: Option<&Path>) -> Result<(Program, Vec<std::path::PathBuf>), RunsError> {
    let text = crate::diag::read_input(path)
        .map_err(|e| RunsError::Program(format!("cannot read `{}`: {}", path.display(), crate::diag::io_reason(&e))))?;
    let text = String::from_utf8(crate::diag::without_bom(text))
        .map_err(|_| RunsError::Program(format!("`{}` is not valid UTF-8 text; `check` says where", path.display())))?;
    let text = match world {
        None => text,
        Some(world) => {
            let absolute = world.canonicalize().map_err(|e| {
                RunsError::Program(format!(
                    "cannot read the world file `{}`: {}",
                    world.display(),
                    crate::diag::io_reason(&e)
                ))
            })?;
            let replaced = crate::dsl::rewrite_paths(&text, |kind, _| {
                (kind == crate::dsl::PathStatement::World).then(|| absolute.to_string_lossy().into_owned())
            });
            replaced
                .ok_or_else(|| RunsError::Program(format!("`{}` does not parse; `check` says why", path.display())))?
        }
    };
    let checked = crate::pipeline::check_source(path, text.into_bytes());
    let rendered = crate::diag::render_text(&checked.diagnostics, &checked.sources);
    match checked.into_program() {
        Ok((program, sources)) => {
            let read = sources.names().map(std::path::PathBuf::from).chain(crate::mesh::files_read()).collect();
            Ok((program, read))
        }
        Err(_) => Err(RunsError::Program(rendered)),
    }
}

/// Makes `jobs` (on every core) with the programs of `programs[job.program][job.world]`,
/// calling `done` after each; the rows in job order.
pub fn run(
    jobs: &[Job],
    programs: &[Vec<Program>],
    names: (&[String], &[String]),
    experiment: &str,
    of: usize,
    done: &(dyn Fn() + Sync),
) -> Vec<Row> {
    let (program_names, world_names) = names;
    jobs.par_iter()
        .map(|job| {
            let program = &programs[job.program][job.world];
            let mut row = run_one(program, job.seed);
            row.experiment = experiment.to_string();
            row.job = job.index;
            row.of = of;
            row.program = program_names[job.program].clone();
            row.world = world_names.get(job.world).cloned().unwrap_or_else(|| "-".to_string());
            done();
            row
        })
        .collect()
}

/// One run of `program` on the simulator with `run`'s defaults and `seed`.
fn run_one(program: &Program, seed: u64) -> Row {
    let mut row = Row {
        experiment: String::new(),
        job: 0,
        of: 0,
        program: String::new(),
        world: String::new(),
        seed,
        failure: None,
        total_s: 0.0,
        moving_s: 0.0,
        translation_m: 0.0,
        rotation_deg: 0.0,
    };
    let exec = ExecOptions::new(Coordination::Coordinated, seed, "coordinated", "");
    let run = program
        .setup(On::Simulator(SimOptions { seed, ..SimOptions::default() }))
        .and_then(|sim| crate::pipeline::run(program, sim, &exec, &AtomicBool::new(false), &mut |_| {}));
    let run = match run {
        Ok(run) => run,
        Err(e) => {
            row.failure = Some(e.to_string());
            return row;
        }
    };
    row.total_s = run.report.total_s;
    row.moving_s = run.report.moving_s;
    match run.summary() {
        Ok(summary) => {
            row.translation_m = summary.traverse.translation_m;
            row.rotation_deg = summary.traverse.rotation_rad.to_degrees();
            row.failure = match (run.report.failure(), summary.unseated.first()) {
                (Some(f), _) => Some(f.to_string()),
                (None, Some(why)) => Some(why.clone()),
                (None, None) => None,
            };
        }
        Err(e) => row.failure = Some(format!("the run's events give no summary: {e}")),
    }
    row
}

const HEADER: &str = "experiment,job,of,program,world,seed,outcome,total_s,moving_s,translation_m,rotation_deg,failure";

/// Whether `text` is a table this module wrote (its header line): one that may be replaced.
pub fn is_table(text: &str) -> bool {
    text.lines().next() == Some(HEADER)
}

/// A CSV field: quoted, with its quotes doubled, when it holds a comma, a quote or a newline.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}

/// The rows as CSV, in job order.
pub fn csv(rows: &[Row]) -> String {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.job);
    let mut out = format!("{HEADER}\n");
    for r in sorted {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{:.2},{:.2},{:.3},{:.1},{}\n",
            r.experiment,
            r.job,
            r.of,
            field(&r.program),
            field(&r.world),
            r.seed,
            if r.failure.is_none() { "succeeded" } else { "failed" },
            r.total_s,
            r.moving_s,
            r.translation_m,
            r.rotation_deg,
            field(r.failure.as_deref().unwrap_or("")),
        ));
    }
    out
}

/// The fields of one CSV line (quotes as [`field`] writes them).
fn fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                current.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut current)),
            (c, _) => current.push(c),
        }
    }
    out.push(current);
    out
}

/// Reads rows that [`csv`] wrote; `file` names the table in errors.
pub fn parse(text: &str, file: &str) -> Result<Vec<Row>, RunsError> {
    let error =
        |line: usize, why: String| RunsError::Csv { file: file.to_string(), why: format!("line {line}: {why}") };
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h == HEADER => {}
        None => return Err(RunsError::Csv { file: file.to_string(), why: "the file is empty".to_string() }),
        _ => return Err(error(1, format!("the header is not `{HEADER}`: not a table of `experiment runs`"))),
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
        let n = k + 2;
        let f = fields(line);
        let [experiment, job, of, program, world, seed, outcome, total, moving, translation, rotation, failure] =
            f.as_slice()
        else {
            return Err(error(n, format!("{} fields, not 12", f.len())));
        };
        let number =
            |what: &str, s: &str| s.parse::<f64>().map_err(|_| error(n, format!("`{s}` is not a number ({what})")));
        let whole = |what: &str, s: &str| {
            s.parse::<u64>().map_err(|_| error(n, format!("`{s}` is not a whole number ({what})")))
        };
        let failed = match outcome.as_str() {
            "succeeded" => false,
            "failed" => true,
            other => return Err(error(n, format!("`{other}` is neither `succeeded` nor `failed`"))),
        };
        rows.push(Row {
            experiment: experiment.clone(),
            job: whole("job", job)? as usize,
            of: whole("of", of)? as usize,
            program: program.clone(),
            world: world.clone(),
            seed: whole("seed", seed)?,
            failure: failed.then(|| failure.clone()),
            total_s: number("total_s", total)?,
            moving_s: number("moving_s", moving)?,
            translation_m: number("translation_m", translation)?,
            rotation_deg: number("rotation_deg", rotation)?,
        });
    }
    Ok(rows)
}

/// Joins the rows of shards (each with the name of its file) into the rows of the whole
/// experiment: every job once, all of one experiment.
pub fn merge(tables: Vec<(String, Vec<Row>)>) -> Result<Vec<Row>, RunsError> {
    let mut by_job: BTreeMap<usize, (String, Row)> = BTreeMap::new();
    let mut of: Option<(usize, String, String)> = None;
    for (file, rows) in tables {
        for row in rows {
            let bad = |why: String| RunsError::Csv { file: file.clone(), why };
            match &of {
                Some((n, experiment, first)) if *n != row.of || *experiment != row.experiment => {
                    return Err(bad(format!(
                        "it is a shard of another experiment than `{first}` (experiment {} of {} runs, not {experiment} of \
                         {n}): shards join only when one command, with the same programs, worlds and seeds, made them all",
                        row.experiment, row.of
                    )));
                }
                None => of = Some((row.of, row.experiment.clone(), file.clone())),
                _ => {}
            }
            if row.job >= row.of {
                return Err(bad(format!("job {} is past the experiment's {} jobs", row.job, row.of)));
            }
            if let Some((other, _)) = by_job.get(&row.job) {
                return Err(bad(format!("job {} is also in `{other}`: a shard given twice?", row.job)));
            }
            by_job.insert(row.job, (file.clone(), row));
        }
    }
    let Some((n, _, _)) = of else { return Ok(Vec::new()) };
    let missing: Vec<String> = (0..n).filter(|j| !by_job.contains_key(j)).map(|j| j.to_string()).collect();
    if !missing.is_empty() {
        let shown = if missing.len() > 8 {
            format!("{} and {} more", missing[..8].join(", "), missing.len() - 8)
        } else {
            missing.join(", ")
        };
        let which =
            if missing.len() == 1 { format!("job {shown} of {n} is") } else { format!("jobs {shown} of {n} are") };
        return Err(RunsError::Csv {
            file: "the shards".to_string(),
            why: format!("{which} in none of them: a shard is missing"),
        });
    }
    Ok(by_job.into_values().map(|(_, row)| row).collect())
}

/// A group's statistics: runs, successes, and the quartiles of each measure over its runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub program: String,
    pub world: String,
    pub runs: usize,
    pub succeeded: usize,
    /// Minimum, first quartile, median, third quartile, maximum: total time, translation,
    /// rotation, over the runs that succeeded.
    pub total_s: [f64; 5],
    pub translation_m: [f64; 5],
    pub rotation_deg: [f64; 5],
}

/// The five-number summary of `xs` (quartiles by linear interpolation); NaN when empty.
pub fn five_numbers(xs: &[f64]) -> [f64; 5] {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if v.is_empty() {
            return f64::NAN;
        }
        let at = p * (v.len() - 1) as f64;
        let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (at - lo as f64)
    };
    [q(0.0), q(0.25), q(0.5), q(0.75), q(1.0)]
}

/// The rows grouped by program and world, in the order they first appear.
pub fn groups(rows: &[Row]) -> Vec<Group> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let key = (r.program.clone(), r.world.clone());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(program, world)| {
            let of: Vec<&Row> = rows.iter().filter(|r| r.program == program && r.world == world).collect();
            let ok: Vec<&&Row> = of.iter().filter(|r| r.failure.is_none()).collect();
            let measure = |f: fn(&Row) -> f64| five_numbers(&ok.iter().map(|r| f(r)).collect::<Vec<_>>());
            Group {
                runs: of.len(),
                succeeded: ok.len(),
                total_s: measure(|r| r.total_s),
                translation_m: measure(|r| r.translation_m),
                rotation_deg: measure(|r| r.rotation_deg),
                program,
                world,
            }
        })
        .collect()
}

/// One of a group's measures, as its five numbers.
type Measure = fn(&Group) -> [f64; 5];

/// The groups as three box plots side by side (total time, translation, rotation), as the
/// thesis's figs. 3.24 and 3.26 draw them; each box spans the quartiles with the median
/// across it, the whiskers reach the extremes.
pub fn svg(groups: &[Group], title: &str) -> String {
    let panels: [(&str, Measure); 3] = [
        ("total time (s)", |g| g.total_s),
        ("platform translation (m)", |g| g.translation_m),
        ("platform rotation (deg)", |g| g.rotation_deg),
    ];
    let (panel_w, h, top, bottom, left) = (300.0, 380.0, 50.0, 90.0, 50.0);
    let w = left + panels.len() as f64 * panel_w;
    let plot_h = h - top - bottom;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{:.1}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        crate::html::escape(title)
    );
    for (p, (label, of)) in panels.iter().enumerate() {
        let x0 = left + p as f64 * panel_w;
        let values: Vec<f64> = groups.iter().flat_map(of).filter(|v| v.is_finite()).collect();
        let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        let (lo, hi) =
            if lo.is_finite() { (lo - 0.05 * (hi - lo + 1e-9), hi + 0.05 * (hi - lo + 1e-9)) } else { (0.0, 1.0) };
        let y = |v: f64| top + plot_h * (1.0 - (v - lo) / (hi - lo));
        out.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"12\">{label}</text>\n<line x1=\"{:.1}\" y1=\"{top}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#888\"/>\n",
            x0 + panel_w / 2.0,
            top - 10.0,
            x0 + 10.0,
            x0 + 10.0,
            top + plot_h
        ));
        for k in 0..=4 {
            let v = lo + (hi - lo) * k as f64 / 4.0;
            out.push_str(&format!(
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#eee\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"9\">{}</text>\n",
                x0 + 10.0,
                y(v),
                x0 + panel_w - 10.0,
                y(v),
                x0 + 8.0,
                y(v) + 3.0,
                if hi - lo > 20.0 { format!("{v:.0}") } else { format!("{v:.1}") }
            ));
        }
        let slot = (panel_w - 30.0) / groups.len().max(1) as f64;
        for (g, group) in groups.iter().enumerate() {
            let [min, q1, median, q3, max] = of(group);
            let cx = x0 + 20.0 + slot * (g as f64 + 0.5);
            let half = (slot * 0.3).min(25.0);
            if median.is_finite() {
                out.push_str(&format!(
                    "<line x1=\"{cx:.1}\" y1=\"{:.1}\" x2=\"{cx:.1}\" y2=\"{:.1}\" stroke=\"#333\"/>\n<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#9ecae1\" stroke=\"#333\"><title>{}: median {median:.2}, quartiles {q1:.2} to {q3:.2}, {} runs</title></rect>\n<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#c00\" stroke-width=\"2\"/>\n",
                    y(max),
                    y(min),
                    cx - half,
                    y(q3),
                    2.0 * half,
                    (y(q1) - y(q3)).max(1.0),
                    crate::html::escape(&group_label(group)),
                    group.succeeded,
                    cx - half,
                    y(median),
                    cx + half,
                    y(median)
                ));
            }
            out.push_str(&format!(
                "<text x=\"{cx:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"9\" transform=\"rotate(-35 {cx:.1} {:.1})\">{}</text>\n",
                top + plot_h + 14.0,
                top + plot_h + 14.0,
                crate::html::escape(&group_label(group))
            ));
        }
    }
    out.push_str("</svg>\n");
    out
}

/// `radio_seq2.asm` or `radio.asm on radio_b.world.yaml`: a group as the plots and tables
/// name it (file names only).
pub fn group_label(g: &Group) -> String {
    let short = |s: &str| Path::new(s).file_name().map_or(s.to_string(), |f| f.to_string_lossy().into_owned());
    if g.world == "-" { short(&g.program) } else { format!("{} on {}", short(&g.program), short(&g.world)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(job: usize, of: usize, failure: Option<&str>) -> Row {
        Row {
            experiment: "0123456789abcdef".to_string(),
            job,
            of,
            program: "a, \"b\".asm".to_string(),
            world: "-".to_string(),
            seed: job as u64 + 1,
            failure: failure.map(str::to_string),
            total_s: 100.0 + job as f64,
            moving_s: 80.0,
            translation_m: 10.5,
            rotation_deg: 890.0,
        }
    }

    #[test]
    fn shards_merged_give_the_rows_of_one_run_and_a_missing_or_doubled_shard_is_refused() {
        let all = jobs(2, 3, &[1, 2, 3]);
        assert_eq!(all.len(), 18);
        let mut covered: Vec<usize> = (1..=4).flat_map(|i| shard(all.clone(), i, 4)).map(|j| j.index).collect();
        covered.sort();
        assert_eq!(covered, (0..18).collect::<Vec<_>>());
        let rows: Vec<Row> = (0..5).map(|j| row(j, 5, (j == 3).then_some("step 2, \"x\" failed"))).collect();
        let whole = csv(&rows);
        let a: Vec<Row> = rows.iter().filter(|r| r.job % 2 == 0).cloned().collect();
        let b: Vec<Row> = rows.iter().filter(|r| r.job % 2 == 1).cloned().collect();
        let parsed = |rows: &[Row], name: &str| parse(&csv(rows), name).expect("parses");
        let merged = merge(vec![("b".into(), parsed(&b, "b")), ("a".into(), parsed(&a, "a"))]).expect("merges");
        assert_eq!(csv(&merged), whole);
        assert!(merge(vec![("a".into(), parsed(&a, "a"))]).is_err());
        assert!(merge(vec![("a".into(), parsed(&a, "a")), ("a2".into(), parsed(&a, "a2"))]).is_err());
        assert!(parse("job,of\n", "x").is_err());
        assert!(parse("", "x").is_err());
        // A shard of another experiment with the same number of runs is refused.
        let mut other = parsed(&b, "b");
        for r in &mut other {
            r.experiment = fingerprint(&["other.asm".to_string()], &[], &[1, 2]);
        }
        assert!(merge(vec![("a".into(), parsed(&a, "a")), ("o".into(), other)]).is_err());
        assert_ne!(fingerprint(&["a".into()], &[], &[1]), fingerprint(&["a".into()], &[], &[2]));
    }

    #[test]
    fn five_numbers_interpolate_the_quartiles() {
        assert_eq!(five_numbers(&[4.0, 1.0, 3.0, 2.0, 5.0]), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(five_numbers(&[1.0, 2.0]), [1.0, 1.25, 1.5, 1.75, 2.0]);
        assert!(five_numbers(&[])[2].is_nan());
    }
}
