//! Slip ratio and slip rate, eq. 1-4 of Sakayori & Ishigami (2024).

/// Slip ratio (eq. 1): `1 - v/(r w)` while driving (`v <= r w`), else
/// `r w / v - 1` (skid). Zero when both speeds are zero.
///
/// ```
/// use slipnav::model::slip::{slip_rate_per_s, slip_ratio};
///
/// // Rim speed 0.1 m/s, body speed 0.09 m/s: 10 % slip.
/// assert!((slip_ratio(0.09, 0.1, 1.0) - 0.1).abs() < 1e-12);
/// assert_eq!(slip_ratio(0.0, 0.1, 0.0), 0.0);
/// // From 10 % to 20 % in half a second: 0.2 /s.
/// assert!((slip_rate_per_s(0.1, 0.2, 0.5) - 0.2).abs() < 1e-12);
/// ```
pub fn slip_ratio(v_x_m_s: f64, wheel_radius_m: f64, wheel_angular_velocity_rad_s: f64) -> f64 {
    let rim = wheel_radius_m * wheel_angular_velocity_rad_s;
    if v_x_m_s <= rim {
        if rim == 0.0 { 0.0 } else { 1.0 - v_x_m_s / rim }
    } else {
        // v > rim >= ... so v is non-zero here.
        rim / v_x_m_s - 1.0
    }
}

/// Slip rate (eq. 2) as the finite difference of two slip ratios `dt_s` apart.
pub fn slip_rate_per_s(previous_slip: f64, slip: f64, dt_s: f64) -> f64 {
    (slip - previous_slip) / dt_s
}

/// Slip rate at constant wheel speed (eq. 3): `ds/dt = -(dv_x/dt) / (r w)`,
/// valid in the driving regime of eq. 1.
pub fn slip_rate_at_constant_wheel_speed(
    acceleration_m_s2: f64,
    wheel_radius_m: f64,
    wheel_angular_velocity_rad_s: f64,
) -> f64 {
    -acceleration_m_s2 / (wheel_radius_m * wheel_angular_velocity_rad_s)
}

/// Inverse of eq. 3: the body acceleration that a slip rate implies at
/// constant wheel speed, `dv_x/dt = -r w ds/dt`; `m` times it is the
/// inertial term of the traction force (eq. 7).
pub fn acceleration_from_slip_rate(
    slip_rate_per_s: f64,
    wheel_radius_m: f64,
    wheel_angular_velocity_rad_s: f64,
) -> f64 {
    -wheel_radius_m * wheel_angular_velocity_rad_s * slip_rate_per_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slip_ratio_driving_and_skidding_by_hand() {
        // r w = 0.09 * 2 = 0.18 m/s.
        assert!((slip_ratio(0.09, 0.09, 2.0) - 0.5).abs() < 1e-12);
        assert!((slip_ratio(0.0, 0.09, 2.0) - 1.0).abs() < 1e-12);
        assert!((slip_ratio(0.18, 0.09, 2.0)).abs() < 1e-12);
        // Skid: v = 0.36 > 0.18 gives 0.18/0.36 - 1 = -0.5.
        assert!((slip_ratio(0.36, 0.09, 2.0) + 0.5).abs() < 1e-12);
        assert_eq!(slip_ratio(0.0, 0.09, 0.0), 0.0);
    }

    #[test]
    fn slip_rate_of_a_decelerating_rover_is_positive() {
        // Decelerating at 0.018 m/s^2 with r w = 0.18: ds/dt = +0.1 per s.
        let rate = slip_rate_at_constant_wheel_speed(-0.018, 0.09, 2.0);
        assert!((rate - 0.1).abs() < 1e-12);
        assert!((acceleration_from_slip_rate(rate, 0.09, 2.0) + 0.018).abs() < 1e-12);
        // And eq. 2 agrees with eq. 3 over a step at constant w.
        let dt = 0.1;
        let s0 = slip_ratio(0.10, 0.09, 2.0);
        let s1 = slip_ratio(0.10 - 0.018 * dt, 0.09, 2.0);
        assert!((slip_rate_per_s(s0, s1, dt) - rate).abs() < 1e-9);
    }
}
