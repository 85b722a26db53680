//! Where the robot stands and which grasp it takes for a pick step: the skill "Plan platform
//! locations" of thesis section 3.6 (Alg. 2 for the problem of eq. 3.1) and the grasp
//! selection of section 3.7 (ranked grasps, the first with valid configurations at both the
//! pick and the place or insert pose).
//!
//! [`StepScene`] is the planning scene of one step (table, obstacles, the other nodes on the
//! table, the picked node); [`sample::Sampler`] draws configurations that satisfy the
//! constraints of eq. 3.1 (IK of the tool pose, the part in the view of a camera on the base,
//! manipulability at least ε, and no collision); [`platform`] is Alg. 2; [`select`] is the
//! selection of section 3.7.
//!
//! **Invariant:** every configuration this module returns satisfies every constraint it was
//! drawn under; `tests/grasp.rs` checks them independently.

pub mod explain;
pub mod platform;
pub mod sample;
pub mod select;

use crate::assembly::tasks::{Placing, StepTask, node_shape};
use crate::assembly::{Assembly, NodeId};
use crate::geom::Iso3;
use crate::planning::{self, Entity, ObjectId, ObjectKind, Scene, SceneError};
use crate::robot::{JointValues, Robot};

/// The approach motions the skills make (thesis 3.6: the pre-grasp pose is 10 cm back from
/// the grasp along the approach; 3.5.2: the pre-insert pose 5 cm out along the base feature's
/// normal; a part is put down from, and lifted to, 10 cm above). Platform locations are only
/// valid if the arm reaches these too.
pub const PRE_GRASP_M: f64 = 0.10;
pub const PRE_INSERT_M: f64 = 0.05;
pub const LIFT_M: f64 = 0.10;

/// Settings of platform placement and grasp selection.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacementOptions {
    /// ε of eq. 3.1: the least manipulability (eq. 3.2) of the arm at both configurations.
    pub min_manipulability: f64,
    /// n of Alg. 2: how many configurations are drawn for the place or insert pose.
    pub samples: usize,
    /// IK restarts one constrained sample may take before it gives up.
    pub attempts: usize,
    /// The camera that must see the part (eq. 3.1's proj constraints); `None`: the first
    /// camera fixed to the base. Without one the constraints are dropped, as the thesis
    /// allows for an eye-in-hand setting.
    pub camera: Option<String>,
    /// Seed the IK from the IK database (section 3.6).
    pub use_database: bool,
    /// How many ranked grasps selection evaluates at least (for reports); it always goes on
    /// until one is feasible.
    pub report_top: usize,
    pub seed: u64,
}

impl Default for PlacementOptions {
    fn default() -> Self {
        PlacementOptions {
            min_manipulability: 0.05,
            samples: 20,
            attempts: 60,
            camera: None,
            use_database: true,
            report_top: 5,
            seed: 1,
        }
    }
}

/// Why a step cannot be placed at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlacementError {
    #[error("the robot has no gripper to pick with")]
    NoGripper,
    #[error("the robot has no camera `{0}`")]
    UnknownCamera(String),
    #[error("camera `{0}` is not fixed to the base, so it cannot check a platform location")]
    CameraNotOnBase(String),
    #[error("cannot build the planning scene: the program has no world")]
    NoWorld,
    #[error("cannot build the planning scene: {0}")]
    Scene(#[from] SceneError),
    #[error("`{0}` has no shape to plan with")]
    NoShape(String),
}

/// The planning scene of one step: the table, the obstacles, the other nodes on the table
/// and the picked node at the pose it has when the step begins.
#[derive(Clone)]
pub struct StepScene {
    pub scene: Scene,
    pub picked: ObjectId,
    pub table: ObjectId,
    /// The base node of an insert.
    pub base: Option<ObjectId>,
}

impl StepScene {
    pub fn new(robot: &Robot, asm: &Assembly, task: &StepTask) -> Result<StepScene, PlacementError> {
        let world = asm.world.as_ref().ok_or(PlacementError::NoWorld)?;
        let (mut scene, table) = planning::fixtures_scene(robot, world)?;
        let shape_of = |node: NodeId| {
            node_shape(asm, node).ok_or_else(|| PlacementError::NoShape(asm.node_name(node).to_string()))
        };
        let mut base = None;
        for other in &task.others {
            let id = scene.add(
                asm.node_name(other.node),
                ObjectKind::Part,
                &shape_of(other.node)?,
                planning::lifted(other.world_from_node),
            )?;
            if matches!(task.placing, Placing::Insert { base: b, .. } if b == other.node) {
                base = Some(id);
            }
        }
        let picked = scene.add(
            asm.node_name(task.picked),
            ObjectKind::Part,
            &shape_of(task.picked)?,
            planning::lifted(task.world_from_picked),
        )?;
        Ok(StepScene { scene, picked, table, base })
    }

    /// The scene at the pick pose: the fingers may touch the picked node (they close on it);
    /// the palm and the rest of the robot may not.
    pub fn at_pick(&self, robot: &Robot) -> Scene {
        let mut scene = self.scene.clone();
        for link in robot.finger_links() {
            scene.allow(Entity::Link(link), Entity::Object(self.picked), robot);
        }
        scene
    }

    /// The scene at the place or insert pose: the robot holds the picked node with the tool
    /// at `object_from_tcp`, the fingers `width_m` apart on it; the node may touch what it is
    /// put on (the table for `P.R`, the base node for `P.I`).
    pub fn at_place(&self, robot: &Robot, object_from_tcp: &Iso3, width_m: f64) -> Scene {
        let mut scene = self.scene.clone();
        scene.attach_at(self.picked, robot.chain.arm.tip, object_from_tcp.inverse());
        scene.grip_with(robot, width_m);
        let support = self.base.unwrap_or(self.table);
        scene.allow(Entity::Object(self.picked), Entity::Object(support), robot);
        scene
    }
}

/// How far the hand and the part it holds stay from everything they may not touch at a place
/// or insert pose, where they come closest to other parts: three times the standard deviation
/// of a part's detected position in the simulator (`Noise::detect_m`, 1 mm), so that a part seen a
/// little off does not put a finger on its neighbour. Nothing at the pick: the fingers close
/// on the part they pick, on the table it rests on.
pub const HAND_CLEARANCE_M: f64 = 0.003;

/// The robot's joint values for collision checks: the gripper open (the first grasp type's
/// open posture), everything else at zero.
pub fn open_hand_values(robot: &Robot) -> JointValues {
    let mut values = robot.zero_values();
    if let Some(g) = &robot.gripper
        && let Some(t) = g.types.first()
    {
        for (j, v) in g.joints.iter().zip(&t.open) {
            values.joints[j.0 as usize] = robot.joint(*j).limits.clamp(*v);
        }
    }
    values
}
