//! Goodness-of-fit statistics of MODEL.md section 7 (the paper's Table 1
//! and Table 5): SSE, `R^2 = 1 - SSE/SST`, `DFE = n - p`,
//! adjusted `R^2 = 1 - (SSE/DFE) / (SST/(n-1))`, `RMSE = sqrt(SSE/DFE)`.

use thiserror::Error;

/// The statistics of one fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitStats {
    /// Points fitted.
    pub n: usize,
    /// Coefficients (or hyperparameters) of the model, `p`.
    pub parameters: usize,
    /// Sum of squared residuals.
    pub sse: f64,
    /// Total sum of squares about the mean.
    pub sst: f64,
    /// `R^2 = 1 - SSE/SST`.
    pub r2: f64,
    /// Degrees of freedom of the error, `n - p`.
    pub dfe: usize,
    /// Adjusted `R^2 = 1 - (SSE/DFE) / (SST/(n-1))`.
    pub adj_r2: f64,
    /// `RMSE = sqrt(SSE/DFE)`.
    pub rmse: f64,
}

/// Why the statistics are undefined.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StatsError {
    /// Observations and predictions of different lengths.
    #[error("{observed} observations but {predicted} predictions")]
    LengthMismatch {
        /// Observations given.
        observed: usize,
        /// Predictions given.
        predicted: usize,
    },
    /// `n <= p`: no degree of freedom is left.
    #[error("{n} points leave no degrees of freedom for {parameters} coefficients (need at least {})", parameters + 1)]
    NoDegreesOfFreedom {
        /// Points.
        n: usize,
        /// Coefficients of the model.
        parameters: usize,
    },
    /// `SST = 0`.
    #[error("all slip values are equal, so R^2 is undefined")]
    ZeroTotalVariance,
    /// A value that is not finite.
    #[error("a prediction or observation is not finite")]
    NonFinite,
}

impl FitStats {
    /// Statistics of `predicted` against `observed` for a model with
    /// `parameters` coefficients.
    ///
    /// ```rust
    /// use slipnav::fit::FitStats;
    ///
    /// // The line 2.2 + 0.6 x through x = 1..5, y = 2 4 5 4 5.
    /// let observed = [2.0, 4.0, 5.0, 4.0, 5.0];
    /// let predicted = [2.8, 3.4, 4.0, 4.6, 5.2];
    /// let s = FitStats::from_predictions(&observed, &predicted, 2)?;
    /// assert!((s.sse - 2.4).abs() < 1e-12 && (s.r2 - 0.6).abs() < 1e-12);
    /// assert_eq!(s.dfe, 3);
    /// assert!((s.rmse - 0.8f64.sqrt()).abs() < 1e-12);
    /// // Predictions must pair with observations.
    /// assert!(FitStats::from_predictions(&observed, &predicted[..4], 2).is_err());
    /// # Ok::<(), slipnav::fit::stats::StatsError>(())
    /// ```
    pub fn from_predictions(
        observed: &[f64],
        predicted: &[f64],
        parameters: usize,
    ) -> Result<Self, StatsError> {
        let n = observed.len();
        if predicted.len() != n {
            return Err(StatsError::LengthMismatch {
                observed: n,
                predicted: predicted.len(),
            });
        }
        if n <= parameters || n < 2 {
            return Err(StatsError::NoDegreesOfFreedom { n, parameters });
        }
        if observed.iter().chain(predicted).any(|v| !v.is_finite()) {
            return Err(StatsError::NonFinite);
        }
        let mean = observed.iter().sum::<f64>() / n as f64;
        let sst: f64 = observed.iter().map(|y| (y - mean).powi(2)).sum();
        if sst <= 0.0 {
            return Err(StatsError::ZeroTotalVariance);
        }
        let sse: f64 = observed.iter().zip(predicted).map(|(y, f)| (y - f).powi(2)).sum();
        let dfe = n - parameters;
        Ok(Self {
            n,
            parameters,
            sse,
            sst,
            r2: 1.0 - sse / sst,
            dfe,
            adj_r2: 1.0 - (sse / dfe as f64) / (sst / (n - 1) as f64),
            rmse: (sse / dfe as f64).sqrt(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_a_five_point_line_by_hand() {
        // x = 1..5, y = 2 4 5 4 5. Least-squares line: xbar = 3, ybar = 4,
        // Sxy = (-2)(-2) + (-1)(0) + 0(1) + 1(0) + 2(1) = 6, Sxx = 10,
        // b = 0.6, a = 4 - 0.6*3 = 2.2; fitted 2.8 3.4 4.0 4.6 5.2.
        // Residuals -0.8 0.6 1.0 -0.6 -0.2: SSE = .64+.36+1+.36+.04 = 2.4.
        // SST = 4+0+1+0+1 = 6; R^2 = 1 - 2.4/6 = 0.6; DFE = 5 - 2 = 3;
        // adj R^2 = 1 - (2.4/3)/(6/4) = 1 - 0.8/1.5 = 0.466667;
        // RMSE = sqrt(2.4/3) = sqrt(0.8) = 0.894427.
        let s =
            FitStats::from_predictions(&[2.0, 4.0, 5.0, 4.0, 5.0], &[2.8, 3.4, 4.0, 4.6, 5.2], 2).unwrap();
        assert_eq!((s.n, s.parameters, s.dfe), (5, 2, 3));
        assert!((s.sse - 2.4).abs() < 1e-12);
        assert!((s.sst - 6.0).abs() < 1e-12);
        assert!((s.r2 - 0.6).abs() < 1e-12);
        assert!((s.adj_r2 - 0.466_667).abs() < 1e-6, "{}", s.adj_r2);
        assert!((s.rmse - 0.894_427).abs() < 1e-6, "{}", s.rmse);
    }

    #[test]
    fn undefined_statistics_are_errors() {
        assert_eq!(
            FitStats::from_predictions(&[1.0, 2.0], &[1.0], 1),
            Err(StatsError::LengthMismatch {
                observed: 2,
                predicted: 1
            })
        );
        // 4 points, 4 coefficients: DFE would be 0.
        assert_eq!(
            FitStats::from_predictions(&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0, 3.0, 4.0], 4),
            Err(StatsError::NoDegreesOfFreedom { n: 4, parameters: 4 })
        );
        assert_eq!(
            FitStats::from_predictions(&[3.0, 3.0, 3.0], &[3.0, 3.0, 3.0], 1),
            Err(StatsError::ZeroTotalVariance)
        );
        assert_eq!(
            FitStats::from_predictions(&[1.0, 2.0, 3.0], &[1.0, f64::NAN, 3.0], 1),
            Err(StatsError::NonFinite)
        );
    }
}
