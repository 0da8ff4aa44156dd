//! Curve sets (MODEL.md section 3): the curves of one rover, one soil,
//! one wheel speed; the `signed` / `all` curve modes and the curves that
//! apply to an edge; slip statistics (mean, population std, max, min) over
//! them at a pitch, each curve at its own per-wheel force (eq. 7, 15); and
//! nearest-curve selection for an observed slip rate.

use super::bracket::RateBracket;
use super::{Curve, CurveError};
use crate::model::rover::RoverParams;
use crate::model::traction::TractionAtPitch;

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
    /// The slip rates in that order.
    rates_ascending: Vec<f64>,
    /// The bracket of rate 0 (the steady slip's), found once.
    steady: RateBracket,
}

impl CurveSet {
    /// Validates a set for use in `mode`.
    ///
    /// ```
    /// use slipnav::model::{Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit};
    ///
    /// let curve = |rate: f64| Curve::new(rate, CurveModel::Polynomial, &[10.0], OutputUnit::Percent, [0.0, 1.0]);
    /// let set = CurveSet::new(vec![curve(0.02)?, curve(-0.01)?], CurveMode::Signed)?;
    /// // Climbing takes the positive-rate curves, descending the negative ones.
    /// assert_eq!(set.applicable(CurveMode::Signed, true), [0]);
    /// assert_eq!(set.applicable(CurveMode::Signed, false), [1]);
    /// assert_eq!(set.by_rate(), [1, 0]);
    /// assert_eq!(CurveSet::new(vec![], CurveMode::All), Err(CurveError::Empty));
    /// assert_eq!(
    ///     CurveSet::new(vec![curve(0.02)?], CurveMode::Signed),
    ///     Err(CurveError::MissingSign("negative"))
    /// );
    /// # Ok::<(), CurveError>(())
    /// ```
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
        let every = (0..curves.len()).collect();
        let mut by_rate: Vec<usize> = (0..curves.len()).collect();
        by_rate.sort_by(|&a, &b| curves[a].slip_rate_per_s.total_cmp(&curves[b].slip_rate_per_s));
        let rates_ascending: Vec<f64> = by_rate.iter().map(|&k| curves[k].slip_rate_per_s).collect();
        let steady = RateBracket::of(&rates_ascending, 0.0);
        let set = Self {
            curves,
            positive,
            negative,
            every,
            by_rate,
            rates_ascending,
            steady,
        };
        match set.missing_sign(mode) {
            Some(sign) => Err(CurveError::MissingSign(sign)),
            None => Ok(set),
        }
    }

    /// The sign of slip rate (`"positive"` or `"negative"`) that `mode`
    /// needs and this set has no curve of, if any: mode `signed` takes a
    /// curve of each sign (the positive ones where the climbed inclination
    /// does not decrease, the negative ones elsewhere), mode `all` any set.
    ///
    /// ```
    /// use slipnav::model::{Curve, CurveMode, CurveModel, CurveSet, OutputUnit};
    ///
    /// let up = Curve::new(0.05, CurveModel::Logistic, &[80.0, 0.3, 12.0], OutputUnit::Percent, [0.0, 1.0])?;
    /// let set = CurveSet::new(vec![up], CurveMode::All)?;
    /// assert_eq!(set.missing_sign(CurveMode::All), None);
    /// assert_eq!(set.missing_sign(CurveMode::Signed), Some("negative"));
    /// # Ok::<(), slipnav::model::CurveError>(())
    /// ```
    pub fn missing_sign(&self, mode: CurveMode) -> Option<&'static str> {
        match mode {
            CurveMode::All => None,
            CurveMode::Signed if self.positive.is_empty() => Some("positive"),
            CurveMode::Signed if self.negative.is_empty() => Some("negative"),
            CurveMode::Signed => None,
        }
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

    /// The curves bracketing `slip_rate_per_s` ([`RateBracket::of`] over
    /// [`by_rate`](Self::by_rate)'s rates); rate 0's is kept.
    ///
    /// ```
    /// use slipnav::model::{Curve, CurveMode, CurveModel, CurveSet, OutputUnit};
    ///
    /// let curve = |rate: f64| Curve::new(rate, CurveModel::Polynomial, &[10.0], OutputUnit::Percent, [0.0, 1.0]);
    /// let set = CurveSet::new(vec![curve(0.02)?, curve(-0.01)?], CurveMode::All)?;
    /// // Positions in `by_rate`: -0.01 first, then 0.02.
    /// let steady = set.bracket(0.0);
    /// assert_eq!((steady.lower(), steady.upper()), (0, 1));
    /// assert!((steady.upper_weight() - 1.0 / 3.0).abs() < 1e-12);
    /// // Beyond the fastest curve, the fastest alone.
    /// assert_eq!((set.bracket(0.5).lower(), set.bracket(0.5).upper_weight()), (1, 0.0));
    /// # Ok::<(), slipnav::model::CurveError>(())
    /// ```
    #[inline]
    pub fn bracket(&self, slip_rate_per_s: f64) -> RateBracket {
        if slip_rate_per_s == 0.0 {
            self.steady
        } else {
            RateBracket::of(&self.rates_ascending, slip_rate_per_s)
        }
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
