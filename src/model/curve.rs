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

use super::rover::RoverParams;
use super::traction::TractionAtPitch;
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

/// Which curves apply to an edge (MODEL.md section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveMode {
    /// Positive-rate curves where the climbed inclination does not
    /// decrease, negative-rate curves elsewhere (default).
    Signed,
    /// Every curve regardless of sign.
    All,
}

impl CurveMode {
    /// The mode's name in a profile.
    pub fn name(self) -> &'static str {
        match self {
            CurveMode::Signed => "signed",
            CurveMode::All => "all",
        }
    }

    /// The mode of a profile name, `None` if unknown.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "signed" => Some(CurveMode::Signed),
            "all" => Some(CurveMode::All),
            _ => None,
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

/// Mean, population standard deviation, max and min of slip ratios.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipStats {
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Largest.
    pub max: f64,
    /// Smallest.
    pub min: f64,
}

impl SlipStats {
    /// Statistics of a sequence; all zero for an empty one. Two passes over
    /// a re-iterable source so that nothing is collected.
    pub fn of<I>(values: I) -> Self
    where
        I: IntoIterator<Item = f64> + Clone,
    {
        let mut count = 0usize;
        let mut sum = 0.0;
        let mut max = f64::NEG_INFINITY;
        let mut min = f64::INFINITY;
        for v in values.clone() {
            count += 1;
            sum += v;
            max = max.max(v);
            min = min.min(v);
        }
        if count == 0 {
            return Self::default();
        }
        let mean = sum / count as f64;
        let var = values.into_iter().map(|v| (v - mean).powi(2)).sum::<f64>() / count as f64;
        Self {
            mean,
            std: var.sqrt(),
            max,
            min,
        }
    }
}

/// The curves of one rover, one soil, one wheel speed.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSet {
    curves: Vec<Curve>,
    /// Indices of curves with positive / negative slip rate.
    positive: Vec<usize>,
    negative: Vec<usize>,
    every: Vec<usize>,
    /// Every index, sorted by slip rate (ascending).
    by_rate: Vec<usize>,
}

impl CurveSet {
    /// Validates a set for use in `mode`.
    pub fn new(curves: Vec<Curve>, mode: CurveMode) -> Result<Self, CurveError> {
        if curves.is_empty() {
            return Err(CurveError::Empty);
        }
        for (i, a) in curves.iter().enumerate() {
            if curves[..i].iter().any(|b| b.slip_rate_per_s == a.slip_rate_per_s) {
                return Err(CurveError::DuplicateSlipRate(a.slip_rate_per_s));
            }
        }
        let positive: Vec<usize> = (0..curves.len())
            .filter(|&i| curves[i].slip_rate_per_s > 0.0)
            .collect();
        let negative: Vec<usize> = (0..curves.len())
            .filter(|&i| curves[i].slip_rate_per_s < 0.0)
            .collect();
        if mode == CurveMode::Signed {
            if positive.is_empty() {
                return Err(CurveError::MissingSign("positive"));
            }
            if negative.is_empty() {
                return Err(CurveError::MissingSign("negative"));
            }
        }
        let every = (0..curves.len()).collect();
        let mut by_rate: Vec<usize> = (0..curves.len()).collect();
        by_rate.sort_by(|&a, &b| curves[a].slip_rate_per_s.total_cmp(&curves[b].slip_rate_per_s));
        Ok(Self {
            curves,
            positive,
            negative,
            every,
            by_rate,
        })
    }

    /// The curves, in the set's order.
    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    /// Every curve index, sorted by slip rate from the most negative up
    /// (rates are distinct in a valid set).
    pub fn by_rate(&self) -> &[usize] {
        &self.by_rate
    }

    /// Number of curves.
    pub fn len(&self) -> usize {
        self.curves.len()
    }

    /// Whether the set has no curve (a validated set never has).
    pub fn is_empty(&self) -> bool {
        self.curves.is_empty()
    }

    /// Indices of the curves that apply (MODEL.md section 3): in `signed`
    /// mode the positive-rate curves when `climb_not_decreasing`, else the
    /// negative-rate ones; in `all` mode every curve.
    pub fn applicable(&self, mode: CurveMode, climb_not_decreasing: bool) -> &[usize] {
        match mode {
            CurveMode::All => &self.every,
            CurveMode::Signed if climb_not_decreasing => &self.positive,
            CurveMode::Signed => &self.negative,
        }
    }

    /// Slip of each applicable curve at pitch `pitch_rad`.
    fn slips_at<'a>(
        &'a self,
        rover: &RoverParams,
        indices: &'a [usize],
        pitch_rad: f64,
    ) -> impl Iterator<Item = f64> + Clone + 'a {
        let traction = TractionAtPitch::new(rover, pitch_rad);
        let curves = &self.curves;
        indices.iter().filter_map(move |&k| {
            curves
                .get(k)
                .map(|c| c.slip_ratio(traction.force_n(c.slip_rate_per_s)))
        })
    }

    /// Slip statistics over the applicable curves at pitch `pitch_rad`.
    pub fn stats_at(&self, rover: &RoverParams, indices: &[usize], pitch_rad: f64) -> SlipStats {
        SlipStats::of(self.slips_at(rover, indices, pitch_rad))
    }

    /// Mean slip over the applicable curves (what the cost uses), in one
    /// pass; equal to `stats_at(..).mean`.
    #[inline]
    pub fn mean_at(&self, rover: &RoverParams, indices: &[usize], pitch_rad: f64) -> f64 {
        let (sum, count) = self
            .slips_at(rover, indices, pitch_rad)
            .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// `s_mean + kappa * s_std` over the applicable curves (the risk-averse
    /// slip term, MODEL.md section 3); the one-pass mean when `kappa = 0`.
    #[inline]
    pub fn risk_at(&self, rover: &RoverParams, indices: &[usize], pitch_rad: f64, kappa: f64) -> f64 {
        if kappa == 0.0 {
            return self.mean_at(rover, indices, pitch_rad);
        }
        let stats = self.stats_at(rover, indices, pitch_rad);
        stats.mean + kappa * stats.std
    }

    /// One curve's output as a ratio before the clamp (what the slip
    /// tables interpolate), at pitch `pitch_rad`.
    pub fn raw_ratio_of(&self, rover: &RoverParams, curve: usize, pitch_rad: f64) -> Option<f64> {
        let c = self.curves.get(curve)?;
        let force = TractionAtPitch::new(rover, pitch_rad).force_n(c.slip_rate_per_s);
        Some(c.output.to_ratio(c.raw(force)))
    }

    /// Slip of one curve at pitch `pitch_rad`.
    pub fn slip_of(&self, rover: &RoverParams, curve: usize, pitch_rad: f64) -> Option<f64> {
        let c = self.curves.get(curve)?;
        Some(c.slip_ratio(TractionAtPitch::new(rover, pitch_rad).force_n(c.slip_rate_per_s)))
    }

    /// The curve whose slip rate is nearest an observed one; ties go to the
    /// smaller `|slip rate|`. `None` for a non-finite observation.
    pub fn nearest(&self, observed_slip_rate_per_s: f64) -> Option<usize> {
        if !observed_slip_rate_per_s.is_finite() {
            return None;
        }
        let mut best: Option<(usize, f64, f64)> = None;
        for (i, c) in self.curves.iter().enumerate() {
            let distance = (c.slip_rate_per_s - observed_slip_rate_per_s).abs();
            let magnitude = c.slip_rate_per_s.abs();
            let better = match best {
                None => true,
                Some((_, d, m)) => distance < d || (distance == d && magnitude < m),
            };
            if better {
                best = Some((i, distance, magnitude));
            }
        }
        best.map(|(i, _, _)| i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 of the paper (MODEL.md section 6).
    pub(crate) fn table2() -> Vec<Curve> {
        let rows: [(f64, [f64; 4]); 10] = [
            (1.0, [99.64, -110.6, 0.1409, 13.72]),
            (2.0, [-5.068, 97.38, -0.2022, 14.87]),
            (5.0, [95.51, -115.4, 0.162, 14.95]),
            (10.0, [130.5, -130.6, 0.1254, 23.17]),
            (20.0, [87.99, -89.23, 0.2327, 21.63]),
            (-1.0, [-44.19, 136.3, -0.1616, 2.664]),
            (-2.0, [10.26, 77.04, -0.2235, 6.863]),
            (-5.0, [-2824.0, 2921.0, -0.03337, -115.1]),
            (-10.0, [6.282, 104.4, -0.08599, 18.31]),
            (-20.0, [12.87, 75.73, -0.1426, 16.14]),
        ];
        rows.iter()
            .map(|(rate, k)| {
                Curve::new(*rate, CurveModel::Sigmoid, k, OutputUnit::Percent, [0.0, 1.0]).unwrap()
            })
            .collect()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn table2_sigmoids_at_hand_computed_forces() {
        let c = table2();
        // sdot = 1, F = 13.72 (= k4): 99.64 - 110.6/2 = 44.34 %.
        assert!(close(c[0].raw(13.72), 44.34, 1e-9));
        // sdot = 1, F = 0: exp(0.1409*-13.72) = exp(-1.933148) = 0.144695;
        // 99.64 - 110.6/1.144695 = 3.0201 %.
        assert!(close(c[0].raw(0.0), 3.0201, 1e-3), "{}", c[0].raw(0.0));
        // sdot = 2, F = 20: exp(-0.2022*5.13) = exp(-1.037286) = 0.354430;
        // -5.068 + 97.38/1.354430 = 66.8297 %.
        assert!(close(c[1].raw(20.0), 66.8297, 1e-3), "{}", c[1].raw(20.0));
        // sdot = 10, F = 30: exp(0.1254*6.83) = exp(0.856482) = 2.354806;
        // 130.5 - 130.6/3.354806 = 91.5710 %.
        assert!(close(c[3].raw(30.0), 91.5710, 1e-3), "{}", c[3].raw(30.0));
        // sdot = -5, F = 10: exp(-0.03337*125.1) = exp(-4.174587) = 0.015389;
        // -2824 + 2921/1.015389 = 52.7511 %.
        assert!(close(c[7].raw(10.0), 52.7511, 1e-3), "{}", c[7].raw(10.0));
        // sdot = -20, F = 16.14 (= k4): 12.87 + 75.73/2 = 50.735 %.
        assert!(close(c[9].raw(16.14), 50.735, 1e-9));
    }

    #[test]
    fn output_is_converted_to_a_ratio_and_clamped() {
        let c = table2();
        assert!(close(c[0].slip_ratio(13.72), 0.4434, 1e-12));
        // sdot = 1 at F = -20: 99.64 - 110.6/(1+exp(-4.748)) = -9.92 % -> 0.
        assert_eq!(c[0].slip_ratio(-20.0), 0.0);
        // sdot = 10 at F = 200: approaches 130.5 % -> clamped to 1.
        assert_eq!(c[3].slip_ratio(200.0), 1.0);
        let ratio = Curve::new(1.0, CurveModel::Polynomial, &[0.2], OutputUnit::Ratio, [0.0, 0.5]).unwrap();
        assert_eq!(ratio.slip_ratio(99.0), 0.2);
    }

    #[test]
    fn appendix_models_by_hand() {
        let k = |m: CurveModel, k: &[f64], f: f64| m.evaluate(k, f);
        // Hill: 0 + (100-0) * 10^2/(10^2+10^2) = 50.
        assert!(close(
            k(CurveModel::Hill, &[0.0, 100.0, 10.0, 2.0], 10.0),
            50.0,
            1e-12
        ));
        assert!(close(
            k(CurveModel::Hill, &[5.0, 100.0, 10.0, 2.0], -3.0),
            5.0,
            1e-12
        ));
        // Boltzmann at the centre is the midpoint of A1 and A2.
        assert!(close(
            k(CurveModel::Boltzmann, &[0.0, 80.0, 12.0, 3.0], 12.0),
            40.0,
            1e-12
        ));
        // Five-parameter sigmoid with k5 = 1 is eq. 15.
        let s = [99.64, -110.6, 0.1409, 13.72];
        let five = [99.64, -110.6, 0.1409, 13.72, 1.0];
        for f in [-10.0, 0.0, 7.5, 30.0] {
            assert!(close(
                k(CurveModel::FiveParameterSigmoid, &five, f),
                k(CurveModel::Sigmoid, &s, f),
                1e-12
            ));
        }
        // Logistic: 90 / (1 + exp(-0.5 * (14 - 10))) = 90 / (1 + e^-2) = 79.2717.
        assert!(close(
            k(CurveModel::Logistic, &[90.0, 0.5, 10.0], 14.0),
            79.2717,
            1e-3
        ));
        // Polynomial 1 + 2F + 3F^2 at F = 2 is 17.
        assert!(close(
            k(CurveModel::Polynomial, &[1.0, 2.0, 3.0], 2.0),
            17.0,
            1e-12
        ));
    }

    #[test]
    fn invalid_curves_are_refused_with_the_reason() {
        assert!(matches!(
            Curve::new(
                1.0,
                CurveModel::Sigmoid,
                &[1.0, 2.0],
                OutputUnit::Percent,
                [0.0, 1.0]
            ),
            Err(CurveError::CoefficientCount {
                expected: 4,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            Curve::new(
                1.0,
                CurveModel::Sigmoid,
                &[1.0, f64::NAN, 0.0, 0.0],
                OutputUnit::Percent,
                [0.0, 1.0]
            ),
            Err(CurveError::NonFiniteCoefficient { index: 1, .. })
        ));
        assert!(matches!(
            Curve::new(
                0.0,
                CurveModel::Logistic,
                &[1.0, 1.0, 1.0],
                OutputUnit::Percent,
                [0.0, 1.0]
            ),
            Err(CurveError::BadSlipRate(_))
        ));
        for clamp in [[1.0, 0.0], [-1.0, 1.0], [0.0, 1.5], [0.5, 0.5]] {
            assert!(
                matches!(
                    Curve::new(
                        1.0,
                        CurveModel::Logistic,
                        &[1.0, 1.0, 1.0],
                        OutputUnit::Percent,
                        clamp
                    ),
                    Err(CurveError::BadClamp { .. })
                ),
                "{clamp:?}"
            );
        }
        assert_eq!(CurveSet::new(vec![], CurveMode::All), Err(CurveError::Empty));
        let positive_only: Vec<Curve> = table2().into_iter().take(5).collect();
        assert_eq!(
            CurveSet::new(positive_only.clone(), CurveMode::Signed),
            Err(CurveError::MissingSign("negative"))
        );
        assert!(CurveSet::new(positive_only, CurveMode::All).is_ok());
    }

    #[test]
    fn signed_mode_picks_curves_by_sign_and_all_mode_takes_every_one() {
        let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
        let rates = |idx: &[usize]| {
            idx.iter()
                .map(|&i| set.curves()[i].slip_rate_per_s())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            rates(set.applicable(CurveMode::Signed, true)),
            [1.0, 2.0, 5.0, 10.0, 20.0]
        );
        assert_eq!(
            rates(set.applicable(CurveMode::Signed, false)),
            [-1.0, -2.0, -5.0, -10.0, -20.0]
        );
        assert_eq!(set.applicable(CurveMode::All, true).len(), 10);
    }

    #[test]
    fn statistics_are_mean_population_std_max_min() {
        let s = SlipStats::of([0.1, 0.2, 0.6]);
        assert!(close(s.mean, 0.3, 1e-12));
        // Population variance: (0.04 + 0.01 + 0.09) / 3.
        assert!(close(s.std, (0.14f64 / 3.0).sqrt(), 1e-12));
        assert_eq!((s.max, s.min), (0.6, 0.1));
        assert_eq!(SlipStats::of(std::iter::empty::<f64>()), SlipStats::default());
    }

    #[test]
    fn the_one_pass_mean_is_the_statistics_mean() {
        let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
        let rover = crate::model::rover::paper_rover();
        for climbing in [true, false] {
            let idx = set.applicable(CurveMode::Signed, climbing);
            for pitch_deg in [-10.0f64, -3.0, 0.0, 4.5, 10.0] {
                let p = pitch_deg.to_radians();
                assert_eq!(
                    set.mean_at(&rover, idx, p).to_bits(),
                    set.stats_at(&rover, idx, p).mean.to_bits()
                );
            }
        }
    }

    #[test]
    fn nearest_curve_breaks_ties_towards_the_smaller_rate() {
        let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
        let rate = |obs| set.nearest(obs).map(|i| set.curves()[i].slip_rate_per_s());
        assert_eq!(rate(0.2), Some(1.0));
        assert_eq!(rate(1.5), Some(1.0)); // tie between 1 and 2
        assert_eq!(rate(-3.5), Some(-2.0)); // tie between -2 and -5
        assert_eq!(rate(-100.0), Some(-20.0));
        assert_eq!(rate(7.0), Some(5.0));
        assert_eq!(rate(f64::NAN), None);
    }
}
