//! The `skillasm` binary: exit codes, output streams and the graph output, as users see them.

use std::path::Path;
use std::process::{Command, Output};

fn skillasm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillasm")).args(args).output().expect("run skillasm")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Compares with a golden file, or rewrites it when UPDATE_EXPECT is set.
fn golden(path: &str, actual: &str) {
    let path = Path::new(path);
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        std::fs::write(path, actual).expect("write golden file");
        return;
    }
    let want = std::fs::read_to_string(path).unwrap_or_default();
    assert_eq!(want, actual, "{} differs (UPDATE_EXPECT=1 refreshes it)", path.display());
}

#[test]
fn check_of_the_radio_succeeds_with_a_summary() {
    let out = skillasm(&["check", "programs/radio.asm"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "programs/radio.asm: ok: assembly `radio` with 5 parts, 6 steps, tree depth 3\n");
    assert!(out.stderr.is_empty());
}

#[test]
fn check_of_a_wrong_program_fails_with_diagnostics_on_stderr() {
    let out = skillasm(&["check", "tests/data/check/err/r6_sideways.asm"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.starts_with("error[E0006]: `body.top_slot` faces sideways while `body` rests on `Back`"),
        "{stderr}"
    );
    assert!(stderr.ends_with("error: `tests/data/check/err/r6_sideways.asm` has 1 error\n"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn warnings_do_not_fail_the_check() {
    let out = skillasm(&["check", "tests/data/check/ok/warnings.asm"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(text(&out.stdout).ends_with("tree depth 3, 6 warnings\n"), "{}", text(&out.stdout));
    assert!(text(&out.stderr).contains("warning[W0001]"));
}

#[test]
fn json_goes_to_stdout_with_the_same_exit_code() {
    let out = skillasm(&["check", "--format", "json", "tests/data/check/err/r6_sideways.asm"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v[0]["code"], "E0006");
    assert_eq!(v[0]["line"], 15);
    let clean = skillasm(&["check", "--format", "json", "programs/radio.asm"]);
    assert_eq!(clean.status.code(), Some(0));
    assert_eq!(text(&clean.stdout), "[]\n");
}

#[test]
fn graph_prints_the_tree_as_dot() {
    let out = skillasm(&["graph", "programs/radio.asm", "--format", "dot"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    golden("tests/data/graph/radio.dot", &text(&out.stdout));
    let outline = skillasm(&["graph", "programs/radio_seq2.asm", "--format", "text"]);
    golden("tests/data/graph/radio_seq2.txt", &text(&outline.stdout));
}

#[test]
fn graph_of_a_wrong_program_prints_diagnostics_only() {
    let out = skillasm(&["graph", "tests/data/check/err/r8_leftover_part.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(text(&out.stderr).contains("error[E0008]"));
}

#[test]
fn missing_files_and_unbuilt_commands_say_so() {
    let out = skillasm(&["check", "no/such/program.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("cannot read `no/such/program.asm`: it does not exist"),
        "{}",
        text(&out.stderr)
    );
    for command in ["run", "plan"] {
        let out = skillasm(&[command, "programs/radio.asm"]);
        assert_eq!(out.status.code(), Some(2));
        assert!(text(&out.stderr).contains("is not available in this version"), "{}", text(&out.stderr));
        let wrong = skillasm(&[command, "tests/data/check/err/r6_sideways.asm"]);
        assert_eq!(wrong.status.code(), Some(1), "{command} refuses a wrong program with its diagnostics");
        assert!(text(&wrong.stderr).contains("error[E0006]"));
    }
}

#[test]
fn help_explains_the_commands() {
    let out = skillasm(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out.stdout);
    for word in ["check", "graph", "plan", "run", "Exit codes"] {
        assert!(help.contains(word), "{help}");
    }
}

#[test]
fn robot_check_prints_the_builtin_chain() {
    let out = skillasm(&["robot", "check"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
    golden("tests/data/robot/builtin_check.txt", &text(&out.stdout));
}

#[test]
fn robot_check_takes_foreign_robots_and_refuses_broken_ones() {
    for robot in
        ["tests/data/robot/ok/six_axis.yaml", "tests/data/robot/ok/skewed.yaml", "robots/default/robot_sdh.yaml"]
    {
        let out = skillasm(&["robot", "check", "--robot", robot]);
        assert_eq!(out.status.code(), Some(0), "{robot}: {}", text(&out.stderr));
        assert!(text(&out.stdout).contains("whole-body chain"));
    }
    let with_packages = skillasm(&[
        "robot",
        "check",
        "--robot",
        "tests/data/robot/pkg/demo_arm/robot.yaml",
        "--package-path",
        "tests/data/robot/packages",
    ]);
    assert_eq!(with_packages.status.code(), Some(0), "{}", text(&with_packages.stderr));
    let broken = skillasm(&["robot", "check", "--robot", "tests/data/robot/err/cycle.yaml"]);
    assert_eq!(broken.status.code(), Some(1));
    assert!(text(&broken.stderr).contains("error[E0202]: joints `j2`, `j3` form a cycle"), "{}", text(&broken.stderr));
    let missing = skillasm(&["robot", "check", "--robot", "no/such/robot.yaml"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(text(&missing.stderr).contains("cannot read the robot description"));
}

#[test]
fn robot_ik_reports_success_and_times() {
    for robot in ["tests/data/robot/ok/six_axis.yaml", "tests/data/robot/ok/skewed.yaml"] {
        let out = skillasm(&["robot", "ik", "--robot", robot, "--samples", "20", "--seed", "3"]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let stdout = text(&out.stdout);
        assert!(stdout.contains("arm only") && stdout.contains("whole body") && stdout.contains("success"), "{stdout}");
    }
    let arm_only = skillasm(&["robot", "ik", "--samples", "10", "--arm-only"]);
    assert_eq!(arm_only.status.code(), Some(0));
    assert!(!text(&arm_only.stdout).contains("whole body"));
    let bad = skillasm(&["robot", "ik", "--budget-ms=0"]);
    assert_eq!(bad.status.code(), Some(1));
}
