//! Synthetic single-wheel test-bed logs, so that `slipnav fit` can be tried
//! without a test bed. They are shaped like the paper's test bed (MODEL.md
//! section 6): per curve, one run that drives the slip from 0 to 1 (a
//! positive slip rate) or from 1 to 0 (a negative one) at the curve's
//! constant rate `|q|` [1/s], logged at 10 Hz. A run therefore lasts
//! `1/|q|` s and has `10/|q|` sample instants: 1000 at 0.01 /s, 50 at
//! 0.2 /s, as Table 1's DFE (about 1000 / label samples minus 4
//! coefficients) implies.
//!
//! The slip is commanded, as on the test bed, and the force is the one the
//! curve maps to it: the smallest force within the rig's range
//! `force_min_n ..= force_max_n` at which the curve's raw output (percent,
//! unclamped) equals the commanded slip. An instant whose slip the curve
//! does not reach within that range (Table 2's sigmoids level off below
//! 100 %, and some stay above 0 %) is not logged, so a run logs at most
//! `10/|q|` rows; [`SyntheticRun`] says how many. The logged slip is the
//! commanded one plus seeded Gaussian noise (percentage points); the force
//! carries no noise. Columns:
//! `time_s,run,slip_rate_per_s,traction_force_n,slip_percent`, the slip
//! rate in 1/s.
//!
//! The inverse: the curve is tabulated on [`INVERSE_CELLS`] equal cells of
//! the force range; the first cell whose ends straddle the slip is found
//! from running minima and maxima of the table (so each instant costs a
//! binary search), then bisected on the curve itself to full precision.
//! A curve that only touches a slip between two grid forces is taken not
//! to reach it.
//!
//! The noise is a SplitMix64 stream (Steele, Lea & Flood 2014) through the
//! Box-Muller transform; no `rand` dependency, and the same seed gives the
//! same file on every machine.

use crate::model::bounds::SLIP_RATE_PER_S;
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
    /// Lower end of the rig's force range, N: the curve is inverted within
    /// it. The default -20..40 N covers the per-wheel forces the planner
    /// asks of the paper rover (|F| <= (m r w |sdot| + m g sin 10 deg) / 4
    /// = (0.121 + 65.6) / 4 = 16.4 N at |sdot| <= 0.2 /s) and reaches most
    /// of each Table 2 curve's slip range.
    pub force_min_n: f64,
    /// Upper end of the rig's force range, N.
    pub force_max_n: f64,
    /// Samples per second (the paper's test bed: 10 Hz).
    pub sample_rate_hz: f64,
}

impl Default for SyntheticSpec {
    fn default() -> Self {
        Self {
            seed: 1,
            noise_percent: 3.0,
            force_min_n: -20.0,
            force_max_n: 40.0,
            sample_rate_hz: 10.0,
        }
    }
}

/// Most sample instants a run may have: 10 Hz at 1e-4 /s, a run of 2.8 h.
pub const MAX_SAMPLES_PER_RUN: usize = 100_000;

/// Cells of the table the curve is inverted on.
pub const INVERSE_CELLS: usize = 4096;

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
    /// A force range that is empty or not finite.
    #[error("force range {min_n} .. {max_n} N must be finite with min < max")]
    BadForceRange {
        /// Lower end, N.
        min_n: f64,
        /// Upper end, N.
        max_n: f64,
    },
    /// A sample rate that is not a positive finite number.
    #[error("sample rate must be a finite number > 0 Hz, got {0}")]
    BadSampleRate(f64),
    /// A slip rate outside the profile loader's bound.
    #[error(
        "curve at slip rate {slip_rate_per_s}: {reason} (in 1/s; the paper's labels are percent per second: \
         label {slip_rate_per_s} is {per_s} /s)",
        per_s = slip_rate_per_s / 100.0
    )]
    BadSlipRate {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Why the bound refuses it.
        reason: String,
    },
    /// A run too long for the sample cap.
    #[error(
        "curve at slip rate {slip_rate_per_s} /s: a run from slip 0 to 1 lasts {duration_s} s, \
         {instants} samples at {sample_rate_hz} Hz, more than {MAX_SAMPLES_PER_RUN}"
    )]
    TooManySamples {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Length of the run, s.
        duration_s: f64,
        /// Samples per second.
        sample_rate_hz: f64,
        /// Sample instants the run would have.
        instants: f64,
    },
    /// A curve that is not a finite number somewhere in the force range.
    #[error("curve at slip rate {slip_rate_per_s} /s is not finite at {force_n} N, inside the force range")]
    NotFinite {
        /// The curve's slip rate, 1/s.
        slip_rate_per_s: f64,
        /// Where, N.
        force_n: f64,
    },
    /// No curve reaches any commanded slip within the force range.
    #[error(
        "no curve gives a slip in 0 .. 100 % within the force range {min_n} .. {max_n} N, so nothing was logged"
    )]
    NothingLogged {
        /// Lower end, N.
        min_n: f64,
        /// Upper end, N.
        max_n: f64,
    },
}

/// What one run of a synthetic log holds.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRun {
    /// The run's slip rate, 1/s.
    pub slip_rate_per_s: f64,
    /// Length of the run, `1/|q|` s.
    pub duration_s: f64,
    /// Sample instants `t = i / f < 1/|q|`: `10/|q|` at 10 Hz (rounded up
    /// when `f/|q|` is not whole).
    pub instants: usize,
    /// Rows written: the instants whose commanded slip the curve reaches
    /// within the force range.
    pub logged: usize,
    /// Lowest and highest commanded slip of the logged rows, percent.
    pub slip_percent: Option<[f64; 2]>,
    /// Lowest and highest force of the logged rows, N.
    pub force_n: Option<[f64; 2]>,
}

/// A synthetic log: its CSV text and, per run (one per curve), what it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticLog {
    /// The CSV text.
    pub text: String,
    /// Run `i + 1` of the text is curve `i`.
    pub runs: Vec<SyntheticRun>,
}

/// Sample instants of a run of `duration_s` at `rate_hz`: those `i / f`
/// below the duration. A product within 1e-9 of a whole number counts as
/// whole (0.01 /s at 10 Hz is 1000, not 1001, though `10 / 0.01` is not
/// exact in binary).
fn instants_of(duration_s: f64, rate_hz: f64) -> f64 {
    let x = duration_s * rate_hz;
    if (x - x.round()).abs() <= 1e-9 * x.max(1.0) {
        x.round()
    } else {
        x.ceil()
    }
}

/// A curve's raw output in percent.
fn percent_of(curve: &Curve, force_n: f64) -> f64 {
    let raw = curve.raw(force_n);
    match curve.output() {
        OutputUnit::Percent => raw,
        OutputUnit::Ratio => 100.0 * raw,
    }
}

/// The curve tabulated over the force range, for inverting it.
struct Inverse<'a> {
    curve: &'a Curve,
    lo: f64,
    step: f64,
    table: Vec<f64>,
    /// `running_max[j]` = max of `table[..=j]`.
    running_max: Vec<f64>,
    /// `running_min[j]` = min of `table[..=j]`.
    running_min: Vec<f64>,
}

impl<'a> Inverse<'a> {
    fn new(curve: &'a Curve, lo: f64, hi: f64) -> Result<Self, SyntheticError> {
        let step = (hi - lo) / INVERSE_CELLS as f64;
        let mut table = Vec::with_capacity(INVERSE_CELLS + 1);
        for j in 0..=INVERSE_CELLS {
            let force_n = if j == INVERSE_CELLS {
                hi
            } else {
                lo + step * j as f64
            };
            let p = percent_of(curve, force_n);
            if !p.is_finite() {
                return Err(SyntheticError::NotFinite {
                    slip_rate_per_s: curve.slip_rate_per_s(),
                    force_n,
                });
            }
            table.push(p);
        }
        let scan = |pick: fn(f64, f64) -> f64| {
            let mut acc = table[0];
            table
                .iter()
                .map(|&p| {
                    acc = pick(acc, p);
                    acc
                })
                .collect::<Vec<f64>>()
        };
        let running_max = scan(f64::max);
        let running_min = scan(f64::min);
        Ok(Self {
            curve,
            lo,
            step,
            table,
            running_max,
            running_min,
        })
    }

    fn force_at_grid(&self, j: usize) -> f64 {
        if j == INVERSE_CELLS {
            self.lo + self.step * INVERSE_CELLS as f64
        } else {
            self.lo + self.step * j as f64
        }
    }

    /// The smallest force of the range at which the curve gives `percent`,
    /// or `None` when it does not reach it there.
    fn force_for(&self, percent: f64) -> Option<f64> {
        let first = self.table[0];
        // The first grid point at or past the slip: the curve is continuous,
        // so it crosses `percent` in the cell that ends there.
        let k = if percent > first {
            self.running_max.partition_point(|&m| m < percent)
        } else if percent < first {
            self.running_min.partition_point(|&m| m > percent)
        } else {
            return Some(self.lo);
        };
        if k > INVERSE_CELLS {
            return None;
        }
        if self.table[k] == percent {
            return Some(self.force_at_grid(k));
        }
        // table[k - 1] lies strictly on the starting side (k >= 1 because
        // table[0] != percent), table[k] strictly on the other.
        let below_at_left = self.table[k - 1] < percent;
        let (mut a, mut b) = (self.force_at_grid(k - 1), self.force_at_grid(k));
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            let p = percent_of(self.curve, mid);
            if p == percent {
                return Some(mid);
            }
            if (p < percent) == below_at_left {
                a = mid;
            } else {
                b = mid;
            }
        }
        Some(0.5 * (a + b))
    }
}

/// Decimal places that show every sample time at `rate_hz` (1 at 10 Hz).
fn time_decimals(rate_hz: f64) -> usize {
    // A whole number in 0..=9 here.
    rate_hz.log10().ceil().clamp(0.0, 9.0) as usize
}

/// The log for `curves`: run `i + 1` is curve `i`.
///
/// ```rust
/// use slipnav::config::Profile;
/// use slipnav::fit::{SyntheticSpec, parse_log, synthetic_log};
///
/// let curves = Profile::builtin()?.traversability.curves().curves().to_vec();
/// let log = synthetic_log(&curves, &SyntheticSpec::default())?;
/// assert_eq!(log.runs.len(), curves.len());
/// // A run at 0.2 /s lasts 5 s: 50 instants at 10 Hz.
/// let fast = log.runs.iter().find(|r| r.slip_rate_per_s == 0.2).ok_or("no 0.2 /s run")?;
/// assert_eq!(fast.instants, 50);
/// assert!(fast.logged <= fast.instants);
/// // The text reads back as a test-bed log with one run per curve.
/// assert_eq!(parse_log(&log.text, "synthetic.csv")?.runs.len(), curves.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn synthetic_log(curves: &[Curve], spec: &SyntheticSpec) -> Result<SyntheticLog, SyntheticError> {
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
    let f = spec.sample_rate_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(SyntheticError::BadSampleRate(f));
    }
    // Check every curve before writing anything.
    let mut plans = Vec::with_capacity(curves.len());
    for curve in curves {
        let q = curve.slip_rate_per_s();
        SLIP_RATE_PER_S
            .check(q)
            .map_err(|reason| SyntheticError::BadSlipRate {
                slip_rate_per_s: q,
                reason,
            })?;
        let duration_s = 1.0 / q.abs();
        let instants = instants_of(duration_s, f);
        if !(instants.is_finite() && instants <= MAX_SAMPLES_PER_RUN as f64) {
            return Err(SyntheticError::TooManySamples {
                slip_rate_per_s: q,
                duration_s,
                sample_rate_hz: f,
                instants,
            });
        }
        // Exact: a whole number within MAX_SAMPLES_PER_RUN.
        plans.push((curve, duration_s, instants as usize, Inverse::new(curve, lo, hi)?));
    }

    let decimals = time_decimals(f);
    let mut noise = Gaussian::new(spec.seed);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# synthetic test-bed log (slipnav fit --synthetic): seed {}, slip noise std {} %, {f} Hz; each run drives \
         the slip from 0 to 1 (rate > 0) or 1 to 0 (rate < 0) at its slip rate [1/s]; the force is where the curve \
         gives that slip, within {lo} .. {hi} N",
        spec.seed, spec.noise_percent
    );
    text.push_str("time_s,run,slip_rate_per_s,traction_force_n,slip_percent\n");
    let mut runs = Vec::with_capacity(curves.len());
    for (run, (curve, duration_s, instants, inverse)) in plans.into_iter().enumerate() {
        let q = curve.slip_rate_per_s();
        let mut logged = 0;
        let mut slip_range: Option<[f64; 2]> = None;
        let mut force_range: Option<[f64; 2]> = None;
        let widen = |range: &mut Option<[f64; 2]>, v: f64| {
            *range = Some(range.map_or([v, v], |[a, b]| [a.min(v), b.max(v)]));
        };
        for i in 0..instants {
            let t = i as f64 / f;
            let commanded = if q > 0.0 { q * t } else { 1.0 + q * t };
            let percent = 100.0 * commanded;
            let Some(force) = inverse.force_for(percent) else {
                continue;
            };
            let slip = percent + spec.noise_percent * noise.next_standard();
            let _ = writeln!(text, "{t:.decimals$},{},{q},{force:.4},{slip:.4}", run + 1);
            logged += 1;
            widen(&mut slip_range, percent);
            widen(&mut force_range, force);
        }
        runs.push(SyntheticRun {
            slip_rate_per_s: q,
            duration_s,
            instants,
            logged,
            slip_percent: slip_range,
            force_n: force_range,
        });
    }
    if runs.iter().all(|r| r.logged == 0) {
        return Err(SyntheticError::NothingLogged { min_n: lo, max_n: hi });
    }
    Ok(SyntheticLog { text, runs })
}

#[cfg(test)]
mod tests;
