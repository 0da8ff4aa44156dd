//! D* Lite's edge-change step, batched (Koenig and Likhachev's
//! `UpdateVertex` after edge cost changes): the dirty bit per cell that a
//! batch of changes sets, and the settling of the marked sources.

use super::dstar::same;
use super::heap::HeapFull;
use super::incremental::IncrementalPlanner;

impl IncrementalPlanner {
    /// Marks `cell` as a source whose outgoing edges changed.
    #[inline]
    pub(super) fn mark(&mut self, cell: usize) {
        if let Some(w) = self.dirty.get_mut(cell / 64) {
            *w |= 1 << (cell % 64);
        }
    }

    /// Whether `cell` is marked.
    #[inline]
    pub(super) fn marked(&self, cell: usize) -> bool {
        self.dirty
            .get(cell / 64)
            .is_some_and(|w| w >> (cell % 64) & 1 != 0)
    }

    /// Clears the mark of `cell`.
    #[inline]
    pub(super) fn unmark(&mut self, cell: usize) {
        if let Some(w) = self.dirty.get_mut(cell / 64) {
            *w &= !(1 << (cell % 64));
        }
    }

    /// D* Lite's edge-change step, batched: a source `s` whose outgoing
    /// edges changed gets `rhs(s) = min over s' of c(s, s') + g(s')` once,
    /// from the new costs (the definition `rhs` always satisfies), and is
    /// re-queued if that changed it. `sources` yields every cell that may
    /// be marked (`pick(s)` says whether to settle it).
    pub(super) fn settle(
        &mut self,
        sources: impl Iterator<Item = usize>,
        mut pick: impl FnMut(&Self, usize) -> bool,
    ) -> Result<(), HeapFull> {
        let goal = self.search.goal as usize;
        for s in sources {
            if s == goal || !pick(self, s) {
                continue;
            }
            let rhs = self.search.min_successor(&self.store, s);
            if !same(rhs, self.search.nodes[s].rhs) {
                self.search.nodes[s].rhs = rhs;
                self.search.update_vertex(s)?;
            }
        }
        Ok(())
    }
}
