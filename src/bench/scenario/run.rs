//! One run of a scenario: the rover drives its plan and each step makes
//! the scenario's one kind of change; what runs inside each measurement.

use super::baselines::{Area, Baselines, endpoints};
use super::*;
use crate::bench::measure::{Measured, Meter};
use crate::model::{CostModel, Traversability};
use crate::plan::{
    AStar, EdgeCosts, EdgeEvaluator, ElevationPatch, IncrementalPlanner, PlannerError, ReplanReport,
    ReplanStatus, TransientWindow, footprint_cells,
};
use crate::plan::{MemoryLayout, PlannerConfig};
use crate::plan::{SearchKind, costs_disagree, heading_undercuts};
use crate::plan::{direction_between, step_length_m};
use crate::rng::SplitMix64;
use crate::terrain::{Dem, TerrainKind, TerrainSpec, generate};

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
        change: impl FnOnce(&mut IncrementalPlanner, &mut Dem) -> Result<crate::plan::ChangeEffect, PlannerError>,
        sources: Option<Area>,
    ) -> Result<StepSample, ScenarioError> {
        let (planner, prior) = (&mut self.planner, &mut self.prior);
        let heading = planner.config().search == SearchKind::Heading;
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
            && (if heading {
                // Turns priced: the grid's optimum bounds it from below.
                heading_undercuts(incremental.cost, astar.cost, edges)
            } else {
                costs_disagree(incremental.cost, astar.cost, edges)
            } || costs_disagree(pathfinding.cost, astar.cost, edges));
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
            Scenario::Goal | Scenario::GoalMid => {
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

    /// Moves the rover (unmeasured) to the first cell with an exit on the
    /// diagonal from the map's centre, the window following, and replans;
    /// the rover stays where it is when none of them has an exit.
    fn stand_mid_map(&mut self) -> Result<(), ScenarioError> {
        let n = self.prior.rows();
        let Some(cell) = (n / 2..n.saturating_sub(self.footprint + 2))
            .map(|d| (d, d))
            .find(|&(r, c)| self.planner.has_exit(r * n + c) && (r, c) != self.goal)
        else {
            return Ok(());
        };
        self.rover = cell;
        self.settle_at_rover()
    }

    /// Drives on (unmeasured): move, window follows, replan.
    fn settle_after_move(&mut self) -> Result<(), ScenarioError> {
        if self.advance() {
            self.settle_at_rover()?;
        }
        Ok(())
    }

    /// After the rover moved (unmeasured): the window follows, the planner
    /// replans from the rover's cell, and the baselines' table follows.
    fn settle_at_rover(&mut self) -> Result<(), ScenarioError> {
        let old = self.window;
        self.window = self.window_at(self.rover, self.curve);
        self.planner.set_start(self.rover)?;
        self.planner.set_window(&self.prior, Some(self.window))?;
        self.planner.replan()?;
        let sources = self.sources(None, [&old, &self.window]);
        self.baselines.recompute(&self.prior, Some(&self.window), sources);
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
    let mut prior = crate::terrain::box_smoothed(&truth, spec.prior_smoothing_cells)?;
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
    if spec.scenario == Scenario::GoalMid {
        run.stand_mid_map()?;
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
        worker_taken_back: run.planner.worker_taken_back(),
    })
}
