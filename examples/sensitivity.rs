//! The sensitivity experiment of thesis section 4.7 (figures 4.14 and 4.15): the same object
//! observed with depth noise of 0, 1, 2 and 3 cm (every camera), fused, and a grasp
//! synthesized; for each level, whether a grasp is found, its P(S), the oracle's verdict on
//! the true shape, and how far its grasp point and closing direction are from the noise-free
//! grasp. The thesis used a bunny; ours is the project's `bunny` test object (four
//! metaballs), 12 cm, 8 views, and also its `duck`.
//!
//! Run: `cargo run --release --example sensitivity`. The last line is
//! `sensitivity: ours <largest noise in cm with a grasp found> | peer 2 | ratio <ours/peer>`, the
//! peer figure being the thesis's (grasps found up to 2 cm, none at 3 cm).

use skillasm::perception::{DepthCamera, objects};
use skillasm::synthesis::unknown::{UnknownOptions, grasp_unknown};
use skillasm::synthesis::{closing, grasp_point};

fn main() {
    let mut sources = skillasm::diag::SourceMap::new();
    let robot = skillasm::robot::load_builtin(&mut sources).0.expect("the built-in robot");
    let sensors: Vec<(String, DepthCamera)> =
        robot.cameras.iter().map(|c| (c.name.clone(), DepthCamera::of(c))).collect();
    let mut largest_found: f64 = -1.0;
    for name in ["bunny", "duck"] {
        let mesh = objects::test_object(name).expect("a test object");
        let mesh = objects::upright_scaled(&mesh, 0.12).expect("scales");
        println!("{name}, 12 cm, 8 views:");
        println!(
            "  {:>8} {:>7} {:>8} {:>26} {:>12} {:>12}",
            "noise", "found", "P(S)", "oracle", "offset mm", "turn deg"
        );
        let mut reference = None;
        for noise in [0.0, 0.01, 0.02, 0.03] {
            let options = UnknownOptions { noise_m: Some(noise), ..UnknownOptions::with_sensors(sensors.clone()) };
            match grasp_unknown(&mesh, &options) {
                Ok(r) => {
                    let b = &r.synthesis.best;
                    let (p, c) = (grasp_point(b), closing(b));
                    if noise == 0.0 {
                        reference = Some((p, c));
                    }
                    let (offset, turn) = reference.map_or((f64::NAN, f64::NAN), |(p0, c0)| {
                        ((p - p0).norm() * 1e3, c.dot(&c0).abs().clamp(0.0, 1.0).acos().to_degrees())
                    });
                    println!(
                        "  {:>6.0}cm {:>7} {:>8.3} {:>26} {:>12.1} {:>12.1}",
                        noise * 100.0,
                        "yes",
                        b.probability,
                        format!("{:?}", r.evaluation.verdict).chars().take(26).collect::<String>(),
                        offset,
                        turn
                    );
                    largest_found = largest_found.max(noise * 100.0);
                }
                Err(e) => println!("  {:>6.0}cm {:>7} {:>8} {e}", noise * 100.0, "no", "-"),
            }
        }
    }
    println!("sensitivity: ours {largest_found:.0} | peer 2 | ratio {:.2}", largest_found / 2.0);
}
