//! The heading-aware search's open-list entry and its order.

use crate::plan::heap::{from_total_order_bits, total_order_bits};
use std::cmp::Ordering;

/// Open-list entry: smallest `f` first, then the larger `g` (deeper), then
/// the smaller state, for a deterministic order. `f` and `g` are kept as
/// their bits in `f32::total_cmp`'s order (`g`'s inverted), so that a
/// comparison is one integer comparison, as in the grid search's heap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Open {
    f: u32,
    g_inverted: u32,
    pub(super) state: u32,
}

impl Open {
    #[inline]
    pub(super) fn new(f: f32, g: f32, state: u32) -> Self {
        Self {
            f: total_order_bits(f),
            g_inverted: !total_order_bits(g),
            state,
        }
    }

    /// The entry's `g`, bit for bit.
    #[inline]
    pub(super) fn g(&self) -> f32 {
        from_total_order_bits(!self.g_inverted)
    }

    /// Smaller is popped first.
    #[inline]
    fn order(&self) -> u128 {
        (u128::from(self.f) << 64) | (u128::from(self.g_inverted) << 32) | u128::from(self.state)
    }
}

impl Ord for Open {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        // `BinaryHeap` pops the greatest: the smallest order.
        other.order().cmp(&self.order())
    }
}

impl PartialOrd for Open {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
