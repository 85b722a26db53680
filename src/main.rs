//! The `skillasm` command line. Only this file prints; everything else is the library.

use clap::{Parser, Subcommand, ValueEnum};
use skillasm::diag::{self, render_json, render_text};
use skillasm::pipeline::{self, Checked};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Assembly skill programs for mobile manipulators.
///
/// A `.asm` program names the parts of a product and the steps that assemble it (P.R: pick
/// and reconfigure, P.I: pick and insert). skillasm checks programs like a compiler and draws
/// their assembly trees. Exit codes: 0 ok, 1 the program or its inputs are wrong (diagnostics
/// printed), 2 a run failed.
#[derive(Parser)]
#[command(name = "skillasm", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a program and the part library and world it names; print every problem.
    ///
    /// A clean program prints a one-line summary (parts, steps, depth of the assembly tree)
    /// and exits 0; warnings are printed but do not fail the check. A wrong one prints every
    /// problem at once and exits 1. Codes like E0006 are explained in docs/diagnostics.md.
    Check {
        /// The `.asm` program.
        file: PathBuf,
        /// `text` for people, `json` for editors and CI (an array of diagnostics on stdout).
        #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
        format: CheckFormat,
    },
    /// Print the assembly tree: leaves are parts, inner nodes subproducts, edges the mates.
    Graph {
        /// The `.asm` program.
        file: PathBuf,
        /// `dot` for Graphviz (`skillasm graph p.asm | dot -Tsvg > tree.svg`), `text` for an outline.
        #[arg(long, value_enum, default_value_t = GraphFormat::Dot)]
        format: GraphFormat,
    },
    /// Dry-run every step against the robot model (not available in this version).
    Plan {
        /// The `.asm` program.
        file: PathBuf,
    },
    /// Execute a program on the simulated robot (not available in this version).
    Run {
        /// The `.asm` program.
        file: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum CheckFormat {
    Text,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum GraphFormat {
    Dot,
    Text,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { file, format } => check(&file, format),
        Command::Graph { file, format } => graph(&file, format),
        Command::Plan { file } => not_available(
            &file,
            "plan",
            "dry-running steps needs the robot model and motion planner",
        ),
        Command::Run { file } => {
            not_available(&file, "run", "executing steps needs the simulated robot")
        }
    }
}

fn check(file: &Path, format: CheckFormat) -> ExitCode {
    let result = pipeline::check_file(file);
    match format {
        CheckFormat::Json => print!("{}", render_json(&result.diagnostics, &result.sources)),
        CheckFormat::Text => {
            report(&result, file);
            if let Some(asm) = result.checked() {
                let (_, warnings) = diag::count(&result.diagnostics);
                let warned = match warnings {
                    0 => String::new(),
                    n => format!(", {}", plural(n, "warning")),
                };
                println!(
                    "{}: ok: assembly `{}` with {}, {}, tree depth {}{warned}",
                    diag::display_name(file),
                    asm.name,
                    plural(asm.parts.len(), "part"),
                    plural(asm.steps.len(), "step"),
                    asm.depth()
                );
            }
        }
    }
    exit_code(&result)
}

fn graph(file: &Path, format: GraphFormat) -> ExitCode {
    let result = pipeline::check_file(file);
    report(&result, file);
    if let Some(asm) = result.checked() {
        match format {
            GraphFormat::Dot => print!("{}", skillasm::assembly::to_dot(asm)),
            GraphFormat::Text => print!("{}", skillasm::assembly::to_text(asm)),
        }
    }
    exit_code(&result)
}

/// Commands of later versions: the program is still checked (so the same diagnostics come
/// first), then the missing capability is named plainly.
fn not_available(file: &Path, command: &str, why: &str) -> ExitCode {
    let result = pipeline::check_file(file);
    report(&result, file);
    if result.has_errors() {
        return ExitCode::from(1);
    }
    eprintln!(
        "error: `skillasm {command}` is not available in this version of skillasm: {why}, which is not built yet"
    );
    eprintln!("  = help: `skillasm check` and `skillasm graph` work on this program today");
    ExitCode::from(2)
}

/// Prints diagnostics and, when there are errors, a closing count.
fn report(result: &Checked, file: &Path) {
    if !result.diagnostics.is_empty() {
        eprint!("{}", render_text(&result.diagnostics, &result.sources));
        eprintln!();
    }
    let (errors, warnings) = diag::count(&result.diagnostics);
    if errors > 0 {
        let mut counts = plural(errors, "error");
        if warnings > 0 {
            counts.push_str(&format!(" and {}", plural(warnings, "warning")));
        }
        eprintln!("error: `{}` has {counts}", diag::display_name(file));
    }
}

/// `1 step`, `6 steps`.
fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

fn exit_code(result: &Checked) -> ExitCode {
    if result.has_errors() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
