//! Costs that IK lowers in the null space of the task (xi of thesis eq. 3.5): joint-limit
//! avoidance (eq. 5.10), manipulability (eq. 5.11), a point on a camera's optical axis
//! (section 3.6, for Plan platform locations), and the base inside a region.

use crate::geom::Vec3;
use crate::geom::{Iso3, Pt3};
use crate::robot::{Attachment, ChainFrames, WholeBodyChain, manipulability};
use nalgebra::{DMatrix, Matrix6, Vector6};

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
/// arm (eq. 3.2), so that lowering the cost raises M.
///
/// The thesis takes dM/dq numerically; here it is the closed form, one Jacobian where forward
/// differences need one per joint (and exact where they are off by the step). With
/// A = J J^T and B = A^-1 J, dM/dq_i = M sum_j <B_j, dJ_j/dq_i>, and a geometric Jacobian's
/// columns J_j = (v_j, w_j) move with joint i as follows: a revolute joint at or before j
/// turns the column with it, (z_i x v_j, z_i x w_j); a later joint, revolute or prismatic,
/// moves only the tip, by its own v_i, which changes v_j of a revolute j by z_j x v_i; a
/// prismatic joint at or before j changes nothing.
pub struct Manipulability {
    pub weight: f64,
}

impl Cost for Manipulability {
    fn value(&self, chain: &WholeBodyChain, _: &[f64], frames: &ChainFrames) -> f64 {
        let mut j = DMatrix::zeros(6, chain.dof());
        chain.jacobian_into(frames, &mut j);
        -self.weight * manipulability(&j.columns(3, chain.dof() - 3).into_owned())
    }

    /// Over the arm joints only: the base moves the arm's Jacobian columns rigidly (a
    /// translation and a turn about the vertical), which leaves det(J J^T) unchanged, so its
    /// derivatives along x, y and theta are zero. At a singular configuration (J J^T not
    /// positive definite, always so for an arm of fewer than six joints) M is zero and so is
    /// what this adds.
    fn gradient(&self, chain: &WholeBodyChain, _: &[f64], frames: &ChainFrames, grad: &mut [f64]) {
        let n = chain.dof();
        if n < 3 + 6 {
            return;
        }
        let mut jacobian = DMatrix::zeros(6, n);
        chain.jacobian_into(frames, &mut jacobian);
        let column = |k: usize| -> (Vec3, Vec3) {
            let c = jacobian.column(k);
            (Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
        };
        let mut a = Matrix6::<f64>::zeros();
        for k in 3..n {
            let c = jacobian.fixed_view::<6, 1>(0, k);
            a += c * c.transpose();
        }
        let Some(cholesky) = a.cholesky() else { return };
        let m = cholesky.l_dirty().diagonal().iter().product::<f64>();
        if !(m > 0.0 && m.is_finite()) {
            return;
        }
        let b: Vec<(Vec3, Vec3)> = (3..n)
            .map(|k| {
                let y = cholesky.solve(&Vector6::from_column_slice(jacobian.column(k).as_slice()));
                (Vec3::new(y[0], y[1], y[2]), Vec3::new(y[3], y[4], y[5]))
            })
            .collect();
        let revolute = |k: usize| !chain.is_prismatic(k);
        for (i, g) in grad.iter_mut().enumerate().take(n).skip(3) {
            let (v_i, _) = column(i);
            let z_i = frames.axes[i];
            let mut sum = 0.0;
            for (j, (bv, bw)) in (3..n).zip(&b) {
                let (v_j, w_j) = column(j);
                sum += if j >= i {
                    if revolute(i) { bv.dot(&z_i.cross(&v_j)) + bw.dot(&z_i.cross(&w_j)) } else { 0.0 }
                } else if revolute(j) {
                    bv.dot(&frames.axes[j].cross(&v_i))
                } else {
                    0.0
                };
            }
            *g -= self.weight * m * sum;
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

impl CameraAxis {
    fn cost_at(&self, world_from_frame: &Iso3) -> f64 {
        let camera: Iso3 = world_from_frame * self.attachment.offset;
        let local = camera.inverse_transform_point(&self.point);
        // Behind the camera counts as far off the axis.
        let off_axis = local.x * local.x + local.y * local.y;
        let behind = if local.z < 0.0 { local.z * local.z } else { 0.0 };
        self.weight * (off_axis + behind)
    }
}

impl Cost for CameraAxis {
    fn value(&self, _: &WholeBodyChain, _: &[f64], frames: &ChainFrames) -> f64 {
        self.cost_at(&frames.after[self.attachment.after - 1])
    }

    /// Central differences, as the default, over the coordinates that move the camera only:
    /// those after its attachment leave the cost as it is.
    fn gradient(&self, chain: &WholeBodyChain, q: &[f64], _: &ChainFrames, grad: &mut [f64]) {
        let h = 1e-6;
        let after = self.attachment.after;
        let mut probe = q.to_vec();
        for i in 0..after.min(q.len()) {
            probe[i] = q[i] + h;
            let plus = self.cost_at(&chain.frame_after(&probe, after));
            probe[i] = q[i] - h;
            let minus = self.cost_at(&chain.frame_after(&probe, after));
            probe[i] = q[i];
            grad[i] += (plus - minus) / (2.0 * h);
        }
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
