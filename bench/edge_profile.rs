//! `cargo bench --bench edge_profile`: nanoseconds per pose and per edge,
//! by phase of the edge-cost pipeline (issue 8), on a 512 x 512 rough map
//! at 0.1 m with the built-in profile (proposed cost). Each phase is timed
//! over every `(cell, dir)` of the map with `std::time::Instant`, best of
//! `reps` runs. Arguments after `--`: `[size] [reps]`.
//!
//! Phases: `pose` (eq. 9-14: 4 bilinear wheel heights, 3 asin), `exact
//! slip + cost` (MODEL.md in f64: 5 sigmoids, from given poses), `record`
//! (limits, signed-mode bit, quantization, from given poses), `table cost`
//! (a record priced from the slip tables), and the whole-map builds.

use slipnav::config::Profile;
use slipnav::model::{CostModel, Pose, SlipSource};
use slipnav::plan::{
    AStar, DIRECTIONS, EdgeCosts, EdgeEvaluator, EdgeRecord, IncrementalPlanner, PlannerConfig, neighbour,
    step_length_m,
};
use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
use std::hint::black_box;
use std::time::Instant;

fn best_ns_per(reps: usize, count: usize, mut work: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        black_box(work());
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / count as f64);
    }
    best
}

fn main() {
    let numbers: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let n = numbers.first().copied().unwrap_or(512);
    let reps = numbers.get(1).copied().unwrap_or(3).max(1);
    let Ok(profile) = Profile::builtin() else {
        eprintln!("built-in profile does not load");
        std::process::exit(1);
    };
    let t = &profile.traversability;
    let Ok(dem) = generate(&TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 1,
        size_m: n as f64 * 0.1,
        resolution_m: 0.1,
    }) else {
        eprintln!("terrain does not generate");
        std::process::exit(1);
    };
    let cells = dem.cell_count();
    let edges = cells * DIRECTIONS;
    let cols = dem.cols();
    let evaluator = EdgeEvaluator::new(t, CostModel::Proposed, 0.1);
    // Poses of every (cell, heading), kept for the later phases.
    let mut poses: Vec<Option<Pose>> = vec![None; edges];
    let pose_ns = best_ns_per(reps, edges, || {
        for (i, p) in poses.iter_mut().enumerate() {
            *p = EdgeEvaluator::pose_for(
                &dem,
                t,
                i / DIRECTIONS / cols,
                i / DIRECTIONS % cols,
                i % DIRECTIONS,
            );
        }
        0.0
    });
    let estimate_ns = best_ns_per(reps, edges, || {
        let mut sum = 0.0;
        for i in 0..edges {
            let e =
                evaluator.pose_estimate(&dem, i / DIRECTIONS / cols, i / DIRECTIONS % cols, i % DIRECTIONS);
            sum += e.map_or(0.0, |e| e.pose.pitch_rad);
        }
        sum
    });
    let mut run = vec![None; cols];
    let estimate_run_ns = best_ns_per(reps, edges, || {
        let mut sum = 0.0;
        for dir in 0..DIRECTIONS {
            for row in 0..dem.rows() {
                evaluator.pose_estimates(&dem, row, 0, dir, &mut run);
                sum += run.iter().flatten().map(|e| e.pose.pitch_rad).sum::<f64>();
            }
        }
        sum
    });
    let pose_of = |r: usize, c: usize, d: usize| poses[(r * cols + c) * DIRECTIONS + d];
    let exact_ns = best_ns_per(reps, edges, || {
        let mut sum = 0.0;
        for i in 0..edges {
            let (cell, dir) = (i / DIRECTIONS, i % DIRECTIONS);
            let Some((tr, tc)) = neighbour(dem.rows(), cols, cell / cols, cell % cols, dir) else {
                continue;
            };
            let from = pose_of(cell / cols, cell % cols, dir).map(|p| p.pitch_rad);
            let e = t.edge_from_poses(
                CostModel::Proposed,
                step_length_m(dir, 0.1),
                from,
                pose_of(tr, tc, dir),
                SlipSource::Mean,
            );
            sum += e.map_or(0.0, |e| e.cost);
        }
        sum
    });
    let mut records = vec![EdgeRecord::NONE; edges];
    let record_ns = best_ns_per(reps, edges, || {
        for (i, r) in records.iter_mut().enumerate() {
            let cell = i / DIRECTIONS;
            *r = evaluator.record_with(&dem, (cell / cols, cell % cols), i % DIRECTIONS, pose_of);
        }
        0.0
    });
    let table = evaluator.table();
    let cost_ns = best_ns_per(reps, edges, || {
        let mut sum = 0.0f32;
        for (i, &r) in records.iter().enumerate() {
            let c = table.cost(r, i % DIRECTIONS, None);
            if c.is_finite() {
                sum += c;
            }
        }
        f64::from(sum)
    });
    let build_ns = best_ns_per(reps, edges, || {
        EdgeCosts::build_with(&evaluator, &dem, None).cost(0, 0).into()
    });
    let exact_build_ns = best_ns_per(1, edges, || {
        EdgeCosts::build_exact(&dem, t, CostModel::Proposed, None)
            .cost(0, 0)
            .into()
    });
    let costs = EdgeCosts::build_with(&evaluator, &dem, None);
    let m = n / 16;
    let mut astar = AStar::new(cells);
    let mut expanded = 1;
    let astar_ns = best_ns_per(reps, 1, || {
        let p = astar.search(&costs, (m, m), (n - 1 - m, n - 1 - m));
        expanded = p.map_or(1, |p| p.expansions.max(1));
        0.0
    }) / expanded as f64;
    let mut planner = match IncrementalPlanner::new(
        &dem,
        t.clone(),
        CostModel::Proposed,
        PlannerConfig::DEFAULT,
        (m, m),
        (n - 1 - m, n - 1 - m),
        None,
    ) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("planner: {e}");
            std::process::exit(1);
        }
    };
    let mut fresh_expanded = 1;
    let fresh_ns = best_ns_per(reps, 1, || {
        let _ = planner.set_goal((m, n - 1 - m));
        let _ = planner.set_goal((n - 1 - m, n - 1 - m));
        let r = planner.replan();
        fresh_expanded = r.map_or(1, |r| r.expansions.max(1));
        0.0
    }) / fresh_expanded as f64;
    println!("edge-cost pipeline, {n} x {n} rough map at 0.1 m, proposed cost, best of {reps}");
    println!("{:<44} {:>10}", "phase", "ns");
    println!("{:<44} {:>10.1}", "pose (eq. 9-14), per pose", pose_ns);
    println!(
        "{:<44} {:>10.1}",
        "pose estimate (stencil), per pose", estimate_ns
    );
    println!(
        "{:<44} {:>10.1}",
        "pose estimates by rows of 4, per pose", estimate_run_ns
    );
    println!(
        "{:<44} {:>10.1}",
        "exact slip + cost from poses, per edge", exact_ns
    );
    println!("{:<44} {:>10.1}", "record from poses, per edge", record_ns);
    println!("{:<44} {:>10.1}", "table cost from a record, per edge", cost_ns);
    println!("{:<44} {:>10.1}", "EdgeCosts::build (tables), per edge", build_ns);
    println!(
        "{:<44} {:>10.1}",
        "EdgeCosts::build_exact (MODEL.md), per edge", exact_build_ns
    );
    println!("{:<44} {:>10.1}", "A* on the f32 table, per expansion", astar_ns);
    println!("{:<44} {:>10.1}", "planner fresh search, per expansion", fresh_ns);
    println!("expansions: A* {expanded}, planner fresh search {fresh_expanded}");
}
