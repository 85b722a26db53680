//! The explanation `skillasm grasps` prints for a step: the task planes, every grasp ranked
//! with both terms of eq. 3.7, which candidates have valid configurations at the pick and
//! the place or insert pose and why the others do not, and the platform locations chosen.

use super::PlacementOptions;
use super::platform::base_distance;
use super::sample::{BaseCamera, arm_manipulability};
use super::select::{Selection, Verdict};
use crate::assembly::Assembly;
use crate::assembly::tasks::{Placing, StepTask};
use crate::geom::{Dir3, Pt3};
use crate::grasp::task::{TaskWeights, threshold};
use crate::robot::Robot;
use std::fmt::Write;

/// What the report needs besides the selection.
pub struct Context<'a> {
    pub robot: &'a Robot,
    pub asm: &'a Assembly,
    pub task: &'a StepTask,
    /// The step as written in the program.
    pub step_text: &'a str,
    pub camera: Option<&'a BaseCamera>,
    pub options: &'a PlacementOptions,
}

/// The text of the report, lines ending in newlines.
pub fn explain(cx: &Context, selection: &Selection) -> String {
    let (asm, task) = (cx.asm, cx.task);
    let mut out = String::new();
    let picked = asm.node_name(task.picked);
    let owner = asm.part(asm.owner(task.picked));
    let ty = asm.part_type(asm.owner(task.picked));
    let _ = writeln!(out, "step {}: {}", task.step.number(), cx.step_text.trim());
    let at = task.world_from_picked.translation.vector;
    let _ = writeln!(
        out,
        "  picks `{picked}` (grasped by its part `{}` of type `{}`, {}) at ({:.2}, {:.2}, {:.2}) m",
        owner.name,
        owner.type_name,
        ty.map_or("", |t| t.file.as_str()),
        at.x,
        at.y,
        at.z
    );
    let to = task.world_from_placed.translation.vector;
    match &task.placing {
        Placing::Reconfigure { plane } => {
            let _ = writeln!(out, "  puts it back on `{}` at ({:.2}, {:.2}, {:.2}) m", plane.written, to.x, to.y, to.z);
        }
        Placing::Insert { base, .. } => {
            let _ = writeln!(
                out,
                "  inserts it into `{}`, ending at ({:.2}, {:.2}, {:.2}) m",
                asm.node_name(*base),
                to.x,
                to.y,
                to.z
            );
        }
    }

    let _ = writeln!(out, "\ntask-constraint planes T (eq. 3.6), in the frame of `{}`:", owner.name);
    let width = task.planes.iter().map(|p| p.name.len()).max().unwrap_or(0);
    for p in &task.planes {
        let _ = writeln!(out, "  {:<width$}  {:<16}  {}", p.name, show(&p.normal), p.role.describe());
    }
    let weights = TaskWeights::default();
    let t = threshold(task.planes.len(), weights);
    let _ = writeln!(
        out,
        "a grasp must score P(C=1|u,t) above {t:.2} (with {} task plane{}, one that blocks a plane scores at most that)",
        task.planes.len(),
        if task.planes.len() == 1 { "" } else { "s" }
    );

    let _ = writeln!(
        out,
        "\ngrasps ranked by P(C=1|u,t) = {:.1} P1 + {:.1} P2 (eq. 3.7; P1 closing eq. 3.9, P2 approach eq. 3.10):",
        weights.closing(),
        weights.approach()
    );
    let _ = writeln!(
        out,
        "  {:>4}  {:>5}  {:>6}  {:>6}  {:>6}  {:<16}  {:<16}  {:>8}",
        "rank", "grasp", "P", "P1", "P2", "approach", "closing", "width"
    );
    for (rank, r) in selection.ranked.iter().enumerate() {
        let Some(g) = ty.and_then(|ty| ty.grasps.get(r.index)) else { continue };
        let note = if r.passes { "" } else { "  below threshold" };
        let _ = writeln!(
            out,
            "  {:>4}  {:>5}  {:>6.3}  {:>6.3}  {:>6.3}  {:<16}  {:<16}  {:>5.1} cm{note}",
            rank + 1,
            r.index + 1,
            r.score.p,
            r.score.closing,
            r.score.approach,
            show(&g.approach),
            show(&g.closing),
            g.width_m * 100.0
        );
    }

    let place_word = match task.placing {
        Placing::Reconfigure { .. } => "place",
        Placing::Insert { .. } => "insert",
    };
    let camera_name = cx.camera.map(|c| cx.robot.cameras[c.index].name.as_str());
    let view = match camera_name {
        Some(name) => format!("part in view of camera `{name}`, "),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "\nvalid configurations at the pick and the {place_word} pose, in ranked order (eq. 3.1: {view}manipulability >= {}, no collision):",
        cx.options.min_manipulability
    );
    if selection.evaluated.is_empty() {
        let _ = writeln!(out, "  none: no grasp is above the threshold");
    }
    for c in &selection.evaluated {
        let line = match &c.verdict {
            Verdict::Feasible { flipped, pick, place } => format!(
                "ok{}: pick from base {}, {place_word} from base {}",
                if *flipped { " (tool turned half round about the approach)" } else { "" },
                base(pick),
                base(place)
            ),
            Verdict::TooWide { width_m, max_m } => {
                format!("too wide: needs {:.1} cm, the gripper opens {:.1} cm", width_m * 100.0, max_m * 100.0)
            }
            Verdict::Infeasible(why) => why.to_string(),
        };
        let _ = writeln!(out, "  grasp {}: {line}", c.ranked.index + 1);
    }

    match &selection.chosen {
        Some((index, flipped, plan)) => {
            let _ = writeln!(
                out,
                "\nchosen: grasp {}{}, the first in ranked order with valid configurations at both poses",
                index + 1,
                if *flipped { " (tool turned half round)" } else { "" }
            );
            let _ = writeln!(out, "platform locations (Alg. 2, eq. 3.1):");
            for (label, q, point) in [
                ("pick", &plan.pick, Pt3::from(task.world_from_picked.translation.vector)),
                (place_word, &plan.place, Pt3::from(task.world_from_placed.translation.vector)),
            ] {
                let pixel = match (cx.camera, camera_name) {
                    (Some(cam), Some(name)) => match pixel(cx.robot, cam, q, &point) {
                        Some((u, v)) => format!(", part at pixel ({u:.0}, {v:.0}) of `{name}`"),
                        None => format!(", part not in view of `{name}`"),
                    },
                    _ => String::new(),
                };
                let _ = writeln!(
                    out,
                    "  {label:<6} base {}, manipulability {:.3}{pixel}",
                    base(q),
                    arm_manipulability(cx.robot, q)
                );
            }
            let _ = writeln!(
                out,
                "  cost |h(c1) - h(c2)| = {:.3} (from {} valid samples)",
                base_distance(&plan.pick, &plan.place),
                plan.valid_samples
            );
        }
        None => {
            let _ = writeln!(out, "\nno grasp has valid configurations at both poses: this step cannot run");
        }
    }
    out
}

/// A base pose as people read it.
fn base(q: &[f64]) -> String {
    format!("(x {:.2} m, y {:.2} m, θ {:.0}°)", q[0], q[1], q[2].to_degrees())
}

/// A direction rounded to two decimals.
fn show(d: &Dir3) -> String {
    let c = |v: f64| {
        let r = (v * 100.0).round() / 100.0;
        if r == 0.0 { "0".to_string() } else { format!("{r}") }
    };
    format!("[{}, {}, {}]", c(d.x), c(d.y), c(d.z))
}

fn pixel(robot: &Robot, camera: &BaseCamera, q: &[f64], point: &Pt3) -> Option<(f64, f64)> {
    let frames = robot.chain.frames(q);
    let world_from_camera = robot.chain.attached_pose(&frames, &camera.attachment);
    let local = world_from_camera.inverse_transform_point(point);
    let cam = &robot.cameras[camera.index];
    cam.sees(&local).then(|| cam.project(&local)).flatten()
}
