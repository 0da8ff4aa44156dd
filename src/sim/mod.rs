//! A ground-truth rover, pure (no clock, no I/O): it stands in for the
//! paper's dynamics simulator. It follows the published plan over the true
//! terrain at the profile's wheel angular velocity and emits rover state and
//! wheel telemetry every `dt_s` of sim time (10 Hz by default) with seeded
//! noise.
//!
//! Slip (MODEL.md section 8). The true curve set gives the sand's
//! quasi-static slip `s*(theta, sdot)` and its steady slip
//! `s0(theta) = s*(theta, 0)` ([`crate::model::sand`]). The rate that drives
//! the sand is the one the terrain imposes, not the slip's own derivative:
//! `q(t) = d/dt s0(theta(t))`, the finite difference over the step of the
//! steady slip at the rover's pitch, low-passed with time constant `tau`
//! (`slip_time_constant_s`). The slip follows `s*(theta, q)` with the same
//! lag: `tau ds/dt = s*(theta, q) - s`, both stepped explicitly
//! (`x_n = x_(n-1) + (target - x_(n-1)) dt / tau`, with `dt <= tau` a convex
//! step, so `s` stays within the curves' [0, 1]). On steady ground `q`
//! decays to 0 and the slip settles at `s0` with a slip rate of one sign
//! (feeding `ds/dt` back into `s*` instead chatters between the +0.01 and
//! -0.01 /s curves every step). The reported slip rate is `ds/dt`.
//! The body velocity is `v = r w (1 - s)` (eq. 1, driving).
//!
//! How it differs from the paper's simulator: no wheel-soil terramechanics,
//! no sinkage or body dynamics; the rover turns in place towards the next
//! waypoint at its skid-steered yaw rate `2 r w / T` while the heading
//! error is over 5 degrees (the turn takes time, the slip state holds, and
//! the slip statistics are over driving time only), then drives straight
//! at it; one slip for all wheels.

mod stats;
mod turn;

pub use stats::DriveStats;
pub use turn::TURN_TOLERANCE_RAD;

use crate::model::sand::{quasi_static_slip, steady_slip};
use crate::model::{CurveSet, RoverParams, pose_at_point};
use crate::rng::Gaussian;
use crate::terrain::Dem;
use thiserror::Error;

/// Simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Sim time per step, seconds (0.1 = 10 Hz telemetry).
    pub dt_s: f64,
    /// Time constant of the slip transient, seconds.
    pub slip_time_constant_s: f64,
    /// Wheel encoder noise, standard deviation as a fraction of `w`.
    pub wheel_noise_fraction: f64,
    /// Odometry velocity noise, standard deviation as a fraction of `r w`.
    pub odometry_noise_fraction: f64,
    /// IMU pitch noise, standard deviation, radians.
    pub pitch_noise_rad: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl SimConfig {
    /// 10 Hz, tau = 1 s, 0.2 % encoder and 0.5 % odometry noise, 0.001 rad pitch noise.
    pub const DEFAULT: Self = Self {
        dt_s: 0.1,
        slip_time_constant_s: 1.0,
        wheel_noise_fraction: 0.002,
        odometry_noise_fraction: 0.005,
        pitch_noise_rad: 0.001,
        seed: 1,
    };
}

/// The simulator could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A step that is not positive or longer than the slip time constant.
    #[error("sim step must be positive and at most the slip time constant, got dt {dt_s} s, tau {tau_s} s")]
    Step {
        /// The step, seconds.
        dt_s: f64,
        /// The slip time constant, seconds.
        tau_s: f64,
    },
    /// Noise that is negative or not finite.
    #[error("sim noise must be finite and non-negative")]
    Noise,
    /// A start off the true terrain.
    #[error("rover start ({x_m}, {y_m}) m is not on the true terrain")]
    StartOffMap {
        /// Start x, metres.
        x_m: f64,
        /// Start y, metres.
        y_m: f64,
    },
    /// A wheel angular velocity that is not positive.
    #[error("the rover's wheel angular velocity must be positive, got {0} rad/s")]
    WheelSpeed(f64),
}

/// What the simulated rover is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoverStatus {
    /// No plan yet: the sim clock has not started.
    Waiting,
    /// Following a plan.
    Driving,
    /// Told to hold: standing.
    Holding,
    /// At the goal of its plan.
    Arrived,
    /// Its pose on the true terrain is invalid: it cannot move.
    Stuck,
}

/// Ground truth after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueState {
    /// Sim time, seconds.
    pub time_s: f64,
    /// Position `[x, y]`, map metres.
    pub position_m: [f64; 2],
    /// Heading, radians from east, counter-clockwise.
    pub heading_rad: f64,
    /// Body forward velocity, m/s.
    pub forward_velocity_m_s: f64,
    /// Pitch, radians (negative ascending).
    pub pitch_rad: f64,
    /// Roll, radians.
    pub roll_rad: f64,
    /// Distance driven, metres.
    pub odometer_m: f64,
    /// True slip ratio.
    pub slip: f64,
    /// True slip rate `ds/dt`, 1/s.
    pub slip_rate_per_s: f64,
    /// The slip rate the terrain imposes on the sand (`q`, low-passed), 1/s.
    pub imposed_rate_per_s: f64,
    /// What the rover is doing.
    pub status: RoverStatus,
    /// Mean true slip over the driving steps so far.
    pub slip_mean: f64,
    /// Largest true slip so far.
    pub slip_max: f64,
    /// Mean `|slip rate|` so far, 1/s.
    pub slip_rate_mean_abs_per_s: f64,
    /// What a run measures (MODEL.md section 8), over the driving steps so far.
    pub stats: DriveStats,
}

/// Telemetry of a step, with noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelReading {
    /// Sim time, seconds.
    pub time_s: f64,
    /// Per wheel, rad/s (the first `wheel_count` entries are used).
    pub wheel_angular_velocity_rad_s: [f64; MAX_SIM_WHEELS],
    /// Wheels of the rover.
    pub wheel_count: usize,
    /// Body forward velocity from odometry, m/s.
    pub body_forward_velocity_m_s: f64,
    /// Body pitch, radians (negative ascending).
    pub pitch_rad: f64,
}

/// Waypoints of a new plan searched for the one nearest the rover.
const LOOK_AHEAD_WAYPOINTS: usize = 16;

/// Wheels the simulator reports at most.
pub const MAX_SIM_WHEELS: usize = 8;

/// The simulated rover; memory is fixed at construction.
#[derive(Debug)]
pub struct SimRover {
    terrain: Dem,
    rover: RoverParams,
    curves: CurveSet,
    config: SimConfig,
    noise: Gaussian,
    position_m: [f64; 2],
    heading_rad: f64,
    slip: f64,
    slip_rate_per_s: f64,
    /// The rate the terrain imposes, low-passed (`q`), 1/s.
    imposed_rate_per_s: f64,
    /// The steady slip at the pitch of the step before.
    steady_before: f64,
    time_s: f64,
    odometer_m: f64,
    /// The plan being followed (capacity fixed at construction).
    path: Vec<[f64; 2]>,
    next: usize,
    status: RoverStatus,
    last_pose: (f64, f64),
    stats: DriveStats,
}

impl SimRover {
    /// A rover at `start_m` facing `heading_rad` on the true `terrain`,
    /// with the true `curves` (which may differ from the planner's).
    ///
    /// ```rust
    /// use slipnav::config::Profile;
    /// use slipnav::sim::{RoverStatus, SimConfig, SimError, SimRover};
    /// use slipnav::terrain::Dem;
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let ground = Dem::flat(20, 20, 0.1, 0.0)?;
    /// let sim = SimRover::new(ground.clone(), *t.rover(), t.curves().clone(), SimConfig::DEFAULT, [0.5, 0.5], 0.0)?;
    /// assert_eq!(sim.status(), RoverStatus::Waiting);
    /// assert_eq!(sim.position_m(), [0.5, 0.5]);
    /// // A start off the terrain is refused.
    /// let off = SimRover::new(ground, *t.rover(), t.curves().clone(), SimConfig::DEFAULT, [5.0, 0.5], 0.0);
    /// assert!(matches!(off, Err(SimError::StartOffMap { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        terrain: Dem,
        rover: RoverParams,
        curves: CurveSet,
        config: SimConfig,
        start_m: [f64; 2],
        heading_rad: f64,
    ) -> Result<Self, SimError> {
        let tau = config.slip_time_constant_s;
        if !(config.dt_s > 0.0 && tau.is_finite() && config.dt_s <= tau) {
            return Err(SimError::Step {
                dt_s: config.dt_s,
                tau_s: tau,
            });
        }
        let noise_ok = |x: f64| x.is_finite() && x >= 0.0;
        if !(noise_ok(config.wheel_noise_fraction)
            && noise_ok(config.odometry_noise_fraction)
            && noise_ok(config.pitch_noise_rad))
        {
            return Err(SimError::Noise);
        }
        if !(rover.wheel_angular_velocity_rad_s.is_finite() && rover.wheel_angular_velocity_rad_s > 0.0) {
            return Err(SimError::WheelSpeed(rover.wheel_angular_velocity_rad_s));
        }
        if pose_at_point(&terrain, &rover, start_m, heading_rad.sin_cos()).is_none() {
            return Err(SimError::StartOffMap {
                x_m: start_m[0],
                y_m: start_m[1],
            });
        }
        let capacity = terrain.cell_count();
        let mut sim = Self {
            terrain,
            rover,
            curves,
            config,
            noise: Gaussian::new(config.seed),
            position_m: start_m,
            heading_rad,
            slip: 0.0,
            slip_rate_per_s: 0.0,
            imposed_rate_per_s: 0.0,
            steady_before: 0.0,
            time_s: 0.0,
            odometer_m: 0.0,
            path: Vec::with_capacity(capacity),
            next: 0,
            status: RoverStatus::Waiting,
            last_pose: (0.0, 0.0),
            stats: DriveStats::default(),
        };
        // Start settled: the slip the ground under the rover gives at rate 0.
        sim.last_pose = sim.pose_here().unwrap_or((0.0, 0.0));
        sim.slip = sim.steady_slip(sim.last_pose.1);
        sim.steady_before = sim.slip;
        Ok(sim)
    }

    /// The true terrain.
    pub fn terrain(&self) -> &Dem {
        &self.terrain
    }

    /// What the rover is doing.
    pub fn status(&self) -> RoverStatus {
        self.status
    }

    /// Position `[x, y]`, map metres.
    pub fn position_m(&self) -> [f64; 2] {
        self.position_m
    }

    /// Follows `waypoints` (map metres, from the rover's cell to the goal)
    /// from now on; an empty plan means hold. Waypoints beyond the capacity
    /// fixed at construction (one per map cell) are dropped.
    pub fn set_path(&mut self, waypoints: impl IntoIterator<Item = [f64; 2]>) {
        self.path.clear();
        let capacity = self.path.capacity();
        for point in waypoints.into_iter().take(capacity) {
            self.path.push(point);
        }
        // The plan starts at the cell the planner last knew the rover in,
        // which may lie behind it by now: head for the waypoint after the
        // nearest one (looked for among the first few), never back.
        let nearest = (0..self.path.len().min(LOOK_AHEAD_WAYPOINTS))
            .min_by(|&a, &b| {
                distance(self.path[a], self.position_m).total_cmp(&distance(self.path[b], self.position_m))
            })
            .unwrap_or(0);
        self.next = (nearest + 1).min(self.path.len().saturating_sub(1));
        match self.status {
            RoverStatus::Stuck => {}
            _ if self.path.is_empty() => {
                if self.status != RoverStatus::Waiting {
                    self.status = RoverStatus::Holding;
                }
            }
            _ => self.status = RoverStatus::Driving,
        }
    }

    /// The sand's quasi-static slip `s*(pitch, rate)` (MODEL.md section 8).
    pub fn quasi_static_slip(&self, pitch_rad: f64, rate_per_s: f64) -> f64 {
        quasi_static_slip(&self.curves, &self.rover, pitch_rad, rate_per_s)
    }

    /// The sand's steady slip `s0(pitch)`.
    pub fn steady_slip(&self, pitch_rad: f64) -> f64 {
        steady_slip(&self.curves, &self.rover, pitch_rad)
    }

    /// `(roll, pitch)` at the rover's point and heading, `None` when invalid.
    fn pose_here(&self) -> Option<(f64, f64)> {
        pose_at_point(
            &self.terrain,
            &self.rover,
            self.position_m,
            self.heading_rad.sin_cos(),
        )
        .map(|p| (p.roll_rad, p.pitch_rad))
    }

    /// Advances one step of `dt_s` and returns the truth and the telemetry.
    ///
    /// ```rust
    /// use slipnav::config::Profile;
    /// use slipnav::sim::{RoverStatus, SimConfig, SimRover};
    /// use slipnav::terrain::Dem;
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let ground = Dem::flat(20, 20, 0.1, 0.0)?;
    /// let mut sim = SimRover::new(ground, *t.rover(), t.curves().clone(), SimConfig::DEFAULT, [0.5, 0.5], 0.0)?;
    /// // Without a plan the rover stands and the clock does not run.
    /// assert_eq!(sim.step().0.time_s, 0.0);
    /// sim.set_path([[0.5, 0.5], [0.6, 0.5], [0.7, 0.5], [0.8, 0.5]]);
    /// let (truth, wheels) = sim.step();
    /// assert_eq!(truth.status, RoverStatus::Driving);
    /// assert_eq!(wheels.time_s, truth.time_s);
    /// assert!(truth.position_m[0] > 0.5 && truth.odometer_m > 0.0);
    /// // On level ground the slip stays within the curves' [0, 1].
    /// assert!((0.0..=1.0).contains(&truth.slip));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn step(&mut self) -> (TrueState, WheelReading) {
        let dt = self.config.dt_s;
        let mut velocity = 0.0;
        let mut wheel_speed = 0.0;
        // The clock runs from the first plan on, and stops at the goal.
        if matches!(self.status, RoverStatus::Driving | RoverStatus::Holding) {
            self.time_s += dt;
        }
        if self.status == RoverStatus::Driving {
            self.drive(dt, &mut velocity, &mut wheel_speed);
        }
        let truth = TrueState {
            time_s: self.time_s,
            position_m: self.position_m,
            heading_rad: self.heading_rad,
            forward_velocity_m_s: velocity,
            pitch_rad: self.last_pose.1,
            roll_rad: self.last_pose.0,
            odometer_m: self.odometer_m,
            slip: self.slip,
            slip_rate_per_s: if velocity > 0.0 { self.slip_rate_per_s } else { 0.0 },
            imposed_rate_per_s: if velocity > 0.0 {
                self.imposed_rate_per_s
            } else {
                0.0
            },
            status: self.status,
            slip_mean: self.stats.slip_mean(),
            slip_max: self.stats.slip_max(),
            slip_rate_mean_abs_per_s: self.stats.rate_mean_abs_per_s(),
            stats: self.stats,
        };
        let reading = self.telemetry(wheel_speed, velocity);
        (truth, reading)
    }

    fn drive(&mut self, dt: f64, velocity: &mut f64, wheel_speed: &mut f64) {
        // Waypoints already reached are passed (a tenth of a cell).
        let reach = 0.1 * self.terrain.resolution_m();
        while let Some(&target) = self.path.get(self.next) {
            if distance(self.position_m, target) > reach {
                break;
            }
            self.next += 1;
        }
        let Some(&target) = self.path.get(self.next) else {
            self.status = RoverStatus::Arrived;
            return;
        };
        let facing = (target[1] - self.position_m[1]).atan2(target[0] - self.position_m[0]);
        if self.turned_towards(facing, dt) {
            return;
        }
        self.heading_rad = facing;
        let Some((roll, pitch)) = self.pose_here() else {
            self.status = RoverStatus::Stuck;
            return;
        };
        self.last_pose = (roll, pitch);
        let tau = self.config.slip_time_constant_s;
        let steady = self.steady_slip(pitch);
        let raw_rate = (steady - self.steady_before) / dt;
        self.steady_before = steady;
        self.imposed_rate_per_s += (raw_rate - self.imposed_rate_per_s) * dt / tau;
        let settling_to = self.quasi_static_slip(pitch, self.imposed_rate_per_s);
        self.slip_rate_per_s = (settling_to - self.slip) / tau;
        self.slip = (self.slip + self.slip_rate_per_s * dt).clamp(0.0, 1.0);
        let w = self.rover.wheel_angular_velocity_rad_s;
        let v = self.rover.wheel_radius_m * w * (1.0 - self.slip);
        let step = (v * dt).min(distance(self.position_m, target));
        let (sin, cos) = self.heading_rad.sin_cos();
        let next = [self.position_m[0] + cos * step, self.position_m[1] + sin * step];
        // The wheels never leave valid terrain: a move onto an invalid pose
        // (off the map, onto no-data) does not happen.
        if pose_at_point(&self.terrain, &self.rover, next, (sin, cos)).is_none() {
            self.status = RoverStatus::Stuck;
            return;
        }
        self.position_m = next;
        self.odometer_m += step;
        *velocity = v;
        *wheel_speed = w;
        self.stats.push(self.slip, self.slip_rate_per_s, dt);
    }

    fn telemetry(&mut self, wheel_speed: f64, velocity: f64) -> WheelReading {
        let wheel_count = (self.rover.wheel_count as usize).min(MAX_SIM_WHEELS);
        let mut wheels = [0.0; MAX_SIM_WHEELS];
        for w in wheels.iter_mut().take(wheel_count) {
            *w = wheel_speed * (1.0 + self.config.wheel_noise_fraction * self.noise.next_standard());
        }
        let rim = self.rover.rim_speed_m_s();
        let moving = wheel_speed > 0.0;
        let odometry_noise = rim * self.config.odometry_noise_fraction * self.noise.next_standard();
        let pitch_noise = self.config.pitch_noise_rad * self.noise.next_standard();
        WheelReading {
            time_s: self.time_s,
            wheel_angular_velocity_rad_s: wheels,
            wheel_count,
            body_forward_velocity_m_s: if moving { velocity + odometry_noise } else { 0.0 },
            pitch_rad: self.last_pose.1 + pitch_noise,
        }
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests;
