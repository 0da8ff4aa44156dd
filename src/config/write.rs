//! Writing a profile: the resolved profile back into the file's structs
//! (degrees that convert back to the same bits), as TOML or as the
//! `profile --json` contract, and a curve set alone as a profile fragment.

use super::file::{
    CostFile, CurveFile, CurveModeFile, CurvesFragment, LimitsFile, MapFile, PlannerFile, ProfileFile,
    RoverFile,
};
use super::profile::{Profile, ProfileError};
use crate::model::{Curve, CurveMode};
use crate::plan::budget::MIB;
use crate::text::one_line;
#[cfg(feature = "json")]
use serde_json::Value;

/// Degrees that `to_radians` turns back into exactly `rad`, the shortest
/// such decimal near `rad.to_degrees()`: a profile written and read again
/// must give the same bits (`slipnav replay` compares plans bit for bit),
/// and each conversion rounds once.
pub(super) fn degrees_reading_back(rad: f64) -> f64 {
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
                slip_along: k.slip_along.name().to_string(),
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
                search: p.search.name().to_string(),
                cut_corners: p.cut_corners,
                heading_horizon_m: p.heading_horizon_m,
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
///
/// ```
/// use slipnav::config::{Profile, curves_to_toml};
/// use slipnav::model::CurveMode;
///
/// let p = Profile::builtin()?;
/// let text = curves_to_toml(p.traversability.curves().curves(), CurveMode::Signed)?;
/// assert!(text.contains("curve-mode = \"signed\""), "{text}");
/// // The fragment laid over the built-in profile gives the same curves.
/// let again = Profile::from_toml_str(&text, "fragment")?;
/// assert_eq!(again.traversability.curves(), p.traversability.curves());
/// # Ok::<(), slipnav::config::ProfileError>(())
/// ```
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
