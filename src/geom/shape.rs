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

impl Mesh {
    /// The signed volume of the triangles: sum over triangles (a, b, c) of a · (b × c) / 6,
    /// positive for a closed surface wound counter-clockwise seen from outside.
    pub fn signed_volume_m3(&self) -> f64 {
        let corner = |i: u32| self.vertices[i as usize].coords;
        self.triangles.iter().map(|&[a, b, c]| corner(a).dot(&corner(b).cross(&corner(c)))).sum::<f64>() / 6.0
    }
}

impl Shape {
    /// The shape's primitive pieces (a compound's children, nested compounds flattened; else
    /// the shape itself), each placed in the shape's frame.
    pub fn pieces(&self) -> Vec<(Iso3, &Shape)> {
        let mut out = Vec::new();
        let mut stack = vec![(Iso3::identity(), self)];
        while let Some((frame_from_shape, shape)) = stack.pop() {
            match shape {
                Shape::Compound(children) => {
                    stack.extend(children.iter().rev().map(|(pose, child)| (frame_from_shape * pose, child)));
                }
                _ => out.push((frame_from_shape, shape)),
            }
        }
        out
    }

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

    /// The volume the shape encloses, cubic metres. A mesh's is the signed volume of its
    /// triangles by the divergence theorem (the sum of the tetrahedra each triangle makes
    /// with the origin), taken absolute so that inward-wound meshes count too; it is the
    /// enclosed volume only for a closed surface. A compound's is the sum of its children's,
    /// so children that overlap count their common part twice.
    pub fn volume_m3(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box { half_extents_m: h } => 8.0 * h.x * h.y * h.z,
            Shape::Cylinder { radius_m: r, half_height_m: h } => PI * r * r * 2.0 * h,
            Shape::Sphere { radius_m: r } => 4.0 / 3.0 * PI * r.powi(3),
            Shape::Capsule { radius_m: r, half_height_m: h } => PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r.powi(3),
            Shape::Mesh(mesh) => mesh.signed_volume_m3().abs(),
            Shape::Compound(children) => children.iter().map(|(_, child)| child.volume_m3()).sum(),
        }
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

/// Points of the shape's surface whose convex hull is the shape's (exactly for boxes and
/// meshes; round shapes by 64 points around each rim, their hull within 0.13% of the radius
/// inside the true outline), in the shape's frame.
pub fn outline_points(shape: &Shape) -> Vec<Pt3> {
    const AROUND: usize = 64;
    let ring = |r: f64, z: f64| {
        (0..AROUND).map(move |k| {
            let (s, c) = (std::f64::consts::TAU * k as f64 / AROUND as f64).sin_cos();
            Pt3::new(r * c, r * s, z)
        })
    };
    match shape {
        Shape::Box { half_extents_m: h } => {
            let mut corners = Vec::with_capacity(8);
            for x in [-h.x, h.x] {
                for y in [-h.y, h.y] {
                    for z in [-h.z, h.z] {
                        corners.push(Pt3::new(x, y, z));
                    }
                }
            }
            corners
        }
        Shape::Cylinder { radius_m, half_height_m } => {
            ring(*radius_m, -half_height_m).chain(ring(*radius_m, *half_height_m)).collect()
        }
        // Rims of latitude every 15 degrees, and the poles.
        Shape::Sphere { radius_m } => (-6..=6)
            .flat_map(|k| {
                let (s, c) = (f64::from(k) * std::f64::consts::PI / 12.0).sin_cos();
                ring(radius_m * c, radius_m * s)
            })
            .collect(),
        Shape::Capsule { radius_m, half_height_m } => (-6..=6)
            .flat_map(|k| {
                let (s, c) = (f64::from(k) * std::f64::consts::PI / 12.0).sin_cos();
                let z = radius_m * s + if k < 0 { -half_height_m } else { *half_height_m };
                ring(radius_m * c, z)
            })
            .collect(),
        Shape::Mesh(mesh) => mesh.vertices.clone(),
        Shape::Compound(children) => {
            children.iter().flat_map(|(pose, child)| outline_points(child).into_iter().map(move |p| pose * p)).collect()
        }
    }
}

/// A shape's outline seen from above, placed at `world_from_shape`: the convex hull
/// (counter-clockwise) of its [`outline_points`] projected on the floor.
pub fn footprint(shape: &Shape, world_from_shape: &Iso3) -> Vec<[f64; 2]> {
    convex_hull(
        outline_points(shape)
            .into_iter()
            .map(|p| {
                let p = world_from_shape * p;
                [p.x, p.y]
            })
            .collect(),
    )
}

/// Convex hull (counter-clockwise) by Andrew's monotone chain.
pub fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.retain(|p| p[0].is_finite() && p[1].is_finite());
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    if points.len() < 3 {
        return points;
    }
    let cross =
        |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> =
            if pass == 0 { Box::new(points.iter()) } else { Box::new(points.iter().rev()) };
        for p in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod footprint_tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_and_its_centre_is_the_square() {
        let hull = convex_hull(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]);
        assert_eq!(hull.len(), 4);
        assert!(!hull.contains(&[0.5, 0.5]));
    }

    #[test]
    fn a_box_turned_45_degrees_has_a_diamond_footprint() {
        let shape = Shape::Box { half_extents_m: Vec3::new(0.1, 0.1, 0.1) };
        let pose = Iso3::from_parts(
            Vec3::zeros().into(),
            crate::geom::Rot3::from_axis_angle(&Vec3::z_axis(), std::f64::consts::FRAC_PI_4),
        );
        let f = footprint(&shape, &pose);
        assert_eq!(f.len(), 4);
        let reach = f.iter().map(|p| p[0].abs().max(p[1].abs())).fold(0.0, f64::max);
        assert!((reach - 0.1 * 2f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn a_standing_cylinder_has_a_round_footprint() {
        let shape = Shape::Cylinder { radius_m: 0.2, half_height_m: 0.5 };
        let f = footprint(&shape, &Iso3::translation(1.0, 2.0, 0.5));
        assert_eq!(f.len(), 64);
        for p in f {
            assert!(((p[0] - 1.0).hypot(p[1] - 2.0) - 0.2).abs() < 1e-9);
        }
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

    #[test]
    fn pieces_flatten_nested_compounds_in_order_each_placed_in_the_outer_frame() {
        let b = Shape::Box { half_extents_m: Vec3::new(0.1, 0.2, 0.3) };
        let s = Shape::Sphere { radius_m: 0.5 };
        let inner = Shape::Compound(vec![(Iso3::translation(0.0, 2.0, 0.0), s.clone()), (Iso3::identity(), b.clone())]);
        let outer = Shape::Compound(vec![(Iso3::identity(), b.clone()), (Iso3::translation(1.0, 0.0, 0.0), inner)]);
        let pieces = outer.pieces();
        let placed: Vec<(Vec3, &Shape)> =
            pieces.iter().map(|(pose, piece)| (pose.translation.vector, *piece)).collect();
        assert_eq!(placed, vec![(Vec3::zeros(), &b), (Vec3::new(1.0, 2.0, 0.0), &s), (Vec3::new(1.0, 0.0, 0.0), &b)]);
        assert_eq!(s.pieces(), vec![(Iso3::identity(), &s)]);
    }

    #[test]
    fn volumes_of_primitives_in_closed_form() {
        use std::f64::consts::PI;
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * b.max(1.0);
        let b = Shape::Box { half_extents_m: Vec3::new(0.1, 0.2, 0.3) };
        assert!(close(b.volume_m3(), 0.2 * 0.4 * 0.6));
        let c = Shape::Cylinder { radius_m: 0.02, half_height_m: 0.05 };
        assert!(close(c.volume_m3(), PI * 0.02 * 0.02 * 0.1));
        let s = Shape::Sphere { radius_m: 0.5 };
        assert!(close(s.volume_m3(), PI / 6.0));
        // A capsule is its cylinder and one whole sphere of its radius.
        let k = Shape::Capsule { radius_m: 0.5, half_height_m: 1.0 };
        assert!(close(k.volume_m3(), PI * 0.25 * 2.0 + PI / 6.0));
        let compound = Shape::Compound(vec![(Iso3::identity(), b.clone()), (Iso3::translation(1.0, 0.0, 0.0), s)]);
        assert!(close(compound.volume_m3(), b.volume_m3() + PI / 6.0));
    }

    /// A cube of side `side` centred on `centre`, its triangles wound outward.
    fn cube_mesh(side: f64, centre: Vec3) -> Mesh {
        let h = side / 2.0;
        let vertices = (0..8)
            .map(|i| {
                let sign = |bit: u32| if i & bit == 0 { -h } else { h };
                Pt3::from(centre + Vec3::new(sign(1), sign(2), sign(4)))
            })
            .collect();
        // Vertex i has x from bit 0, y from bit 1, z from bit 2. Each face is a quad wound
        // counter-clockwise seen from outside: -z, +z, -y, +y, -x, +x.
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let triangles = quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
        Mesh { vertices, triangles }
    }

    #[test]
    fn a_mesh_cube_of_side_2_has_volume_8_wherever_it_stands() {
        for centre in [Vec3::zeros(), Vec3::new(3.0, -1.0, 0.5)] {
            let cube = cube_mesh(2.0, centre);
            assert!((cube.signed_volume_m3() - 8.0).abs() < 1e-12, "{}", cube.signed_volume_m3());
            assert!((Shape::Mesh(cube.clone()).volume_m3() - 8.0).abs() < 1e-12);
            // Wound inward, the signed volume turns negative and the volume stays.
            let inward = Mesh { triangles: cube.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect(), ..cube };
            assert!((inward.signed_volume_m3() + 8.0).abs() < 1e-12);
            assert!((Shape::Mesh(inward).volume_m3() - 8.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_mesh_tetrahedron_is_a_sixth_of_its_parallelepiped() {
        let (a, b, c) = (Vec3::new(0.3, 0.0, 0.1), Vec3::new(0.1, 0.4, 0.0), Vec3::new(0.0, 0.1, 0.5));
        let o = Vec3::new(1.0, 2.0, -1.0);
        let vertices = vec![Pt3::from(o), Pt3::from(o + a), Pt3::from(o + b), Pt3::from(o + c)];
        let triangles = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let tetrahedron = Shape::Mesh(Mesh { vertices, triangles });
        let parallelepiped = a.dot(&b.cross(&c)).abs();
        assert!((tetrahedron.volume_m3() - parallelepiped / 6.0).abs() < 1e-12, "{}", tetrahedron.volume_m3());
    }
}
