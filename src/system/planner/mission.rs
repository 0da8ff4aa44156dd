//! The planner core's mission inputs: the rover state moves the start, a
//! checked goal moves the goal (and becomes the goal in force, to be kept
//! across a restart), a refused goal is kept to be echoed, and a restarted
//! planner resumes the goal in force.

use super::PlannerCore;
use super::goal_in_force::GoalInForce;
use super::rejection::Rejection;
use slipnav_interfaces::{Goal, RoverState, WIRE_VERSION};

impl PlannerCore {
    /// The newest rover state; a replan is due when the rover changed cell.
    pub(super) fn on_state(&mut self, state: &RoverState) {
        if !(state.x_m.is_finite() && state.y_m.is_finite()) {
            return;
        }
        self.rover_m = [state.x_m, state.y_m];
        self.rover_heading = state.heading_rad.is_finite().then_some(state.heading_rad);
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
        // The goal in force again (iceoryx2 hands a new subscriber the
        // publisher's last goal at its next send or `update_connections`,
        // however old): nothing changes and nothing is refused.
        let repeat = origin != 0
            && origin == self.goal_origin
            && goal.stamp.seq == self.goal_seq
            && goal.stamp.version == WIRE_VERSION
            && [goal.x_m, goal.y_m] == self.goal_m;
        if repeat {
            return Ok(());
        }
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
        self.goal_changed = true;
        self.dirty = true;
        Ok(())
    }

    /// The goal in force of a planner that ran before this one (its
    /// checkpoint): planned to as if just accepted, and not kept again.
    pub(super) fn on_resume(&mut self, resumed: &GoalInForce) -> Result<(), Rejection> {
        if !(resumed.goal_m[0].is_finite() && resumed.goal_m[1].is_finite()) {
            self.count_rejection(Rejection::GoalInvalid);
            return Err(Rejection::GoalInvalid);
        }
        self.goal_m = resumed.goal_m;
        self.goal_origin = resumed.publisher;
        self.goal_seq = resumed.seq;
        self.goal_seqs = resumed.seqs;
        self.goal_changed = false;
        self.dirty = true;
        Ok(())
    }

    /// The goal in force: the one the plans name.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::system::planner::{FaultRules, PlannerCore, PlannerOptions};
    ///
    /// let profile = Profile::builtin()?;
    /// let mut core = PlannerCore::new(&PlannerOptions {
    ///     traversability: profile.traversability,
    ///     cost_model: CostModel::Proposed,
    ///     config: profile.planner,
    ///     goal_m: [3.5, 2.5],
    ///     start_m: [0.5, 0.5],
    ///     rules: FaultRules::DEFAULT,
    /// });
    /// // Before any peer's goal: the configured one, from no publisher.
    /// let goal = core.goal_in_force();
    /// assert_eq!((goal.goal_m, goal.publisher, goal.seq), ([3.5, 2.5], 0, 0));
    /// // Nothing was accepted, so nothing is to be kept.
    /// assert!(core.take_goal_change().is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn goal_in_force(&self) -> GoalInForce {
        GoalInForce {
            goal_m: self.goal_m,
            publisher: self.goal_origin,
            seq: self.goal_seq,
            seqs: self.goal_seqs,
        }
    }

    /// The goal in force, once after a goal was accepted: the role keeps it
    /// (its checkpoint) before it publishes the first plan that names it.
    pub fn take_goal_change(&mut self) -> Option<GoalInForce> {
        std::mem::take(&mut self.goal_changed).then(|| self.goal_in_force())
    }
}
