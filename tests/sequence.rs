//! Assembly sequence planning (`skillasm::sequence`, `skillasm sequence`): the radio's product
//! built in the thesis's five steps and no slower than the hand-written orders on the dry-run
//! robot; every sequence the search gives passes `check`; what cannot be sequenced says why.

use skillasm::assembly::product::{Product, ProductError};
use skillasm::exec::ExecOptions;
use skillasm::pipeline::Verdict;
use skillasm::pipeline::{self, Checked};
use skillasm::sequence::{self, SearchOptions, SeqStep, TimeModel};
use skillasm::skills::Coordination;
use std::path::Path;
use std::process::Command;

fn checked(path: &str) -> Checked {
    pipeline::check_file(Path::new(path))
}

fn dry() -> ExecOptions {
    ExecOptions::new(Coordination::Coordinated, 1, "dry", "")
}

fn planned_s(path: &str, text: &str) -> f64 {
    match pipeline::plan_source(Path::new(path), text, &dry()) {
        Verdict::Planned(report) if report.failure().is_none() => report.total_s,
        other => panic!("{path} does not plan: {other:?}"),
    }
}

#[test]
fn the_radio_is_sequenced_in_five_steps_no_slower_than_its_hand_written_orders() {
    let mut c = checked("programs/radio.asm");
    let robot = c.robot().expect("the built-in robot");
    let asm = c.assembly.as_ref().expect("checked");
    let product = Product::of(asm).expect("a product");
    assert_eq!(product.mates.len(), 4);
    let found = sequence::search(asm, &product, &TimeModel::of(&robot), SearchOptions::default());
    assert_eq!(found.sequences.len(), 8, "{found:?}");
    // Cheapest first under the estimate; the best is the thesis's five steps: four inserts and
    // one reconfiguration (fig. 3.26's sequence 2).
    assert!(found.sequences.windows(2).all(|w| w[0].estimate_s <= w[1].estimate_s));
    let best = &found.sequences[0];
    assert_eq!((best.steps.len(), best.inserts()), (5, 4), "{best:?}");
    // Every sequence is a program that checks, with the user's lines kept.
    let source = c.sources.get(asm.steps[0].span.file);
    let texts: Vec<String> =
        found.sequences.iter().map(|s| sequence::text::program_text(asm, &product, source, s)).collect();
    for text in &texts {
        let again = pipeline::check_source(Path::new("programs/radio.asm"), text.as_bytes().to_vec());
        assert!(!again.has_errors(), "{text}\n{:?}", again.diagnostics);
        assert!(text.contains("part case    : radio_case       // instance : part type (a file in the library)"));
    }
    // Planned on the dry-run robot, the best of the first three is no slower than either
    // hand-written order.
    let alone: Vec<Verdict> = texts[..3].iter().map(|t| plan("programs/radio.asm", t)).collect();
    let best_s = alone.iter().map(|v| feasible_s(v, "a candidate")).fold(f64::INFINITY, f64::min);
    let (mut own_texts, mut own_alone) = (Vec::new(), Vec::new());
    for own in ["programs/radio.asm", "programs/radio_seq2.asm"] {
        let text = std::fs::read_to_string(own).expect("readable");
        let verdict = plan(own, &text);
        let own_s = feasible_s(&verdict, own);
        assert!(best_s <= own_s + 1e-6, "best {best_s} s against {own_s} s of {own}");
        own_texts.push(text);
        own_alone.push(verdict);
    }
    // Planned together, the candidates run the steps they begin with alike once and fork
    // where they part, and each gets exactly what it got alone. (Two of the three begin
    // alike, the second and the third; the hand-written orders are programs of other frames
    // and run on their own.)
    let first = |k: usize| lines(&texts[k])[0];
    assert!(first(1) == first(2) && first(0) != first(1), "the second and third share a beginning");
    // In two batches, the second begins from the runs the first kept where its programs part.
    let together: Vec<&str> = texts[..3].iter().chain(&own_texts).map(String::as_str).collect();
    let options = dry();
    let plans = pipeline::SharedPlans::new(Path::new("programs/radio.asm"), &together, &options);
    let mut shared = plans.plan(&[0, 1], &|| {});
    shared.extend(plans.plan(&[2, 3, 4], &|| {}));
    for (k, (one, other)) in alone.iter().chain(&own_alone).zip(&shared).enumerate() {
        assert_eq!(fingerprint(one), fingerprint(other), "program {k} planned together and alone");
    }
}

/// The step lines of a program text.
fn lines(text: &str) -> Vec<&str> {
    text.lines().filter(|l| l.trim_start().starts_with("P.")).collect()
}

fn plan(path: &str, text: &str) -> Verdict {
    pipeline::plan_source(Path::new(path), text, &dry())
}

fn feasible_s(verdict: &Verdict, what: &str) -> f64 {
    verdict.feasible_s().unwrap_or_else(|| panic!("{what} does not plan: {verdict:?}"))
}

/// Everything a plan reports, to the bit: the times, and every step's duration and outcome.
fn fingerprint(verdict: &Verdict) -> String {
    match verdict {
        Verdict::Planned(r) => {
            let steps: Vec<String> = r
                .steps
                .iter()
                .map(|s| format!("{} {} {:?} {:?}", s.number, s.duration_s.to_bits(), s.outcome, s.grasp))
                .collect();
            let times = [r.total_s, r.moving_s, r.planned_s].map(f64::to_bits);
            format!("{times:?} {} localizations\n{}", r.localizations, steps.join("\n"))
        }
        other => format!("{other:?}"),
    }
}

#[test]
fn the_program_s_own_order_is_among_the_sequences_the_search_finds() {
    // The five-step order of radio_seq2.asm is valid, so the search must reach it.
    let mut c = checked("programs/radio_seq2.asm");
    let robot = c.robot().expect("robot");
    let asm = c.assembly.as_ref().expect("checked");
    let product = Product::of(asm).expect("a product");
    let own = sequence::own_order(asm);
    assert_eq!(own.len(), 5);
    let options = SearchOptions { sequences: 20, ..SearchOptions::default() };
    let found = sequence::search(asm, &product, &TimeModel::of(&robot), options);
    assert!(found.sequences.iter().any(|s| s.steps == own), "{:?}", found.sequences);
    // And its lines read as the program's own, names and all.
    let lines = sequence::text::step_lines(asm, &product, &sequence::Sequence { steps: own, estimate_s: 0.0 });
    assert_eq!(lines[2], "P.I panel.back into case.top_slot -> body");
    assert_eq!(lines[3], "P.R body rest Back");
}

#[test]
fn a_reconfiguration_is_offered_only_where_it_makes_an_insert_possible() {
    let c = checked("programs/radio.asm");
    let asm = c.assembly.as_ref().expect("checked");
    let product = Product::of(asm).expect("a product");
    let found = sequence::search(asm, &product, &TimeModel::default(), SearchOptions::default());
    for s in &found.sequences {
        // Never two P.R in a row of one node, and never more P.R than inserts need: the case
        // turns for the speaker (on its back) and for the panel (upright) at most.
        for pair in s.steps.windows(2) {
            if let [SeqStep::Reconfigure { parts: a, .. }, SeqStep::Reconfigure { parts: b, .. }] = pair {
                assert_ne!(a, b, "{s:?}");
            }
        }
        assert!(s.steps.len() - s.inserts() <= 2, "{s:?}");
    }
}

#[test]
fn a_program_whose_order_breaks_a_rule_gets_a_valid_order_in_its_help() {
    let c = checked("tests/data/sequence/sideways.asm");
    let e = c.diagnostics.iter().find(|d| d.is_error()).expect("E0006");
    assert_eq!(e.code.as_str(), "E0006");
    let help = e.help.iter().find(|h| h.contains("skillasm sequence")).expect("an order in the help");
    assert!(help.contains("P.R case_4 rest Back; P.I speaker.base into case_4.speaker_slot -> radio"), "{help}");
}

#[test]
fn products_that_cannot_be_sequenced_say_why() {
    let c = checked("tests/data/sequence/no_insert.asm");
    assert!(!c.has_errors());
    assert_eq!(Product::of(c.assembly.as_ref().expect("checked")).err(), Some(ProductError::NoInsert));
    // A case that never rests on its back: the speaker's mate is never possible.
    let c = checked("tests/data/sequence/stuck.asm");
    let asm = c.assembly.as_ref().expect("built");
    let product = Product::of(asm).expect("a product");
    let found = sequence::search(asm, &product, &TimeModel::default(), SearchOptions::default());
    assert!(found.sequences.is_empty() && !found.cut_short);
    let (made, why) = &found.blocked[0];
    assert!(!made && !why.is_empty());
    assert!(found.blocked[1..].iter().all(|(made, _)| *made));
}

fn skillasm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_skillasm")).args(args).output().expect("run skillasm")
}

#[test]
fn the_command_refuses_bad_flags_and_explains_what_cannot_be_sequenced() {
    let out = skillasm(&["sequence", "programs/radio.asm", "--top", "0"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--top 0"));
    let out = skillasm(&["sequence", "programs/radio.asm", "--top", "4", "--candidates", "2"]);
    assert_eq!(out.status.code(), Some(1));
    let out = skillasm(&["sequence", "tests/data/sequence/no_insert.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no `P.I` step"));
    let out = skillasm(&["sequence", "tests/data/sequence/stuck.asm"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("step 1 (`speaker.base into case.speaker_slot`) cannot be made in any order"), "{err}");
    assert!(err.contains("no stable plane of `case` turns it up"), "{err}");
    // --write never overwrites, and never writes over an input.
    let out = skillasm(&["sequence", "programs/radio.asm", "--write", "programs/radio.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("an input of this run"));
}

#[test]
fn the_written_sequence_checks_from_another_folder() {
    let dir = std::env::temp_dir().join(format!("skillasm_sequence_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let out_path = dir.join("best.asm");
    let _ = std::fs::remove_file(&out_path);
    let out = out_path.to_str().expect("utf-8 path");
    let run =
        skillasm(&["sequence", "tests/data/sequence/sideways.asm", "--top", "1", "--candidates", "1", "--write", out]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("1. 5 steps"), "{stdout}");
    assert!(stdout.contains("the program's own order: 4 steps, does not check"), "{stdout}");
    let written = std::fs::read_to_string(&out_path).expect("written");
    assert!(written.contains("part speaker : speaker   // the red part"), "{written}");
    let check = skillasm(&["check", out]);
    assert_eq!(check.status.code(), Some(0), "{}", String::from_utf8_lossy(&check.stderr));
    // A second --write to the same file is refused: it exists now.
    let again = skillasm(&["sequence", "tests/data/sequence/sideways.asm", "--candidates", "3", "--write", out]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("never overwritten"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[allow(dead_code)]
#[path = "../examples/gen_product.rs"]
mod gen_product;

#[test]
fn a_generated_product_of_twelve_parts_is_sequenced_and_what_is_printed_plans() {
    let dir = std::env::temp_dir().join(format!("skillasm_product_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let program = gen_product::write_product(&dir, 1).expect("written");
    let c = pipeline::check_file(&program);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let asm = c.assembly.as_ref().expect("checked");
    assert_eq!((asm.parts.len(), Product::of(asm).expect("a product").mates.len()), (12, 11));
    let best = dir.join("best.asm");
    let args = ["sequence", program.to_str().expect("utf-8"), "--top", "2", "--write", best.to_str().expect("utf-8")];
    let out = skillasm(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    // Both ranked sequences were planned feasible on the dry-run robot; the best, written,
    // checks and plans again.
    for rank in ["1. 11 steps, ", "2. 11 steps, "] {
        let line = stdout.lines().find(|l| l.starts_with(rank)).unwrap_or_else(|| panic!("{rank} in {stdout}"));
        assert!(line.contains(" s planned"), "{line}");
    }
    let text = std::fs::read_to_string(&best).expect("written");
    let planned = planned_s(best.to_str().expect("utf-8"), &text);
    assert!(planned > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_error_of_the_world_file_is_no_error_of_the_order_and_stops_sequence() {
    // E0005 in the world file (a part put down on a plane it cannot rest on) is not mended by
    // ordering the steps anew: neither `check` nor `sequence` proposes an order.
    let c = checked("tests/data/sequence/on_front.asm");
    let errors: Vec<_> = c.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.iter().any(|d| d.code.as_str() == "E0005"), "{errors:?}");
    assert!(errors.iter().all(|d| d.help.iter().all(|h| !h.contains("skillasm sequence"))), "{errors:?}");
    let out = skillasm(&["sequence", "tests/data/sequence/on_front.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn a_program_written_with_crlf_line_endings_keeps_them_when_sequenced() {
    let dir = std::env::temp_dir().join(format!("skillasm_crlf_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let source = std::fs::read_to_string("tests/data/sequence/sideways.asm").expect("readable");
    let crlf = dir.join("crlf.asm");
    let here = std::env::current_dir().expect("cwd");
    let text = source
        .replace("\"../../../parts/radio\"", &format!("\"{}\"", here.join("parts/radio").display()))
        .replace(
            "\"../../../programs/radio.world.yaml\"",
            &format!("\"{}\"", here.join("programs/radio.world.yaml").display()),
        )
        .replace('\n', "\r\n");
    std::fs::write(&crlf, text).expect("written");
    let out = dir.join("out.asm");
    let _ = std::fs::remove_file(&out);
    let run = skillasm(&[
        "sequence",
        crlf.to_str().expect("utf-8"),
        "--top",
        "1",
        "--candidates",
        "1",
        "--write",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let written = std::fs::read(&out).expect("written");
    let lf = written.iter().filter(|b| **b == b'\n').count();
    let crlf_count = written.windows(2).filter(|w| w == b"\r\n").count();
    assert_eq!(lf, crlf_count, "{}", String::from_utf8_lossy(&written));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_names_another_order_when_a_step_is_not_feasible() {
    let out = skillasm(&["plan", "tests/data/plan/out_of_reach.asm"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("help: another order of these steps passes every rule: P.I "), "{stderr}");
    assert!(stderr.contains("`skillasm sequence tests/data/plan/out_of_reach.asm` plans the best orders"), "{stderr}");
}
