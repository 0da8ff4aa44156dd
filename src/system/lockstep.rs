//! The closed loop in one process, in lockstep on sim time: the roles' own
//! cores ([`MapProducerCore`], [`PlannerCore`], [`SlipEstimator`],
//! [`SimRover`]) stepped one sim step after another, exchanging the same
//! messages as over iceoryx2 but with no IPC, no threads between them and
//! no wall clock. A run is then a function of the terrain, the seeds, the
//! profiles and the options alone, and runs as fast as the CPU allows.
//!
//! One cycle per sim step `dt` (the rover's 10 Hz), in the order the
//! planner role takes its inputs in: the sim steps; the producer sees the
//! new state (and may reveal a patch); the planner takes the producer's
//! and the estimator's heartbeats, the map message, the state, the
//! estimate of the new telemetry, and decides; a plan goes straight to the
//! sim. The planner's clock is the step count times `dt`, so its deadlines
//! count sim time. What differs from `slipnav run`: there a plan reaches
//! the rover one or two steps after the state it answers (the planner's
//! wall time at the speed-up), here in the same step.

use super::follower::{PlanFollower, state_message, wheels_message};
use super::planner::{PlannerCore, PlannerInput, PlannerOptions};
use super::producer::{MapProducerCore, RevealRule};
use super::run_record::{RunRecord, track_point};
use super::telemetry::{message_of, sample_of};
use crate::estimate::{EstimatorConfig, SlipEstimator};
use crate::model::{CurveSet, RoverParams};
use crate::sim::{DriveStats, SimConfig, SimRover};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, NO_SIM_TIME, PLAN_NO_PATH, ROLE_ESTIMATOR, ROLE_MAP_PRODUCER,
    ROVER_ARRIVED, ROVER_STUCK, Stamp, Waypoint,
};
use std::borrow::Cow;
use thiserror::Error;

/// The planner's clock starts here (ns), so that no stamp is zero.
const CLOCK_ORIGIN_NS: u64 = 1_000_000_000;

/// One closed-loop run in lockstep.
#[derive(Debug, Clone)]
pub struct LockstepOptions {
    /// The planner: its belief (profile), cost model, mission and rules.
    pub planner: PlannerOptions,
    /// What the map producer reveals of the true terrain, and when.
    pub reveal: RevealRule,
    /// The estimator's settings (it selects among the planner's curves).
    pub estimator: EstimatorConfig,
    /// The true terrain.
    pub terrain: Dem,
    /// The true rover (its geometry and drive).
    pub true_rover: RoverParams,
    /// The true sand (the sim's curves; the planner's belief may differ).
    pub true_curves: CurveSet,
    /// The simulated rover's step and noise.
    pub sim: SimConfig,
    /// Initial heading of the rover, radians.
    pub heading_rad: f64,
    /// Give up after this much sim time, seconds.
    pub max_sim_time_s: f64,
    /// Every plan `NO_PATH` for this much sim time ends the run, seconds.
    pub no_path_limit_s: f64,
    /// A run that has driven this many times the straight distance from
    /// start to goal is wandering (a planner livelock) and ends.
    pub max_distance_factor: f64,
}

/// A lockstep run could not start.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LockstepError {
    /// A role's core refused its options (the message says which and why).
    #[error("{0}")]
    Setup(String),
}

/// What a lockstep run did: the launcher's record (latency and process
/// faults stay empty) and the time statistics of MODEL.md section 8.
#[derive(Debug, Clone, PartialEq)]
pub struct LockstepRun {
    /// The same record `slipnav run` keeps.
    pub record: RunRecord,
    /// Slip and slip-rate statistics over driving time.
    pub stats: DriveStats,
    /// Sim steps run.
    pub steps: u64,
    /// The run ended wandering: it drove `max_distance_factor` times the
    /// straight distance without reaching the goal.
    pub wandered: bool,
}

/// How a lockstep mission ended, as the study's files and tables name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// At the goal.
    Reached,
    /// Its pose on the true terrain became invalid.
    Stuck,
    /// Held: every plan said there is no path.
    NoPath,
    /// Arrived at another goal than the goal in force.
    OtherGoal,
    /// Drove `max_distance_factor` times the straight distance.
    Wandered,
    /// The sim time limit passed first.
    TimeLimit,
}

impl Outcome {
    /// The outcome's name in the study's CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Stuck => "stuck",
            Outcome::NoPath => "no_path",
            Outcome::OtherGoal => "other_goal",
            Outcome::Wandered => "wandered",
            Outcome::TimeLimit => "time_limit",
        }
    }
}

impl LockstepRun {
    /// How the mission ended (the first that holds, in the order of [`Outcome`]).
    ///
    /// ```
    /// use slipnav::sim::DriveStats;
    /// use slipnav::system::lockstep::{LockstepRun, Outcome};
    /// use slipnav::system::run_record::RunRecord;
    ///
    /// let run = |record: RunRecord, wandered: bool| LockstepRun { record, stats: DriveStats::default(), steps: 10, wandered };
    /// let reached = RunRecord { reached_goal: true, ..RunRecord::default() };
    /// assert_eq!(run(reached, false).outcome(), Outcome::Reached);
    /// assert_eq!(run(RunRecord::default(), true).outcome().name(), "wandered");
    /// // Nothing else held when it ended: the sim time limit passed.
    /// assert_eq!(run(RunRecord::default(), false).outcome(), Outcome::TimeLimit);
    /// ```
    pub fn outcome(&self) -> Outcome {
        let r = &self.record;
        if r.reached_goal {
            Outcome::Reached
        } else if r.stuck {
            Outcome::Stuck
        } else if r.no_path.is_some() {
            Outcome::NoPath
        } else if r.other_goal_m.is_some() {
            Outcome::OtherGoal
        } else if self.wandered {
            Outcome::Wandered
        } else {
            Outcome::TimeLimit
        }
    }
}

/// Per-stream stamps on the lockstep clock.
#[derive(Debug, Default)]
struct Stamps(u64);

impl Stamps {
    fn next(&mut self, now_ns: u64, sim_time_s: f64) -> Stamp {
        self.0 += 1;
        Stamp::new(self.0, now_ns, sim_time_s)
    }
}

/// Runs one mission in lockstep until the rover arrives, is stuck, or
/// `max_sim_time_s` passes.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::estimate::EstimatorConfig;
/// use slipnav::model::CostModel;
/// use slipnav::sim::SimConfig;
/// use slipnav::system::lockstep::{LockstepOptions, run_lockstep};
/// use slipnav::system::planner::{FaultRules, PlannerOptions};
/// use slipnav::system::producer::RevealRule;
/// use slipnav::terrain::Dem;
///
/// let profile = Profile::builtin().unwrap();
/// let t = &profile.traversability;
/// let run = run_lockstep(&LockstepOptions {
///     planner: PlannerOptions {
///         traversability: t.clone(),
///         cost_model: CostModel::Proposed,
///         config: profile.planner,
///         goal_m: [2.3, 3.0],
///         start_m: [1.5, 3.0],
///         rules: FaultRules::DEFAULT,
///     },
///     reveal: RevealRule::DEFAULT,
///     estimator: EstimatorConfig::DEFAULT,
///     terrain: Dem::flat(60, 70, 0.1, 0.0).unwrap(),
///     true_rover: *t.rover(),
///     true_curves: t.curves().clone(),
///     sim: SimConfig::DEFAULT,
///     heading_rad: 0.0,
///     max_sim_time_s: 300.0,
///     no_path_limit_s: 10.0,
///     max_distance_factor: 5.0,
/// })
/// .unwrap();
/// assert!(run.record.reached_goal);
/// assert!(!run.wandered && run.record.distance_m > 0.7);
/// ```
pub fn run_lockstep(options: &LockstepOptions) -> Result<LockstepRun, LockstepError> {
    let planner_options = &options.planner;
    let traversability = &planner_options.traversability;
    let mut producer =
        MapProducerCore::new(options.reveal, options.terrain.clone()).map_err(LockstepError::Setup)?;
    let mut estimator = SlipEstimator::new(
        *traversability.rover(),
        traversability.curves().clone(),
        options.estimator,
    )
    .map_err(|e| LockstepError::Setup(format!("estimator: {e}")))?;
    let mut sim = SimRover::new(
        options.terrain.clone(),
        options.true_rover,
        options.true_curves.clone(),
        options.sim,
        planner_options.start_m,
        options.heading_rad,
    )
    .map_err(|e| LockstepError::Setup(format!("sim-rover: {e}")))?;
    let mut planner = PlannerCore::new(planner_options);
    let (mut map_stamps, mut state_stamps, mut wheel_stamps, mut estimate_stamps, mut plan_stamps) = (
        Stamps::default(),
        Stamps::default(),
        Stamps::default(),
        Stamps::default(),
        Stamps::default(),
    );
    let dt_ns = (options.sim.dt_s * 1e9).round() as u64;
    let max_steps = (options.max_sim_time_s / options.sim.dt_s).ceil().max(0.0) as u64;
    let mut record = RunRecord::default();
    let mut elevations: Vec<f32> = Vec::with_capacity(producer.known().cell_count());
    let mut waypoints: Vec<Waypoint> = Vec::with_capacity(producer.known().cell_count());
    let mut follower = PlanFollower::default();
    // Since when (loop clock) every plan said NO_PATH, and why.
    let mut no_path: Option<(f64, u32)> = None;
    let mut planner_curve = -1i32;
    let mut plan_seq = 0u64;
    let mut send_full = true;
    let mut stats = DriveStats::default();
    let mut steps = 0u64;
    let [sx, sy] = planner_options.start_m;
    let [gx, gy] = planner_options.goal_m;
    let mut wandered = false;
    let cell_m = options.terrain.resolution_m();
    let wander_limit_m = options.max_distance_factor * (gx - sx).hypot(gy - sy).max(1.0);
    // Distinct publisher ids of the producer and the estimator.
    let (producer_id, estimator_id) = (1u128, 2u128);
    while steps <= max_steps {
        let now_ns = CLOCK_ORIGIN_NS + steps * dt_ns;
        let clock_s = steps as f64 * options.sim.dt_s;
        let (truth, reading) = sim.step();
        stats = truth.stats;
        let state = state_message(&truth, state_stamps.next(now_ns, truth.time_s), plan_seq);
        for role in [ROLE_MAP_PRODUCER, ROLE_ESTIMATOR] {
            let _ = planner.step(&PlannerInput::PeerAlive {
                role,
                received_ns: now_ns,
            });
        }
        let revealed = producer.on_rover([state.x_m, state.y_m], state.heading_rad);
        let map = if std::mem::take(&mut send_full) {
            Some((MAP_KIND_FULL, producer.full_rect(), NO_SIM_TIME))
        } else {
            revealed.map(|rect| (MAP_KIND_PATCH, rect, truth.time_s))
        };
        if let Some((kind, rect, sim_time_s)) = map {
            let mut header = producer.header(kind, rect);
            header.stamp = map_stamps.next(now_ns, sim_time_s);
            elevations.clear();
            elevations.extend((0..rect.2 * rect.3).map(|i| producer.elevation_in(rect, i)));
            let _ = planner.step(&PlannerInput::Map {
                origin: producer_id,
                header,
                data: Cow::Borrowed(&elevations),
                received_ns: now_ns,
                queued_ns: 0,
            });
        }
        if let Some(reason) = planner.take_unplannable() {
            return Err(LockstepError::Setup(format!(
                "planner: cannot plan on the map: {}",
                reason.0
            )));
        }
        send_full = planner.take_resync_request();
        let _ = planner.step(&PlannerInput::State {
            state,
            received_ns: now_ns,
        });
        if truth.forward_velocity_m_s > 0.0 {
            let wheels = wheels_message(&reading, wheel_stamps.next(now_ns, reading.time_s));
            if let Some(sample) = sample_of(&wheels)
                && let Ok(estimate) = estimator.update(&sample)
            {
                let message = message_of(
                    &estimate,
                    estimator.curves(),
                    wheels.stamp.seq,
                    estimate_stamps.next(now_ns, reading.time_s),
                );
                record.curve_switches = record.curve_switches.max(message.curve_switches);
                let _ = planner.step(&PlannerInput::Estimate {
                    origin: estimator_id,
                    estimate: message,
                    received_ns: now_ns,
                });
            }
        }
        if let Ok(Some(output)) = planner.step(&PlannerInput::Decide { now_ns }) {
            let header = output.header;
            plan_seq = plan_stamps.next(now_ns, truth.time_s).seq;
            record.plans_seen += 1;
            record.replans = header.replan_count;
            record.note_plan_goal(&header);
            waypoints.clear();
            waypoints.extend((0..header.waypoint_count as usize).map(|i| planner.waypoint(i)));
            record.note_first_plan(&header, &waypoints);
            follower.take(&mut sim, &header, &waypoints);
            // On the loop's clock: a rover that never got a path has no sim time.
            no_path = if header.status & PLAN_NO_PATH != 0 {
                Some((no_path.map_or(clock_s, |(since, _)| since), header.no_path_reason))
            } else {
                None
            };
            if header.selected_curve != planner_curve {
                planner_curve = header.selected_curve;
                record.curve_changes.push(track_point(&state, planner_curve));
            }
        }
        if let Some((since, reason)) = no_path
            && clock_s - since >= options.no_path_limit_s
        {
            record.no_path = Some(reason);
        }
        let mut state = state;
        follower.after_step(&mut sim, &mut state);
        record.note_track(&state, planner_curve);
        record.distance_m = state.odometer_m;
        wandered = state.odometer_m > wander_limit_m;
        record.duration_s = truth.time_s;
        record.true_slip_mean = stats.slip_mean();
        record.true_slip_max = stats.slip_max();
        record.true_slip_rate_mean_abs_per_s = stats.rate_mean_abs_per_s();
        record.true_slip_std = stats.slip_std();
        record.true_slip_rate_std_per_s = stats.rate_std_abs_per_s();
        record.heading_change_rad = stats.heading_change_rad();
        record.turning_s = stats.turning_s();
        steps += 1;
        match state.status {
            ROVER_ARRIVED => {
                // The loop's only goal is its own, so this is reached
                // unless the planner planned elsewhere.
                record.other_goal_m = record.judge_arrival([state.x_m, state.y_m], cell_m);
                break;
            }
            ROVER_STUCK => {
                record.stuck = true;
                break;
            }
            _ if record.no_path.is_some() || wandered => break,
            _ => {}
        }
    }
    record.timed_out = !(record.reached_goal
        || record.other_goal_m.is_some()
        || record.stuck
        || record.no_path.is_some()
        || wandered);
    record.rejected_by_reason = *planner.rejected();
    record.rejected_inputs = record.rejected_by_reason.iter().sum();
    Ok(LockstepRun {
        record,
        stats,
        steps,
        wandered,
    })
}
