//! Closed-loop studies (MODEL.md section 8): a grid of terrains, seeds,
//! planning methods, `W_s` values and true sands, each point one mission
//! run in lockstep ([`crate::system::lockstep`]), so that every run is a
//! function of its grid point alone and any slice of the grid (a shard)
//! gives the same rows as the whole.
//!
//! [`method`] parses the methods and their ablation keys, [`stats`] pairs
//! a method with the classical cost over the seeds, [`report`] prints the
//! tables.

pub mod method;
pub mod report;
pub mod stats;

use crate::config::Profile;
use crate::estimate::EstimatorConfig;
use crate::model::{CostModel, Traversability};
use crate::plan::SearchKind;
use crate::sim::SimConfig;
use crate::system::lockstep::{LockstepOptions, LockstepRun, run_lockstep};
use crate::system::planner::{FaultRules, PlannerOptions};
use crate::system::producer::RevealRule;
use crate::terrain::{Dem, TerrainKind, TerrainSpec, generate};
use method::Method;
use serde::{Deserialize, Serialize};

/// Sim time after which a study run gives up, seconds (the default 20 m
/// mission takes about 2,400 s).
pub const MAX_SIM_TIME_S: f64 = 20_000.0;

/// Sim time of `NO_PATH` plans after which a lockstep run ends, seconds
/// (the rover could have driven 1.6 m meanwhile).
pub const NO_PATH_LIMIT_S: f64 = 100.0;

/// A run that drives this many times the straight start-goal distance is
/// wandering (a planner livelock: the default mission drives about 1.4
/// times it) and ends as not reached.
pub const MAX_DISTANCE_FACTOR: f64 = 4.0;

/// One mission in lockstep: the planner's belief and cost, the true sand
/// and terrain, and the seeds. `slipnav run --lockstep` and every study
/// run build their loop through this.
#[derive(Debug, Clone)]
pub struct Mission<'a> {
    /// The planner's model (belief and cost options).
    pub traversability: Traversability,
    /// Its cost model.
    pub cost_model: CostModel,
    /// The profile the planner's budget and tuning come from.
    pub planner_profile: &'a Profile,
    /// The true sand and rover.
    pub truth: &'a Profile,
    /// The true terrain.
    pub terrain: Dem,
    /// Start and goal, map metres.
    pub start_m: [f64; 2],
    /// Goal, map metres.
    pub goal_m: [f64; 2],
    /// Seed of the telemetry noise.
    pub noise_seed: u64,
    /// What the producer reveals, and the prior's smoothing.
    pub reveal: RevealRule,
    /// Planner threads (1 in studies, whose runs share the cores).
    pub worker_threads: usize,
    /// Sim time limit, seconds.
    pub max_sim_time_s: f64,
    /// The planner's search, if not its profile's.
    pub search: Option<SearchKind>,
    /// Whether a rover that cut a corner keeps its path, if not its profile's.
    pub cut_corners: Option<bool>,
    /// The heading-aware search's horizon, metres, if not its profile's.
    pub heading_horizon_m: Option<f64>,
}

impl Mission<'_> {
    /// The lockstep options of this mission.
    pub fn lockstep_options(&self) -> LockstepOptions {
        let mut config = self.planner_profile.planner;
        config.worker_threads = self.worker_threads;
        if let Some(search) = self.search {
            config.search = search;
        }
        if let Some(cut) = self.cut_corners {
            config.cut_corners = cut;
        }
        if let Some(metres) = self.heading_horizon_m {
            config.heading_horizon_m = metres;
        }
        LockstepOptions {
            planner: PlannerOptions {
                traversability: self.traversability.clone(),
                cost_model: self.cost_model,
                config,
                goal_m: self.goal_m,
                start_m: self.start_m,
                rules: FaultRules::DEFAULT,
            },
            reveal: self.reveal,
            estimator: EstimatorConfig::DEFAULT,
            terrain: self.terrain.clone(),
            true_rover: *self.truth.traversability.rover(),
            true_curves: self.truth.traversability.curves().clone(),
            sim: SimConfig {
                seed: self.noise_seed,
                ..SimConfig::DEFAULT
            },
            heading_rad: (self.goal_m[1] - self.start_m[1]).atan2(self.goal_m[0] - self.start_m[0]),
            max_sim_time_s: self.max_sim_time_s,
            no_path_limit_s: NO_PATH_LIMIT_S,
            max_distance_factor: MAX_DISTANCE_FACTOR,
        }
    }

    /// Runs the mission.
    pub fn run(&self) -> Result<LockstepRun, String> {
        run_lockstep(&self.lockstep_options()).map_err(|e| e.to_string())
    }
}

/// A true sand of a study: a label and the profile whose curves and rover
/// the simulated rover drives with.
#[derive(Debug, Clone)]
pub struct Truth {
    /// What the tables call it (`profile`: the planner's own).
    pub label: String,
    /// The profile.
    pub profile: Profile,
}

/// The grid of a study.
#[derive(Debug, Clone)]
pub struct StudySpec {
    /// Terrain kinds.
    pub kinds: Vec<TerrainKind>,
    /// Seeds: of the terrain and of the telemetry noise alike.
    pub seeds: Vec<u64>,
    /// Methods, the baseline (`classical`) among them.
    pub methods: Vec<Method>,
    /// `W_s` values for the methods that sweep it (empty: the profile's).
    pub w_slips: Vec<f64>,
    /// True sands.
    pub truths: Vec<Truth>,
    /// Start, map metres.
    pub start_m: [f64; 2],
    /// Goal, map metres.
    pub goal_m: [f64; 2],
    /// Sim time limit per run, seconds.
    pub max_sim_time_s: f64,
}

/// One point of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    /// Index into [`StudySpec::kinds`].
    pub kind: usize,
    /// The seed.
    pub seed: u64,
    /// Index into [`StudySpec::truths`].
    pub truth: usize,
    /// Index into [`StudySpec::methods`].
    pub method: usize,
    /// `W_s`, for a method that sweeps it.
    pub w_slip: Option<f64>,
}

/// What one run measured (MODEL.md section 8), with its grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Position of the run in the whole grid ([`StudySpec::jobs`]), so
    /// that shards merge back into the grid's order.
    pub index: usize,
    /// Terrain kind.
    pub kind: String,
    /// Seed of terrain and noise.
    pub seed: u64,
    /// Label of the true sand.
    pub truth: String,
    /// Label of the method.
    pub method: String,
    /// `W_s` of the run, for a method that sweeps it.
    pub w_slip: Option<f64>,
    /// The rover reached the goal.
    pub reached_goal: bool,
    /// How the run ended: `reached`, `stuck`, `no_path`, `other_goal`,
    /// `wandered` or `time_limit`
    /// ([`Outcome`](crate::system::lockstep::Outcome)). Only runs that reached the
    /// goal enter the tables' means and pairs; the others are counted.
    pub outcome: String,
    /// Its pose on the true terrain became invalid.
    pub stuck: bool,
    /// Distance driven, metres.
    pub distance_m: f64,
    /// Mission time, seconds of sim time: driving and turning in place
    /// (MODEL.md section 8).
    pub time_s: f64,
    /// Mean true slip over driving time.
    pub slip_mean: f64,
    /// Population std of the true slip over driving time.
    pub slip_std: f64,
    /// Largest true slip.
    pub slip_max: f64,
    /// Mean `|ds/dt|`, 1/s.
    pub rate_mean_per_s: f64,
    /// Population std of `|ds/dt|`, 1/s.
    pub rate_std_per_s: f64,
    /// `sum(s dt)`, seconds: the energy proxy.
    pub slip_time_s: f64,
    /// Replans of the planner.
    pub replans: u64,
    /// Curve switches of the estimator.
    pub curve_switches: u64,
    /// Changes of the curve the planner used inside its window.
    pub planner_curve_changes: u64,
    /// Heading turned in place over the mission, radians.
    pub heading_change_rad: f64,
    /// Time spent turning in place, seconds (within `time_s`).
    pub turning_s: f64,
}

impl StudySpec {
    /// Every grid point, in the order the tables and files list them:
    /// terrain, true sand, seed, method, `W_s`. A method that does not
    /// sweep `W_s` runs once per seed.
    pub fn jobs(&self) -> Vec<Job> {
        let mut jobs = Vec::new();
        for kind in 0..self.kinds.len() {
            for truth in 0..self.truths.len() {
                for &seed in &self.seeds {
                    for (method, m) in self.methods.iter().enumerate() {
                        let sweep: Vec<Option<f64>> = if m.sweeps_w_slip() && !self.w_slips.is_empty() {
                            self.w_slips.iter().map(|&w| Some(w)).collect()
                        } else {
                            vec![None]
                        };
                        for w_slip in sweep {
                            jobs.push(Job {
                                kind,
                                seed,
                                truth,
                                method,
                                w_slip,
                            });
                        }
                    }
                }
            }
        }
        jobs
    }

    /// The jobs of shard `k` of `n` (1-based) with their grid indices:
    /// every `n`-th job from the `k`-th, a deterministic slice whose union
    /// over `k` is the grid.
    pub fn shard(jobs: Vec<Job>, k: usize, n: usize) -> Vec<(usize, Job)> {
        jobs.into_iter()
            .enumerate()
            .filter(|(i, _)| i % n == k - 1)
            .collect()
    }

    /// Runs grid point `index` (`job`) with `planner` as the planner's profile.
    pub fn run(&self, planner: &Profile, index: usize, job: &Job) -> Result<RunRow, String> {
        let method = &self.methods[job.method];
        let truth = &self.truths[job.truth];
        let kind = self.kinds[job.kind];
        let spec = TerrainSpec {
            kind,
            seed: job.seed,
            size_m: planner.map.size_m,
            resolution_m: planner.map.resolution_m,
        };
        let terrain =
            generate(&spec).map_err(|e| format!("terrain {} seed {}: {e}", kind.name(), job.seed))?;
        let traversability = method.traversability(planner, &truth.profile, job.w_slip)?;
        let w_slip = (method.cost_model == CostModel::Proposed).then_some(traversability.cost().w_slip);
        let mission = Mission {
            traversability,
            cost_model: method.cost_model,
            planner_profile: planner,
            truth: &truth.profile,
            terrain,
            start_m: self.start_m,
            goal_m: self.goal_m,
            noise_seed: job.seed,
            reveal: RevealRule {
                prior_smoothing_cells: method.prior_smoothing_cells,
                ..RevealRule::DEFAULT
            },
            worker_threads: 1,
            max_sim_time_s: self.max_sim_time_s,
            search: method.search,
            cut_corners: method.cut_corners,
            heading_horizon_m: method.heading_horizon_m,
        };
        let run = mission
            .run()
            .map_err(|e| format!("{} seed {} {}: {e}", kind.name(), job.seed, method.label))?;
        let (r, s) = (&run.record, &run.stats);
        Ok(RunRow {
            index,
            kind: kind.name().to_string(),
            seed: job.seed,
            truth: truth.label.clone(),
            method: method.label.clone(),
            w_slip,
            reached_goal: r.reached_goal,
            outcome: run.outcome().name().to_string(),
            stuck: r.stuck,
            distance_m: r.distance_m,
            time_s: s.driving_time_s() + s.turning_s(),
            slip_mean: s.slip_mean(),
            slip_std: s.slip_std(),
            slip_max: s.slip_max(),
            rate_mean_per_s: s.rate_mean_abs_per_s(),
            rate_std_per_s: s.rate_std_abs_per_s(),
            slip_time_s: s.slip_time_s(),
            replans: r.replans,
            curve_switches: r.curve_switches,
            planner_curve_changes: r.curve_changes.len() as u64,
            heading_change_rad: s.heading_change_rad(),
            turning_s: s.turning_s(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(methods: &[&str], w_slips: Vec<f64>) -> StudySpec {
        StudySpec {
            kinds: vec![TerrainKind::Crater, TerrainKind::Rough],
            seeds: vec![1, 2, 3],
            methods: methods.iter().map(|m| Method::parse(m).unwrap()).collect(),
            w_slips,
            truths: vec![Truth {
                label: "profile".into(),
                profile: Profile::builtin().unwrap(),
            }],
            start_m: [1.0, 1.0],
            goal_m: [18.0, 18.0],
            max_sim_time_s: MAX_SIM_TIME_S,
        }
    }

    #[test]
    fn the_grid_sweeps_w_s_only_where_the_method_takes_it_and_shards_partition_it() {
        let s = spec(&["classical", "paper", "proposed:ws=0.3"], vec![0.1, 0.5, 0.9]);
        let jobs = s.jobs();
        // Per terrain and seed: classical once, paper three times, the fixed one once.
        assert_eq!(jobs.len(), 2 * 3 * (1 + 3 + 1));
        assert_eq!(jobs.iter().filter(|j| j.w_slip.is_some()).count(), 2 * 3 * 3);
        let mut seen = Vec::new();
        for k in 1..=4 {
            seen.extend(StudySpec::shard(jobs.clone(), k, 4));
        }
        seen.sort_by_key(|(i, _)| *i);
        let whole: Vec<(usize, Job)> = jobs.into_iter().enumerate().collect();
        assert_eq!(seen, whole);
    }
}
