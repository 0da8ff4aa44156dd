//! Fitting recovers the curves it was given: synthetic test-bed logs from
//! each Table 2 sigmoid (the built-in profile) with seeded Gaussian slip
//! noise, fitted back through the whole pipeline (CSV text -> runs ->
//! moving average -> groups -> Levenberg-Marquardt).

use slipnav::config::Profile;
use slipnav::fit::{
    FitModel, FitOptions, Fitted, Group, SyntheticSpec, fit, parse_log, smooth_and_group, synthetic_log,
};
use slipnav::model::{Curve, CurveModel};

/// Noise standard deviation of the synthetic logs, percentage points.
const NOISE_PERCENT: f64 = 3.0;

#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn table2() -> Vec<Curve> {
    Profile::builtin()
        .unwrap()
        .traversability
        .curves()
        .curves()
        .to_vec()
}

#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn synthetic_groups(window: usize, seed: u64) -> (Vec<Curve>, Vec<Group>, SyntheticSpec) {
    let curves = table2();
    let spec = SyntheticSpec {
        seed,
        noise_percent: NOISE_PERCENT,
        ..SyntheticSpec::default()
    };
    let text = synthetic_log(&curves, &spec).unwrap();
    let log = parse_log(&text, "synthetic").unwrap();
    let groups = smooth_and_group(&log, window).unwrap();
    assert_eq!(groups.len(), curves.len());
    (curves, groups, spec)
}

fn sigmoid() -> FitModel {
    FitModel::Curve(CurveModel::Sigmoid)
}

fn forces(spec: &SyntheticSpec) -> impl Iterator<Item = f64> + '_ {
    (0..=120).map(move |i| spec.force_min_n + (spec.force_max_n - spec.force_min_n) * f64::from(i) / 120.0)
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
)]
fn fitted_sigmoids_follow_every_table2_curve_over_the_force_range() {
    // The default pipeline: window-5 moving average, noise std 3 %, 301
    // samples per curve over -20..40 N. Checked on the CURVE values rather
    // than the coefficients, because several Table 2 curves are poorly
    // identified by their coefficients (slip rate -5 has k1 = -2824,
    // k2 = 2921, k3 = -0.033, k4 = -115: over -20..40 N it is one flank of a
    // sigmoid whose centre lies 95 N outside the data, and many coefficient
    // sets draw the same flank).
    //
    // Tolerance 2.5 % (percentage points): the rms error of a fitted 4-
    // coefficient curve is about sigma sqrt(p/n) = 3 sqrt(4/301) = 0.35 %
    // averaged over the ramp; at its ends the leverage of a curve that is
    // one exponential-like flank (slip rate -5) is some 5 times the
    // average, so the error std there is ~0.35 sqrt(5) = 0.8 %. 2.5 % is
    // 3 of those, and still below the noise std of 3 %.
    //
    // adj R^2 > 0.99: after smoothing the noise variance is about
    // 9/5 = 1.8 %^2, while each curve's slip spans more than 70 % over the
    // ramp (variance > 300 %^2), so adj R^2 >= 1 - 1.8/300 = 0.994.
    let (curves, groups, spec) = synthetic_groups(5, 11);
    for (curve, group) in curves.iter().zip(&groups) {
        assert_eq!(group.slip_rate_per_s, curve.slip_rate_per_s());
        let fitted = fit(
            sigmoid(),
            &group.traction_force_n,
            &group.slip_percent,
            &FitOptions::default(),
        )
        .unwrap_or_else(|e| panic!("slip rate {}: {e}", curve.slip_rate_per_s()));
        let worst = forces(&spec)
            .map(|f| (fitted.predict(f) - curve.raw(f)).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 2.5,
            "slip rate {}: fitted curve off by {worst:.3} %, {:?}",
            curve.slip_rate_per_s(),
            fitted.coefficients()
        );
        let s = fitted.stats();
        assert!(
            s.adj_r2 > 0.99,
            "slip rate {}: adj R^2 {}",
            curve.slip_rate_per_s(),
            s.adj_r2
        );
        assert_eq!((s.n, s.dfe), (301, 297));
        // The RMSE estimates the smoothed noise std, sqrt(1.8) = 1.34 %.
        assert!(
            (0.9..1.8).contains(&s.rmse),
            "slip rate {}: RMSE {}",
            curve.slip_rate_per_s(),
            s.rmse
        );
    }
}

/// Eq. 15 is unchanged by (k1, k2, k3, k4) -> (k1 + k2, -k2, -k3, k4); the
/// truth is put in the form the fit chose before comparing.
fn in_form_of(truth: &[f64], fitted: &[f64]) -> Vec<f64> {
    if truth[2].signum() == fitted[2].signum() {
        truth.to_vec()
    } else {
        vec![truth[0] + truth[1], -truth[1], -truth[2], truth[3]]
    }
}

#[test]
fn fit_recovers_well_identified_table2_coefficients_within_their_standard_errors() {
    // Window 1 (no smoothing), so the noise is white and the linearised
    // standard errors s sqrt(diag((J^T J)^-1)) are the right yardstick.
    // "Well identified": the data reach within 12 % of both plateaus, i.e.
    // the centre k4 lies at least 2/|k3| inside the ramp (1/(1+e^2) = 0.12).
    // By hand for -20..40 N that holds for slip rates 1, 2, 5, 10, 20, -1,
    // -2 and -20; not for -5 (2/|k3| = 60 N) or -10 (k4 = 18.31 > 40 - 23.3).
    // Each coefficient must lie within 4 standard errors of the truth
    // (under the linearised model a 4-sigma miss has probability 6e-5),
    // and the standard errors must be below a quarter of the coefficient,
    // so that the check means something.
    let (curves, groups, spec) = synthetic_groups(1, 23);
    let (lo, hi) = (spec.force_min_n, spec.force_max_n);
    let mut checked = Vec::new();
    for (curve, group) in curves.iter().zip(&groups) {
        let truth = curve.coefficients();
        let margin = 2.0 / truth[2].abs();
        if !(lo + margin..=hi - margin).contains(&truth[3]) {
            continue;
        }
        let Fitted::Curve(fitted) = fit(
            sigmoid(),
            &group.traction_force_n,
            &group.slip_percent,
            &FitOptions::default(),
        )
        .unwrap() else {
            panic!("a sigmoid fit is a curve");
        };
        let se = fitted.standard_errors.clone().unwrap();
        let expected = in_form_of(truth, &fitted.coefficients);
        for j in 0..4 {
            let (k, want, e) = (fitted.coefficients[j], expected[j], se[j]);
            assert!(
                (k - want).abs() <= 4.0 * e,
                "slip rate {}: k{} = {k} vs {want} (SE {e})",
                curve.slip_rate_per_s(),
                j + 1
            );
            assert!(
                e < 0.25 * want.abs(),
                "slip rate {}: k{} SE {e} is not small against {want}",
                curve.slip_rate_per_s(),
                j + 1
            );
        }
        checked.push(curve.slip_rate_per_s());
    }
    assert_eq!(checked, [1.0, 2.0, 5.0, 10.0, 20.0, -1.0, -2.0, -20.0]);
}

#[test]
fn fit_ranks_nested_and_equivalent_models_as_their_algebra_says() {
    // Boltzmann is eq. 15 reparametrised (k1_s = k2, k2_s = k1 - k2,
    // k3_s = 1/k4, k4_s = k3), so both reach the same least SSE; the
    // five-parameter sigmoid contains eq. 15 (k5 = 1), so its SSE is no
    // larger; the logistic is eq. 15 with k1 = 0, so its SSE is no smaller.
    // A failure here is an optimiser stuck away from the minimum. Relative
    // slack 1e-4: each fit stops when a step gains less than 1.5e-8.
    let (_, groups, _) = synthetic_groups(5, 5);
    let options = FitOptions::default();
    for g in &groups {
        let sse = |m: CurveModel| {
            fit(FitModel::Curve(m), &g.traction_force_n, &g.slip_percent, &options)
                .unwrap_or_else(|e| panic!("{m} at {}: {e}", g.slip_rate_per_s))
                .stats()
                .sse
        };
        let (s, b, five, logistic) = (
            sse(CurveModel::Sigmoid),
            sse(CurveModel::Boltzmann),
            sse(CurveModel::FiveParameterSigmoid),
            sse(CurveModel::Logistic),
        );
        let rate = g.slip_rate_per_s;
        assert!(
            (b - s).abs() <= 1e-4 * s,
            "rate {rate}: Boltzmann {b} vs sigmoid {s}"
        );
        assert!(
            five <= s * (1.0 + 1e-4),
            "rate {rate}: five-parameter {five} vs sigmoid {s}"
        );
        assert!(
            logistic >= s * (1.0 - 1e-4),
            "rate {rate}: logistic {logistic} vs sigmoid {s}"
        );
    }
}

#[test]
fn polynomial_and_gp_fit_the_table2_logs_and_hill_fits_too() {
    // Not the generating model, so a looser bar for the flexible ones:
    // adj R^2 > 0.9 (each curve is smooth and monotone over the ramp, which
    // a cubic or a GP follows closely). The Hill curve is flat for F < 0
    // (x = max(F, 0)) while the data still rise there, so it is only
    // required to fit, not to fit well.
    let (_, groups, _) = synthetic_groups(5, 3);
    let options = FitOptions::default();
    for g in &groups {
        for model in [FitModel::Curve(CurveModel::Polynomial), FitModel::GaussianProcess] {
            let fitted = fit(model, &g.traction_force_n, &g.slip_percent, &options)
                .unwrap_or_else(|e| panic!("{model} at {}: {e}", g.slip_rate_per_s));
            assert!(
                fitted.stats().adj_r2 > 0.9,
                "{model} at {}: adj R^2 {}",
                g.slip_rate_per_s,
                fitted.stats().adj_r2
            );
        }
        let hill = fit(
            FitModel::Curve(CurveModel::Hill),
            &g.traction_force_n,
            &g.slip_percent,
            &options,
        );
        assert!(hill.is_ok(), "hill at {}: {hill:?}", g.slip_rate_per_s);
    }
}
