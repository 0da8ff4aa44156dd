//! Optimal A* over the 8-connected grid on flat preallocated arrays
//! (MODEL.md sections 1 and 4). Heuristic `h = w_d * octile(n, goal)`
//! (scaled by `HEURISTIC_SCALE` for the f32 rounding of the costs),
//! consistent because every edge costs at least `w_d * l`.
//!
//! The search state is reused between calls: per-cell arrays carry a
//! generation stamp so that a new search does not clear them.

use super::edge_costs::EdgeCosts;
use super::edge_source::EdgeSource;
use super::grid::{Cell, DIRECTIONS, OFFSETS, OutsideMap, check_inside};
use crate::model::ParamError;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use thiserror::Error;

/// Why no path came back.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The start or goal cell is off the map.
    #[error(transparent)]
    OutsideMap(#[from] OutsideMap),
    /// A model parameter outside its plausible range.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The start or goal cell has no elevation.
    #[error("{which} cell {cell} has no data")]
    NoData {
        /// "start" or "goal".
        which: &'static str,
        /// The cell.
        cell: Cell,
    },
    /// No move out of the start, or into the goal, is within the pose
    /// limits, so no path can begin or end there.
    #[error("{which} cell {cell} is untraversable: no move {} it is within the pose limits", move_through(.which))]
    Untraversable {
        /// "start" or "goal".
        which: &'static str,
        /// The cell.
        cell: Cell,
    },
    /// Usable ends, but no path joins them.
    #[error("no path from start to goal ({expansions} cells expanded)")]
    NoPath {
        /// Cells the search expanded before it ran out.
        expansions: usize,
    },
    /// The search state is smaller than the map.
    #[error("planner sized for {capacity} cells cannot search a map of {cells}")]
    MapTooLarge {
        /// Cells of the map.
        cells: usize,
        /// Cells the search state was allocated for.
        capacity: usize,
    },
}

/// How a path uses an end: it moves out of the start and into the goal.
fn move_through(which: &str) -> &'static str {
    if which == "goal" { "into" } else { "out of" }
}

/// A found path.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    /// Cells, start first.
    pub cells: Vec<Cell>,
    /// Sum of the stored edge costs along the path.
    pub cost: f64,
    /// Cells taken off the open list.
    pub expansions: usize,
}

/// Open-list entry: smallest `f` first, then smallest cell for
/// determinism. `f >= 0`, so its bit pattern orders like the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct OpenEntry {
    f_bits: u64,
    cell: u32,
}

impl OpenEntry {
    fn new(f: f64, cell: usize) -> Self {
        Self {
            f_bits: f.to_bits(),
            cell: cell as u32,
        }
    }
}

impl Ord for OpenEntry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f_bits
            .cmp(&self.f_bits)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for OpenEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Per-cell search state, kept together so an expansion touches one line.
#[derive(Debug, Clone, Copy)]
struct Node {
    g: f64,
    parent: u32,
    /// `2 * generation` once reached this search, `2 * generation + 1`
    /// once expanded; anything else means untouched (no clearing needed).
    stamp: u32,
}

/// Reusable A* search state for maps of up to `capacity` cells.
///
/// ```
/// use slipnav::plan::{AStar, Cell, DIRECTIONS, EdgeCosts, PlanError, neighbour, step_length_m};
///
/// // A 5 x 5 grid of 1 m cells where every move costs its length.
/// let (rows, cols) = (5, 5);
/// let raw: Vec<f32> = (0..rows * cols * DIRECTIONS)
///     .map(|edge| {
///         let (cell, dir) = (edge / DIRECTIONS, edge % DIRECTIONS);
///         match neighbour(rows, cols, cell / cols, cell % cols, dir) {
///             Some(_) => step_length_m(dir, 1.0) as f32,
///             None => f32::INFINITY,
///         }
///     })
///     .collect();
/// let costs = EdgeCosts::from_raw(rows, cols, 1.0, 1.0, raw).expect("5 x 5 x 8 costs");
/// let mut search = AStar::new(costs.cell_count());
/// let path = search.search(&costs, (0, 0), Cell::new(4, 2))?;
/// assert_eq!(path.cells.first(), Some(&Cell::new(0, 0)));
/// assert_eq!(path.cells.last(), Some(&Cell::new(4, 2)));
/// // Two diagonal moves and two straight ones.
/// assert_eq!(path.cells.len(), 5);
/// assert!((path.cost - (2.0 + 2.0 * 2f64.sqrt())).abs() < 1e-5);
/// // A goal off the map is refused before any search.
/// assert!(matches!(search.search(&costs, (0, 0), (5, 0)), Err(PlanError::OutsideMap(_))));
/// # Ok::<(), PlanError>(())
/// ```
#[derive(Debug)]
pub struct AStar {
    nodes: Vec<Node>,
    generation: u32,
    open: BinaryHeap<OpenEntry>,
}

const NO_PARENT: u32 = u32::MAX;

impl AStar {
    /// Allocates the search state for `capacity` cells.
    pub fn new(capacity: usize) -> Self {
        let untouched = Node {
            g: f64::INFINITY,
            parent: NO_PARENT,
            stamp: 0,
        };
        Self {
            nodes: vec![untouched; capacity],
            generation: 0,
            open: BinaryHeap::with_capacity(capacity.min(1 << 20)),
        }
    }

    fn next_generation(&mut self) {
        self.generation += 1;
        if self.generation >= u32::MAX / 2 {
            // Stamps would wrap and old ones could look current: clear once.
            for node in &mut self.nodes {
                node.stamp = 0;
            }
            self.generation = 1;
        }
    }

    /// Least-cost path from `start` to `goal` over `costs`, with the
    /// heuristic of the distance weight the costs were built for.
    pub fn search(
        &mut self,
        costs: &EdgeCosts,
        start: impl Into<Cell>,
        goal: impl Into<Cell>,
    ) -> Result<PlannedPath, PlanError> {
        let mut table = costs;
        self.search_in(&mut table, start, goal)
    }

    /// [`search`](Self::search) over any [`EdgeSource`]: a table, or tiles
    /// priced as the search meets them ([`TiledEdgeCosts`](super::TiledEdgeCosts)).
    /// The same costs give the same path, cost and expansions.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{AStar, EdgeCosts, EdgeEvaluator, TiledEdgeCosts};
    /// use slipnav::terrain::Dem;
    ///
    /// let n = 90;
    /// let dem = Dem::new(n, n, 0.1, (0..n * n).map(|i| 0.003 * (i / n) as f32).collect())?;
    /// let t = Profile::builtin()?.traversability;
    /// let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
    /// let mut search = AStar::new(dem.cell_count());
    /// let tiled = TiledEdgeCosts::scoped(&dem, &evaluator, None, TiledEdgeCosts::MIN_BUDGET_BYTES, |tiles| {
    ///     search.search_in(tiles, (5, 5), (80, 70))
    /// })?;
    /// let table = EdgeCosts::build_with(&evaluator, &dem, None);
    /// assert_eq!(search.search(&table, (5, 5), (80, 70))?, tiled);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn search_in(
        &mut self,
        costs: &mut impl EdgeSource,
        start: impl Into<Cell>,
        goal: impl Into<Cell>,
    ) -> Result<PlannedPath, PlanError> {
        let (start, goal) = (start.into().pair(), goal.into().pair());
        let (rows, cols) = (costs.rows(), costs.cols());
        let cells = rows * cols;
        if cells > self.nodes.len() {
            return Err(PlanError::MapTooLarge {
                cells,
                capacity: self.nodes.len(),
            });
        }
        check_inside(rows, cols, "start", start)?;
        check_inside(rows, cols, "goal", goal)?;
        self.next_generation();
        self.open.clear();
        let reached = 2 * self.generation;
        let expanded = reached + 1;
        let h = costs.heuristic();
        let heuristic =
            |row: isize, col: isize| h.across((row - goal.0 as isize) as f64, (col - goal.1 as isize) as f64);
        // A finite edge cost implies the neighbour exists (edges off the map
        // are INFINITY), so a neighbour is the cell index plus an offset.
        let step: [isize; DIRECTIONS] = OFFSETS.map(|(dr, dc)| dr * cols as isize + dc);
        let start_i = start.0 * cols + start.1;
        let goal_i = goal.0 * cols + goal.1;
        self.nodes[start_i] = Node {
            g: 0.0,
            parent: NO_PARENT,
            stamp: reached,
        };
        self.open.push(OpenEntry::new(
            heuristic(start.0 as isize, start.1 as isize),
            start_i,
        ));
        let mut expansions = 0usize;
        // Each pop either discards a stale entry or closes a cell; at most
        // 8 pushes per closed cell, so the loop ends within 9 * cells pops.
        // With a consistent heuristic the first pop of a cell carries its
        // final g, so a cell popped again is simply skipped.
        while let Some(entry) = self.open.pop() {
            let cell = entry.cell as usize;
            let Some(node) = self.nodes.get_mut(cell) else {
                continue;
            };
            if node.stamp == expanded {
                continue;
            }
            node.stamp = expanded;
            let g_here = node.g;
            let (row, col) = ((cell / cols) as isize, (cell % cols) as isize);
            expansions += 1;
            if cell == goal_i {
                return Ok(self.trace(goal_i, cols, expansions));
            }
            let out = costs.out_costs(cell);
            for (dir, &cost) in out.iter().enumerate() {
                if !cost.is_finite() {
                    continue;
                }
                let next = cell.wrapping_add_signed(step[dir]);
                let Some(next_node) = self.nodes.get_mut(next) else {
                    continue;
                };
                if next_node.stamp == expanded {
                    continue;
                }
                let g = g_here + f64::from(cost);
                if next_node.stamp != reached || g < next_node.g {
                    *next_node = Node {
                        g,
                        parent: cell as u32,
                        stamp: reached,
                    };
                    let (dr, dc) = OFFSETS[dir];
                    self.open
                        .push(OpenEntry::new(g + heuristic(row + dr, col + dc), next));
                }
            }
        }
        Err(PlanError::NoPath { expansions })
    }

    fn trace(&self, goal: usize, cols: usize, expansions: usize) -> PlannedPath {
        let mut cells = Vec::new();
        let mut at = goal as u32;
        // A parent chain visits each cell once, so it is at most `len` long.
        for _ in 0..self.nodes.len() {
            let i = at as usize;
            cells.push(Cell::new(i / cols, i % cols));
            at = self.nodes.get(i).map_or(NO_PARENT, |n| n.parent);
            if at == NO_PARENT {
                break;
            }
        }
        cells.reverse();
        PlannedPath {
            cells,
            cost: self.nodes.get(goal).map_or(f64::INFINITY, |n| n.g),
            expansions,
        }
    }
}

#[cfg(test)]
mod tests;
