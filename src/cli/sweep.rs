//! `slipnav sweep`: the W_s sweep of the paper's Table 3 (mean, max and
//! std of expected slip per W_s and terrain, averaged over seeds), with the
//! classical cost as the reference row.

use super::CliResult;
use super::common::{
    MapArgs, MissionArgs, load_map, load_profile, mission, outln, plan_mission, traversability_with,
    write_json,
};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use slipnav::model::CostModel;
use slipnav::terrain::TerrainKind;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Terrain kinds, comma-separated.
    #[arg(long, value_name = "K,K", default_value = "crater,rough", value_delimiter = ',', value_parser = super::common::parse_kind)]
    pub kinds: Vec<TerrainKind>,
    /// Number of seeds per terrain (seeds 1..=N).
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub seeds: u64,
    /// W_s values, comma-separated.
    #[arg(
        long,
        value_name = "W,W",
        default_value = "0.1,0.3,0.5,0.7,0.9",
        value_delimiter = ','
    )]
    pub ws: Vec<f64>,
    /// Risk weight kappa of every proposed row: slip term s_mean + kappa * s_std (profile default 0).
    #[arg(long, value_name = "K")]
    pub risk_std: Option<f64>,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Write the table as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Mean, max and std of expected slip summed over seeds, and how many found a path.
#[derive(Debug, Default, Clone, Copy)]
struct Cell {
    mean: f64,
    max: f64,
    std: f64,
    found: u64,
}

impl Cell {
    fn add(&mut self, s: slipnav::model::SlipStats) {
        self.mean += s.mean;
        self.max += s.max;
        self.std += s.std;
        self.found += 1;
    }

    fn averaged(self) -> Option<[f64; 3]> {
        let n = self.found as f64;
        (self.found > 0).then(|| [self.mean / n, self.max / n, self.std / n])
    }
}

/// Largest sweep accepted (plans), so a typo cannot run for days.
const MAX_PLANS: u64 = 100_000;

#[expect(
    clippy::needless_range_loop,
    reason = "a row index serves the W_s list and every terrain column alike"
)]
pub fn run(args: &SweepArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    if args.seeds == 0 || args.ws.is_empty() || args.kinds.is_empty() {
        return Err("sweep needs at least one kind, one seed and one W_s".into());
    }
    let rows = args.ws.len() as u64 + 1;
    let total = (args.kinds.len() as u64)
        .checked_mul(args.seeds)
        .and_then(|n| n.checked_mul(rows))
        .filter(|&n| n <= MAX_PLANS)
        .ok_or_else(|| {
            format!(
                "sweep of {} kinds x {} seeds x {rows} rows is larger than {MAX_PLANS} plans",
                args.kinds.len(),
                args.seeds
            )
        })?;
    // Validate every W_s before the long part starts.
    let traversabilities: Vec<_> = args
        .ws
        .iter()
        .map(|&w| traversability_with(&profile, Some(w), args.risk_std))
        .collect::<Result<_, _>>()?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} plans  {elapsed} elapsed, {eta} left  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // table[kind][row]: rows are the W_s values, then classical.
    let mut table = vec![vec![Cell::default(); rows as usize]; args.kinds.len()];
    for (k, &kind) in args.kinds.iter().enumerate() {
        for seed in 1..=args.seeds {
            bar.set_message(format!("{} seed {seed}", kind.name()));
            let map = MapArgs::generated(kind, seed);
            let dem = load_map(&map, &profile)?;
            let jobs = traversabilities
                .iter()
                .map(|t| (t, CostModel::Proposed))
                .chain([(&profile.traversability, CostModel::Classical)]);
            for (row, (t, model)) in jobs.enumerate() {
                let plan = plan_mission(&dem, t, model, start_m, goal_m)?;
                if let Ok(report) = &plan.outcome {
                    table[k][row].add(report.evaluation.slip);
                }
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();

    outln!(
        "expected slip per W_s, averaged over seeds 1..={} (start ({}, {}) m, goal ({}, {}) m, risk-std {})",
        args.seeds,
        start_m[0],
        start_m[1],
        goal_m[0],
        goal_m[1],
        traversabilities.first().map_or(0.0, |t| t.cost().risk_std)
    );
    let mut header = format!("{:<10}", "W_s");
    for kind in &args.kinds {
        header.push_str(&format!("{:>27}", format!("{} mean/max/std", kind.name())));
    }
    outln!("{header}");
    let label = |row: usize| {
        args.ws
            .get(row)
            .map_or("classical".to_string(), |w| format!("{w}"))
    };
    let mut json_rows = Vec::new();
    for row in 0..rows as usize {
        let mut line = format!("{:<10}", label(row));
        let mut per_kind = serde_json::Map::new();
        for (k, kind) in args.kinds.iter().enumerate() {
            let cell = table[k][row];
            match cell.averaged() {
                Some([mean, max, std]) => {
                    line.push_str(&format!("{:>27}", format!("{mean:.4} / {max:.4} / {std:.4}")));
                    per_kind.insert(
                        kind.name().to_string(),
                        json!({"mean": mean, "max": max, "std": std, "found": cell.found}),
                    );
                }
                None => {
                    line.push_str(&format!("{:>27}", "no path"));
                    per_kind.insert(kind.name().to_string(), json!({"found": 0}));
                }
            }
        }
        outln!("{line}");
        json_rows.push(json!({
            "w_slip": args.ws.get(row),
            "cost_model": if row < args.ws.len() { "proposed" } else { "classical" },
            "terrains": per_kind,
        }));
    }
    if let Some(path) = &args.json {
        write_json(path, &json!({"seeds": args.seeds, "rows": json_rows}))?;
    }
    Ok(())
}
