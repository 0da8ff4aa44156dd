//! Oracles for the from-scratch A*: on random small DEMs its cost equals a
//! plain Dijkstra's over the same edges (and the `pathfinding` crate's A*),
//! and the reported cost equals the sum of the path's edge costs.
#![expect(clippy::unwrap_used, reason = "test helpers: a failed set-up aborts the test")]

use proptest::prelude::*;
use slipnav::bench::baseline::pathfinding_astar;
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::{AStar, DIRECTIONS, EdgeCosts, PlanError, SAND_TERM_BOUND, direction_between};
use slipnav::terrain::Dem;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Textbook Dijkstra over the edge table, with no heuristic and no reuse.
fn dijkstra(costs: &EdgeCosts, start: usize, goal: usize) -> Option<f64> {
    let mut dist = vec![f64::INFINITY; costs.cell_count()];
    let mut heap = BinaryHeap::new();
    dist[start] = 0.0;
    heap.push(Reverse((0u64, start)));
    while let Some(Reverse((bits, cell))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[cell] {
            continue;
        }
        if cell == goal {
            return Some(d);
        }
        for dir in 0..DIRECTIONS {
            let c = costs.cost(cell, dir);
            if let (true, Some(next)) = (c.is_finite(), costs.neighbour_index(cell, dir)) {
                let nd = d + f64::from(c);
                if nd < dist[next] {
                    dist[next] = nd;
                    // Non-negative floats order like their bit patterns.
                    heap.push(Reverse((nd.to_bits(), next)));
                }
            }
        }
    }
    None
}

fn dem_strategy() -> impl Strategy<Value = Dem> {
    (10usize..24, 10usize..24).prop_flat_map(|(rows, cols)| {
        // Heights up to +-0.02 m on 0.1 m cells: some edges beyond the
        // 10 degree limits, most within, a few no-data holes.
        prop::collection::vec(
            prop_oneof![40 => -0.02f32..0.02f32, 1 => Just(f32::NAN)],
            rows * cols,
        )
        .prop_map(move |z| Dem::new(rows, cols, 0.1, z).unwrap())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn astar_cost_equals_dijkstra_and_the_sum_of_its_edges(
        dem in dem_strategy(),
        s in (0usize..1000, 0usize..1000),
        g in (0usize..1000, 0usize..1000),
        proposed in any::<bool>(),
    ) {
        let profile = Profile::builtin().unwrap();
        let model = if proposed { CostModel::Proposed } else { CostModel::Classical };
        let costs = EdgeCosts::build(&dem, &profile.traversability, model, None);
        // Wheels sit up to 3 cells from the centre: keep start and goal
        // where a pose can exist, mostly; the border is still searched.
        let inner = |v: usize, n: usize| 3 + v % (n - 6);
        let start = (inner(s.0, dem.rows()), inner(s.1, dem.cols()));
        let goal = (inner(g.0, dem.rows()), inner(g.1, dem.cols()));
        let start_i = dem.index(start.0, start.1);
        let goal_i = dem.index(goal.0, goal.1);
        let oracle = dijkstra(&costs, start_i, goal_i);
        let found = AStar::new(dem.cell_count()).search(&costs, start, goal);
        let crate_astar = pathfinding_astar(&costs, start, goal).0;
        match (oracle, found) {
            (None, Err(PlanError::NoPath { .. })) => prop_assert!(crate_astar.is_none()),
            (Some(best), Ok(path)) => {
                prop_assert!((path.cost - best).abs() <= 1e-9 * best.max(1.0), "astar {} dijkstra {}", path.cost, best);
                let (_, other) = crate_astar.expect("pathfinding finds a path too");
                prop_assert!((other - best).abs() <= 1e-9 * best.max(1.0));
                prop_assert_eq!(path.cells.first(), Some(&start.into()));
                prop_assert_eq!(path.cells.last(), Some(&goal.into()));
                let mut sum = 0.0;
                for pair in path.cells.windows(2) {
                    let dir = direction_between(pair[0], pair[1]);
                    prop_assert!(dir.is_some(), "{:?} is not a move", pair);
                    let c = costs.cost(dem.index(pair[0].row, pair[0].col), dir.unwrap());
                    prop_assert!(c.is_finite(), "path uses a missing edge {:?}", pair);
                    sum += f64::from(c);
                }
                prop_assert!((sum - path.cost).abs() <= 1e-9 * sum.max(1.0), "sum {} cost {}", sum, path.cost);
            }
            (oracle, found) => prop_assert!(false, "dijkstra {:?} vs astar {:?}", oracle, found),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    /// The table-based costs (what every planner uses) give optimal plans
    /// within 1e-4 of the MODEL.md optimum (`EdgeCosts::build_exact`, f64
    /// with the exact curves), with and without the risk term; the default
    /// cost's sand records within their own bound (`SAND_TERM_BOUND` of an
    /// edge's cost, and one f32 step).
    #[test]
    fn table_cost_plans_agree_with_the_exact_model_optimum_within_their_bounds(
        dem in dem_strategy(),
        s in (0usize..1000, 0usize..1000),
        g in (0usize..1000, 0usize..1000),
        kappa in prop_oneof![Just(0.0), 0.0..1.0f64],
        all_curves in any::<bool>(),
    ) {
        // The paper's cost in mode `all` (PAPER_COST_TOML ends inside its
        // [cost] table), or the default cost (the sand's prediction, which
        // has no spread: it refuses a kappa above 0).
        let text = if all_curves {
            format!("{}curve-mode = \"all\"\n", slipnav::config::PAPER_COST_TOML)
        } else {
            String::new()
        };
        let mut t = Profile::from_toml_str(&text, "t").unwrap().traversability;
        if all_curves || kappa == 0.0 {
            t.set_risk_std(kappa).unwrap();
        } else {
            prop_assert!(t.set_risk_std(kappa).is_err());
        }
        let table = EdgeCosts::build(&dem, &t, CostModel::Proposed, None);
        let exact = EdgeCosts::build_exact(&dem, &t, CostModel::Proposed, None);
        let inner = |v: usize, n: usize| 3 + v % (n - 6);
        let start = (inner(s.0, dem.rows()), inner(s.1, dem.cols()));
        let goal = (inner(g.0, dem.rows()), inner(g.1, dem.cols()));
        let mut search = AStar::new(dem.cell_count());
        let a = search.search(&table, start, goal).map(|p| p.cost);
        let b = search.search(&exact, start, goal).map(|p| p.cost);
        let bound = if all_curves { 1e-4 } else { SAND_TERM_BOUND + 2.0 * f64::from(f32::EPSILON) };
        match (a, b) {
            (Ok(a), Ok(b)) => prop_assert!((a - b).abs() <= bound * b, "table {} exact {}", a, b),
            (Err(_), Err(_)) => {}
            (a, b) => prop_assert!(false, "table {:?} vs exact {:?}: existence differs", a, b),
        }
    }
}

#[test]
fn on_the_default_maps_the_proposed_cost_has_less_expected_slip_than_the_classical() {
    let profile = Profile::builtin().unwrap();
    for kind in [
        slipnav::terrain::TerrainKind::Crater,
        slipnav::terrain::TerrainKind::Rough,
    ] {
        let mut proposed = 0.0;
        let mut classical = 0.0;
        for seed in 1..=3 {
            let spec = slipnav::terrain::TerrainSpec {
                kind,
                seed,
                size_m: 20.0,
                resolution_m: 0.1,
            };
            let dem = slipnav::terrain::generate(&spec).unwrap();
            let t = &profile.traversability;
            let p = slipnav::plan::plan_on_dem(&dem, t, CostModel::Proposed, (10, 10), (180, 180)).unwrap();
            let c = slipnav::plan::plan_on_dem(&dem, t, CostModel::Classical, (10, 10), (180, 180)).unwrap();
            proposed += p.evaluation.slip.mean;
            classical += c.evaluation.slip.mean;
            // Each model is optimal for its own cost.
            assert!(p.path.cost > 0.0 && c.path.cost > 0.0);
        }
        assert!(
            proposed < classical,
            "{kind:?}: proposed {proposed} classical {classical}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]

    /// The search heuristic (`w_d` times the octile distance) never
    /// overestimates: it is consistent across every edge of the map (so
    /// admissible, with h = 0 at the goal) and below the optimal cost
    /// Dijkstra finds, for the default cost, the paper's and the classical.
    #[test]
    fn the_heuristic_is_consistent_and_never_overestimates(
        dem in dem_strategy(),
        s in (0usize..1000, 0usize..1000),
        g in (0usize..1000, 0usize..1000),
        which in 0usize..3,
    ) {
        let (profile, model) = match which {
            0 => (Profile::builtin().unwrap(), CostModel::Proposed),
            1 => (Profile::builtin_paper_cost().unwrap(), CostModel::Proposed),
            _ => (Profile::builtin().unwrap(), CostModel::Classical),
        };
        let costs = EdgeCosts::build(&dem, &profile.traversability, model, None);
        let h = costs.heuristic();
        let inner = |v: usize, n: usize| 3 + v % (n - 6);
        let start = (inner(s.0, dem.rows()), inner(s.1, dem.cols()));
        let goal = (inner(g.0, dem.rows()), inner(g.1, dem.cols()));
        let to_goal = |cell: usize| {
            let (r, c) = (cell / dem.cols(), cell % dem.cols());
            h.across(r as f64 - goal.0 as f64, c as f64 - goal.1 as f64)
        };
        prop_assert_eq!(to_goal(dem.index(goal.0, goal.1)), 0.0);
        for cell in 0..costs.cell_count() {
            for dir in 0..DIRECTIONS {
                let c = costs.cost(cell, dir);
                if let (true, Some(next)) = (c.is_finite(), costs.neighbour_index(cell, dir)) {
                    prop_assert!(to_goal(cell) <= f64::from(c) + to_goal(next), "cell {} dir {}", cell, dir);
                }
            }
        }
        if let Some(best) = dijkstra(&costs, dem.index(start.0, start.1), dem.index(goal.0, goal.1)) {
            prop_assert!(to_goal(dem.index(start.0, start.1)) <= best);
        }
    }
}
