//! The heading-aware search over cells and arrival headings (`heading.rs`
//! has its terms): forward from the rover, A* with re-opening, so any
//! admissible heuristic keeps it optimal; the incremental planner hands it
//! the D* Lite cost-to-goal of its grid search (exact where that search
//! settled, a lower bound elsewhere), which no turn can undercut.
//!
//! Bounds: every buffer is reserved in [`HeadingSearch::new`] (the whole
//! grid) or [`HeadingSearch::around`] (a square of cells around the rover,
//! for a search with a horizon), 61 bytes per cell of it
//! ([`HeadingSearch::BYTES_PER_CELL`]) and 48 KiB; a move out of the square
//! is not taken. The open list holds one entry per cell and 4,096 more, is
//! compacted when full, and a search that still overflows it, or runs past
//! its pop bound or expansion limit, ends [`HeadingEnd::Exhausted`] for the
//! caller to fall back on the grid path.

use super::grid::{DIRECTIONS, OFFSETS};
use super::heading::{HeadingEnd, Remaining, TurnCost};
use open::Open;
use std::collections::BinaryHeap;

/// Open-list entries beyond one per cell, so that a small grid, whose
/// frontier of states can outnumber its cells, never fills it.
const OPEN_SLACK: usize = 4096;

/// The predecessor mark of a state entered straight from the start.
const FROM_START: u8 = DIRECTIONS as u8;

/// The heading-aware search's state for one grid, reused between searches
/// (a generation stamp per cell, so a search does not clear the arrays).
///
/// ```
/// use slipnav::plan::{HeadingEnd, HeadingSearch, Remaining, TurnCost};
///
/// // A 5 x 5 grid where every move costs its length: the rover at the
/// // centre faces north; the goal is two cells east.
/// let (rows, cols) = (5, 5);
/// let mut search = HeadingSearch::new(rows, cols);
/// let turn = TurnCost::new(0.5);
/// let edge = |cell: usize, dir: usize| {
///     let (r, c) = ((cell / cols) as isize, (cell % cols) as isize);
///     let (dr, dc) = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)][dir];
///     let (nr, nc) = (r + dr, c + dc);
///     let inside = nr >= 0 && nc >= 0 && nr < rows as isize && nc < cols as isize;
///     inside.then(|| ((nr as usize) * cols + nc as usize, if dir % 2 == 0 { 1.0 } else { 1.5 }))
/// };
/// let end = search.search(12, Some(std::f64::consts::FRAC_PI_2), 14, &turn, edge, |_| Remaining::bound(0.0), 0);
/// let HeadingEnd::Found { cost, .. } = end else { panic!("{end:?}") };
/// // A quarter turn, then two moves east.
/// assert!((f64::from(cost) - (0.5 * std::f64::consts::FRAC_PI_2 + 2.0)).abs() < 1e-5);
/// let mut path = [0u32; 25];
/// let n = search.path_into(&mut path).unwrap();
/// assert_eq!(&path[..n], &[12, 13, 14]);
/// ```
#[derive(Debug)]
pub struct HeadingSearch {
    /// The map's columns (global cells are row-major in them).
    map_rows: usize,
    map_cols: usize,
    /// The square searched: its side in rows and columns, and for a search
    /// with a horizon its half-width (0: the whole map).
    frame_rows: usize,
    frame_cols: usize,
    radius: usize,
    /// The frame's first row and column on the map, this search.
    row0: usize,
    col0: usize,
    /// Frame-index offset of each direction.
    delta: [isize; DIRECTIONS],
    /// Best cost found to each state `frame cell * 8 + heading`.
    g: Vec<f32>,
    /// The predecessor's heading of each state ([`FROM_START`]: the start).
    parent: Vec<u8>,
    /// The heuristic of each cell, computed once per search.
    h: Vec<f32>,
    /// Whether the search may end at each cell ([`Remaining::end`]).
    end: Vec<bool>,
    /// The search that last touched each cell (its `g`, `parent`, `h`).
    stamp: Vec<u32>,
    generation: u32,
    open: BinaryHeap<Open>,
    open_capacity: usize,
    /// The start, a map cell.
    start: usize,
    /// What the last search reached.
    found: Found,
}

/// The end the last search reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Found {
    Nothing,
    /// The start is the goal: the path is the start alone.
    AtStart,
    /// The goal or an end cell, in this frame state.
    State(u32),
}

impl HeadingSearch {
    /// Bytes per cell of the frame: 8 `g` (f32), 8 predecessor headings
    /// (u8), `h` (f32), its end mark (1 byte), a stamp (u32) and one
    /// open-list entry (12 bytes); the open list has
    /// [`HeadingSearch::FIXED_BYTES`] more.
    pub const BYTES_PER_CELL: u64 = (DIRECTIONS * (size_of::<f32>() + size_of::<u8>())
        + size_of::<f32>()
        + size_of::<bool>()
        + size_of::<u32>()
        + size_of::<Open>()) as u64;

    /// Bytes beyond [`BYTES_PER_CELL`](Self::BYTES_PER_CELL) per cell.
    pub const FIXED_BYTES: u64 = (OPEN_SLACK * size_of::<Open>()) as u64;

    /// The frame a search of a `rows x cols` map with a horizon of `radius`
    /// cells covers (0: the whole map): `(rows, cols)`.
    pub const fn frame_for(rows: usize, cols: usize, radius: usize) -> (usize, usize) {
        if radius == 0 {
            return (rows, cols);
        }
        // The horizon, the cells just beyond it where the search ends, and
        // the rover's own.
        let side = 2 * (radius + 1) + 1;
        (
            if side < rows { side } else { rows },
            if side < cols { side } else { cols },
        )
    }

    /// Bytes [`around`](Self::around) reserves.
    pub const fn bytes_for(rows: usize, cols: usize, radius: usize) -> u64 {
        let (r, c) = Self::frame_for(rows, cols, radius);
        (r * c) as u64 * Self::BYTES_PER_CELL + Self::FIXED_BYTES
    }

    /// Reserves the state of a search over the whole `rows x cols` map.
    pub fn new(rows: usize, cols: usize) -> Self {
        Self::around(rows, cols, 0)
    }

    /// Reserves the state of a search within `radius` cells (and one more)
    /// of the rover on a `rows x cols` map (0: the whole map).
    ///
    /// ```
    /// use slipnav::plan::HeadingSearch;
    ///
    /// // A 3 m horizon at 0.1 m: 30 cells, a 63 x 63 frame on any large map.
    /// assert_eq!(HeadingSearch::frame_for(512, 512, 30), (63, 63));
    /// let search = HeadingSearch::around(512, 512, 30);
    /// assert_eq!(search.reserved_bytes() as u64, HeadingSearch::bytes_for(512, 512, 30));
    /// assert!(HeadingSearch::bytes_for(512, 512, 30) < 300_000);
    /// // No horizon: the whole map, 61 B a cell.
    /// assert_eq!(HeadingSearch::frame_for(512, 512, 0), (512, 512));
    /// assert_eq!(HeadingSearch::BYTES_PER_CELL, 61);
    /// ```
    pub fn around(rows: usize, cols: usize, radius: usize) -> Self {
        let (frame_rows, frame_cols) = Self::frame_for(rows, cols, radius);
        let cells = frame_rows * frame_cols;
        let mut delta = [0isize; DIRECTIONS];
        for (d, &(dr, dc)) in OFFSETS.iter().enumerate() {
            delta[d] = dr * frame_cols as isize + dc;
        }
        Self {
            map_rows: rows,
            map_cols: cols,
            frame_rows,
            frame_cols,
            radius,
            row0: 0,
            col0: 0,
            delta,
            g: vec![f32::INFINITY; cells * DIRECTIONS],
            parent: vec![FROM_START; cells * DIRECTIONS],
            h: vec![0.0; cells],
            end: vec![false; cells],
            stamp: vec![0; cells],
            generation: 0,
            open: BinaryHeap::with_capacity(cells + OPEN_SLACK),
            open_capacity: cells + OPEN_SLACK,
            start: 0,
            found: Found::Nothing,
        }
    }

    /// Bytes held by the buffers.
    pub fn reserved_bytes(&self) -> usize {
        self.g.capacity() * size_of::<f32>()
            + self.parent.capacity()
            + self.h.capacity() * size_of::<f32>()
            + self.end.capacity()
            + self.stamp.capacity() * size_of::<u32>()
            + self.open.capacity() * size_of::<Open>()
    }

    /// The frame cell of map cell `cell`, if the frame holds it.
    #[inline]
    fn local(&self, cell: usize) -> Option<usize> {
        let (r, c) = (cell / self.map_cols, cell % self.map_cols);
        let (lr, lc) = (r.checked_sub(self.row0)?, c.checked_sub(self.col0)?);
        (lr < self.frame_rows && lc < self.frame_cols).then_some(lr * self.frame_cols + lc)
    }

    /// The map cell of frame cell `local`.
    #[inline]
    fn global(&self, local: usize) -> usize {
        (self.row0 + local / self.frame_cols) * self.map_cols + self.col0 + local % self.frame_cols
    }

    /// Makes frame cell `cell` current in this search: its states unseen,
    /// its `h` computed.
    #[inline]
    fn touch(&mut self, cell: usize, h: &mut impl FnMut(usize) -> Remaining) {
        if self.stamp[cell] != self.generation {
            self.stamp[cell] = self.generation;
            let states = cell * DIRECTIONS..(cell + 1) * DIRECTIONS;
            self.g[states.clone()].fill(f32::INFINITY);
            self.parent[states].fill(FROM_START);
            let remaining = h(self.global(cell));
            self.h[cell] = remaining.bound;
            self.end[cell] = remaining.end;
        }
    }

    /// Lowers state `t * 8 + dir` (`t` a frame cell) to `g` through a
    /// predecessor entered with `from`, and queues it; false when the open
    /// list is full even after dropping its stale entries.
    #[inline]
    fn relax(
        &mut self,
        t: usize,
        dir: usize,
        g: f32,
        from: u8,
        h: &mut impl FnMut(usize) -> Remaining,
    ) -> bool {
        self.touch(t, h);
        let s = t * DIRECTIONS + dir;
        if g >= self.g[s] {
            return true;
        }
        let f = g + self.h[t];
        if !f.is_finite() {
            return true;
        }
        self.g[s] = g;
        self.parent[s] = from;
        if self.open.len() >= self.open_capacity {
            let best = &self.g;
            self.open.retain(|e| e.g() <= best[e.state as usize]);
            if self.open.len() >= self.open_capacity {
                return false;
            }
        }
        self.open.push(Open::new(f, g, s as u32));
        true
    }

    /// Queues every move out of map cell `from`, reached at cost `g` with
    /// heading `arrived` ([`FROM_START`]: the start), each move paying
    /// `turn_into(dir)` first. A move out of the frame or back onto the
    /// start is not taken. False when the open list is full.
    #[inline]
    fn expand(
        &mut self,
        from: usize,
        g: f32,
        arrived: u8,
        turn_into: impl Fn(usize) -> f32,
        edge: &mut impl FnMut(usize, usize) -> Option<(usize, f32)>,
        h: &mut impl FnMut(usize) -> Remaining,
    ) -> bool {
        for dir in 0..DIRECTIONS {
            let Some((t, c)) = edge(from, dir) else {
                continue;
            };
            if t == self.start {
                continue;
            }
            let Some(t) = self.local(t) else {
                continue;
            };
            if !self.relax(t, dir, g + turn_into(dir) + c, arrived, h) {
                return false;
            }
        }
        true
    }

    /// Places the frame around `start` (a search with a horizon).
    fn centre_on(&mut self, start: usize) {
        if self.radius == 0 {
            return;
        }
        let reach = self.radius + 1;
        let (r, c) = (start / self.map_cols, start % self.map_cols);
        self.row0 = r.saturating_sub(reach).min(self.map_rows - self.frame_rows);
        self.col0 = c.saturating_sub(reach).min(self.map_cols - self.frame_cols);
    }

    /// The least-cost path from `start` (entered facing `heading_rad`) to
    /// `goal` in any heading, both map cells. `edge(cell, dir)` gives a
    /// move's destination and cost (`None`: no such move), `h(cell)` what
    /// is known of the cost from `cell` to the goal ([`Remaining`]; the
    /// search ends at the first cell marked `end` it takes off the open
    /// list, its cost then `g + h`), `limit` the most expansions (0: none).
    /// With a horizon, a move out of the frame is not taken.
    #[expect(
        clippy::too_many_arguments,
        reason = "the ends, the turn and the two callbacks are each one input of the search"
    )]
    pub fn search(
        &mut self,
        start: usize,
        heading_rad: Option<f64>,
        goal: usize,
        turn: &TurnCost,
        mut edge: impl FnMut(usize, usize) -> Option<(usize, f32)>,
        mut h: impl FnMut(usize) -> Remaining,
        limit: u64,
    ) -> HeadingEnd {
        self.found = Found::Nothing;
        self.start = start;
        self.open.clear();
        let cells = self.map_rows * self.map_cols;
        if start >= cells || goal >= cells {
            return HeadingEnd::NoPath { expansions: 0 };
        }
        self.centre_on(start);
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // Wrapped: no stamp may match a live generation.
            self.stamp.fill(0);
            self.generation = 1;
        }
        if start == goal {
            self.found = Found::AtStart;
            return HeadingEnd::Found {
                cost: 0.0,
                end_cell: start,
                expansions: 0,
            };
        }
        let goal_local = self.local(goal);
        if !self.expand(
            start,
            0.0,
            FROM_START,
            |dir| turn.from_heading(heading_rad, dir),
            &mut edge,
            &mut h,
        ) {
            return HeadingEnd::Exhausted { expansions: 0 };
        }
        let mut expansions = 0usize;
        // Each pop expands a state or drops a stale entry; with re-opening a
        // state may be expanded more than once, so the bound is generous.
        let bound = 4 * self.g.len() + 64;
        for _ in 0..bound {
            let Some(entry) = self.open.pop() else {
                return HeadingEnd::NoPath { expansions };
            };
            let (g, state) = (entry.g(), entry.state);
            let s = state as usize;
            if g > self.g[s] {
                continue;
            }
            let (cell, arrived) = (s / DIRECTIONS, s % DIRECTIONS);
            let at_goal = Some(cell) == goal_local;
            if at_goal || self.end[cell] {
                self.found = Found::State(state);
                return HeadingEnd::Found {
                    cost: if at_goal { g } else { g + self.h[cell] },
                    end_cell: self.global(cell),
                    expansions,
                };
            }
            if limit > 0 && expansions as u64 >= limit {
                return HeadingEnd::Exhausted { expansions };
            }
            expansions += 1;
            let here = self.global(cell);
            if !self.expand(
                here,
                g,
                arrived as u8,
                |dir| turn.between(arrived, dir),
                &mut edge,
                &mut h,
            ) {
                return HeadingEnd::Exhausted { expansions };
            }
        }
        HeadingEnd::Exhausted { expansions }
    }

    /// The predecessor state of frame state `s`, `None` for a state entered
    /// from the start.
    #[inline]
    fn predecessor(&self, s: usize) -> Option<usize> {
        let from = self.parent[s];
        if from == FROM_START {
            return None;
        }
        let cell = s / DIRECTIONS;
        let back = cell.checked_add_signed(-self.delta[s % DIRECTIONS])?;
        Some(back * DIRECTIONS + usize::from(from))
    }

    /// Writes the last found path's map cells into `out`, the start first,
    /// up to the cell the search ended at; its length, or `Err(capacity)`
    /// when it does not fit (or no path was found: `Err(0)`).
    pub fn path_into(&self, out: &mut [u32]) -> Result<usize, usize> {
        let end_state = match self.found {
            Found::Nothing => return Err(0),
            Found::AtStart => {
                let slot = out.first_mut().ok_or(0usize)?;
                *slot = self.start as u32;
                return Ok(1);
            }
            Found::State(state) => state,
        };
        // Count the states back to the start (a path has at most one state
        // per frame state).
        let mut len = 1usize;
        let mut s = end_state as usize;
        for _ in 0..self.g.len() {
            len += 1;
            match self.predecessor(s) {
                Some(p) => s = p,
                None => break,
            }
        }
        if len > out.len() {
            return Err(out.len());
        }
        let mut s = end_state as usize;
        for slot in out[1..len].iter_mut().rev() {
            *slot = self.global(s / DIRECTIONS) as u32;
            match self.predecessor(s) {
                Some(p) => s = p,
                None => break,
            }
        }
        out[0] = self.start as u32;
        Ok(len)
    }
}

mod open;
#[cfg(test)]
mod tests;
