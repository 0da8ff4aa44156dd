//! `rover/state` and `rover/wheels`: what the rover (or its simulator) reports.

use crate::{MAX_WHEELS, Stamp};
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `RoverState::status` values (`ROVER_*`).
/// No plan yet: standing, sim clock not started.
pub const ROVER_WAITING: u32 = 0;
/// Following a plan.
pub const ROVER_DRIVING: u32 = 1;
/// Told to hold (no path, or the plan says so): standing.
pub const ROVER_HOLDING: u32 = 2;
/// At the goal of the plan it followed.
pub const ROVER_ARRIVED: u32 = 3;
/// Cannot move: its pose on the true terrain is invalid.
pub const ROVER_STUCK: u32 = 4;

/// `rover/state`: pose, velocities, and (from the simulator only) the
/// ground truth of slip that a real rover cannot know (NaN otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.RoverState.v5")]
pub struct RoverState {
    pub stamp: Stamp,
    /// Map-frame position, metres.
    pub x_m: f64,
    pub y_m: f64,
    /// Heading, `atan2(dy, dx)`, radians.
    pub heading_rad: f64,
    /// Body forward velocity, m/s.
    pub forward_velocity_m_s: f64,
    /// Pitch (negative ascending, MODEL.md section 2) and roll, radians.
    pub pitch_rad: f64,
    pub roll_rad: f64,
    /// Distance driven since start, metres.
    pub odometer_m: f64,
    /// True slip ratio and its rate (sim ground truth).
    pub true_slip: f64,
    pub true_slip_rate_per_s: f64,
    /// Running mean, max and standard deviation of the true slip, and mean
    /// and standard deviation of |slip rate|, over driving time so far (sim
    /// ground truth; MODEL.md section 8).
    pub true_slip_mean: f64,
    pub true_slip_max: f64,
    pub true_slip_rate_mean_abs_per_s: f64,
    pub true_slip_std: f64,
    pub true_slip_rate_std_per_s: f64,
    /// Heading turned in place and time spent turning so far, radians and
    /// seconds (sim ground truth; MODEL.md section 8; wire version 5).
    pub true_heading_change_rad: f64,
    pub true_turning_s: f64,
    /// Sequence number of the plan being followed (0: none).
    pub plan_seq: u64,
    /// A `ROVER_*` value.
    pub status: u32,
    /// Zero.
    pub reserved: u32,
}

/// `rover/wheels`: wheel telemetry at 10 Hz (sim time in the stamp).
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.WheelTelemetry.v5")]
pub struct WheelTelemetry {
    pub stamp: Stamp,
    /// Body forward velocity from odometry, m/s.
    pub body_forward_velocity_m_s: f64,
    /// Body pitch from the IMU, radians (negative ascending).
    pub pitch_rad: f64,
    /// Valid entries of `wheel_angular_velocity_rad_s`; clamped to [`MAX_WHEELS`] on read.
    pub wheel_count: u32,
    /// Zero.
    pub reserved: u32,
    pub wheel_angular_velocity_rad_s: [f64; MAX_WHEELS],
}

impl WheelTelemetry {
    /// The valid wheel speeds (`wheel_count` clamped to the array).
    ///
    /// ```rust
    /// use slipnav_interfaces::{MAX_WHEELS, WheelTelemetry};
    ///
    /// let mut telemetry = WheelTelemetry { wheel_count: 2, ..WheelTelemetry::default() };
    /// telemetry.wheel_angular_velocity_rad_s[..2].copy_from_slice(&[1.5, 1.6]);
    /// assert_eq!(telemetry.wheels(), [1.5, 1.6]);
    /// // A count beyond the array is clamped, never read past it.
    /// telemetry.wheel_count = 1000;
    /// assert_eq!(telemetry.wheels().len(), MAX_WHEELS);
    /// ```
    pub fn wheels(&self) -> &[f64] {
        let n = (self.wheel_count as usize).min(MAX_WHEELS);
        &self.wheel_angular_velocity_rad_s[..n]
    }
}
