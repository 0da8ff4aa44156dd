//! `slipnav run`: the whole system on built-in defaults (ARCHITECTURE.md,
//! "Roles"): the four roles as child processes over iceoryx2, a mission on
//! the default crater, a summary, a picture and, for scripts, a JSON record.

use super::common::{map_label, outln};
use super::roles::{map_args_to_cli, mission_to_cli};
use super::run_args::{RunArgs, check_run};
use super::run_report::{
    curve_changes_line, draw_picture, failure, goal_text, knowledge_json, latency_ms, no_path_text,
    true_slip_line, turns_line, write_record,
};
use super::{CliResult, Exit};
use indicatif::{ProgressBar, ProgressStyle};
use slipnav::model::CostModel;
use slipnav::nodes::launcher::{LaunchOptions, launch};
use slipnav::system::run_record::RunRecord;
use std::path::Path;
use std::time::Duration;

fn print_summary(
    record: &RunRecord,
    label: &str,
    cost: CostModel,
    speed_up: f64,
    goal_m: [f64; 2],
) -> CliResult {
    let outcome = if record.reached_goal {
        "reached the goal".to_string()
    } else if let Some((role, _)) = &record.config_failure {
        format!("did not drive: {role} refused its configuration")
    } else if record.goal_refused.is_some() {
        "did not drive: the planner refused the goal".to_string()
    } else if let Some(reason) = record.no_path {
        format!("holds: no path to the goal ({})", no_path_text(reason))
    } else if record.stuck {
        "stuck (its pose on the true terrain became invalid)".to_string()
    } else if let Some(miss) = record.other_goal_m {
        format!(
            "arrived {miss:.2} m from the goal in force {}",
            goal_text(record, goal_m)
        )
    } else if record.timed_out {
        "timed out before the goal".to_string()
    } else if record.interrupted {
        "interrupted".to_string()
    } else {
        "stopped before the goal".to_string()
    };
    outln!(
        "slipnav run: {label}, {} cost, 4 roles over iceoryx2",
        cost.name()
    );
    outln!("rover {outcome}");
    outln!(
        "distance {:.2} m in {:.1} s sim time ({:.1} s wall, speed-up {speed_up})",
        record.distance_m,
        record.duration_s,
        record.wall_s
    );
    outln!("{}", true_slip_line(record));
    outln!("{}", turns_line(record));
    outln!("{}", curve_changes_line(record));
    let [p50, p99, max] = latency_ms(record.latency.iter().map(|l| l.total_ns));
    let [ipc50, ipc99, ipc_max] = latency_ms(record.latency.iter().map(|l| l.ipc_ns));
    outln!(
        "patch -> plan latency over {} patches: p50 {p50:.3} ms, p99 {p99:.3} ms, max {max:.3} ms",
        record.latency.len()
    );
    outln!("  of which IPC and wake-up: p50 {ipc50:.3} ms, p99 {ipc99:.3} ms, max {ipc_max:.3} ms");
    outln!(
        "faults: {} role restarts, {} stale plans, {} degraded plans, {} rejected inputs",
        record.role_restarts,
        record.stale_plans,
        record.degraded_plans,
        record.rejected_inputs
    );
    for (role, status) in &record.role_exits {
        outln!("  role {role} exited: {status}");
    }
    for (role, status) in &record.role_failures {
        outln!("role {role} given up after too many restarts: {status}");
    }
    Ok(())
}

pub fn run(args: &RunArgs, profile_path: Option<&Path>) -> CliResult {
    if args.lockstep {
        return super::lockstep::run(args, profile_path);
    }
    let (profile, dem, start_m, goal_m) = check_run(args, profile_path).map_err(Exit::configuration)?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find the slipnav executable: {e}"))?;
    let mut common_args = Vec::new();
    if let Some(path) = profile_path {
        common_args.extend(["--profile".to_string(), path.display().to_string()]);
    }
    if let Some(dir) = &args.record {
        common_args.extend(["--record".to_string(), dir.display().to_string()]);
    }
    let mission_args = mission_to_cli(start_m, goal_m);
    let map_args = map_args_to_cli(&args.map);
    let mut planner_args = mission_args.clone();
    planner_args.extend(["--cost".to_string(), args.cost.name().to_string()]);
    let mut sim_args = map_args.clone();
    sim_args.extend(mission_args);
    sim_args.extend(args.sim.to_cli());
    let options = LaunchOptions {
        exe,
        endpoint: args.target.endpoint(),
        common_args,
        role_args: [planner_args, Vec::new(), map_args, sim_args],
        goal_m,
        timeout: Duration::from_secs_f64(args.timeout_s),
        stop_grace: Duration::from_secs(5),
        no_path_timeout: Duration::from_secs_f64(args.no_path_timeout_s),
    };
    let bar = (!args.headless).then(|| {
        let bar = ProgressBar::new_spinner();
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message("starting the roles");
        bar
    });
    let mut progress = |record: &RunRecord| {
        if let Some(bar) = &bar {
            bar.set_message(format!(
                "driving: {:.1} m, sim time {:.0} s, {} replans",
                record.distance_m, record.duration_s, record.replans
            ));
            bar.tick();
        }
    };
    // A service a peer created with settings slipnav cannot use is a
    // refused configuration, as it is for a role (exit 3).
    let record = launch(&options, &mut progress).map_err(|e| match e {
        slipnav::nodes::RoleError::Ipc(e) if e.incompatible => Exit::configuration(e),
        e => e.into(),
    })?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    // The files first: a script's record is written even when its reader
    // has closed stdout.
    write_record(args, &record, |value| {
        value["knowledge"] = knowledge_json(&record, &dem)
    })?;
    let drawn = draw_picture(args, &dem, &record, &profile);
    print_summary(
        &record,
        &map_label(&args.map),
        args.cost,
        args.sim.speed_up,
        goal_m,
    )?;
    drawn?;
    outln!("picture: {}", args.svg.display());
    failure(&record, args, goal_m).map_or(Ok(()), Err)
}
