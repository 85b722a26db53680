//! Ranking a grasp set under a step's task constraints (thesis section 3.7): every grasp is
//! scored by P(C=1|u,t) (eq. 3.7-3.10), the objective of eq. 2.11, and sorted best first, so
//! that the expensive checks (IK, collisions) run on the most promising grasps first.

use super::Grasp;
use super::task::{self, TaskScore, TaskWeights};
use crate::bayes::Objective;
use crate::geom::Dir3;

/// The objective grasp ranking maximizes (known objects, force closure given).
pub const OBJECTIVE: Objective = Objective::TaskSatisfaction;

/// One grasp of a set with its score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranked {
    /// Index into the grasp set.
    pub index: usize,
    pub score: TaskScore,
    /// Whether the score is above the step's threshold (see [`task::threshold`]).
    pub passes: bool,
}

/// Every grasp scored and sorted by P(C=1|u,t), best first; equal scores keep the set's order.
pub fn rank(grasps: &[Grasp], planes: &[Dir3], weights: TaskWeights) -> Vec<Ranked> {
    let threshold = task::threshold(planes.len(), weights);
    let mut ranked: Vec<Ranked> = grasps
        .iter()
        .enumerate()
        .map(|(index, g)| {
            let score = task::score(&g.closing, &g.approach, planes, weights);
            Ranked { index, score, passes: score.p > threshold }
        })
        .collect();
    ranked.sort_by(|a, b| b.score.p.total_cmp(&a.score.p).then(a.index.cmp(&b.index)));
    ranked
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Pt3, Vec3};

    fn grasp(approach: [f64; 3], closing: [f64; 3]) -> Grasp {
        Grasp {
            position: Pt3::origin(),
            approach: Dir3::new_normalize(Vec3::from(approach)),
            closing: Dir3::new_normalize(Vec3::from(closing)),
            width_m: 0.05,
        }
    }

    #[test]
    fn the_top_grasp_ranks_first_on_a_table() {
        let grasps = [
            grasp([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            grasp([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
            grasp([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ];
        let table = [Dir3::new_normalize(Vec3::new(0.0, 0.0, -1.0))];
        let ranked = rank(&grasps, &table, TaskWeights::default());
        assert_eq!(ranked.iter().map(|r| r.index).collect::<Vec<_>>(), vec![1, 0, 2]);
        assert!(ranked[0].passes && ranked[1].passes && !ranked[2].passes);
        assert!(ranked.windows(2).all(|w| w[0].score.p >= w[1].score.p));
    }

    #[test]
    fn ties_keep_the_order_of_the_set() {
        let grasps = [grasp([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]), grasp([0.0, 0.0, -1.0], [0.0, 1.0, 0.0])];
        let ranked = rank(&grasps, &[Dir3::new_normalize(Vec3::new(0.0, 0.0, -1.0))], TaskWeights::default());
        assert_eq!(ranked.iter().map(|r| r.index).collect::<Vec<_>>(), vec![0, 1]);
    }
}
