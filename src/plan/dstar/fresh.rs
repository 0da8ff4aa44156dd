//! D* Lite's first search after a restart: a backward A* over the open
//! list's slots in lazy mode, whose frontier becomes D* Lite's open list.

use super::{DStar, Node, SearchEnd, SearchFault, SearchLimit, SearchWork};
use crate::plan::edge_store::EdgeStore;
use crate::plan::grid::{DIRECTIONS, OFFSETS};
use crate::plan::heap::Key;
use crate::plan::prefetch::prefetch;

impl DStar {
    /// The first search after a restart, as cheap as a from-scratch A*: a
    /// backward A* from the goal (every vertex is overconsistent, so D* Lite
    /// only ever settles `g = rhs` and lowers predecessors' `rhs`) over the
    /// open list's slots in lazy mode (duplicates instead of decrease-key).
    /// It stops once the rover's cell is expanded. What is left open is the
    /// frontier (`g = inf`, `rhs` finite) and becomes D* Lite's open list
    /// with the keys `[rhs + h + km, rhs]`, so later repairs go on from a
    /// state that satisfies D* Lite's invariants. With a consistent
    /// heuristic a settled vertex is final, as in A*.
    pub(super) fn fresh_search(
        &mut self,
        store: &EdgeStore,
        limit: SearchLimit,
    ) -> Result<(SearchEnd, SearchWork), SearchFault> {
        self.open.clear();
        let goal = self.goal as usize;
        let start = self.start as usize;
        let key = self.key(self.goal);
        self.open.lazy_push(self.goal, key.k1)?;
        let mut work = SearchWork::default();
        let mut end = None;
        // Each pop settles a vertex or drops a duplicate; a settled vertex
        // pushes at most 8, so the heap empties within 9 * cells + 1 pops.
        let bound = 9 * self.nodes.len() + 16;
        for _ in 0..bound {
            let Some((k1, u)) = self.open.lazy_pop() else {
                end = Some(SearchEnd::Settled);
                break;
            };
            let ui = u as usize;
            // `rhs` only falls and each fall pushes a smaller key, so the
            // first entry of a vertex to pop is its live one; later ones
            // find it settled.
            if self.nodes[ui].g.is_finite() {
                continue;
            }
            if limit.reached(&work) {
                self.open.lazy_push(u, k1)?;
                end = Some(SearchEnd::Exhausted);
                break;
            }
            work.expansions += 1;
            let g_u = self.nodes[ui].rhs;
            self.nodes[ui].g = g_u;
            let rc = self.cell_of(u);
            let code = store.code(ui);
            for (dir, &(dr, dc)) in OFFSETS.iter().enumerate() {
                let s = ui.wrapping_add_signed(-self.delta[dir]);
                // A settled predecessor is final: skip it before pricing the
                // edge (about half of them, behind the search's front).
                // An index off the grid, or a wrap across a row, has no
                // record (its cost is infinite below).
                let Some(&Node { g: g_s, rhs: rhs_s }) = self.nodes.get(s) else {
                    continue;
                };
                if g_s.is_finite() || s == goal {
                    continue;
                }
                // The edge s -> u is recorded at u: one cache line for all 8.
                let c = store.cost_with(ui * DIRECTIONS + dir, code);
                work.reads += 1;
                let candidate = c + g_u;
                if candidate >= rhs_s {
                    continue;
                }
                self.nodes[s].rhs = candidate;
                // Its records, and the rows of nodes beside it, are read
                // when it is expanded, mostly soon.
                prefetch(&store.records, s * DIRECTIONS);
                prefetch(&self.nodes, s.wrapping_sub(self.cols));
                prefetch(&self.nodes, s + self.cols);
                let s_rc = (rc.0.wrapping_add_signed(-dr), rc.1.wrapping_add_signed(-dc));
                let h = self.h_of(s_rc.0.abs_diff(self.start_rc.0), s_rc.1.abs_diff(self.start_rc.1));
                // `key_at`'s `k1` for `g = inf`: the same sum, the same bits.
                let k1 = candidate + h + self.km;
                if self.open.lazy_push(s as u32, k1).is_err() {
                    // Full of duplicates: keep the live entries, then push.
                    let mut open = std::mem::take(&mut self.open);
                    open.lazy_compact(|item| self.frontier_key(item));
                    self.open = open;
                    self.open.lazy_push(s as u32, k1)?;
                }
            }
            // The rover's cell is expanded like any other before the search
            // stops: its predecessors' `rhs` must see its `g`, or a rover
            // that later moves onto one of them (or off the goal it stood
            // on) finds no live entry to repair from.
            if ui == start {
                end = Some(SearchEnd::Settled);
                break;
            }
        }
        // The frontier becomes the indexed open list. The heap is taken
        // out while the keys are computed from the nodes (no allocation:
        // an empty heap holds no memory).
        let mut open = std::mem::take(&mut self.open);
        open.finish_lazy(|item| self.frontier_key(item));
        self.open = open;
        match end {
            Some(end) => Ok((end, work)),
            None => Err(SearchFault::IterationBound { bound }),
        }
    }

    /// The key a fresh search's frontier vertex (`g = inf`, `rhs` finite)
    /// is kept with in D* Lite's open list, `CalculateKey`'s `[rhs + h +
    /// km, rhs]`; `None` for any other vertex.
    fn frontier_key(&self, item: u32) -> Option<Key> {
        let n = self.nodes.get(item as usize)?;
        (!n.g.is_finite() && n.rhs.is_finite()).then(|| self.key(item))
    }
}
