//! The `skillasm` binary: exit codes, output streams and the graph output, as users see them.

use std::path::Path;
use std::process::{Command, Output};

mod golden;

fn skillasm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillasm")).args(args).output().expect("run skillasm")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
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
    golden::check("tests/data/graph/radio.dot", &text(&out.stdout));
    let outline = skillasm(&["graph", "programs/radio_seq2.asm", "--format", "text"]);
    golden::check("tests/data/graph/radio_seq2.txt", &text(&outline.stdout));
}

#[test]
fn graph_of_a_wrong_program_prints_diagnostics_only() {
    let out = skillasm(&["graph", "tests/data/check/err/r8_leftover_part.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(text(&out.stderr).contains("error[E0008]"));
}

#[test]
fn missing_files_and_wrong_programs_are_refused() {
    let out = skillasm(&["check", "no/such/program.asm"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("cannot read `no/such/program.asm`: it does not exist"),
        "{}",
        text(&out.stderr)
    );
    for command in ["run", "plan"] {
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
    golden::check("tests/data/robot/builtin_check.txt", &text(&out.stdout));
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

/// A folder of its own under cargo's scratch space for a test's files.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

#[test]
fn robot_reach_maps_the_space_around_the_robot() {
    let dir = scratch("robot_reach");
    let (csv, svg) = (dir.join("map.csv"), dir.join("map.svg"));
    let out = skillasm(&[
        "robot",
        "reach",
        "--voxel",
        "0.4",
        "--poses",
        "20",
        "--seed",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    for part in ["5 x 5 x 7 = 175 voxels of 0.4 m, 20 poses per sphere", "max index", "above 50 %", "wall time"] {
        assert!(stdout.contains(part), "{stdout}");
    }
    let table = std::fs::read_to_string(&csv).expect("the CSV is written");
    let mut lines = table.lines();
    assert_eq!(lines.next(), Some("x_m,y_m,z_m,reachable,total,index,beyond_reach"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|f| f.parse().expect("a number")).collect()).collect();
    assert_eq!(rows.len(), 175);
    let at = |x: f64, y: f64, z: f64| {
        rows.iter()
            .find(|r| (r[0] - x).abs() < 1e-6 && (r[1] - y).abs() < 1e-6 && (r[2] - z).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no voxel at ({x}, {y}, {z})"))
    };
    // Beside the shoulder (0.2, 0, 0.86): reachable. Over 2 m from it: not, and skipped.
    let near = at(0.4, 0.0, 1.0);
    assert!(near[3] > 0.0 && near[4] == 20.0 && near[5] > 0.0, "{near:?}");
    let far = at(-0.8, -0.8, 2.6);
    assert_eq!((far[3], far[5], far[6]), (0.0, 0.0, 1.0));
    assert!(rows.iter().all(|r| (0.0..=1.0).contains(&r[5]) && (r[5] - r[3] / r[4]).abs() < 1e-4));
    let drawing = std::fs::read_to_string(&svg).expect("the SVG is written");
    assert!(drawing.starts_with("<svg ") && drawing.trim_end().ends_with("</svg>"));
}

#[test]
fn robot_reach_refuses_bad_values_and_its_own_inputs() {
    for (args, message) in [
        (&["--voxel", "0"][..], "`--voxel` must be a positive length"),
        (&["--voxel", "NaN"], "`--voxel` must be a positive length"),
        (&["--voxel", "-0.1"], "`--voxel` must be a positive length"),
        (&["--poses", "0"], "`--poses` must be 1 to"),
        (&["--attempts", "0"], "`--attempts` must be at least 1"),
        (&["--height", "inf"], "`--height` must be a height"),
        (&["--height", "3.1", "--voxel", "0.5"], "the height 3.1 m is outside the map"),
        (&["--world", "no/such/world.yaml"], "cannot read the world file"),
    ] {
        let out = skillasm(&[&["robot", "reach"][..], args].concat());
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = text(&out.stderr);
        assert!(stderr.starts_with("error") && stderr.contains(message), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty() && !stderr.contains("panicked"));
    }
    // Copies, so that a broken check could only clobber scratch files.
    let dir = scratch("robot_reach_inputs");
    for file in ["six_axis.yaml", "six_axis.urdf"] {
        std::fs::copy(Path::new("tests/data/robot/ok").join(file), dir.join(file)).expect("copy");
    }
    std::fs::copy("programs/radio.world.yaml", dir.join("world.yaml")).expect("copy");
    let robot = dir.join("six_axis.yaml");
    for (flag, target) in [("--csv", "six_axis.yaml"), ("--svg", "six_axis.urdf"), ("--csv", "world.yaml")] {
        let target = dir.join(target);
        let before = std::fs::read(&target).unwrap();
        let out = skillasm(&[
            "robot",
            "reach",
            "--robot",
            robot.to_str().unwrap(),
            "--world",
            dir.join("world.yaml").to_str().unwrap(),
            flag,
            target.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(1), "{flag} {}", target.display());
        assert!(text(&out.stderr).contains("an input of this run"), "{}", text(&out.stderr));
        assert_eq!(std::fs::read(&target).unwrap(), before, "{} was written over", target.display());
    }
    let same = dir.join("map.out");
    let out = skillasm(&["robot", "reach", "--csv", same.to_str().unwrap(), "--svg", same.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("both name"), "{}", text(&out.stderr));
    assert!(!same.exists());
}

#[test]
fn grasps_explains_a_step_and_matches_its_golden_file() {
    let out = skillasm(&["grasps", "programs/radio.asm", "--step", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    for expected in [
        "task-constraint planes T",
        "speaker.Bottom",
        "grasps ranked by P(C=1|u,t)",
        "chosen: grasp 5",
        "platform locations (Alg. 2",
    ] {
        assert!(stdout.contains(expected), "no `{expected}` in\n{stdout}");
    }
    golden::check("tests/data/grasp/radio_step2.txt", &stdout);
}

#[test]
fn grasps_fails_with_the_reasons_when_no_grasp_works() {
    let out = skillasm(&["grasps", "tests/data/grasp/upside_down.asm", "--step", "2"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("no grasp has valid configurations at both poses"), "{stdout}");
    assert_eq!(stdout.matches("no valid configuration at the pick pose").count(), 4, "{stdout}");
    assert!(text(&out.stderr).contains("error: no grasp works for step 2 of `tests/data/grasp/upside_down.asm`"));
    golden::check("tests/data/grasp/upside_down_step2.txt", &stdout);
}

#[test]
fn grasps_refuses_bad_steps_and_wrong_programs() {
    let out = skillasm(&["grasps", "programs/radio.asm", "--step", "9"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("`programs/radio.asm` has steps 1 to 6"), "{}", text(&out.stderr));
    let out = skillasm(&["grasps", "programs/radio.asm", "--epsilon", "NaN"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("`--epsilon` must be"));
    // A step whose part has no grasps: the checker's error names the step and the part file.
    let out = skillasm(&["grasps", "tests/data/check/err/r7_no_grasps.asm"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("error[E0007]") && stderr.contains("slab.yaml"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn graph_hsm_draws_the_compiled_machines() {
    let out = skillasm(&["graph", "programs/radio.asm", "--hsm", "--format", "text"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    golden::check("tests/data/graph/radio_hsm.txt", &text(&out.stdout));
    let dot = skillasm(&["graph", "programs/radio.asm", "--hsm"]);
    assert_eq!(dot.status.code(), Some(0));
    let dot = text(&dot.stdout);
    assert!(dot.starts_with("digraph hsm {") && dot.trim_end().ends_with('}'), "{dot}");
    assert_eq!(dot.matches("label=\"step ").count(), 6, "one cluster per step: {dot}");
    assert!(dot.contains("style=dashed"), "recoveries are drawn: {dot}");
}

#[test]
fn plan_finds_every_step_of_the_radio_feasible() {
    let out = skillasm(&["plan", "programs/radio.asm"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert_eq!(stdout.matches(": feasible, ").count(), 6, "{stdout}");
    assert_eq!(stdout.matches("P(C) = ").count(), 6, "a grasp per step: {stdout}");
    assert_eq!(stdout.matches("  platform: pick from (x ").count(), 6, "{stdout}");
    assert!(stdout.contains("programs/radio.asm: all 6 steps feasible; estimated "), "{stdout}");
}

#[test]
fn plan_of_an_infeasible_variant_names_the_failing_state_and_exits_2() {
    // knob_l lies 1.2 m from every edge of a deep table.
    let out = skillasm(&["plan", "tests/data/plan/out_of_reach.asm"]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(out.status.code(), Some(2), "{stdout}{stderr}");
    assert_eq!(stdout.matches(": feasible, ").count(), 3, "steps 1 to 3 still are: {stdout}");
    assert!(stdout.contains("step 4 P.I knob_l.shaft into front.hole_l -> front_l: not feasible"), "{stdout}");
    assert!(stdout.contains("step 4 P.I knob_l > PlanPlatformLocations: no grasp of `knob_l`"), "{stdout}");
    assert!(stdout.contains("no IK solution"), "{stdout}");
    assert!(stderr.contains("error: step 4 of `tests/data/plan/out_of_reach.asm` is not feasible"), "{stderr}");
    assert!(stderr.contains("skillasm grasps tests/data/plan/out_of_reach.asm --step 4"), "{stderr}");
    // A hood 1 cm over the speaker: the fingers hit it, and the message says so.
    let out = skillasm(&["plan", "tests/data/plan/covered.asm"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("step 2 P.I speaker > PlanPlatformLocations: no grasp of `speaker`"), "{stdout}");
    assert!(stdout.contains("with `obstacle 1`"), "the hood is named: {stdout}");
}

#[test]
fn run_completes_the_radio_and_writes_its_trace_and_report_where_asked() {
    let dir = scratch("run_radio");
    let trace = dir.join("run.jsonl");
    let report = dir.join("run.html");
    let out = skillasm(&[
        "run",
        "programs/radio.asm",
        "--seed",
        "1",
        "--trace",
        trace.to_str().expect("utf-8"),
        "--report",
        report.to_str().expect("utf-8"),
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.starts_with("run of radio: succeeded\n  seed 1, mode coordinated, faults none\n"), "{stdout}");
    assert!(stdout.contains(" s moving), platform traverse "), "{stdout}");
    for step in ["1  P.R case rest Back", "6  P.I panel.back into body.top_slot -> radio"] {
        assert!(stdout.contains(step), "{stdout}");
    }
    for part in ["case ", "speaker ", "front ", "knob_l ", "knob_r "] {
        assert!(stdout.lines().any(|l| l.starts_with(part) && l.contains("radio")), "{part} is in the radio: {stdout}");
    }
    let lines = std::fs::read_to_string(&trace).expect("the trace is written");
    assert!(lines.lines().next().is_some_and(|l| l.contains("\"kind\":\"start\"")));
    assert!(lines.lines().last().is_some_and(|l| l.contains("\"kind\":\"end\"") && l.contains("succeeded")));
    let html = std::fs::read_to_string(&report).expect("the report is written");
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<svg"), "a page with drawings");
    // How far the simulation ran ahead of real time, on standard error (it differs from run to
    // run): the simulated total as stdout gives it, and a factor.
    let stderr = text(&out.stderr);
    let total = stdout.lines().find_map(|l| l.trim().strip_prefix("total time ")).and_then(|t| t.split(' ').next());
    let total = total.expect("a total time");
    assert!(stderr.contains(&format!("simulated {total} s in ")) && stderr.contains("x real time"), "{stderr}");
    // The same seed gives the same run.
    let again = skillasm(&["run", "programs/radio.asm", "--seed", "1"]);
    assert_eq!(
        text(&again.stdout),
        stdout
            .replace(&format!("trace: {}\n", trace.display()), "")
            .replace(&format!("report: {}\n", report.display()), "")
    );
}

#[test]
fn run_refuses_to_write_over_its_inputs_and_bad_faults() {
    let out = skillasm(&["run", "programs/radio.asm", "--trace", "programs/radio.world.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("would write over `programs/radio.world.yaml`, an input of this run"),
        "{}",
        text(&out.stderr)
    );
    let out = skillasm(&["run", "programs/radio.asm", "--faults", "grasp_slip=2"]);
    assert_eq!(out.status.code(), Some(1));
    // A flag's bad value is drawn on the command line, the flag and its value underlined.
    let stderr = text(&out.stderr);
    assert!(stderr.starts_with("error[E0301]: `--faults grasp_slip=2`"), "{stderr}");
    assert!(stderr.contains(" --> <command line>:1:33\n"), "{stderr}");
    assert!(stderr.contains("1 | skillasm run programs/radio.asm --faults grasp_slip=2\n"), "{stderr}");
    assert!(stderr.contains(&format!("  | {}{}\n", " ".repeat(32), "^".repeat(21))), "{stderr}");
    let quoted = skillasm(&["robot", "reach", "--voxel=-2", "--poses", "5"]);
    let stderr = text(&quoted.stderr);
    assert!(stderr.contains("1 | skillasm robot reach --voxel=-2 --poses 5\n"), "{stderr}");
    assert!(stderr.contains(&format!("  | {}{}\n", " ".repeat(21), "^".repeat(10))), "{stderr}");
}

#[test]
fn outputs_never_go_over_meshes_or_hard_links_and_need_their_folder() {
    // A copy of the duck program, so that a regression writes over the copy.
    let dir = scratch("outputs_over_inputs");
    for sub in ["programs", "parts/objects", "parts/radio"] {
        std::fs::create_dir_all(dir.join(sub)).expect("folders");
    }
    for file in ["programs/duck.asm", "programs/duck.world.yaml", "parts/objects/duck.obj"] {
        std::fs::copy(file, dir.join(file)).expect("copy");
    }
    for entry in std::fs::read_dir("parts/radio").expect("library") {
        let path = entry.expect("entry").path();
        std::fs::copy(&path, dir.join("parts/radio").join(path.file_name().expect("name"))).expect("copy");
    }
    let program = dir.join("programs/duck.asm");
    let mesh = dir.join("parts/objects/duck.obj");
    let before = std::fs::read(&mesh).expect("mesh");
    let path = |p: &Path| p.to_str().expect("utf-8").to_string();
    let out = skillasm(&["run", &path(&program), "--trace", &path(&mesh)]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("duck.obj`, an input of this run"), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&mesh).expect("mesh"), before, "the mesh is untouched");
    // A hard link to the program is the program.
    let link = dir.join("hard.asm");
    let _ = std::fs::remove_file(&link);
    std::fs::hard_link(&program, &link).expect("hard link");
    let out = skillasm(&["run", &path(&program), "--report", &path(&link)]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("duck.asm`, an input of this run"), "{}", text(&out.stderr));
    // A report into a folder that does not exist is refused before the run, not after it.
    let missing = dir.join("no/such/folder/run.html");
    let out = skillasm(&["run", &path(&program), "--report", &path(&missing)]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("does not exist"), "{}", text(&out.stderr));
    assert!(text(&out.stdout).is_empty(), "nothing ran: {}", text(&out.stdout));
    // The experiment's two outputs spelled differently are still one file.
    let out = skillasm(&["experiment", "closed-loop", "--trials", "1", "--csv", "./same", "--svg", "same"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("name the same file"), "{}", text(&out.stderr));
}

#[test]
fn bad_arguments_are_refused_with_exit_1_and_say_what_to_change() {
    for (args, says) in [
        (&["run", "programs/radio.asm", "--seed", "-1"][..], "unexpected argument"),
        (&["run", "programs/radio.asm", "--faults", "grasp_slip=0.1,grasp_slip=0.9"], "`grasp_slip` is given twice"),
        (&["grasps", "programs/radio.asm", "--samples", "0"], "`--samples 0`"),
        (&["robot", "ik", "--samples", "0"], "`--samples` must be at least 1"),
        (&["robot", "check", "--robot", "robots/default/robot.urdf"], "is a URDF; a robot is named by its YAML"),
        (&["robot", "check", "--robot", "robots/default/robot.yaml", "--package-path", "no/such"], "is not a folder"),
        (&["grasp-unknown", "--object", "parts/objects/duck.obj", "--sensors", "head,head"], "names `head` twice"),
        (&["grasp-unknown", "--object", "parts/objects/duck.obj", "--approach", "side"], "possible values: top, any"),
        (&["experiment", "closed-loop", "--trials", "1", "--survey=-0.01"], "`--survey -0.01` must be a length"),
        (&["run", "programs/radio.asm", "--survey", "inf"], "`--survey inf` must be a length"),
        (&["experiment", "closed-loop", "--trials", "1", "--survey", "NaN"], "`--survey NaN` must be a length"),
    ] {
        let out = skillasm(args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    let out = skillasm(&["grasps", "programs/duck.asm"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(text(&out.stdout).contains("has no P.R or P.I step"), "{}", text(&out.stdout));
}

#[test]
fn a_robot_starting_in_collision_is_refused_naming_the_world_file() {
    for command in ["plan", "run"] {
        let out = skillasm(&[command, "tests/data/plan/robot_in_table.asm"]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{command}: {stderr}");
        assert!(
            stderr.contains("the robot starts in collision (link `base_link` touches `table`)")
                && stderr.contains("tests/data/plan/robot_in_table.world.yaml"),
            "{command}: {stderr}"
        );
    }
}

#[test]
fn a_program_saved_with_a_byte_order_mark_checks() {
    let here = std::env::current_dir().expect("cwd");
    let radio = std::fs::read_to_string("programs/radio.asm").expect("radio");
    let radio = radio
        .replace("\"../parts/radio\"", &format!("{:?}", here.join("parts/radio")))
        .replace("\"radio.world.yaml\"", &format!("{:?}", here.join("programs/radio.world.yaml")));
    let file = scratch("bom").join("radio.asm");
    std::fs::write(&file, [&[0xEF, 0xBB, 0xBF][..], radio.as_bytes()].concat()).expect("write");
    let out = skillasm(&["check", file.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn a_device_or_a_pipe_is_not_read_as_a_program() {
    let out = skillasm(&["check", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read `/dev/zero`: it is not a regular file"), "{}", text(&out.stderr));
}

#[test]
fn ctrl_c_stops_the_run_and_keeps_the_trace_so_far() {
    let dir = scratch("run_interrupted");
    let trace = dir.join("cut.jsonl");
    let child = Command::new(env!("CARGO_BIN_EXE_skillasm"))
        .args(["run", "programs/radio.asm", "--trace", trace.to_str().expect("utf-8")])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start skillasm");
    // Wait until the run is under way (its trace has begun), then interrupt it.
    let began = std::time::Instant::now();
    while std::fs::metadata(&trace).map_or(true, |m| m.len() == 0) {
        assert!(began.elapsed() < std::time::Duration::from_secs(60), "the trace never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill");
    assert!(killed.success());
    let out = child.wait_with_output().expect("skillasm ends");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{}{stderr}", text(&out.stdout));
    assert!(stderr.contains("stopped: the robot was halted; the trace holds everything up to here"), "{stderr}");
    let lines = std::fs::read_to_string(&trace).expect("the trace is kept");
    let last = lines.lines().last().expect("a line");
    assert!(last.contains("\"kind\":\"end\"") && last.contains("\"interrupted\":true"), "{last}");
}

/// How [`egg_obj`] writes its egg.
#[derive(Clone, Copy, PartialEq)]
enum Egg {
    Closed,
    Open,
    AsShipped,
}

/// The midpoint of the 0-based vertices `a` and `b` of the OBJ text so far, as `x y z`.
fn midpoint(text: &str, a: usize, b: usize) -> String {
    let vertices: Vec<Vec<f64>> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| l.split_whitespace().map(|x| x.parse().expect("a number")).collect())
        .collect();
    (0..3).map(|k| (0.5 * (vertices[a][k] + vertices[b][k])).to_string()).collect::<Vec<_>>().join(" ")
}

/// An egg-like closed mesh (an ellipsoid of revolution) as an OBJ file: 1.2 x 1.2 x 3 units.
fn egg_obj(path: &Path, shipped: Egg) {
    use std::fmt::Write as _;
    let (around, up) = (24usize, 16usize);
    let mut text = String::from("v 0 0 -1.5\n");
    for i in 1..up {
        let phi = std::f64::consts::PI * i as f64 / up as f64;
        for j in 0..around {
            let theta = std::f64::consts::TAU * j as f64 / around as f64;
            // As shipped, on a grid of 1/1024 (exact in the f32 an OBJ reader keeps), so that
            // a corner at the middle of an edge lies exactly on it: a true zero-area sliver.
            let grid = |x: f64| if shipped == Egg::AsShipped { (x * 1024.0).round() / 1024.0 } else { x };
            let _ = writeln!(
                text,
                "v {} {} {}",
                grid(0.6 * phi.sin() * theta.cos()),
                grid(0.6 * phi.sin() * theta.sin()),
                grid(-1.5 * phi.cos())
            );
        }
    }
    let top = 1 + (up - 1) * around;
    let _ = writeln!(text, "v 0 0 1.5");
    let ring = |i: usize, j: usize| 1 + (i - 1) * around + j % around;
    let mut faces = Vec::new();
    for j in 0..around {
        faces.push([0, ring(1, j + 1), ring(1, j)]);
    }
    for i in 1..up - 1 {
        for j in 0..around {
            faces.push([ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)]);
            faces.push([ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)]);
        }
    }
    for j in 0..around {
        faces.push([ring(up - 1, j), ring(up - 1, j + 1), top]);
    }
    match shipped {
        // The whole top fan gone: an opening of 24 edges, too big to close.
        Egg::Open => faces.truncate(faces.len() - around),
        // As meshes are shipped: three triangles of the top fan missing (a hole of 5 edges), a
        // face given twice, a triangle that repeats a corner, and a T-junction: one face of the
        // middle band split at the middle of its first edge, the gap filled by a sliver.
        Egg::AsShipped => {
            faces.truncate(faces.len() - 3);
            faces.push(faces[40]);
            faces.push([5, 5, 6]);
            let [a, b, c] = faces[60];
            let m = top + 1;
            let _ = writeln!(text, "v {}", midpoint(&text, a, b));
            faces[60] = [a, m, c];
            faces.push([m, b, c]);
            faces.push([a, b, m]);
        }
        Egg::Closed => {}
    }
    for [a, b, c] in faces {
        let _ = writeln!(text, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    std::fs::write(path, text).expect("write the mesh");
}

#[test]
fn grasp_unknown_lets_an_object_come_to_rest_and_answers_in_the_files_frame() {
    // A 2 x 2 x 10 cm stick leaning 20 degrees on an edge of its end falls over when let go;
    // it is grasped as it lies, and the JSON's contacts are on the stick as the file has it.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("grasp_unknown_rest");
    std::fs::create_dir_all(&dir).unwrap();
    let (h, lean) = ([0.01, 0.01, 0.05], 20f64.to_radians());
    let lean_point = |[x, y, z]: [f64; 3]| [x, y * lean.cos() - z * lean.sin(), y * lean.sin() + z * lean.cos()];
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let pick = |bit: usize, e: f64| if k & bit == 0 { -e } else { e };
            lean_point([pick(1, h[0]), pick(2, h[1]), pick(4, h[2])])
        })
        .collect();
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut obj: String = corners.iter().map(|[x, y, z]| format!("v {x} {y} {z}\n")).collect();
    obj.extend(faces.iter().map(|[a, b, c]| format!("f {} {} {}\n", a + 1, b + 1, c + 1)));
    let stick = dir.join("stick.obj");
    std::fs::write(&stick, obj).unwrap();
    let out = skillasm(&["grasp-unknown", "--object", stick.to_str().unwrap(), "--json"]);
    let stderr = text(&out.stderr);
    assert!(stderr.contains("does not stand as its file has it") && stderr.contains("turned"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    // Back from the scaled frame (largest side 12 cm, footprint centred, standing on z = 0) to
    // the file's, then unleaned: on the stick's surface.
    let (lo, hi) = corners.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(mut lo, mut hi), c| {
        for i in 0..3 {
            lo[i] = lo[i].min(c[i]);
            hi[i] = hi[i].max(c[i]);
        }
        (lo, hi)
    });
    let scale = 0.12 / (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
    let origin = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]];
    for c in value["contacts"].as_array().expect("contacts") {
        let p: Vec<f64> = (0..3).map(|i| c[i].as_f64().unwrap() / scale + origin[i]).collect();
        let (x, y, z) = (p[0], p[1] * lean.cos() + p[2] * lean.sin(), -p[1] * lean.sin() + p[2] * lean.cos());
        let outside = [x.abs() - h[0], y.abs() - h[1], z.abs() - h[2]];
        let off = outside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(off.abs() < 0.003, "contact {p:?} is {off} m off the stick's surface");
    }
}

#[test]
fn grasp_unknown_finds_and_checks_a_grasp_on_an_object_nobody_described() {
    let dir = scratch("grasp_unknown");
    let egg = dir.join("egg.obj");
    egg_obj(&egg, Egg::Closed);
    let path = egg.to_str().expect("utf-8");
    let page = dir.join("egg.html");
    let out = skillasm(&["grasp-unknown", "--object", path, "--report", page.to_str().expect("utf-8")]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("scaled to 0.12 m, seen in 8 views (head,hand)"), "{stdout}");
    let html = std::fs::read_to_string(&page).expect("the report is written");
    assert!(html.starts_with("<!DOCTYPE html>") && html.matches("<svg").count() == 4, "four slices");
    // The report never goes over the mesh.
    let over = skillasm(&["grasp-unknown", "--object", path, "--report", path]);
    assert_eq!(over.status.code(), Some(1));
    assert!(text(&over.stderr).contains("would write over the object's mesh"), "{}", text(&over.stderr));
    assert!(stdout.contains("oracle on the true shape (a prediction): success with precision"), "{stdout}");
    // Judged on physics: closed with the built-in gripper's 20 N, it rises the 10 cm.
    assert!(stdout.contains("physics (closed, lifted 10 cm, held 2 s): success"), "{stdout}");
    let json = skillasm(&["grasp-unknown", "--object", path, "--json"]);
    assert_eq!(json.status.code(), Some(0));
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).expect("JSON on stdout");
    let p = value["p_success"].as_f64().expect("P(S)");
    assert!(p > 0.5 && p <= 1.0, "{value}");
    assert_eq!(value["contacts"].as_array().map(Vec::len), Some(2));
    // The contacts lie on the egg (12 cm tall, 4.8 cm wide, standing on z = 0 of its frame).
    for c in value["contacts"].as_array().expect("contacts") {
        let (x, y, z) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap(), c[2].as_f64().unwrap());
        let on = (x * x + y * y) / 0.024f64.powi(2) + ((z - 0.06) / 0.06).powi(2);
        assert!((on - 1.0).abs() < 0.25, "contact ({x}, {y}, {z}) is off the surface: {on}");
    }
    assert_eq!(value["oracle"]["verdict"], "success with precision");
    assert!(value["physics"]["outcome"].as_str().is_some_and(|o| o.starts_with("success")), "{value}");
    let rose = value["physics"]["rose_m"].as_f64().expect("how far it rose");
    assert!(rose > 0.09 && rose < 0.101, "{value}");
    // Searched over every approach too, the egg is grasped and held.
    let any = skillasm(&["grasp-unknown", "--object", path, "--json", "--approach", "any"]);
    assert_eq!(any.status.code(), Some(0), "{}", text(&any.stderr));
    let value: serde_json::Value = serde_json::from_slice(&any.stdout).expect("JSON on stdout");
    assert!(value["physics"]["outcome"].as_str().is_some_and(|o| o.starts_with("success")), "{value}");
}

#[test]
fn a_mesh_as_vendors_ship_it_is_mended_said_and_grasped() {
    let dir = scratch("grasp_unknown_shipped");
    let egg = dir.join("shipped.obj");
    egg_obj(&egg, Egg::AsShipped);
    let out = skillasm(&["grasp-unknown", "--object", egg.to_str().expect("utf-8")]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{}{stderr}", text(&out.stdout));
    for said in [
        "1 triangle that repeats a corner dropped",
        "1 zero-area sliver folded into its neighbour",
        "1 repeated triangle dropped",
        "1 small hole closed",
    ] {
        assert!(stderr.contains(said), "{said}: {stderr}");
    }
    assert!(text(&out.stdout).contains("physics (closed, lifted 10 cm, held 2 s): success"), "{}", text(&out.stdout));
}

#[test]
fn grasp_unknown_refuses_bad_objects_and_options() {
    let dir = scratch("grasp_unknown_bad");
    let open = dir.join("open.obj");
    egg_obj(&open, Egg::Open);
    let out = skillasm(&["grasp-unknown", "--object", open.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("the mesh is not closed: 24 edges belong to only one triangle"),
        "{}",
        text(&out.stderr)
    );
    // One triangle: mended into a closed surface (its hole fanned), but one around no space.
    let flat = dir.join("flat.obj");
    std::fs::write(&flat, "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n").unwrap();
    let out = skillasm(&["grasp-unknown", "--object", flat.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("encloses no volume"), "{}", text(&out.stderr));
    let out = skillasm(&["grasp-unknown", "--object", "no/such/mesh.stl"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read the object `no/such/mesh.stl`"), "{}", text(&out.stderr));
    let egg = dir.join("egg.obj");
    egg_obj(&egg, Egg::Closed);
    for (args, says) in [
        (vec!["--size", "0"], "`--size 0` must be a positive number"),
        (vec!["--sensors", "head,tail"], "the robot has no camera `tail`"),
        (vec!["--views", "0"], "`--views` must be at least 1"),
    ] {
        let mut all = vec!["grasp-unknown", "--object", egg.to_str().unwrap()];
        all.extend(args);
        let out = skillasm(&all);
        assert_eq!(out.status.code(), Some(1), "{all:?}");
        assert!(text(&out.stderr).contains(says), "{all:?}: {}", text(&out.stderr));
    }
    // A 12 x 12 x 1.2 cm slab is wider than the 10 cm opening across its top and too flat for
    // a pad beside it over the table: no grasp, exit 2, from any approach.
    let slab = dir.join("slab.obj");
    let (x, z) = (0.06, 0.012);
    let corners =
        [(-x, -x, 0.0), (x, -x, 0.0), (x, x, 0.0), (-x, x, 0.0), (-x, -x, z), (x, -x, z), (x, x, z), (-x, x, z)];
    let faces = [
        [1, 3, 2],
        [1, 4, 3],
        [5, 6, 7],
        [5, 7, 8],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 4, 8],
        [3, 8, 7],
        [4, 1, 5],
        [4, 5, 8],
    ];
    let mut obj: String = corners.iter().map(|(a, b, c)| format!("v {a} {b} {c}\n")).collect();
    obj.extend(faces.iter().map(|[a, b, c]| format!("f {a} {b} {c}\n")));
    std::fs::write(&slab, obj).expect("write the slab");
    for approach in ["top", "any"] {
        let out = skillasm(&["grasp-unknown", "--object", slab.to_str().unwrap(), "--approach", approach]);
        assert_eq!(out.status.code(), Some(2), "{approach}: {}", text(&out.stdout));
        assert!(text(&out.stderr).contains("no grasp found"), "{approach}: {}", text(&out.stderr));
    }
    // Too small to stand out of the table (under 1 cm): nothing to grasp, exit 2.
    let out = skillasm(&["grasp-unknown", "--object", egg.to_str().unwrap(), "--size", "0.008"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    assert!(text(&out.stderr).contains("nothing stands on the table"), "{}", text(&out.stderr));
}

#[test]
fn a_hand_camera_that_never_sees_the_roll_ends_the_grasp_motion_cleanly() {
    // The hand camera sees no farther than 10.5 cm: every scan on the way in is empty.
    let out = skillasm(&["run", "tests/data/plan/roll_short_sighted.asm"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("step 1 P.T roll > GraspMotionPhase: the hand camera lost the roll (5 scans in a row"),
        "{stderr}"
    );
    // Stopped where it failed: the roll untouched, standing where the world put it.
    assert!(text(&out.stdout).contains("roll  roll  0.850  0.100"), "{}", text(&out.stdout));
}

#[test]
fn a_roll_the_head_camera_cannot_see_ends_the_tracked_pick_cleanly() {
    let out = skillasm(&["run", "tests/data/plan/roll_hidden.asm"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(
            "step 1 P.T roll > EstimateObject: the head camera sees nothing standing where `roll` was detected"
        ),
        "{stderr}"
    );
}

#[test]
fn completions_and_man_pages_come_from_the_same_definition_as_help() {
    let bash = skillasm(&["completions", "bash"]);
    assert_eq!(bash.status.code(), Some(0), "{}", text(&bash.stderr));
    let script = text(&bash.stdout);
    for word in ["skillasm", "grasp-unknown", "--sequential", "closed-loop"] {
        assert!(script.contains(word), "the bash completion lacks `{word}`");
    }
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let out = skillasm(&["completions", shell]);
        assert_eq!(out.status.code(), Some(0), "{shell}: {}", text(&out.stderr));
        assert!(text(&out.stdout).contains("grasp-unknown"), "{shell}");
    }
    let unknown = skillasm(&["completions", "tcsh"]);
    assert_eq!(unknown.status.code(), Some(1));
    assert!(text(&unknown.stderr).contains("possible values"), "{}", text(&unknown.stderr));

    let page = skillasm(&["man"]);
    assert_eq!(page.status.code(), Some(0), "{}", text(&page.stderr));
    let roff = text(&page.stdout);
    assert!(roff.starts_with(".ie") || roff.contains(".TH skillasm"), "{roff}");
    assert!(roff.contains("grasp\\-unknown"), "the page lists the commands: {roff}");
    let reach = text(&skillasm(&["man", "robot", "reach"]).stdout);
    assert!(reach.contains(".TH skillasm-robot-reach 1  \"skillasm-robot-reach 0.1.0\""), "{reach}");
    assert!(reach.contains("\\-\\-voxel"), "{reach}");
    let wrong = skillasm(&["man", "robot", "fly"]);
    assert_eq!(wrong.status.code(), Some(1));
    assert!(text(&wrong.stderr).contains("`skillasm robot` has no command `fly`"), "{}", text(&wrong.stderr));
    assert!(text(&wrong.stderr).contains("check, ik, reach"), "{}", text(&wrong.stderr));
}

#[test]
fn color_is_a_choice_of_three_and_a_bad_one_is_a_usage_error() {
    let bad = skillasm(&["--color", "sometimes", "check", "programs/radio.asm"]);
    assert_eq!(bad.status.code(), Some(1));
    let stderr = text(&bad.stderr);
    for value in ["auto", "always", "never"] {
        assert!(stderr.contains(value), "{stderr}");
    }
    // Never: the same bytes as a pipe gets under auto (no terminal here).
    let never = skillasm(&["check", "tests/data/check/err/d01_duplicate_part.asm", "--color", "never"]);
    let auto = skillasm(&["check", "tests/data/check/err/d01_duplicate_part.asm"]);
    assert_eq!(never.status.code(), Some(1));
    assert_eq!(text(&never.stderr), text(&auto.stderr));
    assert!(!text(&never.stderr).contains('\u{1b}'), "no escape codes without colour");
    // Always: colour even into this pipe, and whatever NO_COLOR says; the same text under it.
    let always = Command::new(env!("CARGO_BIN_EXE_skillasm"))
        .args(["--color", "always", "check", "tests/data/check/err/d01_duplicate_part.asm"])
        .env("NO_COLOR", "1")
        .output()
        .expect("run skillasm");
    assert_eq!(always.status.code(), Some(1));
    let coloured = text(&always.stderr);
    assert!(coloured.contains("\u{1b}["), "{coloured}");
    let mut stripped = String::new();
    let mut chars = coloured.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            chars.by_ref().find(|c| c.is_ascii_alphabetic());
        } else {
            stripped.push(c);
        }
    }
    assert_eq!(stripped, text(&never.stderr));
}

#[test]
fn a_run_whose_insert_does_not_seat_exits_2_and_says_why_though_every_step_succeeded() {
    // The case's speaker slot is written 3.2 mm off its opening: the speaker goes in where
    // the opening's walls put it, 2 mm or more from the mate, and does not seat.
    let out = skillasm(&["run", "tests/data/run/off_slot.asm"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.starts_with("run of radio: succeeded\n"), "{stdout}");
    assert!(
        stdout.contains("\n  (the simulator saw an insert not seat: `speaker` did not seat in `case`: "),
        "{stdout}"
    );
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(
            "error: every step succeeded, but the product is not assembled: `speaker` did not seat in `case`: "
        ),
        "{stderr}"
    );
}
