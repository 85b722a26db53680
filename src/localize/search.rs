//! The correlative search (Olson 2009): every candidate pose on a grid of x, y and theta
//! around a centre is scored by the likelihood field (Thrun, Burgard and Fox, *Probabilistic
//! Robotics*, section 6.4), the sum over beam endpoints of exp(-d^2 / 2 sigma^2) with d read
//! from the map's distance field.
//!
//! As in Olson's lookup-table matcher, the translations are whole cells of the field: the
//! endpoints are rotated and placed once per theta, and each translation then only shifts
//! the cell they are read from.

use super::map::Field;
use super::{CHARACTERISTIC_LENGTH_M, Pose};
use crate::geom::wrap_angle;

/// Scores within this fraction of the best count as equal; among them the candidate nearest
/// the prior wins, so that a direction the scan cannot tell apart is left where the prior is.
const TIE: f32 = 1e-3;
/// Entries of the likelihood table, which spans distances up to `TABLE_SIGMAS` sigma (beyond,
/// exp(-d^2 / 2 sigma^2) < 4e-4 counts as nothing).
const TABLE_LEN: usize = 64;
const TABLE_SIGMAS: f32 = 4.0;

/// The candidates of one search: `centre` plus `i * step_cells` cells in x and y for |i| <=
/// `half_steps`, and `k * step_rad` in theta for |k| <= `half_steps_theta`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Window {
    pub centre: Pose,
    pub step_cells: usize,
    pub half_steps: usize,
    pub step_rad: f64,
    pub half_steps_theta: usize,
    /// The sigma of the likelihood field, metres.
    pub sigma_m: f64,
}

/// exp(-d^2 / 2 sigma^2) tabulated at the midpoints of equal steps of d.
struct Likelihood {
    per_m: f32,
    table: [f32; TABLE_LEN],
}

impl Likelihood {
    fn new(sigma_m: f64) -> Likelihood {
        let step = TABLE_SIGMAS * sigma_m as f32 / TABLE_LEN as f32;
        let table = std::array::from_fn(|i| {
            let d = (i as f32 + 0.5) * step / sigma_m as f32;
            (-0.5 * d * d).exp()
        });
        Likelihood { per_m: 1.0 / step, table }
    }

    fn at(&self, distance_m: f32) -> f32 {
        // A float to integer cast saturates, so a far (or infinite) distance reads as nothing.
        self.table.get((distance_m * self.per_m) as usize).copied().unwrap_or(0.0)
    }
}

/// The best-scoring candidate of `window` for the base-frame endpoints `points`; among
/// near-equal scores, the one nearest `prior`.
pub(super) fn best(field: &Field, points: &[[f64; 2]], window: &Window, prior: Pose) -> Pose {
    let side = 2 * window.half_steps + 1;
    let thetas = 2 * window.half_steps_theta + 1;
    let mut scores = vec![0.0f32; side * side * thetas];
    let likelihood = Likelihood::new(window.sigma_m);
    let [nx, ny] = field.size().map(|n| n as i64);
    let (step, half) = (window.step_cells as i64, window.half_steps as i64);
    let reach = (step * half + 1) as f64;
    let [x, y, theta] = window.centre;
    for (k, slice) in scores.chunks_exact_mut(side * side).enumerate() {
        let (sin, cos) = (theta + window.step_rad * (k as f64 - window.half_steps_theta as f64)).sin_cos();
        for q in points {
            let p = [x + cos * q[0] - sin * q[1], y + sin * q[0] + cos * q[1]];
            let [fx, fy] = field.cell_coordinates(p);
            // Beyond `reach` cells of the field no translation brings the endpoint in (this
            // also keeps the casts below far from overflowing).
            if !(fx > -reach && fx < nx as f64 + reach && fy > -reach && fy < ny as f64 + reach) {
                continue;
            }
            let (ix, iy) = (fx.floor() as i64 - step * half, fy.floor() as i64 - step * half);
            for j in 0..side {
                let row = iy + step * j as i64;
                if !(0..ny).contains(&row) {
                    continue;
                }
                let scores_row = &mut slice[j * side..(j + 1) * side];
                for (i, score) in scores_row.iter_mut().enumerate() {
                    let col = ix + step * i as i64;
                    if (0..nx).contains(&col) {
                        *score += likelihood.at(field.distance_at(col as usize, row as usize));
                    }
                }
            }
        }
    }
    let pose_of = |n: usize| {
        let (k, j, i) = (n / (side * side), (n / side) % side, n % side);
        let cell = field.resolution_m() * step as f64;
        [
            x + cell * (i as f64 - half as f64),
            y + cell * (j as f64 - half as f64),
            wrap_angle(theta + window.step_rad * (k as f64 - window.half_steps_theta as f64)),
        ]
    };
    let top = scores.iter().copied().fold(0.0f32, f32::max);
    let from_prior = |p: Pose| {
        let t = CHARACTERISTIC_LENGTH_M * wrap_angle(p[2] - prior[2]);
        (p[0] - prior[0]).powi(2) + (p[1] - prior[1]).powi(2) + t * t
    };
    (0..scores.len())
        .filter(|&n| scores[n] >= top * (1.0 - TIE))
        .map(pose_of)
        .min_by(|a, b| from_prior(*a).total_cmp(&from_prior(*b)))
        .unwrap_or(window.centre)
}
