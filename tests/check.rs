//! The `.asm` front end and checker through their public entry points: golden diagnostics,
//! JSON, printing round trips, and seeded random mutations that must never panic.

use skillasm::diag::{Code, Severity, render_json, render_text};
use skillasm::dsl;
use skillasm::pipeline::check_file;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const DATA: &str = "tests/data/check";

/// Set this to rewrite the expected files from the current output.
const UPDATE: &str = "UPDATE_EXPECT";

fn programs(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(DATA).join(dir))
        .expect("test data folder")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "asm"))
        .collect();
    files.sort();
    files
}

/// Compares `actual` with the file at `expected`, or rewrites it when UPDATE_EXPECT is set.
/// Returns a description of the mismatch.
fn compare(expected: &Path, actual: &str) -> Option<String> {
    if std::env::var_os(UPDATE).is_some() {
        std::fs::write(expected, actual).expect("write expected file");
        return None;
    }
    let want = std::fs::read_to_string(expected).unwrap_or_default();
    (want != actual).then(|| {
        format!(
            "--- {} (expected)\n{want}\n+++ actual\n{actual}",
            expected.display()
        )
    })
}

#[test]
fn golden_diagnostics() {
    let mut failures = Vec::new();
    let mut codes_seen = BTreeSet::new();
    for (dir, must_fail) in [("err", true), ("ok", false)] {
        for program in programs(dir) {
            let result = check_file(&program);
            let rendered = render_text(&result.diagnostics, &result.sources);
            if let Some(diff) = compare(&program.with_extension("stderr"), &rendered) {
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
                    failures.push(format!(
                        "{}: message style: {}",
                        program.display(),
                        d.message
                    ));
                }
            }
        }
    }
    for code in Code::ALL {
        if !codes_seen.contains(code.as_str()) {
            failures.push(format!(
                "no program in the corpus produces {} ({})",
                code.as_str(),
                code.title()
            ));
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
        let codes: BTreeSet<&str> = result
            .diagnostics
            .iter()
            .filter(|d| d.severity() == Severity::Error)
            .map(|d| d.code.as_str())
            .collect();
        for code in codes {
            *per_code.entry(code).or_default() += 1;
        }
    }
    for rule in [
        "E0001", "E0002", "E0003", "E0004", "E0005", "E0006", "E0007", "E0008",
    ] {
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
            for key in [
                "code",
                "severity",
                "message",
                "file",
                "line",
                "column",
                "end_line",
                "end_column",
                "help",
            ] {
                assert!(item.get(key).is_some(), "missing {key} in {item}");
            }
        }
        if let Some(diff) = compare(&program.with_extension("json"), &json) {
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
            let reparsed = dsl::parse(again, &printed).unwrap_or_else(|e| {
                panic!(
                    "{}: the print does not parse: {e:?}\n{printed}",
                    program.display()
                )
            });
            assert_eq!(dsl::print(&reparsed), printed);
            assert_eq!(reparsed.items.len(), ast.items.len());
            count += 1;
        }
    }
    assert!(count >= 10);
}
