//! The eigengrasp posture parametrization of thesis section 4.6.1 (Alg. 3, eq. 4.18).
//!
//! A gripper's actuated joints are organized in groups (one per finger, plus one for coupled
//! joints such as the SDH's knuckle), and each grasp type t names an opening posture P_b and a
//! closing posture P_e. Alg. 3 builds the d x n_g eigengrasp matrix M_t whose column i moves
//! the joints of group i from P_b towards P_e; eq. 4.18 gives the posture
//!
//! ```text
//! j = M · α + P_b,   α ∈ [0, 1]^n_g
//! ```
//!
//! one α_i per group, so α = 0 gives P_b and α = 1 gives P_e, and each group closes on its own.
//!
//! Readings of the thesis:
//! - Alg. 3 as printed advances the row offset by n_g (line 13, `r = r + n_g`) after each group,
//!   which for the SDH (n_g = 4, d = 7) puts the second group's rows at 5 and 6 and the third
//!   group's past the matrix. The sound version advances it by the group's size, `|J[i]|`, so that
//!   the row is the joint's own index k, the same index that reads `P_b[k]` and `P_e[k]`. Here the
//!   row is looked up as the joint's position in `gripper.joints`, which is that version when
//!   the groups list the joints in order, and stays right when they do not.
//! - Alg. 3 assumes the groups partition the joints: a joint in no group would stay at P_b for
//!   every α (α = 1 would not give P_e), one in two groups would be written twice. Both are
//!   rejected. A sidecar without `groups` means one group holding every joint (one parameter
//!   closes the whole hand, as a parallel gripper does).
//! - α outside [0, 1] leaves the range the thesis defines; [`Eigengrasp::posture`] rejects it
//!   and [`Eigengrasp::posture_clamped`] clamps it (for searches that step past the ends).
//!   Within [0, 1] every joint lies between its P_b and P_e, so within its URDF limits
//!   whenever the two postures are (the robot loader checks that).

use crate::robot::{GraspType, Gripper, JointId};
use nalgebra::DMatrix;

/// Why an eigengrasp cannot be built or a posture cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EigengraspError {
    #[error("the gripper has no grasp type `{0}`")]
    UnknownGraspType(String),
    #[error("grasp type `{name}` has {open} open and {close} close positions for {joints} gripper joints")]
    PostureLength { name: String, open: usize, close: usize, joints: usize },
    #[error("grasp type `{name}` has a position that is not a finite number for `gripper.joints[{index}]`")]
    NonFinitePosture { name: String, index: usize },
    #[error("eigengrasp group {group} is empty")]
    EmptyGroup { group: usize },
    #[error("eigengrasp group {group} has a joint that is not in `gripper.joints`")]
    UnknownJoint { group: usize, joint: JointId },
    #[error("`gripper.joints[{index}]` is in no eigengrasp group")]
    Ungrouped { index: usize },
    #[error("`gripper.joints[{index}]` is in eigengrasp groups {first} and {second}")]
    GroupedTwice { index: usize, first: usize, second: usize },
    #[error("alpha has {got} values for {groups} eigengrasp groups")]
    AlphaLength { got: usize, groups: usize },
    #[error("alpha[{index}] is {value}, not a number in [0, 1]")]
    AlphaOutOfRange { index: usize, value: f64 },
    #[error("alpha[{index}] is not a number")]
    AlphaNotANumber { index: usize },
}

/// The eigengrasp of one grasp type of one gripper: M_t of Alg. 3 and the postures it spans.
///
/// Rows are the gripper's actuated joints in the order of `gripper.joints` (the order of P_b
/// and P_e); columns are the groups in the order of `gripper.groups`.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigengrasp {
    grasp_type: String,
    joints: Vec<JointId>,
    /// P_b, per row.
    open: Vec<f64>,
    /// P_e, per row.
    close: Vec<f64>,
    /// The column (group) of each row; the row's only non-zero entry in M.
    group_of_row: Vec<usize>,
    /// M_t, d x n_g.
    matrix: DMatrix<f64>,
}

impl Eigengrasp {
    /// M_t of Alg. 3 for the grasp type named `name`.
    pub fn of_type(gripper: &Gripper, name: &str) -> Result<Self, EigengraspError> {
        let grasp_type = gripper
            .types
            .iter()
            .find(|t| t.name == name)
            .ok_or_else(|| EigengraspError::UnknownGraspType(name.to_string()))?;
        Eigengrasp::try_new(gripper, grasp_type)
    }

    /// M_t of Alg. 3 (with the row advanced by the group's size, see the module doc) for
    /// `grasp_type`, whose postures give one position per joint of `gripper.joints`.
    pub fn try_new(gripper: &Gripper, grasp_type: &GraspType) -> Result<Self, EigengraspError> {
        let d = gripper.joints.len();
        let name = &grasp_type.name;
        if grasp_type.open.len() != d || grasp_type.close.len() != d {
            return Err(EigengraspError::PostureLength {
                name: name.clone(),
                open: grasp_type.open.len(),
                close: grasp_type.close.len(),
                joints: d,
            });
        }
        if let Some(index) = (0..d).find(|&k| !grasp_type.open[k].is_finite() || !grasp_type.close[k].is_finite()) {
            return Err(EigengraspError::NonFinitePosture { name: name.clone(), index });
        }
        let all_joints = [gripper.joints.clone()];
        let groups: &[Vec<JointId>] = if gripper.groups.is_empty() { &all_joints } else { &gripper.groups };

        let mut group_of_row: Vec<Option<usize>> = vec![None; d];
        for (group, members) in groups.iter().enumerate() {
            if members.is_empty() {
                return Err(EigengraspError::EmptyGroup { group });
            }
            for &joint in members {
                let row = gripper
                    .joints
                    .iter()
                    .position(|&j| j == joint)
                    .ok_or(EigengraspError::UnknownJoint { group, joint })?;
                if let Some(first) = group_of_row[row] {
                    return Err(EigengraspError::GroupedTwice { index: row, first, second: group });
                }
                group_of_row[row] = Some(group);
            }
        }
        let group_of_row: Vec<usize> = group_of_row
            .iter()
            .enumerate()
            .map(|(index, g)| g.ok_or(EigengraspError::Ungrouped { index }))
            .collect::<Result<_, _>>()?;

        // Alg. 3, line 10: M(row, col) = P_e[k] - P_b[k], the row being joint k's own.
        let mut matrix = DMatrix::zeros(d, groups.len());
        for (row, &col) in group_of_row.iter().enumerate() {
            matrix[(row, col)] = grasp_type.close[row] - grasp_type.open[row];
        }
        Ok(Eigengrasp {
            grasp_type: name.clone(),
            joints: gripper.joints.clone(),
            open: grasp_type.open.clone(),
            close: grasp_type.close.clone(),
            group_of_row,
            matrix,
        })
    }

    /// The grasp type this eigengrasp was built for.
    pub fn grasp_type(&self) -> &str {
        &self.grasp_type
    }

    /// M_t: d rows (the joints), n_g columns (the groups).
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// The joint of each row, in the order of `gripper.joints`.
    pub fn joints(&self) -> &[JointId] {
        &self.joints
    }

    /// n_g: the length α must have.
    pub fn group_count(&self) -> usize {
        self.matrix.ncols()
    }

    /// P_b.
    pub fn open(&self) -> &[f64] {
        &self.open
    }

    /// P_e.
    pub fn close(&self) -> &[f64] {
        &self.close
    }

    /// j = M·α + P_b (eq. 4.18), one position per row, for α ∈ [0, 1]^n_g.
    ///
    /// Each row has one non-zero entry in M, so row k is `P_b[k] + M(k, g)·α_g` for its group g.
    /// It is evaluated from the nearer end (`P_e[k] - M(k, g)·(1 - α_g)` when α_g > 1/2, the same
    /// value in exact arithmetic) so that α = 0 and α = 1 give P_b and P_e to the bit.
    pub fn posture(&self, alpha: &[f64]) -> Result<Vec<f64>, EigengraspError> {
        self.check_alpha(alpha)?;
        if let Some(index) = alpha.iter().position(|a| !(0.0..=1.0).contains(a)) {
            return Err(EigengraspError::AlphaOutOfRange { index, value: alpha[index] });
        }
        Ok(self.evaluate(alpha))
    }

    /// [`Eigengrasp::posture`] with each α_i clamped to [0, 1] first; a NaN is still an error.
    pub fn posture_clamped(&self, alpha: &[f64]) -> Result<Vec<f64>, EigengraspError> {
        self.check_alpha(alpha)?;
        let clamped: Vec<f64> = alpha.iter().map(|a| a.clamp(0.0, 1.0)).collect();
        Ok(self.evaluate(&clamped))
    }

    fn check_alpha(&self, alpha: &[f64]) -> Result<(), EigengraspError> {
        if alpha.len() != self.group_count() {
            return Err(EigengraspError::AlphaLength { got: alpha.len(), groups: self.group_count() });
        }
        match alpha.iter().position(|a| a.is_nan()) {
            Some(index) => Err(EigengraspError::AlphaNotANumber { index }),
            None => Ok(()),
        }
    }

    fn evaluate(&self, alpha: &[f64]) -> Vec<f64> {
        self.group_of_row
            .iter()
            .enumerate()
            .map(|(row, &group)| {
                let (a, delta) = (alpha[group], self.matrix[(row, group)]);
                if a > 0.5 { self.close[row] - delta * (1.0 - a) } else { self.open[row] + delta * a }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::SourceMap;
    use crate::robot::{self, LoadOptions, Robot};
    use std::path::Path;

    fn builtin() -> Robot {
        let (robot, _) = robot::load_builtin(&mut SourceMap::new());
        robot.expect("the built-in robot loads")
    }

    fn sdh() -> Robot {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/default/robot_sdh.yaml");
        let (robot, _) = robot::load(&path, &LoadOptions::default(), &mut SourceMap::new());
        robot.expect("the SDH robot loads")
    }

    fn gripper(robot: &Robot) -> &Gripper {
        robot.gripper.as_ref().expect("the robot has a gripper")
    }

    fn named(robot: &Robot, names: &[&str]) -> Vec<JointId> {
        names.iter().map(|n| robot.joint_id(n).expect("the joint exists")).collect()
    }

    #[test]
    fn alpha_zero_and_one_give_the_open_and_close_postures_of_the_parallel_gripper() {
        let robot = builtin();
        let e = Eigengrasp::of_type(gripper(&robot), "pinch").expect("pinch builds");
        assert_eq!(e.group_count(), 1);
        assert_eq!(e.posture(&[0.0]).expect("in range"), vec![0.05]);
        assert_eq!(e.posture(&[1.0]).expect("in range"), vec![0.0]);
        assert!((e.posture(&[0.5]).expect("in range")[0] - 0.025).abs() < 1e-15);
    }

    #[test]
    fn alpha_zero_and_one_give_the_open_and_close_postures_of_the_sdh() {
        let robot = sdh();
        let g = gripper(&robot);
        assert_eq!(g.types.len(), 2);
        for t in &g.types {
            let e = Eigengrasp::try_new(g, t).expect("every SDH type builds");
            assert_eq!(e.group_count(), 4);
            assert_eq!(e.posture(&[0.0; 4]).expect("in range"), t.open, "{}", t.name);
            assert_eq!(e.posture(&[1.0; 4]).expect("in range"), t.close, "{}", t.name);
        }
    }

    #[test]
    fn the_sdh_matrix_has_each_joint_in_its_own_row_under_its_group() {
        // The printed Alg. 3 (row offset advanced by n_g = 4) would put groups 2 and 3 at
        // rows 5-6 and 9-10 of a 7-row matrix; the sound version puts joint k in row k.
        let robot = sdh();
        let e = Eigengrasp::of_type(gripper(&robot), "pinch").expect("pinch builds");
        let m = e.matrix();
        assert_eq!((m.nrows(), m.ncols()), (7, 4));
        let expected_group = [0, 1, 1, 2, 2, 3, 3];
        for row in 0..7 {
            for col in 0..4 {
                let want = if col == expected_group[row] { e.close()[row] - e.open()[row] } else { 0.0 };
                assert_eq!(m[(row, col)], want, "M({row}, {col})");
            }
        }
        // The knuckle keeps its angle in a pinch: its column is zero.
        assert_eq!(m.column(0).norm(), 0.0);
        assert_eq!(e.joints(), gripper(&robot).joints.as_slice());
    }

    #[test]
    fn intermediate_alphas_interpolate_per_group() {
        let robot = sdh();
        let e = Eigengrasp::of_type(gripper(&robot), "pinch").expect("pinch builds");
        let alpha = [0.3, 0.25, 0.6, 0.9];
        let j = e.posture(&alpha).expect("in range");
        let group = [0, 1, 1, 2, 2, 3, 3];
        for (k, &g) in group.iter().enumerate() {
            let want = e.open()[k] + alpha[g] * (e.close()[k] - e.open()[k]);
            assert!((j[k] - want).abs() < 1e-15, "joint {k}: {} vs {want}", j[k]);
        }
        // Eq. 4.18 literally: M·α + P_b.
        let literal =
            e.matrix() * nalgebra::DVector::from_column_slice(&alpha) + nalgebra::DVector::from_column_slice(e.open());
        for k in 0..7 {
            assert!((j[k] - literal[k]).abs() < 1e-15);
        }
    }

    #[test]
    fn postures_stay_between_the_open_and_close_postures_and_move_monotonically() {
        let robot = sdh();
        let g = gripper(&robot);
        for t in &g.types {
            let e = Eigengrasp::try_new(g, t).expect("builds");
            let mut previous = e.posture(&[0.0; 4]).expect("in range");
            for step in 1..=100 {
                let a = f64::from(step) / 100.0;
                let j = e.posture(&[a; 4]).expect("in range");
                for k in 0..7 {
                    let (lo, hi) = (t.open[k].min(t.close[k]), t.open[k].max(t.close[k]));
                    assert!((lo..=hi).contains(&j[k]), "{} joint {k} at alpha {a}", t.name);
                    let towards_close = (t.close[k] - t.open[k]).signum();
                    assert!((j[k] - previous[k]) * towards_close >= 0.0, "{} joint {k} at alpha {a}", t.name);
                    let joint = robot.joint(e.joints()[k]);
                    assert!(joint.limits.contains(j[k]), "{} joint {k} at alpha {a}", t.name);
                }
                previous = j;
            }
        }
    }

    #[test]
    fn groups_move_independently() {
        let robot = sdh();
        let e = Eigengrasp::of_type(gripper(&robot), "pinch").expect("pinch builds");
        let group = [0, 1, 1, 2, 2, 3, 3];
        for moved in 0..4 {
            let mut alpha = [0.0; 4];
            alpha[moved] = 1.0;
            let j = e.posture(&alpha).expect("in range");
            for k in 0..7 {
                let want = if group[k] == moved { e.close()[k] } else { e.open()[k] };
                assert_eq!(j[k], want, "group {moved} moved, joint {k}");
            }
        }
    }

    #[test]
    fn groups_listed_out_of_joint_order_still_fill_each_joints_own_row() {
        let robot = sdh();
        let mut g = gripper(&robot).clone();
        g.groups = vec![
            named(&robot, &["sdh_thumb_distal_joint", "sdh_thumb_proximal_joint"]),
            named(&robot, &["sdh_finger2_proximal_joint", "sdh_finger2_distal_joint"]),
            named(&robot, &["sdh_knuckle_joint"]),
            named(&robot, &["sdh_finger1_proximal_joint", "sdh_finger1_distal_joint"]),
        ];
        let e = Eigengrasp::of_type(&g, "pinch").expect("pinch builds");
        let j = e.posture(&[1.0, 0.0, 0.0, 0.0]).expect("in range");
        let pinch = &g.types[0];
        let thumb_rows = [5, 6];
        for (k, &position) in j.iter().enumerate() {
            let want = if thumb_rows.contains(&k) { pinch.close[k] } else { pinch.open[k] };
            assert_eq!(position, want, "joint {k}");
        }
    }

    #[test]
    fn a_gripper_without_groups_closes_with_one_parameter() {
        let robot = sdh();
        let mut g = gripper(&robot).clone();
        g.groups.clear();
        let e = Eigengrasp::of_type(&g, "pinch").expect("pinch builds");
        assert_eq!(e.group_count(), 1);
        assert_eq!(e.posture(&[1.0]).expect("in range"), g.types[0].close);
    }

    #[test]
    fn bad_alphas_are_errors() {
        let robot = sdh();
        let e = Eigengrasp::of_type(gripper(&robot), "pinch").expect("pinch builds");
        assert_eq!(e.posture(&[0.5; 3]), Err(EigengraspError::AlphaLength { got: 3, groups: 4 }));
        assert_eq!(e.posture(&[]), Err(EigengraspError::AlphaLength { got: 0, groups: 4 }));
        assert_eq!(e.posture(&[0.5, f64::NAN, 0.5, 0.5]), Err(EigengraspError::AlphaNotANumber { index: 1 }));
        assert_eq!(e.posture_clamped(&[0.5, 0.5, f64::NAN, 0.5]), Err(EigengraspError::AlphaNotANumber { index: 2 }));
        assert_eq!(e.posture(&[0.5, 0.5, 1.5, 0.5]), Err(EigengraspError::AlphaOutOfRange { index: 2, value: 1.5 }));
        assert!(matches!(
            e.posture(&[f64::NEG_INFINITY, 0.0, 0.0, 0.0]),
            Err(EigengraspError::AlphaOutOfRange { index: 0, .. })
        ));
        assert_eq!(e.posture_clamped(&[-1.0, 2.0, f64::INFINITY, 0.0]), e.posture(&[0.0, 1.0, 1.0, 0.0]));
    }

    #[test]
    fn bad_grippers_are_errors() {
        let robot = sdh();
        let base = gripper(&robot).clone();
        assert_eq!(Eigengrasp::of_type(&base, "power"), Err(EigengraspError::UnknownGraspType("power".into())));

        let mut g = base.clone();
        g.groups[1].pop();
        assert_eq!(Eigengrasp::of_type(&g, "pinch"), Err(EigengraspError::Ungrouped { index: 2 }));

        let mut g = base.clone();
        g.groups[3].push(g.joints[0]);
        assert_eq!(
            Eigengrasp::of_type(&g, "pinch"),
            Err(EigengraspError::GroupedTwice { index: 0, first: 0, second: 3 })
        );

        let mut g = base.clone();
        g.groups.push(Vec::new());
        assert_eq!(Eigengrasp::of_type(&g, "pinch"), Err(EigengraspError::EmptyGroup { group: 4 }));

        let mut g = base.clone();
        let stranger = (0..robot.joints.len() as u32)
            .map(JointId)
            .find(|j| !g.joints.contains(j))
            .expect("the robot has joints outside the gripper");
        g.groups[0].push(stranger);
        assert_eq!(Eigengrasp::of_type(&g, "pinch"), Err(EigengraspError::UnknownJoint { group: 0, joint: stranger }));

        let mut t = base.types[0].clone();
        t.close.pop();
        assert!(matches!(
            Eigengrasp::try_new(&base, &t),
            Err(EigengraspError::PostureLength { open: 7, close: 6, .. })
        ));

        let mut t = base.types[0].clone();
        t.open[4] = f64::NAN;
        assert_eq!(
            Eigengrasp::try_new(&base, &t),
            Err(EigengraspError::NonFinitePosture { name: "pinch".into(), index: 4 })
        );
    }
}
