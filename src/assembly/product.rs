//! The product a program builds, apart from the order its steps build it in: its parts, the
//! mates of its `P.I` steps, and how every part lies in the world file at the start. The
//! sequence planner (`crate::sequence`) searches orders of this; the program it came from is
//! one of them.
//!
//! A mate keeps its direction (which feature goes into which): that is part of the product,
//! as the thesis's sequences of fig. 3.26 all insert the knobs into the panel and the panel
//! onto the case. The `keep` planes of a `P.I` travel with its mate; those of a `P.R` belong
//! to an orientation the new order may never take, and are dropped.

use super::{Assembly, FeatureRef, PartId, PlaneRef, StepId, StepOp};
use crate::parts::PlaneId;

/// A set of a product's parts, one bit per [`PartId`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct PartSet(pub u64);

impl PartSet {
    pub fn one(part: PartId) -> PartSet {
        PartSet(1 << part.0)
    }

    pub fn contains(self, part: PartId) -> bool {
        self.0 & (1 << part.0) != 0
    }

    pub fn union(self, other: PartSet) -> PartSet {
        PartSet(self.0 | other.0)
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// What every node of the program's tree holds, by node index: a leaf its part, a
/// subproduct its children's parts (indices are topological, children before parents).
pub fn node_parts(asm: &Assembly) -> Vec<PartSet> {
    let mut holds = vec![PartSet::default(); asm.tree.node_count()];
    for (i, part) in asm.parts.iter().enumerate() {
        holds[part.leaf.0.index()] = PartSet::one(PartId(i as u32));
    }
    for index in asm.tree.node_indices() {
        if let Some((a, b)) = asm.children(super::NodeId(index)) {
            holds[index.index()] = holds[a.0.index()].union(holds[b.0.index()]);
        }
    }
    holds
}

/// The most parts a product may have ([`PartSet`] is a 64-bit set).
pub const MAX_PARTS: usize = 64;

/// One mate of the product: the feature that goes in, the one it goes into, and the planes
/// its step asked to keep free.
#[derive(Clone, Debug)]
pub struct ProductMate {
    pub inserted: FeatureRef,
    pub base: FeatureRef,
    pub keep: Vec<PlaneRef>,
    /// The program's step that made it.
    pub step: StepId,
}

/// The product of a checked program.
#[derive(Clone, Debug)]
pub struct Product {
    pub mates: Vec<ProductMate>,
    /// Per part: the plane it rests on in the world file.
    pub initial_rest: Vec<PlaneId>,
    /// Per part: where on the table it stands in the world file (its frame's x and y).
    pub initial_xy: Vec<[f64; 2]>,
    /// The names the program gives its subproducts, with the parts each holds.
    pub names: Vec<(PartSet, String)>,
}

/// Why a program has no product to sequence.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProductError {
    #[error("the program has no `P.I` step: there is nothing to assemble, so no order to choose")]
    NoInsert,
    #[error("the program names no world file to start from")]
    NoWorld,
    #[error("the product has {0} parts; sequences are planned for at most {MAX_PARTS}")]
    TooManyParts(usize),
    #[error("`{0}` has no place in the world file or no part type")]
    Unplaced(String),
    #[error("step {0} did not resolve")]
    Unresolved(usize),
}

impl Product {
    /// The product of `asm`, which must have checked clean.
    pub fn of(asm: &Assembly) -> Result<Product, ProductError> {
        let world = asm.world.as_ref().ok_or(ProductError::NoWorld)?;
        if asm.parts.len() > MAX_PARTS {
            return Err(ProductError::TooManyParts(asm.parts.len()));
        }
        let mut initial_rest = Vec::with_capacity(asm.parts.len());
        let mut initial_xy = Vec::with_capacity(asm.parts.len());
        for (i, part) in asm.parts.iter().enumerate() {
            let placement = world.parts.iter().find(|w| w.name == part.name);
            let rest = placement.zip(asm.part_type(PartId(i as u32))).and_then(|(p, ty)| ty.plane_id(&p.rest));
            let (Some(placement), Some(rest)) = (placement, rest) else {
                return Err(ProductError::Unplaced(part.name.clone()));
            };
            initial_rest.push(rest);
            initial_xy.push(placement.pose.xy_m);
        }
        let holds = node_parts(asm);
        let mut mates = Vec::new();
        let mut names = Vec::new();
        for step in &asm.steps {
            match &step.op {
                StepOp::Insert { inserted_feature, base_feature, result, keep, .. } => {
                    names.push((holds[result.0.index()], asm.node_name(*result).to_string()));
                    mates.push(ProductMate {
                        inserted: inserted_feature.clone(),
                        base: base_feature.clone(),
                        keep: keep.clone(),
                        step: step.id,
                    });
                }
                StepOp::Unresolved { .. } => return Err(ProductError::Unresolved(step.id.number())),
                StepOp::Reconfigure { .. } | StepOp::PickUnknown { .. } | StepOp::PickTracked { .. } => {}
            }
        }
        if mates.is_empty() {
            return Err(ProductError::NoInsert);
        }
        Ok(Product { mates, initial_rest, initial_xy, names })
    }

    /// Every part of the product.
    pub fn all(&self) -> PartSet {
        PartSet(if self.initial_rest.len() == 64 { u64::MAX } else { (1u64 << self.initial_rest.len()) - 1 })
    }
}
