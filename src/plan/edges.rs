//! Edge costs (MODEL.md section 4): [`EdgeEvaluator`], the one edge-cost
//! function (a record of the destination pose, then the cost from the slip
//! tables of `plan::table`), and [`EdgeCosts`], the cost of every move
//! `(cell, dir)` on flat arrays for the from-scratch searches,
//! `f32::INFINITY` where the edge does not exist.
//!
//! Costs are computed in f64 and stored as f32 rounded up, so a stored cost
//! is never below the value computed and the heuristic `w_d * euclid` stays
//! admissible against the stored values.

use super::grid::{DIRECTIONS, HEADING_SIN_COS, Heuristic, neighbour, step_length_m};
use super::table::{CostTable, EdgeRecord, round_up_f32};
use crate::model::cost::climb_not_decreasing;
use crate::model::{
    CostModel, Heights, ParamError, Pose, PoseEstimate, PoseStencil, SlipSource, Traversability,
};
use crate::terrain::Dem;

/// The online window (MODEL.md section 3): inside `radius_m` of the rover,
/// edges use the selected curve instead of the mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientWindow {
    /// Centre `[x, y]` in map metres (the rover).
    pub centre_m: [f64; 2],
    /// Radius, metres.
    pub radius_m: f64,
    /// Index of the selected curve in the curve set.
    pub curve: usize,
}

impl TransientWindow {
    /// The slip source for an edge ending at the cell centred at `to_m`.
    #[inline]
    pub fn source_at(window: Option<&Self>, to_m: [f64; 2]) -> SlipSource {
        match window {
            Some(w)
                if (to_m[0] - w.centre_m[0]).powi(2) + (to_m[1] - w.centre_m[1]).powi(2)
                    <= w.radius_m * w.radius_m =>
            {
                SlipSource::Curve(w.curve)
            }
            _ => SlipSource::Mean,
        }
    }

    /// The selected curve for an edge ending at `to_m`, `None` for the mean.
    #[inline]
    pub fn curve_at(window: Option<&Self>, to_m: [f64; 2]) -> Option<usize> {
        match Self::source_at(window, to_m) {
            SlipSource::Curve(k) => Some(k),
            SlipSource::Mean => None,
        }
    }
}

/// Outgoing edge costs of every cell, indexed `cell * 8 + dir`, with the
/// distance weight `w_d` they were computed for: the searches take their
/// heuristic from the table ([`heuristic`](Self::heuristic)), so it always
/// matches the costs it must stay below.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeCosts {
    rows: usize,
    cols: usize,
    resolution_m: f64,
    w_distance: f64,
    costs: Vec<f32>,
}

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
        if !dem.is_valid_cell(row, col) || !Self::can_turn_at(dem, traversability, row, col) {
            return None;
        }
        traversability.pose_facing(dem, row, col, HEADING_SIN_COS[dir % DIRECTIONS])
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
        let Some(to) = neighbour(dem.rows(), dem.cols(), row, col, dir) else {
            return EdgeRecord::NONE;
        };
        if !dem.is_valid_cell(row, col) || !dem.is_valid_cell(to.0, to.1) {
            return EdgeRecord::NONE;
        }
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
        // record carries the slip term, computed from the exact poses.
        if self.table.records_carry_slip() {
            let from = Some(pose_from.pitch_rad);
            let length = step_length_m(dir, dem.resolution_m());
            return self.table.encode_term(
                pose_to,
                self.traversability.sand_term(from, pose_to.pitch_rad, length),
            );
        }
        // The source pose only chooses the curves of the mean in mode
        // `signed`; the comparison is made on the exact poses.
        let climbing = !self.table.needs_climb_bit()
            || climb_not_decreasing(Some(pose_from.pitch_rad), pose_to.pitch_rad);
        self.table.encode(pose_to, climbing)
    }

    /// Whether records can be taken from pose estimates. Not when they carry
    /// the sand's predicted slip ([`CostTable::records_carry_slip`]): that
    /// slip is a function of both exact poses and the length through the
    /// sand model, which no error bound is carried through, so its records
    /// take the reference poses (the estimates are then exact: this is the
    /// one place that decides it).
    #[inline]
    fn estimates_carry(&self) -> bool {
        !self.table.records_carry_slip()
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
        if !dem.is_valid_cell(row, col) || !Self::can_turn_at(dem, &self.traversability, row, col) {
            return None;
        }
        if let Some(e) = dem
            .grid_view()
            .filter(|_| self.estimates_carry())
            .and_then(|view| self.stencil.estimate(&view, row, col, dir % DIRECTIONS))
        {
            return Some(e);
        }
        self.traversability
            .pose_facing(dem, row, col, HEADING_SIN_COS[dir % DIRECTIONS])
            .map(PoseEstimate::exact)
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
        match dem.grid_view().filter(|_| self.estimates_carry()) {
            Some(view) => self.stencil.estimate_run(&view, row, col0, dir, out),
            None => out.fill(None),
        }
        for (col, slot) in (col0..).zip(out.iter_mut()) {
            if !dem.is_valid_cell(row, col) || !Self::can_turn_at(dem, &self.traversability, row, col) {
                *slot = None;
            } else if slot.is_none() {
                *slot = self
                    .traversability
                    .pose_facing(dem, row, col, HEADING_SIN_COS[dir])
                    .map(PoseEstimate::exact);
            }
        }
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
        let Some(to) = neighbour(dem.rows(), dem.cols(), row, col, dir) else {
            return EdgeRecord::NONE;
        };
        if !dem.is_valid_cell(row, col) || !dem.is_valid_cell(to.0, to.1) {
            return EdgeRecord::NONE;
        }
        if !self.estimates_carry() {
            // The estimates are the reference poses (`estimates_carry`).
            return self.record_with(dem, (row, col), dir, |r, c, d| estimate(r, c, d).map(|e| e.pose));
        }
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
        let Some(to) = neighbour(dem.rows(), dem.cols(), row, col, dir) else {
            return f32::INFINITY;
        };
        if !dem.is_valid_cell(row, col) || !dem.is_valid_cell(to.0, to.1) {
            return f32::INFINITY;
        }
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

/// Most threads [`EdgeCosts::build_with`] uses (the flight computer's cores).
pub const BUILD_THREADS: usize = 2;

/// The costs of rows `row0..` into `out` (`cell * 8 + dir`, from `row0`),
/// heading by heading ([`records_of_rows`]).
fn build_rows(
    evaluator: &EdgeEvaluator,
    dem: &Dem,
    window: Option<&TransientWindow>,
    row0: usize,
    out: &mut [f32],
) {
    let cols = dem.cols();
    let band = out.len() / (cols * DIRECTIONS);
    let mut pose_rows = PoseRows::new(cols);
    records_of_rows(
        evaluator,
        dem,
        row0..row0 + band,
        &mut pose_rows,
        |at, dir, record| {
            out[((at.0 - row0) * cols + at.1) * DIRECTIONS + dir] =
                evaluator.cost_of(record, dem, window, at, dir);
        },
    );
}

/// Pose estimates of one heading for three map rows, each over a column
/// range (`EdgeEvaluator::pose_estimate`): the poses an edge shares with its
/// neighbours along the heading are computed once. Reserved once (`3 *
/// width` slots for the columns `origin..origin + width`); filling never
/// allocates. A pose outside the rows held is computed on the spot.
#[derive(Debug, Clone, Default)]
pub struct PoseRows {
    /// Per slot: the map row (`usize::MAX`: none), the first and last column held.
    keys: [(usize, usize, usize); 3],
    /// The heading the rows hold.
    dir: usize,
    /// Map column of each line's first slot.
    origin: usize,
    poses: [Vec<Option<PoseEstimate>>; 3],
}

impl PoseRows {
    /// Bytes for rows of `width` columns.
    pub fn bytes_for(width: usize) -> u64 {
        (3 * width * size_of::<Option<PoseEstimate>>()) as u64
    }

    /// Rows of `width` columns.
    pub fn new(width: usize) -> Self {
        Self {
            keys: [(usize::MAX, 1, 0); 3],
            dir: 0,
            origin: 0,
            poses: std::array::from_fn(|_| vec![None; width]),
        }
    }

    /// Bytes held.
    pub fn reserved_bytes(&self) -> usize {
        self.poses
            .iter()
            .map(|p| p.capacity() * size_of::<Option<PoseEstimate>>())
            .sum()
    }

    /// Forgets every row (the DEM changed); lines start at column `origin`.
    pub fn clear(&mut self, origin: usize) {
        self.keys = [(usize::MAX, 1, 0); 3];
        self.origin = origin;
    }

    /// Makes columns `c0..=c1` of `row` held for heading `dir`, computing
    /// the ones missing (those beyond the lines are left out); a row not
    /// held replaces the one farthest from it.
    pub fn ensure(
        &mut self,
        evaluator: &EdgeEvaluator,
        dem: &impl Heights,
        row: usize,
        dir: usize,
        c0: usize,
        c1: usize,
    ) {
        if dir != self.dir {
            self.keys = [(usize::MAX, 1, 0); 3];
            self.dir = dir;
        }
        let width = self.poses[0].len();
        let c0 = c0.max(self.origin);
        let c1 = c1.min((self.origin + width).saturating_sub(1));
        if c0 > c1 {
            return;
        }
        let slot = match self.keys.iter().position(|k| k.0 == row) {
            Some(s) => s,
            None => {
                let far = (0..3)
                    .max_by_key(|&i| match self.keys[i].0 {
                        usize::MAX => usize::MAX,
                        r => r.abs_diff(row),
                    })
                    .unwrap_or(0);
                self.keys[far] = (row, 1, 0);
                far
            }
        };
        let (_, lo, hi) = self.keys[slot];
        let origin = self.origin;
        let line = &mut self.poses[slot];
        let mut fill = |from: usize, to: usize| {
            if let Some(part) = line.get_mut(from - origin..=to - origin) {
                evaluator.pose_estimates(dem, row, from, dir, part);
            }
        };
        // Held: lo..=hi (empty when lo > hi). Compute what is missing, keeping one range.
        let held = if lo > hi {
            fill(c0, c1);
            (c0, c1)
        } else {
            let (new_lo, new_hi) = (lo.min(c0), hi.max(c1));
            if new_lo < lo {
                fill(new_lo, lo - 1);
            }
            if new_hi > hi {
                fill(hi + 1, new_hi);
            }
            (new_lo, new_hi)
        };
        self.keys[slot] = (row, held.0, held.1);
    }

    /// The estimate at `(row, col)` for heading `dir`: held, or computed.
    #[inline]
    pub fn get(
        &self,
        evaluator: &EdgeEvaluator,
        dem: &impl Heights,
        row: usize,
        col: usize,
        dir: usize,
    ) -> Option<PoseEstimate> {
        if dir == self.dir {
            for (k, line) in self.keys.iter().zip(&self.poses) {
                if k.0 == row
                    && k.1 <= col
                    && col <= k.2
                    && let Some(&held) = line.get(col - self.origin)
                {
                    return held;
                }
            }
        }
        evaluator.pose_estimate(dem, row, col, dir)
    }
}

/// Every record of the edges leaving rows `rows` of `dem`, heading by
/// heading, each pose estimated once (`pose_rows`, of the map's width):
/// `f((row, col), dir, record)` in that order.
pub fn records_of_rows(
    evaluator: &EdgeEvaluator,
    dem: &impl Heights,
    rows: std::ops::Range<usize>,
    pose_rows: &mut PoseRows,
    mut f: impl FnMut((usize, usize), usize, EdgeRecord),
) {
    let cols = dem.cols();
    if cols == 0 {
        return;
    }
    for dir in 0..DIRECTIONS {
        pose_rows.clear(0);
        let dr = super::grid::OFFSETS[dir].0;
        for row in rows.clone() {
            // The source row and the destination row of this heading.
            pose_rows.ensure(evaluator, dem, row, dir, 0, cols - 1);
            if let Some(to) = row.checked_add_signed(dr).filter(|&r| r < dem.rows()) {
                pose_rows.ensure(evaluator, dem, to, dir, 0, cols - 1);
            }
            for col in 0..cols {
                let record = evaluator.record_with_estimates(dem, (row, col), dir, |r, c, d| {
                    pose_rows.get(evaluator, dem, r, c, d)
                });
                f((row, col), dir, record);
            }
        }
    }
}

impl EdgeCosts {
    /// Computes every edge of the DEM with [`EdgeEvaluator`], each pose
    /// computed once per heading and shared by the edge arriving at its
    /// cell and the edge leaving it.
    pub fn build(
        dem: &Dem,
        traversability: &Traversability,
        model: CostModel,
        window: Option<&TransientWindow>,
    ) -> Self {
        let evaluator = EdgeEvaluator::new(traversability, model, dem.resolution_m());
        Self::build_with(&evaluator, dem, window)
    }

    /// [`build`](Self::build) with an evaluator the caller keeps. The rows
    /// are split into bands, one per core (at most `BUILD_THREADS`, 2); this
    /// is the offline build, so its scoped threads may allocate.
    pub fn build_with(evaluator: &EdgeEvaluator, dem: &Dem, window: Option<&TransientWindow>) -> Self {
        let (rows, cols) = (dem.rows(), dem.cols());
        let mut costs = vec![f32::INFINITY; dem.cell_count() * DIRECTIONS];
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .clamp(1, BUILD_THREADS);
        let band = rows.div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            for (k, chunk) in costs.chunks_mut(band * cols * DIRECTIONS).enumerate() {
                scope.spawn(move || build_rows(evaluator, dem, window, k * band, chunk));
            }
        });
        Self::of(dem, evaluator.traversability(), costs)
    }

    /// The table of `dem`'s grid holding `costs` priced with `traversability`.
    fn of(dem: &Dem, traversability: &Traversability, costs: Vec<f32>) -> Self {
        Self {
            rows: dem.rows(),
            cols: dem.cols(),
            resolution_m: dem.resolution_m(),
            w_distance: traversability.cost().w_distance,
            costs,
        }
    }

    /// Every edge with the exact model ([`EdgeEvaluator::compute_edge_exact`]):
    /// the MODEL.md reference for oracles, about 3x slower than [`build`](Self::build).
    pub fn build_exact(
        dem: &Dem,
        traversability: &Traversability,
        model: CostModel,
        window: Option<&TransientWindow>,
    ) -> Self {
        let evaluator = EdgeEvaluator::new(traversability, model, dem.resolution_m());
        let cols = dem.cols();
        let costs = (0..dem.cell_count() * DIRECTIONS)
            .map(|edge| {
                let cell = edge / DIRECTIONS;
                evaluator.compute_edge_exact(dem, window, (cell / cols, cell % cols), edge % DIRECTIONS)
            })
            .collect();
        Self::of(dem, traversability, costs)
    }

    /// A table from raw costs (tests and oracles) whose every edge costs at
    /// least `w_distance` times its length; `None` on a size mismatch.
    pub fn from_raw(
        rows: usize,
        cols: usize,
        resolution_m: f64,
        w_distance: f64,
        costs: Vec<f32>,
    ) -> Option<Self> {
        (costs.len() == rows * cols * DIRECTIONS).then_some(Self {
            rows,
            cols,
            resolution_m,
            w_distance,
            costs,
        })
    }

    /// Rows of the grid.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of the grid.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Cells of the grid.
    pub fn cell_count(&self) -> usize {
        self.rows * self.cols
    }

    /// Cell size, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// The distance weight `w_d` the costs were computed with.
    pub fn w_distance(&self) -> f64 {
        self.w_distance
    }

    /// The search heuristic for these costs (MODEL.md section 4).
    pub fn heuristic(&self) -> Heuristic {
        Heuristic::new(self.w_distance, self.resolution_m)
    }

    /// Cost of the edge leaving `cell` (row-major index) in direction `dir`.
    #[inline]
    pub fn cost(&self, cell: usize, dir: usize) -> f32 {
        self.costs
            .get(cell * DIRECTIONS + dir)
            .copied()
            .unwrap_or(f32::INFINITY)
    }

    /// Overwrites the stored cost of one edge (for callers that keep a
    /// table up to date); an edge off the table is ignored.
    pub fn set_cost(&mut self, cell: usize, dir: usize, cost: f32) {
        if let Some(c) = self.costs.get_mut(cell * DIRECTIONS + dir) {
            *c = cost;
        }
    }

    /// All costs, `cell * 8 + dir`.
    pub fn as_slice(&self) -> &[f32] {
        &self.costs
    }

    /// Whether a cell has at least one outgoing edge.
    pub fn has_exit(&self, cell: usize) -> bool {
        (0..DIRECTIONS).any(|d| self.cost(cell, d).is_finite())
    }

    /// Whether a cell can be entered from at least one neighbour.
    pub fn has_entry(&self, cell: usize) -> bool {
        (0..DIRECTIONS).any(|d| {
            self.neighbour_index(cell, d)
                .is_some_and(|n| self.cost(n, super::grid::opposite(d)).is_finite())
        })
    }

    /// The row-major neighbour of `cell` in `dir`, if inside the grid.
    #[inline]
    pub fn neighbour_index(&self, cell: usize, dir: usize) -> Option<usize> {
        let (r, c) = neighbour(self.rows, self.cols, cell / self.cols, cell % self.cols, dir)?;
        Some(r * self.cols + c)
    }
}

#[cfg(test)]
mod tests;
