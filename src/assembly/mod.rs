//! The assembly tree of a program and the checks that make it a checked program.
//!
//! [`build`] resolves every name of the syntax tree against the part library and turns the
//! steps into a binary tree (thesis fig. 3.7) held in petgraph: a leaf per part instance, an
//! internal node per `P.I` with its mate. [`check`] then walks the steps in program order with
//! the resting orientation of every node and applies the rules of LANGUAGE.md that need
//! geometry (stable planes, inserts from above, grasps under task constraints).
//!
//! **Invariant:** a node's frame is its base-most part's frame; every pose the tree answers
//! is relative to that part ([`Assembly::owner_from_part`]).

mod build;
mod check;
mod dot;
mod frames;
pub mod product;
pub mod tasks;

pub use build::build;
pub use check::{UPWARD_TOLERANCE_DEG, check, tilt_deg};
pub use dot::{to_dot, to_text};
// An object's declared kind is part of what the tree answers, so the stages after checking
// read it here instead of reaching into the syntax tree.
pub use crate::dsl::ast::ObjectKind;

use crate::diag::Span;
use crate::geom::{Dir3, Iso3, Pt3};
use crate::parts::{FeatureId, PartType, PartTypeId, PlaneId, World};
use petgraph::graph::{DiGraph, NodeIndex};

/// A part instance (`part NAME : TYPE`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PartId(pub u32);

/// An `object` declaration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ObjectId(pub u32);

/// A node of the assembly tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub NodeIndex);

/// A step, by its position in the program (0-based; users see `number()`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StepId(pub u32);

impl StepId {
    /// The step number users see, counting from 1.
    pub fn number(self) -> usize {
        self.0 as usize + 1
    }
}

#[derive(Clone, Debug)]
pub struct PartInstance {
    pub name: String,
    pub type_name: String,
    /// `None` when the type could not be loaded (already reported).
    pub type_id: Option<PartTypeId>,
    pub leaf: NodeId,
    pub decl_span: Span,
}

#[derive(Clone, Debug)]
pub struct ObjectInstance {
    pub name: String,
    pub kind: ObjectKind,
    pub decl_span: Span,
}

/// How two nodes were joined (only insertion exists in language v1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operation {
    Insert,
}

/// The mate of a `P.I`: which features were joined and where the inserted node ended up.
#[derive(Clone, Debug)]
pub struct Mate {
    pub operation: Operation,
    pub inserted: FeatureRef,
    pub base: FeatureRef,
    /// Pose of the inserted node's frame in the base node's frame.
    pub base_from_inserted: Iso3,
}

#[derive(Clone, Debug)]
pub enum TreeNode {
    Part(PartId),
    Subproduct { name: String, step: StepId, mate: Box<Mate> },
}

/// What a child is to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Inserted,
    Base,
}

/// A plane of a part, as a step referred to it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneRef {
    pub part: PartId,
    pub plane: PlaneId,
    /// As the user wrote it, e.g. `radio.knob_l.Top`.
    pub written: String,
    pub span: Span,
}

/// A feature of a part, as a step referred to it.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureRef {
    pub part: PartId,
    pub feature: FeatureId,
    pub written: String,
    /// The feature name's span (where the caret goes).
    pub span: Span,
}

/// A node as a step referred to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeRef {
    pub node: NodeId,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum StepOp {
    Reconfigure {
        node: NodeRef,
        plane: PlaneRef,
        keep: Vec<PlaneRef>,
    },
    Insert {
        inserted: NodeRef,
        inserted_feature: FeatureRef,
        base: NodeRef,
        base_feature: FeatureRef,
        result: NodeId,
        keep: Vec<PlaneRef>,
    },
    PickUnknown {
        object: ObjectId,
        lift_m: f64,
    },
    PickTracked {
        object: ObjectId,
        lift_m: f64,
    },
    /// A step whose names did not resolve (already reported). `picked` is the node it most
    /// likely picks up; what that node rests on is unknown afterwards, so later checks of it
    /// stay quiet instead of reporting consequences of the first mistake.
    Unresolved {
        picked: Option<NodeId>,
    },
}

#[derive(Clone, Debug)]
pub struct Step {
    pub id: StepId,
    pub keyword: &'static str,
    pub span: Span,
    pub op: StepOp,
}

impl Step {
    /// The node a `P.R` or `P.I` picks up.
    pub fn picked(&self) -> Option<NodeId> {
        match &self.op {
            StepOp::Reconfigure { node, .. } => Some(node.node),
            StepOp::Insert { inserted, .. } => Some(inserted.node),
            StepOp::Unresolved { picked } => *picked,
            StepOp::PickUnknown { .. } | StepOp::PickTracked { .. } => None,
        }
    }
}

/// Default height a `P.U` or `P.T` lifts the object to (LANGUAGE.md).
pub const DEFAULT_LIFT_M: f64 = 0.10;

/// A program's parts, objects, steps and tree, with the part types and world it uses.
#[derive(Clone, Debug)]
pub struct Assembly {
    pub name: String,
    pub types: Vec<PartType>,
    pub world: Option<World>,
    /// The world file's name, for messages.
    pub world_name: Option<String>,
    pub parts: Vec<PartInstance>,
    pub objects: Vec<ObjectInstance>,
    pub tree: DiGraph<TreeNode, Role>,
    pub steps: Vec<Step>,
    /// Nodes that exist on their own after the last step.
    pub roots: Vec<NodeId>,
    /// Pose of every part in a frame shared by its final product, and which product that is.
    root_from_part: Vec<Iso3>,
    product_of: Vec<u32>,
    /// Frame-owning part of every node, by node index.
    node_owner: Vec<PartId>,
}

impl Assembly {
    pub fn part(&self, id: PartId) -> &PartInstance {
        &self.parts[id.0 as usize]
    }

    pub fn part_type(&self, id: PartId) -> Option<&PartType> {
        self.part(id).type_id.map(|t| &self.types[t.0 as usize])
    }

    pub fn object(&self, id: ObjectId) -> &ObjectInstance {
        &self.objects[id.0 as usize]
    }

    /// The part whose frame a node uses: the base-most part below it.
    pub fn owner(&self, node: NodeId) -> PartId {
        self.node_owner[node.0.index()]
    }

    pub fn node_name(&self, node: NodeId) -> &str {
        match &self.tree[node.0] {
            TreeNode::Part(p) => &self.part(*p).name,
            TreeNode::Subproduct { name, .. } => name,
        }
    }

    /// Pose of `part` in the frame of part `owner`; both must end in the same product.
    pub fn owner_from_part(&self, owner: PartId, part: PartId) -> Iso3 {
        debug_assert_eq!(self.product_of[owner.0 as usize], self.product_of[part.0 as usize]);
        self.root_from_part[owner.0 as usize].inverse() * self.root_from_part[part.0 as usize]
    }

    /// A plane's outward normal and point in the frame of node `frame` (which must contain
    /// the plane's part).
    pub fn plane_in(&self, frame: NodeId, plane: &PlaneRef) -> Option<(Dir3, Pt3)> {
        let p = self.part_type(plane.part)?.plane(plane.plane);
        let pose = self.owner_from_part(self.owner(frame), plane.part);
        Some((pose.rotation * p.normal, pose * p.point))
    }

    /// A feature's outward normal and point in the frame of node `frame`.
    pub fn feature_in(&self, frame: NodeId, feature: &FeatureRef) -> Option<(Dir3, Pt3)> {
        let f = self.part_type(feature.part)?.feature(feature.feature);
        let pose = self.owner_from_part(self.owner(frame), feature.part);
        Some((pose.rotation * f.normal, pose * f.point))
    }

    /// Children of a subproduct: (inserted, base).
    pub fn children(&self, node: NodeId) -> Option<(NodeId, NodeId)> {
        let mut inserted = None;
        let mut base = None;
        for edge in self.tree.edges(node.0) {
            use petgraph::visit::EdgeRef;
            match edge.weight() {
                Role::Inserted => inserted = Some(NodeId(edge.target())),
                Role::Base => base = Some(NodeId(edge.target())),
            }
        }
        Some((inserted?, base?))
    }

    /// Edges from the root to the deepest leaf, over all roots.
    pub fn depth(&self) -> usize {
        // Children are always created before their parents, so index order is topological.
        let mut depth = vec![0usize; self.tree.node_count()];
        for index in self.tree.node_indices() {
            if let Some((a, b)) = self.children(NodeId(index)) {
                depth[index.index()] = 1 + depth[a.0.index()].max(depth[b.0.index()]);
            }
        }
        self.roots.iter().map(|r| depth[r.0.index()]).max().unwrap_or(0)
    }
}
