//! Slip curves: slip as a function of per-wheel traction force, one curve
//! per slip rate (eq. 15 and the Appendix A models, eq. 17-21), curve sets,
//! the `signed` / `all` curve modes, statistics over the curves that apply,
//! and nearest-curve selection for an observed slip rate (MODEL.md section 3).
//!
//! The sigmoid is eq. 15 exactly. The stored text of the paper available to
//! this project does not include Appendix A, so the other forms are the
//! textbook ones, fixed here (coefficients in this order):
//! - `hill`: `k1 + (k2 - k1) x^k4 / (k3^k4 + x^k4)`, `x = max(F, 0)`
//!   (base, top, half-effect force, Hill exponent)
//! - `boltzmann`: `k2 + (k1 - k2) / (1 + exp((F - k3) / k4))`
//!   (initial value, final value, centre, width)
//! - `five-parameter-sigmoid`: `k1 + k2 / (1 + exp(k3 (F - k4)))^k5`
//!   (eq. 15 with an asymmetry exponent; `k5 = 1` gives eq. 15)
//! - `logistic`: `k1 / (1 + exp(-k2 (F - k3)))`
//! - `polynomial`: `c0 + c1 F + c2 F^2 + ...` (ascending powers)

mod bracket;
mod set;

pub use bracket::RateBracket;
pub use set::{CurveMode, CurveSet, SlipStats};

use std::fmt;
use thiserror::Error;

/// Most coefficients a curve may carry (a polynomial of degree 9).
pub const MAX_COEFFICIENTS: usize = 10;

/// The regression model behind a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveModel {
    /// Eq. 15, `k1 + k2 / (1 + exp(k3 (F - k4)))` (the paper's choice).
    Sigmoid,
    /// Hill (appendix, eq. 17-21).
    Hill,
    /// Boltzmann (appendix, eq. 17-21).
    Boltzmann,
    /// Five-parameter sigmoid (appendix, eq. 17-21).
    FiveParameterSigmoid,
    /// Logistic (appendix, eq. 17-21).
    Logistic,
    /// A polynomial in the traction force.
    Polynomial,
}

impl CurveModel {
    /// Every model.
    pub const ALL: [CurveModel; 6] = [
        CurveModel::Sigmoid,
        CurveModel::Hill,
        CurveModel::Boltzmann,
        CurveModel::FiveParameterSigmoid,
        CurveModel::Logistic,
        CurveModel::Polynomial,
    ];

    /// The name used in profiles and JSON.
    pub fn name(self) -> &'static str {
        match self {
            CurveModel::Sigmoid => "sigmoid",
            CurveModel::Hill => "hill",
            CurveModel::Boltzmann => "boltzmann",
            CurveModel::FiveParameterSigmoid => "five-parameter-sigmoid",
            CurveModel::Logistic => "logistic",
            CurveModel::Polynomial => "polynomial",
        }
    }

    /// Parses a model name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Coefficients the model takes; `None` for a polynomial (any 1..=10).
    pub fn coefficient_count(self) -> Option<usize> {
        match self {
            CurveModel::Sigmoid | CurveModel::Hill | CurveModel::Boltzmann => Some(4),
            CurveModel::FiveParameterSigmoid => Some(5),
            CurveModel::Logistic => Some(3),
            CurveModel::Polynomial => None,
        }
    }

    /// Evaluates the model; `k` has the right length (checked by `Curve::new`).
    #[inline]
    pub fn evaluate(self, k: &[f64], force_n: f64) -> f64 {
        let c = |i: usize| k.get(i).copied().unwrap_or(f64::NAN);
        match self {
            CurveModel::Sigmoid => c(0) + c(1) / (1.0 + (c(2) * (force_n - c(3))).exp()),
            CurveModel::Hill => {
                let x = force_n.max(0.0).powf(c(3));
                let half = c(2).powf(c(3));
                c(0) + (c(1) - c(0)) * x / (half + x)
            }
            CurveModel::Boltzmann => c(1) + (c(0) - c(1)) / (1.0 + ((force_n - c(2)) / c(3)).exp()),
            CurveModel::FiveParameterSigmoid => {
                c(0) + c(1) / (1.0 + (c(2) * (force_n - c(3))).exp()).powf(c(4))
            }
            CurveModel::Logistic => c(0) / (1.0 + (-c(1) * (force_n - c(2))).exp()),
            CurveModel::Polynomial => k.iter().rev().fold(0.0, |acc, &ci| acc * force_n + ci),
        }
    }
}

impl fmt::Display for CurveModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Unit of a curve's raw output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputUnit {
    /// Slip in percent (the paper's curves).
    Percent,
    /// Slip as a ratio in `[0, 1]`.
    Ratio,
}

impl OutputUnit {
    /// The unit's name in a profile.
    pub fn name(self) -> &'static str {
        match self {
            OutputUnit::Percent => "percent",
            OutputUnit::Ratio => "ratio",
        }
    }

    fn to_ratio(self, value: f64) -> f64 {
        match self {
            OutputUnit::Percent => value / 100.0,
            OutputUnit::Ratio => value,
        }
    }
}

/// Why a curve or curve set is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CurveError {
    /// The wrong number of coefficients for the model.
    #[error("curve at slip rate {slip_rate_per_s}: model {model} takes {expected} coefficients, got {found}")]
    CoefficientCount {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Its model.
        model: CurveModel,
        /// Coefficients the model takes.
        expected: usize,
        /// Coefficients given.
        found: usize,
    },
    /// A polynomial with no coefficient or too many.
    #[error(
        "curve at slip rate {slip_rate_per_s}: polynomial takes 1 to {MAX_COEFFICIENTS} coefficients, got {found}"
    )]
    PolynomialDegree {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Coefficients given.
        found: usize,
    },
    /// A coefficient that is not a finite number.
    #[error("curve at slip rate {slip_rate_per_s}: coefficient {index} is not a finite number")]
    NonFiniteCoefficient {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Which coefficient, from 0.
        index: usize,
    },
    /// A slip rate that is zero or not finite.
    #[error("curve slip rate must be finite and non-zero, got {0}")]
    BadSlipRate(f64),
    /// A clamp outside `0 <= lo < hi <= 1`.
    #[error(
        "curve at slip rate {slip_rate_per_s}: clamp [{lo}, {hi}] must satisfy 0 <= lo < hi <= 1 (the positive-slip region; a negative slip would undercut the distance cost)"
    )]
    BadClamp {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Lower end of the clamp.
        lo: f64,
        /// Upper end of the clamp.
        hi: f64,
    },
    /// No curve at all.
    #[error("curve set is empty")]
    Empty,
    /// Two curves at one slip rate.
    #[error("two curves share slip rate {0}")]
    DuplicateSlipRate(f64),
    /// Mode `signed` without curves of one sign ("positive" or "negative").
    #[error(
        "curve mode 'signed' needs curves of both signs of slip rate; this set has none {0}: use curve-mode = \"all\""
    )]
    MissingSign(&'static str),
}

/// One regression curve: slip as a function of per-wheel traction force at
/// one slip rate, with its output unit and validity clamp (as a ratio).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    slip_rate_per_s: f64,
    model: CurveModel,
    coefficients: heapless::Vec<f64, MAX_COEFFICIENTS>,
    output: OutputUnit,
    clamp: [f64; 2],
}

impl Curve {
    /// Validates and builds a curve.
    ///
    /// ```
    /// use slipnav::model::{Curve, CurveError, CurveModel, OutputUnit};
    ///
    /// // Table 2's curve at 0.01 /s (eq. 15, output in percent).
    /// let k = [99.64, -110.6, 0.1409, 13.72];
    /// let c = Curve::new(0.01, CurveModel::Sigmoid, &k, OutputUnit::Percent, [0.0, 1.0])?;
    /// // At F = k4 the sigmoid is k1 + k2 / 2 = 44.34 %.
    /// assert!((c.slip_ratio(13.72) - 0.4434).abs() < 1e-12);
    /// let short = Curve::new(0.01, CurveModel::Sigmoid, &k[..2], OutputUnit::Percent, [0.0, 1.0]);
    /// assert!(matches!(short, Err(CurveError::CoefficientCount { expected: 4, found: 2, .. })));
    /// # Ok::<(), CurveError>(())
    /// ```
    pub fn new(
        slip_rate_per_s: f64,
        model: CurveModel,
        coefficients: &[f64],
        output: OutputUnit,
        clamp: [f64; 2],
    ) -> Result<Self, CurveError> {
        if !slip_rate_per_s.is_finite() || slip_rate_per_s == 0.0 {
            return Err(CurveError::BadSlipRate(slip_rate_per_s));
        }
        match model.coefficient_count() {
            Some(expected) if expected != coefficients.len() => {
                return Err(CurveError::CoefficientCount {
                    slip_rate_per_s,
                    model,
                    expected,
                    found: coefficients.len(),
                });
            }
            None if coefficients.is_empty() || coefficients.len() > MAX_COEFFICIENTS => {
                return Err(CurveError::PolynomialDegree {
                    slip_rate_per_s,
                    found: coefficients.len(),
                });
            }
            _ => {}
        }
        if let Some(index) = coefficients.iter().position(|c| !c.is_finite()) {
            return Err(CurveError::NonFiniteCoefficient {
                slip_rate_per_s,
                index,
            });
        }
        let [lo, hi] = clamp;
        // Slip below 0 would make an edge cheaper than w_d * l and break the
        // heuristic's admissibility (MODEL.md section 4).
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi && hi <= 1.0) {
            return Err(CurveError::BadClamp {
                slip_rate_per_s,
                lo,
                hi,
            });
        }
        let coefficients =
            heapless::Vec::from_slice(coefficients).map_err(|_| CurveError::PolynomialDegree {
                slip_rate_per_s,
                found: coefficients.len(),
            })?;
        Ok(Self {
            slip_rate_per_s,
            model,
            coefficients,
            output,
            clamp,
        })
    }

    /// The slip rate the curve was measured at, 1/s.
    pub fn slip_rate_per_s(&self) -> f64 {
        self.slip_rate_per_s
    }

    /// The regression model.
    pub fn model(&self) -> CurveModel {
        self.model
    }

    /// The model's coefficients.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// Unit of the model's raw output.
    pub fn output(&self) -> OutputUnit {
        self.output
    }

    /// `[lo, hi]` the slip ratio is clamped to.
    pub fn clamp(&self) -> [f64; 2] {
        self.clamp
    }

    /// The model's raw output in the curve's own unit.
    #[inline]
    pub fn raw(&self, force_n: f64) -> f64 {
        self.model.evaluate(&self.coefficients, force_n)
    }

    /// Slip ratio at a force: output converted to a ratio and clamped.
    /// A non-finite output (e.g. overflow in a fitted model) counts as the
    /// upper clamp: not knowing is treated as the worst case.
    #[inline]
    pub fn slip_ratio(&self, force_n: f64) -> f64 {
        let ratio = self.output.to_ratio(self.raw(force_n));
        let [lo, hi] = self.clamp;
        if ratio.is_finite() {
            ratio.clamp(lo, hi)
        } else {
            hi
        }
    }
}

#[cfg(test)]
mod tests;
