//! `skillasm sequence`: the fastest valid orders of a program's steps, searched, planned on the
//! dry-run robot, ranked and compared with the program's own order.

use super::args::SequenceArgs;
use super::outputs::{files_read, folder_of, refuse_overwrite};
use super::plan::exec_options;
use super::{CliError, plural, print_diagnostics, progress, report};
use skillasm::assembly::product::Product;
use skillasm::assembly::{Assembly, PartId};
use skillasm::diag::{self, Diagnostic, SourceMap};
use skillasm::parts::PlaneId;
use skillasm::pipeline::Verdict;
use skillasm::robot::Robot;
use skillasm::sequence::{self, Blocked, SearchOptions, Sequence, TimeModel};
use std::path::Path;
use std::process::ExitCode;

pub fn sequence(args: &SequenceArgs) -> Result<ExitCode, CliError> {
    refuse_bad_counts(args)?;
    let (asm, robot, sources) = load_ignoring_order(&args.file)?;
    let name = diag::display_name(&args.file);
    if let Some(out) = &args.write {
        refuse_overwrite(&[("--write", out)], &files_read(&sources))?;
        if out.exists() {
            return Err(CliError::input(format!(
                "`--write {}`: the file exists, and is never overwritten",
                out.display()
            ))
            .help("name a new file, or move the old one away first"));
        }
    }
    let asm = &asm;
    let product = Product::of(asm).map_err(|e| CliError::input(format!("`{name}`: {e}")))?;
    let source = sources.get(asm.steps[0].span.file);

    let started = std::time::Instant::now();
    let limit = args.candidates.unwrap_or(4 * args.top);
    let options = SearchOptions { sequences: limit, ..SearchOptions::default() };
    let exec = exec_options(args.sequential, args.seed, "dry", "");
    let bar = progress(None, "planning {spinner} {pos} sequences, {elapsed}");
    // The program's own order is planned beside the search and the candidates.
    let yours = std::sync::OnceLock::new();
    let mut searched = None;
    rayon::scope(|s| {
        s.spawn(|_| {
            let _ = yours.set(skillasm::pipeline::plan_source(&args.file, &source.text, &exec));
            bar.inc(1);
        });
        let found = sequence::search(asm, &product, &TimeModel::of(&robot), options);
        let searched_s = started.elapsed().as_secs_f64();
        let texts: Vec<String> =
            found.sequences.iter().map(|s| sequence::text::program_text(asm, &product, source, s)).collect();
        let verdicts = plan_until(args.top, &args.file, &texts, &exec, &|| bar.inc(1));
        searched = Some((found, searched_s, texts, verdicts));
    });
    bar.finish_and_clear();
    let (found, searched_s, texts, verdicts) = searched.expect("the search ran");
    let yours = yours.into_inner().expect("the program's own order was planned");
    if found.sequences.is_empty() {
        return Err(no_sequence(asm, &product, &found, &name));
    }
    println!(
        "`{name}`: {} parts, {}; the search found {} sequences in {:.2} s ({} partial assemblies{}); {} of them and \
         the program's own order planned on the dry-run robot in {:.1} s",
        asm.parts.len(),
        plural(product.mates.len(), "mate"),
        found.sequences.len(),
        searched_s,
        found.expansions,
        if found.cut_short { ", where it stopped at its limit" } else { "" },
        verdicts.iter().flatten().count(),
        started.elapsed().as_secs_f64() - searched_s,
    );
    let best = print_ranking(args, asm, &product, &found.sequences, &verdicts);
    println!();
    println!("the program's own order: {}, {}", plural(asm.steps.len(), "step"), own(&yours, best));
    let Some((k, _)) = best else {
        return Err(CliError::failed(format!(
            "no sequence the search found is feasible on the dry-run robot ({name})"
        ))
        .help("`skillasm plan` on a written sequence says which step fails and why; --candidates N plans up to N"));
    };
    if let Some(out) = &args.write {
        let text = sequence::text::moved(&texts[k], folder_of(&args.file), folder_of(out));
        write_new(out, &text)?;
        println!("sequence 1 written to {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes `text` to `out` if no file of that name exists, as one step (a file that appeared
/// while the candidates were planned is kept too).
fn write_new(out: &Path, text: &str) -> Result<(), CliError> {
    use std::io::Write as _;
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out)
        .and_then(|mut file| file.write_all(text.as_bytes()));
    written.map_err(|e| match e.kind() {
        std::io::ErrorKind::AlreadyExists => CliError::input(format!(
            "`--write {}`: the file appeared while the sequences were planned, and is never overwritten",
            out.display()
        )),
        _ => CliError::input(format!("cannot write `{}`: {}", out.display(), diag::io_reason(&e))),
    })
}

/// The most sequences `--top` may print and `--candidates` plan (each plan takes seconds).
const MOST_TOP: usize = 50;
const MOST_CANDIDATES: usize = 200;

fn refuse_bad_counts(args: &SequenceArgs) -> Result<(), CliError> {
    if args.top == 0 {
        return Err(CliError::flag("--top", "`--top 0` prints nothing; give 1 or more").help("the default is 3"));
    }
    let seconds = "each sequence is planned on the dry-run robot, some seconds each";
    if args.top > MOST_TOP {
        let message = format!("`--top {}` is more than the {MOST_TOP} it can print", args.top);
        return Err(CliError::flag("--top", message).help(seconds));
    }
    if let Some(c) = args.candidates.filter(|c| *c > MOST_CANDIDATES) {
        let message = format!("`--candidates {c}` is more than the {MOST_CANDIDATES} it plans");
        return Err(CliError::flag("--candidates", message).help(seconds));
    }
    if let Some(candidates) = args.candidates.filter(|c| *c < args.top) {
        let message = format!("`--candidates {candidates}` plans fewer sequences than `--top {}` prints", args.top);
        return Err(CliError::flag("--candidates", message).help(format!("give --candidates {} or more", args.top)));
    }
    Ok(())
}

/// Plans the candidates on the dry-run robot in the search's order until `top` of them are
/// feasible or none is left: first twice `top`, then as many as are still wanted. The steps the
/// candidates begin with alike run once, across the batches too
/// ([`skillasm::pipeline::SharedPlans`]). What is planned depends on `top` and the verdicts
/// alone, not on the cores. Returns each candidate's verdict (`None`: not planned).
fn plan_until(
    top: usize,
    file: &Path,
    texts: &[String],
    exec: &skillasm::exec::ExecOptions,
    done: &(dyn Fn() + Sync),
) -> Vec<Option<Verdict>> {
    let jobs: Vec<&str> = texts.iter().map(String::as_str).collect();
    let plans = skillasm::pipeline::SharedPlans::new(file, &jobs, exec);
    let mut verdicts: Vec<Option<Verdict>> = vec![None; texts.len()];
    let mut next = 0;
    loop {
        let feasible = verdicts.iter().flatten().filter(|v| v.feasible_s().is_some()).count();
        if feasible >= top || next == texts.len() {
            return verdicts;
        }
        // The first batch takes twice as many, so that a second is seldom needed: the batches
        // run one after the other, and the end of one leaves a core idle.
        let wanted = if next == 0 { 2 * top } else { top - feasible };
        let batch: Vec<usize> = (next..texts.len()).take(wanted).collect();
        next += batch.len();
        for (k, verdict) in batch.iter().zip(plans.plan(&batch, done)) {
            verdicts[*k] = Some(verdict);
        }
    }
}

/// Prints the best `--top` planned in full and the other planned ones a line each: the
/// feasible by planned time, then the rest in the search's order. Returns the best feasible
/// one: its index and time.
fn print_ranking(
    args: &SequenceArgs,
    asm: &Assembly,
    product: &Product,
    sequences: &[Sequence],
    verdicts: &[Option<Verdict>],
) -> Option<(usize, f64)> {
    let mut order: Vec<(usize, &Verdict)> =
        verdicts.iter().enumerate().filter_map(|(k, v)| Some((k, v.as_ref()?))).collect();
    order.sort_by(|&(a, va), &(b, vb)| match (va.feasible_s(), vb.feasible_s()) {
        (Some(x), Some(y)) => x.total_cmp(&y).then(a.cmp(&b)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => a.cmp(&b),
    });
    let best = order.first().and_then(|&(k, v)| v.feasible_s().map(|s| (k, s)));
    for (rank, &(k, verdict)) in order.iter().take(args.top).enumerate() {
        println!();
        println!("{}. {}: {}", rank + 1, summary(&sequences[k], verdict), lost(verdict, best, rank == 0));
        for (i, line) in sequence::text::step_lines(asm, product, &sequences[k]).iter().enumerate() {
            println!("    {}. {line}", i + 1);
        }
    }
    let others = &order[args.top.min(order.len())..];
    if !others.is_empty() {
        println!();
        println!("the other {} planned:", others.len());
        for (rank, &(k, verdict)) in others.iter().enumerate() {
            println!("  {}. {}: {}", args.top + rank + 1, summary(&sequences[k], verdict), lost(verdict, best, false));
        }
    }
    best
}

/// What the program's own order gave, against the best sequence.
fn own(verdict: &Verdict, best: Option<(usize, f64)>) -> String {
    match (verdict, verdict.feasible_s()) {
        (_, Some(t)) => format!("{t:.1} s planned: {}", against_best(t, best)),
        (Verdict::DoesNotCheck(why), None) => format!("does not check: {why}"),
        (other, None) => lost(other, best, false),
    }
}

/// The program's assembly and robot, its diagnostics printed. Errors of its order alone (rules
/// 5 to 7 of LANGUAGE.md: a plane that is not stable, an insert from the side, a step with no
/// grasp for its task planes) do not stop `sequence`, which orders the steps anew.
fn load_ignoring_order(file: &Path) -> Result<(Assembly, Robot, SourceMap), CliError> {
    let mut checked = skillasm::pipeline::check_file(file);
    let errors: Vec<&Diagnostic> = checked.diagnostics.iter().filter(|d| d.is_error()).collect();
    let order_only =
        checked.assembly.as_ref().is_some_and(|asm| errors.iter().all(|d| sequence::is_order_error(asm, d)));
    if !order_only {
        report(&checked, file);
        return Err(CliError::reported());
    }
    print_diagnostics(&checked.diagnostics, &checked.sources);
    if !errors.is_empty() {
        eprintln!(
            "note: {} of the order of the steps, which `sequence` chooses anew",
            if errors.len() == 1 { "this error is one" } else { "these errors are all" }
        );
        eprintln!();
    }
    let Some(robot) = checked.robot() else {
        print_diagnostics(&checked.diagnostics, &checked.sources);
        return Err(CliError::reported());
    };
    let asm = checked.assembly.take().expect("checked above");
    Ok((asm, robot, checked.sources))
}

/// `5 steps, 88.8 s planned (estimated 31.2 s)`.
fn summary(s: &Sequence, verdict: &Verdict) -> String {
    let steps = plural(s.steps.len(), "step");
    match verdict.feasible_s() {
        Some(t) => format!("{steps}, {t:.1} s planned (estimated {:.1} s)", s.estimate_s),
        None => format!("{steps} (estimated {:.1} s)", s.estimate_s),
    }
}

/// A feasible sequence's planned time `t` against the best's: slower by how much, as fast,
/// or the only feasible one.
fn against_best(t: f64, best: Option<(usize, f64)>) -> String {
    match best {
        Some((_, b)) if t > b + 0.05 => format!("{:.1} s slower than sequence 1", t - b),
        Some(_) => "as fast as sequence 1".to_string(),
        None => "the only feasible order".to_string(),
    }
}

/// Why a sequence lost to the best (`best`: its index and planned time), or that it won.
fn lost(verdict: &Verdict, best: Option<(usize, f64)>, first: bool) -> String {
    match (verdict, verdict.feasible_s()) {
        (_, Some(_)) if first => "the fastest".to_string(),
        (_, Some(t)) => against_best(t, best),
        (Verdict::Planned(report), None) => {
            let step = report.steps.last().map_or(0, |s| s.number);
            let why = report.failure().map_or("interrupted".to_string(), |f| f.reason.clone());
            format!("step {step} is not feasible: {why}")
        }
        (Verdict::DoesNotCheck(why), None) => format!("the checker refused it (a bug of the search): {why}"),
        (Verdict::CannotRun(why), None) => format!("cannot run: {why}"),
    }
}

/// The error for a product no order builds: every mate no partial assembly could make, and why.
fn no_sequence(asm: &Assembly, product: &Product, found: &sequence::Found, name: &str) -> CliError {
    let mut error = CliError::input(format!("no order of steps builds the product of `{name}`"));
    let node = |owner: PartId| asm.part(owner).name.clone();
    for (mate, (made, reasons)) in found.blocked.iter().enumerate() {
        let m = &product.mates[mate];
        let written = format!("{} into {}", m.inserted.written, m.base.written);
        if *made {
            continue;
        }
        let why: Vec<String> = reasons
            .iter()
            .map(|r| match *r {
                Blocked::NotFacingUp { owner, rest } => {
                    let plane = |p: PlaneId| asm.part_type(owner).map_or("?".to_string(), |t| t.plane(p).name.clone());
                    let up: Vec<String> =
                        sequence::turning_up(asm, product, mate, owner).into_iter().map(plane).collect();
                    let turn = if up.is_empty() {
                        format!("and no stable plane of `{}` turns it up", node(owner))
                    } else {
                        format!("and turning it onto `{}` was never possible first", up.join("` or `"))
                    };
                    format!(
                        "`{}` does not face up while the node of `{}` rests on `{}`, {turn}",
                        m.base.written,
                        node(owner),
                        plane(rest)
                    )
                }
                Blocked::NoGrasp { owner, rest } => format!(
                    "no grasp of the node of `{}` resting on `{}` keeps its resting plane and its mating face free",
                    node(owner),
                    asm.part_type(owner).map_or("?".to_string(), |t| t.plane(rest).name.clone())
                ),
            })
            .collect();
        let why = if why.is_empty() { "no order reaches it".to_string() } else { why.join("; ") };
        error = error.help(format!("step {} (`{written}`) cannot be made in any order: {why}", m.step.number()));
    }
    if found.cut_short {
        error = error.help(format!("the search stopped after {} partial assemblies", found.expansions));
    }
    error
}
