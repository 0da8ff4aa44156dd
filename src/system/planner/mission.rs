//! The planner core's mission inputs: the rover state moves the start, a
//! checked goal moves the goal, and a refused goal is kept to be echoed.

use super::PlannerCore;
use super::rejection::Rejection;
use slipnav_interfaces::{Goal, RoverState};

impl PlannerCore {
    /// The newest rover state; a replan is due when the rover changed cell.
    pub(super) fn on_state(&mut self, state: &RoverState) {
        if !(state.x_m.is_finite() && state.y_m.is_finite()) {
            return;
        }
        self.rover_m = [state.x_m, state.y_m];
        self.state_seq = state.stamp.seq;
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref())
            && dem.nearest_cell(state.x_m, state.y_m) != Some(planner.start().pair())
        {
            self.dirty = true;
        }
    }

    /// A goal request; a refused one is counted and echoed in every plan
    /// (`refused_goal_*`), and the planner keeps its goal.
    pub(super) fn on_goal(&mut self, origin: u128, goal: &Goal, received_ns: u64) -> Result<(), Rejection> {
        if let Err(reason) = self.check_goal(origin, goal, received_ns) {
            self.count_rejection(reason);
            self.refused_goal = Some((origin, goal.stamp.seq, [goal.x_m, goal.y_m], reason));
            // The refusal is news for the sender: the next decision republishes.
            self.republish_wanted = true;
            return Err(reason);
        }
        self.goal_seqs.set(origin, goal.stamp.seq);
        self.goal_m = [goal.x_m, goal.y_m];
        self.goal_seq = goal.stamp.seq;
        self.goal_origin = origin;
        self.dirty = true;
        Ok(())
    }
}
