//! A generated product of 12 parts, for `skillasm sequence` past the radio: a plate with four
//! pads, a block on each pad, a second block on each of those, and a cap on three of them
//! (11 mates, stacks up to four parts high). The parts stand on the table in a seeded grid
//! along its long edges, each turned about the vertical at random, and the program builds the
//! stacks bottom up. (A 3 cm block lying on its side is a poor part to insert: a grasp that
//! keeps its side and its mating face free approaches from the side, and the palm meets the
//! table or the stacks; the radio's world avoids the same, and so does this one.)
//!
//! `cargo run --release --example gen_product -- DIR [SEED]` writes `DIR/product.asm`,
//! `DIR/product.world.yaml` and the part library `DIR/parts/`; then
//! `skillasm sequence DIR/product.asm` orders it. `tests/sequence.rs` uses the same generator.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Six planes of a box of half extents `h`, as a part file writes them.
fn box_planes(h: [f64; 3]) -> String {
    let [x, y, z] = h;
    format!(
        "planes:\n  Bottom: {{ normal: [0, 0, -1], point: [0, 0, {}] }}\n  Top:    {{ normal: [0, 0, 1],  point: [0, 0, {z}] }}\n  \
         Front:  {{ normal: [0, -1, 0], point: [0, {}, 0] }}\n  Back:   {{ normal: [0, 1, 0],  point: [0, {y}, 0] }}\n  \
         Left:   {{ normal: [-1, 0, 0], point: [{}, 0, 0] }}\n  Right:  {{ normal: [1, 0, 0],  point: [{x}, 0, 0] }}\n",
        -z, -y, -x
    )
}

const PLATE: [f64; 3] = [0.10, 0.07, 0.015];
const BLOCK: [f64; 3] = [0.015, 0.015, 0.02];
const CAP: [f64; 3] = [0.0125, 0.0125, 0.015];
/// Where the pads sit on the plate's top.
const PADS: [[f64; 2]; 4] = [[-0.065, -0.04], [0.065, -0.04], [-0.065, 0.04], [0.065, 0.04]];

fn part_files() -> [(&'static str, String); 3] {
    let mut plate = format!(
        "# A plate with four pads on its top.\nname: plate\nshape: {{ box: [{}, {}, {}] }}\nmass: 300g\n{}stable: [Bottom]\nfeatures:\n",
        2.0 * PLATE[0],
        2.0 * PLATE[1],
        2.0 * PLATE[2],
        box_planes(PLATE)
    );
    for (k, [x, y]) in PADS.iter().enumerate() {
        let _ = writeln!(plate, "  pad_{}: {{ point: [{x}, {y}, {}], normal: [0, 0, 1] }}", k + 1, PLATE[2]);
    }
    plate.push_str("grasps: { generate: { step: 45deg } }\n");
    let stackable = |name: &str, what: &str, h: [f64; 3], mass: &str, top: bool| {
        let mut text = format!(
            "# {what}\nname: {name}\nshape: {{ box: [{}, {}, {}] }}\nmass: {mass}\n{}stable: [Bottom, Front, Back, Left, Right]\nfeatures:\n  bottom: {{ point: [0, 0, {}], normal: [0, 0, -1] }}\n",
            2.0 * h[0],
            2.0 * h[1],
            2.0 * h[2],
            box_planes(h),
            -h[2]
        );
        if top {
            let _ = writeln!(text, "  top:    {{ point: [0, 0, {}], normal: [0, 0, 1] }}", h[2]);
        }
        text.push_str("grasps: { generate: { step: 45deg } }\n");
        text
    };
    [
        ("plate", plate),
        ("block", stackable("block", "A block that stands on a pad or a block, and carries one.", BLOCK, "40g", true)),
        ("cap", stackable("cap", "A cap that ends a stack.", CAP, "20g", false)),
    ]
}

/// A part: its name, its type, and the part and feature its `bottom` goes into.
type Part = (String, &'static str, Option<(String, String)>);

/// The parts in the program's order.
fn parts() -> Vec<Part> {
    let mut parts = vec![("plate".to_string(), "plate", None)];
    for k in 1..=4 {
        parts.push((format!("block{k}"), "block", Some(("plate".to_string(), format!("pad_{k}")))));
    }
    for k in 1..=4 {
        parts.push((format!("block{}", k + 4), "block", Some((format!("block{k}"), "top".to_string()))));
    }
    for k in 1..=3 {
        parts.push((format!("cap{k}"), "cap", Some((format!("block{}", k + 4), "top".to_string()))));
    }
    parts
}

/// Writes the product's library, world and program into `dir`; returns the program's path.
pub fn write_product(dir: &Path, seed: u64) -> std::io::Result<PathBuf> {
    let mut rng = StdRng::seed_from_u64(seed);
    std::fs::create_dir_all(dir.join("parts"))?;
    for (name, text) in part_files() {
        std::fs::write(dir.join("parts").join(format!("{name}.yaml")), text)?;
    }
    let parts = parts();
    // Two rows of six cells along the table's long edges (within the arm's reach from beside
    // the table), dealt out at random; each part jittered in its cell.
    let mut cells: Vec<(f64, f64)> =
        (0..12).map(|c| (0.75 + 0.18 * (c % 6) as f64, if c < 6 { -0.22 } else { 0.22 })).collect();
    for i in (1..cells.len()).rev() {
        cells.swap(i, rng.random_range(0..=i));
    }
    let mut world = String::from(
        "# A generated product's parts on the table (examples/gen_product.rs).\n\
         table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }\nrobot: { at: [0.0, 0.0], yaw: 0deg }\n\
         room: { corners: [[-1.5, -2.0], [3.5, -2.0], [3.5, 2.5], [-1.5, 2.5]] }\nparts:\n",
    );
    for (i, (name, _, _)) in parts.iter().enumerate() {
        let (x, y) = cells[i];
        let (x, y) = (x + rng.random_range(-0.015..0.015), y + rng.random_range(-0.015..0.015));
        let yaw = rng.random_range(-90..=90);
        let _ = writeln!(world, "  {name}: {{ rest: Bottom, at: [{x:.3}, {y:.3}], yaw: {yaw}deg }}");
    }
    std::fs::write(dir.join("product.world.yaml"), world)?;
    let mut program = String::from(
        "// A generated product of 12 parts (examples/gen_product.rs): stacks on a plate, built bottom up.\n\
         assembly product {\n    library \"parts\"\n    world   \"product.world.yaml\"\n\n",
    );
    for (name, ty, _) in &parts {
        let _ = writeln!(program, "    part {name} : {ty}");
    }
    program.push('\n');
    // The node each part is in; the node a part's insert makes is `with_PART`.
    let mut node_of: std::collections::HashMap<String, String> =
        parts.iter().map(|(n, _, _)| (n.clone(), n.clone())).collect();
    for (name, _, mate) in &parts {
        let Some((base, feature)) = mate else { continue };
        let base_node = node_of[base].clone();
        let at = if base_node == *base { format!("{base}.{feature}") } else { format!("{base_node}.{base}.{feature}") };
        let result = format!("with_{name}");
        let _ = writeln!(program, "    P.I {name}.bottom into {at} -> {result}");
        for node in node_of.values_mut() {
            if *node == base_node || node == name {
                *node = result.clone();
            }
        }
    }
    program.push_str("}\n");
    let path = dir.join("product.asm");
    std::fs::write(&path, program)?;
    Ok(path)
}

#[allow(dead_code)]
fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let (Some(dir), seed) = (args.next(), args.next()) else {
        eprintln!("usage: gen_product DIR [SEED]");
        return std::process::ExitCode::from(1);
    };
    let Ok(seed) = seed.as_deref().unwrap_or("1").parse::<u64>() else {
        eprintln!("error: SEED must be a whole number");
        return std::process::ExitCode::from(1);
    };
    match write_product(Path::new(&dir), seed) {
        Ok(path) => {
            println!("{}", path.display());
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write into {dir}: {e}");
            std::process::ExitCode::from(1)
        }
    }
}
