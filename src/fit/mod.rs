//! Fitting slip curves to single-wheel test-bed logs (MODEL.md section 7;
//! paper sections 3.3 and 4.2, Appendix A): slip (percent) as a function of
//! traction force (N), one curve per slip rate, with the sigmoid of eq. 15
//! or the Appendix models of eq. 17-21 (evaluated by `CurveModel::evaluate`,
//! never re-implemented), a polynomial, or a Gaussian process; the
//! statistics of Table 1 and Table 5 (SSE, R^2, DFE, adjusted R^2, RMSE).
//!
//! Pipeline: `log::parse_log` (CSV text into runs) -> `smooth_and_group`
//! (centred moving average within each run, MODEL.md section 7, then one
//! group per slip rate) -> `fit_groups` (one fit per group, a reason where
//! a group cannot be fitted) -> `fitted_curves` (the curves a profile can
//! hold). Pure: no clocks, no files, no IPC; the CLI does the I/O.

pub mod curve_fit;
pub mod error;
pub mod gp;
pub mod lm;
pub mod log;
pub mod smooth;
pub mod stats;
pub mod synthetic;

pub use curve_fit::{CurveFit, FitModel, FitOptions, Fitted, fit};
pub use error::{FitError, GpError};
pub use gp::GpFit;
pub use lm::LmOptions;
pub use log::{LogError, Run, TestBedLog, parse_log};
pub use smooth::{SmoothError, moving_average};
pub use stats::FitStats;
pub use synthetic::{SyntheticError, SyntheticLog, SyntheticRun, SyntheticSpec, synthetic_log};

use crate::model::{Curve, CurveError, CurveMode, OutputUnit};

/// The item of `items` that `matches`, appended by `make` when there is
/// none, so items keep their order of first appearance. A linear search
/// from the newest item: a log's rows come run by run, so the match is
/// almost always the last one.
pub(crate) fn entry_or_push<T>(
    items: &mut Vec<T>,
    matches: impl Fn(&T) -> bool,
    make: impl FnOnce() -> T,
) -> &mut T {
    let index = match items.iter().rposition(matches) {
        Some(i) => i,
        None => {
            items.push(make());
            items.len() - 1
        }
    };
    &mut items[index]
}

/// The smoothed points of one slip rate, over all its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The group's slip rate, 1/s.
    pub slip_rate_per_s: f64,
    /// Runs that contributed.
    pub runs: usize,
    /// Smoothed traction force of each point, N.
    pub traction_force_n: Vec<f64>,
    /// Smoothed slip of each point, percent.
    pub slip_percent: Vec<f64>,
}

/// Smooths force and slip within each run with a centred moving average of
/// `window` points, then groups the runs by slip rate (in order of first
/// appearance).
pub fn smooth_and_group(log: &TestBedLog, window: usize) -> Result<Vec<Group>, SmoothError> {
    let mut groups: Vec<Group> = Vec::new();
    for run in &log.runs {
        let force = moving_average(&run.traction_force_n, window)?;
        let slip = moving_average(&run.slip_percent, window)?;
        let g = entry_or_push(
            &mut groups,
            |g| g.slip_rate_per_s.total_cmp(&run.slip_rate_per_s).is_eq(),
            || Group {
                slip_rate_per_s: run.slip_rate_per_s,
                runs: 0,
                traction_force_n: Vec::new(),
                slip_percent: Vec::new(),
            },
        );
        g.runs += 1;
        g.traction_force_n.extend(force);
        g.slip_percent.extend(slip);
    }
    Ok(groups)
}

/// One group's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupFit {
    /// The group's slip rate, 1/s.
    pub slip_rate_per_s: f64,
    /// The model fitted.
    pub model: FitModel,
    /// Points in the group.
    pub n: usize,
    /// The fit, or why there is none.
    pub result: Result<Fitted, FitError>,
}

/// Fits `model` to every group.
pub fn fit_groups(groups: &[Group], model: FitModel, options: &FitOptions) -> Vec<GroupFit> {
    groups
        .iter()
        .map(|g| GroupFit {
            slip_rate_per_s: g.slip_rate_per_s,
            model,
            n: g.traction_force_n.len(),
            result: fit(model, &g.traction_force_n, &g.slip_percent, options),
        })
        .collect()
}

/// Curves a profile can hold, from fits, and the groups left out with why.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileCurves {
    /// One curve per fitted group.
    pub curves: Vec<Curve>,
    /// `signed` when both signs of slip rate were fitted, else `all`.
    pub curve_mode: CurveMode,
    /// `(slip rate, reason)` of each group not written.
    pub left_out: Vec<(f64, String)>,
}

/// Why no profile can be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileCurvesError {
    /// The fits are Gaussian processes, which a profile cannot hold.
    #[error("a Gaussian process is not a closed-form curve model, so it cannot be written into a profile")]
    GaussianProcess,
    /// No group was fitted.
    #[error("no group was fitted, so there are no curves to write")]
    NothingFitted,
}

/// Builds curves (output percent, clamp [0, 1] as MODEL.md section 3) from
/// the successful closed-form fits.
pub fn fitted_curves(fits: &[GroupFit]) -> Result<ProfileCurves, ProfileCurvesError> {
    if fits.iter().any(|f| f.model == FitModel::GaussianProcess) {
        return Err(ProfileCurvesError::GaussianProcess);
    }
    let mut curves = Vec::new();
    let mut left_out = Vec::new();
    for f in fits {
        match &f.result {
            Ok(Fitted::Curve(c)) => {
                let made: Result<Curve, CurveError> = Curve::new(
                    f.slip_rate_per_s,
                    c.model,
                    &c.coefficients,
                    OutputUnit::Percent,
                    [0.0, 1.0],
                );
                match made {
                    Ok(curve) => curves.push(curve),
                    Err(e) => left_out.push((f.slip_rate_per_s, e.to_string())),
                }
            }
            Ok(Fitted::Gp(_)) => return Err(ProfileCurvesError::GaussianProcess),
            Err(e) => left_out.push((f.slip_rate_per_s, format!("not fitted: {e}"))),
        }
    }
    if curves.is_empty() {
        return Err(ProfileCurvesError::NothingFitted);
    }
    let positive = curves.iter().any(|c| c.slip_rate_per_s() > 0.0);
    let negative = curves.iter().any(|c| c.slip_rate_per_s() < 0.0);
    let curve_mode = if positive && negative {
        CurveMode::Signed
    } else {
        CurveMode::All
    };
    Ok(ProfileCurves {
        curves,
        curve_mode,
        left_out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::CurveModel;

    fn log_of(text: &str) -> TestBedLog {
        parse_log(text, "t.csv").unwrap()
    }

    #[test]
    #[expect(
        clippy::float_cmp,
        reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
    )]
    fn runs_are_smoothed_separately_then_grouped_by_slip_rate() {
        // Two runs at rate 0.01 /s (labels a, b) and one at -0.01 /s. Window 3:
        // run a forces 0 3 6 -> 0, 3, 6 (a line is unchanged); slips
        // 0 6 0 -> 0, (0+6+0)/3 = 2, 0. Run b slips 9 0 9 -> 9, 6, 9.
        // Smoothing across the a|b boundary would have mixed 0 and 9.
        let text = "run,time_s,slip_rate_per_s,traction_force_n,slip_percent\n\
                    a,0,0.01,0,0\na,0.1,0.01,3,6\na,0.2,0.01,6,0\n\
                    b,0,0.01,0,9\nb,0.1,0.01,3,0\nb,0.2,0.01,6,9\n\
                    c,0,-0.01,1,1\nc,0.1,-0.01,2,2\n";
        let groups = smooth_and_group(&log_of(text), 3).unwrap();
        assert_eq!(groups.len(), 2);
        assert_eq!(groups[0].slip_rate_per_s, 0.01);
        assert_eq!(groups[0].runs, 2);
        assert_eq!(groups[0].traction_force_n, [0.0, 3.0, 6.0, 0.0, 3.0, 6.0]);
        assert_eq!(groups[0].slip_percent, [0.0, 2.0, 0.0, 9.0, 6.0, 9.0]);
        assert_eq!(groups[1].slip_rate_per_s, -0.01);
        assert_eq!(groups[1].slip_percent, [1.0, 2.0]);
        assert_eq!(smooth_and_group(&log_of(text), 0), Err(SmoothError::ZeroWindow));
    }

    #[test]
    #[expect(
        clippy::float_cmp,
        reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
    )]
    fn fitted_curves_choose_the_mode_and_list_what_was_left_out() {
        let line = |rate: f64| {
            let xs: Vec<f64> = (0..10).map(f64::from).collect();
            let ys: Vec<f64> = xs
                .iter()
                .map(|x| 1.0 + 2.0 * x + if x % 2.0 == 0.0 { 0.1 } else { -0.1 })
                .collect();
            Group {
                slip_rate_per_s: rate,
                runs: 1,
                traction_force_n: xs,
                slip_percent: ys,
            }
        };
        let tiny = Group {
            slip_rate_per_s: 0.03,
            runs: 1,
            traction_force_n: vec![1.0, 2.0],
            slip_percent: vec![1.0, 2.0],
        };
        let options = FitOptions {
            polynomial_degree: 1,
            ..FitOptions::default()
        };
        let poly = FitModel::Curve(CurveModel::Polynomial);
        let fits = fit_groups(&[line(0.01), tiny.clone(), line(-0.01)], poly, &options);
        let made = fitted_curves(&fits).unwrap();
        assert_eq!(made.curves.len(), 2);
        assert_eq!(made.curve_mode, CurveMode::Signed);
        assert_eq!(made.left_out.len(), 1);
        assert_eq!(made.left_out[0].0, 0.03);
        assert!(
            made.left_out[0].1.contains("2 points for 2 coefficients"),
            "{:?}",
            made.left_out
        );

        let one_sign = fit_groups(&[line(0.01), line(0.02)], poly, &options);
        assert_eq!(fitted_curves(&one_sign).unwrap().curve_mode, CurveMode::All);
        // A group at slip rate 0 fits but is not a curve a profile accepts.
        let zero = fit_groups(&[line(0.0), line(0.02)], poly, &options);
        let made = fitted_curves(&zero).unwrap();
        assert_eq!(made.curves.len(), 1);
        assert!(made.left_out[0].1.contains("non-zero"), "{:?}", made.left_out);

        assert_eq!(
            fitted_curves(&fit_groups(&[tiny], poly, &options)),
            Err(ProfileCurvesError::NothingFitted)
        );
        let gp = fit_groups(&[line(0.01)], FitModel::GaussianProcess, &options);
        assert_eq!(fitted_curves(&gp), Err(ProfileCurvesError::GaussianProcess));
    }
}
