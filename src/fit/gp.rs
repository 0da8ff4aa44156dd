//! Gaussian-process regression of slip on traction force (the paper's
//! Appendix A comparison, Table 5): constant mean (the sample mean) plus a
//! squared-exponential kernel `k(a, b) = sf2 exp(-(a - b)^2 / (2 l^2))` and
//! noise `sn2`. The hyperparameters `(l, sf2, sn2)` maximise the log
//! marginal likelihood
//! `-1/2 y^T K^-1 y - 1/2 log|K| - m/2 log(2 pi)` (Rasmussen & Williams
//! eq. 2.30), found by a grid over the log-hyperparameters and then a
//! bounded coordinate search. Written here on nalgebra (a Cholesky per
//! candidate) rather than with `friedrich`, which would add a gradient
//! optimiser this bounded search does not need.
//!
//! Cost control, stated: the search conditions on at most
//! `SEARCH_POINTS` points and the final model on at most `MODEL_POINTS`,
//! each an even spread over the force-sorted data; the statistics are
//! always over every point. The GP is not a closed-form curve, so it
//! cannot be written into a profile. Statistics take `p = 3`, the number
//! of hyperparameters, as the paper reports adjusted R^2 for it.

use super::error::{FitError, GpError};
use super::stats::FitStats;
use nalgebra::{DMatrix, DVector};

/// Hyperparameters counted as the GP's `p`.
pub const HYPERPARAMETERS: usize = 3;
/// Most points the hyperparameter search conditions on.
pub const SEARCH_POINTS: usize = 80;
/// Most points the final model conditions on.
pub const MODEL_POINTS: usize = 400;
/// Grid sizes over log length scale, log signal variance, log noise variance.
const GRID: [usize; 3] = [7, 4, 6];
/// Coordinate-search rounds after the grid (each tries +-step per axis).
const SEARCH_ROUNDS: usize = 60;
/// The search stops when every step in log space is below this.
const MIN_LOG_STEP: f64 = 1e-2;

/// A fitted Gaussian process.
#[derive(Debug, Clone, PartialEq)]
pub struct GpFit {
    /// Length scale of the squared-exponential kernel, N.
    pub length_scale_n: f64,
    /// Signal variance, percent^2.
    pub signal_variance: f64,
    /// Noise variance, percent^2.
    pub noise_variance: f64,
    /// Constant prior mean, percent.
    pub mean_percent: f64,
    /// Log marginal likelihood on the search points at the optimum.
    pub log_marginal_likelihood: f64,
    /// Points the final model conditions on.
    pub points_used: usize,
    /// Goodness of fit.
    pub stats: FitStats,
    train_force_n: Vec<f64>,
    alpha: Vec<f64>,
}

impl GpFit {
    /// `(length scale N, signal variance, noise variance)`.
    pub fn hyperparameters(&self) -> [f64; 3] {
        [self.length_scale_n, self.signal_variance, self.noise_variance]
    }

    /// Posterior mean slip (percent) at a force.
    pub fn predict(&self, force_n: f64) -> f64 {
        posterior_mean(
            &self.train_force_n,
            &self.alpha,
            self.hyperparameters(),
            self.mean_percent,
            force_n,
        )
    }
}

/// `mean + sum_i alpha_i k(F, x_i)`.
fn posterior_mean(train: &[f64], alpha: &[f64], [l, sf2, _]: [f64; 3], mean: f64, force_n: f64) -> f64 {
    let inv = 1.0 / (2.0 * l * l);
    mean + train
        .iter()
        .zip(alpha)
        .map(|(x, a)| a * sf2 * (-(force_n - x).powi(2) * inv).exp())
        .sum::<f64>()
}

/// Indices of at most `m` points spread evenly over the data sorted by force.
fn spread(x: &[f64], m: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let n = order.len();
    if n <= m || m < 2 {
        return order;
    }
    (0..m)
        .map(|i| order[(i * (n - 1) + (m - 1) / 2) / (m - 1)])
        .collect()
}

/// Cholesky of `K + sn2 I` on points `x`.
fn kernel_cholesky(x: &[f64], [l, sf2, sn2]: [f64; 3]) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let inv = 1.0 / (2.0 * l * l);
    let m = x.len();
    let k = DMatrix::from_fn(m, m, |i, j| {
        sf2 * (-(x[i] - x[j]).powi(2) * inv).exp() + if i == j { sn2 } else { 0.0 }
    });
    k.cholesky()
}

/// Log marginal likelihood of centred targets `y` at hyperparameters.
fn log_marginal_likelihood(x: &[f64], y: &DVector<f64>, theta: [f64; 3]) -> Option<f64> {
    let chol = kernel_cholesky(x, theta)?;
    let alpha = chol.solve(y);
    let l = chol.l_dirty();
    let log_det_half: f64 = (0..x.len()).map(|i| l[(i, i)].ln()).sum();
    let value =
        -0.5 * y.dot(&alpha) - log_det_half - 0.5 * x.len() as f64 * (2.0 * std::f64::consts::PI).ln();
    value.is_finite().then_some(value)
}

/// Fits a GP to (force N, slip percent) points; the caller has checked
/// the data (finite, enough points, not all forces or slips equal).
///
/// ```rust
/// use slipnav::fit::gp::fit_gp;
///
/// // A smooth rise of slip with force, sampled every 2 N.
/// let force: Vec<f64> = (0..=15).map(|i| 2.0 * f64::from(i)).collect();
/// let slip: Vec<f64> = force.iter().map(|f| 20.0 + 30.0 * (f / 10.0).tanh()).collect();
/// let gp = fit_gp(&force, &slip)?;
/// assert_eq!(gp.points_used, force.len());
/// assert!(gp.stats.r2 > 0.99, "{:?}", gp.stats);
/// // Between two samples the posterior mean follows the curve.
/// assert!((gp.predict(11.0) - (20.0 + 30.0 * 1.1f64.tanh())).abs() < 1.0);
/// # Ok::<(), slipnav::fit::FitError>(())
/// ```
pub fn fit_gp(x: &[f64], y: &[f64]) -> Result<GpFit, FitError> {
    let n = x.len();
    let mean = y.iter().sum::<f64>() / n as f64;
    let variance = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).max(f64::MIN_POSITIVE);
    let (x_lo, x_hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
        (a.min(v), b.max(v))
    });
    let span = (x_hi - x_lo).max(f64::MIN_POSITIVE);
    // Bounds in natural log: length scale span/100 .. 2 span, signal
    // variance var/100 .. 100 var, noise variance var*1e-6 .. var.
    let lo = [
        (span / 100.0).ln(),
        (variance / 100.0).ln(),
        (variance * 1e-6).ln(),
    ];
    let hi = [(2.0 * span).ln(), (variance * 100.0).ln(), variance.ln()];
    let natural = |t: [f64; 3]| [t[0].exp(), t[1].exp(), t[2].exp()];

    let search = spread(x, SEARCH_POINTS);
    let sx: Vec<f64> = search.iter().map(|&i| x[i]).collect();
    let sy = DVector::from_iterator(search.len(), search.iter().map(|&i| y[i] - mean));
    let score = |t: [f64; 3]| log_marginal_likelihood(&sx, &sy, natural(t));

    let axis = |d: usize, i: usize| lo[d] + (hi[d] - lo[d]) * i as f64 / (GRID[d] - 1) as f64;
    let mut best: Option<([f64; 3], f64)> = None;
    for i in 0..GRID[0] {
        for j in 0..GRID[1] {
            for k in 0..GRID[2] {
                let t = [axis(0, i), axis(1, j), axis(2, k)];
                if let Some(v) = score(t)
                    && best.is_none_or(|(_, b)| v > b)
                {
                    best = Some((t, v));
                }
            }
        }
    }
    let Some((mut theta, mut value)) = best else {
        return Err(GpError::NotPositiveDefinite.into());
    };
    let mut step: [f64; 3] = std::array::from_fn(|d| 0.5 * (hi[d] - lo[d]) / (GRID[d] - 1) as f64);
    for _ in 0..SEARCH_ROUNDS {
        if step.iter().all(|&s| s < MIN_LOG_STEP) {
            break;
        }
        let mut moved = false;
        for d in 0..3 {
            for direction in [1.0, -1.0] {
                let mut t = theta;
                t[d] = (t[d] + direction * step[d]).clamp(lo[d], hi[d]);
                if let Some(v) = score(t)
                    && v > value
                {
                    (theta, value, moved) = (t, v, true);
                }
            }
        }
        if !moved {
            step = step.map(|s| 0.5 * s);
        }
    }

    let hyper = natural(theta);
    let model = spread(x, MODEL_POINTS);
    let mx: Vec<f64> = model.iter().map(|&i| x[i]).collect();
    let my = DVector::from_iterator(model.len(), model.iter().map(|&i| y[i] - mean));
    let chol = kernel_cholesky(&mx, hyper).ok_or(GpError::NotPositiveDefinite)?;
    let alpha: Vec<f64> = chol.solve(&my).iter().copied().collect();
    let predicted: Vec<f64> = x
        .iter()
        .map(|&f| posterior_mean(&mx, &alpha, hyper, mean, f))
        .collect();
    let stats = FitStats::from_predictions(y, &predicted, HYPERPARAMETERS)?;
    Ok(GpFit {
        length_scale_n: hyper[0],
        signal_variance: hyper[1],
        noise_variance: hyper[2],
        mean_percent: mean,
        log_marginal_likelihood: value,
        points_used: mx.len(),
        stats,
        train_force_n: mx,
        alpha,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_picks_evenly_over_the_sorted_forces() {
        let x = [5.0, 0.0, 4.0, 1.0, 3.0, 2.0];
        // Sorted order of indices: 1 3 5 4 2 0 (forces 0..5). m = 3:
        // positions (0*5+1)/2 = 0, (5+1)/2 = 3, (10+1)/2 = 5 -> 1, 4, 0.
        assert_eq!(spread(&x, 3), vec![1, 4, 0]);
        assert_eq!(spread(&x, 10).len(), 6);
    }

    #[test]
    fn log_marginal_likelihood_of_one_point_by_hand() {
        // One point, y = 2, K = sf2 + sn2 = 3 + 1 = 4:
        // -1/2 * 4/4 - 1/2 ln 4 - 1/2 ln(2 pi) = -0.5 - 0.693147 - 0.918939 = -2.112086.
        let v = log_marginal_likelihood(&[0.0], &DVector::from_vec(vec![2.0]), [1.0, 3.0, 1.0]).unwrap();
        assert!((v - -2.112_086).abs() < 1e-6, "{v}");
    }

    #[test]
    fn a_smooth_curve_with_noise_is_followed_and_the_noise_is_estimated() {
        // y = 50 + 40 tanh((F - 10)/8) + Gaussian noise of std 2 (variance
        // 4), F = -20..40 at 0.25 N (241 points, under MODEL_POINTS). The
        // posterior mean must stay within 2 % (one noise std) of the curve:
        // it averages the ~20 points within a length scale, std ~0.5, ~0.8
        // at the ends where only one side has neighbours, and the largest
        // of 241 correlated values is about 3 of those. The noise variance
        // must come out between 2 and 8.
        let xs: Vec<f64> = (0..241).map(|i| -20.0 + 0.25 * f64::from(i)).collect();
        let truth = |f: f64| 50.0 + 40.0 * ((f - 10.0) / 8.0).tanh();
        let mut noise = crate::rng::Gaussian::new(7);
        let ys: Vec<f64> = xs
            .iter()
            .map(|&f| truth(f) + 2.0 * noise.next_standard())
            .collect();
        let fit = fit_gp(&xs, &ys).unwrap();
        let worst = xs
            .iter()
            .map(|&f| (fit.predict(f) - truth(f)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2.0, "worst {worst}, {:?}", fit.hyperparameters());
        assert!(
            (2.0..8.0).contains(&fit.noise_variance),
            "{:?}",
            fit.hyperparameters()
        );
        assert!(fit.stats.adj_r2 > 0.98, "{:?}", fit.stats);
        assert_eq!(fit.stats.parameters, 3);
        assert_eq!(fit.points_used, 241);
    }
}
