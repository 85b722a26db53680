//! The `skillasm` binary: parses the command line and hands it to [`cli::dispatch`]; the
//! commands live in `src/cli/`, one file each, and everything they call is the library.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // A command line clap rejects is the user's input being wrong: exit 1 (clap would say 2,
    // which here means a run failed); `--help` and `--version` print and exit 0.
    let cli = match cli::args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 1 } else { 0 });
        }
    };
    cli::set_color(cli.color);
    match cli::dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => e.print(),
    }
}
