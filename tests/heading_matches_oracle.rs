//! The incremental planner's heading-aware search (`planner.search =
//! "heading"`, issue 22) against the optimum over cells and headings: after
//! moves along the path, patches of new terrain and a goal change on random
//! DEMs, its optimal cost equals a Dijkstra over (cell, heading) on a fresh
//! `EdgeCosts::build` (a heading search whose heuristic is 0), for both
//! cost models; no search falls back on the grid path, and the published
//! path is priced, turns included, as the planner reports it.

use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::{
    AStar, DIRECTIONS, EdgeCosts, ElevationPatch, HeadingEnd, HeadingSearch, IncrementalPlanner,
    PlannerConfig, Remaining, ReplanStatus, SearchKind, TurnCost, direction_between, neighbour,
};
use slipnav::rng::SplitMix64;
use slipnav::terrain::Dem;

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// Two waves and noise: slopes on both sides of the pose limits.
fn dem(n: usize, seed: u64) -> Result<Dem, Box<dyn std::error::Error>> {
    let mut rng = SplitMix64::new(seed);
    let (a, b) = (rng.next_f64() * 0.3 + 0.1, rng.next_f64() * 0.3 + 0.1);
    let z = (0..n * n)
        .map(|i| {
            let (r, c) = ((i / n) as f64, (i % n) as f64);
            (0.03 * (a * r).sin() + 0.025 * (b * c).cos() + 0.003 * rng.next_f64()) as f32
        })
        .collect();
    Ok(Dem::new(n, n, 0.1, z)?)
}

/// The optimum over cells and headings on a fresh build of the costs.
fn optimum(dem: &Dem, planner: &IncrementalPlanner, model: CostModel, heading: Option<f64>) -> Option<f64> {
    let costs = EdgeCosts::build(dem, planner.traversability(), model, planner.window());
    let (rows, cols) = (dem.rows(), dem.cols());
    let edge = |cell: usize, dir: usize| {
        let c = costs.cost(cell, dir);
        let (r, k) = neighbour(rows, cols, cell / cols, cell % cols, dir)?;
        c.is_finite().then_some((r * cols + k, c))
    };
    let t = planner.traversability();
    let turn = TurnCost::for_rover(t.cost().w_distance, t.rover().track_m);
    let index = |c: slipnav::plan::Cell| c.row * cols + c.col;
    let mut search = HeadingSearch::new(rows, cols);
    match search.search(
        index(planner.start()),
        heading,
        index(planner.goal()),
        &turn,
        edge,
        |_| Remaining::bound(0.0),
        0,
    ) {
        HeadingEnd::Found { cost, .. } => Some(f64::from(cost)),
        _ => None,
    }
}

/// The heading-aware search on one thread, with a horizon of `horizon_m`
/// (0: the whole route).
fn heading_config(horizon_m: f64) -> PlannerConfig {
    PlannerConfig {
        search: SearchKind::Heading,
        worker_threads: 1,
        heading_horizon_m: horizon_m,
        ..PlannerConfig::DEFAULT
    }
}

#[test]
fn the_heading_aware_planner_stays_optimal_through_moves_patches_and_a_new_goal() -> TestResult {
    let profile = Profile::builtin()?;
    let config = heading_config(0.0);
    let n = 36;
    let mut checked = 0;
    for seed in 1..=6u64 {
        for model in [CostModel::Proposed, CostModel::Classical] {
            let mut dem = dem(n, seed)?;
            let t = profile.traversability.clone();
            let mut planner = IncrementalPlanner::new(&dem, t, model, config, (5, 5), (30, 29), None)?;
            let mut rng = SplitMix64::new(seed * 977);
            let mut heading = Some(rng.next_f64() * 6.0 - 3.0);
            for step in 0..8 {
                planner.set_heading(heading);
                let report = planner.replan()?;
                let want = optimum(&dem, &planner, model, heading);
                match (report.search_cost, want) {
                    (Some(got), Some(want)) => {
                        assert!(
                            (got - want).abs() <= 1e-4 * want.max(1.0),
                            "seed {seed} {model:?} step {step}: planner {got} against optimum {want}"
                        );
                        checked += 1;
                    }
                    (None, None) => assert_eq!(report.status, ReplanStatus::NoPath),
                    (got, want) => panic!("seed {seed} {model:?} step {step}: {got:?} against {want:?}"),
                }
                assert!(
                    (planner.published_cost_now() - report.published_cost).abs()
                        <= 1e-9 * report.published_cost.max(1.0)
                        || !report.published_cost.is_finite()
                );
                // Drive two cells along the published path, facing the move.
                let path: Vec<_> = planner
                    .published_path()
                    .iter()
                    .map(|&c| planner.cell_of(c))
                    .collect();
                if path.len() > 3 {
                    let dir = direction_between(path[1], path[2]).ok_or("path cells are neighbours")?;
                    heading = Some(dir as f64 * std::f64::consts::FRAC_PI_4);
                    planner.set_start(path[2])?;
                }
                // New terrain somewhere.
                let (r0, c0) = ((rng.next_u64() % 28) as usize, (rng.next_u64() % 28) as usize);
                let lift = rng.next_f64() * 0.04;
                let bump: Vec<f32> = (0..36)
                    .map(|i| (lift * (1.0 + (i % 6) as f64 / 6.0)) as f32)
                    .collect();
                let patch = ElevationPatch {
                    row0: r0,
                    col0: c0,
                    rows: 6,
                    cols: 6,
                    elevations_m: &bump,
                };
                planner.apply_changes(&mut dem, None, Some(&patch))?;
                if step == 5 {
                    planner.set_goal((8, 30))?;
                }
            }
            assert_eq!(planner.heading_fallbacks(), 0, "seed {seed} {model:?}");
        }
    }
    assert!(checked >= 60, "{checked} replans compared");
    assert_eq!(DIRECTIONS, 8);
    Ok(())
}

#[test]
fn within_a_horizon_the_cost_lies_between_the_grid_optimum_and_the_heading_optimum() -> TestResult {
    let profile = Profile::builtin()?;
    let config = heading_config(1.0);
    let n = 36;
    let mut checked = 0;
    for seed in 1..=6u64 {
        let mut dem = dem(n, seed)?;
        let model = CostModel::Proposed;
        let t = profile.traversability.clone();
        let mut planner = IncrementalPlanner::new(&dem, t, model, config, (5, 5), (30, 29), None)?;
        let mut rng = SplitMix64::new(seed * 31);
        for step in 0..6 {
            let heading = Some(rng.next_f64() * 6.0 - 3.0);
            planner.set_heading(heading);
            let report = planner.replan()?;
            let Some(got) = report.search_cost else {
                continue;
            };
            let costs = EdgeCosts::build(&dem, planner.traversability(), model, planner.window());
            let grid = AStar::new(dem.cell_count())
                .search(&costs, planner.start(), planner.goal())?
                .cost;
            let full = optimum(&dem, &planner, model, heading).ok_or("a heading path where a grid one is")?;
            assert!(
                got >= grid * (1.0 - 1e-4) && got <= full * (1.0 + 1e-4),
                "seed {seed} step {step}: {got} outside [{grid}, {full}]"
            );
            // The published path is whole: neighbour to neighbour, rover to goal.
            let path: Vec<_> = planner
                .published_path()
                .iter()
                .map(|&c| planner.cell_of(c))
                .collect();
            assert_eq!(path.first(), Some(&planner.start()));
            assert_eq!(path.last(), Some(&planner.goal()));
            assert!(path.windows(2).all(|w| direction_between(w[0], w[1]).is_some()));
            checked += 1;
            if path.len() > 4 {
                planner.set_start(path[3])?;
            }
            let (r0, c0) = ((rng.next_u64() % 28) as usize, (rng.next_u64() % 28) as usize);
            let bump = [0.02f32; 16];
            let patch = ElevationPatch {
                row0: r0,
                col0: c0,
                rows: 4,
                cols: 4,
                elevations_m: &bump,
            };
            planner.apply_changes(&mut dem, None, Some(&patch))?;
        }
    }
    assert!(checked >= 24, "{checked} replans compared");
    Ok(())
}
