//! From urdf-rs types to ours, checking every joint and link on the way. The only file that
//! sees urdf-rs.

use super::{Collision, Joint, JointId, JointKind, Limits, Link, LinkId, Mimic};
use crate::diag::{Code, Explain};
use crate::geom::shape::Shape;
use crate::geom::{Dir3, Iso3, Rot3, Vec3};
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Velocity assumed for a movable joint whose URDF gives none (rad/s or m/s).
pub const DEFAULT_VELOCITY: f64 = 1.0;

/// What is wrong with a URDF element (or, for warnings, what was assumed about it). The
/// message is the `Display`; [`Explain`] gives its code and help, and the loader places it at
/// the element with [`crate::diag::At::at`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ElementError {
    #[error("link `{link}` is defined twice")]
    LinkTwice { link: String },
    #[error("a collision element of link `{link}` has a NaN, infinite or huge origin")]
    CollisionOrigin { link: String },
    #[error("link `{link}` scales its collision mesh by {scale:?}")]
    MeshScale { link: String, scale: [f64; 3] },
    /// `geometry` as [`describe`] words it.
    #[error("link `{link}` has {geometry} as collision geometry: sizes must be positive")]
    BadGeometry { link: String, geometry: String },
    #[error("the collision mesh `{filename}` of link `{link}` does not load: {reason}")]
    MeshNotFound { link: String, filename: String, reason: MeshPathError },
    #[error("the collision mesh `{filename}` of link `{link}` does not load: {reason}")]
    MeshUnreadable { link: String, filename: String, reason: String },
    #[error("joint `{joint}` is defined twice")]
    JointTwice { joint: String },
    /// `role` is `parent` or `child`; `suggestion` a "did you mean" help line.
    #[error("joint `{joint}` names {role} link `{link}`, which the URDF does not define")]
    UnknownLink { joint: String, role: &'static str, link: String, suggestion: Option<String> },
    /// A floating, planar or spherical joint (`kind`, in words).
    #[error("joint `{joint}` is {kind}; it is held fixed")]
    HeldFixed { joint: String, kind: String },
    #[error("joint `{joint}` has a zero-length axis {axis:?}")]
    ZeroAxis { joint: String, axis: [f64; 3] },
    #[error("joint `{joint}` has a NaN, infinite or huge origin")]
    JointOrigin { joint: String },
    #[error("joint `{joint}` has velocity limit {velocity}")]
    BadVelocity { joint: String, velocity: f64 },
    #[error("joint `{joint}` has no velocity limit; {DEFAULT_VELOCITY} per second is assumed")]
    NoVelocity { joint: String },
    #[error("joint `{joint}` has a NaN limit")]
    NanLimit { joint: String },
    #[error("joint `{joint}` has its lower limit {lower} above its upper limit {upper}")]
    LimitsSwapped { joint: String, lower: f64, upper: f64 },
    #[error("joint `{joint}` cannot move: its lower and upper limits are both {limit}")]
    NoRange { joint: String, limit: f64 },
    #[error("joint `{joint}` mimics `{master}`, which the URDF does not define")]
    MimicUnknown { joint: String, master: String },
    #[error("joint `{joint}` mimics itself")]
    MimicSelf { joint: String },
    #[error("joint `{joint}` mimics `{master}`, which mimics another joint in turn")]
    MimicChain { joint: String, master: String },
    #[error("joint `{joint}` mimics the fixed joint `{master}`")]
    MimicFixed { joint: String, master: String },
    #[error(
        "joint `{joint}` mimics `{master}` with multiplier {multiplier:?} and offset {offset:?}: they must be finite and at most {MAX_MIMIC} in size"
    )]
    MimicHuge { joint: String, master: String, multiplier: f64, offset: f64 },
}

/// The URDF element a problem is about, to find it in the text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element<'a> {
    Link(&'a str),
    Joint(&'a str),
}

impl<'a> Element<'a> {
    /// The element's tag, as written in the URDF.
    pub fn tag(self) -> &'static str {
        match self {
            Element::Link(_) => "link",
            Element::Joint(_) => "joint",
        }
    }

    pub fn name(self) -> &'a str {
        match self {
            Element::Link(name) | Element::Joint(name) => name,
        }
    }
}

impl ElementError {
    pub fn element(&self) -> Element<'_> {
        use ElementError::*;
        match self {
            LinkTwice { link }
            | CollisionOrigin { link }
            | MeshScale { link, .. }
            | BadGeometry { link, .. }
            | MeshNotFound { link, .. }
            | MeshUnreadable { link, .. } => Element::Link(link),
            JointTwice { joint }
            | UnknownLink { joint, .. }
            | HeldFixed { joint, .. }
            | ZeroAxis { joint, .. }
            | JointOrigin { joint }
            | BadVelocity { joint, .. }
            | NoVelocity { joint }
            | NanLimit { joint }
            | LimitsSwapped { joint, .. }
            | NoRange { joint, .. }
            | MimicUnknown { joint, .. }
            | MimicSelf { joint }
            | MimicChain { joint, .. }
            | MimicFixed { joint, .. }
            | MimicHuge { joint, .. } => Element::Joint(joint),
        }
    }
}

impl Explain for ElementError {
    fn code(&self) -> Code {
        use ElementError::*;
        match self {
            LinkTwice { .. } | JointTwice { .. } | UnknownLink { .. } => Code::KinematicTree,
            CollisionOrigin { .. }
            | MeshScale { .. }
            | BadGeometry { .. }
            | MeshNotFound { .. }
            | MeshUnreadable { .. } => Code::Mesh,
            HeldFixed { .. } | NoVelocity { .. } => Code::Assumed,
            ZeroAxis { .. }
            | JointOrigin { .. }
            | BadVelocity { .. }
            | NanLimit { .. }
            | LimitsSwapped { .. }
            | NoRange { .. }
            | MimicUnknown { .. }
            | MimicSelf { .. }
            | MimicChain { .. }
            | MimicFixed { .. }
            | MimicHuge { .. } => Code::JointDefinition,
        }
    }

    fn help(&self) -> String {
        use ElementError::*;
        let origin = || format!("write finite numbers in `<origin xyz=... rpy=...>`, within {MAX_OFFSET_M} m");
        match self {
            LinkTwice { .. } => "give every link a name of its own".into(),
            JointTwice { .. } => "give every joint a name of its own".into(),
            CollisionOrigin { .. } | JointOrigin { .. } => origin(),
            MeshScale { .. } | BadGeometry { .. } => "collision geometry takes positive, finite sizes".into(),
            MeshNotFound { .. } => {
                "`package://` paths are looked up above the URDF's folder and in each `--package-path`".into()
            }
            MeshUnreadable { .. } => "collision meshes are STL or OBJ files in metres".into(),
            UnknownLink { suggestion, .. } => {
                suggestion.clone().unwrap_or_else(|| "define the link or fix the name".into())
            }
            HeldFixed { .. } => "skillasm models revolute, continuous, prismatic and fixed joints".into(),
            ZeroAxis { .. } => "give the joint's `<axis xyz=...>` a non-zero direction".into(),
            BadVelocity { .. } => "write a positive `velocity` in its `<limit>`".into(),
            NoVelocity { .. } => "write its `velocity` in `<limit>` so that motions are timed right".into(),
            NanLimit { .. } => "write finite `lower` and `upper` limits".into(),
            LimitsSwapped { .. } => "swap `lower` and `upper`".into(),
            NoRange { .. } => "give it a `<limit lower=... upper=...>` range, or make it a fixed joint".into(),
            MimicUnknown { .. } | MimicSelf { .. } | MimicChain { .. } | MimicFixed { .. } | MimicHuge { .. } => {
                "a mimic joint follows one movable joint that is not a mimic joint itself".into()
            }
        }
    }
}

/// Why a mesh reference names no file to read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MeshPathError {
    #[error("`{filename}` names no file inside the package")]
    NoFileInPackage { filename: String },
    #[error("package `{package}` was not found (give its parent folder with `--package-path`)")]
    PackageNotFound { package: String },
    #[error("the built-in robot has no mesh files")]
    Builtin,
}

/// Everything converted, and what was wrong.
pub struct Converted {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub problems: Vec<ElementError>,
}

/// Where `package://` and relative mesh paths are looked for.
pub struct MeshPaths<'a> {
    /// The URDF's folder (`None` for a URDF compiled into the binary).
    pub urdf_dir: Option<&'a Path>,
    pub package_paths: &'a [PathBuf],
}

/// Why a URDF text is not a robot. Only [`ParseError::Xml`] has no place of its own.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// `value` is the attribute's whole value, `token` the word in it that is not a number.
    #[error("the URDF does not parse: `{attribute}=\"{value}\"`: `{token}` is not a number")]
    NotANumber { value_bytes: Range<usize>, attribute: String, value: String, token: String },
    #[error("the URDF does not parse: `{attribute}` takes {expected} numbers, found {found}")]
    WrongCount { value_bytes: Range<usize>, attribute: String, expected: usize, found: usize },
    /// The XML reader's own words.
    #[error("the URDF does not parse: {reason}")]
    Xml { reason: String },
}

impl ParseError {
    /// The byte range of the attribute value at fault, or the empty range at the start of the
    /// text for an error the XML reader gives no place for.
    pub fn value_bytes(&self) -> Range<usize> {
        match self {
            ParseError::NotANumber { value_bytes, .. } | ParseError::WrongCount { value_bytes, .. } => {
                value_bytes.clone()
            }
            ParseError::Xml { .. } => 0..0,
        }
    }
}

impl Explain for ParseError {
    fn code(&self) -> Code {
        Code::UrdfSyntax
    }

    fn help(&self) -> String {
        match self {
            ParseError::NotANumber { .. } | ParseError::WrongCount { .. } => {
                "numeric attributes take numbers in metres and radians, separated by spaces".into()
            }
            ParseError::Xml { .. } => {
                "check that it is well-formed XML with `<robot>`, `<link>` and `<joint>` elements".into()
            }
        }
    }
}

/// The URDF's robot. urdf-rs reports a number it cannot read without a place, so a text that
/// does not parse is searched for the attribute at fault first.
pub fn parse(text: &str) -> Result<urdf_rs::Robot, ParseError> {
    urdf_rs::read_from_string(text).map_err(|e| {
        bad_number(text)
            .unwrap_or_else(|| ParseError::Xml { reason: e.to_string().trim_start_matches("custom: ").to_string() })
    })
}

/// Attributes a URDF fills with numbers, and how many each takes (`None`: one or more).
const NUMERIC_ATTRIBUTES: &[(&str, Option<usize>)] = &[
    ("xyz", Some(3)),
    ("rpy", Some(3)),
    ("size", Some(3)),
    ("scale", Some(3)),
    ("rgba", Some(4)),
    ("lower", Some(1)),
    ("upper", Some(1)),
    ("effort", Some(1)),
    ("velocity", Some(1)),
    ("acceleration", Some(1)),
    ("multiplier", Some(1)),
    ("offset", Some(1)),
    ("radius", Some(1)),
    ("length", Some(1)),
    ("damping", Some(1)),
    ("friction", Some(1)),
];

/// The first numeric attribute of `text` that is not a number or has the wrong count of
/// them.
fn bad_number(text: &str) -> Option<ParseError> {
    let mut from = 0;
    while let Some(eq) = text[from..].find("=\"").map(|i| from + i) {
        let name_start = text[..eq].rfind(|c: char| c.is_whitespace() || c == '<').map_or(0, |i| i + 1);
        let name = &text[name_start..eq];
        let value_start = eq + 2;
        let Some(len) = text[value_start..].find('"') else { break };
        let value = &text[value_start..value_start + len];
        from = value_start + len + 1;
        let Some(&(_, count)) = NUMERIC_ATTRIBUTES.iter().find(|(n, _)| *n == name) else { continue };
        let value_bytes = value_start..value_start + len;
        let tokens: Vec<&str> = value.split_whitespace().collect();
        if let Some(bad) = tokens.iter().find(|t| t.parse::<f64>().is_err()) {
            return Some(ParseError::NotANumber {
                value_bytes,
                attribute: name.to_string(),
                value: value.to_string(),
                token: bad.to_string(),
            });
        }
        if let Some(n) = count
            && tokens.len() != n
        {
            return Some(ParseError::WrongCount {
                value_bytes,
                attribute: name.to_string(),
                expected: n,
                found: tokens.len(),
            });
        }
    }
    None
}

pub fn convert(robot: &urdf_rs::Robot, paths: &MeshPaths) -> Converted {
    let mut problems = Vec::new();
    let mut link_ids: HashMap<&str, LinkId> = HashMap::new();
    let mut links = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        if link_ids.contains_key(link.name.as_str()) {
            problems.push(ElementError::LinkTwice { link: link.name.clone() });
            continue;
        }
        link_ids.insert(&link.name, LinkId(links.len() as u32));
        let collisions = link
            .collision
            .iter()
            .filter_map(|c| {
                if !finite_pose(&c.origin) {
                    problems.push(ElementError::CollisionOrigin { link: link.name.clone() });
                    return None;
                }
                let shape = geometry(&c.geometry, &link.name, paths, &mut problems)?;
                Some(Collision { link_from_shape: pose(&c.origin), shape })
            })
            .collect();
        links.push(Link { name: link.name.clone(), parent_joint: None, collisions });
    }

    let mut joint_ids: HashMap<&str, JointId> = HashMap::new();
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut mimics: Vec<(usize, &urdf_rs::Mimic)> = Vec::new();
    for joint in &robot.joints {
        let name = joint.name.clone();
        if joint_ids.contains_key(joint.name.as_str()) {
            problems.push(ElementError::JointTwice { joint: name });
            continue;
        }
        let mut link_of = |role: &'static str, link: &str| {
            let id = link_ids.get(link).copied();
            if id.is_none() {
                let known = robot.links.iter().map(|l| l.name.as_str());
                problems.push(ElementError::UnknownLink {
                    joint: name.clone(),
                    role,
                    link: link.to_string(),
                    suggestion: crate::diag::did_you_mean(link, known),
                });
            }
            id
        };
        let (Some(parent), Some(child)) = (link_of("parent", &joint.parent.link), link_of("child", &joint.child.link))
        else {
            continue;
        };
        let kind = match joint.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                problems
                    .push(ElementError::HeldFixed { joint: name.clone(), kind: format!("{other:?}").to_lowercase() });
                JointKind::Fixed
            }
        };
        let Some(limits) = limits(kind, &joint.limit, &name, &mut problems) else {
            continue;
        };
        let axis = match (kind, Dir3::try_new(Vec3::from(joint.axis.xyz.0), 1e-9)) {
            (JointKind::Fixed, _) => Vec3::x_axis(),
            (_, Some(axis)) if joint.axis.xyz.0.iter().all(|c| c.is_finite()) => axis,
            _ => {
                problems.push(ElementError::ZeroAxis { joint: name, axis: joint.axis.xyz.0 });
                continue;
            }
        };
        if !finite_pose(&joint.origin) {
            problems.push(ElementError::JointOrigin { joint: name });
            continue;
        }
        if let Some(m) = &joint.mimic {
            mimics.push((joints.len(), m));
        }
        joint_ids.insert(&joint.name, JointId(joints.len() as u32));
        joints.push(Joint {
            name,
            kind,
            parent,
            child,
            parent_from_origin: pose(&joint.origin),
            axis,
            limits,
            mimic: None,
        });
    }

    for (index, m) in mimics {
        let joint = joints[index].name.clone();
        let master_name = m.joint.clone();
        let master = joint_ids.get(m.joint.as_str()).copied();
        let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        let problem = match master {
            None => Some(ElementError::MimicUnknown { joint, master: master_name }),
            Some(id) if id.0 as usize == index => Some(ElementError::MimicSelf { joint }),
            Some(_) if robot.joints.iter().find(|j| j.name == m.joint).is_some_and(|j| j.mimic.is_some()) => {
                Some(ElementError::MimicChain { joint, master: master_name })
            }
            Some(id) if !joints[id.0 as usize].kind.is_movable() => {
                Some(ElementError::MimicFixed { joint, master: master_name })
            }
            _ if [m.multiplier, m.offset].iter().flatten().any(|v| v.is_nan() || v.abs() > MAX_MIMIC) => {
                Some(ElementError::MimicHuge { joint, master: master_name, multiplier, offset })
            }
            Some(_) => None,
        };
        match (problem, master) {
            (Some(problem), _) => problems.push(problem),
            (None, Some(id)) => {
                joints[index].mimic = Some(Mimic { joint: id, multiplier, offset });
            }
            (None, None) => {}
        }
    }
    Converted { name: robot.name.clone(), links, joints, problems }
}

fn limits(
    kind: JointKind,
    limit: &urdf_rs::JointLimit,
    name: &str,
    problems: &mut Vec<ElementError>,
) -> Option<Limits> {
    let acceleration =
        if limit.acceleration.is_finite() && limit.acceleration > 0.0 { limit.acceleration } else { f64::INFINITY };
    let mut velocity = limit.velocity;
    let joint = || name.to_string();
    if kind.is_movable() && (velocity.is_nan() || velocity < 0.0) {
        problems.push(ElementError::BadVelocity { joint: joint(), velocity });
        return None;
    }
    if kind.is_movable() && (velocity == 0.0 || velocity.is_infinite()) {
        problems.push(ElementError::NoVelocity { joint: joint() });
        velocity = DEFAULT_VELOCITY;
    }
    let (lower, upper) = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            let problem = if limit.lower.is_nan() || limit.upper.is_nan() {
                Some(ElementError::NanLimit { joint: joint() })
            } else if limit.lower > limit.upper {
                Some(ElementError::LimitsSwapped { joint: joint(), lower: limit.lower, upper: limit.upper })
            } else if limit.lower == limit.upper {
                Some(ElementError::NoRange { joint: joint(), limit: limit.lower })
            } else {
                None
            };
            if let Some(problem) = problem {
                problems.push(problem);
                return None;
            }
            (limit.lower, limit.upper)
        }
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        JointKind::Fixed => (0.0, 0.0),
    };
    Some(Limits { lower, upper, velocity, acceleration })
}

/// The farthest a URDF origin may place a joint or a collision element, in metres: beyond it
/// a pose is a mistake (a unit slip), and the collision geometry's bounds lose precision.
const MAX_OFFSET_M: f64 = 1e4;

/// The largest mimic multiplier or offset taken.
const MAX_MIMIC: f64 = 1e3;

/// Finite, with the translation within [`MAX_OFFSET_M`] on every axis.
fn finite_pose(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().all(|c| c.abs() <= MAX_OFFSET_M) && p.rpy.0.iter().all(|c| c.is_finite())
}

/// A URDF pose: translation `xyz`, rotation roll about x, pitch about y, yaw about z (fixed
/// axes, so R = Rz(yaw) Ry(pitch) Rx(roll)).
fn pose(p: &urdf_rs::Pose) -> Iso3 {
    let [r, pi, y] = p.rpy.0;
    Iso3::from_parts(Vec3::from(p.xyz.0).into(), Rot3::from_euler_angles(r, pi, y))
}

fn geometry(g: &urdf_rs::Geometry, link: &str, paths: &MeshPaths, problems: &mut Vec<ElementError>) -> Option<Shape> {
    let mut bad = |problem: ElementError| {
        problems.push(problem);
        None
    };
    let positive = |v: f64| v.is_finite() && v > 0.0;
    match g {
        urdf_rs::Geometry::Box { size } if size.0.iter().all(|&v| positive(v)) => {
            Some(Shape::Box { half_extents_m: Vec3::from(size.0) * 0.5 })
        }
        urdf_rs::Geometry::Cylinder { radius, length } if positive(*radius) && positive(*length) => {
            Some(Shape::Cylinder { radius_m: *radius, half_height_m: length / 2.0 })
        }
        urdf_rs::Geometry::Capsule { radius, length } if positive(*radius) && positive(*length) => {
            Some(Shape::Capsule { radius_m: *radius, half_height_m: length / 2.0 })
        }
        urdf_rs::Geometry::Sphere { radius } if positive(*radius) => Some(Shape::Sphere { radius_m: *radius }),
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            if !scale.iter().all(|&s| positive(s)) {
                return bad(ElementError::MeshScale { link: link.to_string(), scale });
            }
            let resolved = match resolve_mesh(filename, paths) {
                Ok(p) => p,
                Err(reason) => {
                    return bad(ElementError::MeshNotFound {
                        link: link.to_string(),
                        filename: filename.clone(),
                        reason,
                    });
                }
            };
            match crate::mesh::read_mesh(&resolved) {
                Ok(mut mesh) => {
                    for v in &mut mesh.vertices {
                        v.coords.component_mul_assign(&Vec3::from(scale));
                    }
                    Some(Shape::Mesh(mesh))
                }
                Err(why) => bad(ElementError::MeshUnreadable {
                    link: link.to_string(),
                    filename: filename.clone(),
                    reason: why.to_string(),
                }),
            }
        }
        other => bad(ElementError::BadGeometry { link: link.to_string(), geometry: describe(other) }),
    }
}

/// A geometry as a message names it.
fn describe(g: &urdf_rs::Geometry) -> String {
    match g {
        urdf_rs::Geometry::Box { size } => format!("a box of size {:?}", size.0),
        urdf_rs::Geometry::Cylinder { radius, length } => {
            format!("a cylinder of radius {radius} and length {length}")
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            format!("a capsule of radius {radius} and length {length}")
        }
        urdf_rs::Geometry::Sphere { radius } => format!("a sphere of radius {radius}"),
        urdf_rs::Geometry::Mesh { filename, .. } => format!("the mesh `{filename}`"),
    }
}

/// The file a mesh reference names: `package://PKG/REST` is looked for as REST below an
/// ancestor folder of the URDF named PKG, then as PKG/REST below each package path (and as
/// REST below a package path that is itself named PKG); `file://` paths are taken as they
/// are; other paths are relative to the URDF's folder.
fn resolve_mesh(filename: &str, paths: &MeshPaths) -> Result<PathBuf, MeshPathError> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inside) =
            rest.split_once('/').ok_or_else(|| MeshPathError::NoFileInPackage { filename: filename.to_string() })?;
        let mut candidates = Vec::new();
        if let Some(dir) = paths.urdf_dir {
            let absolute = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
            for ancestor in absolute.ancestors() {
                if ancestor.file_name().is_some_and(|n| n == package) {
                    candidates.push(ancestor.join(inside));
                }
                candidates.push(ancestor.join(package).join(inside));
            }
        }
        for p in paths.package_paths {
            candidates.push(p.join(package).join(inside));
            if p.file_name().is_some_and(|n| n == package) {
                candidates.push(p.join(inside));
            }
        }
        return candidates
            .into_iter()
            .find(|c| c.is_file())
            .ok_or_else(|| MeshPathError::PackageNotFound { package: package.to_string() });
    }
    if let Some(path) = filename.strip_prefix("file://") {
        return Ok(PathBuf::from(path));
    }
    match paths.urdf_dir {
        Some(dir) => Ok(dir.join(filename)),
        None => Err(MeshPathError::Builtin),
    }
}
