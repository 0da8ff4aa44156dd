//! Costs are computed in f64 and stored in f32 (MODEL.md section 4): the
//! rounding up that keeps a stored cost at or above the value computed,
//! and the heuristic's margin for the f32 costs that round to nearest.

/// Factor on `w_d` in every heuristic: table costs are computed in f32 with
/// round-to-nearest, so a cost may fall below `w_d * l` by a few ulps
/// (under 3e-7, relatively); `w_d * (1 - 1e-6) * octile` stays consistent.
pub const HEURISTIC_SCALE: f64 = 1.0 - 1e-6;

/// f64 -> f32, rounding towards +infinity, so that a stored cost is never
/// below the value computed and `w_d * octile` stays admissible.
#[inline]
pub fn round_up_f32(value: f64) -> f32 {
    let rounded = value as f32;
    if f64::from(rounded) < value {
        rounded.next_up()
    } else {
        rounded
    }
}
