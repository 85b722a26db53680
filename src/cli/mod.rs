//! The command line: one file per command, each a handler from its arguments to an exit
//! code or a [`CliError`]. Only this module prints and picks exit codes: 0 ok, 1 the program
//! or its inputs are wrong, 2 a run failed, 130 interrupted.

// Standard output that may be closed early (`skillasm run ... | head`): a closed pipe ends the
// process quietly, as for any command-line tool, instead of panicking in `println!`. Defined
// before the command modules so that they print through these.
macro_rules! print {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($arg)*) {
            $crate::cli::stdout_failed(e);
        }
    }};
}

macro_rules! println {
    () => { print!("\n") };
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            $crate::cli::stdout_failed(e);
        }
    }};
}

pub mod args;
mod check;
mod experiment;
mod grasp_unknown;
mod grasps;
mod man;
mod outputs;
mod plan;
mod robot;
mod run;
mod runs;
mod sequence;

use args::{Command, ExperimentCommand, RobotCommand};
use skillasm::diag::{self, Diagnostic, SourceMap};
use skillasm::pipeline::{Checked, Program};
use std::path::Path;
use std::process::ExitCode;

/// Runs one command.
pub fn dispatch(command: Command) -> Result<ExitCode, CliError> {
    match command {
        Command::Check(args) => check::check(&args),
        Command::Graph(args) => check::graph(&args),
        Command::Grasps(args) => grasps::grasps(&args),
        Command::GraspUnknown(args) => grasp_unknown::grasp_unknown(&args),
        Command::Plan(args) => plan::plan(&args),
        Command::Run(args) => run::run(&args),
        Command::Sequence(args) => sequence::sequence(&args),
        Command::Robot { command: RobotCommand::Check(args) } => robot::check(&args.robot),
        Command::Robot { command: RobotCommand::Ik(args) } => robot::ik(&args),
        Command::Robot { command: RobotCommand::Reach(args) } => robot::reach(&args),
        Command::Experiment { command: ExperimentCommand::ClosedLoop(args) } => experiment::closed_loop(&args),
        Command::Experiment { command: ExperimentCommand::Runs(args) } => runs::runs(&args),
        Command::Experiment { command: ExperimentCommand::Merge(args) } => runs::merge(&args),
        Command::Completions(args) => man::completions(&args),
        Command::Man(args) => man::man(&args),
    }
}

/// Why a command stopped: a message and help lines to print, or nothing more to print (the
/// diagnostics are out already), and the exit code.
#[derive(Debug)]
pub struct CliError {
    message: Option<String>,
    help: Vec<String>,
    code: u8,
    /// The flag whose value is wrong: the error is then drawn as a diagnostic on the command
    /// line, the flag and its value underlined.
    flag: Option<&'static str>,
}

impl CliError {
    /// The user's input is wrong (exit 1).
    pub fn input(message: impl Into<String>) -> CliError {
        CliError { message: Some(message.into()), help: Vec::new(), code: 1, flag: None }
    }

    /// The value of `flag` is wrong (exit 1): drawn as an E0301 diagnostic on the command line.
    pub fn flag(flag: &'static str, message: impl Into<String>) -> CliError {
        CliError { flag: Some(flag), ..CliError::input(message) }
    }

    /// The run, search or write failed (exit 2).
    pub fn failed(message: impl Into<String>) -> CliError {
        CliError { message: Some(message.into()), help: Vec::new(), code: 2, flag: None }
    }

    /// The input is wrong and its diagnostics were printed (exit 1).
    pub fn reported() -> CliError {
        CliError { message: None, help: Vec::new(), code: 1, flag: None }
    }

    pub fn help(mut self, help: impl Into<String>) -> CliError {
        self.help.push(help.into());
        self
    }

    /// Prints the error (nothing for [`CliError::reported`]) and gives its exit code.
    pub fn print(&self) -> ExitCode {
        let on_command_line = self.flag.and_then(|flag| {
            let args: Vec<String> = std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect();
            self.on_command_line(flag, &args)
        });
        match (&self.message, on_command_line) {
            (Some(_), Some((diagnostic, sources))) => {
                eprint!("{}", diag::render_text_with(&[diagnostic], &sources, colors()));
            }
            (Some(message), None) => {
                eprintln!("error: {message}");
                for help in &self.help {
                    eprintln!("  = help: {help}");
                }
            }
            (None, _) => {}
        }
        ExitCode::from(self.code)
    }

    /// The error as a diagnostic on `args` (the program's name first) at `flag` and its
    /// value (`--samples 0` or `--samples=0`); `None` when the flag is not on the line.
    fn on_command_line(&self, flag: &str, args: &[String]) -> Option<(Diagnostic, SourceMap)> {
        let mut line = String::from("skillasm");
        let mut places = Vec::new();
        for arg in args.iter().skip(1) {
            line.push(' ');
            let start = line.len();
            line.push_str(&shell_word(arg));
            places.push((arg.as_str(), start, line.len()));
        }
        let at = places.iter().position(|(arg, _, _)| *arg == flag || arg.starts_with(&format!("{flag}=")))?;
        let (arg, start, mut end) = places[at];
        if arg == flag
            && let Some(&(_, _, value_end)) = places.get(at + 1)
        {
            end = value_end;
        }
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("<command line>"), line);
        let message = self.message.clone().unwrap_or_default();
        let mut diagnostic = Diagnostic::new(diag::Code::CommandLine, diag::Span::new(file, start, end), message);
        for help in &self.help {
            diagnostic = diagnostic.help(help.clone());
        }
        Some((diagnostic, sources))
    }
}

/// `arg` as a shell would need it typed: quoted when it holds a space or a quote.
fn shell_word(arg: &str) -> String {
    if !arg.is_empty() && arg.chars().all(|c| !c.is_whitespace() && c != '\'' && c != '"') {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', "'\\''"))
    }
}

/// Ends the process when standard output cannot take more: silently (exit 141, as a shell
/// reports SIGPIPE) when the reader went away, else with the reason.
pub fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() != std::io::ErrorKind::BrokenPipe {
        eprintln!("error: cannot write to standard output: {e}");
    }
    std::process::exit(if e.kind() == std::io::ErrorKind::BrokenPipe { 141 } else { 1 })
}

/// Prints diagnostics to standard error, a blank line after them.
fn print_diagnostics(diagnostics: &[Diagnostic], sources: &SourceMap) {
    if !diagnostics.is_empty() {
        eprint!("{}", diag::render_text_with(diagnostics, sources, colors()));
        eprintln!();
    }
}

/// Prints a check's diagnostics and, when there are errors, a closing count.
fn report(result: &Checked, file: &Path) {
    print_diagnostics(&result.diagnostics, &result.sources);
    let (errors, warnings) = diag::count(&result.diagnostics);
    if errors > 0 {
        let mut counts = plural(errors, "error");
        if warnings > 0 {
            counts.push_str(&format!(" and {}", plural(warnings, "warning")));
        }
        eprintln!("error: `{}` has {counts}", diag::display_name(file));
    }
}

/// Checks a program for a command that goes on to work with it: its diagnostics printed,
/// and the checked program with its robot, or [`CliError::reported`].
fn load_program(file: &Path) -> Result<(Program, SourceMap), CliError> {
    let result = skillasm::pipeline::check_file(file);
    report(&result, file);
    if result.has_errors() {
        return Err(CliError::reported());
    }
    result.into_program().map_err(|unloaded| {
        // The program checked, but the built-in robot it runs on did not load.
        print_diagnostics(&unloaded.diagnostics, &unloaded.sources);
        CliError::reported()
    })
}

/// `1 step`, `6 steps`.
fn plural(n: usize, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

/// A progress bar on standard error with an indicatif `template` (`{bar:30}`, `{pos}`,
/// `{len}`, `{msg}`...): a spinner without `len`. Hidden when standard error is no terminal.
fn progress(len: Option<u64>, template: &str) -> indicatif::ProgressBar {
    let bar = match len {
        Some(len) => indicatif::ProgressBar::new(len),
        None => indicatif::ProgressBar::new_spinner(),
    };
    // The templates are literals of this module; a bad one would fail every run of its command.
    let style = indicatif::ProgressStyle::with_template(template).expect("a valid progress template");
    bar.set_style(style.progress_chars("=> "));
    bar
}

/// How diagnostics on standard error are drawn, set once by [`set_color`] (plain until then).
static COLORS: std::sync::OnceLock<diag::Colors> = std::sync::OnceLock::new();

/// Resolves `--color` against standard error: `auto` colours a terminal unless `NO_COLOR` is
/// set; `always` and `never` are as said.
pub fn set_color(choice: diag::ColorChoice) {
    use std::io::IsTerminal;
    let _ = COLORS.set(choice.resolve(std::io::stderr().is_terminal()));
}

fn colors() -> diag::Colors {
    COLORS.get().copied().unwrap_or_default()
}

/// The built-in robot, for the commands that work on it alone.
fn builtin_robot() -> Result<skillasm::robot::Robot, CliError> {
    let (robot, _) = skillasm::robot::load_builtin(&mut SourceMap::new());
    robot.ok_or_else(|| CliError::input("the built-in robot does not load"))
}

/// The `--survey` of `run` and `experiment closed-loop`: the map's error in metres, 0 or more.
fn survey_m(value: f64) -> Result<f64, CliError> {
    if value.is_finite() && value >= 0.0 {
        return Ok(value);
    }
    Err(CliError::flag("--survey", format!("`--survey {value}` must be a length in metres, 0 or more"))
        .help("0 takes the world file as exact; 0.01 is a world measured by hand"))
}
