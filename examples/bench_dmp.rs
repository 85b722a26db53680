//! DMP step speed (thesis section 5.4.1, eq. 5.1-5.6), and the data for a comparison with
//! movement-primitives' `DMP` (`benches/dmp/run.sh`, see `benches/dmp/README.md`).
//!
//! The reference is the approach of the grasp motion (`approach_reference`): a natural cubic
//! spline from the current TCP position through the pre-grasp to the pre-touch position,
//! traversed in 2 s with minimum-jerk timing, sampled at 1 ms. Its three position channels are
//! learned as one `CoupledDmp` (20 basis functions per channel crossing at 0.8 as the peer's
//! do, k = 156.25, d = 25) and rolled out for 3 s at 1 ms; 0.8 s in, the goal moves by
//! (5, -4, 3) cm.
//!
//! Three rollouts are written: `semi_implicit_unscaled` is movement-primitives' formulation
//! (unscaled forcing term, its Euler step), which the peer must match to rounding error;
//! `explicit_unscaled` integrates the same system with eq. 5.5-5.6; `explicit_goal_offset` is the
//! thesis's own DMP (eq. 5.1 with `(g - x0) f(s)`), which parts from the peer once the goal moves.
//!
//! Timing: microseconds per step of the 3-D position DMP (all three channels and the phase),
//! the median over 50 rollouts of 3000 steps after a warm-up rollout.
//!
//! Run: `cargo run --release --example bench_dmp [-- --export DIR]`; the last line is
//! `ours: <median us/step>`.

mod peer;

use skillasm::control::dmp::{
    CartesianDmp, CoupledDmp, DmpConfig, EulerScheme, ForcingScale, STEP_S, approach_reference,
};
use skillasm::geom::{Iso3, Real, Vec3};
use std::hint::black_box;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const DURATION_S: Real = 2.0;
const STEPS: usize = 3000;
const GOAL_CHANGE_STEP: usize = 800;
const ROLLOUTS: usize = 50;
const PEER_OVERLAP: Real = 0.8;

fn main() -> ExitCode {
    let export = match peer::export_dir("bench_dmp") {
        Ok(dir) => dir,
        Err(usage) => {
            eprintln!("{usage}");
            return ExitCode::from(1);
        }
    };
    let world_from_tcp = Iso3::new(Vec3::new(0.30, -0.20, 0.60), Vec3::new(0.0, 0.2, 0.1));
    let world_from_pre_grasp = Iso3::new(Vec3::new(0.55, 0.05, 0.35), Vec3::new(0.9, 0.5, -0.2));
    let world_from_pre_touch = Iso3::new(Vec3::new(0.62, 0.08, 0.28), Vec3::new(1.0, 0.6, -0.3));
    let reference =
        match approach_reference(&world_from_tcp, &world_from_pre_grasp, &world_from_pre_touch, DURATION_S, STEP_S) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
    let channels: Vec<Vec<Real>> =
        (0..3).map(|a| reference.iter().map(|p| p.translation.vector[a]).collect()).collect();
    let moved_goal: Vec<Real> =
        (world_from_pre_touch.translation.vector + Vec3::new(0.05, -0.04, 0.03)).iter().copied().collect();

    // movement-primitives' basis crosses neighbours at 0.8 (fixed in its DMP class); ours at 0.5
    // by default. Everything else is our default: 20 basis functions, k = 156.25, d = 25,
    // alpha = ln 100, which are also the peer's defaults or settable there.
    let thesis = DmpConfig { overlap: PEER_OVERLAP, ..DmpConfig::default() };
    let explicit_unscaled = DmpConfig { forcing_scale: ForcingScale::Unscaled, ..thesis };
    let peer_like = DmpConfig { scheme: EulerScheme::SemiImplicit, ..explicit_unscaled };
    let learned = |config: &DmpConfig| CoupledDmp::learn(&channels, STEP_S, config);
    let (peer_dmp, explicit_dmp, thesis_dmp) =
        match (learned(&peer_like), learned(&explicit_unscaled), learned(&thesis)) {
            (Ok(a), Ok(b), Ok(c)) => (a, b, c),
            (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
    let record = |mut dmp: CoupledDmp| -> Vec<Vec<Real>> {
        let mut out = vec![dmp.positions()];
        for step in 0..STEPS {
            if step == GOAL_CHANGE_STEP {
                let _ = dmp.set_goals(&moved_goal);
            }
            let _ = dmp.step(STEP_S);
            out.push(dmp.positions());
        }
        out
    };
    let rollouts = [
        ("semi_implicit_unscaled", record(peer_dmp.clone())),
        ("explicit_unscaled", record(explicit_dmp)),
        ("explicit_goal_offset", record(thesis_dmp)),
    ];
    for (name, rollout) in &rollouts {
        let end = &rollout[STEPS];
        let miss = end.iter().zip(&moved_goal).map(|(x, g)| (x - g).powi(2)).sum::<Real>().sqrt();
        println!("{name}: {:.3e} m from the moved goal after {:.1} s", miss, STEPS as Real * STEP_S);
    }

    // The timed loop: the same steps as the peer's (3 channels, goal change), nothing recorded.
    let run = |mut dmp: CoupledDmp| {
        for step in 0..STEPS {
            if step == GOAL_CHANGE_STEP {
                let _ = dmp.set_goals(&moved_goal);
            }
            let _ = dmp.step(STEP_S);
        }
        dmp.positions()
    };
    let _ = black_box(run(black_box(peer_dmp.clone())));
    let mut per_step_us: Vec<Real> = (0..ROLLOUTS)
        .map(|_| {
            let dmp = black_box(peer_dmp.clone());
            let began = Instant::now();
            let _ = black_box(run(dmp));
            began.elapsed().as_secs_f64() * 1e6 / STEPS as Real
        })
        .collect();
    per_step_us.sort_by(Real::total_cmp);
    let median = per_step_us[ROLLOUTS / 2];

    // For information: the full TCP pose DMP (3 positions and the quaternion on one phase).
    let cartesian_us = match CartesianDmp::learn(&reference, STEP_S, &thesis) {
        Ok(dmp) => {
            let mut times: Vec<Real> = (0..ROLLOUTS)
                .map(|_| {
                    let mut dmp = black_box(dmp.clone());
                    let began = Instant::now();
                    for _ in 0..STEPS {
                        let _ = dmp.step(STEP_S);
                    }
                    let _ = black_box(dmp.pose());
                    began.elapsed().as_secs_f64() * 1e6 / STEPS as Real
                })
                .collect();
            times.sort_by(Real::total_cmp);
            times[ROLLOUTS / 2]
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    println!(
        "3-D position DMP, {} basis functions per channel: median {median:.4} us/step (min {:.4}); \
         pose DMP with the quaternion: {cartesian_us:.4} us/step",
        peer_like.basis_count, per_step_us[0]
    );
    if let Some(dir) = export {
        if let Err(e) = write_export(&dir, &channels, &peer_dmp, &moved_goal, &rollouts) {
            eprintln!("error: cannot export to {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        println!("reference, gains and rollouts written to {}", dir.join("dmp.json").display());
    }
    println!("ours: {median:.4}");
    ExitCode::SUCCESS
}

/// The exchange format of benches/dmp/README.md.
fn write_export(
    dir: &Path,
    channels: &[Vec<Real>],
    dmp: &CoupledDmp,
    moved_goal: &[Real],
    rollouts: &[(&str, Vec<Vec<Real>>)],
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let config = dmp.config();
    let samples = channels[0].len();
    let reference: Vec<[Real; 3]> = (0..samples).map(|i| [channels[0][i], channels[1][i], channels[2][i]]).collect();
    let weights: Vec<&[Real]> = (0..dmp.channels()).filter_map(|c| dmp.weights(c)).collect();
    let mut runs = serde_json::Map::new();
    for (name, rollout) in rollouts {
        runs.insert(name.to_string(), serde_json::json!(rollout));
    }
    let doc = serde_json::json!({
        "dt_s": STEP_S,
        "tau_s": dmp.phase().tau_s(),
        "reference": reference,
        "stiffness": config.stiffness,
        "damping": config.damping,
        "alpha": config.alpha,
        "basis_count": config.basis_count,
        "overlap": config.overlap,
        "centres": dmp.basis().centres(),
        "widths": dmp.basis().widths(),
        "weights_unscaled": weights,
        "goal_change": { "step": GOAL_CHANGE_STEP, "goal": moved_goal },
        "steps": STEPS,
        "rollouts": runs,
    });
    let mut file = std::fs::File::create(dir.join("dmp.json"))?;
    writeln!(file, "{doc}")
}
