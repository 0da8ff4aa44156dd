//! Heading-aware search (issue 22, docs/closed-loop.md, "Heading-aware search"): a state is a cell
//! and the grid heading the rover arrived with, and a turn in place is an
//! action with its own cost, so a path that weaves pays for its turns.
//!
//! - A move `dir` out of a cell entered with heading `a` costs the turn
//!   from `a` to `dir` ([`TurnCost`]) plus the grid's edge cost of the
//!   move; the edge is priced from the source pose facing it, which is
//!   where a turn leaves the rover. The first move turns from the rover's
//!   own heading (any angle, not only a grid heading).
//! - A goal is reached in any heading.
//! - The search runs forward from the rover, A* with re-opening, so any
//!   admissible heuristic keeps it optimal; the incremental planner hands it
//!   the D* Lite cost-to-goal of its grid search (exact where that search
//!   settled, a lower bound elsewhere), which no turn can undercut.
//!
//! Bounds: every buffer is reserved in [`HeadingSearch::new`], 60 bytes per
//! cell ([`HeadingSearch::BYTES_PER_CELL`]) and 48 KiB; the open list holds
//! one entry per cell and 4,096 more, is compacted when full, and a search that still overflows it,
//! or runs past its pop bound or expansion limit, ends
//! [`HeadingEnd::Exhausted`] for the caller to fall back on the grid path.

use super::grid::{DIRECTIONS, OFFSETS};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

/// Which search the incremental planner runs (profile key `planner.search`).
///
/// ```
/// use slipnav::plan::SearchKind;
///
/// assert_eq!(SearchKind::parse("heading"), Some(SearchKind::Heading));
/// assert_eq!(SearchKind::Grid.name(), "grid");
/// assert_eq!(SearchKind::default(), SearchKind::Grid);
/// assert_eq!(SearchKind::parse("lattice"), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SearchKind {
    /// A state is a cell; turns are free (MODEL.md section 4).
    #[default]
    Grid,
    /// A state is a cell and the heading it was entered with; a turn in
    /// place costs its time (docs/closed-loop.md, "Heading-aware search").
    Heading,
}

impl SearchKind {
    /// Every kind, in the order the profile documents them.
    pub const ALL: [Self; 2] = [Self::Grid, Self::Heading];

    /// The profile's spelling.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Grid => "grid",
            Self::Heading => "heading",
        }
    }

    /// The kind spelled `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// The cost of turning in place by an angle: the time the turn takes
/// (`|dpsi| T / (2 r w)` at the yaw rate `2 r w / T`, MODEL.md section 8)
/// at the distance weight of the ground the rover could have covered
/// meanwhile (`r w` per second): `w_d T / 2` per radian, the same for
/// both cost models.
///
/// ```
/// use slipnav::plan::TurnCost;
/// use std::f64::consts::FRAC_PI_4;
///
/// // w_d = 0.2, track 0.4 m: 0.04 per radian.
/// let turn = TurnCost::for_rover(0.2, 0.4);
/// assert!((turn.per_rad() - 0.04).abs() < 1e-12);
/// assert_eq!(turn.between(0, 0), 0.0);
/// // East to north-west is three eighths of a turn, either way round.
/// assert_eq!(turn.between(0, 3), turn.between(3, 0));
/// assert!((f64::from(turn.between(0, 3)) - 0.04 * 3.0 * FRAC_PI_4).abs() < 1e-7);
/// // From any heading, the shorter way.
/// assert!((f64::from(turn.from_heading(Some(-FRAC_PI_4), 0)) - 0.04 * FRAC_PI_4).abs() < 1e-7);
/// assert_eq!(turn.from_heading(None, 5), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnCost {
    per_rad: f64,
    /// The cost of `k` eighths of a turn, `k = 0..=4`.
    eighths: [f32; 5],
}

impl TurnCost {
    /// `per_rad` per radian of turn (finite, at least 0).
    pub fn new(per_rad: f64) -> Self {
        let per_rad = if per_rad.is_finite() {
            per_rad.max(0.0)
        } else {
            0.0
        };
        let mut eighths = [0f32; 5];
        for (k, slot) in eighths.iter_mut().enumerate() {
            *slot = (per_rad * k as f64 * FRAC_PI_4) as f32;
        }
        Self { per_rad, eighths }
    }

    /// `w_d T / 2` per radian for a distance weight `w_distance` and a
    /// track `track_m` (docs/closed-loop.md, "Heading-aware search").
    pub fn for_rover(w_distance: f64, track_m: f64) -> Self {
        Self::new(w_distance * track_m / 2.0)
    }

    /// Cost per radian.
    pub fn per_rad(&self) -> f64 {
        self.per_rad
    }

    /// From grid heading `from` to grid heading `to` (both `0..8`).
    #[inline]
    pub fn between(&self, from: usize, to: usize) -> f32 {
        let k = (from % DIRECTIONS).abs_diff(to % DIRECTIONS);
        self.eighths[k.min(DIRECTIONS - k)]
    }

    /// From the rover's heading (radians; `None`: unknown, the first turn
    /// is free) to grid heading `to`.
    pub fn from_heading(&self, heading_rad: Option<f64>, to: usize) -> f32 {
        let Some(heading) = heading_rad.filter(|h| h.is_finite()) else {
            return 0.0;
        };
        let error = (to as f64 * FRAC_PI_4 - heading).rem_euclid(TAU);
        (self.per_rad * error.min(TAU - error).min(PI)) as f32
    }
}

/// The cost of `path` (row-major cells of a grid `cols` wide, the rover
/// first) summed in f64: each move's edge cost (`edge_cost(cell, dir)`)
/// and, with `turns`, the turn into it from the rover's heading or the
/// move before. Infinite if two cells are not neighbours or an edge is
/// missing. The grid planner's published cost is this without turns.
///
/// ```
/// use slipnav::plan::{TurnCost, path_cost};
///
/// // East, east, north on a 10-wide grid, every move costing 1.
/// let path = [11u32, 12, 13, 23];
/// let flat = |_: usize, _: usize| 1.0f32;
/// assert_eq!(path_cost(&path, 10, None, flat), 3.0);
/// let turn = TurnCost::new(1.0);
/// let with_turns = path_cost(&path, 10, Some((&turn, Some(0.0))), flat);
/// assert!((with_turns - (3.0 + std::f64::consts::FRAC_PI_2)).abs() < 1e-6);
/// assert!(path_cost(&[11, 13], 10, None, flat).is_infinite());
/// ```
pub fn path_cost(
    path: &[u32],
    cols: usize,
    turns: Option<(&TurnCost, Option<f64>)>,
    edge_cost: impl Fn(usize, usize) -> f32,
) -> f64 {
    let mut cost = 0.0;
    let mut arrived: Option<usize> = None;
    for pair in path.windows(2) {
        let (a, b) = (pair[0] as usize, pair[1] as usize);
        let Some(dir) = super::grid::direction_between((a / cols, a % cols), (b / cols, b % cols)) else {
            return f64::INFINITY;
        };
        if let Some((turn, heading)) = turns {
            cost += f64::from(match arrived {
                Some(from) => turn.between(from, dir),
                None => turn.from_heading(heading, dir),
            });
        }
        cost += f64::from(edge_cost(a, dir));
        arrived = Some(dir);
    }
    cost
}

/// How a heading-aware search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeadingEnd {
    /// The goal was reached; its cost (f32 sums, as the search keeps them).
    Found {
        /// Cost of the path, turns included.
        cost: f32,
        /// States taken off the open list.
        expansions: usize,
    },
    /// No move sequence reaches the goal.
    NoPath {
        /// States taken off the open list.
        expansions: usize,
    },
    /// The open list overflowed, or the pop bound or expansion limit was met.
    Exhausted {
        /// States taken off the open list.
        expansions: usize,
    },
}

/// Open-list entries beyond one per cell, so that a small grid, whose
/// frontier of states can outnumber its cells, never fills it.
const OPEN_SLACK: usize = 4096;

/// The predecessor mark of a state entered straight from the start.
const FROM_START: u8 = DIRECTIONS as u8;

/// Open-list entry: smallest `f` first, then the larger `g` (deeper), then
/// the smaller state, for a deterministic order.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f32,
    g: f32,
    state: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.state.cmp(&self.state))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The heading-aware search's state for one grid, reused between searches
/// (a generation stamp per cell, so a search does not clear the arrays).
///
/// ```
/// use slipnav::plan::{HeadingEnd, HeadingSearch, TurnCost};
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
/// let end = search.search(12, Some(std::f64::consts::FRAC_PI_2), 14, &turn, edge, |_| 0.0, 0);
/// let HeadingEnd::Found { cost, .. } = end else { panic!("{end:?}") };
/// // A quarter turn, then two moves east.
/// assert!((f64::from(cost) - (0.5 * std::f64::consts::FRAC_PI_2 + 2.0)).abs() < 1e-5);
/// let mut path = [0u32; 25];
/// let n = search.path_into(&mut path).unwrap();
/// assert_eq!(&path[..n], &[12, 13, 14]);
/// ```
#[derive(Debug)]
pub struct HeadingSearch {
    cells: usize,
    /// Row-major index offset of each direction.
    delta: [isize; DIRECTIONS],
    /// Best cost found to each state `cell * 8 + heading`.
    g: Vec<f32>,
    /// The predecessor's heading of each state ([`FROM_START`]: the start).
    parent: Vec<u8>,
    /// The heuristic of each cell, computed once per search.
    h: Vec<f32>,
    /// The search that last touched each cell (its `g`, `parent`, `h`).
    stamp: Vec<u32>,
    generation: u32,
    open: BinaryHeap<Open>,
    open_capacity: usize,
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
    /// The goal, in this state.
    State(u32),
}

impl HeadingSearch {
    /// Bytes per cell: 8 `g` (f32), 8 predecessor headings (u8), `h`
    /// (f32), a stamp (u32) and one open-list entry (12 bytes); the open
    /// list has [`HeadingSearch::FIXED_BYTES`] more.
    pub const BYTES_PER_CELL: u64 = (DIRECTIONS * (size_of::<f32>() + size_of::<u8>())
        + size_of::<f32>()
        + size_of::<u32>()
        + size_of::<Open>()) as u64;

    /// Bytes beyond [`BYTES_PER_CELL`](Self::BYTES_PER_CELL) per cell.
    pub const FIXED_BYTES: u64 = (OPEN_SLACK * size_of::<Open>()) as u64;

    /// Reserves the state of a `rows x cols` grid.
    pub fn new(rows: usize, cols: usize) -> Self {
        let cells = rows * cols;
        let mut delta = [0isize; DIRECTIONS];
        for (d, &(dr, dc)) in OFFSETS.iter().enumerate() {
            delta[d] = dr * cols as isize + dc;
        }
        Self {
            cells,
            delta,
            g: vec![f32::INFINITY; cells * DIRECTIONS],
            parent: vec![FROM_START; cells * DIRECTIONS],
            h: vec![0.0; cells],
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
            + self.stamp.capacity() * size_of::<u32>()
            + self.open.capacity() * size_of::<Open>()
    }

    /// Makes `cell` current in this search: its states unseen, its `h`
    /// computed.
    #[inline]
    fn touch(&mut self, cell: usize, h: &mut impl FnMut(usize) -> f32) {
        if self.stamp[cell] != self.generation {
            self.stamp[cell] = self.generation;
            let states = cell * DIRECTIONS..(cell + 1) * DIRECTIONS;
            self.g[states.clone()].fill(f32::INFINITY);
            self.parent[states].fill(FROM_START);
            self.h[cell] = h(cell);
        }
    }

    /// Lowers state `t * 8 + dir` to `g` through a predecessor entered
    /// with `from`, and queues it; false when the open list is full even
    /// after dropping its stale entries.
    #[inline]
    fn relax(&mut self, t: usize, dir: usize, g: f32, from: u8, h: &mut impl FnMut(usize) -> f32) -> bool {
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
            self.open.retain(|e| e.g <= best[e.state as usize]);
            if self.open.len() >= self.open_capacity {
                return false;
            }
        }
        self.open.push(Open {
            f,
            g,
            state: s as u32,
        });
        true
    }

    /// The least-cost path from `start` (entered facing `heading_rad`) to
    /// `goal` in any heading. `edge(cell, dir)` gives a move's destination
    /// and cost (`None`: no such move), `h(cell)` a lower bound on the cost
    /// from `cell` to the goal, `limit` the most expansions (0: none).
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
        mut h: impl FnMut(usize) -> f32,
        limit: u64,
    ) -> HeadingEnd {
        self.found = Found::Nothing;
        self.start = start;
        self.open.clear();
        if start >= self.cells || goal >= self.cells {
            return HeadingEnd::NoPath { expansions: 0 };
        }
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
                expansions: 0,
            };
        }
        for dir in 0..DIRECTIONS {
            if let Some((t, c)) = edge(start, dir)
                && !self.relax(
                    t,
                    dir,
                    turn.from_heading(heading_rad, dir) + c,
                    FROM_START,
                    &mut h,
                )
            {
                return HeadingEnd::Exhausted { expansions: 0 };
            }
        }
        let mut expansions = 0usize;
        // Each pop expands a state or drops a stale entry; with re-opening a
        // state may be expanded more than once, so the bound is generous.
        let bound = 4 * self.g.len() + 64;
        for _ in 0..bound {
            let Some(Open { g, state, .. }) = self.open.pop() else {
                return HeadingEnd::NoPath { expansions };
            };
            let s = state as usize;
            if g > self.g[s] {
                continue;
            }
            let (cell, arrived) = (s / DIRECTIONS, s % DIRECTIONS);
            if cell == goal {
                self.found = Found::State(state);
                return HeadingEnd::Found { cost: g, expansions };
            }
            if limit > 0 && expansions as u64 >= limit {
                return HeadingEnd::Exhausted { expansions };
            }
            expansions += 1;
            for dir in 0..DIRECTIONS {
                let Some((t, c)) = edge(cell, dir) else {
                    continue;
                };
                if t == start {
                    continue;
                }
                let next = g + turn.between(arrived, dir) + c;
                if !self.relax(t, dir, next, arrived as u8, &mut h) {
                    return HeadingEnd::Exhausted { expansions };
                }
            }
        }
        HeadingEnd::Exhausted { expansions }
    }

    /// The predecessor state of `s`, `None` for a state entered from the start.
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

    /// Writes the last found path's cells into `out`, the start first;
    /// its length, or `Err(capacity)` when it does not fit (or no path was
    /// found: `Err(0)`).
    pub fn path_into(&self, out: &mut [u32]) -> Result<usize, usize> {
        let goal_state = match self.found {
            Found::Nothing => return Err(0),
            Found::AtStart => {
                let slot = out.first_mut().ok_or(0usize)?;
                *slot = self.start as u32;
                return Ok(1);
            }
            Found::State(state) => state,
        };
        // Count the states back to the start (a path has at most one state
        // per grid state).
        let mut len = 1usize;
        let mut s = goal_state as usize;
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
        let mut s = goal_state as usize;
        for slot in out[1..len].iter_mut().rev() {
            *slot = (s / DIRECTIONS) as u32;
            match self.predecessor(s) {
                Some(p) => s = p,
                None => break,
            }
        }
        out[0] = self.start as u32;
        Ok(len)
    }
}

#[cfg(test)]
mod tests;
