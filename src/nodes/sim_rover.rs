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
//!
//! Restart recovery: the sim-rover stands in for the vehicle, and a vehicle
//! does not go back to its start when a process dies. With a checkpoint
//! (`--checkpoint FILE`; `slipnav run` gives each run one) the role writes
//! the rover's state after every step, before it publishes it: sim time,
//! position, heading, odometer and the drive's slip statistics. A
//! restarted sim-rover resumes there (its sim time, odometer and
//! statistics go on from the checkpoint; the slip settles anew, as after
//! a stop, and the telemetry noise takes a seed of its own). A checkpoint
//! of another terrain is ignored.

use super::health::HealthReporter;
use super::ipc::{Endpoint, PLAN_QOS, STATE_QOS, Sender, SliceReceiver, WHEELS_QOS, drain, monotonic_ns};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::model::{CurveSet, RoverParams};
use crate::sim::{RoverStatus, SimConfig, SimRover, WheelReading};
use crate::system::checkpoint::RoverCheckpoint;
use crate::system::follower::{PlanFollower, state_message, status_code, wheels_message};
use crate::system::recording::{Frame, record_or_stop};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAX_REJECT_REASONS, PlanHeader, REJECT_MAP_NON_FINITE, REJECT_SEQ_REGRESSION, REJECT_WIRE_VERSION,
    ROLE_SIM_ROVER, RoverState, WIRE_VERSION, Waypoint, WheelTelemetry, service,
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
    /// Where the rover's state is kept across a restart; `None` keeps none.
    pub checkpoint: Option<std::path::PathBuf>,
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
    let (mut checkpoint, carried) = match &options.checkpoint {
        Some(path) => {
            let (checkpoint, carried) = RoverCheckpoint::open(path, &terrain).map_err(RoleError::Setup)?;
            (Some(checkpoint), carried)
        }
        None => (None, None),
    };
    let base = carried.unwrap_or_default();
    let (start_m, heading_rad, config) = match carried {
        // A resumed rover: where it stood, with noise of its own.
        Some(c) => (
            c.position_m,
            c.heading_rad,
            SimConfig {
                seed: options.config.seed ^ c.time_s.to_bits(),
                ..options.config
            },
        ),
        None => (options.start_m, options.heading_rad, options.config),
    };
    let mut sim = SimRover::new(
        terrain,
        options.rover,
        options.true_curves.clone(),
        config,
        start_m,
        heading_rad,
    )
    .map_err(|e| match carried {
        Some(c) => RoleError::Setup(format!(
            "the checkpoint's rover at ({:.3}, {:.3}) m cannot resume: {e}",
            c.position_m[0], c.position_m[1]
        )),
        None => RoleError::Setup(e.to_string()),
    })?;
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
        drain(&plans, 4 * PLAN_QOS.buffer, |(origin, header, waypoints)| {
            health.messages_in += 1;
            let frame = Frame::PlanIn {
                header: *header,
                waypoints: Cow::Borrowed(waypoints),
            };
            record_or_stop(&mut recorder, "sim-rover", &frame);
            if header.stamp.version != WIRE_VERSION {
                rejected[REJECT_WIRE_VERSION] += 1;
                return Ok(());
            }
            // A restarted planner is a new publisher and counts from 1 again.
            if origin == plan_origin && header.stamp.seq <= plan_seq {
                rejected[REJECT_SEQ_REGRESSION] += 1;
                return Ok(());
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
                return Ok(());
            }
            follower.take(&mut sim, header, waypoints);
            Ok(())
        })?;
        let now = monotonic_ns();
        health.beat_if_due(now, status_code(sim.status()), &rejected)?;
        if sim.status() == RoverStatus::Waiting {
            // Tell the planner where the rover is, ten times a second.
            if now.saturating_sub(last_idle_state_ns) >= 100_000_000 {
                let (truth, _) = sim.step();
                let truth = base.apply(&truth);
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
            if let Some(c) = checkpoint.as_mut()
                && let Err(e) = c.write(&base.then(&truth))
            {
                // Without it a restart would start the rover afresh: say so
                // once, and go on.
                eprintln!("slipnav sim-rover: checkpoint stopped: {e}");
                checkpoint = None;
            }
            let truth = base.apply(&truth);
            let reading = WheelReading {
                time_s: truth.time_s,
                ..reading
            };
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
