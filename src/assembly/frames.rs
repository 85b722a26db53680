//! Poses of parts in the frames of the nodes that contain them.
//!
//! A node's frame is the frame of its base-most part (subproducts inherit the frame of their
//! base node, LANGUAGE.md), so a part's pose in any node that contains it is the pose of that
//! part relative to the node's frame-owning part. Mating two nodes fixes the relative pose of
//! their owners once and for all, so poses are kept in a union-find whose links carry rigid
//! transforms: path compression composes them, union by size keeps trees flat, and a chain of
//! a hundred thousand inserts costs amortized constant time per query.

use super::PartId;
use crate::geom::Iso3;

#[derive(Clone, Debug, Default)]
pub struct Frames {
    parent: Vec<u32>,
    /// Pose of each part in its union-find parent's frame.
    parent_from_part: Vec<Iso3>,
    size: Vec<u32>,
}

impl Frames {
    pub fn with_capacity(parts: usize) -> Self {
        Frames {
            parent: Vec::with_capacity(parts),
            parent_from_part: Vec::with_capacity(parts),
            size: Vec::with_capacity(parts),
        }
    }

    /// Adds a part that is alone in its own node.
    pub fn add_part(&mut self) -> PartId {
        let id = self.parent.len() as u32;
        self.parent.push(id);
        self.parent_from_part.push(Iso3::identity());
        self.size.push(1);
        PartId(id)
    }

    /// The union-find root of `part` and the pose of `part` in the root's frame, compressing
    /// the path on the way (iteratively: trees may be deep before compression).
    fn find(&mut self, part: PartId) -> (u32, Iso3) {
        let mut path = Vec::new();
        let mut x = part.0;
        while self.parent[x as usize] != x {
            path.push(x);
            x = self.parent[x as usize];
        }
        let root = x;
        // Walk from the node nearest the root down, composing root_from_node.
        let mut root_from_above = Iso3::identity();
        for &node in path.iter().rev() {
            let root_from_node = root_from_above * self.parent_from_part[node as usize];
            self.parent[node as usize] = root;
            self.parent_from_part[node as usize] = root_from_node;
            root_from_above = root_from_node;
        }
        let pose = if path.is_empty() { Iso3::identity() } else { self.parent_from_part[part.0 as usize] };
        (root, pose)
    }

    /// Whether two parts are in the same node.
    pub fn same_node(&mut self, a: PartId, b: PartId) -> bool {
        self.find(a).0 == self.find(b).0
    }

    /// For every part: an identifier of its final node and its pose in a frame shared by all
    /// parts of that node. Relative poses of two parts of one node follow from these.
    pub fn flatten(&mut self) -> (Vec<u32>, Vec<Iso3>) {
        (0..self.parent.len() as u32).map(|p| self.find(PartId(p))).unzip()
    }

    /// Pose of `part` in the frame of `owner`. Both must be in the same node.
    pub fn owner_from_part(&mut self, owner: PartId, part: PartId) -> Iso3 {
        let (root_a, root_from_owner) = self.find(owner);
        let (root_b, root_from_part) = self.find(part);
        debug_assert_eq!(root_a, root_b, "parts of different nodes have no relative pose");
        root_from_owner.inverse() * root_from_part
    }

    /// Records that the node owned by `inserted_owner` sits at `base_from_inserted` in the
    /// frame of the node owned by `base_owner`.
    pub fn merge(&mut self, base_owner: PartId, inserted_owner: PartId, base_from_inserted: Iso3) {
        let (rb, rb_from_b) = self.find(base_owner);
        let (ra, ra_from_a) = self.find(inserted_owner);
        if ra == rb {
            return;
        }
        let rb_from_ra = rb_from_b * base_from_inserted * ra_from_a.inverse();
        let (child, parent, parent_from_child) = if self.size[ra as usize] <= self.size[rb as usize] {
            (ra, rb, rb_from_ra)
        } else {
            (rb, ra, rb_from_ra.inverse())
        };
        self.parent[child as usize] = parent;
        self.parent_from_part[child as usize] = parent_from_child;
        self.size[parent as usize] += self.size[child as usize];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Rot3, Vec3};

    fn pose(x: f64, yaw: f64) -> Iso3 {
        Iso3::from_parts(Vec3::new(x, 0.0, 0.0).into(), Rot3::from_axis_angle(&Vec3::z_axis(), yaw))
    }

    fn close(a: &Iso3, b: &Iso3) -> bool {
        (a.translation.vector - b.translation.vector).norm() < 1e-9 && a.rotation.angle_to(&b.rotation) < 1e-9
    }

    #[test]
    fn composes_mates_in_any_union_order() {
        let mut f = Frames::default();
        let parts: Vec<PartId> = (0..6).map(|_| f.add_part()).collect();
        // Chain: part k sits at pose(1, 0.1) in part k-1's frame, built in shuffled order.
        f.merge(parts[3], parts[4], pose(1.0, 0.1));
        f.merge(parts[0], parts[1], pose(1.0, 0.1));
        f.merge(parts[4], parts[5], pose(1.0, 0.1));
        f.merge(parts[1], parts[2], pose(1.0, 0.1));
        f.merge(parts[2], parts[3], pose(1.0, 0.1));
        let mut expected = Iso3::identity();
        for k in 1..6 {
            expected *= pose(1.0, 0.1);
            assert!(close(&f.owner_from_part(parts[0], parts[k]), &expected), "part {k}");
        }
        let three_from_five = pose(1.0, 0.1) * pose(1.0, 0.1);
        assert!(close(&f.owner_from_part(parts[3], parts[5]), &three_from_five));
    }

    #[test]
    fn deep_chains_do_not_overflow() {
        let mut f = Frames::default();
        let parts: Vec<PartId> = (0..200_000).map(|_| f.add_part()).collect();
        for k in (1..parts.len()).rev() {
            f.merge(parts[k - 1], parts[k], pose(0.0, 0.0));
        }
        assert!(close(&f.owner_from_part(parts[0], parts[199_999]), &Iso3::identity()));
    }
}
