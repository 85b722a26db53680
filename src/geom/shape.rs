//! Solid shapes of parts, objects, obstacles and robot links, in their own frame.
//!
//! Conventions (those of URDF too): a box is centred on its frame's origin with its edges
//! along the axes; a cylinder and a capsule are centred on the origin with their axis along z;
//! a sphere is centred on the origin; a mesh is in its file's coordinates (metres); a compound
//! places its children by pose.

use super::{Dir3, Iso3, Pt3, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Box {
        half_extents_m: Vec3,
    },
    Cylinder {
        radius_m: f64,
        half_height_m: f64,
    },
    Sphere {
        radius_m: f64,
    },
    /// A cylinder of `half_height_m` with hemispherical caps of its radius on both ends.
    Capsule {
        radius_m: f64,
        half_height_m: f64,
    },
    Mesh(Mesh),
    Compound(Vec<(Iso3, Shape)>),
}

/// A triangle mesh with at least one triangle and finite vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Pt3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Shape {
    /// The interval [min, max] of `x · dir` over all points x of the shape.
    pub fn support_interval(&self, dir: &Dir3) -> (f64, f64) {
        match self {
            Shape::Box { half_extents_m: h } => {
                let r = h.x * dir.x.abs() + h.y * dir.y.abs() + h.z * dir.z.abs();
                (-r, r)
            }
            Shape::Cylinder { radius_m, half_height_m } => {
                let radial = (dir.x * dir.x + dir.y * dir.y).sqrt();
                let r = radius_m * radial + half_height_m * dir.z.abs();
                (-r, r)
            }
            Shape::Sphere { radius_m } => (-radius_m, *radius_m),
            Shape::Capsule { radius_m, half_height_m } => {
                let r = radius_m + half_height_m * dir.z.abs();
                (-r, r)
            }
            Shape::Mesh(mesh) => mesh
                .vertices
                .iter()
                .map(|v| v.coords.dot(dir))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x))),
            Shape::Compound(children) => {
                children.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (parent_from_child, child)| {
                    let local = parent_from_child.rotation.inverse() * *dir;
                    let offset = parent_from_child.translation.vector.dot(dir);
                    let (a, b) = child.support_interval(&local);
                    (lo.min(a + offset), hi.max(b + offset))
                })
            }
        }
    }

    /// Extent along a direction: the opening a gripper closing along it needs.
    pub fn width_along(&self, dir: &Dir3) -> f64 {
        let (lo, hi) = self.support_interval(dir);
        hi - lo
    }

    /// Centre of the axis-aligned bounding box in the shape's frame.
    pub fn aabb_center(&self) -> Pt3 {
        let mid = |axis: Dir3| {
            let (lo, hi) = self.support_interval(&axis);
            0.5 * (lo + hi)
        };
        Pt3::new(mid(Vec3::x_axis()), mid(Vec3::y_axis()), mid(Vec3::z_axis()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Rot3;

    #[test]
    fn widths_of_primitives_and_compounds() {
        let b = Shape::Box { half_extents_m: Vec3::new(0.1, 0.2, 0.3) };
        assert!((b.width_along(&Vec3::y_axis()) - 0.4).abs() < 1e-12);
        let c = Shape::Cylinder { radius_m: 0.02, half_height_m: 0.05 };
        assert!((c.width_along(&Vec3::x_axis()) - 0.04).abs() < 1e-12);
        assert!((c.width_along(&Vec3::z_axis()) - 0.1).abs() < 1e-12);
        let turned = Iso3::from_parts(
            Vec3::new(1.0, 0.0, 0.0).into(),
            Rot3::from_axis_angle(&Vec3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        let compound = Shape::Compound(vec![(Iso3::identity(), b.clone()), (turned, b)]);
        assert!((compound.width_along(&Vec3::x_axis()) - 1.3).abs() < 1e-12);
        assert!((compound.aabb_center().x - 0.55).abs() < 1e-12);
    }
}
