//! The profile file as serde reads and writes it: one struct per table,
//! every key present (missing ones come from the built-in profile before
//! it is read), unknown keys refused; TOML both ways and the `profile
//! --json` contract (the same keys in snake_case). No checks here: the
//! values are the file's, in its units (degrees at the edge).

use crate::model::Curve;
use serde::{Deserialize, Serialize};

/// The profile file, every key present (missing ones come from the
/// built-in profile before this is read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct ProfileFile {
    pub(super) name: String,
    pub(super) rover: RoverFile,
    pub(super) limits: LimitsFile,
    pub(super) cost: CostFile,
    pub(super) map: MapFile,
    pub(super) planner: PlannerFile,
    pub(super) curves: Vec<CurveFile>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct PlannerFile {
    pub(super) memory_budget_mib: f64,
    pub(super) hysteresis_fraction: f64,
    pub(super) max_expansions_per_replan: i64,
    pub(super) worker_threads: i64,
    pub(super) search: String,
    pub(super) cut_corners: bool,
    pub(super) heading_horizon_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct RoverFile {
    pub(super) mass_kg: f64,
    pub(super) wheel_count: u32,
    pub(super) wheel_radius_m: f64,
    pub(super) l_front_m: f64,
    pub(super) l_rear_m: f64,
    pub(super) track_m: f64,
    pub(super) body_height_m: f64,
    pub(super) wheel_angular_velocity_deg_s: f64,
    pub(super) gravity_m_s2: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct LimitsFile {
    pub(super) max_roll_deg: f64,
    pub(super) max_pitch_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct CostFile {
    pub(super) w_distance: f64,
    pub(super) w_slip: f64,
    pub(super) n_slip: f64,
    pub(super) classical_w_roll: f64,
    pub(super) classical_w_pitch: f64,
    pub(super) transient_radius_m: f64,
    pub(super) curve_mode: String,
    pub(super) risk_std: f64,
    pub(super) slip_prediction: String,
    pub(super) slip_objective: String,
    pub(super) roll_scale: f64,
    pub(super) turn_weight: f64,
    pub(super) rate_weight: f64,
    pub(super) slip_along: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct MapFile {
    pub(super) size_m: f64,
    pub(super) resolution_m: f64,
    pub(super) start_m: [f64; 2],
    pub(super) goal_m: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct CurveFile {
    pub(super) slip_rate_per_s: f64,
    pub(super) model: String,
    pub(super) coefficients: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) output: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) clamp: Option<[f64; 2]>,
}

impl CurveFile {
    pub(super) fn of(c: &Curve) -> Self {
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
pub(super) struct CurvesFragment {
    pub(super) cost: CurveModeFile,
    pub(super) curves: Vec<CurveFile>,
}

#[derive(Debug, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(super) struct CurveModeFile {
    pub(super) curve_mode: &'static str,
}
