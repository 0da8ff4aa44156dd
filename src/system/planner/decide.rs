//! The planner core's decision at each `Decide`: the deadlines and flags
//! of the degraded modes, the replan or the republish, and the cut at the
//! observed edge while the map is stale.

use super::PlannerCore;
use super::input::PlanOutput;
use crate::plan::{IncrementalPlanner, ReplanStatus, TransientWindow};
use crate::terrain::Dem;
use slipnav_interfaces::{
    NO_PATH_GOAL_OFF_MAP, NO_PATH_GOAL_UNTRAVERSABLE, NO_PATH_NONE, NO_PATH_START_OFF_MAP,
    NO_PATH_START_UNTRAVERSABLE, NO_PATH_UNREACHABLE, PLAN_BUDGET_EXHAUSTED, PLAN_DEGRADED, PLAN_HOLD,
    PLAN_NO_PATH, PLAN_STALE, PLAN_TRUNCATED, PLAN_VALID, PlanHeader,
};

impl PlannerCore {
    /// Applies the start, window and goal, checks the deadlines, and replans
    /// if anything changed, or republishes when a flag changed or is due.
    pub(super) fn decide(&mut self, now_ns: u64) -> Option<PlanOutput> {
        let started = *self.started_ns.get_or_insert(now_ns);
        let deadline_passed =
            |alive: u64, deadline: u64| now_ns.saturating_sub(alive.max(started)) > deadline;
        let stale = self.planner.is_some() && deadline_passed(self.map_alive_ns, self.rules.map_deadline_ns);
        let estimator_silent = deadline_passed(self.estimator_alive_ns, self.rules.estimate_deadline_ns);
        let distrusted = self.rejected_estimates_in_row >= self.rules.rejected_estimates_for_degraded;
        let fresh = now_ns.saturating_sub(self.estimate_at_ns) <= self.rules.estimate_deadline_ns;
        let curve = self.estimate_curve.filter(|_| fresh && !distrusted);
        if curve != self.curve {
            self.curve = curve;
            if self.traversability.cost_reads_curve(self.cost_model) {
                self.dirty = true;
            } else {
                // A curve the cost does not read (the sand's prediction, the
                // classical cost) cannot change the plan: no replan, only the
                // window remembered and the last plan republished with the
                // new `selected_curve`.
                self.remember_window();
                self.republish_wanted = true;
            }
        }
        let mut flags = 0;
        if stale {
            flags |= PLAN_STALE;
        }
        if estimator_silent || distrusted || self.mismatch {
            flags |= PLAN_DEGRADED;
        }
        self.planner.as_ref()?;
        let output = if self.dirty {
            self.replan()
        } else if flags != self.last_flags
            || std::mem::take(&mut self.republish_wanted)
            || (flags != 0 && now_ns.saturating_sub(self.last_publish_ns) >= self.rules.republish_ns)
        {
            // Nothing to replan: the last plan again, from where the rover is.
            Some(self.output(self.last_status, 0, self.last_cost))
        } else {
            None
        };
        self.last_flags = flags;
        self.republish_wanted = false;
        output.map(|mut plan| {
            plan.header.status |= flags;
            if stale {
                self.hold_at_observed_edge(&mut plan.header);
            }
            self.last_publish_ns = now_ns;
            plan
        })
    }

    /// No blind driving: while the map is stale, the path is cut at its
    /// first cell not observed in a patch (the rover's own cell counts as
    /// seen). A path observed to its end stays whole; one cut after the
    /// rover's cell is `PLAN_TRUNCATED` (follow, then hold); one with no
    /// observed cell ahead is `PLAN_HOLD` with no waypoints.
    pub(super) fn hold_at_observed_edge(&self, header: &mut PlanHeader) {
        let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) else {
            return;
        };
        if header.status & PLAN_VALID == 0 {
            return;
        }
        let path =
            &planner.published_path()[..(header.waypoint_count as usize).min(planner.published_path().len())];
        let seen = 1 + path
            .iter()
            .skip(1)
            .take_while(|&&i| self.observed.get(i as usize).copied().unwrap_or(false))
            .count();
        if seen >= path.len() {
            return;
        }
        let _ = dem;
        if seen <= 1 {
            header.status = (header.status & !PLAN_VALID) | PLAN_HOLD;
            header.waypoint_count = 0;
        } else {
            header.status |= PLAN_TRUNCATED;
            header.waypoint_count = seen as u32;
        }
    }

    /// The window of the selected curve around the planner's start, set
    /// on the planner without a replan (for a cost that does not read it).
    fn remember_window(&mut self) {
        let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_mut()) else {
            return;
        };
        let start = planner.start().pair();
        set_window_at(
            planner,
            dem,
            self.curve,
            start,
            self.traversability.cost().transient_radius_m,
        );
    }

    /// Applies the start, window and goal and replans.
    pub(super) fn replan(&mut self) -> Option<PlanOutput> {
        let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) else {
            return None;
        };
        self.dirty = false;
        let rover_cell = dem.nearest_cell(self.rover_m[0], self.rover_m[1]);
        let goal_cell = dem.nearest_cell(self.goal_m[0], self.goal_m[1]);
        let (Some(start), Some(goal)) = (rover_cell, goal_cell) else {
            self.last_status = PLAN_NO_PATH;
            self.no_path_reason = if rover_cell.is_none() {
                NO_PATH_START_OFF_MAP
            } else {
                NO_PATH_GOAL_OFF_MAP
            };
            return Some(self.output(PLAN_NO_PATH, 0, f64::INFINITY));
        };
        // Both inside the map (nearest_cell): neither call can refuse.
        let _ = planner.set_start(start);
        planner.set_heading(self.rover_heading);
        if planner.goal().pair() != goal {
            let _ = planner.set_goal(goal);
        }
        set_window_at(
            planner,
            dem,
            self.curve,
            start,
            self.traversability.cost().transient_radius_m,
        );
        self.replans += 1;
        let (status, expansions, cost) = match planner.replan() {
            Ok(report) => {
                let status = match report.status {
                    ReplanStatus::Replaced | ReplanStatus::Kept => PLAN_VALID,
                    ReplanStatus::NoPath => PLAN_NO_PATH,
                    ReplanStatus::Exhausted { .. } => {
                        // Not settled: go on next time.
                        self.dirty = true;
                        let valid = if planner.published_path().is_empty() {
                            0
                        } else {
                            PLAN_VALID
                        };
                        PLAN_BUDGET_EXHAUSTED | valid
                    }
                };
                (status, report.expansions, report.published_cost)
            }
            Err(_) => {
                let valid = if planner.published_path().is_empty() {
                    0
                } else {
                    PLAN_VALID
                };
                (PLAN_BUDGET_EXHAUSTED | valid, 0, f64::INFINITY)
            }
        };
        self.last_status = status;
        self.last_cost = cost;
        self.no_path_reason = NO_PATH_NONE;
        if status & PLAN_NO_PATH != 0
            && let Some(dem) = self.dem.as_ref()
        {
            self.no_path_reason = if !self.has_exit(dem, start) {
                NO_PATH_START_UNTRAVERSABLE
            } else if !self.has_entry(dem, goal) {
                NO_PATH_GOAL_UNTRAVERSABLE
            } else {
                NO_PATH_UNREACHABLE
            };
        }
        Some(self.output(status, expansions, cost))
    }
}

/// Sets the transient window of `curve` centred on the cell `start`, if
/// it is not the planner's window already. Both inside the map: the
/// planner cannot refuse it.
fn set_window_at(
    planner: &mut IncrementalPlanner,
    dem: &Dem,
    curve: Option<usize>,
    start: (usize, usize),
    radius_m: f64,
) {
    let window = curve.map(|curve| TransientWindow {
        centre_m: dem.cell_centre_m(start.0, start.1),
        radius_m,
        curve,
    });
    if planner.window() != window.as_ref() {
        let _ = planner.set_window(dem, window);
    }
}
