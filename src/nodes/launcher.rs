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

#[derive(Debug)]
struct ErrorLine {
    last: Arc<Mutex<Option<String>>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl ErrorLine {
    fn watch(child: &mut Child) -> Self {
        let last = Arc::new(Mutex::new(None));
        let reader = child.stderr.take().map(|stderr| {
            let last = Arc::clone(&last);
            std::thread::spawn(move || {
                // Ends at the end of the pipe, when the role has exited.
                for line in std::io::BufReader::new(stderr).lines() {
                    let Ok(line) = line else { break };
                    match line.strip_prefix("slipnav: error: ") {
                        Some(message) => {
                            if let Ok(mut slot) = last.lock() {
                                *slot = Some(message.to_string());
                            }
                        }
                        None => eprintln!("{line}"),
                    }
                }
            })
        });
        Self { last, reader }
    }

    /// The role's error line, once it has exited (its stderr read to the end).
    fn take(mut self) -> Option<String> {
        if let Some(reader) = self.reader.take() {
            let _ = reader.join();
        }
        self.last.lock().ok().and_then(|mut slot| slot.take())
    }
}

/// One role's process and its restart bookkeeping.
#[derive(Debug)]
struct RoleProcess {
    index: usize,
    child: Option<Child>,
    errors: Option<ErrorLine>,
    /// Restarts since the role last ran a second (its crash loop).
    restarts: u32,
    restart_at_ns: Option<u64>,
    spawned_ns: u64,
    backoff_ns: u64,
}

/// A role's rejection counters: the finished processes' sum and the live one's.
#[derive(Debug, Clone, Copy, Default)]
struct RejectTally {
    pid: u32,
    live: [u64; slipnav_interfaces::MAX_REJECT_REASONS],
    finished: [u64; slipnav_interfaces::MAX_REJECT_REASONS],
}

impl RejectTally {
    fn note(&mut self, beat: &Heartbeat) {
        if beat.pid != self.pid {
            for (total, live) in self.finished.iter_mut().zip(self.live) {
                *total += live;
            }
            self.pid = beat.pid;
            self.live = [0; slipnav_interfaces::MAX_REJECT_REASONS];
        }
        for (live, &count) in self.live.iter_mut().zip(beat.rejected_counts()) {
            *live = count;
        }
    }

    fn total(&self, reason: usize) -> u64 {
        self.finished[reason] + self.live[reason]
    }
}

/// Samples kept for the picture: one per this much travel.
/// The map producer's journal of revealed terrain and the sim-rover's
/// checkpoint for one run (restart recovery): in a directory of the run's
/// own, removed after the run.
fn journal_dir() -> PathBuf {
    std::env::temp_dir().join(format!("slipnav-run-{}-{}", std::process::id(), monotonic_ns()))
}

fn spawn(
    options: &LaunchOptions,
    index: usize,
    journal: &std::path::Path,
) -> Result<(Child, ErrorLine), RoleError> {
    let role = ROLES[index];
    let mut command = Command::new(&options.exe);
    match role {
        "map-producer" => command.arg(role).arg("--checkpoint").arg(journal),
        "sim-rover" => command
            .arg(role)
            .arg("--checkpoint")
            .arg(journal.with_file_name("sim-rover.checkpoint")),
        _ => command.arg(role),
    };
    command
        .args([
            "--service-prefix",
            &options.endpoint.service_prefix,
            "--exit-with-parent",
        ])
        .args(&options.common_args)
        .args(&options.role_args[index])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(domain) = &options.endpoint.domain {
        command.args(["--domain", domain]);
    }
    let mut child = command
        .spawn()
        .map_err(|e| RoleError::Setup(format!("cannot start {role} ({}): {e}", options.exe.display())))?;
    let errors = ErrorLine::watch(&mut child);
    Ok((child, errors))
}

/// Sends SIGTERM, waits up to `grace`, then SIGKILL; always reaps.
fn stop(children: &mut [RoleProcess], grace: Duration) {
    for child in children.iter().filter_map(|p| p.child.as_ref()) {
        let _ = rustix::process::kill_process(
            rustix::process::Pid::from_child(child),
            rustix::process::Signal::TERM,
        );
    }
    let deadline = monotonic_ns() + grace.as_nanos() as u64;
    for child in children.iter_mut().filter_map(|p| p.child.as_mut()) {
        loop {
            match child.try_wait() {
                Ok(Some(_)) | Err(_) => break,
                Ok(None) if monotonic_ns() >= deadline => {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            }
        }
    }
    // Every role has exited: its stderr is read to the end. Error lines of
    // roles stopped here are not repeated (the run's own line says why it
    // ended; a role refusing the same configuration says the same).
    for process in children.iter_mut() {
        let _ = process.errors.take().and_then(ErrorLine::take);
    }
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

/// The launcher's ports, borrowed for the watch loop.
struct Ports<'a> {
    health: &'a [Receiver<Heartbeat>],
    plans: &'a SliceReceiver<Waypoint, PlanHeader>,
    maps: &'a SliceReceiver<f32, MapHeader>,
    states: &'a Receiver<RoverState>,
    estimates: &'a Receiver<SlipEstimate>,
    goals: &'a Sender<Goal>,
    waitset: &'a iceoryx2::prelude::WaitSet<super::ipc::Ipc>,
}

fn watch(
    options: &LaunchOptions,
    ports: &Ports<'_>,
    children: &mut [RoleProcess],
    record: &mut RunRecord,
    progress: &mut dyn FnMut(&RunRecord),
    journal: &std::path::Path,
) -> Result<(), RoleError> {
    let Ports {
        health,
        plans,
        maps,
        states,
        estimates,
        goals,
        waitset,
    } = *ports;
    let started_ns = monotonic_ns();
    let mut last_progress_ns = started_ns;
    let mut tallies = [RejectTally::default(); ROLES.len()];
    let deadline = started_ns + options.timeout.as_nanos() as u64;
    let mut last_goal_ns = 0u64;
    let mut planner_curve = -1i32;
    let mut last_state: Option<RoverState> = None;
    let mut no_path_since_ns: Option<u64> = None;
    let mut no_path_reason = 0u32;
    // The planner process whose plans come (its publisher id) and the most
    // cells it said it had observed.
    let mut planner_origin = 0u128;
    let mut observed_most = 0u64;
    // Each role's last heartbeat (publication time), from the launch on.
    let mut last_beat_ns = [started_ns; ROLES.len()];
    loop {
        if !wait_once(waitset, Duration::from_millis(50))? {
            record.interrupted = true;
            return Ok(());
        }
        let now = monotonic_ns();
        if now >= deadline {
            record.timed_out = true;
            return Ok(());
        }
        // The goal again every half second until plans come: history reaches
        // a late subscriber only with a later send.
        if record.plans_seen == 0 && now.saturating_sub(last_goal_ns) >= 500_000_000 {
            let stamp = goals.stamps.next(f64::NAN);
            goals.send(Goal {
                stamp,
                x_m: options.goal_m[0],
                y_m: options.goal_m[1],
            })?;
            last_goal_ns = now;
        }
        let _ = (plans.events(), maps.events(), states.events(), estimates.events());
        drain(maps, 4 * MAP_QOS.buffer, |(_, header, _)| {
            record.maps_seen.push((header.stamp.seq, header.kind));
            Ok(())
        })?;
        drain(plans, 4 * PLAN_QOS.buffer, |(origin, header, waypoints)| {
                record.plans_seen += 1;
                if header.status & PLAN_WAITING == 0 {
                    if origin != planner_origin {
                        planner_origin = origin;
                        observed_most = 0;
                    }
                    record.observed_drops += u64::from(header.observed_cells < observed_most);
                    observed_most = observed_most.max(header.observed_cells);
                    record.map_digest = Some(header.map_digest);
                    record.observed_cells = header.observed_cells;
                    record.map_rebuilds_max = record.map_rebuilds_max.max(header.map_rebuilds);
                }
                record.replans = header.replan_count;
                record.stale_plans += u64::from(header.status & PLAN_STALE != 0);
                record.degraded_plans += u64::from(header.status & PLAN_DEGRADED != 0);
                record.hold_plans += u64::from(header.status & PLAN_HOLD != 0);
                record.truncated_plans += u64::from(header.status & PLAN_TRUNCATED != 0);
                if header.status & PLAN_NO_PATH != 0 && header.status & PLAN_WAITING == 0 {
                    no_path_since_ns.get_or_insert(monotonic_ns());
                    no_path_reason = header.no_path_reason;
                } else if header.status & PLAN_WAITING == 0 {
                    no_path_since_ns = None;
                }
                let goal_stamp = goals.stamps.last();
                if header.refused_goal_seq != 0
                    && header.refused_goal_seq <= goal_stamp
                    && (u128::from(header.refused_goal_publisher_hi) << 64
                        | u128::from(header.refused_goal_publisher_lo))
                        == goals.publisher_id()
                {
                    record.goal_refused = Some(header.refused_goal_reason);
                }
                record.plan_seqs.push(header.stamp.seq);
                record.map_seqs_used.push(header.map_seq);
                if header.trigger_map_ns != 0 {
                    let total = header.stamp.monotonic_ns.saturating_sub(header.trigger_map_ns);
                    let planner = header
                        .stamp
                        .monotonic_ns
                        .saturating_sub(header.trigger_received_ns)
                        .saturating_add(header.trigger_queued_ns);
                    record.latency.push(Latency {
                        total_ns: total,
                        ipc_ns: total.saturating_sub(planner),
                    });
                }
                if record.first_plan.is_empty() && header.status & slipnav_interfaces::PLAN_VALID != 0 {
                    let count = (header.waypoint_count as usize).min(waypoints.len());
                    record.first_plan = waypoints[..count]
                        .iter()
                        .map(|w| [f64::from(w.x_m), f64::from(w.y_m)])
                        .collect();
                }
                if header.selected_curve != planner_curve {
                    planner_curve = header.selected_curve;
                    if let Some(state) = last_state {
                        record.curve_changes.push(track_point(&state, planner_curve));
                    }
                }
            Ok(())
        })?;
        drain(estimates, 4 * ESTIMATE_QOS.buffer, |(_, estimate)| {
            record.curve_switches = record.curve_switches.max(estimate.curve_switches);
            Ok(())
        })?;
        drain(states, 4 * STATE_QOS.buffer, |(_, state)| {
            record.holding_states += u64::from(state.status == ROVER_HOLDING);
            record.note_track(&state, planner_curve);
            last_state = Some(state);
            Ok(())
        })?;
        if let Some(state) = last_state {
            record.distance_m = state.odometer_m;
            record.duration_s = state.stamp.sim_time_s;
            record.true_slip_mean = state.true_slip_mean;
            record.true_slip_max = state.true_slip_max;
            record.true_slip_rate_mean_abs_per_s = state.true_slip_rate_mean_abs_per_s;
            record.true_slip_std = state.true_slip_std;
            record.true_slip_rate_std_per_s = state.true_slip_rate_std_per_s;
            if state.status == ROVER_ARRIVED {
                record.reached_goal = true;
                return Ok(());
            }
            if state.status == ROVER_STUCK {
                record.stuck = true;
                return Ok(());
            }
        }
        if record.goal_refused.is_some() {
            return Ok(());
        }
        if no_path_since_ns
            .is_some_and(|since| now.saturating_sub(since) >= options.no_path_timeout.as_nanos() as u64)
        {
            record.no_path = Some(no_path_reason);
            return Ok(());
        }
        if now.saturating_sub(last_progress_ns) >= 500_000_000 {
            progress(record);
            last_progress_ns = now;
        }
        for (i, (receiver, tally)) in health.iter().zip(tallies.iter_mut()).enumerate() {
            let _ = receiver.events();
            drain(receiver, 4 * HEALTH_QOS.buffer, |(_, beat)| {
                tally.note(&beat);
                let at = beat.stamp.monotonic_ns;
                let gap = at.saturating_sub(last_beat_ns[i]) as f64 * 1e-9;
                record.silence_max_s[i] = record.silence_max_s[i].max(gap);
                last_beat_ns[i] = last_beat_ns[i].max(at);
                Ok(())
            })?;
            let silent = now.saturating_sub(last_beat_ns[i]) as f64 * 1e-9;
            record.silence_max_s[i] = record.silence_max_s[i].max(silent);
        }
        for reason in 0..record.rejected_by_reason.len() {
            record.rejected_by_reason[reason] = tallies.iter().map(|t| t.total(reason)).sum();
        }
        record.rejected_inputs = record.rejected_by_reason.iter().sum();
        if let Some((role, status)) = supervise(options, children, now, record, journal)? {
            record.role_failures.push((role, status));
            return Ok(());
        }
        if record.config_failure.is_some() {
            return Ok(());
        }
    }
}

/// Reaps dead roles and starts them again after their back-off; the role
/// given up on, if any.
fn supervise(
    options: &LaunchOptions,
    children: &mut [RoleProcess],
    now: u64,
    record: &mut RunRecord,
    journal: &std::path::Path,
) -> Result<Option<(String, String)>, RoleError> {
    for process in children.iter_mut() {
        let role = ROLES[process.index];
        if let Some(child) = process.child.as_mut()
            && let Ok(Some(status)) = child.try_wait()
        {
            process.child = None;
            let line = process.errors.take().and_then(ErrorLine::take);
            if status.code() == Some(i32::from(EXIT_CONFIGURATION)) {
                let line = line.unwrap_or_else(|| format!("{role} refused its configuration ({status})"));
                record.config_failure = Some((role.to_string(), line));
                return Ok(None);
            }
            let said = line.map_or_else(String::new, |l| format!(": {l}"));
            record
                .role_exits
                .push((role.to_string(), format!("{status}{said}")));
            if now.saturating_sub(process.spawned_ns) >= HEALTHY_RUN_NS {
                process.backoff_ns = FIRST_BACKOFF_NS;
                process.restarts = 0;
            }
            if process.restarts >= MAX_RESTARTS {
                return Ok(Some((role.to_string(), status.to_string())));
            }
            process.restart_at_ns = Some(now + process.backoff_ns);
            process.backoff_ns = (process.backoff_ns * 2).min(MAX_BACKOFF_NS);
        }
        if process.child.is_none() && process.restart_at_ns.is_some_and(|at| now >= at) {
            let (child, errors) = spawn(options, process.index, journal)?;
            process.child = Some(child);
            process.errors = Some(errors);
            process.restart_at_ns = None;
            process.restarts += 1;
            process.spawned_ns = now;
            record.role_restarts += 1;
        }
    }
    Ok(None)
}
