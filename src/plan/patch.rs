//! A map change as the incremental planner takes it (a rectangle of new
//! elevations) and what the change did to its edge records.

/// A rectangle of new elevations, row-major, row 0 southernmost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElevationPatch<'a> {
    /// Map row of the patch's first row.
    pub row0: usize,
    /// Map column of the patch's first column.
    pub col0: usize,
    /// Rows of the patch.
    pub rows: usize,
    /// Columns of the patch.
    pub cols: usize,
    /// `rows * cols` elevations, metres (NaN = no data).
    pub elevations_m: &'a [f32],
}

/// What a map change did to the cost table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChangeEffect {
    /// Cells whose elevation changed (patches) or whose slip source changed (window).
    pub changed_cells: usize,
    /// Edge records recomputed from poses.
    pub edges_recomputed: usize,
    /// Edge costs that came out different (records or slip sources).
    pub edges_changed: usize,
    /// True when the change fell back to a full recompute and search restart.
    pub full_replan: bool,
}
