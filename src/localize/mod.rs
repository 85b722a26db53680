//! Localization of the mobile base in the plane: planar laser scans matched against a 2D map
//! of the static world ([`FloorMap`]), starting from an odometry prior.
//!
//! [`localize`] runs three stages:
//!
//! 1. **Coarse search.** A correlative search (E. Olson, "Real-time correlative scan
//!    matching", ICRA 2009) over x, y and theta in a window around the prior (+-0.3 m,
//!    +-12 deg by default), every candidate scored by the likelihood field of S. Thrun,
//!    W. Burgard and D. Fox, *Probabilistic Robotics* (2005), section 6.4: the sum over beam
//!    endpoints of exp(-d^2 / 2 sigma^2), d the endpoint's distance to the map read from a
//!    precomputed distance field. The beams are subsampled for speed; among near-equal
//!    scores the candidate nearest the prior wins.
//! 2. **Fine search.** The same around the best candidate, one field cell and a quarter of the
//!    coarse angle apart.
//! 3. **Refinement.** Gauss-Newton point-to-line ICP (A. Censi, "An ICP variant using a
//!    point-to-line metric", ICRA 2008) against the exact segments: every endpoint's residual
//!    is its signed distance to the nearest segment's line (or to the nearer endpoint when it
//!    projects outside the segment), pairs farther than a gate are outliers (clutter, not
//!    errors), and the gate shrinks from `gate_start_m` to max(3 sigma, `gate_m`). A
//!    noise-free scan of the map converges to well under a millimetre.
//!
//! **Degeneracy.** The information matrix J^T J (theta scaled by the characteristic length
//! [`CHARACTERISTIC_LENGTH_M`] so that its units compare) is eigen-decomposed; a direction
//! whose eigenvalue is below `degenerate_relative` times the largest, or below
//! `degenerate_absolute`, is unobserved (one straight wall in view says nothing along the
//! wall). Steps are taken on the observed directions only (a pseudo-inverse), the pose keeps
//! the prior's component along the unobserved ones (what the searches moved there is undone),
//! and the answer is [`LocalizeError::Degenerate`] with that partial estimate.
//!
//! **Covariance.** sigma_hat^2 (J^T J)^-1 over the observed directions (zero along the
//! unobserved ones, where the caller keeps the prior's uncertainty), with sigma_hat^2 the
//! residual variance of the matched beams but at least their mean noise_m^2.
//!
//! **Invariant:** `localize` depends on `geom` alone (and nalgebra): it knows no robot, scene
//! or file; the caller turns its sensors and world into [`Scan`]s and a [`FloorMap`].

mod map;
mod refine;
mod search;
#[cfg(test)]
mod tests;

pub use map::{DEFAULT_RESOLUTION_M, FloorMap, MARGIN_M, MAX_CELLS, Segment};

use refine::{Beam, Settings};
use search::Window;

/// A planar pose: x, y metres and theta radians.
pub type Pose = [f64; 3];

/// The length that scales theta against x and y in the information matrix, metres: a radian
/// counts as much as a metre.
pub const CHARACTERISTIC_LENGTH_M: f64 = 1.0;
/// The translation steps of the coarse search, each side of the prior, are at most this many.
pub const MAX_HALF_STEPS: usize = 100;

/// One scan of one scanner: where the scanner sits on the base, and its readings.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// The scanner's pose in the base frame, planar: x, y, yaw.
    pub base_from_scanner: [f64; 3],
    /// (beam angle about the scanner's z axis, range in metres); a beam with no return is
    /// left out. A beam whose angle or range is not a finite number, or whose range is not
    /// positive, is skipped (and not counted).
    pub beams: Vec<(f64, f64)>,
    /// Standard deviation of a range reading, metres.
    pub noise_m: f64,
}

/// Where the base is, and how well the scans say so.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The base pose in the world: x, y, theta.
    pub pose: Pose,
    /// Its 3x3 covariance (x, y, theta), from the Gauss-Newton information matrix scaled by
    /// the residual variance.
    pub covariance: [[f64; 3]; 3],
    /// Beams that matched the map (residual within the gate).
    pub matched: usize,
    /// Beams with a return in all.
    pub beams: usize,
    /// Root-mean-square residual of the matched beams, metres.
    pub rms_m: f64,
}

/// Why the scans gave no full estimate.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LocalizeError {
    /// No scan, or no beam with a return.
    #[error("the scans have no beam with a return")]
    NoReturns,
    /// Fewer beams than max(`min_matched`, `min_matched_fraction` x `beams`) fell within the
    /// gate of the map.
    #[error("only {matched} of {beams} beams fell near the map")]
    TooFewMatches { matched: usize, beams: usize },
    /// The scans constrain the pose in too few directions (one straight wall in view): along
    /// `along` (a description such as "along x" or "along the line at 30 deg to x") the
    /// estimate is the prior's. `partial` is the pose corrected in the observed directions
    /// only (boxed, to keep the error small); its covariance is zero along the unobserved ones.
    #[error("the scans do not constrain the pose {along}")]
    Degenerate { partial: Box<Estimate>, along: String },
    /// The prior is not a finite pose.
    #[error("the prior pose {prior:?} is not a finite pose")]
    BadPrior { prior: Pose },
    /// A scan's scanner pose or noise is not a finite number (or the noise is negative).
    #[error("scan {scan} has a scanner pose or noise that is not a finite number")]
    BadScan { scan: usize },
    /// An option is out of the range its field documents.
    #[error("the option `{option}` = {value} is out of its range")]
    BadOption { option: &'static str, value: f64 },
}

/// How [`localize`] searches and refines. The defaults are in brackets.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Half-width of the search window in x and y around the prior, metres (0.3; 0 or more,
    /// at most [`MAX_HALF_STEPS`] coarse steps).
    pub window_m: f64,
    /// Half-width of the search window in theta, radians (12 deg; 0 to pi).
    pub window_rad: f64,
    /// Translation step of the coarse search, metres (0.05; positive), rounded to whole cells
    /// of the map's field; the fine search steps one cell.
    pub coarse_step_m: f64,
    /// Rotation step of the coarse search, radians (1 deg; positive, at most `window_rad` /
    /// 180 fewer); the fine search steps a quarter of it.
    pub coarse_step_rad: f64,
    /// At most this many beams, taken evenly, score a search candidate (180; 1 or more).
    pub search_beams: usize,
    /// The gate the refinement starts with, metres (0.15; positive); it halves every
    /// iteration down to the final gate.
    pub gate_start_m: f64,
    /// The final gate is max(3 noise_m, `gate_m`) metres, noise_m the largest of the scans'
    /// (0.05; positive). A beam farther than it from the map is an outlier.
    pub gate_m: f64,
    /// Gauss-Newton iterations at most (30).
    pub iterations: usize,
    /// At least max(`min_matched`, `min_matched_fraction` x beams) beams must match (20 and
    /// 0.3; the fraction in 0 to 1), else [`LocalizeError::TooFewMatches`].
    pub min_matched: usize,
    pub min_matched_fraction: f64,
    /// An eigenvalue of J^T J below this fraction of the largest is an unobserved direction
    /// (1e-3; 0 to 1).
    pub degenerate_relative: f64,
    /// An eigenvalue of J^T J below this is an unobserved direction (5: the information of
    /// five beams square on to the direction; 0 or more).
    pub degenerate_absolute: f64,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            window_m: 0.3,
            window_rad: 12f64.to_radians(),
            coarse_step_m: 0.05,
            coarse_step_rad: 1f64.to_radians(),
            search_beams: 180,
            gate_start_m: 0.15,
            gate_m: 0.05,
            iterations: 30,
            min_matched: 20,
            min_matched_fraction: 0.3,
            degenerate_relative: 1e-3,
            degenerate_absolute: 5.0,
        }
    }
}

/// Localizes the base against `map` from `scans`, starting from `prior` (odometry).
pub fn localize(map: &FloorMap, scans: &[Scan], prior: Pose, options: &Options) -> Result<Estimate, LocalizeError> {
    if !prior.iter().all(|c| c.is_finite()) {
        return Err(LocalizeError::BadPrior { prior });
    }
    options.check()?;
    let beams = endpoints(scans)?;
    let noise_m = beams.iter().map(|b| b.noise_m).fold(0.0, f64::max);
    let stride = beams.len().div_ceil(options.search_beams);
    let sampled: Vec<[f64; 2]> = beams.iter().step_by(stride).map(|b| b.q).collect();
    let coarse = coarse_window(map.resolution_m(), prior, noise_m, options)?;
    let coarse_best = search::best(map.field(), &sampled, &coarse, prior);
    let fine = fine_window(map.resolution_m(), coarse_best, noise_m, &coarse);
    let start = search::best(map.field(), &sampled, &fine, prior);
    let settings = Settings {
        gate_start_m: options.gate_start_m,
        gate_m: options.gate_m.max(3.0 * noise_m),
        iterations: options.iterations,
        degenerate_relative: options.degenerate_relative,
        degenerate_absolute: options.degenerate_absolute,
    };
    let fit = refine::fit(map, &beams, start, prior, &settings);
    let needed = options.min_matched.max((options.min_matched_fraction * beams.len() as f64).ceil() as usize);
    if fit.matched < needed {
        return Err(LocalizeError::TooFewMatches { matched: fit.matched, beams: beams.len() });
    }
    let estimate = Estimate {
        pose: fit.pose,
        covariance: fit.covariance.transpose().into(),
        matched: fit.matched,
        beams: beams.len(),
        rms_m: fit.rms_m,
    };
    if fit.unobserved.is_empty() {
        Ok(estimate)
    } else {
        Err(LocalizeError::Degenerate { partial: Box::new(estimate), along: describe(&fit.unobserved) })
    }
}

impl Options {
    fn check(&self) -> Result<(), LocalizeError> {
        let bad = |option, value| Err(LocalizeError::BadOption { option, value });
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !non_negative(self.window_m) {
            return bad("window_m", self.window_m);
        }
        if !(non_negative(self.window_rad) && self.window_rad <= std::f64::consts::PI) {
            return bad("window_rad", self.window_rad);
        }
        if !positive(self.coarse_step_m) {
            return bad("coarse_step_m", self.coarse_step_m);
        }
        if !(positive(self.coarse_step_rad) && self.window_rad / self.coarse_step_rad <= 180.0) {
            return bad("coarse_step_rad", self.coarse_step_rad);
        }
        if self.search_beams == 0 {
            return bad("search_beams", 0.0);
        }
        for (option, value) in [("gate_start_m", self.gate_start_m), ("gate_m", self.gate_m)] {
            if !positive(value) {
                return bad(option, value);
            }
        }
        for (option, value) in
            [("min_matched_fraction", self.min_matched_fraction), ("degenerate_relative", self.degenerate_relative)]
        {
            if !(non_negative(value) && value <= 1.0) {
                return bad(option, value);
            }
        }
        if !non_negative(self.degenerate_absolute) {
            return bad("degenerate_absolute", self.degenerate_absolute);
        }
        Ok(())
    }
}

/// Every beam's endpoint in the base frame; beams that are not numbers are skipped.
fn endpoints(scans: &[Scan]) -> Result<Vec<Beam>, LocalizeError> {
    let mut beams = Vec::new();
    for (index, scan) in scans.iter().enumerate() {
        let [sx, sy, yaw] = scan.base_from_scanner;
        let finite = [sx, sy, yaw, scan.noise_m].iter().all(|c| c.is_finite());
        if !finite || scan.noise_m < 0.0 {
            return Err(LocalizeError::BadScan { scan: index });
        }
        beams.extend(
            scan.beams.iter().filter(|(angle, range)| angle.is_finite() && range.is_finite() && *range > 0.0).map(
                |&(angle, range)| {
                    let (sin, cos) = (yaw + angle).sin_cos();
                    Beam { q: [sx + range * cos, sy + range * sin], noise_m: scan.noise_m }
                },
            ),
        );
    }
    if beams.is_empty() { Err(LocalizeError::NoReturns) } else { Ok(beams) }
}

/// The coarse search's window around the prior. Its sigma is the step, or twice the range
/// noise if larger.
fn coarse_window(resolution_m: f64, prior: Pose, noise_m: f64, options: &Options) -> Result<Window, LocalizeError> {
    let step_cells = (options.coarse_step_m / resolution_m).round().max(1.0);
    let half_steps = (options.window_m / (step_cells * resolution_m)).ceil();
    if half_steps > MAX_HALF_STEPS as f64 {
        return Err(LocalizeError::BadOption { option: "window_m", value: options.window_m });
    }
    Ok(Window {
        centre: prior,
        step_cells: step_cells as usize,
        half_steps: half_steps as usize,
        step_rad: options.coarse_step_rad,
        half_steps_theta: (options.window_rad / options.coarse_step_rad).ceil() as usize,
        sigma_m: (step_cells * resolution_m).max(2.0 * noise_m),
    })
}

/// The fine search's window around the coarse best: one cell and a quarter of the coarse
/// angle apart, spanning one coarse step each side. Its sigma is two cells, or twice the
/// range noise if larger.
fn fine_window(resolution_m: f64, centre: Pose, noise_m: f64, coarse: &Window) -> Window {
    Window {
        centre,
        step_cells: 1,
        half_steps: coarse.step_cells,
        step_rad: coarse.step_rad / 4.0,
        half_steps_theta: 4,
        sigma_m: (2.0 * resolution_m).max(2.0 * noise_m),
    }
}

/// Words for the unobserved directions (unit vectors in x, y, L theta): "along x", "along
/// the line at 30 deg to x", "in theta", or the vector itself when it mixes rotation and
/// translation.
fn describe(unobserved: &[crate::geom::Vec3]) -> String {
    let words: Vec<String> = unobserved
        .iter()
        .map(|u| {
            if u[2].abs() < 0.05 {
                let deg = u[1].atan2(u[0]).to_degrees().rem_euclid(180.0);
                let deg = if deg > 90.0 { deg - 180.0 } else { deg };
                match deg {
                    d if d.abs() < 0.5 => "along x".to_string(),
                    d if (d.abs() - 90.0).abs() < 0.5 => "along y".to_string(),
                    d => format!("along the line at {d:.0} deg to x"),
                }
            } else if u[2].abs() > 0.999 {
                "in theta".to_string()
            } else {
                let s = u[2].signum();
                format!("along ({:.2}, {:.2}, {:.2}) in (x, y, theta x 1 m)", s * u[0], s * u[1], s * u[2])
            }
        })
        .collect();
    words.join(" and ")
}
