use super::{Collected, RecordWorker, RowTask, Spans, State, lock, touched_records};
use crate::config::Profile;
use crate::model::{CostModel, Traversability};
use crate::plan::edges::EdgeEvaluator;
use crate::plan::footprint::footprint_cells;
use crate::plan::pose_rows::PoseRows;
use crate::plan::{EdgeCosts, ElevationPatch, IncrementalPlanner, PlannerConfig};
use crate::terrain::Dem;
use std::sync::mpsc;
use std::time::Duration;

/// A 96 x 96 map of gentle waves, and a 40 x 40 patch of steeper ones
/// (large enough for the planner to share its repair with the worker).
fn map_and_patch() -> (Dem, Vec<f32>) {
    let n = 96;
    let z = (0..n * n)
        .map(|i| 0.03 * (((i % n) as f32) * 0.31).sin() + 0.02 * (((i / n) as f32) * 0.17).cos())
        .collect();
    let patch = (0..40 * 40)
        .map(|i| 0.06 * (((i % 40) as f32) * 0.45).sin() * (((i / 40) as f32) * 0.23).cos())
        .collect();
    (Dem::new(n, n, 0.1, z).unwrap(), patch)
}

const MODEL: CostModel = CostModel::Proposed;

fn default_cost() -> Traversability {
    Profile::builtin().unwrap().traversability
}

/// A planner on `dem` with `worker_threads` (2: the worker), the default
/// cost, from (8, 8) to (88, 88), its first plan made.
fn planner_with_threads(dem: &Dem, worker_threads: usize) -> IncrementalPlanner {
    let config = PlannerConfig {
        worker_threads,
        ..PlannerConfig::DEFAULT
    };
    let mut planner =
        IncrementalPlanner::new(dem, default_cost(), MODEL, config, (8, 8), (88, 88), None).unwrap();
    planner.replan().unwrap();
    planner
}

/// A planner whose worker never gets a core still repairs every patch, with
/// the records of a full rebuild, and does not wait for the worker: the
/// share is taken back. Without the taking back the repair would wait for
/// ever; the test gives it 60 s.
#[test]
fn a_share_the_worker_has_not_started_is_taken_back_by_the_planner_thread() {
    let (mut dem, heights) = map_and_patch();
    let mut planner = planner_with_threads(&dem, 2);
    planner.worker = Some(RecordWorker::never_scheduled(
        &dem,
        planner.store.evaluator.clone(),
    ));
    let (done, result) = mpsc::channel();
    std::thread::spawn(move || {
        for (row0, col0) in [(20, 20), (45, 30)] {
            let patch = ElevationPatch {
                row0,
                col0,
                rows: 40,
                cols: 40,
                elevations_m: &heights,
            };
            let effect = planner.apply_patch(&mut dem, &patch).unwrap();
            assert!(!effect.full_replan && effect.edges_recomputed > 0);
        }
        let _ = done.send((planner, dem));
    });
    let (planner, dem) = result
        .recv_timeout(Duration::from_secs(60))
        .expect("the repair waited for a worker that never starts");
    assert_eq!((planner.worker_jobs(), planner.worker_taken_back()), (0, 2));
    let fresh = EdgeCosts::build(&dem, &default_cost(), MODEL, None);
    let same = fresh
        .as_slice()
        .iter()
        .zip(planner.edge_costs())
        .all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(same, "a taken-back share gave other records than a rebuild");
}

/// A worker that runs does its share: the repair is counted as the
/// worker's or as taken back, once, and the records are a rebuild's.
#[test]
fn a_running_worker_shares_the_repair_with_the_same_records() {
    let (mut dem, heights) = map_and_patch();
    let mut planner = planner_with_threads(&dem, 2);
    assert!(planner.has_worker());
    let patch = ElevationPatch {
        row0: 30,
        col0: 25,
        rows: 40,
        cols: 40,
        elevations_m: &heights,
    };
    let mut one_thread = planner_with_threads(&dem, 1);
    let alone = one_thread.apply_patch(&mut dem.clone(), &patch).unwrap();
    let shared = planner.apply_patch(&mut dem, &patch).unwrap();
    assert_eq!(planner.worker_jobs() + planner.worker_taken_back(), 1);
    // Each edge once, whichever thread computed it.
    assert_eq!(shared, alone);
    let fresh = EdgeCosts::build(&dem, &default_cost(), MODEL, None);
    assert!(fresh.as_slice().iter().copied().eq(planner.edge_costs()));
}

/// A share the worker finished is handed over as it is: the records the
/// planner's thread would compute for the same rows, in the order of
/// `touched_edges`, once. The test waits (at most 60 s) for the worker to
/// be done before it collects, so this path runs whatever the scheduler.
#[test]
fn a_finished_share_hands_over_the_records_the_planner_thread_computes() {
    let (dem, _) = map_and_patch();
    let t = default_cost();
    let evaluator = EdgeEvaluator::new(&t, MODEL, dem.resolution_m());
    let reach = footprint_cells(t.rover(), dem.resolution_m());
    let worker = RecordWorker::start(&dem, evaluator.clone()).unwrap();
    let (rows, cols) = (dem.rows(), dem.cols());
    // Touched: columns 30..=60 of rows 30..=60; the source rows and
    // columns one beyond.
    let touched = 30..=60usize;
    let lo: Vec<u32> = (0..rows)
        .map(|r| if touched.contains(&r) { 30 } else { u32::MAX })
        .collect();
    let hi: Vec<u32> = (0..rows)
        .map(|r| if touched.contains(&r) { 60 } else { 0 })
        .collect();
    let spans = Spans {
        lo: &lo,
        hi: &hi,
        row0: 0,
    };
    let tasks: Vec<RowTask> = (29..=61).map(|row| RowTask { row, lo: 29, hi: 61 }).collect();
    assert!(worker.post(&dem, &tasks, spans, reach));
    for _ in 0..6000 {
        if lock(&worker.shared).state == State::Done {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut handed = Vec::new();
    assert_eq!(
        worker.collect(|out| handed.extend_from_slice(out)),
        Collected::Done
    );
    let mut expected = Vec::new();
    let mut pose_rows = PoseRows::new(cols);
    touched_records(
        &evaluator,
        &dem,
        (rows, cols),
        &tasks,
        spans,
        &mut pose_rows,
        |_, _, _, r| {
            expected.push(r);
        },
    );
    assert!(expected.len() > 8 * 31 * 31);
    assert_eq!(handed, expected);
    // Handed over once: nothing is left to collect.
    assert_eq!(
        worker.collect(|_| unreachable!("collected twice")),
        Collected::Failed
    );
}
