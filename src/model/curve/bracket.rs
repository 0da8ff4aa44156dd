//! [`RateBracket`]: the two curves whose slip rates bracket a rate, and
//! the weight of the upper one (MODEL.md section 8's interpolation in
//! `sdot`). The sand's quasi-static slip, the planner's sand records and
//! the simulator all interpolate between the same two curves; a bracket
//! found once is applied to every pose that shares its rate, and the
//! steady bracket (rate 0) is kept by the [`CurveSet`](super::CurveSet).

/// Positions (in [`CurveSet::by_rate`](super::CurveSet::by_rate)) of the
/// curves bracketing a slip rate, and the upper one's weight; beyond the
/// ends, the end curve twice with weight 0.
///
/// ```
/// use slipnav::model::RateBracket;
///
/// let rates = [-0.03, -0.01, 0.01, 0.03];
/// let b = RateBracket::of(&rates, 0.0);
/// assert_eq!((b.lower(), b.upper(), b.upper_weight()), (1, 2, 0.5));
/// // Beyond the fastest curve: the end curve.
/// assert_eq!(RateBracket::of(&rates, 0.5).upper(), 3);
/// // Interpolated between the two curves' slips.
/// let slip = |p: usize| [0.1, 0.2, 0.4, 0.5][p];
/// assert!((b.slip(slip) - 0.3).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateBracket {
    lower: usize,
    upper: usize,
    upper_weight: f64,
}

impl RateBracket {
    /// The bracket of `slip_rate_per_s` among `rates_ascending` (distinct
    /// rates, ascending); a NaN rate takes the last curve.
    pub fn of(rates_ascending: &[f64], slip_rate_per_s: f64) -> Self {
        let last = rates_ascending.len().saturating_sub(1);
        let end = |p| Self {
            lower: p,
            upper: p,
            upper_weight: 0.0,
        };
        let rate_at = |p: usize| rates_ascending.get(p).copied().unwrap_or(f64::NAN);
        if last == 0 || slip_rate_per_s <= rate_at(0) {
            return end(0);
        }
        if slip_rate_per_s >= rate_at(last) || slip_rate_per_s.is_nan() {
            return end(last);
        }
        let upper = (1..=last)
            .find(|&p| rate_at(p) >= slip_rate_per_s)
            .unwrap_or(last);
        let lower = upper - 1;
        Self {
            lower,
            upper,
            upper_weight: (slip_rate_per_s - rate_at(lower)) / (rate_at(upper) - rate_at(lower)),
        }
    }

    /// Position of the lower curve.
    pub fn lower(&self) -> usize {
        self.lower
    }

    /// Position of the upper curve.
    pub fn upper(&self) -> usize {
        self.upper
    }

    /// Weight of the upper curve, in `[0, 1)`.
    pub fn upper_weight(&self) -> f64 {
        self.upper_weight
    }

    /// The two curves' slips read through `slip_at(position)`, and the
    /// upper weight.
    #[inline]
    pub fn slips(&self, slip_at: impl Fn(usize) -> f64) -> (f64, f64, f64) {
        (slip_at(self.lower), slip_at(self.upper), self.upper_weight)
    }

    /// The slip interpolated between the two curves' slips.
    #[inline]
    pub fn slip(&self, slip_at: impl Fn(usize) -> f64) -> f64 {
        let (a, b, f) = self.slips(slip_at);
        if f == 0.0 { a } else { a * (1.0 - f) + b * f }
    }
}
