//! The watch loop of a run: the plan, state, estimate, map and health
//! streams as the launcher reads them into the [`RunRecord`], until the
//! rover arrives, sticks, holds without a path, or a role is given up on.

use super::options::{LaunchOptions, OTHER_GOAL_GRACE_NS, ROLES};
use super::process::{RoleProcess, supervise};
use crate::nodes::ipc::{
    ESTIMATE_QOS, HEALTH_QOS, MAP_QOS, PLAN_QOS, Receiver, STATE_QOS, Sender, SliceReceiver, drain,
    monotonic_ns,
};
use crate::nodes::{RoleError, wait_once};
use crate::system::run_record::{Latency, RunRecord, track_point};
use slipnav_interfaces::{
    Goal, Heartbeat, MapHeader, PLAN_DEGRADED, PLAN_HOLD, PLAN_NO_PATH, PLAN_STALE, PLAN_TRUNCATED,
    PLAN_WAITING, PlanHeader, REFUSED_GOAL_NONE, ROVER_ARRIVED, ROVER_HOLDING, ROVER_STUCK, RoverState,
    SlipEstimate, Waypoint,
};
use std::time::Duration;

/// The cell size until a map message says it, metres (MODEL.md's default).
const DEFAULT_CELL_M: f64 = 0.1;

/// A role's rejection counters: the finished processes' sum and the live one's.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RejectTally {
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

/// The launcher's ports, borrowed for the watch loop.
pub(super) struct Ports<'a> {
    pub(super) health: &'a [Receiver<Heartbeat>],
    pub(super) plans: &'a SliceReceiver<Waypoint, PlanHeader>,
    pub(super) maps: &'a SliceReceiver<f32, MapHeader>,
    pub(super) states: &'a Receiver<RoverState>,
    pub(super) estimates: &'a Receiver<SlipEstimate>,
    pub(super) goals: &'a Sender<Goal>,
    pub(super) waitset: &'a iceoryx2::prelude::WaitSet<crate::nodes::ipc::Ipc>,
}

pub(super) fn watch(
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
    // The map's cell size (arrival at the goal in force is judged within
    // one cell), and since when the rover stands arrived elsewhere.
    let mut cell_m = DEFAULT_CELL_M;
    let mut elsewhere_since_ns: Option<u64> = None;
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
            if header.resolution_m.is_finite() && header.resolution_m > 0.0 {
                cell_m = header.resolution_m;
            }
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
            record.note_plan_goal(header);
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
            if header.refused_goal_reason != REFUSED_GOAL_NONE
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
            record.note_first_plan(header, waypoints);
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
            record.heading_change_rad = state.true_heading_change_rad;
            record.turning_s = state.true_turning_s;
            if state.status == ROVER_ARRIVED {
                let Some(miss_m) = record.judge_arrival([state.x_m, state.y_m], cell_m) else {
                    return Ok(());
                };
                // At another goal than the goal in force: a new goal may
                // be on its way to the rover; one that stays ends the run.
                let since = *elsewhere_since_ns.get_or_insert(now);
                if now.saturating_sub(since) >= OTHER_GOAL_GRACE_NS {
                    record.other_goal_m = Some(miss_m);
                    return Ok(());
                }
            } else {
                elsewhere_since_ns = None;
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
