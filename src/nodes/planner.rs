//! Role `planner`: incremental replanning (D* Lite, `IncrementalPlanner`)
//! with the slip-rate cost, driven by a WaitSet on the map, estimate, state
//! and goal streams (ARCHITECTURE.md, "Roles").
//!
//! [`PlannerCore`] is the role without iceoryx2 and without a clock: it
//! takes decoded messages and the times they were taken in, checks them,
//! applies them to the planner and produces plans. [`run`] feeds it from the
//! services and publishes what it produces; a recorded run can be fed
//! through the core again.
//!
//! Inputs, applied before each replan:
//! - a full map builds the planner (first time; all memory is reserved
//!   then) or replaces every elevation; a patch is written into the map and
//!   only the edges it touches are recomputed;
//! - the rover state moves the start to the rover's cell, and the
//!   transient window (MODEL.md section 3) with it;
//! - a confident estimate selects the curve used inside the window; without
//!   one the window is off and every edge uses the mean;
//! - a goal moves the search's goal.
//!
//! A map message that does not match its own header, the planner's grid or
//! the map's bounds is refused and counted by reason, and nothing of it is
//! applied. A lost map message (a gap in sequence numbers) is counted and a
//! full map is requested again.

use super::ipc::{
    ESTIMATE_QOS, Endpoint, GOAL_QOS, IpcError, MAP_QOS, PLAN_INITIAL_WAYPOINTS, PLAN_QOS, Receiver,
    STATE_QOS, SliceReceiver, SliceSender, init_logging, monotonic_ns,
};
use super::{RoleError, RunUntil, wait_once, waitset};
use crate::model::{CostModel, Traversability};
use crate::plan::budget::PlannerConfig;
use crate::plan::{ElevationPatch, IncrementalPlanner, ReplanStatus, TransientWindow, expected_slip_of_path};
use crate::terrain::Dem;
use slipnav_interfaces::{
    ESTIMATE_CONFIDENT, Goal, MAP_KIND_FULL, MAP_KIND_PATCH, MAX_REJECT_REASONS, MapHeader, NO_SIM_TIME,
    PLAN_BUDGET_EXHAUSTED, PLAN_NO_PATH, PLAN_VALID, PLAN_WAITING, PlanHeader, REJECT_GOAL_INVALID,
    REJECT_MAP_CHECKSUM, REJECT_MAP_DIMENSIONS, REJECT_MAP_NON_FINITE, REJECT_MAP_PATCH_OUTSIDE,
    REJECT_MAP_RESOLUTION, REJECT_MAP_SLICE_MISMATCH, REJECT_SEQ_GAP, REJECT_SEQ_REGRESSION,
    REJECT_WIRE_VERSION, RoverState, SlipEstimate, Stamp, WIRE_VERSION, Waypoint, map_checksum, service,
};
use std::time::Duration;

/// How the planner plans.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerOptions {
    pub endpoint: Endpoint,
    pub traversability: Traversability,
    pub cost_model: CostModel,
    pub config: PlannerConfig,
    /// Goal until a goal message arrives, map metres.
    pub goal_m: [f64; 2],
    /// Start until a rover state arrives, map metres.
    pub start_m: [f64; 2],
}

/// The latency bookkeeping of the map message that triggered a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Trigger {
    /// Publication stamp of the map message.
    pub map_ns: u64,
    /// When the planner took it in.
    pub received_ns: u64,
    /// Part of the wait during which the planner was busy with earlier work.
    pub queued_ns: u64,
}

/// What a map message did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapOutcome {
    /// Applied.
    Applied,
    /// A patch before any full map: nothing to apply it to (a full map is requested).
    NoMapYet,
    /// Applied, after a gap in sequence numbers (counted; a full map is requested).
    AppliedAfterGap,
}

/// Why a planner could not be built on a full map (reported once, the role waits for another map).
#[derive(Debug, Clone, PartialEq)]
pub struct Unplannable(pub String);

/// A plan ready to publish (the stamp and cycle time are the caller's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOutput {
    pub header: PlanHeader,
}

/// The planner role without IPC and clock.
#[derive(Debug)]
pub struct PlannerCore {
    traversability: Traversability,
    cost_model: CostModel,
    config: PlannerConfig,
    dem: Option<Dem>,
    planner: Option<IncrementalPlanner>,
    goal_m: [f64; 2],
    goal_seq: u64,
    rover_m: [f64; 2],
    state_seq: u64,
    curve: Option<usize>,
    estimate_seq: u64,
    map_seq: Option<u64>,
    /// Something changed since the last replan (or the last one did not settle).
    dirty: bool,
    trigger: Option<Trigger>,
    resync_wanted: bool,
    rejected: [u64; MAX_REJECT_REASONS],
    replans: u64,
    unplannable: Option<Unplannable>,
}

impl PlannerCore {
    pub fn new(options: &PlannerOptions) -> Self {
        Self {
            traversability: options.traversability.clone(),
            cost_model: options.cost_model,
            config: options.config,
            dem: None,
            planner: None,
            goal_m: options.goal_m,
            goal_seq: 0,
            rover_m: options.start_m,
            state_seq: 0,
            curve: None,
            estimate_seq: 0,
            map_seq: None,
            dirty: false,
            trigger: None,
            resync_wanted: true,
            rejected: [0; MAX_REJECT_REASONS],
            replans: 0,
            unplannable: None,
        }
    }

    /// Rejected inputs so far, by `REJECT_*` reason.
    pub fn rejected(&self) -> &[u64; MAX_REJECT_REASONS] {
        &self.rejected
    }

    /// Counts a rejection by reason (also used by the IPC edge).
    pub fn count_rejection(&mut self, reason: usize) {
        if let Some(count) = self.rejected.get_mut(reason) {
            *count += 1;
        }
    }

    /// True once, after something asked for a full map.
    pub fn take_resync_request(&mut self) -> bool {
        std::mem::take(&mut self.resync_wanted)
    }

    /// True while no map has been applied.
    pub fn has_map(&self) -> bool {
        self.planner.is_some()
    }

    /// Why the last full map could not be planned on, once.
    pub fn take_unplannable(&mut self) -> Option<Unplannable> {
        self.unplannable.take()
    }

    pub fn planner(&self) -> Option<&IncrementalPlanner> {
        self.planner.as_ref()
    }

    /// Checks a map message against itself and the planner's grid.
    fn check_map(&self, header: &MapHeader, data: &[f32]) -> Result<(), usize> {
        if header.stamp.version != WIRE_VERSION {
            return Err(REJECT_WIRE_VERSION);
        }
        let (rows, cols) = (header.rows as usize, header.cols as usize);
        let (map_rows, map_cols) = (header.map_rows as usize, header.map_cols as usize);
        if rows.checked_mul(cols) != Some(data.len()) || rows == 0 || cols == 0 {
            return Err(REJECT_MAP_SLICE_MISMATCH);
        }
        match header.kind {
            MAP_KIND_FULL
                if (rows, cols, header.origin_row, header.origin_col) != (map_rows, map_cols, 0, 0) =>
            {
                return Err(REJECT_MAP_SLICE_MISMATCH);
            }
            MAP_KIND_FULL => {}
            MAP_KIND_PATCH => {
                let row_end = (header.origin_row as usize).checked_add(rows);
                let col_end = (header.origin_col as usize).checked_add(cols);
                if !(row_end.is_some_and(|e| e <= map_rows) && col_end.is_some_and(|e| e <= map_cols)) {
                    return Err(REJECT_MAP_PATCH_OUTSIDE);
                }
            }
            _ => return Err(REJECT_MAP_SLICE_MISMATCH),
        }
        if !(header.resolution_m.is_finite() && header.resolution_m > 0.0) {
            return Err(REJECT_MAP_RESOLUTION);
        }
        if let Some(dem) = &self.dem {
            if (dem.rows(), dem.cols()) != (map_rows, map_cols) {
                return Err(REJECT_MAP_DIMENSIONS);
            }
            if dem.resolution_m() != header.resolution_m {
                return Err(REJECT_MAP_RESOLUTION);
            }
        }
        if data.iter().any(|z| z.is_infinite()) {
            return Err(REJECT_MAP_NON_FINITE);
        }
        if map_checksum(header, data.iter().copied()) != header.checksum {
            return Err(REJECT_MAP_CHECKSUM);
        }
        Ok(())
    }

    /// Takes in a map message; `trigger` is its latency bookkeeping.
    /// Err: the `REJECT_*` reason (counted; nothing applied).
    pub fn on_map(
        &mut self,
        header: &MapHeader,
        data: &[f32],
        trigger: Trigger,
    ) -> Result<MapOutcome, usize> {
        let checked = self.check_map(header, data);
        if let Err(reason) = checked {
            self.count_rejection(reason);
            return Err(reason);
        }
        let seq = header.stamp.seq;
        let mut outcome = MapOutcome::Applied;
        if header.kind == MAP_KIND_FULL {
            // A full map restarts the sequence (a restarted producer counts from 1).
            self.apply_full(header, data);
        } else {
            let Some(last) = self.map_seq else {
                self.resync_wanted = true;
                return Ok(MapOutcome::NoMapYet);
            };
            if seq <= last {
                self.count_rejection(REJECT_SEQ_REGRESSION);
                return Err(REJECT_SEQ_REGRESSION);
            }
            if seq > last + 1 {
                self.count_rejection(REJECT_SEQ_GAP);
                self.resync_wanted = true;
                outcome = MapOutcome::AppliedAfterGap;
            }
            self.apply_patch(header, data);
        }
        if self.planner.is_some() {
            self.map_seq = Some(seq);
            self.dirty = true;
            // Latency is measured from patches once planning has begun (a
            // full map, or a patch that waited for the first full build,
            // measures start-up, not replanning).
            if header.kind == MAP_KIND_PATCH && self.replans > 0 {
                self.trigger.get_or_insert(trigger);
            }
        }
        Ok(outcome)
    }

    fn apply_full(&mut self, header: &MapHeader, data: &[f32]) {
        let (rows, cols) = (header.rows as usize, header.cols as usize);
        if let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) {
            dem.elevations_m_mut().copy_from_slice(data);
            // Same grid (checked): set_map cannot fail on it.
            let _ = planner.set_map(dem);
            return;
        }
        let dem = match Dem::new(rows, cols, header.resolution_m, data.to_vec()) {
            Ok(dem) => dem,
            Err(e) => {
                self.unplannable = Some(Unplannable(format!("map {rows}x{cols}: {e}")));
                return;
            }
        };
        let (Some(start), Some(goal)) = (
            dem.nearest_cell(self.rover_m[0], self.rover_m[1]),
            dem.nearest_cell(self.goal_m[0], self.goal_m[1]),
        ) else {
            self.unplannable = Some(Unplannable(format!(
                "start ({}, {}) m or goal ({}, {}) m is outside the {rows}x{cols} map",
                self.rover_m[0], self.rover_m[1], self.goal_m[0], self.goal_m[1]
            )));
            return;
        };
        match IncrementalPlanner::new(
            &dem,
            self.traversability.clone(),
            self.cost_model,
            self.config,
            start,
            goal,
            None,
        ) {
            Ok(planner) => {
                self.planner = Some(planner);
                self.dem = Some(dem);
            }
            Err(e) => self.unplannable = Some(Unplannable(e.to_string())),
        }
    }

    fn apply_patch(&mut self, header: &MapHeader, data: &[f32]) {
        let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) else {
            return;
        };
        let patch = ElevationPatch {
            row0: header.origin_row as usize,
            col0: header.origin_col as usize,
            rows: header.rows as usize,
            cols: header.cols as usize,
            elevations_m: data,
        };
        // Checked against the grid above: apply_patch cannot refuse it.
        let _ = planner.apply_patch(dem, &patch);
    }

    /// The newest rover state; a replan is due when the rover changed cell.
    pub fn on_state(&mut self, state: &RoverState) {
        if !(state.x_m.is_finite() && state.y_m.is_finite()) {
            return;
        }
        self.rover_m = [state.x_m, state.y_m];
        self.state_seq = state.stamp.seq;
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref())
            && dem.nearest_cell(state.x_m, state.y_m) != Some(planner.start())
        {
            self.dirty = true;
        }
    }

    /// The newest slip estimate: a confident one selects the window's curve.
    pub fn on_estimate(&mut self, estimate: &SlipEstimate) {
        let curves = self.traversability.curves.len();
        let curve = usize::try_from(estimate.selected_curve)
            .ok()
            .filter(|&k| k < curves && estimate.status == ESTIMATE_CONFIDENT);
        self.estimate_seq = estimate.stamp.seq;
        if curve != self.curve {
            self.curve = curve;
            self.dirty = true;
        }
    }

    /// A goal request; Err when it is not on the map.
    pub fn on_goal(&mut self, goal: &Goal) -> Result<(), usize> {
        let on_map = self
            .dem
            .as_ref()
            .is_none_or(|dem| dem.nearest_cell(goal.x_m, goal.y_m).is_some());
        if !(goal.x_m.is_finite() && goal.y_m.is_finite() && on_map) {
            self.count_rejection(REJECT_GOAL_INVALID);
            return Err(REJECT_GOAL_INVALID);
        }
        self.goal_m = [goal.x_m, goal.y_m];
        self.goal_seq = goal.stamp.seq;
        self.dirty = true;
        Ok(())
    }

    /// Applies the start, window and goal, replans if anything changed, and
    /// returns the plan to publish.
    pub fn replan(&mut self) -> Option<PlanOutput> {
        if !self.dirty {
            return None;
        }
        let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) else {
            return None;
        };
        self.dirty = false;
        let rover_cell = dem.nearest_cell(self.rover_m[0], self.rover_m[1]);
        let goal_cell = dem.nearest_cell(self.goal_m[0], self.goal_m[1]);
        let (Some(start), Some(goal)) = (rover_cell, goal_cell) else {
            return Some(self.output(PLAN_NO_PATH, 0, f64::INFINITY));
        };
        // Both inside the map (nearest_cell): neither call can refuse.
        let _ = planner.set_start(start);
        if planner.goal() != goal {
            let _ = planner.set_goal(goal);
        }
        let window = self.curve.map(|curve| TransientWindow {
            centre_m: dem.cell_centre_m(start.0, start.1),
            radius_m: self.traversability.cost.transient_radius_m,
            curve,
        });
        if planner.window() != window.as_ref() {
            let _ = planner.set_window(dem, window);
        }
        self.replans += 1;
        let (status, expansions, cost) = match planner.replan() {
            Ok(report) => {
                let status = match report.status {
                    ReplanStatus::Replaced | ReplanStatus::Kept => PLAN_VALID,
                    ReplanStatus::NoPath => PLAN_NO_PATH,
                    ReplanStatus::Exhausted { .. } => {
                        // Not settled: go on next time.
                        self.dirty = true;
                        let valid = if planner.published_path().is_empty() {
                            0
                        } else {
                            PLAN_VALID
                        };
                        PLAN_BUDGET_EXHAUSTED | valid
                    }
                };
                (status, report.expansions, report.published_cost)
            }
            Err(_) => {
                let valid = if planner.published_path().is_empty() {
                    0
                } else {
                    PLAN_VALID
                };
                (PLAN_BUDGET_EXHAUSTED | valid, 0, f64::INFINITY)
            }
        };
        Some(self.output(status, expansions, cost))
    }

    /// The header of the current plan (stamp and cycle time left to the caller).
    fn output(&mut self, status: u32, expansions: usize, cost: f64) -> PlanOutput {
        let trigger = self.trigger.take().unwrap_or_default();
        let mut header = PlanHeader {
            stamp: Stamp::new(0, 0, NO_SIM_TIME),
            status,
            waypoint_count: 0,
            goal_x_m: self.goal_m[0],
            goal_y_m: self.goal_m[1],
            cost,
            length_m: 0.0,
            slip_mean: f64::NAN,
            slip_max: f64::NAN,
            slip_std: f64::NAN,
            map_seq: self.map_seq.unwrap_or(0),
            estimate_seq: self.estimate_seq,
            state_seq: self.state_seq,
            goal_seq: self.goal_seq,
            trigger_map_ns: trigger.map_ns,
            trigger_received_ns: trigger.received_ns,
            trigger_queued_ns: trigger.queued_ns,
            cycle_ns: 0,
            expansions: expansions as u64,
            replan_count: self.replans,
            selected_curve: self.curve.and_then(|k| i32::try_from(k).ok()).unwrap_or(-1),
            cost_model: match self.cost_model {
                CostModel::Proposed => 0,
                CostModel::Classical => 1,
            },
        };
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) {
            let path = planner.published_path();
            if status & PLAN_VALID != 0 {
                let cells = path.iter().map(|&i| planner.cell_of(i));
                let (slip, length_m) = expected_slip_of_path(dem, &self.traversability, cells);
                header.waypoint_count = u32::try_from(path.len()).unwrap_or(u32::MAX);
                header.length_m = length_m;
                header.slip_mean = slip.mean;
                header.slip_max = slip.max;
                header.slip_std = slip.std;
            }
        } else {
            header.status |= PLAN_WAITING;
        }
        PlanOutput { header }
    }

    /// Waypoint `i` of the published path (0 = the rover's cell).
    pub fn waypoint(&self, i: usize) -> Waypoint {
        let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) else {
            return Waypoint {
                x_m: 0.0,
                y_m: 0.0,
                row: 0,
                col: 0,
            };
        };
        let path = planner.published_path();
        let (row, col) = path.get(i).map_or((0, 0), |&c| planner.cell_of(c));
        let [x, y] = dem.cell_centre_m(row, col);
        // Grid indices fit u32 (terrain::MAX_CELLS).
        Waypoint {
            x_m: x as f32,
            y_m: y as f32,
            row: row as u32,
            col: col as u32,
        }
    }
}

/// Runs the planner role until SIGINT or SIGTERM.
pub fn run(options: &PlannerOptions, until: &RunUntil) -> Result<(), RoleError> {
    init_logging();
    until.arm();
    let endpoint = &options.endpoint;
    let node = endpoint.node("slipnav-planner")?;
    let maps: SliceReceiver<f32, MapHeader> =
        SliceReceiver::open(&node, endpoint, service::TERRAIN_MAP, MAP_QOS)?;
    let states: Receiver<RoverState> = Receiver::open(&node, endpoint, service::ROVER_STATE, STATE_QOS)?;
    let estimates: Receiver<SlipEstimate> =
        Receiver::open(&node, endpoint, service::SLIP_ESTIMATE, ESTIMATE_QOS)?;
    let goals: Receiver<Goal> = Receiver::open(&node, endpoint, service::PLANNER_GOAL, GOAL_QOS)?;
    let plans: SliceSender<Waypoint, PlanHeader> = SliceSender::open(
        &node,
        endpoint,
        service::PLANNER_PLAN,
        PLAN_QOS,
        PLAN_INITIAL_WAYPOINTS,
    )?;
    let waitset = waitset()?;
    let attach = |listener| {
        waitset
            .attach_notification(listener)
            .map_err(|e| IpcError::new("attach", e))
    };
    let _guards = [
        attach(maps.listener())?,
        attach(states.listener())?,
        attach(estimates.listener())?,
        attach(goals.listener())?,
    ];
    let mut core = PlannerCore::new(options);
    let started_ns = monotonic_ns();
    let mut busy_until_ns = started_ns;
    let mut last_resync_ns = 0u64;
    let mut sim_time_s = NO_SIM_TIME;
    loop {
        if !wait_once(&waitset, Duration::from_millis(100))? || until.expired(started_ns) {
            break;
        }
        let received_ns = monotonic_ns();
        let _ = (maps.events(), states.events(), estimates.events(), goals.events());
        // Every map message in order (bounded by the subscriber's buffer).
        for _ in 0..4 * MAP_QOS.buffer {
            let taken = maps.receive_with(|header, data| {
                let waited_from = header.stamp.monotonic_ns.max(busy_until_ns.min(received_ns));
                let trigger = Trigger {
                    map_ns: header.stamp.monotonic_ns,
                    received_ns,
                    queued_ns: waited_from.saturating_sub(header.stamp.monotonic_ns),
                };
                let _ = core.on_map(header, data, trigger);
            })?;
            if !taken {
                break;
            }
        }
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
            core.on_state(&state);
        }
        if let Some(estimate) = newest(&estimates)? {
            core.on_estimate(&estimate);
        }
        while let Some(goal) = goals.receive()? {
            let _ = core.on_goal(&goal);
        }
        if let Some(mut output) = core.replan() {
            let count = output.header.waypoint_count as usize;
            output.header.stamp = plans.stamps.next(sim_time_s);
            output.header.cycle_ns = output.header.stamp.monotonic_ns.saturating_sub(received_ns);
            plans.send_with(output.header, count, |i| core.waypoint(i))?;
        }
        busy_until_ns = monotonic_ns();
    }
    Ok(())
}

/// The newest queued message, older ones dropped (bounded by the buffer).
pub(super) fn newest<T: std::fmt::Debug + iceoryx2::prelude::ZeroCopySend + Copy + 'static>(
    receiver: &Receiver<T>,
) -> Result<Option<T>, IpcError> {
    let mut last = None;
    for _ in 0..256 {
        match receiver.receive()? {
            Some(message) => last = Some(message),
            None => break,
        }
    }
    Ok(last)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Profile;
    use slipnav_interfaces::{MAP_KIND_FULL, MAP_KIND_PATCH};

    const ROWS: usize = 30;
    const COLS: usize = 40;

    fn core() -> PlannerCore {
        let profile = Profile::builtin().unwrap();
        PlannerCore::new(&PlannerOptions {
            endpoint: Endpoint::default(),
            traversability: profile.traversability,
            cost_model: CostModel::Proposed,
            config: profile.planner,
            goal_m: [3.5, 2.5],
            start_m: [0.5, 0.5],
        })
    }

    fn header(kind: u32, seq: u64, rect: (u32, u32, u32, u32), data: &[f32]) -> MapHeader {
        let mut h = MapHeader {
            stamp: Stamp::new(seq, 0, NO_SIM_TIME),
            kind,
            origin_row: rect.0,
            origin_col: rect.1,
            rows: rect.2,
            cols: rect.3,
            map_rows: ROWS as u32,
            map_cols: COLS as u32,
            reserved: 0,
            resolution_m: 0.1,
            checksum: 0,
        };
        h.checksum = map_checksum(&h, data.iter().copied());
        h
    }

    fn with_map() -> PlannerCore {
        let mut core = core();
        let flat = vec![0.0f32; ROWS * COLS];
        let h = header(MAP_KIND_FULL, 1, (0, 0, ROWS as u32, COLS as u32), &flat);
        assert_eq!(core.on_map(&h, &flat, Trigger::default()), Ok(MapOutcome::Applied));
        let plan = core.replan().expect("a first plan");
        assert_ne!(plan.header.status & PLAN_VALID, 0);
        core
    }

    fn snapshot(core: &PlannerCore) -> (Vec<f32>, Vec<f32>) {
        (
            core.dem.as_ref().unwrap().elevations_m().to_vec(),
            core.planner.as_ref().unwrap().edge_costs().to_vec(),
        )
    }

    #[test]
    fn a_patch_that_does_not_match_its_slice_is_refused_counted_and_not_applied() {
        let mut core = with_map();
        let before = snapshot(&core);
        let bump = vec![0.05f32; 16];
        // The header says 5 x 4 cells, the slice has 16.
        let mut h = header(MAP_KIND_PATCH, 2, (10, 10, 5, 4), &bump);
        h.checksum = map_checksum(&h, bump.iter().copied());
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Err(REJECT_MAP_SLICE_MISMATCH));
        assert_eq!(core.rejected()[REJECT_MAP_SLICE_MISMATCH], 1);
        assert_eq!(snapshot(&core), before);
        assert!(core.replan().is_none(), "nothing changed, nothing to replan");
    }

    #[test]
    fn a_patch_outside_the_map_is_refused_counted_and_not_applied() {
        let mut core = with_map();
        let before = snapshot(&core);
        let bump = vec![0.05f32; 16];
        let h = header(MAP_KIND_PATCH, 2, (ROWS as u32 - 2, 10, 4, 4), &bump);
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Err(REJECT_MAP_PATCH_OUTSIDE));
        // Offsets that would overflow are outside too, not a panic.
        let h = header(MAP_KIND_PATCH, 2, (u32::MAX, u32::MAX, 4, 4), &bump);
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Err(REJECT_MAP_PATCH_OUTSIDE));
        assert_eq!(core.rejected()[REJECT_MAP_PATCH_OUTSIDE], 2);
        assert_eq!(snapshot(&core), before);
    }

    #[test]
    fn a_corrupted_patch_fails_its_checksum_and_a_good_one_is_applied() {
        let mut core = with_map();
        let before = snapshot(&core);
        let bump = vec![0.05f32; 16];
        let mut h = header(MAP_KIND_PATCH, 2, (10, 10, 4, 4), &bump);
        h.checksum ^= 1;
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Err(REJECT_MAP_CHECKSUM));
        assert_eq!(snapshot(&core), before);
        let h = header(MAP_KIND_PATCH, 2, (10, 10, 4, 4), &bump);
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Ok(MapOutcome::Applied));
        let (z, _) = snapshot(&core);
        assert_eq!(z[10 * COLS + 10], 0.05);
        assert!(core.replan().is_some());
    }

    #[test]
    fn an_old_patch_is_refused_and_a_lost_one_asks_for_a_full_map() {
        let mut core = with_map();
        let _ = core.take_resync_request();
        let bump = vec![0.02f32; 4];
        let h = header(MAP_KIND_PATCH, 3, (5, 5, 2, 2), &bump);
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Ok(MapOutcome::AppliedAfterGap));
        assert_eq!(core.rejected()[REJECT_SEQ_GAP], 1);
        assert!(core.take_resync_request());
        let h = header(MAP_KIND_PATCH, 3, (5, 5, 2, 2), &bump);
        assert_eq!(core.on_map(&h, &bump, Trigger::default()), Err(REJECT_SEQ_REGRESSION));
    }

    #[test]
    fn a_map_of_another_size_is_refused() {
        let mut core = with_map();
        let before = snapshot(&core);
        let other = vec![0.0f32; 10 * 10];
        let mut h = header(MAP_KIND_FULL, 9, (0, 0, 10, 10), &other);
        h.map_rows = 10;
        h.map_cols = 10;
        h.checksum = map_checksum(&h, other.iter().copied());
        assert_eq!(core.on_map(&h, &other, Trigger::default()), Err(REJECT_MAP_DIMENSIONS));
        assert_eq!(snapshot(&core), before);
    }

    #[test]
    fn a_confident_estimate_puts_its_curve_in_the_window_and_an_unconfident_one_takes_it_out() {
        let mut core = with_map();
        let estimate = |curve: i32, status: u32| SlipEstimate {
            selected_curve: curve,
            status,
            ..SlipEstimate::default()
        };
        core.on_estimate(&estimate(2, ESTIMATE_CONFIDENT));
        let plan = core.replan().expect("the curve changed");
        assert_eq!(plan.header.selected_curve, 2);
        assert_eq!(core.planner().unwrap().window().map(|w| w.curve), Some(2));
        core.on_estimate(&estimate(2, slipnav_interfaces::ESTIMATE_NONE_TOO_NOISY));
        let plan = core.replan().expect("the window went away");
        assert_eq!(plan.header.selected_curve, -1);
        assert!(core.planner().unwrap().window().is_none());
        // An index beyond the curve set is not a curve.
        core.on_estimate(&estimate(99, ESTIMATE_CONFIDENT));
        assert!(core.replan().is_none());
    }
}
