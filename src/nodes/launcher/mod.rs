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

mod process;
mod watch;

use super::ipc::{drain, 
    ESTIMATE_QOS, Endpoint, GOAL_QOS, HEALTH_QOS, IpcError, MAP_QOS, PLAN_QOS, Receiver, STATE_QOS, Sender,
    SliceReceiver, WHEELS_QOS, init_logging, monotonic_ns,
};
use super::{EXIT_CONFIGURATION, RoleError, wait_once, waitset};
use crate::system::run_record::{Latency, RunRecord, track_point};
use slipnav_interfaces::{
    Goal, Heartbeat, MapHeader, PLAN_DEGRADED, PLAN_HOLD, PLAN_NO_PATH, PLAN_STALE, PLAN_TRUNCATED,
    PLAN_WAITING, PlanHeader, ROVER_ARRIVED, ROVER_HOLDING, ROVER_STUCK, RoverState, SlipEstimate, Waypoint,
    WheelTelemetry, service,
};
use std::io::BufRead as _;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use process::{RoleProcess, journal_dir, spawn, stop, supervise};
use watch::{Ports, watch};

/// The four roles, in start order (consumers first, so nothing is missed).
pub const ROLES: [&str; 4] = ["planner", "estimator", "map-producer", "sim-rover"];

/// Restarts of one role in a row, each dying within a second of its start
/// (a crash loop), after which the launcher gives up.
pub const MAX_RESTARTS: u32 = 1000;

const FIRST_BACKOFF_NS: u64 = 100_000_000;
const MAX_BACKOFF_NS: u64 = 5_000_000_000;
/// A role that ran this long before dying is not in a crash loop.
const HEALTHY_RUN_NS: u64 = 1_000_000_000;

/// How to launch the system.
#[derive(Debug, Clone, PartialEq)]
pub struct LaunchOptions {
    /// The `slipnav` executable.
    pub exe: PathBuf,
    /// Where the system's services live (passed on to every role).
    pub endpoint: Endpoint,
    /// Arguments every role gets (profile, map source, mission, ...), after its subcommand.
    pub common_args: Vec<String>,
    /// Extra arguments per role, in [`ROLES`] order.
    pub role_args: [Vec<String>; 4],
    /// Goal to publish, map metres.
    pub goal_m: [f64; 2],
    /// Give up after this much wall time.
    pub timeout: Duration,
    /// Grace period between SIGTERM and SIGKILL when stopping.
    pub stop_grace: Duration,
    /// `PLAN_NO_PATH` for this long (wall time, the planner running) ends
    /// the run: no path to the goal.
    pub no_path_timeout: Duration,
}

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
