//! `slipnav run --lockstep`: the same mission as `slipnav run`, with the
//! roles' cores stepped in one process on sim time (no IPC, no wall clock,
//! `slipnav::system::lockstep`): a run is a function of its arguments, the
//! same command gives the same output byte for byte, and it runs as fast as
//! the CPU allows.

use super::CliResult;
use super::Exit;
use super::common::{map_label, outln};
use super::run_args::{RunArgs, check_run};
use super::run_report::{
    EXIT_NO_PATH, EXIT_TIMEOUT, curve_changes_line, draw_picture, failure, true_slip_line, turns_line,
    write_record,
};
use slipnav::config::Profile;
use slipnav::study::{MAX_DISTANCE_FACTOR, MAX_SIM_TIME_S, Mission, NO_PATH_LIMIT_S};
use slipnav::system::lockstep::Outcome;
use slipnav::system::producer::RevealRule;
use std::path::Path;

pub fn run(args: &RunArgs, profile_path: Option<&Path>) -> CliResult {
    // The same checks and exit statuses as the four-process run.
    let (profile, dem, start_m, goal_m) = check_run(args, profile_path).map_err(Exit::configuration)?;
    let truth = match &args.sim.truth {
        Some(path) => Profile::load(path)?,
        None => profile.clone(),
    };
    let mission = Mission {
        traversability: profile.traversability.clone(),
        cost_model: args.cost,
        planner_profile: &profile,
        truth: &truth,
        terrain: dem.clone(),
        start_m,
        goal_m,
        noise_seed: args.sim.noise_seed,
        reveal: RevealRule::DEFAULT,
        worker_threads: profile.planner.worker_threads,
        max_sim_time_s: MAX_SIM_TIME_S,
        search: None,
        cut_corners: None,
        heading_horizon_m: None,
    };
    let run = mission.run()?;
    let record = &run.record;
    let stats = &run.stats;
    write_record(args, record, |value| {
        value["lockstep"] = serde_json::json!(true);
        value["wall_s"] = serde_json::json!(null);
        value["true_slip"]["slip_time_s"] = serde_json::json!(stats.slip_time_s());
        value["driving_time_s"] = serde_json::json!(stats.driving_time_s());
    })?;
    let label = map_label(&args.map);
    let drawn = draw_picture(args, &dem, record, &profile);
    let outcome = match run.outcome() {
        Outcome::Reached => "reached the goal",
        Outcome::Stuck => "stuck (its pose on the true terrain became invalid)",
        Outcome::NoPath => "held: no path to the goal",
        Outcome::OtherGoal => "arrived at another goal than the goal in force",
        Outcome::Wandered => "wandered: drove four times the straight distance without reaching the goal",
        Outcome::TimeLimit => "timed out before the goal (sim time limit)",
    };

    outln!(
        "slipnav run --lockstep: {label}, {} cost, the 4 roles' cores in one process on sim time",
        args.cost.name()
    );
    outln!("rover {outcome}");
    outln!(
        "distance {:.2} m in {:.1} s sim time ({} sim steps)",
        record.distance_m,
        record.duration_s,
        run.steps
    );
    outln!("{}", true_slip_line(record));
    outln!("{}", turns_line(record));
    outln!("{}", curve_changes_line(record));
    outln!(
        "rejected inputs {} (lockstep has no process faults and no IPC latency)",
        record.rejected_inputs
    );
    drawn?;
    outln!("picture: {}", args.svg.display());
    if run.wandered {
        return Err(Exit::boxed(
            EXIT_TIMEOUT,
            format!(
                "the rover wandered: {:.2} m driven, {MAX_DISTANCE_FACTOR} times the straight distance, without reaching the goal",
                record.distance_m
            ),
        ));
    }
    if record.timed_out {
        return Err(Exit::boxed(
            EXIT_TIMEOUT,
            format!(
                "timed out after {MAX_SIM_TIME_S} s of sim time before the goal ({:.2} m driven)",
                record.distance_m
            ),
        ));
    }
    if record.no_path.is_some() {
        return Err(Exit::boxed(
            EXIT_NO_PATH,
            format!(
                "no path to the goal ({}, {}) m for {NO_PATH_LIMIT_S} s of sim time",
                goal_m[0], goal_m[1]
            ),
        ));
    }
    match failure(record, args, goal_m) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
