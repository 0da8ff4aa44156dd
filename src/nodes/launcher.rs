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

use super::ipc::{
    ESTIMATE_QOS, Endpoint, GOAL_QOS, HEALTH_QOS, IpcError, MAP_QOS, PLAN_QOS, Receiver, STATE_QOS, Sender,
    SliceReceiver, WHEELS_QOS, init_logging, monotonic_ns,
};
use super::{EXIT_CONFIGURATION, RoleError, wait_once, waitset};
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
    /// The rover reported `ROVER_ARRIVED`.
    pub reached_goal: bool,
    /// The rover reported `ROVER_STUCK`.
    pub stuck: bool,
    /// The run hit [`LaunchOptions::timeout`] first.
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
    /// [`super::EXIT_CONFIGURATION`]): (role, its error line). It was not
    /// restarted and the run ended.
    pub config_failure: Option<(String, String)>,
    /// The run ended because every plan for [`LaunchOptions::no_path_timeout`]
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
    /// Per role ([`ROLES`] order), the longest time in which no process of
    /// it sent a heartbeat, seconds: restarts count, and a hung role shows.
    pub silence_max_s: [f64; 4],
    /// The rectangles `(row0, col0, rows, cols)` the map producer revealed,
    /// in order (its journal, read at the end of the run).
    pub revealed: Vec<super::producer_core::MapRect>,
}

/// The planner's curve changes of a run, by kind (README, "run"): the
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
}

/// A role's stderr: lines are passed on, except its final error line
/// (`slipnav: error: ...`), which is kept for the launcher to report once.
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
const TRACK_STEP_M: f64 = 0.02;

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
        for _ in 0..4 * MAP_QOS.buffer {
            if !maps.receive_with(|header, _| record.maps_seen.push((header.stamp.seq, header.kind)))? {
                break;
            }
        }
        for _ in 0..4 * PLAN_QOS.buffer {
            let taken = plans.receive_with_origin(|origin, header, waypoints| {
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
            })?;
            if !taken {
                break;
            }
        }
        for _ in 0..4 * ESTIMATE_QOS.buffer {
            let Some(estimate) = estimates.receive()? else {
                break;
            };
            record.curve_switches = record.curve_switches.max(estimate.curve_switches);
        }
        for _ in 0..4 * STATE_QOS.buffer {
            let Some(state) = states.receive()? else { break };
            record.holding_states += u64::from(state.status == ROVER_HOLDING);
            let moved = record
                .track
                .last()
                .is_none_or(|p| state.odometer_m - p.odometer_m >= TRACK_STEP_M);
            if moved && state.odometer_m > 0.0 {
                record.track.push(track_point(&state, planner_curve));
            }
            last_state = Some(state);
        }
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
            for _ in 0..4 * HEALTH_QOS.buffer {
                let Some(beat) = receiver.receive()? else { break };
                tally.note(&beat);
                let at = beat.stamp.monotonic_ns;
                let gap = at.saturating_sub(last_beat_ns[i]) as f64 * 1e-9;
                record.silence_max_s[i] = record.silence_max_s[i].max(gap);
                last_beat_ns[i] = last_beat_ns[i].max(at);
            }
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

pub(super) fn track_point(state: &RoverState, curve: i32) -> TrackPoint {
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
