//! What the skills believe about the world: where every node stands (from the world file,
//! then from detections and from where the robot put things), what the gripper holds, and
//! the planning scene that goes with it (thesis: Detach object, Merge assembly parts, Remove
//! part, Update object act on it).

use crate::assembly::tasks::{StepTask, node_shape};
use crate::assembly::{Assembly, NodeId, StepOp, TreeNode};
use crate::geom::Iso3;
use crate::planning::{self, ObjectId, ObjectKind, Scene, SceneError};
use crate::robot::Robot;

/// Why the world file gives no belief to start a run from (a program that checked has one).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BeliefError {
    #[error("the program has no world file")]
    NoWorld,
    #[error("`{part}` has no type")]
    Untyped { part: String },
    #[error("`{part}` is not placed")]
    Unplaced { part: String },
    #[error("`{part}` rests on no plane")]
    NoRestingPlane { part: String },
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Why Merge assembly parts cannot make the new node's object.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("the base node has no believed pose")]
    NoBasePose,
    #[error("the new node has no shape")]
    Unshaped,
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Why a step cannot be brought up to date with the belief.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TaskError {
    #[error("no world")]
    NoWorld,
    #[error("`{node}` has no believed pose")]
    Unlocated { node: String },
    #[error("cannot compute where the node comes to rest")]
    NoRestingPose,
    #[error("unknown step")]
    UnknownStep,
    #[error("not an insert")]
    NotAnInsert,
    #[error("no mate")]
    NoMate,
    #[error("no base feature")]
    NoBaseFeature,
}

#[derive(Clone)]
pub struct Belief {
    pub scene: Scene,
    pub table: ObjectId,
    /// By node index: the node's object in the scene while it stands on its own.
    objects: Vec<Option<ObjectId>>,
    /// By node index: where the node's frame is believed to be.
    poses: Vec<Option<Iso3>>,
    /// The node the gripper holds and its pose in the tool frame.
    pub held: Option<(NodeId, Iso3)>,
}

/// How much less than where the base stands the clearance is set when the base stands closer
/// than the robot's clearance: the start of a plan must be clear of its own margin.
const CLEARANCE_SLACK_M: f64 = 5e-4;

impl Belief {
    /// The world file's scene: every part on the table where the file puts it.
    pub fn new(model: &Robot, asm: &Assembly) -> Result<Belief, BeliefError> {
        let world = asm.world.as_ref().ok_or(BeliefError::NoWorld)?;
        let (mut scene, table) = planning::fixtures_scene(model, world)?;
        let n = asm.tree.node_count();
        let mut objects = vec![None; n];
        let mut poses = vec![None; n];
        for part in &asm.parts {
            let named = || part.name.clone();
            let ty =
                part.type_id.map(|t| &asm.types[t.0 as usize]).ok_or_else(|| BeliefError::Untyped { part: named() })?;
            let placement = world
                .parts
                .iter()
                .find(|w| w.name == part.name)
                .ok_or_else(|| BeliefError::Unplaced { part: named() })?;
            let plane = ty.plane_id(&placement.rest).ok_or_else(|| BeliefError::NoRestingPlane { part: named() })?;
            let pose =
                crate::parts::world::resting_pose(&ty.shape, &ty.plane(plane).normal, &placement.pose, &world.table);
            let id = scene.add(&part.name, ObjectKind::Part, &ty.shape, planning::lifted(pose))?;
            objects[part.leaf.0.index()] = Some(id);
            poses[part.leaf.0.index()] = Some(pose);
        }
        Ok(Belief { scene, table, objects, poses, held: None })
    }

    /// Keeps the base the robot's clearance (`base.clearance`) from the world in every plan
    /// from now on, or, where it already stands closer at configuration `q` (a start close
    /// to the table, a localization that found it nearer than believed), no closer than it
    /// stands: a plan from there may not start in collision with its own margin.
    pub fn fit_base_clearance(&mut self, model: &Robot, q: &[f64]) {
        let mut values = crate::placement::open_hand_values(model);
        model.set_chain_config(&mut values, q);
        let distance = self.scene.checker(model).base_distance(&values);
        let clearance = model.base.clearance_m.min(distance - CLEARANCE_SLACK_M).max(0.0);
        if (clearance - self.scene.base_clearance()).abs() > 1e-9 {
            self.scene.set_base_clearance(model, clearance);
        }
    }

    pub fn pose(&self, node: NodeId) -> Option<Iso3> {
        self.poses[node.0.index()]
    }

    pub fn object(&self, node: NodeId) -> Option<ObjectId> {
        self.objects[node.0.index()]
    }

    /// Update object: the node is believed at `world_from_node` (on the table: lifted by a
    /// hair in the scene, as parts at rest are).
    pub fn set_pose(&mut self, node: NodeId, world_from_node: Iso3) {
        self.poses[node.0.index()] = Some(world_from_node);
        if let Some(id) = self.object(node)
            && !self.scene.is_held(id)
        {
            self.scene.set_pose(id, planning::lifted(world_from_node));
        }
    }

    /// The gripper takes hold of `node` with the tool at `tcp_from_node`, its fingers
    /// `width_m` apart on it (the planning scene checks them there until it lets go).
    pub fn attach(&mut self, model: &Robot, node: NodeId, tcp_from_node: Iso3, width_m: f64) {
        if let Some(id) = self.object(node) {
            self.scene.attach_at(id, model.chain.arm.tip, tcp_from_node);
            self.scene.grip_with(model, width_m);
        }
        self.held = Some((node, tcp_from_node));
    }

    /// Detach object: the node stays where the tool let it go, `world_from_node`.
    pub fn detach(&mut self, node: NodeId, world_from_node: Iso3) {
        if let Some(id) = self.object(node) {
            self.scene.release_at(id, planning::lifted(world_from_node));
        }
        self.poses[node.0.index()] = Some(world_from_node);
        self.held = None;
    }

    /// Remove part: the node's own object leaves the scene (it is now part of another).
    pub fn remove(&mut self, node: NodeId) {
        if let Some(id) = self.objects[node.0.index()].take() {
            self.scene.remove(id);
        }
        if self.held.is_some_and(|(h, _)| h == node) {
            self.held = None;
        }
    }

    /// Merge assembly parts: after the insert of step `result`'s `P.I`, the base node's
    /// object becomes the new node's, its shape the union of both.
    pub fn merge(&mut self, asm: &Assembly, result: NodeId, base: NodeId) -> Result<(), MergeError> {
        let pose = self.pose(base).ok_or(MergeError::NoBasePose)?;
        if let Some(id) = self.objects[base.0.index()].take() {
            self.scene.remove(id);
        }
        let shape = node_shape(asm, result).ok_or(MergeError::Unshaped)?;
        let id = self.scene.add(asm.node_name(result), ObjectKind::Part, &shape, planning::lifted(pose))?;
        self.objects[result.0.index()] = Some(id);
        self.poses[result.0.index()] = Some(pose);
        Ok(())
    }

    /// The step as it stands now: `planned` (from replaying the program) with the poses the
    /// belief holds.
    pub fn current_task(&self, asm: &Assembly, planned: &StepTask) -> Result<StepTask, TaskError> {
        let world = asm.world.as_ref().ok_or(TaskError::NoWorld)?;
        let located = |node: NodeId| {
            self.pose(node).ok_or_else(|| TaskError::Unlocated { node: asm.node_name(node).to_string() })
        };
        let mut task = planned.clone();
        task.world_from_picked = located(planned.picked)?;
        match &mut task.placing {
            crate::assembly::tasks::Placing::Reconfigure { plane } => {
                task.world_from_placed = crate::assembly::tasks::reconfigured_pose(
                    asm,
                    planned.picked,
                    &task.world_from_picked,
                    plane,
                    &world.table,
                )
                .ok_or(TaskError::NoRestingPose)?;
            }
            crate::assembly::tasks::Placing::Insert { base, world_from_base, direction } => {
                let base_pose = located(*base)?;
                let step = asm.steps.iter().find(|s| s.id == planned.step).ok_or(TaskError::UnknownStep)?;
                let StepOp::Insert { result, base_feature, .. } = &step.op else { return Err(TaskError::NotAnInsert) };
                let TreeNode::Subproduct { mate, .. } = &asm.tree[result.0] else { return Err(TaskError::NoMate) };
                let (normal, _) = asm.feature_in(*base, base_feature).ok_or(TaskError::NoBaseFeature)?;
                *world_from_base = base_pose;
                *direction = base_pose.rotation * normal;
                task.world_from_placed = base_pose * mate.base_from_inserted;
            }
        }
        for other in &mut task.others {
            if let Some(p) = self.pose(other.node) {
                other.world_from_node = p;
            }
        }
        Ok(task)
    }
}
