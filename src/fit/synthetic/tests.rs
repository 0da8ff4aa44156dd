use super::*;
use crate::fit::log::parse_log;
use crate::model::CurveModel;

/// A straight line through 0 % at -20 N and 100 % at 20 N (polynomial
/// `50 + 2.5 F`), so that every commanded slip has a force in -20..40 N.
fn line(rate: f64) -> Curve {
    Curve::new(
        rate,
        CurveModel::Polynomial,
        &[50.0, 2.5],
        OutputUnit::Percent,
        [0.0, 1.0],
    )
    .unwrap()
}

fn quiet() -> SyntheticSpec {
    SyntheticSpec {
        noise_percent: 0.0,
        ..SyntheticSpec::default()
    }
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
)]
fn a_run_at_rate_q_lasts_one_over_q_seconds_with_ten_over_q_samples() {
    // Table 2's rates of both signs, and one (0.03) whose 10/q is not whole.
    let rates = [0.01, 0.02, 0.05, 0.1, 0.2, -0.01, -0.2, 0.03];
    let curves: Vec<Curve> = rates.iter().map(|&q| line(q)).collect();
    let made = synthetic_log(&curves, &quiet()).unwrap();
    let log = parse_log(&made.text, "synthetic").unwrap();
    assert_eq!(log.runs.len(), rates.len());
    for ((&q, run), parsed) in rates.iter().zip(&made.runs).zip(&log.runs) {
        let expected = (10.0 / q.abs()).round() as usize;
        let expected = if q == 0.03 { 334 } else { expected };
        assert_eq!(run.instants, expected, "rate {q}");
        // The line reaches every slip in 0..100 %, so every instant is logged.
        assert_eq!(
            (run.logged, parsed.time_s.len()),
            (expected, expected),
            "rate {q}"
        );
        assert!((run.duration_s - 1.0 / q.abs()).abs() < 1e-9, "rate {q}");
        assert_eq!(parsed.slip_rate_per_s, q);
        // 10 Hz from t = 0 while t < 1/|q|.
        let last = *parsed.time_s.last().unwrap();
        assert!(
            (last - (expected - 1) as f64 / 10.0).abs() < 1e-9,
            "rate {q}: {last}"
        );
        assert!(last < run.duration_s);
        // Slip 0 -> 1 for q > 0, 1 -> 0 for q < 0, at rate |q| per second
        // (percent: 100 |q| per second), and the force is the line's inverse.
        let (first, end) = (parsed.slip_percent[0], *parsed.slip_percent.last().unwrap());
        let step = 100.0 * q.abs() / 10.0;
        let travelled = step * (expected - 1) as f64;
        if q > 0.0 {
            assert!(
                first.abs() < 1e-9 && (end - travelled).abs() < 1e-3,
                "rate {q}: {end}"
            );
        } else {
            assert!(
                (first - 100.0).abs() < 1e-9 && (end - (100.0 - travelled)).abs() < 1e-3,
                "rate {q}"
            );
        }
        // Within one step of the far end: the run covers the whole 0..1.
        assert!(travelled > 100.0 - step - 1e-9 && travelled < 100.0, "rate {q}");
        for w in parsed.slip_percent.windows(2) {
            assert!(
                ((w[1] - w[0]) - step * q.signum()).abs() < 2e-4,
                "rate {q}: {w:?}"
            );
        }
        for (&f, &s) in parsed.traction_force_n.iter().zip(&parsed.slip_percent) {
            assert!(((f + 20.0) * 2.5 - s).abs() < 1e-3, "rate {q}: {f} N, {s} %");
        }
    }
}

#[test]
fn slips_the_curve_does_not_reach_in_the_force_range_are_not_logged() {
    // Table 2's 0.01 /s sigmoid gives -10.0 % at -20 N and 96.98 % at
    // 40 N, rising: of the 1000 instants (slip 0.0, 0.1, ..., 99.9 %)
    // the 970 up to 96.9 % are logged. Its -0.2 /s sigmoid gives
    // 13.3 % .. 86.2 %: of the 50 instants (100, 98, ..., 2 %) the 37
    // from 86 down to 14 %. A ratio-output logistic
    // 0.8 / (1 + exp(-0.2 (F - 10))) at -0.02 /s gives 0.2 % .. 79.8 %.
    let curves = [
        Curve::new(
            0.01,
            CurveModel::Sigmoid,
            &[99.64, -110.6, 0.1409, 13.72],
            OutputUnit::Percent,
            [0.0, 1.0],
        )
        .unwrap(),
        Curve::new(
            -0.2,
            CurveModel::Sigmoid,
            &[12.87, 75.73, -0.1426, 16.14],
            OutputUnit::Percent,
            [0.0, 1.0],
        )
        .unwrap(),
        Curve::new(
            -0.02,
            CurveModel::Logistic,
            &[0.8, 0.2, 10.0],
            OutputUnit::Ratio,
            [0.0, 1.0],
        )
        .unwrap(),
    ];
    let made = synthetic_log(&curves, &quiet()).unwrap();
    let log = parse_log(&made.text, "synthetic").unwrap();
    for ((curve, run), parsed) in curves.iter().zip(&made.runs).zip(&log.runs) {
        let q = curve.slip_rate_per_s();
        // Each curve rises with force, so it reaches exactly the slips
        // between its values at the ends of the range.
        let (a, b) = (percent_of(curve, -20.0), percent_of(curve, 40.0));
        let reached = (0..run.instants)
            .map(|i| {
                let t = i as f64 / 10.0;
                100.0 * if q > 0.0 { q * t } else { 1.0 + q * t }
            })
            .filter(|s| (a..=b).contains(s))
            .count();
        assert_eq!(run.instants, (10.0 / q.abs()).round() as usize);
        assert_eq!((run.logged, parsed.time_s.len()), (reached, reached), "rate {q}");
        assert!(
            reached < run.instants,
            "rate {q}: the test needs a curve that misses some"
        );
        // No noise: each row's slip is the curve's output at its force.
        for (&f, &s) in parsed.traction_force_n.iter().zip(&parsed.slip_percent) {
            assert!((-20.0..=40.0).contains(&f));
            // Forces are written to 1e-4 N and slips to 1e-4 %; the
            // steepest slope here is below 4 %/N (k2 k3 / 4 = 3.9 at
            // 0.01 /s), so the two roundings add up to under 3e-4 %.
            assert!((percent_of(curve, f) - s).abs() < 3e-4, "rate {q}: {f} N, {s} %");
        }
        let [s_lo, s_hi] = run.slip_percent.unwrap();
        assert!(s_lo >= a && s_hi <= b && s_hi - s_lo > 50.0, "{run:?}");
    }
    assert_eq!(made.runs[0].logged, 970);
    assert_eq!(made.runs[1].logged, 37);
}

#[test]
fn the_same_seed_gives_the_same_log_and_noise_is_on_slip_only() {
    let curves = [line(0.1), line(-0.05)];
    let noisy = SyntheticSpec::default();
    let a = synthetic_log(&curves, &noisy).unwrap();
    assert_eq!(a, synthetic_log(&curves, &noisy).unwrap());
    let other = SyntheticSpec { seed: 2, ..noisy };
    assert_ne!(a.text, synthetic_log(&curves, &other).unwrap().text);
    // The forces are those of the noise-free log; the slips are not.
    let clean = parse_log(&synthetic_log(&curves, &quiet()).unwrap().text, "c").unwrap();
    let noisy = parse_log(&a.text, "n").unwrap();
    for (c, n) in clean.runs.iter().zip(&noisy.runs) {
        assert_eq!(c.traction_force_n, n.traction_force_n);
        let d: Vec<f64> = c
            .slip_percent
            .iter()
            .zip(&n.slip_percent)
            .map(|(x, y)| y - x)
            .collect();
        let rms = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
        // 100 + 200 draws of std 3: the sample std is within 3 +- 0.6.
        assert!((2.4..3.6).contains(&rms), "noise rms {rms}");
    }
}

#[test]
fn bad_specs_and_curves_are_refused() {
    let c = [line(0.1)];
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
    assert_eq!(
        synthetic_log(&c, &bad_rate),
        Err(SyntheticError::BadSampleRate(0.0))
    );
    // A label where 1/s belongs: refused with the hint.
    let e = synthetic_log(&[line(20.0)], &d).unwrap_err();
    assert!(
        e.to_string().contains("got 20") && e.to_string().contains("label 20 is 0.2 /s"),
        "{e}"
    );
    // 1e-5 /s: a run of 1e5 s, a million samples.
    assert!(matches!(
        synthetic_log(&[line(1e-5)], &d),
        Err(SyntheticError::TooManySamples { .. })
    ));
    // A range where the line gives no slip in 0..100 %.
    let beyond = SyntheticSpec {
        force_min_n: 30.0,
        force_max_n: 40.0,
        ..d
    };
    assert!(matches!(
        synthetic_log(&c, &beyond),
        Err(SyntheticError::NothingLogged { .. })
    ));
    // A curve that is not a number in the range: this Hill curve's
    // x^k4 with k4 = -1 is infinite at F <= 0, and inf / inf is NaN.
    let wild = Curve::new(
        0.1,
        CurveModel::Hill,
        &[0.0, 100.0, 10.0, -1.0],
        OutputUnit::Percent,
        [0.0, 1.0],
    )
    .unwrap();
    assert!(wild.raw(-20.0).is_nan());
    assert_eq!(
        synthetic_log(&[wild], &d),
        Err(SyntheticError::NotFinite {
            slip_rate_per_s: 0.1,
            force_n: -20.0
        })
    );
}
