//! [`EdgeCosts`]: the cost of every move `(cell, dir)` of a grid on one
//! flat array for the from-scratch searches (MODEL.md section 4),
//! `f32::INFINITY` where the edge does not exist, built by the one edge
//! function [`EdgeEvaluator`] in bands of rows.

use super::edge_source::EdgeSource;
use super::edges::EdgeEvaluator;
use super::grid::{DIRECTIONS, Heuristic, neighbour};
use super::pose_rows::{PoseRows, records_of_rows};
use super::window::TransientWindow;
use crate::model::{CostModel, Traversability};
use crate::terrain::Dem;

/// Outgoing edge costs of every cell, indexed `cell * 8 + dir`, with the
/// distance weight `w_d` they were computed for: the searches take their
/// heuristic from the table ([`heuristic`](Self::heuristic)), so it always
/// matches the costs it must stay below.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{DIRECTIONS, EdgeCosts};
/// use slipnav::terrain::Dem;
///
/// let dem = Dem::flat(40, 40, 0.1, 0.0)?;
/// let t = Profile::builtin()?.traversability;
/// let costs = EdgeCosts::build(&dem, &t, CostModel::Proposed, None);
/// assert_eq!(costs.as_slice().len(), 40 * 40 * DIRECTIONS);
/// let centre = 20 * 40 + 20;
/// assert!(costs.has_exit(centre) && costs.has_entry(centre));
/// // On flat ground a move costs at least w_d times its length, and the
/// // heuristic stays below it.
/// let east = f64::from(costs.cost(centre, 0));
/// assert!(east >= costs.w_distance() * 0.1 * (1.0 - 1e-6));
/// assert!(costs.heuristic().across(0.0, 1.0) <= east);
/// assert!(costs.cost(centre, 1) > costs.cost(centre, 0));
/// // In the corner the rover cannot turn in place: no edge leaves it.
/// assert!(!costs.has_exit(0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeCosts {
    rows: usize,
    cols: usize,
    resolution_m: f64,
    w_distance: f64,
    costs: Vec<f32>,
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

    /// Whether a cell has at least one outgoing edge ([`EdgeSource::has_exit`]).
    pub fn has_exit(&self, cell: usize) -> bool {
        EdgeSource::has_exit(&mut &*self, cell)
    }

    /// Whether a cell can be entered from at least one neighbour
    /// ([`EdgeSource::has_entry`]).
    pub fn has_entry(&self, cell: usize) -> bool {
        EdgeSource::has_entry(&mut &*self, cell)
    }

    /// The row-major neighbour of `cell` in `dir`, if inside the grid.
    #[inline]
    pub fn neighbour_index(&self, cell: usize, dir: usize) -> Option<usize> {
        let (r, c) = neighbour(self.rows, self.cols, cell / self.cols, cell % self.cols, dir)?;
        Some(r * self.cols + c)
    }
}

/// A table is a source read in place.
impl EdgeSource for &EdgeCosts {
    fn rows(&self) -> usize {
        self.rows
    }

    fn cols(&self) -> usize {
        self.cols
    }

    fn heuristic(&self) -> Heuristic {
        EdgeCosts::heuristic(self)
    }

    #[inline]
    fn out_costs(&mut self, cell: usize) -> [f32; DIRECTIONS] {
        cell.checked_mul(DIRECTIONS)
            .and_then(|at| self.costs.get(at..at + DIRECTIONS))
            .and_then(|out| <[f32; DIRECTIONS]>::try_from(out).ok())
            .unwrap_or([f32::INFINITY; DIRECTIONS])
    }
}
