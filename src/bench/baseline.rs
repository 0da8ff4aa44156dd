//! The `pathfinding` crate's `astar` on the same edge costs and heuristic:
//! the baseline our planners are measured against (benchmarks, `bench
//! replan`) and an independent oracle for tests. Not part of the planning
//! library: `pathfinding` is a dependency of the `harness` feature only.

use crate::plan::{DIRECTIONS, EdgeCosts};
use ordered_float::OrderedFloat;
use std::cell::Cell;

/// Path (row-major cell indices, start first) and cost from
/// `pathfinding::directed::astar::astar` (`None` when there is no path),
/// and how many nodes the crate expanded (calls of the successor function).
pub fn pathfinding_astar(
    costs: &EdgeCosts,
    start: (usize, usize),
    goal: (usize, usize),
) -> (Option<(Vec<usize>, f64)>, usize) {
    let cols = costs.cols();
    let h = costs.heuristic();
    let goal_i = goal.0 * cols + goal.1;
    let expansions = Cell::new(0usize);
    let found = pathfinding::directed::astar::astar(
        &(start.0 * cols + start.1),
        |&cell| {
            expansions.set(expansions.get() + 1);
            (0..DIRECTIONS).filter_map(move |dir| {
                let c = costs.cost(cell, dir);
                if !c.is_finite() {
                    return None;
                }
                costs
                    .neighbour_index(cell, dir)
                    .map(|next| (next, OrderedFloat(f64::from(c))))
            })
        },
        |&cell| {
            OrderedFloat(h.across(
                (cell / cols) as f64 - goal.0 as f64,
                (cell % cols) as f64 - goal.1 as f64,
            ))
        },
        |&cell| cell == goal_i,
    );
    (found.map(|(path, cost)| (path, cost.0)), expansions.get())
}
