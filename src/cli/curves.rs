//! `slipnav curves`: the profile's curve set evaluated on a force grid.

use super::CliResult;
use super::common::{load_profile, outln, write_json};
use clap::Args;
use serde_json::json;
use slipnav::model::SlipStats;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct CurvesArgs {
    /// Lowest per-wheel traction force, N.
    #[arg(long, value_name = "N", default_value_t = -20.0, allow_hyphen_values = true)]
    pub from_n: f64,
    /// Highest force, N.
    #[arg(long, value_name = "N", default_value_t = 40.0, allow_hyphen_values = true)]
    pub to_n: f64,
    /// Force step, N.
    #[arg(long, value_name = "N", default_value_t = 5.0)]
    pub step_n: f64,
    /// Write the table as JSON instead of printing it ("-" for stdout).
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    pub json: Option<PathBuf>,
}

/// Largest force grid evaluated.
const MAX_FORCES: usize = 100_000;

pub fn run(args: &CurvesArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let (from, to, step) = (args.from_n, args.to_n, args.step_n);
    if !(from.is_finite() && to.is_finite() && step.is_finite() && step > 0.0 && to >= from) {
        return Err(format!(
            "force grid needs finite --from-n <= --to-n and --step-n > 0 (got {from}, {to}, {step})"
        )
        .into());
    }
    // Counted in f64 first: a huge range must not overflow the cast.
    let count_f = ((to - from) / step + 1e-9).floor() + 1.0;
    if count_f > MAX_FORCES as f64 {
        return Err(format!("force grid of {count_f} points is larger than {MAX_FORCES}").into());
    }
    let count = count_f as usize;
    let forces: Vec<f64> = (0..count).map(|i| from + i as f64 * step).collect();
    let curves = profile.traversability.curves().curves();
    let table: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| forces.iter().map(|&f| c.slip_ratio(f)).collect())
        .collect();
    let stats: Vec<SlipStats> = (0..forces.len())
        .map(|i| SlipStats::of(table.iter().map(|col| col[i])))
        .collect();
    if let Some(path) = &args.json {
        let value = json!({
            "forces_n": forces,
            "curves": curves.iter().zip(&table).map(|(c, slip)| json!({
                "slip_rate_per_s": c.slip_rate_per_s(),
                "model": c.model().name(),
                "slip": slip,
            })).collect::<Vec<_>>(),
            "mean": stats.iter().map(|s| s.mean).collect::<Vec<_>>(),
            "std": stats.iter().map(|s| s.std).collect::<Vec<_>>(),
        });
        if path.as_os_str() == "-" {
            outln!("{}", serde_json::to_string_pretty(&value)?);
        } else {
            write_json(path, &value)?;
        }
        return Ok(());
    }
    outln!("slip ratio (clamped) per curve slip rate [1/s] at per-wheel traction force F [N]");
    let mut header = format!("{:>7}", "F [N]");
    for c in curves {
        header.push_str(&format!("{:>7}", c.slip_rate_per_s()));
    }
    outln!("{header}{:>7}{:>7}", "mean", "std");
    for (i, f) in forces.iter().enumerate() {
        let mut line = format!("{f:>7.1}");
        for col in &table {
            line.push_str(&format!("{:>7.3}", col[i]));
        }
        outln!("{line}{:>7.3}{:>7.3}", stats[i].mean, stats[i].std);
    }
    Ok(())
}
