//! How `check` scales with program length.
//!
//! Generates programs of 1k, 10k and 100k steps: long chains of `P.I` that stack blocks into
//! a tower, every step reaching the previous block through the growing subproduct
//! (`P.I b5.pin into n4.b4.hole -> n5`), on a generated library of ten block types and a
//! world that places every block. Times parse + load + build + check through the same entry
//! point as `skillasm check`, best of several runs, and prints the cost per step.
//!
//! Run: `cargo run --release --example bench_check`. The last line compares the cost per
//! step at 100k steps with the cost at 1k: a ratio near 1 means linear scaling.

use skillasm::pipeline::check_file;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

const TYPES: usize = 10;

fn main() {
    let dir = std::env::temp_dir().join(format!("skillasm-bench-check-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).expect("temp dir");
    write_library(&dir.join("parts"));

    let mut per_step_us = Vec::new();
    for (steps, runs) in [(1_000usize, 20usize), (10_000, 5), (100_000, 3)] {
        let program = write_program(&dir, steps);
        let mut best = f64::INFINITY;
        for _ in 0..runs {
            let start = Instant::now();
            let result = check_file(&program);
            let elapsed = start.elapsed().as_secs_f64();
            assert!(!result.has_errors(), "the generated program must check clean");
            assert_eq!(result.assembly.as_ref().map(|a| a.steps.len()), Some(steps));
            best = best.min(elapsed);
        }
        let us = best * 1e6 / steps as f64;
        println!("{steps:>7} steps: {:>8.1} ms total, {us:>6.2} us/step (best of {runs})", best * 1e3);
        per_step_us.push(us);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (small, large) = (per_step_us[0], per_step_us[2]);
    println!("check_scaling: ours {large:.2} | peer {small:.2} | ratio {:.2}", small / large);
}

fn write_library(dir: &Path) {
    for t in 0..TYPES {
        let text = format!(
            "name: block_{t}\n\
             shape: {{ box: [0.04, 0.04, 0.02] }}\n\
             planes:\n\
             \x20 Bottom: {{ normal: [0, 0, -1], point: [0, 0, -0.01] }}\n\
             \x20 Top:    {{ normal: [0, 0, 1],  point: [0, 0, 0.01] }}\n\
             \x20 Side:   {{ normal: [1, 0, 0],  point: [0.02, 0, 0] }}\n\
             stable: [Bottom, Top]\n\
             features:\n\
             \x20 pin:  {{ point: [0, 0, -0.01], normal: [0, 0, -1] }}\n\
             \x20 hole: {{ point: [0, 0, 0.01],  normal: [0, 0, 1] }}\n\
             grasps: {{ generate: {{ step: 90deg }} }}\n"
        );
        std::fs::write(dir.join(format!("block_{t}.yaml")), text).expect("write part");
    }
}

/// A tower of `steps + 1` blocks: block k+1 goes onto block k inside node n_k.
fn write_program(dir: &Path, steps: usize) -> PathBuf {
    let mut program = String::with_capacity(steps * 64);
    let mut world = String::with_capacity(steps * 48);
    let _ = writeln!(program, "assembly tower {{\n    library \"parts\"\n    world \"tower_{steps}.world.yaml\"");
    // A table big enough for 100k blocks on a 6 cm grid: parts may not overlap.
    let _ = writeln!(world, "table: {{ size: [20.0, 20.0, 0.75], at: [10.6, 0.0] }}\nparts:");
    for k in 0..=steps {
        let _ = writeln!(program, "    part b{k} : block_{}", k % TYPES);
        let x = 0.7 + 0.06 * (k % 317) as f64;
        let y = -9.5 + 0.06 * (k / 317) as f64;
        let _ = writeln!(world, "  b{k}: {{ rest: Bottom, at: [{x:.3}, {y:.3}], yaw: {}deg }}", (k * 37) % 360);
    }
    let _ = writeln!(program, "    P.I b1.pin into b0.hole -> n1");
    for k in 2..=steps {
        let _ = writeln!(program, "    P.I b{k}.pin into n{}.b{}.hole -> n{k}", k - 1, k - 1);
    }
    program.push_str("}\n");
    std::fs::write(dir.join(format!("tower_{steps}.world.yaml")), world).expect("write world");
    let path = dir.join(format!("tower_{steps}.asm"));
    std::fs::write(&path, program).expect("write program");
    path
}
