//! `cargo bench --bench replan`: the replanning scenarios of
//! `slipnav::bench::scenario` (issues 3 and 8) at 512 x 512 cells with 32 x 32
//! patches, timed with `std::time::Instant`, heap allocations inside the
//! incremental planner's measured steps counted by this binary's global
//! allocator. Same numbers as `slipnav bench replan --scenario NAME`;
//! arguments after `--`: `[size] [patch] [steps] [seed] [worker threads]`
//! and scenario names (default: every one), and `planner-only` to run the
//! planner without the baselines (for a profiler: no speed-up is then
//! reported). The JSON of every run goes to `target/replan-bench.json`.

use slipnav::bench::measure::{ClockMeter, CountingAllocator};
use slipnav::bench::scenario::{self, Scenario, ScenarioSpec};
use slipnav::config::Profile;
use std::process::ExitCode;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; numbers are positional.
    let numbers: Vec<u64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let arg = |i: usize, default: u64| numbers.get(i).copied().unwrap_or(default);
    let d = ScenarioSpec::DEFAULT;
    let profile = match Profile::builtin() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("replan bench: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut config = profile.planner;
    config.worker_threads = arg(4, config.worker_threads as u64) as usize;
    let named: Vec<Scenario> = std::env::args()
        .skip(1)
        .filter_map(|a| Scenario::from_name(&a))
        .collect();
    let chosen = if named.is_empty() {
        Scenario::ALL.to_vec()
    } else {
        named
    };
    let baselines = !std::env::args().any(|a| a == "planner-only");
    let mut ok = true;
    let mut all = serde_json::Map::new();
    for scenario in chosen {
        let spec = ScenarioSpec {
            scenario,
            size_cells: arg(0, d.size_cells as u64) as usize,
            patch_cells: arg(1, d.patch_cells as u64) as usize,
            steps: arg(2, d.steps as u64) as usize,
            seed: arg(3, d.seed),
            baselines,
            ..d
        };
        match scenario::run(&spec, &profile.traversability, config, &mut ClockMeter) {
            Ok(report) => {
                print!("{}", report.to_text());
                ok &= report.cost_mismatches() == 0 && report.cache_mismatches == 0;
                all.insert(scenario.name().to_string(), report.to_json());
            }
            Err(e) => {
                eprintln!("replan bench: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/replan-bench.json");
    if let Err(e) = std::fs::write(&path, serde_json::Value::Object(all).to_string()) {
        eprintln!("replan bench: cannot write {}: {e}", path.display());
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        eprintln!("replan bench: incremental and from-scratch costs disagree");
        ExitCode::FAILURE
    }
}
