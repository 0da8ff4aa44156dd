//! [`PlannerCore`]: the planner role's state and its reactions to each
//! input (the folder's module doc lists the checks and degraded modes).

use super::input::{PlanOutput, PlannerInput, Unplannable};
use super::options::{FaultRules, PlannerOptions};
use crate::model::{CostModel, Traversability};
use crate::plan::budget::PlannerConfig;
use crate::plan::{ElevationPatch, IncrementalPlanner, ReplanStatus, TransientWindow, expected_slip_of_path};
use crate::terrain::Dem;
use slipnav_interfaces::{
    ESTIMATE_CONFIDENT, ESTIMATE_NONE_TOO_NOISY, ESTIMATE_NONE_TOO_SHORT, Goal, MAP_KIND_FULL,
    MAP_KIND_PATCH, MAX_REJECT_REASONS, MapHeader, NO_PATH_GOAL_OFF_MAP, NO_PATH_GOAL_UNTRAVERSABLE,
    NO_PATH_NONE, NO_PATH_START_OFF_MAP, NO_PATH_START_UNTRAVERSABLE, NO_PATH_UNREACHABLE, NO_SIM_TIME,
    PLAN_BUDGET_EXHAUSTED, PLAN_DEGRADED, PLAN_HOLD, PLAN_NO_PATH, PLAN_STALE, PLAN_TRUNCATED, PLAN_VALID,
    PLAN_WAITING, PlanHeader, REJECT_ESTIMATE_INVALID, REJECT_GOAL_INVALID, REJECT_GOAL_OUTSIDE,
    REJECT_GOAL_UNTRAVERSABLE, REJECT_MAP_CHECKSUM, REJECT_MAP_DIMENSIONS, REJECT_MAP_NON_FINITE,
    REJECT_MAP_PATCH_OUTSIDE, REJECT_MAP_RESOLUTION, REJECT_MAP_SLICE_MISMATCH, REJECT_SEQ_GAP,
    REJECT_SEQ_REGRESSION, REJECT_STAMP_IN_FUTURE, REJECT_STAMP_TOO_OLD, REJECT_WIRE_VERSION, ROLE_ESTIMATOR,
    ROLE_MAP_PRODUCER, RoverState, SlipEstimate, Stamp, WIRE_VERSION, Waypoint, cell_digest, map_checksum,
    map_digest,
};

/// The latency bookkeeping of the patch that triggered a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Trigger {
    map_ns: u64,
    received_ns: u64,
    queued_ns: u64,
}

/// Last sequence numbers per publisher (a few publishers share a stream).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SeqTable {
    slots: [(u128, u64, u64); 4],
    used: u64,
}

impl SeqTable {
    /// Sequence number last accepted from `origin`.
    fn last(&self, origin: u128) -> Option<u64> {
        self.slots.iter().find(|s| s.0 == origin && s.2 > 0).map(|s| s.1)
    }

    fn set(&mut self, origin: u128, seq: u64) {
        self.used += 1;
        let slot = match self.slots.iter().position(|s| s.0 == origin && s.2 > 0) {
            Some(i) => i,
            // Replace the least recently used slot.
            None => (0..self.slots.len())
                .min_by_key(|&i| self.slots[i].2)
                .unwrap_or(0),
        };
        self.slots[slot] = (origin, seq, self.used);
    }
}

/// The planner role without IPC and clock.
#[derive(Debug)]
pub struct PlannerCore {
    pub(super) traversability: Traversability,
    pub(super) cost_model: CostModel,
    pub(super) config: PlannerConfig,
    pub(super) rules: FaultRules,
    pub(super) dem: Option<Dem>,
    pub(super) planner: Option<IncrementalPlanner>,
    pub(super) goal_m: [f64; 2],
    pub(super) goal_seq: u64,
    /// Publisher of the goal planned to (0: the options' goal).
    pub(super) goal_origin: u128,
    pub(super) goal_seqs: SeqTable,
    /// The last refused goal: publisher, sequence number, position, reason.
    pub(super) refused_goal: Option<(u128, u64, [f64; 2], usize)>,
    /// `NO_PATH_*` of the last plan.
    pub(super) no_path_reason: u32,
    /// Per cell: its elevation came in a patch (true terrain), so a full
    /// map never overwrites it. Sized at the first build.
    pub(super) observed: Vec<bool>,
    pub(super) observed_count: u64,
    /// Room for one rectangle of the map (a full map's difference), reserved at the first build.
    pub(super) scratch: Vec<f32>,
    /// `map_digest` of the map, kept up to date patch by patch.
    pub(super) digest: u64,
    /// Full builds of the edge table by this core (the first included).
    pub(super) builds: u64,
    pub(super) rover_m: [f64; 2],
    pub(super) state_seq: u64,
    /// Curve of the newest confident estimate and when it came.
    pub(super) estimate_curve: Option<usize>,
    pub(super) estimate_at_ns: u64,
    /// Curve in use in the window.
    pub(super) curve: Option<usize>,
    pub(super) estimate_seq: u64,
    pub(super) map_seqs: SeqTable,
    pub(super) estimate_seqs: SeqTable,
    /// Newest map sequence number applied (for the plan header).
    pub(super) map_seq: u64,
    pub(super) map_alive_ns: u64,
    pub(super) estimator_alive_ns: u64,
    pub(super) started_ns: Option<u64>,
    pub(super) rejected_estimates_in_row: u32,
    pub(super) mismatch_since_s: Option<f64>,
    pub(super) mismatch_clear_since_s: Option<f64>,
    pub(super) mismatch: bool,
    /// Something changed since the last replan (or the last one did not settle).
    pub(super) dirty: bool,
    /// The last plan is to be published again (a goal was refused).
    pub(super) republish_wanted: bool,
    pub(super) trigger: Option<Trigger>,
    pub(super) resync_wanted: bool,
    pub(super) rejected: [u64; MAX_REJECT_REASONS],
    pub(super) replans: u64,
    pub(super) unplannable: Option<Unplannable>,
    /// The base status of the last plan (valid, no path, exhausted) and its cost.
    pub(super) last_status: u32,
    pub(super) last_cost: f64,
    pub(super) last_flags: u32,
    pub(super) last_publish_ns: u64,
}

impl PlannerCore {
    /// A core with no map yet, heading for `options.goal_m` from `options.start_m`.
    pub fn new(options: &PlannerOptions) -> Self {
        Self {
            traversability: options.traversability.clone(),
            cost_model: options.cost_model,
            config: options.config,
            rules: options.rules,
            dem: None,
            planner: None,
            goal_m: options.goal_m,
            goal_seq: 0,
            goal_origin: 0,
            goal_seqs: SeqTable::default(),
            refused_goal: None,
            no_path_reason: NO_PATH_NONE,
            observed: Vec::new(),
            observed_count: 0,
            scratch: Vec::new(),
            digest: 0,
            builds: 0,
            rover_m: options.start_m,
            state_seq: 0,
            estimate_curve: None,
            estimate_at_ns: 0,
            curve: None,
            estimate_seq: 0,
            map_seqs: SeqTable::default(),
            estimate_seqs: SeqTable::default(),
            map_seq: 0,
            map_alive_ns: 0,
            estimator_alive_ns: 0,
            started_ns: None,
            rejected_estimates_in_row: 0,
            mismatch_since_s: None,
            mismatch_clear_since_s: None,
            mismatch: false,
            dirty: false,
            republish_wanted: false,
            trigger: None,
            // The loop asks for a map while it has none.
            resync_wanted: false,
            rejected: [0; MAX_REJECT_REASONS],
            replans: 0,
            unplannable: None,
            last_status: 0,
            last_cost: f64::INFINITY,
            last_flags: 0,
            last_publish_ns: 0,
        }
    }

    /// Rejected inputs so far, by `REJECT_*` reason.
    pub fn rejected(&self) -> &[u64; MAX_REJECT_REASONS] {
        &self.rejected
    }

    fn count_rejection(&mut self, reason: usize) {
        if let Some(count) = self.rejected.get_mut(reason) {
            *count += 1;
        }
    }

    /// True once, after something asked for a full map.
    pub fn take_resync_request(&mut self) -> bool {
        std::mem::take(&mut self.resync_wanted)
    }

    /// True once a map has been applied.
    pub fn has_map(&self) -> bool {
        self.planner.is_some()
    }

    /// Why the last full map could not be planned on, once.
    pub fn take_unplannable(&mut self) -> Option<Unplannable> {
        self.unplannable.take()
    }

    /// The search, once a full map has built it (for inspection).
    pub fn planner(&self) -> Option<&IncrementalPlanner> {
        self.planner.as_ref()
    }

    /// True while model mismatch holds.
    pub fn in_mismatch(&self) -> bool {
        self.mismatch
    }

    /// Status bits of the last plan, flags included.
    pub fn mode(&self) -> u32 {
        self.last_status | self.last_flags
    }

    /// The planner's map, once a full map has built it.
    pub fn map(&self) -> Option<&Dem> {
        self.dem.as_ref()
    }

    /// True when cell `(row, col)` came in a patch (observed true terrain).
    pub fn is_observed(&self, row: usize, col: usize) -> bool {
        self.dem
            .as_ref()
            .and_then(|dem| self.observed.get(row * dem.cols() + col))
            .copied()
            .unwrap_or(false)
    }

    /// Cells observed in patches so far.
    pub fn observed_cells(&self) -> u64 {
        self.observed_count
    }

    /// `slipnav_interfaces::map_digest` of the map (0 before the first map).
    pub fn map_digest(&self) -> u64 {
        self.digest
    }

    /// Times every edge of the map was recomputed: the first build, and
    /// each change the search could not apply incrementally.
    pub fn map_rebuilds(&self) -> u64 {
        self.builds + self.planner.as_ref().map_or(0, |p| p.full_replans() as u64)
    }

    /// Takes in one input; `Ok(Some(plan))` when a plan is to be published,
    /// `Err(reason)` when the input was refused (counted, nothing applied).
    pub fn step(&mut self, input: &PlannerInput<'_>) -> Result<Option<PlanOutput>, usize> {
        match input {
            PlannerInput::Map {
                origin,
                header,
                data,
                received_ns,
                queued_ns,
            } => self
                .on_map(*origin, header, data, *received_ns, *queued_ns)
                .map(|()| None),
            PlannerInput::State { state, .. } => {
                self.on_state(state);
                Ok(None)
            }
            PlannerInput::Estimate {
                origin,
                estimate,
                received_ns,
            } => self.on_estimate(*origin, estimate, *received_ns).map(|()| None),
            PlannerInput::Goal {
                origin,
                goal,
                received_ns,
            } => self.on_goal(*origin, goal, *received_ns).map(|()| None),
            PlannerInput::PeerAlive { role, received_ns } => {
                match *role {
                    ROLE_MAP_PRODUCER => self.map_alive_ns = self.map_alive_ns.max(*received_ns),
                    ROLE_ESTIMATOR => self.estimator_alive_ns = self.estimator_alive_ns.max(*received_ns),
                    _ => {}
                }
                Ok(None)
            }
            PlannerInput::Decide { now_ns } => Ok(self.decide(*now_ns)),
        }
    }

    /// Checks a stamp against the planner's clock.
    fn check_stamp(&self, stamp: &Stamp, received_ns: u64, max_age_ns: u64) -> Result<(), usize> {
        if stamp.version != WIRE_VERSION {
            return Err(REJECT_WIRE_VERSION);
        }
        if stamp.monotonic_ns > received_ns.saturating_add(self.rules.future_tolerance_ns) {
            return Err(REJECT_STAMP_IN_FUTURE);
        }
        if received_ns.saturating_sub(stamp.monotonic_ns) > max_age_ns {
            return Err(REJECT_STAMP_TOO_OLD);
        }
        Ok(())
    }

    /// Checks a map message against itself and the planner's grid.
    fn check_map(&self, header: &MapHeader, data: &[f32], received_ns: u64) -> Result<(), usize> {
        self.check_stamp(&header.stamp, received_ns, self.rules.map_deadline_ns)?;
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
        let bad = |z: &f32| z.is_infinite() || (header.kind == MAP_KIND_PATCH && z.is_nan());
        if data.iter().any(bad) {
            return Err(REJECT_MAP_NON_FINITE);
        }
        if map_checksum(header, data.iter().copied()) != header.checksum {
            return Err(REJECT_MAP_CHECKSUM);
        }
        Ok(())
    }

    fn on_map(
        &mut self,
        origin: u128,
        header: &MapHeader,
        data: &[f32],
        received_ns: u64,
        queued_ns: u64,
    ) -> Result<(), usize> {
        if let Err(reason) = self.check_map(header, data, received_ns) {
            self.count_rejection(reason);
            return Err(reason);
        }
        let seq = header.stamp.seq;
        if header.kind == MAP_KIND_FULL {
            // A full map restarts the sequence (a restarted producer counts from 1).
            self.apply_full(header, data);
        } else {
            if self.planner.is_none() {
                self.resync_wanted = true;
                return Ok(());
            }
            match self.map_seqs.last(origin) {
                Some(last) if seq <= last => {
                    self.count_rejection(REJECT_SEQ_REGRESSION);
                    return Err(REJECT_SEQ_REGRESSION);
                }
                Some(last) if seq > last + 1 => {
                    self.count_rejection(REJECT_SEQ_GAP);
                    self.resync_wanted = true;
                }
                // A patch from a publisher never seen with a full map: its
                // earlier messages may be lost.
                None => self.resync_wanted = true,
                Some(_) => {}
            }
            self.apply_patch(header, data);
        }
        self.map_seqs.set(origin, seq);
        self.map_alive_ns = self.map_alive_ns.max(received_ns);
        if self.planner.is_some() {
            self.map_seq = seq;
            self.dirty = true;
            // Latency is measured from patches once planning has begun (a
            // full map, or a patch that waited for the first full build,
            // measures start-up, not replanning).
            if header.kind == MAP_KIND_PATCH && self.replans > 0 {
                self.trigger.get_or_insert(Trigger {
                    map_ns: header.stamp.monotonic_ns,
                    received_ns,
                    queued_ns,
                });
            }
        }
        Ok(())
    }

    /// A full map: the first builds the planner; later ones change only
    /// the cells not observed in patches (an observation is replaced only
    /// by a newer observation, never by a prior: a restarted producer that
    /// sends its prior loses nothing here), applied as one patch over the
    /// rectangle that holds every difference, so a resent map costs an
    /// incremental repair of what changed, not a rebuild.
    fn apply_full(&mut self, header: &MapHeader, data: &[f32]) {
        let (rows, cols) = (header.rows as usize, header.cols as usize);
        if let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) {
            let mut bounds: Option<(usize, usize, usize, usize)> = None;
            for (i, (old, new)) in dem.elevations_m().iter().zip(data).enumerate() {
                if self.observed[i] || old.to_bits() == new.to_bits() {
                    continue;
                }
                let (r, c) = (i / cols, i % cols);
                bounds = Some(match bounds {
                    None => (r, r, c, c),
                    Some((r0, r1, c0, c1)) => (r0.min(r), r1.max(r), c0.min(c), c1.max(c)),
                });
            }
            let Some((r0, r1, c0, c1)) = bounds else {
                return;
            };
            self.scratch.clear();
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let i = r * cols + c;
                    let old = dem.elevations_m()[i];
                    let new = if self.observed[i] { old } else { data[i] };
                    self.digest = self
                        .digest
                        .wrapping_sub(cell_digest(i as u64, old))
                        .wrapping_add(cell_digest(i as u64, new));
                    // Within the capacity reserved at the build (one map).
                    self.scratch.push(new);
                }
            }
            let patch = ElevationPatch {
                row0: r0,
                col0: c0,
                rows: r1 - r0 + 1,
                cols: c1 - c0 + 1,
                elevations_m: &self.scratch,
            };
            // Inside the grid (checked): apply_patch cannot refuse it.
            let _ = planner.apply_patch(dem, &patch);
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
                let cells = dem.cell_count();
                self.observed = vec![false; cells];
                self.observed_count = 0;
                self.scratch = Vec::with_capacity(cells);
                self.digest = map_digest(dem.elevations_m().iter().copied());
                self.builds += 1;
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
        let (row0, col0) = (header.origin_row as usize, header.origin_col as usize);
        let (rows, cols) = (header.rows as usize, header.cols as usize);
        let map_cols = dem.cols();
        for r in 0..rows {
            for c in 0..cols {
                let i = (row0 + r) * map_cols + col0 + c;
                let new = data[r * cols + c];
                self.digest = self
                    .digest
                    .wrapping_sub(cell_digest(i as u64, dem.elevations_m()[i]))
                    .wrapping_add(cell_digest(i as u64, new));
                if !self.observed[i] {
                    self.observed[i] = true;
                    self.observed_count += 1;
                }
            }
        }
        let patch = ElevationPatch {
            row0,
            col0,
            rows,
            cols,
            elevations_m: data,
        };
        // Checked against the grid above: apply_patch cannot refuse it.
        let _ = planner.apply_patch(dem, &patch);
    }

    /// The newest rover state; a replan is due when the rover changed cell.
    fn on_state(&mut self, state: &RoverState) {
        if !(state.x_m.is_finite() && state.y_m.is_finite()) {
            return;
        }
        self.rover_m = [state.x_m, state.y_m];
        self.state_seq = state.stamp.seq;
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref())
            && dem.nearest_cell(state.x_m, state.y_m) != Some(planner.start().pair())
        {
            self.dirty = true;
        }
    }

    fn check_estimate(&self, origin: u128, e: &SlipEstimate, received_ns: u64) -> Result<(), usize> {
        self.check_stamp(&e.stamp, received_ns, self.rules.estimate_deadline_ns)?;
        if self
            .estimate_seqs
            .last(origin)
            .is_some_and(|last| e.stamp.seq <= last)
        {
            return Err(REJECT_SEQ_REGRESSION);
        }
        let curves = self.traversability.curves().len() as i64;
        let known_status = [
            ESTIMATE_NONE_TOO_SHORT,
            ESTIMATE_NONE_TOO_NOISY,
            ESTIMATE_CONFIDENT,
        ]
        .contains(&e.status);
        let curve_ok = (-1..curves).contains(&i64::from(e.selected_curve));
        let confidence_ok = (0.0..=1.0).contains(&e.confidence);
        let confident_ok = e.status != ESTIMATE_CONFIDENT
            || (e.selected_curve >= 0 && e.slip_rate_per_s.is_finite() && e.slip_ratio.is_finite());
        let residual_ok = !e.residual.is_infinite();
        if known_status && curve_ok && confidence_ok && confident_ok && residual_ok {
            Ok(())
        } else {
            Err(REJECT_ESTIMATE_INVALID)
        }
    }

    /// A slip estimate: a confident one selects the window's curve while fresh.
    fn on_estimate(&mut self, origin: u128, estimate: &SlipEstimate, received_ns: u64) -> Result<(), usize> {
        if let Err(reason) = self.check_estimate(origin, estimate, received_ns) {
            self.count_rejection(reason);
            self.rejected_estimates_in_row = self.rejected_estimates_in_row.saturating_add(1);
            return Err(reason);
        }
        self.rejected_estimates_in_row = 0;
        self.estimate_seqs.set(origin, estimate.stamp.seq);
        self.estimate_seq = estimate.stamp.seq;
        self.estimator_alive_ns = self.estimator_alive_ns.max(received_ns);
        self.estimate_curve = usize::try_from(estimate.selected_curve)
            .ok()
            .filter(|_| estimate.status == ESTIMATE_CONFIDENT);
        self.estimate_at_ns = received_ns;
        self.track_mismatch(estimate);
        Ok(())
    }

    /// Model mismatch with hysteresis in sim time.
    fn track_mismatch(&mut self, estimate: &SlipEstimate) {
        let t = estimate.stamp.sim_time_s;
        if !(t.is_finite() && estimate.residual.is_finite()) {
            return;
        }
        let above = estimate.residual.abs() > self.rules.mismatch_residual;
        if above {
            self.mismatch_clear_since_s = None;
            let since = *self.mismatch_since_s.get_or_insert(t);
            if !self.mismatch && t - since >= self.rules.mismatch_duration_s {
                self.set_mismatch(true);
            }
        } else {
            self.mismatch_since_s = None;
            let since = *self.mismatch_clear_since_s.get_or_insert(t);
            if self.mismatch && t - since >= self.rules.mismatch_duration_s {
                self.set_mismatch(false);
            }
        }
    }

    fn set_mismatch(&mut self, on: bool) {
        self.mismatch = on;
        self.dirty = true;
        let kappa = if on {
            self.rules.mismatch_risk_std
        } else {
            self.traversability.cost().risk_std
        };
        if let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_mut()) {
            let _ = planner.set_risk_std(dem, kappa);
        }
    }

    /// Checks a goal like a map message: wire version, stamp, sequence per
    /// publisher, finite, on the map, a cell some move enters.
    fn check_goal(&self, origin: u128, goal: &Goal, received_ns: u64) -> Result<(), usize> {
        self.check_stamp(&goal.stamp, received_ns, self.rules.goal_max_age_ns)?;
        if self
            .goal_seqs
            .last(origin)
            .is_some_and(|last| goal.stamp.seq <= last)
        {
            return Err(REJECT_SEQ_REGRESSION);
        }
        if !(goal.x_m.is_finite() && goal.y_m.is_finite()) {
            return Err(REJECT_GOAL_INVALID);
        }
        if let Some(dem) = self.dem.as_ref() {
            let cell = dem.nearest_cell(goal.x_m, goal.y_m).ok_or(REJECT_GOAL_OUTSIDE)?;
            if !self.has_entry(dem, cell) {
                return Err(REJECT_GOAL_UNTRAVERSABLE);
            }
        }
        Ok(())
    }

    /// A goal request; a refused one is counted and echoed in every plan
    /// (`refused_goal_*`), and the planner keeps its goal.
    fn on_goal(&mut self, origin: u128, goal: &Goal, received_ns: u64) -> Result<(), usize> {
        if let Err(reason) = self.check_goal(origin, goal, received_ns) {
            self.count_rejection(reason);
            self.refused_goal = Some((origin, goal.stamp.seq, [goal.x_m, goal.y_m], reason));
            // The refusal is news for the sender: the next decision republishes.
            self.republish_wanted = true;
            return Err(reason);
        }
        self.goal_seqs.set(origin, goal.stamp.seq);
        self.goal_m = [goal.x_m, goal.y_m];
        self.goal_seq = goal.stamp.seq;
        self.goal_origin = origin;
        self.dirty = true;
        Ok(())
    }

    /// True when some move out of `cell` exists, as the planner's edge costs say.
    fn has_exit(&self, dem: &Dem, (row, col): (usize, usize)) -> bool {
        self.planner
            .as_ref()
            .is_some_and(|planner| planner.has_exit(row * dem.cols() + col))
    }

    /// True when some move into `cell` exists (MODEL.md section 4), as the
    /// planner's current edge costs say.
    fn has_entry(&self, dem: &Dem, (row, col): (usize, usize)) -> bool {
        self.planner
            .as_ref()
            .is_some_and(|planner| planner.has_entry(row * dem.cols() + col))
    }

    /// Applies the start, window and goal, checks the deadlines, and replans
    /// if anything changed, or republishes when a flag changed or is due.
    fn decide(&mut self, now_ns: u64) -> Option<PlanOutput> {
        let started = *self.started_ns.get_or_insert(now_ns);
        let deadline_passed =
            |alive: u64, deadline: u64| now_ns.saturating_sub(alive.max(started)) > deadline;
        let stale = self.planner.is_some() && deadline_passed(self.map_alive_ns, self.rules.map_deadline_ns);
        let estimator_silent = deadline_passed(self.estimator_alive_ns, self.rules.estimate_deadline_ns);
        let distrusted = self.rejected_estimates_in_row >= self.rules.rejected_estimates_for_degraded;
        let fresh = now_ns.saturating_sub(self.estimate_at_ns) <= self.rules.estimate_deadline_ns;
        let curve = self.estimate_curve.filter(|_| fresh && !distrusted);
        if curve != self.curve {
            self.curve = curve;
            self.dirty = true;
        }
        let mut flags = 0;
        if stale {
            flags |= PLAN_STALE;
        }
        if estimator_silent || distrusted || self.mismatch {
            flags |= PLAN_DEGRADED;
        }
        self.planner.as_ref()?;
        let output = if self.dirty {
            self.replan()
        } else if flags != self.last_flags
            || std::mem::take(&mut self.republish_wanted)
            || (flags != 0 && now_ns.saturating_sub(self.last_publish_ns) >= self.rules.republish_ns)
        {
            // Nothing to replan: the last plan again, from where the rover is.
            Some(self.output(self.last_status, 0, self.last_cost))
        } else {
            None
        };
        self.last_flags = flags;
        self.republish_wanted = false;
        output.map(|mut plan| {
            plan.header.status |= flags;
            if stale {
                self.hold_at_observed_edge(&mut plan.header);
            }
            self.last_publish_ns = now_ns;
            plan
        })
    }

    /// No blind driving: while the map is stale, the path is cut at its
    /// first cell not observed in a patch (the rover's own cell counts as
    /// seen). A path observed to its end stays whole; one cut after the
    /// rover's cell is `PLAN_TRUNCATED` (follow, then hold); one with no
    /// observed cell ahead is `PLAN_HOLD` with no waypoints.
    fn hold_at_observed_edge(&self, header: &mut PlanHeader) {
        let (Some(dem), Some(planner)) = (self.dem.as_ref(), self.planner.as_ref()) else {
            return;
        };
        if header.status & PLAN_VALID == 0 {
            return;
        }
        let path =
            &planner.published_path()[..(header.waypoint_count as usize).min(planner.published_path().len())];
        let seen = 1 + path
            .iter()
            .skip(1)
            .take_while(|&&i| self.observed.get(i as usize).copied().unwrap_or(false))
            .count();
        if seen >= path.len() {
            return;
        }
        let _ = dem;
        if seen <= 1 {
            header.status = (header.status & !PLAN_VALID) | PLAN_HOLD;
            header.waypoint_count = 0;
        } else {
            header.status |= PLAN_TRUNCATED;
            header.waypoint_count = seen as u32;
        }
    }

    /// Applies the start, window and goal and replans.
    fn replan(&mut self) -> Option<PlanOutput> {
        let (Some(dem), Some(planner)) = (self.dem.as_mut(), self.planner.as_mut()) else {
            return None;
        };
        self.dirty = false;
        let rover_cell = dem.nearest_cell(self.rover_m[0], self.rover_m[1]);
        let goal_cell = dem.nearest_cell(self.goal_m[0], self.goal_m[1]);
        let (Some(start), Some(goal)) = (rover_cell, goal_cell) else {
            self.last_status = PLAN_NO_PATH;
            self.no_path_reason = if rover_cell.is_none() {
                NO_PATH_START_OFF_MAP
            } else {
                NO_PATH_GOAL_OFF_MAP
            };
            return Some(self.output(PLAN_NO_PATH, 0, f64::INFINITY));
        };
        // Both inside the map (nearest_cell): neither call can refuse.
        let _ = planner.set_start(start);
        if planner.goal().pair() != goal {
            let _ = planner.set_goal(goal);
        }
        let window = self.curve.map(|curve| TransientWindow {
            centre_m: dem.cell_centre_m(start.0, start.1),
            radius_m: self.traversability.cost().transient_radius_m,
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
        self.last_status = status;
        self.last_cost = cost;
        self.no_path_reason = NO_PATH_NONE;
        if status & PLAN_NO_PATH != 0
            && let Some(dem) = self.dem.as_ref()
        {
            self.no_path_reason = if !self.has_exit(dem, start) {
                NO_PATH_START_UNTRAVERSABLE
            } else if !self.has_entry(dem, goal) {
                NO_PATH_GOAL_UNTRAVERSABLE
            } else {
                NO_PATH_UNREACHABLE
            };
        }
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
            map_seq: self.map_seq,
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
            no_path_reason: if status & PLAN_NO_PATH != 0 {
                self.no_path_reason
            } else {
                NO_PATH_NONE
            },
            refused_goal_reason: 0,
            goal_publisher_hi: (self.goal_origin >> 64) as u64,
            goal_publisher_lo: self.goal_origin as u64,
            refused_goal_publisher_hi: 0,
            refused_goal_publisher_lo: 0,
            refused_goal_seq: 0,
            refused_goal_x_m: 0.0,
            refused_goal_y_m: 0.0,
            map_digest: self.digest,
            map_rebuilds: self.map_rebuilds(),
            observed_cells: self.observed_count,
        };
        if let Some((origin, seq, [x, y], reason)) = self.refused_goal {
            header.refused_goal_reason = reason as u32;
            header.refused_goal_publisher_hi = (origin >> 64) as u64;
            header.refused_goal_publisher_lo = origin as u64;
            header.refused_goal_seq = seq;
            header.refused_goal_x_m = x;
            header.refused_goal_y_m = y;
        }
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
            return Waypoint::default();
        };
        let path = planner.published_path();
        let (row, col) = path.get(i).map_or((0, 0), |&c| planner.cell_of(c).pair());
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
