//! The sand of the closed loop, MODEL.md section 8: the quasi-static slip
//! `s*(theta, sdot)` that a curve set gives at pitch `theta` and slip rate
//! `sdot`, and the rate that a change of terrain imposes. The simulated
//! rover (`crate::sim`) drives on it, and a planner that predicts slip the
//! way the sand produces it calls the same functions.
//!
//! - `s*(theta, sdot)`: each curve at its own per-wheel force `F_k(theta)`
//!   (eq. 7, section 3, clamped), interpolated linearly in `sdot` between
//!   the two curves whose `sdot_k` bracket it; beyond the ends, the end
//!   curve. At `sdot = 0` it lies between the curves nearest 0 from either
//!   side (their mean for Table 2's +-0.01 /s).
//! - The steady slip `s0(theta) = s*(theta, 0)`: what the sand gives on
//!   ground whose slope does not change.
//! - The imposed rate: driving at body speed `v` from a pose whose steady
//!   slip is `s0_from` to one `length_m` further on with `s0_to`, the
//!   terrain changes the steady slip at `(s0_to - s0_from) v / length_m`
//!   per second.

use super::curve::CurveSet;
use super::rover::RoverParams;

/// The slips of the bracketing curves at `pitch_rad` and the upper weight.
fn bracketed(
    curves: &CurveSet,
    rover: &RoverParams,
    pitch_rad: f64,
    slip_rate_per_s: f64,
) -> (f64, f64, f64) {
    bracketed_with(curves, slip_rate_per_s, |p| {
        slip_by_rate(curves, rover, p, pitch_rad)
    })
}

/// The slip of the curve at position `position` of [`CurveSet::by_rate`]
/// at `pitch_rad`, what [`quasi_static_with`] reads.
pub fn slip_by_rate(curves: &CurveSet, rover: &RoverParams, position: usize, pitch_rad: f64) -> f64 {
    // A curve whose index is missing cannot happen in a valid set; the
    // conservative value stands in for it.
    curves
        .by_rate()
        .get(position)
        .and_then(|&k| curves.slip_of(rover, k, pitch_rad))
        .unwrap_or(1.0)
}

/// The bracketing curves' slips, read through `slip_at(position)`, and the
/// upper weight.
#[inline]
fn bracketed_with(
    curves: &CurveSet,
    slip_rate_per_s: f64,
    slip_at: impl Fn(usize) -> f64,
) -> (f64, f64, f64) {
    curves.bracket(slip_rate_per_s).slips(slip_at)
}

/// `s*(theta, sdot)` with the curves' slips at `theta` read through
/// `slip_at(position)` (position in [`CurveSet::by_rate`]): what
/// [`quasi_static_slip`] computes with `slip_at` = [`slip_by_rate`], and what
/// a planner's table of those slips computes with its own.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::sand::{quasi_static_slip, quasi_static_with, slip_by_rate};
///
/// let t = Profile::builtin()?.traversability;
/// let (curves, rover) = (t.curves(), t.rover());
/// let pitch = -4f64.to_radians();
/// let of = |p: usize| slip_by_rate(curves, rover, p, pitch);
/// for rate in [-0.3, -0.015, 0.0, 0.03, 0.5] {
///     assert_eq!(quasi_static_with(curves, rate, of), quasi_static_slip(curves, rover, pitch, rate));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[inline]
pub fn quasi_static_with(curves: &CurveSet, slip_rate_per_s: f64, slip_at: impl Fn(usize) -> f64) -> f64 {
    curves.bracket(slip_rate_per_s).slip(slip_at)
}

/// `s*(theta, sdot)`: the quasi-static slip of `curves` at `pitch_rad` and
/// slip rate `slip_rate_per_s` (1/s), a ratio in the curves' clamp.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::sand::{imposed_rate_per_s, quasi_static_slip, quasi_static_spread, steady_slip};
///
/// let t = Profile::builtin()?.traversability;
/// let (curves, rover) = (t.curves(), t.rover());
/// let pitch = -5f64.to_radians();
/// // The steady slip is the quasi-static slip at rate 0, a ratio in [0, 1].
/// let s0 = steady_slip(curves, rover, pitch);
/// assert_eq!(quasi_static_slip(curves, rover, pitch, 0.0), s0);
/// assert!((0.0..=1.0).contains(&s0));
/// // Beyond the fastest curve the end curve stands: no spread.
/// assert_eq!(quasi_static_spread(curves, rover, pitch, 5.0), 0.0);
/// // Steady slip from 0.1 to 0.2 over 0.5 m at 0.1 m/s: 0.02 /s.
/// assert!((imposed_rate_per_s(0.1, 0.2, 0.5, 0.1) - 0.02).abs() < 1e-15);
/// assert_eq!(imposed_rate_per_s(0.1, 0.2, 0.0, 0.1), 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn quasi_static_slip(
    curves: &CurveSet,
    rover: &RoverParams,
    pitch_rad: f64,
    slip_rate_per_s: f64,
) -> f64 {
    quasi_static_with(curves, slip_rate_per_s, |p| {
        slip_by_rate(curves, rover, p, pitch_rad)
    })
}

/// The spread behind `s*(theta, sdot)`: the population standard deviation
/// of the two curves it interpolates between, weighted as it weighs them,
/// `sqrt(f (1 - f)) |s_hi - s_lo|` (0 beyond the ends). The risk term of
/// the sand's predictions (`cost.risk-std`) scales it.
pub fn quasi_static_spread(
    curves: &CurveSet,
    rover: &RoverParams,
    pitch_rad: f64,
    slip_rate_per_s: f64,
) -> f64 {
    let (a, b, f) = bracketed(curves, rover, pitch_rad, slip_rate_per_s);
    (f * (1.0 - f)).sqrt() * (b - a).abs()
}

/// `s0(theta) = s*(theta, 0)`: the sand's slip where the slope does not change.
pub fn steady_slip(curves: &CurveSet, rover: &RoverParams, pitch_rad: f64) -> f64 {
    quasi_static_slip(curves, rover, pitch_rad, 0.0)
}

/// Step of the central difference in [`steady_slip_slope`], radians.
pub const SLOPE_STEP_RAD: f64 = 1e-4;

/// `ds0/dtheta`: how fast the steady slip changes with pitch, per radian
/// (a central difference over [`SLOPE_STEP_RAD`] either side).
pub fn steady_slip_slope(curves: &CurveSet, rover: &RoverParams, pitch_rad: f64) -> f64 {
    (steady_slip(curves, rover, pitch_rad + SLOPE_STEP_RAD)
        - steady_slip(curves, rover, pitch_rad - SLOPE_STEP_RAD))
        / (2.0 * SLOPE_STEP_RAD)
}

/// The slip jump a turn in place of 45 degrees causes at a pose of
/// `pitch_rad` and `roll_rad`: turning by `dh` on a slope changes the pitch
/// by about `|roll| dh` (the slope's cross component), so the steady slip by
/// `|ds0/dtheta| |roll| dh`, with `dh = pi / 4` for a grid path's turn.
pub fn turn_exposure(curves: &CurveSet, rover: &RoverParams, pitch_rad: f64, roll_rad: f64) -> f64 {
    std::f64::consts::FRAC_PI_4 * steady_slip_slope(curves, rover, pitch_rad).abs() * roll_rad.abs()
}

/// The slip rate (1/s) that the terrain imposes on a rover driving at
/// `speed_m_s` from steady slip `s0_from` to `s0_to`, `length_m` further on.
pub fn imposed_rate_per_s(s0_from: f64, s0_to: f64, length_m: f64, speed_m_s: f64) -> f64 {
    if length_m > 0.0 {
        (s0_to - s0_from) * speed_m_s / length_m
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Profile;

    #[test]
    fn at_zero_rate_the_sand_is_midway_between_the_curves_nearest_zero() {
        let t = Profile::builtin().unwrap().traversability;
        let (curves, rover) = (t.curves(), t.rover());
        let rate = |k: usize| curves.curves()[k].slip_rate_per_s();
        let plus = (0..curves.len()).find(|&k| rate(k) == 0.01).unwrap();
        let minus = (0..curves.len()).find(|&k| rate(k) == -0.01).unwrap();
        for deg in [-8.0f64, -3.0, 0.0, 4.0, 9.0] {
            let pitch = deg.to_radians();
            let mean = (curves.slip_of(rover, plus, pitch).unwrap()
                + curves.slip_of(rover, minus, pitch).unwrap())
                / 2.0;
            assert!(
                (steady_slip(curves, rover, pitch) - mean).abs() < 1e-12,
                "{deg} deg"
            );
        }
    }

    #[test]
    fn the_rate_interpolates_between_bracketing_curves_and_holds_at_the_ends() {
        let t = Profile::builtin().unwrap().traversability;
        let (curves, rover) = (t.curves(), t.rover());
        let pitch = -6f64.to_radians();
        let of = |r: f64| {
            let k = (0..curves.len())
                .find(|&k| curves.curves()[k].slip_rate_per_s() == r)
                .unwrap();
            curves.slip_of(rover, k, pitch).unwrap()
        };
        // A third of the way from 0.02 to 0.05.
        let expected = of(0.02) * (2.0 / 3.0) + of(0.05) / 3.0;
        assert!((quasi_static_slip(curves, rover, pitch, 0.03) - expected).abs() < 1e-12);
        // Exactly on a curve's rate: that curve.
        assert!((quasi_static_slip(curves, rover, pitch, 0.1) - of(0.1)).abs() < 1e-12);
        // Beyond the ends: the end curves, with no spread.
        assert_eq!(quasi_static_slip(curves, rover, pitch, 3.0), of(0.2));
        assert_eq!(quasi_static_slip(curves, rover, pitch, -3.0), of(-0.2));
        assert_eq!(quasi_static_spread(curves, rover, pitch, 3.0), 0.0);
        // Midway between +-0.01: half their difference.
        let half = (of(0.01) - of(-0.01)).abs() / 2.0;
        assert!((quasi_static_spread(curves, rover, pitch, 0.0) - half).abs() < 1e-12);
        // A steady 6 degree climb slips far more than level ground.
        assert!(steady_slip(curves, rover, pitch) > 0.4);
        assert!(steady_slip(curves, rover, 0.0) < 0.1);
    }

    #[test]
    fn turning_exposes_the_rover_where_slip_follows_pitch_and_the_ground_is_cross_sloped() {
        let t = Profile::builtin().unwrap().traversability;
        let (curves, rover) = (t.curves(), t.rover());
        let climb = -6f64.to_radians();
        // On a climb the sand's slip rises with pitch; on a descent it is 0.
        assert!(steady_slip_slope(curves, rover, climb) < -1.0);
        assert!(steady_slip_slope(curves, rover, 6f64.to_radians()).abs() < 1e-6);
        let roll = 3f64.to_radians();
        let by_hand = std::f64::consts::FRAC_PI_4 * steady_slip_slope(curves, rover, climb).abs() * roll;
        assert!((turn_exposure(curves, rover, climb, -roll) - by_hand).abs() < 1e-12);
        // No cross slope, no exposure.
        assert_eq!(turn_exposure(curves, rover, climb, 0.0), 0.0);
        // The slope by hand: a 45 degree turn at 3 degrees of roll changes the
        // pitch by about 2.4 degrees; compare the steady slips directly.
        let turned = climb - std::f64::consts::FRAC_PI_4 * roll;
        let jump = (steady_slip(curves, rover, turned) - steady_slip(curves, rover, climb)).abs();
        assert!((jump - by_hand).abs() < 0.2 * by_hand, "{jump} vs {by_hand}");
    }

    #[test]
    fn the_imposed_rate_is_the_change_of_steady_slip_over_the_drive_time() {
        // 0.1 of steady slip gained over 0.1 m at 0.0157 m/s: 6.37 s, 0.0157 /s.
        let q = imposed_rate_per_s(0.2, 0.3, 0.1, 0.0157);
        assert!((q - 0.0157).abs() < 1e-12);
        assert_eq!(imposed_rate_per_s(0.2, 0.3, 0.0, 0.0157), 0.0);
        assert!(imposed_rate_per_s(0.3, 0.2, 0.1, 0.0157) < 0.0);
    }
}
