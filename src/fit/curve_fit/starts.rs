//! Data-driven starting values for Levenberg-Marquardt: each nonlinear
//! model starts from the data's ranges, slope and mid-level force, with the
//! data's trend first and the opposite one in case the trend is weak.

use crate::model::CurveModel;

/// Coarse shape of the data, for starting values.
#[derive(Debug, Clone, Copy)]
struct Shape {
    x_lo: f64,
    x_hi: f64,
    x_median: f64,
    y_lo: f64,
    y_hi: f64,
    /// Least-squares slope of slip on force, percent per N.
    slope: f64,
}

impl Shape {
    fn of(x: &[f64], y: &[f64]) -> Self {
        let n = x.len() as f64;
        let (xm, ym) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - xm) * (b - ym)).sum();
        let sxx: f64 = x.iter().map(|a| (a - xm).powi(2)).sum();
        let mut sorted = x.to_vec();
        sorted.sort_by(f64::total_cmp);
        Self {
            x_lo: sorted[0],
            x_hi: sorted[sorted.len() - 1],
            x_median: sorted[sorted.len() / 2],
            y_lo: y.iter().copied().fold(f64::INFINITY, f64::min),
            y_hi: y.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            slope: if sxx > 0.0 { sxy / sxx } else { 0.0 },
        }
    }

    fn range(&self) -> f64 {
        self.y_hi - self.y_lo
    }

    fn increasing(&self) -> bool {
        self.slope >= 0.0
    }

    /// A steepness for a sigmoid through the data: the slope at the centre
    /// of a sigmoid spanning `range` is `range * k / 4`; the straight-line
    /// slope underestimates it, and the starts scale it up. Floored at one
    /// transition per force span so a flat trend still gives a curve.
    fn steepness(&self) -> f64 {
        let span = (self.x_hi - self.x_lo).max(f64::MIN_POSITIVE);
        (4.0 * self.slope.abs() / self.range()).max(1.0 / span)
    }
}

/// The force of the point whose slip is nearest `level`.
fn force_at_level(x: &[f64], y: &[f64], level: f64) -> f64 {
    let mut best = (f64::INFINITY, x[0]);
    for (&xi, &yi) in x.iter().zip(y) {
        let d = (yi - level).abs();
        if d < best.0 {
            best = (d, xi);
        }
    }
    best.1
}

/// Data-driven starting points for each nonlinear model.
pub(super) fn starting_points(model: CurveModel, x: &[f64], y: &[f64]) -> Vec<Vec<f64>> {
    let s = Shape::of(x, y);
    let range = s.range();
    let mid_force = force_at_level(x, y, 0.5 * (s.y_lo + s.y_hi));
    let k = s.steepness();
    // Both trends: the data's first, then the opposite in case it is weak.
    let signs = if s.increasing() { [1.0, -1.0] } else { [-1.0, 1.0] };
    // (k1, k2) of eq. 15 with k3 > 0 for a rising (+1) or falling (-1) trend.
    let sigmoid_ends = |sign: f64| {
        if sign > 0.0 {
            (s.y_hi, -range)
        } else {
            (s.y_lo, range)
        }
    };
    let mut starts = Vec::new();
    match model {
        // k1 + k2 / (1 + exp(k3 (F - k4))) with k3 > 0 goes from k1 + k2
        // (F -> -inf) to k1: rising data start at k1 = max, k2 = -range.
        CurveModel::Sigmoid => {
            // Steepness a few multiples of the estimate, centre at the
            // mid-slip force, and once at the median force.
            for &sign in &signs {
                let (k1, k2) = sigmoid_ends(sign);
                for scale in [0.5, 1.0, 2.0, 4.0] {
                    starts.push(vec![k1, k2, scale * k, mid_force]);
                }
                starts.push(vec![k1, k2, k, s.x_median]);
            }
        }
        CurveModel::FiveParameterSigmoid => {
            // Exponents either side of 1, in both forms: the mirrored
            // (k1 + k2, -k2, -k3, k4) is the same eq. 15 curve but not once
            // k5 != 1. (`fit_nonlinear` adds the fitted eq. 15 sigmoid with
            // k5 = 1 in front.)
            for &sign in &signs {
                let (k1, k2) = sigmoid_ends(sign);
                for k5 in [0.5, 2.0] {
                    starts.push(vec![k1, k2, k, mid_force, k5]);
                    starts.push(vec![k1 + k2, -k2, -k, mid_force, k5]);
                }
            }
        }
        CurveModel::Hill => {
            // k1 + (k2 - k1) x^k4 / (k3^k4 + x^k4), x = max(F, 0): k1 at
            // zero force, k2 at large force, k3 > 0 the half-effect force.
            let positive: Vec<f64> = x.iter().copied().filter(|&f| f > 0.0).collect();
            let half = if mid_force > 0.0 {
                mid_force
            } else if positive.is_empty() {
                1.0
            } else {
                positive.iter().sum::<f64>() / positive.len() as f64
            };
            for &sign in &signs {
                let (k1, k2) = if sign > 0.0 {
                    (s.y_lo, s.y_hi)
                } else {
                    (s.y_hi, s.y_lo)
                };
                for k3 in [half, 2.0 * half] {
                    for k4 in [1.0, 2.0, 4.0] {
                        starts.push(vec![k1, k2, k3, k4]);
                    }
                }
            }
        }
        CurveModel::Boltzmann => {
            // k2 + (k1 - k2) / (1 + exp((F - k3) / k4)): k1 at F -> -inf,
            // k2 at F -> +inf, width k4 = 1 / steepness.
            for &sign in &signs {
                let (k1, k2) = if sign > 0.0 {
                    (s.y_lo, s.y_hi)
                } else {
                    (s.y_hi, s.y_lo)
                };
                for scale in [0.25, 0.5, 1.0, 2.0] {
                    starts.push(vec![k1, k2, mid_force, scale / k]);
                }
                starts.push(vec![k1, k2, s.x_median, 1.0 / k]);
            }
        }
        CurveModel::Logistic => {
            // k1 / (1 + exp(-k2 (F - k3))): from 0 to k1, centre where the
            // slip is k1 / 2.
            for k1 in [s.y_hi, s.y_lo] {
                if k1.abs() < 1e-9 {
                    continue;
                }
                let centre = force_at_level(x, y, 0.5 * k1);
                for &sign in &signs {
                    for scale in [0.5, 1.0, 2.0, 4.0] {
                        let k2 = sign * scale * 4.0 * s.slope.abs().max(range / (s.x_hi - s.x_lo)) / k1.abs();
                        starts.push(vec![k1, k2, centre]);
                    }
                }
            }
        }
        CurveModel::Polynomial => {}
    }
    starts
}
