//! The replanning loop allocates nothing after start-up (issue 3;
//! ARCHITECTURE.md "Allocate in `new`, never in `step`"): a counting global
//! allocator, counting per thread so only this test's thread shows, sees zero allocations
//! across hundreds of replans with patches, start moves, window moves,
//! curve switches, goal changes and bounded (exhausted) searches. Also the
//! measuring helpers of bench/measure.rs that the benchmarks report with:
//! the per-thread counter and the nearest-rank percentile.

use slipnav::bench::measure::{CountingAllocator, allocations_on_this_thread, nearest_rank};
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::{ElevationPatch, IncrementalPlanner, ReplanStatus, TransientWindow};
use slipnav::terrain::{TerrainKind, TerrainSpec, generate};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn hundreds_of_replans_allocate_nothing_after_start_up() {
    let n = 64;
    let truth = generate(&TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 4,
        size_m: n as f64 * 0.1,
        resolution_m: 0.1,
    })
    .unwrap();
    // The prior: the truth averaged over 3 x 3 cells (edges clamped), as the
    // map producer makes it.
    let mut prior = slipnav::terrain::box_smoothed(&truth, 1).unwrap();
    let profile = Profile::builtin().unwrap();
    let t = profile.traversability.clone();
    let curves = t.curves().len();
    let window = |at: (usize, usize), curve: usize| TransientWindow {
        centre_m: [at.1 as f64 * 0.1, at.0 as f64 * 0.1],
        radius_m: 1.0,
        curve,
    };
    let goals = [(56, 56), (8, 56), (56, 8), (8, 8)];
    let mut rover = (8, 8);
    let mut planner = IncrementalPlanner::new(
        &prior,
        t,
        CostModel::Proposed,
        profile.planner,
        rover,
        goals[0],
        Some(window(rover, 0)),
    )
    .unwrap();
    planner.replan().unwrap();
    let p = 12;
    let mut patch_buf = vec![0f32; p * p];
    let mut goal_index = 0;
    let mut curve = 0;
    let (mut replans, mut expansions, mut edges, mut exhausted, mut found) = (0, 0, 0, 0, 0);

    let before = allocations_on_this_thread();
    // 400 iterations, each at most two replans.
    for step in 0..400usize {
        let path = planner.published_path();
        if path.len() < 2 || rover == planner.goal().pair() {
            // At the goal (or stuck): a new goal, the search restarts in place.
            goal_index = (goal_index + 1) % goals.len();
            planner.set_goal(goals[goal_index]).unwrap();
        } else {
            rover = planner.cell_of(path[3.min(path.len() - 1)]).pair();
            let ahead = planner.cell_of(path[8.min(path.len() - 1)]).pair();
            let row0 = ahead.0.saturating_sub(p / 2).min(n - p);
            let col0 = ahead.1.saturating_sub(p / 2).min(n - p);
            for (i, v) in patch_buf.iter_mut().enumerate() {
                *v = truth.get(row0 + i / p, col0 + i % p).unwrap_or(f32::NAN);
            }
            let patch = ElevationPatch {
                row0,
                col0,
                rows: p,
                cols: p,
                elevations_m: &patch_buf,
            };
            planner.set_start(rover).unwrap();
            edges += planner
                .apply_changes(&mut prior, Some(window(rover, curve)), Some(&patch))
                .unwrap()
                .edges_recomputed;
        }
        if step % 7 == 0 {
            curve = (curve + 1) % curves;
            edges += planner
                .set_window(&prior, Some(window(rover, curve)))
                .unwrap()
                .edges_recomputed;
        }
        if step % 25 == 0 {
            // A bounded replan first: exhausted, keeps the published path.
            planner.set_tuning(0.02, 3).unwrap();
            let r = planner.replan().unwrap();
            replans += 1;
            if matches!(r.status, ReplanStatus::Exhausted { .. }) {
                exhausted += 1;
            }
            planner.set_tuning(0.02, 0).unwrap();
        }
        let r = planner.replan().unwrap();
        replans += 1;
        expansions += r.expansions;
        if r.search_cost.is_some() {
            found += 1;
        }
    }
    let allocations = allocations_on_this_thread() - before;

    assert_eq!(allocations, 0, "allocations in the replanning loop");
    // The loop did real work.
    assert!(
        replans >= 400 && expansions > 1000 && edges > 10_000,
        "{replans} {expansions} {edges}"
    );
    assert!(exhausted > 0 && found > 300, "{exhausted} {found}");
}

#[test]
fn the_counter_sees_allocations_on_this_thread_only() {
    let before = allocations_on_this_thread();
    let boxed = std::hint::black_box(Box::new([0u8; 64]));
    assert_eq!(allocations_on_this_thread() - before, 1);
    drop(boxed);
    let before = allocations_on_this_thread();
    std::thread::spawn(|| std::hint::black_box(vec![1u8; 1024]).len())
        .join()
        .expect("helper thread");
    // Spawning allocates here (the thread's handle), but the helper's own
    // vector is counted on the helper's thread, not this one.
    let spawned = allocations_on_this_thread() - before;
    let before = allocations_on_this_thread();
    std::thread::spawn(|| 0usize).join().expect("helper thread");
    assert_eq!(allocations_on_this_thread() - before, spawned);
}

#[test]
fn nearest_rank_is_the_smallest_sample_covering_the_fraction() {
    let hundred: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(nearest_rank(&hundred, 0.5), Some(50.0));
    assert_eq!(nearest_rank(&hundred, 0.99), Some(99.0));
    assert_eq!(nearest_rank(&hundred, 0.991), Some(100.0));
    assert_eq!(nearest_rank(&hundred, 1.0), Some(100.0));
    assert_eq!(nearest_rank(&hundred, 0.0), Some(1.0));
    let ten: Vec<f64> = (1..=10).map(f64::from).collect();
    // Fewer than 100 samples: p99 is the maximum, p50 the lower median.
    assert_eq!(nearest_rank(&ten, 0.99), Some(10.0));
    assert_eq!(nearest_rank(&ten, 0.5), Some(5.0));
    assert_eq!(nearest_rank(&ten, f64::NAN), Some(1.0));
    assert_eq!(nearest_rank(&ten, 7.0), Some(10.0));
    assert_eq!(nearest_rank(&[], 0.5), None);
}
