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
//! `f32::total_cmp`, then by item for a deterministic order on ties. A slot
//! keeps the pair as one integer (`ranks`) beside its item (`items`), so
//! that a comparison is one integer comparison; the lazy mode of a fresh
//! search ([`lazy`]) uses the rank array alone, 8 bytes a slot, as a 4-ary
//! heap.

mod lazy;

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

    /// `(k1, k2)` as one integer that orders as [`cmp_key`](Self::cmp_key).
    #[inline]
    fn rank(&self) -> u64 {
        (u64::from(total_order_bits(self.k1)) << 32) | u64::from(total_order_bits(self.k2))
    }

    /// The key of a [`rank`](Self::rank), bit for bit.
    #[inline]
    fn of_rank(rank: u64) -> Self {
        Self {
            k1: from_total_order_bits((rank >> 32) as u32),
            k2: from_total_order_bits(rank as u32),
        }
    }
}

/// `f32::total_cmp`'s order as an unsigned integer's: negative values'
/// bits reversed, the sign bit set on the rest.
#[inline]
pub(super) fn total_order_bits(x: f32) -> u32 {
    let bits = x.to_bits();
    bits ^ ((((bits as i32) >> 31) as u32) | 0x8000_0000)
}

/// The inverse of [`total_order_bits`].
#[inline]
pub(super) fn from_total_order_bits(ordered: u32) -> f32 {
    let bits = if ordered & 0x8000_0000 != 0 {
        ordered ^ 0x8000_0000
    } else {
        !ordered
    };
    f32::from_bits(bits)
}

/// One slot's contents: the key's rank and the item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Slot {
    rank: u64,
    item: u32,
}

impl Slot {
    /// Before `other` in the indexed order (rank, then item): one integer
    /// comparison, no branch.
    #[inline]
    fn before(&self, other: &Self) -> bool {
        let order = |s: &Self| (u128::from(s.rank) << 32) | u128::from(s.item);
        order(self) < order(other)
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
#[derive(Debug, Default)]
pub struct IndexedHeap {
    /// Per slot, the key's [`Key::rank`] (lazy mode: its own rank, [`lazy`]).
    ranks: Vec<u64>,
    /// Per slot, the item (empty in lazy mode).
    items: Vec<u32>,
    /// `position[item]`: slot of `item`, or `ABSENT`.
    position: Vec<u32>,
}

impl IndexedHeap {
    /// Bytes [`IndexedHeap::new`] reserves for `capacity` items.
    pub const fn bytes_for(capacity: usize) -> usize {
        capacity * (size_of::<u64>() + 2 * size_of::<u32>())
    }

    /// Reserves room for `capacity` items (capacity must fit `u32`).
    pub fn new(capacity: usize) -> Self {
        Self {
            ranks: Vec::with_capacity(capacity),
            items: Vec::with_capacity(capacity),
            position: vec![ABSENT; capacity],
        }
    }

    pub fn capacity(&self) -> usize {
        self.position.len()
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Bytes actually reserved (capacity of the three arrays).
    pub fn reserved_bytes(&self) -> usize {
        self.ranks.capacity() * size_of::<u64>()
            + (self.items.capacity() + self.position.capacity()) * size_of::<u32>()
    }

    #[cfg(test)]
    pub fn contains(&self, item: u32) -> bool {
        self.position.get(item as usize).is_some_and(|&p| p != ABSENT)
    }

    /// Smallest key and its item.
    #[inline]
    pub fn top(&self) -> Option<(Key, u32)> {
        let item = *self.items.first()?;
        Some((Key::of_rank(*self.ranks.first()?), item))
    }

    /// Empties the heap in `O(len)` without releasing memory.
    pub fn clear(&mut self) {
        // One reset per entry present.
        for &item in &self.items {
            if let Some(p) = self.position.get_mut(item as usize) {
                *p = ABSENT;
            }
        }
        self.items.clear();
        self.ranks.clear();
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
        if self.items.len() >= capacity {
            return Err(HeapFull { item, capacity });
        }
        let at = self.items.len();
        // Within the capacity reserved in `new`: no reallocation.
        self.ranks.push(key.rank());
        self.items.push(item);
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
        let (Some(rank), Some(last)) = (self.ranks.pop(), self.items.pop()) else {
            return;
        };
        if slot < self.items.len() {
            self.place(slot, Slot { rank, item: last });
            self.sift_up(slot);
            let now = self.position[last as usize] as usize;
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
        let old = self.ranks[slot];
        let rank = key.rank();
        self.ranks[slot] = rank;
        if rank < old {
            self.sift_up(slot);
        } else {
            self.sift_down(slot);
        }
    }

    #[inline]
    fn slot(&self, at: usize) -> Slot {
        Slot {
            rank: self.ranks[at],
            item: self.items[at],
        }
    }

    /// Writes `slot` into `at` and records where its item is.
    #[inline]
    fn place(&mut self, at: usize, slot: Slot) {
        self.ranks[at] = slot.rank;
        self.items[at] = slot.item;
        self.position[slot.item as usize] = at as u32;
    }

    /// Moves the entry at `at` up to its place, shifting parents down into
    /// the hole instead of swapping (one write per level).
    fn sift_up(&mut self, mut at: usize) {
        let moving = self.slot(at);
        // Each step halves `at`: at most log2(capacity) + 1 steps.
        while at > 0 {
            let parent = (at - 1) / 2;
            let above = self.slot(parent);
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
        let moving = self.slot(at);
        let len = self.items.len();
        // Each step at least doubles `at`: at most log2(len) + 1 steps.
        loop {
            let left = 2 * at + 1;
            if left >= len {
                break;
            }
            let right = left + 1;
            let child = left + usize::from(right < len && self.slot(right).before(&self.slot(left)));
            let below = self.slot(child);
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

#[cfg(test)]
mod tests;
