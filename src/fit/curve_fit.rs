//! Fitting one slip-rate group: slip (percent) on traction force (N) with
//! the sigmoid (eq. 15), the Appendix A models (eq. 17-21) or a Gaussian
//! process (MODEL.md section 7).
//!
//! The nonlinear models go through Levenberg-Marquardt (`lm`) from several
//! data-driven starts, keeping the converged fit with the smallest SSE; the
//! model is always `CurveModel::evaluate`, the same code the planner runs,
//! so a fitted curve is exactly what a profile will compute. The polynomial
//! is linear least squares (SVD of the Vandermonde matrix, columns scaled
//! by the largest |F| for conditioning). The Gaussian process is in `gp`.

mod starts;

use super::error::FitError;
use super::gp::{self, GpFit};
use super::lm::{self, LmError, LmOptions, LmSolution};
use super::stats::FitStats;
use crate::model::CurveModel;
use crate::model::curve::MAX_COEFFICIENTS;
use nalgebra::{DMatrix, DVector};
use starts::starting_points;
use std::fmt;

/// A model `slipnav fit` can fit: a closed-form curve or a Gaussian process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitModel {
    /// A closed-form curve (MODEL.md section 7).
    Curve(CurveModel),
    /// A Gaussian process over the traction force.
    GaussianProcess,
}

impl FitModel {
    /// Every model, in the order of the comparison table.
    pub const ALL: [FitModel; 7] = [
        FitModel::Curve(CurveModel::Sigmoid),
        FitModel::Curve(CurveModel::Hill),
        FitModel::Curve(CurveModel::Boltzmann),
        FitModel::Curve(CurveModel::FiveParameterSigmoid),
        FitModel::Curve(CurveModel::Logistic),
        FitModel::Curve(CurveModel::Polynomial),
        FitModel::GaussianProcess,
    ];

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            FitModel::Curve(m) => m.name(),
            FitModel::GaussianProcess => "gp",
        }
    }

    /// The model of a name, `None` if unknown.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Coefficients `p` in the statistics (`DFE = n - p`): a polynomial of
    /// degree `d` has `d + 1`, the Gaussian process its 3 hyperparameters.
    pub fn parameter_count(self, polynomial_degree: usize) -> usize {
        match self {
            FitModel::Curve(m) => m.coefficient_count().unwrap_or(polynomial_degree + 1),
            FitModel::GaussianProcess => gp::HYPERPARAMETERS,
        }
    }

    /// Names of the coefficients, in order, for table headers.
    pub fn coefficient_names(self, polynomial_degree: usize) -> Vec<String> {
        match self {
            FitModel::Curve(CurveModel::Polynomial) => {
                (0..=polynomial_degree).map(|i| format!("c{i}")).collect()
            }
            FitModel::Curve(m) => (1..=m.coefficient_count().unwrap_or(0))
                .map(|i| format!("k{i}"))
                .collect(),
            FitModel::GaussianProcess => ["length_n", "signal_var", "noise_var"].map(String::from).to_vec(),
        }
    }
}

impl fmt::Display for FitModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Settings of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Degree of the polynomial model (`--degree`).
    pub polynomial_degree: usize,
    /// Levenberg-Marquardt settings of the closed-form fits.
    pub lm: LmOptions,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            polynomial_degree: 3,
            lm: LmOptions::default(),
        }
    }
}

/// A fitted closed-form curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFit {
    /// The curve's model.
    pub model: CurveModel,
    /// In `CurveModel::evaluate`'s order (ascending powers for a polynomial).
    pub coefficients: Vec<f64>,
    /// Linearised standard errors, where defined.
    pub standard_errors: Option<Vec<f64>>,
    /// Goodness of fit.
    pub stats: FitStats,
    /// LM iterations of the kept start (0 for the polynomial).
    pub iterations: usize,
    /// Starting points tried (1 for the polynomial).
    pub starts: usize,
}

/// The result of a successful fit.
#[derive(Debug, Clone, PartialEq)]
pub enum Fitted {
    /// A closed-form curve.
    Curve(CurveFit),
    /// A Gaussian process.
    Gp(GpFit),
}

impl Fitted {
    /// Which model was fitted.
    pub fn model(&self) -> FitModel {
        match self {
            Fitted::Curve(c) => FitModel::Curve(c.model),
            Fitted::Gp(_) => FitModel::GaussianProcess,
        }
    }

    /// Goodness of fit.
    pub fn stats(&self) -> &FitStats {
        match self {
            Fitted::Curve(c) => &c.stats,
            Fitted::Gp(g) => &g.stats,
        }
    }

    /// Curve coefficients, or the GP's (length scale N, signal variance,
    /// noise variance), both variances in percent^2.
    pub fn coefficients(&self) -> Vec<f64> {
        match self {
            Fitted::Curve(c) => c.coefficients.clone(),
            Fitted::Gp(g) => g.hyperparameters().to_vec(),
        }
    }

    /// Standard errors of the coefficients, where defined (not for a GP).
    pub fn standard_errors(&self) -> Option<&[f64]> {
        match self {
            Fitted::Curve(c) => c.standard_errors.as_deref(),
            Fitted::Gp(_) => None,
        }
    }

    /// Fitted slip (percent) at a force.
    pub fn predict(&self, force_n: f64) -> f64 {
        match self {
            Fitted::Curve(c) => c.model.evaluate(&c.coefficients, force_n),
            Fitted::Gp(g) => g.predict(force_n),
        }
    }
}

/// Checks a group before any model sees it.
fn check_data(force_n: &[f64], slip_percent: &[f64], parameters: usize) -> Result<(), FitError> {
    if force_n.len() != slip_percent.len() {
        return Err(FitError::LengthMismatch {
            forces: force_n.len(),
            slips: slip_percent.len(),
        });
    }
    if let Some(index) = force_n
        .iter()
        .zip(slip_percent)
        .position(|(f, s)| !(f.is_finite() && s.is_finite()))
    {
        return Err(FitError::NonFinite { index });
    }
    let n = force_n.len();
    if n <= parameters {
        return Err(FitError::TooFewPoints {
            points: n,
            parameters,
        });
    }
    let mut sorted = force_n.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    if sorted.len() == 1 {
        return Err(FitError::AllForcesEqual { force_n: sorted[0] });
    }
    if sorted.len() < parameters {
        return Err(FitError::TooFewDistinctForces {
            distinct: sorted.len(),
            parameters,
        });
    }
    let first = slip_percent[0];
    if slip_percent.iter().all(|s| s.total_cmp(&first).is_eq()) {
        return Err(FitError::AllSlipsEqual { slip_percent: first });
    }
    Ok(())
}

/// Fits `model` to one group of (force N, slip percent) points.
///
/// ```rust
/// use slipnav::fit::{FitError, FitModel, FitOptions, fit};
/// use slipnav::model::CurveModel;
///
/// // Noise-free points of an eq. 15 sigmoid rising from 10 % to 80 % around 10 N.
/// let truth = [80.0, -70.0, 0.5, 10.0];
/// let force: Vec<f64> = (0..=40).map(|i| f64::from(i) * 0.5).collect();
/// let slip: Vec<f64> = force.iter().map(|&f| CurveModel::Sigmoid.evaluate(&truth, f)).collect();
/// let sigmoid = FitModel::Curve(CurveModel::Sigmoid);
/// let fitted = fit(sigmoid, &force, &slip, &FitOptions::default())?;
/// assert!(fitted.stats().r2 > 0.999_999, "{:?}", fitted.stats());
/// assert!((fitted.predict(10.0) - 45.0).abs() < 1e-3);
/// // Four coefficients need more than four points.
/// let few = fit(sigmoid, &force[..4], &slip[..4], &FitOptions::default());
/// assert!(matches!(few, Err(FitError::TooFewPoints { points: 4, parameters: 4 })));
/// # Ok::<(), FitError>(())
/// ```
pub fn fit(
    model: FitModel,
    force_n: &[f64],
    slip_percent: &[f64],
    options: &FitOptions,
) -> Result<Fitted, FitError> {
    if model == FitModel::Curve(CurveModel::Polynomial) && options.polynomial_degree >= MAX_COEFFICIENTS {
        return Err(FitError::DegreeTooHigh {
            degree: options.polynomial_degree,
            max: MAX_COEFFICIENTS - 1,
        });
    }
    let parameters = model.parameter_count(options.polynomial_degree);
    check_data(force_n, slip_percent, parameters)?;
    match model {
        FitModel::Curve(CurveModel::Polynomial) => {
            fit_polynomial(options.polynomial_degree, force_n, slip_percent).map(Fitted::Curve)
        }
        FitModel::Curve(m) => fit_nonlinear(m, force_n, slip_percent, &options.lm).map(Fitted::Curve),
        FitModel::GaussianProcess => Ok(Fitted::Gp(gp::fit_gp(force_n, slip_percent)?)),
    }
}

/// The best of several LM runs.
struct BestOfStarts {
    /// The converged run with the least SSE.
    converged: Option<LmSolution>,
    /// Iterations and SSE of the best run that hit the iteration cap.
    unconverged: Option<(usize, f64)>,
    starts: usize,
}

impl BestOfStarts {
    /// The converged run with the least SSE, unless a run that hit the
    /// iteration cap had already gone lower: a converged run is then a
    /// worse stationary point (e.g. a sigmoid saturated flat over the
    /// data), and keeping it would hide a better fit that was not finished.
    fn into_result(self) -> Result<LmSolution, FitError> {
        match (self.converged, self.unconverged) {
            (Some(sol), Some((_, sse))) if sol.sse <= sse => Ok(sol),
            (Some(sol), None) => Ok(sol),
            (_, Some((iterations, sse))) => Err(FitError::DidNotConverge {
                iterations,
                starts: self.starts,
                sse,
            }),
            (None, None) => Err(FitError::NoUsableStart { starts: self.starts }),
        }
    }
}

/// Levenberg-Marquardt from every start.
fn best_of_starts(
    model: CurveModel,
    x: &[f64],
    y: &[f64],
    starts: &[Vec<f64>],
    options: &LmOptions,
) -> BestOfStarts {
    let mut out = BestOfStarts {
        converged: None,
        unconverged: None,
        starts: starts.len(),
    };
    for start in starts {
        let result = lm::minimize(
            |k, r| {
                for ((ri, &xi), &yi) in r.iter_mut().zip(x).zip(y) {
                    *ri = yi - model.evaluate(k, xi);
                }
            },
            x.len(),
            start,
            options,
        );
        match result {
            Ok(sol) => {
                if out.converged.as_ref().is_none_or(|b| sol.sse < b.sse) {
                    out.converged = Some(sol);
                }
            }
            Err(LmError::DidNotConverge { iterations, sse, .. }) => {
                if out.unconverged.is_none_or(|(_, s)| sse < s) {
                    out.unconverged = Some((iterations, sse));
                }
            }
            // A start outside the model's domain: try the next.
            Err(_) => {}
        }
    }
    out
}

/// Fits a nonlinear model from its data-driven starts. The five-parameter
/// sigmoid also starts from the fitted eq. 15 sigmoid with `k5 = 1`, the
/// point where it equals eq. 15, so it never ends worse than the model it
/// extends.
fn fit_nonlinear(model: CurveModel, x: &[f64], y: &[f64], options: &LmOptions) -> Result<CurveFit, FitError> {
    let mut starts = starting_points(model, x, y);
    if model == CurveModel::FiveParameterSigmoid {
        let sigmoid_starts = starting_points(CurveModel::Sigmoid, x, y);
        if let Ok(sol) = best_of_starts(CurveModel::Sigmoid, x, y, &sigmoid_starts, options).into_result() {
            let mut start = sol.parameters;
            start.push(1.0);
            starts.insert(0, start);
        }
    }
    let runs = best_of_starts(model, x, y, &starts, options);
    let starts_tried = runs.starts;
    let sol = runs.into_result()?;
    let predicted: Vec<f64> = x.iter().map(|&f| model.evaluate(&sol.parameters, f)).collect();
    let stats = FitStats::from_predictions(y, &predicted, sol.parameters.len())?;
    Ok(CurveFit {
        model,
        coefficients: sol.parameters,
        standard_errors: sol.standard_errors,
        stats,
        iterations: sol.iterations,
        starts: starts_tried,
    })
}

/// Linear least squares for `c0 + c1 F + ... + cd F^d`.
fn fit_polynomial(degree: usize, x: &[f64], y: &[f64]) -> Result<CurveFit, FitError> {
    let p = degree + 1;
    let n = x.len();
    let largest = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = if largest > 0.0 { largest } else { 1.0 };
    let exponent = |j: usize| i32::try_from(j).unwrap_or(i32::MAX);
    let vandermonde = DMatrix::from_fn(n, p, |i, j| (x[i] / scale).powi(exponent(j)));
    let svd = vandermonde.clone().svd(true, true);
    let singular = &svd.singular_values;
    let (s_max, s_min) = (singular.max(), singular.min());
    if s_min.is_nan() || s_min <= s_max * 1e-13 {
        return Err(FitError::RankDeficient);
    }
    let scaled = svd
        .solve(&DVector::from_column_slice(y), 0.0)
        .map_err(|_| FitError::RankDeficient)?;
    let coefficients: Vec<f64> = (0..p).map(|j| scaled[j] / scale.powi(exponent(j))).collect();
    let model = CurveModel::Polynomial;
    let predicted: Vec<f64> = x.iter().map(|&f| model.evaluate(&coefficients, f)).collect();
    let stats = FitStats::from_predictions(y, &predicted, p)?;
    let standard_errors = lm::standard_errors(&vandermonde, stats.sse)
        .map(|se| (0..p).map(|j| se[j] / scale.powi(exponent(j))).collect());
    Ok(CurveFit {
        model,
        coefficients,
        standard_errors,
        stats,
        iterations: 0,
        starts: 1,
    })
}

#[cfg(test)]
mod tests;
