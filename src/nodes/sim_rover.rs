//! Role `sim-rover`: the simulated vehicle (`crate::sim`). It follows the
//! newest plan (`planner/plan`) and publishes rover state (`rover/state`)
//! and wheel telemetry (`rover/wheels`) every sim step (10 Hz sim time).
//!
//! Sim time runs `speed_up` times faster than wall time: at the paper's
//! 10 deg/s the rover drives under 2 cm/s, so the 20 m demo mission would
//! take 40 minutes in real time. Steps are paced against the wall clock
//! (a late wake-up runs the missed steps, at most [`MAX_CATCH_UP_STEPS`] at
//! once), so sim time stays proportional to wall time under load. The sim
//! clock starts with the first plan.

use super::health::HealthReporter;
use super::ipc::{Endpoint, PLAN_QOS, STATE_QOS, Sender, SliceReceiver, WHEELS_QOS, monotonic_ns};
use super::recorder::{Frame, record_or_stop};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::model::{CurveSet, RoverParams};
use crate::sim::{RoverStatus, SimConfig, SimRover, TrueState, WheelReading};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAX_REJECT_REASONS, MAX_WHEELS, PLAN_HOLD, PLAN_NO_PATH, PLAN_TRUNCATED, PLAN_VALID, PlanHeader,
    REJECT_MAP_NON_FINITE, REJECT_SEQ_REGRESSION, REJECT_WIRE_VERSION, ROLE_SIM_ROVER, ROVER_ARRIVED,
    ROVER_DRIVING, ROVER_HOLDING, ROVER_STUCK, ROVER_WAITING, RoverState, Stamp, WIRE_VERSION, Waypoint,
    WheelTelemetry, service,
};
use std::borrow::Cow;
use std::time::Duration;

/// Steps run at most per wake-up when the role fell behind the wall clock.
pub const MAX_CATCH_UP_STEPS: u64 = 200;

/// How the simulated rover runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRoverOptions {
    /// Where the role's services live.
    pub endpoint: Endpoint,
    /// The simulated vehicle's geometry and drive.
    pub rover: RoverParams,
    /// The true curve set (the sand as it is, which may differ from the planner's belief).
    pub true_curves: CurveSet,
    /// Time step, control and stop rules of the simulation.
    pub config: SimConfig,
    /// Where the rover starts, map metres.
    pub start_m: [f64; 2],
    /// Initial heading, radians (towards the goal by default).
    pub heading_rad: f64,
    /// Sim seconds per wall second.
    pub speed_up: f64,
}

/// The state message of a step.
pub fn state_message(truth: &TrueState, stamp: Stamp, plan_seq: u64) -> RoverState {
    RoverState {
        stamp,
        x_m: truth.position_m[0],
        y_m: truth.position_m[1],
        heading_rad: truth.heading_rad,
        forward_velocity_m_s: truth.forward_velocity_m_s,
        pitch_rad: truth.pitch_rad,
        roll_rad: truth.roll_rad,
        odometer_m: truth.odometer_m,
        true_slip: truth.slip,
        true_slip_rate_per_s: truth.slip_rate_per_s,
        true_slip_mean: truth.slip_mean,
        true_slip_max: truth.slip_max,
        true_slip_rate_mean_abs_per_s: truth.slip_rate_mean_abs_per_s,
        true_slip_std: truth.stats.slip_std(),
        true_slip_rate_std_per_s: truth.stats.rate_std_abs_per_s(),
        plan_seq,
        status: status_code(truth.status),
        reserved: 0,
    }
}

/// The `ROVER_*` code of a status.
pub fn status_code(status: RoverStatus) -> u32 {
    match status {
        RoverStatus::Waiting => ROVER_WAITING,
        RoverStatus::Driving => ROVER_DRIVING,
        RoverStatus::Holding => ROVER_HOLDING,
        RoverStatus::Arrived => ROVER_ARRIVED,
        RoverStatus::Stuck => ROVER_STUCK,
    }
}

/// The telemetry message of a step.
pub fn wheels_message(reading: &WheelReading, stamp: Stamp) -> WheelTelemetry {
    let count = reading.wheel_count.min(MAX_WHEELS);
    let mut wheels = [0.0; MAX_WHEELS];
    wheels[..count].copy_from_slice(&reading.wheel_angular_velocity_rad_s[..count]);
    WheelTelemetry {
        stamp,
        body_forward_velocity_m_s: reading.body_forward_velocity_m_s,
        pitch_rad: reading.pitch_rad,
        wheel_count: count as u32,
        reserved: 0,
        wheel_angular_velocity_rad_s: wheels,
    }
}

/// How the simulated rover takes plans: the role and the lockstep loop
/// (`super::lockstep`) share it, so that both obey a plan alike.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlanFollower {
    /// The path being followed was cut at the edge of the observed terrain.
    partial: bool,
}

impl PlanFollower {
    /// Takes a plan whose (finite, checked) waypoints are `waypoints`: a
    /// valid one is followed, `NO_PATH` and `HOLD` stop the rover, any
    /// other status (stale, waiting) changes nothing.
    pub fn take(&mut self, sim: &mut SimRover, header: &PlanHeader, waypoints: &[Waypoint]) {
        if header.status & PLAN_VALID != 0 && !waypoints.is_empty() {
            sim.set_path(waypoints.iter().map(|w| [f64::from(w.x_m), f64::from(w.y_m)]));
            // A path cut at the edge of the observed terrain ends short of
            // the goal: its end is a place to hold.
            self.partial = header.status & PLAN_TRUNCATED != 0;
        } else if header.status & (PLAN_NO_PATH | PLAN_HOLD) != 0 {
            sim.set_path(std::iter::empty());
            self.partial = false;
        }
    }

    /// After a sim step: at the end of a truncated path the rover has not
    /// arrived but holds there (the state message says so).
    pub fn after_step(&mut self, sim: &mut SimRover, message: &mut RoverState) {
        if self.partial && message.status == ROVER_ARRIVED {
            sim.set_path(std::iter::empty());
            message.status = ROVER_HOLDING;
        }
    }
}

/// Runs the simulated rover on the true `terrain` until SIGINT or SIGTERM.
pub fn run(options: &SimRoverOptions, terrain: Dem, run: &RoleRun<'_>) -> Result<(), RoleError> {
    let until = &run.until;
    if !(options.speed_up.is_finite() && options.speed_up > 0.0) {
        return Err(RoleError::Setup(format!(
            "speed-up must be positive, got {}",
            options.speed_up
        )));
    }
    let mut sim = SimRover::new(
        terrain,
        options.rover,
        options.true_curves.clone(),
        options.config,
        options.start_m,
        options.heading_rad,
    )
    .map_err(|e| RoleError::Setup(e.to_string()))?;
    let endpoint = &options.endpoint;
    let node = endpoint.node("slipnav-sim-rover")?;
    let plans: SliceReceiver<Waypoint, PlanHeader> =
        SliceReceiver::open(&node, endpoint, service::PLANNER_PLAN, PLAN_QOS)?;
    let states: Sender<RoverState> = Sender::open(&node, endpoint, service::ROVER_STATE, STATE_QOS)?;
    let wheels: Sender<WheelTelemetry> = Sender::open(&node, endpoint, service::ROVER_WHEELS, WHEELS_QOS)?;
    let mut health = HealthReporter::open(&node, endpoint, ROLE_SIM_ROVER, 5_000_000)?;
    let mut recorder = run.begin("sim-rover", "", 1 << 20)?;
    let mut rejected = [0u64; MAX_REJECT_REASONS];
    let step_ns = options.config.dt_s / options.speed_up * 1e9;
    let tick = Duration::from_nanos(step_ns.clamp(100_000.0, 100_000_000.0) as u64);
    let waitset = waitset()?;
    let _tick_guard = attach_tick(&waitset, tick)?;
    let _plan_guard = attach(&waitset, plans.listener())?;
    let started_ns = monotonic_ns();
    let mut clock_started_ns: Option<u64> = None;
    let mut steps_done: u64 = 0;
    let mut plan_seq = 0u64;
    let mut plan_origin = 0u128;
    let mut last_idle_state_ns = 0u64;
    let mut follower = PlanFollower::default();
    loop {
        if !wait_once(&waitset, tick)? || until.expired(started_ns) {
            break;
        }
        let _ = plans.events();
        for _ in 0..4 * PLAN_QOS.buffer {
            let taken = plans.receive_with_origin(|origin, header, waypoints| {
                health.messages_in += 1;
                let frame = Frame::PlanIn {
                    header: *header,
                    waypoints: Cow::Borrowed(waypoints),
                };
                record_or_stop(&mut recorder, "sim-rover", &frame);
                if header.stamp.version != WIRE_VERSION {
                    rejected[REJECT_WIRE_VERSION] += 1;
                    return;
                }
                // A restarted planner is a new publisher and counts from 1 again.
                if origin == plan_origin && header.stamp.seq <= plan_seq {
                    rejected[REJECT_SEQ_REGRESSION] += 1;
                    return;
                }
                plan_origin = origin;
                plan_seq = header.stamp.seq;
                let count = (header.waypoint_count as usize).min(waypoints.len());
                let waypoints = &waypoints[..count];
                // A plan with a non-finite waypoint is refused whole (counted
                // with the other non-finite inputs); the rover keeps its plan.
                if waypoints
                    .iter()
                    .any(|w| !(w.x_m.is_finite() && w.y_m.is_finite()))
                {
                    rejected[REJECT_MAP_NON_FINITE] += 1;
                    return;
                }
                follower.take(&mut sim, header, waypoints);
            })?;
            if !taken {
                break;
            }
        }
        let now = monotonic_ns();
        health.beat_if_due(now, status_code(sim.status()), &rejected)?;
        if sim.status() == RoverStatus::Waiting {
            // Tell the planner where the rover is, ten times a second.
            if now.saturating_sub(last_idle_state_ns) >= 100_000_000 {
                let (truth, _) = sim.step();
                let stamp = states.stamps.next(truth.time_s);
                let message = state_message(&truth, stamp, plan_seq);
                states.send(message)?;
                record_or_stop(&mut recorder, "sim-rover", &Frame::StateOut(message));
                last_idle_state_ns = now;
            }
            continue;
        }
        let clock_start = *clock_started_ns.get_or_insert(now);
        let due = ((now.saturating_sub(clock_start)) as f64 / step_ns) as u64;
        let behind = due.saturating_sub(steps_done);
        let steps = behind.min(MAX_CATCH_UP_STEPS);
        for _ in 0..steps {
            let (truth, reading) = sim.step();
            let stamp = states.stamps.next(truth.time_s);
            let mut message = state_message(&truth, stamp, plan_seq);
            follower.after_step(&mut sim, &mut message);
            states.send(message)?;
            record_or_stop(&mut recorder, "sim-rover", &Frame::StateOut(message));
            health.messages_out += 1;
            if truth.forward_velocity_m_s > 0.0 {
                let stamp = wheels.stamps.next(reading.time_s);
                let message = wheels_message(&reading, stamp);
                wheels.send(message)?;
                record_or_stop(&mut recorder, "sim-rover", &Frame::WheelsOut(message));
                health.messages_out += 1;
            }
        }
        if behind > MAX_CATCH_UP_STEPS {
            health.missed_deadline();
        }
        health.cycle(monotonic_ns().saturating_sub(now));
        // Steps that could not be caught up are dropped from the schedule
        // (sim time then runs slower than speed-up times the wall clock).
        steps_done = if behind > steps { due } else { steps_done + steps };
    }
    Ok(())
}
