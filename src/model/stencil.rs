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

use super::pose::{GridView, Pose};
use super::rover::RoverParams;

/// A wheel closer than this (in cells) to a grid line may be interpolated
/// by the reference from the cells on either side of the line.
pub const GRID_LINE: f64 = 1e-6;

/// `2^-53`, the unit roundoff of f64.
const EPS: f64 = f64::EPSILON / 2.0;

/// Largest `asin` argument the approximation is used for.
const ASIN_ARG_MAX: f64 = 0.5;

/// Bound on `|asin_small(x) - asin(x)|` for `|x| <= 0.5`, radians: the
/// approximation is within 2 ulp of the true value and libm within 1, so
/// 4 ulp of 0.53 (`4.4e-16`); the test sweeps it.
pub const ASIN_ERR: f64 = 1e-15;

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

/// fdlibm's `asin` for `|x| <= 0.5`: `x + x * x^2 * P(x^2) / Q(x^2)`.
#[inline]
#[expect(
    clippy::excessive_precision,
    reason = "fdlibm's coefficients, kept digit for digit so they can be checked against the source"
)]
pub fn asin_small(x: f64) -> f64 {
    const PS0: f64 = 1.666_666_666_666_666_57e-01;
    const PS1: f64 = -3.255_658_186_224_009_15e-01;
    const PS2: f64 = 2.012_125_321_348_629_26e-01;
    const PS3: f64 = -4.005_553_450_067_941_14e-02;
    const PS4: f64 = 7.915_349_942_898_145_32e-04;
    const PS5: f64 = 3.479_331_075_960_211_68e-05;
    const QS1: f64 = -2.403_394_911_734_414_22;
    const QS2: f64 = 2.020_945_760_233_505_69;
    const QS3: f64 = -6.882_839_716_054_532_93e-01;
    const QS4: f64 = 7.703_815_055_590_193_53e-02;
    let t = x * x;
    let p = t * (PS0 + t * (PS1 + t * (PS2 + t * (PS3 + t * (PS4 + t * PS5)))));
    let q = 1.0 + t * (QS1 + t * (QS2 + t * (QS3 + t * QS4)));
    x + x * (p / q)
}

/// Poses estimated side by side by [`PoseStencil::estimate_run`].
const LANES: usize = 4;

/// Columns whose reads [`PoseStencil::estimate_run`] checks as one band.
const CHUNK: usize = 64;

/// [`asin_small`] of each lane, the same arithmetic.
#[inline]
fn asin_lanes(x: [f64; LANES]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        out[l] = asin_small(x[l]);
    }
    out
}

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

    /// [`estimate`](Self::estimate) for the columns `col0..col0 + out.len()`
    /// of `row`, four at a time (the poses of a run are independent, so the
    /// arithmetic of four runs side by side). Chunks of [`CHUNK`] columns
    /// whose whole band of reads has data take the range and magnitude of
    /// the bound from the band, so a pose then reads only its 16 corners;
    /// elsewhere each pose checks its own reads, as `estimate` does.
    pub fn estimate_run(
        &self,
        view: &GridView<'_>,
        row: usize,
        col0: usize,
        k: usize,
        out: &mut [Option<PoseEstimate>],
    ) {
        out.fill(None);
        let Some(h) = self.headings.get(k).filter(|_| self.usable) else {
            return;
        };
        let Some(r) = row.checked_sub(view.row0).map(|r| r as isize) else {
            return;
        };
        if r + h.rows.0 < 0 || r + h.rows.1 >= view.rows as isize {
            return;
        }
        // Columns whose reads all lie in the view.
        let first = (view.col0 as isize - h.cols.0).max(col0 as isize);
        let end = (view.col0 as isize + view.cols as isize - h.cols.1).min((col0 + out.len()) as isize);
        if first >= end {
            return;
        }
        let stride = view.cols as isize;
        let delta = self.delta_cells(view.map_rows, view.map_cols);
        let row_base = r * stride - view.col0 as isize;
        let offsets: [isize; 16] = std::array::from_fn(|j| h.corners[j].0 * stride + h.corners[j].1);
        let mut c = first;
        // One chunk per CHUNK columns.
        while c < end {
            let stop = (c + CHUNK as isize).min(end);
            // The band every pose of the chunk reads from: finite, and its range.
            let (c_lo, c_hi) = (
                c - view.col0 as isize + h.cols.0,
                stop - 1 - view.col0 as isize + h.cols.1,
            );
            let mut band = Some((f32::INFINITY, f32::NEG_INFINITY));
            for br in r + h.rows.0..=r + h.rows.1 {
                let from = (br * stride + c_lo) as usize;
                let to = (br * stride + c_hi) as usize;
                let Some(line) = view.z.get(from..=to) else {
                    band = None;
                    break;
                };
                let (lo0, hi0) = band.unwrap_or((0.0, 0.0));
                // Eight independent accumulators (the compiler's vector lanes).
                let mut lo = [lo0; 8];
                let mut hi = [hi0; 8];
                let mut all = [0.0f32; 8];
                let mut blocks = line.chunks_exact(8);
                for block in &mut blocks {
                    for i in 0..8 {
                        let v = block[i];
                        lo[i] = if v < lo[i] { v } else { lo[i] };
                        hi[i] = if v > hi[i] { v } else { hi[i] };
                        all[i] += nan_marker(v);
                    }
                }
                for (i, &v) in blocks.remainder().iter().enumerate() {
                    lo[i] = if v < lo[i] { v } else { lo[i] };
                    hi[i] = if v > hi[i] { v } else { hi[i] };
                    all[i] += nan_marker(v);
                }
                let lo = lo
                    .into_iter()
                    .fold(f32::INFINITY, |a, b| if b < a { b } else { a });
                let hi = hi
                    .into_iter()
                    .fold(f32::NEG_INFINITY, |a, b| if b > a { b } else { a });
                // `v - v` is NaN for a NaN or an infinity, 0 otherwise.
                band = all.iter().all(|&a| a == 0.0).then_some((lo, hi));
                if band.is_none() {
                    break;
                }
            }
            let at = |col: isize| (col as usize).wrapping_sub(col0);
            match band {
                Some((lo, hi)) => {
                    let (lo, hi) = (f64::from(lo), f64::from(hi));
                    let magnitude = hi.abs().max(lo.abs());
                    let ez = 2.0 * delta * (hi - lo) + 16.0 * EPS * magnitude;
                    let mut x = c;
                    while x < stop {
                        let lanes = (stop - x).min(LANES as isize) as usize;
                        let base = row_base + x;
                        let est = self.lanes::<false>(
                            view,
                            h,
                            &offsets,
                            base,
                            lanes,
                            [ez; LANES],
                            [magnitude; LANES],
                        );
                        for (l, e) in est.into_iter().enumerate().take(lanes) {
                            if let Some(slot) = out.get_mut(at(x + l as isize)) {
                                *slot = e;
                            }
                        }
                        x += lanes as isize;
                    }
                }
                None => {
                    for x in c..stop {
                        let est = self.lanes::<true>(
                            view,
                            h,
                            &offsets,
                            row_base + x,
                            1,
                            [0.0; LANES],
                            [0.0; LANES],
                        );
                        if let Some(slot) = out.get_mut(at(x)) {
                            *slot = est[0];
                        }
                    }
                }
            }
            c = stop;
        }
    }

    /// Up to [`LANES`] poses whose cells start at `base` (view index of the
    /// pose's cell, then `+1` per lane). `CHECKED`: each pose checks its own
    /// reads (corners and extras: data, range, magnitude); otherwise the
    /// caller vouches for the data and gives the wheel height bound `ez`
    /// and the magnitude of every lane.
    #[inline(always)]
    #[expect(
        clippy::too_many_arguments,
        clippy::needless_range_loop,
        reason = "the hot inner kernel: lanes index several fixed arrays in step, and bundling its inputs costs a copy per call"
    )]
    fn lanes<const CHECKED: bool>(
        &self,
        view: &GridView<'_>,
        h: &HeadingStencil,
        offsets: &[isize; 16],
        base: isize,
        lanes: usize,
        mut ez: [f64; LANES],
        mut magnitude: [f64; LANES],
    ) -> [Option<PoseEstimate>; LANES] {
        let stride = view.cols as isize;
        let read = |i: isize| f64::from(view.z.get(i as usize).copied().unwrap_or(f32::NAN));
        let mut z = [[0.0f64; LANES]; 16];
        for l in 0..lanes {
            for (j, &o) in offsets.iter().enumerate() {
                z[j][l] = read(base + l as isize + o);
            }
        }
        let mut finite = [true; LANES];
        if CHECKED {
            let mut lo = [f64::INFINITY; LANES];
            let mut hi = [f64::NEG_INFINITY; LANES];
            let mut sum = [0.0f64; LANES];
            let extras = &h.extras[..h.extra_count];
            for l in 0..lanes {
                for &(dr, dc) in extras {
                    let v = read(base + l as isize + dr * stride + dc);
                    lo[l] = if v < lo[l] { v } else { lo[l] };
                    hi[l] = if v > hi[l] { v } else { hi[l] };
                    sum[l] += v;
                }
            }
            for zj in &z {
                for l in 0..LANES {
                    let v = zj[l];
                    lo[l] = if v < lo[l] { v } else { lo[l] };
                    hi[l] = if v > hi[l] { v } else { hi[l] };
                    sum[l] += v;
                }
            }
            let delta = self.delta_cells(view.map_rows, view.map_cols);
            for l in 0..LANES {
                finite[l] = sum[l].is_finite();
                let (m, n) = (hi[l].abs(), lo[l].abs());
                magnitude[l] = if m > n { m } else { n };
                ez[l] = 2.0 * delta * (hi[l] - lo[l]) + 16.0 * EPS * magnitude[l];
            }
        }
        let mut wheel = [[0.0f64; LANES]; 4];
        for (j, zj) in z.iter().enumerate() {
            for l in 0..LANES {
                wheel[j / 4][l] += h.weights[j] * zj[l];
            }
        }
        let mut sin_l = [0.0; LANES];
        let mut sin_r = [0.0; LANES];
        for l in 0..LANES {
            sin_l[l] = (wheel[2][l] - wheel[0][l]) / self.wheelbase_m;
            sin_r[l] = (wheel[3][l] - wheel[1][l]) / self.wheelbase_m;
        }
        let theta_l = asin_lanes(sin_l);
        let theta_r = asin_lanes(sin_r);
        let mut q = [0.0; LANES];
        for l in 0..LANES {
            let z_l =
                wheel[2][l] + self.lever_m * (1.0 - sin_l[l] * sin_l[l]).sqrt() - self.l_rear_m * sin_l[l];
            let z_r =
                wheel[3][l] + self.lever_m * (1.0 - sin_r[l] * sin_r[l]).sqrt() - self.l_rear_m * sin_r[l];
            q[l] = (z_l - z_r) / self.track_m;
        }
        let roll = asin_lanes(q);
        let mut out = [None; LANES];
        for l in 0..lanes {
            let ok = finite[l]
                && sin_l[l].abs() <= ASIN_ARG_MAX
                && sin_r[l].abs() <= ASIN_ARG_MAX
                && q[l].abs() <= ASIN_ARG_MAX;
            if !ok {
                continue;
            }
            let pitch_err = self.pitch_per_z * ez[l] + self.pitch_abs;
            let roll_err = self.roll_per_z * ez[l] + self.roll_per_mag * magnitude[l] + self.roll_abs;
            out[l] = Some(PoseEstimate {
                pose: Pose {
                    roll_rad: roll[l],
                    pitch_rad: (theta_l[l] + theta_r[l]) / 2.0,
                },
                pitch_err_rad: (pitch_err as f32).next_up(),
                roll_err_rad: (roll_err as f32).next_up(),
            });
        }
        out
    }

    /// `delta` of the module doc for a map of `rows x cols`.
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
mod tests {
    use super::*;
    use crate::model::pose::{Heights, pose_facing};
    use crate::model::rover::paper_rover;
    use crate::terrain::Dem;
    use std::f64::consts::FRAC_1_SQRT_2;

    const HEADINGS: [(f64, f64); 8] = [
        (0.0, 1.0),
        (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
        (1.0, 0.0),
        (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
        (0.0, -1.0),
        (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
        (-1.0, 0.0),
        (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    ];

    fn bumpy(n: usize, res: f64, offset_m: f32) -> Dem {
        let z = (0..n * n)
            .map(|i| {
                let (r, c) = ((i / n) as f32, (i % n) as f32);
                offset_m + 0.05 * (r * 0.31).sin() + 0.04 * (c * 0.23).cos() + 0.003 * ((r * c) % 5.0)
            })
            .collect();
        Dem::new(n, n, res, z).unwrap()
    }

    #[test]
    fn the_asin_approximation_is_within_its_bound() {
        let mut worst: f64 = 0.0;
        // 2 million arguments over [-0.5, 0.5], and the ends.
        for i in 0..=2_000_000u32 {
            let x = -0.5 + f64::from(i) / 2_000_000.0;
            worst = worst.max((asin_small(x) - x.asin()).abs());
        }
        assert!(worst <= ASIN_ERR / 2.0, "{worst:e}");
        assert_eq!(asin_small(0.0), 0.0);
        assert_eq!(asin_small(-0.25), -asin_small(0.25));
    }

    /// Every estimate the stencil gives covers the reference's pose within
    /// its bound, on maps of several sizes, resolutions and elevations.
    #[test]
    fn every_estimate_covers_the_reference_pose() {
        let rover = paper_rover();
        for (n, res, offset) in [(40, 0.1, 0.0), (33, 0.07, 1500.0), (50, 0.25, -20.0)] {
            let mut dem = bumpy(n, res, offset);
            let hole = dem.index(n / 2, n / 3);
            dem.elevations_m_mut()[hole] = f32::NAN;
            let stencil = PoseStencil::new(&rover, res, &HEADINGS);
            let view = dem.grid_view().unwrap();
            let (mut estimated, mut worst) = (0, 0.0f64);
            for row in 0..n {
                for col in 0..n {
                    for (k, &sc) in HEADINGS.iter().enumerate() {
                        let exact = pose_facing(&dem, &rover, row, col, sc);
                        let Some(e) = stencil.estimate(&view, row, col, k) else {
                            continue;
                        };
                        let exact = exact.expect("an estimated pose is a valid reference pose");
                        estimated += 1;
                        let dp = (e.pose.pitch_rad - exact.pitch_rad).abs();
                        let dr = (e.pose.roll_rad - exact.roll_rad).abs();
                        assert!(dp <= f64::from(e.pitch_err_rad), "{n} {row},{col},{k}: {dp:e}");
                        assert!(dr <= f64::from(e.roll_err_rad), "{n} {row},{col},{k}: {dr:e}");
                        worst = worst.max(f64::from(e.pitch_err_rad.max(e.roll_err_rad)));
                    }
                }
            }
            assert!(estimated > n * n * 4, "most poses are estimated: {estimated}");
            // The bound is tiny against a pitch code step (5.3e-6 rad).
            assert!(worst < 1e-9, "{worst:e}");
        }
    }

    #[test]
    fn poses_near_the_edge_or_no_data_are_left_to_the_reference() {
        let rover = paper_rover();
        let mut dem = bumpy(30, 0.1, 0.0);
        let stencil = PoseStencil::new(&rover, 0.1, &HEADINGS);
        let view = dem.grid_view().unwrap();
        assert!(stencil.estimate(&view, 1, 15, 0).is_none());
        assert!(stencil.estimate(&view, 15, 15, 0).is_some());
        let i = dem.index(17, 17);
        dem.elevations_m_mut()[i] = f32::NAN;
        let view = dem.grid_view().unwrap();
        // The front-left wheel facing east reads (17, 17) from (15, 15).
        assert!(stencil.estimate(&view, 15, 15, 0).is_none());
        // A rover without wheelbase is never estimated.
        let flat = RoverParams {
            l_front_m: 0.0,
            l_rear_m: 0.0,
            ..rover
        };
        let none = PoseStencil::new(&flat, 0.1, &HEADINGS);
        assert!(none.estimate(&view, 10, 10, 0).is_none());
    }
}
