//! The closed-loop grasping experiment of thesis section 5.5.3 (figure 5.15): light paper
//! rolls of three diameters, each grasped by the three methods of [`Tracking`], many trials
//! each, the robot starting 1.5 m from the table. A trial is a whole `P.T` run on the
//! simulated robot: the roll stands at a random place on the table's near half, the run has
//! its own seed; it succeeds when the run completes and the roll stands upright on the table
//! again, out of the gripper (it was lifted by 10 cm and put back).

pub mod runs;

use crate::backend::Robot as _;
use crate::backend::sim::{Noise, SimOptions};
use crate::exec::ExecOptions;
use crate::geom::Vec3;
use crate::geom::shape::Shape;
use crate::pipeline::{On, Program};
use crate::robot::Robot;
use crate::skills::Coordination;
use crate::skills::tracked::Tracking;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;

/// The rolls' diameters (section 5.5.3: 2, 4 and 6 cm) and height.
pub const DIAMETERS_M: [f64; 3] = [0.02, 0.04, 0.06];
pub const ROLL_HEIGHT_M: f64 = 0.12;

/// The experiment's program and world: the robot 1.5 m from the table's near edge, one roll,
/// in a room (as `programs/roll.world.yaml`) whose walls the base localizes against.
const PROGRAM: &str = "assembly closed_loop {\n    library \"parts\"\n    world \"closed_loop.world.yaml\"\n    object roll : cylinder\n    P.T roll lift 10cm\n}\n";
const WORLD: &str = "table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }\nrobot: { at: [-0.9, 0.0], yaw: 0deg }\nroom: { corners: [[-2.5, -2.0], [3.5, -2.0], [3.5, 2.0], [-2.5, 2.0]] }\nobjects:\n  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [0.85, 0.0] }\n";

/// Where the rolls are put: x over the table's near strip, y across its middle.
const NEAR_X_M: (f64, f64) = (0.72, 0.92);
const ACROSS_Y_M: (f64, f64) = (-0.25, 0.25);
/// A roll counts as standing when its axis is within this of the vertical.
const UPRIGHT_RAD: f64 = 0.1;

/// One trial's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    pub method: Tracking,
    pub diameter_m: f64,
    pub index: usize,
    pub seed: u64,
    pub success: bool,
    /// Why it failed (the failing state and reason, or how the roll ended).
    pub failure: Option<String>,
    /// Whether the roll ended on its side (ground truth, for the reasons table).
    pub knocked_over: bool,
    pub duration_s: f64,
    /// How far each of the run's localizations put the base from the truth, in the plane.
    pub localization_errors_m: Vec<f64>,
}

/// Why the experiment cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    #[error("cannot set up the experiment: {0}")]
    Setup(String),
}

/// The experiment's program on `model`, read from its program and world (written to a
/// scratch folder that is removed again).
fn template(model: &Robot) -> Result<Program, ExperimentError> {
    let dir = std::env::temp_dir().join(format!("skillasm-closed-loop-{}", std::process::id()));
    let setup = |e: std::io::Error| ExperimentError::Setup(format!("{}: {e}", dir.display()));
    std::fs::create_dir_all(dir.join("parts")).map_err(setup)?;
    std::fs::write(dir.join("closed_loop.world.yaml"), WORLD).map_err(setup)?;
    let program = dir.join("closed_loop.asm");
    let checked = crate::pipeline::check_source(&program, PROGRAM.as_bytes().to_vec());
    let _ = std::fs::remove_dir_all(&dir);
    match checked.checked() {
        Some(asm) => Ok(Program { asm: asm.clone(), robot: model.clone(), texts: checked.step_texts() }),
        None => Err(ExperimentError::Setup(crate::diag::render_text(&checked.diagnostics, &checked.sources))),
    }
}

/// Runs every trial (`trials` per method and diameter, in parallel), calling `done` after each.
pub fn closed_loop(
    model: &Robot,
    trials: usize,
    seed: u64,
    noise: Noise,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Trial>, ExperimentError> {
    let base = template(model)?;
    let mut jobs = Vec::new();
    for method in Tracking::ALL {
        for diameter_m in DIAMETERS_M {
            for index in 0..trials {
                jobs.push((method, diameter_m, index));
            }
        }
    }
    Ok(jobs
        .into_par_iter()
        .map(|(method, diameter_m, index)| {
            // The same roll places and seeds for every method: the methods meet the same trials.
            let d = DIAMETERS_M.iter().position(|x| *x == diameter_m).unwrap_or(0) as u64;
            let trial_seed = seed.wrapping_mul(1_000_003).wrapping_add(d * 100_000 + index as u64);
            let trial = run_trial(&base, method, diameter_m, index, trial_seed, noise);
            done();
            trial
        })
        .collect())
}

/// A paper roll's mass (thesis section 5.5.3's rolls are very light): a tube of
/// [`ROLL_HEIGHT_M`] and `diameter_m` whose 1 mm wall of paperboard (about 700 kg/m^3) weighs
/// 0.7 kg per square metre; 11 g for the 4 cm roll.
fn paper_roll_kg(diameter_m: f64) -> f64 {
    const WALL_KG_PER_M2: f64 = 0.7;
    std::f64::consts::PI * diameter_m * ROLL_HEIGHT_M * WALL_KG_PER_M2
}

fn run_trial(base: &Program, method: Tracking, diameter_m: f64, index: usize, seed: u64, noise: Noise) -> Trial {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut program = base.clone();
    if let Some(world) = program.asm.world.as_mut()
        && let Some(roll) = world.objects.first_mut()
    {
        roll.shape = Shape::Cylinder { radius_m: 0.5 * diameter_m, half_height_m: 0.5 * ROLL_HEIGHT_M };
        roll.mass_kg = Some(paper_roll_kg(diameter_m));
        roll.pose.xy_m = [rng.random_range(NEAR_X_M.0..NEAR_X_M.1), rng.random_range(ACROSS_Y_M.0..ACROSS_Y_M.1)];
    }
    let failed = |why: String| Trial {
        method,
        diameter_m,
        index,
        seed,
        success: false,
        failure: Some(why),
        knocked_over: false,
        duration_s: 0.0,
        localization_errors_m: Vec::new(),
    };
    let mut exec = ExecOptions::new(Coordination::Coordinated, seed, "coordinated", "");
    exec.tracking = method;
    let sim = match program.setup(On::Simulator(SimOptions { seed, noise, ..SimOptions::default() })) {
        Ok(sim) => sim,
        Err(crate::pipeline::RunError::Simulator(why)) => return failed(why.to_string()),
        Err(e) => return failed(e.to_string()),
    };
    let (report, sim, localization_errors_m) =
        match crate::pipeline::run(&program, sim, &exec, &AtomicBool::new(false), &mut |_| {}) {
            Ok(run) => {
                let errors = run.summary().map_or_else(
                    |_| Vec::new(),
                    |s| s.localizations.iter().filter(|l| l.localized).filter_map(|l| l.error()).map(|e| e.0).collect(),
                );
                (run.report, run.robot, errors)
            }
            Err(e) => return failed(e.to_string()),
        };
    let duration_s = report.total_s;
    let roll = sim.truth().and_then(|t| t.objects.first().copied());
    let upright = roll.map(|(_, pose, _)| (pose.rotation * Vec3::z()).angle(&Vec3::z()) < UPRIGHT_RAD);
    let standing = roll.zip(upright).map(|((_, _, held), upright)| !held && upright);
    let failure = match (report.failure(), standing) {
        (Some(f), _) => Some(f.to_string()),
        (None, Some(true)) => None,
        (None, _) => Some("the run completed but the roll does not stand upright on the table".to_string()),
    };
    let knocked_over = upright == Some(false);
    Trial {
        method,
        diameter_m,
        index,
        seed,
        success: failure.is_none(),
        failure,
        knocked_over,
        duration_s,
        localization_errors_m,
    }
}

/// Success rates: (method, diameter, successes, trials), in the order of figure 5.15.
pub fn rates(trials: &[Trial]) -> Vec<(Tracking, f64, usize, usize)> {
    let mut out = Vec::new();
    for method in Tracking::ALL {
        for diameter_m in DIAMETERS_M {
            let of: Vec<&Trial> = trials.iter().filter(|t| t.method == method && t.diameter_m == diameter_m).collect();
            out.push((method, diameter_m, of.iter().filter(|t| t.success).count(), of.len()));
        }
    }
    out
}

/// The trials as CSV, one line each.
pub fn csv(trials: &[Trial]) -> String {
    let mut out = String::from("method,diameter_m,trial,seed,success,knocked_over,duration_s,failure\n");
    for t in trials {
        let why = t.failure.as_deref().unwrap_or("").replace('"', "'");
        out.push_str(&format!(
            "{},{},{},{},{},{},{:.2},\"{}\"\n",
            method_key(t.method),
            t.diameter_m,
            t.index,
            t.seed,
            t.success,
            t.knocked_over,
            t.duration_s,
            why
        ));
    }
    out
}

pub fn method_key(method: Tracking) -> &'static str {
    match method {
        Tracking::ClosedLoop => "closed_loop",
        Tracking::OpenLoop => "open_loop",
        Tracking::OpenLoopRandom => "open_loop_random",
    }
}

/// Figure 5.15 as an SVG bar chart: success rate per diameter, one bar per method.
pub fn svg(rates: &[(Tracking, f64, usize, usize)]) -> String {
    let (w, h, left, bottom, top) = (640.0, 360.0, 60.0, 50.0, 40.0);
    let plot_h = h - bottom - top;
    let colours = ["#1f77b4", "#ff7f0e", "#7f7f7f"];
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Grasp success by method and roll diameter (thesis fig. 5.15)</text>\n",
        w / 2.0
    );
    for k in 0..=5 {
        let v = k as f64 * 20.0;
        let y = top + plot_h * (1.0 - v / 100.0);
        out.push_str(&format!(
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.0}%</text>\n",
            w - 20.0,
            left - 6.0,
            y + 4.0
        ));
    }
    let group_w = (w - left - 20.0) / DIAMETERS_M.len() as f64;
    let bar_w = group_w / 4.0;
    for (g, diameter) in DIAMETERS_M.iter().enumerate() {
        let x0 = left + g as f64 * group_w + 0.5 * bar_w;
        for (m, method) in Tracking::ALL.iter().enumerate() {
            let Some((_, _, ok, n)) = rates.iter().find(|r| r.0 == *method && r.1 == *diameter) else { continue };
            let rate = if *n > 0 { *ok as f64 / *n as f64 } else { 0.0 };
            let bar_h = plot_h * rate;
            let x = x0 + m as f64 * bar_w;
            out.push_str(&format!(
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{bar_h:.1}\" fill=\"{}\"><title>{}: {ok}/{n}</title></rect>\n<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"10\">{:.0}</text>\n",
                top + plot_h - bar_h,
                bar_w - 4.0,
                colours[m],
                method.label(),
                x + 0.5 * (bar_w - 4.0),
                top + plot_h - bar_h - 4.0,
                rate * 100.0
            ));
        }
        out.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">diameter {:.0} cm</text>\n",
            x0 + 1.5 * bar_w,
            h - bottom + 18.0,
            diameter * 100.0
        ));
    }
    for (m, method) in Tracking::ALL.iter().enumerate() {
        let x = left + m as f64 * 190.0;
        out.push_str(&format!(
            "<rect x=\"{x}\" y=\"{}\" width=\"12\" height=\"12\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>\n",
            h - 22.0,
            colours[m],
            x + 16.0,
            h - 12.0,
            method.label()
        ));
    }
    out.push_str("</svg>\n");
    out
}
