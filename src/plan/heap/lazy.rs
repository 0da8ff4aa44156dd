//! Lazy mode of [`IndexedHeap`]: a plain heap without positions, for
//! a fresh search that pushes duplicates instead of updating keys (issue 8:
//! a from-scratch search as cheap as A*'s). An entry is one `u64`, `k1`'s
//! bits over the item (`k1 >= 0`, so its bits order like its value): the
//! order is `k1`, then item, and `k2` is not kept. The heap is 4-ary: a
//! node's four children share half a cache line, and a pop descends half
//! as many levels as in a binary heap, each a load the search waits for.
//! Only valid while the indexed heap is empty; [`IndexedHeap::finish_lazy`]
//! turns the live entries into an indexed heap with the keys the caller
//! gives them.

use super::{ABSENT, HeapFull, IndexedHeap, Key};

/// The lazy entry of `item` at `k1`.
#[inline]
fn lazy_rank(k1: f32, item: u32) -> u64 {
    (u64::from(k1.to_bits()) << 32) | u64::from(item)
}

/// The `k1` and item of a lazy entry.
#[inline]
fn of_lazy_rank(rank: u64) -> (f32, u32) {
    (f32::from_bits((rank >> 32) as u32), rank as u32)
}

impl IndexedHeap {
    /// Pushes `item` at `k1`; hands it back when every slot is taken.
    #[inline]
    pub fn lazy_push(&mut self, item: u32, k1: f32) -> Result<(), HeapFull> {
        if self.ranks.len() >= self.position.len() {
            return Err(HeapFull {
                item,
                capacity: self.position.len(),
            });
        }
        let new = lazy_rank(k1, item);
        let mut at = self.ranks.len();
        // Within the capacity reserved in `new`: no reallocation.
        self.ranks.push(new);
        // Hole sift-up: each step divides `at` by 4.
        while at > 0 {
            let parent = (at - 1) / ARITY;
            let above = self.ranks[parent];
            if new < above {
                self.ranks[at] = above;
                at = parent;
            } else {
                break;
            }
        }
        self.ranks[at] = new;
        Ok(())
    }

    /// Removes and returns the smallest entry, `(k1, item)`. The hole at the
    /// root goes down to a leaf along the least children (picked by
    /// arithmetic: which child wins is a toss the branch predictor mostly
    /// loses), then the last entry rises into it from there: the last entry
    /// mostly belongs near the bottom, so this saves most comparisons of a
    /// plain sift-down (Floyd's bottom-up variant, as std's
    /// `BinaryHeap::pop`).
    #[inline]
    pub fn lazy_pop(&mut self) -> Option<(f32, u32)> {
        let top = *self.ranks.first()?;
        let last = self.ranks.pop()?;
        // A local slice: its length bounds every index below.
        let e = self.ranks.as_mut_slice();
        if e.is_empty() {
            return Some(of_lazy_rank(top));
        }
        let mut at = 0;
        // Each step multiplies `at` by at least 4.
        loop {
            let first = ARITY * at + 1;
            let Some(children) = e.get(first..first + ARITY) else {
                break;
            };
            let child = first + least_child(children);
            e[at] = e[child];
            at = child;
        }
        // The last level may hold fewer than four children.
        let first = ARITY * at + 1;
        if let Some(children) = e.get(first..).filter(|c| !c.is_empty()) {
            let child = first + least_child(children);
            e[at] = e[child];
            at = child;
        }
        // Each step divides `at` by 4.
        while at > 0 {
            let parent = (at - 1) / ARITY;
            let p = e[parent];
            if last < p {
                e[at] = p;
                at = parent;
            } else {
                break;
            }
        }
        e[at] = last;
        Some(of_lazy_rank(top))
    }

    /// Keeps one entry per item that `live_key` gives a key (the live
    /// ones), re-ranked at that key's `k1`, and rebuilds the lazy heap; for
    /// a full heap of stale duplicates.
    pub fn lazy_compact(&mut self, live_key: impl Fn(u32) -> Option<Key>) {
        let kept = self.retain_live(&live_key, |_, item, key| lazy_rank(key.k1, item));
        // The positions marked by `retain_live` are not used in lazy mode.
        for &rank in &self.ranks[..kept] {
            if let Some(p) = self.position.get_mut(of_lazy_rank(rank).1 as usize) {
                *p = ABSENT;
            }
        }
        // Floyd's heapify in lazy order: one sift-down per inner node.
        for start in (0..kept.div_ceil(ARITY)).rev() {
            self.lazy_sift_down(start);
        }
    }

    /// Leaves lazy mode: keeps one entry per item that `live_key` gives a
    /// key, with that key, and restores the indexed heap (positions, D*
    /// Lite order).
    pub fn finish_lazy(&mut self, live_key: impl Fn(u32) -> Option<Key>) {
        self.items.clear();
        let kept = self.retain_live(&live_key, |items, item, key| {
            // Within the capacity reserved in `new`: no reallocation.
            items.push(item);
            key.rank()
        });
        // Floyd's heapify in indexed order (binary): n / 2 sift-downs.
        for at in (0..kept / 2).rev() {
            self.sift_down(at);
        }
    }

    /// Moves the first entry of each item that `live_key` accepts to the
    /// front, ranked by `rank_of(items, item, key)`, marks its position and
    /// truncates the rest; returns how many were kept. One pass: the slot
    /// written is never after the slot read.
    fn retain_live(
        &mut self,
        live_key: &impl Fn(u32) -> Option<Key>,
        mut rank_of: impl FnMut(&mut Vec<u32>, u32, Key) -> u64,
    ) -> usize {
        let mut kept = 0;
        for i in 0..self.ranks.len() {
            let (_, item) = of_lazy_rank(self.ranks[i]);
            let unseen = self.position.get(item as usize).is_some_and(|&p| p == ABSENT);
            if let Some(key) = live_key(item).filter(|_| unseen) {
                self.position[item as usize] = kept as u32;
                self.ranks[kept] = rank_of(&mut self.items, item, key);
                kept += 1;
            }
        }
        self.ranks.truncate(kept);
        kept
    }

    /// Sifts the lazy entry at the hole `at` down to its place; each step
    /// multiplies `at` by at least 4.
    fn lazy_sift_down(&mut self, mut at: usize) {
        let moving = self.ranks[at];
        let len = self.ranks.len();
        loop {
            let first = ARITY * at + 1;
            if first >= len {
                break;
            }
            let child = first + least_child(&self.ranks[first..(first + ARITY).min(len)]);
            if self.ranks[child] < moving {
                self.ranks[at] = self.ranks[child];
                at = child;
            } else {
                break;
            }
        }
        self.ranks[at] = moving;
    }
}

/// Children per node: a node's four children are 32 bytes, read together,
/// and the heap is half as deep as a binary one.
const ARITY: usize = 4;

/// The position of the least of a node's children (one to four entries,
/// distinct). Four, the common case, by arithmetic (no branch); fewer, on
/// the last level, by a scan.
#[inline]
fn least_child(children: &[u64]) -> usize {
    if let &[a, b, x, y] = children {
        let low = usize::from(b < a);
        let high = 2 + usize::from(y < x);
        return if x.min(y) < a.min(b) { high } else { low };
    }
    let mut least = 0;
    for (k, &r) in children.iter().enumerate().skip(1) {
        least = if r < children[least] { k } else { least };
    }
    least
}
