//! Sequence numbers per publisher: a few publishers share a stream, and
//! each counts its own.

/// Last sequence numbers per publisher (a few publishers share a stream).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SeqTable {
    slots: [(u128, u64, u64); 4],
    used: u64,
}

impl SeqTable {
    /// Sequence number last accepted from `origin`.
    pub(super) fn last(&self, origin: u128) -> Option<u64> {
        self.slots.iter().find(|s| s.0 == origin && s.2 > 0).map(|s| s.1)
    }

    /// Notes `seq` as the last accepted from `origin` (the least recently
    /// used slot makes room for a new publisher).
    pub(super) fn set(&mut self, origin: u128, seq: u64) {
        self.used += 1;
        let slot = match self.slots.iter().position(|s| s.0 == origin && s.2 > 0) {
            Some(i) => i,
            // Replace the least recently used slot.
            None => (0..self.slots.len())
                .min_by_key(|&i| self.slots[i].2)
                .unwrap_or(0),
        };
        self.slots[slot] = (origin, seq, self.used);
    }
}
