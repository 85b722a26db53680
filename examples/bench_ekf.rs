//! Update speed of the EKF circle tracker (thesis section 5.5.1, eq. 5.12-5.14): microseconds
//! per filter step, the ego-motion prediction and the tangent-point update together.
//!
//! A hand camera approaches a 3 cm cylinder from 1 m to 0.15 m in 200 steps, swaying sideways
//! and turning; the odometry it reports is the true motion with seeded noise, and each
//! measurement is eq. 5.14 at the true circle plus seeded noise of the time-of-flight model
//! (range sigma `a + b d^2`). The prior is the head camera's rough guess. The whole sequence is
//! run again and again from the prior; the figure is the median over batches of the time per
//! step. `--export DIR` also writes the sequence and our estimate after every update to
//! `DIR/ekf.json` (the format of `benches/ekf/README.md`), so that `benches/ekf/run.sh` runs
//! filterpy's ExtendedKalmanFilter on the very same numbers and prints
//! `ekf: ours <us/update> | peer <us/update> | ratio <peer/ours>`.
//!
//! Run: `cargo run --release --example bench_ekf [-- --export DIR]`; the last line is
//! `ours: <median us/update>`.

mod peer;

use nalgebra::{Isometry2, Matrix3, Matrix4, Point2, Vector2, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use skillasm::perception::tracker::{expected_tangents, transition};
use skillasm::perception::{Circle, CircleTracker, ProcessNoise, TangentPoints, TofNoise, TrackerError};
use std::hint::black_box;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const STEPS: usize = 200;
const SEED: u64 = 5512;
/// Timed batches, and whole sequences run per batch.
const BATCHES: usize = 31;
const SEQUENCES_PER_BATCH: usize = 50;

const PROCESS: ProcessNoise =
    ProcessNoise { position_sigma_m: 0.0005, position_sigma_per_m: 0.02, radius_sigma_m: 0.0002 };
const TOF: TofNoise = TofNoise { range_sigma_m: 0.002, range_sigma_per_m2: 0.01, bearing_sigma_rad: 0.003 };

/// One step of the sequence, as the filter sees it.
struct Step {
    previous_from_current: Isometry2<f64>,
    z: TangentPoints,
}

fn main() -> ExitCode {
    let export = match peer::export_dir("bench_ekf") {
        Ok(dir) => dir,
        Err(usage) => {
            eprintln!("{usage}");
            return ExitCode::from(1);
        }
    };
    let truth = Circle { x_m: 1.0, y_m: 0.05, r_m: 0.03 };
    let steps = match sequence(&truth) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot make the measurements: {e}");
            return ExitCode::from(1);
        }
    };
    // The head camera's guess, in the first hand frame (the world's): 4 cm and 1.5 cm off.
    let prior = Circle { x_m: 0.97, y_m: 0.08, r_m: 0.045 };
    let prior_covariance = Matrix3::from_diagonal(&Vector3::new(0.03f64.powi(2), 0.03f64.powi(2), 0.015f64.powi(2)));
    let run = || -> Result<CircleTracker, TrackerError> {
        let mut tracker = CircleTracker::new(&prior, &prior_covariance, PROCESS, TOF)?;
        for step in &steps {
            tracker.predict(&step.previous_from_current)?;
            tracker.update(&step.z)?;
        }
        Ok(tracker)
    };
    let last = match run() {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: the filter failed: {e}");
            return ExitCode::from(1);
        }
    };
    for _ in 0..SEQUENCES_PER_BATCH {
        let _ = black_box(run());
    }
    let mut per_step_us = Vec::with_capacity(BATCHES);
    for _ in 0..BATCHES {
        let began = Instant::now();
        for _ in 0..SEQUENCES_PER_BATCH {
            let _ = black_box(run());
        }
        per_step_us.push(began.elapsed().as_secs_f64() * 1e6 / (SEQUENCES_PER_BATCH * STEPS) as f64);
    }
    per_step_us.sort_by(f64::total_cmp);
    let median = per_step_us[BATCHES / 2];
    let end = last.circle();
    let centre = end_frame_centre(&truth, &steps);
    println!(
        "{STEPS} steps from 1 m to 0.15 m; final estimate ({:.4}, {:.4}, r {:.4}) m, truth ({:.4}, {:.4}, r {:.4}) m, \
         sigma ({:.4}, {:.4}, {:.4}) m",
        end.x_m,
        end.y_m,
        end.r_m,
        centre.x,
        centre.y,
        truth.r_m,
        last.covariance()[(0, 0)].sqrt(),
        last.covariance()[(1, 1)].sqrt(),
        last.covariance()[(2, 2)].sqrt()
    );
    println!(
        "per step (predict + update): median {median:.3} us, min {:.3} us, max {:.3} us over {BATCHES} batches of {} steps",
        per_step_us[0],
        per_step_us[BATCHES - 1],
        SEQUENCES_PER_BATCH * STEPS
    );
    if let Some(dir) = export {
        if let Err(e) = write_sequence(&dir, &prior, &prior_covariance, &steps) {
            eprintln!("error: cannot export the sequence to {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        println!("sequence written to {}", dir.join("ekf.json").display());
    }
    println!("ours: {median:.4}");
    ExitCode::SUCCESS
}

/// The true sensor path in the world (first frame = world): from (0, 0) to (0.85, ...), swaying.
fn world_from_sensor(k: usize) -> Isometry2<f64> {
    let s = k as f64 / (STEPS - 1) as f64;
    Isometry2::new(Vector2::new(0.85 * s, 0.04 * (5.0 * s).sin()), 0.1 * (3.0 * s).sin())
}

/// The odometry (true motion with noise) and the noisy tangent points of every step.
fn sequence(truth: &Circle) -> Result<Vec<Step>, TrackerError> {
    let mut rng = StdRng::seed_from_u64(SEED);
    let unit = Normal::new(0.0, 1.0).expect("a unit normal");
    let mut out = Vec::with_capacity(STEPS);
    for k in 0..STEPS {
        let moved =
            if k == 0 { Isometry2::identity() } else { world_from_sensor(k - 1).inverse() * world_from_sensor(k) };
        let slip = 0.02 * moved.translation.vector.norm();
        let previous_from_current = Isometry2::new(
            moved.translation.vector + Vector2::new(slip * unit.sample(&mut rng), slip * unit.sample(&mut rng)),
            moved.rotation.angle() + 0.001 * unit.sample(&mut rng),
        );
        let c = world_from_sensor(k).inverse() * Point2::new(truth.x_m, truth.y_m);
        let exact = TangentPoints::from_vector(&expected_tangents(&Vector3::new(c.x, c.y, truth.r_m))?);
        let range_sigma = TOF.range_sigma_m(exact.d1_m);
        let z = TangentPoints {
            d1_m: exact.d1_m + range_sigma * unit.sample(&mut rng),
            theta1_rad: exact.theta1_rad + TOF.bearing_sigma_rad * unit.sample(&mut rng),
            d2_m: exact.d2_m + range_sigma * unit.sample(&mut rng),
            theta2_rad: exact.theta2_rad + TOF.bearing_sigma_rad * unit.sample(&mut rng),
        };
        out.push(Step { previous_from_current, z });
    }
    Ok(out)
}

fn end_frame_centre(truth: &Circle, steps: &[Step]) -> Point2<f64> {
    world_from_sensor(steps.len() - 1).inverse() * Point2::new(truth.x_m, truth.y_m)
}

fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|r| (0..C).map(|c| m[(r, c)]).collect()).collect()
}

/// The exchange format of benches/ekf/README.md: per step the F, u, Q of the prediction, the
/// z and R of the update, and our x and P after it.
fn write_sequence(dir: &Path, prior: &Circle, prior_covariance: &Matrix3<f64>, steps: &[Step]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let invalid = |e: TrackerError| std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string());
    let mut tracker = CircleTracker::new(prior, prior_covariance, PROCESS, TOF).map_err(invalid)?;
    let mut out = Vec::with_capacity(steps.len());
    for step in steps {
        let (f, u) = transition(&step.previous_from_current);
        let q = PROCESS.covariance(step.previous_from_current.translation.vector.norm());
        let r: Matrix4<f64> = TOF.covariance(&step.z);
        tracker.predict(&step.previous_from_current).map_err(invalid)?;
        tracker.update_with_noise(&step.z, &r).map_err(invalid)?;
        let z = step.z.to_vector();
        out.push(serde_json::json!({
            "F": rows(&f), "u": [u.x, u.y, u.z], "Q": rows(&q),
            "z": [z[0], z[1], z[2], z[3]], "R": rows(&r),
            "x": [tracker.state().x, tracker.state().y, tracker.state().z], "P": rows(tracker.covariance()),
        }));
    }
    let doc = serde_json::json!({
        "state": ["x_c", "y_c", "r_c"],
        "measurement": ["d1", "theta1", "d2", "theta2"],
        "prior": { "x": [prior.x_m, prior.y_m, prior.r_m], "P": rows(prior_covariance) },
        "steps": out,
    });
    let mut file = std::fs::File::create(dir.join("ekf.json"))?;
    writeln!(file, "{doc}")
}
