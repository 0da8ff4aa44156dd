//! The planner core's input checks: each input is checked against its
//! stamp, its sequence per publisher and the planner's map before anything
//! is applied, and a refusal names its [`Rejection`].

use super::PlannerCore;
use super::rejection::Rejection;
use crate::terrain::Dem;
use slipnav_interfaces::{
    ESTIMATE_CONFIDENT, ESTIMATE_NONE_TOO_NOISY, ESTIMATE_NONE_TOO_SHORT, Goal, MAP_KIND_FULL,
    MAP_KIND_PATCH, MapHeader, SlipEstimate, Stamp, WIRE_VERSION, map_checksum,
};

impl PlannerCore {
    /// Checks a stamp against the planner's clock.
    pub(super) fn check_stamp(
        &self,
        stamp: &Stamp,
        received_ns: u64,
        max_age_ns: u64,
    ) -> Result<(), Rejection> {
        if stamp.version != WIRE_VERSION {
            return Err(Rejection::WireVersion);
        }
        if stamp.monotonic_ns > received_ns.saturating_add(self.rules.future_tolerance_ns) {
            return Err(Rejection::StampInFuture);
        }
        if received_ns.saturating_sub(stamp.monotonic_ns) > max_age_ns {
            return Err(Rejection::StampTooOld);
        }
        Ok(())
    }

    /// Checks a map message against itself and the planner's grid.
    pub(super) fn check_map(
        &self,
        header: &MapHeader,
        data: &[f32],
        received_ns: u64,
    ) -> Result<(), Rejection> {
        self.check_stamp(&header.stamp, received_ns, self.rules.map_deadline_ns)?;
        let (rows, cols) = (header.rows as usize, header.cols as usize);
        let (map_rows, map_cols) = (header.map_rows as usize, header.map_cols as usize);
        if rows.checked_mul(cols) != Some(data.len()) || rows == 0 || cols == 0 {
            return Err(Rejection::MapSliceMismatch);
        }
        match header.kind {
            MAP_KIND_FULL
                if (rows, cols, header.origin_row, header.origin_col) != (map_rows, map_cols, 0, 0) =>
            {
                return Err(Rejection::MapSliceMismatch);
            }
            MAP_KIND_FULL => {}
            MAP_KIND_PATCH => {
                let row_end = (header.origin_row as usize).checked_add(rows);
                let col_end = (header.origin_col as usize).checked_add(cols);
                if !(row_end.is_some_and(|e| e <= map_rows) && col_end.is_some_and(|e| e <= map_cols)) {
                    return Err(Rejection::MapPatchOutside);
                }
            }
            _ => return Err(Rejection::MapSliceMismatch),
        }
        if !(header.resolution_m.is_finite() && header.resolution_m > 0.0) {
            return Err(Rejection::MapResolution);
        }
        if let Some(dem) = &self.dem {
            if (dem.rows(), dem.cols()) != (map_rows, map_cols) {
                return Err(Rejection::MapDimensions);
            }
            if dem.resolution_m() != header.resolution_m {
                return Err(Rejection::MapResolution);
            }
        }
        let bad = |z: &f32| z.is_infinite() || (header.kind == MAP_KIND_PATCH && z.is_nan());
        if data.iter().any(bad) {
            return Err(Rejection::MapNonFinite);
        }
        if map_checksum(header, data.iter().copied()) != header.checksum {
            return Err(Rejection::MapChecksum);
        }
        Ok(())
    }

    pub(super) fn check_estimate(
        &self,
        origin: u128,
        e: &SlipEstimate,
        received_ns: u64,
    ) -> Result<(), Rejection> {
        self.check_stamp(&e.stamp, received_ns, self.rules.estimate_deadline_ns)?;
        if self
            .estimate_seqs
            .last(origin)
            .is_some_and(|last| e.stamp.seq <= last)
        {
            return Err(Rejection::SeqRegression);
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
            Err(Rejection::EstimateInvalid)
        }
    }

    /// Checks a goal like a map message: wire version, stamp, sequence per
    /// publisher, finite, on the map, a cell some move enters.
    pub(super) fn check_goal(&self, origin: u128, goal: &Goal, received_ns: u64) -> Result<(), Rejection> {
        self.check_stamp(&goal.stamp, received_ns, self.rules.goal_max_age_ns)?;
        if self
            .goal_seqs
            .last(origin)
            .is_some_and(|last| goal.stamp.seq <= last)
        {
            return Err(Rejection::SeqRegression);
        }
        if !(goal.x_m.is_finite() && goal.y_m.is_finite()) {
            return Err(Rejection::GoalInvalid);
        }
        if let Some(dem) = self.dem.as_ref() {
            let cell = dem
                .nearest_cell(goal.x_m, goal.y_m)
                .ok_or(Rejection::GoalOutside)?;
            if !self.has_entry(dem, cell) {
                return Err(Rejection::GoalUntraversable);
            }
        }
        Ok(())
    }

    /// True when some move out of `cell` exists, as the planner's edge costs say.
    pub(super) fn has_exit(&self, dem: &Dem, (row, col): (usize, usize)) -> bool {
        self.planner
            .as_ref()
            .is_some_and(|planner| planner.has_exit(row * dem.cols() + col))
    }

    /// True when some move into `cell` exists (MODEL.md section 4), as the
    /// planner's current edge costs say.
    pub(super) fn has_entry(&self, dem: &Dem, (row, col): (usize, usize)) -> bool {
        self.planner
            .as_ref()
            .is_some_and(|planner| planner.has_entry(row * dem.cols() + col))
    }
}
