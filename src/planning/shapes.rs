//! Our solid shapes as parry collision shapes.
//!
//! Meshes become their convex hull (DESIGN.md: a parry `TriMesh` is only a surface, so a link
//! or part fully inside another would be missed); a mesh too flat for a hull becomes the box
//! of its bounds. Nested compounds are flattened, since parry compounds hold primitives.
//! [`overlapping_pairs`] measures how far placed solids interpenetrate, for callers outside
//! `planning` that must not see parry.

use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Rot3, Vec3};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

/// The collision shape of `shape`, or `None` when it has no volume at all.
pub fn to_parry(shape: &Shape) -> Option<SharedShape> {
    let mut pieces = Vec::new();
    flatten(shape, &Iso3::identity(), &mut pieces);
    one_shape(pieces)
}

/// The collision shape of `shape` as a rigid-body simulation takes it: a mesh is the convex
/// pieces of its decomposition ([`decompose`]) rather than its hull, so that a hollow, a neck
/// or a handle is there to touch. `None` when it has no volume at all.
pub fn to_parry_solid(shape: &Shape) -> Option<SharedShape> {
    let mut pieces = Vec::new();
    flatten_with(shape, &Iso3::identity(), &mut pieces, true);
    one_shape(pieces)
}

/// How finely a mesh is voxelized for its convex decomposition, and how far each piece may
/// stand off the mesh, as a share of the mesh's size (V-HACD's resolution and concavity): a
/// 9 cm duck becomes 8 pieces in 0.1 s; parry's defaults (64, 0.01) take 0.4 s for 9.
const DECOMPOSITION_RESOLUTION: u32 = 32;
const DECOMPOSITION_CONCAVITY: f64 = 0.01;

/// A mesh's convex pieces (V-HACD, parry's), each a hull of mesh vertices; `None` when the
/// mesh has no triangles or the decomposition gives no piece with volume.
pub fn decompose(mesh: &crate::geom::shape::Mesh) -> Option<Vec<SharedShape>> {
    use parry3d_f64::transformation::vhacd::VHACDParameters;
    if mesh.triangles.is_empty() {
        return None;
    }
    let params = VHACDParameters {
        resolution: DECOMPOSITION_RESOLUTION,
        concavity: DECOMPOSITION_CONCAVITY,
        ..VHACDParameters::default()
    };
    // parry's V-HACD panics on some meshes (an internal convex hull that fails: "exiting an
    // unfinished work"); such a mesh has no decomposition, and its hull stands in for it.
    let decomposed =
        quietly(|| SharedShape::convex_decomposition_with_params(&mesh.vertices, &mesh.triangles, &params));
    let shape = decomposed?;
    let pieces: Vec<SharedShape> = match shape.as_compound() {
        Some(compound) => compound.shapes().iter().map(|(_, s)| s.clone()).collect(),
        None => vec![shape],
    };
    let solid = |s: &SharedShape| s.mass_properties(1.0).mass() > 0.0;
    let pieces: Vec<SharedShape> = pieces.into_iter().filter(solid).collect();
    (!pieces.is_empty()).then_some(pieces)
}

thread_local! {
    /// Whether a panic on this thread is caught by [`quietly`] and its message kept quiet.
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, `None` if it panics, without the panic's message on stderr: a process-wide panic
/// hook (installed once, passing every other panic to the hook before it) stays silent for a
/// panic on a thread inside `quietly`.
fn quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let before = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                before(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).ok();
    QUIET.with(|q| q.set(false));
    result
}

fn one_shape(mut pieces: Vec<(Iso3, SharedShape)>) -> Option<SharedShape> {
    match pieces.len() {
        0 => None,
        1 if pieces[0].0 == Iso3::identity() => pieces.pop().map(|p| p.1),
        _ => Some(SharedShape::compound(pieces)),
    }
}

/// Several placed shapes (a link's collision elements) as one collision shape.
pub fn placed_to_parry<'a>(placed: impl IntoIterator<Item = (&'a Iso3, &'a Shape)>) -> Option<SharedShape> {
    let mut pieces = Vec::new();
    for (pose, shape) in placed {
        flatten(shape, pose, &mut pieces);
    }
    match pieces.len() {
        0 => None,
        1 if pieces[0].0 == Iso3::identity() => pieces.pop().map(|p| p.1),
        _ => Some(SharedShape::compound(pieces)),
    }
}

/// Several placed shapes grown by `margin_m` in every direction (each shape's Minkowski sum
/// with a ball of that radius: parry's round shapes), as one collision shape: a solid that
/// touches this stands less than `margin_m` from the shapes themselves.
pub fn grown_to_parry<'a>(
    placed: impl IntoIterator<Item = (&'a Iso3, &'a Shape)>,
    margin_m: f64,
) -> Option<SharedShape> {
    let mut pieces = Vec::new();
    for (pose, shape) in placed {
        flatten(shape, pose, &mut pieces);
    }
    if margin_m <= 0.0 || !margin_m.is_finite() {
        return placed_pieces(pieces);
    }
    let grown = pieces
        .into_iter()
        .map(|(pose, piece)| {
            use parry3d_f64::shape::TypedShape;
            let m = margin_m;
            let shape = match piece.as_typed_shape() {
                TypedShape::Cuboid(c) => {
                    SharedShape::round_cuboid(c.half_extents.x, c.half_extents.y, c.half_extents.z, m)
                }
                TypedShape::Cylinder(c) => SharedShape::round_cylinder(c.half_height, c.radius, m),
                TypedShape::Ball(b) => SharedShape::ball(b.radius + m),
                TypedShape::Capsule(c) => SharedShape::capsule(c.segment.a, c.segment.b, c.radius + m),
                TypedShape::ConvexPolyhedron(p) => {
                    SharedShape::round_convex_hull(p.points(), m).unwrap_or_else(|| piece.clone())
                }
                // `flatten` makes no other kind; kept as it is should one appear.
                _ => piece.clone(),
            };
            (pose, shape)
        })
        .collect();
    placed_pieces(grown)
}

fn placed_pieces(mut pieces: Vec<(Iso3, SharedShape)>) -> Option<SharedShape> {
    match pieces.len() {
        0 => None,
        1 if pieces[0].0 == Iso3::identity() => pieces.pop().map(|p| p.1),
        _ => Some(SharedShape::compound(pieces)),
    }
}

/// Two of the solids given to [`overlapping_pairs`] that interpenetrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// Indices into the solids, `a < b`.
    pub a: usize,
    pub b: usize,
    /// How deep they interpenetrate: the deepest penetration between a primitive of one and
    /// a primitive of the other (parry's contact distance, negated). `None` when parry could
    /// not measure it: the pair is of shapes it cannot test, or intersects without a depth
    /// (EPA failed). Such a pair counts as overlapping, never as free.
    pub depth_m: Option<f64>,
}

/// Every pair of `solids` (world pose, shape) that interpenetrates by more than
/// `tolerance_m`, ordered by `(a, b)`, each pair once. Solids that touch, or overlap by less
/// than the tolerance, are not reported; a solid with no volume overlaps nothing.
///
/// Meshes are their convex hulls here as everywhere in `planning`, so a solid in the hollow of
/// a mesh overlaps it; compounds keep their hollows. A BVH over the primitives' bounding boxes
/// keeps this near-linear in the number of solids.
pub fn overlapping_pairs(solids: &[(Iso3, &Shape)], tolerance_m: f64) -> Vec<Overlap> {
    // The primitives of every solid, in the world, with the solid they belong to.
    let mut owners = Vec::new();
    let mut pieces = Vec::new();
    for (i, (world_from_solid, shape)) in solids.iter().enumerate() {
        flatten(shape, world_from_solid, &mut pieces);
        owners.resize(pieces.len(), i);
    }
    let aabbs: Vec<_> = pieces.iter().map(|(pose, shape)| shape.compute_aabb(pose)).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &aabbs);
    // Deepest penetration per pair of solids; `None` once any of their primitives could not
    // be measured.
    let mut deepest = std::collections::BTreeMap::<(usize, usize), Option<f64>>::new();
    for (p, aabb) in aabbs.iter().enumerate() {
        for q in bvh.intersect_aabb(aabb) {
            let q = q as usize;
            let (a, b) = (owners[p], owners[q]);
            // Each pair of primitives once, from its lower index; none within one solid.
            if q <= p || a == b {
                continue;
            }
            let Some(depth) = penetration(&pieces[p], &pieces[q]) else {
                continue;
            };
            deepest
                .entry((a.min(b), a.max(b)))
                .and_modify(|d| *d = d.zip(depth).map(|(x, y)| x.max(y)))
                .or_insert(depth);
        }
    }
    deepest
        .into_iter()
        .filter(|(_, depth_m)| depth_m.is_none_or(|d| d > tolerance_m))
        .map(|((a, b), depth_m)| Overlap { a, b, depth_m })
        .collect()
}

/// Apart (`None`), interpenetrating by a depth (`Some(Some(d))`, zero when touching), or
/// intersecting by an amount parry cannot measure (`Some(None)`).
fn penetration((pose1, shape1): &(Iso3, SharedShape), (pose2, shape2): &(Iso3, SharedShape)) -> Option<Option<f64>> {
    // A small prediction makes touching primitives report a contact at distance about zero
    // instead of falling on either side of GJK's epsilon; `None` then means apart or EPA
    // failing, told apart by the intersection test.
    const PREDICTION_M: f64 = 1e-4;
    match query::contact(pose1, shape1.as_ref(), pose2, shape2.as_ref(), PREDICTION_M) {
        Ok(Some(contact)) if contact.dist < 0.0 => Some(Some(-contact.dist)),
        Ok(Some(_)) => None,
        Ok(None) => match query::intersection_test(pose1, shape1.as_ref(), pose2, shape2.as_ref()) {
            Ok(false) => None,
            Ok(true) | Err(_) => Some(None),
        },
        Err(_) => Some(None),
    }
}

fn flatten(shape: &Shape, pose: &Iso3, out: &mut Vec<(Iso3, SharedShape)>) {
    flatten_with(shape, pose, out, false);
}

/// [`flatten`], meshes decomposed into convex pieces when `decomposed` (else their hulls).
fn flatten_with(shape: &Shape, pose: &Iso3, out: &mut Vec<(Iso3, SharedShape)>, decomposed: bool) {
    match shape {
        Shape::Mesh(mesh) if decomposed => match decompose(mesh) {
            Some(pieces) => out.extend(pieces.into_iter().map(|p| (*pose, p))),
            None => flatten_with(shape, pose, out, false),
        },
        Shape::Box { half_extents_m: h } => out.push((*pose, SharedShape::cuboid(h.x, h.y, h.z))),
        // parry's cylinder stands along y; ours along z.
        Shape::Cylinder { radius_m, half_height_m } => {
            let turn = Iso3::from_parts(
                Vec3::zeros().into(),
                Rot3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2),
            );
            out.push((pose * turn, SharedShape::cylinder(*half_height_m, *radius_m)));
        }
        Shape::Sphere { radius_m } => out.push((*pose, SharedShape::ball(*radius_m))),
        Shape::Capsule { radius_m, half_height_m } => out.push((
            *pose,
            SharedShape::capsule(Pt3::new(0.0, 0.0, -half_height_m), Pt3::new(0.0, 0.0, *half_height_m), *radius_m),
        )),
        Shape::Mesh(mesh) => match SharedShape::convex_hull(&mesh.vertices) {
            Some(hull) => out.push((*pose, hull)),
            None => {
                let (lo, hi) = mesh
                    .vertices
                    .iter()
                    .fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| {
                        (lo.inf(&v.coords), hi.sup(&v.coords))
                    });
                let half = ((hi - lo) * 0.5).map(|c| c.max(1e-4));
                let centre = Iso3::translation(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * (lo.z + hi.z));
                out.push((pose * centre, SharedShape::cuboid(half.x, half.y, half.z)));
            }
        },
        Shape::Compound(children) => {
            for (child_pose, child) in children {
                flatten_with(child, &(pose * child_pose), out, decomposed);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(half_m: f64) -> Shape {
        Shape::Box { half_extents_m: Vec3::repeat(half_m) }
    }

    fn at(x: f64, y: f64, z: f64) -> Iso3 {
        Iso3::translation(x, y, z)
    }

    #[test]
    fn depths_of_overlapping_pairs_each_once() {
        let c = cube(0.05);
        let ball = Shape::Sphere { radius_m: 0.02 };
        // 0 and 1 interpenetrate by 5 mm; 1 and 2 touch; 3 is far; 4 (the ball) sinks 5 mm into 0.
        let solids = [
            (at(0.0, 0.0, 0.0), &c),
            (at(0.095, 0.0, 0.0), &c),
            (at(0.195, 0.0, 0.0), &c),
            (at(1.0, 0.0, 0.0), &c),
            (at(0.0, 0.0, 0.065), &ball),
        ];
        let found = overlapping_pairs(&solids, 1e-3);
        assert_eq!(found.iter().map(|o| (o.a, o.b)).collect::<Vec<_>>(), [(0, 1), (0, 4)], "{found:?}");
        assert!((found[0].depth_m.unwrap() - 0.005).abs() < 1e-6, "{found:?}");
        assert!((found[1].depth_m.unwrap() - 0.005).abs() < 1e-6, "{found:?}");
        // Within the tolerance is not an overlap.
        assert!(overlapping_pairs(&solids[..2], 0.006).is_empty());
    }

    #[test]
    fn compounds_keep_their_hollows_and_meshes_do_not() {
        // A U of three boxes, open upward, 10 cm wide inside; a ball of 2 cm radius in the gap.
        let wall = cube(0.01);
        let u = Shape::Compound(vec![
            (at(-0.06, 0.0, 0.0), wall.clone()),
            (at(0.06, 0.0, 0.0), wall.clone()),
            (at(0.0, 0.0, -0.06), Shape::Box { half_extents_m: Vec3::new(0.07, 0.01, 0.01) }),
        ]);
        let ball = Shape::Sphere { radius_m: 0.02 };
        assert!(overlapping_pairs(&[(Iso3::identity(), &u), (Iso3::identity(), &ball)], 1e-3).is_empty());
        // The same U as a mesh of its corners is its convex hull: the ball is inside it.
        let corners = [-0.07, 0.07]
            .iter()
            .flat_map(|&x| [-0.01, 0.01].map(move |y| (x, y)))
            .flat_map(|(x, y)| [-0.07, 0.01].map(move |z| Pt3::new(x, y, z)))
            .collect();
        let hull = Shape::Mesh(crate::geom::shape::Mesh { vertices: corners, triangles: vec![[0, 1, 2]] });
        let found = overlapping_pairs(&[(Iso3::identity(), &hull), (Iso3::identity(), &ball)], 1e-3);
        assert_eq!(found.len(), 1);
        assert!(found[0].depth_m.is_some_and(|d| d > 0.01), "{found:?}");
        // Nothing overlaps a shape without volume.
        let empty = Shape::Compound(Vec::new());
        assert!(overlapping_pairs(&[(Iso3::identity(), &empty), (Iso3::identity(), &ball)], 1e-3).is_empty());
    }
}
