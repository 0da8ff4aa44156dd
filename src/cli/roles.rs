//! The role subcommands (`map-producer`, `planner`, `estimator`,
//! `sim-rover`): each runs one process of the system on its own, so that an
//! integrator can run it next to their own processes (ARCHITECTURE.md,
//! "Command line").

use super::common::{EndpointArgs, MapArgs, MissionArgs, load_map, load_profile, mission, parse_cost_model};
use super::{CliResult, Exit};
use clap::Args;
use slipnav::config::Profile;
use slipnav::estimate::EstimatorConfig;
use slipnav::model::CostModel;
use slipnav::nodes::ipc::Endpoint;
use slipnav::nodes::{RoleError, RoleRun, RunUntil, estimator, map_producer, planner, sim_rover};
use slipnav::sim::SimConfig;
use slipnav::system::planner::{FaultRules, MAX_DEADLINE_S, PlannerOptions};
use slipnav::system::producer::RevealRule;
use slipnav::system::recording::RecordOptions;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Where a role's services live, how long it runs, what it records.
#[derive(Debug, Clone, Args)]
pub struct IpcArgs {
    #[command(flatten)]
    pub target: EndpointArgs,
    #[command(flatten)]
    pub record: RecordArgs,
    /// Stop after this many seconds of wall time.
    #[arg(long, value_name = "S")]
    pub max_runtime_s: Option<f64>,
    /// Stop when the parent process exits (the launcher passes this).
    #[arg(long, hide = true)]
    pub exit_with_parent: bool,
}

impl IpcArgs {
    pub fn endpoint(&self) -> Endpoint {
        self.target.endpoint()
    }

    /// The role's limits and recorder, with the profile it records.
    pub fn role_run<'a>(
        &self,
        record: &'a Option<RecordOptions>,
        profile_toml: &'a str,
    ) -> Result<RoleRun<'a>, String> {
        Ok(RoleRun {
            until: self.until()?,
            record: record.as_ref(),
            profile_toml,
        })
    }

    pub fn until(&self) -> Result<RunUntil, String> {
        let max_runtime = match self.max_runtime_s {
            Some(s) if s.is_finite() && s > 0.0 && s < 1e9 => Some(Duration::from_secs_f64(s)),
            Some(s) => {
                return Err(format!(
                    "--max-runtime-s must be a positive number of seconds, got {s}"
                ));
            }
            None => None,
        };
        Ok(RunUntil {
            max_runtime,
            exit_with_parent: self.exit_with_parent,
        })
    }
}

/// The flight recorder of a role.
#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    /// Record every input and output message into a ring of files in DIR.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Most the ring may hold on disk, MiB.
    #[arg(long, value_name = "MIB", default_value_t = 256)]
    pub record_max_mib: u64,
    /// Files in the ring.
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub record_files: usize,
}

impl RecordArgs {
    pub fn options(&self) -> Result<Option<RecordOptions>, String> {
        let Some(dir) = &self.record else { return Ok(None) };
        if !(1..=1_048_576).contains(&self.record_max_mib) || !(2..=10_000).contains(&self.record_files) {
            return Err(format!(
                "--record-max-mib must be 1..=1048576 and --record-files 2..=10000, got {} and {}",
                self.record_max_mib, self.record_files
            ));
        }
        Ok(Some(RecordOptions {
            dir: dir.clone(),
            max_bytes: self.record_max_mib * 1024 * 1024,
            files: self.record_files,
        }))
    }
}

/// The degraded-mode rules of the planner (seconds on the monotonic clock
/// unless said otherwise).
#[derive(Debug, Clone, Args)]
pub struct RuleArgs {
    /// No map message or producer heartbeat for this long: the map is stale.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub map_deadline_s: f64,
    /// No estimate or estimator heartbeat for this long: the estimator is silent.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub estimate_deadline_s: f64,
    /// Model mismatch: |residual| above this ...
    #[arg(long, value_name = "R", default_value_t = 0.25)]
    pub mismatch_residual: f64,
    /// ... for this many seconds of sim time.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub mismatch_duration_s: f64,
    /// The risk-averse slip term under mismatch (kappa of cost.risk-std).
    #[arg(long, value_name = "K", default_value_t = 1.0)]
    pub mismatch_risk_std: f64,
}

impl RuleArgs {
    pub fn rules(&self) -> Result<FaultRules, String> {
        let seconds = |name: &str, s: f64| {
            if s.is_finite() && s > 0.0 && s <= MAX_DEADLINE_S {
                Ok((s * 1e9) as u64)
            } else {
                Err(format!(
                    "--{name} must be a positive number of seconds up to {MAX_DEADLINE_S}, got {s}"
                ))
            }
        };
        let map_deadline_ns = seconds("map-deadline-s", self.map_deadline_s)?;
        let estimate_deadline_ns = seconds("estimate-deadline-s", self.estimate_deadline_s)?;
        FaultRules {
            map_deadline_ns,
            estimate_deadline_ns,
            republish_ns: (map_deadline_ns / 4).max(10_000_000),
            mismatch_residual: self.mismatch_residual,
            mismatch_duration_s: self.mismatch_duration_s,
            mismatch_risk_std: self.mismatch_risk_std,
            ..FaultRules::DEFAULT
        }
        .checked()
        .map_err(|e| match e.field {
            "mismatch_duration_s" => format!(
                "--mismatch-duration-s must be a positive number of seconds up to {MAX_DEADLINE_S}, got {}",
                self.mismatch_duration_s
            ),
            "mismatch_residual" => format!(
                "--mismatch-residual must be in {}, got {}",
                e.bound, self.mismatch_residual
            ),
            "mismatch_risk_std" => format!(
                "--mismatch-risk-std must be in {}, got {}",
                e.bound, self.mismatch_risk_std
            ),
            _ => e.to_string(),
        })
    }
}

#[derive(Debug, Args)]
pub struct MapProducerArgs {
    #[command(flatten)]
    pub ipc: IpcArgs,
    #[command(flatten)]
    pub map: MapArgs,
    /// Side of the square patch seen ahead of the rover, metres.
    #[arg(long, value_name = "M", default_value_t = 3.2)]
    pub patch_size_m: f64,
    /// Distance of the patch centre ahead of the rover, metres.
    #[arg(long, value_name = "M", default_value_t = 2.0)]
    pub lookahead_m: f64,
    /// Rover travel between patches, metres.
    #[arg(long, value_name = "M", default_value_t = 0.5)]
    pub patch_step_m: f64,
    /// Journal of the revealed terrain: a restarted producer replays it and
    /// loses nothing it had revealed (slipnav run gives each run one).
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PlannerArgs {
    #[command(flatten)]
    pub ipc: IpcArgs,
    #[command(flatten)]
    pub rules: RuleArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Cost model: proposed (slip, the paper's) or classical (roll and pitch).
    #[arg(long, value_name = "M", default_value = "proposed", value_parser = parse_cost_model)]
    pub cost: CostModel,
    /// The goal in force: a restarted planner resumes a peer's accepted
    /// goal, not --goal (slipnav run gives each run one).
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct EstimatorArgs {
    #[command(flatten)]
    pub ipc: IpcArgs,
}

#[derive(Debug, Args)]
pub struct SimRoverArgs {
    #[command(flatten)]
    pub ipc: IpcArgs,
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    #[command(flatten)]
    pub sim: SimArgs,
    /// The rover's state after every step: a restarted sim-rover resumes
    /// where the rover stood (slipnav run gives each run one).
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
}

/// The simulated rover's own options, shared by `sim-rover` and `run`.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// Profile whose curves are the true sand for the simulated rover
    /// (default: the planner's profile).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Sim seconds per wall second.
    #[arg(long, value_name = "X", default_value_t = DEFAULT_SPEED_UP)]
    pub speed_up: f64,
    /// Seed of the telemetry noise.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub noise_seed: u64,
}

impl SimArgs {
    /// Refuses a speed-up that is not a positive number below 1e6.
    pub fn check(&self) -> Result<(), String> {
        check_positive("speed-up", self.speed_up)
    }

    /// The options as arguments again (for the launcher's sim-rover).
    pub fn to_cli(&self) -> Vec<String> {
        let mut out = vec![
            "--speed-up".to_string(),
            self.speed_up.to_string(),
            "--noise-seed".to_string(),
            self.noise_seed.to_string(),
        ];
        if let Some(truth) = &self.truth {
            out.extend(["--truth".to_string(), truth.display().to_string()]);
        }
        out
    }
}

/// Sim seconds per wall second by default: the 20 m demo mission (about
/// 2,400 s of driving at 10 deg/s) in about 25 s.
pub const DEFAULT_SPEED_UP: f64 = 100.0;

fn check_positive(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 && value < 1e6 {
        Ok(())
    } else {
        Err(format!(
            "--{name} must be a positive number below 1e6, got {value}"
        ))
    }
}

/// A role's run: a refused configuration (its options, the map, a service
/// another peer made with other settings) exits with
/// `nodes::EXIT_CONFIGURATION`, so the launcher does not start it again;
/// any other failure exits 1.
fn role_outcome(ran: Result<(), RoleError>) -> CliResult {
    match ran {
        Ok(()) => Ok(()),
        Err(e @ RoleError::Setup(_)) => Err(Exit::configuration(e)),
        Err(RoleError::Ipc(e)) if e.incompatible => Err(Exit::configuration(e)),
        Err(e) => Err(e.into()),
    }
}

/// The set-up of a role: every error in it is a refused configuration.
fn setup<T>(made: Result<T, Box<dyn std::error::Error>>) -> Result<T, Box<dyn std::error::Error>> {
    made.map_err(Exit::configuration)
}

pub fn run_map_producer(args: &MapProducerArgs, profile_path: Option<&Path>) -> CliResult {
    let (options, truth, record, toml) = setup(map_producer_setup(args, profile_path))?;
    let run = setup(args.ipc.role_run(&record, &toml).map_err(Into::into))?;
    role_outcome(map_producer::run(&options, truth, &run))
}

type MapProducerSetup = (
    map_producer::MapProducerOptions,
    slipnav::terrain::Dem,
    Option<RecordOptions>,
    String,
);

fn map_producer_setup(
    args: &MapProducerArgs,
    profile_path: Option<&Path>,
) -> Result<MapProducerSetup, Box<dyn std::error::Error>> {
    let profile = load_profile(profile_path)?;
    check_positive("patch-size-m", args.patch_size_m)?;
    check_positive("patch-step-m", args.patch_step_m)?;
    if !(args.lookahead_m.is_finite() && args.lookahead_m.abs() < 1e6) {
        return Err(format!(
            "--lookahead-m must be a finite distance, got {}",
            args.lookahead_m
        )
        .into());
    }
    let truth = load_map(&args.map, &profile)?;
    let options = map_producer::MapProducerOptions {
        reveal: RevealRule {
            patch_size_m: args.patch_size_m,
            lookahead_m: args.lookahead_m,
            patch_step_m: args.patch_step_m,
            ..RevealRule::DEFAULT
        },
        checkpoint: args.checkpoint.clone(),
        ..map_producer::MapProducerOptions::new(args.ipc.endpoint())
    };
    let (record, toml) = (args.ipc.record.options()?, profile.to_toml()?);
    Ok((options, truth, record, toml))
}

pub fn run_planner(args: &PlannerArgs, profile_path: Option<&Path>) -> CliResult {
    let (options, record, toml) = setup(planner_setup(args, profile_path))?;
    let run = setup(args.ipc.role_run(&record, &toml).map_err(Into::into))?;
    role_outcome(planner::run(
        &options,
        args.checkpoint.as_deref(),
        &args.ipc.endpoint(),
        &run,
    ))
}

fn planner_setup(
    args: &PlannerArgs,
    profile_path: Option<&Path>,
) -> Result<(PlannerOptions, Option<RecordOptions>, String), Box<dyn std::error::Error>> {
    let profile = load_profile(profile_path)?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let options = PlannerOptions {
        traversability: profile.traversability.clone(),
        cost_model: args.cost,
        config: profile.planner,
        goal_m,
        start_m,
        rules: args.rules.rules()?,
    };
    let (record, toml) = (args.ipc.record.options()?, profile.to_toml()?);
    Ok((options, record, toml))
}

pub fn run_estimator(args: &EstimatorArgs, profile_path: Option<&Path>) -> CliResult {
    let (options, record, toml) = setup(estimator_setup(args, profile_path))?;
    let run = setup(args.ipc.role_run(&record, &toml).map_err(Into::into))?;
    role_outcome(estimator::run(&options, &run))
}

fn estimator_setup(
    args: &EstimatorArgs,
    profile_path: Option<&Path>,
) -> Result<(estimator::EstimatorOptions, Option<RecordOptions>, String), Box<dyn std::error::Error>> {
    let profile = load_profile(profile_path)?;
    let options = estimator::EstimatorOptions {
        endpoint: args.ipc.endpoint(),
        rover: *profile.traversability.rover(),
        curves: profile.traversability.curves().clone(),
        config: EstimatorConfig::DEFAULT,
    };
    let (record, toml) = (args.ipc.record.options()?, profile.to_toml()?);
    Ok((options, record, toml))
}

pub fn run_sim_rover(args: &SimRoverArgs, profile_path: Option<&Path>) -> CliResult {
    let (options, terrain, record, toml) = setup(sim_rover_setup(args, profile_path))?;
    let run = setup(args.ipc.role_run(&record, &toml).map_err(Into::into))?;
    role_outcome(sim_rover::run(&options, terrain, &run))
}

type SimRoverSetup = (
    sim_rover::SimRoverOptions,
    slipnav::terrain::Dem,
    Option<RecordOptions>,
    String,
);

fn sim_rover_setup(
    args: &SimRoverArgs,
    profile_path: Option<&Path>,
) -> Result<SimRoverSetup, Box<dyn std::error::Error>> {
    let profile = load_profile(profile_path)?;
    args.sim.check()?;
    let truth = match &args.sim.truth {
        Some(path) => Profile::load(path)?,
        None => profile.clone(),
    };
    let terrain = load_map(&args.map, &profile)?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let options = sim_rover::SimRoverOptions {
        endpoint: args.ipc.endpoint(),
        rover: *truth.traversability.rover(),
        true_curves: truth.traversability.curves().clone(),
        config: SimConfig {
            seed: args.sim.noise_seed,
            ..SimConfig::DEFAULT
        },
        start_m,
        heading_rad: (goal_m[1] - start_m[1]).atan2(goal_m[0] - start_m[0]),
        speed_up: args.sim.speed_up,
        checkpoint: args.checkpoint.clone(),
    };
    let (record, toml) = (args.ipc.record.options()?, truth.to_toml()?);
    Ok((options, terrain, record, toml))
}

/// The map options as arguments again (for the launcher's children).
pub fn map_args_to_cli(map: &MapArgs) -> Vec<String> {
    let mut out = Vec::new();
    match &map.dem {
        Some(path) => {
            out.push("--dem".to_string());
            out.push(path.display().to_string());
            if let Some(band) = map.band {
                out.extend(["--band".to_string(), band.to_string()]);
            }
        }
        None => {
            out.extend(["--kind".to_string(), map.generated.kind.name().to_string()]);
            out.extend(["--seed".to_string(), map.generated.seed.to_string()]);
            if let Some(size) = map.generated.size_m {
                out.extend(["--size-m".to_string(), size.to_string()]);
            }
        }
    }
    if let Some(res) = map.generated.resolution_m {
        out.extend(["--resolution-m".to_string(), res.to_string()]);
    }
    out
}

/// The mission as arguments again.
pub fn mission_to_cli(start_m: [f64; 2], goal_m: [f64; 2]) -> Vec<String> {
    vec![
        "--start".to_string(),
        format!("{},{}", start_m[0], start_m[1]),
        "--goal".to_string(),
        format!("{},{}", goal_m[0], goal_m[1]),
    ]
}
