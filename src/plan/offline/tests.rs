use super::*;
use crate::config::Profile;
use crate::plan::grid::OFFSETS;

/// A flat 60 x 60 map whose cell (30, 30) is ringed by no-data cells.
fn ringed() -> Dem {
    let mut dem = Dem::flat(60, 60, 0.1, 0.0).unwrap();
    for (dr, dc) in OFFSETS {
        let i = dem.index(30usize.wrapping_add_signed(dr), 30usize.wrapping_add_signed(dc));
        dem.elevations_m_mut()[i] = f32::NAN;
    }
    dem
}

#[test]
fn unusable_ends_are_typed_errors_before_any_search() {
    let t = Profile::builtin().unwrap().traversability;
    let dem = ringed();
    let plan = |s: (usize, usize), g: (usize, usize)| plan_on_dem(&dem, &t, CostModel::Proposed, s, g);
    assert!(plan((10, 10), (50, 50)).is_ok());
    assert!(matches!(
        plan((10, 10), (60, 5)),
        Err(PlanError::OutsideMap(grid::OutsideMap { which: "goal", .. }))
    ));
    assert_eq!(
        plan((31, 30), (50, 50)),
        Err(PlanError::NoData {
            which: "start",
            cell: Cell::new(31, 30)
        })
    );
    assert_eq!(
        plan((30, 30), (50, 50)),
        Err(PlanError::Untraversable {
            which: "start",
            cell: Cell::new(30, 30)
        })
    );
    let into = plan((10, 10), (30, 30));
    assert_eq!(
        into,
        Err(PlanError::Untraversable {
            which: "goal",
            cell: Cell::new(30, 30)
        })
    );
    let text = into.unwrap_err().to_string();
    assert!(text.contains("no move into it"), "{text}");
    // A start that is the goal needs no move.
    assert_eq!(
        plan((30, 30), (30, 30)).map(|r| r.path.cells),
        Ok(vec![Cell::new(30, 30)])
    );
}
