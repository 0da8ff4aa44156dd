//! Sequence numbers per publisher: a few publishers share a stream, and
//! each counts its own.

/// Last sequence numbers per publisher (a few publishers share a stream).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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

    /// The table as words (a checkpoint's): per slot the publisher's two
    /// halves, its sequence number and its use count, then the use counter.
    pub(super) fn to_words(self) -> [u64; SEQ_TABLE_WORDS] {
        let mut words = [0u64; SEQ_TABLE_WORDS];
        for (chunk, (origin, seq, used)) in words.chunks_exact_mut(4).zip(self.slots) {
            chunk.copy_from_slice(&[(origin >> 64) as u64, origin as u64, seq, used]);
        }
        words[SEQ_TABLE_WORDS - 1] = self.used;
        words
    }

    /// The table of [`Self::to_words`].
    pub(super) fn from_words(words: &[u64; SEQ_TABLE_WORDS]) -> Self {
        let mut table = Self {
            used: words[SEQ_TABLE_WORDS - 1],
            ..Self::default()
        };
        for (slot, chunk) in table.slots.iter_mut().zip(words.chunks_exact(4)) {
            *slot = (
                u128::from(chunk[0]) << 64 | u128::from(chunk[1]),
                chunk[2],
                chunk[3],
            );
        }
        table
    }
}

/// Words of a [`SeqTable`]: four per slot and the use counter.
pub(super) const SEQ_TABLE_WORDS: usize = 4 * 4 + 1;
