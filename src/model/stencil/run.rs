//! Poses of a run of cells, four side by side: the stencil's estimate
//! ([`PoseStencil::estimate`]) for consecutive columns of one row, with
//! the bound's range and magnitude taken once per band of reads that has
//! data (the same arithmetic and bound as one pose at a time).

use super::asin::asin_lanes;
use super::{ASIN_ARG_MAX, CHUNK, EPS, HeadingStencil, LANES, PoseEstimate, PoseStencil, nan_marker};
use crate::model::pose::{GridView, Pose};

impl PoseStencil {
    /// [`estimate`](Self::estimate) for the columns `col0..col0 + out.len()`
    /// of `row`, four at a time (the poses of a run are independent, so the
    /// arithmetic of four runs side by side). Chunks of `CHUNK` columns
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
}
