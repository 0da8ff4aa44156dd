//! A scenario's report: latency summaries and the JSON of `bench replan`.

use super::*;
use crate::plan::ReplanStatus;
use serde_json::{Value, json};

impl ScenarioReport {
    /// Latency summaries `[incremental, astar, pathfinding]`.
    pub fn summaries(&self) -> [LatencySummary; 3] {
        let of = |f: fn(&StepSample) -> SolverSample| {
            LatencySummary::of(self.samples.iter().map(|s| {
                let x = f(s);
                (x.measured.elapsed_ms, x.expansions)
            }))
        };
        [of(|s| s.incremental), of(|s| s.astar), of(|s| s.pathfinding)]
    }

    /// The incremental planner's two parts `[update, search]`.
    pub fn incremental_parts(&self) -> [LatencySummary; 2] {
        let part = |f: fn(&StepSample) -> f64| {
            LatencySummary::of(self.samples.iter().map(|s| (f(s), s.incremental.expansions)))
        };
        [part(|s| s.update_ms), part(|s| s.search_ms)]
    }

    /// Heap allocations counted inside the incremental measurements.
    pub fn allocations_in_loop(&self) -> u64 {
        self.samples
            .iter()
            .map(|s| s.incremental.measured.allocations)
            .sum()
    }

    /// Steps whose optimal costs disagreed.
    pub fn cost_mismatches(&self) -> usize {
        self.samples.iter().filter(|s| s.cost_mismatch).count()
    }

    /// The planner's reserved memory per cell, bytes.
    pub fn bytes_per_cell(&self) -> f64 {
        self.reserved_bytes as f64 / self.cells as f64
    }

    fn count_status(&self, want: fn(&ReplanStatus) -> bool) -> usize {
        self.samples.iter().filter(|s| want(&s.status)).count()
    }

    /// Mean edges recomputed per step and nanoseconds of update per edge.
    pub fn edge_figures(&self) -> (f64, f64) {
        let steps = self.samples.len().max(1) as f64;
        let edges: f64 = self.samples.iter().map(|s| s.edges_recomputed as f64).sum();
        let update_ms: f64 = self.samples.iter().map(|s| s.update_ms).sum();
        (
            edges / steps,
            if edges > 0.0 { update_ms * 1e6 / edges } else { 0.0 },
        )
    }

    /// The `bench replan --json` document (ARCHITECTURE.md keys first).
    pub fn to_json(&self) -> Value {
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
        let [inc, a, pf] = self.summaries();
        let [upd, srch] = self.incremental_parts();
        let (edges, ns_per_edge) = self.edge_figures();
        json!({
            "size": self.spec.size_cells,
            "patch": self.spec.patch_cells,
            "steps": self.samples.len(),
            "incremental": inc.to_json(),
            "astar": a.to_json(),
            "pathfinding": pf.to_json(),
            "speedup_median_vs_astar": ratio(a.p50_ms, inc.p50_ms),
            "speedup_median_vs_pathfinding": ratio(pf.p50_ms, inc.p50_ms),
            "allocations_in_loop": self.allocations_in_loop(),
            "reserved_bytes": self.reserved_bytes,
            "bytes_per_cell": self.bytes_per_cell(),
            "cost_mismatches": self.cost_mismatches(),
            "scenario": self.spec.scenario.name(),
            "seed": self.spec.seed,
            "worker_threads": self.worker_threads,
            "incremental_update": upd.to_json(),
            "incremental_search": srch.to_json(),
            "p99_ratio_vs_astar": ratio(inc.p99_ms, a.p99_ms),
            "initial_plan_ms": {
                "incremental": self.initial[0].measured.elapsed_ms,
                "astar": self.initial[1].measured.elapsed_ms,
                "pathfinding": self.initial[2].measured.elapsed_ms,
            },
            "cache_mismatches": self.cache_mismatches,
            "published": {
                "replaced": self.count_status(|s| *s == ReplanStatus::Replaced),
                "kept": self.count_status(|s| *s == ReplanStatus::Kept),
                "no_path": self.count_status(|s| *s == ReplanStatus::NoPath),
                "exhausted": self.count_status(|s| matches!(s, ReplanStatus::Exhausted { .. })),
            },
            "full_replans": self.full_replans,
            "worker_jobs": self.worker_jobs,
            "worker_taken_back": self.worker_taken_back,
            "mean_edges_recomputed": edges,
            "update_ns_per_edge": ns_per_edge,
            "reached_goal": self.reached_goal,
            "distance_m": self.distance_m,
            "dem_bytes_per_cell": size_of::<f32>(),
            "timing": "incremental: the step's input calls + replan; astar, pathfinding: search only (edge-cost table updated outside the timed region)",
        })
    }

    /// Human-readable summary lines.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        let line = |out: &mut String, name: &str, s: &LatencySummary| {
            let _ = writeln!(
                out,
                "  {name:<12} p50 {:>9.3} ms  p99 {:>9.3} ms  max {:>9.3} ms  mean expansions {:>10.0}",
                s.p50_ms, s.p99_ms, s.max_ms, s.mean_expansions
            );
        };
        let _ = writeln!(
            out,
            "replan bench: {0}x{0} cells, {1}x{1} patches, seed {2}, {3} worker thread(s)",
            self.spec.size_cells, self.spec.patch_cells, self.spec.seed, self.worker_threads
        );
        let [inc, a, pf] = self.summaries();
        let [upd, srch] = self.incremental_parts();
        let _ = writeln!(
            out,
            "scenario {}: {}: {} steps",
            self.spec.scenario.name(),
            self.spec.scenario.title(),
            self.samples.len()
        );
        line(&mut out, "incremental", &inc);
        line(&mut out, " - update", &upd);
        line(&mut out, " - search", &srch);
        line(&mut out, "astar", &a);
        line(&mut out, "pathfinding", &pf);
        let _ = writeln!(
            out,
            "  median speed-up: {:.1}x vs astar, {:.1}x vs pathfinding; p99 {:.2}x astar's",
            a.p50_ms / inc.p50_ms,
            pf.p50_ms / inc.p50_ms,
            inc.p99_ms / a.p99_ms
        );
        let (edges, ns) = self.edge_figures();
        let _ = writeln!(
            out,
            "  edges recomputed per step {edges:.0}, update {ns:.0} ns per edge"
        );
        let _ = writeln!(
            out,
            "initial full plan: incremental {:.1} ms, astar {:.1} ms, pathfinding {:.1} ms",
            self.initial[0].measured.elapsed_ms,
            self.initial[1].measured.elapsed_ms,
            self.initial[2].measured.elapsed_ms
        );
        let _ = writeln!(
            out,
            "memory reserved: {} bytes ({:.2} MiB, {:.2} B/cell; DEM {} B/cell extra)",
            self.reserved_bytes,
            self.reserved_bytes as f64 / f64::from(1u32 << 20),
            self.bytes_per_cell(),
            size_of::<f32>()
        );
        let _ = writeln!(
            out,
            "allocations in the incremental loop: {}; cost mismatches: {}; cache mismatches: {}; full replans: {}; worker jobs: {} (taken back: {})",
            self.allocations_in_loop(),
            self.cost_mismatches(),
            self.cache_mismatches,
            self.full_replans,
            self.worker_jobs,
            self.worker_taken_back
        );
        let _ = writeln!(
            out,
            "rover travelled {:.1} m, reached goal: {}",
            self.distance_m, self.reached_goal
        );
        out
    }
}
