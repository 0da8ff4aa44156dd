//! The launcher of `slipnav run`: starts the four roles as child processes
//! of itself (the `slipnav` binary with a role subcommand each), publishes
//! the goal, watches the plan, state, estimate, map and health streams
//! until the rover arrives or a timeout, then stops the roles with SIGTERM
//! (SIGKILL after a grace period) and reaps them. What it saw comes back as
//! a [`RunRecord`].
//!
//! Before any role starts, the launcher opens (creating them if need be)
//! every service of the system, so that no role is ever the creator of a
//! service: a role killed while it starts cannot leave a service "in
//! creation" (iceoryx2 0.10 never mends one whose creator died).
//!
//! A role that dies is reaped and started again after a back-off: 100 ms,
//! doubling each time it dies within a second of starting (a crash loop) up
//! to 5 s, and back to 100 ms once it has run a second. After
//! [`MAX_RESTARTS`] restarts of one role in a row, each dying within a
//! second of its start, the run stops (a role that ran a second before it
//! died begins a new count: a long mission may lose a role any number of
//! times). A role that exits
//! with [`super::EXIT_CONFIGURATION`] refused its configuration: it is not
//! started again, and the run ends with its one line. A plan that says
//! `PLAN_NO_PATH` for longer than [`LaunchOptions::no_path_timeout`] ends
//! the run too: the rover would hold for ever.

mod options;
mod process;
mod watch;

pub use options::{LaunchOptions, MAX_RESTARTS, ROLES};

use super::ipc::{
    ESTIMATE_QOS, GOAL_QOS, IpcError, MAP_QOS, PLAN_QOS, Receiver, STATE_QOS, Sender, SliceReceiver,
    WHEELS_QOS, init_logging, monotonic_ns,
};
use super::{RoleError, waitset};
use crate::system::run_record::RunRecord;
use options::FIRST_BACKOFF_NS;
use process::{RoleProcess, journal_dir, spawn, stop};
use slipnav_interfaces::{
    Goal, Heartbeat, MapHeader, PlanHeader, RoverState, SlipEstimate, Waypoint, WheelTelemetry, service,
};
use std::time::Duration;
use watch::{Ports, watch};

/// Launches the roles, runs the mission and stops everything; `progress`
/// sees the record about twice a second.
pub fn launch(options: &LaunchOptions, progress: &mut dyn FnMut(&RunRecord)) -> Result<RunRecord, RoleError> {
    init_logging();
    let endpoint = &options.endpoint;
    let started_ns = monotonic_ns();
    let mut record = RunRecord::default();
    let outcome = {
        let node = endpoint.node("slipnav-launcher")?;
        let plans: SliceReceiver<Waypoint, PlanHeader> =
            SliceReceiver::open(&node, endpoint, service::PLANNER_PLAN, PLAN_QOS)?;
        let maps: SliceReceiver<f32, MapHeader> =
            SliceReceiver::open(&node, endpoint, service::TERRAIN_MAP, MAP_QOS)?;
        let states: Receiver<RoverState> = Receiver::open(&node, endpoint, service::ROVER_STATE, STATE_QOS)?;
        let estimates: Receiver<SlipEstimate> =
            Receiver::open(&node, endpoint, service::SLIP_ESTIMATE, ESTIMATE_QOS)?;
        let goals: Sender<Goal> = Sender::open(&node, endpoint, service::PLANNER_GOAL, GOAL_QOS)?;
        // Not read: held so that every service exists before any role starts.
        let _wheels: Receiver<WheelTelemetry> =
            Receiver::open(&node, endpoint, service::ROVER_WHEELS, WHEELS_QOS)?;
        let health: Vec<Receiver<Heartbeat>> = ROLES
            .iter()
            .map(|role| super::health::open_health_receiver(&node, endpoint, role))
            .collect::<Result<_, _>>()?;
        let dir = journal_dir();
        std::fs::create_dir_all(&dir)
            .map_err(|e| RoleError::Setup(format!("cannot make {}: {e}", dir.display())))?;
        let journal = dir.join("map-producer.journal");
        let mut children = Vec::with_capacity(ROLES.len());
        for index in 0..ROLES.len() {
            match spawn(options, index, &journal) {
                Ok((child, errors)) => children.push(RoleProcess {
                    index,
                    child: Some(child),
                    errors: Some(errors),
                    restarts: 0,
                    restart_at_ns: None,
                    spawned_ns: monotonic_ns(),
                    backoff_ns: FIRST_BACKOFF_NS,
                }),
                Err(e) => {
                    stop(&mut children, options.stop_grace);
                    return Err(e);
                }
            }
        }
        let waitset = waitset()?;
        let _tick = waitset
            .attach_interval(Duration::from_millis(10))
            .map_err(|e| IpcError::new("attach", e))?;
        let ports = Ports {
            health: &health,
            plans: &plans,
            maps: &maps,
            states: &states,
            estimates: &estimates,
            goals: &goals,
            waitset: &waitset,
        };
        let result = watch(options, &ports, &mut children, &mut record, progress, &journal);
        stop(&mut children, options.stop_grace);
        record.revealed = super::map_producer::journal_rects(&journal);
        let _ = std::fs::remove_dir_all(&dir);
        result
    };
    record.wall_s = monotonic_ns().saturating_sub(started_ns) as f64 * 1e-9;
    outcome.map(|()| record)
}
