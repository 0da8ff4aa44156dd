//! Pose estimates shared by neighbouring edges: [`PoseRows`] holds three
//! map rows of one heading, and [`records_of_rows`] walks rows heading by
//! heading so that each pose (MODEL.md section 2) is estimated once for
//! the edge leaving its cell and the edge arriving at it.

use super::edges::EdgeEvaluator;
use super::grid::OFFSETS;
use super::record::EdgeRecord;
use crate::model::{Heights, PoseEstimate};

/// Pose estimates of one heading for three map rows, each over a column
/// range (`EdgeEvaluator::pose_estimate`): the poses an edge shares with its
/// neighbours along the heading are computed once. Reserved once (`3 *
/// width` slots for the columns `origin..origin + width`); filling never
/// allocates. A pose outside the rows held is computed on the spot.
#[derive(Debug, Clone, Default)]
pub struct PoseRows {
    /// Per slot: the map row (`usize::MAX`: none), the first and last column held.
    keys: [(usize, usize, usize); 3],
    /// The heading the rows hold.
    dir: usize,
    /// Map column of each line's first slot.
    origin: usize,
    poses: [Vec<Option<PoseEstimate>>; 3],
}

impl PoseRows {
    /// Bytes for rows of `width` columns.
    pub fn bytes_for(width: usize) -> u64 {
        (3 * width * size_of::<Option<PoseEstimate>>()) as u64
    }

    /// Rows of `width` columns.
    pub fn new(width: usize) -> Self {
        Self {
            keys: [(usize::MAX, 1, 0); 3],
            dir: 0,
            origin: 0,
            poses: std::array::from_fn(|_| vec![None; width]),
        }
    }

    /// Bytes held.
    pub fn reserved_bytes(&self) -> usize {
        self.poses
            .iter()
            .map(|p| p.capacity() * size_of::<Option<PoseEstimate>>())
            .sum()
    }

    /// Forgets every row (the DEM changed); lines start at column `origin`.
    pub fn clear(&mut self, origin: usize) {
        self.keys = [(usize::MAX, 1, 0); 3];
        self.origin = origin;
    }

    /// Makes columns `c0..=c1` of `row` held for heading `dir`, computing
    /// the ones missing (those beyond the lines are left out); a row not
    /// held replaces the one farthest from it.
    pub fn ensure(
        &mut self,
        evaluator: &EdgeEvaluator,
        dem: &impl Heights,
        row: usize,
        dir: usize,
        c0: usize,
        c1: usize,
    ) {
        if dir != self.dir {
            self.keys = [(usize::MAX, 1, 0); 3];
            self.dir = dir;
        }
        let width = self.poses[0].len();
        let c0 = c0.max(self.origin);
        let c1 = c1.min((self.origin + width).saturating_sub(1));
        if c0 > c1 {
            return;
        }
        let slot = match self.keys.iter().position(|k| k.0 == row) {
            Some(s) => s,
            None => {
                let far = (0..3)
                    .max_by_key(|&i| match self.keys[i].0 {
                        usize::MAX => usize::MAX,
                        r => r.abs_diff(row),
                    })
                    .unwrap_or(0);
                self.keys[far] = (row, 1, 0);
                far
            }
        };
        let (_, lo, hi) = self.keys[slot];
        let origin = self.origin;
        let line = &mut self.poses[slot];
        let mut fill = |from: usize, to: usize| {
            if let Some(part) = line.get_mut(from - origin..=to - origin) {
                evaluator.pose_estimates(dem, row, from, dir, part);
            }
        };
        // Held: lo..=hi (empty when lo > hi). Compute what is missing, keeping one range.
        let held = if lo > hi {
            fill(c0, c1);
            (c0, c1)
        } else {
            let (new_lo, new_hi) = (lo.min(c0), hi.max(c1));
            if new_lo < lo {
                fill(new_lo, lo - 1);
            }
            if new_hi > hi {
                fill(hi + 1, new_hi);
            }
            (new_lo, new_hi)
        };
        self.keys[slot] = (row, held.0, held.1);
    }

    /// Holds the poses that the edges leaving columns `lo..=hi` of `row`
    /// under heading `dir` read, on a map of `rows x cols`: the source row
    /// and the destination row, over the span and one column either side
    /// (where the destinations lie), so that a row is filled in one run,
    /// not extended by a column at a time.
    pub fn hold_for_edges(
        &mut self,
        evaluator: &EdgeEvaluator,
        dem: &impl Heights,
        (rows, cols): (usize, usize),
        row: usize,
        dir: usize,
        (lo, hi): (usize, usize),
    ) {
        let (first, last) = (lo.saturating_sub(1), (hi + 1).min(cols.saturating_sub(1)));
        self.ensure(evaluator, dem, row, dir, first, last);
        let dr = OFFSETS[dir % OFFSETS.len()].0;
        if let Some(to) = row.checked_add_signed(dr).filter(|&r| r < rows) {
            self.ensure(evaluator, dem, to, dir, first, last);
        }
    }

    /// The estimate at `(row, col)` for heading `dir`: held, or computed.
    #[inline]
    pub fn get(
        &self,
        evaluator: &EdgeEvaluator,
        dem: &impl Heights,
        row: usize,
        col: usize,
        dir: usize,
    ) -> Option<PoseEstimate> {
        if dir == self.dir {
            for (k, line) in self.keys.iter().zip(&self.poses) {
                if k.0 == row
                    && k.1 <= col
                    && col <= k.2
                    && let Some(&held) = line.get(col - self.origin)
                {
                    return held;
                }
            }
        }
        evaluator.pose_estimate(dem, row, col, dir)
    }
}

/// Every record of the edges leaving rows `rows` of `dem`, heading by
/// heading, each pose estimated once (`pose_rows`, of the map's width):
/// `f((row, col), dir, record)` in that order.
pub fn records_of_rows(
    evaluator: &EdgeEvaluator,
    dem: &impl Heights,
    rows: std::ops::Range<usize>,
    pose_rows: &mut PoseRows,
    f: impl FnMut((usize, usize), usize, EdgeRecord),
) {
    records_of_block(evaluator, dem, rows, 0..dem.cols(), pose_rows, f);
}

/// [`records_of_rows`] over the columns `cols` only: `pose_rows` holds the
/// block's columns and one either side (a pose beyond them is computed on
/// the spot), so that a tile of the map is priced on its own.
pub fn records_of_block(
    evaluator: &EdgeEvaluator,
    dem: &impl Heights,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    pose_rows: &mut PoseRows,
    mut f: impl FnMut((usize, usize), usize, EdgeRecord),
) {
    let cols = cols.start..cols.end.min(dem.cols());
    if cols.is_empty() {
        return;
    }
    let map = (dem.rows(), dem.cols());
    let span = (cols.start, cols.end - 1);
    for dir in 0..OFFSETS.len() {
        // The destinations of a heading lie one column beyond the block at most.
        pose_rows.clear(cols.start.saturating_sub(1));
        for row in rows.clone() {
            pose_rows.hold_for_edges(evaluator, dem, map, row, dir, span);
            for col in cols.clone() {
                let record = evaluator.record_with_estimates(dem, (row, col), dir, |r, c, d| {
                    pose_rows.get(evaluator, dem, r, c, d)
                });
                f((row, col), dir, record);
            }
        }
    }
}
