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
    /// Load, inspect and benchmark a robot description.
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
}

#[derive(Subcommand)]
enum RobotCommand {
    /// Load a robot and print its whole-body chain, gripper and cameras, and every problem.
    ///
    /// The description is a sidecar YAML naming a URDF (see robots/default/robot.yaml).
    /// Exits 0 when the robot loads (warnings allowed), 1 otherwise.
    Check {
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Benchmark IK on random reachable targets and print success rate and solve times.
    ///
    /// Arm only: targets are the tip poses of random arm configurations, the base frozen,
    /// each solved from the arm's mid-range configuration. Whole body: random tip poses in
    /// front of the robot, base and arm moving. Tolerance 1e-5 m and 1e-4 rad.
    Ik {
        #[command(flatten)]
        robot: RobotArgs,
        /// Number of targets per mode.
        #[arg(long, default_value_t = 1000)]
        samples: usize,
        /// Seed of the random targets and restarts; the same seed gives the same targets.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Only the arm-only benchmark.
        #[arg(long)]
        arm_only: bool,
        /// Time budget per target, in milliseconds.
        #[arg(long, default_value_t = 5.0)]
        budget_ms: f64,
    },
}

#[derive(clap::Args)]
struct RobotArgs {
    /// The robot description (sidecar YAML); the built-in robot when left out.
    #[arg(long)]
    robot: Option<PathBuf>,
    /// A folder in which `package://NAME/...` paths are looked for as NAME/...; repeatable.
    #[arg(long = "package-path")]
    package_paths: Vec<PathBuf>,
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
        Command::Plan { file } => {
            not_available(&file, "plan", "dry-running steps needs the robot model and motion planner")
        }
        Command::Run { file } => not_available(&file, "run", "executing steps needs the simulated robot"),
        Command::Robot { command: RobotCommand::Check { robot } } => robot_check(&robot),
        Command::Robot { command: RobotCommand::Ik { robot, samples, seed, arm_only, budget_ms } } => {
            robot_ik(&robot, samples, seed, arm_only, budget_ms)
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
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

fn exit_code(result: &Checked) -> ExitCode {
    if result.has_errors() { ExitCode::from(1) } else { ExitCode::SUCCESS }
}

/// Loads the robot the arguments name, printing its diagnostics.
fn load_robot(args: &RobotArgs) -> (Option<skillasm::robot::Robot>, diag::SourceMap, Vec<diag::Diagnostic>) {
    let mut sources = diag::SourceMap::new();
    let (robot, mut diagnostics) = match &args.robot {
        Some(path) => {
            let options = skillasm::robot::LoadOptions { package_paths: args.package_paths.clone() };
            skillasm::robot::load(path, &options, &mut sources)
        }
        None => skillasm::robot::load_builtin(&mut sources),
    };
    diag::sort(&mut diagnostics);
    (robot, sources, diagnostics)
}

fn robot_check(args: &RobotArgs) -> ExitCode {
    let (robot, sources, diagnostics) = load_robot(args);
    if !diagnostics.is_empty() {
        eprint!("{}", render_text(&diagnostics, &sources));
        eprintln!();
    }
    let Some(robot) = robot else {
        let (errors, _) = diag::count(&diagnostics);
        eprintln!("error: the robot does not load: {}", plural(errors, "error"));
        return ExitCode::from(1);
    };
    print!("{}", describe_robot(&robot));
    ExitCode::SUCCESS
}

/// What `robot check` prints: the chain with limits, the tip, gripper and cameras.
fn describe_robot(robot: &skillasm::robot::Robot) -> String {
    use skillasm::robot::JointKind;
    use std::fmt::Write;
    let chain = &robot.chain;
    let mut out = String::new();
    let _ = writeln!(out, "robot `{}`: {} links, {} joints", robot.name, robot.links.len(), robot.joints.len());
    let _ = writeln!(
        out,
        "whole-body chain: {} joints, from {} (the base) to {}",
        chain.dof(),
        robot.link(robot.root).name,
        robot.link(chain.arm.tip).name
    );
    let _ = writeln!(
        out,
        "  {:>2}  {:<16} {:<10} {:>11} {:>11} {:>13} {:>14}",
        "#", "joint", "type", "lower", "upper", "velocity", "acceleration"
    );
    let b = robot.base;
    for i in 0..chain.dof() {
        let name = chain.coordinate_name(robot, i);
        let (kind, lower, upper, velocity, acceleration) = if i < 3 {
            let (v, a) = if i < 2 {
                (format!("{:.2} m/s", b.v_m_s), format!("{:.2} m/s2", b.a_m_s2))
            } else {
                (format!("{:.2} rad/s", b.w_rad_s), format!("{:.2} rad/s2", b.alpha_rad_s2))
            };
            ("virtual", "-".to_string(), "-".to_string(), v, a)
        } else {
            let cj = &chain.arm.joints[i - 3];
            let l = cj.limits;
            let (unit, scale) =
                if cj.kind == JointKind::Prismatic { ("m", 1.0) } else { ("deg", 180.0 / std::f64::consts::PI) };
            let bound = |v: f64| {
                if v.is_finite() { format!("{:.1} {unit}", v * scale) } else { "-".to_string() }
            };
            let accel = if l.acceleration.is_finite() {
                format!("{:.1} {unit}/s2", l.acceleration * scale)
            } else {
                "-".to_string()
            };
            (cj.kind.name(), bound(l.lower), bound(l.upper), format!("{:.1} {unit}/s", l.velocity * scale), accel)
        };
        let _ = writeln!(
            out,
            "  {:>2}  {name:<16} {kind:<10} {lower:>11} {upper:>11} {velocity:>13} {acceleration:>14}",
            i + 1
        );
    }
    let tip_parent = robot
        .link(chain.arm.tip)
        .parent_joint
        .map(|j| robot.link(robot.joint(j).parent).name.clone())
        .unwrap_or_default();
    let _ = writeln!(out, "tip: {} (on {tip_parent})", robot.link(chain.arm.tip).name);
    match &robot.gripper {
        Some(g) => {
            let names: Vec<&str> = g.joints.iter().map(|j| robot.joint(*j).name.as_str()).collect();
            let followers: Vec<&str> = robot
                .joints
                .iter()
                .filter(|j| j.mimic.is_some_and(|m| g.joints.contains(&m.joint)))
                .map(|j| j.name.as_str())
                .collect();
            let types: Vec<&str> = g.types.iter().map(|t| t.name.as_str()).collect();
            let _ = writeln!(
                out,
                "gripper: {} ({}), {}{}, max width {:.3} m, grasp types: {}",
                plural(g.joints.len(), "actuated joint"),
                names.join(", "),
                plural(g.groups.len(), "group"),
                if followers.is_empty() { String::new() } else { format!(", followed by {}", followers.join(", ")) },
                g.max_width_m,
                if types.is_empty() { "none".to_string() } else { types.join(", ") }
            );
        }
        None => {
            let _ = writeln!(out, "gripper: none described");
        }
    }
    if robot.cameras.is_empty() {
        let _ = writeln!(out, "cameras: none described");
    } else {
        let _ = writeln!(out, "cameras:");
        for c in &robot.cameras {
            let _ = writeln!(
                out,
                "  {}: on {}, {} x {} px, fx {} fy {}, range {:.2} to {:.2} m, noise {:.3} m",
                c.name,
                robot.link(c.link).name,
                c.width_px,
                c.height_px,
                c.fx,
                c.fy,
                c.range_m.0,
                c.range_m.1,
                c.noise_m
            );
        }
    }
    out
}

fn robot_ik(args: &RobotArgs, samples: usize, seed: u64, arm_only: bool, budget_ms: f64) -> ExitCode {
    use skillasm::kinematics::{Budget, IkOptions, Mode};
    let (robot, sources, diagnostics) = load_robot(args);
    if diagnostics.iter().any(|d| d.is_error()) || robot.is_none() {
        eprint!("{}", render_text(&diagnostics, &sources));
        eprintln!("\nerror: the robot does not load");
        return ExitCode::from(1);
    }
    let robot = robot.expect("loaded");
    if !(budget_ms.is_finite() && budget_ms > 0.0) {
        eprintln!("error: `--budget-ms` must be a positive number of milliseconds");
        return ExitCode::from(1);
    }
    let budget = Budget::Time(std::time::Duration::from_secs_f64(budget_ms / 1000.0));
    let mut modes = vec![(Mode::ArmOnly, "arm only")];
    if !arm_only {
        modes.push((Mode::WholeBody, "whole body"));
    }
    for (mode, label) in modes {
        let options = IkOptions { mode, budget, ..IkOptions::default() };
        let bench = skillasm::kinematics::bench::Benchmark::new(&robot.chain, mode, samples, seed);
        let bar = indicatif::ProgressBar::new(samples as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len}")
                .expect("template")
                .progress_chars("=> "),
        );
        bar.set_message(label.to_string());
        let report = bench.run(&options, seed, || bar.inc(1));
        bar.finish_and_clear();
        let joints = if mode == Mode::ArmOnly { robot.chain.arm.joints.len() } else { robot.chain.dof() };
        println!(
            "{label} ({joints} joints{}): {samples} targets, {budget_ms} ms budget each, tolerance 1e-5 m and 1e-4 rad",
            if mode == Mode::ArmOnly { ", base frozen" } else { "" }
        );
        println!("  {}", report.summary());
    }
    ExitCode::SUCCESS
}
