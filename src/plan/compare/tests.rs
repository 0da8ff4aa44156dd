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
