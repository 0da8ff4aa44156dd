//! Every check of a profile: the file's values into the model's typed,
//! validated parameters, a refusal naming the profile's key.

use super::file::ProfileFile;
use super::profile::{MapDefaults, Profile, ProfileError};
use crate::model::bounds::{self, ParamError, Range};
use crate::model::{
    CostParams, Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit, RoverParams, SlipAlong,
    SlipObjective, SlipPrediction, Traversability,
};
use crate::plan::SearchKind;
use crate::plan::budget::{MIB, PlannerConfig};
use std::fmt;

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

    /// The model's refusal of a parameter, by the profile's key: a field
    /// the file gives in the model's unit is named by its key (the reason
    /// is the model's, the same words); any other refusal keeps the
    /// model's field name.
    fn param(&self, e: ParamError) -> ProfileError {
        match &e {
            ParamError::OutOfRange { name, reason } => match profile_key(name) {
                Some(key) => self.fail(key, reason.as_str()),
                None => self.fail(name, reason.as_str()),
            },
            ParamError::NoWheelbase => self.fail("rover.l-front-m", "plus l-rear-m must be > 0"),
            _ => self.fail(e.name(), e.reason()),
        }
    }

    /// Whether the model refused a field that comes before the file's own
    /// checks in degrees (one of `before`, in the model's order).
    fn refused_before<T>(&self, checked: &Result<T, ParamError>, before: &[&str]) -> bool {
        matches!(checked, Err(ParamError::OutOfRange { name, .. }) if before.contains(name))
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

/// The model's fields that the profile names in the same unit, and their keys.
const KEYS: [(&str, &str); 18] = [
    ("rover.mass_kg", "rover.mass-kg"),
    ("rover.wheel_count", "rover.wheel-count"),
    ("rover.wheel_radius_m", "rover.wheel-radius-m"),
    ("rover.l_front_m", "rover.l-front-m"),
    ("rover.l_rear_m", "rover.l-rear-m"),
    ("rover.track_m", "rover.track-m"),
    ("rover.body_height_m", "rover.body-height-m"),
    ("rover.gravity_m_s2", "rover.gravity-m-s2"),
    ("cost.w_distance", "cost.w-distance"),
    ("cost.w_slip", "cost.w-slip"),
    ("cost.n_slip", "cost.n-slip"),
    ("cost.classical_w_roll", "cost.classical-w-roll"),
    ("cost.classical_w_pitch", "cost.classical-w-pitch"),
    ("cost.transient_radius_m", "cost.transient-radius-m"),
    ("cost.risk_std", "cost.risk-std"),
    ("cost.roll_scale", "cost.roll-scale"),
    ("cost.turn_weight", "cost.turn-weight"),
    ("cost.rate_weight", "cost.rate-weight"),
];

/// The profile key of a model field given in the same unit.
fn profile_key(name: &str) -> Option<&'static str> {
    KEYS.iter().find(|(field, _)| *field == name).map(|&(_, key)| key)
}

/// The rover's fields that the model checks before the wheel speed.
const ROVER_BEFORE_DEGREES: &[&str] = &[
    "rover.mass_kg",
    "rover.wheel_count",
    "rover.wheel_radius_m",
    "rover.l_front_m",
    "rover.l_rear_m",
    "rover.track_m",
    "rover.body_height_m",
];

/// The cost's fields that the model checks before the limits.
const COST_BEFORE_DEGREES: &[&str] = &[
    "cost.w_distance",
    "cost.w_slip",
    "cost.n_slip",
    "cost.classical_w_roll",
    "cost.classical_w_pitch",
];

/// Every check of a profile: the file's values into typed, validated
/// parameters.
pub(super) fn validate(file: &ProfileFile, origin: &str) -> Result<Profile, ProfileError> {
    use bounds::*;
    let c = Check { origin };
    let r = &file.rover;
    let rover = RoverParams {
        mass_kg: r.mass_kg,
        wheel_count: r.wheel_count,
        wheel_radius_m: r.wheel_radius_m,
        l_front_m: r.l_front_m,
        l_rear_m: r.l_rear_m,
        track_m: r.track_m,
        body_height_m: r.body_height_m,
        wheel_angular_velocity_rad_s: r.wheel_angular_velocity_deg_s.to_radians(),
        gravity_m_s2: r.gravity_m_s2,
    };
    let checked = rover.checked();
    // The file gives the wheel speed in degrees: its key is checked in the
    // file's unit, at its place in the model's order.
    if !c.refused_before(&checked, ROVER_BEFORE_DEGREES) {
        c.number(
            "rover.wheel-angular-velocity-deg-s",
            r.wheel_angular_velocity_deg_s,
            WHEEL_ANGULAR_VELOCITY_DEG_S,
        )?;
    }
    let rover = checked.map_err(|e| c.param(e))?;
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
    let slip_along = SlipAlong::from_name(&k.slip_along).ok_or_else(|| {
        c.fail(
            "cost.slip-along",
            format!("must be \"destination\" or \"edge\", got {:?}", k.slip_along),
        )
    })?;
    let limits = &file.limits;
    let cost = CostParams {
        w_distance: k.w_distance,
        w_slip: k.w_slip,
        n_slip: k.n_slip,
        classical_w_roll: k.classical_w_roll,
        classical_w_pitch: k.classical_w_pitch,
        max_roll_rad: limits.max_roll_deg.to_radians(),
        max_pitch_rad: limits.max_pitch_deg.to_radians(),
        transient_radius_m: k.transient_radius_m,
        curve_mode,
        risk_std: k.risk_std,
        slip_prediction,
        slip_objective,
        roll_scale: k.roll_scale,
        turn_weight: k.turn_weight,
        rate_weight: k.rate_weight,
        slip_along,
    };
    // The ranges here; the options' combinations are the model's to refuse
    // when it is built, below.
    let checked = cost.check_ranges();
    // The limits are in degrees in the file: checked in the file's unit, at
    // their place in the model's order.
    if !c.refused_before(&checked, COST_BEFORE_DEGREES) {
        c.number("limits.max-roll-deg", limits.max_roll_deg, LIMIT_DEG)?;
        c.number("limits.max-pitch-deg", limits.max_pitch_deg, LIMIT_DEG)?;
    }
    checked.map_err(|e| c.param(e))?;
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
    let search = SearchKind::parse(&pl.search).ok_or_else(|| {
        c.fail(
            "planner.search",
            format!("must be \"grid\" or \"heading\", got {:?}", pl.search),
        )
    })?;
    let planner = PlannerConfig {
        // Whole bytes; at most 2^40, so the product is exact.
        memory_budget_bytes: (budget_mib * MIB as f64) as u64,
        hysteresis_fraction,
        max_expansions_per_replan,
        // 1 or 2, checked above.
        worker_threads: worker_threads as usize,
        search,
        cut_corners: pl.cut_corners,
        heading_horizon_m: c.number(
            "planner.heading-horizon-m",
            pl.heading_horizon_m,
            bounds::HEADING_HORIZON_M,
        )?,
    };
    // Checked again against the same bounds, in SI units; a refusal
    // names the model's field, not the file's key.
    let traversability =
        Traversability::new(rover, cost, curves).map_err(|e| c.fail(e.name(), e.reason()))?;
    Ok(Profile {
        name: file.name.clone(),
        traversability,
        map,
        planner,
    })
}
