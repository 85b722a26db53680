//! `skillasm check` and `skillasm graph`: the checker's diagnostics, the assembly tree, the
//! compiled state machines.

use super::args::{CheckArgs, CheckFormat, GraphArgs, GraphFormat};
use super::{CliError, plural, report};
use skillasm::diag;
use skillasm::pipeline::{self, Checked};
use std::process::ExitCode;

pub fn check(args: &CheckArgs) -> Result<ExitCode, CliError> {
    let file = &args.file;
    let result = pipeline::check_file(file);
    match args.format {
        CheckFormat::Json => print!("{}", diag::render_json(&result.diagnostics, &result.sources)),
        CheckFormat::Text => {
            report(&result, file);
            if let Some(asm) = result.checked() {
                let warned = match diag::count(&result.diagnostics).1 {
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

pub fn graph(args: &GraphArgs) -> Result<ExitCode, CliError> {
    let result = pipeline::check_file(&args.file);
    report(&result, &args.file);
    if let Some(asm) = result.checked() {
        if args.hsm {
            let machines = skillasm::skills::compile::compile(asm)
                .map_err(|e| super::plan::setup_failed(&skillasm::exec::ExecError::Compile(e)))?;
            match args.format {
                GraphFormat::Dot => print!("{}", skillasm::skills::hsm::to_dot(&machines)),
                GraphFormat::Text => print!("{}", skillasm::skills::hsm::to_text(&machines)),
            }
        } else {
            match args.format {
                GraphFormat::Dot => print!("{}", skillasm::assembly::to_dot(asm)),
                GraphFormat::Text => print!("{}", skillasm::assembly::to_text(asm)),
            }
        }
    }
    exit_code(&result)
}

/// 1 when the check found errors (they are printed), else 0.
fn exit_code(result: &Checked) -> Result<ExitCode, CliError> {
    if result.has_errors() { Err(CliError::reported()) } else { Ok(ExitCode::SUCCESS) }
}
