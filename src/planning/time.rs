//! Time parameterization: a path becomes a trajectory that respects every coordinate's
//! velocity and acceleration limits, with all coordinates synchronized.
//!
//! Each edge is run on one trapezoidal profile s(t) from 0 to 1 (accelerate, coast,
//! decelerate), scaled to the slowest coordinate, and the motion stops at every waypoint. After
//! shortcutting a path has few waypoints, so stopping costs little, and every limit holds by
//! construction: |dq_i/dt| = |Δq_i| s' and |d²q_i/dt²| = |Δq_i| s''. The base's x and y share
//! one translational speed limit (the norm of the two), its yaw has its own.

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

/// One edge on its trapezoidal profile.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    t0: f64,
    duration: f64,
    from: Vec<f64>,
    delta: Vec<f64>,
    /// Peak of s' and the magnitude of s''.
    speed: f64,
    accel: f64,
    /// Time spent accelerating (and decelerating).
    ramp: f64,
}

impl Segment {
    /// s, s' and s'' at time `t` into the segment.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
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

/// A timed trajectory of the whole-body chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    segments: Vec<Segment>,
    end: Vec<f64>,
}

/// A sample of a trajectory: position, velocity and acceleration of every coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

impl Trajectory {
    /// Times `path` under `limits`.
    pub fn from_path(space: &Space, path: &Path, limits: &MotionLimits) -> Trajectory {
        let n = space.dof();
        let mut segments = Vec::new();
        let mut t = 0.0;
        for pair in path.waypoints.windows(2) {
            let mut delta = vec![0.0; n];
            space.difference(&pair[0], &pair[1], &mut delta);
            // The largest s' and s'' every coordinate allows.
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
            if !speed.is_finite() {
                continue; // A zero-length edge takes no time.
            }
            let (ramp, duration, speed) = if !accel.is_finite() {
                (0.0, 1.0 / speed, speed)
            } else if speed * speed / accel >= 1.0 {
                // Never reaches full speed: accelerate half way, decelerate the other half.
                let ramp = (1.0 / accel).sqrt();
                (ramp, 2.0 * ramp, accel * ramp)
            } else {
                let ramp = speed / accel;
                (ramp, 2.0 * ramp + (1.0 - speed * ramp) / speed, speed)
            };
            segments.push(Segment {
                t0: t,
                duration,
                from: pair[0].clone(),
                delta,
                speed,
                accel: if accel.is_finite() { accel } else { 0.0 },
                ramp,
            });
            t += duration;
        }
        let end = path.waypoints.last().cloned().unwrap_or_default();
        Trajectory { segments, end }
    }

    pub fn duration_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.t0 + s.duration)
    }

    /// The state at time `t` (clamped to the trajectory).
    pub fn sample(&self, t: f64) -> State {
        let n = self.end.len();
        let Some(index) = self.segments.iter().rposition(|s| s.t0 <= t) else {
            let q = self.segments.first().map_or_else(|| self.end.clone(), |s| s.from.clone());
            return State { q, velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        };
        let seg = &self.segments[index];
        if t >= seg.t0 + seg.duration && index + 1 == self.segments.len() {
            return State { q: self.end.clone(), velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        }
        let (s, ds, dds) = seg.profile(t - seg.t0);
        State {
            q: seg.from.iter().zip(&seg.delta).map(|(a, d)| a + s * d).collect(),
            velocity: seg.delta.iter().map(|d| ds * d).collect(),
            acceleration: seg.delta.iter().map(|d| dds * d).collect(),
        }
    }

    /// The waypoints with the times the trajectory passes them.
    pub fn waypoints(&self) -> Vec<(f64, Vec<f64>)> {
        let mut out: Vec<(f64, Vec<f64>)> = self.segments.iter().map(|s| (s.t0, s.from.clone())).collect();
        out.push((self.duration_s(), self.end.clone()));
        out
    }
}
