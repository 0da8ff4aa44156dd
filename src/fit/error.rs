//! Why a group of test-bed points was not fitted: one error for every
//! model, the Gaussian process's included.

use super::stats::StatsError;
use thiserror::Error;

/// Why a group was not fitted.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// Forces and slips of different lengths.
    #[error("{forces} forces but {slips} slip values")]
    LengthMismatch {
        /// Forces given.
        forces: usize,
        /// Slip values given.
        slips: usize,
    },
    /// A point that is not a finite number.
    #[error("point {index} is not a finite number")]
    NonFinite {
        /// Which point, from 0.
        index: usize,
    },
    /// Fewer points than coefficients plus one.
    #[error("{points} points for {parameters} coefficients (need at least {})", parameters + 1)]
    TooFewPoints {
        /// Points given.
        points: usize,
        /// Coefficients of the model.
        parameters: usize,
    },
    /// One force only: slip is not a function of it.
    #[error("all traction forces are equal ({force_n} N): slip cannot be fitted as a function of force")]
    AllForcesEqual {
        /// The force, N.
        force_n: f64,
    },
    /// Fewer distinct forces than coefficients.
    #[error("only {distinct} distinct traction forces for {parameters} coefficients")]
    TooFewDistinctForces {
        /// Distinct forces given.
        distinct: usize,
        /// Coefficients of the model.
        parameters: usize,
    },
    /// One slip value only: `R^2` is undefined.
    #[error("all slip values are equal ({slip_percent} %): R^2 is undefined")]
    AllSlipsEqual {
        /// The slip, percent.
        slip_percent: f64,
    },
    /// A polynomial degree a curve cannot hold.
    #[error("polynomial degree {degree} is above {max}, the most a curve can hold")]
    DegreeTooHigh {
        /// Degree asked for.
        degree: usize,
        /// Largest degree.
        max: usize,
    },
    /// Levenberg-Marquardt was still improving at its iteration bound.
    #[error(
        "did not converge: the best of {starts} starting points (SSE {sse:.4}) was still improving after {iterations} iterations"
    )]
    DidNotConverge {
        /// Iterations of the best start.
        iterations: usize,
        /// Starting points tried.
        starts: usize,
        /// Sum of squared residuals of the best start.
        sse: f64,
    },
    /// No starting point gave finite residuals.
    #[error("none of {starts} starting points gave finite residuals")]
    NoUsableStart {
        /// Starting points tried.
        starts: usize,
    },
    /// The polynomial's normal equations have no unique solution.
    #[error("polynomial least squares is rank deficient")]
    RankDeficient,
    /// The Gaussian process could not be fitted.
    #[error("Gaussian process: {0}")]
    Gp(#[from] GpError),
    /// The statistics are undefined.
    #[error("{0}")]
    Stats(#[from] StatsError),
}

/// Why a Gaussian process could not be fitted.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GpError {
    /// No hyperparameters tried gave a positive definite kernel matrix.
    #[error("the kernel matrix is not positive definite for any hyperparameters tried")]
    NotPositiveDefinite,
}
