//! Profile loader: TOML parameter files (profiles/) into the model's typed
//! parameters. Strict: unknown keys are refused, every value is checked
//! against a plausible range ([`bounds`]) with an error naming the key. A
//! profile need only hold the keys it changes; the rest come from the
//! built-in `paper-rover` profile, which is `profiles/paper-rover.toml`
//! compiled in.
//!
//! One description of the file: the `*File` structs below are read and
//! written by serde (TOML both ways with the `toml` crate, and the
//! `profile --json` contract, the same keys in snake_case), and
//! `Profile::validate` is the only place that checks them.

use crate::model::bounds::{self, Range};
use crate::model::{
    CostParams, Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit, RoverParams, SlipObjective,
    SlipPrediction, Traversability,
};
use crate::plan::budget::{MIB, PlannerConfig};
use crate::text::one_line;
use serde::{Deserialize, Serialize};
#[cfg(feature = "json")]
use serde_json::Value;
use std::fmt;
use std::path::Path;
use thiserror::Error;

/// The built-in profile.
pub const PAPER_ROVER_TOML: &str = include_str!("../profiles/paper-rover.toml");

/// The overlay that turns the built-in cost into the paper's own (eq. 16).
pub const PAPER_COST_TOML: &str = include_str!("../profiles/paper-cost.toml");

/// Why a profile could not be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The file could not be read.
    #[error("cannot read profile {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why not.
        reason: String,
    },
    /// Not TOML, an unknown key or a value of the wrong type.
    #[error("profile {origin}: {reason}")]
    Syntax {
        /// Where the text came from (a path, or a name).
        origin: String,
        /// What the parser said, on one line.
        reason: String,
    },
    /// A value outside its plausible range, or an inconsistent one.
    #[error("profile {origin}: {key} {reason}")]
    Invalid {
        /// Where the text came from.
        origin: String,
        /// The key, e.g. `cost.w-slip`.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The profile could not be written as TOML or JSON.
    #[error("cannot write profile {name:?}: {reason}")]
    Write {
        /// The profile's name.
        name: String,
        /// Why not.
        reason: String,
    },
}

/// The profile file, every key present (missing ones come from the
/// built-in profile before this is read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct PlannerFile {
    memory_budget_mib: f64,
    hysteresis_fraction: f64,
    max_expansions_per_replan: i64,
    worker_threads: i64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct LimitsFile {
    max_roll_deg: f64,
    max_pitch_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    slip_prediction: String,
    slip_objective: String,
    roll_scale: f64,
    turn_weight: f64,
    rate_weight: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct MapFile {
    size_m: f64,
    resolution_m: f64,
    start_m: [f64; 2],
    goal_m: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct CurveFile {
    slip_rate_per_s: f64,
    model: String,
    coefficients: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    output: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    clamp: Option<[f64; 2]>,
}

impl CurveFile {
    fn of(c: &Curve) -> Self {
        Self {
            slip_rate_per_s: c.slip_rate_per_s(),
            model: c.model().name().to_string(),
            coefficients: c.coefficients().to_vec(),
            output: Some(c.output().name().to_string()),
            clamp: Some(c.clamp()),
        }
    }
}

/// A curve set alone, as a fragment that `--profile` lays over the
/// built-in profile.
#[derive(Debug, Serialize)]
#[serde(rename_all = "kebab-case")]
struct CurvesFragment {
    cost: CurveModeFile,
    curves: Vec<CurveFile>,
}

#[derive(Debug, Serialize)]
#[serde(rename_all = "kebab-case")]
struct CurveModeFile {
    curve_mode: &'static str,
}

/// Default map and mission of a profile (the paper's section 4.3 set-up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapDefaults {
    /// Side of a generated map, metres.
    pub size_m: f64,
    /// Cell size, metres.
    pub resolution_m: f64,
    /// Start `[x, y]`, metres.
    pub start_m: [f64; 2],
    /// Goal `[x, y]`, metres.
    pub goal_m: [f64; 2],
}

/// A resolved, validated profile: the rover, its cost model and curves,
/// the default map and the planner's budget.
///
/// ```
/// use slipnav::config::Profile;
///
/// let builtin = Profile::builtin()?;
/// // A profile holds only the keys it changes; the rest are built in.
/// let custom = Profile::from_toml_str("name = \"soft\"\n[cost]\nw-slip = 0.8\n", "example")?;
/// assert_eq!(custom.traversability.cost().w_slip, 0.8);
/// assert_eq!(custom.traversability.rover(), builtin.traversability.rover());
/// // It writes back as a complete profile that loads to the same values.
/// let again = Profile::from_toml_str(&custom.to_toml()?, "round trip")?;
/// assert_eq!(again, custom);
/// // A value outside its plausible range is refused by name.
/// let refused = Profile::from_toml_str("[cost]\nw-slip = 2\n", "bad").unwrap_err();
/// assert!(refused.to_string().contains("cost.w-slip"), "{refused}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The profile's name.
    pub name: String,
    /// The rover, cost and curves.
    pub traversability: Traversability,
    /// Default map and mission.
    pub map: MapDefaults,
    /// The incremental planner's budget and tuning.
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

/// Builds errors that name the profile and the key.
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

    /// `v` if it is finite and in `range`.
    fn number(&self, key: &str, v: f64, range: Range) -> Result<f64, ProfileError> {
        range.check(v).map_err(|reason| self.fail(key, reason))
    }

    /// `v` if it is in `[lo, hi]`.
    fn integer<T: PartialOrd + Copy + fmt::Display>(
        &self,
        key: &str,
        v: T,
        [lo, hi]: [T; 2],
    ) -> Result<T, ProfileError> {
        if lo <= v && v <= hi {
            Ok(v)
        } else {
            Err(self.fail(key, format!("must be in [{lo}, {hi}], got {v}")))
        }
    }
}

/// Degrees that `to_radians` turns back into exactly `rad`, the shortest
/// such decimal near `rad.to_degrees()`: a profile written and read again
/// must give the same bits (`slipnav replay` compares plans bit for bit),
/// and each conversion rounds once.
fn degrees_reading_back(rad: f64) -> f64 {
    let deg = rad.to_degrees();
    // Nine candidates: `deg`, then its neighbours either side, nearest first.
    let mut candidates = [deg; 9];
    let (mut up, mut down) = (deg, deg);
    for k in 0..4 {
        up = up.next_up();
        down = down.next_down();
        candidates[1 + 2 * k] = up;
        candidates[2 + 2 * k] = down;
    }
    candidates
        .into_iter()
        .filter(|d| d.to_radians().to_bits() == rad.to_bits())
        .min_by_key(|d| d.to_string().len())
        .unwrap_or(deg)
}

/// Renames every object key from kebab-case to snake_case (the JSON
/// contract's spelling of the profile's keys). Iterative.
#[cfg(feature = "json")]
fn snake_case_keys(mut value: Value) -> Value {
    let mut stack: Vec<&mut Value> = vec![&mut value];
    while let Some(v) = stack.pop() {
        match v {
            Value::Object(map) => {
                let entries = std::mem::take(map);
                for (key, inner) in entries {
                    map.insert(key.replace('-', "_"), inner);
                }
                stack.extend(map.values_mut());
            }
            Value::Array(items) => stack.extend(items.iter_mut()),
            _ => {}
        }
    }
    value
}

impl Profile {
    /// The built-in `paper-rover` profile.
    pub fn builtin() -> Result<Self, ProfileError> {
        Self::from_toml_str("", "built-in paper-rover")
    }

    /// The built-in profile with the paper's own cost
    /// (`profiles/paper-cost.toml`): the fidelity reference.
    pub fn builtin_paper_cost() -> Result<Self, ProfileError> {
        Self::from_toml_str(PAPER_COST_TOML, "built-in paper-cost")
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
        Self::validate(&file, origin)
    }

    /// Every check of a profile: the file's values into typed, validated
    /// parameters.
    fn validate(file: &ProfileFile, origin: &str) -> Result<Self, ProfileError> {
        use bounds::*;
        let c = Check { origin };
        let r = &file.rover;
        let rover = RoverParams {
            mass_kg: c.number("rover.mass-kg", r.mass_kg, MASS_KG)?,
            wheel_count: c.integer("rover.wheel-count", r.wheel_count, WHEEL_COUNT)?,
            wheel_radius_m: c.number("rover.wheel-radius-m", r.wheel_radius_m, WHEEL_RADIUS_M)?,
            l_front_m: c.number("rover.l-front-m", r.l_front_m, AXLE_OFFSET_M)?,
            l_rear_m: c.number("rover.l-rear-m", r.l_rear_m, AXLE_OFFSET_M)?,
            track_m: c.number("rover.track-m", r.track_m, TRACK_M)?,
            body_height_m: c.number("rover.body-height-m", r.body_height_m, BODY_HEIGHT_M)?,
            wheel_angular_velocity_rad_s: c
                .number(
                    "rover.wheel-angular-velocity-deg-s",
                    r.wheel_angular_velocity_deg_s,
                    WHEEL_ANGULAR_VELOCITY_DEG_S,
                )?
                .to_radians(),
            gravity_m_s2: c.number("rover.gravity-m-s2", r.gravity_m_s2, GRAVITY_M_S2)?,
        };
        if rover.wheelbase_m() <= 0.0 {
            return Err(c.fail("rover.l-front-m", "plus l-rear-m must be > 0"));
        }
        let k = &file.cost;
        let curve_mode = CurveMode::from_name(&k.curve_mode).ok_or_else(|| {
            c.fail(
                "cost.curve-mode",
                format!("must be \"signed\" or \"all\", got {:?}", k.curve_mode),
            )
        })?;
        let slip_prediction = SlipPrediction::from_name(&k.slip_prediction).ok_or_else(|| {
            c.fail(
                "cost.slip-prediction",
                format!(
                    "must be \"curves\", \"steady\" or \"sand\", got {:?}",
                    k.slip_prediction
                ),
            )
        })?;
        let slip_objective = SlipObjective::from_name(&k.slip_objective).ok_or_else(|| {
            c.fail(
                "cost.slip-objective",
                format!("must be \"distance\" or \"time\", got {:?}", k.slip_objective),
            )
        })?;
        let limits = &file.limits;
        let cost = CostParams {
            w_distance: c.number("cost.w-distance", k.w_distance, W_DISTANCE)?,
            w_slip: c.number("cost.w-slip", k.w_slip, W_SLIP)?,
            n_slip: c.number("cost.n-slip", k.n_slip, N_SLIP)?,
            classical_w_roll: c.number("cost.classical-w-roll", k.classical_w_roll, CLASSICAL_WEIGHT)?,
            classical_w_pitch: c.number("cost.classical-w-pitch", k.classical_w_pitch, CLASSICAL_WEIGHT)?,
            max_roll_rad: c
                .number("limits.max-roll-deg", limits.max_roll_deg, LIMIT_DEG)?
                .to_radians(),
            max_pitch_rad: c
                .number("limits.max-pitch-deg", limits.max_pitch_deg, LIMIT_DEG)?
                .to_radians(),
            transient_radius_m: c.number(
                "cost.transient-radius-m",
                k.transient_radius_m,
                TRANSIENT_RADIUS_M,
            )?,
            curve_mode,
            risk_std: c.number("cost.risk-std", k.risk_std, RISK_STD)?,
            slip_prediction,
            slip_objective,
            roll_scale: c.number("cost.roll-scale", k.roll_scale, ROLL_SCALE)?,
            turn_weight: c.number("cost.turn-weight", k.turn_weight, TURN_WEIGHT)?,
            rate_weight: c.number("cost.rate-weight", k.rate_weight, TURN_WEIGHT)?,
        };
        let mut curves = Vec::with_capacity(file.curves.len());
        for (i, cf) in file.curves.iter().enumerate() {
            let key = format!("curves[{i}]");
            let model = CurveModel::from_name(&cf.model).ok_or_else(|| {
                let known: Vec<&str> = CurveModel::ALL.iter().map(|m| m.name()).collect();
                c.fail(
                    &format!("{key}.model"),
                    format!("{:?} is not one of {}", cf.model, known.join(", ")),
                )
            })?;
            let output = match cf.output.as_deref() {
                None | Some("percent") => OutputUnit::Percent,
                Some("ratio") => OutputUnit::Ratio,
                Some(other) => {
                    return Err(c.fail(
                        &format!("{key}.output"),
                        format!("must be \"percent\" or \"ratio\", got {other:?}"),
                    ));
                }
            };
            if cf.slip_rate_per_s.is_finite() {
                SLIP_RATE_PER_S.check(cf.slip_rate_per_s).map_err(|reason| {
                    c.fail(
                        &format!("{key}.slip-rate-per-s"),
                        format!(
                            "{reason} (in 1/s; the paper's labels are percent per second: label {} is {} /s)",
                            cf.slip_rate_per_s,
                            cf.slip_rate_per_s / 100.0
                        ),
                    )
                })?;
            }
            for (j, &coefficient) in cf.coefficients.iter().enumerate() {
                if coefficient.is_finite() {
                    c.number(&format!("{key}.coefficients[{j}]"), coefficient, COEFFICIENT)?;
                }
            }
            // Non-finite values and the curve's own rules: Curve::new says why.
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
            size_m: c.number("map.size-m", m.size_m, MAP_SIZE_M)?,
            resolution_m: c.number("map.resolution-m", m.resolution_m, RESOLUTION_M)?,
            start_m: [
                c.number("map.start-m[0]", m.start_m[0], POINT_M)?,
                c.number("map.start-m[1]", m.start_m[1], POINT_M)?,
            ],
            goal_m: [
                c.number("map.goal-m[0]", m.goal_m[0], POINT_M)?,
                c.number("map.goal-m[1]", m.goal_m[1], POINT_M)?,
            ],
        };
        let pl = &file.planner;
        let budget_mib = c.number(
            "planner.memory-budget-mib",
            pl.memory_budget_mib,
            MEMORY_BUDGET_MIB,
        )?;
        let hysteresis_fraction = c.number(
            "planner.hysteresis-fraction",
            pl.hysteresis_fraction,
            HYSTERESIS_FRACTION,
        )?;
        let max_expansions_per_replan = u64::try_from(pl.max_expansions_per_replan).map_err(|_| {
            c.fail(
                "planner.max-expansions-per-replan",
                format!(
                    "must be >= 0 (0 = unbounded), got {}",
                    pl.max_expansions_per_replan
                ),
            )
        })?;
        let worker_threads = c.integer("planner.worker-threads", pl.worker_threads, WORKER_THREADS)?;
        let planner = PlannerConfig {
            // Whole bytes; at most 2^40, so the product is exact.
            memory_budget_bytes: (budget_mib * MIB as f64) as u64,
            hysteresis_fraction,
            max_expansions_per_replan,
            // 1 or 2, checked above.
            worker_threads: worker_threads as usize,
        };
        // Checked again against the same bounds, in SI units; a refusal
        // names the model's field, not the file's key.
        let traversability =
            Traversability::new(rover, cost, curves).map_err(|e| c.fail(e.name(), e.reason()))?;
        Ok(Self {
            name: file.name.clone(),
            traversability,
            map,
            planner,
        })
    }

    /// The profile as the file describes it (degrees at the edge), every
    /// key filled in.
    fn to_file(&self) -> ProfileFile {
        let t = &self.traversability;
        let (r, k, m, p) = (t.rover(), t.cost(), &self.map, &self.planner);
        ProfileFile {
            name: self.name.clone(),
            rover: RoverFile {
                mass_kg: r.mass_kg,
                wheel_count: r.wheel_count,
                wheel_radius_m: r.wheel_radius_m,
                l_front_m: r.l_front_m,
                l_rear_m: r.l_rear_m,
                track_m: r.track_m,
                body_height_m: r.body_height_m,
                wheel_angular_velocity_deg_s: degrees_reading_back(r.wheel_angular_velocity_rad_s),
                gravity_m_s2: r.gravity_m_s2,
            },
            limits: LimitsFile {
                max_roll_deg: degrees_reading_back(k.max_roll_rad),
                max_pitch_deg: degrees_reading_back(k.max_pitch_rad),
            },
            cost: CostFile {
                w_distance: k.w_distance,
                w_slip: k.w_slip,
                n_slip: k.n_slip,
                classical_w_roll: k.classical_w_roll,
                classical_w_pitch: k.classical_w_pitch,
                transient_radius_m: k.transient_radius_m,
                curve_mode: k.curve_mode.name().to_string(),
                risk_std: k.risk_std,
                slip_prediction: k.slip_prediction.name().to_string(),
                slip_objective: k.slip_objective.name().to_string(),
                roll_scale: k.roll_scale,
                turn_weight: k.turn_weight,
                rate_weight: k.rate_weight,
            },
            map: MapFile {
                size_m: m.size_m,
                resolution_m: m.resolution_m,
                start_m: m.start_m,
                goal_m: m.goal_m,
            },
            planner: PlannerFile {
                // Division by a power of two: exact.
                memory_budget_mib: p.memory_budget_bytes as f64 / MIB as f64,
                hysteresis_fraction: p.hysteresis_fraction,
                max_expansions_per_replan: i64::try_from(p.max_expansions_per_replan).unwrap_or(i64::MAX),
                worker_threads: i64::try_from(p.worker_threads).unwrap_or(i64::MAX),
            },
            curves: t.curves().curves().iter().map(CurveFile::of).collect(),
        }
    }

    /// The resolved profile as a complete TOML profile (degrees at the
    /// edge); [`from_toml_str`](Self::from_toml_str) reads it back to the
    /// same bits.
    pub fn to_toml(&self) -> Result<String, ProfileError> {
        toml::to_string(&self.to_file()).map_err(|e| ProfileError::Write {
            name: self.name.clone(),
            reason: one_line(&e.to_string()),
        })
    }

    /// The resolved profile as the `profile --json` contract: the file's
    /// keys in snake_case (degrees at the edge).
    #[cfg(feature = "json")]
    pub fn to_json(&self) -> Result<Value, ProfileError> {
        serde_json::to_value(self.to_file())
            .map(snake_case_keys)
            .map_err(|e| ProfileError::Write {
                name: self.name.clone(),
                reason: e.to_string(),
            })
    }
}

/// Writes a curve set as a profile fragment that `--profile` accepts
/// (used by tools that produce curves, e.g. fitting).
pub fn curves_to_toml(curves: &[Curve], curve_mode: CurveMode) -> Result<String, ProfileError> {
    let fragment = CurvesFragment {
        cost: CurveModeFile {
            curve_mode: curve_mode.name(),
        },
        curves: curves.iter().map(CurveFile::of).collect(),
    };
    toml::to_string(&fragment).map_err(|e| ProfileError::Write {
        name: "curves".to_string(),
        reason: one_line(&e.to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use serde_json::json;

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
        assert_eq!(p.planner, PlannerConfig::DEFAULT);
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
}
