//! `skillasm grasp-unknown`: an object nobody described, seen by the built-in robot's depth
//! cameras, fused, grasped, predicted by the oracle on its true shape and judged on physics
//! (thesis chapter 4).

use super::CliError;
use super::args::{Approach, GraspUnknownArgs};
use super::outputs::{refuse_missing_folders, same_file};
use skillasm::backend::physics::PhysicsError;
use skillasm::backend::trial::{Outcome, Setup, Tried, try_pinch};
use skillasm::diag;
use skillasm::geom::Iso3;
use skillasm::geom::shape::{Mesh, Shape};
use skillasm::perception::{DepthCamera, objects};
use skillasm::synthesis::unknown::{UnknownError, UnknownOptions, UnknownReport, grasp_json};
use std::process::ExitCode;

pub fn grasp_unknown(args: &GraspUnknownArgs) -> Result<ExitCode, CliError> {
    let GraspUnknownArgs { object, size, views, noise, sensors, seed, approach, json, report } = args;
    if let Some(out) = report {
        if same_file(out, object) {
            return Err(CliError::input(format!("`--report {}` would write over the object's mesh", out.display())));
        }
        refuse_missing_folders(&[("--report", out)])?;
    }
    if !(size.is_finite() && *size > 0.0) {
        let message = format!("`--size {size}` must be a positive number of metres");
        return Err(CliError::flag("--size", message).help("the default is 0.12, a 12 cm object"));
    }
    if *views == 0 {
        return Err(CliError::flag("--views", "`--views` must be at least 1").help("the default is 8"));
    }
    if let Some(n) = noise
        && !(n.is_finite() && *n >= 0.0)
    {
        let message = format!("`--noise {n}` must be 0 or more metres");
        return Err(CliError::flag("--noise", message).help("leave it out for each camera's own noise"));
    }
    let name = object.display().to_string();
    let mesh = read_object(object, &name, *size)?;
    let cameras = cameras(sensors)?;
    let mut options =
        UnknownOptions { views: *views, noise_m: *noise, seed: *seed, ..UnknownOptions::with_sensors(cameras) };
    if *approach == Approach::Any {
        options.search.max_tilt_rad = std::f64::consts::FRAC_PI_2;
    }
    let (lying, lying_from_mesh) = let_go(&mesh, &name)?;
    let found = match skillasm::synthesis::unknown::grasp_unknown(&lying, &options) {
        Ok(mut found) => {
            // Of the mesh as scaled from the file, not of the mesh as it lies.
            found.world_from_object *= lying_from_mesh;
            found
        }
        Err(e @ UnknownError::Grid(_)) => {
            return Err(CliError::input(e.to_string())
                .help("`--size` sets the object's largest side in metres; try a smaller one"));
        }
        Err(e) => return Err(CliError::failed(e.to_string())),
    };
    if let Some(out) = report {
        let page = skillasm::synthesis::page::render(&found, &name);
        std::fs::write(out, page).map_err(|e| {
            CliError::input(format!("cannot write the report `{}`: {}", out.display(), diag::io_reason(&e)))
        })?;
    }
    let tried = try_on_physics(&found, &mesh, &options)?;
    if *json {
        let mut value = grasp_json(&found);
        value["physics"] = serde_json::json!({
            "outcome": tried.outcome.to_string(),
            "displaced_m": tried.displaced_m,
            "turned_rad": tried.turned_rad,
            "rose_m": tried.rose_m,
            "slid_in_hand_m": tried.slid_in_hand_m,
            "turned_in_hand_rad": tried.turned_in_hand_rad,
        });
        println!("{}", serde_json::to_string_pretty(&value).unwrap_or_default());
    } else {
        print_found(&found, &tried, args);
    }
    // The grasp came out but fails on the object on physics: the run failed.
    if let Outcome::Failure(why) = &tried.outcome {
        return Err(CliError::failed(format!("the synthesized grasp fails on physics: {why}")));
    }
    Ok(ExitCode::SUCCESS)
}

/// `mesh` let go on the table: as it lies once at rest, and the move from its frame to the
/// lying mesh's; a note when it fell over.
fn let_go(mesh: &Mesh, name: &str) -> Result<(Mesh, Iso3), CliError> {
    let (table_pose, table) = skillasm::synthesis::unknown::table();
    let on_table = Iso3::translation(0.0, 0.0, skillasm::synthesis::unknown::TABLE_TOP_M);
    let (lying, lying_from_mesh) =
        skillasm::backend::trial::at_rest(mesh, &on_table, (table_pose, &table)).map_err(|e| match e {
            PhysicsError::NoVolume | PhysicsError::BadMass(_) => {
                CliError::input(format!("`{name}` encloses no volume, so it has no mass to let go on the table"))
                    .help("the object must be a solid: a closed surface around some space")
            }
            other => CliError::failed(format!("`{name}` let go on the table: {other}")),
        })?;
    let fell = lying_from_mesh.rotation.angle().to_degrees();
    if fell > 2.0 {
        eprintln!("note: `{name}` does not stand as its file has it; let go on the table, it turned {fell:.0} degrees");
        eprintln!("      and is seen and grasped as it lies (the JSON is in the file's frame all the same)");
    }
    Ok((lying, lying_from_mesh))
}

/// The synthesized pinch closed, lifted 10 cm and held 2 s on the true object on physics
/// (`backend::trial`), with the built-in gripper's force and finger mass.
fn try_on_physics(found: &UnknownReport, mesh: &Mesh, options: &UnknownOptions) -> Result<Tried, CliError> {
    let robot = super::builtin_robot()?;
    let gripper = robot.gripper.as_ref().ok_or_else(|| CliError::failed("the built-in robot has no gripper"))?;
    let object = Shape::Mesh(mesh.clone());
    let (table_pose, table) = skillasm::synthesis::unknown::table();
    let best = &found.synthesis.best;
    let pad = (options.fingers.pad_m, options.fingers.thickness_m);
    let setup = Setup::unknown(
        (&object, found.world_from_object),
        (table_pose, &table),
        best.world_from_tool,
        best.width_m,
        pad,
        gripper,
    );
    try_pinch(&setup).map_err(|e| CliError::failed(format!("the physics trial failed: {e}")))
}

/// The object's mesh, welded and mended (`perception::repair`, said on standard error),
/// closed, outward and stood upright at `size` metres.
fn read_object(object: &std::path::Path, name: &str, size: f64) -> Result<Mesh, CliError> {
    let mesh = skillasm::mesh::read_mesh(object)
        .map_err(|e| CliError::input(format!("cannot read the object `{name}`: {e}")))?;
    let (mesh, repairs) = skillasm::perception::repair::repaired(&mesh);
    if !repairs.is_empty() {
        eprintln!("warning: the mesh of `{name}` was mended: {}", repairs.describe());
    }
    objects::check_closed(&mesh).map_err(|problem| {
        CliError::input(format!("the object `{name}` cannot be grasped as a solid: {problem}"))
            .help("the simulated cameras and the oracle need a closed, consistently oriented mesh")
    })?;
    objects::upright_scaled(&objects::outward(mesh), size)
        .map_err(|problem| CliError::input(format!("cannot scale the object `{name}`: {problem}")))
}

/// The built-in robot's cameras `--sensors` names, each once.
fn cameras(sensors: &str) -> Result<Vec<(String, DepthCamera)>, CliError> {
    let robot = super::builtin_robot()?;
    let mut cameras: Vec<(String, DepthCamera)> = Vec::new();
    for wanted in sensors.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if cameras.iter().any(|(name, _)| name == wanted) {
            let message = format!("`--sensors {sensors}` names `{wanted}` twice");
            return Err(CliError::flag("--sensors", message).help("name each camera once"));
        }
        let Some(camera) = robot.cameras.iter().find(|c| c.name == wanted) else {
            let known: Vec<&str> = robot.cameras.iter().map(|c| c.name.as_str()).collect();
            return Err(CliError::flag(
                "--sensors",
                format!("the robot has no camera `{wanted}`; it has {}", known.join(", ")),
            )
            .help("name cameras of the built-in robot, comma-separated"));
        };
        cameras.push((camera.name.clone(), DepthCamera::of(camera)));
    }
    if cameras.is_empty() {
        return Err(CliError::flag("--sensors", "`--sensors` names no camera").help("the default is head,hand"));
    }
    Ok(cameras)
}

fn print_found(found: &UnknownReport, tried: &Tried, args: &GraspUnknownArgs) {
    let (b, e) = (&found.synthesis.best, &found.evaluation);
    println!("`{}` scaled to {} m, seen in {} views ({})", args.object.display(), args.size, args.views, args.sensors);
    println!(
        "  p-SDF: {} of {} voxels observed at {} mm",
        found.model.observed(),
        found.model.dims.iter().product::<usize>(),
        found.model.voxel_m * 1e3
    );
    let h = found.object_box.half_extents * 2.0;
    println!("  object box (table removed): {:.3} x {:.3} x {:.3} m", h.x, h.y, h.z);
    let stages = &found.synthesis.stages;
    println!(
        "  grasp: P(S) = {:.3} after {} candidates (coarse {:.3}, fine {:.3}, annealing {:.3}, posture {:.3}), width {:.3} m",
        b.probability, found.synthesis.evaluated, stages[0], stages[1], stages[2], stages[3], b.width_m
    );
    println!(
        "  oracle on the true shape (a prediction): {} (slid {:.1} mm, turned {:.1} deg)",
        e.verdict,
        e.displacement_m * 1e3,
        e.rotation_rad.to_degrees()
    );
    println!(
        "  physics (closed, lifted 10 cm, held 2 s): {} (moved {:.1} mm and turned {:.1} deg closing; its centre rose \
         {:.0} mm; slid {:.1} mm and turned {:.1} deg between the pads)",
        tried.outcome,
        tried.displaced_m * 1e3,
        tried.turned_rad.to_degrees(),
        tried.rose_m * 1e3,
        tried.slid_in_hand_m * 1e3,
        tried.turned_in_hand_rad.to_degrees()
    );
    if let Some(out) = &args.report {
        println!("report: {}", out.display());
    }
}
