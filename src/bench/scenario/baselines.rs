//! The baselines of a scenario step (from-scratch A* and
//! `pathfinding::astar` on a cost table kept up to date outside the
//! measurement) and the mission's end points.

use super::*;

use crate::bench::baseline::pathfinding_astar;
use crate::bench::measure::Meter;
use crate::model::{CostModel, Traversability};
use crate::plan::DIRECTIONS;
use crate::plan::{AStar, EdgeCosts, EdgeEvaluator, PlanError, TransientWindow};
use crate::terrain::Dem;

/// Inclusive rectangle of cells.
#[derive(Debug, Clone, Copy)]
pub(super) struct Area {
    pub(super) r0: usize,
    pub(super) r1: usize,
    pub(super) c0: usize,
    pub(super) c1: usize,
}

impl Area {
    pub(super) fn union(self, o: Self) -> Self {
        Self {
            r0: self.r0.min(o.r0),
            r1: self.r1.max(o.r1),
            c0: self.c0.min(o.c0),
            c1: self.c1.max(o.c1),
        }
    }

    pub(super) fn grown(self, by: usize, rows: usize, cols: usize) -> Self {
        Self {
            r0: self.r0.saturating_sub(by),
            r1: (self.r1 + by).min(rows - 1),
            c0: self.c0.saturating_sub(by),
            c1: (self.c1 + by).min(cols - 1),
        }
    }

    pub(super) fn of_window(w: &TransientWindow, res: f64, rows: usize, cols: usize) -> Self {
        let span = |centre: f64, n: usize| {
            let lo = ((centre - w.radius_m) / res).floor().max(0.0) as usize;
            let hi = (((centre + w.radius_m) / res).ceil().max(0.0) as usize).min(n - 1);
            (lo.min(n - 1), hi)
        };
        let (c0, c1) = span(w.centre_m[0], cols);
        let (r0, r1) = span(w.centre_m[1], rows);
        Self { r0, r1, c0, c1 }
    }
}

/// The baselines: their cost table (kept up to date by recomputing whole
/// areas, unmeasured) and A*'s reusable state.
pub(super) struct Baselines {
    /// False: nothing is recomputed or solved (`ScenarioSpec::baselines`).
    pub(super) enabled: bool,
    pub(super) evaluator: EdgeEvaluator,
    pub(super) table: EdgeCosts,
    pub(super) astar: AStar,
}

impl Baselines {
    pub(super) fn recompute(&mut self, dem: &Dem, window: Option<&TransientWindow>, sources: Area) {
        if !self.enabled {
            return;
        }
        // Bounded by the area: its cells x 8 edges.
        for row in sources.r0..=sources.r1 {
            for col in sources.c0..=sources.c1 {
                for dir in 0..DIRECTIONS {
                    let cost = self.evaluator.compute_edge(dem, window, (row, col), dir);
                    self.table.set_cost(row * dem.cols() + col, dir, cost);
                }
            }
        }
    }

    /// Runs both baselines on the table.
    pub(super) fn solve<M: Meter>(
        &mut self,
        meter: &mut M,
        start: (usize, usize),
        goal: (usize, usize),
    ) -> (SolverSample, SolverSample) {
        if !self.enabled {
            return (SolverSample::default(), SolverSample::default());
        }
        let table = &self.table;
        let astar = &mut self.astar;
        let (found, measured) = meter.measure(|| astar.search(table, start, goal));
        let astar_sample = match found {
            Ok(p) => SolverSample {
                measured,
                expansions: p.expansions,
                cost: Some(p.cost),
            },
            Err(PlanError::NoPath { expansions }) => SolverSample {
                measured,
                expansions,
                cost: None,
            },
            Err(_) => SolverSample {
                measured,
                ..SolverSample::default()
            },
        };
        let ((found, expansions), measured) = meter.measure(|| pathfinding_astar(table, start, goal));
        let pf = SolverSample {
            measured,
            expansions,
            cost: found.map(|(_, c)| c),
        };
        (astar_sample, pf)
    }
}

/// Start and goal a margin in from opposite corners, moved along the
/// diagonal until they are connected on the true terrain (a few tries).
pub(super) fn endpoints(
    truth: &Dem,
    t: &Traversability,
    size: usize,
    footprint: usize,
) -> Option<((usize, usize), (usize, usize))> {
    let costs = EdgeCosts::build(truth, t, CostModel::Proposed, None);
    let m = (size / 16).max(footprint + 2).min(size / 2);
    let index = |(r, c): (usize, usize)| r * size + c;
    let candidates = |from_low: bool| {
        (0..size / 4)
            .map(move |k| {
                let d = m + k;
                if from_low {
                    (d, d)
                } else {
                    (size - 1 - d, size - 1 - d)
                }
            })
            .filter(|&cell| costs.has_exit(index(cell)))
            .take(4)
            .collect::<Vec<_>>()
    };
    let mut astar = AStar::new(size * size);
    // At most 4 x 4 searches.
    for &start in &candidates(true) {
        for &goal in &candidates(false) {
            if astar.search(&costs, start, goal).is_ok() {
                return Some((start, goal));
            }
        }
    }
    None
}
