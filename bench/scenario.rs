//! The replanning scenarios behind `slipnav bench replan` and
//! `cargo bench --bench replan` (issues 3 and 8). This is benchmark driver
//! code, kept out of the planning module: it is compiled into both binaries
//! with `#[path]`. No clock here either: the caller passes a [`Meter`] that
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
//! - `same-goal`: the goal is set to the one it already is;
//! - `no-path`: a patch of no-data on the rover's cell leaves it no exit.
//!
//! Measured for the incremental planner: the input calls of the step
//! (`set_start`, `apply_changes` / `set_window` / `set_goal`) + `replan`.
//! In the same step the from-scratch A* and `pathfinding::astar` solve the
//! same updated problem on an [`EdgeCosts`] table kept up to date outside
//! the measurement; only their search is measured. Every step compares the
//! optimal costs (MODEL.md section 4: optimal searches on the same costs
//! agree) and, at the end, the planner's costs edge by edge with a full
//! `EdgeCosts::build`.

#[path = "baseline.rs"]
mod baseline;

use crate::measure::{Measured, Meter, nearest_rank};
use baseline::pathfinding_astar;
use serde_json::{Value, json};
use slipnav::model::{CostModel, Traversability};
use slipnav::plan::{
    AStar, DIRECTIONS, EdgeCosts, EdgeEvaluator, ElevationPatch, IncrementalPlanner, MemoryLayout, PlanError,
    PlannerConfig, PlannerError, ReplanError, ReplanReport, ReplanStatus, TransientWindow, costs_disagree,
    direction_between, footprint_cells, step_length_m,
};
use slipnav::rng::SplitMix64;
use slipnav::terrain::{Dem, DemError, TerrainKind, TerrainSpec, generate};
use thiserror::Error;

/// One kind of change per run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    Ahead,
    Anywhere,
    Curve,
    Window,
    Goal,
    SameGoal,
    NoPath,
}

impl Scenario {
    pub const ALL: [Scenario; 7] = [
        Scenario::Ahead,
        Scenario::Anywhere,
        Scenario::Curve,
        Scenario::Window,
        Scenario::Goal,
        Scenario::SameGoal,
        Scenario::NoPath,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Scenario::Ahead => "ahead",
            Scenario::Anywhere => "anywhere",
            Scenario::Curve => "curve",
            Scenario::Window => "window",
            Scenario::Goal => "goal",
            Scenario::SameGoal => "same-goal",
            Scenario::NoPath => "no-path",
        }
    }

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
            Scenario::SameGoal => "goal set to the goal it already is",
            Scenario::NoPath => "no-data patch on the rover's cell (no exit)",
        }
    }
}

/// The scenario's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioSpec {
    pub scenario: Scenario,
    pub size_cells: usize,
    pub patch_cells: usize,
    /// Most steps (drive scenarios also end at the goal).
    pub steps: usize,
    pub seed: u64,
    pub resolution_m: f64,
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
    #[error("terrain: {0}")]
    Terrain(#[from] DemError),
    #[error("planner: {0}")]
    Planner(#[from] PlannerError),
    #[error("replan: {0}")]
    Replan(#[from] ReplanError),
    #[error("{0}")]
    Spec(String),
    #[error("no path from start {start:?} to goal {goal:?} on the prior map (try another --seed)")]
    NoInitialPath {
        start: (usize, usize),
        goal: (usize, usize),
    },
}

/// One solver's result in one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverSample {
    pub measured: Measured,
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
    pub status: ReplanStatus,
    pub edges_recomputed: usize,
    pub full_replan: bool,
    pub astar: SolverSample,
    pub pathfinding: SolverSample,
    pub cost_mismatch: bool,
}

/// Everything one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioReport {
    pub spec: ScenarioSpec,
    pub worker_threads: usize,
    pub cells: usize,
    pub reserved_bytes: u64,
    pub initial: [SolverSample; 3],
    pub samples: Vec<StepSample>,
    /// Edges where the planner's or the baselines' costs differ from a full
    /// rebuild at the end.
    pub cache_mismatches: usize,
    pub reached_goal: bool,
    pub distance_m: f64,
    pub full_replans: usize,
    /// Patch repairs the worker thread shared.
    pub worker_jobs: usize,
}

/// Latency statistics of one solver over a set of steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LatencySummary {
    pub p50_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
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

/// Inclusive rectangle of cells.
#[derive(Debug, Clone, Copy)]
struct Area {
    r0: usize,
    r1: usize,
    c0: usize,
    c1: usize,
}

impl Area {
    fn union(self, o: Self) -> Self {
        Self {
            r0: self.r0.min(o.r0),
            r1: self.r1.max(o.r1),
            c0: self.c0.min(o.c0),
            c1: self.c1.max(o.c1),
        }
    }

    fn grown(self, by: usize, rows: usize, cols: usize) -> Self {
        Self {
            r0: self.r0.saturating_sub(by),
            r1: (self.r1 + by).min(rows - 1),
            c0: self.c0.saturating_sub(by),
            c1: (self.c1 + by).min(cols - 1),
        }
    }

    fn of_window(w: &TransientWindow, res: f64, rows: usize, cols: usize) -> Self {
        let span = |centre: f64, n: usize| {
            let lo = ((centre - w.radius_m) / res).floor().max(0.0) as usize;
            let hi = (((centre + w.radius_m) / res).ceil().max(0.0) as usize).min(n - 1);
            (lo.min(n - 1), hi)
        };
        let (c0, c1) = span(w.centre_m[0], cols);
        let (r0, r1) = span(w.centre_m[1], rows);
        Self { r0, r1, c0, c1 }
    }
}

/// The baselines: their cost table (kept up to date by recomputing whole
/// areas, unmeasured) and A*'s reusable state.
struct Baselines {
    /// False: nothing is recomputed or solved (`ScenarioSpec::baselines`).
    enabled: bool,
    evaluator: EdgeEvaluator,
    table: EdgeCosts,
    astar: AStar,
}

impl Baselines {
    fn recompute(&mut self, dem: &Dem, window: Option<&TransientWindow>, sources: Area) {
        if !self.enabled {
            return;
        }
        // Bounded by the area: its cells x 8 edges.
        for row in sources.r0..=sources.r1 {
            for col in sources.c0..=sources.c1 {
                for dir in 0..DIRECTIONS {
                    let cost = self.evaluator.compute_edge(dem, window, (row, col), dir);
                    self.table.set_cost(row * dem.cols() + col, dir, cost);
                }
            }
        }
    }

    /// Runs both baselines on the table.
    fn solve<M: Meter>(
        &mut self,
        meter: &mut M,
        start: (usize, usize),
        goal: (usize, usize),
    ) -> (SolverSample, SolverSample) {
        if !self.enabled {
            return (SolverSample::default(), SolverSample::default());
        }
        let table = &self.table;
        let astar = &mut self.astar;
        let (found, measured) = meter.measure(|| astar.search(table, start, goal));
        let astar_sample = match found {
            Ok(p) => SolverSample {
                measured,
                expansions: p.expansions,
                cost: Some(p.cost),
            },
            Err(PlanError::NoPath { expansions }) => SolverSample {
                measured,
                expansions,
                cost: None,
            },
            Err(_) => SolverSample {
                measured,
                ..SolverSample::default()
            },
        };
        let ((found, expansions), measured) = meter.measure(|| pathfinding_astar(table, start, goal));
        let pf = SolverSample {
            measured,
            expansions,
            cost: found.map(|(_, c)| c),
        };
        (astar_sample, pf)
    }
}

/// Start and goal a margin in from opposite corners, moved along the
/// diagonal until they are connected on the true terrain (a few tries).
fn endpoints(
    truth: &Dem,
    t: &Traversability,
    size: usize,
    footprint: usize,
) -> Option<((usize, usize), (usize, usize))> {
    let costs = EdgeCosts::build(truth, t, CostModel::Proposed, None);
    let m = (size / 16).max(footprint + 2).min(size / 2);
    let index = |(r, c): (usize, usize)| r * size + c;
    let candidates = |from_low: bool| {
        (0..size / 4)
            .map(move |k| {
                let d = m + k;
                if from_low {
                    (d, d)
                } else {
                    (size - 1 - d, size - 1 - d)
                }
            })
            .filter(|&cell| costs.has_exit(index(cell)))
            .take(4)
            .collect::<Vec<_>>()
    };
    let mut astar = AStar::new(size * size);
    // At most 4 x 4 searches.
    for &start in &candidates(true) {
        for &goal in &candidates(false) {
            if astar.search(&costs, start, goal).is_ok() {
                return Some((start, goal));
            }
        }
    }
    None
}

/// The state of one run.
struct Run<'a> {
    spec: ScenarioSpec,
    t: &'a Traversability,
    truth: Dem,
    prior: Dem,
    planner: IncrementalPlanner,
    baselines: Baselines,
    rover: (usize, usize),
    goal: (usize, usize),
    curve: usize,
    window: TransientWindow,
    footprint: usize,
    patch_buf: Vec<f32>,
    rng: SplitMix64,
    distance_m: f64,
}

impl Run<'_> {
    /// Whether some move enters `cell`, on the planner's costs (the same
    /// as the baselines' table: the run checks them edge by edge).
    fn has_entry(&self, cell: usize) -> bool {
        self.planner.has_entry(cell)
    }

    fn window_at(&self, cell: (usize, usize), curve: usize) -> TransientWindow {
        let res = self.spec.resolution_m;
        TransientWindow {
            centre_m: [cell.1 as f64 * res, cell.0 as f64 * res],
            radius_m: self.t.cost().transient_radius_m,
            curve,
        }
    }

    /// The cell `metres` of travel along the published path (its end if shorter).
    fn along_path(&self, metres: f64) -> Option<(usize, usize)> {
        let path = self.planner.published_path();
        if path.len() < 2 {
            return None;
        }
        let mut travelled = 0.0;
        let mut k = 0usize;
        // At most the path's length.
        while k + 1 < path.len() && travelled < metres {
            let (a, b) = (self.planner.cell_of(path[k]), self.planner.cell_of(path[k + 1]));
            travelled += step_length_m(direction_between(a, b).unwrap_or(0), self.spec.resolution_m);
            k += 1;
        }
        Some(self.planner.cell_of(path[k]).pair())
    }

    /// Fills the patch buffer with true terrain centred on `centre`; returns its corner.
    fn true_patch(&mut self, centre: (usize, usize), p: usize) -> (usize, usize) {
        let (rows, cols) = (self.prior.rows(), self.prior.cols());
        let place = |c: usize, limit: usize| c.saturating_sub(p / 2).min(limit - p);
        let (row0, col0) = (place(centre.0, rows), place(centre.1, cols));
        self.patch_buf.resize(p * p, 0.0);
        for (i, slot) in self.patch_buf.iter_mut().enumerate() {
            *slot = self.truth.get(row0 + i / p, col0 + i % p).unwrap_or(f32::NAN);
        }
        (row0, col0)
    }

    /// The area whose edges a change of `patch` and the windows touches.
    fn sources(&self, patch: Option<Area>, windows: [&TransientWindow; 2]) -> Area {
        let (rows, cols, res) = (self.prior.rows(), self.prior.cols(), self.spec.resolution_m);
        let w =
            Area::of_window(windows[0], res, rows, cols).union(Area::of_window(windows[1], res, rows, cols));
        patch
            .map_or(w, |p| p.union(w))
            .grown(self.footprint + 1, rows, cols)
    }

    /// One measured step: `change` is the planner's input calls; `sources`
    /// the area the baselines recompute afterwards (unmeasured).
    fn step<M: Meter>(
        &mut self,
        meter: &mut M,
        change: impl FnOnce(
            &mut IncrementalPlanner,
            &mut Dem,
        ) -> Result<slipnav::plan::ChangeEffect, PlannerError>,
        sources: Option<Area>,
    ) -> Result<StepSample, ScenarioError> {
        let (planner, prior) = (&mut self.planner, &mut self.prior);
        let (changed, update) = meter.measure(|| change(planner, prior));
        let changed = changed?;
        let (report, search) = meter.measure(|| planner.replan());
        let report: ReplanReport = report?;
        if let Some(area) = sources {
            self.baselines.recompute(&self.prior, Some(&self.window), area);
        }
        let (astar, pathfinding) = self.baselines.solve(meter, self.rover, self.goal);
        let incremental = SolverSample {
            measured: Measured {
                elapsed_ms: update.elapsed_ms + search.elapsed_ms,
                allocations: update.allocations + search.allocations,
            },
            expansions: report.expansions,
            cost: report.search_cost,
        };
        let edges =
            (astar.cost.unwrap_or(0.0) / (self.t.cost().w_distance * self.spec.resolution_m)) as usize + 1;
        let cost_mismatch = self.baselines.enabled
            && !matches!(report.status, ReplanStatus::Exhausted { .. })
            && (costs_disagree(incremental.cost, astar.cost, edges)
                || costs_disagree(pathfinding.cost, astar.cost, edges));
        Ok(StepSample {
            incremental,
            update_ms: update.elapsed_ms,
            search_ms: search.elapsed_ms,
            status: report.status,
            edges_recomputed: changed.edges_recomputed,
            full_replan: changed.full_replan,
            astar,
            pathfinding,
            cost_mismatch,
        })
    }

    /// Drives `step_travel_m` along the path; false at the goal or without a path.
    fn advance(&mut self) -> bool {
        if self.rover == self.goal {
            return false;
        }
        let Some(next) = self.along_path(self.spec.step_travel_m) else {
            return false;
        };
        let (a, b) = (self.rover, next);
        self.distance_m +=
            ((a.0 as f64 - b.0 as f64).hypot(a.1 as f64 - b.1 as f64)) * self.spec.resolution_m;
        self.rover = next;
        true
    }

    /// A move, the window following, and a patch centred on `patch_at`.
    fn drive_with_patch<M: Meter>(
        &mut self,
        meter: &mut M,
        patch_at: impl FnOnce(&mut Self) -> Option<(usize, usize)>,
    ) -> Result<Option<StepSample>, ScenarioError> {
        if !self.advance() {
            return Ok(None);
        }
        let p = self.spec.patch_cells;
        let Some(centre) = patch_at(self) else {
            return Ok(None);
        };
        let (row0, col0) = self.true_patch(centre, p);
        let old = self.window;
        self.window = self.window_at(self.rover, self.curve);
        let (rover, window) = (self.rover, self.window);
        let area = Area {
            r0: row0,
            r1: row0 + p - 1,
            c0: col0,
            c1: col0 + p - 1,
        };
        let sources = self.sources(Some(area), [&old, &window]);
        let buf = std::mem::take(&mut self.patch_buf);
        let sample = self.step(
            meter,
            |planner, prior| {
                let patch = ElevationPatch {
                    row0,
                    col0,
                    rows: p,
                    cols: p,
                    elevations_m: &buf,
                };
                planner.set_start(rover)?;
                planner.apply_changes(prior, Some(window), Some(&patch))
            },
            Some(sources),
        );
        self.patch_buf = buf;
        sample.map(Some)
    }

    /// One step of the run's scenario; `None` when the run is over.
    fn next<M: Meter>(&mut self, meter: &mut M, index: usize) -> Result<Option<StepSample>, ScenarioError> {
        let curve_count = self.t.curves().len();
        match self.spec.scenario {
            Scenario::Ahead => {
                // 1, 1.75, 2.5, 3.25, 4 m ahead in turn.
                let ahead_m = 1.0 + 0.75 * (index % 5) as f64;
                self.drive_with_patch(meter, |run| run.along_path(ahead_m))
            }
            Scenario::Anywhere => self.drive_with_patch(meter, |run| {
                let len = run.planner.published_path().len();
                let k = (run.rng.next_f64() * len as f64) as usize;
                run.planner
                    .published_path()
                    .get(k)
                    .map(|&c| run.planner.cell_of(c).pair())
            }),
            Scenario::Window => {
                if !self.advance() {
                    return Ok(None);
                }
                let old = self.window;
                self.window = self.window_at(self.rover, self.curve);
                let (rover, window) = (self.rover, self.window);
                let sources = self.sources(None, [&old, &window]);
                self.step(
                    meter,
                    |planner, prior| {
                        planner.set_start(rover)?;
                        planner.set_window(prior, Some(window))
                    },
                    Some(sources),
                )
                .map(Some)
            }
            Scenario::Curve => {
                // Drive between switches (unmeasured) so they happen in many places.
                self.settle_after_move()?;
                self.curve = (self.curve + 1) % curve_count.max(1);
                let old = self.window;
                self.window = self.window_at(self.rover, self.curve);
                let window = self.window;
                let sources = self.sources(None, [&old, &window]);
                self.step(
                    meter,
                    |planner, prior| planner.set_window(prior, Some(window)),
                    Some(sources),
                )
                .map(Some)
            }
            Scenario::Goal => {
                let n = self.prior.rows();
                let margin = self.footprint + 2;
                // A few tries for a goal cell that can be entered.
                let mut goal = self.goal;
                for _ in 0..16 {
                    let r = margin + (self.rng.next_f64() * (n - 2 * margin) as f64) as usize;
                    let c = margin + (self.rng.next_f64() * (n - 2 * margin) as f64) as usize;
                    if self.has_entry(r * n + c) && (r, c) != self.goal {
                        goal = (r, c);
                        break;
                    }
                }
                self.goal = goal;
                self.goal_step(meter)
            }
            Scenario::SameGoal => {
                self.settle_after_move()?;
                self.goal_step(meter)
            }
            Scenario::NoPath => {
                self.settle_after_move()?;
                let rover = self.rover;
                let hole = [f32::NAN];
                let area = Area {
                    r0: rover.0,
                    r1: rover.0,
                    c0: rover.1,
                    c1: rover.1,
                };
                let sources = self.sources(Some(area), [&self.window, &self.window]);
                let saved = self.prior.get(rover.0, rover.1).unwrap_or(0.0);
                let sample = self.step(
                    meter,
                    |planner, prior| {
                        let patch = ElevationPatch {
                            row0: rover.0,
                            col0: rover.1,
                            rows: 1,
                            cols: 1,
                            elevations_m: &hole,
                        };
                        planner.apply_patch(prior, &patch)
                    },
                    Some(sources),
                )?;
                // Put the cell back (unmeasured) so the drive goes on.
                let back = [saved];
                let patch = ElevationPatch {
                    row0: rover.0,
                    col0: rover.1,
                    rows: 1,
                    cols: 1,
                    elevations_m: &back,
                };
                self.planner.apply_patch(&mut self.prior, &patch)?;
                self.planner.replan()?;
                self.baselines.recompute(&self.prior, Some(&self.window), sources);
                Ok(Some(sample))
            }
        }
    }

    /// A measured `set_goal(self.goal)` + replan.
    fn goal_step<M: Meter>(&mut self, meter: &mut M) -> Result<Option<StepSample>, ScenarioError> {
        let goal = self.goal;
        let set = |planner: &mut IncrementalPlanner, _: &mut Dem| {
            planner.set_goal(goal)?;
            Ok(Default::default())
        };
        self.step(meter, set, None).map(Some)
    }

    /// Drives on (unmeasured): move, window follows, replan.
    fn settle_after_move(&mut self) -> Result<(), ScenarioError> {
        if self.advance() {
            let old = self.window;
            self.window = self.window_at(self.rover, self.curve);
            self.planner.set_start(self.rover)?;
            self.planner.set_window(&self.prior, Some(self.window))?;
            self.planner.replan()?;
            let sources = self.sources(None, [&old, &self.window]);
            self.baselines.recompute(&self.prior, Some(&self.window), sources);
        }
        Ok(())
    }
}

/// Runs one scenario; `meter` times what the module doc lists.
pub fn run<M: Meter>(
    spec: &ScenarioSpec,
    traversability: &Traversability,
    config: PlannerConfig,
    meter: &mut M,
) -> Result<ScenarioReport, ScenarioError> {
    let n = spec.size_cells;
    let p = spec.patch_cells;
    if spec.steps > MAX_STEPS {
        return Err(ScenarioError::Spec(format!(
            "at most {MAX_STEPS} steps, got {}",
            spec.steps
        )));
    }
    if n < 16 || p == 0 || p > n {
        return Err(ScenarioError::Spec(format!(
            "size must be >= 16 cells and patch in 1..=size, got size {n}, patch {p}"
        )));
    }
    // Refuse an over-budget grid before the terrain and baselines allocate.
    MemoryLayout::for_grid(n, n, traversability.curves().len(), config.worker_threads)
        .check(config.memory_budget_bytes)
        .map_err(|e| ScenarioError::Planner(PlannerError::Budget(e)))?;
    let res = spec.resolution_m;
    let truth = generate(&TerrainSpec {
        kind: TerrainKind::Rough,
        seed: spec.seed,
        size_m: n as f64 * res,
        resolution_m: res,
    })?;
    let mut prior = slipnav::terrain::box_smoothed(&truth, spec.prior_smoothing_cells)?;
    let t = traversability;
    let footprint = footprint_cells(t.rover(), res);
    // Endpoints connected on the true terrain, so the drive can succeed.
    let (start, goal) = endpoints(&truth, t, n, footprint)
        .ok_or_else(|| ScenarioError::Spec(format!("no connected start and goal on seed {}", spec.seed)))?;
    // The rover has seen the terrain around its start before it plans.
    {
        let place = |c: usize, limit: usize| c.saturating_sub(p / 2).min(limit - p);
        let (row0, col0) = (place(start.0, n), place(start.1, n));
        let z = prior.elevations_m_mut();
        // P x P cells.
        for i in 0..p * p {
            let (r, c) = (row0 + i / p, col0 + i % p);
            z[r * n + c] = truth.get(r, c).unwrap_or(f32::NAN);
        }
    }
    let window = TransientWindow {
        centre_m: [start.1 as f64 * res, start.0 as f64 * res],
        radius_m: t.cost().transient_radius_m,
        curve: 0,
    };
    let planner = IncrementalPlanner::new(
        &prior,
        t.clone(),
        CostModel::Proposed,
        config,
        start,
        goal,
        Some(window),
    )?;
    let evaluator = EdgeEvaluator::new(t, CostModel::Proposed, res);
    let table = EdgeCosts::build_with(&evaluator, &prior, Some(&window));
    let mut run = Run {
        spec: *spec,
        t,
        truth,
        prior,
        planner,
        baselines: Baselines {
            enabled: spec.baselines,
            evaluator,
            table,
            astar: AStar::new(n * n),
        },
        rover: start,
        goal,
        curve: 0,
        window,
        footprint,
        patch_buf: vec![0.0; p * p],
        rng: SplitMix64::new(spec.seed ^ 0x5EED),
        distance_m: 0.0,
    };
    let (first, measured) = meter.measure(|| run.planner.replan());
    let first = first?;
    let initial_inc = SolverSample {
        measured,
        expansions: first.expansions,
        cost: first.search_cost,
    };
    let (a0, pf0) = run.baselines.solve(meter, start, goal);
    if first.search_cost.is_none() {
        return Err(ScenarioError::NoInitialPath { start, goal });
    }
    let mut samples = Vec::with_capacity(spec.steps);
    for index in 0..spec.steps {
        match run.next(meter, index)? {
            Some(sample) => samples.push(sample),
            None => break,
        }
    }
    // The planner's costs and the baselines' table against a full rebuild.
    let rebuilt = EdgeCosts::build(&run.prior, t, CostModel::Proposed, run.planner.window());
    let cache_mismatches = rebuilt
        .as_slice()
        .iter()
        .zip(run.planner.edge_costs())
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count()
        + if spec.baselines {
            rebuilt
                .as_slice()
                .iter()
                .zip(run.baselines.table.as_slice())
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .count()
        } else {
            0
        };
    Ok(ScenarioReport {
        spec: *spec,
        worker_threads: config.worker_threads,
        cells: n * n,
        reserved_bytes: run.planner.reserved_bytes(),
        initial: [initial_inc, a0, pf0],
        samples,
        cache_mismatches,
        reached_goal: run.rover == run.goal,
        distance_m: run.distance_m,
        full_replans: run.planner.full_replans(),
        worker_jobs: run.planner.worker_jobs(),
    })
}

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

    pub fn cost_mismatches(&self) -> usize {
        self.samples.iter().filter(|s| s.cost_mismatch).count()
    }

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
            "allocations in the incremental loop: {}; cost mismatches: {}; cache mismatches: {}; full replans: {}; worker jobs: {}",
            self.allocations_in_loop(),
            self.cost_mismatches(),
            self.cache_mismatches,
            self.full_replans,
            self.worker_jobs
        );
        let _ = writeln!(
            out,
            "rover travelled {:.1} m, reached goal: {}",
            self.distance_m, self.reached_goal
        );
        out
    }
}
