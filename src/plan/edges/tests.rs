use super::*;
use crate::model::SlipSource;
use crate::plan::EdgeCosts;
use crate::plan::pose_rows::{PoseRows, records_of_rows};

#[test]
fn table_costs_stay_within_1e4_of_the_exact_model_on_a_crater() {
    let spec = crate::terrain::TerrainSpec {
        kind: crate::terrain::TerrainKind::Crater,
        seed: 3,
        size_m: 4.0,
        resolution_m: 0.1,
    };
    let dem = crate::terrain::generate(&spec).unwrap();
    let t = &crate::config::Profile::builtin_paper_cost()
        .unwrap()
        .traversability;
    let window = TransientWindow {
        centre_m: [2.0, 2.0],
        radius_m: 1.0,
        curve: 4,
    };
    for model in [CostModel::Proposed, CostModel::Classical] {
        let table = EdgeCosts::build(&dem, t, model, Some(&window));
        let exact = EdgeCosts::build_exact(&dem, t, model, Some(&window));
        let mut finite = 0;
        for (a, b) in table.as_slice().iter().zip(exact.as_slice()) {
            assert_eq!(a.is_finite(), b.is_finite(), "existence is decided exactly");
            if a.is_finite() {
                finite += 1;
                assert!(
                    (f64::from(*a) - f64::from(*b)).abs() <= 1e-4 * f64::from(*b),
                    "{a} vs {b}"
                );
            }
        }
        assert!(finite > 1000, "{finite}");
    }
}

#[test]
fn the_table_holds_exactly_what_compute_edge_computes() {
    let spec = crate::terrain::TerrainSpec {
        kind: crate::terrain::TerrainKind::Crater,
        seed: 5,
        size_m: 4.0,
        resolution_m: 0.1,
    };
    let mut dem = crate::terrain::generate(&spec).unwrap();
    let hole = dem.index(20, 17);
    dem.elevations_m_mut()[hole] = f32::NAN;
    let profile = crate::config::Profile::builtin_paper_cost().unwrap();
    let t = &profile.traversability;
    let window = TransientWindow {
        centre_m: [2.0, 1.5],
        radius_m: 0.8,
        curve: 7,
    };
    for model in [CostModel::Proposed, CostModel::Classical] {
        for w in [None, Some(&window)] {
            let table = EdgeCosts::build(&dem, t, model, w);
            let evaluator = EdgeEvaluator::new(t, model, dem.resolution_m());
            let mut finite = 0;
            for cell in 0..dem.cell_count() {
                for dir in 0..DIRECTIONS {
                    let at = (cell / dem.cols(), cell % dem.cols());
                    let one = evaluator.compute_edge(&dem, w, at, dir);
                    assert_eq!(table.cost(cell, dir).to_bits(), one.to_bits(), "{at:?} dir {dir}");
                    finite += usize::from(one.is_finite());
                }
            }
            assert!(finite > dem.cell_count(), "most edges exist: {finite}");
        }
    }
}

/// The records from pose estimates are the reference's, bit for bit, on
/// maps that stress the estimates' guards: level and planar ground
/// (ties of the signed-mode bit), a high datum, holes of no data, a map
/// hardly wider than the rover, and both cost models.
#[test]
fn records_from_pose_estimates_are_the_reference_records_bit_for_bit() {
    let t = crate::config::Profile::builtin_paper_cost()
        .unwrap()
        .traversability;
    let crater = |seed, size_m| {
        crate::terrain::generate(&crate::terrain::TerrainSpec {
            kind: crate::terrain::TerrainKind::Crater,
            seed,
            size_m,
            resolution_m: 0.1,
        })
        .unwrap()
    };
    let n = 36;
    let plane = Dem::new(
        n,
        n,
        0.1,
        (0..n * n)
            .map(|i| 0.01 * (i % n) as f32 + 0.004 * (i / n) as f32)
            .collect(),
    )
    .unwrap();
    let level = Dem::flat(n, n, 0.1, 3.0).unwrap();
    let mut high = crater(7, 4.0);
    for z in high.elevations_m_mut() {
        *z += 2500.0;
    }
    let mut holes = crater(9, 4.0);
    for i in [5 * 40 + 7, 20 * 40 + 20, 21 * 40 + 20, 33 * 40 + 3] {
        holes.elevations_m_mut()[i] = f32::NAN;
    }
    let narrow = crater(3, 1.0);
    let mut sand = t.clone();
    sand.set_cost(crate::model::CostParams {
        slip_prediction: crate::model::cost::SlipPrediction::Sand,
        ..*t.cost()
    })
    .unwrap();
    let mut steady = t.clone();
    steady
        .set_cost(crate::model::CostParams {
            slip_prediction: crate::model::cost::SlipPrediction::Steady,
            slip_objective: crate::model::cost::SlipObjective::Time,
            ..*t.cost()
        })
        .unwrap();
    for (model, t) in [
        (CostModel::Proposed, &t),
        (CostModel::Classical, &t),
        (CostModel::Proposed, &sand),
        (CostModel::Proposed, &steady),
    ] {
        let evaluator = EdgeEvaluator::new(t, model, 0.1);
        for dem in [&plane, &level, &high, &holes, &narrow] {
            let mut rows = PoseRows::new(dem.cols());
            let mut seen = 0;
            records_of_rows(&evaluator, dem, 0..dem.rows(), &mut rows, |at, dir, record| {
                assert_eq!(
                    record,
                    evaluator.record(dem, at, dir),
                    "{model:?} {at:?} dir {dir}"
                );
                seen += usize::from(record.exists());
            });
            assert!(dem.rows() < 20 || seen > dem.cell_count(), "{seen}");
        }
    }
}

#[test]
fn transient_window_applies_only_inside_its_radius() {
    let w = TransientWindow {
        centre_m: [1.0, 1.0],
        radius_m: 0.5,
        curve: 3,
    };
    assert_eq!(
        TransientWindow::source_at(Some(&w), [1.3, 1.4]),
        SlipSource::Curve(3)
    );
    assert_eq!(TransientWindow::source_at(Some(&w), [1.4, 1.4]), SlipSource::Mean);
    assert_eq!(TransientWindow::source_at(None, [1.0, 1.0]), SlipSource::Mean);
}

#[test]
fn a_cell_where_the_rover_cannot_turn_in_place_is_no_node() {
    // Level ground: every pose is within the limits; only the map's
    // edge makes one invalid. The paper rover sweeps a circle of
    // hypot(0.2, 0.2) = 0.283 m when it turns: cells within 0.283 m of
    // the edge (columns 0 to 2 at 0.1 m) have no pose for any heading,
    // although facing east the wheels of column 2 stand on the map.
    let dem = Dem::flat(20, 20, 0.1, 0.0).unwrap();
    let t = crate::config::Profile::builtin_paper_cost()
        .unwrap()
        .traversability;
    let e = EdgeEvaluator::new(&t, CostModel::Classical, 0.1);
    let t = e.traversability();
    assert!((t.rover().turning_radius_m() - 0.2f64.hypot(0.2)).abs() < 1e-12);
    for dir in 0..DIRECTIONS {
        assert!(EdgeEvaluator::pose_for(&dem, t, 10, 2, dir).is_none(), "{dir}");
        assert!(EdgeEvaluator::pose_for(&dem, t, 10, 3, dir).is_some(), "{dir}");
        assert!(EdgeEvaluator::pose_for(&dem, t, 16, 10, dir).is_some(), "{dir}");
        assert!(EdgeEvaluator::pose_for(&dem, t, 17, 10, dir).is_none(), "{dir}");
    }
    // Into the band and out of it: no edge, either way.
    assert!(!e.record(&dem, (10, 3), 4).exists());
    assert!(!e.record(&dem, (10, 2), 0).exists());
    assert_eq!(e.compute_edge_exact(&dem, None, (10, 2), 0), f32::INFINITY);
    assert!(e.record(&dem, (10, 3), 0).exists());
    assert!(e.compute_edge_exact(&dem, None, (10, 3), 0).is_finite());
}
