//! Rays against true shapes, for simulated depth cameras and proximity sensors.
//!
//! Collision checking makes meshes their convex hulls; a camera must see what is really there,
//! concavities included, so here a mesh is cast as its surface (a parry `TriMesh`), and every
//! other shape as the solid it is. Ray casting is solid: a ray starting inside a shape hits it
//! at distance 0.

use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Vec3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::SharedShape;

/// Placed shapes, ready for rays.
pub struct RayCaster {
    pieces: Vec<Piece>,
}

struct Piece {
    pose: Iso3,
    shape: SharedShape,
    bounds: Aabb,
}

impl RayCaster {
    /// The caster for `solids` (world pose, shape). A shape with no surface (a mesh whose
    /// triangles parry refuses) is left out.
    pub fn new(solids: &[(Iso3, &Shape)]) -> RayCaster {
        let mut placed = Vec::new();
        for (pose, shape) in solids {
            surfaces(shape, pose, &mut placed);
        }
        let pieces = placed
            .into_iter()
            .map(|(pose, shape)| {
                let bounds = shape.compute_aabb(&pose);
                Piece { pose, shape, bounds }
            })
            .collect();
        RayCaster { pieces }
    }

    /// The distance along the unit direction `dir` from `origin` to the first surface, if one
    /// lies within `max_m`.
    pub fn cast(&self, origin: &Pt3, dir: &Vec3, max_m: f64) -> Option<f64> {
        self.first(origin, dir, max_m, |p, ray, max| p.shape.cast_ray(&p.pose, ray, max, true).map(|t| (t, ())))
            .map(|(t, ())| t)
    }

    /// As [`RayCaster::cast`], with the surface's outward normal where the ray meets it (for
    /// a ray starting inside a solid, the distance is 0 and the normal is not meaningful).
    pub fn cast_with_normal(&self, origin: &Pt3, dir: &Vec3, max_m: f64) -> Option<(f64, Vec3)> {
        self.first(origin, dir, max_m, |p, ray, max| {
            p.shape.cast_ray_and_get_normal(&p.pose, ray, max, true).map(|i| (i.time_of_impact, i.normal))
        })
    }

    /// The nearest hit `hit` reports over the pieces whose boxes the ray crosses in range.
    fn first<T>(
        &self,
        origin: &Pt3,
        dir: &Vec3,
        max_m: f64,
        hit: impl Fn(&Piece, &Ray, f64) -> Option<(f64, T)>,
    ) -> Option<(f64, T)> {
        let ray = Ray::new(*origin, *dir);
        let mut best: Option<(f64, T)> = None;
        for piece in &self.pieces {
            let nearest = best.as_ref().map_or(max_m, |b| b.0);
            if !piece.bounds.intersects_local_ray(&ray, nearest) {
                continue;
            }
            if let Some((t, extra)) = hit(piece, &ray, nearest)
                && t <= nearest
            {
                best = Some((t, extra));
            }
        }
        best
    }

    /// The world-frame box around every shape, or `None` for an empty caster.
    pub fn bounds(&self) -> Option<(Pt3, Pt3)> {
        self.pieces.iter().map(|p| (p.bounds.mins, p.bounds.maxs)).reduce(|(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
    }
}

/// The pieces of `shape` at `pose`: primitives as solids, meshes as surfaces.
fn surfaces(shape: &Shape, pose: &Iso3, out: &mut Vec<(Iso3, SharedShape)>) {
    match shape {
        Shape::Mesh(mesh) => {
            if let Ok(surface) = SharedShape::trimesh(mesh.vertices.clone(), mesh.triangles.clone()) {
                out.push((*pose, surface));
            }
        }
        Shape::Compound(children) => {
            for (child_pose, child) in children {
                surfaces(child, &(pose * child_pose), out);
            }
        }
        primitive => {
            if let Some(solid) = super::shapes::to_parry(primitive) {
                out.push((*pose, solid));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::shape::Mesh;

    #[test]
    fn rays_hit_the_nearest_surface_and_see_into_concave_meshes() {
        let ball = Shape::Sphere { radius_m: 0.1 };
        let block = Shape::Box { half_extents_m: Vec3::repeat(0.05) };
        let caster =
            RayCaster::new(&[(Iso3::translation(1.0, 0.0, 0.0), &ball), (Iso3::translation(2.0, 0.0, 0.0), &block)]);
        let t = caster.cast(&Pt3::origin(), &Vec3::x(), 10.0).expect("hits the ball");
        assert!((t - 0.9).abs() < 1e-9, "{t}");
        assert_eq!(caster.cast(&Pt3::origin(), &Vec3::x(), 0.5), None, "beyond the range");
        assert_eq!(caster.cast(&Pt3::origin(), &Vec3::y(), 10.0), None);
        // A V-shaped open mesh: a ray down its middle meets the crease, not the hull's top.
        let mesh = Shape::Mesh(Mesh {
            vertices: vec![
                Pt3::new(-0.1, -0.1, 0.1),
                Pt3::new(-0.1, 0.1, 0.1),
                Pt3::new(0.0, -0.1, 0.0),
                Pt3::new(0.0, 0.1, 0.0),
                Pt3::new(0.1, -0.1, 0.1),
                Pt3::new(0.1, 0.1, 0.1),
            ],
            triangles: vec![[0, 2, 1], [1, 2, 3], [2, 4, 3], [3, 4, 5]],
        });
        let caster = RayCaster::new(&[(Iso3::identity(), &mesh)]);
        let t = caster.cast(&Pt3::new(0.0, 0.0, 1.0), &-Vec3::z(), 10.0).expect("hits the crease");
        assert!((t - 1.0).abs() < 1e-9, "{t}");
    }
}
