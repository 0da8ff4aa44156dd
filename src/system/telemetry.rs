//! The estimator's messages: wheel telemetry as the estimator's input, an
//! estimate as a message, and a refused sample as its `REJECT_*` reason.
//! The role and the lockstep loop share them.

use crate::estimate::{Estimate, EstimateStatus, SampleRejected, TelemetrySample};
use crate::model::CurveSet;
use slipnav_interfaces::{
    ESTIMATE_CONFIDENT, ESTIMATE_NONE_TOO_NOISY, ESTIMATE_NONE_TOO_SHORT, REJECT_FROZEN,
    REJECT_TELEMETRY_INVALID, REJECT_TIME_BACKWARDS, SlipEstimate, WheelTelemetry,
};

/// The telemetry message as the estimator's input; `None` without wheels.
pub fn sample_of(message: &WheelTelemetry) -> Option<TelemetrySample> {
    let wheels = message.wheels();
    if wheels.is_empty() {
        return None;
    }
    Some(TelemetrySample {
        time_s: message.stamp.sim_time_s,
        wheel_angular_velocity_rad_s: wheels.iter().sum::<f64>() / wheels.len() as f64,
        body_forward_velocity_m_s: message.body_forward_velocity_m_s,
        pitch_rad: message.pitch_rad,
    })
}

/// The estimate as a message body (the stamp is the caller's).
pub fn message_of(
    estimate: &Estimate,
    curves: &CurveSet,
    telemetry_seq: u64,
    stamp: slipnav_interfaces::Stamp,
) -> SlipEstimate {
    SlipEstimate {
        stamp,
        telemetry_seq,
        slip_ratio: estimate.slip_ratio,
        slip_rate_per_s: estimate.slip_rate_per_s,
        slip_rate_std_per_s: estimate.slip_rate_std_per_s,
        selected_slip_rate_per_s: estimate
            .selected_curve
            .and_then(|k| curves.curves().get(k))
            .map_or(f64::NAN, |c| c.slip_rate_per_s()),
        confidence: estimate.confidence,
        residual: estimate.residual,
        curve_switches: estimate.curve_switches,
        selected_curve: estimate
            .selected_curve
            .and_then(|k| i32::try_from(k).ok())
            .unwrap_or(-1),
        status: match estimate.status {
            EstimateStatus::TooShort => ESTIMATE_NONE_TOO_SHORT,
            EstimateStatus::TooNoisy => ESTIMATE_NONE_TOO_NOISY,
            EstimateStatus::Confident => ESTIMATE_CONFIDENT,
        },
    }
}

/// The `REJECT_*` reason of a refused sample.
pub fn reject_reason(rejected: SampleRejected) -> usize {
    match rejected {
        SampleRejected::TimeNotIncreasing => REJECT_TIME_BACKWARDS,
        SampleRejected::Frozen(_) => REJECT_FROZEN,
        _ => REJECT_TELEMETRY_INVALID,
    }
}
