//! Paired comparison of two methods over seeds (MODEL.md section 8): the
//! mean of the per-seed differences with a 95 % Student t interval.

/// Two-sided 95 % quantiles of Student's t for 1..=30 degrees of freedom.
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
    2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
];

/// The 97.5 % quantile of Student's t with `df` degrees of freedom (the
/// table to 30, then the Cornish-Fisher expansion, within 1e-3).
pub fn t_quantile_975(df: usize) -> f64 {
    match df {
        0 => f64::INFINITY,
        1..=30 => T_975[df - 1],
        _ => {
            let z: f64 = 1.959_964;
            let n = df as f64;
            z + (z.powi(3) + z) / (4.0 * n) + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * n * n)
        }
    }
}

/// Mean and sample standard deviation (n - 1) of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// How many values.
    pub n: usize,
    /// Their mean (NaN without values).
    pub mean: f64,
    /// Their sample standard deviation (0 for one value).
    pub std: f64,
}

impl Summary {
    /// The summary of `values`.
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Self {
                n,
                mean: f64::NAN,
                std: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Self { n, mean, std }
    }

    /// Half the width of the 95 % t interval of the mean.
    pub fn half_width_95(&self) -> f64 {
        if self.n < 2 {
            return f64::INFINITY;
        }
        t_quantile_975(self.n - 1) * self.std / (self.n as f64).sqrt()
    }

    /// The 95 % interval of the mean, `[lo, hi]`.
    pub fn interval_95(&self) -> [f64; 2] {
        let h = self.half_width_95();
        [self.mean - h, self.mean + h]
    }
}

/// A method against a baseline over the same seeds: the per-seed
/// differences `method - baseline`, summarised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired {
    /// The method's values.
    pub method: Summary,
    /// The baseline's values.
    pub baseline: Summary,
    /// The differences, method minus baseline.
    pub difference: Summary,
}

impl Paired {
    /// Pairs `method[i]` with `baseline[i]` (same seed); the slices have
    /// the same length.
    pub fn of(method: &[f64], baseline: &[f64]) -> Self {
        let differences: Vec<f64> = method.iter().zip(baseline).map(|(m, b)| m - b).collect();
        Self {
            method: Summary::of(method),
            baseline: Summary::of(baseline),
            difference: Summary::of(&differences),
        }
    }

    /// The mean difference relative to the baseline's mean, and its 95 %
    /// interval, as fractions (`-0.1` = 10 % below the baseline).
    pub fn relative_95(&self) -> (f64, [f64; 2]) {
        let base = self.baseline.mean;
        let [lo, hi] = self.difference.interval_95();
        (self.difference.mean / base, [lo / base, hi / base])
    }

    /// Whether the 95 % interval of the difference excludes 0.
    pub fn significant(&self) -> bool {
        let [lo, hi] = self.difference.interval_95();
        lo > 0.0 || hi < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paired_interval_by_hand() {
        // Differences 1, 2, 3: mean 2, sd 1, t(2) = 4.303, half width 4.303 / sqrt(3).
        let p = Paired::of(&[11.0, 22.0, 33.0], &[10.0, 20.0, 30.0]);
        assert_eq!(p.difference.mean, 2.0);
        assert!((p.difference.std - 1.0).abs() < 1e-12);
        let [lo, hi] = p.difference.interval_95();
        let h = 4.303 / 3f64.sqrt();
        assert!((lo - (2.0 - h)).abs() < 1e-12 && (hi - (2.0 + h)).abs() < 1e-12);
        assert!(!p.significant(), "the interval {lo}..{hi} holds 0");
        let (rel, _) = p.relative_95();
        assert!((rel - 0.1).abs() < 1e-12);
        let sure = Paired::of(&[1.1, 2.1, 3.1, 4.1], &[1.0, 2.0, 3.0, 4.05]);
        assert!(sure.significant());
    }

    #[test]
    fn t_quantiles_meet_the_normal_for_many_degrees_of_freedom() {
        assert_eq!(t_quantile_975(9), 2.262);
        // Tables: t(40) = 2.021, t(60) = 2.000, t(120) = 1.980.
        for (df, t) in [(40, 2.021), (60, 2.000), (120, 1.980)] {
            assert!(
                (t_quantile_975(df) - t).abs() < 1e-3,
                "{df}: {}",
                t_quantile_975(df)
            );
        }
        assert!(t_quantile_975(0).is_infinite());
    }
}
