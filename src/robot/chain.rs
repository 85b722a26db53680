//! The whole-body kinematic chain: the virtual base joints x, y, theta (thesis eq. 3.11)
//! followed by the arm's serial chain from `arm.root` to `arm.tip`; its forward kinematics,
//! geometric Jacobian and manipulability (eq. 3.2).

use super::{JointId, JointKind, Limits, LinkId, Robot, base_pose, joint_motion};
use crate::geom::{Dir3, Iso3, Pt3, Vec3};
use nalgebra::{DMatrix, Matrix6};

/// Why a serial chain cannot be made between two links.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainError {
    /// The tip is not below the root in the kinematic tree.
    NotBelow { root: String, tip: String },
    /// A joint on the chain that mimics another cannot be commanded on its own.
    Mimic { joint: String },
}

impl std::fmt::Display for ChainError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChainError::NotBelow { root, tip } => {
                write!(f, "`{tip}` is not below `{root}` in the kinematic tree")
            }
            ChainError::Mimic { joint } => {
                write!(f, "joint `{joint}` on the arm chain mimics another joint")
            }
        }
    }
}

/// A movable joint of a serial chain, with the fixed transforms before it folded in.
#[derive(Clone, Debug)]
pub struct ChainJoint {
    pub joint: JointId,
    /// This joint's origin in the frame of the previous chain joint after its motion (or of
    /// the chain's root link for the first joint).
    pub prev_from_origin: Iso3,
    pub axis: Dir3,
    pub kind: JointKind,
    pub limits: Limits,
}

/// An unbranched chain of movable joints from a root link to a tip link. Made only by
/// [`SerialChain::try_new`], which rejects a tip that is not below the root; code that holds
/// one can rely on that.
#[derive(Clone, Debug)]
pub struct SerialChain {
    pub root: LinkId,
    pub tip: LinkId,
    pub joints: Vec<ChainJoint>,
    /// The tip in the frame of the last joint after its motion (the root if there are none).
    pub last_to_tip: Iso3,
    /// Links whose pose the chain determines: each with the index of the last chain joint
    /// above it (`None`: only fixed joints since the root).
    links_on_chain: Vec<(LinkId, Option<usize>)>,
}

impl SerialChain {
    /// The chain from `root` down to `tip`. Fixed joints are folded into the transforms; a
    /// movable joint that mimics another is rejected.
    pub fn try_new(
        robot_links: &[super::Link],
        joints: &[super::Joint],
        root: LinkId,
        tip: LinkId,
    ) -> Result<SerialChain, ChainError> {
        let name = |l: LinkId| robot_links[l.0 as usize].name.clone();
        let mut path = Vec::new();
        let mut link = tip;
        while link != root {
            let Some(j) = robot_links[link.0 as usize].parent_joint else {
                return Err(ChainError::NotBelow { root: name(root), tip: name(tip) });
            };
            path.push(j);
            link = joints[j.0 as usize].parent;
        }
        path.reverse();
        let mut chain_joints = Vec::new();
        let mut pending = Iso3::identity();
        let mut links_on_chain = vec![(root, None)];
        for &j in &path {
            let joint = &joints[j.0 as usize];
            if joint.kind.is_movable() {
                if joint.mimic.is_some() {
                    return Err(ChainError::Mimic { joint: joint.name.clone() });
                }
                chain_joints.push(ChainJoint {
                    joint: j,
                    prev_from_origin: pending * joint.parent_from_origin,
                    axis: joint.axis,
                    kind: joint.kind,
                    limits: joint.limits,
                });
                pending = Iso3::identity();
            } else {
                pending *= joint.parent_from_origin;
            }
            links_on_chain.push((joint.child, chain_joints.len().checked_sub(1)));
        }
        Ok(SerialChain { root, tip, joints: chain_joints, last_to_tip: pending, links_on_chain })
    }
}

/// Where a link sits relative to the whole-body chain: rigidly attached after the first
/// `after` chain coordinates have acted (0: on the base; 3: on the arm root; 3 + k: after arm
/// joint k-1), at `offset` in that frame.
#[derive(Clone, Copy, Debug)]
pub struct Attachment {
    pub after: usize,
    pub offset: Iso3,
}

/// The chain IK, planning and control work on: [x, y, theta, arm joints...].
#[derive(Clone, Debug)]
pub struct WholeBodyChain {
    pub virtual_names: [String; 3],
    /// The arm root in the base frame (through the URDF, movable joints on the way held at 0).
    pub base_from_arm_root: Iso3,
    pub arm: SerialChain,
}

/// Forward kinematics of the chain at one configuration: the tip and, for every coordinate,
/// the joint's world axis and origin (what the Jacobian needs).
#[derive(Clone, Debug)]
pub struct ChainFrames {
    pub world_from_tip: Iso3,
    pub axes: Vec<Vec3>,
    pub origins: Vec<Pt3>,
    /// World pose of the frame after each coordinate's motion: index k is after coordinate k
    /// (0..3 base, then arm joints). For attachments.
    pub after: Vec<Iso3>,
}

impl WholeBodyChain {
    /// Number of coordinates: 3 virtual base joints and the arm joints.
    pub fn dof(&self) -> usize {
        3 + self.arm.joints.len()
    }

    /// Position limits of coordinate `i` (virtual joints are unbounded).
    pub fn limits(&self, i: usize) -> Limits {
        if i < 3 {
            Limits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: f64::INFINITY,
                acceleration: f64::INFINITY,
            }
        } else {
            self.arm.joints[i - 3].limits
        }
    }

    /// Whether coordinate `i` translates (x and y of the base, prismatic arm joints) rather
    /// than turns.
    pub fn is_prismatic(&self, i: usize) -> bool {
        i < 2 || (i >= 3 && self.arm.joints[i - 3].kind == JointKind::Prismatic)
    }

    /// Whether coordinate `i` is an angle without limits (theta, continuous joints).
    pub fn wraps(&self, i: usize) -> bool {
        i == 2 || (i >= 3 && self.arm.joints[i - 3].kind == JointKind::Continuous)
    }

    /// The name of coordinate `i`.
    pub fn coordinate_name<'a>(&'a self, robot: &'a Robot, i: usize) -> &'a str {
        if i < 3 { &self.virtual_names[i] } else { &robot.joint(self.arm.joints[i - 3].joint).name }
    }

    /// Forward kinematics into `frames` (its vectors are reused, so repeated calls allocate
    /// nothing).
    pub fn frames_into(&self, q: &[f64], frames: &mut ChainFrames) {
        debug_assert_eq!(q.len(), self.dof());
        frames.axes.clear();
        frames.origins.clear();
        frames.after.clear();
        let world_from_base = base_pose([q[0], q[1], q[2]]);
        let base_origin = Pt3::new(q[0], q[1], 0.0);
        frames.axes.extend([Vec3::x(), Vec3::y(), Vec3::z()]);
        frames.origins.extend([base_origin, base_origin, base_origin]);
        let x_moved = Iso3::translation(q[0], 0.0, 0.0);
        frames.after.extend([x_moved, Iso3::translation(q[0], q[1], 0.0), world_from_base]);
        let mut t = world_from_base * self.base_from_arm_root;
        for (cj, &qi) in self.arm.joints.iter().zip(&q[3..]) {
            t *= cj.prev_from_origin;
            frames.axes.push(t.rotation * cj.axis.into_inner());
            frames.origins.push(t.translation.vector.into());
            t *= joint_motion(cj.kind, &cj.axis, qi);
            frames.after.push(t);
        }
        frames.world_from_tip = t * self.arm.last_to_tip;
    }

    /// The world pose of the frame after the first `after` coordinates have acted (index
    /// `after - 1` of [`ChainFrames::after`], computed alone and with the same arithmetic).
    pub fn frame_after(&self, q: &[f64], after: usize) -> Iso3 {
        debug_assert!((1..=self.dof()).contains(&after));
        match after {
            1 => Iso3::translation(q[0], 0.0, 0.0),
            2 => Iso3::translation(q[0], q[1], 0.0),
            _ => {
                let world_from_base = base_pose([q[0], q[1], q[2]]);
                if after == 3 {
                    return world_from_base;
                }
                let mut t = world_from_base * self.base_from_arm_root;
                for (cj, &qi) in self.arm.joints.iter().zip(&q[3..]).take(after - 3) {
                    t *= cj.prev_from_origin;
                    t *= joint_motion(cj.kind, &cj.axis, qi);
                }
                t
            }
        }
    }

    /// Forward kinematics of the tip and the joint frames.
    pub fn frames(&self, q: &[f64]) -> ChainFrames {
        let mut frames = ChainFrames::with_capacity(self.dof());
        self.frames_into(q, &mut frames);
        frames
    }

    /// The tip's world pose.
    pub fn tip(&self, q: &[f64]) -> Iso3 {
        self.frames(q).world_from_tip
    }

    /// The geometric Jacobian of the tip (rows: linear velocity x, y, z, then angular
    /// velocity; columns: the chain coordinates), in the world frame, into `j` (6 x dof).
    pub fn jacobian_into(&self, frames: &ChainFrames, j: &mut DMatrix<f64>) {
        let p_tip = frames.world_from_tip.translation.vector;
        for i in 0..self.dof() {
            let z = frames.axes[i];
            let (v, w) = if self.is_prismatic(i) {
                (z, Vec3::zeros())
            } else {
                (z.cross(&(p_tip - frames.origins[i].coords)), z)
            };
            for r in 0..3 {
                j[(r, i)] = v[r];
                j[(r + 3, i)] = w[r];
            }
        }
    }

    /// The geometric Jacobian of the tip at `q` (6 x dof).
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(6, self.dof());
        self.jacobian_into(&self.frames(q), &mut j);
        j
    }

    /// Where `link` sits on this chain, if it is rigidly attached to the base or to a link of
    /// the chain (movable joints on the way that are not chain joints are held at 0).
    pub fn attachment(&self, robot: &Robot, link: LinkId) -> Option<Attachment> {
        let mut offset = Iso3::identity();
        let mut l = link;
        loop {
            if let Some(&(_, last)) = self.arm.links_on_chain.iter().find(|(id, _)| *id == l) {
                // Pose relative to the frame after the last chain joint above `l`.
                let mut from_last = Iso3::identity();
                let mut m = l;
                let stop = last.map(|k| robot.joint(self.arm.joints[k].joint).child).unwrap_or(self.arm.root);
                while m != stop {
                    let j = robot.joint(robot.link(m).parent_joint?);
                    from_last = j.parent_from_origin * from_last;
                    m = j.parent;
                }
                let (after, frame_offset) = match last {
                    Some(k) => (4 + k, Iso3::identity()),
                    None => (3, self.base_from_arm_root),
                };
                return Some(Attachment { after, offset: frame_offset * from_last * offset });
            }
            if l == robot.root {
                return Some(Attachment { after: 3, offset });
            }
            let j = robot.joint(robot.link(l).parent_joint?);
            offset = j.parent_from_origin * j.motion(0.0) * offset;
            l = j.parent;
        }
    }

    /// The world pose of an attached frame.
    pub fn attached_pose(&self, frames: &ChainFrames, attachment: &Attachment) -> Iso3 {
        frames.after[attachment.after - 1] * attachment.offset
    }
}

impl ChainFrames {
    pub fn with_capacity(dof: usize) -> Self {
        ChainFrames {
            world_from_tip: Iso3::identity(),
            axes: Vec::with_capacity(dof),
            origins: Vec::with_capacity(dof),
            after: Vec::with_capacity(dof),
        }
    }
}

/// Manipulability sqrt(det(J J^T)) (thesis eq. 3.2, after Yoshikawa): zero at a singular
/// configuration, larger the farther from one.
pub fn manipulability(j: &DMatrix<f64>) -> f64 {
    let jjt = j * j.transpose();
    let det =
        if jjt.nrows() == 6 { Matrix6::from_iterator(jjt.iter().copied()).determinant() } else { jjt.determinant() };
    det.max(0.0).sqrt()
}
