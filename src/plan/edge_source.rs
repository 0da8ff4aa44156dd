//! [`EdgeSource`]: where a from-scratch search reads the cost of the moves
//! out of the cell it expands, a whole table ([`EdgeCosts`](super::EdgeCosts))
//! or tiles priced as the search meets them
//! ([`TiledEdgeCosts`](super::TiledEdgeCosts)), so that one A* serves both.

use super::grid::{self, DIRECTIONS, Heuristic};

/// The outgoing edge costs of a grid's cells, `f32::INFINITY` where the
/// edge does not exist, and the heuristic that stays below them. Reading
/// may price (and so take `&mut self`), but a cell's costs are always the
/// same: a source is a function of the map, not of the order it is read in.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{EdgeCosts, EdgeSource};
/// use slipnav::terrain::Dem;
///
/// let dem = Dem::flat(20, 20, 0.1, 0.0)?;
/// let t = Profile::builtin()?.traversability;
/// let costs = EdgeCosts::build(&dem, &t, CostModel::Proposed, None);
/// let mut source = &costs;
/// let centre = 10 * 20 + 10;
/// assert_eq!(source.out_costs(centre)[3], costs.cost(centre, 3));
/// assert!(source.has_exit(centre) && source.has_entry(centre));
/// // The corner cannot be left: the rover would turn off the map.
/// assert!(!source.has_exit(0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait EdgeSource {
    /// Rows of the grid.
    fn rows(&self) -> usize;

    /// Columns of the grid.
    fn cols(&self) -> usize;

    /// The search heuristic for these costs (MODEL.md section 4).
    fn heuristic(&self) -> Heuristic;

    /// The costs of the moves out of `cell` (row-major), by direction;
    /// all `INFINITY` for a cell off the grid.
    fn out_costs(&mut self, cell: usize) -> [f32; DIRECTIONS];

    /// Whether a cell has at least one outgoing edge.
    fn has_exit(&mut self, cell: usize) -> bool {
        self.out_costs(cell).iter().any(|c| c.is_finite())
    }

    /// Whether a cell can be entered from at least one neighbour.
    fn has_entry(&mut self, cell: usize) -> bool {
        let (rows, cols) = (self.rows(), self.cols());
        grid::has_entry(rows, cols, cell, |source, dir| self.out_costs(source)[dir])
    }
}
