//! The robot model: links and joints from a URDF, the whole-body kinematic chain with the
//! virtual base joints of thesis section 3.8, forward kinematics, the geometric Jacobian and
//! manipulability (eq. 3.2), the base velocity map (eq. 3.12), and what the URDF cannot say
//! (gripper, cameras, base limits) from the robot's sidecar file.
//!
//! **Invariant:** urdf-rs types stay inside `urdf.rs`; everything else works on [`Robot`].
//! **Invariant:** there is one forward kinematics: [`WholeBodyChain::frames`] for the chain
//! and [`Robot::link_poses`] for every link, both composing the same joint transforms.

mod base;
mod chain;
mod load;
mod tree;
mod urdf;

pub use base::{base_command, virtual_velocity};
pub use chain::{Attachment, ChainFrames, ChainJoint, SerialChain, WholeBodyChain, manipulability};
pub use load::{BUILTIN_SIDECAR, LoadOptions, load, load_builtin, load_named};
pub use tree::TreeError;

use crate::geom::shape::Shape;
use crate::geom::{Dir3, Iso3, Rot3, Vec3};

/// A link of the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub u32);

/// A joint of the robot (URDF joints only; the virtual base joints are part of the chain).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub u32);

#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    pub parent_joint: Option<JointId>,
    pub collisions: Vec<Collision>,
}

/// A piece of a link's collision geometry.
#[derive(Clone, Debug)]
pub struct Collision {
    pub link_from_shape: Iso3,
    pub shape: Shape,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    /// A revolute joint without position limits.
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }

    pub fn is_movable(self) -> bool {
        self != JointKind::Fixed
    }
}

/// Position, velocity and acceleration limits of a joint (rad or m; per second, per second
/// squared). A continuous joint has infinite position limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub acceleration: f64,
}

impl Limits {
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower - 1e-12 && q <= self.upper + 1e-12
    }

    pub fn clamp(&self, q: f64) -> f64 {
        q.clamp(self.lower, self.upper)
    }
}

/// A joint whose position follows another's: q = multiplier * q_master + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mimic {
    pub joint: JointId,
    pub multiplier: f64,
    pub offset: f64,
}

#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: LinkId,
    pub child: LinkId,
    /// The joint's origin in the parent link's frame (URDF `<origin>`).
    pub parent_from_origin: Iso3,
    /// Unit axis in the joint frame.
    pub axis: Dir3,
    pub limits: Limits,
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// The child link's pose in the joint origin frame at position `q`.
    pub fn motion(&self, q: f64) -> Iso3 {
        joint_motion(self.kind, &self.axis, q)
    }
}

/// The motion of a joint of `kind` about or along `axis` by `q`.
pub fn joint_motion(kind: JointKind, axis: &Dir3, q: f64) -> Iso3 {
    match kind {
        JointKind::Revolute | JointKind::Continuous => {
            Iso3::from_parts(Vec3::zeros().into(), Rot3::from_axis_angle(axis, q))
        }
        JointKind::Prismatic => Iso3::translation(axis.x * q, axis.y * q, axis.z * q),
        JointKind::Fixed => Iso3::identity(),
    }
}

/// Speed limits of the mobile base (sidecar `base.limits`: `v`, `w`, `a`, `alpha`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseLimits {
    pub v_m_s: f64,
    pub w_rad_s: f64,
    pub a_m_s2: f64,
    pub alpha_rad_s2: f64,
    /// How far planned base motions keep the base's shapes from the table, the obstacles and
    /// the room's walls (sidecar `base.clearance`, default 3 cm).
    pub clearance_m: f64,
}

impl Default for BaseLimits {
    /// The values of DESIGN.md's example, and 1 rad/s^2 for turning.
    fn default() -> Self {
        BaseLimits { v_m_s: 0.5, w_rad_s: 1.0, a_m_s2: 0.5, alpha_rad_s2: 1.0, clearance_m: 0.03 }
    }
}

/// A named gripper posture: joint positions when open (P_b) and closed (P_e), per actuated
/// gripper joint.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspType {
    pub name: String,
    pub open: Vec<f64>,
    pub close: Vec<f64>,
}

#[derive(Clone, Debug)]
pub struct Gripper {
    /// Actuated gripper joints; joints that mimic them follow.
    pub joints: Vec<JointId>,
    /// Eigengrasp joint groups (thesis Alg. 3).
    pub groups: Vec<Vec<JointId>>,
    pub types: Vec<GraspType>,
    pub max_width_m: f64,
    /// The force each finger can squeeze with (`max_force`; default [`DEFAULT_MAX_FORCE_N`]).
    pub max_force_n: f64,
    /// The mass of each finger (`finger_mass`; default [`DEFAULT_FINGER_MASS_KG`]).
    pub finger_mass_kg: f64,
}

impl Gripper {
    /// The gripper's joints with the fingers `width_m` apart: between the first grasp type's
    /// close and open postures in proportion to the width over the gripper's widest (exact for
    /// a parallel gripper whose open posture is its widest, as the built-in one's; for other
    /// hands the sound reading of a width the sidecar cannot map otherwise).
    pub fn posture(&self, width_m: f64) -> Vec<(JointId, f64)> {
        let Some(t) = self.types.first() else { return Vec::new() };
        let s = if self.max_width_m > 0.0 { (width_m / self.max_width_m).clamp(0.0, 1.0) } else { 1.0 };
        self.joints
            .iter()
            .zip(&t.open)
            .zip(&t.close)
            .map(|((j, open), close)| (*j, close + s * (open - close)))
            .collect()
    }
}

/// How hard each finger squeezes when the sidecar gives no `gripper.max_force`, newtons: a
/// small parallel gripper's (the Schunk WSG 50 gives up to 80 N, the Robotiq 2F-85 20 to 235 N).
pub const DEFAULT_MAX_FORCE_N: f64 = 20.0;

/// The mass of each finger when the sidecar gives no `gripper.finger_mass`, kg: a physics
/// solver needs fingers of realistic mass, neither massless nor as heavy as the arm.
pub const DEFAULT_FINGER_MASS_KG: f64 = 0.06;

/// A pinhole depth camera on a link whose frame is the optical frame (z forward, x right,
/// y down).
#[derive(Clone, Debug)]
pub struct Camera {
    pub name: String,
    pub link: LinkId,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub width_px: u32,
    pub height_px: u32,
    pub range_m: (f64, f64),
    /// Standard deviation of depth noise.
    pub noise_m: f64,
}

/// A planar laser scanner (sidecar `lidars:`): its beams fan out in the x-y plane of its
/// link, counter-clockwise about the link's z axis from its x axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Lidar {
    pub name: String,
    pub link: LinkId,
    /// The first and the last beam's angle, radians (`angles`), first < last.
    pub angles_rad: [f64; 2],
    /// How many beams, evenly spread from the first angle to the last (at least 1).
    pub beams: usize,
    /// The nearest and the farthest range it measures, metres (`range`), 0 <= near < far.
    pub range_m: [f64; 2],
    /// Standard deviation of a range reading, metres (`noise`).
    pub noise_m: f64,
}

impl Lidar {
    /// The angle of beam `i` about the link's z axis.
    pub fn beam_angle(&self, i: usize) -> f64 {
        let [a, b] = self.angles_rad;
        if self.beams <= 1 { 0.5 * (a + b) } else { a + (b - a) * i as f64 / (self.beams - 1) as f64 }
    }
}

impl Camera {
    /// Pixel coordinates of a point given in the camera's optical frame, if it is in front of
    /// the camera.
    pub fn project(&self, point: &crate::geom::Pt3) -> Option<(f64, f64)> {
        (point.z > 1e-9).then(|| (self.fx * point.x / point.z + self.cx, self.fy * point.y / point.z + self.cy))
    }

    /// Whether a point (optical frame) projects inside the image and lies within range.
    pub fn sees(&self, point: &crate::geom::Pt3) -> bool {
        let Some((u, v)) = self.project(point) else {
            return false;
        };
        let depth = point.z;
        u >= 0.0
            && v >= 0.0
            && u <= f64::from(self.width_px)
            && v <= f64::from(self.height_px)
            && depth >= self.range_m.0
            && depth <= self.range_m.1
    }
}

/// Joint positions of every URDF joint (by `JointId`; fixed and mimic entries are ignored)
/// and the base pose (the virtual joints x, y, theta).
#[derive(Clone, Debug, PartialEq)]
pub struct JointValues {
    pub base: [f64; 3],
    pub joints: Vec<f64>,
}

/// A loaded robot.
#[derive(Clone, Debug)]
pub struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// The URDF's root link: the mobile base, moved by the virtual joints.
    pub root: LinkId,
    /// Joints in an order where every joint comes after the joint of its parent link.
    pub(crate) topological: Vec<JointId>,
    pub chain: WholeBodyChain,
    pub base: BaseLimits,
    pub gripper: Option<Gripper>,
    pub cameras: Vec<Camera>,
    /// Planar laser scanners (sidecar `lidars:`), in the sidecar's order.
    pub lidars: Vec<Lidar>,
}

impl Robot {
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0 as usize]
    }

    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0 as usize]
    }

    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(|i| LinkId(i as u32))
    }

    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(|i| JointId(i as u32))
    }

    /// All joints at zero (clamped into their limits) and the base at the origin.
    pub fn zero_values(&self) -> JointValues {
        let joints = self.joints.iter().map(|j| if j.kind.is_movable() { j.limits.clamp(0.0) } else { 0.0 }).collect();
        JointValues { base: [0.0; 3], joints }
    }

    /// The position of a joint, following mimic joints to their master.
    pub fn position_of(&self, values: &JointValues, joint: JointId) -> f64 {
        let j = self.joint(joint);
        match j.mimic {
            Some(m) => m.multiplier * values.joints[m.joint.0 as usize] + m.offset,
            None => values.joints[joint.0 as usize],
        }
    }

    /// Forward kinematics of every link: `world_from_link` by `LinkId`.
    pub fn link_poses(&self, values: &JointValues) -> Vec<Iso3> {
        let mut poses = Vec::new();
        self.link_poses_into(values, &mut poses);
        poses
    }

    /// [`Robot::link_poses`] into a reused buffer.
    pub fn link_poses_into(&self, values: &JointValues, poses: &mut Vec<Iso3>) {
        poses.clear();
        poses.resize(self.links.len(), Iso3::identity());
        poses[self.root.0 as usize] = base_pose(values.base);
        for &id in &self.topological {
            let j = self.joint(id);
            let q = self.position_of(values, id);
            poses[j.child.0 as usize] = poses[j.parent.0 as usize] * j.parent_from_origin * j.motion(q);
        }
    }

    /// The gripper's joints with the fingers `width_m` apart ([`Gripper::posture`]), within
    /// their limits; none without a gripper.
    pub fn hand_posture(&self, width_m: f64) -> Vec<(JointId, f64)> {
        let Some(gripper) = &self.gripper else { return Vec::new() };
        gripper.posture(width_m).into_iter().map(|(j, v)| (j, self.joint(j).limits.clamp(v))).collect()
    }

    /// The links that close on an object: those moved by the gripper's joints (or by joints
    /// that mimic them), and everything rigidly below them.
    pub fn finger_links(&self) -> Vec<LinkId> {
        let Some(gripper) = &self.gripper else { return Vec::new() };
        let mut links: Vec<LinkId> = self
            .joints
            .iter()
            .enumerate()
            .filter(|(i, j)| {
                let id = JointId(*i as u32);
                gripper.joints.contains(&id) || j.mimic.is_some_and(|m| gripper.joints.contains(&m.joint))
            })
            .map(|(_, j)| j.child)
            .collect();
        let mut k = 0;
        while k < links.len() {
            let l = links[k];
            for j in &self.joints {
                if j.parent == l && !j.kind.is_movable() && !links.contains(&j.child) {
                    links.push(j.child);
                }
            }
            k += 1;
        }
        links
    }

    /// The links of the rigid body `link` belongs to: it and every link joined to it by fixed
    /// joints, up and down.
    pub fn rigid_group(&self, link: LinkId) -> Vec<LinkId> {
        let mut top = link;
        while let Some(j) = self.link(top).parent_joint {
            if self.joint(j).kind.is_movable() {
                break;
            }
            top = self.joint(j).parent;
        }
        let mut group = vec![top];
        let mut i = 0;
        while i < group.len() {
            let l = group[i];
            for j in &self.joints {
                if j.parent == l && !j.kind.is_movable() {
                    group.push(j.child);
                }
            }
            i += 1;
        }
        group
    }

    /// The whole-body chain configuration [x, y, theta, arm joints...] held in `values`.
    pub fn chain_config(&self, values: &JointValues) -> Vec<f64> {
        let mut q = values.base.to_vec();
        q.extend(self.chain.arm.joints.iter().map(|cj| values.joints[cj.joint.0 as usize]));
        q
    }

    /// Writes a whole-body chain configuration into `values`.
    pub fn set_chain_config(&self, values: &mut JointValues, q: &[f64]) {
        values.base.copy_from_slice(&q[..3]);
        for (cj, v) in self.chain.arm.joints.iter().zip(&q[3..]) {
            values.joints[cj.joint.0 as usize] = *v;
        }
    }
}

/// The base's pose in the world for virtual joint values (x, y, theta), thesis eq. 3.11: the
/// virtual joints are a prismatic joint along world x, then one along y, then a revolute joint
/// about z, so that their values equal the odometry.
pub fn base_pose(base: [f64; 3]) -> Iso3 {
    Iso3::from_parts(Vec3::new(base[0], base[1], 0.0).into(), Rot3::from_axis_angle(&Vec3::z_axis(), base[2]))
}
