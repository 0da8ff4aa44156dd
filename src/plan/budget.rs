//! Memory budget of the incremental planner (issue 3): what a grid of
//! `rows x cols` cells needs, computed before anything is allocated, and the
//! typed refusal when the profile's budget is too small (ARCHITECTURE.md,
//! "A memory budget is configuration plus a typed failure, never growth").
//!
//! Per cell (MODEL.md section 1: 8 moves per cell):
//! - edge records, `u32 x 8` (outgoing moves, `cell * 8 + dir`: the
//!   quantized destination pose and the signed-mode bit, `plan::table`): 32 B
//! - `g` and `rhs`, `f32` each: 8 B
//! - open list: position `u32` (4 B) + slot `{k1: f32, k2: f32, cell: u32}`
//!   (12 B), one slot per cell because a cell is queued at most once: 16 B
//! - published path, `u32` per cell (a path visits a cell at most once): 4 B
//!
//! Total 60 B per cell, plus the slip source code of each cell (2 bits,
//! `edge_store.rs`), 8 B per map row (the patch pass's touched column span
//! per row, two `u32`), the pose estimates shared by the edges of one
//! repair (`pose_rows::PoseRows`: three rows of one heading, 96 B per column)
//! and the slip
//! tables (`plan::table`: 16 KiB per curve set, 213 KB for Table 2). The
//! DEM itself (4 B per cell) belongs to the map owner and is not counted.
//!
//! The heading-aware search (`planner.search = "heading"`,
//! `heading_search.rs`) adds 61 B per cell of its frame, the square within
//! its horizon of the rover (63 x 63 cells for 3 m), and 48 KiB; without a
//! horizon its frame is the whole grid.

use super::edge_store::EdgeStore;
use super::grid::DIRECTIONS;
use super::heading::SearchKind;
use super::heading_search::HeadingSearch;
use super::heap::IndexedHeap;
use super::pose_rows::PoseRows;
use super::table::CostTable;
use super::worker::RecordWorker;
use thiserror::Error;

/// One mebibyte.
pub const MIB: u64 = 1 << 20;

/// Planner settings from the profile's `[planner]` section.
///
/// ```
/// use slipnav::plan::{MIB, MemoryLayout, PlannerConfig};
///
/// let config = PlannerConfig::DEFAULT;
/// assert_eq!(config.memory_budget_bytes, 64 * MIB);
/// assert!((0.0..1.0).contains(&config.hysteresis_fraction));
/// // A 500 x 500 grid with 13 curves fits the default budget, 2000 x 2000 does not.
/// let small = MemoryLayout::for_grid(500, 500, 13, config.worker_threads);
/// assert!(small.check(config.memory_budget_bytes).is_ok());
/// let large = MemoryLayout::for_grid(2000, 2000, 13, config.worker_threads);
/// let refused = large.check(config.memory_budget_bytes).unwrap_err();
/// assert_eq!((refused.needed, refused.limit), (large.total_bytes(), 64 * MIB));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// The most the planner may reserve, bytes.
    pub memory_budget_bytes: u64,
    /// A new path replaces the published one only if it is cheaper by this
    /// fraction of the published path's current cost, in `[0, 1)`.
    pub hysteresis_fraction: f64,
    /// Vertex expansions allowed per replan; 0 = unbounded.
    pub max_expansions_per_replan: u64,
    /// Threads that compute a patch's edge records: 1 = the caller's only,
    /// 2 = the caller's and one worker started in `new`.
    pub worker_threads: usize,
    /// The grid search, or the heading-aware one (turns priced).
    pub search: SearchKind,
    /// A rover that cut a diagonal move's corner into the cell beside it
    /// stays on the published path instead of voiding it
    /// (`Published::follow` in `publish.rs`).
    pub cut_corners: bool,
    /// How far from the rover the heading-aware search prices turns,
    /// metres; beyond, it goes on by the grid search's cost-to-go (0: the
    /// whole route).
    pub heading_horizon_m: f64,
}

impl PlannerConfig {
    /// The grid search on the `paper-rover` budget: 64 MiB, 2 %, unbounded,
    /// two threads; its optimum is a from-scratch A*'s, which the tests and
    /// the doc examples compare it with.
    pub const DEFAULT: Self = Self {
        memory_budget_bytes: 64 * MIB,
        hysteresis_fraction: 0.02,
        max_expansions_per_replan: 0,
        worker_threads: 2,
        search: SearchKind::Grid,
        cut_corners: false,
        heading_horizon_m: 3.0,
    };

    /// The `paper-rover` profile's planner: [`DEFAULT`](Self::DEFAULT) with
    /// the heading-aware search and a rover that cuts a corner keeping its
    /// path (docs/closed-loop.md, "Heading-aware search").
    pub const PAPER_ROVER: Self = Self {
        search: SearchKind::Heading,
        cut_corners: true,
        ..Self::DEFAULT
    };
}

/// The budget does not cover what the grid needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error(
    "planner needs {needed} bytes ({needed_mib:.2} MiB) for the map but the memory budget is {limit} bytes ({limit_mib:.2} MiB)",
    needed_mib = *needed as f64 / MIB as f64,
    limit_mib = *limit as f64 / MIB as f64
)]
pub struct BudgetExceeded {
    /// Bytes the planner needs for the grid.
    pub needed: u64,
    /// The memory budget, bytes.
    pub limit: u64,
}

/// Sizes of every buffer the planner reserves for one grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryLayout {
    /// Cells of the grid.
    pub cells: usize,
    /// Edge records, 8 per cell.
    pub edge_cost_bytes: u64,
    /// D* Lite's `g` and `rhs`.
    pub g_rhs_bytes: u64,
    /// The indexed open list.
    pub open_list_bytes: u64,
    /// The published path.
    pub path_bytes: u64,
    /// Per-row column spans of a patch being applied.
    pub row_span_bytes: u64,
    /// Pose estimates shared by the edges of one repair (three map rows).
    pub pose_cache_bytes: u64,
    /// Slip source codes (2 bits per cell) and change marks (1 bit).
    pub source_code_bytes: u64,
    /// Slip tables (fixed per curve set).
    pub table_bytes: u64,
    /// The record worker's buffers (0 with one thread).
    pub worker_bytes: u64,
    /// The heading-aware search's states (0 for the grid search).
    pub heading_bytes: u64,
}

impl MemoryLayout {
    /// Bytes per cell of the layout (see the module doc).
    pub const BYTES_PER_CELL: u64 =
        (DIRECTIONS * size_of::<f32>() + 2 * size_of::<f32>() + IndexedHeap::bytes_for(1) + size_of::<u32>())
            as u64;

    /// Bytes per map row (touched spans and the patch pass's row tasks).
    pub const BYTES_PER_ROW: u64 = (2 * size_of::<u32>() + 3 * size_of::<u32>()) as u64;

    /// The layout for a `rows x cols` grid, `curve_count` curves and
    /// `worker_threads` (saturating: a huge grid just fails the budget).
    pub fn for_grid(rows: usize, cols: usize, curve_count: usize, worker_threads: usize) -> Self {
        let cells = rows.saturating_mul(cols);
        let n = cells as u64;
        Self {
            worker_bytes: if worker_threads > 1 {
                RecordWorker::bytes_for(rows)
            } else {
                0
            },
            // 2-bit source codes and the 1-bit dirty marks.
            source_code_bytes: EdgeStore::bytes_for(cells)
                .saturating_sub(n.saturating_mul((DIRECTIONS * size_of::<u32>()) as u64))
                + (cells.div_ceil(64) * size_of::<u64>()) as u64,
            table_bytes: CostTable::bytes_for(curve_count) as u64,
            row_span_bytes: (rows as u64).saturating_mul(Self::BYTES_PER_ROW),
            cells,
            edge_cost_bytes: n.saturating_mul((DIRECTIONS * size_of::<f32>()) as u64),
            g_rhs_bytes: n.saturating_mul(2 * size_of::<f32>() as u64),
            open_list_bytes: n.saturating_mul(IndexedHeap::bytes_for(1) as u64),
            path_bytes: n.saturating_mul(size_of::<u32>() as u64),
            pose_cache_bytes: PoseRows::bytes_for(cols),
            heading_bytes: 0,
        }
    }

    /// This layout with the buffers of `search` on a `rows x cols` grid
    /// (the heading-aware search's states, [`HeadingSearch::BYTES_PER_CELL`]
    /// per cell of its frame: the square within `horizon_cells` of the
    /// rover, or the whole grid without a horizon).
    ///
    /// ```
    /// use slipnav::plan::{HeadingSearch, MemoryLayout, SearchKind};
    ///
    /// let grid = MemoryLayout::for_grid(512, 512, 10, 2);
    /// let heading = grid.with_search(SearchKind::Heading, 512, 512, 30);
    /// assert_eq!(heading.total_bytes() - grid.total_bytes(), HeadingSearch::bytes_for(512, 512, 30));
    /// // Still under 64 B per cell of the map.
    /// assert!(heading.total_bytes() < 64 * 512 * 512);
    /// assert_eq!(grid.with_search(SearchKind::Grid, 512, 512, 30), grid);
    /// ```
    pub fn with_search(mut self, search: SearchKind, rows: usize, cols: usize, horizon_cells: usize) -> Self {
        self.heading_bytes = match search {
            SearchKind::Grid => 0,
            SearchKind::Heading => HeadingSearch::bytes_for(rows, cols, horizon_cells),
        };
        self
    }

    /// Total bytes reserved.
    pub fn total_bytes(&self) -> u64 {
        self.edge_cost_bytes
            .saturating_add(self.g_rhs_bytes)
            .saturating_add(self.open_list_bytes)
            .saturating_add(self.path_bytes)
            .saturating_add(self.row_span_bytes)
            .saturating_add(self.pose_cache_bytes)
            .saturating_add(self.source_code_bytes)
            .saturating_add(self.table_bytes)
            .saturating_add(self.worker_bytes)
            .saturating_add(self.heading_bytes)
    }

    /// Refuses the layout if it does not fit `budget_bytes`.
    pub fn check(&self, budget_bytes: u64) -> Result<(), BudgetExceeded> {
        let needed = self.total_bytes();
        if needed > budget_bytes {
            Err(BudgetExceeded {
                needed,
                limit: budget_bytes,
            })
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests;
