//! DEM grid (MODEL.md section 1), generators for the paper's test
//! environments, and DEM file I/O.
//!
//! Cell `(row, col)` has its centre at `x = col * res`, `y = row * res`;
//! row grows north, col grows east. Elevations are metres, NaN = no data.

mod ascii;
#[cfg(feature = "synthetic-terrain")]
mod generate;
#[cfg(feature = "geotiff")]
mod geotiff;
mod smooth;

pub use ascii::{read_ascii_grid, write_ascii_grid};
#[cfg(feature = "synthetic-terrain")]
pub use generate::{TerrainKind, TerrainSpec, generate};
#[cfg(feature = "geotiff")]
pub use geotiff::{GeoTiffOptions, read_geotiff, read_geotiff_with};
pub use smooth::box_smoothed;

use thiserror::Error;

/// Why a DEM could not be built or read.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum DemError {
    /// Fewer than 2 rows or columns: bilinear interpolation needs 2x2.
    #[error("DEM must be at least 2x2 cells, got {rows}x{cols}")]
    TooSmall {
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// More cells than the planner's 32-bit cell index can address.
    #[error("DEM of {rows}x{cols} cells is larger than the supported {limit} cells")]
    TooLarge {
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
        /// Most cells supported.
        limit: usize,
    },
    /// Cell size not a positive finite number.
    #[error("cell size must be a positive finite number of metres, got {0}")]
    BadResolution(f64),
    /// Elevation count does not match rows x cols.
    #[error("expected {expected} elevations for the grid, found {found}")]
    WrongLength {
        /// `rows * cols`.
        expected: usize,
        /// Elevations given.
        found: usize,
    },
    /// A parse failure at a 1-based line of the file.
    #[error("line {line}: {message}")]
    Parse {
        /// The 1-based line.
        line: usize,
        /// What was wrong there.
        message: String,
    },
    /// A format-level failure (GeoTIFF tags, sample type).
    #[error("{0}")]
    Format(String),
}

/// Largest grid the planners index with `u32` (with room for a sentinel).
pub const MAX_CELLS: usize = (u32::MAX - 1) as usize;

/// The coordinate reference system a DEM file was given in, and the units
/// its numbers were converted from (reported, not used in planning: the
/// grid itself is always metres).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpatialReference {
    /// The CRS as the file names it, e.g. `EPSG:32633`, or `none`.
    pub crs: String,
    /// Unit of the file's cell size and origin, e.g. `US survey foot`.
    pub horizontal_unit: String,
    /// Unit of the file's elevations and the rule that chose it.
    pub vertical_unit: String,
}

/// A digital elevation model on a square grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Dem {
    rows: usize,
    cols: usize,
    resolution_m: f64,
    /// Map-frame position of cell (0, 0) (`xllcorner`, `yllcorner`);
    /// reported, not used in planning.
    origin_m: [f64; 2],
    /// Where a DEM file's numbers came from; `None` for generated maps.
    spatial_reference: Option<SpatialReference>,
    elevations_m: Vec<f32>,
}

impl Dem {
    /// Builds a DEM from row-major elevations, row 0 southernmost.
    ///
    /// ```rust
    /// use slipnav::terrain::{Dem, DemError};
    ///
    /// // 2 rows x 3 columns of 0.5 m; row 0 is the southern one.
    /// let dem = Dem::new(2, 3, 0.5, vec![0.0, 0.1, 0.2, 1.0, 1.1, 1.2])?;
    /// assert_eq!(dem.get(1, 2), Some(1.2));
    /// assert_eq!(dem.cell_centre_m(1, 2), [1.0, 0.5]);
    /// // Halfway between rows 0 and 1 of column 0.
    /// assert_eq!(dem.bilinear(0.0, 0.5), Some(0.5));
    /// // Five elevations cannot fill six cells.
    /// let short = Dem::new(2, 3, 0.5, vec![0.0; 5]);
    /// assert_eq!(short, Err(DemError::WrongLength { expected: 6, found: 5 }));
    /// # Ok::<(), DemError>(())
    /// ```
    pub fn new(
        rows: usize,
        cols: usize,
        resolution_m: f64,
        elevations_m: Vec<f32>,
    ) -> Result<Self, DemError> {
        if rows < 2 || cols < 2 {
            return Err(DemError::TooSmall { rows, cols });
        }
        let cells = rows.saturating_mul(cols);
        if cells > MAX_CELLS {
            return Err(DemError::TooLarge {
                rows,
                cols,
                limit: MAX_CELLS,
            });
        }
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(DemError::BadResolution(resolution_m));
        }
        if elevations_m.len() != cells {
            return Err(DemError::WrongLength {
                expected: cells,
                found: elevations_m.len(),
            });
        }
        Ok(Self {
            rows,
            cols,
            resolution_m,
            origin_m: [0.0, 0.0],
            spatial_reference: None,
            elevations_m,
        })
    }

    /// A level DEM at elevation `z_m`.
    pub fn flat(rows: usize, cols: usize, resolution_m: f64, z_m: f32) -> Result<Self, DemError> {
        let cells = rows.saturating_mul(cols).min(MAX_CELLS + 1);
        Self::new(rows, cols, resolution_m, vec![z_m; cells])
    }

    /// Sets the reported map origin (lower-left corner), in metres.
    #[must_use]
    pub fn with_origin(mut self, origin_m: [f64; 2]) -> Self {
        self.origin_m = origin_m;
        self
    }

    /// Records the file's CRS and units (reported, not used in planning).
    #[must_use]
    pub fn with_spatial_reference(mut self, reference: SpatialReference) -> Self {
        self.spatial_reference = Some(reference);
        self
    }

    /// The file's CRS and units, `None` for a generated map.
    pub fn spatial_reference(&self) -> Option<&SpatialReference> {
        self.spatial_reference.as_ref()
    }

    /// Rows (south to north).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns (west to east).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// `rows * cols`.
    pub fn cell_count(&self) -> usize {
        self.elevations_m.len()
    }

    /// Cell size, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// Where cell (0, 0)'s centre lies in the file's map coordinates,
    /// `[x, y]` metres (`[0, 0]` for a generated map).
    pub fn origin_m(&self) -> [f64; 2] {
        self.origin_m
    }

    /// Row-major elevations, row 0 southernmost.
    pub fn elevations_m(&self) -> &[f32] {
        &self.elevations_m
    }

    /// Mutable elevations (for applying patches in place).
    pub fn elevations_m_mut(&mut self) -> &mut [f32] {
        &mut self.elevations_m
    }

    /// Row-major index of a cell; the caller guarantees it is inside.
    #[inline]
    pub fn index(&self, row: usize, col: usize) -> usize {
        row * self.cols + col
    }

    /// Elevation of a cell, `None` outside the grid.
    #[inline]
    pub fn get(&self, row: usize, col: usize) -> Option<f32> {
        if row < self.rows && col < self.cols {
            self.elevations_m.get(self.index(row, col)).copied()
        } else {
            None
        }
    }

    /// True when the cell exists and has data.
    pub fn is_valid_cell(&self, row: usize, col: usize) -> bool {
        self.get(row, col).is_some_and(f32::is_finite)
    }

    /// Map-frame centre of a cell, metres.
    pub fn cell_centre_m(&self, row: usize, col: usize) -> [f64; 2] {
        [col as f64 * self.resolution_m, row as f64 * self.resolution_m]
    }

    /// Nearest cell centre to a map-frame point, `None` outside the grid.
    pub fn nearest_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        let col = (x_m / self.resolution_m).round();
        let row = (y_m / self.resolution_m).round();
        let inside =
            col >= 0.0 && row >= 0.0 && col <= (self.cols - 1) as f64 && row <= (self.rows - 1) as f64;
        // `as usize` is exact here: both are whole numbers inside the grid.
        inside.then_some((row as usize, col as usize))
    }

    /// Bilinear elevation at cell coordinates `u = x/res`, `v = y/res`
    /// (MODEL.md section 2). `None` outside `[0, cols-1] x [0, rows-1]` or
    /// when any of the four interpolation cells is NaN.
    #[inline]
    pub fn bilinear(&self, u: f64, v: f64) -> Option<f64> {
        let max_u = (self.cols - 1) as f64;
        let max_v = (self.rows - 1) as f64;
        if !(u >= 0.0 && v >= 0.0 && u <= max_u && v <= max_v) {
            return None;
        }
        // The upper neighbour must exist, so the base cell stops one short
        // of the last row/column; the fraction then reaches 1.0 exactly.
        // u, v >= 0 here, so truncation is floor (and needs no libm call).
        let c0 = (u as usize).min(self.cols - 2);
        let r0 = (v as usize).min(self.rows - 2);
        let fu = u - c0 as f64;
        let fv = v - r0 as f64;
        let i = self.index(r0, c0);
        let z00 = *self.elevations_m.get(i)?;
        let z01 = *self.elevations_m.get(i + 1)?;
        let z10 = *self.elevations_m.get(i + self.cols)?;
        let z11 = *self.elevations_m.get(i + self.cols + 1)?;
        bilinear_blend(fu, fv, [z00, z01, z10, z11])
    }
}

/// The bilinear blend of a cell's four corners `[z00, z01, z10, z11]`
/// (row-major: `z01` is one column on, `z10` one row on) at fractions
/// `fu` along the row and `fv` down the column; `None` where a corner is
/// no-data. The one formula every height lookup uses.
///
/// ```
/// use slipnav::terrain::bilinear_blend;
///
/// assert_eq!(bilinear_blend(0.5, 0.5, [0.0, 1.0, 2.0, 3.0]), Some(1.5));
/// assert_eq!(bilinear_blend(0.0, 0.0, [f32::NAN, 1.0, 2.0, 3.0]), None);
/// ```
#[inline]
pub fn bilinear_blend(fu: f64, fv: f64, [z00, z01, z10, z11]: [f32; 4]) -> Option<f64> {
    let (z00, z01, z10, z11) = (f64::from(z00), f64::from(z01), f64::from(z10), f64::from(z11));
    let z = (z00 * (1.0 - fu) + z01 * fu) * (1.0 - fv) + (z10 * (1.0 - fu) + z11 * fu) * fv;
    z.is_finite().then_some(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Dem {
        // z = 2*col + 3*row at 0.5 m cells.
        let mut z = Vec::new();
        for row in 0..4 {
            for col in 0..5 {
                z.push((2 * col + 3 * row) as f32);
            }
        }
        Dem::new(4, 5, 0.5, z).unwrap()
    }

    #[test]
    fn bilinear_reproduces_a_plane_exactly_including_the_far_edge() {
        let dem = ramp();
        for (u, v) in [(0.0, 0.0), (1.25, 2.5), (4.0, 3.0), (3.999, 0.001)] {
            let z = dem.bilinear(u, v).unwrap();
            assert!((z - (2.0 * u + 3.0 * v)).abs() < 1e-9, "{u},{v}: {z}");
        }
    }

    #[test]
    fn bilinear_rejects_points_outside_and_next_to_no_data() {
        let mut dem = ramp();
        assert_eq!(dem.bilinear(-0.01, 1.0), None);
        assert_eq!(dem.bilinear(4.01, 1.0), None);
        assert_eq!(dem.bilinear(1.0, 3.2), None);
        let i = dem.index(1, 1);
        dem.elevations_m_mut()[i] = f32::NAN;
        assert_eq!(dem.bilinear(0.5, 0.5), None);
        assert_eq!(dem.bilinear(1.5, 1.5), None);
        assert!(dem.bilinear(2.5, 2.5).is_some());
    }

    #[test]
    fn nearest_cell_snaps_to_the_closest_centre_and_refuses_outside() {
        let dem = ramp();
        assert_eq!(dem.nearest_cell(0.74, 0.26), Some((1, 1)));
        assert_eq!(dem.nearest_cell(2.0, 1.5), Some((3, 4)));
        assert_eq!(dem.nearest_cell(2.3, 0.0), None);
        assert_eq!(dem.nearest_cell(-0.3, 0.0), None);
    }

    #[test]
    fn construction_refuses_bad_shapes() {
        assert_eq!(
            Dem::new(1, 5, 0.1, vec![0.0; 5]),
            Err(DemError::TooSmall { rows: 1, cols: 5 })
        );
        assert!(matches!(
            Dem::new(2, 2, 0.0, vec![0.0; 4]),
            Err(DemError::BadResolution(_))
        ));
        assert_eq!(
            Dem::new(2, 2, 0.1, vec![0.0; 3]),
            Err(DemError::WrongLength {
                expected: 4,
                found: 3
            })
        );
    }
}
