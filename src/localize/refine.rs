//! The fine alignment: Gauss-Newton point-to-line ICP (Censi 2008, "An ICP variant using a
//! point-to-line metric", PLICP) against the map's exact segments, and the degeneracy test
//! on its information matrix.
//!
//! Each beam endpoint p = R(theta) q + t is paired with its nearest segment (exact, from the
//! field's candidate lists); its residual is the signed distance to the segment's line, or
//! the distance to the nearer endpoint when p projects outside the segment. With n the
//! residual's gradient in p, the Jacobian row is [n_x, n_y, n . (R'(theta) q) / L], theta
//! scaled by the characteristic length L so that the three columns compare; the step solves
//! J^T J dz = -J^T r on the observed eigen-directions of J^T J only (a pseudo-inverse).

use nalgebra::{Matrix3, SymmetricEigen};

use super::map::{FloorMap, closest};
use super::{CHARACTERISTIC_LENGTH_M, Pose};
use crate::geom::{Vec3, wrap_angle};

/// Iteration stops when a step (theta scaled) is shorter than this, metres.
const STEP_TOLERANCE_M: f64 = 1e-6;
/// A step (theta scaled) is cut to this length, metres: a trust bound for the first
/// iterations, when pairs may still be wrong.
const MAX_STEP_M: f64 = 0.2;

/// A beam's endpoint in the base frame, and its scan's range noise.
#[derive(Clone, Copy, Debug)]
pub(super) struct Beam {
    pub q: [f64; 2],
    pub noise_m: f64,
}

/// What the refinement is told by the options.
pub(super) struct Settings {
    /// The gate the first iteration pairs with; it halves every iteration down to `gate_m`.
    pub gate_start_m: f64,
    pub gate_m: f64,
    pub iterations: usize,
    pub degenerate_relative: f64,
    pub degenerate_absolute: f64,
}

/// The refined pose, with what the estimate reports about it.
pub(super) struct Fit {
    pub pose: Pose,
    pub covariance: Matrix3<f64>,
    pub matched: usize,
    pub rms_m: f64,
    /// Unit directions in (x, y, L theta) the scans do not observe; the pose is the prior's
    /// along them.
    pub unobserved: Vec<Vec3>,
}

/// The normal equations of the paired beams at one pose, theta scaled.
struct Normal {
    h: Matrix3<f64>,
    /// -J^T r.
    g: Vec3,
    sum_r2: f64,
    sum_noise2: f64,
    matched: usize,
}

/// Refines `start`, then restores along every unobserved direction the component of `prior`
/// (undoing whatever the search moved there) and refines again across them.
pub(super) fn fit(map: &FloorMap, beams: &[Beam], start: Pose, prior: Pose, settings: &Settings) -> Fit {
    let free = Matrix3::identity();
    let pose = iterate(map, beams, start, &free, settings.gate_start_m, settings);
    let unobserved = Directions::of(&linearize(map, beams, pose, settings.gate_m).h, settings).unobserved();
    let across = free - unobserved.iter().map(|u| u * u.transpose()).sum::<Matrix3<f64>>();
    let pose = if unobserved.is_empty() {
        pose
    } else {
        let moved =
            Vec3::new(pose[0] - prior[0], pose[1] - prior[1], CHARACTERISTIC_LENGTH_M * wrap_angle(pose[2] - prior[2]));
        let back = apply(pose, -(free - across) * moved);
        iterate(map, beams, back, &across, settings.gate_m, settings)
    };
    let normal = linearize(map, beams, pose, settings.gate_m);
    let directions = Directions::of(&(across * normal.h * across), settings);
    let n = normal.matched.max(1);
    let dof = directions.observed.iter().filter(|&&o| o).count();
    let variance = (normal.sum_r2 / n.saturating_sub(dof).max(1) as f64).max(normal.sum_noise2 / n as f64);
    let unscale = Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, 1.0 / CHARACTERISTIC_LENGTH_M));
    Fit {
        pose,
        covariance: unscale * (directions.inverse() * variance) * unscale,
        matched: normal.matched,
        rms_m: (normal.sum_r2 / n as f64).sqrt(),
        unobserved,
    }
}

/// Gauss-Newton from `pose`, every step projected by `projector`, until a step is below
/// tolerance at the final gate or the iterations run out.
fn iterate(
    map: &FloorMap,
    beams: &[Beam],
    mut pose: Pose,
    projector: &Matrix3<f64>,
    gate_start_m: f64,
    settings: &Settings,
) -> Pose {
    let mut gate_m = gate_start_m.max(settings.gate_m);
    for _ in 0..settings.iterations {
        let normal = linearize(map, beams, pose, gate_m);
        if normal.matched < 3 {
            break;
        }
        let directions = Directions::of(&(projector * normal.h * projector), settings);
        let mut step = projector * directions.solve(&(projector * normal.g));
        let length = step.norm();
        if length > MAX_STEP_M {
            step *= MAX_STEP_M / length;
        }
        pose = apply(pose, step);
        if length < STEP_TOLERANCE_M && gate_m <= settings.gate_m {
            break;
        }
        gate_m = (gate_m / 2.0).max(settings.gate_m);
    }
    pose
}

/// `pose` moved by `step` (x, y, L theta).
fn apply(pose: Pose, step: Vec3) -> Pose {
    [pose[0] + step[0], pose[1] + step[1], wrap_angle(pose[2] + step[2] / CHARACTERISTIC_LENGTH_M)]
}

/// Pairs every beam at `pose` with its nearest segment and sums the normal equations of the
/// pairs within `gate_m`.
fn linearize(map: &FloorMap, beams: &[Beam], pose: Pose, gate_m: f64) -> Normal {
    let mut normal = Normal { h: Matrix3::zeros(), g: Vec3::zeros(), sum_r2: 0.0, sum_noise2: 0.0, matched: 0 };
    let (sin, cos) = pose[2].sin_cos();
    for beam in beams {
        let [qx, qy] = beam.q;
        let rq = [cos * qx - sin * qy, sin * qx + cos * qy];
        let p = [pose[0] + rq[0], pose[1] + rq[1]];
        let Some((index, distance)) = map.nearest(p) else { continue };
        if distance > gate_m {
            continue;
        }
        let (r, n) = residual(p, &map.segments()[index]);
        // dp/dtheta = R'(theta) q, the rotated endpoint turned a quarter.
        let j = Vec3::new(n[0], n[1], (n[1] * rq[0] - n[0] * rq[1]) / CHARACTERISTIC_LENGTH_M);
        normal.h += j * j.transpose();
        normal.g -= j * r;
        normal.sum_r2 += r * r;
        normal.sum_noise2 += beam.noise_m * beam.noise_m;
        normal.matched += 1;
    }
    normal
}

/// The residual of `p` against `segment` and its gradient in p: the signed distance to the
/// line when p projects inside the segment, else the distance to the nearer endpoint.
fn residual(p: [f64; 2], segment: &[[f64; 2]; 2]) -> (f64, [f64; 2]) {
    let [a, b] = *segment;
    let (t, _) = closest(p, segment);
    if t > 0.0 && t < 1.0 {
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let length = ex.hypot(ey);
        let n = [-ey / length, ex / length];
        (n[0] * (p[0] - a[0]) + n[1] * (p[1] - a[1]), n)
    } else {
        let c = if t <= 0.0 { a } else { b };
        let (vx, vy) = (p[0] - c[0], p[1] - c[1]);
        let r = vx.hypot(vy);
        if r > 0.0 { (r, [vx / r, vy / r]) } else { (0.0, [0.0, 0.0]) }
    }
}

/// The eigen-directions of an information matrix, and which of them the scans observe.
struct Directions {
    values: Vec3,
    vectors: Matrix3<f64>,
    observed: [bool; 3],
}

impl Directions {
    /// A direction is observed when its eigenvalue reaches both the relative threshold (times
    /// the largest) and the absolute one.
    fn of(h: &Matrix3<f64>, settings: &Settings) -> Directions {
        let SymmetricEigen { eigenvalues: values, eigenvectors: vectors } = SymmetricEigen::new(*h);
        let top = values.max();
        let observed = std::array::from_fn(|i| {
            values[i] > 0.0
                && values[i] >= settings.degenerate_relative * top
                && values[i] >= settings.degenerate_absolute
        });
        Directions { values, vectors, observed }
    }

    /// The pseudo-inverse of the matrix, over the observed directions.
    fn inverse(&self) -> Matrix3<f64> {
        (0..3)
            .filter(|&i| self.observed[i])
            .map(|i| self.vectors.column(i) * self.vectors.column(i).transpose() / self.values[i])
            .sum()
    }

    fn solve(&self, g: &Vec3) -> Vec3 {
        self.inverse() * g
    }

    fn unobserved(&self) -> Vec<Vec3> {
        (0..3).filter(|&i| !self.observed[i]).map(|i| self.vectors.column(i).into_owned()).collect()
    }
}
