//! `slipnav study`: a closed-loop campaign in lockstep (no IPC, no wall
//! clock): terrains x seeds x methods x `W_s` x true sands, run on every
//! core with a progress bar, every run written to CSV and JSON, then the
//! paired table against the classical cost, the Table 4 analogue and a
//! plot. `--shard K/N` runs one deterministic slice of the grid for a job
//! array of an existing scheduler; `--merge` joins the shards' JSON files
//! into the same table and files.

use super::common::{MissionArgs, draw_to_file, load_profile, mission, out, write_text};
use super::study_picture::draw_study;
use super::{CliResult, EXIT_USAGE, Exit};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use slipnav::config::Profile;
use slipnav::study::method::Method;
use slipnav::study::report::{paired_table, w_slip_table};
use slipnav::study::{MAX_SIM_TIME_S, RunRow, StudySpec, Truth};
use slipnav::terrain::TerrainKind;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Terrain kinds, comma-separated.
    #[arg(long, value_name = "K,K", default_value = "crater,rough", value_delimiter = ',', value_parser = super::common::parse_kind)]
    pub kinds: Vec<TerrainKind>,
    /// Seeds of terrain and telemetry noise: A-B, or a comma-separated list.
    #[arg(long, value_name = "A-B", default_value = "1-10", value_parser = parse_seeds)]
    pub seeds: Seeds,
    /// Methods, comma-separated: NAME[:key=value;...] with NAME classical,
    /// paper or proposed (docs/study.md, "Options").
    #[arg(
        long,
        value_name = "M,M",
        default_value = "classical,proposed",
        value_delimiter = ','
    )]
    pub methods: Vec<String>,
    /// W_s values for the proposed methods without a ws key (default: the profile's).
    #[arg(long, value_name = "W,W", value_delimiter = ',')]
    pub ws: Vec<f64>,
    /// A profile whose curves and rover are the true sand; repeat for several
    /// (default: the planner's own profile).
    #[arg(long, value_name = "FILE")]
    pub truth: Vec<PathBuf>,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Give up a run after this much sim time, seconds.
    #[arg(long, value_name = "S", default_value_t = MAX_SIM_TIME_S)]
    pub max_sim_time_s: f64,
    /// Run only slice K of N of the grid (1-based), for a scheduler's job array.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Instead of running, merge these JSON files of shards into one table.
    #[arg(long, value_name = "FILE", num_args = 1.., conflicts_with = "shard")]
    pub merge: Vec<PathBuf>,
    /// Runs at once (default: the machine's cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Every run as CSV.
    #[arg(long, value_name = "FILE", default_value = "study.csv")]
    pub csv: PathBuf,
    /// Every run, and the grid's size, as JSON (what --merge reads).
    #[arg(long, value_name = "FILE", default_value = "study.json")]
    pub json: PathBuf,
    /// The plot: the W_s sweep and the paired differences (.svg or .png).
    #[arg(long, value_name = "FILE", default_value = "study.svg")]
    pub svg: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Seeds as given.
#[derive(Debug, Clone, PartialEq)]
pub struct Seeds(pub Vec<u64>);

fn parse_seeds(s: &str) -> Result<Seeds, String> {
    let bad = || format!("seeds must be A-B or a list such as 1,2,5, got {s:?}");
    let seeds: Vec<u64> = if let Some((a, b)) = s.split_once('-') {
        let (a, b): (u64, u64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if a > b || b - a >= 100_000 {
            return Err(bad());
        }
        (a..=b).collect()
    } else {
        s.split(',')
            .map(|x| x.trim().parse().map_err(|_| bad()))
            .collect::<Result<_, _>>()?
    };
    if seeds.is_empty() {
        return Err(bad());
    }
    Ok(Seeds(seeds))
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("shard must be K/N with 1 <= K <= N, got {s:?}");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// What the JSON file holds: the rows, and how many runs the whole grid has.
#[derive(Debug, Serialize, Deserialize)]
struct StudyFile {
    grid_runs: usize,
    shard: Option<String>,
    rows: Vec<RunRow>,
}

/// The true sands: the `--truth` profiles, or the planner's own (a file
/// that cannot be read or is no profile is an error, not a usage error).
fn truths_of(args: &StudyArgs, profile: &Profile) -> Result<Vec<Truth>, String> {
    let mut truths = Vec::new();
    for path in &args.truth {
        let truth = Profile::load(path).map_err(|e| e.to_string())?;
        truths.push(Truth {
            label: path.display().to_string(),
            profile: truth,
        });
    }
    if truths.is_empty() {
        truths.push(Truth {
            label: "profile".to_string(),
            profile: profile.clone(),
        });
    }
    Ok(truths)
}

/// The study's grid from the arguments, its true sands still to be added
/// ([`truths_of`]).
fn spec_of(args: &StudyArgs, profile: &Profile) -> Result<StudySpec, String> {
    let methods = args
        .methods
        .iter()
        .map(|m| Method::parse(m))
        .collect::<Result<Vec<_>, _>>()?;
    // The same method twice would be paired with itself and pooled by label.
    for (i, m) in methods.iter().enumerate() {
        if methods[..i].iter().any(|earlier| earlier.label == m.label) {
            return Err(format!("method {} is named twice in --methods", m.label));
        }
    }
    for &w in &args.ws {
        if !(0.0..=1.0).contains(&w) {
            return Err(format!("--ws values must be in [0, 1], got {w}"));
        }
    }
    if !(args.max_sim_time_s.is_finite() && args.max_sim_time_s > 0.0) {
        return Err(format!(
            "--max-sim-time-s must be a positive number of seconds, got {}",
            args.max_sim_time_s
        ));
    }
    let (start_m, goal_m) = mission(&args.mission, profile);
    Ok(StudySpec {
        kinds: args.kinds.clone(),
        seeds: args.seeds.0.clone(),
        methods,
        w_slips: args.ws.clone(),
        truths: Vec::new(),
        start_m,
        goal_m,
        max_sim_time_s: args.max_sim_time_s,
    })
}

/// Runs `jobs` on `threads` threads; rows come back in the jobs' order.
fn run_jobs(
    spec: &StudySpec,
    profile: &Profile,
    jobs: &[(usize, slipnav::study::Job)],
    threads: usize,
    bar: &ProgressBar,
) -> Result<Vec<RunRow>, String> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunRow, String>>>> = Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, jobs.len().max(1)) {
            scope.spawn(|| {
                // Bounded: each turn takes one job index, at most jobs.len() turns.
                for _ in 0..jobs.len() {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((index, job)) = jobs.get(i) else { break };
                    let row = spec.run(profile, *index, job);
                    if let Ok(mut slots) = results.lock() {
                        slots[i] = Some(row);
                    }
                    bar.inc(1);
                }
            });
        }
    });
    let slots = results
        .into_inner()
        .map_err(|_| "a study thread failed".to_string())?;
    slots
        .into_iter()
        .map(|slot| slot.unwrap_or_else(|| Err("a run did not finish".to_string())))
        .collect()
}

fn csv_of(rows: &[RunRow]) -> String {
    let mut text = String::from(
        "index,kind,seed,truth,method,w_slip,reached_goal,outcome,stuck,distance_m,time_s,slip_mean,slip_std,slip_max,rate_mean_per_s,rate_std_per_s,slip_time_s,replans,curve_switches,planner_curve_changes,heading_change_rad,turning_s\n",
    );
    let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    for r in rows {
        text += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.index,
            r.kind,
            r.seed,
            quote(&r.truth),
            quote(&r.method),
            r.w_slip.map_or(String::new(), |w| w.to_string()),
            r.reached_goal,
            r.outcome,
            r.stuck,
            r.distance_m,
            r.time_s,
            r.slip_mean,
            r.slip_std,
            r.slip_max,
            r.rate_mean_per_s,
            r.rate_std_per_s,
            r.slip_time_s,
            r.replans,
            r.curve_switches,
            r.planner_curve_changes,
            r.heading_change_rad,
            r.turning_s
        );
    }
    text
}

/// Writes the files and prints the tables of `rows` (of `grid_runs` in all).
fn report(args: &StudyArgs, rows: &[RunRow], grid_runs: usize) -> CliResult {
    let file = StudyFile {
        grid_runs,
        shard: args.shard.map(|(k, n)| format!("{k}/{n}")),
        rows: rows.to_vec(),
    };
    let json = serde_json::to_string(&file).map_err(|e| format!("cannot encode JSON: {e}"))?;
    write_text(&args.json, &(json + "\n"))?;
    write_text(&args.csv, &csv_of(rows))?;
    draw_to_file!(&args.svg, (1280, 560), draw_study(rows))?;
    let mut text = format!("{} of {grid_runs} runs of the grid\n\n", rows.len());
    text += &paired_table(rows);
    text += &w_slip_table(rows);
    text += &format!(
        "runs: {}; rows: {}; plot: {}\n",
        args.csv.display(),
        args.json.display(),
        args.svg.display()
    );
    out!("{text}");
    Ok(())
}

fn merge(args: &StudyArgs) -> CliResult {
    let mut rows: Vec<RunRow> = Vec::new();
    let mut grid_runs = None;
    for path in &args.merge {
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let file: StudyFile =
            serde_json::from_str(&text).map_err(|e| format!("{}: not a study file: {e}", path.display()))?;
        if grid_runs.is_some_and(|g| g != file.grid_runs) {
            return Err(format!(
                "{}: a shard of another grid ({} runs)",
                path.display(),
                file.grid_runs
            )
            .into());
        }
        grid_runs = Some(file.grid_runs);
        rows.extend(file.rows);
    }
    rows.sort_by_key(|r| r.index);
    if let Some(pair) = rows.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(format!(
            "run {} of the grid is in more than one file: a shard given twice?",
            pair[0].index
        )
        .into());
    }
    let grid_runs = grid_runs.unwrap_or(rows.len());
    if rows.len() != grid_runs {
        let missing = (0..grid_runs).find(|i| rows.binary_search_by_key(i, |r| r.index).is_err());
        return Err(match missing {
            Some(i) => format!(
                "the files hold {} of the grid's {grid_runs} runs (run {i} is missing): a shard is missing",
                rows.len()
            ),
            None => format!(
                "the files hold {} runs for a grid of {grid_runs}: runs of another grid",
                rows.len()
            ),
        }
        .into());
    }
    report(args, &rows, grid_runs)
}

pub fn run(args: &StudyArgs, profile_path: Option<&Path>) -> CliResult {
    if !args.merge.is_empty() {
        return merge(args);
    }
    let profile = load_profile(profile_path)?;
    // A bad method, W_s or limit is a usage error, as clap's own are.
    let mut spec = spec_of(args, &profile).map_err(|e| Exit::boxed(EXIT_USAGE, e))?;
    spec.truths = truths_of(args, &profile)?;
    let all = spec.jobs();
    let grid_runs = all.len();
    let (k, n) = args.shard.unwrap_or((1, 1));
    let jobs = StudySpec::shard(all, k, n);
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    if threads == 0 {
        return Err(Exit::boxed(EXIT_USAGE, "--threads must be at least 1"));
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(jobs.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} ({eta} left)")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    };
    let rows = run_jobs(&spec, &profile, &jobs, threads, &bar)?;
    bar.finish_and_clear();
    report(args, &rows, grid_runs)
}
