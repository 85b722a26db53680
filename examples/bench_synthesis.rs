//! Grasp synthesis time and quality against the number of samples (thesis figures 4.20 and
//! 4.21): a 4 x 6 x 8 cm block and a blobby object on a table, each fused from 10 noisy views
//! into a p-SDF at 2 mm, then the coarse search of section 4.6.3 with 25 to 800 samples
//! (no fine stage, annealing or posture loop, so that time is per sample). Time should grow
//! linearly; the best P(S) levels off.
//!
//! Run: `cargo run --release --example bench_synthesis`. The last line is
//! `synthesis: ours <ms for 200 samples> | peer 2000 | ratio <peer/ours>`, the peer figure being
//! the thesis's 2 s for about 200 samples (fig. 4.20; a different machine and implementation).

use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Pt3, Rot3, Vec3};
use skillasm::perception::{DepthCamera, DepthNoise, Psdf, fit_plane, looking_at, remove_plane_and_box};
use skillasm::planning::RayCaster;
use skillasm::synthesis::{SearchOptions, synthesize};
use std::time::Instant;

fn main() {
    let objects = [
        ("block", Shape::Box { half_extents_m: Vec3::new(0.03, 0.02, 0.04) }, Iso3::translation(0.0, 0.0, 0.04)),
        (
            "blobs",
            Shape::Compound(vec![
                (Iso3::translation(0.0, 0.0, 0.03), Shape::Sphere { radius_m: 0.03 }),
                (Iso3::translation(0.03, 0.01, 0.05), Shape::Sphere { radius_m: 0.025 }),
                (Iso3::translation(-0.02, -0.01, 0.06), Shape::Sphere { radius_m: 0.02 }),
            ]),
            Iso3::from_parts(Vec3::zeros().into(), Rot3::from_axis_angle(&Vec3::z_axis(), 0.3)),
        ),
    ];
    let camera = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.002 });
    let table = Shape::Box { half_extents_m: Vec3::new(0.5, 0.5, 0.02) };
    let mut at_200 = Vec::new();
    println!("{:<8} {:>8} {:>10} {:>8} {:>12}", "object", "samples", "ms", "best P", "us/sample");
    for (name, shape, pose) in &objects {
        let scene = RayCaster::new(&[(*pose, shape), (Iso3::translation(0.0, 0.0, -0.02), &table)]);
        let mut grid = Psdf::new(Pt3::new(-0.1, -0.1, -0.02), Pt3::new(0.1, 0.1, 0.14), 0.002, 0.008).expect("grid");
        for k in 0..10 {
            let a = k as f64 * std::f64::consts::TAU / 10.0;
            let eye = Pt3::new(0.4 * a.cos(), 0.4 * a.sin(), if k % 2 == 0 { 0.35 } else { 0.2 });
            let view = looking_at(eye, Pt3::new(0.0, 0.0, 0.04));
            grid.integrate(&camera.render(&view, &scene, k), &camera, &view);
        }
        let points = grid.surface_points();
        let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
        let Some(table_fit) = fit_plane(&points, 0.005, 256, &mut rng) else {
            println!("{name}: no table found");
            continue;
        };
        let table_fit = table_fit.oriented_toward(&Pt3::new(0.0, 0.0, 1.0));
        let Some(object) = remove_plane_and_box(&points, &table_fit, 0.01) else {
            println!("{name}: nothing on the table");
            continue;
        };
        for samples in [25, 50, 100, 200, 400, 800] {
            let options =
                SearchOptions { coarse_samples: samples, fine_samples: 0, annealing_steps: 0, ..Default::default() };
            // Best of 3 for the time; the result is the same each time (seeded).
            let mut best_ms = f64::INFINITY;
            let mut p = 0.0;
            for _ in 0..3 {
                let began = Instant::now();
                let result = synthesize(&grid, &object, &options);
                best_ms = best_ms.min(began.elapsed().as_secs_f64() * 1e3);
                p = result.map_or(0.0, |s| s.stages[0]);
            }
            println!("{name:<8} {samples:>8} {best_ms:>10.2} {p:>8.3} {:>12.1}", best_ms * 1e3 / samples as f64);
            if samples == 200 {
                at_200.push(best_ms);
            }
        }
    }
    let ours = at_200.iter().copied().fold(0.0, f64::max);
    println!("synthesis: ours {ours:.1} | peer 2000 | ratio {:.1}", 2000.0 / ours);
}
