//! Fast pose estimates with a stated error bound (issue 16): eq. 9-14
//! (MODEL.md section 2) evaluated from a per-heading stencil of the four
//! wheels' bilinear reads, and a bound on how far each angle can lie from
//! what [`pose_facing`](super::pose::pose_facing) computes for the same cell
//! and heading. The reference stays the definition; this is a way to get
//! the same records faster.
//!
//! The reference places each wheel at `cell centre + R(psi) * offset` in
//! metres and divides by the resolution, then interpolates; its rounding
//! depends on the cell. Here each wheel's offset in cells is computed once
//! per heading, as an integer base and fixed weights, so a pose is 16 loads,
//! 4 weighted sums, 3 `asin` by a rational approximation (fdlibm's, for
//! arguments up to 0.5) and 2 square roots, with no division by the
//! resolution, no floor and no per-wheel bounds checks.
//!
//! The bound. Let `eps = 2^-53`. The reference's wheel coordinate differs
//! from `cell + offset` by at most `delta = 8 eps (N + 8 a + 16)` cells for
//! a map of at most `N` rows or columns and offsets of at most `a` cells.
//! So a wheel height differs by at most `2 delta R + 16 eps Z`, where `R` is
//! the range and `Z` the largest magnitude of the elevations read (the 16
//! corners, and the cells on the far side where a wheel lies within
//! [`GRID_LINE`] of a grid line, where the reference may interpolate from
//! either side). That bound is carried through eq. 9-14 with the slopes of
//! `asin` and `sqrt` for arguments up to 0.5, the approximation's error and
//! the rounding of each step, and doubled. A pose the estimate cannot
//! bound so (a wheel near the map's or the data's edge, a cell without
//! data, an `asin` argument beyond 0.5, a rover without wheelbase or track)
//! is left to the reference ([`PoseStencil::estimate`] returns `None`).

mod asin;
mod run;

pub use asin::{ASIN_ERR, asin_small};

use super::pose::{GridView, Pose};
use super::rover::RoverParams;

/// A wheel closer than this (in cells) to a grid line may be interpolated
/// by the reference from the cells on either side of the line.
pub const GRID_LINE: f64 = 1e-6;

/// `2^-53`, the unit roundoff of f64.
const EPS: f64 = f64::EPSILON / 2.0;

/// Largest `asin` argument the approximation is used for.
const ASIN_ARG_MAX: f64 = 0.5;

/// `1 / sqrt(1 - x^2)`, the slope of `asin`, for `|x|` up to a little over 0.5.
const ASIN_SLOPE: f64 = 1.16;

/// `|x| / sqrt(1 - x^2)`, the slope of `sqrt(1 - x^2)`, there.
const SQRT_SLOPE: f64 = 0.58;

/// Cells a heading's stencil reads besides the 16 corners: up to five per
/// wheel where it lies on grid lines in both directions.
const MAX_EXTRA: usize = 20;

/// A pose and how far each of its angles may lie from the reference's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEstimate {
    /// The estimated pose.
    pub pose: Pose,
    /// `|pitch - reference pitch|` is at most this, radians.
    pub pitch_err_rad: f32,
    /// `|roll - reference roll|` is at most this, radians.
    pub roll_err_rad: f32,
}

impl PoseEstimate {
    /// A pose known exactly (the reference's own).
    pub fn exact(pose: Pose) -> Self {
        Self {
            pose,
            pitch_err_rad: 0.0,
            roll_err_rad: 0.0,
        }
    }
}

/// `0` for a finite height and NaN otherwise: summed over a block, it tells
/// whether every read was data without a branch per cell.
#[inline(always)]
fn nan_marker(v: f32) -> f32 {
    v * 0.0
}

/// Poses estimated side by side by [`PoseStencil::estimate_run`].
const LANES: usize = 4;

/// Columns whose reads [`PoseStencil::estimate_run`] checks as one band.
const CHUNK: usize = 64;

/// One heading: where each wheel's four corners are, relative to the pose's
/// cell, their bilinear weights, and the extra cells to check.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeadingStencil {
    /// `(d_row, d_col)` of the corners, wheel by wheel (FL, FR, RL, RR),
    /// each `[base, base + col, base + row, base + row + col]`.
    corners: [(isize, isize); 16],
    /// Bilinear weight of each corner.
    weights: [f64; 16],
    /// Cells beyond the corners where a wheel lies on a grid line.
    extras: [(isize, isize); MAX_EXTRA],
    extra_count: usize,
    /// Smallest and largest row and column offset read.
    rows: (isize, isize),
    cols: (isize, isize),
}

/// The wheel-height stencils of one rover on cells of one size, for each
/// heading given at construction, and the constants of the error bound.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::{Heights, PoseStencil, pose_facing};
/// use slipnav::terrain::Dem;
///
/// let rover = *Profile::builtin()?.traversability.rover();
/// let (rows, cols, res) = (24, 24, 0.05);
/// let z: Vec<f32> = (0..rows * cols).map(|i| (0.02 * (i % cols) as f64 + 0.01 * (i / cols) as f64) as f32).collect();
/// let dem = Dem::new(rows, cols, res, z)?;
/// let headings = [(0.0, 1.0), (1.0, 0.0)];
/// let stencil = PoseStencil::new(&rover, res, &headings);
/// let view = dem.grid_view().unwrap();
/// for (k, &sin_cos) in headings.iter().enumerate() {
///     let reference = pose_facing(&dem, &rover, 12, 12, sin_cos).unwrap();
///     let est = stencil.estimate(&view, 12, 12, k).unwrap();
///     // Within the stated bound of the reference.
///     assert!((est.pose.pitch_rad - reference.pitch_rad).abs() <= f64::from(est.pitch_err_rad));
///     assert!((est.pose.roll_rad - reference.roll_rad).abs() <= f64::from(est.roll_err_rad));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PoseStencil {
    headings: Vec<HeadingStencil>,
    /// Largest wheel offset, cells (for `delta`).
    reach_cells: f64,
    wheelbase_m: f64,
    lever_m: f64,
    l_rear_m: f64,
    track_m: f64,
    /// `pitch error = pitch_per_z * (wheel height error) + pitch_abs`.
    pitch_per_z: f64,
    pitch_abs: f64,
    /// `roll error = roll_per_z * (wheel height error) + roll_per_mag * Z + roll_abs`.
    roll_per_z: f64,
    roll_per_mag: f64,
    roll_abs: f64,
    /// False when the rover has no wheelbase or track: every pose goes to the reference.
    usable: bool,
}

impl PoseStencil {
    /// Stencils for `rover` on cells of `resolution_m`, one per heading
    /// `(sin, cos)` of `headings` (the same values the reference is given).
    pub fn new(rover: &RoverParams, resolution_m: f64, headings: &[(f64, f64)]) -> Self {
        let half = rover.track_m / 2.0;
        // Body-frame offsets, in the reference's order FL, FR, RL, RR.
        let wheels = [
            (rover.l_front_m, half),
            (rover.l_front_m, -half),
            (-rover.l_rear_m, half),
            (-rover.l_rear_m, -half),
        ];
        let mut reach: f64 = 0.0;
        let mut usable = resolution_m.is_finite() && resolution_m > 0.0;
        let built: Vec<HeadingStencil> = headings
            .iter()
            .map(|&(sin, cos)| {
                let mut h = HeadingStencil {
                    corners: [(0, 0); 16],
                    weights: [0.0; 16],
                    extras: [(0, 0); MAX_EXTRA],
                    extra_count: 0,
                    rows: (isize::MAX, isize::MIN),
                    cols: (isize::MAX, isize::MIN),
                };
                for (w, &(forward, left)) in wheels.iter().enumerate() {
                    // The wheel in cells from the pose's cell centre.
                    let a = (cos * forward - sin * left) / resolution_m;
                    let b = (sin * forward + cos * left) / resolution_m;
                    reach = reach.max(a.abs()).max(b.abs());
                    if !(a.is_finite() && b.is_finite() && a.abs() < 1e9 && b.abs() < 1e9) {
                        usable = false;
                        continue;
                    }
                    let (ia, ib) = (a.floor(), b.floor());
                    let (fa, fb) = (a - ia, b - ib);
                    let (ia, ib) = (ia as isize, ib as isize);
                    let base = w * 4;
                    h.corners[base] = (ib, ia);
                    h.corners[base + 1] = (ib, ia + 1);
                    h.corners[base + 2] = (ib + 1, ia);
                    h.corners[base + 3] = (ib + 1, ia + 1);
                    h.weights[base] = (1.0 - fa) * (1.0 - fb);
                    h.weights[base + 1] = fa * (1.0 - fb);
                    h.weights[base + 2] = (1.0 - fa) * fb;
                    h.weights[base + 3] = fa * fb;
                    // On a grid line the reference may take the base one
                    // below or one above: the cells there must have data too.
                    let side = |f: f64| -> Option<isize> {
                        if f < GRID_LINE {
                            Some(-1)
                        } else if f > 1.0 - GRID_LINE {
                            Some(2)
                        } else {
                            None
                        }
                    };
                    let mut extra = |cell: (isize, isize)| {
                        if h.extra_count < MAX_EXTRA {
                            h.extras[h.extra_count] = cell;
                            h.extra_count += 1;
                        }
                    };
                    let (su, sv) = (side(fa), side(fb));
                    if let Some(dc) = su {
                        extra((ib, ia + dc));
                        extra((ib + 1, ia + dc));
                    }
                    if let Some(dr) = sv {
                        extra((ib + dr, ia));
                        extra((ib + dr, ia + 1));
                    }
                    if let (Some(dc), Some(dr)) = (su, sv) {
                        extra((ib + dr, ia + dc));
                    }
                }
                for &(dr, dc) in h.corners.iter().chain(&h.extras[..h.extra_count]) {
                    h.rows = (h.rows.0.min(dr), h.rows.1.max(dr));
                    h.cols = (h.cols.0.min(dc), h.cols.1.max(dc));
                }
                h
            })
            .collect();
        let wheelbase = rover.wheelbase_m();
        let track = rover.track_m;
        let lever = rover.body_height_m + 2.0 * rover.wheel_radius_m;
        usable &= wheelbase.is_finite()
            && wheelbase > 1e-6
            && track.is_finite()
            && track > 1e-6
            && lever.is_finite()
            && rover.l_rear_m.is_finite();
        // The error of each step of eq. 9-14, for a wheel height error `ez`
        // (see the module doc), doubled at the end:
        //   sin:   es = 2 ez / wb + 2 eps
        //   theta: 1.16 es + ASIN_ERR + eps;  pitch: the mean of two, + eps
        //   z_l:   ez + (0.58 lever + l_r) es + 8 eps (Z + lever + l_r)
        //   roll:  1.16 (2 e_zl / T + 4 eps) + ASIN_ERR + eps
        let es_per_z = 2.0 / wheelbase;
        let es_abs = 2.0 * EPS;
        let pitch_per_z = 2.0 * ASIN_SLOPE * es_per_z;
        let pitch_abs = 2.0 * (ASIN_SLOPE * es_abs + ASIN_ERR + 2.0 * EPS);
        let lean = SQRT_SLOPE * lever + rover.l_rear_m.abs();
        let zl_per_z = 1.0 + lean * es_per_z;
        let zl_abs = lean * es_abs + 8.0 * EPS * (lever.abs() + rover.l_rear_m.abs());
        let roll_per_z = 2.0 * ASIN_SLOPE * 2.0 * zl_per_z / track;
        let roll_per_mag = 2.0 * ASIN_SLOPE * 2.0 * 8.0 * EPS / track;
        let roll_abs = 2.0 * (ASIN_SLOPE * (2.0 * zl_abs / track + 4.0 * EPS) + ASIN_ERR + EPS);
        Self {
            headings: built,
            reach_cells: reach,
            wheelbase_m: wheelbase,
            lever_m: lever,
            l_rear_m: rover.l_rear_m,
            track_m: track,
            pitch_per_z,
            pitch_abs,
            roll_per_z,
            roll_per_mag,
            roll_abs,
            usable,
        }
    }

    #[inline]
    fn delta_cells(&self, rows: usize, cols: usize) -> f64 {
        8.0 * EPS * (rows.max(cols) as f64 + 8.0 * self.reach_cells + 16.0)
    }

    /// The pose at `(row, col)` facing heading `k` of the construction, with
    /// its error bound against [`pose_facing`](super::pose::pose_facing) on
    /// the same elevations; `None` when the estimate cannot bound it (the
    /// caller then asks the reference).
    #[inline]
    pub fn estimate(&self, view: &GridView<'_>, row: usize, col: usize, k: usize) -> Option<PoseEstimate> {
        let h = self.headings.get(k)?;
        if !self.usable {
            return None;
        }
        // Every cell read must lie in the view (then also in the map, so the
        // reference reads the same cells: module doc).
        let r = row.checked_sub(view.row0)? as isize;
        let c = col.checked_sub(view.col0)? as isize;
        if r + h.rows.0 < 0
            || c + h.cols.0 < 0
            || r + h.rows.1 >= view.rows as isize
            || c + h.cols.1 >= view.cols as isize
        {
            return None;
        }
        let stride = view.cols as isize;
        let at = |(dr, dc): (isize, isize)| -> f64 {
            let i = (r + dr) * stride + c + dc;
            f64::from(view.z.get(i as usize).copied().unwrap_or(f32::NAN))
        };
        let mut z = [0.0f64; 16];
        for (v, &cell) in z.iter_mut().zip(&h.corners) {
            *v = at(cell);
        }
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for &v in &z {
            lo = lo.min(v);
            hi = hi.max(v);
            sum += v;
        }
        for &cell in &h.extras[..h.extra_count] {
            let v = at(cell);
            lo = lo.min(v);
            hi = hi.max(v);
            sum += v;
        }
        // A NaN or infinity anywhere makes the sum non-finite.
        if !sum.is_finite() {
            return None;
        }
        let mut wheel = [0.0f64; 4];
        for (w, out) in wheel.iter_mut().enumerate() {
            let b = w * 4;
            *out = h.weights[b] * z[b]
                + h.weights[b + 1] * z[b + 1]
                + h.weights[b + 2] * z[b + 2]
                + h.weights[b + 3] * z[b + 3];
        }
        let [z_fl, z_fr, z_rl, z_rr] = wheel;
        let magnitude = hi.abs().max(lo.abs());
        let ez = 2.0 * self.delta_cells(view.map_rows, view.map_cols) * (hi - lo) + 16.0 * EPS * magnitude;
        let sin_l = (z_rl - z_fl) / self.wheelbase_m;
        let sin_r = (z_rr - z_fr) / self.wheelbase_m;
        if !(sin_l.abs() <= ASIN_ARG_MAX && sin_r.abs() <= ASIN_ARG_MAX) {
            return None;
        }
        let theta_l = asin_small(sin_l);
        let theta_r = asin_small(sin_r);
        let z_l = z_rl + self.lever_m * (1.0 - sin_l * sin_l).sqrt() - self.l_rear_m * sin_l;
        let z_r = z_rr + self.lever_m * (1.0 - sin_r * sin_r).sqrt() - self.l_rear_m * sin_r;
        let q = (z_l - z_r) / self.track_m;
        if q.is_nan() || q.abs() > ASIN_ARG_MAX {
            return None;
        }
        let pitch_err = self.pitch_per_z * ez + self.pitch_abs;
        let roll_err = self.roll_per_z * ez + self.roll_per_mag * magnitude + self.roll_abs;
        Some(PoseEstimate {
            pose: Pose {
                roll_rad: asin_small(q),
                pitch_rad: (theta_l + theta_r) / 2.0,
            },
            // Rounded up to f32 (errors are far below f32's range).
            pitch_err_rad: (pitch_err as f32).next_up(),
            roll_err_rad: (roll_err as f32).next_up(),
        })
    }
}

#[cfg(test)]
mod tests;
