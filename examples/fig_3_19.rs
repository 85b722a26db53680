//! The curves of thesis figure 3.19: P(C=1|u,t) (eq. 3.7-3.10, equal weights) of the cube's
//! grasps (fig. 3.17) against their rotation angle about each major axis, for the four task
//! settings of fig. 3.18: (1) the table plane; (2) the table and a perpendicular side face;
//! (3) two parallel side faces; (4) those two and the table.
//!
//! Run: `cargo run --release --example fig_3_19 [-- --svg FILE]`. Prints the curves as a
//! table (every 15 degrees) and each case's best grasps; with `--svg` also draws them.

use skillasm::geom::{Dir3, Pt3, Vec3};
use skillasm::grasp::generate::{Axis, rotated_parallel};
use skillasm::grasp::task::{TaskWeights, score};
use std::fmt::Write as _;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let svg_path = args.iter().position(|a| a == "--svg").and_then(|i| args.get(i + 1)).cloned();
    let d = |x: f64, y: f64, z: f64| Dir3::new_normalize(Vec3::new(x, y, z));
    let cases: [(&str, Vec<Dir3>); 4] = [
        ("case 1: table (-z)", vec![d(0.0, 0.0, -1.0)]),
        ("case 2: table and a side face (-z, -y)", vec![d(0.0, 0.0, -1.0), d(0.0, -1.0, 0.0)]),
        ("case 3: two parallel faces (+x, -x)", vec![d(1.0, 0.0, 0.0), d(-1.0, 0.0, 0.0)]),
        ("case 4: those and the table (-z, +x, -x)", vec![d(0.0, 0.0, -1.0), d(1.0, 0.0, 0.0), d(-1.0, 0.0, 0.0)]),
    ];
    let grasps = rotated_parallel(Pt3::origin(), |_| 0.05, 1f64.to_radians());
    let curves: Vec<Vec<(Axis, f64, f64)>> = cases
        .iter()
        .map(|(_, planes)| {
            grasps
                .iter()
                .map(|(axis, angle, g)| {
                    (*axis, *angle, score(&g.closing, &g.approach, planes, TaskWeights::default()).p)
                })
                .collect()
        })
        .collect();

    print!("{:>6}", "deg");
    for c in 1..=4 {
        for axis in ["x", "y", "z"] {
            print!("{:>7}", format!("{c}:{axis}"));
        }
    }
    println!();
    for deg in (0..360).step_by(15) {
        print!("{deg:>6}");
        for curve in &curves {
            for axis in Axis::ALL {
                let p = curve
                    .iter()
                    .find(|(a, angle, _)| *a == axis && angle.to_degrees().round() as i64 == deg)
                    .unwrap()
                    .2;
                print!("{p:>7.3}");
            }
        }
        println!();
    }
    for ((name, _), curve) in cases.iter().zip(&curves) {
        let max = curve.iter().map(|c| c.2).fold(f64::MIN, f64::max);
        let best: Vec<String> = curve
            .iter()
            .filter(|c| c.2 > max - 1e-9)
            .map(|(axis, angle, _)| format!("{:.2} rad about {axis:?}", angle))
            .collect();
        println!("{name}: best P = {max:.3} at {}", best.join(", "));
    }
    if let Some(path) = svg_path {
        match std::fs::write(&path, svg(&cases.iter().map(|c| c.0).collect::<Vec<_>>(), &curves)) {
            Ok(()) => eprintln!("wrote {path}"),
            Err(e) => {
                eprintln!("error: cannot write {path}: {e}");
                std::process::exit(2);
            }
        }
    }
}

/// Four panels side by side, one curve per axis, angle on x (0 to 2π), P on y (0 to 1).
fn svg(names: &[&str], curves: &[Vec<(Axis, f64, f64)>]) -> String {
    let (w, h, pad) = (320.0, 240.0, 40.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="11">"#,
        names.len() as f64 * w,
        h + 20.0
    );
    let colours = [(Axis::X, "#d62728"), (Axis::Y, "#2ca02c"), (Axis::Z, "#1f77b4")];
    for (k, (name, curve)) in names.iter().zip(curves).enumerate() {
        let x0 = k as f64 * w;
        let px = |angle: f64| x0 + pad + angle / std::f64::consts::TAU * (w - 1.5 * pad);
        let py = |p: f64| h - pad + 10.0 - p * (h - 2.0 * pad);
        let _ = writeln!(out, r#"<text x="{}" y="16">{name}</text>"#, x0 + pad);
        let _ = writeln!(
            out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="grey"/>"#,
            px(0.0),
            py(1.0),
            px(std::f64::consts::TAU) - px(0.0),
            py(0.0) - py(1.0)
        );
        for tick in [0.0, 0.5, 1.0] {
            let _ =
                writeln!(out, r#"<text x="{}" y="{}" text-anchor="end">{tick}</text>"#, px(0.0) - 4.0, py(tick) + 4.0);
        }
        for (i, label) in ["0", "π/2", "π", "3π/2", "2π"].iter().enumerate() {
            let a = i as f64 * std::f64::consts::FRAC_PI_2;
            let _ = writeln!(out, r#"<text x="{}" y="{}" text-anchor="middle">{label}</text>"#, px(a), py(0.0) + 14.0);
        }
        for (axis, colour) in colours {
            let points: Vec<String> =
                curve.iter().filter(|c| c.0 == axis).map(|c| format!("{:.1},{:.1}", px(c.1), py(c.2))).collect();
            let _ = writeln!(
                out,
                r#"<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{}"/>"#,
                points.join(" ")
            );
        }
        if k == 0 {
            for (i, (axis, colour)) in colours.iter().enumerate() {
                let y = py(0.3) + 14.0 * i as f64;
                let _ = writeln!(out, r#"<text x="{}" y="{y}" fill="{colour}">about {axis:?}</text>"#, px(0.1));
            }
        }
    }
    out.push_str("</svg>\n");
    out
}
