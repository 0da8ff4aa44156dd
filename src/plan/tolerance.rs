//! When two optimal path costs agree: the incremental and from-scratch
//! searches sum the same f32 edge costs in different orders and may pick
//! different paths among near-ties (MODEL.md section 4).

/// Float tolerance between two optimal path costs: each f32 addition along
/// a path of `edges` edges may round by half an f32 epsilon of the running
/// sum (at most `cost`), and near-ties may then pick different paths.
pub fn cost_tolerance(cost: f64, edges: usize) -> f64 {
    (edges as f64 + 1.0) * f64::from(f32::EPSILON) * cost.abs().max(1.0)
}

/// Whether two optimal results disagree beyond [`cost_tolerance`].
pub fn costs_disagree(a: Option<f64>, b: Option<f64>, edges: usize) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() > cost_tolerance(b, edges),
        (None, None) => false,
        _ => true,
    }
}

/// Whether a heading-aware cost `heading` disagrees with the grid's
/// optimum `grid` on the same map: one has a path and the other not, or
/// the turns made it cheaper than the grid's optimum, which no turn can.
///
/// ```
/// use slipnav::plan::heading_undercuts;
///
/// assert!(!heading_undercuts(Some(10.5), Some(10.0), 50));
/// assert!(heading_undercuts(Some(9.0), Some(10.0), 50));
/// assert!(heading_undercuts(None, Some(10.0), 50));
/// assert!(!heading_undercuts(None, None, 50));
/// ```
pub fn heading_undercuts(heading: Option<f64>, grid: Option<f64>, edges: usize) -> bool {
    match (heading, grid) {
        (Some(h), Some(g)) => h < g - cost_tolerance(g, edges),
        (None, None) => false,
        _ => true,
    }
}

#[cfg(test)]
mod tests;
