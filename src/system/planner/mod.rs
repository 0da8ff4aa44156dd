//! The planner role's core: [`PlannerCore`] is the role without iceoryx2 and without a clock: it
//! takes [`PlannerInput`]s (each message with the time it was taken in, and
//! a `Decide` step with the time) and produces plans. `nodes::planner::run` feeds it from
//! the services, and the flight recorder writes the same inputs, so that
//! `slipnav replay` feeds a recorded run through the core again.
//!
//! Inputs, checked before anything is applied (a refused input is counted
//! by `REJECT_*` reason and changes nothing):
//! - a full map builds the planner (first time; all memory is reserved
//!   then) or replaces every elevation; a patch is written into the map and
//!   only the edges it touches are recomputed. Checks: wire version, counts
//!   against the slice, the map's bounds and the planner's grid, the
//!   resolution, infinite elevations (and NaN in a patch: no-data may come
//!   only with a full map), the checksum, the sequence per publisher (an
//!   old one is refused; a gap is counted, applied, and a full map is
//!   requested), and the stamp (from the future, or older than the map
//!   deadline);
//! - the rover state moves the start to the rover's cell, and the transient
//!   window (MODEL.md section 3) with it;
//! - a fresh confident estimate selects the curve used inside the window;
//!   without one the window is off and every edge uses the mean. Checks:
//!   version, status, curve index, finite values, sequence, stamp;
//! - a goal moves the search's goal. Checks: wire version, stamp, sequence
//!   per publisher, finite, on the map, and on a cell that some move
//!   reaches. The accepted goal is the goal in force ([`GoalInForce`]):
//!   the role keeps it in its checkpoint, and a restarted planner resumes
//!   it ([`PlannerInput::Resume`]). The goal in force sent again (the
//!   same publisher, sequence number and position, as iceoryx2's history
//!   hands it to a new subscriber) changes nothing and is not refused.
//!
//! Degraded modes (each `Decide`):
//! - the map is stale when neither a map message nor the producer's
//!   heartbeat came within `map_deadline_ns`: the plan is republished
//!   flagged `PLAN_STALE`, and again every `republish_ns` until a map comes;
//! - the estimator is silent (no estimate, no heartbeat within
//!   `estimate_deadline_ns`) or its last estimates were refused: the window
//!   is off (the mean curves, the paper's mode) and plans are flagged
//!   `PLAN_DEGRADED`;
//! - model mismatch: the estimator's residual stays above
//!   `mismatch_residual` for `mismatch_duration_s` of sim time; plans are
//!   flagged `PLAN_DEGRADED` and the slip term becomes risk-averse
//!   (`risk-std` = `mismatch_risk_std`) until the residual has been below
//!   the threshold as long again;
//! - no path: `PLAN_NO_PATH` with no waypoints (the rover holds);
//! - the expansion bound reached: the last valid path stays, flagged
//!   `PLAN_BUDGET_EXHAUSTED`.

mod checkpoint;
mod checks;
mod decide;
mod estimate;
mod goal_in_force;
mod input;
mod map;
mod mission;
mod options;
mod output;
mod planner_core;
mod recorded;
mod rejection;
mod seq;

pub use checkpoint::PlannerCheckpoint;
pub use goal_in_force::{GOAL_IN_FORCE_WORDS, GoalInForce};
pub use input::{PlanOutput, PlannerInput, Unplannable};
pub use options::{
    DEADLINE_NS, FaultRules, FaultRulesError, MAX_DEADLINE_S, MISMATCH_DURATION_S, MISMATCH_RESIDUAL,
    MISMATCH_RISK_STD, PlannerOptions,
};
pub use planner_core::PlannerCore;
pub use recorded::{RecordedOptions, options_text, parse_options_text};
pub use rejection::Rejection;

#[cfg(test)]
mod tests;
