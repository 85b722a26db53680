//! Objects to grasp without a model (thesis chapter 4): the checks a user's mesh passes before
//! it stands in for one, and the project's own irregular test objects, stand-ins for the set
//! of figure 4.16 and table 4.1 (a bunny, a big duck and a duckie, two rolls of tape, a
//! stapler, a toy car, a screwdriver, a game pad, a correction-fluid pen) plus plain
//! superquadrics and metaball blobs.
//!
//! The test objects are zero sets of implicit functions (negative inside), polygonized by
//! marching tetrahedra: every grid cube is cut into the six tetrahedra of Kuhn's triangulation
//! around its main diagonal, which tile the grid face to face, and within a tetrahedron the
//! linear interpolant's zero set is one triangle or one quad. Unlike marching cubes there are
//! no ambiguous cases and no case table to get wrong, and the surface is closed, manifold and
//! free of self-intersections by construction (it is the zero set of a piecewise-linear
//! function); the price is more and thinner triangles for the same grid, which nothing here
//! minds. The points where the surface crosses an edge are kept at least `EDGE_CLAMP` of the
//! edge away from its ends, so that no triangle collapses onto a grid point (the tests check
//! that the objects still do not intersect themselves).

use crate::geom::shape::Mesh;
use crate::geom::{Pt3, Vec3};
use std::collections::HashMap;

/// What makes a mesh unusable as the surface of a solid object.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshProblem {
    #[error("the mesh has no triangles")]
    NoTriangles,
    #[error("triangle {triangle} refers to vertex {index}, but the mesh has only {vertex_count} vertices")]
    IndexOutOfRange { triangle: usize, index: u32, vertex_count: usize },
    #[error("vertex {vertex} has a NaN or infinite coordinate")]
    NonFiniteVertex { vertex: usize },
    #[error("triangle {triangle} is degenerate: its corners lie on one line")]
    DegenerateTriangle { triangle: usize },
    #[error("the mesh is not closed: {edges} edges belong to only one triangle, e.g. the one from vertex {} to {}", example[0], example[1])]
    OpenBoundary { edges: usize, example: [u32; 2] },
    #[error("the mesh is not manifold: {edges} edges belong to an odd number of triangles, more than one, e.g. the one from vertex {} to {}", example[0], example[1])]
    NonManifoldEdge { edges: usize, example: [u32; 2] },
    #[error("the triangles are not consistently oriented: {edges} edges are run along in the same direction by both their triangles, e.g. the one from vertex {} to {}", example[0], example[1])]
    InconsistentOrientation { edges: usize, example: [u32; 2] },
    #[error("the size must be a positive number of metres, not {size_m}")]
    BadSize { size_m: f64 },
    #[error("the mesh has no extent: all its vertices are one point")]
    NoExtent,
}

/// Whether `mesh` bounds a solid: it has triangles, its indices and coordinates are valid, no
/// triangle is degenerate, and every edge is run along as often one way as the other: by two
/// triangles in opposite directions, or, where two shells touch along it (the studs of a
/// building brick on its body, two cubes sharing an edge), by two each way. Inside and outside
/// stay well defined there (the winding number), which is all the cameras, the oracle and the
/// physics need. Connectivity is by index: a mesh whose triangles do not share
/// vertices (an OBJ with per-face normals) needs [`welded`] first. The first problem found is
/// reported, in the order `MeshProblem` declares them; the edge problems with their counts.
pub fn check_closed(mesh: &Mesh) -> Result<(), MeshProblem> {
    if mesh.triangles.is_empty() {
        return Err(MeshProblem::NoTriangles);
    }
    let vertex_count = mesh.vertices.len();
    for (triangle, corners) in mesh.triangles.iter().enumerate() {
        if let Some(&index) = corners.iter().find(|&&i| i as usize >= vertex_count) {
            return Err(MeshProblem::IndexOutOfRange { triangle, index, vertex_count });
        }
    }
    if let Some(vertex) = mesh.vertices.iter().position(|v| !v.coords.iter().all(|c| c.is_finite())) {
        return Err(MeshProblem::NonFiniteVertex { vertex });
    }
    if let Some(triangle) = mesh.triangles.iter().position(|t| is_degenerate(mesh, t)) {
        return Err(MeshProblem::DegenerateTriangle { triangle });
    }

    // Per undirected edge (low index, high index): how many triangles use it, and how many of
    // them run along it from low to high.
    let mut uses: HashMap<[u32; 2], (u32, u32)> = HashMap::with_capacity(mesh.triangles.len() * 3 / 2);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let entry = uses.entry([a.min(b), a.max(b)]).or_default();
            entry.0 += 1;
            entry.1 += u32::from(a < b);
        }
    }
    let offending = |bad: &dyn Fn(u32, u32) -> bool| {
        let mut found = uses.iter().filter(|&(_, &(n, up))| bad(n, up)).map(|(edge, _)| *edge);
        let first = found.next()?;
        let (edges, example) = found.fold((1, first), |(count, least), edge| (count + 1, least.min(edge)));
        Some((edges, example))
    };
    if let Some((edges, example)) = offending(&|n, _| n == 1) {
        return Err(MeshProblem::OpenBoundary { edges, example });
    }
    // An odd number of triangles cannot run an edge as often one way as the other.
    if let Some((edges, example)) = offending(&|n, _| n > 2 && n % 2 == 1) {
        return Err(MeshProblem::NonManifoldEdge { edges, example });
    }
    if let Some((edges, example)) = offending(&|n, up| n % 2 == 0 && 2 * up != n) {
        return Err(MeshProblem::InconsistentOrientation { edges, example });
    }
    Ok(())
}

/// A triangle whose corners repeat or are collinear to within rounding: the area is at most
/// 1e-12 of the square of its longest edge.
pub(crate) fn is_degenerate(mesh: &Mesh, t: &[u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
    let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
    (b - a).cross(&(c - a)).norm() <= 1e-12 * longest
}

/// Signed volume by the divergence theorem, the sum over triangles of the tetrahedra they
/// span with a reference point (one of the mesh's vertices, for precision far from the
/// origin): positive where the triangles wind counter-clockwise seen from outside. Meaningful
/// for a mesh that passes [`check_closed`]; triangles with out-of-range indices are skipped.
pub fn volume_m3(mesh: &Mesh) -> f64 {
    let Some(reference) = mesh.vertices.first() else {
        return 0.0;
    };
    let corner = |i: u32| mesh.vertices.get(i as usize).map(|v| v - reference);
    let six_times: f64 = mesh
        .triangles
        .iter()
        .filter_map(|t| Some((corner(t[0])?, corner(t[1])?, corner(t[2])?)))
        .map(|(a, b, c)| a.dot(&b.cross(&c)))
        .sum();
    six_times / 6.0
}

/// The mesh with its triangles facing out: their winding reversed if its volume is negative
/// (an inside-out mesh). For a mesh that passes [`check_closed`]; all triangles are flipped
/// together, so a mesh whose separate parts face different ways stays mixed.
pub fn outward(mut mesh: Mesh) -> Mesh {
    if volume_m3(&mesh) < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    mesh
}

/// Every connected piece of `mesh` (triangles that share corners) turned outward on its own,
/// as [`outward`] turns a whole mesh: a file may hold several closed shells, one of them
/// inside out.
pub fn outward_pieces(mut mesh: Mesh) -> Mesh {
    let n = mesh.vertices.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for t in &mesh.triangles {
        if t.iter().any(|&i| i as usize >= n) {
            return mesh;
        }
        let (a, b, c) =
            (root(&mut parent, t[0] as usize), root(&mut parent, t[1] as usize), root(&mut parent, t[2] as usize));
        parent[b] = a;
        let c = root(&mut parent, c);
        parent[c] = a;
    }
    let mut volume: HashMap<usize, f64> = HashMap::new();
    let pieces: Vec<usize> = mesh.triangles.iter().map(|t| root(&mut parent, t[0] as usize)).collect();
    for (t, piece) in mesh.triangles.iter().zip(&pieces) {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
        *volume.entry(*piece).or_default() += a.dot(&b.cross(&c)) / 6.0;
    }
    for (t, piece) in mesh.triangles.iter_mut().zip(&pieces) {
        if volume[piece] < 0.0 {
            t.swap(1, 2);
        }
    }
    mesh
}

/// The mesh with vertices at bit-identical positions merged (and `-0.0` taken as `0.0`), so
/// that triangles which meet there share them: STL and OBJ files often repeat a corner once
/// per face. Unused vertices are dropped; the order of first use is kept. An out-of-range
/// index becomes `u32::MAX`, so that [`check_closed`] still reports it.
pub fn welded(mesh: &Mesh) -> Mesh {
    let key = |p: &Pt3| p.coords.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
    let mut index_of: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| {
            t.map(|i| {
                let Some(p) = mesh.vertices.get(i as usize) else {
                    return u32::MAX;
                };
                let k = key(p);
                *index_of.entry([k.x, k.y, k.z]).or_insert_with(|| {
                    vertices.push(*p);
                    (vertices.len() - 1) as u32
                })
            })
        })
        .collect();
    Mesh { vertices, triangles }
}

/// The mesh scaled uniformly so that the longest side of its axis-aligned box is `size_m`,
/// centred on the origin in x and y, its lowest point at z = 0: standing on the table top of
/// its own frame.
pub fn upright_scaled(mesh: &Mesh, size_m: f64) -> Result<Mesh, MeshProblem> {
    if !(size_m.is_finite() && size_m > 0.0) {
        return Err(MeshProblem::BadSize { size_m });
    }
    if let Some(vertex) = mesh.vertices.iter().position(|v| !v.coords.iter().all(|c| c.is_finite())) {
        return Err(MeshProblem::NonFiniteVertex { vertex });
    }
    let Some(first) = mesh.vertices.first() else {
        return Err(MeshProblem::NoExtent);
    };
    let (lo, hi) =
        mesh.vertices.iter().fold((first.coords, first.coords), |(lo, hi), v| (lo.inf(&v.coords), hi.sup(&v.coords)));
    let longest = (hi - lo).max();
    if longest <= 0.0 {
        return Err(MeshProblem::NoExtent);
    }
    let scale = size_m / longest;
    let origin = Vec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
    let vertices = mesh.vertices.iter().map(|v| Pt3::from((v.coords - origin) * scale)).collect();
    Ok(Mesh { vertices, triangles: mesh.triangles.clone() })
}

/// The project's test objects, in metres, each standing on z = 0 and centred in x and y:
/// closed, outward, manifold, 1k to 10k triangles, the same every call.
pub fn test_objects() -> Vec<(&'static str, Mesh)> {
    RECIPES.iter().map(|r| (r.name, r.build())).collect()
}

/// The test object of that name, if there is one (see [`test_object_names`]).
pub fn test_object(name: &str) -> Option<Mesh> {
    RECIPES.iter().find(|r| r.name == name).map(Recipe::build)
}

/// The names of the test objects, in the order [`test_objects`] returns them.
pub fn test_object_names() -> impl Iterator<Item = &'static str> {
    RECIPES.iter().map(|r| r.name)
}

/// A test object: an implicit function in design units, the box that holds its zero set, the
/// grid resolution, and its real size.
struct Recipe {
    name: &'static str,
    /// Longest side of the finished object's box.
    size_m: f64,
    field: fn(Vec3) -> f64,
    lo: [f64; 3],
    hi: [f64; 3],
    /// Grid cells along the longest side of the box.
    cells: usize,
}

impl Recipe {
    fn grid(&self) -> Grid {
        Grid::sample(self.field, Vec3::from(self.lo), Vec3::from(self.hi), self.cells)
    }

    fn build(&self) -> Mesh {
        let grid = self.grid();
        debug_assert!(!grid.clipped, "the box of `{}` cuts its surface", self.name);
        let mesh = outward(grid.polygonize());
        upright_scaled(&mesh, self.size_m).expect("a test object has a finite, nonzero extent")
    }
}

const RECIPES: [Recipe; 15] = [
    Recipe {
        name: "superquadric_box",
        size_m: 0.10,
        field: superquadric_box,
        lo: [-1.05, -0.75, -0.55],
        hi: [1.05, 0.75, 0.55],
        cells: 19,
    },
    Recipe {
        name: "pillow",
        size_m: 0.12,
        field: pillow,
        lo: [-1.05, -0.85, -0.35],
        hi: [1.05, 0.85, 0.35],
        cells: 23,
    },
    Recipe {
        name: "spindle",
        size_m: 0.12,
        field: spindle,
        lo: [-1.05, -0.35, -0.35],
        hi: [1.05, 0.35, 0.35],
        cells: 41,
    },
    Recipe { name: "peanut", size_m: 0.08, field: peanut, lo: [-1.0, -0.55, -0.55], hi: [0.95, 0.55, 0.55], cells: 24 },
    Recipe {
        name: "tri_blob",
        size_m: 0.10,
        field: tri_blob,
        lo: [-0.75, -0.95, -0.5],
        hi: [1.0, 0.95, 0.6],
        cells: 23,
    },
    Recipe { name: "bunny", size_m: 0.10, field: bunny, lo: [-0.55, -0.55, -0.05], hi: [0.8, 0.55, 1.4], cells: 23 },
    Recipe {
        name: "tape_rectangular",
        size_m: 0.09,
        field: tape_rectangular,
        lo: [-1.0, -0.8, -0.3],
        hi: [1.0, 0.8, 0.3],
        cells: 23,
    },
    Recipe {
        name: "tape_triangle",
        size_m: 0.09,
        field: tape_triangle,
        lo: [-0.9, -1.0, -0.3],
        hi: [1.2, 1.0, 0.3],
        cells: 25,
    },
    Recipe {
        name: "stapler",
        size_m: 0.15,
        field: stapler,
        lo: [-0.55, -0.16, -0.04],
        hi: [0.56, 0.16, 0.36],
        cells: 30,
    },
    Recipe { name: "duck", size_m: 0.10, field: duck, lo: [-0.6, -0.42, 0.0], hi: [0.8, 0.42, 1.1], cells: 25 },
    Recipe { name: "duckie", size_m: 0.06, field: duckie, lo: [-0.55, -0.45, 0.0], hi: [0.8, 0.45, 1.15], cells: 23 },
    Recipe {
        name: "toy_car",
        size_m: 0.10,
        field: toy_car,
        lo: [-0.58, -0.32, -0.05],
        hi: [0.58, 0.32, 0.58],
        cells: 25,
    },
    Recipe {
        name: "screwdriver",
        size_m: 0.18,
        field: screwdriver,
        lo: [-0.55, -0.12, -0.12],
        hi: [0.55, 0.12, 0.12],
        cells: 49,
    },
    Recipe { name: "joystick", size_m: 0.16, field: joystick, lo: [-0.4, -0.38, 0.0], hi: [0.4, 0.25, 0.4], cells: 28 },
    Recipe {
        name: "correction_fluid",
        size_m: 0.10,
        field: correction_fluid,
        lo: [-0.5, -0.2, -0.14],
        hi: [0.75, 0.2, 0.14],
        cells: 37,
    },
];

// The objects, in design units with z up. Each field is negative inside and close to a
// signed distance near its surface, so that smooth unions blend by comparable amounts.

/// A box with rounded edges: both superquadric exponents small.
fn superquadric_box(p: Vec3) -> f64 {
    superquadric(p, Vec3::new(1.0, 0.7, 0.5), 0.3, 0.3)
}

/// Square in plan, lens-shaped in profile, pinched a little along its seam (e1 > 1).
fn pillow(p: Vec3) -> f64 {
    superquadric(p, Vec3::new(1.0, 0.8, 0.3), 1.3, 0.4)
}

/// Round in section, pointed at both ends of its x axis (e1 near 2 makes the profile a
/// near-rhombus).
fn spindle(p: Vec3) -> f64 {
    superquadric(Vec3::new(p.y, p.z, p.x), Vec3::new(0.3, 0.3, 1.0), 1.8, 1.0)
}

fn peanut(p: Vec3) -> f64 {
    metaballs(p, &[(Vec3::new(-0.45, 0.0, 0.0), 0.5), (Vec3::new(0.45, 0.0, 0.0), 0.45)])
}

fn tri_blob(p: Vec3) -> f64 {
    metaballs(
        p,
        &[(Vec3::new(0.5, 0.0, 0.0), 0.42), (Vec3::new(-0.25, 0.45, 0.0), 0.4), (Vec3::new(-0.2, -0.5, 0.12), 0.36)],
    )
}

/// Body, head and two ears.
fn bunny(p: Vec3) -> f64 {
    metaballs(
        p,
        &[
            (Vec3::new(0.0, 0.0, 0.45), 0.45),
            (Vec3::new(0.42, 0.0, 0.82), 0.28),
            (Vec3::new(0.32, 0.17, 1.22), 0.14),
            (Vec3::new(0.32, -0.17, 1.22), 0.14),
        ],
    )
}

/// A roll of tape on a rounded-rectangle core.
fn tape_rectangular(p: Vec3) -> f64 {
    let outline = rounded_rectangle(p.x, p.y, 0.75, 0.55, 0.25);
    extrude(outline.abs() - 0.12, p.z.abs() - 0.25, 0.1)
}

/// A roll of tape on a rounded-triangle core.
fn tape_triangle(p: Vec3) -> f64 {
    let outline = equilateral_triangle(p.x, p.y, 0.7) - 0.12;
    extrude(outline.abs() - 0.11, p.z.abs() - 0.25, 0.1)
}

/// A long low base, a block at the back, and an arm hinged on it, opened 6 degrees so that a
/// wedge-shaped gap separates arm and base at the front.
fn stapler(p: Vec3) -> f64 {
    let base = rounded_box(p - Vec3::new(0.0, 0.0, 0.06), Vec3::new(0.5, 0.12, 0.06), 0.03);
    let block = rounded_box(p - Vec3::new(-0.44, 0.0, 0.14), Vec3::new(0.07, 0.1, 0.09), 0.03);
    let hinge = Vec3::new(-0.44, 0.0, 0.2);
    let in_arm = rotate_y(p - hinge, 6f64.to_radians());
    let arm = rounded_box(in_arm - Vec3::new(0.47, 0.0, 0.0), Vec3::new(0.5, 0.11, 0.05), 0.035);
    smooth_union(smooth_union(base, block, 0.04), arm, 0.04)
}

/// Body ellipsoid with a flat bottom and a tail, a head sphere and a flattened bill.
fn duck(p: Vec3) -> f64 {
    let body = ellipsoid(p - Vec3::new(0.0, 0.0, 0.38), Vec3::new(0.55, 0.38, 0.32));
    let tail = ellipsoid(rotate_y(p - Vec3::new(-0.45, 0.0, 0.55), -0.6), Vec3::new(0.14, 0.12, 0.07));
    let head = (p - Vec3::new(0.32, 0.0, 0.82)).norm() - 0.24;
    let bill = ellipsoid(p - Vec3::new(0.6, 0.0, 0.78), Vec3::new(0.15, 0.1, 0.055));
    let shape = smooth_union(smooth_union(smooth_union(body, tail, 0.08), head, 0.12), bill, 0.04);
    smooth_intersection(shape, 0.1 - p.z, 0.04)
}

/// A rounder duck with a bigger head.
fn duckie(p: Vec3) -> f64 {
    let body = ellipsoid(p - Vec3::new(0.0, 0.0, 0.38), Vec3::new(0.48, 0.4, 0.34));
    let head = (p - Vec3::new(0.22, 0.0, 0.84)).norm() - 0.29;
    let bill = ellipsoid(p - Vec3::new(0.55, 0.0, 0.8), Vec3::new(0.16, 0.12, 0.05));
    let shape = smooth_union(smooth_union(body, head, 0.12), bill, 0.04);
    smooth_intersection(shape, 0.08 - p.z, 0.04)
}

/// A body, a cabin on it, and four wheels along y.
fn toy_car(p: Vec3) -> f64 {
    let body = rounded_box(p - Vec3::new(0.0, 0.0, 0.25), Vec3::new(0.52, 0.22, 0.1), 0.06);
    let cabin = rounded_box(p - Vec3::new(-0.06, 0.0, 0.42), Vec3::new(0.26, 0.19, 0.1), 0.07);
    let mut shape = smooth_union(body, cabin, 0.05);
    for (x, y) in [(0.32, 0.22), (0.32, -0.22), (-0.32, 0.22), (-0.32, -0.22)] {
        let q = p - Vec3::new(x, y, 0.13);
        let wheel = extrude(q.x.hypot(q.z) - 0.13, q.y.abs() - 0.07, 0.05);
        shape = smooth_union(shape, wheel, 0.02);
    }
    shape
}

/// A handle, a shaft and a flat tip along x, lying on the table.
fn screwdriver(p: Vec3) -> f64 {
    let handle = extrude(p.y.hypot(p.z) - 0.1, (p.x + 0.3).abs() - 0.22, 0.04);
    let shaft = capsule(p, Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.45, 0.0, 0.0), 0.035);
    let tip = ellipsoid(p - Vec3::new(0.47, 0.0, 0.0), Vec3::new(0.06, 0.05, 0.022));
    smooth_union(smooth_union(handle, shaft, 0.03), tip, 0.03)
}

/// A game pad: a body, two grips angled back and down, two thumb sticks.
fn joystick(p: Vec3) -> f64 {
    let body = rounded_box(p - Vec3::new(0.0, 0.0, 0.22), Vec3::new(0.28, 0.13, 0.07), 0.05);
    let mut shape = body;
    for side in [-1.0, 1.0] {
        let grip = ellipsoid(rotate_x(p - Vec3::new(side * 0.24, -0.16, 0.16), -0.5), Vec3::new(0.09, 0.18, 0.08));
        let stick = capsule(p, Vec3::new(side * 0.1, -0.04, 0.26), Vec3::new(side * 0.1, -0.04, 0.32), 0.045);
        shape = smooth_union(smooth_union(shape, grip, 0.08), stick, 0.03);
    }
    shape
}

/// A flat pen: a rounded body, a round cap and a nib, along x, lying on the table.
fn correction_fluid(p: Vec3) -> f64 {
    let body = superquadric(p, Vec3::new(0.42, 0.17, 0.11), 0.4, 0.5);
    let cap = extrude(p.y.hypot(p.z) - 0.09, (p.x - 0.52).abs() - 0.1, 0.03);
    let nib = capsule(p, Vec3::new(0.6, 0.0, 0.0), Vec3::new(0.7, 0.0, 0.0), 0.03);
    smooth_union(smooth_union(body, cap, 0.03), nib, 0.02)
}

// Primitives. Points are relative to the primitive's centre unless they say otherwise.

/// The superquadric with half-axes `half` and exponents e1 (along z) and e2 (in xy):
/// F(q) = ((|x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1)), F < 1 inside. F^(e1/2) is
/// homogeneous of degree one (it doubles when q does), so F^(e1/2) - 1 times the smallest
/// half-axis approximates a distance near the surface.
fn superquadric(q: Vec3, half: Vec3, e1: f64, e2: f64) -> f64 {
    let r = q.component_div(&half).abs();
    let xy = r.x.powf(2.0 / e2) + r.y.powf(2.0 / e2);
    let f = xy.powf(e2 / e1) + r.z.powf(2.0 / e1);
    (f.powf(e1 / 2.0) - 1.0) * half.min()
}

/// An ellipsoid's distance, to first order (k0 (k0 - 1) / k1 with k0 = |q / r|, k1 = |q / r^2|).
fn ellipsoid(q: Vec3, radii: Vec3) -> f64 {
    let k0 = q.component_div(&radii).norm();
    let k1 = q.component_div(&radii.component_mul(&radii)).norm();
    if k1 == 0.0 { -radii.min() } else { k0 * (k0 - 1.0) / k1 }
}

fn rounded_box(q: Vec3, half: Vec3, radius: f64) -> f64 {
    let d = q.abs() - half + Vec3::repeat(radius);
    d.sup(&Vec3::zeros()).norm() + d.max().min(0.0) - radius
}

/// Distance to the segment from `a` to `b` (in the caller's frame), less `radius`.
fn capsule(p: Vec3, a: Vec3, b: Vec3, radius: f64) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - a - t * ab).norm() - radius
}

/// A solid from a 2-D signed distance `across` and the signed distance `along` past the ends
/// of its axis (|z| - half height), its rim rounded by `radius`.
fn extrude(across: f64, along: f64, radius: f64) -> f64 {
    let (a, b) = (across + radius, along + radius);
    a.max(0.0).hypot(b.max(0.0)) + a.max(b).min(0.0) - radius
}

/// 2-D signed distance to a rectangle of half sides `hx`, `hy` with corners rounded by `radius`.
fn rounded_rectangle(x: f64, y: f64, hx: f64, hy: f64, radius: f64) -> f64 {
    let (dx, dy) = (x.abs() - hx + radius, y.abs() - hy + radius);
    dx.max(0.0).hypot(dy.max(0.0)) + dx.max(dy).min(0.0) - radius
}

/// 2-D signed distance to the equilateral triangle with corners `circumradius` from the
/// origin, one on the +x axis: the distance to its nearest side, negative inside.
fn equilateral_triangle(x: f64, y: f64, circumradius: f64) -> f64 {
    let corners: [(f64, f64); 3] = std::array::from_fn(|k| {
        let angle = k as f64 * std::f64::consts::TAU / 3.0;
        (circumradius * angle.cos(), circumradius * angle.sin())
    });
    let mut distance = f64::INFINITY;
    let mut inside = true;
    for k in 0..3 {
        let ((ax, ay), (bx, by)) = (corners[k], corners[(k + 1) % 3]);
        let (ex, ey, px, py) = (bx - ax, by - ay, x - ax, y - ay);
        let t = ((px * ex + py * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        distance = distance.min((px - t * ex).hypot(py - t * ey));
        // Counter-clockwise corners: inside is to the left of every side.
        inside &= ex * py - ey * px > 0.0;
    }
    if inside { -distance } else { distance }
}

/// Wyvill's compact metaballs: ball i adds (1 - d^2 / R_i^2)^3 within R_i = r_i sqrt(2) of
/// its centre, and the solid is where the sum exceeds 1/8, so that a ball alone is a sphere
/// of radius r_i. Scaled by the smallest radius so that its slope is near that of a distance.
fn metaballs(p: Vec3, balls: &[(Vec3, f64)]) -> f64 {
    let sum: f64 =
        balls.iter().map(|(centre, r)| (1.0 - (p - centre).norm_squared() / (2.0 * r * r)).max(0.0).powi(3)).sum();
    let smallest = balls.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
    (0.125 - sum) * smallest
}

/// Polynomial smooth minimum: the union of two solids with a fillet of about `k`.
fn smooth_union(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k / 4.0
}

fn smooth_intersection(a: f64, b: f64, k: f64) -> f64 {
    -smooth_union(-a, -b, k)
}

/// `q` expressed in a frame turned by `angle` about y relative to the caller's.
fn rotate_y(q: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c * q.x + s * q.z, q.y, -s * q.x + c * q.z)
}

/// `q` expressed in a frame turned by `angle` about x relative to the caller's.
fn rotate_x(q: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(q.x, c * q.y + s * q.z, -s * q.y + c * q.z)
}

/// How close to a grid point a surface vertex may come, as a fraction of its edge: keeps the
/// vertices of neighbouring triangles apart, so that none collapses to a line or a point, at
/// the cost of moving the surface by at most this much of a cell.
const EDGE_CLAMP: f64 = 0.01;

/// Kuhn's six tetrahedra of a cube, as corner numbers (bit 0: +x, bit 1: +y, bit 2: +z): one
/// path from corner 0 to corner 7 per order of the three axes. Neighbouring cubes cut their
/// shared face along the same diagonal, so the tetrahedra of the grid meet face to face.
const KUHN: [[usize; 4]; 6] = [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]];

/// An implicit function sampled on a regular grid.
struct Grid {
    dims: [usize; 3],
    origin: Vec3,
    cell: f64,
    values: Vec<f64>,
    /// Whether the function was negative somewhere on the grid's outer layer, where it was
    /// taken as outside to keep the surface closed: the box was too small.
    clipped: bool,
}

impl Grid {
    /// Samples `field` on cubes of side (longest side of `lo..hi`) / `cells`, over the box
    /// with one cell more on every side.
    fn sample(field: impl Fn(Vec3) -> f64, lo: Vec3, hi: Vec3, cells: usize) -> Grid {
        let cell = (hi - lo).max() / cells as f64;
        let origin = lo - Vec3::repeat(cell);
        let dims = [0, 1, 2].map(|axis| ((hi[axis] - lo[axis]) / cell).ceil() as usize + 3);
        let mut values = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
        let mut clipped = false;
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let value = field(origin + cell * Vec3::new(i as f64, j as f64, k as f64));
                    let on_border =
                        i == 0 || j == 0 || k == 0 || i + 1 == dims[0] || j + 1 == dims[1] || k + 1 == dims[2];
                    if on_border && (value.is_nan() || value < 0.0) {
                        clipped = true;
                        values.push(cell);
                    } else {
                        values.push(value);
                    }
                }
            }
        }
        Grid { dims, origin, cell, values, clipped }
    }

    fn point(&self, index: usize) -> Vec3 {
        let [nx, ny, _] = self.dims;
        let (i, j, k) = (index % nx, (index / nx) % ny, index / (nx * ny));
        self.origin + self.cell * Vec3::new(i as f64, j as f64, k as f64)
    }

    /// Marching tetrahedra. A vertex per crossed grid edge, shared by all tetrahedra around
    /// the edge; each triangle wound so that its normal points from the tetrahedron's inside
    /// corners towards its outside ones.
    fn polygonize(&self) -> Mesh {
        let [nx, ny, nz] = self.dims;
        let inside = |index: usize| self.values[index] < 0.0;
        let mut vertices: Vec<Pt3> = Vec::new();
        let mut vertex_on_edge: HashMap<(usize, usize), u32> = HashMap::new();
        let mut triangles = Vec::new();
        // The vertex where the surface crosses from grid point `a` (inside) to `b` (outside).
        let mut crossing = |vertices: &mut Vec<Pt3>, a: usize, b: usize| -> u32 {
            *vertex_on_edge.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (fa, fb) = (self.values[a], self.values[b]);
                let t = (fa / (fa - fb)).clamp(EDGE_CLAMP, 1.0 - EDGE_CLAMP);
                vertices.push(Pt3::from(self.point(a).lerp(&self.point(b), t)));
                (vertices.len() - 1) as u32
            })
        };
        for k in 0..nz - 1 {
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    let base = i + nx * (j + ny * k);
                    let corners: [usize; 8] =
                        std::array::from_fn(|c| base + (c & 1) + nx * ((c >> 1) & 1) + nx * ny * (c >> 2));
                    let inside_count = corners.iter().filter(|&&c| inside(c)).count();
                    if inside_count == 0 || inside_count == 8 {
                        continue;
                    }
                    for tetrahedron in KUHN {
                        let (mut ins, mut outs) = ([0; 4], [0; 4]);
                        let (mut n_in, mut n_out) = (0, 0);
                        for c in tetrahedron.map(|c| corners[c]) {
                            if inside(c) {
                                ins[n_in] = c;
                                n_in += 1;
                            } else {
                                outs[n_out] = c;
                                n_out += 1;
                            }
                        }
                        let (ins, outs) = (&ins[..n_in], &outs[..n_out]);
                        let mut cross = |a, b| crossing(&mut vertices, a, b);
                        let polygon = match (ins, outs) {
                            (&[a], &[b, c, d]) => [cross(a, b), cross(a, c), cross(a, d), u32::MAX],
                            (&[a, b, c], &[d]) => [cross(a, d), cross(b, d), cross(c, d), u32::MAX],
                            // Around the quad each pair of neighbours shares a face of the
                            // tetrahedron.
                            (&[a, b], &[c, d]) => [cross(a, c), cross(a, d), cross(b, d), cross(b, c)],
                            _ => continue,
                        };
                        let centre = |corners: &[usize]| {
                            corners.iter().map(|&c| self.point(c)).sum::<Vec3>() / corners.len() as f64
                        };
                        let outwards = centre(outs) - centre(ins);
                        let p = |v: u32| vertices[v as usize];
                        let mut emit = |a: u32, b: u32, c: u32| {
                            let faces_out = (p(b) - p(a)).cross(&(p(c) - p(a))).dot(&outwards) > 0.0;
                            triangles.push(if faces_out { [a, b, c] } else { [a, c, b] });
                        };
                        let [a, b, c, d] = polygon;
                        if d == u32::MAX {
                            emit(a, b, c);
                        } else if (p(a) - p(c)).norm_squared() <= (p(b) - p(d)).norm_squared() {
                            // Cut the quad along its shorter diagonal.
                            emit(a, b, c);
                            emit(a, c, d);
                        } else {
                            emit(a, b, d);
                            emit(b, c, d);
                        }
                    }
                }
            }
        }
        Mesh { vertices, triangles }
    }
}

#[cfg(test)]
/// The unit cube [0, 1]^3, its triangles facing out.
pub(crate) fn unit_cube() -> Mesh {
    let vertices = (0..8).map(|c| Pt3::new(f64::from(c & 1), f64::from((c >> 1) & 1), f64::from(c >> 2))).collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // z = 0
        [4, 5, 6],
        [5, 7, 6], // z = 1
        [0, 1, 4],
        [1, 5, 4], // y = 0
        [2, 6, 3],
        [3, 6, 7], // y = 1
        [0, 4, 2],
        [2, 4, 6], // x = 0
        [1, 3, 5],
        [3, 7, 5], // x = 1
    ];
    Mesh { vertices, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Iso3, Rot3};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    #[test]
    fn unit_cube_is_closed_with_volume_one() {
        let cube = unit_cube();
        assert_eq!(check_closed(&cube), Ok(()));
        assert!((volume_m3(&cube) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn outward_fixes_an_inside_out_cube() {
        let mut cube = unit_cube();
        for t in &mut cube.triangles {
            t.swap(0, 1);
        }
        assert_eq!(check_closed(&cube), Ok(()));
        assert!((volume_m3(&cube) + 1.0).abs() < 1e-12);
        let fixed = outward(cube);
        assert_eq!(check_closed(&fixed), Ok(()));
        assert!((volume_m3(&fixed) - 1.0).abs() < 1e-12);
        assert_eq!(outward(unit_cube()), unit_cube());
    }

    #[test]
    fn check_closed_names_each_problem() {
        let empty = Mesh { vertices: vec![Pt3::origin()], triangles: vec![] };
        assert_eq!(check_closed(&empty), Err(MeshProblem::NoTriangles));

        let single = Mesh {
            vertices: vec![Pt3::origin(), Pt3::new(1.0, 0.0, 0.0), Pt3::new(0.0, 1.0, 0.0)],
            triangles: vec![[0, 1, 2]],
        };
        assert_eq!(check_closed(&single), Err(MeshProblem::OpenBoundary { edges: 3, example: [0, 1] }));

        let mut open = unit_cube();
        open.triangles.drain(0..2);
        assert!(matches!(check_closed(&open), Err(MeshProblem::OpenBoundary { edges: 4, .. })));

        let mut flipped = unit_cube();
        flipped.triangles[0].swap(1, 2);
        flipped.triangles[1].swap(1, 2);
        assert!(matches!(check_closed(&flipped), Err(MeshProblem::InconsistentOrientation { edges: 4, .. })));

        let mut out_of_range = unit_cube();
        out_of_range.triangles[5] = [1, 5, 8];
        assert_eq!(
            check_closed(&out_of_range),
            Err(MeshProblem::IndexOutOfRange { triangle: 5, index: 8, vertex_count: 8 })
        );

        let mut repeated = unit_cube();
        repeated.triangles[3] = [5, 7, 7];
        assert_eq!(check_closed(&repeated), Err(MeshProblem::DegenerateTriangle { triangle: 3 }));
        let mut collinear = unit_cube();
        collinear.vertices.push(Pt3::new(0.5, 0.0, 0.0));
        collinear.triangles.push([0, 8, 1]);
        assert_eq!(check_closed(&collinear), Err(MeshProblem::DegenerateTriangle { triangle: 12 }));

        let mut not_finite = unit_cube();
        not_finite.vertices[2].y = f64::NAN;
        assert_eq!(check_closed(&not_finite), Err(MeshProblem::NonFiniteVertex { vertex: 2 }));

        // Two cubes sharing the edge x = 1, y = 1: it belongs to four triangles.
        let mut bowtie = unit_cube();
        let other = unit_cube();
        bowtie.vertices.extend(other.vertices.iter().map(|v| v + Vec3::new(1.0, 1.0, 0.0)));
        let shared = |i: u32| match i {
            0 => 3,
            4 => 7,
            other => other + 8,
        };
        bowtie.triangles.extend(other.triangles.iter().map(|t| t.map(shared)));
        // Run along twice each way, it still bounds a solid (two, touching there).
        assert_eq!(check_closed(&bowtie), Ok(()));
        // A triangle given twice: each of its edges is run along three times.
        let mut three = unit_cube();
        three.triangles.push(three.triangles[0]);
        assert!(matches!(check_closed(&three), Err(MeshProblem::NonManifoldEdge { edges: 3, .. })));
        // Two each way in the count but one turned over: three one way, one the other.
        let mut turned = bowtie.clone();
        let k = turned.triangles.iter().position(|t| t.contains(&3) && t.contains(&7)).expect("on the edge");
        turned.triangles[k].swap(0, 1);
        assert!(matches!(check_closed(&turned), Err(MeshProblem::InconsistentOrientation { .. })));
    }

    #[test]
    fn problems_read_as_one_fact() {
        let message = MeshProblem::OpenBoundary { edges: 4, example: [2, 9] }.to_string();
        assert_eq!(
            message,
            "the mesh is not closed: 4 edges belong to only one triangle, e.g. the one from vertex 2 to 9"
        );
        assert_eq!(
            MeshProblem::BadSize { size_m: -1.0 }.to_string(),
            "the size must be a positive number of metres, not -1"
        );
    }

    #[test]
    fn welding_closes_a_cube_with_a_corner_per_face() {
        let cube = unit_cube();
        let split = Mesh {
            vertices: cube.triangles.iter().flatten().map(|&i| cube.vertices[i as usize]).collect(),
            triangles: (0..12).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
        };
        assert!(matches!(check_closed(&split), Err(MeshProblem::OpenBoundary { edges: 36, .. })));
        let joined = welded(&split);
        assert_eq!(joined.vertices.len(), 8);
        assert_eq!(check_closed(&joined), Ok(()));
        assert!((volume_m3(&joined) - 1.0).abs() < 1e-12);
        let mut dangling = split;
        dangling.triangles[0][0] = 36;
        assert!(matches!(check_closed(&welded(&dangling)), Err(MeshProblem::IndexOutOfRange { index: u32::MAX, .. })));
    }

    #[test]
    fn upright_scaled_stands_the_mesh_on_the_table() {
        let mut cube = unit_cube();
        for v in &mut cube.vertices {
            *v = Pt3::new(3.0 + 2.0 * v.x, -1.0 + v.y, 5.0 + 0.5 * v.z);
        }
        let placed = upright_scaled(&cube, 0.2).unwrap();
        let (lo, hi) = bounds(&placed);
        assert!((lo - Vec3::new(-0.1, -0.05, 0.0)).norm() < 1e-12);
        assert!((hi - Vec3::new(0.1, 0.05, 0.05)).norm() < 1e-12);
        for size_m in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(upright_scaled(&cube, size_m), Err(MeshProblem::BadSize { .. })));
        }
        let point = Mesh { vertices: vec![Pt3::new(1.0, 2.0, 3.0); 3], triangles: vec![[0, 1, 2]] };
        assert_eq!(upright_scaled(&point, 0.1), Err(MeshProblem::NoExtent));
        assert_eq!(upright_scaled(&Mesh { vertices: vec![], triangles: vec![] }, 0.1), Err(MeshProblem::NoExtent));
    }

    fn bounds(mesh: &Mesh) -> (Vec3, Vec3) {
        mesh.vertices.iter().fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| {
            (lo.inf(&v.coords), hi.sup(&v.coords))
        })
    }

    #[test]
    fn test_objects_are_closed_outward_solids() {
        let objects = test_objects();
        assert!(objects.len() >= 10);
        for (name, mesh) in &objects {
            assert_eq!(check_closed(mesh), Ok(()), "{name}");
            assert!(volume_m3(mesh) > 0.0, "{name}");
            assert!((1000..=10_000).contains(&mesh.triangles.len()), "{name}: {} triangles", mesh.triangles.len());
            let placed = upright_scaled(mesh, 0.12).unwrap();
            let (lo, hi) = bounds(&placed);
            assert!(((hi - lo).max() - 0.12).abs() < 1e-9, "{name}");
            assert_eq!(lo.z, 0.0, "{name}");
            assert!((lo.x + hi.x).abs() < 1e-12, "{name}");
            assert!((lo.y + hi.y).abs() < 1e-12, "{name}");
        }
    }

    #[test]
    fn test_objects_fit_their_boxes_and_have_stable_names() {
        for recipe in &RECIPES {
            assert!(!recipe.grid().clipped, "{}: its box cuts the surface", recipe.name);
        }
        let names: Vec<_> = test_object_names().collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        assert_eq!(names[0], "superquadric_box");
        assert!(names.contains(&"duck") && names.contains(&"stapler"));
        assert_eq!(test_object("duck"), test_objects().into_iter().find(|(n, _)| *n == "duck").map(|(_, m)| m));
        assert_eq!(test_object("teapot"), None);
    }

    #[test]
    fn test_objects_do_not_intersect_themselves() {
        for (name, mesh) in test_objects() {
            assert_eq!(self_intersections(&mesh), 0, "{name}");
        }
        // The check itself: two overlapping cubes cross, a cube alone does not.
        let mut overlapping = unit_cube();
        overlapping.vertices.extend(unit_cube().vertices.iter().map(|v| v + Vec3::new(0.3, 0.4, 0.45)));
        overlapping.triangles.extend(unit_cube().triangles.iter().map(|t| t.map(|i| i + 8)));
        assert!(self_intersections(&overlapping) > 0);
        assert_eq!(self_intersections(&unit_cube()), 0);
    }

    #[test]
    fn marching_tetrahedra_reproduce_a_sphere() {
        let grid = Grid::sample(|p| p.norm() - 1.0, Vec3::repeat(-1.0), Vec3::repeat(1.0), 30);
        let sphere = grid.polygonize();
        assert_eq!(check_closed(&sphere), Ok(()));
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        assert!((volume_m3(&sphere) / exact - 1.0).abs() < 0.01, "{}", volume_m3(&sphere));
        let off_surface = sphere.vertices.iter().map(|v| (v.coords.norm() - 1.0).abs()).fold(0.0, f64::max);
        assert!(off_surface < 0.1 * grid.cell, "{off_surface}");
    }

    #[test]
    fn checks_and_volume_survive_random_motions() {
        let mut rng = StdRng::seed_from_u64(7);
        let duck = test_object("duck").unwrap();
        let volume = volume_m3(&duck);
        for _ in 0..5 {
            let axis = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let motion = Iso3::from_parts(
                Vec3::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)).into(),
                Rot3::from_scaled_axis(axis),
            );
            let scale = rng.random_range(0.5..3.0);
            let moved = Mesh {
                vertices: duck.vertices.iter().map(|v| motion * Pt3::from(v.coords * scale)).collect(),
                triangles: duck.triangles.clone(),
            };
            assert_eq!(check_closed(&moved), Ok(()));
            assert!((volume_m3(&moved) / (volume * scale.powi(3)) - 1.0).abs() < 1e-9);
            let placed = upright_scaled(&moved, 0.1).unwrap();
            let (lo, hi) = bounds(&placed);
            assert!(((hi - lo).max() - 0.1).abs() < 1e-9 && lo.z == 0.0);
        }
    }

    /// Pairs of triangles without a common corner that cross: an edge of one passes through
    /// the other. Candidates from a hash grid of triangle boxes.
    fn self_intersections(mesh: &Mesh) -> usize {
        let corners = |t: &[u32; 3]| t.map(|i| mesh.vertices[i as usize].coords);
        let (lo, _) = bounds(mesh);
        let mean_edge = mesh.triangles.iter().map(corners).map(|[a, b, _]| (b - a).norm()).sum::<f64>()
            / mesh.triangles.len() as f64;
        let cell = 2.0 * mean_edge;
        let key = |p: Vec3| ((p - lo) / cell).map(|c| c.floor() as i64);
        let mut buckets: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
        let boxes: Vec<(Vec3, Vec3)> = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = corners(t);
                (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
            })
            .collect();
        for (index, (bl, bh)) in boxes.iter().enumerate() {
            let (kl, kh) = (key(*bl), key(*bh));
            for x in kl.x..=kh.x {
                for y in kl.y..=kh.y {
                    for z in kl.z..=kh.z {
                        buckets.entry((x, y, z)).or_default().push(index);
                    }
                }
            }
        }
        let mut pairs = std::collections::HashSet::new();
        for members in buckets.values() {
            for (n, &s) in members.iter().enumerate() {
                for &t in &members[n + 1..] {
                    let (ts, tt) = (mesh.triangles[s], mesh.triangles[t]);
                    if ts.iter().any(|i| tt.contains(i)) {
                        continue;
                    }
                    let ((sl, sh), (tl, th)) = (boxes[s], boxes[t]);
                    if (sl - th).max() > 0.0 || (tl - sh).max() > 0.0 {
                        continue;
                    }
                    let (cs, ct) = (corners(&ts), corners(&tt));
                    let crosses = |edges: &[Vec3; 3], face: &[Vec3; 3]| {
                        (0..3).any(|k| segment_hits_triangle(edges[k], edges[(k + 1) % 3], face))
                    };
                    if crosses(&cs, &ct) || crosses(&ct, &cs) {
                        pairs.insert((s.min(t), s.max(t)));
                    }
                }
            }
        }
        pairs.len()
    }

    /// Möller-Trumbore with the parameter limited to the segment. A segment (nearly) in the
    /// triangle's plane, or one that meets it (nearly) at its rim or at an end, does not count:
    /// two triangles that only touch do not cross.
    fn segment_hits_triangle(p: Vec3, q: Vec3, [a, b, c]: &[Vec3; 3]) -> bool {
        const MARGIN: f64 = 1e-9;
        let d = q - p;
        let (e1, e2) = (b - a, c - a);
        let h = d.cross(&e2);
        let det = e1.dot(&h);
        if det.abs() <= 1e-9 * d.norm() * e1.norm() * e2.norm() {
            return false;
        }
        let s = p - a;
        let u = s.dot(&h) / det;
        let qv = s.cross(&e1);
        let v = d.dot(&qv) / det;
        let t = e2.dot(&qv) / det;
        u > MARGIN && v > MARGIN && u + v < 1.0 - MARGIN && t > MARGIN && t < 1.0 - MARGIN
    }
}
