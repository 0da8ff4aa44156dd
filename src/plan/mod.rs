//! Path planning over the 8-connected grid with the MODEL.md costs.
//!
//! - the grid (`grid.rs`: cells, directions, neighbours);
//! - edge costs (MODEL.md section 4): the one edge function (`edges.rs`),
//!   its record (`record.rs`) and slip tables (`table.rs`, with the sand's
//!   records in `table/sand_records.rs`), the f32
//!   rounding (`rounding.rs`), the transient window (`window.rs`), the
//!   shared pose rows (`pose_rows.rs`), the per-grid cost array
//!   (`edge_costs.rs`), the costs priced tile by tile within a budget
//!   (`tiled_costs.rs`) and what a search reads them through
//!   (`edge_source.rs`);
//! - the from-scratch A* (`astar.rs`) and one complete offline plan
//!   (`offline.rs`);
//! - the incremental planner on a fixed memory budget (`budget.rs`): its
//!   API and inputs (`incremental.rs`), errors (`planner_errors.rs`),
//!   replan (`replan.rs`, `replan_report.rs`), the D* Lite core
//!   (`dstar.rs`, `heap.rs`), its edge records (`edge_store.rs`), map
//!   changes (`patch.rs`, `footprint.rs`, `changes.rs`, `window_changes.rs`,
//!   `settle.rs`, the record worker `worker.rs`) and publication
//!   (`publish.rs`);
//! - the heading-aware search, a turn in place priced (`heading.rs`), and
//!   the incremental planner's route through it (`heading_replan.rs`);
//! - path evaluation (MODEL.md section 5, `evaluate.rs`), comparison
//!   (`compare.rs`) and the cost tolerance of the oracles (`tolerance.rs`).
//!
//! No IPC, no clocks, no benchmark driver (that is `crate::bench::scenario`).

mod astar;
pub(crate) mod budget;
mod changes;
pub mod compare;
mod dstar;
mod edge_costs;
mod edge_source;
mod edge_store;
mod edges;
mod evaluate;
mod footprint;
mod grid;
mod heading;
mod heading_replan;
mod heading_search;
mod heap;
mod incremental;
mod offline;
mod patch;
mod path_slips;
mod planner_errors;
mod pose_rows;
mod prefetch;
mod publish;
mod record;
mod replan;
mod replan_report;
mod rounding;

mod settle;
mod table;
mod tiled_costs;
mod tolerance;
mod window;
mod window_changes;
mod worker;
mod worker_counts;

pub use astar::{AStar, PlanError, PlannedPath};
pub use budget::{BudgetExceeded, MIB, MemoryLayout, PlannerConfig};
pub use edge_costs::EdgeCosts;
pub use edge_source::EdgeSource;
pub use edges::EdgeEvaluator;
pub use evaluate::{PathEvaluation, evaluate_path, expected_slip_of_path, step_expected_slip};
pub use footprint::{MAX_FOOTPRINT_CELLS, footprint_cells};
pub use grid::{
    Cell, DIRECTIONS, Heuristic, OutsideMap, direction_between, neighbour, step_length_m, wrap_angle,
};
pub use heading::{HeadingEnd, Remaining, SearchKind, TurnCost, path_cost};
pub use heading_search::HeadingSearch;
pub use heap::HeapFull;
pub use incremental::IncrementalPlanner;
pub use offline::{PlanReport, check_on_data, check_usable_ends, plan_on_dem};
pub use patch::{ChangeEffect, ElevationPatch};
pub use path_slips::PathSlips;
pub use planner_errors::{PlannerError, ReplanError, TuningError};
pub use record::EdgeRecord;
pub use replan_report::{ReplanReport, ReplanStatus};

pub use table::{CostTable, SAND_TERM_BOUND, SLIP_TERM_BOUND, SLOPE_LIMIT_PER_RAD, slip_term_bound};
pub use tiled_costs::{TILE_SIDE, TiledEdgeCosts};
pub use tolerance::{cost_tolerance, costs_disagree, heading_undercuts};
pub use window::TransientWindow;
