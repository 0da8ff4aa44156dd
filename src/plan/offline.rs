//! One complete offline plan (MODEL.md sections 4 and 5): the ends
//! checked before any search, the A* search over edge costs priced tile by
//! tile as it meets them (within `TiledEdgeCosts::DEFAULT_BUDGET_BYTES`)
//! and the path's evaluation.

use super::astar::{AStar, PlanError, PlannedPath};
use super::edge_costs::EdgeCosts;
use super::edge_source::EdgeSource;
use super::edges::EdgeEvaluator;
use super::evaluate::{PathEvaluation, evaluate_path_with};
use super::grid::{self, Cell};
use super::tiled_costs::TiledEdgeCosts;
use crate::model::{CostModel, Traversability};
use crate::terrain::Dem;

/// One complete offline plan: the path and its evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanReport {
    /// The least-cost path.
    pub path: PlannedPath,
    /// What the path is expected to do to the rover (MODEL.md section 5).
    pub evaluation: PathEvaluation,
}

/// Refuses a start or goal cell (`which`) that is off `dem` or has no data.
pub fn check_on_data(dem: &Dem, which: &'static str, cell: Cell) -> Result<(), PlanError> {
    grid::check_inside(dem.rows(), dem.cols(), which, cell)?;
    if !dem.is_valid_cell(cell.row, cell.col) {
        return Err(PlanError::NoData { which, cell });
    }
    Ok(())
}

/// Refuses ends no path can use: a start with no move out of it, or a
/// goal with no move into it, within the pose limits of `costs` (both
/// inside its grid). A start that is the goal needs no move.
pub fn check_usable_ends(costs: &EdgeCosts, start: Cell, goal: Cell) -> Result<(), PlanError> {
    let mut table = costs;
    usable_ends(&mut table, start, goal)
}

/// [`check_usable_ends`] over any [`EdgeSource`].
fn usable_ends(costs: &mut impl EdgeSource, start: Cell, goal: Cell) -> Result<(), PlanError> {
    if start == goal {
        return Ok(());
    }
    let cols = costs.cols();
    let index = |c: Cell| c.row * cols + c.col;
    if !costs.has_exit(index(start)) {
        return Err(PlanError::Untraversable {
            which: "start",
            cell: start,
        });
    }
    if !costs.has_entry(index(goal)) {
        return Err(PlanError::Untraversable {
            which: "goal",
            cell: goal,
        });
    }
    Ok(())
}

/// Plans from `start` to `goal` over the edge costs of `model`, priced
/// as the search meets them within 64 MiB ([`TiledEdgeCosts`]), and
/// evaluates the path (MODEL.md sections 4 and 5). Parameters out of
/// range ([`Traversability::check`]), ends off the map, without data or
/// untraversable are refused ([`check_on_data`], [`check_usable_ends`])
/// before any search; [`PlanError::NoPath`] means usable ends that no
/// path joins.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{Cell, plan_on_dem};
/// use slipnav::terrain::Dem;
///
/// // 60 x 60 cells of 0.1 m, rising gently to the east.
/// let n = 60;
/// let dem = Dem::new(n, n, 0.1, (0..n * n).map(|i| 0.004 * (i % n) as f32).collect())?;
/// let profile = Profile::builtin()?;
/// let (start, goal) = (Cell::new(10, 10), Cell::new(50, 45));
/// let report = plan_on_dem(&dem, &profile.traversability, CostModel::Proposed, start, goal)?;
/// assert_eq!(report.path.cells.first(), Some(&start));
/// assert_eq!(report.path.cells.last(), Some(&goal));
/// assert!(report.evaluation.length_m >= 0.1 * 40.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan_on_dem(
    dem: &Dem,
    traversability: &Traversability,
    model: CostModel,
    start: impl Into<Cell>,
    goal: impl Into<Cell>,
) -> Result<PlanReport, PlanError> {
    let (start, goal) = (start.into(), goal.into());
    traversability.check()?;
    check_on_data(dem, "start", start)?;
    check_on_data(dem, "goal", goal)?;
    let evaluator = EdgeEvaluator::new(traversability, model, dem.resolution_m());
    let budget = TiledEdgeCosts::DEFAULT_BUDGET_BYTES;
    TiledEdgeCosts::scoped(dem, &evaluator, None, budget, |costs| {
        usable_ends(costs, start, goal)?;
        let mut search = AStar::new(dem.cell_count());
        let path = search.search_in(costs, start, goal)?;
        let evaluation = evaluate_path_with(dem, traversability, &path.cells, |cell, dir| {
            costs.edge_cost(cell, dir)
        });
        Ok(PlanReport { path, evaluation })
    })
}

#[cfg(test)]
mod tests;
