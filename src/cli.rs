//! Command line (ARCHITECTURE.md, "Command line"): parsing and dispatch.
//! Each subcommand lives in `cli/<name>.rs`. Errors reach the user as one
//! line on stderr and a non-zero exit, never a panic trace.

mod bench;
mod bench_table;
mod common;
mod curves;
mod faults;
mod fit;
mod fit_tables;
mod lockstep;
mod picture;
mod plan;
mod profile;
mod roles;
mod run;
mod run_args;
mod run_report;
mod study;
mod study_picture;
mod sweep;
mod terrain;

use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// The exit status of a usage error, as clap gives its own.
pub const EXIT_USAGE: u8 = 2;

/// Result of a subcommand; any error becomes one line on stderr.
pub type CliResult = Result<(), Box<dyn std::error::Error>>;

/// An error with its own exit status (`slipnav run`'s outcomes, a role's
/// refused configuration); any other error exits 1.
#[derive(Debug)]
pub struct Exit {
    /// The exit status.
    pub code: u8,
    /// The one line for stderr.
    pub message: String,
}

impl Exit {
    /// An error that exits with `code`.
    pub fn boxed(code: u8, message: impl Into<String>) -> Box<dyn std::error::Error> {
        Box::new(Self {
            code,
            message: message.into(),
        })
    }

    /// A refused configuration ([`slipnav::nodes::EXIT_CONFIGURATION`]).
    pub fn configuration(e: impl std::fmt::Display) -> Box<dyn std::error::Error> {
        Self::boxed(slipnav::nodes::EXIT_CONFIGURATION, e.to_string())
    }
}

impl std::fmt::Display for Exit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Exit {}

/// Slip-rate-aware path planning for wheeled rovers on sandy terrain.
#[derive(Debug, Parser)]
#[command(name = "slipnav", version, about)]
pub struct Cli {
    /// Profile TOML laid over the built-in paper-rover defaults.
    #[arg(long, global = true, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the whole system: the four roles over iceoryx2, a mission, a summary and a picture.
    Run(run_args::RunArgs),
    /// Generate a test terrain and write it as an ESRI ASCII grid.
    Terrain(terrain::TerrainArgs),
    /// Plan one path with one cost model.
    Plan(plan::PlanArgs),
    /// Plan with both cost models on one map and compare expected slip.
    Compare(plan::CompareArgs),
    /// Sweep W_s over terrains and seeds (the paper's Table 3).
    Sweep(sweep::SweepArgs),
    /// Closed-loop campaign in lockstep: terrains x seeds x methods x W_s x true sands, paired against classical.
    Study(study::StudyArgs),
    /// Evaluate the curve set on a force grid.
    Curves(curves::CurvesArgs),
    /// Benchmarks (`bench replan`).
    Bench(bench::BenchArgs),
    /// Fit slip curves to single-wheel test-bed logs.
    Fit(fit::FitArgs),
    /// Print the resolved profile with every default filled in.
    Profile(profile::ProfileArgs),
    /// Role: publish the prior map, then patches of true terrain ahead of the rover.
    MapProducer(roles::MapProducerArgs),
    /// Role: replan incrementally with the slip-rate cost and publish the plan.
    Planner(roles::PlannerArgs),
    /// Role: estimate slip and slip rate from wheel telemetry, select the curve.
    Estimator(roles::EstimatorArgs),
    /// Role: the simulated rover that follows the plan over the true terrain.
    SimRover(roles::SimRoverArgs),
    /// Print the roles' heartbeats live.
    Health(faults::HealthArgs),
    /// Feed a recorded planner run through the planner core; check every plan.
    Replay(faults::ReplayArgs),
    /// A misbehaving peer for fault-injection harnesses.
    Inject(faults::InjectArgs),
}

/// Folds an error message onto one line.
fn one_line(message: &str) -> String {
    slipnav::text::one_line(message)
}

/// Parses the arguments, runs the subcommand, maps errors to exit codes:
/// 2 for usage errors, 1 for everything else.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap's first line carries the message; usage follows on others.
            let rendered = e.render().to_string();
            let first = rendered.lines().next().unwrap_or("invalid arguments");
            let _ = writeln!(
                std::io::stderr(),
                "slipnav: {}",
                first.trim_start_matches("error: ")
            );
            return ExitCode::from(2);
        }
    };
    let profile = cli.profile.as_deref();
    let outcome = match &cli.command {
        Command::Run(args) => run::run(args, profile),
        Command::Terrain(args) => terrain::run(args, profile),
        Command::Plan(args) => plan::run_plan(args, profile),
        Command::Compare(args) => plan::run_compare(args, profile),
        Command::Sweep(args) => sweep::run(args, profile),
        Command::Study(args) => study::run(args, profile),
        Command::Curves(args) => curves::run(args, profile),
        Command::Bench(args) => bench::run(args, profile),
        Command::Fit(args) => fit::run(args, profile),
        Command::Profile(args) => profile::run(args, profile),
        Command::MapProducer(args) => roles::run_map_producer(args, profile),
        Command::Planner(args) => roles::run_planner(args, profile),
        Command::Estimator(args) => roles::run_estimator(args, profile),
        Command::SimRover(args) => roles::run_sim_rover(args, profile),
        Command::Health(args) => faults::run_health(args),
        Command::Replay(args) => faults::run_replay(args),
        Command::Inject(args) => faults::run_inject(args, profile),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout has all it wanted (`slipnav curves | head -1`).
        Err(e) if e.downcast_ref::<common::StdoutClosed>().is_some() => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<Exit>().is_some() => {
            report_error(&*e);
            ExitCode::from(e.downcast_ref::<Exit>().map_or(1, |exit| exit.code))
        }
        Err(e) => {
            report_error(&*e);
            ExitCode::FAILURE
        }
    }
}

/// Writes an error as one line on stderr; if stderr itself is gone there
/// is nobody left to tell.
fn report_error(e: &dyn std::error::Error) {
    let _ = writeln!(std::io::stderr(), "slipnav: error: {}", one_line(&e.to_string()));
}
