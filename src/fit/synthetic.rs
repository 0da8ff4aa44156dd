//! Synthetic single-wheel test-bed logs, so that `slipnav fit` can be tried
//! without a test bed: for each curve of a set, one 10 Hz run whose
//! traction force ramps linearly over a range and whose slip is the
//! curve's raw output (percent, unclamped) plus seeded Gaussian noise.
//! Columns: `time_s,run,slip_rate_per_s,traction_force_n,slip_percent`.
//!
//! The noise is a SplitMix64 stream (Steele, Lea & Flood 2014) through the
//! Box-Muller transform; no `rand` dependency, and the same seed gives the
//! same file on every machine. The force carries no noise. Some Table 2
//! sigmoids exceed 100 % slip at large forces; the log keeps the curve's
//! value so that fitting can recover the curve it came from.

use crate::model::{Curve, OutputUnit};
use crate::rng::Gaussian;
use std::fmt::Write as _;
use thiserror::Error;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticSpec {
    /// Seed of the noise.
    pub seed: u64,
    /// Standard deviation of the slip noise, percentage points.
    pub noise_percent: f64,
    /// Lower end of the force ramp of each run, N. The default -20..40 N covers the
    /// per-wheel forces the planner asks of the paper rover (|F| <= 19.4 N
    /// within the 10 degree limits at |slip rate| <= 20 /s) with room above.
    pub force_min_n: f64,
    /// Upper end of the force ramp, N.
    pub force_max_n: f64,
    /// Length of each run, seconds.
    pub duration_s: f64,
    /// Samples per second.
    pub sample_rate_hz: f64,
}

impl Default for SyntheticSpec {
    fn default() -> Self {
        Self {
            seed: 1,
            noise_percent: 3.0,
            force_min_n: -20.0,
            force_max_n: 40.0,
            duration_s: 30.0,
            sample_rate_hz: 10.0,
        }
    }
}

/// Most samples a run may have (a typo guard: a day at 10 Hz is 864000).
pub const MAX_SAMPLES_PER_RUN: usize = 1_000_000;

/// Why no log was generated.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SyntheticError {
    /// An empty curve set.
    #[error("no curves to generate logs from")]
    NoCurves,
    /// Noise that is negative or not finite.
    #[error("noise must be a finite number >= 0 percent, got {0}")]
    BadNoise(f64),
    /// A force ramp that is empty or not finite.
    #[error("force range {min_n} .. {max_n} N must be finite with min < max")]
    BadForceRange {
        /// Lower end, N.
        min_n: f64,
        /// Upper end, N.
        max_n: f64,
    },
    /// A run of too few or too many samples.
    #[error("{duration_s} s at {sample_rate_hz} Hz is not 2 to {MAX_SAMPLES_PER_RUN} samples a run")]
    BadSampling {
        /// Length of a run, seconds.
        duration_s: f64,
        /// Samples per second.
        sample_rate_hz: f64,
    },
}

/// The log text for `curves`: run `i + 1` is curve `i`.
pub fn synthetic_log(curves: &[Curve], spec: &SyntheticSpec) -> Result<String, SyntheticError> {
    if curves.is_empty() {
        return Err(SyntheticError::NoCurves);
    }
    if !(spec.noise_percent.is_finite() && spec.noise_percent >= 0.0) {
        return Err(SyntheticError::BadNoise(spec.noise_percent));
    }
    let (lo, hi) = (spec.force_min_n, spec.force_max_n);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(SyntheticError::BadForceRange { min_n: lo, max_n: hi });
    }
    let samples = (spec.duration_s * spec.sample_rate_hz).round() + 1.0;
    if !(samples.is_finite()
        && spec.sample_rate_hz > 0.0
        && (2.0..=MAX_SAMPLES_PER_RUN as f64).contains(&samples))
    {
        return Err(SyntheticError::BadSampling {
            duration_s: spec.duration_s,
            sample_rate_hz: spec.sample_rate_hz,
        });
    }
    // Exact: a whole number within MAX_SAMPLES_PER_RUN.
    let samples = samples as usize;
    let mut noise = Gaussian::new(spec.seed);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# synthetic test-bed log (slipnav fit --synthetic): seed {}, slip noise std {} %, force {lo} .. {hi} N, {} Hz",
        spec.seed, spec.noise_percent, spec.sample_rate_hz
    );
    out.push_str("time_s,run,slip_rate_per_s,traction_force_n,slip_percent\n");
    for (run, curve) in curves.iter().enumerate() {
        for i in 0..samples {
            let fraction = i as f64 / (samples - 1) as f64;
            let force = lo + (hi - lo) * fraction;
            let raw = curve.raw(force);
            let percent = match curve.output() {
                OutputUnit::Percent => raw,
                OutputUnit::Ratio => 100.0 * raw,
            };
            let slip = percent + spec.noise_percent * noise.next_standard();
            let _ = writeln!(
                out,
                "{:.1},{},{},{force:.4},{slip:.4}",
                i as f64 / spec.sample_rate_hz,
                run + 1,
                curve.slip_rate_per_s(),
            );
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::log::parse_log;
    use crate::model::CurveModel;

    #[test]
    #[expect(
        clippy::float_cmp,
        reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
    )]
    fn the_log_parses_back_with_one_run_per_curve() {
        let curves = [
            Curve::new(
                1.0,
                CurveModel::Sigmoid,
                &[99.64, -110.6, 0.1409, 13.72],
                OutputUnit::Percent,
                [0.0, 1.0],
            )
            .unwrap(),
            Curve::new(
                -2.0,
                CurveModel::Logistic,
                &[0.8, 0.2, 10.0],
                OutputUnit::Ratio,
                [0.0, 1.0],
            )
            .unwrap(),
        ];
        let spec = SyntheticSpec {
            noise_percent: 0.0,
            ..SyntheticSpec::default()
        };
        let text = synthetic_log(&curves, &spec).unwrap();
        let log = parse_log(&text, "synthetic").unwrap();
        assert_eq!(log.runs.len(), 2);
        // 30 s at 10 Hz plus the sample at t = 0.
        assert_eq!(log.runs[0].time_s.len(), 301);
        assert_eq!(log.runs[1].slip_rate_per_s, -2.0);
        let r = &log.runs[0];
        assert_eq!((r.traction_force_n[0], r.traction_force_n[300]), (-20.0, 40.0));
        assert!((r.time_s[300] - 30.0).abs() < 1e-9);
        // No noise: the curve value to the 4 decimals written. Sample 168
        // is at -20 + 60 * 168/300 = 13.6 N.
        assert!((r.slip_percent[168] - curves[0].raw(13.6)).abs() < 1e-4);
        // Ratio output is written in percent: 80 / (1 + exp(-0.2 * 3.6)) at 13.6 N.
        let expected = 100.0 * curves[1].raw(13.6);
        assert!((log.runs[1].slip_percent[168] - expected).abs() < 1e-4);
        // Same seed, same text; another seed, other noise.
        let noisy = SyntheticSpec::default();
        assert_eq!(
            synthetic_log(&curves, &noisy).unwrap(),
            synthetic_log(&curves, &noisy).unwrap()
        );
        let other = SyntheticSpec { seed: 2, ..noisy };
        assert_ne!(
            synthetic_log(&curves, &noisy).unwrap(),
            synthetic_log(&curves, &other).unwrap()
        );
    }

    #[test]
    fn bad_specs_are_refused() {
        let c = [Curve::new(
            1.0,
            CurveModel::Polynomial,
            &[1.0],
            OutputUnit::Percent,
            [0.0, 1.0],
        )
        .unwrap()];
        let d = SyntheticSpec::default();
        assert_eq!(synthetic_log(&[], &d), Err(SyntheticError::NoCurves));
        let bad_noise = SyntheticSpec {
            noise_percent: -1.0,
            ..d
        };
        assert_eq!(synthetic_log(&c, &bad_noise), Err(SyntheticError::BadNoise(-1.0)));
        let bad_range = SyntheticSpec {
            force_min_n: 5.0,
            force_max_n: 5.0,
            ..d
        };
        assert!(matches!(
            synthetic_log(&c, &bad_range),
            Err(SyntheticError::BadForceRange { .. })
        ));
        let bad_rate = SyntheticSpec {
            sample_rate_hz: 0.0,
            ..d
        };
        assert!(matches!(
            synthetic_log(&c, &bad_rate),
            Err(SyntheticError::BadSampling { .. })
        ));
    }
}
