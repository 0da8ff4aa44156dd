//! The planner core's plan as published: the header of the current plan
//! (path, cost, expected slip, sequence numbers, the refused goal) and its
//! waypoints.

use super::PlannerCore;
use super::input::PlanOutput;
use crate::model::CostModel;
use slipnav_interfaces::{
    NO_PATH_NONE, NO_SIM_TIME, PLAN_NO_PATH, PLAN_VALID, PLAN_WAITING, PlanHeader, REFUSED_GOAL_NONE, Stamp,
    Waypoint,
};

impl PlannerCore {
    /// The header of the current plan (stamp and cycle time left to the caller).
    pub(super) fn output(&mut self, status: u32, expansions: usize, cost: f64) -> PlanOutput {
        let trigger = self.trigger.take().unwrap_or_default();
        let mut header = PlanHeader {
            stamp: Stamp::new(0, 0, NO_SIM_TIME),
            status,
            waypoint_count: 0,
            goal_x_m: self.goal_m[0],
            goal_y_m: self.goal_m[1],
            cost,
            length_m: 0.0,
            slip_mean: f64::NAN,
            slip_max: f64::NAN,
            slip_std: f64::NAN,
            map_seq: self.map_seq,
            estimate_seq: self.estimate_seq,
            state_seq: self.state_seq,
            goal_seq: self.goal_seq,
            trigger_map_ns: trigger.map_ns,
            trigger_received_ns: trigger.received_ns,
            trigger_queued_ns: trigger.queued_ns,
            cycle_ns: 0,
            expansions: expansions as u64,
            replan_count: self.replans,
            selected_curve: self.curve.and_then(|k| i32::try_from(k).ok()).unwrap_or(-1),
            cost_model: match self.cost_model {
                CostModel::Proposed => 0,
                CostModel::Classical => 1,
            },
            no_path_reason: if status & PLAN_NO_PATH != 0 {
                self.no_path_reason
            } else {
                NO_PATH_NONE
            },
            refused_goal_reason: REFUSED_GOAL_NONE,
            goal_publisher_hi: (self.goal_origin >> 64) as u64,
            goal_publisher_lo: self.goal_origin as u64,
            refused_goal_publisher_hi: 0,
            refused_goal_publisher_lo: 0,
            refused_goal_seq: 0,
            refused_goal_x_m: 0.0,
            refused_goal_y_m: 0.0,
            map_digest: self.digest,
            map_rebuilds: self.map_rebuilds(),
            observed_cells: self.observed_count,
        };
        if let Some((origin, seq, [x, y], reason)) = self.refused_goal {
            header.refused_goal_reason = reason.code() as u32;
            header.refused_goal_publisher_hi = (origin >> 64) as u64;
            header.refused_goal_publisher_lo = origin as u64;
            header.refused_goal_seq = seq;
            header.refused_goal_x_m = x;
            header.refused_goal_y_m = y;
        }
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) {
            let path = planner.published_path();
            if status & PLAN_VALID != 0 {
                let cells = path.iter().map(|&i| planner.cell_of(i));
                let (slip, length_m) = self.path_slips.expected_slip(dem, &self.traversability, cells);
                header.waypoint_count = u32::try_from(path.len()).unwrap_or(u32::MAX);
                header.length_m = length_m;
                header.slip_mean = slip.mean;
                header.slip_max = slip.max;
                header.slip_std = slip.std;
            }
        } else {
            header.status |= PLAN_WAITING;
        }
        PlanOutput { header }
    }

    /// Waypoint `i` of the published path (0 = the rover's cell).
    pub fn waypoint(&self, i: usize) -> Waypoint {
        let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) else {
            return Waypoint::default();
        };
        let path = planner.published_path();
        let (row, col) = path.get(i).map_or((0, 0), |&c| planner.cell_of(c).pair());
        let [x, y] = dem.cell_centre_m(row, col);
        // Grid indices fit u32 (terrain::MAX_CELLS).
        Waypoint {
            x_m: x as f32,
            y_m: y as f32,
            row: row as u32,
            col: col as u32,
        }
    }
}
