//! Incremental replanning on a fixed memory budget (issues 3 and 8): the
//! API and its inputs. The replan and its publication decision are in
//! `replan.rs`, D* Lite itself is in `dstar.rs`, the per-edge records
//! and slip sources it reads in `edge_store.rs`, the map and window change
//! tracking in `changes.rs`, and path publication with hysteresis in
//! `publish.rs`.
//!
//! Why D* Lite: it searches from the goal towards the rover, so the cells
//! whose costs change most often (patches of newly seen terrain ahead of the
//! rover, the transient window around it, MODEL.md section 3) sit next to
//! the search's *end*, where a repair touches few vertices; the rover moving
//! only bumps `km` instead of invalidating the queue.
//!
//! What each change costs (issue 8):
//! - a patch costs its poses: every edge whose source or destination pose
//!   reads a changed cell gets a new record ([`EdgeRecord`](crate::plan::EdgeRecord): the quantized
//!   destination pose and the exact signed-mode bit);
//! - a window move or a curve switch costs only its vertex updates: the
//!   poses are kept in the records, so only the slip source of the cells
//!   whose source changes is re-coded and their incoming edges re-priced
//!   from the slip tables;
//! - a new goal restarts the search in place; an unchanged goal costs
//!   nothing;
//! - "no path from the rover" is reported before any search when the
//!   rover's cell has no edge out;
//! - a repair that reads more than [`REPAIR_READ_FRACTION`](super::replan::REPAIR_READ_FRACTION) of the edge
//!   costs the last fresh search read restarts as a fresh search instead,
//!   so a far-reaching change costs about one search, not several.
//!
//! Bounds. All memory is reserved in [`IncrementalPlanner::new`] from the
//! [`MemoryLayout`] and refused with [`BudgetExceeded`](super::budget::BudgetExceeded) if it does not fit;
//! nothing allocates afterwards. A replan that reaches
//! `max_expansions_per_replan` stops with [`ReplanStatus::Exhausted`] and
//! keeps the published path; the next replan resumes the same repair.

use super::budget::{MemoryLayout, PlannerConfig};
use super::dstar::DStar;
use super::edge_store::EdgeStore;
use super::edges::EdgeEvaluator;
use super::footprint::footprint_cells;
use super::grid::{self, Cell, DIRECTIONS, check_inside};
use super::heading::{Route, SearchKind, TurnCost, horizon_cells, turn_cost};
use super::heading_search::HeadingSearch;
use super::patch::ChangeEffect;
use super::planner_errors::{PlannerError, TuningError, check_hysteresis};
use super::pose_rows::PoseRows;
use super::publish::Published;
use super::window::TransientWindow;
use super::worker::{RecordWorker, RowTask};
use crate::model::{CostModel, Traversability};
use crate::terrain::Dem;

/// A change covering more than this fraction of the map's cells falls back
/// to recomputing every edge and restarting the search.
pub const FULL_REPLAN_FRACTION: f64 = 0.5;

/// D* Lite planner with every buffer reserved up front.
///
/// Build it once for a map, then in the rover's loop tell it what changed
/// (the rover's cell, new terrain, the transient window, a new goal) and
/// [`replan`](Self::replan); nothing allocates after [`new`](Self::new).
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{Cell, ElevationPatch, IncrementalPlanner, ReplanStatus};
/// use slipnav::terrain::Dem;
///
/// let n = 60;
/// let mut dem = Dem::new(n, n, 0.1, (0..n * n).map(|i| 0.004 * (i % n) as f32).collect())?;
/// let profile = Profile::builtin()?;
/// let mut planner = IncrementalPlanner::new(
///     &dem,
///     profile.traversability.clone(),
///     CostModel::Proposed,
///     profile.planner,
///     Cell::new(10, 10),
///     Cell::new(50, 45),
///     None,
/// )?;
/// assert_eq!(planner.replan()?.status, ReplanStatus::Replaced);
///
/// // The rover drives three cells along the path and maps a bump ahead.
/// let next = planner.cell_of(planner.published_path()[3]);
/// planner.set_start(next)?;
/// let bump = [0.3f32; 16];
/// let patch = ElevationPatch { row0: 30, col0: 30, rows: 4, cols: 4, elevations_m: &bump };
/// planner.apply_changes(&mut dem, None, Some(&patch))?;
/// let report = planner.replan()?;
/// assert!(report.search_cost.is_some());
/// assert_eq!(planner.cell_of(planner.published_path()[0]), next);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct IncrementalPlanner {
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) resolution_m: f64,
    pub(super) window: Option<TransientWindow>,
    /// Source code the window's cells carry (0 without a window).
    pub(super) window_code: u8,
    pub(super) config: PlannerConfig,
    layout: MemoryLayout,
    pub(super) footprint_cells: usize,
    pub(super) store: EdgeStore,
    pub(super) search: DStar,
    /// Per map row, the columns `span_lo..=span_hi` touched by the patch
    /// being applied (empty: `lo > hi`); scratch of `apply_changes`.
    pub(super) span_lo: Vec<u32>,
    pub(super) span_hi: Vec<u32>,
    /// Pose estimates shared by the edges of one repair, three rows of one
    /// heading at a time (the DEM is fixed meanwhile).
    pub(super) pose_rows: PoseRows,
    /// The source rows of a patch repair (scratch, one per map row).
    pub(super) row_tasks: Vec<RowTask>,
    /// One bit per cell: sources or destinations a batch of changes marked.
    pub(super) dirty: Vec<u64>,
    /// Patch repairs whose records the worker shared.
    pub(super) worker_jobs: usize,
    /// Patch repairs whose share the worker had not started when this
    /// thread was done with its own, so this thread did it.
    pub(super) worker_taken_back: usize,
    /// The second thread for patch records (`worker-threads = 2`).
    pub(super) worker: Option<RecordWorker>,
    pub(super) published: Published,
    pub(super) full_replans: usize,
    /// Edge costs the last fresh search read (the repair budget's scale);
    /// while a fresh search is pending, what it has read so far (it may
    /// take several replans under `max-expansions-per-replan`, and no
    /// repair reads the budget before it settles).
    pub(super) last_fresh_reads: u64,
    /// The search was restarted and has not settled since.
    pub(super) fresh_pending: bool,
    /// The heading-aware search (`search = heading`), or none.
    pub(super) heading: Option<HeadingSearch>,
    /// What a turn in place costs in the heading-aware search.
    pub(super) turn: TurnCost,
    /// The rover's heading, radians (`None`: unknown, its first turn free).
    pub(super) rover_heading: Option<f64>,
    /// Heading-aware searches that fell back on the grid path.
    pub(super) heading_fallbacks: usize,
    /// The cell the last heading-aware search ended at (the goal, or the
    /// horizon cell the grid path goes on from).
    pub(super) heading_end: u32,
    /// The last heading-aware route, while nothing it read has changed
    /// since (a replan with nothing new costs no search).
    pub(super) heading_route_kept: Option<Route>,
}

impl IncrementalPlanner {
    /// Reserves everything the grid of `dem` needs (refused if over the
    /// budget), computes every edge record and prepares the search from
    /// `goal`. The first [`replan`](Self::replan) does the full search.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{Cell, IncrementalPlanner, PlannerConfig, PlannerError, TuningError};
    /// use slipnav::terrain::Dem;
    ///
    /// let dem = Dem::flat(40, 40, 0.1, 0.0)?;
    /// let t = Profile::builtin()?.traversability;
    /// let config = PlannerConfig::DEFAULT;
    /// let model = CostModel::Proposed;
    /// let planner = IncrementalPlanner::new(&dem, t.clone(), model, config, (8, 8), (30, 30), None)?;
    /// assert_eq!((planner.start(), planner.goal()), (Cell::new(8, 8), Cell::new(30, 30)));
    /// assert!(planner.reserved_bytes() <= config.memory_budget_bytes);
    /// // A hysteresis fraction outside [0, 1) is refused, as `set_tuning` refuses it.
    /// let bad = PlannerConfig { hysteresis_fraction: 1.0, ..config };
    /// let refused = IncrementalPlanner::new(&dem, t.clone(), model, bad, (8, 8), (30, 30), None);
    /// assert!(matches!(refused, Err(PlannerError::Tuning(TuningError::HysteresisFraction(_)))));
    /// // So are a budget too small for the grid and an end off the map.
    /// let tiny = PlannerConfig { memory_budget_bytes: 1024, ..config };
    /// let refused = IncrementalPlanner::new(&dem, t.clone(), model, tiny, (8, 8), (30, 30), None);
    /// assert!(matches!(refused, Err(PlannerError::Budget(_))));
    /// let refused = IncrementalPlanner::new(&dem, t, model, config, (8, 8), (40, 30), None);
    /// assert!(matches!(refused, Err(PlannerError::OutsideMap(_))));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        dem: &Dem,
        traversability: Traversability,
        model: CostModel,
        config: PlannerConfig,
        start: impl Into<Cell>,
        goal: impl Into<Cell>,
        window: Option<TransientWindow>,
    ) -> Result<Self, PlannerError> {
        let (start, goal) = (start.into().pair(), goal.into().pair());
        traversability.check()?;
        check_hysteresis(config.hysteresis_fraction)?;
        let (rows, cols) = (dem.rows(), dem.cols());
        check_inside(rows, cols, "start", start)?;
        check_inside(rows, cols, "goal", goal)?;
        let cells = dem.cell_count();
        let horizon_cells = horizon_cells(config.heading_horizon_m, dem.resolution_m());
        let layout = MemoryLayout::for_grid(rows, cols, traversability.curves().len(), config.worker_threads)
            .with_search(config.search, rows, cols, horizon_cells);
        layout.check(config.memory_budget_bytes)?;
        let footprint_cells = footprint_cells(traversability.rover(), dem.resolution_m());
        let start_i = (start.0 * cols + start.1) as u32;
        let goal_i = (goal.0 * cols + goal.1) as u32;
        let h_per_cell = traversability.cost().w_distance * dem.resolution_m();
        let turn = turn_cost(&traversability, horizon_cells);
        let evaluator = EdgeEvaluator::new(&traversability, model, dem.resolution_m());
        let worker = if config.worker_threads > 1 {
            RecordWorker::start(dem, evaluator.clone())
        } else {
            None
        };
        let mut planner = Self {
            rows,
            cols,
            resolution_m: dem.resolution_m(),
            window,
            window_code: 0,
            config,
            layout,
            footprint_cells,
            store: EdgeStore::new(cells, evaluator),
            search: DStar::new(rows, cols, h_per_cell, start_i, goal_i),
            span_lo: vec![u32::MAX; rows],
            span_hi: vec![0; rows],
            pose_rows: PoseRows::new(cols),
            row_tasks: Vec::with_capacity(rows),
            dirty: vec![0; cells.div_ceil(64)],
            worker_jobs: 0,
            worker_taken_back: 0,
            worker,
            published: Published::new(cells),
            full_replans: 0,
            last_fresh_reads: 0,
            fresh_pending: true,
            heading: (config.search == SearchKind::Heading)
                .then(|| HeadingSearch::around(rows, cols, horizon_cells)),
            turn,
            rover_heading: None,
            heading_fallbacks: 0,
            heading_end: goal_i,
            heading_route_kept: None,
        };
        planner.rebuild_all(dem);
        planner.full_replans = 0;
        Ok(planner)
    }

    // ----- accessors -------------------------------------------------------

    /// Rows of the planner's grid.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of the planner's grid.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Budget, hysteresis, expansion bound and threads in use.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Changes hysteresis and expansion bound (the budget is fixed at
    /// `new`); a hysteresis fraction outside `[0, 1)` is refused (as `new`
    /// refuses it) and nothing changes.
    pub fn set_tuning(
        &mut self,
        hysteresis_fraction: f64,
        max_expansions_per_replan: u64,
    ) -> Result<(), TuningError> {
        check_hysteresis(hysteresis_fraction)?;
        self.heading_route_kept = None;
        self.config.hysteresis_fraction = hysteresis_fraction;
        self.config.max_expansions_per_replan = max_expansions_per_replan;
        Ok(())
    }

    /// The buffers reserved in `new`, by purpose.
    pub fn layout(&self) -> &MemoryLayout {
        &self.layout
    }

    /// Bytes held by the planner's buffers (equals `layout().total_bytes()`).
    pub fn reserved_bytes(&self) -> u64 {
        (self.store.reserved_bytes()
            + self.search.reserved_bytes()
            + self.published.reserved_bytes()
            + (self.span_lo.capacity() + self.span_hi.capacity()) * size_of::<u32>()
            + self.row_tasks.capacity() * size_of::<RowTask>()
            + self.dirty.capacity() * size_of::<u64>()
            + self.worker.as_ref().map_or(0, RecordWorker::reserved_bytes)
            + self.heading.as_ref().map_or(0, HeadingSearch::reserved_bytes)
            + self.pose_rows.reserved_bytes()) as u64
    }

    /// Cells around a pose that its wheels can read.
    pub fn footprint_cells(&self) -> usize {
        self.footprint_cells
    }

    /// The current cost of edge `cell -> dir` as the search sees it.
    #[inline]
    pub fn edge_cost(&self, cell: usize, dir: usize) -> f32 {
        match self.search.out_edge(cell, dir) {
            Some((t, edge)) => self.store.cost_with(edge, self.store.code(t)),
            None => f32::INFINITY,
        }
    }

    /// Whether some move leaves the row-major `cell`, on the current costs.
    pub fn has_exit(&self, cell: usize) -> bool {
        (0..DIRECTIONS).any(|dir| self.edge_cost(cell, dir).is_finite())
    }

    /// Whether some move enters the row-major `cell`, on the current costs
    /// (MODEL.md section 4: a goal nothing enters is unreachable).
    pub fn has_entry(&self, cell: usize) -> bool {
        grid::has_entry(self.rows, self.cols, cell, |source, dir| {
            self.edge_cost(source, dir)
        })
    }

    /// Every edge cost, `cell * 8 + dir` (what `EdgeCosts::build` gives for
    /// the current map and window).
    pub fn edge_costs(&self) -> impl Iterator<Item = f32> + '_ {
        (0..self.rows * self.cols * DIRECTIONS).map(|e| self.edge_cost(e / DIRECTIONS, e % DIRECTIONS))
    }

    /// The transient window in use, if any.
    pub fn window(&self) -> Option<&TransientWindow> {
        self.window.as_ref()
    }

    /// The slip-and-cost model in use.
    pub fn traversability(&self) -> &Traversability {
        self.store.evaluator.traversability()
    }

    /// The rover's cell.
    pub fn start(&self) -> Cell {
        self.cell_of(self.search.start)
    }

    /// The goal cell.
    pub fn goal(&self) -> Cell {
        self.cell_of(self.search.goal)
    }

    /// Times a change fell back to a full recompute (after `new`).
    pub fn full_replans(&self) -> usize {
        self.full_replans
    }

    /// The published path from the rover's cell on, row-major indices
    /// (empty when none is published or the rover left it).
    pub fn published_path(&self) -> &[u32] {
        self.published.view(self.search.goal)
    }

    /// The cell of a row-major index.
    #[inline]
    pub fn cell_of(&self, index: u32) -> Cell {
        Cell::new(index as usize / self.cols, index as usize % self.cols)
    }

    fn index_checked(&self, which: &'static str, cell: Cell) -> Result<u32, PlannerError> {
        check_inside(self.rows, self.cols, which, cell)?;
        Ok((cell.row * self.cols + cell.col) as u32)
    }

    pub(super) fn check_map(&self, dem: &Dem) -> Result<(), PlannerError> {
        if dem.rows() != self.rows || dem.cols() != self.cols {
            return Err(PlannerError::MapMismatch {
                rows: dem.rows(),
                cols: dem.cols(),
                expected_rows: self.rows,
                expected_cols: self.cols,
            });
        }
        Ok(())
    }

    /// Restarts the search in place; the next replan searches afresh.
    pub(super) fn restart_search(&mut self) {
        self.heading_route_kept = None;
        self.search.reinit();
        self.fresh_pending = true;
        self.last_fresh_reads = 0;
    }

    // ----- inputs ----------------------------------------------------------

    /// The rover moved to `cell` (D* Lite: `km += h(s_last, s_start)`).
    pub fn set_start(&mut self, cell: impl Into<Cell>) -> Result<(), PlannerError> {
        let s = self.index_checked("start", cell.into())?;
        if s == self.search.start {
            return Ok(());
        }
        self.heading_route_kept = None;
        self.search.km += self.search.heuristic(self.search.last, s);
        self.search.last = s;
        self.search.set_start(s);
        self.published.follow(s, self.cols, self.config.cut_corners);
        Ok(())
    }

    /// A new goal: the search restarts from it (in place). The goal it
    /// already has costs nothing.
    pub fn set_goal(&mut self, cell: impl Into<Cell>) -> Result<(), PlannerError> {
        let goal = self.index_checked("goal", cell.into())?;
        if goal == self.search.goal {
            return Ok(());
        }
        self.search.goal = goal;
        self.restart_search();
        self.full_replans += 1;
        Ok(())
    }

    /// A new risk weight `kappa` (MODEL.md section 3, `cost.risk-std`): the
    /// mean slip tables are refilled and the search restarts; no pose is
    /// evaluated and nothing is allocated. Every edge priced by the mean
    /// changes, so the next replan is a fresh search.
    pub fn set_risk_std(&mut self, dem: &Dem, kappa: f64) -> Result<(), PlannerError> {
        self.check_map(dem)?;
        if !(kappa.is_finite() && kappa >= 0.0) {
            return Err(PlannerError::BadRiskStd(kappa));
        }
        if kappa.to_bits() == self.traversability().cost().risk_std.to_bits() {
            return Ok(());
        }
        self.store.evaluator.set_risk_std(kappa)?;
        self.restart_search();
        Ok(())
    }

    /// A whole new map of the same size: every edge recomputed, search restarted.
    pub fn set_map(&mut self, dem: &Dem) -> Result<ChangeEffect, PlannerError> {
        self.check_map(dem)?;
        self.rebuild_all(dem);
        Ok(self.full_effect(self.rows * self.cols))
    }

    /// New cost parameters (a profile change): every edge recomputed,
    /// search restarted, the tables refilled in place.
    pub fn set_traversability(
        &mut self,
        dem: &Dem,
        traversability: Traversability,
        model: CostModel,
    ) -> Result<ChangeEffect, PlannerError> {
        self.check_map(dem)?;
        traversability.check()?;
        self.search
            .set_h_per_cell(traversability.cost().w_distance * self.resolution_m);
        self.turn = turn_cost(&traversability, self.turn.horizon_cells());
        self.store
            .evaluator
            .set_traversability(traversability, model, self.resolution_m);
        self.store.refresh_code_sets();
        if let Some(w) = &self.worker {
            // A profile change, not the replanning loop: this clone allocates.
            w.set_evaluator(&self.store.evaluator);
        }
        self.rebuild_all(dem);
        Ok(self.full_effect(self.rows * self.cols))
    }

    pub(super) fn full_effect(&self, changed_cells: usize) -> ChangeEffect {
        ChangeEffect {
            changed_cells,
            edges_recomputed: self.store.records.len(),
            edges_changed: 0,
            full_replan: true,
        }
    }
}

#[cfg(test)]
mod tests;
