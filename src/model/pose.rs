//! Rover pose on the DEM, eq. 9-14 (MODEL.md section 2), evaluated at a
//! cell centre with a heading. Body frame: x forward, y left. Pitch is
//! negative when ascending (front higher), as in the paper.

use super::rover::RoverParams;
use crate::terrain::{Dem, bilinear_blend};

/// Elevations a pose can be evaluated on: the whole DEM, or a copy of a
/// window of it ([`HeightRegion`], for a worker thread). Coordinates are
/// always the whole map's, so both give bit-identical poses.
pub trait Heights {
    /// Rows of the whole map.
    fn rows(&self) -> usize;
    /// Columns of the whole map.
    fn cols(&self) -> usize;
    /// Cell size, metres.
    fn resolution_m(&self) -> f64;
    /// Elevation of a cell, `None` off the grid (NaN = no data).
    fn elevation(&self, row: usize, col: usize) -> Option<f32>;

    /// The elevations as one row-major rectangle, for readers that index
    /// them directly ([`PoseStencil`](super::stencil::PoseStencil)); `None`
    /// when they are not stored so (such readers then use the other methods).
    #[inline]
    fn grid_view(&self) -> Option<GridView<'_>> {
        None
    }

    /// True when the cell exists and has data.
    #[inline]
    fn is_valid_cell(&self, row: usize, col: usize) -> bool {
        self.elevation(row, col).is_some_and(f32::is_finite)
    }

    /// Map-frame centre of a cell, metres (MODEL.md section 1).
    #[inline]
    fn cell_centre_m(&self, row: usize, col: usize) -> [f64; 2] {
        let res = self.resolution_m();
        [col as f64 * res, row as f64 * res]
    }

    /// Bilinear elevation at cell coordinates `u = x/res`, `v = y/res`
    /// (MODEL.md section 2): `None` outside `[0, cols-1] x [0, rows-1]` or
    /// when any of the four interpolation cells is NaN. The same arithmetic
    /// as `Dem::bilinear`.
    #[inline]
    fn bilinear(&self, u: f64, v: f64) -> Option<f64> {
        let (rows, cols) = (self.rows(), self.cols());
        if !(u >= 0.0 && v >= 0.0 && u <= (cols - 1) as f64 && v <= (rows - 1) as f64) {
            return None;
        }
        // u, v >= 0 here, so truncation is floor; the base cell stops one
        // short of the last row/column so the fraction can reach 1.0.
        let (r0, c0) = ((v as usize).min(rows - 2), (u as usize).min(cols - 2));
        let corners = [
            self.elevation(r0, c0)?,
            self.elevation(r0, c0 + 1)?,
            self.elevation(r0 + 1, c0)?,
            self.elevation(r0 + 1, c0 + 1)?,
        ];
        bilinear_blend(u - c0 as f64, v - r0 as f64, corners)
    }
}

/// A row-major rectangle of a map's elevations: rows `row0..row0 + rows`,
/// columns `col0..col0 + cols` of a map of `map_rows x map_cols`.
#[derive(Debug, Clone, Copy)]
pub struct GridView<'a> {
    /// `rows * cols` elevations, metres (NaN = no data).
    pub z: &'a [f32],
    /// Map row of the first row.
    pub row0: usize,
    /// Map column of the first column.
    pub col0: usize,
    /// Rows held.
    pub rows: usize,
    /// Columns held (the row stride).
    pub cols: usize,
    /// Rows of the whole map.
    pub map_rows: usize,
    /// Columns of the whole map.
    pub map_cols: usize,
}

impl Heights for Dem {
    #[inline]
    fn rows(&self) -> usize {
        Dem::rows(self)
    }

    #[inline]
    fn cols(&self) -> usize {
        Dem::cols(self)
    }

    #[inline]
    fn resolution_m(&self) -> f64 {
        Dem::resolution_m(self)
    }

    #[inline]
    fn elevation(&self, row: usize, col: usize) -> Option<f32> {
        self.get(row, col)
    }

    /// The DEM's own bilinear (the same arithmetic, one index computation).
    #[inline]
    fn bilinear(&self, u: f64, v: f64) -> Option<f64> {
        Dem::bilinear(self, u, v)
    }

    #[inline]
    fn grid_view(&self) -> Option<GridView<'_>> {
        Some(GridView {
            z: self.elevations_m(),
            row0: 0,
            col0: 0,
            rows: Dem::rows(self),
            cols: Dem::cols(self),
            map_rows: Dem::rows(self),
            map_cols: Dem::cols(self),
        })
    }
}

/// A copy of the rectangle `row0.. x col0..` of a map's elevations, with
/// capacity fixed at creation; cells outside it read as missing.
#[derive(Debug, Clone)]
pub struct HeightRegion {
    map_rows: usize,
    map_cols: usize,
    resolution_m: f64,
    row0: usize,
    col0: usize,
    region_rows: usize,
    region_cols: usize,
    z: Vec<f32>,
}

impl HeightRegion {
    /// Room for `capacity` cells of a map of `map_rows x map_cols`.
    pub fn with_capacity(map_rows: usize, map_cols: usize, resolution_m: f64, capacity: usize) -> Self {
        Self {
            map_rows,
            map_cols,
            resolution_m,
            row0: 0,
            col0: 0,
            region_rows: 0,
            region_cols: 0,
            z: Vec::with_capacity(capacity),
        }
    }

    /// Most cells the region holds.
    pub fn capacity(&self) -> usize {
        self.z.capacity()
    }

    /// Bytes reserved for the elevations.
    pub fn reserved_bytes(&self) -> usize {
        self.z.capacity() * size_of::<f32>()
    }

    /// Copies rows `r0..=r1`, columns `c0..=c1` of `dem`; false (and
    /// nothing copied) when that is more than the capacity or another map.
    pub fn copy_from(&mut self, dem: &Dem, (r0, r1): (usize, usize), (c0, c1): (usize, usize)) -> bool {
        let (rows, cols) = (r1 + 1 - r0.min(r1 + 1), c1 + 1 - c0.min(c1 + 1));
        if rows * cols > self.z.capacity() || dem.rows() != self.map_rows || dem.cols() != self.map_cols {
            return false;
        }
        self.z.clear();
        let all = dem.elevations_m();
        // `rows` slices of `cols` cells, within the reserved capacity.
        for r in r0..r0 + rows {
            let from = r * self.map_cols + c0;
            match all.get(from..from + cols) {
                Some(line) => self.z.extend_from_slice(line),
                None => return false,
            }
        }
        (self.row0, self.col0, self.region_rows, self.region_cols) = (r0, c0, rows, cols);
        true
    }
}

impl Heights for HeightRegion {
    #[inline]
    fn rows(&self) -> usize {
        self.map_rows
    }

    #[inline]
    fn cols(&self) -> usize {
        self.map_cols
    }

    #[inline]
    fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    #[inline]
    fn elevation(&self, row: usize, col: usize) -> Option<f32> {
        let (r, c) = (row.checked_sub(self.row0)?, col.checked_sub(self.col0)?);
        if r >= self.region_rows || c >= self.region_cols {
            return None;
        }
        self.z.get(r * self.region_cols + c).copied()
    }

    #[inline]
    fn grid_view(&self) -> Option<GridView<'_>> {
        Some(GridView {
            z: &self.z,
            row0: self.row0,
            col0: self.col0,
            rows: self.region_rows,
            cols: self.region_cols,
            map_rows: self.map_rows,
            map_cols: self.map_cols,
        })
    }

    /// The trait's arithmetic with one index computation for the 4 cells.
    #[inline]
    fn bilinear(&self, u: f64, v: f64) -> Option<f64> {
        let (rows, cols) = (self.map_rows, self.map_cols);
        if !(u >= 0.0 && v >= 0.0 && u <= (cols - 1) as f64 && v <= (rows - 1) as f64) {
            return None;
        }
        let (r0, c0) = ((v as usize).min(rows - 2), (u as usize).min(cols - 2));
        let (r, c) = (r0.checked_sub(self.row0)?, c0.checked_sub(self.col0)?);
        if r + 1 >= self.region_rows || c + 1 >= self.region_cols {
            return None;
        }
        let (i, w) = (r * self.region_cols + c, self.region_cols);
        let corners = [
            *self.z.get(i)?,
            *self.z.get(i + 1)?,
            *self.z.get(i + w)?,
            *self.z.get(i + w + 1)?,
        ];
        bilinear_blend(u - c0 as f64, v - r0 as f64, corners)
    }
}

/// Roll and pitch, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Roll (eq. 13).
    pub roll_rad: f64,
    /// Pitch (eq. 14): negative ascending, positive descending.
    pub pitch_rad: f64,
}

/// `asin` that refuses arguments outside [-1, 1] (an invalid pose) and NaN.
#[inline]
fn checked_asin(x: f64) -> Option<f64> {
    (-1.0..=1.0).contains(&x).then(|| x.asin())
}

/// Pose of the rover centred on cell `(row, col)` facing `heading_rad`
/// (`atan2(d_row, d_col)`), or `None` when a wheel is off the map, touches
/// no-data, or an `asin` argument leaves [-1, 1].
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::{pose_at, pose_facing};
/// use slipnav::terrain::Dem;
///
/// let rover = *Profile::builtin()?.traversability.rover();
/// // A plane rising 0.1 m per metre northwards (rows), 5 cm cells.
/// let (rows, cols, res) = (20, 20, 0.05);
/// let z: Vec<f32> = (0..rows * cols).map(|i| ((i / cols) as f64 * res * 0.1) as f32).collect();
/// let dem = Dem::new(rows, cols, res, z)?;
/// // Facing north the rover climbs: pitch -asin(dz / wheelbase), no roll.
/// let north = pose_at(&dem, &rover, 10, 10, std::f64::consts::FRAC_PI_2).unwrap();
/// assert!((north.pitch_rad + 0.1f64.asin()).abs() < 1e-6, "{north:?}");
/// assert!(north.roll_rad.abs() < 1e-6);
/// assert_eq!(pose_facing(&dem, &rover, 10, 10, (1.0, 0.0)), Some(north));
/// // Near the edge a wheel is off the map.
/// assert_eq!(pose_at(&dem, &rover, 0, 0, 0.0), None);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[inline]
pub fn pose_at(
    dem: &impl Heights,
    rover: &RoverParams,
    row: usize,
    col: usize,
    heading_rad: f64,
) -> Option<Pose> {
    pose_facing(dem, rover, row, col, heading_rad.sin_cos())
}

/// [`pose_at`] with the heading given as `(sin, cos)`, for callers that
/// keep them per direction.
#[inline]
pub fn pose_facing(
    dem: &impl Heights,
    rover: &RoverParams,
    row: usize,
    col: usize,
    sin_cos: (f64, f64),
) -> Option<Pose> {
    pose_at_point(dem, rover, dem.cell_centre_m(row, col), sin_cos)
}

/// The pose with the body centre at any map-frame point `centre_m` (the
/// simulated rover between cell centres), heading as `(sin, cos)`.
#[inline]
pub fn pose_at_point(
    dem: &impl Heights,
    rover: &RoverParams,
    centre_m: [f64; 2],
    (sin, cos): (f64, f64),
) -> Option<Pose> {
    let res = dem.resolution_m();
    let [cx, cy] = centre_m;
    let half_track = rover.track_m / 2.0;
    let wheel = |forward: f64, left: f64| {
        let x = cx + cos * forward - sin * left;
        let y = cy + sin * forward + cos * left;
        dem.bilinear(x / res, y / res)
    };
    let z_fl = wheel(rover.l_front_m, half_track)?;
    let z_fr = wheel(rover.l_front_m, -half_track)?;
    let z_rl = wheel(-rover.l_rear_m, half_track)?;
    let z_rr = wheel(-rover.l_rear_m, -half_track)?;
    pose_from_wheel_heights(rover, z_fl, z_fr, z_rl, z_rr)
}

/// Eq. 9-14 from the four wheel heights. `cos(asin(a)) = sqrt(1 - a^2)`
/// and `sin(asin(a)) = a` stand in for the trigonometry of eq. 11-12.
#[inline]
pub fn pose_from_wheel_heights(
    rover: &RoverParams,
    z_fl: f64,
    z_fr: f64,
    z_rl: f64,
    z_rr: f64,
) -> Option<Pose> {
    let wheelbase = rover.wheelbase_m();
    let sin_l = (z_rl - z_fl) / wheelbase;
    let sin_r = (z_rr - z_fr) / wheelbase;
    let theta_l = checked_asin(sin_l)?; // eq. 9
    let theta_r = checked_asin(sin_r)?; // eq. 10
    let lever = rover.body_height_m + 2.0 * rover.wheel_radius_m;
    let z_l = z_rl + lever * (1.0 - sin_l * sin_l).sqrt() - rover.l_rear_m * sin_l; // eq. 11
    let z_r = z_rr + lever * (1.0 - sin_r * sin_r).sqrt() - rover.l_rear_m * sin_r; // eq. 12
    let roll_rad = checked_asin((z_l - z_r) / rover.track_m)?; // eq. 13
    let pitch_rad = (theta_l + theta_r) / 2.0; // eq. 14
    Some(Pose { roll_rad, pitch_rad })
}

#[cfg(test)]
mod tests;
