//! The D* Lite core (Koenig & Likhachev, "D* Lite", AAAI 2002, Fig. 4, the
//! optimized form with the key modifier `km`) over the records of an
//! [`EdgeStore`]: `g`, `rhs`, the open list, `CalculateKey`,
//! `UpdateVertex`, `ComputeShortestPath`, the edge-change step and the walk
//! down the `g` gradient. It searches from the goal towards the rover.
//!
//! Arithmetic. `g`, `rhs` and the keys are `f32`, like the edge costs:
//! `rhs(s) = min(c(s, s') + g(s'))` is computed the same way every time, so
//! the equality tests (`rhs(s) == c_old + g(s')`) are exact. The heuristic
//! `h = w_d * octile` (MODEL.md section 4's `w_d * euclid`, strengthened to
//! the grid's shortest path length: `plan::grid::Heuristic`) is computed in
//! f64 from row and column differences (no division) and rounded down.

use super::edge_store::EdgeStore;
use super::grid::{DIRECTIONS, OFFSETS, octile};
use super::heap::{HeapFull, IndexedHeap, Key};
use super::prefetch::prefetch;
use super::rounding::HEURISTIC_SCALE;
pub use work::{SearchLimit, SearchWork};

/// Where a search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchEnd {
    Settled,
    /// The expansion limit was reached.
    Exhausted,
}

/// A search that broke its iteration bound or the open list's capacity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchFault {
    OpenListFull(HeapFull),
    IterationBound { bound: usize },
}

impl From<HeapFull> for SearchFault {
    fn from(e: HeapFull) -> Self {
        Self::OpenListFull(e)
    }
}

/// Bit-exact equality of two f32 values (no NaN arises here).
#[inline]
pub fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits()
}

/// `g` and `rhs` of one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    pub g: f32,
    pub rhs: f32,
}

impl Node {
    const UNSEEN: Self = Self {
        g: f32::INFINITY,
        rhs: f32::INFINITY,
    };
}

/// D* Lite state for one grid.
#[derive(Debug)]
pub struct DStar {
    cols: usize,
    /// Row-major index offset of each direction.
    delta: [isize; DIRECTIONS],
    /// `w_d * res * HEURISTIC_SCALE`: heuristic per cell of octile distance.
    h_per_cell: f64,
    /// `g` and `rhs` of each cell, side by side (one cache line per visit).
    pub nodes: Vec<Node>,
    pub open: IndexedHeap,
    pub km: f32,
    pub start: u32,
    start_rc: (usize, usize),
    pub goal: u32,
    pub last: u32,
    /// Restarted and not searched since: the next search is a fresh one.
    fresh: bool,
}

impl DStar {
    pub fn new(rows: usize, cols: usize, h_per_cell: f64, start: u32, goal: u32) -> Self {
        let cells = rows * cols;
        let mut delta = [0isize; DIRECTIONS];
        for (d, &(dr, dc)) in OFFSETS.iter().enumerate() {
            delta[d] = dr * cols as isize + dc;
        }
        Self {
            cols,
            delta,
            h_per_cell: h_per_cell * HEURISTIC_SCALE,
            nodes: vec![Node::UNSEEN; cells],
            open: IndexedHeap::new(cells),
            km: 0.0,
            start,
            start_rc: (start as usize / cols, start as usize % cols),
            goal,
            last: start,
            fresh: true,
        }
    }

    pub fn reserved_bytes(&self) -> usize {
        self.nodes.capacity() * size_of::<Node>() + self.open.reserved_bytes()
    }

    /// `(row, col)` of a cell index; a 32-bit division (the indices are
    /// `u32`), several times cheaper than a 64-bit one in the search loops.
    #[inline]
    pub fn cell_of(&self, index: u32) -> (usize, usize) {
        let cols = self.cols as u32;
        ((index / cols) as usize, (index % cols) as usize)
    }

    /// A new `w_d * res` (a profile change).
    pub fn set_h_per_cell(&mut self, h_per_cell: f64) {
        self.h_per_cell = h_per_cell * HEURISTIC_SCALE;
    }

    /// Moves the search's start (the rover); `km` is the caller's business.
    pub fn set_start(&mut self, start: u32) {
        self.start = start;
        self.start_rc = self.cell_of(start);
    }

    /// `w_d * octile` for a row and column difference
    /// ([`Heuristic`](super::grid::Heuristic)), rounded down to f32.
    #[inline]
    fn h_of(&self, dr: usize, dc: usize) -> f32 {
        let h = self.h_per_cell * octile(dr as f64, dc as f64);
        let down = h as f32;
        if f64::from(down) > h {
            down.next_down()
        } else {
            down
        }
    }

    /// `h(a, b)` between two cells.
    #[inline]
    pub fn heuristic(&self, a: u32, b: u32) -> f32 {
        let (ar, ac) = self.cell_of(a);
        let (br, bc) = self.cell_of(b);
        self.h_of(ar.abs_diff(br), ac.abs_diff(bc))
    }

    /// `CalculateKey(s)` for the cell `s` at `(row, col)`.
    #[inline]
    fn key_at(&self, s: usize, (row, col): (usize, usize)) -> Key {
        let m = self.nodes[s].g.min(self.nodes[s].rhs);
        let h = self.h_of(row.abs_diff(self.start_rc.0), col.abs_diff(self.start_rc.1));
        Key {
            k1: m + h + self.km,
            k2: m,
        }
    }

    /// `CalculateKey(s_start)`: `h(s_start, s_start) = 0`, so `k1 = m + km`
    /// (the same bits as `key_at`, which adds the zero).
    #[inline]
    fn start_key(&self) -> Key {
        let n = self
            .nodes
            .get(self.start as usize)
            .copied()
            .unwrap_or(Node::UNSEEN);
        let m = n.g.min(n.rhs);
        Key {
            k1: m + 0.0 + self.km,
            k2: m,
        }
    }

    #[inline]
    fn key(&self, s: u32) -> Key {
        self.key_at(s as usize, self.cell_of(s))
    }

    /// `UpdateVertex(u)` for `u` at `rc`.
    #[inline]
    fn update_vertex_at(&mut self, u: usize, rc: (usize, usize)) -> Result<(), HeapFull> {
        if same(self.nodes[u].g, self.nodes[u].rhs) {
            self.open.remove(u as u32);
            Ok(())
        } else {
            let key = self.key_at(u, rc);
            self.open.insert_or_update(u as u32, key)
        }
    }

    #[inline]
    pub fn update_vertex(&mut self, u: usize) -> Result<(), HeapFull> {
        self.update_vertex_at(u, self.cell_of(u as u32))
    }

    /// The edge `s -> dir`: its destination and its record's index (records
    /// are kept at the destination, `t * 8 + dir`); `None` off the grid's
    /// index range (an edge that wraps a row has no record either).
    #[inline]
    pub fn out_edge(&self, s: usize, dir: usize) -> Option<(usize, usize)> {
        let t = s.checked_add_signed(self.delta[dir])?;
        (t < self.nodes.len()).then_some((t, t * DIRECTIONS + dir))
    }

    /// `min over s' of c(s, s') + g(s')`.
    #[inline]
    pub fn min_successor(&self, store: &EdgeStore, s: usize) -> f32 {
        self.min_successor_read(store, s).0
    }

    /// [`min_successor`](Self::min_successor) and the edge costs it read.
    #[inline]
    fn min_successor_read(&self, store: &EdgeStore, s: usize) -> (f32, u64) {
        let mut best = f32::INFINITY;
        let mut reads = 0;
        for dir in 0..DIRECTIONS {
            let Some((t, edge)) = self.out_edge(s, dir) else {
                continue;
            };
            if store.exists(edge) {
                reads += 1;
                best = best.min(store.cost_with(edge, store.code(t)) + self.nodes[t].g);
            }
        }
        (best, reads)
    }

    /// Restarts the search in place: every `g`, `rhs` to infinity, open list
    /// emptied, `km = 0`, the goal queued.
    pub fn reinit(&mut self) {
        self.nodes.fill(Node::UNSEEN);
        self.open.clear();
        self.km = 0.0;
        self.last = self.start;
        let goal = self.goal as usize;
        if let Some(n) = self.nodes.get_mut(goal) {
            n.rhs = 0.0;
        }
        let key = self.key(self.goal);
        // The open list was just emptied and holds a slot per cell.
        let _ = self.open.insert_or_update(self.goal, key);
        self.fresh = true;
    }

    /// A lower bound on the cost from cell `u` to the goal, for the
    /// heading-aware search's heuristic, valid once a search settled. A
    /// vertex that is consistent with its key below the open list's least
    /// key `K` has its true cost in `g` (LPA*'s invariant). Any other has
    /// `g*(u) + h(start, u) + km >= K`, or it would be one of those; and
    /// every cost is at least `w_d` times the octile distance. Both sides
    /// are shaved by a relative 1e-5 for the f32 sums behind them. The flag
    /// says the first case: `g` is exact, and [`walk_from`](Self::walk_from)
    /// `u` follows a route of that cost.
    pub fn cost_to_goal(&self, u: usize) -> (f32, bool) {
        let Some(&Node { g, rhs }) = self.nodes.get(u) else {
            return (f32::INFINITY, false);
        };
        let (row, col) = self.cell_of(u as u32);
        let (goal_row, goal_col) = self.cell_of(self.goal);
        let octile = self.h_of(row.abs_diff(goal_row), col.abs_diff(goal_col));
        let from_start = self.h_of(row.abs_diff(self.start_rc.0), col.abs_diff(self.start_rc.1));
        let least_open = self.open.top().map_or(f32::INFINITY, |(k, _)| k.k1);
        let shave = |x: f32| if x.is_finite() { x - x.abs() * 1e-5 } else { x };
        if same(g, rhs) && g + from_start + self.km < least_open {
            return (shave(g).max(octile), g.is_finite());
        }
        (shave(least_open - self.km - from_start).max(octile), false)
    }

    /// Whether the rover's cell has an edge out at all.
    pub fn start_has_exit(&self, store: &EdgeStore) -> bool {
        (0..DIRECTIONS).any(|d| {
            self.out_edge(self.start as usize, d)
                .is_some_and(|(_, e)| store.exists(e))
        })
    }

    /// `ComputeShortestPath` within `limit`; right after a restart, the
    /// [`fresh_search`](Self::fresh_search).
    pub fn compute_shortest_path(
        &mut self,
        store: &EdgeStore,
        limit: SearchLimit,
    ) -> Result<(SearchEnd, SearchWork), SearchFault> {
        if self.fresh {
            self.fresh = false;
            return self.fresh_search(store, limit);
        }
        let mut work = SearchWork::default();
        let start = self.start as usize;
        // Each vertex is expanded at most twice per call (once over-, once
        // underconsistent) and re-keyed at most once per expansion.
        let bound = 4 * self.nodes.len() + 16;
        for _ in 0..bound {
            let Some((k_old, u)) = self.open.top() else {
                return Ok((SearchEnd::Settled, work));
            };
            if !(k_old.less(&self.start_key()) || self.nodes[start].rhs > self.nodes[start].g) {
                return Ok((SearchEnd::Settled, work));
            }
            if limit.reached(&work) {
                return Ok((SearchEnd::Exhausted, work));
            }
            let ui = u as usize;
            let rc = self.cell_of(u);
            let k_new = self.key_at(ui, rc);
            if k_old.less(&k_new) {
                self.open.insert_or_update(u, k_new)?;
                continue;
            }
            work.expansions += 1;
            let code = store.code(ui);
            let overconsistent = self.nodes[ui].g > self.nodes[ui].rhs;
            let g_old = self.nodes[ui].g;
            if overconsistent {
                self.nodes[ui].g = self.nodes[ui].rhs;
                self.open.remove(u);
            } else {
                self.nodes[ui].g = f32::INFINITY;
            }
            let g_u = self.nodes[ui].g;
            for (dir, &(dr, dc)) in OFFSETS.iter().enumerate() {
                // Predecessor s with the edge s -> u in direction `dir`,
                // recorded at u; it exists only between grid neighbours.
                let edge = ui * DIRECTIONS + dir;
                if !store.exists(edge) {
                    continue;
                }
                let s = ui.wrapping_add_signed(-self.delta[dir]);
                if s == self.goal as usize {
                    continue;
                }
                let c = store.cost_with(edge, code);
                work.reads += 1;
                let s_rc = (rc.0.wrapping_add_signed(-dr), rc.1.wrapping_add_signed(-dc));
                if overconsistent {
                    let candidate = c + g_u;
                    if candidate < self.nodes[s].rhs {
                        self.nodes[s].rhs = candidate;
                        self.update_vertex_at(s, s_rc)?;
                        // Read when `s` is expanded, as in the fresh search.
                        prefetch(&store.records, s * DIRECTIONS);
                    }
                } else if same(self.nodes[s].rhs, c + g_old) {
                    let (rhs, reads) = self.min_successor_read(store, s);
                    self.nodes[s].rhs = rhs;
                    work.reads += reads;
                    self.update_vertex_at(s, s_rc)?;
                    prefetch(&store.records, s * DIRECTIONS);
                }
            }
            if !overconsistent {
                self.update_vertex_at(ui, rc)?;
            }
        }
        Err(SearchFault::IterationBound { bound })
    }

    /// Follows `argmin c(s, s') + g(s')` from the rover to the goal, summing
    /// the f32 edge costs in f64 from the rover on (as A* does). Writes the
    /// cells into `out` when given. `Ok(None)`: no path; `Err(capacity)`:
    /// longer than `capacity` cells.
    pub fn walk(&self, store: &EdgeStore, out: Option<&mut [u32]>) -> Result<Option<(f64, usize)>, usize> {
        self.walk_from(self.start as usize, store, out)
    }

    /// [`walk`](Self::walk) from cell `from` instead of the rover's.
    pub fn walk_from(
        &self,
        from: usize,
        store: &EdgeStore,
        mut out: Option<&mut [u32]>,
    ) -> Result<Option<(f64, usize)>, usize> {
        let capacity = self.nodes.len();
        let mut at = from;
        let mut cost = 0.0f64;
        // A simple path visits each cell at most once.
        for len in 0..capacity {
            if let Some(slot) = out.as_deref_mut().and_then(|o| o.get_mut(len)) {
                *slot = at as u32;
            }
            if at == self.goal as usize {
                return Ok(Some((cost, len + 1)));
            }
            let mut best = (f32::INFINITY, 0usize, 0f32);
            for dir in 0..DIRECTIONS {
                let Some((next, edge)) = self.out_edge(at, dir) else {
                    continue;
                };
                if !store.exists(edge) {
                    continue;
                }
                let c = store.cost_with(edge, store.code(next));
                let total = c + self.nodes.get(next).map_or(f32::INFINITY, |n| n.g);
                if total < best.0 {
                    best = (total, next, c);
                }
            }
            if !best.0.is_finite() {
                return Ok(None);
            }
            cost += f64::from(best.2);
            at = best.1;
        }
        Err(capacity)
    }
}

mod fresh;
mod work;
