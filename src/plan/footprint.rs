//! The rover's footprint in cells (MODEL.md section 2): how far around a
//! pose's centre cell its wheels, and the bilinear interpolation of their
//! heights, can read; a patch re-prices the edges within it.

use crate::model::RoverParams;

/// Cells around a pose's centre cell that its wheels can read: wheels sit
/// within `max(hypot(l_f, T/2), hypot(l_r, T/2))` of the centre (MODEL.md
/// section 2) and bilinear interpolation reads one cell further. A
/// footprint wider than any map (cell indices are `u32`), or one that is
/// not a number, is [`MAX_FOOTPRINT_CELLS`]: every pose of such a rover
/// reads off the map anyway, and the bound keeps the sums of cell indices
/// and footprint from overflowing.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::plan::{MAX_FOOTPRINT_CELLS, footprint_cells};
///
/// let t = Profile::builtin()?.traversability;
/// let coarse = footprint_cells(t.rover(), 0.1);
/// assert!(footprint_cells(t.rover(), 0.05) > coarse && coarse >= 2);
/// // No cell size, no bound on the cells read: the widest footprint.
/// assert_eq!(footprint_cells(t.rover(), 0.0), MAX_FOOTPRINT_CELLS);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn footprint_cells(rover: &RoverParams, resolution_m: f64) -> usize {
    let half_track = rover.track_m / 2.0;
    let wheel_radius_m = rover
        .l_front_m
        .hypot(half_track)
        .max(rover.l_rear_m.hypot(half_track));
    let cells = (wheel_radius_m / resolution_m).ceil();
    if cells < MAX_FOOTPRINT_CELLS as f64 {
        // Below the bound and not NaN: the cast is exact.
        cells.max(0.0) as usize + 1
    } else {
        MAX_FOOTPRINT_CELLS
    }
}

/// The widest footprint [`footprint_cells`] reports.
pub const MAX_FOOTPRINT_CELLS: usize = u32::MAX as usize;
