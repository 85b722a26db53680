//! `skillasm robot check|ik|reach`: load a robot description, print what it is, benchmark its
//! IK, map where its arm reaches.

mod describe;
mod ik;
mod reach;

pub use ik::ik;
pub use reach::reach;

use super::args::RobotArgs;
use super::{CliError, plural, print_diagnostics};
use skillasm::diag::{self, Diagnostic, SourceMap};
use skillasm::robot::Robot;
use std::process::ExitCode;

pub fn check(args: &RobotArgs) -> Result<ExitCode, CliError> {
    let (robot, sources, diagnostics) = load_robot(args);
    print_diagnostics(&diagnostics, &sources);
    let Some(robot) = robot else {
        let (errors, _) = diag::count(&diagnostics);
        return Err(CliError::input(format!("the robot does not load: {}", plural(errors, "error"))));
    };
    print!("{}", describe::describe(&robot));
    Ok(ExitCode::SUCCESS)
}

/// The robot the arguments name (the built-in one by default), with the files read and every
/// diagnostic, sorted.
fn load_robot(args: &RobotArgs) -> (Option<Robot>, SourceMap, Vec<Diagnostic>) {
    let mut sources = SourceMap::new();
    let (robot, mut diagnostics) = match &args.robot {
        Some(path) => {
            if let Some(missing) = args.package_paths.iter().find(|p| !p.is_dir()) {
                let message = format!("`--package-path {}` is not a folder", missing.display());
                let d = Diagnostic::unplaced(diag::Code::ProgramStructure, message)
                    .help("name a folder that holds ROS packages (each a folder with the package's name)");
                return (None, sources, vec![d]);
            }
            let options = skillasm::robot::LoadOptions { package_paths: args.package_paths.clone() };
            skillasm::robot::load(path, &options, &mut sources)
        }
        None => skillasm::robot::load_builtin(&mut sources),
    };
    diag::sort(&mut diagnostics);
    (robot, sources, diagnostics)
}

/// The robot the arguments name, for a command that needs it whole: any error printed and
/// refused.
fn load_robot_or_fail(args: &RobotArgs) -> Result<(Robot, SourceMap), CliError> {
    let (robot, sources, diagnostics) = load_robot(args);
    match robot.filter(|_| !diagnostics.iter().any(Diagnostic::is_error)) {
        Some(robot) => Ok((robot, sources)),
        None => {
            print_diagnostics(&diagnostics, &sources);
            Err(CliError::input("the robot does not load"))
        }
    }
}
