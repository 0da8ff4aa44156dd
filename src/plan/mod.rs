//! Path planning over the 8-connected grid with the MODEL.md costs:
//! edge-cost tables, the from-scratch A*, the incremental D* Lite planner
//! on a fixed memory budget, and path evaluation (MODEL.md section 5).
//! No IPC, no clocks.

mod astar;
mod baseline;
pub mod budget;
mod edges;
mod evaluate;
pub mod grid;
pub mod heap;
pub mod incremental;
mod pose_cache;
pub mod scenario;

pub use astar::{AStar, PlanError, PlannedPath};
pub use baseline::{pathfinding_astar, pathfinding_astar_counted};
pub use edges::{EdgeCosts, TransientWindow};
pub use evaluate::{PathEvaluation, evaluate_path, expected_slip_of_path, step_expected_slip};
pub use incremental::{ElevationPatch, IncrementalPlanner, PlannerError, ReplanReport, ReplanStatus};

use crate::model::{CostModel, Traversability};
use crate::terrain::Dem;

/// One complete offline plan: the path and its evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanReport {
    pub path: PlannedPath,
    pub evaluation: PathEvaluation,
}

/// Builds the edge costs for `model`, plans from `start` to `goal` and
/// evaluates the path.
pub fn plan_on_dem(
    dem: &Dem,
    traversability: &Traversability,
    model: CostModel,
    start: (usize, usize),
    goal: (usize, usize),
) -> Result<PlanReport, PlanError> {
    let costs = EdgeCosts::build(dem, traversability, model, None);
    let mut search = AStar::new(dem.cell_count());
    let path = search.search(&costs, start, goal, traversability.cost.w_distance)?;
    let evaluation = evaluate_path(dem, traversability, &costs, &path.cells);
    Ok(PlanReport { path, evaluation })
}
