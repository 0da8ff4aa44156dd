//! Both cost models on one map and the reduction of expected slip
//! (MODEL.md section 5): `1 - mean_proposed / mean_classical`, where both
//! means come from [`evaluate_path`](super::evaluate_path) with the same
//! slip model, so that the paths compare.

use super::astar::PlanError;
use super::evaluate::PathEvaluation;
use super::grid::Cell;
use super::offline::{PlanReport, plan_on_dem};
use crate::model::{CostModel, Traversability};
use crate::terrain::Dem;

/// The proposed and the classical plan between the same start and goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The plan with the slip-rate-aware cost (eq. 16).
    pub proposed: Result<PlanReport, PlanError>,
    /// The plan with the roll/pitch cost (eq. 8).
    pub classical: Result<PlanReport, PlanError>,
}

impl Comparison {
    /// Plans both cost models from `start` to `goal` and evaluates both paths.
    pub fn on_dem(
        dem: &Dem,
        traversability: &Traversability,
        start: impl Into<Cell>,
        goal: impl Into<Cell>,
    ) -> Self {
        let (start, goal) = (start.into(), goal.into());
        Self {
            proposed: plan_on_dem(dem, traversability, CostModel::Proposed, start, goal),
            classical: plan_on_dem(dem, traversability, CostModel::Classical, start, goal),
        }
    }

    /// The plan of one cost model.
    pub fn outcome(&self, model: CostModel) -> &Result<PlanReport, PlanError> {
        match model {
            CostModel::Proposed => &self.proposed,
            CostModel::Classical => &self.classical,
        }
    }

    /// Reduction of mean expected slip, if both models found a path.
    pub fn reduction(&self) -> Option<f64> {
        let (Ok(p), Ok(c)) = (&self.proposed, &self.classical) else {
            return None;
        };
        slip_reduction(&p.evaluation, &c.evaluation)
    }
}

/// `1 - mean_proposed / mean_classical`; `None` when the classical path is
/// expected not to slip at all (the ratio has no meaning).
pub fn slip_reduction(proposed: &PathEvaluation, classical: &PathEvaluation) -> Option<f64> {
    let classical = classical.slip.mean;
    (classical > 0.0).then(|| 1.0 - proposed.slip.mean / classical)
}

#[cfg(test)]
mod tests;
