//! Estimator tests on synthetic telemetry shaped like the paper's test-bed
//! runs: 10 Hz, the wheel at the profile's angular velocity, the body
//! velocity following a slip ratio that changes at a constant rate.
//!
//! The rates are Table 2's, in 1/s (its labels / 100, MODEL.md section 6):
//! 0.01 to 0.2 per second, so a run's slip stays well inside [0, 1].

use super::*;
use crate::config::Profile;
use crate::rng::{Gaussian, SplitMix64};

const RATES: [f64; 10] = [0.01, 0.02, 0.05, 0.1, 0.2, -0.01, -0.02, -0.05, -0.1, -0.2];
const DT: f64 = 0.1;

fn estimator() -> SlipEstimator {
    let profile = Profile::builtin().unwrap();
    let t = profile.traversability;
    SlipEstimator::new(*t.rover(), t.curves().clone(), EstimatorConfig::DEFAULT).unwrap()
}

fn curve_index(est: &SlipEstimator, rate: f64) -> usize {
    est.curves()
        .curves()
        .iter()
        .position(|c| c.slip_rate_per_s() == rate)
        .unwrap()
}

/// Telemetry of a run whose slip follows `slip(t)`, with relative noise
/// `noise` on the odometry velocity and on the wheel speed (seeded).
struct Run {
    rover: RoverParams,
    noise: f64,
    gauss: Gaussian,
}

impl Run {
    fn new(noise: f64, seed: u64) -> Self {
        Self {
            rover: *Profile::builtin().unwrap().traversability.rover(),
            noise,
            gauss: Gaussian::new(seed),
        }
    }

    fn sample(&mut self, time_s: f64, slip: f64, pitch_rad: f64) -> TelemetrySample {
        let w = self.rover.wheel_angular_velocity_rad_s;
        let rim = self.rover.rim_speed_m_s();
        // Inverse of eq. 1: driving (s >= 0) v = r w (1 - s); skid v = r w / (1 + s).
        let v = if slip >= 0.0 {
            rim * (1.0 - slip)
        } else {
            rim / (1.0 + slip)
        };
        TelemetrySample {
            time_s,
            wheel_angular_velocity_rad_s: w * (1.0 + self.noise * self.gauss.next_standard()),
            body_forward_velocity_m_s: v + rim * self.noise * self.gauss.next_standard(),
            pitch_rad,
        }
    }
}

/// A ramp of slip at `rate` per second that stays at or above 0.05.
fn ramp_slip(rate: f64, duration_s: f64, t: f64) -> f64 {
    if rate >= 0.0 {
        0.05 + rate * t
    } else {
        0.05 + rate.abs() * duration_s + rate * t
    }
}

#[test]
fn each_constant_slip_rate_selects_its_curve_exactly_after_the_stated_delay() {
    let delay = EstimatorConfig::DEFAULT.first_selection_samples();
    assert_eq!(delay, 33);
    for rate in RATES {
        let mut est = estimator();
        let want = curve_index(&est, rate);
        let mut run = Run::new(0.0, 1);
        let mut first = None;
        for i in 0..50 {
            let t = i as f64 * DT;
            let e = est.update(&run.sample(t, ramp_slip(rate, 5.0, t), 0.0)).unwrap();
            if first.is_none() && e.selected_curve.is_some() {
                first = Some(i + 1);
                assert_eq!(e.selected_curve, Some(want), "rate {rate}");
                assert_eq!(e.status, EstimateStatus::Confident);
            }
            if i + 1 < delay {
                assert_eq!(e.selected_curve, None, "rate {rate}: selected before the delay");
            }
            if e.slip_rate_per_s.is_finite() {
                assert!(
                    (e.slip_rate_per_s - rate).abs() < 1e-6 * rate.abs(),
                    "{}",
                    e.slip_rate_per_s
                );
            }
        }
        assert_eq!(first, Some(delay), "rate {rate}");
        assert_eq!(est.switches, 1, "rate {rate}");
    }
}

/// Runs a ramp at `rate` with relative `noise` (the slip from 0.05 to 0.95,
/// at most 30 s): the sample at which the right curve was first selected,
/// how many estimates named another curve, and the switches.
fn select_on_ramp(rate: f64, noise: f64, seed: u64, dropped: f64) -> (Option<usize>, usize, u64) {
    let samples = ((0.9 / rate.abs() / DT) as usize).min(300);
    let mut est = estimator();
    let want = curve_index(&est, rate);
    let mut run = Run::new(noise, seed);
    let mut drop = SplitMix64::new(seed);
    let duration = samples as f64 * DT;
    let (mut first, mut wrong, mut switches) = (None, 0, 0);
    for i in 0..samples {
        // Some samples never arrive (gaps below max_gap_s).
        if drop.next_f64() < dropped {
            continue;
        }
        let t = i as f64 * DT;
        let e = est
            .update(&run.sample(t, ramp_slip(rate, duration, t), 0.0))
            .unwrap();
        if first.is_none() && e.selected_curve == Some(want) {
            first = Some(i + 1);
        }
        wrong += usize::from(e.selected_curve.is_some_and(|k| k != want));
        switches = e.curve_switches;
    }
    (first, wrong, switches)
}

#[test]
fn noisy_telemetry_selects_the_right_curve_or_none_and_never_flaps() {
    let delay = EstimatorConfig::DEFAULT.first_selection_samples();
    for (seed, rate) in RATES.into_iter().enumerate() {
        let seed = seed as u64 + 10;
        // 0.2 % noise on the wheel speed and the odometry velocity (about
        // 0.003 slip-ratio noise per sample): every curve, a sample or two
        // after the delay.
        let (first, wrong, switches) = select_on_ramp(rate, 0.002, seed, 0.0);
        assert!(
            first.is_some_and(|at| at <= delay + 2),
            "rate {rate}: first at {first:?}"
        );
        assert_eq!((wrong, switches), (0, 1), "rate {rate}");
        // 1 % noise (about 0.014 per sample): the slope's standard error,
        // about 0.005 /s, is as wide as the +-0.01 and +-0.02 curves'
        // intervals, so those are never chosen with confidence; the others
        // still are at once. Never a wrong curve, never a flap.
        let (first, wrong, switches) = select_on_ramp(rate, 0.01, seed, 0.0);
        if rate.abs() >= 0.05 {
            assert_eq!(first, Some(delay), "rate {rate}");
            assert_eq!(switches, 1, "rate {rate}");
        } else {
            assert_eq!((first, switches), (None, 0), "rate {rate}");
        }
        assert_eq!(wrong, 0, "rate {rate}");
    }
}

#[test]
fn missing_samples_do_not_make_it_flap() {
    for (seed, rate) in RATES.into_iter().enumerate() {
        // A quarter of the samples never arrive. At 0.2 /s the whole ramp
        // is 45 samples, of which about 34 arrive, where a selection needs 33
        // in a row: it may not come, but nothing else may.
        let (first, wrong, switches) = select_on_ramp(rate, 0.002, seed as u64 + 100, 0.25);
        if rate.abs() < 0.2 {
            assert!(first.is_some(), "rate {rate}");
        }
        assert_eq!(wrong, 0, "rate {rate}");
        assert!(switches <= 1, "rate {rate}: flapped");
    }
}

#[test]
fn steady_slip_with_noise_is_no_estimate_rather_than_a_flapping_one() {
    // Level driving at constant slip: the true rate is 0, exactly between
    // the -0.01 and +0.01 /s curves, so no curve can be chosen with confidence.
    let mut est = estimator();
    let mut run = Run::new(0.01, 7);
    let mut confident = 0;
    let mut last = None;
    // Ten minutes of telemetry.
    for i in 0..6000 {
        let e = est.update(&run.sample(i as f64 * DT, 0.06, 0.0)).unwrap();
        confident += usize::from(e.status == EstimateStatus::Confident);
        last = Some(e);
    }
    let e = last.unwrap();
    assert!(
        e.curve_switches <= 1,
        "{} switches on a steady slip",
        e.curve_switches
    );
    assert!(
        confident < 300,
        "{confident} of 6000 estimates confident on a zero rate"
    );
    assert_eq!(e.status, EstimateStatus::TooNoisy);
}

#[test]
fn a_change_of_rate_switches_once_after_the_hysteresis() {
    let mut est = estimator();
    let plus = curve_index(&est, 0.05);
    let minus = curve_index(&est, -0.05);
    let mut run = Run::new(0.005, 3);
    let mut switched_at = None;
    for i in 0..100 {
        let t = i as f64 * DT;
        // +0.05 /s for 5 s up to 0.3, then -0.05 /s back down.
        let slip = if t < 5.0 {
            0.05 + 0.05 * t
        } else {
            0.3 - 0.05 * (t - 5.0)
        };
        let e = est.update(&run.sample(t, slip, 0.0)).unwrap();
        if i == 49 {
            assert_eq!(e.selected_curve, Some(plus));
        }
        if switched_at.is_none() && e.selected_curve == Some(minus) {
            switched_at = Some(i);
        }
    }
    let at = switched_at.expect("switched to -0.05");
    // The slope window must turn over (20 samples) and ten votes agree.
    assert!(at <= 50 + 20 + 10, "switched only at sample {at}");
    assert_eq!(est.switches, 2);
}

#[test]
fn residual_is_observed_minus_the_selected_curve_at_the_mean_pitch() {
    let mut est = estimator();
    let mut run = Run::new(0.0, 1);
    let pitch = -0.05;
    let rover = run.rover;
    let mut history = Vec::new();
    let mut last = None;
    for i in 0..40 {
        let t = i as f64 * DT;
        let slip = 0.05 + 0.02 * t;
        history.push(slip);
        last = Some(est.update(&run.sample(t, slip, pitch)).unwrap());
    }
    let e = last.unwrap();
    let k = e.selected_curve.unwrap();
    let mean: f64 = history[history.len() - 5..].iter().sum::<f64>() / 5.0;
    let predicted = est.curves().slip_of(&rover, k, pitch).unwrap();
    assert!(
        (e.residual - (mean - predicted)).abs() < 1e-9,
        "{} vs {}",
        e.residual,
        mean - predicted
    );
}

#[test]
fn bad_samples_are_refused_and_change_nothing() {
    let mut est = estimator();
    let mut run = Run::new(0.0, 1);
    for i in 0..8 {
        est.update(&run.sample(i as f64 * DT, 0.1 + i as f64 * 0.1, 0.0))
            .unwrap();
    }
    let good = run.sample(0.8, 0.9, 0.0);
    let mut nan = good;
    nan.body_forward_velocity_m_s = f64::NAN;
    assert_eq!(est.update(&nan), Err(SampleRejected::NonFinite));
    let mut stopped = good;
    stopped.wheel_angular_velocity_rad_s = 0.0;
    assert_eq!(est.update(&stopped), Err(SampleRejected::WheelNotTurning));
    let mut old = good;
    old.time_s = 0.7;
    assert_eq!(est.update(&old), Err(SampleRejected::TimeNotIncreasing));

    // The refusals left no trace: the same stream with and without them agrees.
    let mut clean = estimator();
    let mut run2 = Run::new(0.0, 1);
    for i in 0..8 {
        clean
            .update(&run2.sample(i as f64 * DT, 0.1 + i as f64 * 0.1, 0.0))
            .unwrap();
    }
    // (Compared as text: NaN fields are equal only that way.)
    assert_eq!(
        format!("{:?}", est.update(&good)),
        format!("{:?}", clean.update(&good))
    );
}

#[test]
fn too_short_until_both_rings_fill_and_again_after_a_gap() {
    let mut est = estimator();
    let mut run = Run::new(0.0, 1);
    let short_for = EstimatorConfig::DEFAULT.smoothing_window + EstimatorConfig::DEFAULT.slope_window - 2;
    for i in 0..40 {
        let e = est
            .update(&run.sample(i as f64 * DT, 0.05 + i as f64 * 0.1, 0.0))
            .unwrap();
        assert_eq!(e.status == EstimateStatus::TooShort, i < short_for, "sample {i}");
    }
    // One second without telemetry: the slope must not span the outage.
    let e = est.update(&run.sample(5.0, 3.0, 0.0)).unwrap();
    assert_eq!(e.status, EstimateStatus::TooShort);
}

#[test]
fn invalid_settings_are_refused_with_the_limit() {
    let t = Profile::builtin().unwrap().traversability;
    let bad = EstimatorConfig {
        slope_window: MAX_WINDOW + 1,
        ..EstimatorConfig::DEFAULT
    };
    let err = SlipEstimator::new(*t.rover(), t.curves().clone(), bad).unwrap_err();
    assert!(err.to_string().contains("slope_window"), "{err}");
    let bad = EstimatorConfig {
        enter_confidence: 0.9,
        leave_confidence: 0.95,
        ..EstimatorConfig::DEFAULT
    };
    assert!(matches!(
        SlipEstimator::new(*t.rover(), t.curves().clone(), bad),
        Err(EstimatorError::Confidence { .. })
    ));
}

#[test]
fn normal_cdf_matches_known_values() {
    assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
    assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 2e-7);
    assert!((normal_cdf(-1.96) - 0.024_997_895).abs() < 2e-7);
}

#[test]
fn out_of_range_and_frozen_telemetry_is_refused() {
    let mut est = estimator();
    let mut run = Run::new(0.01, 1);
    let good = run.sample(0.0, 0.1, 0.0);
    let mut fast = good;
    fast.wheel_angular_velocity_rad_s *= 100.0;
    assert_eq!(est.update(&fast), Err(SampleRejected::OutOfRange));
    let mut flipped = good;
    flipped.pitch_rad = 2.0;
    assert_eq!(est.update(&flipped), Err(SampleRejected::OutOfRange));
    // The same values again and again (only the time moves on): frozen.
    let mut outcomes = Vec::new();
    for i in 0..8 {
        let mut same = good;
        same.time_s = i as f64 * DT;
        outcomes.push(est.update(&same).is_ok());
    }
    assert_eq!(outcomes, [true, true, true, true, false, false, false, false]);
    // Live values are taken again at once.
    assert!(est.update(&run.sample(0.8, 0.1, 0.0)).is_ok());
}

#[test]
fn a_clock_that_restarts_is_refused_briefly_then_followed() {
    let mut est = estimator();
    let mut run = Run::new(0.01, 4);
    for i in 0..50 {
        est.update(&run.sample(100.0 + i as f64 * DT, 0.1, 0.0)).unwrap();
    }
    // The rover's clock restarts at 0: the first samples are refused ...
    let mut refused = 0;
    for i in 0..40 {
        match est.update(&run.sample(i as f64 * DT, 0.1, 0.0)) {
            Err(SampleRejected::TimeNotIncreasing) => refused += 1,
            Ok(_) => {}
            Err(e) => panic!("{e}"),
        }
    }
    // ... until the restart is plain, then the new clock is followed.
    assert_eq!(refused, CLOCK_RESTART_SAMPLES - 1);
    assert!(est.update(&run.sample(4.0, 0.1, 0.0)).is_ok());
}
