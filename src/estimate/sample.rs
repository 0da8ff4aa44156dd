//! What goes into the estimator (a telemetry sample, the plausibility
//! bounds it is checked against) and what comes out (an estimate).

use thiserror::Error;

/// One telemetry sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TelemetrySample {
    /// Sim time of the sample, seconds.
    pub time_s: f64,
    /// Mean wheel angular velocity, rad/s.
    pub wheel_angular_velocity_rad_s: f64,
    /// Body forward velocity from odometry, m/s.
    pub body_forward_velocity_m_s: f64,
    /// Body pitch, radians (negative ascending).
    pub pitch_rad: f64,
}

/// Why a sample was refused; the estimator's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum SampleRejected {
    /// A NaN or infinite value.
    #[error("telemetry has a NaN or infinite value")]
    NonFinite,
    /// The wheels do not turn forward.
    #[error("wheel angular velocity is zero or negative")]
    WheelNotTurning,
    /// A sample not later than the last.
    #[error("sim time does not increase")]
    TimeNotIncreasing,
    /// A value outside the physical range.
    #[error("telemetry outside the physical range (wheel speed, body velocity or pitch)")]
    OutOfRange,
    /// The same values this many samples in a row.
    #[error("telemetry frozen: the same values {0} samples in a row")]
    Frozen(usize),
}

/// Samples in a row whose time does not increase after which the clock is
/// taken to have been restarted (a restarted rover or simulator): the rings
/// restart and the sample is taken.
pub const CLOCK_RESTART_SAMPLES: usize = 10;

/// Identical samples in a row that count as frozen telemetry (real sensors
/// always carry some noise).
pub const FROZEN_SAMPLES: usize = 5;

/// Plausible wheel speeds are within this factor of the profile's.
pub const WHEEL_RANGE_FACTOR: f64 = 10.0;

/// Plausible body speeds are within this factor of the profile's rim speed
/// `r w`. It is wide on purpose: eq. 1 gives slip ratios far beyond 1 for a
/// body sliding backwards, and the test-bed-like runs drive it there. The
/// check catches garbage and unit errors, not physics.
pub const SPEED_RANGE_FACTOR: f64 = 200.0;

/// What the estimate can be used for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EstimateStatus {
    /// Too few samples for a slope yet.
    TooShort,
    /// The slope is too uncertain to choose a curve.
    TooNoisy,
    /// The selected curve applies.
    Confident,
}

/// The estimator's output after a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Whether the selected curve applies.
    pub status: EstimateStatus,
    /// Smoothed slip ratio (NaN while the first average is incomplete).
    pub slip_ratio: f64,
    /// Slope of the smoothed slip, 1/s, and its standard error (NaN while too short).
    pub slip_rate_per_s: f64,
    /// Standard error of `slip_rate_per_s`, 1/s.
    pub slip_rate_std_per_s: f64,
    /// The selected curve (held while unconfident; `None` before the first selection).
    pub selected_curve: Option<usize>,
    /// Probability that the nearest curve to the slope is the true nearest.
    pub confidence: f64,
    /// Smoothed slip minus the selected curve's prediction (NaN without a selection).
    pub residual: f64,
    /// Times the selected curve changed (the first selection included).
    pub curve_switches: u64,
}
