//! `slipnav plan --json`: the file's shape is the interface scripts read.
//! Cells are `[row, col]` pairs of integers from the start cell to the
//! goal cell, next to the path in metres and its evaluation; a plan that
//! finds no path writes the same keys, empty or null, and exits 1.
#![expect(
    clippy::expect_used,
    reason = "test: a missing or malformed file fails the test"
)]

mod common;

use serde_json::Value;
use std::process::Output;

/// Runs `slipnav plan` on the seed-1 crater from (2, 2) m to `goal` and
/// returns what it printed and its JSON.
fn plan_json(goal: &str) -> (Output, Value) {
    let dir = common::scratch(&format!("plan-json-{}", goal.replace(',', "-")));
    let file = dir.join("plan.json");
    let file_arg = file.to_str().expect("a UTF-8 scratch path");
    let out = common::slipnav(&[
        "plan", "--kind", "crater", "--seed", "1", "--start", "2,2", "--goal", goal, "--cost", "proposed",
        "--json", file_arg,
    ]);
    let text = std::fs::read_to_string(&file).expect("the JSON file is written");
    let json = serde_json::from_str(&text).expect("the file is JSON");
    let _ = std::fs::remove_dir_all(&dir);
    (out, json)
}

fn cell(v: &Value) -> [u64; 2] {
    let pair = v.as_array().expect("a cell is an array");
    assert_eq!(pair.len(), 2, "a cell is [row, col]: {v}");
    [
        pair[0].as_u64().expect("the row is an integer"),
        pair[1].as_u64().expect("the column is an integer"),
    ]
}

#[test]
fn a_found_plan_lists_its_cells_as_row_col_pairs_from_the_start_cell() {
    let (out, json) = plan_json("8,2");
    assert_eq!(out.status.code(), Some(0), "{json}");
    assert_eq!(json["found"], Value::Bool(true));
    let cells: Vec<[u64; 2]> = json["cells"]
        .as_array()
        .expect("cells is an array")
        .iter()
        .map(cell)
        .collect();
    // 0.1 m cells: (2, 2) m is row 20, column 20; (8, 2) m is row 20, column 80.
    assert_eq!(cells.first(), Some(&[20, 20]));
    assert_eq!(cells.last(), Some(&[20, 80]));
    for pair in cells.windows(2) {
        let (dr, dc) = (pair[0][0].abs_diff(pair[1][0]), pair[0][1].abs_diff(pair[1][1]));
        assert!(dr <= 1 && dc <= 1 && dr + dc > 0, "not one move: {pair:?}");
    }
    let path = json["path"].as_array().expect("path is an array");
    assert_eq!(path.len(), cells.len());
    for (point, c) in path.iter().zip(&cells) {
        let xy = point.as_array().expect("a point is [x, y]");
        assert_eq!(xy.len(), 2);
        let x = xy[0].as_f64().expect("x is a number");
        let y = xy[1].as_f64().expect("y is a number");
        assert!(
            (x - c[1] as f64 * 0.1).abs() < 1e-9 && (y - c[0] as f64 * 0.1).abs() < 1e-9,
            "{point} vs {c:?}"
        );
    }
    for key in ["cost", "length_m", "max_roll_deg", "max_pitch_deg", "plan_ms"] {
        assert!(
            json[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            json[key]
        );
    }
    assert!(json["expansions"].as_u64().is_some_and(|n| n > 0));
    for key in ["mean", "max", "std"] {
        assert!(
            json["slip"][key].as_f64().is_some_and(f64::is_finite),
            "slip.{key}"
        );
    }
}

#[test]
fn a_plan_without_a_path_writes_the_same_keys_and_exits_1_with_one_line() {
    // Across the crater's rim from (2, 2) to (8, 8) m no path exists.
    let (out, json) = plan_json("8,8");
    assert_eq!(out.status.code(), Some(1), "{json}");
    let line = common::fails_cleanly(&out);
    assert!(line.contains("no path"), "{line}");
    assert_eq!(json["found"], Value::Bool(false));
    assert_eq!(json["cells"], Value::Array(Vec::new()));
    assert_eq!(json["path"], Value::Array(Vec::new()));
    for key in ["cost", "length_m", "slip", "max_roll_deg", "max_pitch_deg"] {
        assert!(json[key].is_null(), "{key}: {}", json[key]);
    }
    assert!(json["expansions"].as_u64().is_some_and(|n| n > 0));
    assert!(json["plan_ms"].as_f64().is_some());
}
