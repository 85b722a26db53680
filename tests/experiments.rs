//! `skillasm experiment runs` and `experiment merge` (thesis section 3.9, figs. 3.24 to 3.27):
//! shards joined give byte for byte the table of one whole run; bad seeds, shards and tables
//! are refused with the place.

use std::path::PathBuf;
use std::process::{Command, Output};

fn skillasm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillasm")).args(args).output().expect("run skillasm")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skillasm_experiments_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

#[test]
fn three_shards_merged_are_byte_for_byte_the_table_of_one_run() {
    let dir = scratch("shards");
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_string();
    let programs = ["programs/radio_seq2.asm", "programs/radio_seq3.asm"];
    let whole =
        skillasm(&["experiment", "runs", programs[0], programs[1], "--seeds", "1,2", "--csv", &path("whole.csv")]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let stdout = String::from_utf8_lossy(&whole.stdout);
    assert!(stdout.contains("radio_seq2.asm") && stdout.contains("2/2"), "{stdout}");
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let csv = path(&format!("shard{i}.csv"));
        let out = skillasm(&[
            "experiment",
            "runs",
            programs[0],
            programs[1],
            "--seeds",
            "1,2",
            "--shard",
            &shard,
            "--csv",
            &csv,
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    }
    let merged = skillasm(&["experiment", "merge", &path("shard3.csv"), &path("shard1.csv"), &path("shard2.csv")]);
    assert_eq!(merged.status.code(), Some(0), "{}", stderr(&merged));
    let table = std::fs::read_to_string(path("whole.csv")).expect("written");
    assert_eq!(String::from_utf8_lossy(&merged.stdout), table);
    assert_eq!(table.lines().count(), 5);
    // A shard left out, or given twice, is refused.
    let out = skillasm(&["experiment", "merge", &path("shard1.csv"), &path("shard2.csv")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("a shard is missing"), "{}", stderr(&out));
    let out = skillasm(&["experiment", "merge", &path("shard1.csv"), &path("shard1.csv"), &path("shard2.csv")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("a shard given twice"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_shards_seeds_programs_and_tables_are_refused() {
    for (args, says) in [
        (vec!["--shard", "4/3"], "shard 4 of 3 does not exist"),
        (vec!["--shard", "0/3"], "shard 0 of 3 does not exist"),
        (vec!["--shard", "two"], "is not I/N"),
        (vec!["--seeds", "5-1"], "runs backwards"),
        (vec!["--seeds", "1,x"], "`x` is not a whole number"),
        (vec!["--seeds", "1,,2"], "an entry is empty"),
        (vec!["--seeds", "99999999999999999999"], "too large for a seed"),
        (vec!["--shard", "1/0"], "`--shard 1/1` is the whole run"),
    ] {
        let mut all = vec!["experiment", "runs", "programs/radio.asm"];
        all.extend(args);
        let out = skillasm(&all);
        assert_eq!(out.status.code(), Some(1), "{all:?}");
        assert!(stderr(&out).contains(says), "{all:?}: {}", stderr(&out));
    }
    // A program given where a world belongs is said to be one.
    let out =
        skillasm(&["experiment", "runs", "programs/radio_seq2.asm", "--world", "programs/radio.asm", "--seeds", "1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("is a `.asm` program, not a world file"), "{}", stderr(&out));
    // A program that does not check names its errors before any run.
    let out = skillasm(&["experiment", "runs", "tests/data/sequence/sideways.asm", "--seeds", "1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("E0006"), "{}", stderr(&out));
    // A table that is not one of `experiment runs`.
    let dir = scratch("bad");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "a,b\n1,2\n").expect("written");
    let out = skillasm(&["experiment", "merge", bad.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("line 1: the header is not"), "{}", stderr(&out));
    // Outputs never go over inputs, over a file a program reads, or over any file that is not
    // a table or a plot of these commands; the same program twice is refused.
    for args in [
        vec!["programs/radio.asm", "--csv", "programs/radio.asm"],
        vec!["programs/radio.asm", "--svg", "programs/radio.world.yaml"],
        vec!["programs/radio.asm", "--csv", "parts/radio/knob.yaml"],
        vec!["programs/radio.asm", "./programs/radio.asm"],
        vec!["programs/radio.asm", "--csv", "programs"],
    ] {
        let mut all = vec!["experiment", "runs"];
        all.extend(&args);
        let out = skillasm(&all);
        assert_eq!(out.status.code(), Some(1), "{all:?}: {}", stderr(&out));
    }
    let out = skillasm(&["experiment", "merge", bad.to_str().expect("utf-8"), "--svg", "programs/radio_b.world.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(std::fs::read_to_string("programs/radio_b.world.yaml").expect("kept").starts_with("# The radio"));
    let _ = std::fs::remove_dir_all(&dir);
}
