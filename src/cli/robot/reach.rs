//! `skillasm robot reach`: the arm's capability map (thesis section 3.9.2). Every flag and
//! output path is checked before the map is computed, so a mistake costs no IK time; only the
//! files the user named are written.

use super::super::args::ReachArgs;
use super::super::outputs::{files_read, named, refuse_overwrite};
use super::super::{CliError, plural, print_diagnostics, progress};
use super::load_robot_or_fail;
use skillasm::diag::{self, SourceMap};
use skillasm::planning::Scene;
use skillasm::reach::{self, CapabilityMap, Grid, ReachOptions, Region};
use skillasm::robot::Robot;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::ExitCode;

pub fn reach(args: &ReachArgs) -> Result<ExitCode, CliError> {
    refuse_values(args)?;
    let (robot, mut sources) = load_robot_or_fail(&args.robot)?;
    let (scene, base) = match &args.world {
        None => (Scene::new(&robot), [0.0; 3]),
        Some(path) => world_scene(&robot, path, &mut sources)?,
    };
    // Never write over a file this run read (the robot, its URDF and meshes, the world).
    let outputs = named(&[("--csv", args.csv.as_deref()), ("--svg", args.svg.as_deref())]);
    refuse_overwrite(&outputs, &files_read(&sources))
        .map_err(|e| e.help("name other files for the map, in folders that exist"))?;
    let options = ReachOptions {
        voxel_m: args.voxel,
        poses_per_sphere: args.poses,
        region: Region::around_base(base),
        base,
        seed: args.seed,
        ik_attempts: args.attempts,
        ..ReachOptions::default()
    };
    let grid = Grid::new(&options.region, args.voxel).map_err(|e| fail(e, "choose a larger `--voxel`"))?;
    let layer = grid.layer_at(args.height).map_err(|e| fail(e, "choose a `--height` within the map"))?;
    // Open the outputs now, so that an unwritable path fails before the IK time is spent.
    let mut files = Vec::new();
    for &(flag, path) in &outputs {
        let file = File::create(path).map_err(|e| {
            fail(
                format!("cannot write `{}` ({flag}): {}", path.display(), diag::io_reason(&e)),
                "check that the folder exists and is writable",
            )
        })?;
        files.push((flag, path, BufWriter::new(file)));
    }
    let bar = progress(Some(grid.len() as u64), "{msg} [{bar:30}] {pos}/{len} voxels, {elapsed} elapsed, ~{eta} left");
    bar.set_message("capability map");
    let started = std::time::Instant::now();
    let map = reach::compute(&robot, &scene, &options, || bar.inc(1));
    let wall_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let map = map.map_err(|e| fail(e, "see `skillasm robot reach --help`"))?;
    print_map(&robot, &map, &grid, args, base, wall_s);
    for (flag, path, mut out) in files {
        let written = if flag == "--csv" { map.write_csv(&mut out) } else { map.write_svg(&mut out, layer) };
        written.and_then(|()| out.flush()).map_err(|e| {
            fail(format!("cannot write `{}`: {}", path.display(), diag::io_reason(&e)), "check the disk")
        })?;
        let (bottom, top) = grid.layer_span_m(layer);
        match flag {
            "--csv" => println!("  wrote {} (one line per voxel)", path.display()),
            _ => println!("  wrote {} (the layer z = {bottom:.2} to {top:.2} m)", path.display()),
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn fail(message: impl std::fmt::Display, help: &str) -> CliError {
    CliError::input(message.to_string()).help(help)
}

/// Refuses values of the flags that no map can be computed with.
fn refuse_values(args: &ReachArgs) -> Result<(), CliError> {
    let (voxel_m, poses, height_m) = (args.voxel, args.poses, args.height);
    if !(voxel_m.is_finite() && voxel_m > 0.0) {
        let message = format!("`--voxel` must be a positive length in metres, not {voxel_m}");
        return Err(CliError::flag("--voxel", message).help("the thesis uses 0.1"));
    }
    if poses == 0 || poses > reach::MAX_POSES {
        let message = format!("`--poses` must be 1 to {}, not {poses}", reach::MAX_POSES);
        return Err(CliError::flag("--poses", message).help("the thesis uses 200"));
    }
    if args.attempts == 0 {
        let help = format!("the default is {}", reach::DEFAULT_IK_ATTEMPTS);
        return Err(CliError::flag("--attempts", "`--attempts` must be at least 1").help(help));
    }
    if !height_m.is_finite() {
        let message = format!("`--height` must be a height in metres, not {height_m}");
        return Err(CliError::flag("--height", message).help("thesis fig. 3.31 shows 0.75"));
    }
    Ok(())
}

/// The world's table and obstacles as a scene, and the robot's start pose in it.
fn world_scene(robot: &Robot, path: &Path, sources: &mut SourceMap) -> Result<(Scene, [f64; 3]), CliError> {
    if let Err(e) = std::fs::metadata(path) {
        return Err(fail(
            format!("cannot read the world file `{}`: {}", path.display(), diag::io_reason(&e)),
            "the path is relative to the current folder",
        ));
    }
    // Problems inside the file point into it; a file that cannot be read after all is
    // reported at the flag.
    let named = format!("--world {}", path.display());
    let cli = sources.add(Path::new("<command line>"), named.clone());
    let mut diagnostics = Vec::new();
    let span = diag::Span::new(cli, "--world ".len(), named.len());
    let loaded = skillasm::parts::read_world_file(path, span, sources, &mut diagnostics);
    diag::sort(&mut diagnostics);
    let Some(world) = loaded.filter(|_| !diagnostics.iter().any(|d| d.is_error())) else {
        print_diagnostics(&diagnostics, sources);
        return Err(CliError::input("the world file does not load"));
    };
    let (scene, _) = skillasm::planning::world_scene(robot, &world, std::iter::empty())
        .map_err(|e| fail(format!("the world has no collision model: {e}"), "fix the shape in the world file"))?;
    let start = &world.robot_start;
    Ok((scene, [start.xy_m[0], start.xy_m[1], start.yaw_rad]))
}

fn print_map(robot: &Robot, map: &CapabilityMap, grid: &Grid, args: &ReachArgs, base: [f64; 3], wall_s: f64) {
    let (voxel_m, poses) = (args.voxel, args.poses);
    let [nx, ny, nz] = grid.counts();
    println!(
        "capability map of `{}` (thesis section 3.9.2): {nx} x {ny} x {nz} = {} voxels of {voxel_m} m, {poses} poses per sphere",
        robot.name,
        grid.len(),
    );
    println!(
        "  base frozen at x {:.2} m, y {:.2} m, theta {:.1} deg{}",
        base[0],
        base[1],
        base[2].to_degrees(),
        if args.world.is_some() { "; the world's table and obstacles collide" } else { "" }
    );
    println!(
        "  IK on {} of {} poses (up to {} attempts each); the others lie beyond the arm's reach \
         ({} voxels wholly) and count as unreachable without IK",
        map.poses_tried(),
        grid.len() * poses,
        args.attempts,
        grid.len() - map.voxels_tried()
    );
    match map.best().filter(|v| v.reachable > 0) {
        Some(v) => println!(
            "  max index {:.1} % at ({:.2}, {:.2}, {:.2}) m",
            100.0 * v.index(),
            v.centre_m.x,
            v.centre_m.y,
            v.centre_m.z
        ),
        None => println!("  no pose is reachable"),
    }
    println!("  {} above 50 %", plural(map.count_above(0.5), "voxel"));
    println!("  wall time {wall_s:.1} s on {}", plural(rayon::current_num_threads(), "thread"));
}
