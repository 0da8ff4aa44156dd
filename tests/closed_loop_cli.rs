//! The closed loop as a study runs it: the lockstep run and `slipnav study`
//! are functions of their command (byte-identical output twice), and a
//! campaign split into shards and merged is the whole campaign.
#![expect(clippy::unwrap_used, reason = "test helpers: a failed set-up aborts the test")]

mod common;

use common::{scratch, slipnav};
use std::path::Path;

/// A small mission (an 8 m map, 6 m of driving along the crater's south
/// side) so that debug builds stay quick; it still crosses revealed
/// terrain, replans and switches curves.
fn small_profile(dir: &Path) -> String {
    let path = dir.join("small.toml");
    std::fs::write(
        &path,
        "[map]\nsize-m = 8.0\nstart-m = [1.0, 1.0]\ngoal-m = [7.0, 1.0]\n",
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

fn ok_stdout(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn the_same_lockstep_command_twice_gives_byte_identical_output() {
    let dir = scratch("lockstep-twice");
    let profile = small_profile(&dir);
    let mut outputs = Vec::new();
    for i in 0..2 {
        let json = dir.join(format!("run{i}.json"));
        let svg = dir.join(format!("run{i}.svg"));
        let out = slipnav(&[
            "run",
            "--lockstep",
            "--profile",
            &profile,
            "--kind",
            "rough",
            "--seed",
            "3",
            "--noise-seed",
            "7",
            "--json",
            json.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ]);
        // The picture's name is the only part of stdout that differs.
        let stdout = ok_stdout(&out).replace(svg.to_str().unwrap(), "PICTURE");
        outputs.push((stdout, read(&json), read(&svg)));
    }
    assert!(
        outputs[0].0.contains("rover reached the goal"),
        "{}",
        outputs[0].0
    );
    assert!(outputs[0].1.contains("\"lockstep\":true"), "{}", outputs[0].1);
    assert_eq!(outputs[0], outputs[1]);
}

/// Runs a study of the small mission; returns stdout with the file names
/// replaced, and the JSON, CSV and SVG it wrote.
fn study(dir: &Path, name: &str, extra: &[&str]) -> (String, String, String, String) {
    let (json, csv, svg) = (
        dir.join(format!("{name}.json")),
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}.svg")),
    );
    let mut args = vec![
        "study",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let stdout = ok_stdout(&slipnav(&args))
        .replace(json.to_str().unwrap(), "JSON")
        .replace(csv.to_str().unwrap(), "CSV")
        .replace(svg.to_str().unwrap(), "SVG");
    (stdout, read(&json), read(&csv), read(&svg))
}

#[test]
fn a_study_is_byte_identical_twice_and_its_shards_merged_are_the_whole() {
    let dir = scratch("study-shards");
    let profile = small_profile(&dir);
    let grid = [
        "--profile",
        &profile,
        "--kinds",
        "crater,rough",
        "--seeds",
        "1-2",
        "--methods",
        "classical,paper,proposed:predict=sand;objective=time",
        "--threads",
        "2",
    ];
    let whole = study(&dir, "whole", &grid);
    let again = study(&dir, "again", &grid);
    assert_eq!(whole, again, "the same study twice differs");
    assert!(whole.0.starts_with("12 of 12 runs of the grid"), "{}", whole.0);
    assert!(
        whole.0.contains("2/2"),
        "every method reaches the goal on both seeds: {}",
        whole.0
    );
    assert!(!whole.0.contains("0/2"), "{}", whole.0);
    assert_eq!(whole.2.lines().count(), 13, "a header and 12 runs: {}", whole.2);

    // Three uneven shards (12 runs over 5 slices would leave one empty).
    let mut shard_files = Vec::new();
    let mut shard_runs = 0;
    for k in 1..=3 {
        let name = format!("shard{k}");
        let shard = format!("{k}/3");
        let mut args = grid.to_vec();
        args.extend(["--shard", &shard]);
        let (stdout, json, _, _) = study(&dir, &name, &args);
        let runs: usize = stdout.split(' ').next().unwrap().parse().unwrap();
        assert!(runs > 0 && runs < 12, "shard {k} ran {runs}: {stdout}");
        assert!(json.contains(&format!("\"shard\":\"{k}/3\"")), "{json}");
        shard_runs += runs;
        shard_files.push(dir.join(format!("{name}.json")).to_str().unwrap().to_string());
    }
    assert_eq!(shard_runs, 12);
    // Merged in another order, they give the whole run's files and table.
    shard_files.reverse();
    let mut args = vec!["--merge"];
    args.extend(shard_files.iter().map(String::as_str));
    let merged = study(&dir, "merged", &args);
    assert_eq!(merged, whole, "the merged shards differ from the whole run");

    // A shard of another grid is refused, in one line.
    let other = study(
        &dir,
        "other",
        &[
            "--profile",
            &profile,
            "--kinds",
            "rough",
            "--seeds",
            "1",
            "--methods",
            "classical",
        ],
    );
    assert!(other.0.starts_with("1 of 1 runs"), "{}", other.0);
    let out = slipnav(&[
        "study",
        "--quiet",
        "--merge",
        &shard_files[0],
        dir.join("other.json").to_str().unwrap(),
        "--json",
        dir.join("bad.json").to_str().unwrap(),
    ]);
    let e = common::fails_cleanly(&out);
    assert!(e.contains("a shard of another grid"), "{e}");

    // An incomplete set of shards, and a shard given twice, are errors.
    let bad_json = dir.join("bad.json");
    let merge_of = |files: &[&str]| {
        let mut args = vec!["study", "--quiet", "--merge"];
        args.extend_from_slice(files);
        args.extend(["--json", bad_json.to_str().unwrap()]);
        slipnav(&args)
    };
    let out = merge_of(&[&shard_files[0], &shard_files[1]]);
    let e = common::fails_cleanly(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("a shard is missing"), "{e}");
    let out = merge_of(&[&shard_files[0], &shard_files[1], &shard_files[2], &shard_files[2]]);
    let e = common::fails_cleanly(&out);
    assert!(e.contains("a shard given twice"), "{e}");
}

#[test]
fn study_usage_errors_exit_2_in_one_line() {
    for (args, says) in [
        (vec!["--methods", "classical,bogus"], "unknown name"),
        (vec!["--methods", "classical,paper,classical"], "named twice"),
        (vec!["--ws", "1.5"], "--ws values must be in [0, 1]"),
        (vec!["--threads", "0"], "--threads must be at least 1"),
    ] {
        let mut all = vec!["study", "--quiet", "--seeds", "1"];
        all.extend(args);
        let out = slipnav(&all);
        let e = common::fails_cleanly(&out);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {e}");
        assert!(e.contains(says), "{all:?}: {e}");
    }
}
