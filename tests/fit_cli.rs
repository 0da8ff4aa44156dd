//! `slipnav fit` end to end: the binary on bad logs (one clear line on
//! stderr, non-zero exit, never a panic), on groups that cannot be fitted
//! (a reason row), and the workflow synthetic log -> fit -> profile ->
//! plan. The CLI-level `plan --profile` check belongs to the lead's merge;
//! here the fitted profile is loaded with `Profile::load` and planned with
//! `plan_on_dem`.

use serde_json::Value;
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::plan_on_dem;
use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory under the system temp dir, unique per test.
#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slipnav-fit-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn slipnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slipnav"))
        .args(args)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The run failed with exactly one line on stderr and no panic; returns it.
fn one_line_failure(out: &Output) -> String {
    let stderr = text(&out.stderr);
    assert!(
        !out.status.success(),
        "expected failure, stdout: {}",
        text(&out.stdout)
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "stderr not one line: {stderr:?}");
    stderr
}

const HEADER: &str = "time_s,slip_rate_per_s,traction_force_n,slip_percent";

#[test]
fn fit_cli_bad_logs_fail_with_one_line_naming_file_line_and_column() {
    let dir = temp_dir("bad-logs");
    let cases: [(&str, String, &[&str]); 6] = [
        (
            "missing.csv",
            "time_s,slip_rate_per_s,slip_percent\n0,0.01,2\n".to_string(),
            &[":1:", "missing column traction_force_n"],
        ),
        (
            "word.csv",
            format!("{HEADER}\n0,0.01,2,3\n0.1,0.01,abc,4\n"),
            &[":3:", "column traction_force_n", "'abc' is not a number"],
        ),
        (
            "short.csv",
            format!("{HEADER}\n0,0.01,2,3\n0.1,0.01,2\n"),
            &[":3:", "3 cells, but the header has 4 columns"],
        ),
        (
            "inf.csv",
            format!("{HEADER}\n0,0.01,2,inf\n"),
            &[":2:", "column slip_percent", "not a finite number"],
        ),
        // A log in the paper's label units (percent per second): the
        // profile loader's bound, |rate| < 1 /s, with the hint.
        (
            "labels.csv",
            format!("{HEADER}\n0,0.2,2,3\n0.1,20,2,4\n"),
            &[
                ":3:",
                "column slip_rate_per_s",
                "got 20",
                "percent per second",
                "label 20 is 0.2 /s",
                "divide the column by 100",
            ],
        ),
        ("empty.csv", String::new(), &["empty"]),
    ];
    for (name, content, expected) in cases {
        let file = dir.join(name);
        std::fs::write(&file, content).unwrap();
        let out = slipnav(&["fit", "--csv", path_str(&file)]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let line = one_line_failure(&out);
        assert!(line.contains(name), "{name}: file not named in {line}");
        for e in expected {
            assert!(line.contains(e), "{name}: '{e}' not in {line}");
        }
    }
    let out = slipnav(&["fit", "--csv", path_str(&dir.join("absent.csv"))]);
    let line = one_line_failure(&out);
    assert!(
        line.contains("cannot read") && line.contains("absent.csv"),
        "{line}"
    );
    // Left in place when an assertion fails, for inspection.
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fit_cli_usage_errors_are_one_line() {
    for (args, code, expected) in [
        (&["fit", "--csv", "x.csv", "--smooth", "0"][..], 2, "--smooth"),
        (&["fit", "--csv", "x.csv", "--model", "spline"][..], 2, "spline"),
        (&["fit", "--csv", "x.csv", "--degree", "12"][..], 2, "--degree"),
        (&["fit"][..], 1, "--csv"),
        (&["fit", "--synthetic"][..], 1, "--out"),
    ] {
        let out = slipnav(args);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {}", text(&out.stderr));
        let line = one_line_failure(&out);
        assert!(line.contains(expected), "{args:?}: {line}");
    }
    // A profile in the paper's label units cannot feed --synthetic either.
    let dir = temp_dir("usage");
    let old = dir.join("labels.toml");
    std::fs::write(
        &old,
        "[cost]\ncurve-mode = \"all\"\n[[curves]]\nslip-rate-per-s = 20\nmodel = \"sigmoid\"\n\
         coefficients = [87.99, -89.23, 0.2327, 21.63]\n",
    )
    .unwrap();
    let logs = dir.join("logs.csv");
    let out = slipnav(&[
        "--profile",
        path_str(&old),
        "fit",
        "--synthetic",
        "--out",
        path_str(&logs),
    ]);
    let line = one_line_failure(&out);
    assert!(line.contains("label 20 is 0.2 /s"), "{line}");
    assert!(!logs.exists());
    // Left in place when an assertion fails, for inspection.
    let _ = std::fs::remove_dir_all(&dir);
}

/// Table 2's 0.01 /s sigmoid (label 1) at a force (eq. 15), for hand-made logs.
fn table2_rate1(force_n: f64) -> f64 {
    99.64 - 110.6 / (1.0 + (0.1409 * (force_n - 13.72)).exp())
}

#[test]
fn fit_cli_groups_that_cannot_be_fitted_get_a_reason_row() {
    let dir = temp_dir("reasons");
    let mut log = format!("{HEADER}\n");
    // 0.01 /s: 40 good points, -10..29 N, with +-1 % alternating noise.
    for i in 0..40 {
        let f = -10.0 + f64::from(i);
        let noise = if i % 2 == 0 { 1.0 } else { -1.0 };
        log.push_str(&format!(
            "{:.1},0.01,{f},{}\n",
            f64::from(i) / 10.0,
            table2_rate1(f) + noise
        ));
    }
    // 0.02 /s: three points only, fewer than a sigmoid needs.
    for i in 0..3 {
        log.push_str(&format!("{:.1},0.02,{},{}\n", f64::from(i) / 10.0, 5 * i, 10 * i));
    }
    // -0.01 /s: ten points all at the same force.
    for i in 0..10 {
        log.push_str(&format!("{:.1},-0.01,7.5,{}\n", f64::from(i) / 10.0, 20 + i));
    }
    let file = dir.join("mixed.csv");
    std::fs::write(&file, log).unwrap();
    let json = dir.join("mixed.json");
    let out = slipnav(&[
        "fit",
        "--csv",
        path_str(&file),
        "--smooth",
        "1",
        "--json",
        path_str(&json),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!text(&out.stderr).contains("panicked"));
    let row = |rate: &str| {
        stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(rate))
            .unwrap_or_else(|| panic!("no row for {rate} in {stdout}"))
            .to_string()
    };
    assert!(stdout.contains("slip rate [1/s]"), "{stdout}");
    assert!(!row("0.01").contains("not fitted"), "{stdout}");
    assert!(
        row("0.02").contains("not fitted: 3 points for 4 coefficients (need at least 5)"),
        "{stdout}"
    );
    assert!(
        row("-0.01").contains("not fitted: all traction forces are equal (7.5 N)"),
        "{stdout}"
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = doc["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 3);
    assert_eq!(groups[0]["n"], 40);
    assert!(groups[0]["adj_r2"].as_f64().unwrap() > 0.99);
    assert_eq!(groups[0]["coefficients"].as_array().unwrap().len(), 4);
    assert_eq!(groups[0]["dfe"], 36);
    assert!(groups[1]["error"].as_str().unwrap().contains("3 points"));
    assert_eq!(groups[0]["slip_rate_per_s"], 0.01);
    assert_eq!(groups[2]["slip_rate_per_s"], -0.01);
    assert!(
        groups[2]["error"]
            .as_str()
            .unwrap()
            .contains("all traction forces are equal")
    );

    // Only the 0.01 /s curve can be written; one sign only -> curve-mode "all".
    let profile = dir.join("partial.toml");
    let out = slipnav(&[
        "fit",
        "--csv",
        path_str(&file),
        "--smooth",
        "1",
        "--out",
        path_str(&profile),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("curve-mode \"all\""), "{stdout}");
    assert!(
        stdout.contains("left out slip rate 0.02 /s: not fitted"),
        "{stdout}"
    );
    let loaded = Profile::load(&profile).unwrap();
    assert_eq!(loaded.traversability.curves().len(), 1);
    assert_eq!(loaded.traversability.curves().curves()[0].slip_rate_per_s(), 0.01);
    // Left in place when an assertion fails, for inspection.
    let _ = std::fs::remove_dir_all(&dir);
}

/// `(slip rate [1/s], rows, lowest force [N], highest force [N])` of each
/// slip rate of a log written by `fit --synthetic`, in file order (its
/// columns: time_s, run, slip_rate_per_s, traction_force_n, slip_percent).
#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn rows_per_rate(log: &Path) -> Vec<(f64, usize, f64, f64)> {
    let text = std::fs::read_to_string(log).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("time_s,run,slip_rate_per_s,traction_force_n,slip_percent")
    );
    let mut out: Vec<(f64, usize, f64, f64)> = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let (rate, force): (f64, f64) = (cells[2].parse().unwrap(), cells[3].parse().unwrap());
        match out.last_mut() {
            Some(last) if last.0.total_cmp(&rate).is_eq() => {
                last.1 += 1;
                last.2 = last.2.min(force);
                last.3 = last.3.max(force);
            }
            _ => out.push((rate, 1, force, force)),
        }
    }
    out
}

/// A profile holding two Table 2 curves (labels 1 and -1), to keep the slow runs small.
#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn two_curve_profile(dir: &Path) -> PathBuf {
    let path = dir.join("two.toml");
    std::fs::write(
        &path,
        "[[curves]]\nslip-rate-per-s = 0.01\nmodel = \"sigmoid\"\ncoefficients = [99.64, -110.6, 0.1409, 13.72]\n\
         [[curves]]\nslip-rate-per-s = -0.01\nmodel = \"sigmoid\"\ncoefficients = [-44.19, 136.3, -0.1616, 2.664]\n",
    )
    .unwrap();
    path
}

#[test]
fn fit_cli_compare_models_prints_every_model_and_gp_cannot_be_a_profile() {
    let dir = temp_dir("compare");
    let profile = two_curve_profile(&dir);
    let logs = dir.join("logs.csv");
    let out = slipnav(&[
        "fit",
        "--synthetic",
        "--profile",
        path_str(&profile),
        "--seed",
        "4",
        "--out",
        path_str(&logs),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("2 runs"), "{}", text(&out.stdout));
    let rows = rows_per_rate(&logs);

    let json = dir.join("compare.json");
    let out = slipnav(&[
        "fit",
        "--csv",
        path_str(&logs),
        "--compare-models",
        "--json",
        path_str(&json),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    for label in [
        "sigmoid",
        "hill",
        "boltzmann",
        "5-param sigmoid",
        "logistic",
        "polynomial(3)",
        "gp",
    ] {
        assert!(stdout.contains(label), "{label} missing from {stdout}");
    }
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = doc["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 14, "7 models x 2 slip rates");
    let sse = |model: &str, rate: f64| {
        groups
            .iter()
            .find(|g| g["model"] == model && g["slip_rate_per_s"] == rate)
            .and_then(|g| g["sse"].as_f64())
            .unwrap_or_else(|| panic!("{model} at {rate} not fitted: {groups:?}"))
    };
    for rate in [0.01, -0.01] {
        // The five-parameter sigmoid contains eq. 15, so fits no worse.
        assert!(sse("five-parameter-sigmoid", rate) <= sse("sigmoid", rate) * (1.0 + 1e-4));
        let gp = groups
            .iter()
            .find(|g| g["model"] == "gp" && g["slip_rate_per_s"] == rate)
            .unwrap();
        assert_eq!(gp["coefficients"].as_array().unwrap().len(), 3);
        // Every row of the rate, and DFE = n - 3 hyperparameters.
        let n = rows.iter().find(|r| r.0 == rate).unwrap().1;
        assert_eq!(gp["n"], n);
        assert_eq!(gp["dfe"], n - 3);
    }

    // --model gp --out: the table is printed, but no profile can be.
    let toml = dir.join("gp.toml");
    let out = slipnav(&[
        "fit",
        "--csv",
        path_str(&logs),
        "--model",
        "gp",
        "--out",
        path_str(&toml),
    ]);
    let line = one_line_failure(&out);
    assert!(
        line.contains("Gaussian process") && line.contains("no profile written"),
        "{line}"
    );
    assert!(text(&out.stdout).contains("length_n"), "{}", text(&out.stdout));
    assert!(!toml.exists());
    // Left in place when an assertion fails, for inspection.
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
)]
fn fit_cli_synthetic_logs_fit_into_a_profile_that_plans() {
    let dir = temp_dir("workflow");
    let logs = dir.join("logs.csv");
    let out = slipnav(&["fit", "--synthetic", "--out", path_str(&logs)]);
    assert!(out.status.success(), "{}", text(&out.stderr));

    // The test bed's shape (MODEL.md section 6): a run at rate q lasts
    // 1/|q| s and has 10/|q| samples at 10 Hz; it logs those whose slip the
    // curve reaches within -20..40 N. The table printed says so per run,
    // and the file holds what it says.
    let stdout = text(&out.stdout);
    assert!(stdout.contains("slip rate [1/s]"), "{stdout}");
    let rows = rows_per_rate(&logs);
    let builtin = Profile::builtin().unwrap();
    let table2 = builtin.traversability.curves().curves();
    assert_eq!(rows.len(), table2.len());
    for (i, ((rate, n, lo, hi), curve)) in rows.iter().zip(table2).enumerate() {
        let q = curve.slip_rate_per_s();
        assert_eq!(*rate, q);
        let samples = (10.0 / q.abs()).round() as usize;
        let printed: Vec<String> = stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(&(i + 1).to_string()))
            .unwrap_or_else(|| panic!("no row for run {} in {stdout}", i + 1))
            .split_whitespace()
            .map(str::to_string)
            .collect();
        // run, rate, duration, samples, logged, ..., DFE.
        assert_eq!(printed[1].parse::<f64>().unwrap(), q, "{printed:?}");
        assert!(
            (printed[2].parse::<f64>().unwrap() - 1.0 / q.abs()).abs() < 0.05,
            "{printed:?}"
        );
        assert_eq!(printed[3], samples.to_string(), "{printed:?}");
        assert_eq!(printed[4], n.to_string(), "{printed:?}");
        assert_eq!(printed.last().unwrap(), &(n - 4).to_string(), "{printed:?}");
        assert!(
            *n <= samples && 10 * n >= 7 * samples,
            "rate {q}: {n} of {samples}"
        );
        assert!(-20.0 <= *lo && hi <= &40.0);
    }

    let fitted = dir.join("fitted.toml");
    let json = dir.join("fit.json");
    let svg = dir.join("fit.svg");
    let out = slipnav(&[
        "fit",
        "--csv",
        path_str(&logs),
        "--out",
        path_str(&fitted),
        "--json",
        path_str(&json),
        "--svg",
        path_str(&svg),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("adj R^2") && stdout.contains("curve-mode \"signed\""),
        "{stdout}"
    );
    assert!(!stdout.contains("not fitted"), "{stdout}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));

    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = doc["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 10);
    for g in groups {
        for key in [
            "slip_rate_per_s",
            "model",
            "n",
            "coefficients",
            "sse",
            "r2",
            "dfe",
            "adj_r2",
            "rmse",
        ] {
            assert!(!g[key].is_null(), "{key} missing in {g}");
        }
        // Noise 3 % smoothed to ~1.34 % std against curves spanning > 70 %
        // (see fit_recover.rs): adj R^2 well above 0.99.
        assert!(g["adj_r2"].as_f64().unwrap() > 0.99, "{g}");
    }

    let loaded = Profile::load(&fitted).unwrap();
    let (b, f) = (&builtin.traversability, &loaded.traversability);
    assert_eq!(f.curves().len(), 10);
    assert_eq!(f.cost().curve_mode, builtin.traversability.cost().curve_mode);
    // Per-wheel forces the planner can ask for: |F| <= (m r w |sdot| +
    // m g sin 10 deg) / 4 = (0.605 * 0.2 + 65.6) / 4 = 16.4 N.
    let planner_forces = || (0..=80).map(|i| -16.4 + 0.41 * f64::from(i));
    let mut d = 0.0f64;
    for ((cb, cf), (_, n, lo, hi)) in b.curves().curves().iter().zip(f.curves().curves()).zip(&rows) {
        let q = cb.slip_rate_per_s();
        assert_eq!(q, cf.slip_rate_per_s());
        let gap = |force: f64| (cb.slip_ratio(force) - cf.slip_ratio(force)).abs();
        // Where the run logged data: fit_recover.rs's bound on the largest
        // error, 12 sigma sqrt(p/n) in percent, sigma = 3 %.
        let inside = planner_forces()
            .filter(|x| (*lo..=*hi).contains(x))
            .map(gap)
            .fold(0.0, f64::max);
        let bound = 0.12 * 3.0 * (4.0 / *n as f64).sqrt();
        assert!(
            inside < bound,
            "rate {q}: fitted curve off by {inside} (ratio), bound {bound}"
        );
        d = d.max(planner_forces().map(gap).fold(0.0, f64::max));
    }
    // Below a run's first force the fit extrapolates; there the truth is
    // (nearly) 0 % slip, which the fit, rising from about 0 % at that
    // force, follows. 10 % of slip bounds it (the largest over 100 seeds
    // was 6.6 %, at -0.2 /s with 37 points).
    assert!(d < 0.1, "fitted curves differ from Table 2 by {d} in slip ratio");

    let dem = generate(&TerrainSpec {
        kind: TerrainKind::Crater,
        seed: 1,
        size_m: 20.0,
        resolution_m: 0.2,
    })
    .unwrap();
    let start = dem.nearest_cell(1.0, 1.0).unwrap();
    let goal = dem.nearest_cell(18.0, 18.0).unwrap();
    let with_truth = plan_on_dem(&dem, b, CostModel::Proposed, start, goal).unwrap();
    let with_fit = plan_on_dem(&dem, f, CostModel::Proposed, start, goal).unwrap();
    assert_eq!(with_fit.path.cells.first(), Some(&start.into()));
    assert_eq!(with_fit.path.cells.last(), Some(&goal.into()));
    let slip = with_fit.evaluation.slip;
    assert!((0.0..=1.0).contains(&slip.mean) && slip.max <= 1.0, "{slip:?}");
    // Same edges, per-metre costs differing by at most W_s d (the slip term)
    // and at least w_d everywhere, so the optimal costs differ by at most a
    // fraction W_s d / w_d (plus f32 rounding of the stored edge costs).
    let bound = b.cost().w_slip * d / b.cost().w_distance + 1e-5;
    let relative = (with_fit.path.cost - with_truth.path.cost).abs() / with_truth.path.cost;
    assert!(
        relative <= bound,
        "plan cost differs by {relative}, bound {bound}"
    );

    // And as users run it: `slipnav --profile fitted.toml plan`.
    let plan_json = dir.join("plan.json");
    let out = slipnav(&[
        "--profile",
        path_str(&fitted),
        "plan",
        "--resolution-m",
        "0.2",
        "--json",
        path_str(&plan_json),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&plan_json).unwrap()).unwrap();
    assert_eq!(plan["found"], true);
    let cli_cost = plan["cost"].as_f64().unwrap();
    assert!(
        (cli_cost - with_fit.path.cost).abs() <= 1e-9 * cli_cost,
        "CLI plan cost {cli_cost} vs library {}",
        with_fit.path.cost
    );
    // Left in place when an assertion fails, for inspection.
    let _ = std::fs::remove_dir_all(&dir);
}
