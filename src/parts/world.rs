//! World files: the initial scene for dry runs and the simulator (LANGUAGE.md "World files").

use super::{Physical, default_mass_kg, read_physical, read_shape};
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
    /// `mass`, if the world file gives one ([`ObjectTruth::mass_or_default`] otherwise).
    pub mass_kg: Option<f64>,
    /// The Coulomb friction coefficient (`friction`, at least 0; default
    /// [`super::DEFAULT_FRICTION`]).
    pub friction: f64,
    /// The coefficient of restitution (`restitution`, 0 to 1; default
    /// [`super::DEFAULT_RESTITUTION`]).
    pub restitution: f64,
}

impl ObjectTruth {
    /// The mass the world file gives, else the shape's volume times
    /// [`super::DEFAULT_DENSITY_KG_M3`], kg.
    pub fn mass_or_default(&self) -> f64 {
        self.mass_kg.unwrap_or_else(|| default_mass_kg(&self.shape))
    }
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

impl Room {
    /// The walls as segments on the floor, from each corner to the next and from the last
    /// back to the first.
    pub fn walls(&self) -> Vec<([f64; 2], [f64; 2])> {
        let n = self.corners.len();
        (0..n).map(|i| (self.corners[i], self.corners[(i + 1) % n])).collect()
    }

    /// Whether a point of the floor plan lies inside the room; a point on a wall counts as
    /// inside (a table may stand against a wall).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let walls = self.walls();
        if walls.iter().any(|&(a, b)| on_segment(p, a, b)) {
            return true;
        }
        // Crossing number: a ray from p towards +x crosses the boundary an odd number of
        // times when p is inside. Each wall counts when it straddles the ray's line, lower
        // end included and upper end excluded, so that a corner on the ray counts once.
        let mut inside = false;
        for (a, b) in walls {
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

/// How close, in metres, a point must come to a wall to count as on it.
const ON_WALL_M: f64 = 1e-9;

/// (b - a) x (c - a): positive when c lies left of the line from a to b.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether p lies on the segment from a to b, within [`ON_WALL_M`].
fn on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
    let length2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if length2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1]) <= ON_WALL_M
}

/// Whether two segments cross, each passing strictly through the other's line.
fn cross_properly(p: ([f64; 2], [f64; 2]), q: ([f64; 2], [f64; 2])) -> bool {
    let sides = |a: f64, b: f64| (a > 0.0 && b < 0.0) || (a < 0.0 && b > 0.0);
    sides(orient(q.0, q.1, p.0), orient(q.0, q.1, p.1)) && sides(orient(p.0, p.1, q.0), orient(p.0, p.1, q.1))
}

/// Whether two segments share a point: they cross, or an end of one lies on the other.
fn touch(p: ([f64; 2], [f64; 2]), q: ([f64; 2], [f64; 2])) -> bool {
    cross_properly(p, q)
        || on_segment(p.0, q.0, q.1)
        || on_segment(p.1, q.0, q.1)
        || on_segment(q.0, p.0, p.1)
        || on_segment(q.1, p.0, p.1)
}

/// The first two walls (by index) that meet anywhere but at the corner they share, if the
/// walls do not make a simple polygon. Neighbouring walls meet only at their corner unless
/// the boundary doubles back on itself.
fn walls_meeting(walls: &[([f64; 2], [f64; 2])]) -> Option<(usize, usize)> {
    let n = walls.len();
    for i in 0..n {
        for j in i + 1..n {
            let (p, q) = (walls[i], walls[j]);
            let meet = if j == i + 1 {
                on_segment(p.0, q.0, q.1) || on_segment(q.1, p.0, p.1)
            } else if i == 0 && j == n - 1 {
                on_segment(q.0, p.0, p.1) || on_segment(p.1, q.0, q.1)
            } else {
                touch(p, q)
            };
            if meet {
                return Some((i, j));
            }
        }
    }
    None
}

/// The table's footprint corners that lie outside the room, and whether a wall cuts into the
/// footprint (through its edges, or with a corner inside it); a table against a wall is
/// enclosed.
fn table_outside(room: &Room, table: &Table) -> (Vec<[f64; 2]>, bool) {
    let ([cx, cy], hx, hy) = (table.center_xy_m, 0.5 * table.size_m.x, 0.5 * table.size_m.y);
    let corners = [[cx - hx, cy - hy], [cx + hx, cy - hy], [cx + hx, cy + hy], [cx - hx, cy + hy]];
    let outside = corners.iter().copied().filter(|&c| !room.contains(c)).collect();
    let edges: Vec<_> = (0..4).map(|i| (corners[i], corners[(i + 1) % 4])).collect();
    let cuts = room.walls().iter().any(|&w| edges.iter().any(|&e| cross_properly(w, e)))
        || room.corners.iter().any(|c| (c[0] - cx).abs() < hx && (c[1] - cy).abs() < hy);
    (outside, cuts)
}

const WORLD_KEYS: &[&str] = &["table", "robot", "room", "parts", "objects", "obstacles"];

const OBJECT_KEYS: &[&str] = &["shape", "at", "yaw", "mass", "friction", "restitution"];

/// How tall a room's walls are when the world file does not say (`room.height`), metres.
pub const DEFAULT_ROOM_HEIGHT_M: f64 = 2.5;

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
    // Where the robot's start is written, for the room's messages.
    let mut start_span = None;
    let robot_start = match top.get("robot") {
        None => Some(PlanarPose { xy_m: [0.0, 0.0], yaw_rad: 0.0 }),
        Some(n) => {
            let path = file.key("robot");
            let start = r.mapping(n, &path, &["at", "yaw"], &["at"]).and_then(|m| {
                start_span = m.get("at").map(|at| at.span);
                planar(r, &m, &path)
            });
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
            let Some(e) = r.mapping(value, &path, OBJECT_KEYS, &["shape", "at"]) else {
                rejected.push(name.to_string());
                continue;
            };
            let shape = e.get("shape").and_then(|n| read_shape(r, n, &path.key("shape"), dir));
            let pose = planar(r, &e, &path);
            match (shape, pose, read_physical(r, &e, &path)) {
                (Some(shape), Some(pose), Some(physical))
                    if e.get("shape").is_none_or(|node| super::has_mass(r, node, &shape, &physical)) =>
                {
                    let Physical { mass_kg, friction, restitution } = physical;
                    objects.push(ObjectTruth {
                        name: name.to_string(),
                        name_span,
                        shape,
                        pose,
                        mass_kg,
                        friction,
                        restitution,
                    })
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
    let room = top.get("room").and_then(|n| {
        let (room, corners, height_ok) = read_room(r, n, &file.key("room"))?;
        let walls_ok = room_is_simple(r, &room, corners);
        let start = robot_start.map(|s| (s.xy_m, start_span));
        let table = table.as_ref().map(|t| (t, top.get("table").map_or(n.span, |t| t.span)));
        let encloses = walls_ok && room_encloses(r, &room, corners, start, table);
        (height_ok && encloses).then_some(room)
    });
    Some(World { table: table?, room, robot_start: robot_start?, parts, objects, obstacles, rejected })
}

/// Where a room's corners are written, for messages: the `corners` list and each corner.
#[derive(Clone, Copy)]
struct CornerPlaces<'n> {
    list: &'n Node,
    items: &'n [Node],
}

impl CornerPlaces<'_> {
    fn corner(&self, i: usize) -> Span {
        self.items.get(i).map_or(self.list.span, |item| item.span)
    }
}

/// A `room:` entry read as written (at least three corners, no NaN), where its corners are
/// written, and whether its height read (the walls are checked all the same).
fn read_room<'n>(r: &mut Reader, node: &'n Node, path: &KeyPath) -> Option<(Room, CornerPlaces<'n>, bool)> {
    let m = r.mapping(node, path, &["corners", "height"], &["corners"])?;
    let height = match m.get("height") {
        Some(n) => r.positive(n, &path.key("height"), Dimension::Length),
        None => Some(DEFAULT_ROOM_HEIGHT_M),
    };
    let corners_node = m.get("corners")?;
    let corners_path = path.key("corners");
    let items = r.list(corners_node, &corners_path, "corners [x, y]")?;
    let corners: Vec<Option<[f64; 2]>> = items
        .iter()
        .enumerate()
        .map(|(i, item)| r.numbers::<2>(item, &corners_path.index(i), Dimension::Length))
        .collect();
    if items.len() < 3 {
        r.push(
            Diagnostic::new(
                Code::Schema,
                corners_node.span,
                format!("`{corners_path}` has {} corners; a room needs at least 3", items.len()),
            )
            .help("list the room's corners in order around it, like `[[-1.5, -2], [3.5, -2], [3.5, 2], [-1.5, 2]]`"),
        );
        return None;
    }
    let corners: Vec<[f64; 2]> = corners.into_iter().collect::<Option<_>>()?;
    let room = Room { corners, height_m: height.unwrap_or(DEFAULT_ROOM_HEIGHT_M) };
    Some((room, CornerPlaces { list: corners_node, items }, height.is_some()))
}

/// A point of the floor plan for a message: millimetres at most, no trailing zeros.
fn xy_text([x, y]: [f64; 2]) -> String {
    let short = |v: f64| {
        let text = format!("{v:.3}");
        let text = text.trim_end_matches('0').trim_end_matches('.');
        if text == "-0" { "0".to_string() } else { text.to_string() }
    };
    format!("[{}, {}]", short(x), short(y))
}

/// Whether the room's walls make a simple polygon: no wall of zero length (a corner written
/// twice in a row) and no two walls that cross or overlap. Problems are reported.
fn room_is_simple(r: &mut Reader, room: &Room, places: CornerPlaces) -> bool {
    let n = room.corners.len();
    let mut ok = true;
    for i in 0..n {
        let next = (i + 1) % n;
        let (a, b) = (room.corners[i], room.corners[next]);
        if (a[0] - b[0]).hypot(a[1] - b[1]) <= ON_WALL_M {
            let (message, help) = if next == 0 {
                (
                    format!("the room's last corner repeats its first, {}", xy_text(b)),
                    "leave the last corner out: the wall from the last corner back to the first is implied",
                )
            } else {
                (
                    format!("the room's corner {next} repeats corner {i}, {}", xy_text(b)),
                    "leave one of them out: two corners at one place make a wall of zero length",
                )
            };
            let (here, before) = if next == 0 { (i, next) } else { (next, i) };
            r.push(
                Diagnostic::new(Code::Degenerate, places.corner(here), message)
                    .label(places.corner(before), "the same corner")
                    .help(help),
            );
            ok = false;
        }
    }
    if !ok {
        return false;
    }
    let Some((i, j)) = walls_meeting(&room.walls()) else {
        return true;
    };
    let wall = |k: usize| format!("from corner {k} to corner {}", (k + 1) % n);
    r.push(
        Diagnostic::new(
            Code::InvalidValue,
            places.corner(i),
            format!("the room's walls cross: the wall {} meets the wall {}", wall(i), wall(j)),
        )
        .label(places.corner(j), format!("the wall {} starts here", wall(j)))
        .help("list the corners in order around the room, each wall meeting only its neighbours at their corners"),
    );
    false
}

/// Whether the room encloses the robot's start and the table's footprint (where those read),
/// each given with the place it is written at. Problems are reported.
fn room_encloses(
    r: &mut Reader,
    room: &Room,
    places: CornerPlaces,
    start: Option<([f64; 2], Option<Span>)>,
    table: Option<(&Table, Span)>,
) -> bool {
    let mut ok = true;
    if let Some((xy, written)) = start
        && !room.contains(xy)
    {
        let message = format!("the room does not enclose the robot's start {}", xy_text(xy));
        let d = Diagnostic::new(Code::InvalidValue, places.list.span, message)
            .help("move the walls so that the robot starts inside the room");
        r.push(match written {
            Some(span) => d.label(span, "the robot starts here"),
            None => d.note("the robot starts at the origin when the world file gives no `robot:`"),
        });
        ok = false;
    }
    if let Some((t, written)) = table {
        let (outside, cuts) = table_outside(room, t);
        if !outside.is_empty() || cuts {
            let corners: Vec<String> = outside.iter().map(|&c| xy_text(c)).collect();
            let message = if corners.is_empty() {
                "a wall of the room cuts into the table".to_string()
            } else {
                let (noun, verb) = if corners.len() == 1 { ("corner", "lies") } else { ("corners", "lie") };
                format!("the table's {noun} {} {verb} outside the room", corners.join(", "))
            };
            r.push(
                Diagnostic::new(Code::InvalidValue, places.list.span, message)
                    .label(written, "the table")
                    .help("move the walls so that the table's footprint lies inside the room (it may touch a wall)"),
            );
            ok = false;
        }
    }
    ok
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

/// How thick a room's walls are as solids (they stand outside the room's polygon).
const WALL_THICKNESS_M: f64 = 0.1;

impl Room {
    /// The walls as solids: a box per side of the polygon, its inner face on the side, as tall as
    /// the room, long enough to close the corners.
    pub fn wall_solids(&self) -> Vec<(Iso3, Shape)> {
        let walls = self.walls();
        // The polygon's orientation says which side of each edge is outside.
        let twice_area: f64 = walls.iter().map(|(a, b)| a[0] * b[1] - b[0] * a[1]).sum();
        let outward = if twice_area >= 0.0 { 1.0 } else { -1.0 };
        walls
            .into_iter()
            .filter_map(|(a, b)| {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let length = dx.hypot(dy);
                if length < 1e-9 {
                    return None;
                }
                // Outward normal (right of the edge for a counter-clockwise polygon).
                let (nx, ny) = (outward * dy / length, -outward * dx / length);
                let h = 0.5 * WALL_THICKNESS_M;
                // Long enough to close the corners.
                let half = Vec3::new(0.5 * length + WALL_THICKNESS_M, h, 0.5 * self.height_m);
                let centre = Vec3::new(0.5 * (a[0] + b[0]) + nx * h, 0.5 * (a[1] + b[1]) + ny * h, 0.5 * self.height_m);
                let pose = Iso3::from_parts(centre.into(), Rot3::from_axis_angle(&Vec3::z_axis(), dy.atan2(dx)));
                Some((pose, Shape::Box { half_extents_m: half }))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room(corners: &[[f64; 2]]) -> Room {
        Room { corners: corners.to_vec(), height_m: DEFAULT_ROOM_HEIGHT_M }
    }

    /// An L: the square [0, 2] x [0, 2] without its top right quarter.
    fn ell() -> Room {
        room(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    }

    #[test]
    fn walls_close_the_loop() {
        let walls = ell().walls();
        assert_eq!(walls.len(), 6);
        assert_eq!(walls[5], ([0.0, 2.0], [0.0, 0.0]));
        assert!(walls.windows(2).all(|w| w[0].1 == w[1].0));
    }

    #[test]
    fn contains_follows_a_concave_outline_either_way_round() {
        let mut reversed = ell();
        reversed.corners.reverse();
        for r in [ell(), reversed] {
            for inside in [[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.0, 0.5], [0.999, 1.999]] {
                assert!(r.contains(inside), "{inside:?}");
            }
            for outside in [[1.5, 1.5], [-0.1, 1.0], [2.5, 0.5], [1.0, 2.5], [3.0, 1.0]] {
                assert!(!r.contains(outside), "{outside:?}");
            }
            // On a wall or at a corner counts as inside; a ray through a corner counts it once.
            for on in [[2.0, 0.5], [1.0, 1.5], [1.0, 1.0], [0.0, 0.0], [1.5, 1.0]] {
                assert!(r.contains(on), "{on:?}");
            }
            assert!(!r.contains([-1.0, 1.0]), "a ray through the corner (1, 1) and along a wall");
        }
    }

    #[test]
    fn crossing_and_doubling_back_walls_are_found() {
        assert_eq!(walls_meeting(&ell().walls()), None);
        let bow_tie = room(&[[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]);
        assert_eq!(walls_meeting(&bow_tie.walls()), Some((0, 2)));
        // Back along the wall it came by: neighbouring walls that overlap.
        let back = room(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        assert_eq!(walls_meeting(&back.walls()), Some((0, 1)));
        let flat = room(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
        assert!(walls_meeting(&flat.walls()).is_some());
        // A corner touching a wall that is not its neighbour.
        let pinched = room(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.0], [0.0, 2.0]]);
        assert!(walls_meeting(&pinched.walls()).is_some());
        // Straight on through a corner is fine.
        let straight = room(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
        assert_eq!(walls_meeting(&straight.walls()), None);
    }

    #[test]
    fn a_table_against_a_wall_is_enclosed_and_one_cut_by_a_wall_is_not() {
        let table = |x: f64, y: f64| Table { size_m: Vec3::new(1.0, 1.0, 0.75), center_xy_m: [x, y] };
        let square = room(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(table_outside(&square, &table(2.0, 2.0)), (vec![], false));
        assert_eq!(table_outside(&square, &table(0.5, 2.0)), (vec![], false), "against the wall");
        assert_eq!(table_outside(&square, &table(4.0, 2.0)).0, vec![[4.5, 1.5], [4.5, 2.5]]);
        // A notch in the wall poking into the table: every corner inside, a wall through it.
        let notched = room(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.2], [2.2, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(table_outside(&notched, &table(2.0, 2.0)), (vec![], true));
        // Walls into the footprint through two of its corners: no wall crosses an edge, but a
        // corner of the room lies inside it.
        let wedge = room(&[[0.0, 0.0], [1.5, 2.0], [2.0, 2.5], [2.5, 2.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(table_outside(&wedge, &table(2.0, 2.5)), (vec![], true));
    }
}
