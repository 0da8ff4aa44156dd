//! `slipnav bench replan` (issue 3): the JSON contract keys, agreement with
//! the from-scratch planners, zero allocations counted by the binary's
//! allocator, and a too-small memory budget refused in one line. No timing
//! is asserted (that is the benchmark's job).
#![expect(clippy::unwrap_used, reason = "test helpers: a failed set-up aborts the test")]

use std::path::PathBuf;
use std::process::{Command, Output};

fn slipnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slipnav"))
        .args(args)
        .output()
        .unwrap()
}

/// The record worker's buffers for a map of `rows` rows (DEM window,
/// records, row tasks and spans, pose cache).
fn worker_bytes(rows: usize) -> usize {
    128 * 128 * 4 + 32768 * 4 + rows * 20 + 3 * 128 * 32
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slipnav-bench-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn bench_replan_writes_the_contract_keys_and_agrees_with_astar() {
    let dir = scratch("json");
    let json = dir.join("replan.json");
    let out = slipnav(&[
        "bench",
        "replan",
        "--size",
        "96",
        "--patch",
        "16",
        "--steps",
        "8",
        "--seed",
        "1",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["size"], 96);
    assert_eq!(j["patch"], 16);
    assert_eq!(j["steps"], 8);
    for solver in ["incremental", "astar", "pathfinding"] {
        for key in ["p50_ms", "p99_ms", "max_ms", "mean_expansions"] {
            assert!(j[solver][key].is_number(), "{solver}.{key}");
        }
    }
    for key in [
        "speedup_median_vs_astar",
        "speedup_median_vs_pathfinding",
        "bytes_per_cell",
    ] {
        assert!(j[key].is_number(), "{key}");
    }
    assert_eq!(j["allocations_in_loop"], 0);
    assert_eq!(j["cost_mismatches"], 0);
    assert_eq!(j["cache_mismatches"], 0);
    // 60 B per cell, 2-bit source codes, 1-bit marks, 20 B per row, three
    // rows of 96 pose estimates of 32 B, the slip tables (5 mean sets, 10 curves, their rate
    // order) and the record
    // worker (the profile's default of 2 threads).
    assert_eq!(
        j["reserved_bytes"],
        60 * 96 * 96
            + (96 * 96usize).div_ceil(32) * 8
            + (96 * 96usize).div_ceil(64) * 8
            + 20 * 96
            + 3 * 96 * 32
            + 15 * (4097 * 4 + 8)
            + 10 * 4
            + worker_bytes(96)
            // The heading-aware search's frame: 3 m at 0.1 m, 63 x 63 cells
            // of 61 B, and its open list's 4,096 spare entries of 12 B.
            + 63 * 63 * 61
            + 4096 * 12
    );
    assert_eq!(j["scenario"], "ahead");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn every_scenario_runs_in_one_invocation_and_agrees_with_astar() {
    let dir = scratch("all");
    let json = dir.join("all.json");
    let out = slipnav(&[
        "bench",
        "replan",
        "--size",
        "80",
        "--patch",
        "12",
        "--steps",
        "5",
        "--scenario",
        "all",
        "--worker-threads",
        "2",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let scenarios = j["scenarios"].as_object().unwrap();
    for name in [
        "ahead",
        "ahead-64",
        "anywhere",
        "curve",
        "window",
        "goal",
        "goal-mid",
        "same-goal",
        "no-path",
    ] {
        let s = &scenarios[name];
        assert!(s["steps"].as_u64().unwrap() > 0, "{name}");
        assert_eq!(s["cost_mismatches"], 0, "{name}");
        assert_eq!(s["cache_mismatches"], 0, "{name}");
        assert_eq!(s["allocations_in_loop"], 0, "{name}");
        assert_eq!(s["worker_threads"], 2, "{name}");
    }
    // No path at the rover is found without a search.
    assert_eq!(scenarios["no-path"]["incremental"]["mean_expansions"], 0.0);
    assert!(scenarios["no-path"]["published"]["no_path"].as_u64().unwrap() > 0);
    // The rover stands for both goal scenarios, each step a new goal: a fresh search.
    for name in ["goal", "goal-mid"] {
        assert_eq!(scenarios[name]["distance_m"], 0.0, "{name}");
        assert_eq!(
            scenarios[name]["full_replans"], scenarios[name]["steps"],
            "{name}"
        );
    }
    // An unchanged goal costs no expansions.
    assert_eq!(scenarios["same-goal"]["incremental"]["mean_expansions"], 0.0);
    let bad = slipnav(&["bench", "replan", "--scenario", "sideways"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown scenario 'sideways'"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_budget_below_the_map_is_refused_at_start_in_one_line() {
    let dir = scratch("budget");
    let profile = dir.join("small.toml");
    std::fs::write(&profile, "[planner]\nmemory-budget-mib = 0.5\n").unwrap();
    let out = slipnav(&[
        "--profile",
        profile.to_str().unwrap(),
        "bench",
        "replan",
        "--size",
        "128",
        "--steps",
        "1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // 128 x 128 cells: 60 B per cell + 2-bit codes + 1-bit marks + 20 B per row + three
    // rows of 128 pose estimates of 32 B + the tables and the curves' rate order.
    let needed = 60 * 128 * 128
        + 128 * 128 / 4
        + 128 * 128 / 8
        + 20 * 128
        + 3 * 128 * 32
        + 15 * (4097 * 4 + 8)
        + 10 * 4
        + worker_bytes(128);
    assert!(err.contains(&format!("{needed} bytes")), "{err}");
    assert!(err.contains("524288 bytes"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}
