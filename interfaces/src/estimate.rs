//! `slip/estimate`: the online slip estimator's output.

use crate::Stamp;
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `SlipEstimate::status` values (`ESTIMATE_*`).
/// Too few samples yet for a slope.
pub const ESTIMATE_NONE_TOO_SHORT: u32 = 0;
/// The slope is too uncertain to choose a curve.
pub const ESTIMATE_NONE_TOO_NOISY: u32 = 1;
/// A confident estimate: `selected_curve` applies.
pub const ESTIMATE_CONFIDENT: u32 = 2;

/// `slip/estimate`: the online slip estimate (MODEL.md section 3, online mode).
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.SlipEstimate.v5")]
pub struct SlipEstimate {
    pub stamp: Stamp,
    /// Sequence number of the telemetry sample this estimate includes last.
    pub telemetry_seq: u64,
    /// Smoothed slip ratio (eq. 1, window-5 moving average).
    pub slip_ratio: f64,
    /// Estimated slip rate and its standard error, 1/s.
    pub slip_rate_per_s: f64,
    pub slip_rate_std_per_s: f64,
    /// Slip rate of the selected curve, 1/s (NaN when none).
    pub selected_slip_rate_per_s: f64,
    /// Probability that the selected curve is the nearest to the true slip rate.
    pub confidence: f64,
    /// Observed slip minus the slip the selected curve predicts at the
    /// current pitch (NaN when no curve is selected).
    pub residual: f64,
    /// Times the selected curve changed since start.
    pub curve_switches: u64,
    /// Index of the selected curve in the profile's curve set; -1 = none.
    pub selected_curve: i32,
    /// An `ESTIMATE_*` value.
    pub status: u32,
}
