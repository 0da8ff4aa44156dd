//! `slipnav bench replan`: replanning latency of the incremental planner
//! against from-scratch A* and `pathfinding::astar` on the scenarios of
//! `slipnav::bench::scenario` (issues 3 and 8). Timing happens here, with
//! `std::time::Instant` (`slipnav::bench::measure::ClockMeter`); the scenarios
//! themselves never touch the clock.
//!
//! Allocation counting: this module installs the binary's global
//! allocator, `measure::CountingAllocator`, a pass-through to the
//! system allocator that bumps a thread-local counter per allocation. The
//! meter reads it before and after each measured closure, so
//! `allocations_in_loop` counts exactly the heap allocations made inside
//! the incremental planner's measured steps on the planner's thread.

use super::CliResult;
use super::bench_table::{Row, side_by_side};
use super::common::{out, write_text};
use clap::{Args, Subcommand};
use serde_json::{Value, json};
use slipnav::bench::measure::{ClockMeter, CountingAllocator};
use slipnav::bench::scenario::{self, Scenario, ScenarioSpec};
use slipnav::config::Profile;
use std::path::{Path, PathBuf};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub which: BenchCommand,
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Replanning latency: incremental D* Lite vs from-scratch A* and pathfinding::astar.
    Replan(ReplanArgs),
}

#[derive(Debug, Args)]
pub struct ReplanArgs {
    /// Map side, cells (0.1 m each).
    #[arg(long, default_value_t = 512)]
    pub size: usize,
    /// Patch side, cells.
    #[arg(long, default_value_t = 32)]
    pub patch: usize,
    /// Most steps (1 to 100000); drive scenarios also end at the goal.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub steps: u32,
    /// Terrain seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// ahead, anywhere, curve, window, goal, goal-mid, same-goal, no-path, or all
    /// (every one, plus ahead with 64 x 64 patches).
    #[arg(long, default_value = "ahead", value_parser = parse_scenarios)]
    pub scenario: ScenarioChoice,
    /// Planner worker threads (profile planner.worker-threads by default).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=2))]
    pub worker_threads: Option<u32>,
    /// Write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// A second profile run on every scenario right after the first
    /// (profiles/paper-cost.toml, say), with a side-by-side table at the end.
    #[arg(long, value_name = "FILE")]
    pub compare_profile: Option<PathBuf>,
}

/// One scenario or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScenarioChoice {
    One(Scenario),
    All,
}

fn parse_scenarios(s: &str) -> Result<ScenarioChoice, String> {
    if s == "all" {
        return Ok(ScenarioChoice::All);
    }
    Scenario::from_name(s).map(ScenarioChoice::One).ok_or_else(|| {
        let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
        format!(
            "unknown scenario '{s}' (want one of {}, or all)",
            names.join(", ")
        )
    })
}

pub fn run(args: &BenchArgs, profile: Option<&Path>) -> CliResult {
    match &args.which {
        BenchCommand::Replan(a) => replan(a, profile),
    }
}

fn replan(args: &ReplanArgs, profile: Option<&Path>) -> CliResult {
    let profile = Profile::load_or_builtin(profile)?;
    let compare = args
        .compare_profile
        .as_deref()
        .map(|p| Profile::load_or_builtin(Some(p)))
        .transpose()?;
    let planner_config = |p: &Profile| {
        let mut config = p.planner;
        if let Some(n) = args.worker_threads {
            config.worker_threads = n as usize;
        }
        config
    };
    let config = planner_config(&profile);
    let base = ScenarioSpec {
        size_cells: args.size,
        patch_cells: args.patch,
        steps: args.steps as usize,
        seed: args.seed,
        ..ScenarioSpec::DEFAULT
    };
    let runs: Vec<(String, ScenarioSpec)> = match args.scenario {
        ScenarioChoice::One(s) => vec![(s.name().to_string(), ScenarioSpec { scenario: s, ..base })],
        ScenarioChoice::All => {
            let mut runs: Vec<(String, ScenarioSpec)> = Scenario::ALL
                .iter()
                .map(|&s| (s.name().to_string(), ScenarioSpec { scenario: s, ..base }))
                .collect();
            let wide = 64.min(args.size);
            if wide != args.patch {
                runs.insert(
                    1,
                    (
                        format!("ahead-{wide}"),
                        ScenarioSpec {
                            scenario: Scenario::Ahead,
                            patch_cells: wide,
                            ..base
                        },
                    ),
                );
            }
            runs
        }
    };
    let mut first: Option<Value> = None;
    let mut all = serde_json::Map::new();
    let mut compared = serde_json::Map::new();
    let mut rows = Vec::new();
    for (name, spec) in &runs {
        let report = scenario::run(spec, &profile.traversability, config, &mut ClockMeter)?;
        out!("{}", report.to_text());
        let j = report.to_json();
        first.get_or_insert_with(|| j.clone());
        all.insert(name.clone(), j);
        // The second profile right after, on the same terrain and steps.
        if let Some(other) = &compare {
            let second = scenario::run(
                spec,
                &other.traversability,
                planner_config(other),
                &mut ClockMeter,
            )?;
            out!("with profile {}:\n{}", other.name, second.to_text());
            compared.insert(name.clone(), second.to_json());
            rows.push((Row::of(name, &report), Row::of(name, &second)));
        }
    }
    if let Some(other) = &compare {
        out!("{}", side_by_side([&profile.name, &other.name], &rows));
    }
    if let Some(path) = &args.json {
        let mut doc = first.unwrap_or_else(|| json!({}));
        if let Some(map) = doc.as_object_mut() {
            if runs.len() > 1 {
                map.insert("scenarios".to_string(), Value::Object(all));
            }
            if let Some(other) = &compare {
                map.insert(
                    "compare_profile".to_string(),
                    json!({"name": other.name, "scenarios": Value::Object(compared)}),
                );
            }
        }
        let text = serde_json::to_string_pretty(&doc)?;
        write_text(path, &(text + "\n"))?;
    }
    Ok(())
}
