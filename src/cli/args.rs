//! The command line's arguments: one clap type per command, its doc comments the `--help`
//! text.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand, ValueEnum};
use skillasm::diag::ColorChoice;
use std::path::PathBuf;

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
pub struct Cli {
    /// When to colour diagnostics: `auto` colours them on a terminal unless NO_COLOR is set.
    #[arg(long, global = true, default_value = "auto", value_parser = color_choice())]
    pub color: ColorChoice,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Check a program and the part library and world it names; print every problem.
    ///
    /// A clean program prints a one-line summary (parts, steps, depth of the assembly tree)
    /// and exits 0; warnings are printed but do not fail the check. A wrong one prints every
    /// problem at once and exits 1. Codes like E0006 are explained in docs/diagnostics.md.
    Check(CheckArgs),
    /// Print the assembly tree (leaves are parts, inner nodes subproducts, edges the mates), or
    /// with --hsm the state machines the steps compile to.
    Graph(GraphArgs),
    /// Explain the grasp and platform decisions of the pick steps (thesis sections 3.6, 3.7).
    ///
    /// For each P.R and P.I step (or only --step N): the task-constraint planes the step
    /// derives (eq. 3.6), every grasp of the picked part ranked by P(C=1|u,t) with its closing
    /// and approach terms (eq. 3.7-3.10), which of the top candidates have a valid robot
    /// configuration at both the pick and the place or insert pose (whole-body IK, the part in
    /// view of the head camera, manipulability at least --epsilon, no collision; eq. 3.1) and
    /// why the others fail, and the platform locations chosen by Alg. 2 with their cost.
    /// Exit codes: 0 every step has a grasp, 1 the program is wrong, 2 some step has none.
    Grasps(GraspsArgs),
    /// Grasp an object nobody described (thesis chapter 4): fuse views, synthesize, judge.
    ///
    /// The mesh (STL or OBJ, closed) is scaled so that its largest side is --size metres,
    /// stood on the table as the file has it and let go, to come to rest on physics; the
    /// built-in robot's head and hand depth cameras look at it from --views views around it,
    /// the views are fused into a p-SDF (eq. 4.10-4.17), the table is removed (RANSAC), a
    /// pinch is synthesized (section 4.6.3), predicted by an oracle on the object's true shape
    /// and tried on physics (closed, lifted 10 cm, held 2 s). Exit codes: 0 a grasp was found
    /// and held, 1 bad input, 2 no grasp found or the grasp found did not hold.
    GraspUnknown(GraspUnknownArgs),
    /// Dry-run every step against the robot model: is the program feasible?
    ///
    /// Each step's state machine runs against the dry-run robot (every motion exact, every
    /// detection true). Per step it prints feasible or the failing state path with its reason,
    /// the chosen grasp and its P(C), the platform locations and the estimated time.
    /// Exit codes: 0 every step is feasible, 1 the program is wrong, 2 a step is not.
    Plan(PlanArgs),
    /// Plan the order of a program's steps: the fastest valid sequences that build its product.
    ///
    /// Reads the product the program builds: its parts and the mates of its P.I steps. The order
    /// the file gives is ignored, and errors of that order alone (E0005 to E0007) do not stop it.
    ///
    /// Searches the sequences of P.I and P.R steps that pass every check rule (inserts from
    /// above, the resting orientation tracked through every P.R, stable planes only, a grasp
    /// that keeps each step's task planes free), cheapest first by an estimate from the robot's
    /// motion limits.
    ///
    /// Plans them on the dry-run robot in that order, as many at once as there are cores,
    /// until --top are feasible, and the program's own order beside them. Prints the best
    /// --top by planned time with their steps, and why the others lost.
    ///
    /// --write saves the best as a new program (the file's header and part lines kept).
    ///
    /// Exit codes: 0 a feasible sequence was found, 1 the program is wrong or no sequence
    /// exists, 2 no sequence found was feasible on the dry-run robot.
    Sequence(SequenceArgs),
    /// Execute a program on the simulated robot.
    ///
    /// The simulated robot has odometry and actuation error, noisy detections, a gripper that
    /// closes only on what is between its fingers and inserts by contact that jam short of
    /// their depth; the skills recover where the thesis implies. A progress line shows the
    /// state running; the
    /// end prints the total simulated time, the platform traverse, every step's time and where
    /// every part is. The same seed gives the same run. Ctrl-C stops the robot and writes the
    /// trace so far. Exit codes: 0 done, 1 the program is wrong, 2 a step failed or an insert
    /// did not seat (the simulator's truth), 130 stopped.
    Run(RunArgs),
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
    /// Print a shell completion script, e.g. `skillasm completions bash > ~/.local/share/bash-completion/completions/skillasm`.
    Completions(CompletionsArgs),
    /// Print a man page in roff: `skillasm man | man -l -`, or `skillasm man run` for one command's page.
    Man(ManArgs),
}

/// `--color`'s values are the library's own choices, listed in `--help` and completions.
fn color_choice() -> impl TypedValueParser<Value = ColorChoice> {
    PossibleValuesParser::new(ColorChoice::ALL.map(ColorChoice::as_str)).try_map(|s| s.parse::<ColorChoice>())
}

#[derive(clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    pub shell: clap_complete::Shell,
}

#[derive(clap::Args)]
pub struct ManArgs {
    /// The command whose page to print (`run`, `robot reach`); the whole tool's when left out.
    pub command: Vec<String>,
}

#[derive(Subcommand)]
pub enum ExperimentCommand {
    /// Closed-loop grasping of light paper rolls (thesis section 5.5.3, fig. 5.15).
    ///
    /// Three methods (closed loop with uncertainty; open loop with the same uncertainty-aware
    /// pre-touch computed once at the pre-grasp; open loop from a random approach direction)
    /// times three roll diameters (2, 4 and 6 cm) times --trials, each a whole `P.T` run of
    /// the built-in robot from 1.5 m before the table, the roll at a random place. A trial
    /// succeeds when the roll was lifted 10 cm and stands upright on the table again. Prints
    /// the success table and writes every trial to --csv and the bar chart to --svg. The same
    /// seed gives the same trials on any number of threads.
    ClosedLoop(ClosedLoopArgs),
    /// Batch runs on the simulated robot (thesis section 3.9, figs. 3.24 to 3.27).
    ///
    /// Every program on every --world (each program's own world when none is given) for every
    /// seed, in parallel on every core with a progress bar; prints per program and world the
    /// runs that succeeded and the median and quartiles of the total time and of the
    /// platform's traverse in translation and rotation. --csv writes one row per run, --svg box
    /// plots of the three as the thesis draws them. --shard I/N makes only every N-th run
    /// (from the I-th), so that a scheduler (GNU parallel, a Slurm array, Kubernetes Jobs) can
    /// spread them over machines; `experiment merge` joins the shards' CSVs into exactly the
    /// table of one whole run. Exit codes: 0 the runs were made (whatever their outcome), 1
    /// bad input.
    Runs(RunsArgs),
    /// Join the CSVs of `experiment runs --shard` into the table and plots of one whole run.
    ///
    /// Refuses tables of different experiments, a run given twice and a missing shard. Exit
    /// codes: 0 joined, 1 bad input.
    Merge(MergeArgs),
}

#[derive(Subcommand)]
pub enum RobotCommand {
    /// Load a robot and print its whole-body chain, gripper and cameras, and every problem.
    ///
    /// The description is a sidecar YAML naming a URDF (see robots/default/robot.yaml).
    /// Exits 0 when the robot loads (warnings allowed), 1 otherwise.
    Check(RobotCheckArgs),
    /// Benchmark IK on random reachable targets and print success rate and solve times.
    ///
    /// Arm only: targets are the tip poses of random arm configurations, the base frozen,
    /// each solved from the arm's mid-range configuration. Whole body: random tip poses in
    /// front of the robot, base and arm moving. Tolerance 1e-5 m and 1e-4 rad.
    Ik(IkArgs),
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
pub struct ReachArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// A world file: its table and obstacles are collision objects (its parts are left
    /// out), and the robot stands at the world's start pose.
    #[arg(long)]
    pub world: Option<PathBuf>,
    /// Edge of a voxel, in metres (the spheres' diameter).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub voxel: f64,
    /// Poses per sphere.
    #[arg(long, default_value_t = 200)]
    pub poses: usize,
    /// Seed of the IK restarts; the same seed gives the same map.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// IK attempts per pose (the first from the voxel's latest solution, then restarts).
    #[arg(long, default_value_t = skillasm::reach::DEFAULT_IK_ATTEMPTS)]
    pub attempts: usize,
    /// Height of the layer --svg draws, in metres (thesis fig. 3.31 shows 0.75 m).
    #[arg(long, default_value_t = 0.75, allow_negative_numbers = true)]
    pub height: f64,
    /// Write every voxel (centre, reachable and total poses, index) as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the layer at --height as SVG to this file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct RobotArgs {
    /// The robot description (sidecar YAML); the built-in robot when left out.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// A folder in which `package://NAME/...` paths are looked for as NAME/...; repeatable.
    #[arg(long = "package-path")]
    pub package_paths: Vec<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum CheckFormat {
    Text,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum GraphFormat {
    Dot,
    Text,
}

#[derive(clap::Args)]
pub struct CheckArgs {
    /// The `.asm` program.
    pub file: PathBuf,
    /// `text` for people, `json` for editors and CI (an array of diagnostics on stdout).
    #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
    pub format: CheckFormat,
}

#[derive(clap::Args)]
pub struct GraphArgs {
    /// The `.asm` program.
    pub file: PathBuf,
    /// `dot` for Graphviz (`skillasm graph p.asm | dot -Tsvg > tree.svg`), `text` for an outline.
    #[arg(long, value_enum, default_value_t = GraphFormat::Dot)]
    pub format: GraphFormat,
    /// Draw the state machines the steps compile to instead (thesis figures 3.10-3.15):
    /// one per step, sub-machines nested, recovery transitions dashed with their limits.
    #[arg(long)]
    pub hsm: bool,
}

#[derive(clap::Args)]
pub struct GraspsArgs {
    /// The `.asm` program.
    pub file: PathBuf,
    /// Only this step (numbered from 1 in program order).
    #[arg(long)]
    pub step: Option<usize>,
    /// n of Alg. 2: configurations drawn per platform search.
    #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().samples)]
    pub samples: usize,
    /// The least manipulability sqrt(det(J J^T)) of the arm (epsilon of eq. 3.1).
    #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().min_manipulability)]
    pub epsilon: f64,
    /// How many ranked candidates to check at least (checking goes on until one works).
    #[arg(long, default_value_t = skillasm::placement::PlacementOptions::default().report_top)]
    pub top: usize,
    /// Seed of the IK restarts; the same seed gives the same decisions.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// The approaches `grasp-unknown` searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Approach {
    Top,
    Any,
}

#[derive(clap::Args)]
pub struct GraspUnknownArgs {
    /// The object's mesh (STL or OBJ), in any unit: it is scaled to --size.
    #[arg(long)]
    pub object: PathBuf,
    /// The object's largest side after scaling, in metres.
    #[arg(long, default_value_t = 0.12)]
    pub size: f64,
    /// How many views the cameras take, in turn, on a ring around the object.
    #[arg(long, default_value_t = 8)]
    pub views: usize,
    /// Depth noise (standard deviation, metres) for every camera instead of its own.
    #[arg(long)]
    pub noise: Option<f64>,
    /// The cameras to use, by name, comma-separated.
    #[arg(long, default_value = "head,hand")]
    pub sensors: String,
    /// Seed of the camera noise and the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which approaches the search tries: `top` (straight down, the thesis's table-top case)
    /// or `any` (oblique and side pinches too, from any side, the closing level).
    #[arg(long, value_enum, default_value_t = Approach::Top)]
    pub approach: Approach,
    /// Print the chosen grasp as JSON (in the object's mesh frame, after scaling).
    #[arg(long)]
    pub json: bool,
    /// Write an HTML page with slices of the fused model (mean and sigma) through the grasp.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct PlanArgs {
    /// The `.asm` program.
    pub file: PathBuf,
    /// Move the base, then the arm (thesis section 3.9.1), instead of both together.
    #[arg(long)]
    pub sequential: bool,
    /// Seed of the skills' sampling (IK restarts, planners).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(clap::Args)]
pub struct SequenceArgs {
    /// The `.asm` program whose product to sequence.
    pub file: PathBuf,
    /// How many of the best sequences to print.
    #[arg(long, default_value_t = 3)]
    pub top: usize,
    /// The most of the search's sequences to plan on the dry-run robot (at least --top; the
    /// default is 4 times --top). They are planned best first, as many at once as there are
    /// cores, until --top of them are feasible.
    #[arg(long)]
    pub candidates: Option<usize>,
    /// Save the best sequence as a program to this file (a new file: an existing one is
    /// never overwritten).
    #[arg(long, value_name = "OUT.asm")]
    pub write: Option<PathBuf>,
    /// Move the base, then the arm (thesis section 3.9.1), instead of both together.
    #[arg(long)]
    pub sequential: bool,
    /// Seed of the skills' sampling (IK restarts, planners) in the dry runs.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(clap::Args)]
pub struct RunArgs {
    /// The `.asm` program.
    pub file: PathBuf,
    /// Seed of the simulation and of the skills' sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Move the base, then the arm (thesis section 3.9.1), instead of both together.
    #[arg(long)]
    pub sequential: bool,
    /// Injected faults, e.g. `grasp_slip=0.1,detect_fail=0.1,base_drift=0.01,lidar_off`
    /// (probabilities per grasp and per detection; heading drift in rad per sqrt(m); laser
    /// scanners switched off, so the base cannot localize).
    #[arg(long, default_value = "")]
    pub faults: String,
    /// How far the true table, obstacles and walls stand from where the world file (the
    /// base's map) puts them, in metres: the standard deviation per axis, each drawn once per
    /// run. 0 (the default) takes the world file as exact; 0.01 is a world measured by hand.
    #[arg(long, default_value_t = 0.0)]
    pub survey: f64,
    /// Write the trace (JSON lines: every state entered and left, base path, parts).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write a one-page HTML report (pictures of every step, timeline, tables).
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct ClosedLoopArgs {
    /// Trials per method and diameter.
    #[arg(long, default_value_t = 100)]
    pub trials: usize,
    /// Seed of the roll places and of every run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The base's odometry error as SCALE,HEADING: the standard deviation of its
    /// displacement scale error (drawn once per run) and of its heading's random walk, in
    /// rad per sqrt(m). The default, 3% and 0.02 (about 1 degree over the 1.5 m drive to
    /// the table), is a real omnidirectional base's; `run`'s own default is 0.01,0.005. The
    /// base localizes against its laser scans, so odometry matters only between scans.
    #[arg(long, default_value = "0.03,0.02")]
    pub odometry: String,
    /// How far the true table, obstacles and walls stand from where the world file (the
    /// base's map) puts them, in metres (standard deviation per axis, each drawn once per
    /// trial): what keeps a real base's localization off by about a centimetre. The default,
    /// 0.01, is a world measured by hand; 0 makes the map exact, as `run` does.
    #[arg(long, default_value_t = 0.01)]
    pub survey: f64,
    /// Where to write every trial (CSV: method, diameter, trial, seed, success, whether the roll
    /// was knocked over, seconds, why it failed).
    #[arg(long, default_value = "closed_loop.csv")]
    pub csv: PathBuf,
    /// Where to write the bar chart (SVG).
    #[arg(long, default_value = "closed_loop.svg")]
    pub svg: PathBuf,
}

#[derive(clap::Args)]
pub struct RunsArgs {
    /// The `.asm` programs to run.
    #[arg(required = true)]
    pub programs: Vec<PathBuf>,
    /// A world file to run every program on instead of its own; give it again for more.
    #[arg(long = "world", value_name = "W")]
    pub worlds: Vec<PathBuf>,
    /// The seeds: a list of numbers and ranges, like `1-10` or `1,4,7-9`.
    #[arg(long, default_value = "1-10")]
    pub seeds: String,
    /// Make only shard I of N: every N-th run, from the I-th (runs are numbered program,
    /// world, seed).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Where to write the table (CSV, one row per run). An existing file is replaced only when
    /// it is a table of these commands.
    #[arg(long, value_name = "F")]
    pub csv: Option<PathBuf>,
    /// Where to write the box plots (SVG). An existing file is replaced only when it is an SVG.
    #[arg(long, value_name = "F")]
    pub svg: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shards' tables (CSV from `experiment runs --shard I/N --csv F`).
    #[arg(required = true)]
    pub tables: Vec<PathBuf>,
    /// Where to write the joined table (CSV); standard output when not given. An existing
    /// file is replaced only when it is a table of these commands.
    #[arg(long, value_name = "F")]
    pub csv: Option<PathBuf>,
    /// Where to write the box plots (SVG).
    #[arg(long, value_name = "F")]
    pub svg: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct RobotCheckArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
}

#[derive(clap::Args)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Number of targets per mode.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Seed of the random targets and restarts; the same seed gives the same targets.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Only the arm-only benchmark.
    #[arg(long)]
    pub arm_only: bool,
    /// Time budget per target, in milliseconds.
    #[arg(long, default_value_t = 5.0)]
    pub budget_ms: f64,
}
