//! The options of `slipnav run` and the checks made before any role
//! starts; `run --lockstep` takes the same options and checks.

use super::common::{
    EndpointArgs, MapArgs, MissionArgs, load_map, load_profile, mission, parse_cost_model, plan_mission,
};
use super::roles::SimArgs;
use clap::Args;
use slipnav::model::CostModel;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct RunArgs {
    /// No progress display (for scripts).
    #[arg(long)]
    pub headless: bool,
    /// Write the run record as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Where to draw the picture (.svg or .png).
    #[arg(long, value_name = "FILE", default_value = "slipnav-run.svg")]
    pub svg: PathBuf,
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Cost model of the planner: proposed or classical.
    #[arg(long, value_name = "M", default_value = "proposed", value_parser = parse_cost_model)]
    pub cost: CostModel,
    #[command(flatten)]
    pub sim: SimArgs,
    /// Give up after this many seconds of wall time.
    #[arg(long, value_name = "S", default_value_t = 300.0)]
    pub timeout_s: f64,
    /// End the run when every plan for this many seconds says there is no path.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub no_path_timeout_s: f64,
    #[command(flatten)]
    pub target: EndpointArgs,
    /// Every role records its messages into DIR (a bounded ring per role).
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// The roles' cores in one process, in lockstep on sim time (no IPC, no
    /// wall clock): deterministic, and as fast as the CPU allows.
    #[arg(long, conflicts_with_all = ["record", "timeout_s", "speed_up", "no_path_timeout_s"])]
    pub lockstep: bool,
}

/// The profile, the true map, the start and the goal of a checked run.
type CheckedRun = (
    slipnav::config::Profile,
    slipnav::terrain::Dem,
    [f64; 2],
    [f64; 2],
);

/// Checks everything the roles would refuse, before any starts: the
/// options, the profiles, the map, and the mission with the library's
/// checks (start and goal on the map, on data, usable within the pose
/// limits: `plan::check_on_data`, `plan::check_usable_ends`; the simulated
/// rover's pose at the start on the true terrain).
pub fn check_run(
    args: &RunArgs,
    profile_path: Option<&Path>,
) -> Result<CheckedRun, Box<dyn std::error::Error>> {
    let profile = load_profile(profile_path)?;
    for (name, s) in [
        ("timeout-s", args.timeout_s),
        ("no-path-timeout-s", args.no_path_timeout_s),
    ] {
        if !(s.is_finite() && s > 0.0 && s < 1e7) {
            return Err(format!("--{name} must be a positive number of seconds, got {s}").into());
        }
    }
    args.sim.check()?;
    let dem = load_map(&args.map, &profile)?;
    let truth = match &args.sim.truth {
        Some(path) => slipnav::config::Profile::load(path)?,
        None => profile.clone(),
    };
    let (start_m, goal_m) = mission(&args.mission, &profile);
    // The planner plans on the producer's prior, the rover drives the
    // truth: the ends must be usable on both.
    let prior = slipnav::terrain::box_smoothed(
        &dem,
        slipnav::system::producer::RevealRule::DEFAULT.prior_smoothing_cells,
    )
    .map_err(|e| format!("prior map: {e}"))?;
    for map in [&dem, &prior] {
        plan_mission(map, &profile.traversability, args.cost, start_m, goal_m)?;
    }
    let heading = (goal_m[1] - start_m[1]).atan2(goal_m[0] - start_m[0]);
    if slipnav::model::pose_at_point(&dem, truth.traversability.rover(), start_m, heading.sin_cos()).is_none()
    {
        return Err(format!(
            "start ({}, {}) m: the simulated rover has no valid pose there on the true terrain",
            start_m[0], start_m[1]
        )
        .into());
    }
    Ok((profile, dem, start_m, goal_m))
}
