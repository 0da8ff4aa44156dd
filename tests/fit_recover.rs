//! Fitting recovers the curves it was given: synthetic test-bed logs from
//! each Table 2 sigmoid (the built-in profile) with seeded Gaussian slip
//! noise, fitted back through the whole pipeline (CSV text -> runs ->
//! moving average -> groups -> Levenberg-Marquardt). The logs are shaped
//! like the paper's test bed (MODEL.md section 6): a run at slip rate q
//! drives the slip from 0 to 1 (or 1 to 0) in 1/|q| s at 10 Hz, so the
//! groups hold from 37 points (-0.2 /s) to 970 (0.01 /s), and every
//! tolerance below scales with the group's size.

use slipnav::config::Profile;
use slipnav::fit::{
    FitModel, FitOptions, Fitted, Group, SyntheticRun, SyntheticSpec, fit, parse_log, smooth_and_group,
    synthetic_log,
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
fn synthetic_groups(window: usize, seed: u64) -> (Vec<Curve>, Vec<Group>, Vec<SyntheticRun>) {
    let curves = table2();
    let spec = SyntheticSpec {
        seed,
        noise_percent: NOISE_PERCENT,
        ..SyntheticSpec::default()
    };
    let made = synthetic_log(&curves, &spec).unwrap();
    let log = parse_log(&made.text, "synthetic").unwrap();
    let groups = smooth_and_group(&log, window).unwrap();
    assert_eq!(groups.len(), curves.len());
    for (g, r) in groups.iter().zip(&made.runs) {
        assert_eq!(g.traction_force_n.len(), r.logged);
    }
    (curves, groups, made.runs)
}

fn sigmoid() -> FitModel {
    FitModel::Curve(CurveModel::Sigmoid)
}

/// 121 forces over the force range a run logged (where the fit has data).
#[expect(clippy::unwrap_used, reason = "test helper: a failure here is a test failure")]
fn forces(run: &SyntheticRun) -> impl Iterator<Item = f64> {
    let [lo, hi] = run.force_n.unwrap();
    (0..=120).map(move |i| lo + (hi - lo) * f64::from(i) / 120.0)
}

/// sigma sqrt(p / n): the rms error, over its own data points, of a least-
/// squares fit of p coefficients to n points with noise std sigma (the
/// mean leverage is p / n). Smoothing first does not change it much: the
/// moving average adds no information, and the sigmoid is smooth on the
/// scale of 5 samples.
fn fit_error_scale(n: usize) -> f64 {
    NOISE_PERCENT * (4.0 / n as f64).sqrt()
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
)]
fn fitted_sigmoids_follow_every_table2_curve_over_the_force_range() {
    // The default pipeline: window-5 moving average, noise std 3 %, one run
    // per curve of 10/|q| instants, logged where the curve reaches the
    // commanded slip within -20..40 N. Checked on the CURVE values rather
    // than the coefficients, because several Table 2 curves are poorly
    // identified by their coefficients (slip rate -0.05 has k1 = -2824,
    // k2 = 2921, k3 = -0.033, k4 = -115: over -20..40 N it is one flank of
    // a sigmoid whose centre lies 95 N outside the data, and many
    // coefficient sets draw the same flank).
    //
    // rms over the group's own forces < 3 sigma sqrt(p/n): for a fit that
    // is linear in its coefficients the mean square is sigma^2 chi^2_p / n,
    // and P(chi^2_4 > 36) = 3e-7. (Over 100 seeds the largest ratio was
    // 2.45, at n = 44, where the smoothing's own bias adds to it.)
    //
    // Largest error over the logged force range < 12 sigma sqrt(p/n): the
    // ends of the range hold few samples (slip is commanded in equal
    // steps, and a plateau changes slip slowly with force), so their
    // leverage is many times the mean p/n. Over 100 seeds the largest
    // ratio was 9.0 (-0.01 /s); 12 is 1.6 % at 0.01 /s and 12 % at
    // -0.2 /s (37 points), against curves spanning more than 70 %.
    //
    // adj R^2 > 0.99: after smoothing the noise variance is about
    // 9/5 = 1.8 %^2, while each run's commanded slip is spread evenly over
    // more than 70 % (variance > 70^2 / 12 = 408 %^2), so adj R^2 is about
    // 1 - 1.8/408 = 0.996.
    let (curves, groups, runs) = synthetic_groups(5, 11);
    for ((curve, group), run) in curves.iter().zip(&groups).zip(&runs) {
        let q = curve.slip_rate_per_s();
        assert_eq!(group.slip_rate_per_s, q);
        let n = group.traction_force_n.len();
        let fitted = fit(
            sigmoid(),
            &group.traction_force_n,
            &group.slip_percent,
            &FitOptions::default(),
        )
        .unwrap_or_else(|e| panic!("slip rate {q}: {e}"));
        let [s_lo, s_hi] = run.slip_percent.unwrap();
        assert!(
            s_hi - s_lo > 70.0,
            "slip rate {q}: the log spans {s_lo} .. {s_hi} %"
        );
        let ms = group
            .traction_force_n
            .iter()
            .map(|&f| (fitted.predict(f) - curve.raw(f)).powi(2))
            .sum::<f64>()
            / n as f64;
        assert!(
            ms.sqrt() < 3.0 * fit_error_scale(n),
            "slip rate {q}: rms error {:.3} % at the {n} data points, {:?}",
            ms.sqrt(),
            fitted.coefficients()
        );
        let worst = forces(run)
            .map(|f| (fitted.predict(f) - curve.raw(f)).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 12.0 * fit_error_scale(n),
            "slip rate {q}: fitted curve off by {worst:.3} % over the logged forces, {:?}",
            fitted.coefficients()
        );
        let s = fitted.stats();
        assert!(s.adj_r2 > 0.99, "slip rate {q}: adj R^2 {}", s.adj_r2);
        assert_eq!((s.n, s.dfe), (run.logged, run.logged - 4));
        // The RMSE estimates the smoothed noise std, sqrt(1.8) = 1.34 %,
        // closely where the group holds many points: at 150 or more there
        // are 30 or more independent 5-sample windows.
        if n >= 150 {
            assert!((0.9..1.8).contains(&s.rmse), "slip rate {q}: RMSE {}", s.rmse);
        }
    }
}

#[test]
fn the_groups_follow_the_test_beds_sample_counts() {
    // Table 1's DFE (937, 476, 192, 100, 54 for labels 1 .. 20) are about
    // 1000 / label samples minus 4: 10/|q| at 10 Hz. Every run here has
    // exactly 10/|q| instants, and logs those the curve reaches within
    // -20..40 N: at least 70 % of them, never more.
    let (curves, groups, runs) = synthetic_groups(5, 1);
    for ((curve, group), run) in curves.iter().zip(&groups).zip(&runs) {
        let q = curve.slip_rate_per_s();
        let expected = (10.0 / q.abs()).round() as usize;
        assert_eq!(run.instants, expected, "slip rate {q}");
        assert!((run.duration_s * q.abs() - 1.0).abs() < 1e-12, "slip rate {q}");
        let n = group.traction_force_n.len();
        assert!(
            n <= expected && 10 * n >= 7 * expected,
            "slip rate {q}: {n} of {expected} logged"
        );
    }
    // Sizes fall with |q| as 1/|q| does: each positive rate's group is
    // smaller than the slower one's by a factor near their rates' ratio.
    let positive: Vec<(f64, usize)> = groups
        .iter()
        .filter(|g| g.slip_rate_per_s > 0.0)
        .map(|g| (g.slip_rate_per_s, g.traction_force_n.len()))
        .collect();
    assert_eq!(positive.len(), 5);
    for w in positive.windows(2) {
        let ((q0, n0), (q1, n1)) = (w[0], w[1]);
        let ratio = n0 as f64 / n1 as f64;
        let expected = q1 / q0;
        assert!(
            (ratio / expected - 1.0).abs() < 0.3,
            "{q0} /s: {n0}, {q1} /s: {n1} (ratio {ratio}, 1/|q| says {expected})"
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
    // the centre k4 lies at least 2/|k3| inside the run's logged force
    // range (1/(1+e^2) = 0.12). The runs command slip 0 .. 100 %, never
    // the negative slip of a lower plateau, and Table 2's curves level off
    // below 100 %, so by hand from the logged ranges this holds for slip
    // rates 0.01, 0.02, 0.2, -0.02 and -0.2; not for 0.05 (data from
    // 5.3 N, k4 - 2/|k3| = 2.6 N), 0.1 (k4 + 2/|k3| = 39.1 N, data to
    // 32.3 N), -0.01 (k4 - 2/|k3| = -9.7 N, data from -1.9 N), -0.05
    // (2/|k3| = 60 N) or -0.1 (k4 + 2/|k3| = 41.6 N, data to 39.4 N). Each
    // coefficient must lie within 4
    // standard errors of the truth (under the linearised model a 4-sigma
    // miss has probability 6e-5), and the standard errors must be below a
    // quarter of the coefficient, so that the check means something.
    let (curves, groups, runs) = synthetic_groups(1, 23);
    let mut checked = Vec::new();
    for ((curve, group), run) in curves.iter().zip(&groups).zip(&runs) {
        let truth = curve.coefficients();
        let margin = 2.0 / truth[2].abs();
        let [lo, hi] = run.force_n.unwrap();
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
    assert_eq!(checked, [0.01, 0.02, 0.2, -0.02, -0.2]);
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
