//! The IK benchmark behind `skillasm robot ik` and `examples/bench_ik.rs`: seeded random
//! reachable targets, each solved from a fixed start within a budget, timed.

use super::ik::{IkOptions, Mode, Solver};
use crate::geom::{Iso3, Rot3, Vec3};
use crate::robot::WholeBodyChain;
use rand::{Rng, SeedableRng, rngs::StdRng};
use std::time::Instant;

/// Targets and the configuration every solve starts from.
pub struct Benchmark<'c> {
    chain: &'c WholeBodyChain,
    pub targets: Vec<Iso3>,
    /// For arm-only targets, the configurations that produced them.
    pub truths: Vec<Vec<f64>>,
    pub start: Vec<f64>,
}

impl<'c> Benchmark<'c> {
    /// `samples` targets for `mode`, from `seed`. Arm only (and base only): the tip poses of
    /// random configurations of the moved coordinates (arm joints uniform within their
    /// limits), so every target is reachable. Whole body: random tip poses in a box in front
    /// of the robot (x 0.5 to 1.5 m, y -0.6 to 0.6 m, z 0.4 to 1.4 m) with uniformly random
    /// orientation; most are reachable once the base moves. Every solve starts from the base
    /// at the origin and the arm at the middle of its joint ranges.
    pub fn new(chain: &'c WholeBodyChain, mode: Mode, samples: usize, seed: u64) -> Self {
        let mut rng = StdRng::seed_from_u64(seed);
        let start: Vec<f64> = (0..chain.dof())
            .map(|i| {
                let l = chain.limits(i);
                if i >= 3 && l.lower.is_finite() && l.upper.is_finite() { 0.5 * (l.lower + l.upper) } else { 0.0 }
            })
            .collect();
        let mut targets = Vec::with_capacity(samples);
        let mut truths = Vec::new();
        for _ in 0..samples {
            match mode {
                Mode::WholeBody => {
                    let p =
                        Vec3::new(rng.random_range(0.5..1.5), rng.random_range(-0.6..0.6), rng.random_range(0.4..1.4));
                    targets.push(Iso3::from_parts(p.into(), random_rotation(&mut rng)));
                }
                _ => {
                    let q = random_config(chain, mode, &start, &mut rng);
                    targets.push(chain.tip(&q));
                    truths.push(q);
                }
            }
        }
        Benchmark { chain, targets, truths, start }
    }

    /// Solves every target; `each` is called after every solve (for progress).
    pub fn run(&self, options: &IkOptions, seed: u64, mut each: impl FnMut()) -> Report {
        let mut solver = Solver::new(self.chain);
        let mut rng = StdRng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut report = Report::default();
        for target in &self.targets {
            let started = Instant::now();
            let result = solver.solve(target, &self.start, options, &[], &mut rng);
            let us = started.elapsed().as_secs_f64() * 1e6;
            report.times_us.push(us);
            match result {
                Ok(s) => {
                    report.solved += 1;
                    report.attempts.push(s.attempts);
                    report.solved_times_us.push(us);
                }
                Err(f) => {
                    report.attempts.push(f.attempts);
                    report.worst_position_m = report.worst_position_m.max(f.position_error_m);
                }
            }
            each();
        }
        report
    }
}

/// Random values for the coordinates `mode` moves (arm joints within limits, base within a
/// metre), the others from `start`.
pub fn random_config(chain: &WholeBodyChain, mode: Mode, start: &[f64], rng: &mut impl Rng) -> Vec<f64> {
    (0..chain.dof())
        .map(|i| {
            if !mode.moves(i) {
                return start[i];
            }
            let l = chain.limits(i);
            if i < 3 {
                rng.random_range(-1.0..1.0)
            } else if l.lower.is_finite() && l.upper.is_finite() {
                rng.random_range(l.lower..=l.upper)
            } else {
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
            }
        })
        .collect()
}

/// A rotation drawn uniformly (a normalized Gaussian quaternion).
pub fn random_rotation(rng: &mut impl Rng) -> Rot3 {
    use rand_distr::{Distribution, StandardNormal};
    loop {
        let v: [f64; 4] = std::array::from_fn(|_| StandardNormal.sample(rng));
        let q = nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]);
        if q.norm() > 1e-6 {
            return Rot3::from_quaternion(q);
        }
    }
}

/// Solve times and outcomes.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub times_us: Vec<f64>,
    pub solved_times_us: Vec<f64>,
    pub solved: usize,
    pub attempts: Vec<usize>,
    pub worst_position_m: f64,
}

impl Report {
    pub fn success_percent(&self) -> f64 {
        if self.times_us.is_empty() { 0.0 } else { 100.0 * self.solved as f64 / self.times_us.len() as f64 }
    }

    /// The p-th percentile (0 to 100) of all solve times, failures included.
    pub fn percentile_us(&self, p: f64) -> f64 {
        percentile(&self.times_us, p)
    }

    pub fn summary(&self) -> String {
        let mean_attempts = self.attempts.iter().sum::<usize>() as f64 / self.attempts.len().max(1) as f64;
        format!(
            "success {:.1} %, solve time p50 {:.0} us, p90 {:.0} us, p99 {:.0} us, max {:.0} us; {:.2} attempts on average",
            self.success_percent(),
            self.percentile_us(50.0),
            self.percentile_us(90.0),
            self.percentile_us(99.0),
            self.percentile_us(100.0),
            mean_attempts
        )
    }
}

/// The p-th percentile (nearest rank) of `values`.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}
