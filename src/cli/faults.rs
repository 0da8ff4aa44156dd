//! The fault-tolerance subcommands: `health` (live heartbeats), `replay`
//! (a recorded planner run through the planner core) and `inject` (a
//! misbehaving peer for harnesses).

use super::CliResult;
use super::common::{EndpointArgs, StdoutClosed, load_profile, outln};
use clap::{Args, Subcommand};
use serde_json::json;
use slipnav::nodes::health::{HealthView, reject_name, watch};
use slipnav::nodes::inject::{
    EstimateCorruption, MapCorruption, TelemetryCorruption, corrupt_estimates, corrupt_maps,
    corrupt_telemetry, flood_maps, signal_role,
};
use slipnav::nodes::ipc::Endpoint;
use slipnav::system::replay::{load, replay};
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(Debug, Args)]
pub struct HealthArgs {
    #[command(flatten)]
    pub target: EndpointArgs,
    /// Seconds between refreshes.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub interval_s: f64,
    /// Refreshes to print, then exit (0 = until Ctrl-C).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub count: u64,
    /// One JSON object per refresh and line, for harnesses.
    #[arg(long)]
    pub json: bool,
}

fn rejected_text(counts: &[u64]) -> String {
    let parts: Vec<String> = counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(i, c)| format!("{}={c}", reject_name(i)))
        .collect();
    if parts.is_empty() {
        "-".to_string()
    } else {
        parts.join(" ")
    }
}

fn print_view(view: &HealthView, now_ns: u64, as_json: bool) -> CliResult {
    if as_json {
        let roles: Vec<_> = view
            .iter()
            .map(|(name, beat)| match beat {
                Some((b, at)) => json!({
                    "role": name, "alive": true, "pid": b.pid, "mode": b.mode,
                    "age_ms": now_ns.saturating_sub(*at) as f64 * 1e-6,
                    "cycle_last_ms": b.cycle_last_ns as f64 * 1e-6, "cycle_max_ms": b.cycle_max_ns as f64 * 1e-6,
                    "deadline_misses": b.deadline_misses, "messages_in": b.messages_in, "messages_out": b.messages_out,
                    "rejected": b.rejected_counts().iter().enumerate().filter(|(_, c)| **c > 0)
                        .map(|(i, c)| (reject_name(i).to_string(), json!(c))).collect::<serde_json::Map<_, _>>(),
                }),
                None => json!({"role": name, "alive": false}),
            })
            .collect();
        outln!("{}", json!({ "roles": roles }));
        return Ok(());
    }
    outln!("role          pid      mode      age ms  cycle last/max ms  misses      in     out  rejected");
    for (name, beat) in view {
        match beat {
            Some((b, at)) => outln!(
                "{name:<12} {:>6}  {:>#8x}  {:>8.0}  {:>8.3}/{:<8.3}  {:>6}  {:>6}  {:>6}  {}",
                b.pid,
                b.mode,
                now_ns.saturating_sub(*at) as f64 * 1e-6,
                b.cycle_last_ns as f64 * 1e-6,
                b.cycle_max_ns as f64 * 1e-6,
                b.deadline_misses,
                b.messages_in,
                b.messages_out,
                rejected_text(b.rejected_counts()),
            ),
            None => outln!("{name:<12}      -  (no heartbeat)"),
        }
    }
    outln!();
    Ok(())
}

pub fn run_health(args: &HealthArgs) -> CliResult {
    if !(args.interval_s.is_finite() && args.interval_s >= 0.05 && args.interval_s <= 3600.0) {
        return Err(format!("--interval-s must be 0.05..=3600, got {}", args.interval_s).into());
    }
    let interval = Duration::from_secs_f64(args.interval_s);
    let endpoint = args.target.endpoint();
    let watched = watch(&endpoint, interval, args.count, &mut |view, now| {
        // The watch loop cannot be stopped from here, so a stdout that can
        // no longer be written ends the process: 0 when its reader closed
        // it (`slipnav health | head -3`), 1 with the reason otherwise.
        if let Err(e) = print_view(view, now, args.json) {
            if e.downcast_ref::<StdoutClosed>().is_some() {
                std::process::exit(0);
            }
            super::report_error(&*e);
            std::process::exit(1);
        }
    });
    watched?;
    Ok(())
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A planner recording: a directory with planner-*.rec files, or one file.
    #[arg(value_name = "FILE")]
    pub path: PathBuf,
}

pub fn run_replay(args: &ReplayArgs) -> CliResult {
    let files = load(&args.path)?;
    let report = replay(&files)?;
    outln!(
        "replayed {} inputs: {} of {} plans identical",
        report.inputs,
        report.identical,
        report.plans
    );
    if let Some((index, what)) = &report.first_difference {
        return Err(format!("plan {index} differs: {what}").into());
    }
    if report.plans == 0 {
        return Err("the recording holds no plan".into());
    }
    Ok(())
}

#[derive(Debug, Args)]
pub struct InjectArgs {
    #[command(flatten)]
    pub target: EndpointArgs,
    #[command(subcommand)]
    pub action: InjectAction,
}

fn parse_named<T: Copy>(table: &[(T, &'static str)], s: &str) -> Result<T, String> {
    table
        .iter()
        .find(|(_, n)| *n == s)
        .map(|(v, _)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(_, n)| *n).collect();
            format!("unknown kind '{s}' (want one of {})", names.join(", "))
        })
}

fn parse_map_corruption(s: &str) -> Result<MapCorruption, String> {
    parse_named(&MapCorruption::ALL, s)
}

fn parse_telemetry_corruption(s: &str) -> Result<TelemetryCorruption, String> {
    parse_named(&TelemetryCorruption::ALL, s)
}

fn parse_estimate_corruption(s: &str) -> Result<EstimateCorruption, String> {
    parse_named(&EstimateCorruption::ALL, s)
}

const ROLE_NAMES: [&str; 4] = ["map-producer", "planner", "estimator", "sim-rover"];

fn parse_role(s: &str) -> Result<String, String> {
    if ROLE_NAMES.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "unknown role '{s}' (want one of {})",
            ROLE_NAMES.join(", ")
        ))
    }
}

#[derive(Debug, Subcommand)]
pub enum InjectAction {
    /// Publish corrupt map messages of one kind.
    Map {
        /// slice-mismatch, outside, dimensions, resolution, non-finite, checksum,
        /// seq-regression, seq-gap, stale, future or version.
        #[arg(long, value_name = "KIND", value_parser = parse_map_corruption)]
        corrupt: MapCorruption,
        #[arg(long, value_name = "N", default_value_t = 1)]
        count: u32,
        #[arg(long, value_name = "S", default_value_t = 0.1)]
        interval_s: f64,
    },
    /// Publish valid patches (nudged by up to 1 mm) at a flood rate.
    Flood {
        /// Patches per second.
        #[arg(long, value_name = "HZ", default_value_t = 30.0)]
        rate_hz: f64,
        #[arg(long, value_name = "S", default_value_t = 5.0)]
        seconds: f64,
        /// Side of each patch, cells.
        #[arg(long, value_name = "N", default_value_t = 32)]
        side: u32,
    },
    /// Publish bad wheel telemetry of one kind.
    Telemetry {
        /// nan, zero-wheels, negative-wheels, out-of-range, backwards or frozen.
        #[arg(long, value_name = "KIND", value_parser = parse_telemetry_corruption)]
        corrupt: TelemetryCorruption,
        #[arg(long, value_name = "N", default_value_t = 10)]
        count: u32,
        #[arg(long, value_name = "S", default_value_t = 0.01)]
        interval_s: f64,
    },
    /// Publish bad slip estimates of one kind.
    Estimate {
        /// nan, bad-curve or bad-status.
        #[arg(long, value_name = "KIND", value_parser = parse_estimate_corruption)]
        corrupt: EstimateCorruption,
        #[arg(long, value_name = "N", default_value_t = 5)]
        count: u32,
        #[arg(long, value_name = "S", default_value_t = 0.01)]
        interval_s: f64,
    },
    /// Make a role go silent (SIGSTOP) for a while, then resume it (SIGCONT).
    Silence {
        #[arg(long, value_name = "ROLE", value_parser = parse_role)]
        role: String,
        #[arg(long, value_name = "S", default_value_t = 3.0)]
        seconds: f64,
    },
    /// Kill a role (the launcher of `slipnav run` restarts it).
    Kill {
        #[arg(long, value_name = "ROLE", value_parser = parse_role)]
        role: String,
        /// SIGKILL instead of SIGTERM.
        #[arg(long)]
        hard: bool,
    },
}

fn seconds(name: &str, s: f64) -> Result<Duration, String> {
    if s.is_finite() && (0.0..=86_400.0).contains(&s) {
        Ok(Duration::from_secs_f64(s))
    } else {
        Err(format!("--{name} must be 0..=86400 seconds, got {s}"))
    }
}

pub fn run_inject(args: &InjectArgs, profile_path: Option<&Path>) -> CliResult {
    let endpoint = args.target.endpoint();
    inject(args, profile_path, &endpoint)
}

fn inject(args: &InjectArgs, profile_path: Option<&Path>, endpoint: &Endpoint) -> CliResult {
    match &args.action {
        InjectAction::Map {
            corrupt,
            count,
            interval_s,
        } => {
            let n = corrupt_maps(endpoint, *corrupt, *count, seconds("interval-s", *interval_s)?)?;
            outln!("sent {n} corrupt map messages ({corrupt:?})");
        }
        InjectAction::Flood {
            rate_hz,
            seconds: s,
            side,
        } => {
            if !(rate_hz.is_finite() && *rate_hz > 0.0 && *rate_hz <= 100_000.0 && (1..=4096).contains(side))
            {
                return Err("--rate-hz must be in (0, 100000] and --side in 1..=4096".into());
            }
            let n = flood_maps(endpoint, *rate_hz, seconds("seconds", *s)?, *side)?;
            outln!("sent {n} patches of {side} x {side} cells at {rate_hz} Hz");
        }
        InjectAction::Telemetry {
            corrupt,
            count,
            interval_s,
        } => {
            let rover = *load_profile(profile_path)?.traversability.rover();
            let interval = seconds("interval-s", *interval_s)?;
            let w = rover.wheel_angular_velocity_rad_s;
            let n = corrupt_telemetry(endpoint, *corrupt, *count, interval, w, rover.rim_speed_m_s())?;
            outln!("sent {n} bad telemetry samples ({corrupt:?})");
        }
        InjectAction::Estimate {
            corrupt,
            count,
            interval_s,
        } => {
            let n = corrupt_estimates(endpoint, *corrupt, *count, seconds("interval-s", *interval_s)?)?;
            outln!("sent {n} bad estimates ({corrupt:?})");
        }
        InjectAction::Silence { role, seconds: s } => {
            let pause = seconds("seconds", *s)?;
            let pid = signal_role(endpoint, role, rustix::process::Signal::STOP)?;
            outln!("{role} (pid {pid}) stopped for {s} s");
            std::thread::sleep(pause);
            // A stopped role sends no heartbeat: resume it by the pid found.
            let target = i32::try_from(pid)
                .ok()
                .and_then(rustix::process::Pid::from_raw)
                .ok_or_else(|| format!("role {role} reported pid {pid}"))?;
            rustix::process::kill_process(target, rustix::process::Signal::CONT)
                .map_err(|e| format!("cannot resume {role} (pid {pid}): {e}"))?;
            outln!("{role} (pid {pid}) resumed");
        }
        InjectAction::Kill { role, hard } => {
            let signal = if *hard {
                rustix::process::Signal::KILL
            } else {
                rustix::process::Signal::TERM
            };
            let pid = signal_role(endpoint, role, signal)?;
            outln!(
                "sent {} to {role} (pid {pid})",
                if *hard { "SIGKILL" } else { "SIGTERM" }
            );
        }
    }
    Ok(())
}
