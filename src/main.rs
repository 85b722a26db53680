//! The `skillasm` command line. Only this file prints; everything else is the library.

use clap::{Parser, Subcommand, ValueEnum};
use skillasm::diag::{self, render_json, render_text};
use skillasm::pipeline::{self, Checked};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

// Standard output that may be closed early (`skillasm run ... | head`): a closed pipe ends the
// process quietly, as for any command-line tool, instead of panicking in `println!`.
macro_rules! print {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($arg)*) {
            stdout_failed(e);
        }
    }};
}

macro_rules! println {
    () => { print!("\n") };
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            stdout_failed(e);
        }
    }};
}

/// Ends the process when standard output cannot take more: silently (exit 141, as a shell
/// reports SIGPIPE) when the reader went away, else with the reason.
fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() != std::io::ErrorKind::BrokenPipe {
        eprintln!("error: cannot write to standard output: {e}");
    }
    std::process::exit(if e.kind() == std::io::ErrorKind::BrokenPipe { 141 } else { 1 })
}

/// Assembly skill programs for mobile manipulators.
///
/// A `.asm` program names the parts of a product and the steps that assemble it (P.R: pick
/// and reconfigure, P.I: pick and insert; P.U and P.T pick objects nobody modelled). skillasm
/// checks programs like a compiler, draws their assembly trees and state machines, plans them
/// on the dry-run robot and runs them on the simulated one; `grasp-unknown` grasps an object
/// nobody described; `experiment closed-loop` reproduces the thesis's fig. 5.15. Exit codes: 0 ok, 1
/// the program or its inputs are wrong (diagnostics printed), 2 a run failed (the failing
/// state path printed), 130 interrupted.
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
    /// Print the assembly tree (leaves are parts, inner nodes subproducts, edges the mates), or
    /// with --hsm the state machines the steps compile to.
    Graph {
        /// The `.asm` program.
        file: PathBuf,
        /// `dot` for Graphviz (`skillasm graph p.asm | dot -Tsvg > tree.svg`), `text` for an outline.
        #[arg(long, value_enum, default_value_t = GraphFormat::Dot)]
        format: GraphFormat,
        /// Draw the state machines the steps compile to instead (thesis figures 3.10-3.15):
        /// one per step, sub-machines nested, recovery transitions dashed with their limits.
        #[arg(long)]
        hsm: bool,
    },
    /// Explain the grasp and platform decisions of the pick steps (thesis sections 3.6, 3.7).
    ///
    /// For each P.R and P.I step (or only --step N): the task-constraint planes the step
    /// derives (eq. 3.6), every grasp of the picked part ranked by P(C=1|u,t) with its closing
    /// and approach terms (eq. 3.7-3.10), which of the top candidates have a valid robot
    /// configuration at both the pick and the place or insert pose (whole-body IK, the part in
    /// view of the head camera, manipulability at least --epsilon, no collision; eq. 3.1) and
    /// why the others fail, and the platform locations chosen by Alg. 2 with their cost.
    /// Exit codes: 0 every step has a grasp, 1 the program is wrong, 2 some step has none.
    Grasps {
        /// The `.asm` program.
        file: PathBuf,
        /// Only this step (numbered from 1 in program order).
        #[arg(long)]
        step: Option<usize>,
        /// n of Alg. 2: configurations drawn per platform search.
        #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().samples)]
        samples: usize,
        /// The least manipulability sqrt(det(J J^T)) of the arm (epsilon of eq. 3.1).
        #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().min_manipulability)]
        epsilon: f64,
        /// How many ranked candidates to check at least (checking goes on until one works).
        #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().report_top)]
        top: usize,
        /// Seed of the IK restarts; the same seed gives the same decisions.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Grasp an object nobody described (thesis chapter 4): fuse views, synthesize, judge.
    ///
    /// The mesh (STL or OBJ, closed) is scaled so that its largest side is --size metres and
    /// stood upright on the table; the built-in robot's head and hand depth cameras look at it
    /// from --views views around it, the views are fused into a p-SDF (eq. 4.10-4.17), the
    /// table is removed (RANSAC), a pinch is synthesized (section 4.6.3) and judged on the
    /// object's true shape. Exit codes: 0 a grasp was found, 1 bad input, 2 no grasp found.
    GraspUnknown {
        /// The object's mesh (STL or OBJ), in any unit: it is scaled to --size.
        #[arg(long)]
        object: PathBuf,
        /// The object's largest side after scaling, in metres.
        #[arg(long, default_value_t = 0.12)]
        size: f64,
        /// How many views the cameras take, in turn, on a ring around the object.
        #[arg(long, default_value_t = 8)]
        views: usize,
        /// Depth noise (standard deviation, metres) for every camera instead of its own.
        #[arg(long)]
        noise: Option<f64>,
        /// The cameras to use, by name, comma-separated.
        #[arg(long, default_value = "head,hand")]
        sensors: String,
        /// Seed of the camera noise and the search.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print the chosen grasp as JSON (in the object's mesh frame, after scaling).
        #[arg(long)]
        json: bool,
        /// Write an HTML page with slices of the fused model (mean and sigma) through the grasp.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Dry-run every step against the robot model: is the program feasible?
    ///
    /// Each step's state machine runs against the dry-run robot (every motion exact, every
    /// detection true). Per step it prints feasible or the failing state path with its reason,
    /// the chosen grasp and its P(C), the platform locations and the estimated time.
    /// Exit codes: 0 every step is feasible, 1 the program is wrong, 2 a step is not.
    Plan {
        /// The `.asm` program.
        file: PathBuf,
        /// Move the base, then the arm (thesis section 3.9.1), instead of both together.
        #[arg(long)]
        sequential: bool,
        /// Seed of the skills' sampling (IK restarts, planners).
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Execute a program on the simulated robot.
    ///
    /// The simulated robot has odometry and actuation error, noisy detections, a gripper that
    /// closes only on what is between its fingers and inserts that jam off the chamfer; the
    /// skills recover where the thesis implies. A progress line shows the state running; the
    /// end prints the total simulated time, the platform traverse, every step's time and where
    /// every part is. The same seed gives the same run. Ctrl-C stops the robot and writes the
    /// trace so far. Exit codes: 0 done, 1 the program is wrong, 2 a step failed, 130 stopped.
    Run {
        /// The `.asm` program.
        file: PathBuf,
        /// Seed of the simulation and of the skills' sampling.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Move the base, then the arm (thesis section 3.9.1), instead of both together.
        #[arg(long)]
        sequential: bool,
        /// Injected faults, e.g. `grasp_slip=0.1,detect_fail=0.1,base_drift=0.01`
        /// (probabilities per grasp and per detection; heading drift in rad per sqrt(m)).
        #[arg(long, default_value = "")]
        faults: String,
        /// Write the trace (JSON lines: every state entered and left, base path, parts).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Write a one-page HTML report (pictures of every step, timeline, tables).
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Load, inspect and benchmark a robot description.
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
    /// Reproduce one of the thesis's experiments on the simulated robot.
    Experiment {
        #[command(subcommand)]
        command: ExperimentCommand,
    },
}

#[derive(Subcommand)]
enum ExperimentCommand {
    /// Closed-loop grasping of light paper rolls (thesis section 5.5.3, fig. 5.15).
    ///
    /// Three methods (closed loop with uncertainty; open loop with the same uncertainty-aware
    /// pre-touch computed once at the pre-grasp; open loop from a random approach direction)
    /// times three roll diameters (2, 4 and 6 cm) times --trials, each a whole `P.T` run of
    /// the built-in robot from 1.5 m before the table, the roll at a random place. A trial
    /// succeeds when the roll was lifted 10 cm and stands upright on the table again. Prints
    /// the success table and writes every trial to --csv and the bar chart to --svg. The same
    /// seed gives the same trials on any number of threads.
    ClosedLoop {
        /// Trials per method and diameter.
        #[arg(long, default_value_t = 100)]
        trials: usize,
        /// Seed of the roll places and of every run.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The base's odometry error as SCALE,HEADING: the standard deviation of its
        /// displacement scale error (drawn once per run) and of its heading's random walk, in
        /// rad per sqrt(m). The default, 3% and 0.02 (about 1 degree over the 1.5 m drive to
        /// the table), is a real omnidirectional base's; `run`'s own default is 0.01,0.005, with
        /// which the open-loop methods lose far less.
        #[arg(long, default_value = "0.03,0.02")]
        odometry: String,
        /// Where to write every trial (CSV: method, diameter, trial, seed, success, whether the roll
        /// was knocked over, seconds, why it failed).
        #[arg(long, default_value = "closed_loop.csv")]
        csv: PathBuf,
        /// Where to write the bar chart (SVG).
        #[arg(long, default_value = "closed_loop.svg")]
        svg: PathBuf,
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
    /// Compute the arm's capability map (thesis section 3.9.2) and print where it reaches best.
    ///
    /// The space around the robot, 2 m x 2 m x 2.6 m as in thesis fig. 3.29 (x and y within 1 m
    /// of the base, z from the floor up to 2.6 m), is cut into cubic voxels with a sphere
    /// inscribed in each. Poses are spread evenly over every sphere (a Fibonacci lattice), the
    /// tool's approach axis pointing at the centre. Each pose gets arm-only IK, the base
    /// frozen; it is reachable when IK converges and the robot is free of self-collisions and,
    /// with --world, of the world's table and obstacles. A voxel's reachability index is
    /// reachable / total poses (eq. 3.13). Voxels beyond the arm's reach count as 0 without
    /// IK. The summary names the best voxel; --csv writes every voxel, --svg a top view of the
    /// layer at --height. The same seed gives the same map on any number of threads.
    Reach(ReachArgs),
}

#[derive(clap::Args)]
struct ReachArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// A world file: its table and obstacles are collision objects (its parts are left
    /// out), and the robot stands at the world's start pose.
    #[arg(long)]
    world: Option<PathBuf>,
    /// Edge of a voxel, in metres (the spheres' diameter).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    voxel: f64,
    /// Poses per sphere.
    #[arg(long, default_value_t = 200)]
    poses: usize,
    /// Seed of the IK restarts; the same seed gives the same map.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// IK attempts per pose (the first from the voxel's latest solution, then restarts).
    #[arg(long, default_value_t = skillasm::reach::DEFAULT_IK_ATTEMPTS)]
    attempts: usize,
    /// Height of the layer --svg draws, in metres (thesis fig. 3.31 shows 0.75 m).
    #[arg(long, default_value_t = 0.75, allow_negative_numbers = true)]
    height: f64,
    /// Write every voxel (centre, reachable and total poses, index) as CSV to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the layer at --height as SVG to this file.
    #[arg(long)]
    svg: Option<PathBuf>,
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
    // A command line clap rejects is the user's input being wrong: exit 1 (clap would say 2,
    // which here means a run failed); `--help` and `--version` print and exit 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 1 } else { 0 });
        }
    };
    match cli.command {
        Command::Check { file, format } => check(&file, format),
        Command::Graph { file, format, hsm } => graph(&file, format, hsm),
        Command::Grasps { file, step, samples, epsilon, top, seed } => {
            let options = skillasm::placement::PlacementOptions {
                samples,
                min_manipulability: epsilon,
                report_top: top,
                seed,
                ..Default::default()
            };
            grasps(&file, step, &options)
        }
        Command::Plan { file, sequential, seed } => plan(&file, sequential, seed),
        Command::Run { file, seed, sequential, faults, trace, report } => {
            run(&file, seed, sequential, &faults, trace.as_deref(), report.as_deref())
        }
        Command::GraspUnknown { object, size, views, noise, sensors, seed, json, report } => {
            grasp_unknown(&object, size, views, noise, &sensors, seed, json, report.as_deref())
        }
        Command::Robot { command: RobotCommand::Check { robot } } => robot_check(&robot),
        Command::Experiment { command: ExperimentCommand::ClosedLoop { trials, seed, odometry, csv, svg } } => {
            experiment_closed_loop(trials, seed, &odometry, &csv, &svg)
        }
        Command::Robot { command: RobotCommand::Ik { robot, samples, seed, arm_only, budget_ms } } => {
            robot_ik(&robot, samples, seed, arm_only, budget_ms)
        }
        Command::Robot { command: RobotCommand::Reach(args) } => robot_reach(&args),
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

fn graph(file: &Path, format: GraphFormat, hsm: bool) -> ExitCode {
    let result = pipeline::check_file(file);
    report(&result, file);
    if let Some(asm) = result.checked() {
        if hsm {
            let machines = match skillasm::skills::compile::compile(asm) {
                Ok(m) => m,
                Err(e) => return exec_failed(&skillasm::exec::ExecError::Compile(e)),
            };
            match format {
                GraphFormat::Dot => print!("{}", skillasm::skills::hsm::to_dot(&machines)),
                GraphFormat::Text => print!("{}", skillasm::skills::hsm::to_text(&machines)),
            }
        } else {
            match format {
                GraphFormat::Dot => print!("{}", skillasm::assembly::to_dot(asm)),
                GraphFormat::Text => print!("{}", skillasm::assembly::to_text(asm)),
            }
        }
    }
    exit_code(&result)
}

/// Commands of later versions: the program is still checked (so the same diagnostics come
/// first), then the missing capability is named plainly.
/// A checked program with its robot and step texts, or the exit code after its diagnostics.
struct Loaded {
    asm: skillasm::assembly::Assembly,
    robot: skillasm::robot::Robot,
    texts: Vec<String>,
    sources: diag::SourceMap,
}

fn load_program(file: &Path) -> Result<Loaded, ExitCode> {
    let mut result = pipeline::check_file(file);
    report(&result, file);
    let Some(asm) = result.checked().cloned() else { return Err(ExitCode::from(1)) };
    let Some(robot) = result.robot() else {
        eprint!("{}", render_text(&result.diagnostics, &result.sources));
        return Err(ExitCode::from(1));
    };
    let texts = result.step_texts();
    Ok(Loaded { asm, robot, texts, sources: result.sources })
}

fn exec_options(sequential: bool, seed: u64, mode: &str, faults: &str) -> skillasm::exec::ExecOptions {
    use skillasm::skills::Coordination;
    let coordination = if sequential { Coordination::Sequential } else { Coordination::Coordinated };
    skillasm::exec::ExecOptions::new(coordination, seed, mode, faults)
}

fn plan(file: &Path, sequential: bool, seed: u64) -> ExitCode {
    let loaded = match load_program(file) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let (asm, robot) = (&loaded.asm, &loaded.robot);
    let mut dry = match skillasm::backend::sim::SimRobot::dry(robot, asm, &skillasm::exec::arm_start(robot)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot set up the dry run: {e}");
            return ExitCode::from(1);
        }
    };
    let options = exec_options(sequential, seed, "dry", "");
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let started = std::time::Instant::now();
    let result = skillasm::exec::execute(robot, asm, &loaded.texts, &mut dry, &options, &interrupt, &mut |_| {});
    let report = match result {
        Ok(r) => r,
        Err(e) => return exec_failed(&e),
    };
    let name = diag::display_name(file);
    for s in &report.steps {
        match &s.outcome {
            Ok(()) => println!("step {} {}: feasible, {:.1} s", s.number, s.text, s.duration_s),
            Err(f) => println!("step {} {}: not feasible\n  {f}", s.number, s.text),
        }
        if let Some(g) = &s.grasp
            && let Some(ty) = asm.steps[s.number - 1].picked().and_then(|n| asm.part_type(asm.owner(n)))
        {
            println!("  grasp {} of {} of `{}`, P(C) = {:.2}", g.index + 1, ty.grasps.len(), ty.name, g.p_task);
        }
        if let Some(pinch) = &s.pinch {
            let at = pinch.world_from_tool.translation;
            println!(
                "  pinch synthesized on the fused model: P(S) = {:.2}, {:.1} cm wide, at (x {:.3} m, y {:.3} m, z {:.3} m)",
                pinch.probability,
                pinch.width_m * 100.0,
                at.x,
                at.y,
                at.z
            );
        }
        if let Some(p) = &s.platform {
            println!(
                "  platform: pick from (x {:.2} m, y {:.2} m, θ {:.0}°), place from (x {:.2} m, y {:.2} m, θ {:.0}°), cost {:.3}",
                p.pick[0],
                p.pick[1],
                p.pick[2].to_degrees(),
                p.place[0],
                p.place[1],
                p.place[2].to_degrees(),
                p.cost
            );
        }
    }
    let wall = started.elapsed().as_secs_f64();
    match report.failure() {
        None => {
            println!(
                "{name}: all {} steps feasible; estimated {:.1} s on the robot ({}; planned in {wall:.1} s)",
                report.steps.len(),
                report.total_s,
                if sequential { "base, then arm" } else { "base and arm together" }
            );
            ExitCode::SUCCESS
        }
        Some(f) => {
            let step = report.steps.last().map_or(0, |s| s.number);
            eprintln!("error: step {step} of `{name}` is not feasible: {}", f.reason);
            eprintln!("  = help: `skillasm grasps {name} --step {step}` explains the grasp and platform decisions");
            ExitCode::from(2)
        }
    }
}

fn run(
    file: &Path,
    seed: u64,
    sequential: bool,
    faults: &str,
    trace: Option<&Path>,
    report_path: Option<&Path>,
) -> ExitCode {
    use skillasm::backend::sim::{Faults, SimOptions, SimRobot};
    use std::io::Write;
    let parsed = match Faults::parse(faults) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: `--faults {faults}`: {e}");
            eprintln!("  = help: for example `--faults grasp_slip=0.1,detect_fail=0.1,base_drift=0.01`");
            return ExitCode::from(1);
        }
    };
    let loaded = match load_program(file) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let outputs: Vec<(&str, &Path)> =
        [("--trace", trace), ("--report", report_path)].into_iter().filter_map(|(f, p)| Some((f, p?))).collect();
    let inputs: Vec<PathBuf> = files_read(&loaded.sources).into_iter().chain([file.to_path_buf()]).collect();
    if let Err(message) = refuse_overwrite(&outputs, &inputs) {
        eprintln!("error: {message}");
        eprintln!("  = help: name another file");
        return ExitCode::from(1);
    }
    let (asm, robot) = (&loaded.asm, &loaded.robot);
    let options = SimOptions { seed, faults: parsed, ..SimOptions::default() };
    let mut sim = match SimRobot::new(robot, asm, &skillasm::exec::arm_start(robot), options) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot set up the simulation: {e}");
            return ExitCode::from(1);
        }
    };
    let mut trace_file = match trace.map(std::fs::File::create).transpose() {
        Ok(f) => f.map(std::io::BufWriter::new),
        Err(e) => {
            eprintln!(
                "error: cannot write the trace `{}`: {}",
                trace.map_or(String::new(), |t| t.display().to_string()),
                diag::io_reason(&e)
            );
            return ExitCode::from(1);
        }
    };
    let interrupt = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
    }
    let mode = if sequential { "sequential" } else { "coordinated" };
    let exec = exec_options(sequential, seed, mode, faults);
    let steps = asm.steps.len();
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(indicatif::ProgressStyle::with_template("{spinner} {msg}").expect("template"));
    let mut events = Vec::new();
    let mut write_failed = None;
    let result = skillasm::exec::execute(robot, asm, &loaded.texts, &mut sim, &exec, &interrupt, &mut |event| {
        if let skillasm::report::trace::Event::Enter { t_s, path } = event {
            let (step, rest) = path.split_first().map_or(("", &[][..]), |(s, r)| (s.as_str(), r));
            let number = step.split_whitespace().nth(1).unwrap_or("?");
            let label = step.splitn(3, ' ').nth(2).unwrap_or(step);
            let mut line = format!("step {number}/{steps} {label}");
            for s in rest {
                line.push_str(" > ");
                line.push_str(s);
            }
            bar.set_message(format!("{line}  ({t_s:.1} s)"));
            bar.tick();
        }
        if let Some(out) = trace_file.as_mut()
            && let Err(e) = writeln!(out, "{}", skillasm::report::trace::to_line(event))
        {
            write_failed.get_or_insert(e);
        }
        events.push(event.clone());
    });
    bar.finish_and_clear();
    if let Some(mut out) = trace_file
        && let Err(e) = out.flush()
    {
        write_failed.get_or_insert(e);
    }
    let run_report = match result {
        Ok(r) => r,
        Err(e) => return exec_failed(&e),
    };
    print!("{}", summary_text(&events, &run_report));
    if let Some(e) = write_failed {
        eprintln!("error: cannot write the trace: {}", diag::io_reason(&e));
        return ExitCode::from(2);
    }
    if let Some(path) = report_path {
        match skillasm::report::summary::Summary::from_events(&events) {
            Ok(summary) => {
                let html = skillasm::report::html::render_html(&events, &summary);
                if let Err(e) = std::fs::write(path, html) {
                    eprintln!("error: cannot write the report `{}`: {}", path.display(), diag::io_reason(&e));
                    return ExitCode::from(2);
                }
                println!("report: {}", path.display());
            }
            Err(e) => eprintln!("error: no report: {e}"),
        }
    }
    if let Some(path) = trace {
        println!("trace: {}", path.display());
    }
    if run_report.interrupted {
        eprintln!("stopped: the robot was halted; the trace holds everything up to here");
        return ExitCode::from(130);
    }
    match run_report.failure() {
        None => ExitCode::SUCCESS,
        Some(f) => {
            eprintln!("error: the run failed at {f}");
            ExitCode::from(2)
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn grasp_unknown(
    object: &Path,
    size: f64,
    views: usize,
    noise: Option<f64>,
    sensors: &str,
    seed: u64,
    json: bool,
    report: Option<&Path>,
) -> ExitCode {
    use skillasm::perception::{DepthCamera, objects};
    use skillasm::synthesis::unknown::{UnknownOptions, grasp_json};
    if let Some(out) = report {
        if same_file(out, object) {
            eprintln!("error: `--report {}` would write over the object's mesh", out.display());
            return ExitCode::from(1);
        }
        if let Err(message) = refuse_missing_folders(&[("--report", out)]) {
            eprintln!("error: {message}");
            return ExitCode::from(1);
        }
    }
    if !(size.is_finite() && size > 0.0) {
        eprintln!("error: `--size {size}` must be a positive number of metres");
        return ExitCode::from(1);
    }
    if views == 0 {
        eprintln!("error: `--views` must be at least 1");
        return ExitCode::from(1);
    }
    if let Some(n) = noise
        && !(n.is_finite() && n >= 0.0)
    {
        eprintln!("error: `--noise {n}` must be 0 or more metres");
        return ExitCode::from(1);
    }
    let name = object.display();
    let mesh = match skillasm::mesh::read_mesh(object) {
        Ok(m) => objects::welded(&m),
        Err(e) => {
            eprintln!("error: cannot read the object `{name}`: {e}");
            return ExitCode::from(1);
        }
    };
    if let Err(problem) = objects::check_closed(&mesh) {
        eprintln!("error: the object `{name}` cannot be grasped as a solid: {problem}");
        eprintln!("  = help: the simulated cameras and the oracle need a closed, consistently oriented mesh");
        return ExitCode::from(1);
    }
    let mesh = match objects::upright_scaled(&objects::outward(mesh), size) {
        Ok(m) => m,
        Err(problem) => {
            eprintln!("error: cannot scale the object `{name}`: {problem}");
            return ExitCode::from(1);
        }
    };
    let mut diag_sources = diag::SourceMap::new();
    let (Some(robot), _) = skillasm::robot::load_builtin(&mut diag_sources) else {
        eprintln!("error: the built-in robot does not load");
        return ExitCode::from(1);
    };
    let mut cameras = Vec::new();
    for wanted in sensors.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if cameras.iter().any(|(name, _)| name == wanted) {
            eprintln!("error: `--sensors {sensors}` names `{wanted}` twice");
            return ExitCode::from(1);
        }
        match robot.cameras.iter().find(|c| c.name == wanted) {
            Some(c) => cameras.push((c.name.clone(), DepthCamera::of(c))),
            None => {
                let known: Vec<&str> = robot.cameras.iter().map(|c| c.name.as_str()).collect();
                eprintln!("error: the robot has no camera `{wanted}`; it has {}", known.join(", "));
                return ExitCode::from(1);
            }
        }
    }
    if cameras.is_empty() {
        eprintln!("error: `--sensors` names no camera");
        return ExitCode::from(1);
    }
    let options = UnknownOptions { views, noise_m: noise, seed, ..UnknownOptions::with_sensors(cameras) };
    match skillasm::synthesis::unknown::grasp_unknown(&mesh, &options) {
        Ok(found) => {
            if let Some(out) = report {
                let page = skillasm::synthesis::page::render(&found, &name.to_string());
                if let Err(e) = std::fs::write(out, page) {
                    eprintln!("error: cannot write the report `{}`: {}", out.display(), diag::io_reason(&e));
                    return ExitCode::from(1);
                }
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&grasp_json(&found)).unwrap_or_default());
            } else {
                let b = &found.synthesis.best;
                let e = &found.evaluation;
                println!("`{name}` scaled to {size} m, seen in {views} views ({sensors})");
                println!(
                    "  p-SDF: {} of {} voxels observed at {} mm",
                    found.model.observed(),
                    found.model.dims.iter().product::<usize>(),
                    found.model.voxel_m * 1e3
                );
                let h = found.object_box.half_extents * 2.0;
                println!("  object box (table removed): {:.3} x {:.3} x {:.3} m", h.x, h.y, h.z);
                println!(
                    "  grasp: P(S) = {:.3} after {} candidates (coarse {:.3}, fine {:.3}, annealing {:.3}, posture {:.3}), width {:.3} m",
                    b.probability,
                    found.synthesis.evaluated,
                    found.synthesis.stages[0],
                    found.synthesis.stages[1],
                    found.synthesis.stages[2],
                    found.synthesis.stages[3],
                    b.width_m
                );
                println!(
                    "  oracle on the true shape: {} (slid {:.1} mm, turned {:.1} deg)",
                    e.verdict,
                    e.displacement_m * 1e3,
                    e.rotation_rad.to_degrees()
                );
                if let Some(out) = report {
                    println!("report: {}", out.display());
                }
            }
            // The grasp came out but fails on the object's true shape: the run failed.
            if let skillasm::synthesis::oracle::Verdict::Failure(f) = &found.evaluation.verdict {
                eprintln!("error: the synthesized grasp fails on the true shape: {f}");
                return ExitCode::from(2);
            }
            ExitCode::SUCCESS
        }
        Err(e @ skillasm::synthesis::unknown::UnknownError::Grid(_)) => {
            eprintln!("error: {e}");
            eprintln!("  = help: `--size` sets the object's largest side in metres; try a smaller one");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// A program that cannot run at all: a broken setup (exit 1).
fn exec_failed(e: &skillasm::exec::ExecError) -> ExitCode {
    eprintln!("error: {e}");
    eprintln!("  = help: `skillasm check` and `skillasm grasps` work on this program");
    ExitCode::from(1)
}

/// What `run` prints at the end: the report's summary of the trace.
fn summary_text(events: &[skillasm::report::trace::Event], run: &skillasm::exec::RunReport) -> String {
    match skillasm::report::summary::Summary::from_events(events) {
        Ok(summary) => summary.render_text(),
        Err(e) => format!("(no summary: {e}); total {:.1} s\n", run.total_s),
    }
}

/// Whether two paths name one file: the same file on disk (through symlinks and hard links
/// too) or, where one does not exist yet, the same absolute path.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return (ma.dev(), ma.ino()) == (mb.dev(), mb.ino());
    }
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

/// Refuses an output whose folder does not exist (before any work is done for it).
fn refuse_missing_folders(outputs: &[(&str, &Path)]) -> Result<(), String> {
    for &(flag, out) in outputs {
        let folder = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !folder.is_dir() {
            return Err(format!("`{flag} {}`: the folder `{}` does not exist", out.display(), folder.display()));
        }
    }
    Ok(())
}

/// Every file this process read: the text sources (program, parts, world, robot, URDF) and
/// the meshes.
fn files_read(sources: &diag::SourceMap) -> Vec<PathBuf> {
    sources.names().map(PathBuf::from).chain(skillasm::mesh::files_read()).collect()
}

/// Refuses outputs in a folder that does not exist, or that would write over one of `inputs`
/// (the files this run read: see [`files_read`]) or over each other.
fn refuse_overwrite(outputs: &[(&str, &Path)], inputs: &[PathBuf]) -> Result<(), String> {
    refuse_missing_folders(outputs)?;
    for &(flag, out) in outputs {
        if let Some(input) = inputs.iter().find(|input| input.exists() && same_file(out, input)) {
            return Err(format!(
                "`{flag} {}` would write over `{}`, an input of this run",
                out.display(),
                diag::display_name(input)
            ));
        }
    }
    for (i, &(fa, a)) in outputs.iter().enumerate() {
        for &(fb, b) in &outputs[i + 1..] {
            if same_file(a, b) {
                return Err(format!("`{fa}` and `{fb}` both name `{}`", a.display()));
            }
        }
    }
    Ok(())
}

fn grasps(file: &Path, only: Option<usize>, options: &skillasm::placement::PlacementOptions) -> ExitCode {
    use skillasm::placement::{explain, sample::Sampler, select};
    if !(options.min_manipulability.is_finite() && options.min_manipulability >= 0.0) {
        eprintln!("error: `--epsilon` must be a manipulability of 0 or more, not {}", options.min_manipulability);
        eprintln!("  = help: the default is {}", skillasm::placement::PlacementOptions::default().min_manipulability);
        return ExitCode::from(1);
    }
    if options.samples < 2 {
        eprintln!("error: `--samples {}`: Alg. 2 needs at least 2 samples, one per side", options.samples);
        eprintln!("  = help: the default is {}", skillasm::placement::PlacementOptions::default().samples);
        return ExitCode::from(1);
    }
    let mut result = pipeline::check_file(file);
    report(&result, file);
    let Some(asm) = result.checked().cloned() else { return ExitCode::from(1) };
    let Some(robot) = result.robot() else {
        eprint!("{}", render_text(&result.diagnostics, &result.sources));
        return ExitCode::from(1);
    };
    let tasks = match skillasm::assembly::tasks::replay(&asm) {
        Ok(tasks) => tasks,
        Err(e) => {
            eprintln!("error: cannot replay the steps of `{}`: {e}", diag::display_name(file));
            return ExitCode::from(1);
        }
    };
    if let Some(n) = only {
        if n == 0 || n > asm.steps.len() {
            eprintln!("error: `--step {n}`: `{}` has steps 1 to {}", diag::display_name(file), asm.steps.len());
            eprintln!("  = help: steps are numbered from 1 in program order");
            return ExitCode::from(1);
        }
        if !tasks.iter().any(|t| t.step.number() == n) {
            eprintln!(
                "error: step {n} is a `{}`, which picks an object with no part model: its grasp is found while it runs",
                asm.steps[n - 1].keyword
            );
            eprintln!("  = help: `skillasm grasps` explains P.R and P.I steps");
            return ExitCode::from(1);
        }
    }
    if tasks.is_empty() {
        println!(
            "`{}` has no P.R or P.I step: there are no grasp or platform decisions to explain",
            diag::display_name(file)
        );
        println!("  (P.U and P.T find their grasps at run time; `skillasm grasp-unknown` shows how)");
        return ExitCode::SUCCESS;
    }
    let mut sampler = match Sampler::new(&robot, options) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mut start = robot.chain_config(&robot.zero_values());
    if let Some(w) = &asm.world {
        start[..3].copy_from_slice(&[w.robot_start.xy_m[0], w.robot_start.xy_m[1], w.robot_start.yaw_rad]);
    }
    let mut failed = Vec::new();
    let mut first = true;
    for task in tasks.iter().filter(|t| only.is_none_or(|n| t.step.number() == n)) {
        let step = &asm.steps[task.step.0 as usize];
        let text = &result.sources.get(step.span.file).text[step.span.range()];
        let text = text.split("//").next().unwrap_or(text);
        let selection = match select::select(&mut sampler, &asm, task, &start) {
            Ok(selection) => selection,
            Err(e) => {
                eprintln!("error: step {}: {e}", task.step.number());
                return ExitCode::from(2);
            }
        };
        let cx =
            explain::Context { robot: &robot, asm: &asm, task, step_text: text, camera: sampler.camera(), options };
        if !first {
            println!();
        }
        first = false;
        print!("{}", explain::explain(&cx, &selection));
        if selection.chosen.is_none() {
            failed.push(task.step.number());
        }
    }
    if failed.is_empty() {
        return ExitCode::SUCCESS;
    }
    let list: Vec<String> = failed.iter().map(|n| n.to_string()).collect();
    eprintln!("error: no grasp works for step {} of `{}`", list.join(", "), diag::display_name(file));
    eprintln!("  = help: the lines above say what blocks each candidate; add grasps to the part file or move the part");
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
fn experiment_closed_loop(trials: usize, seed: u64, odometry: &str, csv: &Path, svg: &Path) -> ExitCode {
    use skillasm::experiment;
    if trials == 0 {
        eprintln!("error: `--trials` must be at least 1");
        return ExitCode::from(1);
    }
    if same_file(csv, svg) {
        eprintln!("error: --csv and --svg name the same file `{}`", csv.display());
        return ExitCode::from(1);
    }
    if let Err(message) = refuse_missing_folders(&[("--csv", csv), ("--svg", svg)]) {
        eprintln!("error: {message}");
        return ExitCode::from(1);
    }
    let mut sources = diag::SourceMap::new();
    let (Some(model), _) = skillasm::robot::load_builtin(&mut sources) else {
        eprintln!("error: the built-in robot does not load");
        return ExitCode::from(1);
    };
    let total = 3 * experiment::DIAMETERS_M.len() * trials;
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("closed loop [{bar:30}] {pos}/{len} trials, {elapsed} (eta {eta})")
            .expect("template"),
    );
    let started = std::time::Instant::now();
    let Some((base_scale, base_heading_per_m)) = odometry
        .split_once(',')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite() && *a >= 0.0 && *b >= 0.0)
    else {
        eprintln!("error: `--odometry {odometry}` must be SCALE,HEADING: two numbers of 0 or more");
        return ExitCode::from(1);
    };
    let noise = skillasm::backend::sim::Noise { base_scale, base_heading_per_m, ..Default::default() };
    let result = experiment::closed_loop(&model, trials, seed, noise, &|| bar.inc(1));
    bar.finish_and_clear();
    let results = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let rates = experiment::rates(&results);
    println!(
        "closed-loop grasping, {trials} trials per cell, seed {seed}, odometry error {:.0}% and {base_heading_per_m} rad/sqrt(m) ({:.0} s)",
        base_scale * 100.0,
        started.elapsed().as_secs_f64()
    );
    print!("{:<34}", "method");
    for d in experiment::DIAMETERS_M {
        print!("{:>15}", format!("{:.0} cm", d * 100.0));
    }
    println!();
    for method in skillasm::skills::tracked::Tracking::ALL {
        print!("{:<34}", method.label());
        for (_, _, ok, n) in rates.iter().filter(|r| r.0 == method) {
            print!("{:>15}", format!("{:.0}% ({ok}/{n})", 100.0 * *ok as f64 / (*n).max(1) as f64));
        }
        println!();
    }
    let mut reasons: Vec<(String, usize)> = Vec::new();
    for t in results.iter().filter(|t| !t.success) {
        let failure = t.failure.as_deref().unwrap_or("");
        // "step 1 P.T roll > State: reason" reads as its reason.
        let why = failure.split_once(": ").filter(|(path, _)| path.contains(" > ")).map_or(failure, |(_, r)| r);
        // Numbers masked, so that one reason is counted once whatever its figures.
        let mut key: String = why.split(" (").next().unwrap_or("").to_string();
        key = key.split(' ').map(|w| if w.parse::<f64>().is_ok() { "N" } else { w }).collect::<Vec<_>>().join(" ");
        if t.knocked_over {
            key.push_str(", the roll knocked over");
        }
        match reasons.iter_mut().find(|(k, _)| *k == key) {
            Some((_, n)) => *n += 1,
            None => reasons.push((key, 1)),
        }
    }
    reasons.sort_by_key(|r| std::cmp::Reverse(r.1));
    if !reasons.is_empty() {
        println!("why trials failed:");
        for (why, n) in reasons.iter().take(6) {
            println!("  {n:>4}  {why}");
        }
    }
    for (path, text) in [(csv, experiment::csv(&results)), (svg, experiment::svg(&rates))] {
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("error: cannot write `{}`: {}", path.display(), diag::io_reason(&e));
            return ExitCode::from(1);
        }
    }
    println!("trials: {}\nchart: {}", csv.display(), svg.display());
    ExitCode::SUCCESS
}

fn load_robot(args: &RobotArgs) -> (Option<skillasm::robot::Robot>, diag::SourceMap, Vec<diag::Diagnostic>) {
    let mut sources = diag::SourceMap::new();
    let (robot, mut diagnostics) = match &args.robot {
        Some(path) => {
            if let Some(missing) = args.package_paths.iter().find(|p| !p.is_dir()) {
                let message = format!("`--package-path {}` is not a folder", missing.display());
                let d = diag::Diagnostic::unplaced(diag::Code::ProgramStructure, message)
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
    if samples == 0 {
        eprintln!("error: `--samples` must be at least 1");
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

/// `robot reach`: checks every flag and the output paths before the map is computed, so a
/// mistake costs no IK time; writes only the files the user named.
#[allow(clippy::too_many_arguments)] // one per flag of `robot reach`
fn robot_reach(args: &ReachArgs) -> ExitCode {
    use skillasm::reach::{self, ReachOptions, Region};
    use std::io::Write;
    let ReachArgs { robot: robot_args, world, voxel: voxel_m, poses, seed, attempts, height: height_m, csv, svg } =
        args;
    let (voxel_m, poses, seed, attempts, height_m) = (*voxel_m, *poses, *seed, *attempts, *height_m);
    let (world, csv, svg) = (world.as_deref(), csv.as_deref(), svg.as_deref());
    fn fail(message: impl std::fmt::Display, help: &str) -> ExitCode {
        eprintln!("error: {message}");
        eprintln!("  = help: {help}");
        ExitCode::from(1)
    }
    if !(voxel_m.is_finite() && voxel_m > 0.0) {
        return fail(format!("`--voxel` must be a positive length in metres, not {voxel_m}"), "the thesis uses 0.1");
    }
    if poses == 0 || poses > reach::MAX_POSES {
        return fail(format!("`--poses` must be 1 to {}, not {poses}", reach::MAX_POSES), "the thesis uses 200");
    }
    if attempts == 0 {
        return fail("`--attempts` must be at least 1", &format!("the default is {}", reach::DEFAULT_IK_ATTEMPTS));
    }
    if !height_m.is_finite() {
        return fail(format!("`--height` must be a height in metres, not {height_m}"), "thesis fig. 3.31 shows 0.75");
    }
    let (robot, mut sources, diagnostics) = load_robot(robot_args);
    let errors = diagnostics.iter().any(|d| d.is_error());
    let Some(robot) = robot.filter(|_| !errors) else {
        eprint!("{}", render_text(&diagnostics, &sources));
        eprintln!("\nerror: the robot does not load");
        return ExitCode::from(1);
    };
    let (scene, base) = match world {
        None => (skillasm::planning::Scene::new(&robot), [0.0; 3]),
        Some(path) => {
            if let Err(e) = std::fs::metadata(path) {
                return fail(
                    format!("cannot read the world file `{}`: {}", path.display(), diag::io_reason(&e)),
                    "the path is relative to the current folder",
                );
            }
            // Problems inside the file point into it; a file that cannot be read after all
            // is reported at the flag.
            let named = format!("--world {}", path.display());
            let cli = sources.add(Path::new("<command line>"), named.clone());
            let mut diagnostics = Vec::new();
            let span = diag::Span::new(cli, "--world ".len(), named.len());
            let loaded = skillasm::parts::read_world_file(path, span, &mut sources, &mut diagnostics);
            diag::sort(&mut diagnostics);
            let errors = diagnostics.iter().any(|d| d.is_error());
            let Some(w) = loaded.filter(|_| !errors) else {
                eprint!("{}", render_text(&diagnostics, &sources));
                eprintln!("\nerror: the world file does not load");
                return ExitCode::from(1);
            };
            match skillasm::planning::world_scene(&robot, &w, std::iter::empty()) {
                Ok((scene, _)) => (scene, [w.robot_start.xy_m[0], w.robot_start.xy_m[1], w.robot_start.yaw_rad]),
                Err(e) => {
                    return fail(format!("the world has no collision model: {e}"), "fix the shape in the world file");
                }
            }
        }
    };
    // Never write over a file this run read (the robot, its URDF and meshes, the world).
    let outputs: Vec<(&str, &Path)> =
        [("--csv", csv), ("--svg", svg)].into_iter().filter_map(|(flag, path)| Some((flag, path?))).collect();
    if let Err(message) = refuse_overwrite(&outputs, &files_read(&sources)) {
        return fail(message, "name other files for the map, in folders that exist");
    }
    let options = ReachOptions {
        voxel_m,
        poses_per_sphere: poses,
        region: Region::around_base(base),
        base,
        seed,
        ik_attempts: attempts,
        ..ReachOptions::default()
    };
    let grid = match reach::Grid::new(&options.region, voxel_m) {
        Ok(grid) => grid,
        Err(e) => return fail(e, "choose a larger `--voxel`"),
    };
    let layer = match grid.layer_at(height_m) {
        Ok(layer) => layer,
        Err(e) => return fail(e, "choose a `--height` within the map"),
    };
    // Open the outputs now, so that an unwritable path fails before the IK time is spent.
    let mut files = Vec::new();
    for &(flag, path) in &outputs {
        match std::fs::File::create(path) {
            Ok(f) => files.push((flag, path, std::io::BufWriter::new(f))),
            Err(e) => {
                return fail(
                    format!("cannot write `{}` ({flag}): {}", path.display(), diag::io_reason(&e)),
                    "check that the folder exists and is writable",
                );
            }
        }
    }
    let bar = indicatif::ProgressBar::new(grid.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} voxels, {elapsed} elapsed, ~{eta} left")
            .expect("template")
            .progress_chars("=> "),
    );
    bar.set_message("capability map");
    let started = std::time::Instant::now();
    let map = match reach::compute(&robot, &scene, &options, || bar.inc(1)) {
        Ok(map) => map,
        Err(e) => return fail(e, "see `skillasm robot reach --help`"),
    };
    let wall_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let [nx, ny, nz] = grid.counts();
    println!(
        "capability map of `{}` (thesis section 3.9.2): {nx} x {ny} x {nz} = {} voxels of {voxel_m} m, {poses} poses per sphere",
        robot.name,
        grid.len(),
    );
    println!(
        "  base frozen at x {:.2} m, y {:.2} m, theta {:.1} deg{}",
        base[0],
        base[1],
        base[2].to_degrees(),
        if world.is_some() { "; the world's table and obstacles collide" } else { "" }
    );
    println!(
        "  IK on {} of {} poses (up to {attempts} attempts each); the others lie beyond the arm's reach \
         ({} voxels wholly) and count as unreachable without IK",
        map.poses_tried(),
        grid.len() * poses,
        grid.len() - map.voxels_tried()
    );
    match map.best().filter(|v| v.reachable > 0) {
        Some(v) => println!(
            "  max index {:.1} % at ({:.2}, {:.2}, {:.2}) m",
            100.0 * v.index(),
            v.centre_m.x,
            v.centre_m.y,
            v.centre_m.z
        ),
        None => println!("  no pose is reachable"),
    }
    println!("  {} above 50 %", plural(map.count_above(0.5), "voxel"));
    println!("  wall time {wall_s:.1} s on {}", plural(rayon::current_num_threads(), "thread"));
    for (flag, path, mut out) in files {
        let written = match flag {
            "--csv" => map.write_csv(&mut out),
            _ => map.write_svg(&mut out, layer),
        };
        if let Err(e) = written.and_then(|()| out.flush()) {
            return fail(format!("cannot write `{}`: {}", path.display(), diag::io_reason(&e)), "check the disk");
        }
        let (bottom, top) = grid.layer_span_m(layer);
        match flag {
            "--csv" => println!("  wrote {} (one line per voxel)", path.display()),
            _ => println!("  wrote {} (the layer z = {bottom:.2} to {top:.2} m)", path.display()),
        }
    }
    ExitCode::SUCCESS
}
