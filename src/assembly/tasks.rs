//! What each pick step asks of the robot: the node it picks, the task-constraint planes T of
//! eq. 3.6 in that node's frame, where the node lies before the step and where it must be
//! after it, and what else stands on the table at the time.
//!
//! The steps are replayed from the world file: every part starts resting on its plane at its
//! world pose; a `P.R` puts its node back at the same spot on the table (the same x and y of
//! its frame, turned about the vertical as little as possible) resting on the new plane; a
//! `P.I` moves the inserted node to its mated pose on the base node, and the new node takes
//! the base node's frame and pose.
//!
//! The planes of a step (thesis 3.7.1: the contact face before the grasp, the face relevant
//! after it): for `P.R` the plane the node rests on now and the one it will rest on; for
//! `P.I` the plane the inserted node rests on now and its mating face; then the `keep`
//! planes. A plane facing the same way as one already in T adds nothing (T is a set of
//! normals).

use super::*;
use crate::geom::Rot3;
use crate::geom::shape::Shape;
use crate::parts::PlanarPose;
use crate::parts::world::resting_pose;

/// Why a plane is a task constraint of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneRole {
    RestsOnNow,
    WillRestOn,
    MatingFace,
    Keep,
}

impl PlaneRole {
    pub fn describe(self) -> &'static str {
        match self {
            PlaneRole::RestsOnNow => "the plane it rests on now",
            PlaneRole::WillRestOn => "the plane it will rest on",
            PlaneRole::MatingFace => "its mating face",
            PlaneRole::Keep => "to keep free",
        }
    }
}

/// One task-constraint plane: its outward normal in the picked node's frame, its name as the
/// user would write it, and why it is there.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskPlane {
    pub normal: Dir3,
    pub name: String,
    pub role: PlaneRole,
}

/// Adds a plane unless one facing the same way is there already; says whether it was added.
pub(crate) fn push_plane(planes: &mut Vec<TaskPlane>, normal: Dir3, name: String, role: PlaneRole) -> bool {
    if planes.iter().any(|p| p.normal.dot(&normal) > 1.0 - 1e-9) {
        return false;
    }
    planes.push(TaskPlane { normal, name, role });
    true
}

/// Adds a step's `keep` planes; returns those that added nothing, each with the plane already
/// there that faces the same way.
pub(crate) fn push_keeps<'k>(
    asm: &Assembly,
    node: NodeId,
    keep: &'k [PlaneRef],
    planes: &mut Vec<TaskPlane>,
) -> Vec<(&'k PlaneRef, TaskPlane)> {
    let mut redundant = Vec::new();
    for k in keep {
        let Some((normal, _)) = asm.plane_in(node, k) else { continue };
        if let Some(existing) = planes.iter().find(|p| p.normal.dot(&normal) > 1.0 - 1e-9) {
            redundant.push((k, existing.clone()));
            continue;
        }
        planes.push(TaskPlane { normal, name: k.written.clone(), role: PlaneRole::Keep });
    }
    redundant
}

/// How a step puts its node down.
#[derive(Clone, Debug, PartialEq)]
pub enum Placing {
    /// `P.R`: back on the table, resting on `plane`.
    Reconfigure { plane: PlaneRef },
    /// `P.I`: into the base node. `world_from_base` is where the base node stands; the insert
    /// runs along `-direction` (the base feature's outward normal, in the world).
    Insert { base: NodeId, world_from_base: Iso3, direction: Dir3 },
}

/// A node standing on the table at some point of the program.
#[derive(Clone, Debug)]
pub struct Standing {
    pub node: NodeId,
    pub world_from_node: Iso3,
}

/// What one `P.R` or `P.I` step asks of the robot.
#[derive(Clone, Debug)]
pub struct StepTask {
    pub step: StepId,
    pub picked: NodeId,
    /// T of eq. 3.6, in the picked node's frame.
    pub planes: Vec<TaskPlane>,
    /// Where the picked node lies when the step begins.
    pub world_from_picked: Iso3,
    /// Where it must be when the step ends.
    pub world_from_placed: Iso3,
    pub placing: Placing,
    /// Every other node on the table while the step runs (for the insert, the base among
    /// them).
    pub others: Vec<Standing>,
}

/// Why the steps cannot be replayed: the program did not check.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReplayError {
    #[error("the program has no world file to start from")]
    NoWorld,
    #[error("`{0}` has no place in the world file or no part type")]
    Unplaced(String),
    #[error("step {0} did not resolve")]
    Unresolved(usize),
    #[error("`{0}` is picked before anything says how it rests")]
    UnknownRest(String),
}

/// The parts below a node.
pub fn parts_below(asm: &Assembly, node: NodeId) -> Vec<PartId> {
    let mut out = Vec::new();
    let mut stack = vec![node];
    while let Some(n) = stack.pop() {
        match &asm.tree[n.0] {
            TreeNode::Part(p) => out.push(*p),
            TreeNode::Subproduct { .. } => {
                if let Some((a, b)) = asm.children(n) {
                    stack.push(b);
                    stack.push(a);
                }
            }
        }
    }
    out
}

/// A node's solid in its own frame: its part's shape, or the shapes of all its parts at
/// their mated poses.
pub fn node_shape(asm: &Assembly, node: NodeId) -> Option<Shape> {
    let owner = asm.owner(node);
    let parts = parts_below(asm, node);
    if let [only] = parts.as_slice() {
        return Some(asm.part_type(*only)?.shape.clone());
    }
    let mut members = Vec::with_capacity(parts.len());
    for p in parts {
        members.push((asm.owner_from_part(owner, p), asm.part_type(p)?.shape.clone()));
    }
    Some(Shape::Compound(members))
}

/// The rotation about the vertical closest to `r` (its twist about z).
fn nearest_yaw(r: &Rot3) -> f64 {
    let q = r.quaternion();
    if q.k.abs() < 1e-12 && q.w.abs() < 1e-12 { 0.0 } else { 2.0 * q.k.atan2(q.w) }
}

/// Replays the steps of a checked program from its world file.
pub fn replay(asm: &Assembly) -> Result<Vec<StepTask>, ReplayError> {
    let world = asm.world.as_ref().ok_or(ReplayError::NoWorld)?;
    let n = asm.tree.node_count();
    let mut pose: Vec<Option<Iso3>> = vec![None; n];
    let mut rest: Vec<Option<PlaneId>> = vec![None; n];
    for part in &asm.parts {
        let placement = world.parts.iter().find(|w| w.name == part.name);
        let (Some(placement), Some(ty)) = (placement, part.type_id.map(|t| &asm.types[t.0 as usize])) else {
            return Err(ReplayError::Unplaced(part.name.clone()));
        };
        let plane = ty.plane_id(&placement.rest).ok_or_else(|| ReplayError::Unplaced(part.name.clone()))?;
        let leaf = part.leaf.0.index();
        pose[leaf] = Some(resting_pose(&ty.shape, &ty.plane(plane).normal, &placement.pose, &world.table));
        rest[leaf] = Some(plane);
    }
    // Nodes on the table: every part at first; a `P.I` replaces its two nodes by the new one.
    let mut standing: Vec<NodeId> = asm.parts.iter().map(|p| p.leaf).collect();
    let mut tasks = Vec::new();
    for (index, step) in asm.steps.iter().enumerate() {
        match &step.op {
            StepOp::Reconfigure { node, plane, keep } => {
                let name = asm.node_name(node.node).to_string();
                let i = node.node.0.index();
                let (Some(before), Some(current)) = (pose[i], rest[i]) else {
                    return Err(ReplayError::UnknownRest(name));
                };
                let (ty, mut planes) = resting_now(asm, node.node, current)?;
                let (new_normal, _) =
                    asm.plane_in(node.node, plane).ok_or_else(|| ReplayError::Unplaced(name.clone()))?;
                push_plane(
                    &mut planes,
                    new_normal,
                    format!("{name}.{}", ty.plane(plane.plane).name),
                    PlaneRole::WillRestOn,
                );
                push_keeps(asm, node.node, keep, &mut planes);
                let after = reconfigured_pose(asm, node.node, &before, plane, &world.table)
                    .ok_or_else(|| ReplayError::Unplaced(name.clone()))?;
                tasks.push(StepTask {
                    step: step.id,
                    picked: node.node,
                    planes,
                    world_from_picked: before,
                    world_from_placed: after,
                    placing: Placing::Reconfigure { plane: plane.clone() },
                    others: others(&standing, node.node, &pose),
                });
                pose[i] = Some(after);
                rest[i] = Some(plane.plane);
            }
            StepOp::Insert { inserted, inserted_feature, base, base_feature, result, keep } => {
                let name = asm.node_name(inserted.node).to_string();
                let (a, b) = (inserted.node.0.index(), base.node.0.index());
                let (Some(before), Some(current), Some(world_from_base)) = (pose[a], rest[a], pose[b]) else {
                    return Err(ReplayError::UnknownRest(name));
                };
                let (_, mut planes) = resting_now(asm, inserted.node, current)?;
                let (mating, _) = asm
                    .feature_in(inserted.node, inserted_feature)
                    .ok_or_else(|| ReplayError::Unplaced(name.clone()))?;
                push_plane(&mut planes, mating, inserted_feature.written.clone(), PlaneRole::MatingFace);
                push_keeps(asm, inserted.node, keep, &mut planes);
                let TreeNode::Subproduct { mate, .. } = &asm.tree[result.0] else {
                    return Err(ReplayError::Unresolved(index + 1));
                };
                let (base_normal, _) =
                    asm.feature_in(base.node, base_feature).ok_or_else(|| ReplayError::Unplaced(name.clone()))?;
                let after = world_from_base * mate.base_from_inserted;
                tasks.push(StepTask {
                    step: step.id,
                    picked: inserted.node,
                    planes,
                    world_from_picked: before,
                    world_from_placed: after,
                    placing: Placing::Insert {
                        base: base.node,
                        world_from_base,
                        direction: world_from_base.rotation * base_normal,
                    },
                    others: others(&standing, inserted.node, &pose),
                });
                let r = result.0.index();
                pose[r] = Some(world_from_base);
                rest[r] = rest[b];
                standing.retain(|s| *s != inserted.node && *s != base.node);
                standing.push(*result);
            }
            StepOp::PickUnknown { .. } | StepOp::PickTracked { .. } => {}
            StepOp::Unresolved { .. } => return Err(ReplayError::Unresolved(index + 1)),
        }
    }
    Ok(tasks)
}

/// Where a `P.R` puts `node`, which stands at `before`: back at the same spot of the table
/// (the x and y of its frame), resting on `plane`, turned about the vertical as little as
/// the new orientation allows.
pub fn reconfigured_pose(
    asm: &Assembly,
    node: NodeId,
    before: &Iso3,
    plane: &PlaneRef,
    table: &crate::parts::Table,
) -> Option<Iso3> {
    let (normal, _) = asm.plane_in(node, plane)?;
    let shape = node_shape(asm, node)?;
    let upright = crate::geom::resting_rotation(&normal);
    let yaw = nearest_yaw(&(before.rotation * upright.inverse()));
    let at = PlanarPose { xy_m: [before.translation.x, before.translation.y], yaw_rad: yaw };
    Some(resting_pose(&shape, &normal, &at, table))
}

/// The picked node's part type and the first task plane of every step: the plane it rests
/// on now.
fn resting_now(asm: &Assembly, node: NodeId, current: PlaneId) -> Result<(&PartType, Vec<TaskPlane>), ReplayError> {
    let name = asm.node_name(node);
    let ty = asm.part_type(asm.owner(node)).ok_or_else(|| ReplayError::Unplaced(name.to_string()))?;
    let plane = ty.plane(current);
    let mut planes = Vec::new();
    push_plane(&mut planes, plane.normal, format!("{name}.{}", plane.name), PlaneRole::RestsOnNow);
    Ok((ty, planes))
}

fn others(standing: &[NodeId], picked: NodeId, pose: &[Option<Iso3>]) -> Vec<Standing> {
    standing
        .iter()
        .filter(|s| **s != picked)
        .filter_map(|s| Some(Standing { node: *s, world_from_node: pose[s.0.index()]? }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    #[test]
    fn nearest_yaw_recovers_a_turn_about_the_vertical() {
        for yaw in [-2.5, -0.3, 0.0, 0.7, 3.0] {
            let r = Rot3::from_axis_angle(&Vec3::z_axis(), yaw);
            assert!((nearest_yaw(&r) - yaw).abs() < 1e-12);
            // Tilted a little: the twist stays close.
            let tilted = r * Rot3::from_axis_angle(&Vec3::x_axis(), 0.1);
            assert!((nearest_yaw(&tilted) - yaw).abs() < 0.01);
        }
    }
}
