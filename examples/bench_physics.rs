//! Step speed of the rigid-body world (`backend::physics`, on rapier): microseconds per 2 ms
//! step of two scenes, each stepped for 2 simulated seconds (1000 steps).
//!
//! - **radio**: the table and the cabinet of `programs/radio.world.yaml` (static boxes) and a
//!   floor under z = 0, with every part of `programs/radio.asm` as a dynamic body where the
//!   simulator puts it (`parts::world::resting_pose`), its mass from its part file (0.1 kg for
//!   a part file that gives none).
//! - **pile**: the same table and floor, and 30 seeded boxes, spheres and cylinders of 3 to
//!   8 cm and 0.05 to 0.5 kg dropped from staggered heights onto the middle of the table.
//!
//! Every body has friction 0.5 and restitution 0.1. Each scene is built anew and stepped
//! `REPEATS` times; the figures are medians over the repeats of the time per step (building
//! is not timed). `--export DIR` also writes both scenes, the step's parameters and where
//! every dynamic body ends after 2 s to `DIR/physics.json` (the format of
//! `benches/physics/README.md`), so that `benches/physics/run.sh` steps the same bodies in
//! PyBullet and prints `physics: ours <us/step> | peer <us/step> | ratio <peer/ours>`.
//!
//! Run: `cargo run --release --example bench_physics [-- --export DIR]`; the last line is
//! `ours: <median us/step over both scenes>`.

mod peer;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};
use skillasm::assembly::{Assembly, PartId};
use skillasm::backend::physics::{
    BodyId, GRAVITY_M_S2, Material, Motion, PhysicsError, SOLVER_ITERATIONS, STEP_S, World,
};
use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Rot3, Vec3};
use skillasm::parts::Table;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const PROGRAM: &str = "programs/radio.asm";
/// 2 simulated seconds.
const STEPS: usize = 1000;
/// Times each scene is built and stepped; the figures are medians over these.
const REPEATS: usize = 11;
const PILE_OBJECTS: usize = 30;
const PILE_SEED: u64 = 30;
/// What a part file without a `mass:` weighs here.
const DEFAULT_MASS_KG: f64 = 0.1;
const MATERIAL: Material = Material { friction: 0.5, restitution: 0.1, take_lower: false };

/// A body of a scene, as it is added to the world and exported.
struct Body {
    name: String,
    pose: Iso3,
    shape: Shape,
    motion: Motion,
}

struct Scene {
    name: &'static str,
    bodies: Vec<Body>,
}

/// What stepping a scene once gave: the wall time of its steps and where each dynamic body
/// (by index into the scene's bodies) stands at the end.
struct Stepped {
    seconds: f64,
    final_positions: Vec<(usize, Vec3)>,
}

fn main() -> ExitCode {
    let export = match peer::export_dir("bench_physics") {
        Ok(dir) => dir,
        Err(usage) => {
            eprintln!("{usage}");
            return ExitCode::from(1);
        }
    };
    let checked = skillasm::pipeline::check_file(Path::new(PROGRAM));
    let Some(asm) = checked.checked().filter(|_| !checked.has_errors()) else {
        eprint!("{}", skillasm::diag::render_text(&checked.diagnostics, &checked.sources));
        return ExitCode::from(1);
    };
    let radio = match radio_scene(asm) {
        Ok(scene) => scene,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let Some(table) = asm.world.as_ref().map(|w| w.table.clone()) else {
        eprintln!("error: {PROGRAM} names no world");
        return ExitCode::from(1);
    };
    let scenes = [radio, pile_scene(&table)];

    // seconds[scene][repeat]
    let mut seconds = vec![Vec::with_capacity(REPEATS); scenes.len()];
    let mut finals = Vec::new();
    for repeat in 0..REPEATS {
        for (k, scene) in scenes.iter().enumerate() {
            match step_scene(scene) {
                Ok(stepped) => {
                    seconds[k].push(stepped.seconds);
                    if repeat == 0 {
                        finals.push(stepped.final_positions);
                    }
                }
                Err(e) => {
                    eprintln!("error: the {} scene: {e}", scene.name);
                    return ExitCode::from(1);
                }
            }
        }
    }
    let us_per_step = |s: f64| s * 1e6 / STEPS as f64;
    for (k, scene) in scenes.iter().enumerate() {
        let dynamic = scene.bodies.iter().filter(|b| matches!(b.motion, Motion::Dynamic { .. })).count();
        let moved: Vec<f64> =
            finals[k].iter().map(|(i, p)| (p - scene.bodies[*i].pose.translation.vector).norm()).collect();
        let fell = finals[k].iter().filter(|(_, p)| p.z < table.top_z_m()).count();
        let per_step: Vec<f64> = seconds[k].iter().map(|&s| us_per_step(s)).collect();
        println!(
            "{}: {} bodies ({dynamic} dynamic), {STEPS} steps of {} ms: median {:.1} us/step, min {:.1}, max {:.1} \
             over {REPEATS} runs; after 2 s the dynamic bodies stand {:.1} mm (median) from where they started, \
             {fell} below the table top",
            scene.name,
            scene.bodies.len(),
            STEP_S * 1e3,
            median(&per_step),
            per_step.iter().copied().fold(f64::INFINITY, f64::min),
            per_step.iter().copied().fold(0.0, f64::max),
            median(&moved) * 1e3,
        );
    }
    // Both scenes together: the mean time per step over the 2 x 1000 steps of one repeat.
    let both: Vec<f64> =
        (0..REPEATS).map(|r| seconds.iter().map(|s| s[r]).sum::<f64>() * 1e6 / (STEPS * scenes.len()) as f64).collect();
    let both_median = median(&both);
    println!(
        "both scenes: median {both_median:.1} us/step, min {:.1} over {REPEATS} runs",
        both.iter().copied().fold(f64::INFINITY, f64::min)
    );
    if let Some(dir) = export {
        if let Err(e) = write_scenes(&dir, &scenes, &finals) {
            eprintln!("error: cannot export the scenes to {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        println!("scenes written to {}", dir.join("physics.json").display());
    }
    println!("ours: {both_median:.2}");
    ExitCode::SUCCESS
}

fn median(xs: &[f64]) -> f64 {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN)
}

fn floor() -> Body {
    Body {
        name: "floor".to_string(),
        pose: Iso3::translation(0.0, 0.0, -0.05),
        shape: Shape::Box { half_extents_m: Vec3::new(5.0, 5.0, 0.05) },
        motion: Motion::Static,
    }
}

fn table_body(table: &Table) -> Body {
    Body {
        name: "table".to_string(),
        pose: Iso3::translation(table.center_xy_m[0], table.center_xy_m[1], 0.5 * table.size_m.z),
        shape: Shape::Box { half_extents_m: table.size_m * 0.5 },
        motion: Motion::Static,
    }
}

/// The radio's world as the simulator lays it out: floor, table, obstacles, and every part
/// at its resting pose.
fn radio_scene(asm: &Assembly) -> Result<Scene, String> {
    let world = asm.world.as_ref().ok_or_else(|| format!("{PROGRAM} names no world"))?;
    let mut bodies = vec![floor(), table_body(&world.table)];
    for (i, obstacle) in world.obstacles.iter().enumerate() {
        bodies.push(Body {
            name: format!("obstacle {}", i + 1),
            pose: obstacle.world_from_obstacle,
            shape: obstacle.shape.clone(),
            motion: Motion::Static,
        });
    }
    for (i, part) in asm.parts.iter().enumerate() {
        let ty = asm.part_type(PartId(i as u32)).ok_or_else(|| format!("part {} has no type", part.name))?;
        let placement = world
            .parts
            .iter()
            .find(|w| w.name == part.name)
            .ok_or_else(|| format!("part {} is not in the world file", part.name))?;
        let plane = ty.plane_id(&placement.rest).ok_or_else(|| format!("part {} rests on no plane", part.name))?;
        let pose =
            skillasm::parts::world::resting_pose(&ty.shape, &ty.plane(plane).normal, &placement.pose, &world.table);
        let mass_kg = ty.mass_kg.unwrap_or(DEFAULT_MASS_KG);
        bodies.push(Body {
            name: part.name.clone(),
            pose,
            shape: ty.shape.clone(),
            motion: Motion::Dynamic { mass_kg },
        });
    }
    Ok(Scene { name: "radio", bodies })
}

/// 30 seeded objects in layers of a 3 x 3 grid 15 cm apart over the middle of the table (far
/// enough that no two touch whatever their turn), each layer 15 cm above the one below and
/// every object 1 cm higher than the one before, so they land one after another.
fn pile_scene(table: &Table) -> Scene {
    let mut rng = StdRng::seed_from_u64(PILE_SEED);
    let mut bodies = vec![floor(), table_body(table)];
    for k in 0..PILE_OBJECTS {
        let size_m = |rng: &mut StdRng| 0.5 * rng.random_range(0.03..=0.08);
        let shape = match rng.random_range(0..3) {
            0 => Shape::Box { half_extents_m: Vec3::new(size_m(&mut rng), size_m(&mut rng), size_m(&mut rng)) },
            1 => Shape::Sphere { radius_m: size_m(&mut rng) },
            _ => Shape::Cylinder { radius_m: size_m(&mut rng), half_height_m: size_m(&mut rng) },
        };
        let mass_kg = rng.random_range(0.05..=0.5);
        let turn = Rot3::from_euler_angles(
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        );
        let (cell, layer) = (k % 9, k / 9);
        let x = table.center_xy_m[0] + 0.15 * ((cell % 3) as f64 - 1.0);
        let y = table.center_xy_m[1] + 0.15 * ((cell / 3) as f64 - 1.0);
        let z = table.top_z_m() + 0.10 + 0.15 * layer as f64 + 0.01 * k as f64;
        bodies.push(Body {
            name: format!("object {}", k + 1),
            pose: Iso3::from_parts(Vec3::new(x, y, z).into(), turn),
            shape,
            motion: Motion::Dynamic { mass_kg },
        });
    }
    Scene { name: "pile", bodies }
}

/// Builds the scene's world (not timed), steps it `STEPS` times (timed) and reads where its
/// dynamic bodies end.
fn step_scene(scene: &Scene) -> Result<Stepped, PhysicsError> {
    let mut world = World::new();
    let mut dynamic: Vec<(usize, BodyId)> = Vec::new();
    for (i, body) in scene.bodies.iter().enumerate() {
        let id = world.add(&body.pose, &body.shape, body.motion, MATERIAL)?;
        if matches!(body.motion, Motion::Dynamic { .. }) {
            dynamic.push((i, id));
        }
    }
    let began = Instant::now();
    for _ in 0..STEPS {
        world.step()?;
    }
    let seconds = began.elapsed().as_secs_f64();
    let final_positions = dynamic.iter().map(|&(i, id)| (i, world.pose(id).translation.vector)).collect();
    Ok(Stepped { seconds, final_positions })
}

fn xyz(v: &Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

fn pose_json(pose: &Iso3) -> Value {
    let q = pose.rotation.quaternion();
    json!({ "translation_m": xyz(&pose.translation.vector), "rotation_xyzw": [q.i, q.j, q.k, q.w] })
}

/// Our shape convention: boxes by half extents, cylinders and capsules by radius and half
/// height along z, spheres by radius, meshes by the points whose convex hull collides (their
/// vertices), compounds by their children placed in the body's frame.
fn shape_json(shape: &Shape) -> Value {
    match shape {
        Shape::Box { half_extents_m } => json!({ "kind": "box", "half_extents_m": xyz(half_extents_m) }),
        Shape::Cylinder { radius_m, half_height_m } => {
            json!({ "kind": "cylinder", "radius_m": radius_m, "half_height_m": half_height_m })
        }
        Shape::Sphere { radius_m } => json!({ "kind": "sphere", "radius_m": radius_m }),
        Shape::Capsule { radius_m, half_height_m } => {
            json!({ "kind": "capsule", "radius_m": radius_m, "half_height_m": half_height_m })
        }
        Shape::Mesh(mesh) => json!({
            "kind": "convex_hull",
            "vertices_m": mesh.vertices.iter().map(|v| xyz(&v.coords)).collect::<Vec<_>>(),
        }),
        Shape::Compound(_) => {
            // The children, nested compounds flattened, each placed in the body's frame.
            let children: Vec<Value> = shape
                .pieces()
                .into_iter()
                .map(|(pose, piece)| json!({ "pose": pose_json(&pose), "shape": shape_json(piece) }))
                .collect();
            json!({ "kind": "compound", "children": children })
        }
    }
}

/// The exchange format of benches/physics/README.md.
fn write_scenes(dir: &Path, scenes: &[Scene], finals: &[Vec<(usize, Vec3)>]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let scenes: Vec<Value> = scenes
        .iter()
        .zip(finals)
        .map(|(scene, finals)| {
            let bodies: Vec<Value> = scene
                .bodies
                .iter()
                .enumerate()
                .map(|(i, body)| {
                    let mut entry = json!({
                        "name": body.name,
                        "shape": shape_json(&body.shape),
                        "pose": pose_json(&body.pose),
                        "friction": MATERIAL.friction,
                        "restitution": MATERIAL.restitution,
                    });
                    match body.motion {
                        Motion::Dynamic { mass_kg } => {
                            entry["motion"] = json!("dynamic");
                            entry["mass_kg"] = json!(mass_kg);
                            if let Some((_, p)) = finals.iter().find(|(k, _)| *k == i) {
                                entry["final_position_m"] = xyz(p);
                            }
                        }
                        Motion::Static => entry["motion"] = json!("static"),
                        Motion::Kinematic => entry["motion"] = json!("kinematic"),
                    }
                    entry
                })
                .collect();
            json!({ "name": scene.name, "bodies": bodies })
        })
        .collect();
    let doc = json!({
        "timestep_s": STEP_S,
        "steps": STEPS,
        "repeats": REPEATS,
        "solver_iterations": SOLVER_ITERATIONS,
        "gravity_m_s2": [0.0, 0.0, -GRAVITY_M_S2],
        "friction_combine": "mean",
        "restitution_combine": "mean",
        "scenes": scenes,
    });
    let mut file = std::fs::File::create(dir.join("physics.json"))?;
    writeln!(file, "{doc}")
}
