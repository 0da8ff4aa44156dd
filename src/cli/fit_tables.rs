//! The text tables of `slipnav fit`: the paper's Table 1 (one row per
//! slip rate) and Table 5 (every model's adjusted R^2 and RMSE), with the
//! model's label and the paper's significant digits.

use slipnav::fit::{FitModel, Fitted, GroupFit};
use slipnav::model::CurveModel;
use std::fmt::Write as _;

pub(super) fn model_label(model: FitModel, degree: usize) -> String {
    match model {
        FitModel::Curve(CurveModel::Sigmoid) => "sigmoid (eq. 15)".to_string(),
        FitModel::Curve(CurveModel::Polynomial) => format!("polynomial (degree {degree})"),
        FitModel::GaussianProcess => "gp (squared-exponential kernel)".to_string(),
        m => m.name().to_string(),
    }
}

/// `v` with `digits` significant digits (as the paper's tables print).
fn significant(v: f64, digits: i32) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor();
    if !(-4.0..7.0).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    // A whole number in 0..=10 here.
    let decimals = (f64::from(digits - 1) - magnitude).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// The paper's Table 1: one row per slip rate.
pub(super) fn table1(fits: &[GroupFit], model: FitModel, degree: usize) -> String {
    let names = model.coefficient_names(degree);
    let mut out = String::new();
    let _ = write!(out, "{:>15} {:>5}", "slip rate [1/s]", "n");
    for name in &names {
        let _ = write!(out, " {name:>11}");
    }
    let _ = writeln!(
        out,
        " {:>11} {:>7} {:>5} {:>7} {:>8}",
        "SSE", "R^2", "DFE", "adj R^2", "RMSE"
    );
    for f in fits {
        let _ = write!(out, "{:>15} {:>5}", f.slip_rate_per_s, f.n);
        match &f.result {
            Ok(fitted) => {
                for k in fitted.coefficients() {
                    let _ = write!(out, " {:>11}", significant(k, 4));
                }
                let s = fitted.stats();
                let _ = writeln!(
                    out,
                    " {:>11.2} {:>7.4} {:>5} {:>7.4} {:>8.3}",
                    s.sse, s.r2, s.dfe, s.adj_r2, s.rmse
                );
            }
            Err(e) => {
                let _ = writeln!(out, "   not fitted: {e}");
            }
        }
    }
    out
}

/// The paper's Table 5: adjusted R^2 and RMSE of every model at every slip rate.
pub(super) fn table5(comparison: &[Vec<GroupFit>], degree: usize) -> String {
    const CELL: usize = 17;
    let mut out = String::from("model comparison: adjusted R^2 and RMSE [%] per slip rate\n");
    let _ = write!(out, "{:>15}", "");
    for model_fits in comparison {
        let label = match model_fits.first().map(|f| f.model) {
            Some(FitModel::Curve(CurveModel::Polynomial)) => format!("polynomial({degree})"),
            Some(FitModel::Curve(CurveModel::FiveParameterSigmoid)) => "5-param sigmoid".to_string(),
            Some(m) => m.name().to_string(),
            None => String::new(),
        };
        let _ = write!(out, " |{label:^CELL$}");
    }
    let _ = write!(out, "\n{:>15}", "slip rate [1/s]");
    for _ in comparison {
        let _ = write!(out, " |{:>8} {:>7} ", "adj R^2", "RMSE");
    }
    out.push('\n');
    let rows = comparison.first().map_or(0, Vec::len);
    let mut failures = Vec::new();
    for row in 0..rows {
        let rate = comparison[0][row].slip_rate_per_s;
        let _ = write!(out, "{rate:>15}");
        for model_fits in comparison {
            match model_fits.get(row).map(|f| &f.result) {
                Some(Ok(fitted)) => {
                    let s = fitted.stats();
                    let _ = write!(out, " |{:>8.4} {:>7.3} ", s.adj_r2, s.rmse);
                }
                Some(Err(e)) => {
                    let _ = write!(out, " |{:^CELL$}", "not fitted");
                    failures.push(format!("  {} at slip rate {rate} /s: {e}", model_fits[row].model));
                }
                None => {
                    let _ = write!(out, " |{:^CELL$}", "-");
                }
            }
        }
        out.push('\n');
    }
    let _ = write!(out, "{:>15}", "mean");
    for model_fits in comparison {
        let fitted: Vec<&Fitted> = model_fits.iter().filter_map(|f| f.result.as_ref().ok()).collect();
        if fitted.is_empty() {
            let _ = write!(out, " |{:^CELL$}", "-");
        } else {
            let k = fitted.len() as f64;
            let adj = fitted.iter().map(|f| f.stats().adj_r2).sum::<f64>() / k;
            let rmse = fitted.iter().map(|f| f.stats().rmse).sum::<f64>() / k;
            let _ = write!(out, " |{adj:>8.4} {rmse:>7.3} ");
        }
    }
    out.push('\n');
    for line in failures {
        let _ = writeln!(out, "{line}");
    }
    out
}
