//! World files: the initial scene for dry runs and the simulator (LANGUAGE.md "World files").

use super::read_shape;
use crate::diag::{Code, Diagnostic, Span};
use crate::geom::shape::Shape;
use crate::geom::units::Dimension;
use crate::geom::{Iso3, Rot3, Vec3};
use crate::yaml::{KeyPath, Node, Reader};
use std::path::Path;

/// The table: a box standing on the floor, its top surface at z = height.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub size_m: Vec3,
    pub center_xy_m: [f64; 2],
}

impl Table {
    pub fn top_z_m(&self) -> f64 {
        self.size_m.z
    }

    /// Whether a point of the floor plan lies over the table top.
    pub fn covers(&self, xy: [f64; 2]) -> bool {
        (xy[0] - self.center_xy_m[0]).abs() <= 0.5 * self.size_m.x
            && (xy[1] - self.center_xy_m[1]).abs() <= 0.5 * self.size_m.y
    }

    /// How far `xy` lies from the table top's outline (0 on or over it).
    pub fn gap_m(&self, xy: [f64; 2]) -> f64 {
        let dx = ((xy[0] - self.center_xy_m[0]).abs() - 0.5 * self.size_m.x).max(0.0);
        let dy = ((xy[1] - self.center_xy_m[1]).abs() - 0.5 * self.size_m.y).max(0.0);
        dx.hypot(dy)
    }
}

/// A planar pose on the floor or the table: position and rotation about the vertical.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarPose {
    pub xy_m: [f64; 2],
    pub yaw_rad: f64,
}

/// Where a declared part lies at the start, and where that is written.
#[derive(Clone, Debug, PartialEq)]
pub struct PartPlacement {
    pub name: String,
    pub name_span: Span,
    /// The plane it rests on, by name; checked against its part type by the program check.
    pub rest: String,
    pub rest_span: Span,
    pub pose: PlanarPose,
    pub at_span: Span,
}

/// The world pose of a body of `shape` resting on its face with outward normal
/// `rest_normal` (body frame) on the table top at `pose`: the face points straight down, the
/// body turned by the yaw about the vertical, its lowest point on the table top.
pub fn resting_pose(shape: &Shape, rest_normal: &crate::geom::Dir3, pose: &PlanarPose, table: &Table) -> Iso3 {
    let rotation = Rot3::from_axis_angle(&Vec3::z_axis(), pose.yaw_rad) * crate::geom::resting_rotation(rest_normal);
    // The lowest point: the minimum of world z over the body is its support along R^T z.
    let down_in_body = crate::geom::Dir3::new_normalize(rotation.inverse() * Vec3::z());
    let (lowest, _) = shape.support_interval(&down_in_body);
    let z = table.top_z_m() - lowest;
    Iso3::from_parts(Vec3::new(pose.xy_m[0], pose.xy_m[1], z).into(), rotation)
}

/// The true shape and place of an `object`, known to the simulator only.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectTruth {
    pub name: String,
    pub name_span: Span,
    pub shape: Shape,
    pub pose: PlanarPose,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub shape: Shape,
    pub world_from_obstacle: Iso3,
}

/// The walls of the room the robot works in (world file `room:`): a simple polygon on the
/// floor, counter-clockwise or clockwise, that encloses the robot's start and the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    /// The polygon's corners on the floor, metres; a wall runs from each to the next and from
    /// the last back to the first.
    pub corners: Vec<[f64; 2]>,
    /// How tall the walls are, metres (`height`, default 2.5).
    pub height_m: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct World {
    pub table: Table,
    /// The walls around the cell, if the world file gives a `room:`.
    pub room: Option<Room>,
    /// Initial base pose: the virtual joints x, y, theta.
    pub robot_start: PlanarPose,
    pub parts: Vec<PartPlacement>,
    pub objects: Vec<ObjectTruth>,
    pub obstacles: Vec<Obstacle>,
    /// Names of the part and object entries written but left out for a bad value (already
    /// reported), so that nobody also says they are missing.
    pub rejected: Vec<String>,
}

const WORLD_KEYS: &[&str] = &["table", "robot", "parts", "objects", "obstacles"];

/// The farthest the robot may start from the table's edge, in metres: the base drives to the
/// table through planned motions, and a start kilometres off (a unit slip) would take hours.
pub const MAX_START_FROM_TABLE_M: f64 = 20.0;

/// Reads a world from its parsed file; `dir` resolves mesh paths.
pub fn read_world(r: &mut Reader, root: &Node, dir: &Path) -> Option<World> {
    let file = KeyPath::File("world file");
    let top = r.mapping(root, &file, WORLD_KEYS, &["table"])?;
    let table = top.get("table").and_then(|n| {
        let path = file.key("table");
        let m = r.mapping(n, &path, &["size", "at"], &["size", "at"])?;
        let size = m.get("size").and_then(|n| positive3(r, n, &path.key("size")));
        let at = m.get("at").and_then(|n| r.numbers::<2>(n, &path.key("at"), Dimension::Length));
        Some(Table { size_m: size?, center_xy_m: at? })
    });
    let robot_start = match top.get("robot") {
        None => Some(PlanarPose { xy_m: [0.0, 0.0], yaw_rad: 0.0 }),
        Some(n) => {
            let path = file.key("robot");
            let start = r.mapping(n, &path, &["at", "yaw"], &["at"]).and_then(|m| planar(r, &m, &path));
            match (start, &table) {
                (Some(start), Some(table)) if table.gap_m(start.xy_m) > MAX_START_FROM_TABLE_M => {
                    let [x, y] = start.xy_m;
                    r.push(
                        Diagnostic::new(
                            Code::InvalidValue,
                            n.span,
                            format!("the robot starts at [{x}, {y}], {:.0} m from the table", table.gap_m(start.xy_m)),
                        )
                        .help(format!(
                            "start it within {MAX_START_FROM_TABLE_M} m of the table (positions are in metres)"
                        )),
                    );
                    None
                }
                (start, _) => start,
            }
        }
    };
    let mut parts = Vec::new();
    let mut rejected = Vec::new();
    let parts_path = file.key("parts");
    if let Some(m) = top.get("parts").and_then(|n| r.mapping(n, &parts_path, &[], &[])) {
        for (name, name_span, value) in m.entries() {
            let path = parts_path.key(name);
            let Some(e) = r.mapping(value, &path, &["rest", "at", "yaw"], &["rest", "at"]) else {
                rejected.push(name.to_string());
                continue;
            };
            let rest = e.get("rest").and_then(|n| Some((r.string(n, &path.key("rest"))?, n.span)));
            let pose = planar(r, &e, &path);
            let (Some((rest, rest_span)), Some(pose), Some(at)) = (rest, pose, e.get("at")) else {
                rejected.push(name.to_string());
                continue;
            };
            parts.push(PartPlacement { name: name.to_string(), name_span, rest, rest_span, pose, at_span: at.span });
        }
    }
    let mut objects = Vec::new();
    let objects_path = file.key("objects");
    if let Some(m) = top.get("objects").and_then(|n| r.mapping(n, &objects_path, &[], &[])) {
        for (name, name_span, value) in m.entries() {
            let path = objects_path.key(name);
            let Some(e) = r.mapping(value, &path, &["shape", "at", "yaw"], &["shape", "at"]) else {
                rejected.push(name.to_string());
                continue;
            };
            let shape = e.get("shape").and_then(|n| read_shape(r, n, &path.key("shape"), dir));
            let pose = planar(r, &e, &path);
            match (shape, pose) {
                (Some(shape), Some(pose)) => {
                    objects.push(ObjectTruth { name: name.to_string(), name_span, shape, pose })
                }
                _ => rejected.push(name.to_string()),
            }
        }
    }
    let mut obstacles = Vec::new();
    let obstacles_path = file.key("obstacles");
    if let Some(items) = top.get("obstacles").and_then(|n| r.list(n, &obstacles_path, "obstacles")) {
        for (i, item) in items.iter().enumerate() {
            let path = obstacles_path.index(i);
            let Some(e) = r.mapping(item, &path, &["shape", "at", "yaw"], &["shape", "at"]) else {
                continue;
            };
            let shape = e.get("shape").and_then(|n| read_shape(r, n, &path.key("shape"), dir));
            let at = e.get("at").and_then(|n| r.numbers::<3>(n, &path.key("at"), Dimension::Length));
            let yaw = yaw(r, &e, &path);
            if let (Some(shape), Some([x, y, z]), Some(yaw)) = (shape, at, yaw) {
                let world_from_obstacle =
                    Iso3::from_parts(Vec3::new(x, y, z).into(), Rot3::from_axis_angle(&Vec3::z_axis(), yaw));
                obstacles.push(Obstacle { shape, world_from_obstacle });
            }
        }
    }
    Some(World { table: table?, room: None, robot_start: robot_start?, parts, objects, obstacles, rejected })
}

fn positive3(r: &mut Reader, node: &Node, path: &KeyPath) -> Option<Vec3> {
    let [x, y, z] = r.numbers::<3>(node, path, Dimension::Length)?;
    let items = match &node.value {
        crate::yaml::Value::Seq(items) => items,
        _ => return None,
    };
    let mut ok = true;
    for (i, item) in items.iter().enumerate() {
        ok &= r.positive(item, &path.index(i), Dimension::Length).is_some();
    }
    ok.then(|| Vec3::new(x, y, z))
}

fn yaw(r: &mut Reader, m: &crate::yaml::Mapping, path: &KeyPath) -> Option<f64> {
    match m.get("yaw") {
        None => Some(0.0),
        Some(n) => r.number(n, &path.key("yaw"), Dimension::Angle),
    }
}

fn planar(r: &mut Reader, m: &crate::yaml::Mapping, path: &KeyPath) -> Option<PlanarPose> {
    let at = m.get("at").and_then(|n| r.numbers::<2>(n, &path.key("at"), Dimension::Length));
    let yaw = yaw(r, m, path);
    Some(PlanarPose { xy_m: at?, yaw_rad: yaw? })
}
