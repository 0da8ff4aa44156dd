//! Tests of the slip curves, curve sets and their statistics.

use super::*;

/// Table 2 of the paper (MODEL.md section 6).
pub(crate) fn table2() -> Vec<Curve> {
    let rows: [(f64, [f64; 4]); 10] = [
        (1.0, [99.64, -110.6, 0.1409, 13.72]),
        (2.0, [-5.068, 97.38, -0.2022, 14.87]),
        (5.0, [95.51, -115.4, 0.162, 14.95]),
        (10.0, [130.5, -130.6, 0.1254, 23.17]),
        (20.0, [87.99, -89.23, 0.2327, 21.63]),
        (-1.0, [-44.19, 136.3, -0.1616, 2.664]),
        (-2.0, [10.26, 77.04, -0.2235, 6.863]),
        (-5.0, [-2824.0, 2921.0, -0.03337, -115.1]),
        (-10.0, [6.282, 104.4, -0.08599, 18.31]),
        (-20.0, [12.87, 75.73, -0.1426, 16.14]),
    ];
    rows.iter()
        .map(|(rate, k)| Curve::new(*rate, CurveModel::Sigmoid, k, OutputUnit::Percent, [0.0, 1.0]).unwrap())
        .collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn table2_sigmoids_at_hand_computed_forces() {
    let c = table2();
    // sdot = 1, F = 13.72 (= k4): 99.64 - 110.6/2 = 44.34 %.
    assert!(close(c[0].raw(13.72), 44.34, 1e-9));
    // sdot = 1, F = 0: exp(0.1409*-13.72) = exp(-1.933148) = 0.144695;
    // 99.64 - 110.6/1.144695 = 3.0201 %.
    assert!(close(c[0].raw(0.0), 3.0201, 1e-3), "{}", c[0].raw(0.0));
    // sdot = 2, F = 20: exp(-0.2022*5.13) = exp(-1.037286) = 0.354430;
    // -5.068 + 97.38/1.354430 = 66.8297 %.
    assert!(close(c[1].raw(20.0), 66.8297, 1e-3), "{}", c[1].raw(20.0));
    // sdot = 10, F = 30: exp(0.1254*6.83) = exp(0.856482) = 2.354806;
    // 130.5 - 130.6/3.354806 = 91.5710 %.
    assert!(close(c[3].raw(30.0), 91.5710, 1e-3), "{}", c[3].raw(30.0));
    // sdot = -5, F = 10: exp(-0.03337*125.1) = exp(-4.174587) = 0.015389;
    // -2824 + 2921/1.015389 = 52.7511 %.
    assert!(close(c[7].raw(10.0), 52.7511, 1e-3), "{}", c[7].raw(10.0));
    // sdot = -20, F = 16.14 (= k4): 12.87 + 75.73/2 = 50.735 %.
    assert!(close(c[9].raw(16.14), 50.735, 1e-9));
}

#[test]
fn output_is_converted_to_a_ratio_and_clamped() {
    let c = table2();
    assert!(close(c[0].slip_ratio(13.72), 0.4434, 1e-12));
    // sdot = 1 at F = -20: 99.64 - 110.6/(1+exp(-4.748)) = -9.92 % -> 0.
    assert_eq!(c[0].slip_ratio(-20.0), 0.0);
    // sdot = 10 at F = 200: approaches 130.5 % -> clamped to 1.
    assert_eq!(c[3].slip_ratio(200.0), 1.0);
    let ratio = Curve::new(1.0, CurveModel::Polynomial, &[0.2], OutputUnit::Ratio, [0.0, 0.5]).unwrap();
    assert_eq!(ratio.slip_ratio(99.0), 0.2);
}

#[test]
fn appendix_models_by_hand() {
    let k = |m: CurveModel, k: &[f64], f: f64| m.evaluate(k, f);
    // Hill: 0 + (100-0) * 10^2/(10^2+10^2) = 50.
    assert!(close(
        k(CurveModel::Hill, &[0.0, 100.0, 10.0, 2.0], 10.0),
        50.0,
        1e-12
    ));
    assert!(close(
        k(CurveModel::Hill, &[5.0, 100.0, 10.0, 2.0], -3.0),
        5.0,
        1e-12
    ));
    // Boltzmann at the centre is the midpoint of A1 and A2.
    assert!(close(
        k(CurveModel::Boltzmann, &[0.0, 80.0, 12.0, 3.0], 12.0),
        40.0,
        1e-12
    ));
    // Five-parameter sigmoid with k5 = 1 is eq. 15.
    let s = [99.64, -110.6, 0.1409, 13.72];
    let five = [99.64, -110.6, 0.1409, 13.72, 1.0];
    for f in [-10.0, 0.0, 7.5, 30.0] {
        assert!(close(
            k(CurveModel::FiveParameterSigmoid, &five, f),
            k(CurveModel::Sigmoid, &s, f),
            1e-12
        ));
    }
    // Logistic: 90 / (1 + exp(-0.5 * (14 - 10))) = 90 / (1 + e^-2) = 79.2717.
    assert!(close(
        k(CurveModel::Logistic, &[90.0, 0.5, 10.0], 14.0),
        79.2717,
        1e-3
    ));
    // Polynomial 1 + 2F + 3F^2 at F = 2 is 17.
    assert!(close(
        k(CurveModel::Polynomial, &[1.0, 2.0, 3.0], 2.0),
        17.0,
        1e-12
    ));
}

#[test]
fn invalid_curves_are_refused_with_the_reason() {
    assert!(matches!(
        Curve::new(
            1.0,
            CurveModel::Sigmoid,
            &[1.0, 2.0],
            OutputUnit::Percent,
            [0.0, 1.0]
        ),
        Err(CurveError::CoefficientCount {
            expected: 4,
            found: 2,
            ..
        })
    ));
    assert!(matches!(
        Curve::new(
            1.0,
            CurveModel::Sigmoid,
            &[1.0, f64::NAN, 0.0, 0.0],
            OutputUnit::Percent,
            [0.0, 1.0]
        ),
        Err(CurveError::NonFiniteCoefficient { index: 1, .. })
    ));
    assert!(matches!(
        Curve::new(
            0.0,
            CurveModel::Logistic,
            &[1.0, 1.0, 1.0],
            OutputUnit::Percent,
            [0.0, 1.0]
        ),
        Err(CurveError::BadSlipRate(_))
    ));
    for clamp in [[1.0, 0.0], [-1.0, 1.0], [0.0, 1.5], [0.5, 0.5]] {
        assert!(
            matches!(
                Curve::new(
                    1.0,
                    CurveModel::Logistic,
                    &[1.0, 1.0, 1.0],
                    OutputUnit::Percent,
                    clamp
                ),
                Err(CurveError::BadClamp { .. })
            ),
            "{clamp:?}"
        );
    }
    assert_eq!(CurveSet::new(vec![], CurveMode::All), Err(CurveError::Empty));
    let positive_only: Vec<Curve> = table2().into_iter().take(5).collect();
    assert_eq!(
        CurveSet::new(positive_only.clone(), CurveMode::Signed),
        Err(CurveError::MissingSign("negative"))
    );
    assert!(CurveSet::new(positive_only, CurveMode::All).is_ok());
}

#[test]
fn signed_mode_picks_curves_by_sign_and_all_mode_takes_every_one() {
    let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
    let rates = |idx: &[usize]| {
        idx.iter()
            .map(|&i| set.curves()[i].slip_rate_per_s())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        rates(set.applicable(CurveMode::Signed, true)),
        [1.0, 2.0, 5.0, 10.0, 20.0]
    );
    assert_eq!(
        rates(set.applicable(CurveMode::Signed, false)),
        [-1.0, -2.0, -5.0, -10.0, -20.0]
    );
    assert_eq!(set.applicable(CurveMode::All, true).len(), 10);
}

#[test]
fn statistics_are_mean_population_std_max_min() {
    let s = SlipStats::of([0.1, 0.2, 0.6]);
    assert!(close(s.mean, 0.3, 1e-12));
    // Population variance: (0.04 + 0.01 + 0.09) / 3.
    assert!(close(s.std, (0.14f64 / 3.0).sqrt(), 1e-12));
    assert_eq!((s.max, s.min), (0.6, 0.1));
    assert_eq!(SlipStats::of(std::iter::empty::<f64>()), SlipStats::default());
}

#[test]
fn the_one_pass_mean_is_the_statistics_mean() {
    let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
    let rover = crate::model::rover::paper_rover();
    for climbing in [true, false] {
        let idx = set.applicable(CurveMode::Signed, climbing);
        for pitch_deg in [-10.0f64, -3.0, 0.0, 4.5, 10.0] {
            let p = pitch_deg.to_radians();
            assert_eq!(
                set.mean_at(&rover, idx, p).to_bits(),
                set.stats_at(&rover, idx, p).mean.to_bits()
            );
        }
    }
}

#[test]
fn nearest_curve_breaks_ties_towards_the_smaller_rate() {
    let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
    let rate = |obs| set.nearest(obs).map(|i| set.curves()[i].slip_rate_per_s());
    assert_eq!(rate(0.2), Some(1.0));
    assert_eq!(rate(1.5), Some(1.0)); // tie between 1 and 2
    assert_eq!(rate(-3.5), Some(-2.0)); // tie between -2 and -5
    assert_eq!(rate(-100.0), Some(-20.0));
    assert_eq!(rate(7.0), Some(5.0));
    assert_eq!(rate(f64::NAN), None);
}

#[test]
fn a_set_brackets_every_rate_between_its_two_nearest_curves() {
    let set = CurveSet::new(table2(), CurveMode::Signed).unwrap();
    let rates: Vec<f64> = set
        .by_rate()
        .iter()
        .map(|&k| set.curves()[k].slip_rate_per_s)
        .collect();
    // The kept steady bracket is the one found at rate 0, also for -0.
    assert_eq!(set.bracket(0.0), RateBracket::of(&rates, 0.0));
    assert_eq!(set.bracket(-0.0), set.bracket(0.0));
    for step in -300..=300 {
        let rate = f64::from(step) * 0.1 * rates[rates.len() - 1] / 20.0;
        let b = set.bracket(rate);
        let (lo, hi) = (rates[b.lower()], rates[b.upper()]);
        if rate <= rates[0] || rate >= rates[rates.len() - 1] {
            assert_eq!((b.lower(), b.upper_weight()), (b.upper(), 0.0), "rate {rate}");
        } else {
            assert_eq!(b.upper(), b.lower() + 1, "rate {rate}");
            assert!(lo < rate && rate <= hi, "rate {rate} not in ({lo}, {hi}]");
            let back = lo + b.upper_weight() * (hi - lo);
            assert!((back - rate).abs() < 1e-12, "rate {rate}: weight gives {back}");
        }
    }
}
