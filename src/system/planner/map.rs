//! The planner core's map: a checked full map builds the planner or
//! updates the cells not observed, a checked patch is written in, and the
//! map's digest and observed cells follow cell by cell.

use super::PlannerCore;
use super::input::Unplannable;
use super::planner_core::{PATH_SLIPS_RESERVED, Trigger};
use super::rejection::Rejection;
use crate::plan::{ElevationPatch, IncrementalPlanner, PathSlips};
use crate::terrain::Dem;
use slipnav_interfaces::{MAP_KIND_FULL, MAP_KIND_PATCH, MapHeader, cell_digest, map_digest};

impl PlannerCore {
    pub(super) fn on_map(
        &mut self,
        origin: u128,
        header: &MapHeader,
        data: &[f32],
        received_ns: u64,
        queued_ns: u64,
    ) -> Result<(), Rejection> {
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
                    self.count_rejection(Rejection::SeqRegression);
                    return Err(Rejection::SeqRegression);
                }
                Some(last) if seq > last + 1 => {
                    self.count_rejection(Rejection::SeqGap);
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
    pub(super) fn apply_full(&mut self, header: &MapHeader, data: &[f32]) {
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
            self.path_slips.forget_around(r0, c0, patch.rows, patch.cols);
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
                self.path_slips = PathSlips::new(
                    PATH_SLIPS_RESERVED.min(cells),
                    self.traversability.rover(),
                    dem.resolution_m(),
                );
                self.digest = map_digest(dem.elevations_m().iter().copied());
                self.builds += 1;
                self.planner = Some(planner);
                self.dem = Some(dem);
            }
            Err(e) => self.unplannable = Some(Unplannable(e.to_string())),
        }
    }

    pub(super) fn apply_patch(&mut self, header: &MapHeader, data: &[f32]) {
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
        self.path_slips.forget_around(row0, col0, rows, cols);
    }
}
