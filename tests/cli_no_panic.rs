//! Input that used to reach a panic (issue 9): a profile value that
//! overflows a size, implausible profile values, a closed stdout, and a
//! profile name that the old writer could not write. Each case is one
//! line on stderr and a non-zero exit, or a clean exit 0 when the reader
//! of stdout has gone; never a trace.
#![expect(clippy::unwrap_used, reason = "test helpers: a failed set-up aborts the test")]

mod common;

use common::{fails_cleanly, scratch, slipnav};
use std::path::Path;
use std::process::{Command, Stdio};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_huge_axle_offset_is_one_error_line_in_bench_replan_and_plan() {
    let dir = scratch("huge-axle");
    let profile = write(&dir, "huge.toml", "[rover]\nl-front-m = 1e300\n");
    for command in [
        &["bench", "replan", "--size", "64", "--patch", "8", "--steps", "2"][..],
        &["plan"][..],
        &["run", "--headless"][..],
    ] {
        let mut args = vec!["--profile", profile.as_str()];
        args.extend_from_slice(command);
        let e = fails_cleanly(&slipnav(&args));
        assert!(
            e.contains("huge.toml") && e.contains("rover.l-front-m must be in [0, 20], got 1e300"),
            "{command:?}: {e}"
        );
    }
}

#[test]
fn implausible_profile_values_are_refused_naming_the_key() {
    let dir = scratch("implausible");
    let cases = [
        ("[rover]\nmass-kg = 3.85e9\n", "rover.mass-kg"),
        ("[rover]\ngravity-m-s2 = 9810\n", "rover.gravity-m-s2"),
        (
            "[rover]\nwheel-angular-velocity-deg-s = 1e20\n",
            "rover.wheel-angular-velocity-deg-s",
        ),
        ("[cost]\nw-distance = 1e300\n", "cost.w-distance"),
        ("[cost]\ntransient-radius-m = 1e300\n", "cost.transient-radius-m"),
        (
            "[planner]\nmemory-budget-mib = 1e300\n",
            "planner.memory-budget-mib",
        ),
        ("[planner]\nworker-threads = 64\n", "planner.worker-threads"),
        ("[map]\nresolution-m = 1e-300\n", "map.resolution-m"),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let profile = write(&dir, &format!("p{i}.toml"), text);
        let e = fails_cleanly(&slipnav(&["--profile", &profile, "compare"]));
        assert!(e.contains(&format!("{key} must be")), "{text:?}: {e}");
    }
}

#[test]
fn out_of_range_overrides_name_the_flag_and_the_range() {
    let e = fails_cleanly(&slipnav(&["compare", "--ws", "nan"]));
    assert!(e.contains("--ws must be a finite number"), "{e}");
    let e = fails_cleanly(&slipnav(&["plan", "--risk-std", "11"]));
    assert!(e.contains("--risk-std must be in [0, 10], got 11"), "{e}");
}

/// Runs `slipnav args` with a stdout whose reader is already gone, so
/// that its first write fails with a broken pipe.
fn with_closed_stdout(args: &[&str]) -> std::process::Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_slipnav"))
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

#[test]
fn a_closed_stdout_is_a_clean_exit_for_every_printing_subcommand() {
    let dir = scratch("closed-stdout");
    let asc = dir.join("flat.asc");
    let asc = asc.to_str().unwrap();
    let log = dir.join("log.csv");
    let log = log.to_str().unwrap();
    assert!(slipnav(&["fit", "--synthetic", "--out", log]).status.success());
    let commands: [&[&str]; 11] = [
        &["curves", "--step-n", "0.001"],
        &["curves", "--step-n", "0.001", "--json"],
        &["profile"],
        &["profile", "--json"],
        &[
            "plan", "--kind", "flat", "--size-m", "4", "--start", "1,1", "--goal", "3,3",
        ],
        &[
            "compare", "--kind", "flat", "--size-m", "4", "--start", "1,1", "--goal", "3,3",
        ],
        &["terrain", "--kind", "flat", "--size-m", "4", "--out", asc],
        &["fit", "--csv", log],
        &["fit", "--synthetic", "--out", log],
        &[
            "sweep", "--kinds", "flat", "--seeds", "1", "--ws", "0.5", "--start", "1,1", "--goal", "3,3",
        ],
        &["bench", "replan", "--size", "64", "--patch", "8", "--steps", "2"],
    ];
    for args in commands {
        let out = with_closed_stdout(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            out.status.success(),
            "{args:?}: {:?}, stderr {stderr}",
            out.status
        );
        assert!(!stderr.contains("error"), "{args:?}: {stderr}");
    }
}

#[test]
fn curves_piped_into_head_ends_cleanly_after_the_first_line() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_slipnav"))
        .args(["curves", "--step-n", "0.001"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    // `head -1`: read one line (the table is megabytes, far beyond the
    // pipe's buffer), then close.
    let mut first = Vec::new();
    let mut byte = [0u8; 1];
    while std::io::Read::read(&mut stdout, &mut byte).unwrap() == 1 && byte[0] != b'\n' {
        first.push(byte[0]);
    }
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        String::from_utf8_lossy(&first).starts_with("slip ratio"),
        "{first:?}"
    );
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn a_profile_named_with_control_characters_and_quotes_prints_and_loads_back() {
    let dir = scratch("odd-name");
    // TOML escapes for a control character, a quote, a backslash, a tab and DEL.
    let profile = write(
        &dir,
        "odd.toml",
        "name = \"rover \\u0001 \\\"quoted\\\" back\\\\slash\\ttab \\u007f ]] #\"\n[cost]\nw-slip = 0.3\n",
    );
    let printed = slipnav(&["--profile", &profile, "profile"]);
    assert!(
        printed.status.success(),
        "{}",
        String::from_utf8_lossy(&printed.stderr)
    );
    let again = write(&dir, "again.toml", std::str::from_utf8(&printed.stdout).unwrap());
    let json_of = |path: &str| {
        let out = slipnav(&["--profile", path, "profile", "--json"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let (first, second) = (json_of(&profile), json_of(&again));
    assert_eq!(
        first["name"],
        "rover \u{1} \"quoted\" back\\slash\ttab \u{7f} ]] #"
    );
    assert_eq!(first, second);
    assert_eq!(second["cost"]["w_slip"], 0.3);
}
