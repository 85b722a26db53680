//! The `.asm` front end and checker through their public entry points: golden diagnostics,
//! JSON, printing round trips, and seeded random mutations that must never panic.

use skillasm::diag::{Code, Severity, render_json, render_text};
use skillasm::dsl;
use skillasm::pipeline::check_file;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

mod golden;

const DATA: &str = "tests/data/check";

fn programs(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(DATA).join(dir))
        .expect("test data folder")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "asm"))
        .collect();
    files.sort();
    files
}

#[test]
fn golden_diagnostics() {
    let mut failures = Vec::new();
    let mut codes_seen = BTreeSet::new();
    for (dir, must_fail) in [("err", true), ("ok", false)] {
        for program in programs(dir) {
            let result = check_file(&program);
            let rendered = render_text(&result.diagnostics, &result.sources);
            if let Some(diff) = golden::mismatch(program.with_extension("stderr"), &rendered) {
                failures.push(diff);
            }
            if result.has_errors() != must_fail {
                failures.push(format!(
                    "{}: expected {}",
                    program.display(),
                    if must_fail { "errors" } else { "no errors" }
                ));
            }
            for d in &result.diagnostics {
                codes_seen.insert(d.code.as_str());
                if d.help.is_empty() || d.span.is_none() {
                    failures.push(format!(
                        "{}: {} lacks a help line or a span: {}",
                        program.display(),
                        d.code.as_str(),
                        d.message
                    ));
                }
                if d.message.ends_with('.')
                    || (d.message.starts_with(char::is_uppercase) && !d.message.starts_with("P."))
                {
                    failures.push(format!("{}: message style: {}", program.display(), d.message));
                }
            }
        }
    }
    for code in Code::ALL {
        // Robot descriptions have their own corpus (tests/robot.rs), command-line errors
        // theirs (tests/cli.rs).
        let robot_only = code.as_str().starts_with("E02") || *code == Code::Assumed;
        let command_line = code.as_str().starts_with("E03");
        if !robot_only && !command_line && !codes_seen.contains(code.as_str()) {
            failures.push(format!("no program in the corpus produces {} ({})", code.as_str(), code.title()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn corpus_is_large_and_covers_every_rule_several_times() {
    let err = programs("err");
    assert!(err.len() >= 25, "only {} wrong programs", err.len());
    let mut per_code = std::collections::BTreeMap::<&str, usize>::new();
    for program in &err {
        let result = check_file(program);
        let codes: BTreeSet<&str> =
            result.diagnostics.iter().filter(|d| d.severity() == Severity::Error).map(|d| d.code.as_str()).collect();
        for code in codes {
            *per_code.entry(code).or_default() += 1;
        }
    }
    for rule in ["E0001", "E0002", "E0003", "E0004", "E0005", "E0006", "E0007", "E0008"] {
        let n = per_code.get(rule).copied().unwrap_or(0);
        assert!(n >= 2, "rule {rule} is exercised by {n} programs");
    }
}

#[test]
fn json_diagnostics() {
    let mut failures = Vec::new();
    for program in programs("json") {
        let result = check_file(&program);
        let json = render_json(&result.diagnostics, &result.sources);
        let parsed: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
        let items = parsed.as_array().expect("an array");
        assert!(!items.is_empty());
        for item in items {
            for key in ["code", "severity", "message", "file", "line", "column", "end_line", "end_column", "help"] {
                assert!(item.get(key).is_some(), "missing {key} in {item}");
            }
        }
        if let Some(diff) = golden::mismatch(program.with_extension("json"), &json) {
            failures.push(diff);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn example_programs_check_clean() {
    for program in ["programs/radio.asm", "programs/radio_seq2.asm"] {
        let result = check_file(Path::new(program));
        let rendered = render_text(&result.diagnostics, &result.sources);
        assert!(result.diagnostics.is_empty(), "{program}:\n{rendered}");
        assert!(result.checked().is_some());
    }
}

/// The statement-wise parser and the grammar's whole-program rule agree on what is a program.
#[test]
fn parser_agrees_with_the_grammar() {
    for dir in ["err", "ok", "json"] {
        for program in programs(dir) {
            let Ok(text) = std::fs::read_to_string(&program) else {
                continue;
            };
            let mut sources = skillasm::diag::SourceMap::new();
            let file = sources.add(&program, text.clone());
            assert_eq!(
                dsl::parse(file, &text).is_ok(),
                dsl::grammar_accepts(&text),
                "{} is judged differently",
                program.display()
            );
        }
    }
}

/// Printing a program and parsing the print gives the same program.
#[test]
fn print_parse_round_trip() {
    let mut count = 0;
    for dir in ["err", "ok", "json"] {
        for program in programs(dir) {
            let Ok(text) = std::fs::read_to_string(&program) else {
                continue;
            };
            let mut sources = skillasm::diag::SourceMap::new();
            let file = sources.add(&program, text.clone());
            let Ok(ast) = dsl::parse(file, &text) else {
                continue;
            };
            let printed = dsl::print(&ast);
            let again = sources.add(Path::new("printed.asm"), printed.clone());
            let reparsed = dsl::parse(again, &printed)
                .unwrap_or_else(|e| panic!("{}: the print does not parse: {e:?}\n{printed}", program.display()));
            assert_eq!(dsl::print(&reparsed), printed);
            assert_eq!(reparsed.items.len(), ast.items.len());
            count += 1;
        }
    }
    assert!(count >= 10);
}

/// A program mutated at random: tokens deleted, duplicated, swapped or replaced, the text
/// truncated, random bytes inserted (invalid UTF-8 included). Every mutant must check without
/// a panic and end either clean (exit 0) or with at least one error diagnostic (exit 1), and
/// its diagnostics must render as text and JSON.
#[test]
fn random_mutations_never_panic() {
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use skillasm::pipeline::check_source;

    let mut seeds: Vec<PathBuf> = vec!["programs/radio.asm".into(), "programs/radio_seq2.asm".into()];
    seeds.extend(programs("ok"));
    seeds.extend(
        [
            "err/r6_sideways.asm",
            "err/k01_pick_kinds.asm",
            "err/r7_reconfigure.asm",
            "err/y10_world.asm",
            "err/w02_world_overlaps.asm",
        ]
        .map(|p| Path::new(DATA).join(p)),
    );
    let pool: Vec<&[u8]> = vec![
        b"P.R",
        b"P.I",
        b"P.U",
        b"P.T",
        b"part",
        b"object",
        b"rest",
        b"into",
        b"keep",
        b"lift",
        b"->",
        b"{",
        b"}",
        b":",
        b",",
        b".",
        b"\"",
        b"//",
        b"case",
        b"body",
        b"Bottom",
        b"Back",
        b"top_slot",
        b"10cm",
        b"1e999m",
        b"-0",
        b"7.",
        b"unknown",
        b"cylinder",
        b"library",
        b"world",
        b"robot",
        b"default",
        b"\xff",
        b"\xc3",
        b"\t",
        b"\n",
        "é".as_bytes(),
        "名前".as_bytes(),
        "🤖".as_bytes(),
        "\u{feff}".as_bytes(),
        b"\r\n",
        b"\x00",
    ];
    let mut rng = StdRng::seed_from_u64(20261213);
    let mut clean = 0;
    let mut failing = 0;
    for iteration in 0..10_000 {
        let seed = &seeds[iteration % seeds.len()];
        let mut bytes = std::fs::read(seed).expect("seed program");
        for _ in 0..rng.random_range(1..=3) {
            let tokens = token_ranges(&bytes);
            match rng.random_range(0..7) {
                0 if !tokens.is_empty() => {
                    let t = tokens[rng.random_range(0..tokens.len())].clone();
                    bytes.drain(t);
                }
                1 if !tokens.is_empty() => {
                    let t = tokens[rng.random_range(0..tokens.len())].clone();
                    let copy = bytes[t.clone()].to_vec();
                    bytes.splice(t.end..t.end, [b" ".to_vec(), copy].concat());
                }
                2 if tokens.len() > 1 => {
                    let mut a = tokens[rng.random_range(0..tokens.len())].clone();
                    let mut b = tokens[rng.random_range(0..tokens.len())].clone();
                    if a.start > b.start {
                        std::mem::swap(&mut a, &mut b);
                    }
                    if a.end <= b.start {
                        let (ta, tb) = (bytes[a.clone()].to_vec(), bytes[b.clone()].to_vec());
                        bytes.splice(b, ta);
                        bytes.splice(a, tb);
                    }
                }
                3 => {
                    let at = rng.random_range(0..=bytes.len());
                    bytes.truncate(at);
                }
                4 => {
                    let at = rng.random_range(0..=bytes.len());
                    let noise: Vec<u8> = (0..rng.random_range(1..6)).map(|_| rng.random()).collect();
                    bytes.splice(at..at, noise);
                }
                5 if !tokens.is_empty() => {
                    let t = tokens[rng.random_range(0..tokens.len())].clone();
                    bytes.splice(t, pool[rng.random_range(0..pool.len())].to_vec());
                }
                _ => {
                    let at = rng.random_range(0..=bytes.len());
                    bytes.splice(at..at, pool[rng.random_range(0..pool.len())].to_vec());
                }
            }
        }
        let mutant = bytes.clone();
        let outcome = std::panic::catch_unwind(|| {
            let result = check_source(seed, mutant);
            let _ = render_text(&result.diagnostics, &result.sources);
            let json = render_json(&result.diagnostics, &result.sources);
            serde_json::from_str::<serde_json::Value>(&json).expect("JSON parses");
            (result.has_errors(), result.diagnostics.iter().filter(|d| d.severity() == Severity::Error).count())
        });
        match outcome {
            Ok((false, _)) => clean += 1,
            Ok((true, errors)) => {
                assert!(errors >= 1);
                failing += 1;
            }
            Err(_) => panic!(
                "iteration {iteration} from {} panicked on:\n{}",
                seed.display(),
                String::from_utf8_lossy(&bytes)
            ),
        }
    }
    assert!(failing > 3000, "the mutations should mostly break programs ({failing} failing, {clean} clean)");
    assert!(clean > 10, "some mutations keep programs valid ({clean})");
}

/// Byte ranges of whitespace-separated tokens.
fn token_ranges(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, b) in bytes.iter().enumerate() {
        match (b.is_ascii_whitespace(), start) {
            (true, Some(s)) => {
                out.push(s..i);
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(s..bytes.len());
    }
    out
}

/// Subproducts inherit their base node's frame, and an inner part's planes and features
/// resolve through the mates on the way (LANGUAGE.md "Names and the tree").
#[test]
fn inner_parts_resolve_through_the_mates() {
    use skillasm::assembly::{FeatureRef, PlaneRef};
    let result = check_file(Path::new("programs/radio.asm"));
    let asm = result.checked().expect("radio checks");
    assert_eq!(asm.roots.len(), 1);
    assert_eq!(asm.depth(), 3);
    let root = asm.roots[0];
    assert_eq!(asm.node_name(root), "radio");
    let part = |name: &str| skillasm::assembly::PartId(asm.parts.iter().position(|p| p.name == name).unwrap() as u32);
    let ty = |name: &str| asm.part_type(part(name)).unwrap();
    let close = |a: &[f64; 3], b: skillasm::geom::Vec3| {
        ((a[0] - b.x).powi(2) + (a[1] - b.y).powi(2) + (a[2] - b.z).powi(2)).sqrt() < 1e-9
    };

    // The left knob sits in the panel's left hole, the panel on the case's top: its Top face
    // is 4 cm (case) + 1 cm (panel) + 2 cm (knob) above the case's centre, facing up.
    let knob_top = PlaneRef {
        part: part("knob_l"),
        plane: ty("knob_l").plane_id("Top").unwrap(),
        written: "radio.knob_l.Top".into(),
        span: asm.parts[0].decl_span,
    };
    let (normal, point) = asm.plane_in(root, &knob_top).unwrap();
    assert!(close(&[0.0, 0.0, 1.0], normal.into_inner()), "{normal:?}");
    assert!(close(&[-0.02, 0.0, 0.07], point.coords), "{point:?}");

    // The speaker went into the front opening base first: its base lies on the opening's
    // floor (1.2 cm in from the case front) facing into the case, its membrane 1.8 cm out.
    let base = FeatureRef {
        part: part("speaker"),
        feature: ty("speaker").feature_id("base").unwrap(),
        written: "radio.speaker.base".into(),
        span: asm.parts[0].decl_span,
    };
    let (normal, point) = asm.feature_in(root, &base).unwrap();
    assert!(close(&[0.0, 1.0, 0.0], normal.into_inner()), "{normal:?}");
    assert!(close(&[0.0, -0.023, 0.0], point.coords), "{point:?}");
    let membrane = PlaneRef {
        part: part("speaker"),
        plane: ty("speaker").plane_id("Top").unwrap(),
        written: "radio.speaker.Top".into(),
        span: asm.parts[0].decl_span,
    };
    let (normal, point) = asm.plane_in(root, &membrane).unwrap();
    assert!(close(&[0.0, -1.0, 0.0], normal.into_inner()), "{normal:?}");
    assert!(close(&[0.0, -0.053, 0.0], point.coords), "{point:?}");
}

/// Part and world files mutated at random (lines deleted, duplicated or swapped, bytes
/// inserted, text truncated) never make the YAML readers panic, and whatever they report
/// renders.
#[test]
fn random_yaml_mutations_never_panic() {
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use skillasm::diag::SourceMap;
    use skillasm::parts::{part::read_part, world::read_world};
    use skillasm::yaml;

    let files = [
        "parts/radio/radio_case.yaml",
        "parts/radio/speaker.yaml",
        "parts/radio/front_panel.yaml",
        "parts/radio/knob.yaml",
        "programs/radio.world.yaml",
        "tests/data/check/worlds/radio_plus.world.yaml",
    ];
    let pool = [
        "{",
        "}",
        "[",
        "]",
        ":",
        ",",
        "- ",
        "&a ",
        "*a",
        "!tag ",
        "---",
        "...",
        ".nan",
        "1e999",
        "10in",
        "\"",
        "'",
        "#",
        "\t",
        "é",
        "~",
        "? ",
        "|",
        ">",
        "%YAML 1.2",
    ];
    let mut rng = StdRng::seed_from_u64(7);
    for iteration in 0..4000 {
        let path = Path::new(files[iteration % files.len()]);
        let text = std::fs::read_to_string(path).expect("seed file");
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        for _ in 0..rng.random_range(1..=3) {
            if lines.is_empty() {
                break;
            }
            let i = rng.random_range(0..lines.len());
            match rng.random_range(0..5) {
                0 => {
                    lines.remove(i);
                }
                1 => {
                    let copy = lines[i].clone();
                    lines.insert(i, copy);
                }
                2 => {
                    let j = rng.random_range(0..lines.len());
                    lines.swap(i, j);
                }
                3 => {
                    let cut = rng.random_range(0..=lines[i].len());
                    let cut = (0..=cut).rev().find(|c| lines[i].is_char_boundary(*c)).unwrap_or(0);
                    lines[i].truncate(cut);
                }
                _ => {
                    let at = (0..=rng.random_range(0..=lines[i].len()))
                        .rev()
                        .find(|c| lines[i].is_char_boundary(*c))
                        .unwrap_or(0);
                    lines[i].insert_str(at, pool[rng.random_range(0..pool.len())]);
                }
            }
        }
        let mutant = lines.join("\n");
        let outcome = std::panic::catch_unwind(|| {
            let mut sources = SourceMap::new();
            let file = sources.add(path, mutant.clone());
            let (root, mut diagnostics) = yaml::parse(file, sources.get(file));
            if let Some(root) = root {
                let mut r = yaml::Reader { diagnostics: &mut diagnostics };
                if path.extension().is_some_and(|e| e == "yaml") && path.to_string_lossy().contains("world") {
                    let _ = read_world(&mut r, &root, path.parent().unwrap());
                } else {
                    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
                    let _ = read_part(&mut r, &root, &stem, path.parent().unwrap());
                }
            }
            let _ = render_text(&diagnostics, &sources);
            let _ = render_json(&diagnostics, &sources);
        });
        assert!(outcome.is_ok(), "iteration {iteration} of {} panicked on:\n{mutant}", path.display());
    }
}

/// Parts made of STL and OBJ meshes load, and their generated grasps open as wide as the
/// meshes are along each axis.
#[test]
fn mesh_parts_load_with_generated_grasps() {
    let result = check_file(Path::new("tests/data/check/ok/meshes.asm"));
    let asm = result.checked().expect("meshes check");
    for (part, widths) in [("base", [0.06, 0.06, 0.03]), ("peg", [0.02, 0.02, 0.04])] {
        let id = skillasm::assembly::PartId(asm.parts.iter().position(|p| p.name == part).unwrap() as u32);
        let ty = asm.part_type(id).unwrap();
        assert!(matches!(ty.shape, skillasm::parts::Shape::Mesh(_)));
        for (axis, width) in widths.iter().enumerate() {
            let along: Vec<f64> =
                ty.grasps.iter().filter(|g| g.closing[axis].abs() > 0.99).map(|g| g.width_m).collect();
            assert!(!along.is_empty());
            assert!(along.iter().all(|w| (w - width).abs() < 1e-6), "{part} axis {axis}: {along:?}");
        }
    }
}
