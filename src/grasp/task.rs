//! The probabilistic model of satisfying task constraints, thesis section 3.7.2.
//!
//! The task constraints T of a step are planes (eq. 3.6), each given by the outward normal
//! n_p of a task-relevant face of the object: the face it rests on before the grasp, the face
//! it will rest on or be mated with after it, and any face the user asks to keep free. A grasp
//! that covers such a face fails the task, so it is scored by how far its closing line and its
//! approach direction stay from that face's normal.
//!
//! Reading of the thesis: angles are between the plane's outward normal and the grasp's
//! directions. Approaching along the outward normal (θ_ap = 0) means coming from the opposite
//! side, away from the face, and scores highest; closing along the normal (θ_cp = 0) puts a
//! finger on the face and scores zero. With this reading the thesis's verification cases
//! (fig. 3.18 and 3.19) come out as printed; the tests below check them.

use crate::geom::{Dir3, angle_between, angle_between_lines};
use std::f64::consts::PI;

/// The P(C=1|u,t) a grasp must exceed to count as satisfying a step with `n_planes` task
/// planes: ((n - 1) + max(ω1, ω2)) / n.
///
/// LANGUAGE.md asks for "the threshold for that step's task-constraint planes"; the thesis
/// gives none. This one has a guarantee: a grasp that blocks a plane outright (a finger on the
/// face, θ_cp = 0, or an approach through it, θ_ap = π) scores at most max(ω1, ω2) on that
/// plane and at most 1 on the others, so it never passes. For one plane and equal weights the
/// threshold is 0.5, for two 0.75, for three 0.83.
pub fn threshold(n_planes: usize, weights: TaskWeights) -> f64 {
    if n_planes == 0 {
        return 0.0;
    }
    let n = n_planes as f64;
    (n - 1.0 + weights.closing().max(weights.approach())) / n
}

/// The grasp of `grasps` with the highest P(C=1|u,t) for the task planes `planes` (eq. 3.7),
/// by its index, and its score; `None` when there are no grasps. A step's task constraints
/// are met when its score is above [`threshold`] (LANGUAGE.md rule 7).
pub fn best(grasps: &[super::Grasp], planes: &[Dir3], weights: TaskWeights) -> Option<(usize, TaskScore)> {
    grasps
        .iter()
        .map(|g| score(&g.closing, &g.approach, planes, weights))
        .enumerate()
        .max_by(|a, b| a.1.p.total_cmp(&b.1.p))
}

/// The weights ω1 (closing term) and ω2 (approach term) of eq. 3.7, which sum to one (eq.
/// 3.8). The thesis gives no values; equal weights are the neutral choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskWeights {
    closing: f64,
    approach: f64,
}

impl TaskWeights {
    /// Weights with ω1 = `closing` and ω2 = 1 - ω1 (eq. 3.8). `closing` is clamped to [0, 1].
    pub fn with_closing_weight(closing: f64) -> Self {
        let closing = if closing.is_finite() { closing.clamp(0.0, 1.0) } else { 0.5 };
        TaskWeights { closing, approach: 1.0 - closing }
    }

    pub fn closing(&self) -> f64 {
        self.closing
    }

    pub fn approach(&self) -> f64 {
        self.approach
    }
}

impl Default for TaskWeights {
    fn default() -> Self {
        TaskWeights::with_closing_weight(0.5)
    }
}

/// P(C=1|u,t) of one grasp with its two terms, each averaged over the planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskScore {
    /// P(C=1|u,t), eq. 3.7.
    pub p: f64,
    /// Mean of P1 (eq. 3.9, closing direction) over the planes.
    pub closing: f64,
    /// Mean of P2 (eq. 3.10, approach direction) over the planes.
    pub approach: f64,
}

/// P1 of eq. 3.9: 4/π² · θ_cp², with θ_cp the angle between the plane normal and the closing
/// line. The closing direction is a line (the fingers close from both sides), so θ_cp is
/// taken in [0, π/2], the range eq. 3.9 states; P1 then lies in [0, 1].
pub fn p_closing(plane_normal: &Dir3, closing: &Dir3) -> f64 {
    let theta = angle_between_lines(plane_normal, closing);
    4.0 / (PI * PI) * theta * theta
}

/// P2 of eq. 3.10 (printed there as a second "P1", a typo): (π² − θ_ap²)/π², with θ_ap the
/// angle between the plane normal and the approach direction, in [0, π]; P2 lies in [0, 1].
pub fn p_approach(plane_normal: &Dir3, approach: &Dir3) -> f64 {
    let theta = angle_between(plane_normal, approach);
    (PI * PI - theta * theta) / (PI * PI)
}

/// P(C=1|u,t) of eq. 3.7: the mean over the task planes of ω1·P1 + ω2·P2. With no planes there
/// is no constraint to violate and the probability is one.
pub fn score(closing: &Dir3, approach: &Dir3, planes: &[Dir3], weights: TaskWeights) -> TaskScore {
    if planes.is_empty() {
        return TaskScore { p: 1.0, closing: 1.0, approach: 1.0 };
    }
    let n = planes.len() as f64;
    let closing_mean = planes.iter().map(|p| p_closing(p, closing)).sum::<f64>() / n;
    let approach_mean = planes.iter().map(|p| p_approach(p, approach)).sum::<f64>() / n;
    TaskScore {
        p: weights.closing() * closing_mean + weights.approach() * approach_mean,
        closing: closing_mean,
        approach: approach_mean,
    }
}

/// The best (closing, approach) pair any grasp could have for these planes. Axis-aligned and
/// diagonal approaches are tried first (they make suggestions people can type); an even
/// sampling of the sphere (a Fibonacci lattice) replaces them only where it is clearly better.
/// Closing directions are swept about each approach. Used to tell users which grasp to add
/// when none of theirs passes.
pub fn best_possible(planes: &[Dir3], weights: TaskWeights) -> (Dir3, Dir3, TaskScore) {
    const LATTICE: usize = 600;
    const CLOSINGS: usize = 36;
    let mut round = Vec::new();
    for x in [-1.0, 0.0, 1.0] {
        for y in [-1.0, 0.0, 1.0] {
            for z in [-1.0, 0.0, 1.0] {
                if let Some(d) = Dir3::try_new(crate::geom::Vec3::new(x, y, z), 1e-9) {
                    round.push(d);
                }
            }
        }
    }
    // Axes before face diagonals before cube diagonals: the simplest of equal suggestions wins.
    round.sort_by_key(|d| d.iter().filter(|c| c.abs() > 1e-9).count());
    let golden = PI * (3.0 - 5f64.sqrt());
    let lattice = (0..LATTICE).map(|i| {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / LATTICE as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as f64;
        Dir3::new_normalize(crate::geom::Vec3::new(r * phi.cos(), r * phi.sin(), z))
    });
    let mut best: Option<(Dir3, Dir3, TaskScore)> = None;
    for (approach, margin) in round.into_iter().map(|d| (d, 0.0)).chain(lattice.map(|d| (d, 0.01))) {
        let u = crate::geom::perpendicular(&approach);
        let v = approach.cross(&u);
        for k in 0..CLOSINGS {
            let a = PI * k as f64 / CLOSINGS as f64;
            let closing = Dir3::new_normalize(u.into_inner() * a.cos() + v * a.sin());
            let s = score(&closing, &approach, planes, weights);
            if best.as_ref().is_none_or(|b| s.p > b.2.p + margin) {
                best = Some((closing, approach, s));
            }
        }
    }
    best.expect("at least one sample")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Pt3, Vec3};
    use crate::grasp::generate::{Axis, rotated_parallel};

    fn dir(x: f64, y: f64, z: f64) -> Dir3 {
        Dir3::new_normalize(Vec3::new(x, y, z))
    }

    /// The cube of section 3.7.3 and its grasps (fig. 3.17), 1° apart.
    fn cube_grasps() -> Vec<(Axis, f64, crate::grasp::Grasp)> {
        rotated_parallel(Pt3::origin(), |_| 0.05, 1f64.to_radians())
    }

    /// The best grasp for a set of planes: (axis, angle in rad, P).
    fn best(planes: &[Dir3]) -> Vec<(Axis, f64, f64)> {
        let scored: Vec<(Axis, f64, f64)> = cube_grasps()
            .into_iter()
            .map(|(axis, angle, g)| (axis, angle, score(&g.closing, &g.approach, planes, TaskWeights::default()).p))
            .collect();
        let max = scored.iter().map(|s| s.2).fold(f64::MIN, f64::max);
        scored.into_iter().filter(|s| s.2 > max - 1e-9).collect()
    }

    #[test]
    fn terms_span_zero_to_one() {
        let n = dir(0.0, 0.0, -1.0);
        assert!((p_closing(&n, &dir(1.0, 0.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!(p_closing(&n, &dir(0.0, 0.0, 1.0)).abs() < 1e-12);
        assert!(p_closing(&n, &dir(0.0, 0.0, -1.0)).abs() < 1e-12);
        assert!((p_approach(&n, &dir(0.0, 0.0, -1.0)) - 1.0).abs() < 1e-12);
        assert!(p_approach(&n, &dir(0.0, 0.0, 1.0)).abs() < 1e-12);
        assert!((p_approach(&n, &dir(1.0, 0.0, 0.0)) - 0.75).abs() < 1e-12);
    }

    /// Fig. 3.19a, case 1: only the table plane. The best grasps approach from the top: 1.57
    /// rad about the x-axis and 0 rad about the y-axis, as the thesis reports.
    #[test]
    fn figure_3_19_case_1_top_grasps_win() {
        let winners = best(&[dir(0.0, 0.0, -1.0)]);
        let mut found: Vec<(Axis, i64)> = winners.iter().map(|w| (w.0, w.1.to_degrees().round() as i64)).collect();
        found.sort();
        assert_eq!(found, vec![(Axis::X, 90), (Axis::Y, 0)]);
        assert!(winners.iter().all(|w| (w.2 - 1.0).abs() < 1e-9));
    }

    /// Case 2: two perpendicular planes. The best grasps approach at about 45 degrees.
    #[test]
    fn figure_3_19_case_2_diagonal_grasps_win() {
        let winners = best(&[dir(0.0, 0.0, -1.0), dir(0.0, -1.0, 0.0)]);
        for (axis, angle, _) in &winners {
            let g = cube_grasps().into_iter().find(|c| c.0 == *axis && (c.1 - angle).abs() < 1e-12).unwrap().2;
            let down = angle_between(&g.approach, &dir(0.0, 0.0, -1.0)).to_degrees();
            assert!((down - 45.0).abs() < 1.0, "{axis:?} {angle} approaches {down} deg from the vertical");
        }
        assert!(!winners.is_empty());
    }

    /// Case 3: two parallel planes (the faces at ±x). The best grasps approach along the
    /// planes and close parallel to them: neither face is touched.
    #[test]
    fn figure_3_19_case_3_grasps_parallel_to_both_planes_win() {
        let winners = best(&[dir(1.0, 0.0, 0.0), dir(-1.0, 0.0, 0.0)]);
        let cube = cube_grasps();
        assert!(!winners.is_empty());
        for (axis, angle, p) in &winners {
            let g = &cube.iter().find(|c| c.0 == *axis && (c.1 - angle).abs() < 1e-12).unwrap().2;
            assert!(g.approach.x.abs() < 1e-6, "approach {:?}", g.approach);
            assert!(g.closing.x.abs() < 1e-6);
            assert!((p - 0.875).abs() < 1e-9);
        }
    }

    /// Case 4: "an additional plane is added" to case 3, and the text says the top grasp wins;
    /// it does not say which plane. We take case 3's planes as two vertical faces (±x) and add
    /// the table (-z): the model as printed then puts the top grasp first (P = 0.917), as the
    /// thesis says.
    #[test]
    fn figure_3_19_case_4_with_the_table_added_the_top_grasp_wins() {
        let winners = best(&[dir(0.0, 0.0, -1.0), dir(1.0, 0.0, 0.0), dir(-1.0, 0.0, 0.0)]);
        let cube = cube_grasps();
        assert_eq!(winners.len(), 1);
        for (axis, angle, p) in &winners {
            let g = &cube.iter().find(|c| c.0 == *axis && (c.1 - angle).abs() < 1e-12).unwrap().2;
            assert!((g.approach.z + 1.0).abs() < 1e-6, "approach {:?}", g.approach);
            assert!((p - 11.0 / 12.0).abs() < 1e-9, "{p}");
        }
    }

    /// The other reading of cases 3 and 4, and a discrepancy with the text. If case 3's
    /// parallel planes are the top and bottom faces (±z), the best grasps approach
    /// horizontally, "from the left or from the right" as printed. Adding a side face (+y) to
    /// them, the model of eq. 3.7-3.10 as printed does not favour the top (the top face is a
    /// task plane, and approaching through it scores P2 = 0 on it): the single best grasp
    /// approaches along the added plane's outward normal, moving away from that face (θ_ap = 0
    /// to it). The text's "approaching from the top" holds only for the first reading. We
    /// keep the model as printed.
    #[test]
    fn figure_3_19_case_4_with_a_side_plane_added_the_model_approaches_along_it() {
        let horizontal = best(&[dir(0.0, 0.0, 1.0), dir(0.0, 0.0, -1.0)]);
        let cube = cube_grasps();
        let grasp =
            |axis: Axis, angle: f64| &cube.iter().find(|c| c.0 == axis && (c.1 - angle).abs() < 1e-12).unwrap().2;
        assert_eq!(horizontal.len(), 4);
        for (axis, angle, p) in &horizontal {
            assert!(grasp(*axis, *angle).approach.z.abs() < 1e-6);
            assert!((p - 0.875).abs() < 1e-9);
        }
        let winners = best(&[dir(0.0, 0.0, 1.0), dir(0.0, 0.0, -1.0), dir(0.0, 1.0, 0.0)]);
        assert_eq!(winners.len(), 1);
        let (axis, angle, p) = winners[0];
        let g = grasp(axis, angle);
        assert!((g.approach.y - 1.0).abs() < 1e-6, "approach {:?}", g.approach);
        assert!((p - 11.0 / 12.0).abs() < 1e-9, "{p}");
    }

    /// A grasp that blocks one plane outright never passes, however good it is elsewhere.
    #[test]
    fn blocking_a_plane_never_passes_the_threshold() {
        let planes = [dir(0.0, 0.0, -1.0), dir(0.0, 1.0, 0.0), dir(1.0, 0.0, 0.0)];
        for w in [0.5, 0.3, 0.8] {
            let weights = TaskWeights::with_closing_weight(w);
            let t = threshold(planes.len(), weights);
            // Approach through the first plane, ideal for the others where possible.
            let through = score(
                &dir(0.0, 1.0, 0.0).cross(&dir(1.0, 0.0, 0.0)).try_normalize(1e-9).map(Dir3::new_unchecked).unwrap(),
                &dir(0.0, 0.0, 1.0),
                &planes,
                weights,
            );
            assert!(through.p <= t + 1e-12, "w={w}: {} > {t}", through.p);
            // Close along the second plane's normal.
            let finger = score(&dir(0.0, 1.0, 0.0), &dir(0.0, 0.0, -1.0), &planes, weights);
            assert!(finger.p <= t + 1e-12);
        }
        assert!((threshold(1, TaskWeights::default()) - 0.5).abs() < 1e-12);
        assert!((threshold(2, TaskWeights::default()) - 0.75).abs() < 1e-12);
    }

    #[test]
    fn best_possible_finds_the_top_grasp_for_the_table_plane() {
        let (closing, approach, s) = best_possible(&[dir(0.0, 0.0, -1.0)], TaskWeights::default());
        assert!(s.p > 0.99, "{s:?}");
        assert!(approach.z < -0.99);
        assert!(closing.z.abs() < 0.1);
    }

    #[test]
    fn weights_sum_to_one_and_no_planes_is_certain() {
        let w = TaskWeights::with_closing_weight(0.3);
        assert!((w.closing() + w.approach() - 1.0).abs() < 1e-12);
        assert_eq!(TaskWeights::with_closing_weight(f64::NAN), TaskWeights::default());
        let s = score(&dir(1.0, 0.0, 0.0), &dir(0.0, 0.0, -1.0), &[], w);
        assert_eq!(s.p, 1.0);
    }
}
