//! Every check of a profile: the file's values into the model's typed,
//! validated parameters, a refusal naming the profile's key.

use super::file::ProfileFile;
use super::profile::{MapDefaults, Profile, ProfileError};
use crate::model::bounds::{self, Range};
use crate::model::{
    CostParams, Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit, RoverParams, SlipObjective,
    SlipPrediction, Traversability,
};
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

/// Every check of a profile: the file's values into typed, validated
/// parameters.
pub(super) fn validate(file: &ProfileFile, origin: &str) -> Result<Profile, ProfileError> {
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
    Ok(Profile {
        name: file.name.clone(),
        traversability,
        map,
        planner,
    })
}
