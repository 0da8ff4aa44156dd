//! Per-wheel traction force, eq. 7 divided among the wheels (MODEL.md
//! section 3): `F_k = -(m r w sdot_k + m g sin(theta_y)) / n_w`.
//!
//! Deviation, stated in MODEL.md: the paper's curves come from one wheel
//! under about a quarter of the rover's weight, so the curve input is the
//! per-wheel share of eq. 7.

use super::rover::RoverParams;

/// Eq. 7 per wheel at one pitch, with the pitch's sine taken once: the
/// force is affine in the curve's slip rate, `F_k = slope * sdot_k + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionAtPitch {
    slope_n_s: f64,
    offset_n: f64,
}

impl TractionAtPitch {
    /// The traction line of `rover` on a slope of `pitch_rad` (eq. 7).
    #[inline]
    pub fn new(rover: &RoverParams, pitch_rad: f64) -> Self {
        let m = rover.mass_kg;
        let wheels = f64::from(rover.wheel_count);
        Self {
            slope_n_s: -m * rover.rim_speed_m_s() / wheels,
            offset_n: -m * rover.gravity_m_s2 * pitch_rad.sin() / wheels,
        }
    }

    /// Per-wheel force for curve slip rate `slip_rate_per_s`, newtons.
    #[inline]
    pub fn force_n(&self, slip_rate_per_s: f64) -> f64 {
        self.slope_n_s * slip_rate_per_s + self.offset_n
    }
}

/// Traction force on one wheel, newtons, for curve slip rate `slip_rate_per_s`
/// at pitch `pitch_rad` (negative when ascending).
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::traction::{TractionAtPitch, per_wheel_traction_force_n};
///
/// let rover = *Profile::builtin()?.traversability.rover();
/// // Level ground at no slip rate: no force.
/// assert_eq!(per_wheel_traction_force_n(&rover, 0.0, 0.0), 0.0);
/// // Ascending (negative pitch) pushes the wheel forward: F = -m g sin(theta) / n_w.
/// let up = per_wheel_traction_force_n(&rover, 0.0, -0.1);
/// let by_hand = -rover.mass_kg * rover.gravity_m_s2 * (-0.1f64).sin() / 4.0;
/// assert!((up - by_hand).abs() < 1e-12);
/// assert_eq!(TractionAtPitch::new(&rover, -0.1).force_n(0.0), up);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[inline]
pub fn per_wheel_traction_force_n(rover: &RoverParams, slip_rate_per_s: f64, pitch_rad: f64) -> f64 {
    TractionAtPitch::new(rover, pitch_rad).force_n(slip_rate_per_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rover::paper_rover;

    #[test]
    fn force_by_hand_on_a_ten_degree_ascent() {
        let rover = paper_rover();
        // m r w = 38.5 * 0.09 * 0.174533 = 0.604756; m g sin(-10deg) = -65.5849.
        let f = per_wheel_traction_force_n(&rover, 5.0, -10f64.to_radians());
        let by_hand = -(0.604_756_4 * 5.0 - 65.584_93) / 4.0;
        assert!((f - by_hand).abs() < 1e-3, "{f} vs {by_hand}");
        assert!(f > 0.0, "climbing needs forward traction");
    }

    #[test]
    fn on_level_ground_only_the_slip_rate_term_remains() {
        let rover = paper_rover();
        let f = per_wheel_traction_force_n(&rover, -20.0, 0.0);
        assert!((f - 0.604_756_4 * 20.0 / 4.0).abs() < 1e-5);
    }
}
