//! What `slipnav run` and `run --lockstep` report of a run record: the
//! summary lines, the JSON record, the picture, and the exit status with
//! its one line when the rover did not reach the goal.

use super::common::{map_label, write_json};
use super::picture;
use super::run_args::RunArgs;
use super::{CliResult, Exit};
use serde_json::{Value, json};
use slipnav::bench::measure::nearest_rank;
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::system::run_record::RunRecord;
use slipnav::terrain::Dem;

/// Nearest-rank p50, p99 and max of a set of nanosecond samples, in
/// milliseconds (0 without samples).
pub fn latency_ms(samples: impl Iterator<Item = u64>) -> [f64; 3] {
    let mut ms: Vec<f64> = samples.map(|ns| ns as f64 * 1e-6).collect();
    ms.sort_by(f64::total_cmp);
    [0.5, 0.99, 1.0].map(|q| nearest_rank(&ms, q).unwrap_or(0.0))
}

/// Non-zero rejection counters by reason name.
fn rejected_by_reason(record: &RunRecord) -> Value {
    let mut out = serde_json::Map::new();
    for (reason, &count) in record.rejected_by_reason.iter().enumerate() {
        if count > 0 {
            out.insert(
                slipnav::nodes::health::reject_name(reason).to_string(),
                json!(count),
            );
        }
    }
    Value::Object(out)
}

/// The summary's line of the turns in place (MODEL.md section 8).
pub fn turns_line(record: &RunRecord) -> String {
    format!(
        "turned in place: {:.1} rad in {:.1} s of the mission (MODEL.md section 8)",
        record.heading_change_rad, record.turning_s
    )
}

/// The summary's line of true slip (MODEL.md section 8: over driving time).
pub fn true_slip_line(record: &RunRecord) -> String {
    format!(
        "true slip: mean {:.4}, std {:.4}, max {:.4}; |slip rate| mean {:.5} /s, std {:.5} /s",
        record.true_slip_mean,
        record.true_slip_std,
        record.true_slip_max,
        record.true_slip_rate_mean_abs_per_s,
        record.true_slip_rate_std_per_s
    )
}

/// The summary's line of replans and curve changes.
pub fn curve_changes_line(record: &RunRecord) -> String {
    let kinds = record.curve_change_kinds();
    format!(
        "replans {}, curve switches (estimator) {}, curve changes used by the planner {} \
         ({} to the mean and {} back as the estimate lost and regained confidence, {} between curves)",
        record.replans,
        record.curve_switches,
        record.curve_changes.len(),
        kinds.to_mean,
        kinds.from_mean,
        kinds.between_curves
    )
}

/// The `run --json` object (ARCHITECTURE.md keys, then more).
pub fn record_json(record: &RunRecord, cost: CostModel) -> Value {
    let [p50, p99, max] = latency_ms(record.latency.iter().map(|l| l.total_ns));
    let [ipc_p50, ipc_p99, ipc_max] = latency_ms(record.latency.iter().map(|l| l.ipc_ns));
    json!({
        "cost_model": cost.name(),
        "reached_goal": record.reached_goal,
        "distance_m": record.distance_m,
        "duration_s": record.duration_s,
        "wall_s": record.wall_s,
        "true_slip": {
            "mean": record.true_slip_mean,
            "max": record.true_slip_max,
            "std": record.true_slip_std,
            "rate_mean": record.true_slip_rate_mean_abs_per_s,
            "rate_std": record.true_slip_rate_std_per_s,
        },
        "heading_change_rad": record.heading_change_rad,
        "turning_s": record.turning_s,
        "replans": record.replans,
        "curve_switches": record.curve_switches,
        "latency_ms": {
            "p50": p50, "p99": p99, "max": max,
            "ipc_p50": ipc_p50, "ipc_p99": ipc_p99, "ipc_max": ipc_max,
            "samples": record.latency.len(),
            "each": record.latency.iter().map(|l| [l.total_ns as f64 * 1e-6, l.ipc_ns as f64 * 1e-6]).collect::<Vec<_>>(),
        },
        "faults": {
            "role_restarts": record.role_restarts,
            "stale_plans": record.stale_plans,
            "degraded_plans": record.degraded_plans,
            "rejected_inputs": record.rejected_inputs,
            "rejected_by_reason": rejected_by_reason(record),
            "role_exits": record.role_exits.iter().map(|(r, s)| json!({"role": r, "status": s})).collect::<Vec<_>>(),
            "silence_max_s": slipnav::nodes::launcher::ROLES.iter().zip(record.silence_max_s).map(|(r, s)| (r.to_string(), json!(s))).collect::<serde_json::Map<_, _>>(),
            "map_rebuilds_max": record.map_rebuilds_max,
            "observed_drops": record.observed_drops,
        },
        "plans_seen": record.plans_seen,
        "track": record.track.iter().map(|p| json!({
            "x_m": p.position_m[0], "y_m": p.position_m[1], "odometer_m": p.odometer_m,
            "true_slip": p.true_slip, "curve": p.curve,
        })).collect::<Vec<_>>(),
        "planner_curve_changes": record.curve_changes.len(),
        "planner_curve_changes_to_mean": record.curve_change_kinds().to_mean,
        "stuck": record.stuck,
        "timed_out": record.timed_out,
        "outcome": outcome(record).0,
        "exit_code": outcome(record).1,
        "no_path_reason": record.no_path.map(no_path_text),
        "config_failure": record.config_failure.as_ref().map(|(r, l)| json!({"role": r, "error": l})),
        "hold_plans": record.hold_plans,
        "truncated_plans": record.truncated_plans,
        "holding_states": record.holding_states,
        "role_failures": record.role_failures.iter().map(|(r, s)| json!({"role": r, "status": s})).collect::<Vec<_>>(),
        "goal_in_force": record.goal_in_force.map(|g| json!({
            "x_m": g.goal_m[0], "y_m": g.goal_m[1],
            "publisher": format!("{:032x}", g.publisher), "seq": g.seq,
        })),
        "arrived_at": record.arrived_at.map(|[x, y]| json!({"x_m": x, "y_m": y})),
        "goal_miss_m": record.goal_miss_m(),
        "goal_regressions": record.goal_regressions,
    })
}

/// How much of the revealed terrain the planner's map held at the end of a
/// run. The producer's knowledge is the prior with the truth of every
/// rectangle it revealed (its journal, in order); the planner's map should
/// be that knowledge, or a prefix of it when the last patches were still
/// on their way. `held` is the largest `j` such that the last plan's map
/// digest equals the prior with the first `j` rectangles; `None` means no
/// prefix matches: terrain was lost (or the map is another).
pub fn knowledge_json(record: &RunRecord, truth: &slipnav::terrain::Dem) -> Value {
    use slipnav_interfaces::{cell_digest, map_digest};
    let Some(digest) = record.map_digest else {
        return json!({"revealed": record.revealed.len(), "held": null, "planner_digest": null});
    };
    let prior = match slipnav::terrain::box_smoothed(
        truth,
        slipnav::system::producer::RevealRule::DEFAULT.prior_smoothing_cells,
    ) {
        Ok(prior) => prior,
        Err(e) => return json!({"revealed": record.revealed.len(), "held": null, "error": e.to_string()}),
    };
    let mut known = prior.elevations_m().to_vec();
    let (rows, cols) = (truth.rows(), truth.cols());
    let mut sum = map_digest(known.iter().copied());
    let mut held = (sum == digest).then_some(0usize);
    for (j, &(row0, col0, h, w)) in record.revealed.iter().enumerate() {
        if row0.checked_add(h).is_none_or(|e| e > rows) || col0.checked_add(w).is_none_or(|e| e > cols) {
            continue;
        }
        for r in row0..row0 + h {
            for c in col0..col0 + w {
                let i = r * cols + c;
                let z = truth.elevations_m()[i];
                sum = sum
                    .wrapping_sub(cell_digest(i as u64, known[i]))
                    .wrapping_add(cell_digest(i as u64, z));
                known[i] = z;
            }
        }
        if sum == digest {
            held = Some(j + 1);
        }
    }
    json!({
        "revealed": record.revealed.len(),
        "held": held,
        "planner_digest": format!("{digest:016x}"),
        "knowledge_digest": format!("{sum:016x}"),
        "observed_cells": record.observed_cells,
    })
}

/// Exit statuses of `slipnav run` (README, "Exit codes").
pub const EXIT_REACHED: u8 = 0;
/// An error of slipnav itself (IPC), or a role that kept dying.
pub const EXIT_ERROR: u8 = 1;
/// No path to the goal (`--no-path-timeout-s` of `NO_PATH`).
pub const EXIT_NO_PATH: u8 = 4;
/// The rover is stuck: its pose on the true terrain became invalid.
pub const EXIT_STUCK: u8 = 5;
/// `--timeout-s` passed before the goal.
pub const EXIT_TIMEOUT: u8 = 6;
/// SIGINT or SIGTERM stopped the run.
pub const EXIT_INTERRUPTED: u8 = 7;
/// The rover arrived, but at another goal than the goal in force (a
/// planner that planned elsewhere), and stood there.
pub const EXIT_OTHER_GOAL: u8 = 8;

/// The outcome's name and exit status.
fn outcome(record: &RunRecord) -> (&'static str, u8) {
    if record.reached_goal {
        ("reached_goal", EXIT_REACHED)
    } else if record.config_failure.is_some() || record.goal_refused.is_some() {
        ("refused_configuration", slipnav::nodes::EXIT_CONFIGURATION)
    } else if record.no_path.is_some() {
        ("no_path", EXIT_NO_PATH)
    } else if record.stuck {
        ("stuck", EXIT_STUCK)
    } else if record.other_goal_m.is_some() {
        ("other_goal", EXIT_OTHER_GOAL)
    } else if record.timed_out {
        ("timed_out", EXIT_TIMEOUT)
    } else if record.interrupted {
        ("interrupted", EXIT_INTERRUPTED)
    } else {
        ("failed", EXIT_ERROR)
    }
}

/// What a `NO_PATH_*` reason means.
pub fn no_path_text(reason: u32) -> &'static str {
    use slipnav_interfaces::*;
    match reason {
        NO_PATH_UNREACHABLE => {
            "no path within the pose limits joins the rover and the goal on the planner's map"
        }
        NO_PATH_START_OFF_MAP => "the rover is off the map",
        NO_PATH_GOAL_OFF_MAP => "the goal is off the map",
        NO_PATH_START_UNTRAVERSABLE => "no move out of the rover's cell is within the pose limits",
        NO_PATH_GOAL_UNTRAVERSABLE => "no move into the goal's cell is within the pose limits",
        _ => "the planner gave no reason",
    }
}

/// The goal in force in words: where, and whose (the planner's own goal
/// when no peer's was accepted).
pub fn goal_text(record: &RunRecord, goal_m: [f64; 2]) -> String {
    match record.goal_in_force {
        Some(g) if g.publisher != 0 => format!(
            "({}, {}) m, goal {} of publisher {:032x}",
            g.goal_m[0], g.goal_m[1], g.seq, g.publisher
        ),
        Some(g) => format!("({}, {}) m", g.goal_m[0], g.goal_m[1]),
        None => format!("({}, {}) m", goal_m[0], goal_m[1]),
    }
}

/// The one line (and exit status) of a run that did not reach the goal.
pub fn failure(record: &RunRecord, args: &RunArgs, goal_m: [f64; 2]) -> Option<Box<dyn std::error::Error>> {
    let (_, code) = outcome(record);
    let [gx, gy] = goal_m;
    let in_force = goal_text(record, goal_m);
    let [x, y] = record.track.last().map_or([f64::NAN; 2], |p| p.position_m);
    let message = if let Some((role, line)) = &record.config_failure {
        format!("{role}: {line}")
    } else if let Some(reason) = record.goal_refused {
        format!(
            "the planner refused the goal ({gx}, {gy}) m: {}",
            slipnav::nodes::health::reject_name(reason as usize)
        )
    } else if let Some(reason) = record.no_path {
        format!(
            "no path to the goal {in_force}: {} (no path for {} s)",
            no_path_text(reason),
            args.no_path_timeout_s
        )
    } else if record.stuck {
        format!("the rover is stuck at ({x:.2}, {y:.2}) m: its pose on the true terrain became invalid")
    } else if let (Some(miss), Some([ax, ay])) = (record.other_goal_m, record.arrived_at) {
        format!(
            "the rover arrived at ({ax:.2}, {ay:.2}) m, {miss:.2} m from the goal in force {in_force}: the planner planned to another goal"
        )
    } else if record.timed_out {
        format!(
            "timed out after {} s before the goal ({:.2} m driven)",
            args.timeout_s, record.distance_m
        )
    } else if record.interrupted {
        "interrupted before the goal".to_string()
    } else if let Some((role, status)) = record.role_failures.first() {
        format!("role {role} kept dying and the launcher gave up on it: {status}")
    } else if record.reached_goal {
        return None;
    } else {
        "the run stopped before the goal".to_string()
    };
    Some(Exit::boxed(code, message))
}

/// Writes the run's JSON record where `--json` asks for it, `extend`
/// adding the keys of the kind of run.
pub fn write_record(args: &RunArgs, record: &RunRecord, extend: impl FnOnce(&mut Value)) -> CliResult {
    if let Some(path) = &args.json {
        let mut value = record_json(record, args.cost);
        extend(&mut value);
        write_json(path, &value)?;
    }
    Ok(())
}

/// Draws the run's picture (`--svg`) with the profile's curve rates.
pub fn draw_picture(args: &RunArgs, dem: &Dem, record: &RunRecord, profile: &Profile) -> Result<(), String> {
    let rates: Vec<f64> = profile
        .traversability
        .curves()
        .curves()
        .iter()
        .map(|c| c.slip_rate_per_s())
        .collect();
    picture::draw_run(&args.svg, dem, record, &map_label(&args.map), &rates)
}
