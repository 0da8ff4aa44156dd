//! The estimator's settings and why they can be refused.

use super::MAX_WINDOW;
use thiserror::Error;

/// Estimator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// Moving-average window, samples (the paper's 5).
    pub smoothing_window: usize,
    /// Smoothed samples in the slope fit.
    pub slope_window: usize,
    /// Confident estimates in a row, naming one other curve, before a switch.
    pub hysteresis_count: usize,
    /// Confidence at which an estimate becomes confident.
    pub enter_confidence: f64,
    /// Confidence below which a confident estimator stops being so.
    pub leave_confidence: f64,
    /// A longer gap between samples (sim time) restarts the rings.
    pub max_gap_s: f64,
    /// Samples the noise estimate averages over (exponentially).
    pub noise_samples: usize,
}

impl EstimatorConfig {
    /// 5-sample average, 20-sample slope, 10 for a switch, confident from
    /// 0.999 down to 0.99, rings restart after 0.5 s without telemetry, noise
    /// averaged over 100 samples (10 s).
    pub const DEFAULT: Self = Self {
        smoothing_window: 5,
        slope_window: 20,
        hysteresis_count: 10,
        enter_confidence: 0.999,
        leave_confidence: 0.99,
        max_gap_s: 0.5,
        noise_samples: 100,
    };

    /// Samples from the first one until a selection can first appear.
    ///
    /// ```rust
    /// use slipnav::estimate::EstimatorConfig;
    ///
    /// // 4 + 19 + 10: 3.3 s at 10 Hz.
    /// assert_eq!(EstimatorConfig::DEFAULT.first_selection_samples(), 33);
    /// let quick = EstimatorConfig { hysteresis_count: 1, ..EstimatorConfig::DEFAULT };
    /// assert_eq!(quick.first_selection_samples(), 24);
    /// ```
    pub fn first_selection_samples(&self) -> usize {
        self.smoothing_window - 1 + self.slope_window - 1 + self.hysteresis_count
    }

    pub(super) fn validate(&self) -> Result<(), EstimatorError> {
        let window_ok = |n: usize| (1..=MAX_WINDOW).contains(&n);
        if !window_ok(self.smoothing_window) {
            return Err(EstimatorError::Window {
                name: "smoothing_window",
                value: self.smoothing_window,
            });
        }
        if !window_ok(self.slope_window) || self.slope_window < 3 {
            return Err(EstimatorError::Window {
                name: "slope_window",
                value: self.slope_window,
            });
        }
        if !(1..=MAX_WINDOW).contains(&self.hysteresis_count) {
            return Err(EstimatorError::Window {
                name: "hysteresis_count",
                value: self.hysteresis_count,
            });
        }
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        if !unit(self.enter_confidence)
            || !unit(self.leave_confidence)
            || self.leave_confidence > self.enter_confidence
        {
            return Err(EstimatorError::Confidence {
                enter: self.enter_confidence,
                leave: self.leave_confidence,
            });
        }
        if !(self.max_gap_s.is_finite() && self.max_gap_s > 0.0) {
            return Err(EstimatorError::Gap(self.max_gap_s));
        }
        if !(1..=1_000_000).contains(&self.noise_samples) {
            return Err(EstimatorError::Window {
                name: "noise_samples",
                value: self.noise_samples,
            });
        }
        Ok(())
    }
}

/// The estimator could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EstimatorError {
    /// A window length out of range.
    #[error(
        "estimator {name} must be 1..={MAX_WINDOW} (slope window at least 3, noise samples up to 1000000), got {value}"
    )]
    Window {
        /// The window's setting.
        name: &'static str,
        /// The value given.
        value: usize,
    },
    /// Confidence thresholds out of order or outside `[0, 1]`.
    #[error("estimator confidences must satisfy 0 <= leave <= enter <= 1, got enter {enter}, leave {leave}")]
    Confidence {
        /// Confidence to enter the confident state.
        enter: f64,
        /// Confidence below which it is left.
        leave: f64,
    },
    /// A largest telemetry gap that is not a positive number of seconds.
    #[error("estimator max gap must be a positive number of seconds, got {0}")]
    Gap(f64),
    /// A wheel radius that is not positive and finite.
    #[error("wheel radius must be positive and finite, got {0}")]
    WheelRadius(f64),
}
