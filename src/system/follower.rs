//! How the simulated rover takes plans and what it says: the role and the
//! lockstep loop share these, so that both obey a plan alike and publish
//! the same messages.

use crate::sim::{RoverStatus, SimRover, TrueState, WheelReading};
use slipnav_interfaces::{
    MAX_WHEELS, PLAN_HOLD, PLAN_NO_PATH, PLAN_TRUNCATED, PLAN_VALID, PlanHeader, ROVER_ARRIVED,
    ROVER_DRIVING, ROVER_HOLDING, ROVER_STUCK, ROVER_WAITING, RoverState, Stamp, Waypoint, WheelTelemetry,
};

/// The state message of a step.
pub fn state_message(truth: &TrueState, stamp: Stamp, plan_seq: u64) -> RoverState {
    RoverState {
        stamp,
        x_m: truth.position_m[0],
        y_m: truth.position_m[1],
        heading_rad: truth.heading_rad,
        forward_velocity_m_s: truth.forward_velocity_m_s,
        pitch_rad: truth.pitch_rad,
        roll_rad: truth.roll_rad,
        odometer_m: truth.odometer_m,
        true_slip: truth.slip,
        true_slip_rate_per_s: truth.slip_rate_per_s,
        true_slip_mean: truth.slip_mean,
        true_slip_max: truth.slip_max,
        true_slip_rate_mean_abs_per_s: truth.slip_rate_mean_abs_per_s,
        true_slip_std: truth.stats.slip_std(),
        true_slip_rate_std_per_s: truth.stats.rate_std_abs_per_s(),
        true_heading_change_rad: truth.stats.heading_change_rad(),
        true_turning_s: truth.stats.turning_s(),
        plan_seq,
        status: status_code(truth.status),
        reserved: 0,
    }
}

/// The `ROVER_*` code of a status.
pub fn status_code(status: RoverStatus) -> u32 {
    match status {
        RoverStatus::Waiting => ROVER_WAITING,
        RoverStatus::Driving => ROVER_DRIVING,
        RoverStatus::Holding => ROVER_HOLDING,
        RoverStatus::Arrived => ROVER_ARRIVED,
        RoverStatus::Stuck => ROVER_STUCK,
    }
}

/// The telemetry message of a step.
pub fn wheels_message(reading: &WheelReading, stamp: Stamp) -> WheelTelemetry {
    let count = reading.wheel_count.min(MAX_WHEELS);
    let mut wheels = [0.0; MAX_WHEELS];
    wheels[..count].copy_from_slice(&reading.wheel_angular_velocity_rad_s[..count]);
    WheelTelemetry {
        stamp,
        body_forward_velocity_m_s: reading.body_forward_velocity_m_s,
        pitch_rad: reading.pitch_rad,
        wheel_count: count as u32,
        reserved: 0,
        wheel_angular_velocity_rad_s: wheels,
    }
}

/// How the simulated rover takes plans: the role and the lockstep loop
/// (`super::lockstep`) share it, so that both obey a plan alike.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::sim::{RoverStatus, SimConfig, SimRover};
/// use slipnav::system::follower::PlanFollower;
/// use slipnav::terrain::Dem;
/// use slipnav_interfaces::{PLAN_NO_PATH, PLAN_VALID, PlanHeader, Waypoint};
///
/// let profile = Profile::builtin().unwrap();
/// let t = &profile.traversability;
/// let terrain = Dem::flat(20, 20, 0.1, 0.0).unwrap();
/// let mut sim =
///     SimRover::new(terrain, *t.rover(), t.curves().clone(), SimConfig::DEFAULT, [0.25, 1.0], 0.0).unwrap();
/// let mut follower = PlanFollower::default();
/// let path = [
///     Waypoint { x_m: 0.25, y_m: 1.0, row: 10, col: 2 },
///     Waypoint { x_m: 1.55, y_m: 1.0, row: 10, col: 15 },
/// ];
/// let valid = PlanHeader { status: PLAN_VALID, waypoint_count: 2, ..PlanHeader::default() };
/// follower.take(&mut sim, &valid, &path);
/// assert_eq!(sim.status(), RoverStatus::Driving);
/// // No path: the rover holds.
/// let none = PlanHeader { status: PLAN_NO_PATH, ..PlanHeader::default() };
/// follower.take(&mut sim, &none, &[]);
/// assert_ne!(sim.status(), RoverStatus::Driving);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlanFollower {
    /// The path being followed was cut at the edge of the observed terrain.
    partial: bool,
}

impl PlanFollower {
    /// Takes a plan whose (finite, checked) waypoints are `waypoints`: a
    /// valid one is followed, `NO_PATH` and `HOLD` stop the rover, any
    /// other status (stale, waiting) changes nothing.
    pub fn take(&mut self, sim: &mut SimRover, header: &PlanHeader, waypoints: &[Waypoint]) {
        if header.status & PLAN_VALID != 0 && !waypoints.is_empty() {
            sim.set_path(waypoints.iter().map(|w| [f64::from(w.x_m), f64::from(w.y_m)]));
            // A path cut at the edge of the observed terrain ends short of
            // the goal: its end is a place to hold.
            self.partial = header.status & PLAN_TRUNCATED != 0;
        } else if header.status & (PLAN_NO_PATH | PLAN_HOLD) != 0 {
            sim.set_path(std::iter::empty());
            self.partial = false;
        }
    }

    /// After a sim step: at the end of a truncated path the rover has not
    /// arrived but holds there (the state message says so).
    pub fn after_step(&mut self, sim: &mut SimRover, message: &mut RoverState) {
        if self.partial && message.status == ROVER_ARRIVED {
            sim.set_path(std::iter::empty());
            message.status = ROVER_HOLDING;
        }
    }
}
