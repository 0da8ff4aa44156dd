//! Levenberg-Marquardt nonlinear least squares (MODEL.md section 7: the
//! paper fits its curves by Levenberg-Marquardt, section 4.2): minimise
//! `SSE(k) = sum_i r_i(k)^2` over a handful of coefficients `k`.
//!
//! Written here on nalgebra rather than taken from the `levenberg-marquardt`
//! crate (which would build against the same nalgebra 0.34), because:
//! - the Jacobian is numerical either way: the curve formulas live only in
//!   `CurveModel::evaluate`, and re-deriving them analytically here would
//!   duplicate them;
//! - trial steps that leave the model's domain (a Hill half-effect force
//!   below zero, `exp` overflowing in a far-off sigmoid start) give
//!   non-finite residuals; here they are a rejected step and more damping,
//!   while the crate reports NaN/inf as a numerical failure of the run;
//! - at most 10 coefficients, so the damped normal equations are a 10 x 10
//!   Cholesky solve, and the iteration cap and the typed outcome are ours.
//!
//! The method is Marquardt's (damping scaled by the diagonal of `J^T J`, so
//! the step does not depend on the coefficients' units) with Nielsen's
//! damping update. Every loop is bounded: `max_iterations` outer steps,
//! `MAX_DAMPING_TRIES` damping increases per step.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// Damping increases tried per iteration before concluding that no step
/// lowers the SSE (damping then has grown by at least 2^40).
const MAX_DAMPING_TRIES: usize = 40;
/// Initial damping, relative to the diagonal of `J^T J`.
const INITIAL_DAMPING: f64 = 1e-3;
/// Relative central-difference step: about the cube root of the machine
/// epsilon, the optimum for central differences.
const DIFF_STEP: f64 = 6e-6;
/// Coefficients smaller than this take an absolute difference step of
/// `DIFF_STEP * DIFF_FLOOR`.
const DIFF_FLOOR: f64 = 1e-2;

/// Stopping rules and the iteration cap.
///
/// The tolerances are MATLAB `fit`'s defaults (TolFun = TolX = 1e-6; the
/// paper fitted with MATLAB). The cap is above MATLAB's 400 because curves
/// whose data show only one flank of a sigmoid (Table 2's -0.05 /s curve, label -5,
/// centre ~100 N outside the data) have their least SSE only as the
/// coefficients run off to infinity, and LM needs some hundreds of
/// iterations to crawl far enough along that valley for the gain per step
/// to drop below 1e-6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    /// Most outer iterations (each one Jacobian).
    pub max_iterations: usize,
    /// Converged when an accepted step lowers the SSE by less than this
    /// fraction (MINPACK's `ftol`, MATLAB's TolFun).
    pub ftol: f64,
    /// Converged when an accepted step is shorter than this fraction of the
    /// coefficient vector (MINPACK's `xtol`, MATLAB's TolX).
    pub xtol: f64,
    /// Converged when the residual is this close to orthogonal to every
    /// Jacobian column (MINPACK's `gtol`, cosine of the angle).
    pub gtol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            ftol: 1e-6,
            xtol: 1e-6,
            gtol: 1e-10,
        }
    }
}

/// Why the iteration stopped (all count as converged).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The last accepted step lowered the SSE by less than `ftol`.
    SmallDecrease,
    /// The last accepted step was shorter than `xtol`.
    SmallStep,
    /// The gradient vanished to within `gtol`.
    SmallGradient,
    /// The residuals are exactly zero.
    ZeroResidual,
    /// No step of any damping lowers the SSE: a minimum to within rounding.
    NoDecreasePossible,
}

/// A converged minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct LmSolution {
    /// The minimising coefficients.
    pub parameters: Vec<f64>,
    /// Sum of squared residuals there.
    pub sse: f64,
    /// Outer iterations used.
    pub iterations: usize,
    /// Which criterion stopped the iteration.
    pub termination: Termination,
    /// Standard errors `sqrt(diag(s^2 (J^T J)^-1))`, `s^2 = SSE / (n - p)`,
    /// at the solution; `None` where `J^T J` is singular or `n == p`.
    pub standard_errors: Option<Vec<f64>>,
}

/// Why a minimisation gave no answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LmError {
    /// An empty starting point.
    #[error("no coefficients to fit")]
    NoParameters,
    /// Fewer residuals than coefficients.
    #[error("{residuals} residuals cannot determine {parameters} coefficients")]
    TooFewResiduals {
        /// Residuals given.
        residuals: usize,
        /// Coefficients to fit.
        parameters: usize,
    },
    /// Residuals at the starting point that are not finite.
    #[error("the residuals at the starting point are not finite")]
    NonFiniteStart,
    /// A Jacobian that is not finite.
    #[error("the Jacobian is not finite at iteration {iteration}")]
    NonFiniteJacobian {
        /// The iteration.
        iteration: usize,
    },
    /// Still improving at the iteration bound.
    #[error("did not converge in {iterations} iterations (SSE {sse:.6})")]
    DidNotConverge {
        /// Iterations used.
        iterations: usize,
        /// Sum of squared residuals of the last iterate.
        sse: f64,
        /// The last iterate.
        parameters: Vec<f64>,
    },
}

/// Central-difference Jacobian of `residuals` at `x` into `jac` (n x p).
/// Returns false if any entry is not finite.
fn jacobian<F>(residuals: &mut F, x: &DVector<f64>, jac: &mut DMatrix<f64>, scratch: &mut Scratch) -> bool
where
    F: FnMut(&[f64], &mut [f64]),
{
    let p = x.len();
    for j in 0..p {
        let h = DIFF_STEP * x[j].abs().max(DIFF_FLOOR);
        scratch.x.copy_from(x);
        scratch.x[j] = x[j] + h;
        residuals(scratch.x.as_slice(), scratch.plus.as_mut_slice());
        scratch.x[j] = x[j] - h;
        residuals(scratch.x.as_slice(), scratch.minus.as_mut_slice());
        // The actual spacing, which rounding may make differ from 2h.
        let spacing = (x[j] + h) - (x[j] - h);
        let mut column = jac.column_mut(j);
        for i in 0..column.len() {
            column[i] = (scratch.plus[i] - scratch.minus[i]) / spacing;
        }
    }
    jac.iter().all(|v| v.is_finite())
}

/// Buffers reused across iterations.
struct Scratch {
    x: DVector<f64>,
    plus: DVector<f64>,
    minus: DVector<f64>,
}

/// Standard errors `sqrt(diag(s^2 (J^T J)^-1))`, `s^2 = SSE / (n - p)`, from
/// the Jacobian at a solution; `None` where undefined.
pub(crate) fn standard_errors(jac: &DMatrix<f64>, sse: f64) -> Option<Vec<f64>> {
    let (n, p) = jac.shape();
    if n <= p {
        return None;
    }
    let s2 = sse / (n - p) as f64;
    let inverse = jac.tr_mul(jac).cholesky()?.inverse();
    let errors: Vec<f64> = (0..p).map(|j| (s2 * inverse[(j, j)]).sqrt()).collect();
    errors.iter().all(|e| e.is_finite()).then_some(errors)
}

/// Minimises `sum r_i^2` where `residuals(k, r)` writes the
/// `residual_count` residuals at coefficients `k`, starting at `start`.
///
/// ```rust
/// use slipnav::fit::lm::{LmError, LmOptions, minimize};
///
/// // y = 3 exp(-0.5 x), no noise, from a start a factor 2 off in both.
/// let xs: Vec<f64> = (0..10).map(f64::from).collect();
/// let ys: Vec<f64> = xs.iter().map(|x| 3.0 * (-0.5 * x).exp()).collect();
/// let residuals = |k: &[f64], r: &mut [f64]| {
///     for (i, r) in r.iter_mut().enumerate() {
///         *r = ys[i] - k[0] * (-k[1] * xs[i]).exp();
///     }
/// };
/// let sol = minimize(residuals, xs.len(), &[1.5, 1.0], &LmOptions::default())?;
/// assert!((sol.parameters[0] - 3.0).abs() < 1e-6 && (sol.parameters[1] - 0.5).abs() < 1e-6);
/// assert!(sol.sse < 1e-12);
/// // Fewer residuals than coefficients cannot be minimised.
/// let under = minimize(|_: &[f64], _: &mut [f64]| {}, 1, &[1.0, 2.0], &LmOptions::default());
/// assert!(matches!(under, Err(LmError::TooFewResiduals { .. })));
/// # Ok::<(), LmError>(())
/// ```
pub fn minimize<F>(
    mut residuals: F,
    residual_count: usize,
    start: &[f64],
    options: &LmOptions,
) -> Result<LmSolution, LmError>
where
    F: FnMut(&[f64], &mut [f64]),
{
    let p = start.len();
    let n = residual_count;
    if p == 0 {
        return Err(LmError::NoParameters);
    }
    if n < p {
        return Err(LmError::TooFewResiduals {
            residuals: n,
            parameters: p,
        });
    }
    let mut x = DVector::from_column_slice(start);
    let mut r = DVector::zeros(n);
    residuals(x.as_slice(), r.as_mut_slice());
    let mut sse = r.norm_squared();
    if !sse.is_finite() || x.iter().any(|v| !v.is_finite()) {
        return Err(LmError::NonFiniteStart);
    }
    let mut scratch = Scratch {
        x: DVector::zeros(p),
        plus: DVector::zeros(n),
        minus: DVector::zeros(n),
    };
    let mut jac = DMatrix::zeros(n, p);
    let mut x_trial = DVector::zeros(p);
    let mut r_trial = DVector::zeros(n);
    let mut lambda = INITIAL_DAMPING;
    let mut nu = 2.0;
    let finish = |termination, x: &DVector<f64>, sse, iterations, jac: &DMatrix<f64>| LmSolution {
        parameters: x.iter().copied().collect(),
        sse,
        iterations,
        termination,
        standard_errors: standard_errors(jac, sse),
    };

    for iteration in 1..=options.max_iterations {
        if !jacobian(&mut residuals, &x, &mut jac, &mut scratch) {
            return Err(LmError::NonFiniteJacobian { iteration });
        }
        if sse == 0.0 {
            return Ok(finish(Termination::ZeroResidual, &x, sse, iteration, &jac));
        }
        let a = jac.tr_mul(&jac);
        let g = jac.tr_mul(&r);
        // Largest cosine between the residual and a Jacobian column.
        let r_norm = sse.sqrt();
        let cosine = (0..p)
            .filter(|&j| a[(j, j)] > 0.0)
            .map(|j| g[j].abs() / (a[(j, j)].sqrt() * r_norm))
            .fold(0.0, f64::max);
        if cosine <= options.gtol {
            return Ok(finish(Termination::SmallGradient, &x, sse, iteration, &jac));
        }
        // Marquardt scaling; a zero column (a coefficient the data do not
        // see) gets a floor so the damped matrix stays positive definite.
        let max_diag = (0..p).map(|j| a[(j, j)]).fold(0.0, f64::max);
        let floor = (max_diag * 1e-12).max(f64::MIN_POSITIVE);
        let diag: Vec<f64> = (0..p).map(|j| a[(j, j)].max(floor)).collect();

        let mut accepted = None;
        for _ in 0..MAX_DAMPING_TRIES {
            let mut m = a.clone();
            for (j, d) in diag.iter().enumerate() {
                m[(j, j)] += lambda * d;
            }
            let Some(cholesky) = m.cholesky() else {
                lambda *= nu;
                nu *= 2.0;
                continue;
            };
            let delta = cholesky.solve(&(-&g));
            x_trial.copy_from(&x);
            x_trial += &delta;
            residuals(x_trial.as_slice(), r_trial.as_mut_slice());
            let sse_trial = r_trial.norm_squared();
            if sse_trial.is_finite() && sse_trial < sse {
                // Predicted decrease of the linearised model: -d.g + lambda d.D.d.
                let damped: f64 = delta.iter().zip(&diag).map(|(d, w)| lambda * w * d * d).sum();
                let predicted = -delta.dot(&g) + damped;
                let rho = if predicted > 0.0 {
                    (sse - sse_trial) / predicted
                } else {
                    1.0
                };
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                accepted = Some((sse_trial, delta.norm()));
                break;
            }
            lambda *= nu;
            nu *= 2.0;
        }
        let Some((sse_new, step)) = accepted else {
            return Ok(finish(Termination::NoDecreasePossible, &x, sse, iteration, &jac));
        };
        let decrease = (sse - sse_new) / sse;
        let x_norm = x.norm();
        std::mem::swap(&mut x, &mut x_trial);
        std::mem::swap(&mut r, &mut r_trial);
        sse = sse_new;
        let termination = if decrease <= options.ftol {
            Some(Termination::SmallDecrease)
        } else if step <= options.xtol * (x_norm + options.xtol) {
            Some(Termination::SmallStep)
        } else {
            None
        };
        if let Some(termination) = termination {
            // The errors belong at the accepted point: one more Jacobian.
            if !jacobian(&mut residuals, &x, &mut jac, &mut scratch) {
                return Err(LmError::NonFiniteJacobian { iteration });
            }
            return Ok(finish(termination, &x, sse, iteration, &jac));
        }
    }
    Err(LmError::DidNotConverge {
        iterations: options.max_iterations,
        sse,
        parameters: x.iter().copied().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_decay_exactly() {
        // y = 3 exp(-0.5 x) at x = 0..9, no noise: the minimum is SSE 0 at
        // (3, 0.5), reached from a start a factor 2 off in both.
        let xs: Vec<f64> = (0..10).map(f64::from).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 3.0 * (-0.5 * x).exp()).collect();
        let sol = minimize(
            |k, r| {
                for i in 0..xs.len() {
                    r[i] = ys[i] - k[0] * (-k[1] * xs[i]).exp();
                }
            },
            xs.len(),
            &[1.5, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!((sol.parameters[0] - 3.0).abs() < 1e-6, "{sol:?}");
        assert!((sol.parameters[1] - 0.5).abs() < 1e-6, "{sol:?}");
        assert!(sol.sse < 1e-12);
    }

    #[test]
    fn linear_fit_matches_the_normal_equations_and_its_standard_errors() {
        // The 5-point line of stats.rs: x = 1..5, y = 2 4 5 4 5 gives
        // b = Sxy/Sxx = 6/10 = 0.6, a = 4 - 0.6*3 = 2.2, SSE = 2.4.
        // s^2 = 2.4/3 = 0.8; (X^T X)^-1 = [[55, -15], [-15, 5]] / 50, so
        // SE(a) = sqrt(0.8 * 1.1) = 0.938083, SE(b) = sqrt(0.8 * 0.1) = 0.282843.
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        let ys = [2.0, 4.0, 5.0, 4.0, 5.0];
        let sol = minimize(
            |k, r| {
                for i in 0..5 {
                    r[i] = ys[i] - (k[0] + k[1] * xs[i]);
                }
            },
            5,
            &[0.0, 0.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!((sol.parameters[0] - 2.2).abs() < 1e-6, "{sol:?}");
        assert!((sol.parameters[1] - 0.6).abs() < 1e-6, "{sol:?}");
        assert!((sol.sse - 2.4).abs() < 1e-9);
        let se = sol.standard_errors.unwrap();
        assert!((se[0] - 0.938083).abs() < 1e-5, "{se:?}");
        assert!((se[1] - 0.282843).abs() < 1e-5, "{se:?}");
    }

    #[test]
    fn running_out_of_iterations_is_a_did_not_converge_error() {
        // Rosenbrock as least squares, r = (10 (y - x^2), 1 - x), from the
        // classic start (-1.2, 1): two iterations are far too few.
        let options = LmOptions {
            max_iterations: 2,
            ..LmOptions::default()
        };
        let result = minimize(
            |k, r| {
                r[0] = 10.0 * (k[1] - k[0] * k[0]);
                r[1] = 1.0 - k[0];
            },
            2,
            &[-1.2, 1.0],
            &options,
        );
        assert!(
            matches!(result, Err(LmError::DidNotConverge { iterations: 2, .. })),
            "{result:?}"
        );
        // With the default cap it converges to (1, 1).
        let sol = minimize(
            |k, r| {
                r[0] = 10.0 * (k[1] - k[0] * k[0]);
                r[1] = 1.0 - k[0];
            },
            2,
            &[-1.2, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!((sol.parameters[0] - 1.0).abs() < 1e-4 && (sol.parameters[1] - 1.0).abs() < 1e-4);
    }

    #[test]
    fn non_finite_trial_steps_are_rejected_not_fatal() {
        // r = y - sqrt(k) x: sqrt of a negative trial k is NaN. From k = 100,
        // r = -8x, dr/dk = -x/20, so the first Gauss-Newton step is
        // -(0.4 * 14)/(0.0025 * 14) = -160, to k = -60; the solver must damp
        // and still reach k = 4 (y = 2x).
        let xs = [1.0, 2.0, 3.0];
        let sol = minimize(
            |k, r| {
                for i in 0..3 {
                    r[i] = 2.0 * xs[i] - k[0].sqrt() * xs[i];
                }
            },
            3,
            &[100.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!((sol.parameters[0] - 4.0).abs() < 1e-5, "{sol:?}");
    }

    #[test]
    fn bad_problems_are_typed_errors() {
        let opts = LmOptions::default();
        assert_eq!(minimize(|_, _| {}, 3, &[], &opts), Err(LmError::NoParameters));
        assert_eq!(
            minimize(|_, _| {}, 1, &[1.0, 2.0], &opts),
            Err(LmError::TooFewResiduals {
                residuals: 1,
                parameters: 2
            })
        );
        assert_eq!(
            minimize(|_, r| r[0] = f64::NAN, 1, &[1.0], &opts),
            Err(LmError::NonFiniteStart)
        );
    }
}
