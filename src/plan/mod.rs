//! Path planning over the 8-connected grid with the MODEL.md costs:
//! edge costs (`edges.rs`), the from-scratch A* (`astar.rs`), the
//! incremental planner on a fixed memory budget (API in `incremental.rs`,
//! the D* Lite core in `dstar.rs`, its edge records in `edge_store.rs`,
//! change tracking in `changes.rs`, publication in `publish.rs`), and path
//! evaluation (MODEL.md section 5). No IPC, no clocks, no benchmark
//! driver (that is `bench/scenario.rs`).

mod astar;
pub mod budget;
mod changes;
pub mod compare;
mod dstar;
mod edge_store;
mod edges;
mod evaluate;
pub mod grid;
mod heap;
mod incremental;
mod pose_cache;
mod publish;
pub mod tolerance;
mod worker;

pub use astar::{AStar, PlanError, PlannedPath};
pub use edges::{EdgeCosts, EdgeEvaluator, TransientWindow};
pub use evaluate::{PathEvaluation, evaluate_path, expected_slip_of_path, step_expected_slip};
pub use heap::HeapFull;
pub use incremental::{
    ChangeEffect, ElevationPatch, IncrementalPlanner, MAX_FOOTPRINT_CELLS, PlannerError, ReplanError,
    ReplanReport, ReplanStatus, TuningError, footprint_cells,
};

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
