//! Turns in place (MODEL.md section 8): a skid-steered rover, wheels at
//! `+w` on one side and `-w` on the other, turns at `omega_z = 2 r w / T`
//! while its heading error to the next waypoint is over
//! [`TURN_TOLERANCE_RAD`], without advancing.

use super::SimRover;
use crate::plan::wrap_angle;

/// A heading error above this turns the rover in place (MODEL.md section 8).
pub const TURN_TOLERANCE_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

impl SimRover {
    /// Turns one step towards `facing` when the heading error is over
    /// [`TURN_TOLERANCE_RAD`]; whether it did (then the rover does not drive
    /// this step).
    pub(super) fn turned_towards(&mut self, facing: f64, dt: f64) -> bool {
        let error = wrap_angle(facing - self.heading_rad);
        let turning = error.abs() > TURN_TOLERANCE_RAD;
        if turning {
            self.turn(error, dt);
        }
        turning
    }

    /// One step turning in place towards a heading `error` away: at the
    /// yaw rate, not advancing; the slip state holds, the pitch under the
    /// rover follows its heading, and the imposed-rate filter sees the
    /// change when driving resumes. The telemetry reports no forward wheel
    /// speed (the two sides' speeds cancel), so the estimator takes no
    /// sample of a turn. A heading on the way whose pose cannot be
    /// evaluated (a wheel over a no-data cell while it sweeps) keeps the
    /// last pose: only the heading the rover drives off at must be valid,
    /// as before turns took time.
    fn turn(&mut self, error: f64, dt: f64) {
        let most = self.yaw_rate_rad_s() * dt;
        let angle = error.clamp(-most, most);
        self.heading_rad = wrap_angle(self.heading_rad + angle);
        if let Some(pose) = self.pose_here() {
            self.last_pose = pose;
        }
        self.stats.push_turn(angle, dt);
    }

    /// The yaw rate of a turn in place, `2 r w / T`, rad/s.
    ///
    /// ```rust
    /// use slipnav::config::Profile;
    /// use slipnav::sim::{SimConfig, SimRover};
    /// use slipnav::terrain::Dem;
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let ground = Dem::flat(20, 20, 0.1, 0.0)?;
    /// let sim = SimRover::new(ground, *t.rover(), t.curves().clone(), SimConfig::DEFAULT, [1.0, 1.0], 0.0)?;
    /// // r 0.09 m, w 10 deg/s, track 0.4 m: 4.5 deg/s, a 45 degree turn in 10 s.
    /// assert!((sim.yaw_rate_rad_s().to_degrees() - 4.5).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn yaw_rate_rad_s(&self) -> f64 {
        2.0 * self.rover.wheel_radius_m * self.rover.wheel_angular_velocity_rad_s / self.rover.track_m
    }
}
