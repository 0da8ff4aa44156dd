//! The planner options as a recording's start frame holds them: TOML of
//! [`RecordedOptions`] (cost model, mission, rules), so that `slipnav
//! replay` builds the same core again.

use super::options::{FaultRules, PlannerOptions};
use crate::model::CostModel;
use serde::{Deserialize, Serialize};

/// The options a replay needs beyond the recorded profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedOptions {
    /// The cost model's name ([`CostModel::name`]).
    pub cost: String,
    /// The goal until a goal message arrives, map metres.
    pub goal: [f64; 2],
    /// The start until a rover state arrives, map metres.
    pub start: [f64; 2],
    /// The degraded-mode rules.
    pub rules: FaultRules,
}

impl RecordedOptions {
    /// What a recording keeps of `options`.
    pub fn of(options: &PlannerOptions) -> Self {
        Self {
            cost: options.cost_model.name().to_string(),
            goal: options.goal_m,
            start: options.start_m,
            rules: options.rules,
        }
    }
}

/// The options as TOML for the recording's start frame (see [`RecordedOptions`]).
pub fn options_text(options: &PlannerOptions) -> String {
    // Within the rules' bounds every number fits TOML; a value that does
    // not leaves a line that the replay refuses with the reason.
    toml::to_string(&RecordedOptions::of(options)).unwrap_or_else(|e| format!("unwritable = \"{e}\"\n"))
}

/// The planner options of a recording's start frame (see [`options_text`]):
/// the cost model, goal, start and the rules, which must pass
/// [`FaultRules::checked`].
pub fn parse_options_text(text: &str) -> Result<(CostModel, [f64; 2], [f64; 2], FaultRules), String> {
    let recorded: RecordedOptions = toml::from_str(text).map_err(|e| format!("options: {}", e.message()))?;
    let cost = CostModel::from_name(&recorded.cost)
        .ok_or_else(|| format!("options: bad value '{}' for cost", recorded.cost))?;
    // The planner refuses a weight beyond the profile's bound, so recorded
    // rules carrying one are refused here rather than ignored.
    let rules = recorded.rules.checked().map_err(|e| format!("options: {e}"))?;
    Ok((cost, recorded.goal, recorded.start, rules))
}
