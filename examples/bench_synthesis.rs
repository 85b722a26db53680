//! Grasp synthesis time and quality against the number of samples (thesis figures 4.20 and
//! 4.21): a 4 x 6 x 8 cm block and a blobby object on a table, each fused from 10 noisy views
//! into a p-SDF at 2 mm, then the coarse search of section 4.6.3 with 25 to 800 samples
//! (no fine stage, annealing or posture loop, so that time is per sample). Time should grow
//! linearly; the best P(S) levels off.
//!
//! Run: `cargo run --release --example bench_synthesis [-- --svg FILE] [--approach any]`
//! (`--svg` also draws both curves, as figures 4.20 and 4.21 do; `--approach any` searches
//! oblique and side pinches too, as `grasp-unknown --approach any` does). The last line is
//! `synthesis: ours <ms for 200 samples> | peer 2000 | ratio <peer/ours>`, the peer figure being
//! the thesis's 2 s for about 200 samples (fig. 4.20; a different machine and implementation).

use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Pt3, Rot3, Vec3};
use skillasm::perception::{DepthCamera, DepthNoise, Psdf, fit_plane, looking_at, remove_plane_and_box};
use skillasm::planning::RayCaster;
use skillasm::synthesis::{SearchOptions, synthesize};
use std::time::Instant;

/// An object's name and its (samples, ms, best P(S)) points.
type Curve<'a> = (&'a str, Vec<(usize, f64, f64)>);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let svg_path = args.iter().position(|a| a == "--svg").and_then(|i| args.get(i + 1)).cloned();
    let any_approach = args.windows(2).any(|w| w[0] == "--approach" && w[1] == "any");
    let max_tilt_rad = if any_approach { std::f64::consts::FRAC_PI_2 } else { 0.0 };
    // Per object: (samples, ms, best P).
    let mut curves: Vec<Curve> = Vec::new();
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
        let mut curve = Vec::new();
        for samples in [25, 50, 100, 200, 400, 800] {
            let options = SearchOptions {
                coarse_samples: samples,
                fine_samples: 0,
                annealing_steps: 0,
                max_tilt_rad,
                ..Default::default()
            };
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
            curve.push((samples, best_ms, p));
        }
        curves.push((name, curve));
    }
    if let Some(path) = svg_path {
        match std::fs::write(&path, plot(&curves)) {
            Ok(()) => println!("curves drawn in {path}"),
            Err(e) => eprintln!("error: cannot write {path}: {e}"),
        }
    }
    let ours = at_200.iter().copied().fold(0.0, f64::max);
    println!("synthesis: ours {ours:.1} | peer 2000 | ratio {:.1}", 2000.0 / ours);
}

/// Two panels: time against samples (fig. 4.20) and best P(S) against samples (fig. 4.21).
fn plot(curves: &[Curve]) -> String {
    use std::fmt::Write as _;
    let (w, h, pad) = (360.0, 240.0, 40.0);
    let max_samples = curves.iter().flat_map(|c| c.1.iter().map(|p| p.0)).max().unwrap_or(1) as f64;
    let max_ms = curves.iter().flat_map(|c| c.1.iter().map(|p| p.1)).fold(1e-9, f64::max);
    let colours = ["#1f6fb4", "#d1495b", "#2a9d8f"];
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"11\">",
        2.0 * (w + pad) + pad,
        h + 2.0 * pad
    );
    for (panel, (title, top)) in [("time (ms)", max_ms), ("best P(S)", 1.0)].into_iter().enumerate() {
        let x0 = pad + panel as f64 * (w + pad);
        let _ = write!(
            svg,
            "<rect x=\"{x0}\" y=\"{pad}\" width=\"{w}\" height=\"{h}\" fill=\"none\" stroke=\"#999\"/>\
             <text x=\"{x0}\" y=\"{}\">{title} against samples (0 to {max_samples:.0}; top {top:.2})</text>",
            pad - 8.0
        );
        for (k, (name, points)) in curves.iter().enumerate() {
            let colour = colours[k % colours.len()];
            let path: Vec<String> = points
                .iter()
                .map(|&(n, ms, p)| {
                    let v = if panel == 0 { ms / top } else { p / top };
                    format!("{:.1},{:.1}", x0 + n as f64 / max_samples * w, pad + h - v * h)
                })
                .collect();
            let _ = write!(
                svg,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>\
                 <text x=\"{}\" y=\"{}\" fill=\"{colour}\">{name}</text>",
                path.join(" "),
                x0 + 8.0,
                pad + 16.0 + 14.0 * k as f64
            );
        }
    }
    svg.push_str("</svg>\n");
    svg
}
