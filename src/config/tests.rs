//! Tests of the profile loader: defaults, overlays, refusals by key, round trips.

use super::write::degrees_reading_back;
use super::*;
use crate::model::{CurveMode, CurveModel};
use crate::plan::budget::PlannerConfig;
use crate::rng::SplitMix64;
#[cfg(feature = "json")]
use serde_json::{Value, json};
use std::path::Path;

#[cfg(feature = "json")]
#[test]
fn the_builtin_profile_holds_the_model_md_defaults() {
    let p = Profile::builtin().unwrap();
    let j = p.to_json().unwrap();
    assert_eq!(j["rover"]["mass_kg"], 38.5);
    assert_eq!(j["rover"]["wheel_count"], 4);
    assert_eq!(j["rover"]["wheel_radius_m"], 0.09);
    // Degrees read back exactly, so the shortest decimal is the file's.
    assert_eq!(j["rover"]["wheel_angular_velocity_deg_s"], 10.0);
    assert_eq!(j["limits"]["max_roll_deg"], 10.0);
    assert_eq!(j["cost"]["w_distance"], 0.2);
    assert_eq!(j["cost"]["w_slip"], 0.5);
    assert_eq!(j["cost"]["curve_mode"], "signed");
    assert_eq!(j["cost"]["transient_radius_m"], 2.0);
    assert_eq!(j["cost"]["risk_std"], 0.0);
    let curves = j["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 10);
    assert_eq!(curves[7]["slip_rate_per_s"], -0.05);
    assert_eq!(
        curves[7]["coefficients"],
        json!([-2824.0, 2921.0, -0.03337, -115.1])
    );
    assert_eq!(curves[0]["output"], "percent");
    assert_eq!(curves[0]["clamp"], json!([0.0, 1.0]));
    assert_eq!(p.map.start_m, [1.0, 1.0]);
    assert_eq!(p.map.goal_m, [18.0, 18.0]);
    assert_eq!(p.planner, PlannerConfig::PAPER_ROVER);
    assert_eq!(j["planner"]["memory_budget_mib"], 64.0);
    assert_eq!(j["planner"]["hysteresis_fraction"], 0.02);
    assert_eq!(j["planner"]["max_expansions_per_replan"], 0);
}

#[test]
fn a_partial_profile_overrides_only_what_it_names() {
    let p = Profile::from_toml_str("[cost]\nw-slip = 0.9\n[rover]\nmass-kg = 50\n", "t").unwrap();
    assert_eq!(p.traversability.cost().w_slip, 0.9);
    assert_eq!(p.traversability.rover().mass_kg, 50.0);
    assert_eq!(p.traversability.rover().wheel_count, 4);
    assert_eq!(p.traversability.curves().len(), 10);
}

#[test]
fn curves_given_replace_the_whole_default_set() {
    let text = "[cost]\ncurve-mode = \"all\"\n[[curves]]\nslip-rate-per-s = 0.03\nmodel = \"logistic\"\ncoefficients = [80, 0.3, 12]\n";
    let p = Profile::from_toml_str(text, "t").unwrap();
    assert_eq!(p.traversability.curves().len(), 1);
    assert_eq!(
        p.traversability.curves().curves()[0].model(),
        CurveModel::Logistic
    );
}

fn error_of(text: &str) -> String {
    Profile::from_toml_str(text, "bad.toml").unwrap_err().to_string()
}

#[test]
fn bad_profiles_are_refused_with_the_key_named() {
    let e = error_of("[rover]\nmasss-kg = 3\n");
    assert!(e.contains("masss-kg"), "{e}");
    let e = error_of("[rover]\nmass-kg = -1\n");
    assert!(e.contains("rover.mass-kg") && e.contains("(0, 10000]"), "{e}");
    let e = error_of("[rover]\nmass-kg = nan\n");
    assert!(e.contains("rover.mass-kg") && e.contains("finite"), "{e}");
    let e = error_of("[limits]\nmax-roll-deg = 95\n");
    assert!(e.contains("limits.max-roll-deg"), "{e}");
    let e = error_of("[cost]\nw-slip = 1.5\n");
    assert!(e.contains("cost.w-slip"), "{e}");
    let e = error_of("[cost]\nrisk-std = -0.5\n");
    assert!(e.contains("cost.risk-std") && e.contains("[0, 10]"), "{e}");
    let e = error_of("[cost]\nrisk-std = 11\n");
    assert!(e.contains("cost.risk-std") && e.contains("got 11"), "{e}");
    let e = error_of("curves = []\n");
    assert!(e.contains("empty"), "{e}");
    let e = error_of("[[curves]]\nslip-rate-per-s = 0.01\nmodel = \"spline\"\ncoefficients = [1]\n");
    assert!(e.contains("curves[0].model") && e.contains("spline"), "{e}");
    let e = error_of(
        "[[curves]]\nslip-rate-per-s = 0.01\nmodel = \"sigmoid\"\ncoefficients = [1, 2, nan, 4]\n[cost]\ncurve-mode = \"all\"\n",
    );
    assert!(e.contains("coefficient 2"), "{e}");
    let e = error_of("[planner]\nmemory-budget-mib = 0\n");
    assert!(
        e.contains("planner.memory-budget-mib") && e.contains("got 0"),
        "{e}"
    );
    let e = error_of("[planner]\nhysteresis-fraction = 1.0\n");
    assert!(
        e.contains("planner.hysteresis-fraction") && e.contains("[0, 1)"),
        "{e}"
    );
    let e = error_of("[planner]\nmax-expansions-per-replan = -3\n");
    assert!(
        e.contains("planner.max-expansions-per-replan") && e.contains(">= 0"),
        "{e}"
    );
    let e = error_of("[planner]\nworker-threads = 3\n");
    assert!(
        e.contains("planner.worker-threads") && e.contains("[1, 2]"),
        "{e}"
    );
    let e = error_of("[planner]\nmemory-budget = 3\n");
    assert!(e.contains("memory-budget"), "{e}");
    let e = error_of("[rover\n");
    assert!(e.starts_with("profile bad.toml:") && !e.contains('\n'), "{e}");
}

#[test]
fn every_file_in_profiles_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 1);
}

#[test]
fn the_printed_profile_reads_back_as_the_same_profile() {
    let p = Profile::from_toml_str(
        "[cost]\nw-slip = 0.7\nslip-prediction = \"steady\"\nrisk-std = 1.5\n[planner]\nmax-expansions-per-replan = 500\nworker-threads = 2\n",
        "t",
    )
    .unwrap();
    let again = Profile::from_toml_str(&p.to_toml().unwrap(), "printed").unwrap();
    assert_eq!(again, p);
}

#[test]
fn written_curves_read_back_as_a_profile() {
    let p = Profile::builtin().unwrap();
    let text = curves_to_toml(p.traversability.curves().curves(), CurveMode::Signed).unwrap();
    let again = Profile::from_toml_str(&text, "t").unwrap();
    assert_eq!(again.traversability.curves(), p.traversability.curves());
}

#[test]
fn every_number_out_of_its_plausible_range_is_refused_with_its_key() {
    let cases = [
        ("[rover]\nmass-kg = 1e7\n", "rover.mass-kg"),
        ("[rover]\nwheel-count = 0\n", "rover.wheel-count"),
        ("[rover]\nwheel-count = 40\n", "rover.wheel-count"),
        ("[rover]\nwheel-radius-m = 90\n", "rover.wheel-radius-m"),
        ("[rover]\nl-front-m = 1e300\n", "rover.l-front-m"),
        ("[rover]\nl-rear-m = 25\n", "rover.l-rear-m"),
        ("[rover]\ntrack-m = 0\n", "rover.track-m"),
        ("[rover]\nbody-height-m = -0.1\n", "rover.body-height-m"),
        (
            "[rover]\nwheel-angular-velocity-deg-s = 1e9\n",
            "rover.wheel-angular-velocity-deg-s",
        ),
        ("[rover]\ngravity-m-s2 = 981\n", "rover.gravity-m-s2"),
        ("[limits]\nmax-pitch-deg = 0\n", "limits.max-pitch-deg"),
        ("[cost]\nw-distance = 1e6\n", "cost.w-distance"),
        ("[cost]\nn-slip = 1e-300\n", "cost.n-slip"),
        ("[cost]\nclassical-w-roll = 1e4\n", "cost.classical-w-roll"),
        ("[cost]\nclassical-w-pitch = -1\n", "cost.classical-w-pitch"),
        ("[cost]\ntransient-radius-m = 1e5\n", "cost.transient-radius-m"),
        ("[map]\nsize-m = 1e9\n", "map.size-m"),
        ("[map]\nresolution-m = 1e-9\n", "map.resolution-m"),
        ("[map]\nstart-m = [1, 1e300]\n", "map.start-m[1]"),
        ("[map]\ngoal-m = [-1e7, 1]\n", "map.goal-m[0]"),
        (
            "[planner]\nmemory-budget-mib = 1e12\n",
            "planner.memory-budget-mib",
        ),
        (
            "[planner]\nhysteresis-fraction = -0.1\n",
            "planner.hysteresis-fraction",
        ),
        ("[planner]\nworker-threads = 0\n", "planner.worker-threads"),
        ("[planner]\nsearch = \"lattice\"\n", "planner.search"),
        ("[planner]\nheading-horizon-m = -1\n", "planner.heading-horizon-m"),
        (
            "[cost]\ncurve-mode = \"all\"\n[[curves]]\nslip-rate-per-s = 5000\nmodel = \"logistic\"\ncoefficients = [80, 0.3, 12]\n",
            "curves[0].slip-rate-per-s",
        ),
        (
            "[cost]\ncurve-mode = \"all\"\n[[curves]]\nslip-rate-per-s = 0.05\nmodel = \"logistic\"\ncoefficients = [80, 1e200, 12]\n",
            "curves[0].coefficients[1]",
        ),
    ];
    for (text, key) in cases {
        let e = error_of(text);
        assert!(
            e.starts_with("profile bad.toml: ") && e.contains(&format!("{key} must be")),
            "{text:?}: {e}"
        );
    }
    // A profile written in the paper's labels (percent per second) is
    // refused with the conversion, not taken 100 times too fast.
    let e = error_of(
        "[[curves]]\nslip-rate-per-s = -20\nmodel = \"sigmoid\"\ncoefficients = [1, 2, 3, 4]\n[cost]\ncurve-mode = \"all\"\n",
    );
    assert!(
        e.contains("percent per second") && e.contains("is -0.2 /s"),
        "{e}"
    );
}

#[test]
fn the_written_profile_reads_back_to_the_same_bits() {
    // Values that decimal text cannot hold exactly, and degrees whose
    // radians do not convert back by plain `to_degrees`.
    let text = "name = \"odd\"\n[rover]\nmass-kg = 38.49999999999999\nl-front-m = 0.30000000000000004\n\
                wheel-angular-velocity-deg-s = 7.123456789012345\n[limits]\nmax-roll-deg = 13.37\n\
                max-pitch-deg = 0.1\n[cost]\nw-distance = 0.1\nslip-prediction = \"curves\"\nrisk-std = 0.3333333333333333\n\
                [planner]\nmemory-budget-mib = 0.75\nmax-expansions-per-replan = 123456789\n";
    let p = Profile::from_toml_str(text, "t").unwrap();
    let written = p.to_toml().unwrap();
    let again = Profile::from_toml_str(&written, "written").unwrap();
    assert_eq!(again, p);
    let r = (&again.traversability, &p.traversability);
    assert_eq!(
        r.0.rover().wheel_angular_velocity_rad_s.to_bits(),
        r.1.rover().wheel_angular_velocity_rad_s.to_bits()
    );
    assert_eq!(
        r.0.cost().max_roll_rad.to_bits(),
        r.1.cost().max_roll_rad.to_bits()
    );
    assert_eq!(again.to_toml().unwrap(), written);
}

#[test]
fn degrees_are_written_so_that_they_convert_back_exactly() {
    let mut rng = SplitMix64::new(9);
    for _ in 0..20_000 {
        let deg = rng.next_f64() * 3_600.0;
        let rad = deg.to_radians();
        assert_eq!(
            degrees_reading_back(rad).to_radians().to_bits(),
            rad.to_bits(),
            "{deg}"
        );
    }
    assert_eq!(degrees_reading_back(10f64.to_radians()), 10.0);
}

#[test]
fn any_name_is_written_as_toml_that_loads_back() {
    let mut p = Profile::builtin().unwrap();
    p.name = "a \"quoted\" name\u{1}\u{7f}\ttab\nnew line \\ backslash 'single' ]] [x] = #".to_string();
    let written = p.to_toml().unwrap();
    let again = Profile::from_toml_str(&written, "written").unwrap();
    assert_eq!(again.name, p.name);
    assert_eq!(again, p);
}

#[cfg(feature = "json")]
#[test]
fn json_keys_are_the_file_keys_in_snake_case() {
    let j = Profile::builtin().unwrap().to_json().unwrap();
    assert_eq!(j["name"], "paper-rover");
    assert_eq!(j["cost"]["classical_w_roll"], 0.5);
    assert_eq!(j["map"]["start_m"], json!([1.0, 1.0]));
    assert_eq!(j["planner"]["worker_threads"], 2);
    let keys = |v: &Value| {
        v.as_object()
            .map(|m| m.keys().cloned().collect::<Vec<_>>())
            .unwrap()
    };
    assert!(keys(&j["rover"]).iter().all(|k| !k.contains('-')));
    assert!(keys(&j["curves"][0]).iter().all(|k| !k.contains('-')));
}
