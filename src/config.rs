//! Profile loader: TOML parameter files (profiles/) into the model's typed
//! parameters. Strict: unknown keys are refused, every value is validated
//! with an error naming the key. A profile need only hold the keys it
//! changes; the rest come from the built-in `paper-rover` profile, which is
//! `profiles/paper-rover.toml` compiled in.

use crate::model::{
    CostParams, Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit, RoverParams, Traversability,
};
use crate::plan::budget::{MIB, PlannerConfig};
use serde::Deserialize;
use serde_json::{Value, json};
use std::path::Path;
use thiserror::Error;

/// The built-in profile.
pub const PAPER_ROVER_TOML: &str = include_str!("../profiles/paper-rover.toml");

/// Largest `cost.risk-std` (kappa) accepted: beyond it the spread term
/// outweighs the slip itself by an order of magnitude (the curves' std is
/// at most 0.5), which is a typo rather than a risk attitude.
pub const MAX_RISK_STD: f64 = 10.0;

/// Why a profile could not be used.
#[derive(Debug, Error)]
pub enum ProfileError {
    #[error("cannot read profile {path}: {reason}")]
    Read { path: String, reason: String },
    #[error("profile {origin}: {reason}")]
    Syntax { origin: String, reason: String },
    #[error("profile {origin}: {key} {reason}")]
    Invalid {
        origin: String,
        key: String,
        reason: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct ProfileFile {
    name: String,
    rover: RoverFile,
    limits: LimitsFile,
    cost: CostFile,
    map: MapFile,
    planner: PlannerFile,
    curves: Vec<CurveFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct PlannerFile {
    memory_budget_mib: f64,
    hysteresis_fraction: f64,
    max_expansions_per_replan: i64,
    worker_threads: i64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct RoverFile {
    mass_kg: f64,
    wheel_count: u32,
    wheel_radius_m: f64,
    l_front_m: f64,
    l_rear_m: f64,
    track_m: f64,
    body_height_m: f64,
    wheel_angular_velocity_deg_s: f64,
    gravity_m_s2: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct LimitsFile {
    max_roll_deg: f64,
    max_pitch_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct CostFile {
    w_distance: f64,
    w_slip: f64,
    n_slip: f64,
    classical_w_roll: f64,
    classical_w_pitch: f64,
    transient_radius_m: f64,
    curve_mode: String,
    risk_std: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct MapFile {
    size_m: f64,
    resolution_m: f64,
    start_m: [f64; 2],
    goal_m: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct CurveFile {
    slip_rate_per_s: f64,
    model: String,
    coefficients: Vec<f64>,
    #[serde(default)]
    output: Option<String>,
    #[serde(default)]
    clamp: Option<[f64; 2]>,
}

/// Default map and mission of a profile (the paper's section 4.3 set-up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapDefaults {
    pub size_m: f64,
    pub resolution_m: f64,
    pub start_m: [f64; 2],
    pub goal_m: [f64; 2],
}

/// A resolved, validated profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub name: String,
    pub traversability: Traversability,
    pub map: MapDefaults,
    pub planner: PlannerConfig,
}

/// Overlays `top` on `base`: tables merge key by key, anything else
/// (values, arrays such as `curves`) replaces. Iterative, depth-bounded by
/// the document.
fn overlay(base: &mut toml::Table, top: toml::Table) {
    let mut stack = vec![(base, top)];
    while let Some((into, from)) = stack.pop() {
        let mut nested = toml::Table::new();
        for (key, value) in from {
            match value {
                toml::Value::Table(t) if into.get(&key).is_some_and(toml::Value::is_table) => {
                    nested.insert(key, toml::Value::Table(t));
                }
                v => {
                    into.insert(key, v);
                }
            }
        }
        // `iter_mut` hands out disjoint borrows, so nested pairs can be queued.
        for (key, value) in into.iter_mut() {
            if let (toml::Value::Table(inner), Some(toml::Value::Table(t))) =
                (value, nested.remove(key.as_str()))
            {
                stack.push((inner, t));
            }
        }
    }
}

struct Check<'a> {
    origin: &'a str,
}

impl Check<'_> {
    fn fail(&self, key: &str, reason: impl Into<String>) -> ProfileError {
        ProfileError::Invalid {
            origin: self.origin.to_string(),
            key: key.to_string(),
            reason: reason.into(),
        }
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, ProfileError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.fail(key, format!("must be a finite number, got {v}")))
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, ProfileError> {
        let v = self.finite(key, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(key, format!("must be > 0, got {v}")))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64, ProfileError> {
        let v = self.finite(key, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(key, format!("must be >= 0, got {v}")))
        }
    }

    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, open_lo: bool) -> Result<f64, ProfileError> {
        let v = self.finite(key, v)?;
        let above = if open_lo { v > lo } else { v >= lo };
        if above && v <= hi {
            Ok(v)
        } else {
            let bracket = if open_lo { "(" } else { "[" };
            Err(self.fail(key, format!("must be in {bracket}{lo}, {hi}], got {v}")))
        }
    }
}

impl Profile {
    /// The built-in `paper-rover` profile.
    pub fn builtin() -> Result<Self, ProfileError> {
        Self::from_toml_str("", "built-in paper-rover")
    }

    /// Loads a profile file over the built-in defaults.
    pub fn load(path: &Path) -> Result<Self, ProfileError> {
        let text = std::fs::read_to_string(path).map_err(|e| ProfileError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Loads the profile at `path`, or the built-in one for `None`.
    pub fn load_or_builtin(path: Option<&Path>) -> Result<Self, ProfileError> {
        match path {
            Some(p) => Self::load(p),
            None => Self::builtin(),
        }
    }

    /// Parses profile text laid over the built-in defaults; `origin` names
    /// it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ProfileError> {
        let syntax = |origin: &str, e: toml::de::Error| ProfileError::Syntax {
            origin: origin.to_string(),
            // toml's messages span lines; keep the first, which names the
            // line and the problem, and the message proper.
            reason: one_line(&e.to_string()),
        };
        let mut merged: toml::Table =
            toml::from_str(PAPER_ROVER_TOML).map_err(|e| syntax("built-in paper-rover", e))?;
        let top: toml::Table = toml::from_str(text).map_err(|e| syntax(origin, e))?;
        overlay(&mut merged, top);
        let file: ProfileFile = toml::Value::Table(merged)
            .try_into()
            .map_err(|e| syntax(origin, e))?;
        Self::validate(file, origin)
    }

    fn validate(file: ProfileFile, origin: &str) -> Result<Self, ProfileError> {
        let c = Check { origin };
        let r = &file.rover;
        if r.wheel_count == 0 {
            return Err(c.fail("rover.wheel-count", "must be at least 1"));
        }
        let rover = RoverParams {
            mass_kg: c.positive("rover.mass-kg", r.mass_kg)?,
            wheel_count: r.wheel_count,
            wheel_radius_m: c.positive("rover.wheel-radius-m", r.wheel_radius_m)?,
            l_front_m: c.non_negative("rover.l-front-m", r.l_front_m)?,
            l_rear_m: c.non_negative("rover.l-rear-m", r.l_rear_m)?,
            track_m: c.positive("rover.track-m", r.track_m)?,
            body_height_m: c.non_negative("rover.body-height-m", r.body_height_m)?,
            wheel_angular_velocity_rad_s: c
                .positive(
                    "rover.wheel-angular-velocity-deg-s",
                    r.wheel_angular_velocity_deg_s,
                )?
                .to_radians(),
            gravity_m_s2: c.positive("rover.gravity-m-s2", r.gravity_m_s2)?,
        };
        if rover.wheelbase_m() <= 0.0 {
            return Err(c.fail("rover.l-front-m", "plus l-rear-m must be > 0"));
        }
        let k = &file.cost;
        let curve_mode = CurveMode::from_name(&k.curve_mode).ok_or_else(|| {
            c.fail(
                "cost.curve-mode",
                format!("must be \"signed\" or \"all\", got \"{}\"", k.curve_mode),
            )
        })?;
        let cost = CostParams {
            w_distance: c.positive("cost.w-distance", k.w_distance)?,
            w_slip: c.within("cost.w-slip", k.w_slip, 0.0, 1.0, false)?,
            n_slip: c.positive("cost.n-slip", k.n_slip)?,
            classical_w_roll: c.non_negative("cost.classical-w-roll", k.classical_w_roll)?,
            classical_w_pitch: c.non_negative("cost.classical-w-pitch", k.classical_w_pitch)?,
            max_roll_rad: c
                .within("limits.max-roll-deg", file.limits.max_roll_deg, 0.0, 90.0, true)?
                .to_radians(),
            max_pitch_rad: c
                .within("limits.max-pitch-deg", file.limits.max_pitch_deg, 0.0, 90.0, true)?
                .to_radians(),
            transient_radius_m: c.non_negative("cost.transient-radius-m", k.transient_radius_m)?,
            curve_mode,
            risk_std: c.within("cost.risk-std", k.risk_std, 0.0, MAX_RISK_STD, false)?,
        };
        let mut curves = Vec::with_capacity(file.curves.len());
        for (i, cf) in file.curves.iter().enumerate() {
            let key = format!("curves[{i}]");
            let model = CurveModel::from_name(&cf.model).ok_or_else(|| {
                let known: Vec<&str> = CurveModel::ALL.iter().map(|m| m.name()).collect();
                c.fail(
                    &format!("{key}.model"),
                    format!("\"{}\" is not one of {}", cf.model, known.join(", ")),
                )
            })?;
            let output = match cf.output.as_deref() {
                None | Some("percent") => OutputUnit::Percent,
                Some("ratio") => OutputUnit::Ratio,
                Some(other) => {
                    return Err(c.fail(
                        &format!("{key}.output"),
                        format!("must be \"percent\" or \"ratio\", got \"{other}\""),
                    ));
                }
            };
            let curve = Curve::new(
                cf.slip_rate_per_s,
                model,
                &cf.coefficients,
                output,
                cf.clamp.unwrap_or([0.0, 1.0]),
            )
            .map_err(|e| c.fail(&key, e.to_string()))?;
            curves.push(curve);
        }
        let curves =
            CurveSet::new(curves, curve_mode).map_err(|e: CurveError| c.fail("curves", e.to_string()))?;
        let m = &file.map;
        let map = MapDefaults {
            size_m: c.positive("map.size-m", m.size_m)?,
            resolution_m: c.positive("map.resolution-m", m.resolution_m)?,
            start_m: [
                c.finite("map.start-m", m.start_m[0])?,
                c.finite("map.start-m", m.start_m[1])?,
            ],
            goal_m: [
                c.finite("map.goal-m", m.goal_m[0])?,
                c.finite("map.goal-m", m.goal_m[1])?,
            ],
        };
        let pl = &file.planner;
        let budget_mib = c.positive("planner.memory-budget-mib", pl.memory_budget_mib)?;
        // Whole bytes; a budget beyond u64 bytes is no budget at all.
        if budget_mib * MIB as f64 >= u64::MAX as f64 {
            return Err(c.fail(
                "planner.memory-budget-mib",
                format!("is too large, got {budget_mib}"),
            ));
        }
        let hysteresis_fraction = c.finite("planner.hysteresis-fraction", pl.hysteresis_fraction)?;
        if !(0.0..1.0).contains(&hysteresis_fraction) {
            return Err(c.fail(
                "planner.hysteresis-fraction",
                format!("must be in [0, 1), got {hysteresis_fraction}"),
            ));
        }
        let max_expansions_per_replan = u64::try_from(pl.max_expansions_per_replan).map_err(|_| {
            c.fail(
                "planner.max-expansions-per-replan",
                format!(
                    "must be >= 0 (0 = unbounded), got {}",
                    pl.max_expansions_per_replan
                ),
            )
        })?;
        let worker_threads = match pl.worker_threads {
            1 | 2 => pl.worker_threads as usize,
            n => {
                return Err(c.fail(
                    "planner.worker-threads",
                    format!("must be 1 or 2 (the flight computer has 2 cores), got {n}"),
                ));
            }
        };
        let planner = PlannerConfig {
            memory_budget_bytes: (budget_mib * MIB as f64) as u64,
            hysteresis_fraction,
            max_expansions_per_replan,
            worker_threads,
        };
        Ok(Self {
            name: file.name,
            traversability: Traversability { rover, cost, curves },
            map,
            planner,
        })
    }

    /// The resolved profile as the `profile --json` contract (degrees at the edge).
    pub fn to_json(&self) -> Value {
        let t = &self.traversability;
        let r = &t.rover;
        let k = &t.cost;
        let curves: Vec<Value> = t
            .curves
            .curves()
            .iter()
            .map(|c| {
                json!({
                    "slip_rate_per_s": c.slip_rate_per_s(),
                    "model": c.model().name(),
                    "coefficients": c.coefficients(),
                    "output": c.output().name(),
                    "clamp": c.clamp(),
                })
            })
            .collect();
        json!({
            "name": self.name,
            "rover": {
                "mass_kg": r.mass_kg,
                "wheel_count": r.wheel_count,
                "wheel_radius_m": r.wheel_radius_m,
                "l_front_m": r.l_front_m,
                "l_rear_m": r.l_rear_m,
                "track_m": r.track_m,
                "body_height_m": r.body_height_m,
                "wheel_angular_velocity_deg_s": r.wheel_angular_velocity_rad_s.to_degrees(),
                "gravity_m_s2": r.gravity_m_s2,
            },
            "limits": {
                "max_roll_deg": k.max_roll_rad.to_degrees(),
                "max_pitch_deg": k.max_pitch_rad.to_degrees(),
            },
            "cost": {
                "w_distance": k.w_distance,
                "w_slip": k.w_slip,
                "n_slip": k.n_slip,
                "classical_w_roll": k.classical_w_roll,
                "classical_w_pitch": k.classical_w_pitch,
                "transient_radius_m": k.transient_radius_m,
                "curve_mode": k.curve_mode.name(),
                "risk_std": k.risk_std,
            },
            "map": {
                "size_m": self.map.size_m,
                "resolution_m": self.map.resolution_m,
                "start_m": self.map.start_m,
                "goal_m": self.map.goal_m,
            },
            "planner": {
                "memory_budget_mib": self.planner.memory_budget_bytes as f64 / MIB as f64,
                "hysteresis_fraction": self.planner.hysteresis_fraction,
                "max_expansions_per_replan": self.planner.max_expansions_per_replan,
                "worker_threads": self.planner.worker_threads,
            },
            "curves": curves,
        })
    }
}

/// Folds a multi-line message onto one line.
pub fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Writes a curve set as a profile fragment that `--profile` accepts
/// (used by tools that produce curves, e.g. fitting).
pub fn curves_to_toml(curves: &[Curve], curve_mode: CurveMode) -> String {
    format!(
        "[cost]\ncurve-mode = \"{}\"\n\n{}",
        curve_mode.name(),
        curve_entries_toml(curves)
    )
}

/// The `[[curves]]` entries of a curve set.
fn curve_entries_toml(curves: &[Curve]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for c in curves {
        let coefficients: Vec<String> = c.coefficients().iter().map(|v| format!("{v:?}")).collect();
        let [lo, hi] = c.clamp();
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "[[curves]]\nslip-rate-per-s = {:?}\nmodel = \"{}\"\ncoefficients = [{}]\noutput = \"{}\"\nclamp = [{lo:?}, {hi:?}]\n",
            c.slip_rate_per_s(),
            c.model().name(),
            coefficients.join(", "),
            c.output().name(),
        );
    }
    out
}

impl Profile {
    /// The resolved profile as a complete TOML profile (degrees at the edge).
    pub fn to_toml(&self) -> String {
        let t = &self.traversability;
        let r = &t.rover;
        let k = &t.cost;
        let m = &self.map;
        format!(
            "name = {:?}\n\n[rover]\nmass-kg = {:?}\nwheel-count = {}\nwheel-radius-m = {:?}\nl-front-m = {:?}\n\
             l-rear-m = {:?}\ntrack-m = {:?}\nbody-height-m = {:?}\nwheel-angular-velocity-deg-s = {:?}\n\
             gravity-m-s2 = {:?}\n\n[limits]\nmax-roll-deg = {:?}\nmax-pitch-deg = {:?}\n\n[cost]\n\
             w-distance = {:?}\nw-slip = {:?}\nn-slip = {:?}\nclassical-w-roll = {:?}\nclassical-w-pitch = {:?}\n\
             transient-radius-m = {:?}\ncurve-mode = \"{}\"\nrisk-std = {:?}\n\n[map]\nsize-m = {:?}\nresolution-m = {:?}\n\
             start-m = [{:?}, {:?}]\ngoal-m = [{:?}, {:?}]\n\n[planner]\nmemory-budget-mib = {:?}\n\
             hysteresis-fraction = {:?}\nmax-expansions-per-replan = {}\nworker-threads = {}\n\n{}",
            self.name,
            r.mass_kg,
            r.wheel_count,
            r.wheel_radius_m,
            r.l_front_m,
            r.l_rear_m,
            r.track_m,
            r.body_height_m,
            r.wheel_angular_velocity_rad_s.to_degrees(),
            r.gravity_m_s2,
            k.max_roll_rad.to_degrees(),
            k.max_pitch_rad.to_degrees(),
            k.w_distance,
            k.w_slip,
            k.n_slip,
            k.classical_w_roll,
            k.classical_w_pitch,
            k.transient_radius_m,
            k.curve_mode.name(),
            k.risk_std,
            m.size_m,
            m.resolution_m,
            m.start_m[0],
            m.start_m[1],
            m.goal_m[0],
            m.goal_m[1],
            self.planner.memory_budget_bytes as f64 / MIB as f64,
            self.planner.hysteresis_fraction,
            self.planner.max_expansions_per_replan,
            self.planner.worker_threads,
            curve_entries_toml(t.curves.curves()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_profile_holds_the_model_md_defaults() {
        let p = Profile::builtin().unwrap();
        let j = p.to_json();
        assert_eq!(j["rover"]["mass_kg"], 38.5);
        assert_eq!(j["rover"]["wheel_count"], 4);
        assert_eq!(j["rover"]["wheel_radius_m"], 0.09);
        assert!((j["rover"]["wheel_angular_velocity_deg_s"].as_f64().unwrap() - 10.0).abs() < 1e-12);
        assert!((j["limits"]["max_roll_deg"].as_f64().unwrap() - 10.0).abs() < 1e-12);
        assert_eq!(j["cost"]["w_distance"], 0.2);
        assert_eq!(j["cost"]["w_slip"], 0.5);
        assert_eq!(j["cost"]["curve_mode"], "signed");
        assert_eq!(j["cost"]["transient_radius_m"], 2.0);
        assert_eq!(j["cost"]["risk_std"], 0.0);
        let curves = j["curves"].as_array().unwrap();
        assert_eq!(curves.len(), 10);
        assert_eq!(curves[7]["slip_rate_per_s"], -5.0);
        assert_eq!(
            curves[7]["coefficients"],
            json!([-2824.0, 2921.0, -0.03337, -115.1])
        );
        assert_eq!(curves[0]["output"], "percent");
        assert_eq!(curves[0]["clamp"], json!([0.0, 1.0]));
        assert_eq!(p.map.start_m, [1.0, 1.0]);
        assert_eq!(p.map.goal_m, [18.0, 18.0]);
        assert_eq!(p.planner, PlannerConfig::DEFAULT);
        assert_eq!(j["planner"]["memory_budget_mib"], 64.0);
        assert_eq!(j["planner"]["hysteresis_fraction"], 0.02);
        assert_eq!(j["planner"]["max_expansions_per_replan"], 0);
    }

    #[test]
    fn a_partial_profile_overrides_only_what_it_names() {
        let p = Profile::from_toml_str("[cost]\nw-slip = 0.9\n[rover]\nmass-kg = 50\n", "t").unwrap();
        assert_eq!(p.traversability.cost.w_slip, 0.9);
        assert_eq!(p.traversability.rover.mass_kg, 50.0);
        assert_eq!(p.traversability.rover.wheel_count, 4);
        assert_eq!(p.traversability.curves.len(), 10);
    }

    #[test]
    fn curves_given_replace_the_whole_default_set() {
        let text = "[cost]\ncurve-mode = \"all\"\n[[curves]]\nslip-rate-per-s = 3\nmodel = \"logistic\"\ncoefficients = [80, 0.3, 12]\n";
        let p = Profile::from_toml_str(text, "t").unwrap();
        assert_eq!(p.traversability.curves.len(), 1);
        assert_eq!(p.traversability.curves.curves()[0].model(), CurveModel::Logistic);
    }

    fn error_of(text: &str) -> String {
        Profile::from_toml_str(text, "bad.toml").unwrap_err().to_string()
    }

    #[test]
    fn bad_profiles_are_refused_with_the_key_named() {
        let e = error_of("[rover]\nmasss-kg = 3\n");
        assert!(e.contains("masss-kg"), "{e}");
        let e = error_of("[rover]\nmass-kg = -1\n");
        assert!(e.contains("rover.mass-kg") && e.contains("> 0"), "{e}");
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
        let e = error_of("[[curves]]\nslip-rate-per-s = 1\nmodel = \"spline\"\ncoefficients = [1]\n");
        assert!(e.contains("curves[0].model") && e.contains("spline"), "{e}");
        let e = error_of(
            "[[curves]]\nslip-rate-per-s = 1\nmodel = \"sigmoid\"\ncoefficients = [1, 2, nan, 4]\n[cost]\ncurve-mode = \"all\"\n",
        );
        assert!(e.contains("coefficient 2"), "{e}");
        let e = error_of("[planner]\nmemory-budget-mib = 0\n");
        assert!(
            e.contains("planner.memory-budget-mib") && e.contains("> 0"),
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
            e.contains("planner.worker-threads") && e.contains("1 or 2"),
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
            "[cost]\nw-slip = 0.7\nrisk-std = 1.5\n[planner]\nmax-expansions-per-replan = 500\nworker-threads = 2\n",
            "t",
        )
        .unwrap();
        let again = Profile::from_toml_str(&p.to_toml(), "printed").unwrap();
        assert_eq!(again.planner, p.planner);
        assert_eq!(again.traversability.cost, p.traversability.cost);
        assert_eq!(again.traversability.curves, p.traversability.curves);
        assert_eq!(again.map, p.map);
        let r = (again.traversability.rover, p.traversability.rover);
        assert!((r.0.wheel_angular_velocity_rad_s - r.1.wheel_angular_velocity_rad_s).abs() < 1e-12);
        assert_eq!(r.0.mass_kg, r.1.mass_kg);
    }

    #[test]
    fn written_curves_read_back_as_a_profile() {
        let p = Profile::builtin().unwrap();
        let text = curves_to_toml(p.traversability.curves.curves(), CurveMode::Signed);
        let again = Profile::from_toml_str(&text, "t").unwrap();
        assert_eq!(again.traversability.curves, p.traversability.curves);
    }
}
