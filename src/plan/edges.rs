//! [`EdgeEvaluator`], the one edge-cost function of the planners (MODEL.md
//! section 4): the record of an edge (the quantized destination pose and
//! the signed-mode bit), then its cost from the slip tables of
//! `plan::table`. The per-grid array of costs is `edge_costs.rs`.
//!
//! Costs are computed in f64 and stored as f32 rounded up, so a stored cost
//! is never below the value computed and the heuristic `w_d * octile` stays
//! admissible against the stored values.

use super::grid::{DIRECTIONS, HEADING_SIN_COS, neighbour, step_length_m};
use super::record::EdgeRecord;
use super::rounding::round_up_f32;
use super::table::CostTable;
use super::window::TransientWindow;
use crate::model::cost::climb_not_decreasing;
use crate::model::{CostModel, Heights, ParamError, Pose, PoseEstimate, PoseStencil, Traversability};
use crate::terrain::Dem;

/// Evaluates edges for one rover, cost model and cell size: the record of
/// an edge (its destination pose, quantized, and the signed-mode bit) and
/// its cost from the slip tables ([`CostTable`], MODEL.md sections 3-4).
/// This is the one edge-cost function of the planners.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeEvaluator {
    traversability: Traversability,
    table: CostTable,
    /// Fast pose estimates for the records (`model::stencil`).
    stencil: PoseStencil,
}

impl EdgeEvaluator {
    /// Builds the slip tables (a few milliseconds: once per profile).
    pub fn new(traversability: &Traversability, model: CostModel, resolution_m: f64) -> Self {
        Self {
            table: CostTable::new(traversability, model, resolution_m),
            stencil: PoseStencil::new(traversability.rover(), resolution_m, &HEADING_SIN_COS),
            traversability: traversability.clone(),
        }
    }

    /// The slip-and-cost model the evaluator prices with.
    pub fn traversability(&self) -> &Traversability {
        &self.traversability
    }

    /// The slip tables.
    pub fn table(&self) -> &CostTable {
        &self.table
    }

    /// The cost model.
    pub fn model(&self) -> CostModel {
        self.table.model()
    }

    /// New parameters in place (a profile change); see [`CostTable::refill`].
    pub fn set_traversability(
        &mut self,
        traversability: Traversability,
        model: CostModel,
        resolution_m: f64,
    ) {
        self.table.refill(&traversability, model, resolution_m);
        self.stencil = PoseStencil::new(traversability.rover(), resolution_m, &HEADING_SIN_COS);
        self.traversability = traversability;
    }

    /// A new risk weight `kappa` (MODEL.md section 3): the mean tables
    /// change. A `kappa` out of its bounds is refused and changes nothing.
    pub fn set_risk_std(&mut self, kappa: f64) -> Result<(), ParamError> {
        self.traversability.set_risk_std(kappa)?;
        self.table.set_risk_std(&self.traversability);
        Ok(())
    }

    /// The pose every edge computation uses: at `(row, col)` facing
    /// direction `dir`, `None` on a no-data cell, on a cell where the rover
    /// cannot turn in place ([`can_turn_at`](Self::can_turn_at)) or for an
    /// invalid pose.
    #[inline]
    pub fn pose_for(
        dem: &impl Heights,
        traversability: &Traversability,
        row: usize,
        col: usize,
        dir: usize,
    ) -> Option<Pose> {
        if !Self::is_node(dem, traversability, row, col) {
            return None;
        }
        traversability.pose_facing(dem, row, col, HEADING_SIN_COS[dir % DIRECTIONS])
    }

    /// Whether a cell can carry a pose: it has data and the rover can turn
    /// in place on it ([`can_turn_at`](Self::can_turn_at)).
    #[inline]
    fn is_node(dem: &impl Heights, traversability: &Traversability, row: usize, col: usize) -> bool {
        dem.is_valid_cell(row, col) && Self::can_turn_at(dem, traversability, row, col)
    }

    /// The destination of edge `(row, col) -> dir` when it is on the map
    /// and both ends have data; `None` when no edge can exist.
    #[inline]
    fn edge_ends(dem: &impl Heights, row: usize, col: usize, dir: usize) -> Option<(usize, usize)> {
        let to = neighbour(dem.rows(), dem.cols(), row, col, dir)?;
        (dem.is_valid_cell(row, col) && dem.is_valid_cell(to.0, to.1)).then_some(to)
    }

    /// Whether the rover can turn in place at a cell: the circle its wheels
    /// sweep stays on the map. The rover turns in place at every cell of a
    /// path, and a follower that starts from between cells heads off the
    /// grid's eight directions; a cell nearer the map's edge than the
    /// turning radius left the simulated rover stuck with a wheel off the
    /// map (a stated deviation: MODEL.md section 2 judges only the pose of
    /// the edge's own heading).
    #[inline]
    pub fn can_turn_at(dem: &impl Heights, traversability: &Traversability, row: usize, col: usize) -> bool {
        let margin = traversability.rover().turning_radius_m() / dem.resolution_m();
        let inside = |i: usize, n: usize| {
            let v = i as f64;
            v >= margin && v <= (n - 1) as f64 - margin
        };
        inside(col, dem.cols()) && inside(row, dem.rows())
    }

    /// The record of edge `(row, col) -> dir`, with the poses supplied by
    /// `pose_of(row, col, dir)`, which must return what
    /// [`pose_for`](Self::pose_for) returns (a cache or a shared buffer).
    #[inline]
    pub fn record_with(
        &self,
        dem: &impl Heights,
        (row, col): (usize, usize),
        dir: usize,
        mut pose_of: impl FnMut(usize, usize, usize) -> Option<Pose>,
    ) -> EdgeRecord {
        let Some(to) = Self::edge_ends(dem, row, col, dir) else {
            return EdgeRecord::NONE;
        };
        // Beyond the limits (checked exactly) the edge does not exist.
        let Some(pose_to) = pose_of(to.0, to.1, dir).filter(|&p| self.traversability.cost().within_limits(p))
        else {
            return EdgeRecord::NONE;
        };
        // The rover turns in place at the source to face the edge: without
        // a valid pose there (a wheel off the map or on no-data) it could
        // not, so the edge does not exist either.
        let Some(pose_from) = pose_of(row, col, dir) else {
            return EdgeRecord::NONE;
        };
        // The sand's prediction depends on both poses and the length: the
        // record carries the slip term, read at both ends' pitch codes.
        if self.table.records_carry_slip() {
            let length = step_length_m(dir, dem.resolution_m());
            return self
                .table
                .sand_record(&self.traversability, pose_from.pitch_rad, pose_to, length);
        }
        // The source pose only chooses the curves of the mean in mode
        // `signed`; the comparison is made on the exact poses.
        let climbing = !self.table.needs_climb_bit()
            || climb_not_decreasing(Some(pose_from.pitch_rad), pose_to.pitch_rad);
        self.table.encode(pose_to, climbing)
    }

    /// The pose of [`pose_for`](Self::pose_for) as an estimate with its
    /// error bound (`model::stencil`), or the reference's own pose, exact,
    /// where the estimate cannot bound it. `None` exactly where `pose_for`
    /// gives `None`.
    #[inline]
    pub fn pose_estimate(
        &self,
        dem: &impl Heights,
        row: usize,
        col: usize,
        dir: usize,
    ) -> Option<PoseEstimate> {
        if !Self::is_node(dem, &self.traversability, row, col) {
            return None;
        }
        if let Some(e) = dem
            .grid_view()
            .and_then(|view| self.stencil.estimate(&view, row, col, dir % DIRECTIONS))
        {
            return Some(e);
        }
        self.exact_estimate(dem, row, col, dir)
    }

    /// [`pose_estimate`](Self::pose_estimate) for the columns `col0..col0 +
    /// out.len()` of `row`, the estimates four at a time.
    pub fn pose_estimates(
        &self,
        dem: &impl Heights,
        row: usize,
        col0: usize,
        dir: usize,
        out: &mut [Option<PoseEstimate>],
    ) {
        let dir = dir % DIRECTIONS;
        match dem.grid_view() {
            Some(view) => self.stencil.estimate_run(&view, row, col0, dir, out),
            None => out.fill(None),
        }
        for (col, slot) in (col0..).zip(out.iter_mut()) {
            if !Self::is_node(dem, &self.traversability, row, col) {
                *slot = None;
            } else if slot.is_none() {
                *slot = self.exact_estimate(dem, row, col, dir);
            }
        }
    }

    /// The reference pose at a node cell as an exact estimate (no error
    /// bound): where a stencil estimate is not taken.
    #[inline]
    fn exact_estimate(&self, dem: &impl Heights, row: usize, col: usize, dir: usize) -> Option<PoseEstimate> {
        self.traversability
            .pose_facing(dem, row, col, HEADING_SIN_COS[dir % DIRECTIONS])
            .map(PoseEstimate::exact)
    }

    /// [`record_with`](Self::record_with) from pose estimates: `estimate(row,
    /// col, dir)` must return what [`pose_estimate`](Self::pose_estimate)
    /// returns (a row buffer of them, say). The record is the one the
    /// reference poses give, bit for bit: each decision (the limits, the
    /// signed-mode bit, the codes) is taken on the estimates only where
    /// their error bounds cannot change it, and otherwise the edge is
    /// recomputed from the reference poses (about once in a million).
    #[inline]
    pub fn record_with_estimates(
        &self,
        dem: &impl Heights,
        (row, col): (usize, usize),
        dir: usize,
        mut estimate: impl FnMut(usize, usize, usize) -> Option<PoseEstimate>,
    ) -> EdgeRecord {
        let Some(to) = Self::edge_ends(dem, row, col, dir) else {
            return EdgeRecord::NONE;
        };
        let Some(e_to) = estimate(to.0, to.1, dir) else {
            return EdgeRecord::NONE;
        };
        // No pose at the source to turn to, no edge (as in `record_with`);
        // an estimate exists exactly where the reference pose does.
        let Some(e_from) = estimate(row, col, dir) else {
            return EdgeRecord::NONE;
        };
        let exact = || {
            self.record_with(dem, (row, col), dir, |r, c, d| {
                Self::pose_for(dem, &self.traversability, r, c, d)
            })
        };
        let limits = self.traversability.cost();
        let (pitch_err, roll_err) = (f64::from(e_to.pitch_err_rad), f64::from(e_to.roll_err_rad));
        let (pitch, roll) = (e_to.pose.pitch_rad.abs(), e_to.pose.roll_rad.abs());
        // `within_limits` only grows with |roll| and |pitch|: decided where
        // both corners of the error box agree.
        let inner = Pose {
            roll_rad: (roll - roll_err).max(0.0),
            pitch_rad: (pitch - pitch_err).max(0.0),
        };
        let outer = Pose {
            roll_rad: roll + roll_err,
            pitch_rad: pitch + pitch_err,
        };
        match (limits.within_limits(inner), limits.within_limits(outer)) {
            (false, _) => return EdgeRecord::NONE,
            (true, true) => {}
            (true, false) => return exact(),
        }
        // The sand's record: decided where both ends' pitch codes are.
        if self.table.records_carry_slip() {
            let length = step_length_m(dir, dem.resolution_m());
            let from = (e_from.pose.pitch_rad, f64::from(e_from.pitch_err_rad));
            return self
                .table
                .sand_record_within(
                    &self.traversability,
                    from,
                    e_to.pose,
                    (pitch_err, roll_err),
                    length,
                )
                .unwrap_or_else(exact);
        }
        // The signed-mode bit: `climb_not_decreasing` falls as the
        // destination's pitch rises and rises with the source's.
        let climbing = if self.table.needs_climb_bit() {
            let spread = pitch_err + f64::from(e_from.pitch_err_rad);
            let (to_p, from_p) = (e_to.pose.pitch_rad, e_from.pose.pitch_rad);
            let surely = climb_not_decreasing(Some(from_p - spread), to_p + spread);
            let possibly = climb_not_decreasing(Some(from_p + spread), to_p - spread);
            match (surely, possibly) {
                (true, _) => true,
                (false, false) => false,
                (false, true) => return exact(),
            }
        } else {
            true
        };
        self.table
            .encode_within(e_to.pose, climbing, pitch_err, roll_err)
            .unwrap_or_else(exact)
    }

    /// The record of one edge, its poses evaluated on the DEM.
    #[inline]
    pub fn record(&self, dem: &Dem, at: (usize, usize), dir: usize) -> EdgeRecord {
        self.record_with(dem, at, dir, |r, c, d| {
            Self::pose_for(dem, &self.traversability, r, c, d)
        })
    }

    /// Cost of an edge from its record, with the window's curve when the
    /// destination `to` lies inside it.
    #[inline]
    pub fn cost_of(
        &self,
        record: EdgeRecord,
        dem: &Dem,
        window: Option<&TransientWindow>,
        (row, col): (usize, usize),
        dir: usize,
    ) -> f32 {
        if !record.exists() {
            return f32::INFINITY;
        }
        let (dr, dc) = super::grid::OFFSETS[dir % DIRECTIONS];
        let to = dem.cell_centre_m(row.wrapping_add_signed(dr), col.wrapping_add_signed(dc));
        self.table
            .cost(record, dir, TransientWindow::curve_at(window, to))
    }

    /// Cost of one edge evaluated on the DEM, `INFINITY` if it does not exist.
    #[inline]
    pub fn compute_edge(
        &self,
        dem: &Dem,
        window: Option<&TransientWindow>,
        at: (usize, usize),
        dir: usize,
    ) -> f32 {
        self.cost_of(self.record(dem, at, dir), dem, window, at, dir)
    }

    /// The same edge with the exact model (MODEL.md sections 2-4 in f64, no
    /// tables): the reference the table-based costs are checked against.
    pub fn compute_edge_exact(
        &self,
        dem: &Dem,
        window: Option<&TransientWindow>,
        (row, col): (usize, usize),
        dir: usize,
    ) -> f32 {
        let t = &self.traversability;
        let Some(to) = Self::edge_ends(dem, row, col, dir) else {
            return f32::INFINITY;
        };
        let pose_to = Self::pose_for(dem, t, to.0, to.1, dir);
        let source = TransientWindow::source_at(window, dem.cell_centre_m(to.0, to.1));
        // As in `record_with`: no valid pose at the source, no edge.
        let Some(pitch_from) = Self::pose_for(dem, t, row, col, dir).map(|p| p.pitch_rad) else {
            return f32::INFINITY;
        };
        let pitch_from = Some(pitch_from);
        let length = step_length_m(dir, dem.resolution_m());
        t.edge_from_poses(self.model(), length, pitch_from, pose_to, source)
            .map_or(f32::INFINITY, |e| round_up_f32(e.cost))
    }
}

#[cfg(test)]
mod tests;
