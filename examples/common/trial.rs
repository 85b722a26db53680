//! What `table_4_1` and `sensitivity` share: a test object turned and come to rest on the
//! table, and a found grasp closed, lifted and held on physics, as table 4.1 judges it.

use skillasm::backend::trial::{Outcome, Setup, at_rest, try_pinch};
use skillasm::geom::shape::{Mesh, Shape};
use skillasm::geom::{Iso3, Rot3, Vec3};
use skillasm::perception::objects;
use skillasm::synthesis::unknown::{TABLE_TOP_M, UnknownOptions, UnknownReport, table};

/// `--attempts N` from the command line, else `default`.
pub fn attempts(default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    let given = args.iter().position(|a| a == "--attempts").and_then(|i| args.get(i + 1));
    given.and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// `mesh` turned by `yaw` about the vertical, scaled to `size_m`, and as it lies once let go
/// on the table.
pub fn turned_at_rest(mesh: &Mesh, yaw: f64, size_m: f64) -> Mesh {
    let r = Rot3::from_axis_angle(&Vec3::z_axis(), yaw);
    let turned = Mesh { vertices: mesh.vertices.iter().map(|v| r * v).collect(), triangles: mesh.triangles.clone() };
    let scaled = objects::upright_scaled(&turned, size_m).expect("a test object scales");
    let (table_pose, table) = table();
    at_rest(&scaled, &Iso3::translation(0.0, 0.0, TABLE_TOP_M), (table_pose, &table)).expect("it comes to rest").0
}

/// The grasp `found` on `object` (the mesh it was found on) tried on physics.
pub fn on_physics(
    object: &Mesh,
    found: &UnknownReport,
    options: &UnknownOptions,
    gripper: &skillasm::robot::Gripper,
) -> Outcome {
    let object = Shape::Mesh(object.clone());
    let (table_pose, table) = table();
    let pad = (options.fingers.pad_m, options.fingers.thickness_m);
    let best = &found.synthesis.best;
    let setup = Setup::unknown(
        (&object, found.world_from_object),
        (table_pose, &table),
        best.world_from_tool,
        best.width_m,
        pad,
        gripper,
    );
    try_pinch(&setup).map_or_else(|e| Outcome::Failure(e.to_string()), |t| t.outcome)
}
