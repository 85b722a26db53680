//! Meshes as vendors ship them, mended where the mending is sound, so that
//! [`check_closed`](super::objects::check_closed) can accept them: corners welded, triangles
//! that repeat a corner dropped, zero-area slivers folded into their neighbour, repeated
//! triangles dropped, windings made consistent, and small holes closed.
//!
//! Each repair keeps the solid the mesh describes:
//! - a triangle that repeats a corner runs its one real edge there and back, so it adds
//!   nothing to any edge's balance, and dropping it changes no surface;
//! - a sliver (three distinct corners on one line) is a T-junction: the neighbour across its
//!   long edge has the middle corner on that edge without using it. Splitting that neighbour at
//!   the middle corner and dropping the sliver gives the same surface, closed;
//! - a corner of an open edge that lies on another triangle's edge (a T-junction without a
//!   sliver) splits that triangle there: the surface is the same, and the pieces it makes
//!   either close the opening or cancel a triangle that covered the same place the other way
//!   (next rule);
//! - of triangles with the same corners, one copy is kept when they wind alike; a pair that
//!   winds oppositely is a fin of no volume, and both go;
//! - windings follow the first triangle of each connected piece across every shared edge
//!   (two neighbours must run their edge in opposite directions); the piece is then turned
//!   outward by its volume's sign;
//! - a loop of at most [`MAX_HOLE_EDGES`] open edges is a small hole and is closed by a fan of
//!   triangles from its first corner, wound against the edges around it. A bigger opening is
//!   a shape the file does not give, and is left for `check_closed` to refuse.

use super::objects::{is_degenerate, outward_pieces, welded};
use crate::geom::shape::Mesh;
use std::collections::{HashMap, HashSet, VecDeque};

/// The most edges a hole may have to be closed.
pub const MAX_HOLE_EDGES: usize = 16;

/// What [`repaired`] changed, for the warning a command prints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Repairs {
    /// Triangles that repeat a corner, dropped.
    pub repeated_corner: usize,
    /// Zero-area slivers folded into their neighbour.
    pub slivers: usize,
    /// Triangles split at a corner of an open edge that lies on one of their edges.
    pub t_junctions: usize,
    /// Copies of a triangle dropped (both of an opposite pair).
    pub duplicates: usize,
    /// Triangles turned to wind as their neighbours do.
    pub flipped: usize,
    /// Holes closed.
    pub holes: usize,
}

impl Repairs {
    pub fn is_empty(&self) -> bool {
        *self == Repairs::default()
    }

    /// `dropped 2 zero-area slivers, closed 1 hole`: what changed, in words.
    pub fn describe(&self) -> String {
        let count = |n: usize, one: &str, many: &str| match n {
            0 => None,
            1 => Some(format!("1 {one}")),
            n => Some(format!("{n} {many}")),
        };
        let parts: Vec<String> = [
            count(
                self.repeated_corner,
                "triangle that repeats a corner dropped",
                "triangles that repeat a corner dropped",
            ),
            count(
                self.slivers,
                "zero-area sliver folded into its neighbour",
                "zero-area slivers folded into their neighbours",
            ),
            count(
                self.t_junctions,
                "triangle split at a corner on its edge",
                "triangles split at a corner on their edges",
            ),
            count(self.duplicates, "repeated triangle dropped", "repeated triangles dropped"),
            count(
                self.flipped,
                "triangle turned to wind as its neighbours",
                "triangles turned to wind as their neighbours",
            ),
            count(self.holes, "small hole closed", "small holes closed"),
        ]
        .into_iter()
        .flatten()
        .collect();
        parts.join(", ")
    }
}

/// `mesh` welded and mended (see the module's doc); what was changed.
pub fn repaired(mesh: &Mesh) -> (Mesh, Repairs) {
    let mut mesh = welded(mesh);
    let mut repairs = Repairs::default();
    let valid = |t: &[u32; 3], n: usize| t.iter().all(|&i| (i as usize) < n);
    let n = mesh.vertices.len();
    if mesh.triangles.iter().any(|t| !valid(t, n))
        || mesh.vertices.iter().any(|v| !v.coords.iter().all(|c| c.is_finite()))
    {
        // Nothing sound can be done; check_closed names the problem.
        return (mesh, repairs);
    }
    let before = mesh.triangles.len();
    mesh.triangles.retain(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0]);
    repairs.repeated_corner = before - mesh.triangles.len();
    repairs.slivers = fold_slivers(&mut mesh);
    repairs.t_junctions = split_t_junctions(&mut mesh);
    repairs.duplicates = drop_duplicates(&mut mesh);
    repairs.flipped = orient(&mut mesh);
    repairs.holes = close_holes(&mut mesh);
    (outward_pieces(mesh), repairs)
}

/// Which side of triangle `t` runs from corner `a` to corner `b`, if one does.
fn side_running(t: &[u32; 3], a: u32, b: u32) -> Option<usize> {
    (0..3).find(|&e| t[e] == a && t[(e + 1) % 3] == b)
}

/// How many triangles use each edge, by its corners (lower index first).
fn edge_uses(mesh: &Mesh) -> HashMap<[u32; 2], usize> {
    let mut uses: HashMap<[u32; 2], usize> = HashMap::new();
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *uses.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    uses
}

/// Folds every zero-area sliver into the neighbour across its long edge; returns how many.
fn fold_slivers(mesh: &mut Mesh) -> usize {
    let mut folded = 0;
    // A sliver's fold may make another triangle a sliver's neighbour anew: a few passes.
    for _ in 0..4 {
        let Some(k) = mesh.triangles.iter().position(|t| is_degenerate(mesh, t)) else { break };
        let mut progress = false;
        let mut k = Some(k);
        while let Some(s) = k {
            let t = mesh.triangles[s];
            let p = t.map(|i| mesh.vertices[i as usize]);
            // The middle corner is the one opposite the longest edge.
            let len = |i: usize, j: usize| (p[i] - p[j]).norm_squared();
            let middle = (0..3)
                .max_by(|&i, &j| len((i + 1) % 3, (i + 2) % 3).total_cmp(&len((j + 1) % 3, (j + 2) % 3)))
                .unwrap_or(0);
            let (a, c, b) = (t[(middle + 1) % 3], t[(middle + 2) % 3], t[middle]);
            // The neighbour runs the long edge c -> a (the sliver runs a -> c).
            let neighbour = mesh
                .triangles
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != s)
                .find_map(|(i, u)| Some((i, side_running(u, c, a)?)));
            if let Some((m, e)) = neighbour {
                let x = mesh.triangles[m][(e + 2) % 3];
                mesh.triangles[m] = [c, b, x];
                mesh.triangles.push([b, a, x]);
                mesh.triangles.swap_remove(s);
                folded += 1;
                progress = true;
            } else {
                // No neighbour runs the edge the other way: leave it for check_closed.
                break;
            }
            k = mesh.triangles.iter().position(|t| is_degenerate(mesh, t));
        }
        if !progress {
            break;
        }
    }
    folded
}

/// Splits every triangle that has a corner of an open edge on one of its edges (strictly
/// inside it, off its line by at most a millionth of its length); returns how many splits.
fn split_t_junctions(mesh: &mut Mesh) -> usize {
    let mut splits = 0;
    // Each split may leave another corner open on the new edges: a few passes.
    for _ in 0..8 {
        let uses = edge_uses(mesh);
        let mut open: Vec<u32> = uses.iter().filter(|(_, n)| **n == 1).flat_map(|(e, _)| *e).collect();
        open.sort_unstable();
        open.dedup();
        if open.is_empty() {
            break;
        }
        let mut split = None;
        'search: for (k, t) in mesh.triangles.iter().enumerate() {
            for e in 0..3 {
                let (c, d) = (t[e], t[(e + 1) % 3]);
                let (pc, pd) = (mesh.vertices[c as usize], mesh.vertices[d as usize]);
                let along = pd - pc;
                let length2 = along.norm_squared();
                for &v in &open {
                    if v == c || v == d || t.contains(&v) {
                        continue;
                    }
                    let w = mesh.vertices[v as usize] - pc;
                    let s = w.dot(&along) / length2;
                    if s > 1e-9 && s < 1.0 - 1e-9 && (w - along * s).norm_squared() <= 1e-12 * length2 {
                        split = Some((k, e, v));
                        break 'search;
                    }
                }
            }
        }
        let Some((k, e, v)) = split else { break };
        let t = mesh.triangles[k];
        let (c, d, x) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
        mesh.triangles[k] = [c, v, x];
        mesh.triangles.push([v, d, x]);
        splits += 1;
    }
    splits
}

/// Drops repeated triangles; returns how many went.
fn drop_duplicates(mesh: &mut Mesh) -> usize {
    let key = |t: &[u32; 3]| {
        let mut s = *t;
        s.sort_unstable();
        s
    };
    // Whether two windings of the same corners agree: a rotation of one another.
    let same_winding = |a: &[u32; 3], b: &[u32; 3]| (0..3).any(|r| (0..3).all(|i| a[i] == b[(i + r) % 3]));
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(mesh.triangles.len());
    let mut at: HashMap<[u32; 3], usize> = HashMap::new();
    let mut gone: HashSet<usize> = HashSet::new();
    let mut dropped = 0;
    for t in &mesh.triangles {
        match at.get(&key(t)) {
            Some(&i) if !gone.contains(&i) && same_winding(&kept[i], t) => dropped += 1,
            Some(&i) if !gone.contains(&i) => {
                gone.insert(i);
                dropped += 2;
            }
            _ => {
                at.insert(key(t), kept.len());
                kept.push(*t);
            }
        }
    }
    mesh.triangles = kept.into_iter().enumerate().filter(|(i, _)| !gone.contains(i)).map(|(_, t)| t).collect();
    dropped
}

/// Makes neighbours wind consistently, piece by piece from each piece's first triangle;
/// returns how many triangles were turned. Edges of more than two triangles are skipped.
fn orient(mesh: &mut Mesh) -> usize {
    let mut by_edge: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            by_edge.entry([a.min(b), a.max(b)]).or_default().push(i);
        }
    }
    let mut seen = vec![false; mesh.triangles.len()];
    let mut flipped = 0;
    for start in 0..mesh.triangles.len() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut queue = VecDeque::from([start]);
        // The piece's triangles, and which of them were turned.
        let mut piece = vec![start];
        let mut turned = Vec::new();
        while let Some(i) = queue.pop_front() {
            let t = mesh.triangles[i];
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                let Some(users) = by_edge.get(&[a.min(b), a.max(b)]) else { continue };
                let [p, q] = users.as_slice() else { continue };
                let j = if *p == i { *q } else { *p };
                if seen[j] {
                    continue;
                }
                seen[j] = true;
                // The neighbour must run the shared edge b -> a.
                if side_running(&mesh.triangles[j], a, b).is_some() {
                    mesh.triangles[j].swap(1, 2);
                    turned.push(j);
                }
                piece.push(j);
                queue.push_back(j);
            }
        }
        // Had the first triangle been the odd one out, nearly all were turned: turn the piece
        // back whole, so that the fewest triangles change (which way it faces is decided by
        // its volume afterwards).
        if 2 * turned.len() > piece.len() {
            for &i in &piece {
                mesh.triangles[i].swap(1, 2);
            }
            flipped += piece.len() - turned.len();
        } else {
            flipped += turned.len();
        }
    }
    flipped
}

/// Closes every loop of open edges with at most [`MAX_HOLE_EDGES`] edges; returns how many.
fn close_holes(mesh: &mut Mesh) -> usize {
    let uses = edge_uses(mesh);
    // An open edge a -> b of a triangle: the patch must run b -> a. Follow the loop by the
    // patch's direction: from b to a, then from a on.
    let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if uses[&[a.min(b), a.max(b)]] == 1 {
                next.entry(b).or_default().push(a);
            }
        }
    }
    let mut closed = 0;
    let starts: Vec<u32> = {
        let mut s: Vec<u32> = next.keys().copied().collect();
        s.sort_unstable();
        s
    };
    let mut used: HashSet<u32> = HashSet::new();
    for start in starts {
        if used.contains(&start) {
            continue;
        }
        let mut hole = vec![start];
        let mut at = start;
        let simple = loop {
            let Some([to]) = next.get(&at).map(Vec::as_slice) else { break false };
            if *to == start {
                break true;
            }
            if hole.contains(to) || hole.len() > MAX_HOLE_EDGES {
                break false;
            }
            hole.push(*to);
            at = *to;
        };
        if !simple || hole.len() < 3 || hole.len() > MAX_HOLE_EDGES {
            continue;
        }
        used.extend(hole.iter().copied());
        for k in 1..hole.len() - 1 {
            mesh.triangles.push([hole[0], hole[k], hole[k + 1]]);
        }
        closed += 1;
    }
    closed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pt3;
    use crate::perception::objects::{check_closed, unit_cube as cube, volume_m3};

    #[test]
    fn a_clean_cube_is_left_as_it_is() {
        let (mended, repairs) = repaired(&cube());
        assert!(repairs.is_empty(), "{repairs:?}");
        assert_eq!(check_closed(&mended), Ok(()));
        assert!((volume_m3(&mended) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_cube_as_vendors_ship_it_is_mended_to_the_same_solid() {
        let mut broken = cube();
        // A T-junction on the bottom's diagonal edge 1-2: corner 8 at its middle splits the
        // bottom's first triangle but not the second, and the sliver [8, 2, 1] fills the gap.
        broken.vertices.push(Pt3::new(0.5, 0.5, 0.0));
        broken.triangles[0] = [0, 2, 8];
        broken.triangles.push([0, 8, 1]);
        broken.triangles.push([8, 2, 1]);
        // A triangle that repeats a corner, a repeated triangle, one turned over, one face
        // missing (a hole of 3 edges on the top: the top's second triangle).
        broken.triangles.push([3, 3, 7]);
        broken.triangles.push(broken.triangles[6]);
        broken.triangles[10].swap(0, 1);
        broken.triangles.remove(3);
        assert!(check_closed(&broken).is_err());
        let (mended, repairs) = repaired(&broken);
        assert_eq!(check_closed(&mended), Ok(()), "{repairs:?}");
        assert!((volume_m3(&mended) - 1.0).abs() < 1e-9, "{}", volume_m3(&mended));
        assert_eq!(
            repairs,
            Repairs { repeated_corner: 1, slivers: 1, t_junctions: 0, duplicates: 1, flipped: 1, holes: 1 }
        );
        assert!(repairs.describe().contains("1 small hole closed"));
    }

    #[test]
    fn an_opposite_pair_is_a_fin_and_both_go_and_a_big_opening_stays_open() {
        let mut fin = cube();
        fin.triangles.push([0, 1, 7]);
        fin.triangles.push([0, 7, 1]);
        let (mended, repairs) = repaired(&fin);
        assert_eq!(repairs.duplicates, 2);
        assert_eq!(check_closed(&mended), Ok(()));
        // A cone without its base: an opening of 40 edges, more than MAX_HOLE_EDGES, is a shape
        // the file does not give, and stays open.
        let ring: Vec<Pt3> = (0..40)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 40.0;
                Pt3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let mut cone = Mesh { vertices: ring, triangles: Vec::new() };
        cone.vertices.push(Pt3::new(0.0, 0.0, 1.0));
        for k in 0..40u32 {
            cone.triangles.push([k, (k + 1) % 40, 40]);
        }
        let (open, repairs) = repaired(&cone);
        assert_eq!(repairs.holes, 0);
        assert!(check_closed(&open).is_err());
    }
}
