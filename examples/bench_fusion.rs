//! Fusion speed of the p-SDF (thesis section 4.5, eq. 4.12-4.17): milliseconds to fuse one
//! 640x480 depth frame into an object's grid at 2 mm voxels (a 0.2 m cube, 10^6 voxels).
//!
//! The object is a blobby union of spheres on a table top; 16 frames from a ring of views
//! around it, rendered by the simulated camera with 2 mm noise. Each frame is timed alone
//! (integration only, after one warm-up frame into a throw-away grid); the figure is the
//! median. `--export DIR` also writes the frames in the exchange format of
//! `benches/fusion/README.md`, so that `benches/fusion/run.sh` integrates the very same frames
//! into Open3D's UniformTSDFVolume over the same volume and voxel size and prints
//! `fusion: ours <ms/frame> | peer <ms/frame> | ratio <peer/ours>`.
//!
//! Run: `cargo run --release --example bench_fusion [-- --export DIR]`; the last line is
//! `ours: <median ms/frame>`.

mod peer;

use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Pt3, Vec3};
use skillasm::perception::{DepthCamera, DepthImage, DepthNoise, Psdf, looking_at};
use skillasm::planning::RayCaster;
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

const VOXEL_M: f64 = 0.002;
const TRUNCATION_M: f64 = 0.01;
const FRAMES: usize = 16;

fn main() -> ExitCode {
    let export = match peer::export_dir("bench_fusion") {
        Ok(dir) => dir,
        Err(usage) => {
            eprintln!("{usage}");
            return ExitCode::from(1);
        }
    };
    // A blobby object standing on a table: three spheres and a box, within a 0.2 m cube.
    let centre = Pt3::new(0.0, 0.0, 0.08);
    let object = Shape::Compound(vec![
        (Iso3::translation(0.0, 0.0, 0.05), Shape::Sphere { radius_m: 0.05 }),
        (Iso3::translation(0.04, 0.02, 0.09), Shape::Sphere { radius_m: 0.035 }),
        (Iso3::translation(-0.03, -0.03, 0.11), Shape::Sphere { radius_m: 0.03 }),
        (Iso3::translation(0.0, 0.0, 0.02), Shape::Box { half_extents_m: Vec3::new(0.06, 0.03, 0.02) }),
    ]);
    let table = Shape::Box { half_extents_m: Vec3::new(1.0, 1.0, 0.02) };
    let scene = RayCaster::new(&[(Iso3::identity(), &object), (Iso3::translation(0.0, 0.0, -0.02), &table)]);
    let camera = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.002 });
    let poses: Vec<Iso3> = (0..FRAMES)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / FRAMES as f64;
            let height = if k % 2 == 0 { 0.35 } else { 0.2 };
            looking_at(Pt3::new(0.45 * a.cos(), 0.45 * a.sin(), height), centre)
        })
        .collect();
    let images: Vec<DepthImage> = poses.iter().enumerate().map(|(k, p)| camera.render(p, &scene, k as u64)).collect();
    let (min, max) = (Pt3::new(-0.1, -0.1, -0.02), Pt3::new(0.1, 0.1, 0.18));
    let fresh = || Psdf::new(min, max, VOXEL_M, TRUNCATION_M).expect("a valid grid");
    let mut warm = fresh();
    warm.integrate(&images[0], &camera, &poses[0]);
    let mut grid = fresh();
    let mut times = Vec::new();
    for (image, pose) in images.iter().zip(&poses) {
        let began = Instant::now();
        grid.integrate(image, &camera, pose);
        times.push(began.elapsed().as_secs_f64() * 1e3);
    }
    let voxels = grid.dims.iter().product::<usize>();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{FRAMES} frames of {}x{} into {} voxels of {} mm ({:?}), truncation {} mm, {} threads",
        camera.width,
        camera.height,
        voxels,
        VOXEL_M * 1e3,
        grid.dims,
        TRUNCATION_M * 1e3,
        rayon::current_num_threads()
    );
    println!(
        "per frame: median {median:.2} ms, mean {mean:.2} ms, min {:.2} ms; {} voxels observed",
        times[0],
        grid.observed()
    );
    if let Some(dir) = export {
        if let Err(e) = write_frames(&dir, &camera, &poses, &images, min, max) {
            eprintln!("error: cannot export the frames to {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        println!("frames written to {}", dir.display());
    }
    println!("ours: {median:.3}");
    ExitCode::SUCCESS
}

/// The exchange format of benches/fusion/README.md. Its principal point has pixel centres at
/// integer coordinates; ours at half-integers, hence the half-pixel shift.
fn write_frames(
    dir: &std::path::Path,
    camera: &DepthCamera,
    poses: &[Iso3],
    images: &[DepthImage],
    min: Pt3,
    max: Pt3,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut frames = Vec::new();
    for (k, (pose, image)) in poses.iter().zip(images).enumerate() {
        let name = format!("frame_{k:03}.f32");
        let mut bytes = Vec::with_capacity(image.depth_m.len() * 4);
        for d in &image.depth_m {
            bytes.extend_from_slice(&d.to_le_bytes());
        }
        std::fs::write(dir.join(&name), bytes)?;
        let m = pose.to_homogeneous();
        let rows: Vec<f64> = (0..4).flat_map(|r| (0..4).map(move |c| m[(r, c)])).collect();
        frames.push(serde_json::json!({ "depth": name, "world_from_camera": rows }));
    }
    let size = max - min;
    let doc = serde_json::json!({
        "width": camera.width, "height": camera.height,
        "fx": camera.fx, "fy": camera.fy, "cx": camera.cx - 0.5, "cy": camera.cy - 0.5,
        "volume": { "origin": [min.x, min.y, min.z], "size_m": [size.x, size.y, size.z], "voxel_m": VOXEL_M },
        "truncation_m": TRUNCATION_M,
        "frames": frames,
    });
    let mut file = std::fs::File::create(dir.join("frames.json"))?;
    writeln!(file, "{doc}")
}
