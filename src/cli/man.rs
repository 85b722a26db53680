//! `skillasm completions SHELL` and `skillasm man [COMMAND]`: shell completion scripts
//! (clap_complete) and roff man pages (clap_mangen), made from the same clap definition as
//! `--help`, so they never fall behind it.

use super::CliError;
use super::args::{Cli, CompletionsArgs, ManArgs};
use clap::CommandFactory;
use std::process::ExitCode;

pub fn completions(args: &CompletionsArgs) -> Result<ExitCode, CliError> {
    let mut command = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "skillasm", &mut script);
    print!("{}", String::from_utf8_lossy(&script));
    Ok(ExitCode::SUCCESS)
}

pub fn man(args: &ManArgs) -> Result<ExitCode, CliError> {
    let mut command = Cli::command();
    command.build();
    let mut name = vec!["skillasm".to_string()];
    for wanted in &args.command {
        let Some(sub) = command.find_subcommand(wanted).cloned() else {
            let known: Vec<&str> = command.get_subcommands().map(|c| c.get_name()).collect();
            return Err(CliError::input(format!("`{}` has no command `{wanted}`", name.join(" ")))
                .help(format!("its commands are {}", known.join(", "))));
        };
        name.push(wanted.clone());
        command = sub.version(env!("CARGO_PKG_VERSION"));
    }
    // A subcommand's page is named as man names them: `skillasm-robot-reach(1)`.
    let command = command.name(name.join("-"));
    let mut page = Vec::new();
    clap_mangen::Man::new(command)
        .render(&mut page)
        .map_err(|e| CliError::failed(format!("cannot render the man page: {e}")))?;
    print!("{}", String::from_utf8_lossy(&page));
    Ok(ExitCode::SUCCESS)
}
