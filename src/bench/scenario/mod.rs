//! The replanning scenarios behind `slipnav bench replan` and
//! `cargo bench --bench replan` (issues 3 and 8). This is benchmark driver
//! code, kept out of the planning module: the library's `bench` module
//! (feature `harness`), which both binaries use. No clock here either: the caller passes a [`Meter`](crate::bench::measure::Meter) that
//! times (and counts allocations of) the closures it is given; this module
//! decides what runs inside each measurement.
//!
//! A rover drives its published plan across generated rough terrain of
//! `size x size` cells at 0.1 m. The planner's prior map is a box-smoothed
//! copy of the true terrain. One run drives one [`Scenario`], whose steps
//! all make one kind of change:
//! - `ahead`: every 0.5 m of travel, a `patch x patch` window of *true*
//!   terrain centred on the path 1 to 4 m ahead replaces the prior there,
//!   and the transient window (MODEL.md section 3) follows the rover;
//! - `anywhere`: the same, with the patch centred anywhere on the path;
//! - `curve`: the rover stands and the selected slip curve switches;
//! - `window`: the rover drives 0.5 m and the window follows, no patch;
//! - `goal`: the rover stands and the goal moves to a new cell;
//! - `goal-mid`: the same with the rover standing mid-map. From the
//!   start's corner, A\*'s search from the rover can flood only a quarter
//!   of the disc that D\* Lite's search from an interior goal floods;
//!   mid-map, neither search is cut by the map's edges that way;
//! - `same-goal`: the goal is set to the one it already is;
//! - `no-path`: a patch of no-data on the rover's cell leaves it no exit.
//!
//! Measured for the incremental planner: the input calls of the step
//! (`set_start`, `apply_changes` / `set_window` / `set_goal`) + `replan`.
//! In the same step the from-scratch A* and `pathfinding::astar` solve the
//! same updated problem on an [`EdgeCosts`](crate::plan::EdgeCosts) table kept up to date outside
//! the measurement; only their search is measured. Every step compares the
//! optimal costs (MODEL.md section 4: optimal searches on the same costs
//! agree) and, at the end, the planner's costs edge by edge with a full
//! `EdgeCosts::build`.

mod baselines;
mod report;
mod run;

pub use run::run;

use crate::bench::measure::{Measured, nearest_rank};
use crate::plan::{PlannerError, ReplanError, ReplanStatus};
use crate::terrain::DemError;
use serde_json::{Value, json};
use thiserror::Error;

/// One kind of change per run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// A patch of true terrain on the path 1 to 4 m ahead, every 0.5 m.
    Ahead,
    /// The same, the patch anywhere on the path.
    Anywhere,
    /// The rover stands and the selected slip curve switches.
    Curve,
    /// The rover drives 0.5 m and the window follows, no patch.
    Window,
    /// The rover stands and the goal moves to a new cell.
    Goal,
    /// The same, the rover standing mid-map instead of near its start's corner.
    GoalMid,
    /// The goal is set to the one it already is.
    SameGoal,
    /// A no-data patch on the rover's cell leaves it no exit.
    NoPath,
}

impl Scenario {
    /// Every scenario, in the order `--scenario all` runs them.
    pub const ALL: [Scenario; 8] = [
        Scenario::Ahead,
        Scenario::Anywhere,
        Scenario::Curve,
        Scenario::Window,
        Scenario::Goal,
        Scenario::GoalMid,
        Scenario::SameGoal,
        Scenario::NoPath,
    ];

    /// The scenario's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Ahead => "ahead",
            Scenario::Anywhere => "anywhere",
            Scenario::Curve => "curve",
            Scenario::Window => "window",
            Scenario::Goal => "goal",
            Scenario::GoalMid => "goal-mid",
            Scenario::SameGoal => "same-goal",
            Scenario::NoPath => "no-path",
        }
    }

    /// The scenario of a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    fn title(self) -> &'static str {
        match self {
            Scenario::Ahead => "patch on the path 1-4 m ahead (move + window + patch)",
            Scenario::Anywhere => "patch anywhere on the path (move + window + patch)",
            Scenario::Curve => "slip-curve switch, rover standing",
            Scenario::Window => "window move only (move + window)",
            Scenario::Goal => "goal change, rover standing",
            Scenario::GoalMid => "goal change, rover standing mid-map",
            Scenario::SameGoal => "goal set to the goal it already is",
            Scenario::NoPath => "no-data patch on the rover's cell (no exit)",
        }
    }
}

/// The scenario's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioSpec {
    /// The one kind of change of every step.
    pub scenario: Scenario,
    /// Side of the square map, cells.
    pub size_cells: usize,
    /// Side of a square patch, cells.
    pub patch_cells: usize,
    /// Most steps (drive scenarios also end at the goal).
    pub steps: usize,
    /// Seed of the generated terrain and of the patches' places.
    pub seed: u64,
    /// Cell size, m.
    pub resolution_m: f64,
    /// Travel between two steps of the drive scenarios, m.
    pub step_travel_m: f64,
    /// Box-filter radius of the prior map, cells.
    pub prior_smoothing_cells: usize,
    /// Run the baselines in every step (false: the planner alone, for
    /// profiling it; no speed-up or cost comparison is then reported).
    pub baselines: bool,
}

impl ScenarioSpec {
    /// 512 x 512 cells of 0.1 m, 32 x 32 patches every 0.5 m, 100 steps.
    pub const DEFAULT: Self = Self {
        scenario: Scenario::Ahead,
        size_cells: 512,
        patch_cells: 32,
        steps: 100,
        seed: 1,
        resolution_m: 0.1,
        step_travel_m: 0.5,
        prior_smoothing_cells: 6,
        baselines: true,
    };
}

/// Most steps a scenario takes (bounds its sample buffers).
pub const MAX_STEPS: usize = 100_000;

/// Why the scenario could not run.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The terrain could not be generated or smoothed.
    #[error("terrain: {0}")]
    Terrain(#[from] DemError),
    /// The planner could not be built (a budget below the map, say).
    #[error("planner: {0}")]
    Planner(#[from] PlannerError),
    /// A replan broke one of its bounds.
    #[error("replan: {0}")]
    Replan(#[from] ReplanError),
    /// The parameters are out of range.
    #[error("{0}")]
    Spec(String),
    /// The generated map joins no start and goal.
    #[error("no path from start {start:?} to goal {goal:?} on the prior map (try another --seed)")]
    NoInitialPath {
        /// The start cell tried last, (row, col).
        start: (usize, usize),
        /// The goal cell tried last, (row, col).
        goal: (usize, usize),
    },
}

/// One solver's result in one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverSample {
    /// Its time and allocations.
    pub measured: Measured,
    /// Nodes expanded.
    pub expansions: usize,
    /// Optimal cost, `None` when no path (or the search was cut short).
    pub cost: Option<f64>,
}

/// One step of the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSample {
    /// Incremental total: `update_ms + search_ms`.
    pub incremental: SolverSample,
    /// Incremental: the input calls (start, window, patch, goal).
    pub update_ms: f64,
    /// Incremental: the D* Lite repair and path extraction.
    pub search_ms: f64,
    /// What the replan did with the published path.
    pub status: ReplanStatus,
    /// Edges the step's changes recomputed.
    pub edges_recomputed: usize,
    /// The planner chose a fresh search over a repair.
    pub full_replan: bool,
    /// From-scratch A* on the same updated problem.
    pub astar: SolverSample,
    /// `pathfinding::astar` on the same updated problem.
    pub pathfinding: SolverSample,
    /// The optimal costs of the three disagree beyond the tolerance.
    pub cost_mismatch: bool,
}

/// Everything one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioReport {
    /// What ran.
    pub spec: ScenarioSpec,
    /// The planner's threads.
    pub worker_threads: usize,
    /// Cells of the map.
    pub cells: usize,
    /// Memory the planner reserved at start.
    pub reserved_bytes: u64,
    /// The first plan of `[incremental, astar, pathfinding]`.
    pub initial: [SolverSample; 3],
    /// One sample per step.
    pub samples: Vec<StepSample>,
    /// Edges where the planner's or the baselines' costs differ from a full
    /// rebuild at the end.
    pub cache_mismatches: usize,
    /// A drive scenario reached the goal before its last step.
    pub reached_goal: bool,
    /// Distance driven, m.
    pub distance_m: f64,
    /// Steps in which the planner chose a fresh search.
    pub full_replans: usize,
    /// Patch repairs the worker thread shared.
    pub worker_jobs: usize,
    /// Patch repairs whose share the worker had not started in time, done
    /// by the planner's thread instead.
    pub worker_taken_back: usize,
}

/// Latency statistics of one solver over a set of steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LatencySummary {
    /// Median latency, ms.
    pub p50_ms: f64,
    /// 99th percentile (nearest rank), ms.
    pub p99_ms: f64,
    /// Worst step, ms.
    pub max_ms: f64,
    /// Mean nodes expanded per step.
    pub mean_expansions: f64,
}

impl LatencySummary {
    /// Nearest-rank percentiles of `(milliseconds, expansions)` samples.
    pub fn of(samples: impl Iterator<Item = (f64, usize)>) -> Self {
        let mut ms = Vec::new();
        let mut expansions = 0.0;
        for (t, e) in samples {
            ms.push(t);
            expansions += e as f64;
        }
        if ms.is_empty() {
            return Self::default();
        }
        ms.sort_by(f64::total_cmp);
        let rank = |q: f64| nearest_rank(&ms, q).unwrap_or(0.0);
        Self {
            p50_ms: rank(0.5),
            p99_ms: rank(0.99),
            max_ms: rank(1.0),
            mean_expansions: expansions / ms.len() as f64,
        }
    }

    fn to_json(self) -> Value {
        json!({
            "p50_ms": self.p50_ms,
            "p99_ms": self.p99_ms,
            "max_ms": self.max_ms,
            "mean_expansions": self.mean_expansions,
        })
    }
}
