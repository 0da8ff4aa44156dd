//! Time statistics of a run's slip and slip rate (MODEL.md section 8).

/// What a run measures, over driving time (MODEL.md section 8): every
/// driving step of `dt` counts once, so these are time statistics, not
/// path-node ones.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveStats {
    steps: u64,
    slip_sum: f64,
    slip_square_sum: f64,
    slip_max: f64,
    rate_abs_sum: f64,
    rate_square_sum: f64,
    /// `sum(s dt)`, seconds: the energy proxy.
    slip_time_s: f64,
    /// Driving time, seconds.
    time_s: f64,
    /// Heading turned in place, radians (MODEL.md section 8: not driving).
    heading_change_rad: f64,
    /// Time spent turning in place, seconds.
    turning_s: f64,
}

impl DriveStats {
    /// Counts one driving step of `dt_s` at `slip` and `slip_rate_per_s`.
    ///
    /// ```rust
    /// use slipnav::sim::DriveStats;
    ///
    /// let mut stats = DriveStats::default();
    /// stats.push(0.2, 0.01, 0.1);
    /// stats.push(0.4, -0.03, 0.1);
    /// assert_eq!(stats.steps(), 2);
    /// assert!((stats.slip_mean() - 0.3).abs() < 1e-12);
    /// assert_eq!(stats.slip_max(), 0.4);
    /// assert!((stats.rate_mean_abs_per_s() - 0.02).abs() < 1e-12);
    /// // Saved as words and read back exactly.
    /// assert_eq!(DriveStats::from_words(&stats.to_words()), Some(stats));
    /// ```
    pub fn push(&mut self, slip: f64, slip_rate_per_s: f64, dt_s: f64) {
        self.steps += 1;
        self.slip_sum += slip;
        self.slip_square_sum += slip * slip;
        self.slip_max = self.slip_max.max(slip);
        self.rate_abs_sum += slip_rate_per_s.abs();
        self.rate_square_sum += slip_rate_per_s * slip_rate_per_s;
        self.slip_time_s += slip * dt_s;
        self.time_s += dt_s;
    }

    /// Counts one step of `dt_s` turning in place by `angle_rad` (either
    /// sign): heading and time, not slip (the slip statistics are over
    /// driving time).
    ///
    /// ```rust
    /// use slipnav::sim::DriveStats;
    ///
    /// let mut stats = DriveStats::default();
    /// stats.push_turn(-0.25, 0.1);
    /// stats.push_turn(0.5, 0.1);
    /// assert_eq!(stats.steps(), 0);
    /// assert!((stats.heading_change_rad() - 0.75).abs() < 1e-12);
    /// assert!((stats.turning_s() - 0.2).abs() < 1e-12);
    /// ```
    pub fn push_turn(&mut self, angle_rad: f64, dt_s: f64) {
        self.heading_change_rad += angle_rad.abs();
        self.turning_s += dt_s;
    }

    /// Total heading turned in place, radians.
    pub fn heading_change_rad(&self) -> f64 {
        self.heading_change_rad
    }

    /// Time spent turning in place, seconds.
    pub fn turning_s(&self) -> f64 {
        self.turning_s
    }

    /// Driving steps counted.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    fn mean_of(&self, sum: f64) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            sum / self.steps as f64
        }
    }

    /// Population std from a sum and a sum of squares.
    fn std_of(&self, sum: f64, square_sum: f64) -> f64 {
        let mean = self.mean_of(sum);
        (self.mean_of(square_sum) - mean * mean).max(0.0).sqrt()
    }

    /// Mean true slip ratio.
    pub fn slip_mean(&self) -> f64 {
        self.mean_of(self.slip_sum)
    }

    /// Population std of the true slip ratio.
    pub fn slip_std(&self) -> f64 {
        self.std_of(self.slip_sum, self.slip_square_sum)
    }

    /// Largest true slip ratio.
    pub fn slip_max(&self) -> f64 {
        self.slip_max
    }

    /// Mean `|ds/dt|`, 1/s.
    pub fn rate_mean_abs_per_s(&self) -> f64 {
        self.mean_of(self.rate_abs_sum)
    }

    /// Population std of `|ds/dt|`, 1/s.
    pub fn rate_std_abs_per_s(&self) -> f64 {
        self.std_of(self.rate_abs_sum, self.rate_square_sum)
    }

    /// `sum(s dt)`, seconds (the energy proxy).
    pub fn slip_time_s(&self) -> f64 {
        self.slip_time_s
    }

    /// Driving time, seconds.
    pub fn driving_time_s(&self) -> f64 {
        self.time_s
    }

    /// Words of [`Self::to_words`].
    pub const WORDS: usize = 10;

    /// The statistics of two drives one after the other.
    pub fn merged(&self, later: &DriveStats) -> DriveStats {
        DriveStats {
            steps: self.steps + later.steps,
            slip_sum: self.slip_sum + later.slip_sum,
            slip_square_sum: self.slip_square_sum + later.slip_square_sum,
            slip_max: self.slip_max.max(later.slip_max),
            rate_abs_sum: self.rate_abs_sum + later.rate_abs_sum,
            rate_square_sum: self.rate_square_sum + later.rate_square_sum,
            slip_time_s: self.slip_time_s + later.slip_time_s,
            time_s: self.time_s + later.time_s,
            heading_change_rad: self.heading_change_rad + later.heading_change_rad,
            turning_s: self.turning_s + later.turning_s,
        }
    }

    /// The statistics as words (a checkpoint's): the step count, then the
    /// sums' bits.
    pub fn to_words(&self) -> [u64; Self::WORDS] {
        [
            self.steps,
            self.slip_sum.to_bits(),
            self.slip_square_sum.to_bits(),
            self.slip_max.to_bits(),
            self.rate_abs_sum.to_bits(),
            self.rate_square_sum.to_bits(),
            self.slip_time_s.to_bits(),
            self.time_s.to_bits(),
            self.heading_change_rad.to_bits(),
            self.turning_s.to_bits(),
        ]
    }

    /// The statistics of [`Self::to_words`]; `None` unless every sum is
    /// finite and the squares and times are not negative.
    pub fn from_words(w: &[u64; Self::WORDS]) -> Option<DriveStats> {
        let f = f64::from_bits;
        let stats = DriveStats {
            steps: w[0],
            slip_sum: f(w[1]),
            slip_square_sum: f(w[2]),
            slip_max: f(w[3]),
            rate_abs_sum: f(w[4]),
            rate_square_sum: f(w[5]),
            slip_time_s: f(w[6]),
            time_s: f(w[7]),
            heading_change_rad: f(w[8]),
            turning_s: f(w[9]),
        };
        let sums = [
            stats.slip_sum,
            stats.slip_square_sum,
            stats.slip_max,
            stats.rate_abs_sum,
            stats.rate_square_sum,
            stats.slip_time_s,
            stats.time_s,
            stats.heading_change_rad,
            stats.turning_s,
        ];
        let whole = sums.iter().all(|v| v.is_finite())
            && stats.slip_square_sum >= 0.0
            && stats.rate_abs_sum >= 0.0
            && stats.rate_square_sum >= 0.0
            && stats.time_s >= 0.0
            && stats.heading_change_rad >= 0.0
            && stats.turning_s >= 0.0;
        whole.then_some(stats)
    }
}
