//! Conditional grasp success models P(S|x, g): how likely a gripper configuration succeeds
//! for a known object state (thesis section 4.4). Marginalized over a posterior of x with
//! [`crate::bayes`], they give the marginal success probability of eq. 4.1.

use crate::bayes::{Posterior, maximize};

/// The 1-D grasping problem of section 4.4.2 (fig. 4.5): a rigid object of width `w` at
/// position x on a line, a parallel gripper with opening u1 in [0, u1_max] centred at u2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParallelGripper1d {
    pub object_width_m: f64,
    pub max_opening_m: f64,
}

impl ParallelGripper1d {
    /// The fingertip positions (c_left, c_right) of eq. 4.3.
    pub fn fingertips(u1: f64, u2: f64) -> (f64, f64) {
        (u2 - 0.5 * u1, u2 + 0.5 * u1)
    }

    /// d_max = 0.5 (u1_max - w): the largest displacement of the object the gripper can
    /// absorb while closing.
    pub fn max_displacement_m(&self) -> f64 {
        0.5 * (self.max_opening_m - self.object_width_m)
    }

    /// P(S|x, u) of eq. 4.4: zero when a fingertip lands on the object (the fingertips must
    /// bracket it: c_left < x - w/2 and c_right > x + w/2) or the opening is out of range;
    /// otherwise 1 - d/d_max with d = |u2 - x| the displacement closing causes. Clamped at
    /// zero, since eq. 4.4 read literally goes negative beyond d_max.
    pub fn p_success(&self, x: f64, u1: f64, u2: f64) -> f64 {
        if !(0.0..=self.max_opening_m).contains(&u1) {
            return 0.0;
        }
        let (left, right) = Self::fingertips(u1, u2);
        let half = 0.5 * self.object_width_m;
        if !(left < x - half && right > x + half) {
            return 0.0;
        }
        let d_max = self.max_displacement_m();
        if d_max <= 0.0 {
            return 0.0;
        }
        (1.0 - (u2 - x).abs() / d_max).max(0.0)
    }

    /// The marginal success P(S) of eq. 4.1 for the pre-touch configuration (u1, u2): eq. 4.4
    /// integrated over the posterior of the object's position.
    pub fn marginal_success(&self, posterior: &dyn Posterior<f64>, u1: f64, u2: f64) -> f64 {
        posterior.expect(&mut |&x| self.p_success(x, u1, u2))
    }

    /// The best pre-touch configuration (eq. 4.2) on a grid of `steps` + 1 openings over [0,
    /// u1_max] and `steps` + 1 positions over `u2_range`: (u1, u2, P(S)).
    pub fn best_pre_touch(
        &self,
        posterior: &dyn Posterior<f64>,
        u2_range: (f64, f64),
        steps: usize,
    ) -> (f64, f64, f64) {
        let steps = steps.max(1);
        let at = |lo: f64, hi: f64, i: usize| lo + (hi - lo) * i as f64 / steps as f64;
        let grid = (0..=steps).flat_map(|i| (0..=steps).map(move |j| (i, j)));
        let ((i, j), p) = maximize(grid, |&(i, j)| {
            self.marginal_success(posterior, at(0.0, self.max_opening_m, i), at(u2_range.0, u2_range.1, j))
        })
        .unwrap_or(((0, 0), 0.0));
        (at(0.0, self.max_opening_m, i), at(u2_range.0, u2_range.1, j), p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRIPPER: ParallelGripper1d = ParallelGripper1d { object_width_m: 0.2, max_opening_m: 0.4 };

    #[test]
    fn centred_and_wide_open_is_certain() {
        assert_eq!(GRIPPER.p_success(0.0, 0.4, 0.0), 1.0);
        assert!((GRIPPER.max_displacement_m() - 0.1).abs() < 1e-15);
    }

    #[test]
    fn fingertips_on_the_object_fail() {
        // Opening narrower than the object.
        assert_eq!(GRIPPER.p_success(0.0, 0.19, 0.0), 0.0);
        // Wide open but off to the side: the right fingertip lands inside.
        assert_eq!(GRIPPER.p_success(0.0, 0.4, -0.15), 0.0);
        // Beyond the opening range.
        assert_eq!(GRIPPER.p_success(0.0, 0.5, 0.0), 0.0);
    }

    #[test]
    fn success_falls_linearly_with_displacement() {
        let p = GRIPPER.p_success(0.05, 0.4, 0.0);
        assert!((p - 0.5).abs() < 1e-12, "{p}");
        assert!(GRIPPER.p_success(0.02, 0.4, 0.0) > GRIPPER.p_success(0.04, 0.4, 0.0));
    }
}
