//! Costs that IK lowers in the null space of the task (xi of thesis eq. 3.5): joint-limit
//! avoidance (eq. 5.10), manipulability (eq. 5.11), a point on a camera's optical axis
//! (section 3.6, for Plan platform locations), and the base inside a region.

use crate::geom::{Iso3, Pt3};
use crate::robot::{Attachment, ChainFrames, WholeBodyChain, manipulability};

/// A cost of the whole-body configuration. `gradient` adds dC/dq into `grad`.
pub trait Cost {
    fn value(&self, chain: &WholeBodyChain, q: &[f64], frames: &ChainFrames) -> f64;

    /// Adds the gradient; by default by central differences of `value`.
    fn gradient(&self, chain: &WholeBodyChain, q: &[f64], _frames: &ChainFrames, grad: &mut [f64]) {
        let h = 1e-6;
        let mut probe = q.to_vec();
        let mut frames = ChainFrames::with_capacity(q.len());
        for i in 0..q.len() {
            probe[i] = q[i] + h;
            chain.frames_into(&probe, &mut frames);
            let plus = self.value(chain, &probe, &frames);
            probe[i] = q[i] - h;
            chain.frames_into(&probe, &mut frames);
            let minus = self.value(chain, &probe, &frames);
            probe[i] = q[i];
            grad[i] += (plus - minus) / (2.0 * h);
        }
    }
}

/// Thesis eq. 5.10: E(Q_i) = alpha * [Q_i - (Q_max - Q_soft)]^2 once a joint comes within
/// `soft_fraction` of its range of the upper limit, and the mirror image near the lower
/// limit (the thesis writes only the upper side; a cost on one side would push joints into
/// the other limit). Zero in between.
pub struct JointLimitAvoidance {
    pub alpha: f64,
    pub soft_fraction: f64,
}

impl JointLimitAvoidance {
    fn terms(&self, chain: &WholeBodyChain, i: usize, qi: f64) -> (f64, f64) {
        let l = chain.limits(i);
        if !(l.lower.is_finite() && l.upper.is_finite()) {
            return (0.0, 0.0);
        }
        let soft = self.soft_fraction * (l.upper - l.lower);
        let (high, low) = (l.upper - soft, l.lower + soft);
        if qi > high {
            (self.alpha * (qi - high).powi(2), 2.0 * self.alpha * (qi - high))
        } else if qi < low {
            (self.alpha * (qi - low).powi(2), 2.0 * self.alpha * (qi - low))
        } else {
            (0.0, 0.0)
        }
    }
}

impl Cost for JointLimitAvoidance {
    fn value(&self, chain: &WholeBodyChain, q: &[f64], _: &ChainFrames) -> f64 {
        q.iter().enumerate().map(|(i, &qi)| self.terms(chain, i, qi).0).sum()
    }

    fn gradient(&self, chain: &WholeBodyChain, q: &[f64], _: &ChainFrames, grad: &mut [f64]) {
        for (i, &qi) in q.iter().enumerate() {
            grad[i] += self.terms(chain, i, qi).1;
        }
    }
}

/// Singularity avoidance, thesis eq. 5.11: cost -weight * M(q), M the manipulability of the
/// arm (eq. 3.2), so that lowering the cost raises M. Its gradient dM/dq is numeric, as the
/// thesis does.
pub struct Manipulability {
    pub weight: f64,
}

impl Cost for Manipulability {
    fn value(&self, chain: &WholeBodyChain, q: &[f64], _: &ChainFrames) -> f64 {
        let j = chain.jacobian(q);
        -self.weight * manipulability(&j.columns(3, chain.dof() - 3).into_owned())
    }

    /// Forward differences over the arm joints only: the base moves the arm's Jacobian
    /// columns rigidly (a translation and a turn about the vertical), which leaves
    /// det(J J^T) unchanged, so its derivatives along x, y and theta are zero. A null-space
    /// step needs a direction, not the last digit, so one-sided differences do.
    fn gradient(&self, chain: &WholeBodyChain, q: &[f64], frames: &ChainFrames, grad: &mut [f64]) {
        let h = 1e-6;
        let here = self.value(chain, q, frames);
        let mut probe = q.to_vec();
        for i in 3..q.len() {
            probe[i] = q[i] + h;
            grad[i] += (self.value(chain, &probe, frames) - here) / h;
            probe[i] = q[i];
        }
    }
}

/// Section 3.6: the squared distance of a world point from a camera's optical axis (the z
/// axis of its optical frame), so that the point comes into view. The camera rides on the
/// chain at `attachment` (see [`WholeBodyChain::attachment`]).
pub struct CameraAxis {
    pub attachment: Attachment,
    pub point: Pt3,
    pub weight: f64,
}

impl Cost for CameraAxis {
    fn value(&self, chain: &WholeBodyChain, _: &[f64], frames: &ChainFrames) -> f64 {
        let camera: Iso3 = chain.attached_pose(frames, &self.attachment);
        let local = camera.inverse_transform_point(&self.point);
        // Behind the camera counts as far off the axis.
        let off_axis = local.x * local.x + local.y * local.y;
        let behind = if local.z < 0.0 { local.z * local.z } else { 0.0 };
        self.weight * (off_axis + behind)
    }
}

/// Draws the base toward a pose (x, y, theta): weight * |h(q) - base|^2, the square of eq.
/// 3.1's objective, theta wrapped. Used to find the place configuration nearest a pick
/// configuration.
pub struct BaseNear {
    pub base: [f64; 3],
    pub weight: f64,
}

impl BaseNear {
    fn delta(&self, q: &[f64]) -> [f64; 3] {
        let dtheta = crate::geom::wrap_angle(q[2] - self.base[2]);
        [q[0] - self.base[0], q[1] - self.base[1], dtheta]
    }
}

impl Cost for BaseNear {
    fn value(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames) -> f64 {
        self.weight * self.delta(q).iter().map(|d| d * d).sum::<f64>()
    }

    fn gradient(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames, grad: &mut [f64]) {
        for (g, d) in grad.iter_mut().zip(self.delta(q)) {
            *g += 2.0 * self.weight * d;
        }
    }
}

/// Keeps the base within `radius_m` of `center_xy` (a cost that grows quadratically outside).
pub struct BaseRegion {
    pub center_xy: [f64; 2],
    pub radius_m: f64,
    pub weight: f64,
}

impl Cost for BaseRegion {
    fn value(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames) -> f64 {
        let d = ((q[0] - self.center_xy[0]).powi(2) + (q[1] - self.center_xy[1]).powi(2)).sqrt();
        self.weight * (d - self.radius_m).max(0.0).powi(2)
    }

    fn gradient(&self, _: &WholeBodyChain, q: &[f64], _: &ChainFrames, grad: &mut [f64]) {
        let (dx, dy) = (q[0] - self.center_xy[0], q[1] - self.center_xy[1]);
        let d = (dx * dx + dy * dy).sqrt();
        if d > self.radius_m && d > 1e-12 {
            let g = 2.0 * self.weight * (d - self.radius_m) / d;
            grad[0] += g * dx;
            grad[1] += g * dy;
        }
    }
}
