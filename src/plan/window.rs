//! The transient window (MODEL.md section 3): inside its radius around
//! the rover, an edge is priced with the selected slip curve instead of the
//! mean, chosen by the edge's destination cell.

use crate::model::SlipSource;

/// The online window (MODEL.md section 3): inside `radius_m` of the rover,
/// edges use the selected curve instead of the mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientWindow {
    /// Centre `[x, y]` in map metres (the rover).
    pub centre_m: [f64; 2],
    /// Radius, metres.
    pub radius_m: f64,
    /// Index of the selected curve in the curve set.
    pub curve: usize,
}

impl TransientWindow {
    /// The slip source for an edge ending at the cell centred at `to_m`.
    #[inline]
    pub fn source_at(window: Option<&Self>, to_m: [f64; 2]) -> SlipSource {
        match window {
            Some(w)
                if (to_m[0] - w.centre_m[0]).powi(2) + (to_m[1] - w.centre_m[1]).powi(2)
                    <= w.radius_m * w.radius_m =>
            {
                SlipSource::Curve(w.curve)
            }
            _ => SlipSource::Mean,
        }
    }

    /// The selected curve for an edge ending at `to_m`, `None` for the mean.
    #[inline]
    pub fn curve_at(window: Option<&Self>, to_m: [f64; 2]) -> Option<usize> {
        match Self::source_at(window, to_m) {
            SlipSource::Curve(k) => Some(k),
            SlipSource::Mean => None,
        }
    }
}
