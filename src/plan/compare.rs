//! Both cost models on one map and the reduction of expected slip
//! (MODEL.md section 5): `1 - mean_proposed / mean_classical`, where both
//! means come from [`evaluate_path`](super::evaluate_path) with the same
//! slip model, so that the paths compare.

use super::{Cell, PathEvaluation, PlanError, PlanReport, plan_on_dem};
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
mod tests {
    use super::*;
    use crate::config::Profile;
    use crate::terrain::{TerrainKind, TerrainSpec, generate};

    fn terrain(kind: TerrainKind, size_m: f64) -> Dem {
        generate(&TerrainSpec {
            kind,
            seed: 1,
            size_m,
            resolution_m: 0.1,
        })
        .unwrap()
    }

    #[test]
    fn the_reduction_compares_the_mean_expected_slip_of_both_paths() {
        let profile = Profile::builtin().unwrap();
        let dem = terrain(TerrainKind::Crater, 20.0);
        let t = &profile.traversability;
        let cmp = Comparison::on_dem(&dem, t, Cell::new(10, 10), Cell::new(180, 180));
        let (Ok(p), Ok(c)) = (&cmp.proposed, &cmp.classical) else {
            panic!("both models find a path on the default crater: {cmp:?}");
        };
        assert_eq!(
            cmp.outcome(CostModel::Proposed),
            &plan_on_dem(
                &dem,
                t,
                CostModel::Proposed,
                Cell::new(10, 10),
                Cell::new(180, 180)
            )
        );
        let reduction = cmp.reduction().unwrap();
        assert_eq!(reduction, 1.0 - p.evaluation.slip.mean / c.evaluation.slip.mean);
        // The proposed cost avoids slip that the classical one does not see.
        assert!(reduction > 0.0, "{reduction}");
    }

    #[test]
    fn no_reduction_without_both_paths_or_without_classical_slip() {
        let profile = Profile::builtin().unwrap();
        let flat = terrain(TerrainKind::Flat, 4.0);
        let t = &profile.traversability;
        let cmp = Comparison::on_dem(&flat, t, Cell::new(5, 5), Cell::new(30, 30));
        let mut none = cmp.clone();
        none.classical = Err(PlanError::NoPath { expansions: 3 });
        assert_eq!(none.reduction(), None);
        let (Ok(p), Ok(c)) = (&cmp.proposed, &cmp.classical) else {
            panic!("flat ground has a path: {cmp:?}");
        };
        let mut still = c.evaluation.clone();
        still.slip.mean = 0.0;
        assert_eq!(slip_reduction(&p.evaluation, &still), None);
    }
}
