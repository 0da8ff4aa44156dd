//! A fixed-capacity indexed binary min-heap with decrease-key, increase-key
//! and remove, for the incremental planner's open list (ARCHITECTURE.md,
//! "Capacity in the type, failure in the return value").
//!
//! Every slot is allocated in [`IndexedHeap::new`]; no operation allocates.
//! Each item (a cell index `< capacity`) is in the heap at most once, so a
//! heap sized for every cell can never be full; `insert` still hands the
//! item back as [`HeapFull`] rather than grow, as heapless' `push` does.
//!
//! Keys are the D* Lite pair `[k1, k2]` compared lexicographically with
//! `f32::total_cmp`, then by item for a deterministic order on ties.

use std::cmp::Ordering;
use thiserror::Error;

/// Sentinel position: the item is not in the heap.
const ABSENT: u32 = u32::MAX;

/// A D* Lite priority `[k1, k2]`, smallest first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    pub k1: f32,
    pub k2: f32,
}

impl Key {
    /// Lexicographic order on `(k1, k2)`.
    #[inline]
    pub fn cmp_key(&self, other: &Self) -> Ordering {
        self.k1
            .total_cmp(&other.k1)
            .then_with(|| self.k2.total_cmp(&other.k2))
    }

    /// `self < other` lexicographically.
    #[inline]
    pub fn less(&self, other: &Self) -> bool {
        self.cmp_key(other) == Ordering::Less
    }
}

/// One heap slot: 12 bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    key: Key,
    item: u32,
}

/// `f32::total_cmp`'s order as an unsigned integer's: negative values'
/// bits reversed, the sign bit set on the rest.
#[inline]
fn total_order_bits(x: f32) -> u32 {
    let bits = x.to_bits();
    bits ^ ((((bits as i32) >> 31) as u32) | 0x8000_0000)
}

impl Entry {
    /// `(k1, k2, item)` as one integer, ordered as `cmp_key` then item:
    /// one comparison without branches instead of a chain of three.
    #[inline]
    fn rank(&self) -> u128 {
        (u128::from(total_order_bits(self.key.k1)) << 64)
            | (u128::from(total_order_bits(self.key.k2)) << 32)
            | u128::from(self.item)
    }

    #[inline]
    fn before(&self, other: &Self) -> bool {
        self.rank() < other.rank()
    }
}

/// The heap is full (or the item is out of range): the item comes back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("open list full at {capacity} entries (item {item} refused)")]
pub struct HeapFull {
    /// The item that was refused.
    pub item: u32,
    /// Entries the heap holds at most.
    pub capacity: usize,
}

/// Indexed binary min-heap over items `0..capacity`.
#[derive(Debug)]
pub struct IndexedHeap {
    entries: Vec<Entry>,
    /// `position[item]`: slot of `item` in `entries`, or `ABSENT`.
    position: Vec<u32>,
}

impl IndexedHeap {
    /// Bytes [`IndexedHeap::new`] reserves for `capacity` items.
    pub const fn bytes_for(capacity: usize) -> usize {
        capacity * (size_of::<Entry>() + size_of::<u32>())
    }

    /// Reserves room for `capacity` items (capacity must fit `u32`).
    pub fn new(capacity: usize) -> Self {
        Self {
            entries: Vec::with_capacity(capacity),
            position: vec![ABSENT; capacity],
        }
    }

    pub fn capacity(&self) -> usize {
        self.position.len()
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Bytes actually reserved (capacity of both arrays).
    pub fn reserved_bytes(&self) -> usize {
        self.entries.capacity() * size_of::<Entry>() + self.position.capacity() * size_of::<u32>()
    }

    #[cfg(test)]
    pub fn contains(&self, item: u32) -> bool {
        self.position.get(item as usize).is_some_and(|&p| p != ABSENT)
    }

    /// Smallest key and its item.
    #[inline]
    pub fn top(&self) -> Option<(Key, u32)> {
        self.entries.first().map(|e| (e.key, e.item))
    }

    /// Empties the heap in `O(len)` without releasing memory.
    pub fn clear(&mut self) {
        // One reset per entry present.
        for e in &self.entries {
            if let Some(p) = self.position.get_mut(e.item as usize) {
                *p = ABSENT;
            }
        }
        self.entries.clear();
    }

    /// Inserts `item`, or updates its key if already present.
    pub fn insert_or_update(&mut self, item: u32, key: Key) -> Result<(), HeapFull> {
        let capacity = self.capacity();
        let Some(&slot) = self.position.get(item as usize) else {
            return Err(HeapFull { item, capacity });
        };
        if slot != ABSENT {
            self.update(slot as usize, key);
            return Ok(());
        }
        if self.entries.len() >= capacity {
            return Err(HeapFull { item, capacity });
        }
        let at = self.entries.len();
        // Within the capacity reserved in `new`: no reallocation.
        self.entries.push(Entry { key, item });
        self.position[item as usize] = at as u32;
        self.sift_up(at);
        Ok(())
    }

    /// Removes `item` if present.
    pub fn remove(&mut self, item: u32) {
        let Some(&slot) = self.position.get(item as usize) else {
            return;
        };
        if slot == ABSENT {
            return;
        }
        let slot = slot as usize;
        self.position[item as usize] = ABSENT;
        let Some(last) = self.entries.pop() else {
            return;
        };
        if slot < self.entries.len() {
            self.entries[slot] = last;
            self.position[last.item as usize] = slot as u32;
            self.sift_up(slot);
            let now = self.position[last.item as usize] as usize;
            self.sift_down(now);
        }
    }

    /// Removes and returns the smallest entry.
    #[cfg(test)]
    pub fn pop(&mut self) -> Option<(Key, u32)> {
        let (key, item) = self.top()?;
        self.remove(item);
        Some((key, item))
    }

    fn update(&mut self, slot: usize, key: Key) {
        let old = self.entries[slot].key;
        self.entries[slot].key = key;
        if key.less(&old) {
            self.sift_up(slot);
        } else {
            self.sift_down(slot);
        }
    }

    /// Writes `entry` into `slot` and records where it is.
    #[inline]
    fn place(&mut self, slot: usize, entry: Entry) {
        self.entries[slot] = entry;
        self.position[entry.item as usize] = slot as u32;
    }

    /// Moves the entry at `at` up to its place, shifting parents down into
    /// the hole instead of swapping (one write per level).
    fn sift_up(&mut self, mut at: usize) {
        let moving = self.entries[at];
        // Each step halves `at`: at most log2(capacity) + 1 steps.
        while at > 0 {
            let parent = (at - 1) / 2;
            let above = self.entries[parent];
            if moving.before(&above) {
                self.place(at, above);
                at = parent;
            } else {
                break;
            }
        }
        self.place(at, moving);
    }

    /// Moves the entry at `at` down to its place; the smaller child is
    /// picked by arithmetic (the predictor loses that toss half the time).
    fn sift_down(&mut self, mut at: usize) {
        let moving = self.entries[at];
        let len = self.entries.len();
        // Each step at least doubles `at`: at most log2(len) + 1 steps.
        loop {
            let left = 2 * at + 1;
            if left >= len {
                break;
            }
            let right = left + 1;
            let child = left + usize::from(right < len && self.entries[right].before(&self.entries[left]));
            let below = self.entries[child];
            if below.before(&moving) {
                self.place(at, below);
                at = child;
            } else {
                break;
            }
        }
        self.place(at, moving);
    }
}

/// Lazy mode: the same slots as a plain binary heap without positions,
/// for a fresh search that pushes duplicates instead of updating keys
/// (issue 8: a from-scratch search as cheap as A*'s). Ordered by `k1`,
/// then item, as one 64-bit integer (`k1 >= 0`, so its bits order like
/// its value). Only valid while the indexed heap is empty;
/// [`IndexedHeap::finish_lazy`] turns what is left into an indexed heap.
impl IndexedHeap {
    #[inline]
    fn lazy_rank(e: &Entry) -> u64 {
        (u64::from(e.key.k1.to_bits()) << 32) | u64::from(e.item)
    }

    #[inline]
    fn lazy_before(a: &Entry, b: &Entry) -> bool {
        Self::lazy_rank(a) < Self::lazy_rank(b)
    }

    /// Pushes `item` with `key`; hands it back when every slot is taken.
    #[inline]
    pub fn lazy_push(&mut self, item: u32, key: Key) -> Result<(), HeapFull> {
        if self.entries.len() >= self.position.len() {
            return Err(HeapFull {
                item,
                capacity: self.position.len(),
            });
        }
        let mut at = self.entries.len();
        let new = Entry { key, item };
        // Within the capacity reserved in `new`: no reallocation.
        self.entries.push(new);
        // Hole sift-up: each step halves `at`.
        while at > 0 {
            let parent = (at - 1) / 2;
            if Self::lazy_before(&new, &self.entries[parent]) {
                self.entries[at] = self.entries[parent];
                at = parent;
            } else {
                break;
            }
        }
        self.entries[at] = new;
        Ok(())
    }

    /// Removes and returns the smallest entry in lazy order. The hole at the
    /// root goes down to a leaf along the smaller children (one comparison
    /// per level), then the last entry rises into it from there: the last
    /// entry mostly belongs near the bottom, so this halves the comparisons
    /// of a plain sift-down (Floyd's bottom-up variant, as std's
    /// `BinaryHeap::pop`).
    #[inline]
    pub fn lazy_pop(&mut self) -> Option<(Key, u32)> {
        let top = *self.entries.first()?;
        let Some(last) = self.entries.pop() else {
            return Some((top.key, top.item));
        };
        // A local slice: its length bounds every index below.
        let e = self.entries.as_mut_slice();
        let len = e.len();
        if len == 0 {
            return Some((top.key, top.item));
        }
        let mut at = 0;
        // Each step at least doubles `at`. While both children exist the
        // smaller is picked by arithmetic, not a branch: which child wins
        // is a coin toss the branch predictor loses half the time.
        loop {
            let left = 2 * at + 1;
            let (Some(&l), Some(&r)) = (e.get(left), e.get(left + 1)) else {
                break;
            };
            let child = left + usize::from(Self::lazy_before(&r, &l));
            e[at] = e[child];
            at = child;
        }
        // The last level may hold a lone left child.
        if let Some(&l) = e.get(2 * at + 1) {
            e[at] = l;
            at = 2 * at + 1;
        }
        // Each step halves `at`.
        while at > 0 {
            let parent = (at - 1) / 2;
            let p = e[parent];
            if Self::lazy_before(&last, &p) {
                e[at] = p;
                at = parent;
            } else {
                break;
            }
        }
        e[at] = last;
        Some((top.key, top.item))
    }

    /// Keeps the entries `keep` accepts (once per item, the first kept) and
    /// rebuilds the lazy heap; for a full heap of stale duplicates.
    pub fn lazy_compact(&mut self, mut keep: impl FnMut(u32, Key) -> bool) {
        self.retain_once(&mut keep);
        // The positions marked by `retain_once` are not used in lazy mode.
        for e in &self.entries {
            if let Some(p) = self.position.get_mut(e.item as usize) {
                *p = ABSENT;
            }
        }
        let len = self.entries.len();
        // Floyd's heapify in lazy order: n / 2 sift-downs.
        for start in (0..len / 2).rev() {
            let moving = self.entries[start];
            self.lazy_sift_down(start, moving);
        }
    }

    /// Places `moving` at the hole `at` or below it, in lazy order; each
    /// step at least doubles `at`.
    #[inline]
    fn lazy_sift_down(&mut self, mut at: usize, moving: Entry) {
        let len = self.entries.len();
        loop {
            let left = 2 * at + 1;
            if left >= len {
                break;
            }
            let right = left + 1;
            let child = if right < len && Self::lazy_before(&self.entries[right], &self.entries[left]) {
                right
            } else {
                left
            };
            if Self::lazy_before(&self.entries[child], &moving) {
                self.entries[at] = self.entries[child];
                at = child;
            } else {
                break;
            }
        }
        self.entries[at] = moving;
    }

    /// Keeps the first entry per item that `keep` accepts; marks its position.
    fn retain_once(&mut self, keep: &mut impl FnMut(u32, Key) -> bool) {
        let mut kept = 0;
        // One pass over the entries.
        for i in 0..self.entries.len() {
            let e = self.entries[i];
            let fresh = self.position.get(e.item as usize).is_some_and(|&p| p == ABSENT);
            if fresh && keep(e.item, e.key) {
                self.position[e.item as usize] = kept as u32;
                self.entries[kept] = e;
                kept += 1;
            }
        }
        self.entries.truncate(kept);
    }

    /// Leaves lazy mode: keeps the entries `keep` accepts (once per item)
    /// and restores the indexed heap (positions, D* Lite order).
    pub fn finish_lazy(&mut self, mut keep: impl FnMut(u32, Key) -> bool) {
        self.retain_once(&mut keep);
        // Floyd's heapify in indexed order: n / 2 sift-downs.
        for at in (0..self.entries.len() / 2).rev() {
            self.sift_down(at);
        }
    }
}

#[cfg(test)]
mod tests;
