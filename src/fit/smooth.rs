//! The centred moving average of MODEL.md section 7 (paper section 3.3:
//! the 10 Hz logs are smoothed with a window of 5 before fitting), as
//! MATLAB's `smooth(y, span)` with the `moving` method computes it: at
//! index `i` of `n` the half-width is `min(h, i, n - 1 - i)` with
//! `h = (window - 1) / 2`, so the window shrinks symmetrically at the ends
//! (the first and last values are kept as they are). An even window acts as
//! the odd one below it, as in MATLAB. Window 1 is no smoothing.

use thiserror::Error;

/// Why a series cannot be smoothed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum SmoothError {
    /// A window of 0 samples.
    #[error("moving-average window must be at least 1, got 0")]
    ZeroWindow,
}

/// Centred moving average of `values` with `window` points.
///
/// ```rust
/// use slipnav::fit::{SmoothError, moving_average};
///
/// let smoothed = moving_average(&[1.0, 2.0, 6.0, 2.0, 1.0], 3)?;
/// // The ends are kept; inside, the mean of three.
/// assert_eq!(smoothed, [1.0, 3.0, 10.0 / 3.0, 3.0, 1.0]);
/// assert_eq!(moving_average(&[1.0, 2.0], 1)?, [1.0, 2.0]);
/// assert_eq!(moving_average(&[1.0], 0), Err(SmoothError::ZeroWindow));
/// # Ok::<(), SmoothError>(())
/// ```
pub fn moving_average(values: &[f64], window: usize) -> Result<Vec<f64>, SmoothError> {
    if window == 0 {
        return Err(SmoothError::ZeroWindow);
    }
    let h = (window - 1) / 2;
    let n = values.len();
    Ok((0..n)
        .map(|i| {
            let half = h.min(i).min(n - 1 - i);
            let span = &values[i - half..=i + half];
            span.iter().sum::<f64>() / span.len() as f64
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn window_five_by_hand_with_shrinking_ends() {
        let x = [1.0, 2.0, 6.0, 4.0, 10.0, 3.0, 8.0];
        // i=0: half 0 -> 1.   i=1: half 1 -> (1+2+6)/3 = 3.
        // i=2: (1+2+6+4+10)/5 = 4.6.  i=3: (2+6+4+10+3)/5 = 5.
        // i=4: (6+4+10+3+8)/5 = 6.2.  i=5: half 1 -> (10+3+8)/3 = 7.
        // i=6: half 0 -> 8.
        let y = moving_average(&x, 5).unwrap();
        assert!(close(&y, &[1.0, 3.0, 4.6, 5.0, 6.2, 7.0, 8.0]), "{y:?}");
    }

    #[test]
    fn window_one_is_the_identity_and_even_windows_act_as_the_odd_below() {
        let x = [1.0, 2.0, 6.0, 4.0, 10.0, 3.0, 8.0];
        assert!(close(&moving_average(&x, 1).unwrap(), &x));
        // Window 2 -> h = 0: identity too.
        assert!(close(&moving_average(&x, 2).unwrap(), &x));
        // Window 4 == window 3: (1), (1+2+6)/3 = 3, (2+6+4)/3 = 4, (6+4+10)/3 = 6.6667,
        // (4+10+3)/3 = 5.6667, (10+3+8)/3 = 7, (8).
        let w3 = moving_average(&x, 3).unwrap();
        assert!(close(&moving_average(&x, 4).unwrap(), &w3));
        assert!(
            close(&w3, &[1.0, 3.0, 4.0, 20.0 / 3.0, 17.0 / 3.0, 7.0, 8.0]),
            "{w3:?}"
        );
    }

    #[test]
    fn a_window_wider_than_the_series_shrinks_to_fit() {
        // n = 3, window 7 (h = 3): ends keep their value, the middle is the mean.
        let y = moving_average(&[3.0, 6.0, 0.0], 7).unwrap();
        assert!(close(&y, &[3.0, 3.0, 0.0]), "{y:?}");
        assert_eq!(moving_average(&[], 5).unwrap(), Vec::<f64>::new());
        assert_eq!(moving_average(&[2.5], 5).unwrap(), vec![2.5]);
    }

    #[test]
    fn window_zero_is_refused() {
        assert_eq!(moving_average(&[1.0], 0), Err(SmoothError::ZeroWindow));
    }
}
