use super::*;
use crate::config::Profile;
use crate::model::RoverParams;
use crate::plan::AStar;
use crate::plan::EdgeCosts;
use crate::plan::budget::BudgetExceeded;
use crate::plan::budget::MIB;
use crate::plan::{ElevationPatch, MAX_FOOTPRINT_CELLS, PlannerError, ReplanStatus};

/// The worker's buffers for a map of `rows` rows: a 128 x 128 DEM
/// window, 32768 records, a task and two span words per row, three
/// rows of 128 pose estimates of 32 B.
fn worker_bytes(rows: u64) -> u64 {
    128 * 128 * 4 + 32768 * 4 + rows * 20 + 3 * 128 * 32
}

const WORKER_512: u64 = 128 * 128 * 4 + 32768 * 4 + 512 * 20 + 3 * 128 * 32;

fn bumpy(n: usize) -> Dem {
    let z = (0..n * n)
        .map(|i| {
            let (r, c) = ((i / n) as f32, (i % n) as f32);
            0.03 * (r * 0.7).sin() + 0.025 * (c * 0.5).cos() + 0.002 * ((r * c) % 7.0)
        })
        .collect();
    Dem::new(n, n, 0.1, z).unwrap()
}

fn planner(dem: &Dem, config: PlannerConfig) -> IncrementalPlanner {
    let t = Profile::builtin().unwrap().traversability;
    IncrementalPlanner::new(dem, t, CostModel::Proposed, config, (4, 4), (35, 33), None).unwrap()
}

fn astar_cost(dem: &Dem, p: &IncrementalPlanner) -> Option<f64> {
    let t = Profile::builtin().unwrap().traversability;
    let costs = EdgeCosts::build(dem, &t, CostModel::Proposed, p.window());
    assert!(
        costs.as_slice().iter().copied().eq(p.edge_costs()),
        "cost cache diverged"
    );
    AStar::new(dem.cell_count())
        .search(&costs, p.start(), p.goal())
        .ok()
        .map(|x| x.cost)
}

/// The fresh search used to stop on settling the rover's cell without
/// relaxing its predecessors: a rover on the goal left an empty open
/// list and its next move reported no path (the proptest regression
/// with seed 2051410837271379375), and a rover stepping back onto a
/// predecessor of its cell had no live entry priced through it.
#[test]
fn a_rover_leaving_the_cell_the_fresh_search_stopped_at_still_gets_the_optimum() {
    let dem = bumpy(40);
    let t = Profile::builtin().unwrap().traversability;
    let goal = (35, 33);
    let mut p = IncrementalPlanner::new(
        &dem,
        t,
        CostModel::Proposed,
        PlannerConfig::DEFAULT,
        goal,
        goal,
        None,
    )
    .unwrap();
    assert_eq!(p.replan().unwrap().search_cost, Some(0.0));
    // Off the goal; then a fresh search from (4, 4) and two steps back.
    for (rover, fresh) in [
        ((30, 30), false),
        ((4, 4), true),
        ((3, 3), false),
        // (Not (2, 1): the rover cannot turn in place that near the
        // map's edge, so no edge leaves it.)
        ((3, 4), false),
    ] {
        if fresh {
            p.restart_search();
        }
        p.set_start(rover).unwrap();
        let r = p.replan().unwrap();
        let expected = astar_cost(&dem, &p).unwrap();
        let got = r.search_cost.unwrap_or(f64::INFINITY);
        assert!(
            (got - expected).abs() < 1e-4 * expected,
            "{rover:?}: {r:?} vs {expected}"
        );
    }
}

#[test]
fn a_too_small_budget_is_refused_at_start_with_the_needed_size() {
    let dem = Dem::flat(512, 512, 0.1, 0.0).unwrap();
    let t = Profile::builtin().unwrap().traversability;
    let config = PlannerConfig {
        memory_budget_bytes: 8 * MIB,
        ..PlannerConfig::DEFAULT
    };
    let e =
        IncrementalPlanner::new(&dem, t, CostModel::Proposed, config, (1, 1), (500, 500), None).unwrap_err();
    assert_eq!(
        e,
        PlannerError::Budget(BudgetExceeded {
            needed: 60 * 512 * 512
                + 512 * 512 / 4
                + 512 * 512 / 8
                + 20 * 512
                + 96 * 512
                + 15 * (4097 * 4 + 8)
                + 10 * 4
                + WORKER_512,
            limit: 8 * MIB
        })
    );
    let text = e.to_string();
    assert!(
        text.contains("16351452 bytes") && text.contains("8388608 bytes"),
        "{text}"
    );
}

#[test]
fn the_first_replan_matches_astar_and_reserves_the_layout() {
    let dem = bumpy(40);
    let mut p = planner(&dem, PlannerConfig::DEFAULT);
    assert_eq!(p.reserved_bytes(), p.layout().total_bytes());
    // 1600 cells: three rows of 40 pose estimates of 32 B; 50 words
    // of source codes, 25 of marks; the tables of 10 curves and 5 mean sets
    // and the curves' rate order; the worker.
    assert!(p.has_worker());
    assert_eq!(
        p.reserved_bytes(),
        60 * 1600 + 50 * 8 + 25 * 8 + 20 * 40 + 96 * 40 + 15 * (4097 * 4 + 8) + 10 * 4 + worker_bytes(40)
    );
    // One thread: no worker, none of its bytes.
    let single = planner(
        &dem,
        PlannerConfig {
            worker_threads: 1,
            ..PlannerConfig::DEFAULT
        },
    );
    assert!(!single.has_worker());
    assert_eq!(p.reserved_bytes() - single.reserved_bytes(), worker_bytes(40));
    let r = p.replan().unwrap();
    assert_eq!(r.status, ReplanStatus::Replaced);
    let expected = astar_cost(&dem, &p).unwrap();
    assert!(
        (r.search_cost.unwrap() - expected).abs() < 1e-4 * expected,
        "{r:?} vs {expected}"
    );
    let path = p.published_path();
    assert_eq!(path.first(), Some(&(4 * 40 + 4)));
    assert_eq!(path.last(), Some(&(35 * 40 + 33)));
}

#[test]
fn a_bounded_search_reports_exhaustion_and_keeps_the_last_path() {
    let mut dem = bumpy(40);
    let mut p = planner(&dem, PlannerConfig::DEFAULT);
    p.replan().unwrap();
    let before: Vec<u32> = p.published_path().to_vec();
    let old_goal = p.search.goal;
    // A new goal needs a full search, far more than 5 expansions.
    p.set_tuning(0.0, 5).unwrap();
    p.set_goal((30, 8)).unwrap();
    let r = p.replan().unwrap();
    assert_eq!(r.status, ReplanStatus::Exhausted { limit: 5 });
    assert_eq!(r.expansions, 5);
    assert_eq!(r.search_cost, None);
    // The published path is the last valid one (to the old goal).
    assert_eq!(p.published.view(old_goal), &before[..]);
    // A patch while exhausted is absorbed; unbounded, the repair resumes.
    let patch = vec![0.05f32; 25];
    let view = ElevationPatch {
        row0: 20,
        col0: 20,
        rows: 5,
        cols: 5,
        elevations_m: &patch,
    };
    p.apply_patch(&mut dem, &view).unwrap();
    p.set_tuning(0.0, 0).unwrap();
    let r = p.replan().unwrap();
    assert_eq!(r.status, ReplanStatus::Replaced);
    let expected = astar_cost(&dem, &p).unwrap();
    assert!((r.search_cost.unwrap() - expected).abs() < 1e-4 * expected);
}

#[test]
fn a_patch_over_most_of_the_map_falls_back_to_a_full_replan() {
    let mut dem = bumpy(40);
    let mut p = planner(&dem, PlannerConfig::DEFAULT);
    p.replan().unwrap();
    let patch = vec![0.01f32; 30 * 30];
    let view = ElevationPatch {
        row0: 5,
        col0: 5,
        rows: 30,
        cols: 30,
        elevations_m: &patch,
    };
    let effect = p.apply_patch(&mut dem, &view).unwrap();
    assert!(effect.full_replan);
    assert_eq!(p.full_replans(), 1);
    let r = p.replan().unwrap();
    let expected = astar_cost(&dem, &p).unwrap();
    assert!((r.search_cost.unwrap() - expected).abs() < 1e-4 * expected);
    // A small patch is repaired, not restarted.
    let small = vec![0.2f32; 4];
    let view = ElevationPatch {
        row0: 10,
        col0: 10,
        rows: 2,
        cols: 2,
        elevations_m: &small,
    };
    let effect = p.apply_patch(&mut dem, &view).unwrap();
    assert!(!effect.full_replan && effect.edges_recomputed > 0);
    p.replan().unwrap();
    assert_eq!(p.full_replans(), 1);
    // Re-sending the same terrain changes nothing.
    assert_eq!(p.apply_patch(&mut dem, &view).unwrap(), ChangeEffect::default());
}

#[test]
fn hysteresis_keeps_a_path_that_is_only_slightly_worse() {
    let mut dem = bumpy(40);
    let mut p = planner(&dem, PlannerConfig::DEFAULT);
    p.set_tuning(0.5, 0).unwrap();
    p.replan().unwrap();
    let before: Vec<u32> = p.published_path().to_vec();
    // Make a cell beside the path slightly cheaper/dearer: the optimum may
    // move, but not by 50 %, so the published path stays.
    let cell = before[before.len() / 2] as usize;
    let (r, c) = (cell / 40, cell % 40);
    let v = [dem.get(r, c + 1).unwrap() + 0.004];
    let view = ElevationPatch {
        row0: r,
        col0: c + 1,
        rows: 1,
        cols: 1,
        elevations_m: &v,
    };
    p.apply_patch(&mut dem, &view).unwrap();
    let rep = p.replan().unwrap();
    assert_eq!(rep.status, ReplanStatus::Kept);
    assert_eq!(p.published_path(), &before[..]);
    assert!(rep.published_cost.is_finite());
    // A wall across the published path invalidates it: always replaced.
    let wall = vec![f32::NAN; 40];
    let view = ElevationPatch {
        row0: r,
        col0: 0,
        rows: 1,
        cols: 40,
        elevations_m: &wall,
    };
    p.apply_patch(&mut dem, &view).unwrap();
    let rep = p.replan().unwrap();
    assert_eq!(rep.status, ReplanStatus::NoPath);
    assert!(p.published_path().is_empty());
}

#[test]
fn a_rover_wider_than_the_map_has_a_bounded_footprint_and_patches_recompute_every_edge() {
    let mut t = Profile::builtin().unwrap().traversability;
    let huge = RoverParams {
        l_front_m: 1e300,
        ..*t.rover()
    };
    assert_eq!(footprint_cells(&huge, 0.1), MAX_FOOTPRINT_CELLS);
    let mut nan = huge;
    nan.track_m = f64::NAN;
    assert_eq!(footprint_cells(&nan, 0.1), MAX_FOOTPRINT_CELLS);
    assert_eq!(footprint_cells(&huge, 0.0), MAX_FOOTPRINT_CELLS);
    let mut dem = bumpy(40);
    let build = |t: Traversability, dem: &Dem| {
        IncrementalPlanner::new(
            dem,
            t,
            CostModel::Proposed,
            PlannerConfig::DEFAULT,
            (4, 4),
            (35, 33),
            None,
        )
    };
    // No model, hence no planner, holds such a rover...
    let before = t.clone();
    assert_eq!(t.set_rover(huge).unwrap_err().name(), "rover.l_front_m");
    assert_eq!(t, before);
    // ...and the widest it accepts still reads past every edge of this map.
    let widest = RoverParams {
        l_front_m: crate::model::bounds::AXLE_OFFSET_M.hi,
        ..*t.rover()
    };
    t.set_rover(widest).unwrap();
    assert!(footprint_cells(t.rover(), 0.1) > 40);
    let mut p = build(t, &dem).unwrap();
    assert_eq!(p.replan().unwrap().status, ReplanStatus::NoPath);
    // A one-cell patch reaches every cell: no edge is left stale.
    let patch = [0.2f32];
    let view = ElevationPatch {
        row0: 20,
        col0: 20,
        rows: 1,
        cols: 1,
        elevations_m: &patch,
    };
    let effect = p.apply_patch(&mut dem, &view).unwrap();
    assert!(
        effect.full_replan || effect.edges_recomputed >= 40 * 40 * DIRECTIONS,
        "{effect:?}"
    );
}

#[test]
fn tuning_outside_its_range_is_refused_and_changes_nothing() {
    let dem = bumpy(40);
    let mut p = planner(&dem, PlannerConfig::DEFAULT);
    for bad in [1.0, -0.01, f64::NAN, f64::INFINITY] {
        let e = p.set_tuning(bad, 7).unwrap_err();
        assert!(matches!(e, TuningError::HysteresisFraction(v) if v.to_bits() == bad.to_bits()));
        assert_eq!(*p.config(), PlannerConfig::DEFAULT);
    }
    p.set_tuning(0.5, 7).unwrap();
    assert_eq!(p.config().hysteresis_fraction, 0.5);
    assert_eq!(p.config().max_expansions_per_replan, 7);
}

#[test]
fn new_refuses_the_hysteresis_that_set_tuning_refuses() {
    let dem = bumpy(40);
    let t = Profile::builtin().unwrap().traversability;
    for bad in [1.0, -0.01, f64::NAN, f64::INFINITY] {
        let config = PlannerConfig {
            hysteresis_fraction: bad,
            ..PlannerConfig::DEFAULT
        };
        let e = IncrementalPlanner::new(
            &dem,
            t.clone(),
            CostModel::Proposed,
            config,
            (4, 4),
            (35, 33),
            None,
        )
        .unwrap_err();
        assert!(
            matches!(e, PlannerError::Tuning(TuningError::HysteresisFraction(v)) if v.to_bits() == bad.to_bits()),
            "{e:?}"
        );
    }
    let edge = PlannerConfig {
        hysteresis_fraction: 0.0,
        ..PlannerConfig::DEFAULT
    };
    assert!(IncrementalPlanner::new(&dem, t, CostModel::Proposed, edge, (4, 4), (35, 33), None).is_ok());
}

#[test]
fn a_risk_weight_beyond_its_bound_is_refused_and_changes_nothing() {
    let dem = bumpy(40);
    // The default cost (the sand's prediction) has no spread: any kappa
    // above 0 is refused, not silently ignored.
    let mut sand = planner(&dem, PlannerConfig::DEFAULT);
    let e = sand.set_risk_std(&dem, 1.0).unwrap_err();
    assert!(
        matches!(&e, PlannerError::Params(pe) if pe.name() == "cost.risk_std"),
        "{e}"
    );
    assert_eq!(sand.traversability().cost().risk_std, 0.0);
    let t = Profile::builtin_paper_cost().unwrap().traversability;
    let mut p = IncrementalPlanner::new(
        &dem,
        t,
        CostModel::Proposed,
        PlannerConfig::DEFAULT,
        (4, 4),
        (35, 33),
        None,
    )
    .unwrap();
    let before = p.traversability().clone();
    let e = p.set_risk_std(&dem, -1.0).unwrap_err();
    assert!(matches!(e, PlannerError::BadRiskStd(_)), "{e}");
    // Finite and >= 0 but above the profile's bound: the model refuses it.
    let e = p
        .set_risk_std(&dem, crate::model::bounds::MAX_RISK_STD * 2.0)
        .unwrap_err();
    assert!(
        matches!(&e, PlannerError::Params(pe) if pe.name() == "cost.risk_std"),
        "{e}"
    );
    assert_eq!(p.traversability(), &before);
    p.set_risk_std(&dem, crate::model::bounds::MAX_RISK_STD).unwrap();
    assert_eq!(
        p.traversability().cost().risk_std,
        crate::model::bounds::MAX_RISK_STD
    );
}

/// The repair's budget is in edge costs read (`plan::dstar::work`): a
/// change beside the goal moves every `g`, so its repair would read far
/// more than the fresh search did and restarts as one; a change beside the
/// rover is repaired. Each replan ends at A*'s optimum.
#[test]
fn a_repair_past_its_read_budget_restarts_as_a_fresh_search() {
    use crate::plan::dstar::{SearchEnd, SearchLimit};
    use crate::plan::replan::{MIN_REPAIR_READS, REPAIR_READ_FRACTION};
    let n = 200;
    let mut dem = bumpy(n);
    let t = Profile::builtin().unwrap().traversability;
    let (start, goal) = ((4, 4), (190, 180));
    let mut p = IncrementalPlanner::new(
        &dem,
        t,
        CostModel::Proposed,
        PlannerConfig::DEFAULT,
        start,
        goal,
        None,
    )
    .unwrap();
    p.replan().unwrap();
    let first = p.last_fresh_reads;
    // The budget is the fraction, above the floor, on this map.
    assert!(
        REPAIR_READ_FRACTION * first as f64 > MIN_REPAIR_READS as f64,
        "{first}"
    );
    let bump = |p: &mut IncrementalPlanner, dem: &mut Dem, (row0, col0): (usize, usize)| {
        let patch: Vec<f32> = (0..36)
            .map(|i| dem.get(row0 + i / 6, col0 + i % 6).unwrap() + 0.06)
            .collect();
        let view = ElevationPatch {
            row0,
            col0,
            rows: 6,
            cols: 6,
            elevations_m: &patch,
        };
        let effect = p.apply_patch(dem, &view).unwrap();
        assert!(!effect.full_replan && effect.edges_recomputed > 0);
    };
    let optimal = |p: &mut IncrementalPlanner, dem: &Dem| {
        let r = p.replan().unwrap();
        let expected = astar_cost(dem, p).unwrap();
        assert!(
            (r.search_cost.unwrap() - expected).abs() < 1e-4 * expected,
            "{r:?} vs {expected}"
        );
    };
    // Beside the rover: repaired, so the last fresh search's reads stand.
    bump(&mut p, &mut dem, (8, 8));
    optimal(&mut p, &dem);
    assert_eq!(p.last_fresh_reads, first);
    // Beside the goal. A repair given 100 reads stops there, within one
    // expansion's reads (8 edges and 8 recomputed successors each).
    bump(&mut p, &mut dem, (187, 177));
    let limit = SearchLimit {
        expansions: 0,
        reads: 100,
    };
    let (end, work) = p.search.compute_shortest_path(&p.store, limit).unwrap();
    assert_eq!(end, SearchEnd::Exhausted);
    assert!((100..100 + 8 * 9).contains(&work.reads), "{work:?}");
    // Raised costs make vertices underconsistent: each recomputes its
    // predecessors' `rhs` from their successors, read and counted too.
    let more = SearchLimit {
        expansions: 0,
        reads: 20_000,
    };
    let (_, work) = p.search.compute_shortest_path(&p.store, more).unwrap();
    assert!(work.reads > 8 * work.expansions as u64, "{work:?}");
    // The replan's repair runs out of its budget: a fresh search replaces it.
    optimal(&mut p, &dem);
    assert_ne!(p.last_fresh_reads, first);
}
