//! Part types: one YAML file per type in a part library (LANGUAGE.md "Part files").

use super::{Physical, default_mass_kg, read_physical, read_shape};
use crate::diag::{Code, Diagnostic, did_you_mean};
use crate::geom::shape::Shape;
use crate::geom::units::Dimension;
use crate::geom::{Dir3, Pt3};
use crate::grasp::Grasp;
use crate::grasp::generate::rotated_parallel;
use crate::yaml::{KeyPath, Node, Reader};
use std::path::Path;

/// Index of a plane in its part type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlaneId(pub u32);

/// Index of a feature in its part type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FeatureId(pub u32);

/// A task-relevant face in the part frame: its outward normal and a point on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    pub name: String,
    pub normal: Dir3,
    pub point: Pt3,
}

/// A mating frame in the part frame: a point and the outward normal of the mating face.
#[derive(Clone, Debug, PartialEq)]
pub struct Feature {
    pub name: String,
    pub point: Pt3,
    pub normal: Dir3,
}

/// Where a part type's grasps came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GraspSource {
    /// Listed one by one in the part file.
    Explicit,
    /// Rotated about the major axes in steps (fig. 3.17).
    Generated { step_rad: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct PartType {
    pub name: String,
    /// The part file's name as users read it (for messages about the type).
    pub file: String,
    pub shape: Shape,
    /// Where the part file writes its shape (for diagnostics about it).
    pub shape_span: crate::diag::Span,
    /// `mass`, if the file gives one ([`PartType::mass_or_default`] otherwise).
    pub mass_kg: Option<f64>,
    /// The Coulomb friction coefficient (`friction`, at least 0; default
    /// [`super::DEFAULT_FRICTION`]).
    pub friction: f64,
    /// The coefficient of restitution (`restitution`, 0 to 1; default
    /// [`super::DEFAULT_RESTITUTION`]).
    pub restitution: f64,
    pub planes: Vec<Plane>,
    /// Planes the part may rest on.
    pub stable: Vec<PlaneId>,
    pub features: Vec<Feature>,
    pub grasps: Vec<Grasp>,
    pub grasp_source: GraspSource,
}

impl PartType {
    pub fn plane_id(&self, name: &str) -> Option<PlaneId> {
        self.planes.iter().position(|p| p.name == name).map(|i| PlaneId(i as u32))
    }

    pub fn feature_id(&self, name: &str) -> Option<FeatureId> {
        self.features.iter().position(|f| f.name == name).map(|i| FeatureId(i as u32))
    }

    pub fn plane(&self, id: PlaneId) -> &Plane {
        &self.planes[id.0 as usize]
    }

    pub fn feature(&self, id: FeatureId) -> &Feature {
        &self.features[id.0 as usize]
    }

    pub fn is_stable(&self, id: PlaneId) -> bool {
        self.stable.contains(&id)
    }

    /// The mass the file gives, else the shape's volume times [`super::DEFAULT_DENSITY_KG_M3`], kg.
    pub fn mass_or_default(&self) -> f64 {
        self.mass_kg.unwrap_or_else(|| default_mass_kg(&self.shape))
    }
}

const PART_KEYS: &[&str] =
    &["name", "shape", "mass", "friction", "restitution", "planes", "stable", "features", "grasps"];

/// Reads a part type from its parsed file. `file_stem` is the type name the library file
/// was found under; `dir` resolves mesh paths.
pub fn read_part(r: &mut Reader, root: &Node, file_stem: &str, dir: &Path) -> Option<PartType> {
    let file = KeyPath::File("part file");
    let top = r.mapping(root, &file, PART_KEYS, &["name", "shape"])?;
    let name = top.get("name").and_then(|n| {
        let name = r.string(n, &file.key("name"))?;
        if name != file_stem {
            r.push(
                Diagnostic::new(
                    Code::NameMismatch,
                    n.span,
                    format!("the part type is named `{name}` but its file is `{file_stem}.yaml`"),
                )
                .help(format!("rename the file to `{name}.yaml` or write `name: {file_stem}`")),
            );
            return None;
        }
        Some(name)
    });
    let shape = top.get("shape").and_then(|n| read_shape(r, n, &file.key("shape"), dir));
    let physical = read_physical(r, &top, &file);
    // Names of planes written in the file, also those whose values were wrong (reported), so
    // that `stable` does not report them a second time.
    let mut declared_planes = Vec::new();
    let planes = top.get("planes").map_or_else(Vec::new, |n| {
        read_faces(r, n, &file.key("planes"), &mut declared_planes)
            .into_iter()
            .map(|(name, normal, point)| Plane { name, normal, point })
            .collect()
    });
    let features = top.get("features").map_or_else(Vec::new, |n| {
        read_faces(r, n, &file.key("features"), &mut Vec::new())
            .into_iter()
            .map(|(name, normal, point)| Feature { name, point, normal })
            .collect()
    });
    let stable =
        top.get("stable").map_or_else(Vec::new, |n| read_stable(r, n, &file.key("stable"), &planes, &declared_planes));
    let (grasps, grasp_source) = match (top.get("grasps"), &shape) {
        (Some(n), Some(shape)) => read_grasps(r, n, &file.key("grasps"), shape)?,
        (Some(_), None) => return None,
        (None, _) => (Vec::new(), GraspSource::Explicit),
    };
    let physical = physical?;
    if let (Some(node), Some(shape)) = (top.get("shape"), &shape)
        && !super::has_mass(r, node, shape, &physical)
    {
        return None;
    }
    if let (Some(node), Some(shape)) = (top.get("planes"), &shape)
        && !(stable_planes_on_shape(r, node, shape, &planes, &stable)
            & planes_meet_the_shape(r, node, shape, &planes, &stable))
    {
        return None;
    }
    let Physical { mass_kg, friction, restitution } = physical;
    Some(PartType {
        name: name?,
        file: String::new(),
        shape: shape?,
        shape_span: top.get("shape").map_or(root.span, |n| n.span),
        mass_kg,
        friction,
        restitution,
        planes,
        stable,
        features,
        grasps,
        grasp_source,
    })
}

/// How far a stable plane may lie off its part's shape along its normal.
const PLANE_ON_SHAPE_TOLERANCE_M: f64 = 1e-3;

/// Whether every stable plane lies on its part's shape: the shape's farthest extent along the
/// plane's outward normal is the plane, within [`PLANE_ON_SHAPE_TOLERANCE_M`]. The part rests
/// on its shape (the simulator's physics, and `resting_pose`), so a stable plane off it would
/// have the part stand a few millimetres off where its mates put it, or on a face it does not
/// have. Reported at the plane's `point`.
fn stable_planes_on_shape(r: &mut Reader, node: &Node, shape: &Shape, planes: &[Plane], stable: &[PlaneId]) -> bool {
    let mut ok = true;
    for id in stable {
        let plane = &planes[id.0 as usize];
        let face_m = shape.support_interval(&plane.normal).1;
        let plane_m = plane.point.coords.dot(&plane.normal);
        let off_m = plane_m - face_m;
        if off_m.abs() <= PLANE_ON_SHAPE_TOLERANCE_M || !off_m.is_finite() {
            continue;
        }
        let span = node.get(&plane.name).and_then(|n| n.get("point")).map_or(node.span, |n| n.span);
        let (how, fix) = if off_m > 0.0 {
            ("outside", "the part would rest on its shape's face, short of the plane")
        } else {
            ("inside", "the shape reaches past the plane, and the part would rest on what sticks out")
        };
        r.push(
            Diagnostic::new(
                Code::InvalidValue,
                span,
                format!(
                    "stable plane `{}` lies {:.1} mm {how} the part's shape along its normal",
                    plane.name,
                    off_m.abs() * 1e3
                ),
            )
            .help(format!(
                "{fix}: the shape's face along this normal is {face_m:.4} m from the part's origin; put `point` on it, or change the shape"
            )),
        );
        ok = false;
    }
    ok
}

/// Whether every plane meets its part's shape: some piece of it (the shape itself, or a piece
/// of its compound) reaches the plane along its normal, within
/// [`PLANE_ON_SHAPE_TOLERANCE_M`]. A plane that no piece reaches names a face the part does
/// not have: a compound whose pieces were moved, or a plane written for another shape. Stable
/// planes are held to more ([`stable_planes_on_shape`]: the shape's farthest extent) and
/// left to that check.
/// Reported at the plane's `point`.
fn planes_meet_the_shape(r: &mut Reader, node: &Node, shape: &Shape, planes: &[Plane], stable: &[PlaneId]) -> bool {
    let pieces = shape.pieces();
    let mut ok = true;
    for (i, plane) in planes.iter().enumerate() {
        if stable.contains(&PlaneId(i as u32)) {
            continue;
        }
        let plane_m = plane.point.coords.dot(&plane.normal);
        // How far the nearest piece stands off the plane along its normal (0 when a piece
        // spans it).
        let off_m = pieces
            .iter()
            .map(|(pose, piece)| {
                let along = pose.translation.vector.dot(&plane.normal);
                let (lo, hi) = piece.support_interval(&Dir3::new_normalize(pose.rotation.inverse() * *plane.normal));
                (along + lo - plane_m).max(plane_m - along - hi).max(0.0)
            })
            .fold(f64::INFINITY, f64::min);
        if off_m <= PLANE_ON_SHAPE_TOLERANCE_M || !off_m.is_finite() {
            continue;
        }
        let span = node.get(&plane.name).and_then(|n| n.get("point")).map_or(node.span, |n| n.span);
        r.push(
            Diagnostic::new(
                Code::InvalidValue,
                span,
                format!(
                    "plane `{}` meets no piece of the part's shape: the nearest stands {:.1} mm off it along its normal",
                    plane.name,
                    off_m * 1e3
                ),
            )
            .help("a plane names a face of the part; put `point` on a face of the shape, or move the shape's pieces to it"),
        );
        ok = false;
    }
    ok
}

/// A mapping of named faces (planes or features: each an outward `normal` and a `point`).
/// Names must be writable in a program. Every name is recorded in `declared`, also when its
/// value is wrong.
fn read_faces(r: &mut Reader, node: &Node, path: &KeyPath, declared: &mut Vec<String>) -> Vec<(String, Dir3, Pt3)> {
    let Some(m) = r.mapping(node, path, &[], &[]) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (name, key_span, value) in m.entries() {
        declared.push(name.to_string());
        if !crate::dsl::is_name(name) {
            r.push(
                Diagnostic::new(Code::InvalidValue, key_span, format!("`{name}` cannot be written in a program"))
                    .help("names are letters, digits and `_`, start with a letter or `_`, and are not keywords"),
            );
            continue;
        }
        let face = path.key(name);
        let Some(m) = r.mapping(value, &face, &["normal", "point"], &["normal", "point"]) else {
            continue;
        };
        let normal = m.get("normal").and_then(|n| r.direction(n, &face.key("normal")));
        let point = m.get("point").and_then(|n| r.point(n, &face.key("point")));
        if let (Some(normal), Some(point)) = (normal, point) {
            out.push((name.to_string(), normal, point));
        }
    }
    out
}

fn read_stable(r: &mut Reader, node: &Node, path: &KeyPath, planes: &[Plane], declared: &[String]) -> Vec<PlaneId> {
    let Some(items) = r.list(node, path, "plane names") else {
        return Vec::new();
    };
    let mut stable = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let Some(name) = r.string(item, &path.index(i)) else {
            continue;
        };
        match planes.iter().position(|p| p.name == name) {
            Some(index) if stable.contains(&PlaneId(index as u32)) => r.push(
                Diagnostic::new(Code::InvalidValue, item.span, format!("`stable` lists `{name}` twice"))
                    .help("list every resting plane once"),
            ),
            Some(index) => stable.push(PlaneId(index as u32)),
            None if declared.contains(&name) => {}
            None => {
                let help = did_you_mean(&name, planes.iter().map(|p| p.name.as_str()))
                    .unwrap_or_else(|| "every stable plane must be defined under `planes:`".into());
                r.push(
                    Diagnostic::new(
                        Code::UnknownName,
                        item.span,
                        format!("`stable` names `{name}`, which is not a plane of this part"),
                    )
                    .help(help),
                );
            }
        }
    }
    stable
}

/// Grasps, explicit or generated (LANGUAGE.md: `grasps: { generate: { step: 15deg } }`).
fn read_grasps(r: &mut Reader, node: &Node, path: &KeyPath, shape: &Shape) -> Option<(Vec<Grasp>, GraspSource)> {
    if let crate::yaml::Value::Map(_) = node.value {
        let m = r.mapping(node, path, &["generate"], &["generate"])?;
        let generate = path.key("generate");
        let g = r.mapping(m.get("generate")?, &generate, &["step"], &["step"])?;
        let step_node = g.get("step")?;
        let step_rad = r.positive(step_node, &generate.key("step"), Dimension::Angle)?;
        if step_rad > std::f64::consts::PI + 1e-9 {
            r.push(
                Diagnostic::new(Code::InvalidValue, step_node.span, "`grasps.generate.step` is more than half a turn")
                    .help("use a step between 1deg and 180deg, like `15deg`"),
            );
            return None;
        }
        if step_rad < 1f64.to_radians() - 1e-12 {
            r.push(
                Diagnostic::new(Code::InvalidValue, step_node.span, "`grasps.generate.step` is below one degree")
                    .help("a step of 1deg already makes 1080 grasps; use something like `15deg`"),
            );
            return None;
        }
        let grasps = rotated_parallel(shape.aabb_center(), |d| shape.width_along(d), step_rad)
            .into_iter()
            .map(|(_, _, g)| g)
            .collect();
        return Some((grasps, GraspSource::Generated { step_rad }));
    }
    let items = r.list(node, path, "grasps")?;
    let mut grasps = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = path.index(i);
        let keys = ["position", "approach", "closing", "width"];
        let Some(m) = r.mapping(item, &path, &keys, &keys) else {
            continue;
        };
        let position = m.get("position").and_then(|n| r.point(n, &path.key("position")));
        let approach = m.get("approach").and_then(|n| r.direction(n, &path.key("approach")));
        let closing = m.get("closing").and_then(|n| r.direction(n, &path.key("closing")));
        let width = m.get("width").and_then(|n| r.positive(n, &path.key("width"), Dimension::Length));
        let (Some(position), Some(approach), Some(closing), Some(width_m)) = (position, approach, closing, width)
        else {
            continue;
        };
        let Some(closing) = perpendicular_closing(r, item, &path, approach, closing) else {
            continue;
        };
        grasps.push(Grasp { position, approach, closing, width_m });
    }
    Some((grasps, GraspSource::Explicit))
}

/// An antipodal grasp closes across its approach. A closing direction a little off
/// perpendicular is corrected with a warning; one along the approach is an error.
fn perpendicular_closing(r: &mut Reader, item: &Node, path: &KeyPath, approach: Dir3, closing: Dir3) -> Option<Dir3> {
    let cos = approach.dot(&closing);
    if cos.abs() > (5f64).to_radians().cos() {
        r.push(
            Diagnostic::new(Code::Degenerate, item.span, format!("`{path}` closes along its approach direction"))
                .help("the fingers close across the approach: make `closing` perpendicular to `approach`"),
        );
        return None;
    }
    if cos.abs() > 1e-6 {
        let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
        r.push(
            Diagnostic::new(
                Code::Orthogonalized,
                item.span,
                format!("`{path}`: closing is {angle:.1} degrees from its approach, not 90; it was corrected"),
            )
            .help("make `closing` perpendicular to `approach` to silence this warning"),
        );
    }
    Some(Dir3::new_normalize(closing.into_inner() - approach.into_inner() * cos))
}
