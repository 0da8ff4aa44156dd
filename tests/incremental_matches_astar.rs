//! Property tests of the incremental planner (issue 3): after random
//! sequences of elevation patches, start moves, goal changes, window moves
//! and slip-curve switches on small random DEMs, the planner's cost cache
//! equals a fresh `EdgeCosts::build`, its optimal cost equals the
//! from-scratch A* cost (within float tolerance), and the published path is
//! valid edge by edge and priced as reported. The same holds with a bound
//! on each replan's expansions once the stopped search has resumed.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use slipnav::config::Profile;
use slipnav::model::{CostModel, SlipPrediction};
use slipnav::plan::{
    AStar, EdgeCosts, ElevationPatch, IncrementalPlanner, PlannerConfig, ReplanStatus, TransientWindow,
    cost_tolerance, costs_disagree, direction_between,
};
use slipnav::terrain::Dem;

#[derive(Debug, Clone)]
enum Op {
    /// Patch at (row, col) fractions of the map, size, and a value seed.
    Patch {
        at: (f64, f64),
        size: (usize, usize),
        seed: u64,
        nan: bool,
    },
    /// Move the rover (fractions of the map); the window follows.
    Move {
        to: (f64, f64),
    },
    Goal {
        to: (f64, f64),
    },
    /// Select curve `k % len`, or drop the window (`None`).
    Curve {
        k: Option<usize>,
    },
    /// Set the goal it already has (must change nothing).
    SameGoal,
    /// A new risk weight kappa (MODEL.md section 3).
    Risk {
        kappa: f64,
    },
}

fn op() -> impl Strategy<Value = Op> {
    let frac = || (0.0..1.0f64, 0.0..1.0f64);
    prop_oneof![
        4 => (frac(), (1usize..8, 1usize..8), any::<u64>(), proptest::bool::weighted(0.15))
            .prop_map(|(at, size, seed, nan)| Op::Patch { at, size, seed, nan }),
        3 => frac().prop_map(|to| Op::Move { to }),
        1 => frac().prop_map(|to| Op::Goal { to }),
        2 => proptest::option::weighted(0.8, 0usize..10).prop_map(|k| Op::Curve { k }),
        1 => Just(Op::SameGoal),
        1 => prop_oneof![Just(0.0), 0.0..2.0f64].prop_map(|kappa| Op::Risk { kappa }),
    ]
}

/// SplitMix64: deterministic values from a seed.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(seed: u64, i: u64) -> f32 {
    (mix(seed ^ mix(i)) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
}

#[expect(
    clippy::unwrap_used,
    reason = "test set-up: the grid shape is valid by construction"
)]
/// A random smooth-ish DEM: two waves and small noise, slopes on both
/// sides of the 10 degree limits.
fn dem(rows: usize, cols: usize, seed: u64, amplitude_m: f32) -> Dem {
    let (a, b) = (unit(seed, 1) * 0.8, unit(seed, 2) * 0.8);
    let z = (0..rows * cols)
        .map(|i| {
            let (r, c) = ((i / cols) as f32, (i % cols) as f32);
            amplitude_m * ((a * r + 0.3).sin() + (b * c).cos()) + 0.006 * unit(seed, 10 + i as u64)
        })
        .collect();
    Dem::new(rows, cols, 0.1, z).unwrap()
}

fn cell_at(dem: &Dem, (fr, fc): (f64, f64)) -> (usize, usize) {
    (
        ((fr * dem.rows() as f64) as usize).min(dem.rows() - 1),
        ((fc * dem.cols() as f64) as usize).min(dem.cols() - 1),
    )
}

/// Checks everything against a from-scratch build and A*.
fn check(
    dem: &Dem,
    planner: &IncrementalPlanner,
    t: &slipnav::model::Traversability,
    model: CostModel,
    report: &slipnav::plan::ReplanReport,
    hysteresis: f64,
) -> Result<(), TestCaseError> {
    let costs = EdgeCosts::build(dem, t, model, planner.window());
    let diverged = costs
        .as_slice()
        .iter()
        .zip(planner.edge_costs())
        .position(|(a, b)| a.to_bits() != b.to_bits());
    prop_assert_eq!(diverged, None, "cost cache differs from a fresh build");
    let astar = AStar::new(dem.cell_count()).search(&costs, planner.start(), planner.goal());
    let (astar_cost, edges) = match &astar {
        Ok(p) => (Some(p.cost), p.cells.len() - 1),
        Err(_) => (None, 0),
    };
    prop_assert!(
        !costs_disagree(report.search_cost, astar_cost, edges),
        "incremental {:?} vs A* {:?}",
        report.search_cost,
        astar_cost
    );
    let path = planner.published_path();
    match report.status {
        ReplanStatus::NoPath => prop_assert!(path.is_empty() && astar_cost.is_none()),
        ReplanStatus::Replaced | ReplanStatus::Kept => {
            let cells: Vec<(usize, usize)> = path.iter().map(|&i| planner.cell_of(i).pair()).collect();
            prop_assert_eq!(cells.first().copied(), Some(planner.start().pair()));
            prop_assert_eq!(cells.last().copied(), Some(planner.goal().pair()));
            let mut sum = 0.0;
            for pair in cells.windows(2) {
                let dir = direction_between(pair[0], pair[1]);
                prop_assert!(dir.is_some(), "not neighbours: {:?}", pair);
                let c = costs.cost(pair[0].0 * dem.cols() + pair[0].1, dir.unwrap_or(0));
                prop_assert!(c.is_finite(), "impassable edge on the published path: {:?}", pair);
                sum += f64::from(c);
            }
            prop_assert!((sum - report.published_cost).abs() <= 1e-9 * sum.max(1.0));
            let optimum = astar_cost.unwrap_or(f64::INFINITY);
            let tol = cost_tolerance(optimum, cells.len());
            prop_assert!(
                sum <= optimum / (1.0 - hysteresis) + tol,
                "published {sum} vs optimum {optimum}"
            );
            if report.status == ReplanStatus::Replaced {
                prop_assert!((sum - optimum).abs() <= tol, "replaced by a non-optimal path");
            }
        }
        ReplanStatus::Exhausted { .. } => prop_assert!(false, "search exhausted where it must settle"),
    }
    Ok(())
}

#[expect(clippy::unwrap_used, reason = "test set-up: the built-in profile is valid")]
fn profile(all_curves: bool) -> Profile {
    if all_curves {
        // The paper's cost (the curves' means) in mode `all`.
        // PAPER_COST_TOML ends inside its [cost] table.
        let paper = slipnav::config::PAPER_COST_TOML;
        Profile::from_toml_str(&format!("{paper}curve-mode = \"all\"\n"), "test").unwrap()
    } else {
        // The default cost: the sand's prediction, records that carry it.
        Profile::builtin().unwrap()
    }
}

/// One generated case: the map, the profile switches and the planner's start.
#[derive(Debug, Clone)]
struct Case {
    rows: usize,
    cols: usize,
    seed: u64,
    amplitude_m: f32,
    classical: bool,
    all_curves: bool,
    start: (f64, f64),
    goal: (f64, f64),
    ops: Vec<Op>,
}

/// Runs `case.ops` through a planner built with `config`, checking every
/// replan that settles against a fresh build and A*. A replan that stops
/// at the expansion bound is not checked: the next change arrives while
/// its search is pending, as in the planner role; after the last change
/// the search is resumed until it settles.
#[expect(
    clippy::unwrap_used,
    reason = "test driver: the generated inputs are valid by construction and a refused one fails the case"
)]
fn run(case: Case, config: PlannerConfig) -> Result<(), TestCaseError> {
    let Case {
        rows,
        cols,
        seed,
        amplitude_m,
        classical,
        all_curves,
        start,
        goal,
        ops,
    } = case;
    let hysteresis = config.hysteresis_fraction;
    // Only a bounded planner may stop short; an unbounded one is checked every time.
    let may_skip = |r: &slipnav::plan::ReplanReport| {
        config.max_expansions_per_replan > 0 && matches!(r.status, ReplanStatus::Exhausted { .. })
    };
    let mut dem = dem(rows, cols, seed, amplitude_m);
    let mut t = profile(all_curves).traversability;
    let model = if classical {
        CostModel::Classical
    } else {
        CostModel::Proposed
    };
    let window = |at: (usize, usize), curve: usize| TransientWindow {
        centre_m: dem_centre(at),
        radius_m: 0.45,
        curve,
    };
    let mut rover = cell_at(&dem, start);
    let mut curve = Some(0usize);
    let mut planner = IncrementalPlanner::new(
        &dem,
        t.clone(),
        model,
        config,
        rover,
        cell_at(&dem, goal),
        curve.map(|k| window(rover, k)),
    )
    .unwrap();
    let mut report = planner.replan().unwrap();
    if !may_skip(&report) {
        check(&dem, &planner, &t, model, &report, hysteresis)?;
    }
    for op in ops {
        match op {
            Op::Patch { at, size, seed, nan } => {
                let (r0, c0) = cell_at(&dem, at);
                let (h, w) = (size.0.min(rows - r0), size.1.min(cols - c0));
                let values: Vec<f32> = (0..h * w)
                    .map(|i| {
                        let (r, c) = (r0 + i / w, c0 + i % w);
                        if nan && i == 0 {
                            f32::NAN
                        } else if unit(seed, 1_000 + i as u64) > 0.6 {
                            dem.get(r, c).unwrap_or(0.0) // unchanged cell
                        } else {
                            dem.get(r, c).unwrap_or(0.0) + 0.04 * unit(seed, i as u64)
                        }
                    })
                    .collect();
                let patch = ElevationPatch {
                    row0: r0,
                    col0: c0,
                    rows: h,
                    cols: w,
                    elevations_m: &values,
                };
                planner.apply_patch(&mut dem, &patch).unwrap();
            }
            Op::Move { to } => {
                rover = cell_at(&dem, to);
                planner.set_start(rover).unwrap();
                planner.set_window(&dem, curve.map(|k| window(rover, k))).unwrap();
            }
            Op::Goal { to } => planner.set_goal(cell_at(&dem, to)).unwrap(),
            Op::Curve { k } => {
                curve = k.map(|k| k % t.curves().len());
                planner.set_window(&dem, curve.map(|k| window(rover, k))).unwrap();
            }
            Op::SameGoal => {
                let goal = planner.goal();
                planner.set_goal(goal).unwrap();
            }
            Op::Risk { kappa } if t.cost().slip_prediction == SlipPrediction::Sand && kappa > 0.0 => {
                // The sand's prediction has no spread: both refuse a kappa.
                prop_assert!(t.set_risk_std(kappa).is_err());
                prop_assert!(planner.set_risk_std(&dem, kappa).is_err());
            }
            Op::Risk { kappa } => {
                t.set_risk_std(kappa).unwrap();
                planner.set_risk_std(&dem, kappa).unwrap();
            }
        }
        report = planner.replan().unwrap();
        if !may_skip(&report) {
            check(&dem, &planner, &t, model, &report, hysteresis)?;
        }
    }
    // Every bounded replan expands at least one vertex, and a settling
    // search expands each vertex at most three times (a fresh search once,
    // a repair twice).
    for _ in 0..3 * rows * cols + 1 {
        if !may_skip(&report) {
            break;
        }
        report = planner.replan().unwrap();
    }
    check(&dem, &planner, &t, model, &report, hysteresis)
}

/// Map, profile switches, hysteresis, start, goal and changes, drawn in the
/// order the saved regression seeds replay.
fn case_and_hysteresis() -> impl Strategy<Value = (Case, f64)> {
    (
        12usize..22,
        12usize..22,
        any::<u64>(),
        0.01f32..0.12,
        proptest::bool::weighted(0.25),
        proptest::bool::weighted(0.25),
        prop_oneof![Just(0.0), 0.0..0.3f64],
        (0.0..1.0f64, 0.0..1.0f64),
        (0.0..1.0f64, 0.0..1.0f64),
        proptest::collection::vec(op(), 1..14),
    )
        .prop_map(
            |(rows, cols, seed, amplitude_m, classical, all_curves, hysteresis, start, goal, ops)| {
                let case = Case {
                    rows,
                    cols,
                    seed,
                    amplitude_m,
                    classical,
                    all_curves,
                    start,
                    goal,
                    ops,
                };
                (case, hysteresis)
            },
        )
}

proptest! {
    // Integration tests have no lib.rs beside them, so proptest's default
    // persistence cannot find the saved seeds: name the file directly so
    // the cases that failed before replay first on every run.
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/incremental_matches_astar.proptest-regressions",
        ))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn incremental_cost_equals_from_scratch_astar_after_random_changes(
        (case, hysteresis) in case_and_hysteresis(),
    ) {
        run(case, PlannerConfig { hysteresis_fraction: hysteresis, ..PlannerConfig::DEFAULT })?;
    }

    /// The same with a bound on each replan's expansions: fresh searches
    /// and repairs stop part-way, absorb the next changes and resume.
    #[test]
    fn bounded_replans_resume_to_the_from_scratch_astar_cost(
        (case, hysteresis) in case_and_hysteresis(),
        max_expansions in prop_oneof![1u64..8, 8u64..120],
    ) {
        let config = PlannerConfig {
            hysteresis_fraction: hysteresis,
            max_expansions_per_replan: max_expansions,
            ..PlannerConfig::DEFAULT
        };
        run(case, config)?;
    }
}

fn dem_centre((row, col): (usize, usize)) -> [f64; 2] {
    [col as f64 * 0.1, row as f64 * 0.1]
}

/// A new profile weight and a whole new map fall back to a full replan
/// and still agree with A*.
#[test]
fn profile_and_map_changes_fall_back_to_a_full_replan() {
    let mut dem = dem(20, 20, 7, 0.05);
    let t = Profile::builtin().unwrap().traversability;
    let mut planner = IncrementalPlanner::new(
        &dem,
        t.clone(),
        CostModel::Proposed,
        PlannerConfig::DEFAULT,
        (3, 3),
        (16, 15),
        None,
    )
    .unwrap();
    planner.replan().unwrap();
    let mut heavier = t.clone();
    heavier.set_w_slip(0.9).unwrap();
    let e = planner
        .set_traversability(&dem, heavier.clone(), CostModel::Proposed)
        .unwrap();
    assert!(e.full_replan);
    let r = planner.replan().unwrap();
    check(&dem, &planner, &heavier, CostModel::Proposed, &r, 0.02).unwrap();
    dem = self::dem(20, 20, 8, 0.04);
    assert!(planner.set_map(&dem).unwrap().full_replan);
    let r = planner.replan().unwrap();
    check(&dem, &planner, &heavier, CostModel::Proposed, &r, 0.02).unwrap();
    assert_eq!(planner.full_replans(), 2);
    let wrong = Dem::flat(10, 10, 0.1, 0.0).unwrap();
    assert!(planner.set_map(&wrong).is_err());
}
