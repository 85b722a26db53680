//! From urdf-rs types to ours, checking every joint and link on the way. The only file that
//! sees urdf-rs.

use super::{Collision, Joint, JointId, JointKind, Limits, Link, LinkId, Mimic};
use crate::geom::shape::Shape;
use crate::geom::{Dir3, Iso3, Rot3, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Velocity assumed for a movable joint whose URDF gives none (rad/s or m/s).
pub const DEFAULT_VELOCITY: f64 = 1.0;

/// A problem found while converting, naming the URDF element it is about.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub kind: ProblemKind,
    /// `joint` or `link`, and its name, to find it in the URDF text.
    pub element: (&'static str, String),
    pub message: String,
    pub help: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemKind {
    /// Names that do not resolve or repeat, links without a place in the tree.
    Tree,
    /// A joint that cannot be modelled as written.
    Joint,
    /// A collision mesh that does not load.
    Mesh,
    /// Modelled with an assumption (warnings).
    Assumed,
}

/// Everything converted, and what was wrong.
pub struct Converted {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub problems: Vec<Problem>,
}

/// Where `package://` and relative mesh paths are looked for.
pub struct MeshPaths<'a> {
    /// The URDF's folder (`None` for a URDF compiled into the binary).
    pub urdf_dir: Option<&'a Path>,
    pub package_paths: &'a [PathBuf],
}

pub fn parse(text: &str) -> Result<urdf_rs::Robot, String> {
    urdf_rs::read_from_string(text).map_err(|e| e.to_string().trim_start_matches("custom: ").to_string())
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
/// them: its value's byte range and what is wrong, for a parse error the URDF reader gives no
/// place for.
pub fn locate_bad_number(text: &str) -> Option<(usize, usize, String)> {
    let mut from = 0;
    while let Some(eq) = text[from..].find("=\"").map(|i| from + i) {
        let name_start = text[..eq].rfind(|c: char| c.is_whitespace() || c == '<').map_or(0, |i| i + 1);
        let name = &text[name_start..eq];
        let value_start = eq + 2;
        let Some(len) = text[value_start..].find('"') else { break };
        let value = &text[value_start..value_start + len];
        from = value_start + len + 1;
        let Some(&(_, count)) = NUMERIC_ATTRIBUTES.iter().find(|(n, _)| *n == name) else { continue };
        let tokens: Vec<&str> = value.split_whitespace().collect();
        if let Some(bad) = tokens.iter().find(|t| t.parse::<f64>().is_err()) {
            return Some((value_start, value_start + len, format!("`{name}=\"{value}\"`: `{bad}` is not a number")));
        }
        if let Some(n) = count
            && tokens.len() != n
        {
            let found = tokens.len();
            return Some((value_start, value_start + len, format!("`{name}` takes {n} numbers, found {found}")));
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
            problems.push(Problem {
                kind: ProblemKind::Tree,
                element: ("link", link.name.clone()),
                message: format!("link `{}` is defined twice", link.name),
                help: "give every link a name of its own".into(),
            });
            continue;
        }
        link_ids.insert(&link.name, LinkId(links.len() as u32));
        let collisions = link
            .collision
            .iter()
            .filter_map(|c| {
                if !finite_pose(&c.origin) {
                    problems.push(Problem {
                        kind: ProblemKind::Mesh,
                        element: ("link", link.name.clone()),
                        message: format!(
                            "a collision element of link `{}` has a NaN, infinite or huge origin",
                            link.name
                        ),
                        help: format!("write finite numbers in `<origin xyz=... rpy=...>`, within {MAX_OFFSET_M} m"),
                    });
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
            problems.push(Problem {
                kind: ProblemKind::Tree,
                element: ("joint", name.clone()),
                message: format!("joint `{name}` is defined twice"),
                help: "give every joint a name of its own".into(),
            });
            continue;
        }
        let mut link_of = |role: &str, link: &str| {
            let id = link_ids.get(link).copied();
            if id.is_none() {
                let known: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
                problems.push(Problem {
                    kind: ProblemKind::Tree,
                    element: ("joint", name.clone()),
                    message: format!("joint `{name}` names {role} link `{link}`, which the URDF does not define"),
                    help: crate::diag::did_you_mean(link, known)
                        .unwrap_or_else(|| "define the link or fix the name".into()),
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
                problems.push(Problem {
                    kind: ProblemKind::Assumed,
                    element: ("joint", name.clone()),
                    message: format!("joint `{name}` is {}; it is held fixed", format!("{other:?}").to_lowercase()),
                    help: "skillasm models revolute, continuous, prismatic and fixed joints".into(),
                });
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
                problems.push(Problem {
                    kind: ProblemKind::Joint,
                    element: ("joint", name.clone()),
                    message: format!("joint `{name}` has a zero-length axis {:?}", joint.axis.xyz.0),
                    help: "give the joint's `<axis xyz=...>` a non-zero direction".into(),
                });
                continue;
            }
        };
        if !finite_pose(&joint.origin) {
            problems.push(Problem {
                kind: ProblemKind::Joint,
                element: ("joint", name.clone()),
                message: format!("joint `{name}` has a NaN, infinite or huge origin"),
                help: format!("write finite numbers in `<origin xyz=... rpy=...>`, within {MAX_OFFSET_M} m"),
            });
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
        let name = joints[index].name.clone();
        let master = joint_ids.get(m.joint.as_str()).copied();
        let problem = match master {
            None => Some(format!("joint `{name}` mimics `{}`, which the URDF does not define", m.joint)),
            Some(id) if id.0 as usize == index => Some(format!("joint `{name}` mimics itself")),
            Some(id) if robot.joints.iter().find(|j| j.name == m.joint).is_some_and(|j| j.mimic.is_some()) => Some(
                format!("joint `{name}` mimics `{}`, which mimics another joint in turn", joints[id.0 as usize].name),
            ),
            Some(id) if !joints[id.0 as usize].kind.is_movable() => {
                Some(format!("joint `{name}` mimics the fixed joint `{}`", m.joint))
            }
            _ if [m.multiplier, m.offset].iter().flatten().any(|v| v.is_nan() || v.abs() > MAX_MIMIC) => Some(format!(
                "joint `{name}` mimics `{}` with multiplier {:?} and offset {:?}: they must be finite and at most {MAX_MIMIC} in size",
                m.joint,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0)
            )),
            Some(_) => None,
        };
        match (problem, master) {
            (Some(message), _) => problems.push(Problem {
                kind: ProblemKind::Joint,
                element: ("joint", name),
                message,
                help: "a mimic joint follows one movable joint that is not a mimic joint itself".into(),
            }),
            (None, Some(id)) => {
                joints[index].mimic =
                    Some(Mimic { joint: id, multiplier: m.multiplier.unwrap_or(1.0), offset: m.offset.unwrap_or(0.0) });
            }
            (None, None) => {}
        }
    }
    Converted { name: robot.name.clone(), links, joints, problems }
}

fn limits(kind: JointKind, limit: &urdf_rs::JointLimit, name: &str, problems: &mut Vec<Problem>) -> Option<Limits> {
    let acceleration =
        if limit.acceleration.is_finite() && limit.acceleration > 0.0 { limit.acceleration } else { f64::INFINITY };
    let mut velocity = limit.velocity;
    let bad = |message: String, help: &str| Problem {
        kind: ProblemKind::Joint,
        element: ("joint", name.to_string()),
        message,
        help: help.into(),
    };
    if kind.is_movable() && (velocity.is_nan() || velocity < 0.0) {
        problems.push(bad(
            format!("joint `{name}` has velocity limit {velocity}"),
            "write a positive `velocity` in its `<limit>`",
        ));
        return None;
    }
    if kind.is_movable() && (velocity == 0.0 || velocity.is_infinite()) {
        problems.push(Problem {
            kind: ProblemKind::Assumed,
            element: ("joint", name.to_string()),
            message: format!("joint `{name}` has no velocity limit; {DEFAULT_VELOCITY} per second is assumed"),
            help: "write its `velocity` in `<limit>` so that motions are timed right".into(),
        });
        velocity = DEFAULT_VELOCITY;
    }
    let (lower, upper) = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            if limit.lower.is_nan() || limit.upper.is_nan() {
                problems
                    .push(bad(format!("joint `{name}` has a NaN limit"), "write finite `lower` and `upper` limits"));
                return None;
            }
            if limit.lower > limit.upper {
                problems.push(bad(
                    format!("joint `{name}` has its lower limit {} above its upper limit {}", limit.lower, limit.upper),
                    "swap `lower` and `upper`",
                ));
                return None;
            }
            if limit.lower == limit.upper {
                problems.push(bad(
                    format!("joint `{name}` cannot move: its lower and upper limits are both {}", limit.lower),
                    "give it a `<limit lower=... upper=...>` range, or make it a fixed joint",
                ));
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

fn geometry(g: &urdf_rs::Geometry, link: &str, paths: &MeshPaths, problems: &mut Vec<Problem>) -> Option<Shape> {
    let mut bad = |message: String| {
        problems.push(Problem {
            kind: ProblemKind::Mesh,
            element: ("link", link.to_string()),
            message,
            help: "collision geometry takes positive, finite sizes".into(),
        });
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
                return bad(format!("link `{link}` scales its collision mesh by {scale:?}"));
            }
            let resolved = match resolve_mesh(filename, paths) {
                Ok(p) => p,
                Err(why) => {
                    problems.push(Problem {
                        kind: ProblemKind::Mesh,
                        element: ("link", link.to_string()),
                        message: format!("the collision mesh `{filename}` of link `{link}` does not load: {why}"),
                        help: "`package://` paths are looked up above the URDF's folder and in each `--package-path`"
                            .into(),
                    });
                    return None;
                }
            };
            match crate::mesh::read_mesh(&resolved) {
                Ok(mut mesh) => {
                    for v in &mut mesh.vertices {
                        v.coords.component_mul_assign(&Vec3::from(scale));
                    }
                    Some(Shape::Mesh(mesh))
                }
                Err(why) => {
                    problems.push(Problem {
                        kind: ProblemKind::Mesh,
                        element: ("link", link.to_string()),
                        message: format!("the collision mesh `{filename}` of link `{link}` does not load: {why}"),
                        help: "collision meshes are STL or OBJ files in metres".into(),
                    });
                    None
                }
            }
        }
        other => bad(format!("link `{link}` has {} as collision geometry: sizes must be positive", describe(other))),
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
fn resolve_mesh(filename: &str, paths: &MeshPaths) -> Result<PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inside) =
            rest.split_once('/').ok_or_else(|| format!("`{filename}` names no file inside the package"))?;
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
        return candidates.into_iter().find(|c| c.is_file()).ok_or_else(|| {
            format!("package `{package}` was not found (give its parent folder with `--package-path`)")
        });
    }
    if let Some(path) = filename.strip_prefix("file://") {
        return Ok(PathBuf::from(path));
    }
    match paths.urdf_dir {
        Some(dir) => Ok(dir.join(filename)),
        None => Err("the built-in robot has no mesh files".into()),
    }
}
