//! Rover parameters used by the traction (eq. 7) and pose (eq. 9-14) models.

use super::bounds::ParamError;

/// Geometry and drive of the rover. Angles in radians, SI units.
///
/// ```
/// use slipnav::model::RoverParams;
///
/// let rover = RoverParams {
///     mass_kg: 38.5,
///     wheel_count: 4,
///     wheel_radius_m: 0.09,
///     l_front_m: 0.2,
///     l_rear_m: 0.2,
///     track_m: 0.4,
///     body_height_m: 0.15,
///     wheel_angular_velocity_rad_s: 10f64.to_radians(),
///     gravity_m_s2: 9.81,
/// };
/// assert_eq!(rover.checked(), Ok(rover));
/// assert_eq!(rover.wheelbase_m(), 0.4);
/// let e = RoverParams { mass_kg: 0.0, ..rover }.checked().unwrap_err();
/// assert_eq!(e.to_string(), "rover.mass_kg must be in (0, 10000], got 0");
/// let e = RoverParams { l_front_m: 0.0, l_rear_m: 0.0, ..rover }.checked().unwrap_err();
/// assert_eq!(e.to_string(), "rover.l_front_m plus l_rear_m must be > 0");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoverParams {
    /// Mass `m`, kg.
    pub mass_kg: f64,
    /// Wheels `n_w` sharing the traction force.
    pub wheel_count: u32,
    /// Wheel radius `r`, m.
    pub wheel_radius_m: f64,
    /// Distance from the body centre to the front axle (`l_f`).
    pub l_front_m: f64,
    /// Distance from the body centre to the rear axle (`l_r`).
    pub l_rear_m: f64,
    /// Distance between left and right wheels (`T`).
    pub track_m: f64,
    /// Body height above the axles (`H`).
    pub body_height_m: f64,
    /// Wheel angular velocity `w`, rad/s.
    pub wheel_angular_velocity_rad_s: f64,
    /// Gravity `g`, m/s^2.
    pub gravity_m_s2: f64,
}

impl RoverParams {
    /// These parameters if every one is finite and within its plausible
    /// range (the profile's [`bounds`](super::bounds), the wheel's
    /// angular velocity in rad/s) and the wheelbase is positive.
    pub fn checked(self) -> Result<Self, ParamError> {
        use super::bounds::*;
        in_range("rover.mass_kg", self.mass_kg, MASS_KG)?;
        let [lo, hi] = WHEEL_COUNT;
        if !(lo..=hi).contains(&self.wheel_count) {
            return Err(ParamError::OutOfRange {
                name: "rover.wheel_count",
                reason: format!("must be in [{lo}, {hi}], got {}", self.wheel_count),
            });
        }
        in_range("rover.wheel_radius_m", self.wheel_radius_m, WHEEL_RADIUS_M)?;
        in_range("rover.l_front_m", self.l_front_m, AXLE_OFFSET_M)?;
        in_range("rover.l_rear_m", self.l_rear_m, AXLE_OFFSET_M)?;
        in_range("rover.track_m", self.track_m, TRACK_M)?;
        in_range("rover.body_height_m", self.body_height_m, BODY_HEIGHT_M)?;
        in_range(
            "rover.wheel_angular_velocity_rad_s",
            self.wheel_angular_velocity_rad_s,
            WHEEL_ANGULAR_VELOCITY_DEG_S.to_radians(),
        )?;
        in_range("rover.gravity_m_s2", self.gravity_m_s2, GRAVITY_M_S2)?;
        if self.wheelbase_m() <= 0.0 {
            return Err(ParamError::NoWheelbase);
        }
        Ok(self)
    }

    /// Wheelbase `l_f + l_r`.
    pub fn wheelbase_m(&self) -> f64 {
        self.l_front_m + self.l_rear_m
    }

    /// Radius of the circle the wheels sweep when the rover turns in place:
    /// the body centre to its farthest wheel contact, metres.
    pub fn turning_radius_m(&self) -> f64 {
        self.l_front_m.max(self.l_rear_m).hypot(self.track_m / 2.0)
    }

    /// Wheel rim speed `r w`, m/s.
    pub fn rim_speed_m_s(&self) -> f64 {
        self.wheel_radius_m * self.wheel_angular_velocity_rad_s
    }
}

/// The paper's rover (MODEL.md section 6), for unit tests of the model.
#[cfg(test)]
pub(crate) fn paper_rover() -> RoverParams {
    RoverParams {
        mass_kg: 38.5,
        wheel_count: 4,
        wheel_radius_m: 0.09,
        l_front_m: 0.2,
        l_rear_m: 0.2,
        track_m: 0.4,
        body_height_m: 0.15,
        wheel_angular_velocity_rad_s: 10f64.to_radians(),
        gravity_m_s2: 9.81,
    }
}
