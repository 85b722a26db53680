//! Thesis fig. 5.11: the optimal pre-touch configuration of a parallel gripper for a circle
//! known through a synthetic posterior, and its marginal success probability (eq. 5.15; the
//! thesis reports 44.9% "with conservative parameters").
//!
//! The posterior is the thesis's, read as the doc of `skillasm::synthesis::circle` explains:
//! mean radius 1 cm at the origin, standard deviations of 1 cm on x, y and r, and an
//! x-y correlation of 0.8 (Σ = 10⁻⁴ [[1, 0.8, 0], [0.8, 1, 0], [0, 0, 1]]). `--literal`
//! takes the printed matrix [[0.01, 0.008, 0], [0.008, 0.01, 0], [0, 0, 0.01]] as Σ instead
//! (standard deviations of 10 cm), for comparison. The gripper opens 10 cm with fingertips
//! of 5 mm radius unless `--max-opening` and `--fingertip-radius` say otherwise; the criteria
//! are the library's defaults.
//!
//! Run: `cargo run --release --example fig_5_11 -- [--literal] [--max-opening M]
//! [--fingertip-radius M] [--nodes N] [--svg FILE]`; `--nodes` sets the grid of eq. 5.15
//! (default 20 per axis). The search runs on that grid; the optimum is scored again on one
//! four times finer, since the search's own value is biased up. This model gives P(S) = 0.48
//! (0.41 counting the mass at r <= 0 as failure), closing along the 45-degree major axis of
//! the position's covariance, centred on the mean and opened to the full 10 cm.

use nalgebra::Matrix3;
use skillasm::grasp::criteria::SuccessModel;
use skillasm::synthesis::circle::{
    CircleModel, CirclePosterior, CircleSynthesis, FingerPair, IntegrationGrid, ParallelGripper2d, SynthesisOptions,
    marginal_success, synthesize,
};
use std::fmt::Write as _;

/// What the command line asks for.
struct Args {
    literal: bool,
    gripper: ParallelGripper2d,
    nodes_per_axis: usize,
    svg: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut parsed = Args {
        literal: false,
        gripper: ParallelGripper2d { max_opening_m: 0.1, fingertip_radius_m: 0.005 },
        nodes_per_axis: 20,
        svg: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |what: &str| args.next().ok_or(format!("error: `{arg}` needs {what}"));
        match arg.as_str() {
            "--literal" => parsed.literal = true,
            "--max-opening" => parsed.gripper.max_opening_m = number(&value("a length in metres")?)?,
            "--fingertip-radius" => parsed.gripper.fingertip_radius_m = number(&value("a length in metres")?)?,
            "--nodes" => {
                let count = value("a count")?;
                parsed.nodes_per_axis = count.parse().map_err(|_| format!("error: `{count}` is not a count"))?;
            }
            "--svg" => parsed.svg = Some(value("a file name")?),
            other => {
                return Err(format!(
                    "error: unknown argument `{other}`\n  = help: use `--literal`, `--max-opening M`, \
                     `--fingertip-radius M`, `--nodes N` or `--svg FILE`"
                ));
            }
        }
    }
    Ok(parsed)
}

fn number(text: &str) -> Result<f64, String> {
    text.parse().map_err(|_| format!("error: `{text}` is not a number"))
}

fn main() {
    let Args { literal, gripper, nodes_per_axis, svg } = match parse_args() {
        Ok(args) => args,
        Err(message) => return eprintln!("{message}"),
    };
    let options = SynthesisOptions { nodes_per_axis, ..SynthesisOptions::default() };
    let posterior = if literal {
        CirclePosterior::new([0.0, 0.0, 0.01], Matrix3::new(0.01, 0.008, 0.0, 0.008, 0.01, 0.0, 0.0, 0.0, 0.01))
    } else {
        CirclePosterior::from_deviations([0.0, 0.0, 0.01], [0.01; 3], 0.8)
    };
    let posterior = match posterior {
        Ok(p) => p,
        Err(e) => return eprintln!("error: {e}"),
    };
    let model = CircleModel { gripper, criteria: SuccessModel::default(), tipping: None };
    let found = match synthesize(&model, &posterior, &options) {
        Ok(found) => found,
        Err(e) => return eprintln!("error: {e}"),
    };
    report(&model, &posterior, &found);
    // The optimizer exploits the coarse grid's quadrature error (it can tuck a finger just
    // between nodes); the value at the optimum on a fine grid is the honest one.
    let fine = IntegrationGrid::new(&posterior, 4 * options.nodes_per_axis).and_then(|grid| {
        let p = marginal_success(&model, &grid, &found.best)?;
        Ok((grid, p))
    });
    let p = match fine {
        Ok((grid, p)) => {
            println!(
                "at the optimum on a {}-node grid: P(S) = {p:.4} (counting r <= 0 as failure: {:.4})",
                4 * options.nodes_per_axis,
                p * grid.physical_fraction()
            );
            p
        }
        Err(e) => return eprintln!("error: {e}"),
    };
    if let Some(path) = svg {
        match std::fs::write(&path, picture(&model, &posterior, &found.best, p)) {
            Ok(()) => println!("wrote {path}"),
            Err(e) => eprintln!("error: cannot write `{path}`: {e}"),
        }
    }
}

fn report(model: &CircleModel, posterior: &CirclePosterior, found: &CircleSynthesis) {
    let s = posterior.std_m();
    let sigma = posterior.covariance();
    println!(
        "posterior: mean (x, y, r) = ({:.3}, {:.3}, {:.3}) m, std ({:.4}, {:.4}, {:.4}) m, correlation xy {:.2}",
        posterior.mean().center.x,
        posterior.mean().center.y,
        posterior.mean().radius_m,
        s[0],
        s[1],
        s[2],
        sigma[(0, 1)] / (s[0] * s[1])
    );
    println!(
        "eq. 5.15 grid: {} nodes kept, box mass {:.4}, of it on circles (r > 0) {:.4}",
        found.grid.len(),
        found.grid.box_mass,
        found.grid.physical_fraction()
    );
    println!("starts (P(S) before -> after Nelder-Mead):");
    for start in &found.starts {
        println!(
            "  closing {:>6.1} deg, opening {:.4} m: {:.4} -> {:.4} ({} evaluations)",
            start.initial.closing_rad().to_degrees(),
            start.initial.opening_m(&model.gripper),
            start.initial_probability,
            start.probability,
            start.evaluations
        );
    }
    let best = &found.best;
    let mid = best.midpoint();
    println!(
        "optimum: left ({:+.4}, {:+.4}) m, right ({:+.4}, {:+.4}) m",
        best.left.x, best.left.y, best.right.x, best.right.y
    );
    println!(
        "  between the fingers ({:+.4}, {:+.4}) m, closing along {:.1} deg, opening {:.4} m",
        mid.x,
        mid.y,
        best.closing_rad().to_degrees(),
        best.opening_m(&model.gripper)
    );
    println!(
        "P(S) = {:.4} (counting r <= 0 as failure: {:.4}); thesis fig. 5.11: 0.449",
        found.probability,
        found.probability * found.grid.physical_fraction()
    );
}

/// The posterior's 1σ, 2σ and 3σ position ellipses, the mean circle, and the fingers `best`
/// labelled with their P(S).
fn picture(model: &CircleModel, posterior: &CirclePosterior, best: &FingerPair, probability: f64) -> String {
    let sigma = posterior.covariance();
    let (a, b, c) = (sigma[(0, 0)], sigma[(0, 1)], sigma[(1, 1)]);
    let half_trace = 0.5 * (a + c);
    let root = (0.25 * (a - c).powi(2) + b * b).sqrt();
    let (major, minor) = ((half_trace + root).sqrt(), (half_trace - root).max(0.0).sqrt());
    let angle_deg = (0.5 * (2.0 * b).atan2(a - c)).to_degrees();
    let mean = posterior.mean();
    let extent = (3.0 * major + mean.radius_m.max(0.0)).max(0.6 * best.span_m()) * 1.2;
    // One SVG unit per 0.1 mm, y up.
    let scale = 10_000.0;
    let size = 2.0 * extent * scale;
    let (cx, cy) = (mean.center.x * scale, -mean.center.y * scale);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{:.0} {:.0} {size:.0} {size:.0}" width="600" height="600">"#,
        cx - 0.5 * size,
        cy - 0.5 * size
    );
    for k in 1..=3 {
        let _ = writeln!(
            out,
            r##"<ellipse cx="{cx:.1}" cy="{cy:.1}" rx="{:.1}" ry="{:.1}" transform="rotate({:.2} {cx:.1} {cy:.1})" fill="none" stroke="#4a7ab0" stroke-width="{:.1}"/>"##,
            k as f64 * major * scale,
            k as f64 * minor * scale,
            -angle_deg,
            size / 400.0
        );
    }
    let _ = writeln!(
        out,
        r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{:.1}" fill="#d8d8d8" stroke="#555" stroke-width="{:.1}"/>"##,
        mean.radius_m.max(0.0) * scale,
        size / 400.0
    );
    let _ = writeln!(
        out,
        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#999" stroke-dasharray="{:.1}" stroke-width="{:.1}"/>"##,
        best.left.x * scale,
        -best.left.y * scale,
        best.right.x * scale,
        -best.right.y * scale,
        size / 100.0,
        size / 400.0
    );
    for tip in [best.left, best.right] {
        let _ = writeln!(
            out,
            r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="#c0392b"/>"##,
            tip.x * scale,
            -tip.y * scale,
            model.gripper.fingertip_radius_m.max(0.0005) * scale
        );
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="{:.0}" font-family="sans-serif">P(S) = {:.3}</text>"#,
        cx - 0.48 * size,
        cy - 0.44 * size,
        size / 25.0,
        probability
    );
    out.push_str("</svg>\n");
    out
}
