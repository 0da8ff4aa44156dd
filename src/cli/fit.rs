//! `slipnav fit` (issue 4): fit slip curves to single-wheel test-bed logs
//! (MODEL.md section 7) and print the paper's Table 1 (per slip rate:
//! coefficients, SSE, R^2, DFE, adjusted R^2, RMSE) or, with
//! `--compare-models`, Table 5 (adjusted R^2 and RMSE of every model);
//! `--out` writes the fitted curves as a profile that `--profile` accepts,
//! `--json` the `fit --json` contract of ARCHITECTURE.md, `--svg` a
//! Figure 7-shaped plot. `--synthetic --out FILE` writes a test-bed-like
//! log from the profile's curves instead. The fitting itself is
//! `slipnav::fit` (pure); this file reads and writes the files.

use super::CliResult;
use super::common::{draw_to_file, out, outln, write_text};
use super::fit_tables::{model_label, table1, table5};
use clap::Args;
use serde_json::{Value, json};
use slipnav::config::{Profile, curves_to_toml};
use slipnav::fit::{
    FitModel, FitOptions, Fitted, Group, GroupFit, SyntheticRun, SyntheticSpec, fit_groups, fitted_curves,
    parse_log, smooth_and_group, synthetic_log,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct FitArgs {
    /// Test-bed log CSV: header naming time_s, slip_rate_per_s (in 1/s, as a
    /// profile's slip-rate-per-s), traction_force_n and slip_percent or
    /// slip_ratio (optional run).
    #[arg(long, value_name = "FILE", conflicts_with = "synthetic")]
    pub csv: Option<PathBuf>,
    /// Model: sigmoid (eq. 15), hill, boltzmann, five-parameter-sigmoid,
    /// logistic, polynomial, gp.
    #[arg(long, value_name = "MODEL", default_value = "sigmoid", value_parser = parse_model)]
    pub model: FitModel,
    /// Degree of the polynomial model (0 to 9).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(0..=9))]
    pub degree: u8,
    /// Centred moving-average window within each run (1 = no smoothing, at most 1001).
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1001))]
    pub smooth: u32,
    /// With --csv: write the fitted curves as a profile. With --synthetic:
    /// the log to write.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write the fits as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Plot data and fitted curves (slip vs traction force) as SVG.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Also fit every model and print adjusted R^2 and RMSE side by side.
    #[arg(long)]
    pub compare_models: bool,
    /// Write a synthetic test-bed log from the profile's curves to --out: per
    /// curve, a 10 Hz run driving the slip from 0 to 1 (or 1 to 0) at the
    /// curve's slip rate q, 1/|q| s long.
    #[arg(long)]
    pub synthetic: bool,
    /// Seed of the synthetic noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Standard deviation of the synthetic slip noise, percentage points.
    #[arg(long, value_name = "P", default_value_t = 3.0)]
    pub noise_percent: f64,
    /// Lowest traction force of the synthetic rig's range, N: each commanded
    /// slip is logged at the force where the curve gives it within the range.
    #[arg(long, value_name = "N", default_value_t = -20.0, allow_negative_numbers = true)]
    pub force_min_n: f64,
    /// Highest traction force of the synthetic rig's range, N.
    #[arg(long, value_name = "N", default_value_t = 40.0, allow_negative_numbers = true)]
    pub force_max_n: f64,
}

fn parse_model(name: &str) -> Result<FitModel, String> {
    FitModel::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = FitModel::ALL.iter().map(|m| m.name()).collect();
        format!("unknown model '{name}' (want one of {})", known.join(", "))
    })
}

pub fn run(args: &FitArgs, profile: Option<&Path>) -> CliResult {
    if args.synthetic {
        return write_synthetic(args, profile);
    }
    let Some(csv) = &args.csv else {
        return Err("fit needs --csv FILE (a test-bed log), or --synthetic --out FILE to make one".into());
    };
    let origin = csv.display().to_string();
    let text = std::fs::read_to_string(csv).map_err(|e| format!("cannot read {origin}: {e}"))?;
    let log = parse_log(&text, &origin)?;
    let window = args.smooth as usize;
    let groups = smooth_and_group(&log, window)?;
    let degree = usize::from(args.degree);
    let options = FitOptions {
        polynomial_degree: degree,
        ..FitOptions::default()
    };
    let fits = fit_groups(&groups, args.model, &options);

    let mut report = String::new();
    let _ = writeln!(
        report,
        "{origin}: {} rows in {} runs, {} slip rates; moving average window {window}; model {}",
        log.rows,
        log.runs.len(),
        groups.len(),
        model_label(args.model, degree),
    );
    report.push_str(&table1(&fits, args.model, degree));

    // Every model for the comparison; the main model's fits are reused.
    let comparison: Vec<Vec<GroupFit>> = if args.compare_models {
        FitModel::ALL
            .iter()
            .map(|&m| {
                if m == args.model {
                    fits.clone()
                } else {
                    fit_groups(&groups, m, &options)
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    if !comparison.is_empty() {
        report.push('\n');
        report.push_str(&table5(&comparison, degree));
    }
    out!("{report}");

    if let Some(path) = &args.json {
        let mut entries: Vec<Value> = fits.iter().map(|f| group_json(f, degree)).collect();
        for model_fits in comparison
            .iter()
            .filter(|f| f.first().is_some_and(|g| g.model != args.model))
        {
            entries.extend(model_fits.iter().map(|f| group_json(f, degree)));
        }
        let doc = json!({
            "csv": origin,
            "smooth_window": window,
            "model": args.model.name(),
            "polynomial_degree": degree,
            "groups": entries,
        });
        let text = serde_json::to_string_pretty(&doc)?;
        write_text(path, &text)?;
        outln!("wrote {}", path.display());
    }
    if let Some(path) = &args.svg {
        let title = format!("{}: {}, window {window}", origin, model_label(args.model, degree));
        plot_svg(path, &groups, &fits, &title)?;
        outln!("wrote {}", path.display());
    }
    if let Some(path) = &args.out {
        let made =
            fitted_curves(&fits).map_err(|e| format!("--out {}: {e}; no profile written", path.display()))?;
        let mut text = String::new();
        let _ = writeln!(
            text,
            "# Fitted by `slipnav fit` from {origin}: model {}, moving average window {window}.\n\
             # Slip in percent, clamped to [0, 1] as a ratio (MODEL.md section 3).\n",
            model_label(args.model, degree)
        );
        text.push_str(&curves_to_toml(&made.curves, made.curve_mode)?);
        // What is written must load as a profile, or nothing is written.
        Profile::from_toml_str(&text, &path.display().to_string())
            .map_err(|e| format!("--out {}: {e}; no profile written", path.display()))?;
        write_text(path, &text)?;
        outln!(
            "wrote {}: {} curves, curve-mode \"{}\" (use it with --profile {})",
            path.display(),
            made.curves.len(),
            made.curve_mode.name(),
            path.display()
        );
        for (rate, reason) in &made.left_out {
            outln!("  left out slip rate {rate} /s: {reason}");
        }
    }
    Ok(())
}

/// `--synthetic --out FILE`: a test-bed-like log from the profile's curves.
fn write_synthetic(args: &FitArgs, profile: Option<&Path>) -> CliResult {
    let Some(out) = &args.out else {
        return Err("--synthetic writes a log: give --out FILE".into());
    };
    if args.json.is_some() || args.svg.is_some() || args.compare_models {
        return Err("--json, --svg and --compare-models go with --csv, not --synthetic".into());
    }
    let profile = Profile::load_or_builtin(profile)?;
    let spec = SyntheticSpec {
        seed: args.seed,
        noise_percent: args.noise_percent,
        force_min_n: args.force_min_n,
        force_max_n: args.force_max_n,
        ..SyntheticSpec::default()
    };
    let curves = profile.traversability.curves().curves();
    let made = synthetic_log(curves, &spec)?;
    write_text(out, &made.text)?;
    let mut report = String::new();
    let _ = writeln!(
        report,
        "wrote {}: {} runs (one per curve of profile {}), slip noise std {} % (seed {})\n\
         each run drives the slip from 0 to 1 (rate > 0) or 1 to 0 (rate < 0) at its slip rate q, \
         sampled at {} Hz: 1/|q| s, {}/|q| samples;\n\
         the force is where the curve gives that slip within {} .. {} N; slips it does not reach there \
         are not logged",
        out.display(),
        curves.len(),
        profile.name,
        spec.noise_percent,
        spec.seed,
        spec.sample_rate_hz,
        spec.sample_rate_hz,
        spec.force_min_n,
        spec.force_max_n,
    );
    report.push_str(&synthetic_table(&made.runs));
    out!("{report}");
    Ok(())
}

/// Per synthetic run: its rate, length, samples and what was logged.
fn synthetic_table(runs: &[SyntheticRun]) -> String {
    let range = |r: Option<[f64; 2]>, decimals: usize| {
        r.map_or_else(
            || "-".to_string(),
            |[a, b]| format!("{a:.decimals$} .. {b:.decimals$}"),
        )
    };
    let mut out = format!(
        "{:>3} {:>15} {:>12} {:>7} {:>6} {:>16} {:>17} {:>11}\n",
        "run",
        "slip rate [1/s]",
        "duration [s]",
        "samples",
        "logged",
        "slip logged [%]",
        "force logged [N]",
        "sigmoid DFE"
    );
    for (i, r) in runs.iter().enumerate() {
        let dfe = r
            .logged
            .checked_sub(4)
            .map_or_else(|| "-".to_string(), |d| d.to_string());
        let _ = writeln!(
            out,
            "{:>3} {:>15} {:>12.1} {:>7} {:>6} {:>16} {:>17} {:>11}",
            i + 1,
            r.slip_rate_per_s,
            r.duration_s,
            r.instants,
            r.logged,
            range(r.slip_percent, 1),
            range(r.force_n, 2),
            dfe
        );
    }
    out
}

/// One `groups` entry of the `fit --json` contract.
fn group_json(f: &GroupFit, degree: usize) -> Value {
    match &f.result {
        Ok(fitted) => {
            let s = fitted.stats();
            let mut v = json!({
                "slip_rate_per_s": f.slip_rate_per_s,
                "model": f.model.name(),
                "n": f.n,
                "coefficients": fitted.coefficients(),
                "coefficient_names": f.model.coefficient_names(degree),
                "sse": s.sse,
                "r2": s.r2,
                "dfe": s.dfe,
                "adj_r2": s.adj_r2,
                "rmse": s.rmse,
            });
            if let (Some(se), Some(map)) = (fitted.standard_errors(), v.as_object_mut()) {
                map.insert("standard_errors".to_string(), json!(se));
            }
            if let (Fitted::Gp(gp), Some(map)) = (fitted, v.as_object_mut()) {
                map.insert("gp_points_used".to_string(), json!(gp.points_used));
            }
            v
        }
        Err(e) => json!({
            "slip_rate_per_s": f.slip_rate_per_s,
            "model": f.model.name(),
            "n": f.n,
            "error": e.to_string(),
        }),
    }
}

/// Figure 7 shape: slip (percent) against traction force (N), the smoothed
/// data as dots and the fitted curve as a line, one colour per slip rate.
fn plot_svg(path: &Path, groups: &[Group], fits: &[GroupFit], title: &str) -> CliResult {
    draw_to_file!(path, (960, 640), plot(path, groups, fits, title))
}

/// [`plot_svg`] on any plotters backend.
fn plot<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    path: &Path,
    groups: &[Group],
    fits: &[GroupFit],
    title: &str,
) -> CliResult {
    use plotters::prelude::*;
    let fail = |e: &dyn std::fmt::Display| format!("cannot draw {}: {e}", path.display());
    let bounds = |values: &mut dyn Iterator<Item = f64>| {
        values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
    };
    let (x_lo, x_hi) = bounds(&mut groups.iter().flat_map(|g| g.traction_force_n.iter().copied()));
    let (y_lo, y_hi) = bounds(&mut groups.iter().flat_map(|g| g.slip_percent.iter().copied()));
    if !(x_lo < x_hi && y_lo.is_finite() && y_hi.is_finite()) {
        return Err(format!("cannot draw {}: the data span no range of forces", path.display()).into());
    }
    let pad = 0.05 * (y_hi - y_lo).max(1.0);
    let (y_lo, y_hi) = (y_lo - pad, y_hi + pad);

    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("traction force per wheel [N]")
        .y_desc("slip [%]")
        .draw()
        .map_err(|e| fail(&e))?;
    const CURVE_POINTS: u32 = 240;
    for (i, (g, f)) in groups.iter().zip(fits).enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let dots = g
            .traction_force_n
            .iter()
            .zip(&g.slip_percent)
            .map(|(&x, &y)| Circle::new((x, y), 2, colour.mix(0.35).filled()));
        let series = chart.draw_series(dots).map_err(|e| fail(&e))?;
        let label = format!("{} /s", g.slip_rate_per_s);
        match &f.result {
            Ok(fitted) => {
                let line = (0..=CURVE_POINTS).filter_map(|j| {
                    let x = x_lo + (x_hi - x_lo) * f64::from(j) / f64::from(CURVE_POINTS);
                    let y = fitted.predict(x);
                    y.is_finite().then_some((x, y.clamp(y_lo, y_hi)))
                });
                chart
                    .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                    .map_err(|e| fail(&e))?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                    });
            }
            Err(_) => {
                series
                    .label(format!("{label} (not fitted)"))
                    .legend(move |(x, y)| Circle::new((x + 9, y), 3, colour.filled()));
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
