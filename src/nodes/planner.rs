//! Role `planner`: incremental replanning (D* Lite, `IncrementalPlanner`)
//! with the slip-rate cost, driven by a WaitSet on the map, estimate, state
//! and goal streams and the producer's and estimator's heartbeats
//! (ARCHITECTURE.md, "Roles"). The role's core, without iceoryx2 and
//! without a clock, is [`crate::system::planner`]; this loop feeds it from
//! the services and the flight recorder writes the same inputs.
//!
//! Restart recovery: with a checkpoint (`--checkpoint FILE`; `slipnav run`
//! gives each run one) the role keeps the goal in force
//! ([`crate::system::planner::GoalInForce`]: where, its publisher and
//! sequence number, and every goal publisher's last sequence number)
//! before it publishes the first plan that names it. A restarted planner
//! resumes that goal before it takes any input, so it plans to a mission
//! manager's goal, not to its own `--goal`. The terrain comes back from
//! the producer's knowledge (a resync), as before.

use super::health::HealthReporter;
use super::ipc::{
    ESTIMATE_QOS, Endpoint, GOAL_QOS, IpcError, MAP_QOS, PLAN_INITIAL_WAYPOINTS, PLAN_QOS, Receiver,
    STATE_QOS, SliceReceiver, SliceSender, drain, monotonic_ns,
};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::system::planner::{PlannerCheckpoint, PlannerCore, PlannerInput, PlannerOptions, options_text};
use crate::system::recording::{Frame, Recorder, record_or_stop};
use slipnav_interfaces::{
    Goal, Heartbeat, MapHeader, NO_SIM_TIME, PlanHeader, ROLE_ESTIMATOR, ROLE_MAP_PRODUCER, ROLE_PLANNER,
    RoverState, SlipEstimate, Waypoint, service,
};
use std::borrow::Cow;
use std::time::Duration;

/// Runs the planner role until SIGINT or SIGTERM, keeping the goal in
/// force in `checkpoint` (if given) and resuming the one it holds.
pub fn run(
    options: &PlannerOptions,
    checkpoint: Option<&std::path::Path>,
    endpoint: &Endpoint,
    run: &RoleRun<'_>,
) -> Result<(), RoleError> {
    let until = &run.until;
    let (mut checkpoint, resumed) = match checkpoint {
        Some(path) => {
            let (file, goal) =
                PlannerCheckpoint::open(path, (options.start_m, options.goal_m)).map_err(RoleError::Setup)?;
            (Some(file), goal)
        }
        None => (None, None),
    };
    let node = endpoint.node("slipnav-planner")?;
    let maps: SliceReceiver<f32, MapHeader> =
        SliceReceiver::open(&node, endpoint, service::TERRAIN_MAP, MAP_QOS)?;
    let states: Receiver<RoverState> = Receiver::open(&node, endpoint, service::ROVER_STATE, STATE_QOS)?;
    let estimates: Receiver<SlipEstimate> =
        Receiver::open(&node, endpoint, service::SLIP_ESTIMATE, ESTIMATE_QOS)?;
    let goals: Receiver<Goal> = Receiver::open(&node, endpoint, service::PLANNER_GOAL, GOAL_QOS)?;
    let producer_health = super::health::open_health_receiver(&node, endpoint, "map-producer")?;
    let estimator_health = super::health::open_health_receiver(&node, endpoint, "estimator")?;
    let plans: SliceSender<Waypoint, PlanHeader> = SliceSender::open(
        &node,
        endpoint,
        service::PLANNER_PLAN,
        PLAN_QOS,
        PLAN_INITIAL_WAYPOINTS,
    )?;
    let mut health = HealthReporter::open(&node, endpoint, ROLE_PLANNER, 50_000_000)?;
    let mut recorder = run.begin("planner", &options_text(options), 64 << 20)?;
    let waitset = waitset()?;
    let _guards = [
        attach(&waitset, maps.listener())?,
        attach(&waitset, states.listener())?,
        attach(&waitset, estimates.listener())?,
        attach(&waitset, goals.listener())?,
        attach(&waitset, producer_health.listener())?,
        attach(&waitset, estimator_health.listener())?,
    ];
    let tick = Duration::from_nanos(options.rules.republish_ns.clamp(10_000_000, 1_000_000_000) / 2);
    let _tick = attach_tick(&waitset, tick)?;
    let mut core = PlannerCore::new(options);
    let started_ns = monotonic_ns();
    let mut busy_until_ns = started_ns;
    let mut last_resync_ns = 0u64;
    let mut sim_time_s = NO_SIM_TIME;
    let mut plan_waypoints: Vec<Waypoint> = Vec::with_capacity(if recorder.is_some() {
        PLAN_INITIAL_WAYPOINTS
    } else {
        0
    });
    // Feeds one input to the core, recording it first.
    let feed = |core: &mut PlannerCore, input: PlannerInput<'_>, recorder: &mut Option<Recorder>| {
        if recorder.is_some() {
            record_or_stop(recorder, "planner", &Frame::Planner(input.clone()));
        }
        core.step(&input)
    };
    if let Some(goal) = resumed {
        let _ = feed(&mut core, PlannerInput::Resume { goal }, &mut recorder);
    }
    loop {
        if !wait_once(&waitset, Duration::from_millis(100))? || until.expired(started_ns) {
            break;
        }
        let received_ns = monotonic_ns();
        let _ = (maps.events(), states.events(), estimates.events(), goals.events());
        let _ = (producer_health.events(), estimator_health.events());
        for (receiver, role) in [
            (&producer_health, ROLE_MAP_PRODUCER),
            (&estimator_health, ROLE_ESTIMATOR),
        ] {
            if newest::<Heartbeat>(receiver)?.is_some() {
                let _ = feed(
                    &mut core,
                    PlannerInput::PeerAlive { role, received_ns },
                    &mut recorder,
                );
            }
        }
        // Every map message in order (bounded by the subscriber's buffer).
        health.messages_in += drain(&maps, 4 * MAP_QOS.buffer, |(origin, header, data)| {
            // Of the wait from publication to take-in, only the time the
            // planner sat idle (between its last work and this wake-up)
            // is IPC and wake-up; the rest it was busy: queueing.
            let stamp = header.stamp.monotonic_ns;
            let taken_ns = monotonic_ns();
            let idle = received_ns.min(taken_ns).saturating_sub(stamp.max(busy_until_ns));
            let map = PlannerInput::Map {
                origin,
                header: *header,
                data: Cow::Borrowed(data),
                received_ns: taken_ns,
                queued_ns: taken_ns.saturating_sub(stamp).saturating_sub(idle),
            };
            let _ = feed(&mut core, map, &mut recorder);
            Ok(())
        })? as u64;
        if let Some(reason) = core.take_unplannable() {
            eprintln!("slipnav planner: cannot plan on the map: {}", reason.0);
        }
        let now = monotonic_ns();
        let resync_due = !core.has_map() && now.saturating_sub(last_resync_ns) > 1_000_000_000;
        if core.take_resync_request() || resync_due {
            maps.request_resync();
            last_resync_ns = now;
        }
        if let Some(state) = newest(&states)? {
            sim_time_s = state.stamp.sim_time_s;
            let _ = feed(
                &mut core,
                PlannerInput::State { state, received_ns },
                &mut recorder,
            );
        }
        drain(&estimates, 4 * ESTIMATE_QOS.buffer, |(origin, estimate)| {
            let input = PlannerInput::Estimate {
                origin,
                estimate,
                received_ns: monotonic_ns(),
            };
            let _ = feed(&mut core, input, &mut recorder);
            Ok(())
        })?;
        drain(&goals, 4 * GOAL_QOS.buffer, |(origin, goal)| {
            // Taken in now: the wake-up's time may lie before a full build
            // that a goal published meanwhile would look "in the future" to.
            let input = PlannerInput::Goal {
                origin,
                goal,
                received_ns: monotonic_ns(),
            };
            let _ = feed(&mut core, input, &mut recorder);
            Ok(())
        })?;
        // The goal in force is kept before the first plan that names it.
        if let (Some(goal), Some(file)) = (core.take_goal_change(), checkpoint.as_mut())
            && let Err(e) = file.write(&goal)
        {
            eprintln!("slipnav planner: cannot keep the goal in force (a restart would lose it): {e}");
            checkpoint = None;
        }
        let decide_ns = monotonic_ns();
        if let Ok(Some(mut output)) = feed(
            &mut core,
            PlannerInput::Decide { now_ns: decide_ns },
            &mut recorder,
        ) {
            let count = output.header.waypoint_count as usize;
            output.header.stamp = plans.stamps.next(sim_time_s);
            output.header.cycle_ns = output.header.stamp.monotonic_ns.saturating_sub(received_ns);
            plans.send_with(output.header, count, |i| core.waypoint(i))?;
            health.messages_out += 1;
            health.cycle(output.header.cycle_ns);
            if recorder.is_some() {
                plan_waypoints.clear();
                plan_waypoints.extend((0..count).map(|i| core.waypoint(i)));
                let frame = Frame::PlanOut {
                    header: output.header,
                    waypoints: Cow::Borrowed(&plan_waypoints),
                };
                record_or_stop(&mut recorder, "planner", &frame);
            }
        }
        // A plan subscriber that came since the last plan (a restarted
        // sim-rover, a peer) gets the current plan now, not at the next
        // replan, which a rover standing still would never cause. A
        // connection that failed is tried again at the next wake-up.
        let _ = plans.update_connections();
        busy_until_ns = monotonic_ns();
        health.beat_if_due(busy_until_ns, core.mode(), core.rejected())?;
    }
    if let Some(rec) = recorder.as_mut() {
        let _ = rec.flush();
    }
    Ok(())
}

/// The newest queued message, older ones dropped (bounded by the buffer).
pub(super) fn newest<T: std::fmt::Debug + iceoryx2::prelude::ZeroCopySend + Copy + 'static>(
    receiver: &Receiver<T>,
) -> Result<Option<T>, IpcError> {
    let mut last = None;
    drain(receiver, 256, |(_, message)| {
        last = Some(message);
        Ok(())
    })?;
    Ok(last)
}
