//! The command line as users script it: the JSON contract of
//! ARCHITECTURE.md, and bad input giving one clear line on stderr, a
//! non-zero exit and no panic.
#![expect(clippy::unwrap_used, reason = "test helpers: a failed set-up aborts the test")]

mod common;

use common::{fails_cleanly, scratch, slipnav};
use serde_json::Value;

fn path_str(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn assert_plan_keys(plan: &Value) {
    for key in [
        "found",
        "cost",
        "length_m",
        "path",
        "cells",
        "slip",
        "max_roll_deg",
        "max_pitch_deg",
        "expansions",
        "plan_ms",
    ] {
        assert!(plan.get(key).is_some(), "plan JSON lacks {key}: {plan}");
    }
}

#[test]
fn plan_json_has_the_contract_keys_and_a_consistent_path() {
    let dir = scratch("plan-json");
    let json = dir.join("plan.json");
    let out = slipnav(&[
        "plan",
        "--kind",
        "rough",
        "--seed",
        "2",
        "--start",
        "2,2",
        "--goal",
        "17,16",
        "--json",
        path_str(&json),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan = read_json(&json);
    assert_plan_keys(&plan);
    assert_eq!(plan["found"], true);
    let cells = plan["cells"].as_array().unwrap();
    let path = plan["path"].as_array().unwrap();
    assert_eq!(cells.len(), path.len());
    assert_eq!(cells[0], serde_json::json!([20, 20]));
    assert_eq!(path.last().unwrap(), &serde_json::json!([17.0, 16.0]));
    let slip = &plan["slip"];
    assert!(slip["mean"].as_f64().unwrap() <= slip["max"].as_f64().unwrap());
    assert!(plan["max_pitch_deg"].as_f64().unwrap() <= 10.0 + 1e-9);
    // Length is at least the straight line.
    assert!(plan["length_m"].as_f64().unwrap() >= (15.0f64.powi(2) + 14.0f64.powi(2)).sqrt());
}

#[test]
fn compare_on_the_default_crater_reduces_expected_slip() {
    let dir = scratch("compare");
    let json = dir.join("cmp.json");
    let svg = dir.join("cmp.svg");
    let out = slipnav(&["compare", "--json", path_str(&json), "--svg", path_str(&svg)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cmp = read_json(&json);
    assert_plan_keys(&cmp["proposed"]);
    assert_plan_keys(&cmp["classical"]);
    let p = cmp["proposed"]["slip"]["mean"].as_f64().unwrap();
    let c = cmp["classical"]["slip"]["mean"].as_f64().unwrap();
    let reduction = cmp["reduction"].as_f64().unwrap();
    assert!((reduction - (1.0 - p / c)).abs() < 1e-12);
    assert!(p < c, "proposed {p} classical {c}");
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("<svg") && picture.contains("proposed") && picture.contains("classical"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("reduction of mean expected slip"), "{stdout}");
}

#[test]
fn profile_json_lists_every_contract_key() {
    let out = slipnav(&["profile", "--json"]);
    assert!(out.status.success());
    let p: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "mass_kg",
        "wheel_count",
        "wheel_radius_m",
        "l_front_m",
        "l_rear_m",
        "track_m",
        "body_height_m",
        "wheel_angular_velocity_deg_s",
        "gravity_m_s2",
    ] {
        assert!(p["rover"].get(key).is_some(), "rover.{key}");
    }
    for key in ["max_roll_deg", "max_pitch_deg"] {
        assert!(p["limits"].get(key).is_some(), "limits.{key}");
    }
    for key in [
        "w_distance",
        "w_slip",
        "n_slip",
        "classical_w_roll",
        "classical_w_pitch",
        "transient_radius_m",
        "curve_mode",
    ] {
        assert!(p["cost"].get(key).is_some(), "cost.{key}");
    }
    let curve = &p["curves"][0];
    for key in ["slip_rate_per_s", "model", "coefficients", "output", "clamp"] {
        assert!(curve.get(key).is_some(), "curves[0].{key}");
    }
}

#[test]
fn the_printed_profile_is_a_profile_that_loads() {
    let dir = scratch("profile-toml");
    let out = slipnav(&["--profile", "/dev/null", "profile"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let file = dir.join("full.toml");
    std::fs::write(&file, &out.stdout).unwrap();
    let again = slipnav(&["--profile", path_str(&file), "profile", "--json"]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let builtin = slipnav(&["profile", "--json"]);
    assert_eq!(again.stdout, builtin.stdout);
}

#[test]
fn curves_json_evaluates_every_curve_on_the_force_grid() {
    let out = slipnav(&[
        "curves", "--from-n", "-10", "--to-n", "30", "--step-n", "10", "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let c: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(c["forces_n"], serde_json::json!([-10.0, 0.0, 10.0, 20.0, 30.0]));
    let curves = c["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 10);
    // MODEL.md section 6: sdot_k is the paper's label / 100, in 1/s.
    let mut rates: Vec<f64> = curves
        .iter()
        .map(|c| c["slip_rate_per_s"].as_f64().unwrap())
        .collect();
    rates.sort_by(f64::total_cmp);
    assert_eq!(
        rates,
        [-0.2, -0.1, -0.05, -0.02, -0.01, 0.01, 0.02, 0.05, 0.1, 0.2]
    );
    for curve in curves {
        let slip = curve["slip"].as_array().unwrap();
        assert_eq!(slip.len(), 5);
        assert!(slip.iter().all(|s| (0.0..=1.0).contains(&s.as_f64().unwrap())));
    }
    assert_eq!(c["mean"].as_array().unwrap().len(), 5);
    assert_eq!(c["std"].as_array().unwrap().len(), 5);
}

#[test]
fn a_generated_terrain_file_plans_like_the_generated_terrain() {
    let dir = scratch("terrain");
    let asc = dir.join("crater.asc");
    let out = slipnav(&[
        "terrain",
        "--kind",
        "crater",
        "--seed",
        "4",
        "--out",
        path_str(&asc),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (from_file, generated) = (dir.join("a.json"), dir.join("b.json"));
    assert!(
        slipnav(&["plan", "--dem", path_str(&asc), "--json", path_str(&from_file)])
            .status
            .success()
    );
    assert!(
        slipnav(&[
            "plan",
            "--kind",
            "crater",
            "--seed",
            "4",
            "--json",
            path_str(&generated)
        ])
        .status
        .success()
    );
    let (a, b) = (read_json(&from_file), read_json(&generated));
    assert_eq!(a["cells"], b["cells"]);
    assert!((a["cost"].as_f64().unwrap() - b["cost"].as_f64().unwrap()).abs() < 1e-6);
}

#[test]
fn run_on_defaults_prints_the_comparison_and_draws_it() {
    let dir = scratch("run");
    let svg = dir.join("run.svg");
    let out = slipnav(&["run", "--svg", path_str(&svg)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("proposed"));
    assert!(std::fs::metadata(&svg).unwrap().len() > 1000);
}

#[test]
fn a_missing_or_malformed_dem_is_one_clear_line() {
    let dir = scratch("bad-dem");
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path_str(&dir.join("nope.asc"))]));
    assert!(e.contains("nope.asc"), "{e}");
    let bad = dir.join("bad.asc");
    std::fs::write(&bad, "ncols 3\nnrows 3\ncellsize 0.1\n1 2 3\n4 five 6\n7 8 9\n").unwrap();
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path_str(&bad)]));
    assert!(
        e.contains("bad.asc") && e.contains("line 5") && e.contains("five"),
        "{e}"
    );
    let short = dir.join("short.asc");
    std::fs::write(&short, "ncols 3\nnrows 3\ncellsize 0.1\n1 2 3\n").unwrap();
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path_str(&short)]));
    assert!(e.contains("expected nrows x ncols = 9 values, found 3"), "{e}");
    let tif = dir.join("bad.tif");
    std::fs::write(&tif, b"II*\0garbage").unwrap();
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path_str(&tif)]));
    assert!(e.contains("GeoTIFF"), "{e}");
}

#[test]
fn start_or_goal_outside_the_map_or_on_an_invalid_cell_is_refused() {
    let e = fails_cleanly(&slipnav(&["plan", "--start", "25,1"]));
    assert!(e.contains("start (25, 1) m is outside the map"), "{e}");
    let e = fails_cleanly(&slipnav(&["plan", "--goal", "18,-3"]));
    assert!(e.contains("goal (18, -3) m is outside the map"), "{e}");
    // A cell at the map's edge has no pose: its wheels would be off the map.
    let e = fails_cleanly(&slipnav(&["plan", "--start", "0,0"]));
    assert!(e.contains("untraversable"), "{e}");
    // A DEM with a no-data hole under the goal.
    let dir = scratch("nodata");
    let mut text =
        String::from("ncols 40\nnrows 40\nxllcorner 0\nyllcorner 0\ncellsize 0.1\nNODATA_value -9999\n");
    for file_row in 0..40 {
        let row: Vec<&str> = (0..40)
            .map(|col| {
                if file_row == 40 - 1 - 30 && col == 30 {
                    "-9999"
                } else {
                    "0"
                }
            })
            .collect();
        text.push_str(&row.join(" "));
        text.push('\n');
    }
    let dem = dir.join("hole.asc");
    std::fs::write(&dem, text).unwrap();
    let e = fails_cleanly(&slipnav(&[
        "plan",
        "--dem",
        path_str(&dem),
        "--start",
        "1,1",
        "--goal",
        "3,3",
    ]));
    assert!(e.contains("goal (3, 3) m is on a no-data cell"), "{e}");
    let e = fails_cleanly(&slipnav(&["plan", "--start", "1,x"]));
    assert!(e.contains("not a finite number"), "{e}");
}

#[test]
fn an_unknown_profile_key_or_a_nan_is_refused() {
    let dir = scratch("bad-profile");
    let unknown = dir.join("unknown.toml");
    std::fs::write(&unknown, "[rover]\nmass-kg = 40\nwheel-cuont = 6\n").unwrap();
    let e = fails_cleanly(&slipnav(&["--profile", path_str(&unknown), "plan"]));
    assert!(e.contains("wheel-cuont") && e.contains("unknown.toml"), "{e}");
    let nan = dir.join("nan.toml");
    std::fs::write(&nan, "[cost]\nw-distance = nan\n").unwrap();
    let e = fails_cleanly(&slipnav(&["--profile", path_str(&nan), "compare"]));
    assert!(e.contains("cost.w-distance") && e.contains("finite"), "{e}");
    let e = fails_cleanly(&slipnav(&[
        "--profile",
        path_str(&dir.join("absent.toml")),
        "profile",
    ]));
    assert!(e.contains("absent.toml"), "{e}");
    let e = fails_cleanly(&slipnav(&["plan", "--ws", "1.5"]));
    assert!(e.contains("--ws"), "{e}");
}

#[test]
fn usage_errors_exit_2_with_one_line() {
    let out = slipnav(&["plan", "--cost", "cheapest"]);
    let e = fails_cleanly(&out);
    assert_eq!(out.status.code(), Some(2));
    assert!(e.contains("cheapest"), "{e}");
    fails_cleanly(&slipnav(&["terrain", "--kind", "moon", "--out", "x.asc"]));
    fails_cleanly(&slipnav(&["frobnicate"]));
}

#[test]
fn oversized_requests_are_refused_before_any_work() {
    let e = fails_cleanly(&slipnav(&["curves", "--to-n", "1e30", "--step-n", "1"]));
    assert!(e.contains("larger than"), "{e}");
    let e = fails_cleanly(&slipnav(&["sweep", "--seeds", "18446744073709551615"]));
    assert!(e.contains("larger than"), "{e}");
    let e = fails_cleanly(&slipnav(&["bench", "replan", "--steps", "100000000000"]));
    assert!(e.contains("100000000000"), "{e}");
    let e = fails_cleanly(&slipnav(&[
        "terrain",
        "--kind",
        "flat",
        "--resolution-m",
        "0.001",
        "--out",
        "x.asc",
    ]));
    assert!(e.contains("larger than"), "{e}");
    let dir = scratch("liar");
    let liar = dir.join("liar.asc");
    std::fs::write(&liar, "ncols 65535\nnrows 65535\ncellsize 0.1\n1 2 3\n").unwrap();
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path_str(&liar)]));
    assert!(e.contains("can hold at most"), "{e}");
    let asc = dir.join("flat.asc");
    assert!(
        slipnav(&["terrain", "--kind", "flat", "--out", path_str(&asc)])
            .status
            .success()
    );
    let e = fails_cleanly(&slipnav(&[
        "plan",
        "--dem",
        path_str(&asc),
        "--resolution-m",
        "0.2",
    ]));
    assert!(e.contains("does not apply to an ASCII grid"), "{e}");
}

/// `slipnav run` on a small map with its own services; returns the output.
fn run_mission(name: &str, extra: &[&str]) -> std::process::Output {
    let dir = scratch(name);
    let svg = dir.join("run.svg");
    let prefix = format!("cli{name}{}", std::process::id());
    let mut args = vec![
        "run",
        "--headless",
        "--svg",
        path_str(&svg),
        "--service-prefix",
        &prefix,
        "--domain",
        "slipnav_clitest_",
    ];
    args.extend(extra);
    slipnav(&args)
}

fn exit_code(out: &std::process::Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

#[test]
fn run_refuses_a_bad_start_before_any_role_starts_with_exit_3() {
    let out = run_mission("badstart", &["--start", "50,50"]);
    let line = fails_cleanly(&out);
    assert!(line.contains("start (50, 50) m is outside the map"), "{line}");
    assert_eq!(exit_code(&out), 3, "{line}");
    assert!(out.stdout.is_empty(), "no role started, nothing to summarise");
}

#[test]
fn run_with_an_unreachable_goal_ends_with_no_path_and_exit_4() {
    // The crater floor: usable, but behind walls steeper than the limits.
    let out = run_mission("nopath", &["--goal", "10,10", "--no-path-timeout-s", "2"]);
    let line = fails_cleanly(&out);
    assert!(line.contains("no path to the goal (10, 10) m"), "{line}");
    assert!(line.contains("pose limits"), "the reason is given: {line}");
    assert_eq!(exit_code(&out), 4, "{line}");
}

#[test]
fn run_that_times_out_exits_6() {
    let out = run_mission("timeout", &["--timeout-s", "2"]);
    let line = fails_cleanly(&out);
    assert!(line.contains("timed out after 2 s before the goal"), "{line}");
    assert_eq!(exit_code(&out), 6, "{line}");
}

#[test]
fn run_whose_rover_gets_stuck_exits_5() {
    // The true rover is longer than the planner believes: near the map's
    // edge its footprint leaves the terrain, and its pose becomes invalid.
    let dir = scratch("stuck-truth");
    let truth = dir.join("long-rover.toml");
    std::fs::write(&truth, "[rover]\nl-front-m = 0.6\n").unwrap();
    let out = run_mission(
        "stuck",
        &[
            "--kind",
            "flat",
            "--size-m",
            "6",
            "--start",
            "1,3",
            "--goal",
            "5.5,3",
            "--speed-up",
            "200",
            "--truth",
            path_str(&truth),
        ],
    );
    let line = fails_cleanly(&out);
    assert!(line.contains("the rover is stuck at"), "{line}");
    assert_eq!(exit_code(&out), 5, "{line}");
}

#[test]
fn a_role_that_refuses_its_configuration_ends_the_run_with_its_line_and_exit_3() {
    // Every role refuses a recording directory it cannot create; none is
    // started again, and the run ends with one role's line.
    let out = run_mission("badrecord", &["--record", "/proc/slipnav-no-such-dir"]);
    let line = fails_cleanly(&out);
    assert!(line.contains("recorder /proc/slipnav-no-such-dir"), "{line}");
    assert_eq!(exit_code(&out), 3, "{line}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("0 role restarts"), "{stdout}");
}

#[test]
fn a_peer_that_made_the_plan_service_with_iceoryx2_defaults_gets_one_line_and_exit_3() {
    use iceoryx2::prelude::*;
    // A peer in another language creates `planner/plan` first, with the
    // plan types but iceoryx2's default QoS (history 0, buffer 2).
    let prefix = format!("clipeer{}", std::process::id());
    let mut config = iceoryx2::config::Config::default();
    config.global.prefix = FileName::new(b"slipnav_clitest_").unwrap();
    let node = NodeBuilder::new()
        .config(&config)
        .create::<slipnav::nodes::ipc::Ipc>()
        .unwrap();
    let name = ServiceName::new(&format!("{prefix}/{}", slipnav_interfaces::service::PLANNER_PLAN)).unwrap();
    let _peer = node
        .service_builder(&name)
        .publish_subscribe::<[slipnav_interfaces::Waypoint]>()
        .user_header::<slipnav_interfaces::PlanHeader>()
        .create()
        .unwrap();
    let out = run_mission("peer", &[]);
    let line = fails_cleanly(&out);
    assert!(line.contains("planner/plan"), "names the service: {line}");
    assert!(
        line.contains("subscriber buffer 8") && line.contains("SLIPNAV_QOS_"),
        "says what slipnav needs: {line}"
    );
    assert_eq!(exit_code(&out), 3, "{line}");
}
