use super::*;

#[test]
fn a_degree_one_polynomial_is_the_hand_computed_line() {
    // The 5-point line of stats.rs: a = 2.2, b = 0.6, SSE 2.4, R^2 0.6,
    // DFE 3, adj R^2 0.466667, RMSE 0.894427 (arithmetic there).
    let options = FitOptions {
        polynomial_degree: 1,
        ..FitOptions::default()
    };
    let fitted = fit(
        FitModel::Curve(CurveModel::Polynomial),
        &[1.0, 2.0, 3.0, 4.0, 5.0],
        &[2.0, 4.0, 5.0, 4.0, 5.0],
        &options,
    )
    .unwrap();
    let k = fitted.coefficients();
    assert!((k[0] - 2.2).abs() < 1e-10 && (k[1] - 0.6).abs() < 1e-10, "{k:?}");
    let s = fitted.stats();
    assert!((s.sse - 2.4).abs() < 1e-10);
    assert!((s.r2 - 0.6).abs() < 1e-10);
    assert_eq!(s.dfe, 3);
    assert!((s.adj_r2 - 0.466_667).abs() < 1e-6);
    assert!((s.rmse - 0.894_427).abs() < 1e-6);
    // The same line through Levenberg-Marquardt would need a linear
    // CurveModel; the polynomial of degree 1 is it. Its standard errors
    // are those of lm.rs's test: 0.938083 and 0.282843.
    let se = fitted.standard_errors().unwrap();
    assert!(
        (se[0] - 0.938_083).abs() < 1e-5 && (se[1] - 0.282_843).abs() < 1e-5,
        "{se:?}"
    );
}

#[test]
fn a_cubic_is_recovered_exactly_from_exact_data() {
    // 1 - 2F + 0.5F^2 + 0.01F^3 on F = -10..40 (span of the synthetic logs).
    let truth = [1.0, -2.0, 0.5, 0.01];
    let xs: Vec<f64> = (0..51).map(|i| -10.0 + f64::from(i)).collect();
    let ys: Vec<f64> = xs
        .iter()
        .map(|&f| CurveModel::Polynomial.evaluate(&truth, f))
        .collect();
    let fitted = fit(
        FitModel::Curve(CurveModel::Polynomial),
        &xs,
        &ys,
        &FitOptions::default(),
    )
    .unwrap();
    for (a, b) in fitted.coefficients().iter().zip(truth) {
        assert!((a - b).abs() < 1e-8, "{a} vs {b}");
    }
    assert!(fitted.stats().sse < 1e-12);
}

#[test]
fn every_nonlinear_model_recovers_its_own_noise_free_curve() {
    // Data from each model itself: the fit must reach SSE ~ 0 and
    // reproduce the curve (coefficients of a model may be traded off,
    // the curve may not). Forces -20..40 N at 0.5 N.
    let xs: Vec<f64> = (0..121).map(|i| -20.0 + 0.5 * f64::from(i)).collect();
    let cases: [(CurveModel, &[f64]); 5] = [
        (CurveModel::Sigmoid, &[99.64, -110.6, 0.1409, 13.72]),
        (CurveModel::Hill, &[2.0, 95.0, 15.0, 3.0]),
        (CurveModel::Boltzmann, &[0.0, 90.0, 12.0, 5.0]),
        (CurveModel::FiveParameterSigmoid, &[95.0, -100.0, 0.15, 14.0, 1.6]),
        (CurveModel::Logistic, &[85.0, 0.2, 12.0]),
    ];
    for (model, truth) in cases {
        let ys: Vec<f64> = xs.iter().map(|&f| model.evaluate(truth, f)).collect();
        let fitted = fit(FitModel::Curve(model), &xs, &ys, &FitOptions::default())
            .unwrap_or_else(|e| panic!("{model}: {e}"));
        let worst = xs
            .iter()
            .map(|&f| (fitted.predict(f) - model.evaluate(truth, f)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "{model}: worst curve error {worst} %, {fitted:?}");
        assert!(fitted.stats().r2 > 0.999_999, "{model}");
    }
}

#[test]
fn degenerate_groups_are_reasons_not_panics() {
    let o = FitOptions::default();
    let sig = FitModel::Curve(CurveModel::Sigmoid);
    assert_eq!(
        fit(sig, &[1.0, 2.0, 3.0], &[1.0, 2.0, 4.0], &o),
        Err(FitError::TooFewPoints {
            points: 3,
            parameters: 4
        })
    );
    assert_eq!(
        fit(sig, &[5.0; 8], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], &o),
        Err(FitError::AllForcesEqual { force_n: 5.0 })
    );
    assert_eq!(
        fit(
            sig,
            &[1.0, 2.0, 1.0, 2.0, 3.0, 3.0],
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            &o
        ),
        Err(FitError::TooFewDistinctForces {
            distinct: 3,
            parameters: 4
        })
    );
    assert_eq!(
        fit(sig, &[1.0, 2.0, 3.0, 4.0, 5.0], &[7.0; 5], &o),
        Err(FitError::AllSlipsEqual { slip_percent: 7.0 })
    );
    assert_eq!(
        fit(sig, &[1.0, 2.0], &[1.0], &o),
        Err(FitError::LengthMismatch { forces: 2, slips: 1 })
    );
    assert_eq!(
        fit(sig, &[1.0, f64::NAN, 3.0, 4.0, 5.0], &[1.0; 5], &o),
        Err(FitError::NonFinite { index: 1 })
    );
    let deg10 = FitOptions {
        polynomial_degree: 10,
        ..o
    };
    assert_eq!(
        fit(
            FitModel::Curve(CurveModel::Polynomial),
            &[1.0; 20],
            &[1.0; 20],
            &deg10
        ),
        Err(FitError::DegreeTooHigh { degree: 10, max: 9 })
    );
    assert!(matches!(
        fit(FitModel::GaussianProcess, &[1.0, 2.0, 3.0], &[1.0, 2.0, 4.0], &o),
        Err(FitError::TooFewPoints {
            points: 3,
            parameters: 3
        })
    ));
}

#[test]
fn an_iteration_cap_of_one_is_a_did_not_converge_reason() {
    let xs: Vec<f64> = (0..61).map(|i| -20.0 + f64::from(i)).collect();
    let truth = [99.64, -110.6, 0.1409, 13.72];
    // Alternating +-1 % "noise" so that no start fits exactly.
    let ys: Vec<f64> = xs
        .iter()
        .enumerate()
        .map(|(i, &f)| CurveModel::Sigmoid.evaluate(&truth, f) + if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let options = FitOptions {
        lm: LmOptions {
            max_iterations: 1,
            ..LmOptions::default()
        },
        ..FitOptions::default()
    };
    let result = fit(FitModel::Curve(CurveModel::Sigmoid), &xs, &ys, &options);
    assert!(
        matches!(result, Err(FitError::DidNotConverge { iterations: 1, .. })),
        "{result:?}"
    );
    let message = result.unwrap_err().to_string();
    assert!(
        message.contains("still improving after 1 iterations"),
        "{message}"
    );
}

#[test]
fn model_names_round_trip_and_count_their_coefficients() {
    for m in FitModel::ALL {
        assert_eq!(FitModel::from_name(m.name()), Some(m));
        assert_eq!(m.coefficient_names(3).len(), m.parameter_count(3));
    }
    assert_eq!(FitModel::from_name("gp"), Some(FitModel::GaussianProcess));
    assert_eq!(FitModel::Curve(CurveModel::Polynomial).parameter_count(5), 6);
    assert_eq!(FitModel::from_name("spline"), None);
}
