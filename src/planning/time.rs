//! Time parameterization: a path becomes a trajectory that respects every coordinate's
//! velocity and acceleration limits, with all coordinates synchronized.
//!
//! [`Trajectory::from_path`] runs each edge on one trapezoidal profile s(t) from 0 to 1
//! (accelerate, coast, decelerate), scaled to the slowest coordinate, and stops at every
//! waypoint. After shortcutting a path has few waypoints, so stopping costs little, and every
//! limit holds by construction: |dq_i/dt| = |Δq_i| s' and |d²q_i/dt²| = |Δq_i| s''.
//!
//! [`Trajectory::along`] is for dense paths (a straight tool line sampled every few
//! millimetres), where stopping at every waypoint would crawl: one profile over the whole
//! path, its parameter spread over the edges in proportion to the time each needs at full
//! speed. Velocity limits hold everywhere and acceleration limits within every edge; at a
//! waypoint the direction turns by the path's small kink.
//!
//! [`Trajectory::blended`] runs the edges of a planned path at full speed and rounds the
//! corners with parabolic blends, so the motion deviates from the path near its waypoints;
//! the skills check the timed motion against the scene and fall back to stopping when a
//! rounded corner would touch something.
//!
//! The base's x and y share one translational speed limit (the norm of the two), its yaw has
//! its own.

use super::rrt::Path;
use super::space::Space;
use crate::robot::Robot;

/// Velocity and acceleration limits of every chain coordinate, and a speed scale.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionLimits {
    /// Base translation (the norm of x and y) and rotation.
    pub base_speed: (f64, f64),
    pub base_acceleration: (f64, f64),
    /// Arm joints, in chain order.
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

/// A limit that is zero, negative or NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct BadLimit {
    pub coordinate: String,
    pub what: &'static str,
    pub value: f64,
}

impl std::fmt::Display for BadLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the {} limit of `{}` is {}; limits must be positive", self.what, self.coordinate, self.value)
    }
}

impl std::error::Error for BadLimit {}

impl MotionLimits {
    /// The robot's limits (base limits from its sidecar, joints from its URDF), scaled by
    /// `scale` in (0, 1] (accelerations by its square, so profiles keep their shape).
    pub fn of(robot: &Robot, scale: f64) -> Result<MotionLimits, BadLimit> {
        let s = if scale.is_finite() && scale > 0.0 { scale.min(1.0) } else { 1.0 };
        let chain = &robot.chain;
        let limits = MotionLimits {
            base_speed: (robot.base.v_m_s * s, robot.base.w_rad_s * s),
            base_acceleration: (robot.base.a_m_s2 * s * s, robot.base.alpha_rad_s2 * s * s),
            velocity: chain.arm.joints.iter().map(|j| j.limits.velocity * s).collect(),
            acceleration: chain.arm.joints.iter().map(|j| j.limits.acceleration * s * s).collect(),
        };
        let name = |i: usize| chain.coordinate_name(robot, i).to_string();
        let checks = [
            (0, "velocity", limits.base_speed.0),
            (2, "velocity", limits.base_speed.1),
            (0, "acceleration", limits.base_acceleration.0),
            (2, "acceleration", limits.base_acceleration.1),
        ]
        .into_iter()
        .chain(limits.velocity.iter().enumerate().map(|(k, v)| (k + 3, "velocity", *v)))
        .chain(limits.acceleration.iter().enumerate().map(|(k, a)| (k + 3, "acceleration", *a)));
        for (i, what, value) in checks {
            if value.is_nan() || value <= 0.0 {
                return Err(BadLimit { coordinate: name(i), what, value });
            }
        }
        Ok(limits)
    }
}

/// A trapezoidal profile s(t) from 0 to 1: accelerate, coast, decelerate.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Profile {
    duration: f64,
    /// Peak of s' and the magnitude of s''.
    speed: f64,
    accel: f64,
    /// Time spent accelerating (and decelerating).
    ramp: f64,
}

impl Profile {
    /// The fastest profile with s' <= `speed` and |s''| <= `accel` (either may be infinite,
    /// not both).
    fn new(speed: f64, accel: f64) -> Profile {
        if !accel.is_finite() {
            return Profile { duration: 1.0 / speed, speed, accel: 0.0, ramp: 0.0 };
        }
        if speed * speed / accel >= 1.0 || !speed.is_finite() {
            // Never reaches full speed: accelerate half way, decelerate the other half.
            let ramp = (1.0 / accel).sqrt();
            return Profile { duration: 2.0 * ramp, speed: accel * ramp, accel, ramp };
        }
        let ramp = speed / accel;
        Profile { duration: 2.0 * ramp + (1.0 - speed * ramp) / speed, speed, accel, ramp }
    }

    /// s, s' and s'' at time `t`.
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let t = t.clamp(0.0, self.duration);
        let (a, v, r, d) = (self.accel, self.speed, self.ramp, self.duration);
        if t < r {
            (0.5 * a * t * t, a * t, a)
        } else if t <= d - r {
            (0.5 * a * r * r + v * (t - r), v, 0.0)
        } else {
            let u = d - t;
            (1.0 - 0.5 * a * u * u, a * u, -a)
        }
    }
}

/// One edge from `from` by `delta`, starting at `t0`.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    t0: f64,
    from: Vec<f64>,
    delta: Vec<f64>,
    profile: Profile,
}

/// A dense path on one profile: edge k covers the parameter from `breaks[k]` to
/// `breaks[k + 1]`.
#[derive(Clone, Debug, PartialEq)]
struct Along {
    profile: Profile,
    breaks: Vec<f64>,
    waypoints: Vec<Vec<f64>>,
    deltas: Vec<Vec<f64>>,
}

/// Linear segments joined by parabolic blends (LSPB through via points): edge k runs at
/// `velocities[k]` and its line passes waypoint k at `crossings[k]`; around waypoint j the
/// velocity changes from that of edge j - 1 to that of edge j over `blends[j]` seconds (from
/// and to rest at the ends).
#[derive(Clone, Debug, PartialEq)]
struct Blended {
    waypoints: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    crossings: Vec<f64>,
    blends: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
enum Timing {
    Edges(Vec<Segment>),
    Along(Along),
    Blended(Blended),
}

/// A timed trajectory of the whole-body chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    timing: Timing,
    end: Vec<f64>,
}

/// A sample of a trajectory: position, velocity and acceleration of every coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

/// The largest s' and s'' that `delta` allows under `limits` (infinite when it moves
/// nothing).
fn rates(delta: &[f64], limits: &MotionLimits) -> (f64, f64) {
    let mut speed = f64::INFINITY;
    let mut accel = f64::INFINITY;
    let mut bound = |span: f64, v: f64, a: f64| {
        if span > 1e-15 {
            speed = speed.min(v / span);
            accel = accel.min(a / span);
        }
    };
    bound(delta[0].hypot(delta[1]), limits.base_speed.0, limits.base_acceleration.0);
    bound(delta[2].abs(), limits.base_speed.1, limits.base_acceleration.1);
    for (k, d) in delta.iter().enumerate().skip(3) {
        bound(d.abs(), limits.velocity[k - 3], limits.acceleration[k - 3]);
    }
    (speed, accel)
}

/// One edge of a path that takes time: where it starts, its coordinate differences, and the
/// largest rate of its path parameter and of that rate's change under the limits.
struct Edge {
    from: Vec<f64>,
    delta: Vec<f64>,
    speed: f64,
    accel: f64,
}

/// The edges of `path` in order, zero-length ones (which take no time) left out.
fn edges(space: &Space, path: &Path, limits: &MotionLimits) -> Vec<Edge> {
    let n = space.dof();
    let mut out = Vec::new();
    for pair in path.waypoints.windows(2) {
        let mut delta = vec![0.0; n];
        space.difference(&pair[0], &pair[1], &mut delta);
        let (speed, accel) = rates(&delta, limits);
        if speed.is_finite() {
            out.push(Edge { from: pair[0].clone(), delta, speed, accel });
        }
    }
    out
}

/// The edges' start points, coordinate differences and fastest durations, as columns.
fn edge_columns(space: &Space, path: &Path, limits: &MotionLimits) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let mut columns = (Vec::new(), Vec::new(), Vec::new());
    for edge in edges(space, path, limits) {
        columns.0.push(edge.from);
        columns.1.push(edge.delta);
        columns.2.push(1.0 / edge.speed);
    }
    columns
}

impl Trajectory {
    /// Times `path` under `limits`, stopping at every waypoint.
    pub fn from_path(space: &Space, path: &Path, limits: &MotionLimits) -> Trajectory {
        let mut segments = Vec::new();
        let mut t = 0.0;
        for Edge { from, delta, speed, accel } in edges(space, path, limits) {
            let profile = Profile::new(speed, accel);
            segments.push(Segment { t0: t, from, delta, profile });
            t += profile.duration;
        }
        let end = path.waypoints.last().cloned().unwrap_or_default();
        Trajectory { timing: Timing::Edges(segments), end }
    }

    /// Times a dense `path` under `limits` on one profile, without stopping at waypoints.
    pub fn along(space: &Space, path: &Path, limits: &MotionLimits) -> Trajectory {
        let (waypoints, deltas, times) = edge_columns(space, path, limits);
        let end = path.waypoints.last().cloned().unwrap_or_default();
        let total: f64 = times.iter().sum();
        if times.is_empty() || total.is_nan() || total <= 0.0 {
            return Trajectory { timing: Timing::Edges(Vec::new()), end };
        }
        let mut breaks = vec![0.0];
        for t in &times {
            breaks.push(breaks.last().copied().unwrap_or(0.0) + t / total);
        }
        // dq/dσ on edge k is delta_k / (times_k / total): at σ' = 1 / total every edge runs at
        // its full speed; accelerations bound σ'' edge by edge.
        let mut accel = f64::INFINITY;
        for (delta, t) in deltas.iter().zip(&times) {
            let per_sigma: Vec<f64> = delta.iter().map(|d| d * total / t).collect();
            accel = accel.min(rates(&per_sigma, limits).1);
        }
        let profile = Profile::new(1.0 / total, accel);
        Trajectory { timing: Timing::Along(Along { profile, breaks, waypoints, deltas }), end }
    }

    /// Through `waypoints` at `dt_s` apart, straight from one to the next at constant speed:
    /// the motion a controller commands cycle by cycle (limits are the controller's business).
    /// One waypoint, or a step that is not positive, gives a trajectory that stays there.
    pub fn sampled(waypoints: Vec<Vec<f64>>, dt_s: f64) -> Trajectory {
        let end = waypoints.last().cloned().unwrap_or_default();
        if waypoints.len() < 2 || !(dt_s.is_finite() && dt_s > 0.0) {
            return Trajectory { timing: Timing::Edges(Vec::new()), end };
        }
        let velocities: Vec<Vec<f64>> =
            waypoints.windows(2).map(|w| w[1].iter().zip(&w[0]).map(|(b, a)| (b - a) / dt_s).collect()).collect();
        let crossings = (0..waypoints.len()).map(|k| k as f64 * dt_s).collect();
        let blends = vec![0.0; waypoints.len()];
        Trajectory { timing: Timing::Blended(Blended { waypoints, velocities, crossings, blends }), end }
    }

    /// Times `path` without stopping at its waypoints: each edge at the fastest speed the
    /// limits allow, the corners rounded by parabolic blends as long as the accelerations
    /// need (edges too short for their blends are slowed until the blends fit). Velocity and
    /// acceleration limits hold everywhere and the ends are exact, but near a waypoint the
    /// motion cuts the corner: callers check the timed motion, not just the path, against the
    /// scene (see [`Trajectory::check_times`]).
    pub fn blended(space: &Space, path: &Path, limits: &MotionLimits) -> Trajectory {
        let n = space.dof();
        let end = path.waypoints.last().cloned().unwrap_or_default();
        let (mut waypoints, deltas, mut durations) = edge_columns(space, path, limits);
        if deltas.is_empty() {
            return Trajectory { timing: Timing::Edges(Vec::new()), end };
        }
        waypoints.push(end.clone());
        let m = deltas.len();
        let zero = vec![0.0; n];
        let mut velocities: Vec<Vec<f64>> = Vec::new();
        let mut blends = vec![0.0; m + 1];
        for _ in 0..200 {
            velocities = deltas.iter().zip(&durations).map(|(d, t)| d.iter().map(|x| x / t).collect()).collect();
            for (j, blend) in blends.iter_mut().enumerate() {
                let before = if j == 0 { &zero } else { &velocities[j - 1] };
                let after = if j == m { &zero } else { &velocities[j] };
                let change: Vec<f64> = after.iter().zip(before).map(|(a, b)| a - b).collect();
                *blend = blend_time(&change, limits);
            }
            let mut fits = true;
            for k in 0..m {
                let needed = 0.5 * (blends[k] + blends[k + 1]);
                if needed > durations[k] * (1.0 + 1e-12) {
                    // Slow the edge: its blends shrink (at most) in proportion.
                    durations[k] *= (needed / durations[k]).sqrt().max(1.01);
                    fits = false;
                }
            }
            if fits {
                break;
            }
        }
        let mut crossings = vec![0.5 * blends[0]];
        for k in 0..m {
            crossings.push(crossings[k] + durations[k]);
        }
        Trajectory { timing: Timing::Blended(Blended { waypoints, velocities, crossings, blends }), end }
    }

    /// Times at which to check a trajectory so that no coordinate moves more than
    /// `resolution` (metres or radians) between two of them.
    pub fn check_times(&self, limits: &MotionLimits, resolution: f64) -> Vec<f64> {
        let fastest = limits
            .velocity
            .iter()
            .copied()
            .chain([limits.base_speed.0, limits.base_speed.1])
            .fold(0.0f64, f64::max)
            .max(1e-9);
        let dt = (resolution / fastest).max(1e-4);
        let duration = self.duration_s();
        let count = (duration / dt).ceil() as usize;
        (0..=count).map(|i| (i as f64 * dt).min(duration)).collect()
    }

    pub fn duration_s(&self) -> f64 {
        match &self.timing {
            Timing::Edges(segments) => segments.last().map_or(0.0, |s| s.t0 + s.profile.duration),
            Timing::Along(a) => a.profile.duration,
            Timing::Blended(b) => {
                b.crossings.last().copied().unwrap_or(0.0) + 0.5 * b.blends.last().copied().unwrap_or(0.0)
            }
        }
    }

    /// The state at time `t` (clamped to the trajectory).
    pub fn sample(&self, t: f64) -> State {
        let n = self.end.len();
        let rest = |q: Vec<f64>| State { q, velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        match &self.timing {
            Timing::Edges(segments) => {
                let Some(index) = segments.iter().rposition(|s| s.t0 <= t) else {
                    return rest(segments.first().map_or_else(|| self.end.clone(), |s| s.from.clone()));
                };
                let seg = &segments[index];
                if t >= seg.t0 + seg.profile.duration && index + 1 == segments.len() {
                    return rest(self.end.clone());
                }
                let (s, ds, dds) = seg.profile.at(t - seg.t0);
                State {
                    q: seg.from.iter().zip(&seg.delta).map(|(a, d)| a + s * d).collect(),
                    velocity: seg.delta.iter().map(|d| ds * d).collect(),
                    acceleration: seg.delta.iter().map(|d| dds * d).collect(),
                }
            }
            Timing::Blended(b) => {
                if t <= 0.0 {
                    return rest(b.waypoints[0].clone());
                }
                if t >= self.duration_s() {
                    return rest(self.end.clone());
                }
                let m = b.velocities.len();
                let zero = vec![0.0; n];
                for j in 0..=m {
                    let half = 0.5 * b.blends[j];
                    if half > 0.0 && (t - b.crossings[j]).abs() < half {
                        let before = if j == 0 { &zero } else { &b.velocities[j - 1] };
                        let after = if j == m { &zero } else { &b.velocities[j] };
                        let (dt, u, width) = (t - b.crossings[j], t - b.crossings[j] + half, b.blends[j]);
                        return State {
                            q: (0..n)
                                .map(|i| {
                                    b.waypoints[j][i] + before[i] * dt + (after[i] - before[i]) * u * u / (2.0 * width)
                                })
                                .collect(),
                            velocity: (0..n).map(|i| before[i] + (after[i] - before[i]) * u / width).collect(),
                            acceleration: (0..n).map(|i| (after[i] - before[i]) / width).collect(),
                        };
                    }
                }
                let k = b.crossings.partition_point(|c| *c <= t).saturating_sub(1).min(m - 1);
                let dt = t - b.crossings[k];
                State {
                    q: (0..n).map(|i| b.waypoints[k][i] + b.velocities[k][i] * dt).collect(),
                    velocity: b.velocities[k].clone(),
                    acceleration: zero,
                }
            }
            Timing::Along(a) => {
                if t <= 0.0 {
                    return rest(a.waypoints[0].clone());
                }
                if t >= a.profile.duration {
                    return rest(self.end.clone());
                }
                let (sigma, ds, dds) = a.profile.at(t);
                let k = a.breaks.partition_point(|b| *b <= sigma).saturating_sub(1).min(a.deltas.len() - 1);
                let width = a.breaks[k + 1] - a.breaks[k];
                let u = ((sigma - a.breaks[k]) / width).clamp(0.0, 1.0);
                let delta = &a.deltas[k];
                State {
                    q: a.waypoints[k].iter().zip(delta).map(|(q, d)| q + u * d).collect(),
                    velocity: delta.iter().map(|d| d / width * ds).collect(),
                    acceleration: delta.iter().map(|d| d / width * dds).collect(),
                }
            }
        }
    }

    /// For a blended trajectory, the inner waypoint whose rounded corner is under way at time
    /// `t`: the only places where the motion leaves its path. `None` elsewhere, and for the
    /// other timings, which never leave their paths.
    pub fn corner_at(&self, t: f64) -> Option<&[f64]> {
        let Timing::Blended(b) = &self.timing else { return None };
        let m = b.waypoints.len().checked_sub(1)?;
        (1..m).find(|&k| (t - b.crossings[k]).abs() <= 0.5 * b.blends[k]).map(|k| b.waypoints[k].as_slice())
    }

    /// The waypoints with the times the trajectory passes them.
    pub fn waypoints(&self) -> Vec<(f64, Vec<f64>)> {
        let mut out: Vec<(f64, Vec<f64>)> = match &self.timing {
            Timing::Edges(segments) => segments.iter().map(|s| (s.t0, s.from.clone())).collect(),
            Timing::Along(a) => {
                a.waypoints.iter().zip(&a.breaks).map(|(q, b)| (time_of(&a.profile, *b), q.clone())).collect()
            }
            // The motion passes near, not through, the inner waypoints.
            Timing::Blended(b) => vec![(0.0, b.waypoints[0].clone())],
        };
        out.push((self.duration_s(), self.end.clone()));
        out
    }
}

/// How long a blend that changes the velocity by `change` must last under `limits`.
fn blend_time(change: &[f64], limits: &MotionLimits) -> f64 {
    let mut t = change[0].hypot(change[1]) / limits.base_acceleration.0;
    t = t.max(change[2].abs() / limits.base_acceleration.1);
    for (k, c) in change.iter().enumerate().skip(3) {
        t = t.max(c.abs() / limits.acceleration[k - 3]);
    }
    if t.is_finite() { t } else { 0.0 }
}

/// The time at which `profile` reaches `sigma` (bisection; s is monotone).
fn time_of(profile: &Profile, sigma: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, profile.duration);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if profile.at(mid).0 < sigma {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
