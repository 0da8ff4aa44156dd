//! [`TiledEdgeCosts`]: a map's edge costs priced tile by tile as a search
//! meets them, within a stated memory budget, instead of a full table of
//! 32 bytes per cell (537 MB on 4096 x 4096, issue 21).
//!
//! A tile is 64 x 64 cells, priced by the one edge function
//! ([`records_of_block`]). When the search first reads a tile, a helper
//! thread is asked for the tiles around it, so that on two cores pricing
//! runs beside the search instead of before it. A tile the search reaches
//! first it prices itself, taking it back from the helper if the helper
//! has not started it (`helper.rs`). When the budget is full the tile read
//! longest ago makes room; a tile needed again is priced again, to the
//! same costs.
//! A cell's costs do not depend on its tile or on when it was priced, so a
//! search over the tiles is the search over the table, bit for bit.

use super::edge_source::EdgeSource;
use super::edges::EdgeEvaluator;
use super::grid::{DIRECTIONS, Heuristic, OFFSETS};
use super::pose_rows::{PoseRows, records_of_block};
use super::window::TransientWindow;
use crate::terrain::Dem;
use helper::{Helper, JobQueue, TileJob, serve};
use std::sync::{Arc, mpsc};

mod helper;

/// Side of a tile, cells (a power of two: a cell's tile is a shift).
pub const TILE_SIDE: usize = 1 << TILE_SHIFT;
const TILE_SHIFT: u32 = 6;
/// Costs of a tile, `(row * TILE_SIDE + col) * 8 + dir` from its corner.
const TILE_LEN: usize = TILE_SIDE * TILE_SIDE * DIRECTIONS;
/// Bytes of one tile's costs (128 KiB).
const TILE_BYTES: usize = TILE_LEN * size_of::<f32>();
/// The fewest tiles held: a tile and its eight neighbours.
const MIN_TILES: usize = 9;
/// Most tiles the helper is asked for ahead of the search.
const MAX_AHEAD: usize = 8;
/// Reads between two looks at the tiles the helper has priced.
const POLL_READS: u64 = 256;
/// `slot_of_tile`: a tile neither held nor being priced.
const NO_SLOT: u32 = u32::MAX;
/// `slot_of_tile`: a tile the helper is pricing.
const AHEAD: u32 = u32::MAX - 1;

/// Prices the tile with corner `(row0, col0)` into `out`: every edge
/// leaving its cells, `INFINITY` where the edge or the cell does not exist.
fn price_tile(
    evaluator: &EdgeEvaluator,
    dem: &Dem,
    window: Option<&TransientWindow>,
    (row0, col0): (usize, usize),
    pose_rows: &mut PoseRows,
    out: &mut [f32],
) {
    out.fill(f32::INFINITY);
    let rows = row0..(row0 + TILE_SIDE).min(dem.rows());
    let cols = col0..(col0 + TILE_SIDE).min(dem.cols());
    records_of_block(evaluator, dem, rows, cols, pose_rows, |at, dir, record| {
        let in_tile = ((at.0 - row0) * TILE_SIDE + (at.1 - col0)) * DIRECTIONS + dir;
        if let Some(cost) = out.get_mut(in_tile) {
            *cost = evaluator.cost_of(record, dem, window, at, dir);
        }
    });
}

/// The edge costs of `dem` priced a tile at a time as they are read
/// ([`EdgeSource`]), holding at most a budget's worth of tiles. Made and
/// used inside [`scoped`](Self::scoped), which owns the helper thread.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{EdgeCosts, EdgeEvaluator, EdgeSource, TILE_SIDE, TiledEdgeCosts};
/// use slipnav::terrain::Dem;
///
/// // 200 x 150 cells: 4 x 3 tiles, more than the smallest budget holds.
/// let (rows, cols) = (200, 150);
/// let heights = (0..rows * cols).map(|i| 0.02 * ((i % cols) as f32 * 0.1).sin());
/// let dem = Dem::new(rows, cols, 0.1, heights.collect())?;
/// let t = Profile::builtin()?.traversability;
/// let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
/// let table = EdgeCosts::build_with(&evaluator, &dem, None);
/// let budget = TiledEdgeCosts::MIN_BUDGET_BYTES;
/// TiledEdgeCosts::scoped(&dem, &evaluator, None, budget, |tiles| {
///     // Every cell twice, row by row: the second pass prices tiles again.
///     for cell in (0..rows * cols).chain(0..rows * cols) {
///         let expected: Vec<f32> = (0..8).map(|dir| table.cost(cell, dir)).collect();
///         assert_eq!(tiles.out_costs(cell).to_vec(), expected);
///     }
///     assert!(tiles.reserved_bytes() <= budget);
///     // More tiles priced than the map has: the budget made some go.
///     assert!(tiles.tiles_priced() > rows.div_ceil(TILE_SIDE) * cols.div_ceil(TILE_SIDE));
/// });
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct TiledEdgeCosts<'a> {
    dem: &'a Dem,
    evaluator: &'a EdgeEvaluator,
    window: Option<&'a TransientWindow>,
    /// Tiles down and across the map.
    tile_rows: usize,
    tile_cols: usize,
    /// Per tile: the index in `held` holding it, `AHEAD` or `NO_SLOT`.
    slot_of_tile: Vec<u32>,
    held: Vec<HeldTile>,
    /// Tiles held and being priced, at most.
    max_tiles: usize,
    /// Tiles the helper is pricing, and the most it may.
    ahead: usize,
    max_ahead: usize,
    reads: u64,
    tiles_priced: usize,
    pose_rows: PoseRows,
    helper: Option<Helper>,
}

/// A tile's costs, when the search last read them, and whether it has yet.
#[derive(Debug)]
struct HeldTile {
    tile: usize,
    last_read: u64,
    met: bool,
    costs: Vec<f32>,
}

/// A map cell's place among the tiles.
#[derive(Debug, Clone, Copy)]
struct CellPlace {
    /// Row and column on the map.
    cell: (usize, usize),
    tile: usize,
    /// Offset of the cell's first cost in its tile.
    at: usize,
}

/// The map cell at the corner of `tile`, of a map `cols` cells across.
fn corner(cols: usize, tile: usize) -> (usize, usize) {
    let tile_cols = cols.div_ceil(TILE_SIDE).max(1);
    ((tile / tile_cols) * TILE_SIDE, (tile % tile_cols) * TILE_SIDE)
}

impl<'a> TiledEdgeCosts<'a> {
    /// The budget of the offline plan ([`plan_on_dem`](super::plan_on_dem)):
    /// 64 MiB, 512 tiles, the costs of 2 M cells.
    pub const DEFAULT_BUDGET_BYTES: usize = 64 << 20;

    /// The smallest budget: nine tiles, a tile and its neighbours.
    pub const MIN_BUDGET_BYTES: usize = MIN_TILES * TILE_BYTES;

    /// Runs `f` on the tiled costs of `dem` (edges of `evaluator`, with the
    /// window's curve where it lies) holding at most `budget_bytes` of
    /// tiles (at least [`MIN_BUDGET_BYTES`](Self::MIN_BUDGET_BYTES)). Where
    /// a second core exists a helper thread prices the tiles around those
    /// the search enters, before it reaches them; should the helper stop,
    /// every tile is priced on the caller's thread.
    pub fn scoped<R>(
        dem: &'a Dem,
        evaluator: &'a EdgeEvaluator,
        window: Option<&'a TransientWindow>,
        budget_bytes: usize,
        f: impl FnOnce(&mut TiledEdgeCosts<'a>) -> R,
    ) -> R {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if cores < 2 {
            return f(&mut Self::new(dem, evaluator, window, budget_bytes, None));
        }
        std::thread::scope(|scope| {
            let jobs = Arc::new(JobQueue::new(MAX_AHEAD));
            let job_queue = Arc::clone(&jobs);
            let (priced, done) = mpsc::channel();
            let helper = std::thread::Builder::new().spawn_scoped(scope, move || {
                let mut pose_rows = PoseRows::new(TILE_SIDE + 2);
                serve(&job_queue, &priced, |job| {
                    let at = corner(dem.cols(), job.tile);
                    price_tile(evaluator, dem, window, at, &mut pose_rows, &mut job.out);
                });
            });
            // No thread to be had: every tile is priced here.
            let Ok(helper) = helper else {
                return f(&mut Self::new(dem, evaluator, window, budget_bytes, None));
            };
            let mut costs = Self::new(dem, evaluator, window, budget_bytes, Some(Helper { jobs, done }));
            let out = f(&mut costs);
            // Dropping the ends closes the queue; joined here, so that a
            // helper that failed is not a panic of the plan.
            drop(costs);
            let _ = helper.join();
            out
        })
    }

    fn new(
        dem: &'a Dem,
        evaluator: &'a EdgeEvaluator,
        window: Option<&'a TransientWindow>,
        budget_bytes: usize,
        helper: Option<Helper>,
    ) -> Self {
        let tile_rows = dem.rows().div_ceil(TILE_SIDE);
        let tile_cols = dem.cols().div_ceil(TILE_SIDE);
        let max_tiles = (budget_bytes / TILE_BYTES).max(MIN_TILES);
        Self {
            dem,
            evaluator,
            window,
            tile_rows,
            tile_cols,
            slot_of_tile: vec![NO_SLOT; tile_rows * tile_cols],
            held: Vec::new(),
            max_tiles,
            ahead: 0,
            max_ahead: (max_tiles / 4).min(MAX_AHEAD),
            reads: 0,
            tiles_priced: 0,
            pose_rows: PoseRows::new(TILE_SIDE + 2),
            helper,
        }
    }

    /// Tiles priced here or received from the helper so far, a tile priced
    /// again counted again.
    pub fn tiles_priced(&self) -> usize {
        self.tiles_priced
    }

    /// Bytes of the tiles held and being priced: at most the budget (or
    /// nine tiles, if the budget is smaller).
    pub fn reserved_bytes(&self) -> usize {
        (self.held.len() + self.ahead) * TILE_BYTES
    }

    /// The cost of the edge leaving `cell` in `dir` without bringing its
    /// tile: the held tile's, else the edge priced alone by the same edge
    /// function (the same cost, bit for bit). Reading a path's costs after
    /// the search this way does not price again, whole, the tiles the
    /// search has let go.
    pub(super) fn edge_cost(&self, cell: usize, dir: usize) -> f32 {
        let Some(place) = self.place_of(cell).filter(|_| dir < DIRECTIONS) else {
            return f32::INFINITY;
        };
        match self.held_slot(place.tile).and_then(|slot| self.held.get(slot)) {
            Some(held) => held.costs.get(place.at + dir).copied().unwrap_or(f32::INFINITY),
            None => self
                .evaluator
                .compute_edge(self.dem, self.window, place.cell, dir),
        }
    }

    /// Where `cell`'s costs lie: its tile and their offset in it; `None` off the map.
    #[inline]
    fn place_of(&self, cell: usize) -> Option<CellPlace> {
        if cell >= self.dem.cell_count() {
            return None;
        }
        let cols = self.dem.cols();
        let (row, col) = (cell / cols, cell % cols);
        Some(CellPlace {
            cell: (row, col),
            tile: (row >> TILE_SHIFT) * self.tile_cols + (col >> TILE_SHIFT),
            at: ((row % TILE_SIDE) * TILE_SIDE + col % TILE_SIDE) * DIRECTIONS,
        })
    }

    /// The index in `held` of `tile`, if held.
    #[inline]
    fn held_slot(&self, tile: usize) -> Option<usize> {
        match self.slot_of_tile.get(tile) {
            Some(&slot) if slot < AHEAD => Some(slot as usize),
            _ => None,
        }
    }

    /// Holds `tile`: waits for it if the helper is pricing it, else prices
    /// it here (one the helper has not started is taken back from it).
    fn bring(&mut self, tile: usize) -> usize {
        if self.slot_of_tile.get(tile) == Some(&AHEAD) {
            let waiting = self.helper.as_ref().and_then(|h| h.jobs.take_back(tile));
            if let Some(job) = waiting {
                self.ahead = self.ahead.saturating_sub(1);
                return self.price_here(tile, job.out);
            }
            self.wait_for(tile);
            if self.slot_of_tile.get(tile) == Some(&AHEAD) {
                // The helper answered out of order: it is not trusted again.
                self.lose_helper();
            }
        }
        if let Some(slot) = self.held_slot(tile) {
            return slot;
        }
        let out = self.buffer(tile);
        self.price_here(tile, out)
    }

    /// Prices `tile` into `out` on this thread and holds it.
    fn price_here(&mut self, tile: usize, mut out: Vec<f32>) -> usize {
        let at = corner(self.dem.cols(), tile);
        price_tile(
            self.evaluator,
            self.dem,
            self.window,
            at,
            &mut self.pose_rows,
            &mut out,
        );
        self.tiles_priced += 1;
        self.hold(tile, out)
    }

    /// A buffer for a tile: a new one within the budget, else the costs of
    /// the tile read longest ago (never `keep`'s).
    fn buffer(&mut self, keep: usize) -> Vec<f32> {
        if self.held.len() + self.ahead < self.max_tiles {
            return vec![f32::INFINITY; TILE_LEN];
        }
        // Held tiles fill the budget but the helper's share: at least seven.
        let oldest = (0..self.held.len())
            .filter(|&s| self.held[s].tile != keep)
            .min_by_key(|&s| self.held[s].last_read);
        let Some(oldest) = oldest else {
            return vec![f32::INFINITY; TILE_LEN];
        };
        let evicted = self.held.swap_remove(oldest);
        if let Some(state) = self.slot_of_tile.get_mut(evicted.tile) {
            *state = NO_SLOT;
        }
        // The tile moved into the freed index keeps its entry right.
        if let Some(moved) = self.held.get(oldest)
            && let Some(state) = self.slot_of_tile.get_mut(moved.tile)
        {
            *state = oldest as u32;
        }
        evicted.costs
    }

    /// Holds `tile`'s priced `costs`, read now; its index in `held`.
    fn hold(&mut self, tile: usize, costs: Vec<f32>) -> usize {
        self.held.push(HeldTile {
            tile,
            last_read: self.reads,
            met: false,
            costs,
        });
        let slot = self.held.len() - 1;
        if let Some(state) = self.slot_of_tile.get_mut(tile) {
            *state = slot as u32;
        }
        slot
    }

    /// Holds a tile the helper priced. One it was not asked for, or whose
    /// buffer came back the wrong size (neither happens), is not held: it
    /// is priced here when read.
    fn take_priced(&mut self, job: TileJob) {
        self.ahead = self.ahead.saturating_sub(1);
        let Some(state) = self.slot_of_tile.get_mut(job.tile) else {
            return;
        };
        if *state != AHEAD {
            return;
        }
        if job.out.len() != TILE_LEN {
            *state = NO_SLOT;
            return;
        }
        self.tiles_priced += 1;
        self.hold(job.tile, job.out);
    }

    /// Holds every tile the helper has priced, without waiting.
    fn poll(&mut self) {
        for _ in 0..=self.max_ahead {
            let next = self.helper.as_ref().map(|h| h.done.try_recv());
            match next {
                Some(Ok(job)) => self.take_priced(job),
                Some(Err(mpsc::TryRecvError::Disconnected)) => return self.lose_helper(),
                _ => return,
            }
        }
    }

    /// Waits until the helper has priced `tile` (at most its whole queue).
    fn wait_for(&mut self, tile: usize) {
        for _ in 0..=self.max_ahead {
            let next = self.helper.as_ref().map(|h| h.done.recv());
            match next {
                Some(Ok(job)) => {
                    let arrived = job.tile == tile;
                    self.take_priced(job);
                    if arrived {
                        return;
                    }
                }
                _ => return self.lose_helper(),
            }
        }
    }

    /// The helper stopped: what it was pricing is priced here when read.
    fn lose_helper(&mut self) {
        self.helper = None;
        self.ahead = 0;
        for state in &mut self.slot_of_tile {
            if *state == AHEAD {
                *state = NO_SLOT;
            }
        }
    }

    /// Asks the helper for the tiles around `tile` that are neither held nor asked for.
    fn ask_around(&mut self, tile: usize) {
        let (row, col) = (tile / self.tile_cols, tile % self.tile_cols);
        for (dr, dc) in OFFSETS {
            if self.helper.is_none() || self.ahead >= self.max_ahead {
                return;
            }
            let (Some(r), Some(c)) = (row.checked_add_signed(dr), col.checked_add_signed(dc)) else {
                continue;
            };
            let next = r * self.tile_cols + c;
            if r >= self.tile_rows || c >= self.tile_cols || self.slot_of_tile.get(next) != Some(&NO_SLOT) {
                continue;
            }
            let job = TileJob {
                tile: next,
                out: self.buffer(tile),
            };
            if let Some(helper) = &self.helper {
                helper.jobs.ask(job);
                self.ahead += 1;
                if let Some(state) = self.slot_of_tile.get_mut(next) {
                    *state = AHEAD;
                }
            }
        }
    }
}

impl EdgeSource for TiledEdgeCosts<'_> {
    fn rows(&self) -> usize {
        self.dem.rows()
    }

    fn cols(&self) -> usize {
        self.dem.cols()
    }

    fn heuristic(&self) -> Heuristic {
        Heuristic::new(
            self.evaluator.traversability().cost().w_distance,
            self.dem.resolution_m(),
        )
    }

    #[inline]
    fn out_costs(&mut self, cell: usize) -> [f32; DIRECTIONS] {
        let Some(CellPlace { tile, at, .. }) = self.place_of(cell) else {
            return [f32::INFINITY; DIRECTIONS];
        };
        let mut slot = match self.held_slot(tile) {
            Some(slot) => slot,
            None => self.bring(tile),
        };
        self.reads += 1;
        if self.reads.is_multiple_of(POLL_READS) {
            // Holding only appends: `slot` stays right.
            self.poll();
        }
        if let Some(held) = self.held.get_mut(slot) {
            held.last_read = self.reads;
            if !held.met {
                // The search has entered this tile: its neighbours come next.
                held.met = true;
                self.ask_around(tile);
                slot = self.held_slot(tile).unwrap_or(slot);
            }
        }
        self.held
            .get(slot)
            .and_then(|held| held.costs.get(at..at + DIRECTIONS))
            .and_then(|out| <[f32; DIRECTIONS]>::try_from(out).ok())
            .unwrap_or([f32::INFINITY; DIRECTIONS])
    }
}

#[cfg(test)]
mod tests;
