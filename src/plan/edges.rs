//! Edge costs (MODEL.md section 4): [`EdgeEvaluator`], the one edge-cost
//! function (a record of the destination pose, then the cost from the slip
//! tables of `model::table`), and [`EdgeCosts`], the cost of every move
//! `(cell, dir)` on flat arrays for the from-scratch searches,
//! `f32::INFINITY` where the edge does not exist.
//!
//! Costs are computed in f64 and stored as f32 rounded up, so a stored cost
//! is never below the value computed and the heuristic `w_d * euclid` stays
//! admissible against the stored values.

use super::grid::{DIRECTIONS, HEADING_SIN_COS, Heuristic, neighbour, step_length_m};
use crate::model::cost::climb_not_decreasing;
use crate::model::table::round_up_f32;
use crate::model::{CostModel, CostTable, EdgeRecord, Heights, ParamError, Pose, SlipSource, Traversability};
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
}

impl EdgeEvaluator {
    /// Builds the slip tables (a few milliseconds: once per profile).
    pub fn new(traversability: &Traversability, model: CostModel, resolution_m: f64) -> Self {
        Self {
            table: CostTable::new(traversability, model, resolution_m),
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
/// heading by heading; each row's poses of a heading are computed once and
/// kept while the neighbouring rows need them (3 rows of poses).
fn build_rows(
    evaluator: &EdgeEvaluator,
    dem: &Dem,
    window: Option<&TransientWindow>,
    row0: usize,
    out: &mut [f32],
) {
    let cols = dem.cols();
    let band = out.len() / (cols * DIRECTIONS);
    let t = evaluator.traversability();
    let mut slots: [(usize, Vec<Option<Pose>>); 3] = std::array::from_fn(|_| (usize::MAX, vec![None; cols]));
    for dir in 0..DIRECTIONS {
        for slot in &mut slots {
            slot.0 = usize::MAX;
        }
        let dr = super::grid::OFFSETS[dir].0;
        for row in row0..row0 + band {
            // The source row and the destination row of this heading.
            for needed in [Some(row), row.checked_add_signed(dr).filter(|&r| r < dem.rows())]
                .into_iter()
                .flatten()
            {
                if slots.iter().any(|s| s.0 == needed) {
                    continue;
                }
                // Replace the row farthest from this one (no longer needed).
                let far = (0..slots.len())
                    .max_by_key(|&i| {
                        if slots[i].0 == usize::MAX {
                            usize::MAX
                        } else {
                            slots[i].0.abs_diff(row)
                        }
                    })
                    .unwrap_or(0);
                let slot = &mut slots[far];
                slot.0 = needed;
                for (col, pose) in slot.1.iter_mut().enumerate() {
                    *pose = EdgeEvaluator::pose_for(dem, t, needed, col, dir);
                }
            }
            for col in 0..cols {
                let at = (row, col);
                let record =
                    evaluator.record_with(dem, at, dir, |r, c, d| match slots.iter().find(|s| s.0 == r) {
                        Some(s) => s.1.get(c).copied().flatten(),
                        None => EdgeEvaluator::pose_for(dem, t, r, c, d),
                    });
                out[((row - row0) * cols + col) * DIRECTIONS + dir] =
                    evaluator.cost_of(record, dem, window, at, dir);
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
mod tests {
    use super::*;

    #[test]
    fn table_costs_stay_within_1e4_of_the_exact_model_on_a_crater() {
        let spec = crate::terrain::TerrainSpec {
            kind: crate::terrain::TerrainKind::Crater,
            seed: 3,
            size_m: 4.0,
            resolution_m: 0.1,
        };
        let dem = crate::terrain::generate(&spec).unwrap();
        let t = &crate::config::Profile::builtin().unwrap().traversability;
        let window = TransientWindow {
            centre_m: [2.0, 2.0],
            radius_m: 1.0,
            curve: 4,
        };
        for model in [CostModel::Proposed, CostModel::Classical] {
            let table = EdgeCosts::build(&dem, t, model, Some(&window));
            let exact = EdgeCosts::build_exact(&dem, t, model, Some(&window));
            let mut finite = 0;
            for (a, b) in table.as_slice().iter().zip(exact.as_slice()) {
                assert_eq!(a.is_finite(), b.is_finite(), "existence is decided exactly");
                if a.is_finite() {
                    finite += 1;
                    assert!(
                        (f64::from(*a) - f64::from(*b)).abs() <= 1e-4 * f64::from(*b),
                        "{a} vs {b}"
                    );
                }
            }
            assert!(finite > 1000, "{finite}");
        }
    }

    #[test]
    fn the_table_holds_exactly_what_compute_edge_computes() {
        let spec = crate::terrain::TerrainSpec {
            kind: crate::terrain::TerrainKind::Crater,
            seed: 5,
            size_m: 4.0,
            resolution_m: 0.1,
        };
        let mut dem = crate::terrain::generate(&spec).unwrap();
        let hole = dem.index(20, 17);
        dem.elevations_m_mut()[hole] = f32::NAN;
        let profile = crate::config::Profile::builtin().unwrap();
        let t = &profile.traversability;
        let window = TransientWindow {
            centre_m: [2.0, 1.5],
            radius_m: 0.8,
            curve: 7,
        };
        for model in [CostModel::Proposed, CostModel::Classical] {
            for w in [None, Some(&window)] {
                let table = EdgeCosts::build(&dem, t, model, w);
                let evaluator = EdgeEvaluator::new(t, model, dem.resolution_m());
                let mut finite = 0;
                for cell in 0..dem.cell_count() {
                    for dir in 0..DIRECTIONS {
                        let at = (cell / dem.cols(), cell % dem.cols());
                        let one = evaluator.compute_edge(&dem, w, at, dir);
                        assert_eq!(table.cost(cell, dir).to_bits(), one.to_bits(), "{at:?} dir {dir}");
                        finite += usize::from(one.is_finite());
                    }
                }
                assert!(finite > dem.cell_count(), "most edges exist: {finite}");
            }
        }
    }

    #[test]
    fn transient_window_applies_only_inside_its_radius() {
        let w = TransientWindow {
            centre_m: [1.0, 1.0],
            radius_m: 0.5,
            curve: 3,
        };
        assert_eq!(
            TransientWindow::source_at(Some(&w), [1.3, 1.4]),
            SlipSource::Curve(3)
        );
        assert_eq!(TransientWindow::source_at(Some(&w), [1.4, 1.4]), SlipSource::Mean);
        assert_eq!(TransientWindow::source_at(None, [1.0, 1.0]), SlipSource::Mean);
    }

    #[test]
    fn a_cell_where_the_rover_cannot_turn_in_place_is_no_node() {
        // Level ground: every pose is within the limits; only the map's
        // edge makes one invalid. The paper rover sweeps a circle of
        // hypot(0.2, 0.2) = 0.283 m when it turns: cells within 0.283 m of
        // the edge (columns 0 to 2 at 0.1 m) have no pose for any heading,
        // although facing east the wheels of column 2 stand on the map.
        let dem = Dem::flat(20, 20, 0.1, 0.0).unwrap();
        let t = crate::config::Profile::builtin().unwrap().traversability;
        let e = EdgeEvaluator::new(&t, CostModel::Classical, 0.1);
        let t = e.traversability();
        assert!((t.rover().turning_radius_m() - 0.2f64.hypot(0.2)).abs() < 1e-12);
        for dir in 0..DIRECTIONS {
            assert!(EdgeEvaluator::pose_for(&dem, t, 10, 2, dir).is_none(), "{dir}");
            assert!(EdgeEvaluator::pose_for(&dem, t, 10, 3, dir).is_some(), "{dir}");
            assert!(EdgeEvaluator::pose_for(&dem, t, 16, 10, dir).is_some(), "{dir}");
            assert!(EdgeEvaluator::pose_for(&dem, t, 17, 10, dir).is_none(), "{dir}");
        }
        // Into the band and out of it: no edge, either way.
        assert!(!e.record(&dem, (10, 3), 4).exists());
        assert!(!e.record(&dem, (10, 2), 0).exists());
        assert_eq!(e.compute_edge_exact(&dem, None, (10, 2), 0), f32::INFINITY);
        assert!(e.record(&dem, (10, 3), 0).exists());
        assert!(e.compute_edge_exact(&dem, None, (10, 3), 0).is_finite());
    }
}
