//! Our solid shapes as parry collision shapes.
//!
//! Meshes become their convex hull (DESIGN.md: a parry `TriMesh` is only a surface, so a link
//! or part fully inside another would be missed); a mesh too flat for a hull becomes the box
//! of its bounds. Nested compounds are flattened, since parry compounds hold primitives.

use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Rot3, Vec3};
use parry3d_f64::shape::SharedShape;

/// The collision shape of `shape`, or `None` when it has no volume at all.
pub fn to_parry(shape: &Shape) -> Option<SharedShape> {
    let mut pieces = Vec::new();
    flatten(shape, &Iso3::identity(), &mut pieces);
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

fn flatten(shape: &Shape, pose: &Iso3, out: &mut Vec<(Iso3, SharedShape)>) {
    match shape {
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
                flatten(child, &(pose * child_pose), out);
            }
        }
    }
}
