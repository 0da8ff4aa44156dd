//! How the planner plans: the cost model and mission of a run, the rules
//! of the degraded modes, and the options as a recording's start frame
//! holds them.

use crate::model::{CostModel, Traversability};
use crate::plan::budget::PlannerConfig;
use serde::{Deserialize, Serialize};

/// The rules of the degraded modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// Options as `key=value` lines for the recording's start frame.
pub fn options_text(options: &PlannerOptions) -> String {
    let r = &options.rules;
    format!(
        "cost={}\ngoal={},{}\nstart={},{}\nmap_deadline_ns={}\nestimate_deadline_ns={}\nrepublish_ns={}\nfuture_tolerance_ns={}\nrejected_estimates_for_degraded={}\nmismatch_residual={}\nmismatch_duration_s={}\nmismatch_risk_std={}\ngoal_max_age_ns={}\n",
        options.cost_model.name(),
        options.goal_m[0],
        options.goal_m[1],
        options.start_m[0],
        options.start_m[1],
        r.map_deadline_ns,
        r.estimate_deadline_ns,
        r.republish_ns,
        r.future_tolerance_ns,
        r.rejected_estimates_for_degraded,
        r.mismatch_residual,
        r.mismatch_duration_s,
        r.mismatch_risk_std,
        r.goal_max_age_ns,
    )
}

/// The planner options of a recording's start frame (see [`options_text`]).
pub fn parse_options_text(text: &str) -> Result<(CostModel, [f64; 2], [f64; 2], FaultRules), String> {
    let mut cost = None;
    let (mut goal, mut start) = (None, None);
    let mut rules = FaultRules::DEFAULT;
    let point = |v: &str| -> Option<[f64; 2]> {
        let (x, y) = v.split_once(',')?;
        Some([x.parse().ok()?, y.parse().ok()?])
    };
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let (key, value) = line
            .split_once('=')
            .ok_or_else(|| format!("options line '{line}' is not key=value"))?;
        let bad = || format!("options: bad value '{value}' for {key}");
        let int = || value.parse::<u64>().map_err(|_| bad());
        let real = || value.parse::<f64>().map_err(|_| bad());
        match key {
            "cost" => cost = Some(CostModel::from_name(value).ok_or_else(bad)?),
            "goal" => goal = Some(point(value).ok_or_else(bad)?),
            "start" => start = Some(point(value).ok_or_else(bad)?),
            "map_deadline_ns" => rules.map_deadline_ns = int()?,
            "estimate_deadline_ns" => rules.estimate_deadline_ns = int()?,
            "republish_ns" => rules.republish_ns = int()?,
            "future_tolerance_ns" => rules.future_tolerance_ns = int()?,
            "rejected_estimates_for_degraded" => {
                rules.rejected_estimates_for_degraded = u32::try_from(int()?).map_err(|_| bad())?;
            }
            "mismatch_residual" => rules.mismatch_residual = real()?,
            "mismatch_duration_s" => rules.mismatch_duration_s = real()?,
            "goal_max_age_ns" => rules.goal_max_age_ns = int()?,
            // The planner refuses a weight beyond the profile's bound, so an
            // options line carrying one is refused here rather than ignored.
            "mismatch_risk_std" => {
                rules.mismatch_risk_std = crate::model::bounds::RISK_STD
                    .check(real()?)
                    .map_err(|e| format!("options: mismatch_risk_std {e}"))?;
            }
            _ => return Err(format!("options: unknown key '{key}'")),
        }
    }
    match (cost, goal, start) {
        (Some(cost), Some(goal), Some(start)) => Ok((cost, goal, start, rules)),
        _ => Err("options: cost, goal and start are required".to_string()),
    }
}
