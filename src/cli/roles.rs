//! The role subcommands (`map-producer`, `planner`, `estimator`,
//! `sim-rover`): each runs one process of the system on its own, so that an
//! integrator can run it next to their own processes (ARCHITECTURE.md,
//! "Command line").

use super::CliResult;
use super::common::{MapArgs, MissionArgs, load_map, load_profile, mission, parse_cost_model};
use clap::Args;
use slipnav::config::Profile;
use slipnav::estimate::EstimatorConfig;
use slipnav::model::CostModel;
use slipnav::nodes::ipc::Endpoint;
use slipnav::nodes::{RunUntil, estimator, map_producer, planner, sim_rover};
use slipnav::sim::SimConfig;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Where a role's services live and how long it runs.
#[derive(Debug, Clone, Args)]
pub struct IpcArgs {
    /// Prefix of every service name (two systems with different prefixes never meet).
    #[arg(long, value_name = "P", default_value = slipnav_interfaces::service::DEFAULT_PREFIX)]
    pub service_prefix: String,
    /// iceoryx2 domain: the prefix of every iceoryx2 file (default: iceoryx2's own, iox2_).
    #[arg(long, value_name = "NAME")]
    pub domain: Option<String>,
    /// Stop after this many seconds of wall time.
    #[arg(long, value_name = "S")]
    pub max_runtime_s: Option<f64>,
    /// Stop when the parent process exits (the launcher passes this).
    #[arg(long, hide = true)]
    pub exit_with_parent: bool,
}

impl IpcArgs {
    pub fn endpoint(&self) -> Endpoint {
        Endpoint {
            service_prefix: self.service_prefix.clone(),
            domain: self.domain.clone(),
        }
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
}

#[derive(Debug, Args)]
pub struct PlannerArgs {
    #[command(flatten)]
    pub ipc: IpcArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Cost model: proposed (slip, the paper's) or classical (roll and pitch).
    #[arg(long, value_name = "M", default_value = "proposed", value_parser = parse_cost_model)]
    pub cost: CostModel,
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
    /// Profile whose curves are the true sand (default: the planner's profile).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Sim seconds per wall second.
    #[arg(long, value_name = "X", default_value_t = DEFAULT_SPEED_UP)]
    pub speed_up: f64,
    /// Seed of the telemetry noise.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub noise_seed: u64,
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

pub fn run_map_producer(args: &MapProducerArgs, profile_path: Option<&Path>) -> CliResult {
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
        patch_size_m: args.patch_size_m,
        lookahead_m: args.lookahead_m,
        patch_step_m: args.patch_step_m,
        ..map_producer::MapProducerOptions::new(args.ipc.endpoint())
    };
    map_producer::run(&options, truth, &args.ipc.until()?)?;
    Ok(())
}

pub fn planner_options(
    profile: &Profile,
    endpoint: Endpoint,
    mission_args: &MissionArgs,
    cost: CostModel,
) -> planner::PlannerOptions {
    let (start_m, goal_m) = mission(mission_args, profile);
    planner::PlannerOptions {
        endpoint,
        traversability: profile.traversability.clone(),
        cost_model: cost,
        config: profile.planner,
        goal_m,
        start_m,
    }
}

pub fn run_planner(args: &PlannerArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let options = planner_options(&profile, args.ipc.endpoint(), &args.mission, args.cost);
    planner::run(&options, &args.ipc.until()?)?;
    Ok(())
}

pub fn run_estimator(args: &EstimatorArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let options = estimator::EstimatorOptions {
        endpoint: args.ipc.endpoint(),
        rover: profile.traversability.rover,
        curves: profile.traversability.curves.clone(),
        config: EstimatorConfig::DEFAULT,
    };
    estimator::run(&options, &args.ipc.until()?)?;
    Ok(())
}

pub fn run_sim_rover(args: &SimRoverArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    check_positive("speed-up", args.speed_up)?;
    let truth = match &args.truth {
        Some(path) => Profile::load(path)?,
        None => profile.clone(),
    };
    let terrain = load_map(&args.map, &profile)?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let options = sim_rover::SimRoverOptions {
        endpoint: args.ipc.endpoint(),
        rover: truth.traversability.rover,
        true_curves: truth.traversability.curves.clone(),
        config: SimConfig {
            seed: args.noise_seed,
            ..SimConfig::DEFAULT
        },
        start_m,
        heading_rad: (goal_m[1] - start_m[1]).atan2(goal_m[0] - start_m[0]),
        speed_up: args.speed_up,
    };
    sim_rover::run(&options, terrain, &args.ipc.until()?)?;
    Ok(())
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
