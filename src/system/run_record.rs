//! What a run of the whole system did, as the launcher watched it or the
//! lockstep loop stepped it: the record `slipnav run` and `slipnav study`
//! summarise, and the driven track sampled every 2 cm.

use super::planner::GoalInForce;
use super::producer::MapRect;
use slipnav_interfaces::{PLAN_VALID, PlanHeader, RoverState, Waypoint};

/// Distance between two points of the recorded track, metres.
pub const TRACK_STEP_M: f64 = 0.02;

/// One point of the driven track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Where the rover was, map metres.
    pub position_m: [f64; 2],
    /// Distance driven by then, metres.
    pub odometer_m: f64,
    /// The true slip ratio there (sim ground truth).
    pub true_slip: f64,
    /// Curve the planner used inside the window then (-1 = the mean).
    pub curve: i32,
}

/// End-to-end latency of one patch-triggered plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Latency {
    /// Patch published to plan published.
    pub total_ns: u64,
    /// Of it, publication to the planner taking the patch in while idle
    /// (IPC and wake-up).
    pub ipc_ns: u64,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunRecord {
    /// The rover reported `ROVER_ARRIVED` at the goal in force (within
    /// one cell of it, [`RunRecord::judge_arrival`]).
    pub reached_goal: bool,
    /// The goal in force as the plans named it: the goal of the newest
    /// plan that named a goal (publisher and sequence number) no plan had
    /// named before. A planner that went back to an older goal changes it
    /// not ([`RunRecord::note_plan_goal`]).
    pub goal_in_force: Option<GoalInForce>,
    /// Where the rover last reported `ROVER_ARRIVED`, map metres.
    pub arrived_at: Option<[f64; 2]>,
    /// The rover stood arrived at another goal than the goal in force
    /// until the run ended on it: its distance from the goal in force, m.
    pub other_goal_m: Option<f64>,
    /// Per goal publisher named in a plan, the highest sequence number named.
    pub goals_named: Vec<(u128, u64)>,
    /// Plans that named an older goal than the goal in force (a planner
    /// that forgot the goal in force): 0 expected.
    pub goal_regressions: u64,
    /// The rover reported `ROVER_STUCK`.
    pub stuck: bool,
    /// The run hit `LaunchOptions::timeout` (the launcher's) first.
    pub timed_out: bool,
    /// SIGINT or SIGTERM stopped the launcher first.
    pub interrupted: bool,
    /// Distance driven (the last state's odometer), metres.
    pub distance_m: f64,
    /// Sim time of the last state, seconds.
    pub duration_s: f64,
    /// Wall time of the whole launch, start-up and stop included, seconds.
    pub wall_s: f64,
    /// Mean true slip over the drive (sim ground truth, last state).
    pub true_slip_mean: f64,
    /// Largest true slip over the drive.
    pub true_slip_max: f64,
    /// Mean |true slip rate| over the drive, 1/s.
    pub true_slip_rate_mean_abs_per_s: f64,
    /// Standard deviation of the true slip over driving time.
    pub true_slip_std: f64,
    /// Standard deviation of |true slip rate| over driving time, 1/s.
    pub true_slip_rate_std_per_s: f64,
    /// Heading turned in place over the mission, radians (sim ground truth).
    pub heading_change_rad: f64,
    /// Time spent turning in place, seconds (within `duration_s`).
    pub turning_s: f64,
    /// Plan messages seen.
    pub plans_seen: u64,
    /// The planner's replan count at the last plan seen.
    pub replans: u64,
    /// Sequence numbers of the plans seen, in order.
    pub plan_seqs: Vec<u64>,
    /// Map sequence numbers the plans say they used.
    pub map_seqs_used: Vec<u64>,
    /// Map messages seen on the map stream: (sequence number, `MAP_KIND_*`).
    pub maps_seen: Vec<(u64, u32)>,
    /// Curve switches the estimator reported (its own counter).
    pub curve_switches: u64,
    /// Changes of the curve the planner used, with where the rover was.
    pub curve_changes: Vec<TrackPoint>,
    /// Latency of every patch-triggered plan, in order.
    pub latency: Vec<Latency>,
    /// The driven track, one point per 2 cm of travel.
    pub track: Vec<TrackPoint>,
    /// The first valid plan, map metres.
    pub first_plan: Vec<[f64; 2]>,
    /// Roles the launcher gave up on: (role, last exit status).
    pub role_failures: Vec<(String, String)>,
    /// A role that refused its configuration (exit status
    /// `nodes::EXIT_CONFIGURATION`): (role, its error line). It was not
    /// restarted and the run ended.
    pub config_failure: Option<(String, String)>,
    /// The run ended because every plan for `LaunchOptions::no_path_timeout`
    /// said `PLAN_NO_PATH`: the planner's `NO_PATH_*` reason.
    pub no_path: Option<u32>,
    /// The planner refused the launcher's goal: the `REJECT_*` reason.
    pub goal_refused: Option<u32>,
    /// Plans seen flagged `PLAN_HOLD` (stale map, nothing observed ahead).
    pub hold_plans: u64,
    /// Plans seen flagged `PLAN_TRUNCATED` (stale map, cut at the observed edge).
    pub truncated_plans: u64,
    /// Rover states seen with `ROVER_HOLDING`.
    pub holding_states: u64,
    /// Every unexpected exit of a role: (role, exit status and its last error line), in order.
    pub role_exits: Vec<(String, String)>,
    /// Restarts of dead roles.
    pub role_restarts: u64,
    /// Plans seen flagged `PLAN_STALE`.
    pub stale_plans: u64,
    /// Plans seen flagged `PLAN_DEGRADED`.
    pub degraded_plans: u64,
    /// Inputs the roles refused (their heartbeat counters, over every process of each role).
    pub rejected_inputs: u64,
    /// The same by `REJECT_*` reason.
    pub rejected_by_reason: [u64; slipnav_interfaces::MAX_REJECT_REASONS],
    /// The last plan's digest of the planner's whole map (`map_digest`),
    /// once a planner has a map.
    pub map_digest: Option<u64>,
    /// The last plan's count of cells observed in patches.
    pub observed_cells: u64,
    /// Plans whose observed cells fell below an earlier plan of the same
    /// planner process: terrain lost (0 expected).
    pub observed_drops: u64,
    /// The most full rebuilds one planner process reported (1: it built
    /// once and never rebuilt).
    pub map_rebuilds_max: u64,
    /// Per role (the launcher's `ROLES` order), the longest time in which no process of
    /// it sent a heartbeat, seconds: restarts count, and a hung role shows.
    pub silence_max_s: [f64; 4],
    /// The rectangles `(row0, col0, rows, cols)` the map producer revealed,
    /// in order (its journal, read at the end of the run).
    pub revealed: Vec<MapRect>,
}

/// The planner's curve changes of a run, by kind (docs/run.md, "Curve changes"): the
/// planner uses the mean whenever the estimate is not confident, so a lost
/// and regained confidence is two changes although the estimator did not
/// switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CurveChangeKinds {
    /// From a selected curve to the mean.
    pub to_mean: usize,
    /// From the mean to a selected curve.
    pub from_mean: usize,
    /// From one selected curve to another.
    pub between_curves: usize,
}

impl RunRecord {
    /// Follows the goal in force through a plan's header: a goal named for
    /// the first time (a sequence number above every one named before by
    /// its publisher) is the goal in force now; a goal named before is not
    /// news, so a restarted planner that went back to an older goal (its
    /// own `--goal`, publisher 0) leaves the goal in force as it was.
    ///
    /// ```
    /// use slipnav::system::run_record::RunRecord;
    /// use slipnav_interfaces::PlanHeader;
    ///
    /// let plan = |x: f64, publisher: u64, seq: u64| PlanHeader {
    ///     goal_x_m: x, goal_y_m: 1.0, goal_publisher_lo: publisher, goal_seq: seq, ..PlanHeader::default()
    /// };
    /// let mut record = RunRecord::default();
    /// record.note_plan_goal(&plan(18.0, 0, 0)); // the planner's own goal
    /// record.note_plan_goal(&plan(5.0, 7, 1)); // a mission manager's goal, accepted
    /// record.note_plan_goal(&plan(18.0, 0, 0)); // a planner that forgot it
    /// let goal = record.goal_in_force.unwrap();
    /// assert_eq!((goal.goal_m, goal.publisher, goal.seq), ([5.0, 1.0], 7, 1));
    /// assert_eq!(record.goal_regressions, 1);
    /// ```
    pub fn note_plan_goal(&mut self, header: &PlanHeader) {
        let publisher = u128::from(header.goal_publisher_hi) << 64 | u128::from(header.goal_publisher_lo);
        let seq = header.goal_seq;
        let news = match self.goals_named.iter_mut().find(|(p, _)| *p == publisher) {
            Some((_, highest)) if seq <= *highest => false,
            Some((_, highest)) => {
                *highest = seq;
                true
            }
            None => {
                self.goals_named.push((publisher, seq));
                true
            }
        };
        if news {
            let goal_m = [header.goal_x_m, header.goal_y_m];
            self.goal_in_force = Some(GoalInForce::new(goal_m, publisher, seq));
        } else if self
            .goal_in_force
            .is_some_and(|g| (g.publisher, g.seq) != (publisher, seq))
        {
            self.goal_regressions += 1;
        }
    }

    /// The rover reported `ROVER_ARRIVED` at `position_m`: it reached the
    /// goal when it stands within `cell_m` (one cell of the map) of the goal
    /// in force (or no plan named a goal yet). Returns its distance from
    /// the goal in force when it arrived elsewhere.
    ///
    /// ```
    /// use slipnav::system::run_record::RunRecord;
    /// use slipnav_interfaces::PlanHeader;
    ///
    /// let mut record = RunRecord::default();
    /// record.note_plan_goal(&PlanHeader { goal_x_m: 5.0, goal_y_m: 1.0, goal_seq: 1, ..PlanHeader::default() });
    /// // At the goal cell's centre: reached.
    /// assert_eq!(record.judge_arrival([5.05, 1.05], 0.1), None);
    /// assert!(record.reached_goal);
    /// // Arrived 4 m away: not reached, and how far.
    /// let miss = record.judge_arrival([1.0, 1.0], 0.1).unwrap();
    /// assert!(!record.reached_goal && (miss - 4.0).abs() < 1e-12);
    /// ```
    pub fn judge_arrival(&mut self, position_m: [f64; 2], cell_m: f64) -> Option<f64> {
        self.arrived_at = Some(position_m);
        let miss = self.goal_miss_m().unwrap_or(0.0);
        self.reached_goal = miss <= cell_m;
        (!self.reached_goal).then_some(miss)
    }

    /// How far from the goal in force the rover arrived, metres (`None`
    /// before it arrived or while no plan named a goal).
    ///
    /// ```
    /// use slipnav::system::run_record::RunRecord;
    /// use slipnav_interfaces::PlanHeader;
    ///
    /// let mut record = RunRecord::default();
    /// assert_eq!(record.goal_miss_m(), None);
    /// record.note_plan_goal(&PlanHeader { goal_x_m: 4.0, goal_y_m: 0.0, goal_seq: 1, ..PlanHeader::default() });
    /// record.judge_arrival([1.0, 4.0], 0.1);
    /// assert_eq!(record.goal_miss_m(), Some(5.0));
    /// ```
    pub fn goal_miss_m(&self) -> Option<f64> {
        let ([x, y], goal) = (self.arrived_at?, self.goal_in_force?);
        Some((x - goal.goal_m[0]).hypot(y - goal.goal_m[1]))
    }

    /// The curve changes by kind; the planner starts on the mean.
    pub fn curve_change_kinds(&self) -> CurveChangeKinds {
        let mut kinds = CurveChangeKinds::default();
        let mut previous = -1;
        for change in &self.curve_changes {
            match (previous, change.curve) {
                (_, -1) => kinds.to_mean += 1,
                (-1, _) => kinds.from_mean += 1,
                _ => kinds.between_curves += 1,
            }
            previous = change.curve;
        }
        kinds
    }

    /// Keeps the first valid plan's path (the run's report draws it);
    /// later plans change nothing.
    pub fn note_first_plan(&mut self, header: &PlanHeader, waypoints: &[Waypoint]) {
        if self.first_plan.is_empty() && header.status & PLAN_VALID != 0 {
            let count = (header.waypoint_count as usize).min(waypoints.len());
            self.first_plan = waypoints[..count]
                .iter()
                .map(|w| [f64::from(w.x_m), f64::from(w.y_m)])
                .collect();
        }
    }

    /// Adds the rover's position to the track when it drove
    /// [`TRACK_STEP_M`] since the last point; `curve` is the planner's.
    ///
    /// ```
    /// use slipnav::system::run_record::{RunRecord, TRACK_STEP_M};
    /// use slipnav_interfaces::{PLAN_VALID, PlanHeader, RoverState, Waypoint};
    ///
    /// let mut record = RunRecord::default();
    /// let at = |odometer_m: f64| RoverState { x_m: odometer_m, odometer_m, ..RoverState::default() };
    /// record.note_track(&at(0.0), 2); // not moved yet: no point
    /// record.note_track(&at(2.0 * TRACK_STEP_M), 2); // the first point
    /// record.note_track(&at(2.5 * TRACK_STEP_M), 2); // too close to it
    /// record.note_track(&at(4.0 * TRACK_STEP_M), 3);
    /// let odometers: Vec<f64> = record.track.iter().map(|p| p.odometer_m).collect();
    /// assert_eq!(odometers, [2.0 * TRACK_STEP_M, 4.0 * TRACK_STEP_M]);
    /// assert_eq!(record.track[1].curve, 3);
    /// ```
    pub fn note_track(&mut self, state: &RoverState, curve: i32) {
        let moved = self
            .track
            .last()
            .is_none_or(|p| state.odometer_m - p.odometer_m >= TRACK_STEP_M);
        if moved && state.odometer_m > 0.0 {
            self.track.push(track_point(state, curve));
        }
    }
}

/// The track point of a rover state.
pub fn track_point(state: &RoverState, curve: i32) -> TrackPoint {
    TrackPoint {
        position_m: [state.x_m, state.y_m],
        odometer_m: state.odometer_m,
        true_slip: state.true_slip,
        curve,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_changes_split_into_confidence_drops_and_switches() {
        let point = |curve| TrackPoint {
            position_m: [0.0; 2],
            odometer_m: 0.0,
            true_slip: 0.0,
            curve,
        };
        let record = RunRecord {
            // mean -> 0 -> mean -> 0 -> 5 -> mean -> 7
            curve_changes: [0, -1, 0, 5, -1, 7].into_iter().map(point).collect(),
            ..RunRecord::default()
        };
        let kinds = record.curve_change_kinds();
        assert_eq!(
            kinds,
            CurveChangeKinds {
                to_mean: 2,
                from_mean: 3,
                between_curves: 1
            }
        );
    }
}
