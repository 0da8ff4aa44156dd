//! The online slip estimator (MODEL.md section 3, online mode), pure: no
//! clock, no I/O. Wheel telemetry at 10 Hz goes in; the slip ratio (eq. 1),
//! its window-5 moving average (paper 3.3), the slip rate as a local slope
//! (eq. 2) and the regression curve nearest to it come out.
//!
//! - **Smoothing.** Eq. 1 per sample with the mean wheel angular velocity,
//!   then a trailing moving average over the last `smoothing_window`
//!   samples. (The paper smooths its logs with a centred average; online,
//!   only the trailing one exists. A trailing average delays the slip by
//!   half a window but leaves the slope of a ramp unchanged.)
//! - **Slip rate.** The least-squares slope of the smoothed slip against sim
//!   time over the last `slope_window` smoothed values. Its standard error
//!   is exact for white noise on the raw slip: the slope is a linear
//!   combination `sum a_j s_j` of the raw samples, so its variance is
//!   `sigma^2 sum a_j^2`. The noise `sigma^2` is estimated apart from the
//!   slope, from the second differences of the raw slip (which a linear
//!   trend does not reach), averaged over the last `noise_samples` samples.
//!   (An estimate from one window's residuals has only a few degrees of
//!   freedom, as consecutive averages share samples, and would make a zero
//!   rate look confident one time in twenty.)
//! - **Confidence.** The nearest curve `k*` by slip rate (ties: the smaller
//!   |rate|) owns the interval of slip rates between the midpoints to its
//!   neighbours. The confidence is the probability that the true rate lies
//!   in that interval, for a normal error with the slope's standard error.
//!   It is reported as confident when it reaches `enter_confidence`, and
//!   stays so until it has been below `leave_confidence` for
//!   `hysteresis_count` estimates in a row.
//! - **Hysteresis.** The selected curve changes only after
//!   `hysteresis_count` estimates at `enter_confidence` or above name the
//!   same other curve (weaker estimates neither count nor break the run). A
//!   selection therefore first appears after `smoothing_window - 1 +
//!   slope_window - 1 + hysteresis_count` samples:
//!   [`EstimatorConfig::first_selection_samples`], 33 samples (3.3 s at
//!   10 Hz) with the defaults. The strict confidence and the long run are
//!   measured, not guessed: on a zero slip rate (level driving, 1 % noise)
//!   a 0.95 threshold with 5 votes switches 66 times in 10 minutes; these
//!   defaults, 2 to 5 times in 100 minutes (three seeds).
//! - **Gaps.** Missing samples are fine (the slope uses the real sample
//!   times); a gap longer than `max_gap_s` restarts the rings, so a slope
//!   never spans an outage.
//! - **Residual.** The smoothed slip minus the selected curve's slip at the
//!   pitch averaged over the same samples: the model-mismatch signal.

mod config;
mod sample;

pub use config::{EstimatorConfig, EstimatorError};
pub use sample::{
    CLOCK_RESTART_SAMPLES, Estimate, EstimateStatus, FROZEN_SAMPLES, SPEED_RANGE_FACTOR, SampleRejected,
    TelemetrySample, WHEEL_RANGE_FACTOR,
};

use crate::model::slip::slip_ratio;
use crate::model::{CurveSet, RoverParams};
use heapless::Deque;

/// Longest ring the estimator can hold (either window).
pub const MAX_WINDOW: usize = 64;

/// Raw samples behind a full smoothed ring.
const RAW_CAPACITY: usize = 2 * MAX_WINDOW;

/// The online estimator; all memory is fixed at construction.
#[derive(Debug)]
pub struct SlipEstimator {
    rover: RoverParams,
    curves: CurveSet,
    config: EstimatorConfig,
    /// Raw `(time, slip, pitch)` of the samples behind the smoothed ring:
    /// `smoothing_window + slope_window - 1` at most.
    raw: Deque<(f64, f64, f64), RAW_CAPACITY>,
    /// `(time, smoothed slip)` of the last `slope_window` averages; average
    /// `k` (oldest first) is the mean of raw samples `k..k + smoothing_window`.
    smoothed: Deque<(f64, f64), MAX_WINDOW>,
    /// Running estimate of the raw slip's noise variance, and its sample count.
    noise_variance: f64,
    noise_count: usize,
    last_time_s: Option<f64>,
    /// Samples in a row refused for time not increasing.
    backwards: usize,
    /// The last accepted `(wheel speed, velocity)` bit patterns and how often in a row.
    last_values: (u64, u64),
    repeats: usize,
    confident: bool,
    /// Consecutive estimates below `leave_confidence` while confident.
    low_run: usize,
    selected: Option<usize>,
    pending: Option<usize>,
    pending_count: usize,
    switches: u64,
}

/// Standard normal CDF, via `erf` (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7).
fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

impl SlipEstimator {
    /// An estimator for `curves` on `rover` (whose wheel radius eq. 1 uses).
    ///
    /// ```rust
    /// use slipnav::config::Profile;
    /// use slipnav::estimate::{EstimatorConfig, EstimatorError, SlipEstimator};
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let estimator = SlipEstimator::new(*t.rover(), t.curves().clone(), EstimatorConfig::DEFAULT)?;
    /// assert_eq!(estimator.curves().curves().len(), t.curves().curves().len());
    /// // A slope over two smoothed samples is refused.
    /// let short = EstimatorConfig { slope_window: 2, ..EstimatorConfig::DEFAULT };
    /// let refused = SlipEstimator::new(*t.rover(), t.curves().clone(), short).unwrap_err();
    /// assert!(matches!(refused, EstimatorError::Window { name: "slope_window", value: 2 }));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        rover: RoverParams,
        curves: CurveSet,
        config: EstimatorConfig,
    ) -> Result<Self, EstimatorError> {
        config.validate()?;
        if !(rover.wheel_radius_m.is_finite() && rover.wheel_radius_m > 0.0) {
            return Err(EstimatorError::WheelRadius(rover.wheel_radius_m));
        }
        Ok(Self {
            rover,
            curves,
            config,
            raw: Deque::new(),
            smoothed: Deque::new(),
            noise_variance: 0.0,
            noise_count: 0,
            last_time_s: None,
            last_values: (0, 0),
            repeats: 0,
            backwards: 0,
            confident: false,
            low_run: 0,
            selected: None,
            pending: None,
            pending_count: 0,
            switches: 0,
        })
    }

    /// The estimator's settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The curves it selects among.
    pub fn curves(&self) -> &CurveSet {
        &self.curves
    }

    /// Takes one sample and returns the estimate after it.
    ///
    /// ```rust
    /// use slipnav::config::Profile;
    /// use slipnav::estimate::{EstimateStatus, EstimatorConfig, SampleRejected, SlipEstimator, TelemetrySample};
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let rover = *t.rover();
    /// let mut estimator = SlipEstimator::new(rover, t.curves().clone(), EstimatorConfig::DEFAULT)?;
    /// // The body moves at 80 % of the rim speed: slip 0.2 (eq. 1), steady.
    /// let w = rover.wheel_angular_velocity_rad_s;
    /// let v = |i: u32| 0.8 * rover.rim_speed_m_s() * (1.0 + 1e-3 * f64::from(i % 3));
    /// let sample = |i: u32| TelemetrySample {
    ///     time_s: 0.1 * f64::from(i),
    ///     wheel_angular_velocity_rad_s: w,
    ///     body_forward_velocity_m_s: v(i),
    ///     pitch_rad: 0.0,
    /// };
    /// let first = estimator.update(&sample(0))?;
    /// assert_eq!(first.status, EstimateStatus::TooShort);
    /// let mut last = first;
    /// for i in 1..5 {
    ///     last = estimator.update(&sample(i))?;
    /// }
    /// assert!((last.slip_ratio - 0.2).abs() < 0.01, "{}", last.slip_ratio);
    /// // A sample no later than the last is refused; the state is unchanged.
    /// assert_eq!(estimator.update(&sample(2)), Err(SampleRejected::TimeNotIncreasing));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn update(&mut self, sample: &TelemetrySample) -> Result<Estimate, SampleRejected> {
        let TelemetrySample {
            time_s,
            wheel_angular_velocity_rad_s: w,
            body_forward_velocity_m_s: v,
            pitch_rad,
        } = *sample;
        if !(time_s.is_finite() && w.is_finite() && v.is_finite() && pitch_rad.is_finite()) {
            return Err(SampleRejected::NonFinite);
        }
        if w <= 0.0 {
            return Err(SampleRejected::WheelNotTurning);
        }
        let rim = self.rover.rim_speed_m_s().abs();
        let in_range = w <= WHEEL_RANGE_FACTOR * self.rover.wheel_angular_velocity_rad_s.abs()
            && v.abs() <= SPEED_RANGE_FACTOR * rim
            && pitch_rad.abs() <= std::f64::consts::FRAC_PI_2;
        if !in_range {
            return Err(SampleRejected::OutOfRange);
        }
        let values = (w.to_bits(), v.to_bits());
        let repeats = if values == self.last_values {
            self.repeats + 1
        } else {
            0
        };
        if repeats + 1 >= FROZEN_SAMPLES {
            self.repeats = repeats;
            return Err(SampleRejected::Frozen(repeats + 1));
        }
        if let Some(last) = self.last_time_s
            && time_s <= last
        {
            self.backwards += 1;
            if self.backwards < CLOCK_RESTART_SAMPLES {
                return Err(SampleRejected::TimeNotIncreasing);
            }
            // A restarted clock: start over from this sample.
            self.raw.clear();
            self.smoothed.clear();
            self.last_time_s = None;
        }
        self.backwards = 0;
        if let Some(last) = self.last_time_s
            && time_s - last > self.config.max_gap_s
        {
            self.raw.clear();
            self.smoothed.clear();
        }
        self.last_time_s = Some(time_s);
        self.last_values = values;
        self.repeats = repeats;

        let slip = slip_ratio(v, self.rover.wheel_radius_m, w);
        let m = self.config.smoothing_window;
        push_bounded(
            &mut self.raw,
            (time_s, slip, pitch_rad),
            m + self.config.slope_window - 1,
        );
        self.update_noise();
        if self.raw.len() < m {
            return Ok(self.report(
                EstimateStatus::TooShort,
                f64::NAN,
                f64::NAN,
                f64::NAN,
                0.0,
                f64::NAN,
            ));
        }
        let newest = self.raw.iter().skip(self.raw.len() - m);
        let (mut sum_slip, mut sum_pitch) = (0.0, 0.0);
        for &(_, s, p) in newest {
            sum_slip += s;
            sum_pitch += p;
        }
        let (mean_slip, mean_pitch) = (sum_slip / m as f64, sum_pitch / m as f64);
        push_bounded(&mut self.smoothed, (time_s, mean_slip), self.config.slope_window);
        let residual = self.residual(mean_slip, mean_pitch);
        if self.smoothed.len() < self.config.slope_window || self.noise_count < self.config.slope_window {
            return Ok(self.report(
                EstimateStatus::TooShort,
                mean_slip,
                f64::NAN,
                f64::NAN,
                0.0,
                residual,
            ));
        }

        let (slope, slope_std) = self.slope();
        let nearest = self.curves.nearest(slope);
        let confidence = nearest.map_or(0.0, |k| self.probability_in_interval(k, slope, slope_std));
        self.confident = if self.confident {
            // Leaving takes as many low estimates in a row as a switch does.
            self.low_run = if confidence >= self.config.leave_confidence {
                0
            } else {
                self.low_run + 1
            };
            self.low_run < self.config.hysteresis_count
        } else {
            self.low_run = 0;
            confidence >= self.config.enter_confidence
        };
        // Only strong evidence votes for a switch.
        if confidence >= self.config.enter_confidence {
            self.vote(nearest);
        }
        let status = if self.confident && self.selected.is_some() {
            EstimateStatus::Confident
        } else {
            EstimateStatus::TooNoisy
        };
        let residual = self.residual(mean_slip, mean_pitch);
        Ok(self.report(status, mean_slip, slope, slope_std, confidence, residual))
    }

    fn report(
        &self,
        status: EstimateStatus,
        slip_ratio: f64,
        slip_rate_per_s: f64,
        slip_rate_std_per_s: f64,
        confidence: f64,
        residual: f64,
    ) -> Estimate {
        Estimate {
            status,
            slip_ratio,
            slip_rate_per_s,
            slip_rate_std_per_s,
            selected_curve: self.selected,
            confidence,
            residual,
            curve_switches: self.switches,
        }
    }

    /// Hysteresis: a confident estimate naming `candidate`.
    fn vote(&mut self, candidate: Option<usize>) {
        let Some(candidate) = candidate else { return };
        if Some(candidate) == self.selected {
            self.pending = None;
            self.pending_count = 0;
            return;
        }
        if Some(candidate) == self.pending {
            self.pending_count += 1;
        } else {
            self.pending = Some(candidate);
            self.pending_count = 1;
        }
        if self.pending_count >= self.config.hysteresis_count {
            self.selected = Some(candidate);
            self.switches += 1;
            self.pending = None;
            self.pending_count = 0;
        }
    }

    /// Observed slip minus the selected curve's prediction at `pitch_rad`.
    fn residual(&self, slip: f64, pitch_rad: f64) -> f64 {
        self.selected
            .and_then(|k| self.curves.slip_of(&self.rover, k, pitch_rad))
            .map_or(f64::NAN, |predicted| slip - predicted)
    }

    /// Folds the newest second difference of the raw slip into the noise
    /// estimate: the middle of the last three samples against the line
    /// through its neighbours, whose variance is `sigma^2 (1 + a^2 + (1-a)^2)`
    /// for white noise, `a` the middle's relative position in time.
    fn update_noise(&mut self) {
        let n = self.raw.len();
        if n < 3 {
            return;
        }
        let mut last3 = self.raw.iter().skip(n - 3);
        let (Some(&(t0, s0, _)), Some(&(t1, s1, _)), Some(&(t2, s2, _))) =
            (last3.next(), last3.next(), last3.next())
        else {
            return;
        };
        let a = (t1 - t0) / (t2 - t0);
        let deviation = s1 - (s0 + a * (s2 - s0));
        let sample = deviation * deviation / (1.0 + a * a + (1.0 - a) * (1.0 - a));
        self.noise_count = self.noise_count.saturating_add(1);
        let weight = 1.0 / self.noise_count.min(self.config.noise_samples) as f64;
        self.noise_variance += weight * (sample - self.noise_variance);
    }

    /// Least-squares slope of the smoothed ring and its standard error.
    fn slope(&self) -> (f64, f64) {
        let n = self.smoothed.len() as f64;
        let t0 = self.smoothed.front().map_or(0.0, |&(t, _)| t);
        let (mut st, mut ss) = (0.0, 0.0);
        for &(t, s) in &self.smoothed {
            st += t - t0;
            ss += s;
        }
        let (mean_t, mean_s) = (st / n, ss / n);
        let (mut sxx, mut sxy) = (0.0, 0.0);
        for &(t, s) in &self.smoothed {
            let dt = t - t0 - mean_t;
            sxx += dt * dt;
            sxy += dt * (s - mean_s);
        }
        if sxx <= 0.0 {
            return (f64::NAN, f64::INFINITY);
        }
        let slope = sxy / sxx;
        // Raw sample j enters averages k = j+1-m ..= j (those that exist)
        // with weight (t_k - mean_t) / (sxx m).
        let m = self.config.smoothing_window;
        let weight = |&(t, _): &(f64, f64)| (t - t0 - mean_t) / (sxx * m as f64);
        let mut sum_sq = 0.0;
        for j in 0..self.raw.len() {
            let first = (j + 1).saturating_sub(m);
            let a_j: f64 = self
                .smoothed
                .iter()
                .skip(first)
                .take(j + 1 - first)
                .map(weight)
                .sum();
            sum_sq += a_j * a_j;
        }
        let variance = self.noise_variance * sum_sq;
        (slope, variance.sqrt())
    }

    /// Probability that a normal `(mean, std)` falls in curve `k`'s interval
    /// of slip rates (between the midpoints to its neighbours by rate).
    fn probability_in_interval(&self, k: usize, mean: f64, std: f64) -> f64 {
        let by_rate = self.curves.by_rate();
        let Some(pos) = by_rate.iter().position(|&i| i == k) else {
            return 0.0;
        };
        let rate = |p: usize| self.curves.curves()[by_rate[p]].slip_rate_per_s();
        let lo = if pos == 0 {
            f64::NEG_INFINITY
        } else {
            0.5 * (rate(pos - 1) + rate(pos))
        };
        let hi = if pos + 1 == by_rate.len() {
            f64::INFINITY
        } else {
            0.5 * (rate(pos) + rate(pos + 1))
        };
        if !mean.is_finite() {
            return 0.0;
        }
        if std <= 0.0 {
            return if (lo..=hi).contains(&mean) { 1.0 } else { 0.0 };
        }
        let cdf = |x: f64| {
            if x.is_finite() {
                normal_cdf((x - mean) / std)
            } else if x > 0.0 {
                1.0
            } else {
                0.0
            }
        };
        (cdf(hi) - cdf(lo)).clamp(0.0, 1.0)
    }
}

/// Pushes onto a ring, dropping the oldest beyond `len` (<= capacity).
fn push_bounded<T, const N: usize>(ring: &mut Deque<T, N>, item: T, len: usize) {
    while ring.len() >= len {
        ring.pop_front();
    }
    // Cannot fail: len <= N (validated windows) and the ring is below it.
    let _ = ring.push_back(item);
}

#[cfg(test)]
mod tests;
