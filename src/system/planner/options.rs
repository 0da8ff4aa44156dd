//! How the planner plans: the cost model and mission of a run, and the
//! rules of the degraded modes with the bounds [`FaultRules::checked`]
//! holds them to.

use crate::model::bounds::{RISK_STD, Range};
use crate::model::{CostModel, Traversability};
use crate::plan::budget::PlannerConfig;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The rules of the degraded modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultRules {
    /// No map message and no producer heartbeat for this long: the map is stale.
    pub map_deadline_ns: u64,
    /// No estimate and no estimator heartbeat for this long: the estimator is
    /// silent; an estimate older than this is not fresh.
    pub estimate_deadline_ns: u64,
    /// While stale or degraded, the plan is republished at least this often.
    pub republish_ns: u64,
    /// A stamp this far ahead of the planner's clock is refused.
    pub future_tolerance_ns: u64,
    /// Refused estimates in a row that make the estimator distrusted.
    pub rejected_estimates_for_degraded: u32,
    /// Model mismatch: |residual| above this ...
    pub mismatch_residual: f64,
    /// ... for this long in sim time.
    pub mismatch_duration_s: f64,
    /// The risk-averse slip term used under mismatch (`cost.risk-std`).
    pub mismatch_risk_std: f64,
    /// A goal stamped longer ago than this is refused (`stamp_too_old`).
    pub goal_max_age_ns: u64,
}

impl FaultRules {
    /// 1 s map and estimate deadlines, republish every 0.25 s, 50 ms of
    /// clock tolerance, 3 refused estimates, mismatch above 0.25 for 10 s of
    /// sim time, then kappa = 1.
    pub const DEFAULT: Self = Self {
        map_deadline_ns: 1_000_000_000,
        estimate_deadline_ns: 1_000_000_000,
        republish_ns: 250_000_000,
        future_tolerance_ns: 50_000_000,
        rejected_estimates_for_degraded: 3,
        mismatch_residual: 0.25,
        mismatch_duration_s: 10.0,
        mismatch_risk_std: 1.0,
        goal_max_age_ns: 3_600_000_000_000,
    };

    /// The rules when every field is within its bound ([`DEADLINE_NS`],
    /// [`MISMATCH_DURATION_S`], [`MISMATCH_RESIDUAL`],
    /// [`MISMATCH_RISK_STD`]), else the first field that is not.
    ///
    /// ```
    /// use slipnav::system::planner::{FaultRules, MISMATCH_RISK_STD};
    ///
    /// assert_eq!(FaultRules::DEFAULT.checked(), Ok(FaultRules::DEFAULT));
    /// let risky = FaultRules { mismatch_risk_std: 11.0, ..FaultRules::DEFAULT };
    /// let refused = risky.checked().unwrap_err();
    /// assert_eq!(refused.field, "mismatch_risk_std");
    /// assert_eq!(refused.bound, MISMATCH_RISK_STD);
    /// assert_eq!(refused.to_string(), "mismatch_risk_std must be in [0, 10], got 11");
    /// ```
    pub fn checked(self) -> Result<Self, FaultRulesError> {
        let check = |field: &'static str, value: f64, bound: Range| {
            bound
                .check(value)
                .map(|_| ())
                .map_err(|_| FaultRulesError { field, bound, value })
        };
        // Nanoseconds up to the bound are exact in f64.
        check("map_deadline_ns", self.map_deadline_ns as f64, DEADLINE_NS)?;
        check(
            "estimate_deadline_ns",
            self.estimate_deadline_ns as f64,
            DEADLINE_NS,
        )?;
        check("republish_ns", self.republish_ns as f64, DEADLINE_NS)?;
        check(
            "future_tolerance_ns",
            self.future_tolerance_ns as f64,
            DEADLINE_NS,
        )?;
        check("goal_max_age_ns", self.goal_max_age_ns as f64, DEADLINE_NS)?;
        check(
            "mismatch_duration_s",
            self.mismatch_duration_s,
            MISMATCH_DURATION_S,
        )?;
        check("mismatch_residual", self.mismatch_residual, MISMATCH_RESIDUAL)?;
        check("mismatch_risk_std", self.mismatch_risk_std, MISMATCH_RISK_STD)?;
        Ok(self)
    }
}

/// The longest deadline, age or period of the rules, seconds (an hour: a
/// longer one is a unit slip, not a rule).
pub const MAX_DEADLINE_S: f64 = 3600.0;
/// The deadlines, ages and periods of [`FaultRules`], nanoseconds (0 makes
/// every input late at once).
pub const DEADLINE_NS: Range = Range::closed(0.0, MAX_DEADLINE_S * 1e9);
/// `mismatch_duration_s`: a positive time up to [`MAX_DEADLINE_S`].
pub const MISMATCH_DURATION_S: Range = Range::above(0.0, MAX_DEADLINE_S);
/// `mismatch_residual`: the estimator's residual is a slip, at most 1.
pub const MISMATCH_RESIDUAL: Range = Range::above(0.0, 1.0);
/// `mismatch_risk_std`: the profile's bound on `cost.risk-std`.
pub const MISMATCH_RISK_STD: Range = RISK_STD;

/// A field of [`FaultRules`] outside its bound.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("{field} must be in {bound}, got {value}")]
pub struct FaultRulesError {
    /// The field's name, as in [`FaultRules`].
    pub field: &'static str,
    /// The bound it must lie in.
    pub bound: Range,
    /// Its value (nanoseconds as a float for the deadlines).
    pub value: f64,
}

/// How the planner plans.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerOptions {
    /// The slip-and-cost model every edge cost comes from (the planner's belief).
    pub traversability: Traversability,
    /// Which cost the search minimises.
    pub cost_model: CostModel,
    /// Memory budget, hysteresis, expansion bound and threads, from the profile.
    pub config: PlannerConfig,
    /// Goal until a goal message arrives, map metres.
    pub goal_m: [f64; 2],
    /// Start until a rover state arrives, map metres.
    pub start_m: [f64; 2],
    /// When inputs count as stale, silent or mismatched, and what follows.
    pub rules: FaultRules,
}
