//! The incremental planner's view of the costs (issue 8): one
//! [`EdgeRecord`] per move (4 bytes: the destination pose, quantized, and
//! the signed-mode bit, `plan::table`), kept at the *destination*: the
//! edge arriving at `t` in direction `dir` is `records[t * 8 + dir]`, so
//! the backward search reads the 8 edges into a vertex from one cache
//! line. Then a 2-bit slip
//! source per cell, so that an edge cost is a table lookup computed where
//! the search needs it (MODEL.md sections 3-4).
//!
//! Sources: code 0 is the mean; codes 1 and 2 name the two curve slots. A
//! curve switch moves the window's cells from one slot to the other one
//! cell at a time, so every cost the search reads is consistent with the
//! cell's current code while the change is applied (D* Lite processes each
//! changed edge against the costs as they then are).

use super::edges::EdgeEvaluator;
use super::grid::DIRECTIONS;
use super::record::EdgeRecord;
use super::table::MEAN_SET;

/// Cells per 64-bit word of source codes.
const CODES_PER_WORD: usize = 32;

/// Records, source codes and the tables that turn them into costs.
#[derive(Debug)]
pub struct EdgeStore {
    pub records: Vec<EdgeRecord>,
    /// 2 bits per cell: 0 = mean, 1 / 2 = curve slot 0 / 1.
    codes: Vec<u64>,
    /// Curve of each slot.
    slots: [usize; 2],
    /// Table set of each code (`MEAN_SET` for 0 and the unused 3).
    code_sets: [u32; 4],
    /// The edge-cost function and its slip tables.
    pub evaluator: EdgeEvaluator,
}

impl EdgeStore {
    /// Bytes for a grid of `cells` (records and codes; the tables apart).
    pub fn bytes_for(cells: usize) -> u64 {
        (cells as u64).saturating_mul((DIRECTIONS * size_of::<EdgeRecord>()) as u64)
            + (cells.div_ceil(CODES_PER_WORD) * size_of::<u64>()) as u64
    }

    pub fn new(cells: usize, evaluator: EdgeEvaluator) -> Self {
        Self {
            records: vec![EdgeRecord::NONE; cells * DIRECTIONS],
            codes: vec![0; cells.div_ceil(CODES_PER_WORD)],
            slots: [0, 0],
            code_sets: [MEAN_SET; 4],
            evaluator,
        }
    }

    /// Every cell back to the mean.
    pub fn clear_codes(&mut self) {
        self.codes.fill(0);
    }

    pub fn reserved_bytes(&self) -> usize {
        self.records.capacity() * size_of::<EdgeRecord>()
            + self.codes.capacity() * size_of::<u64>()
            + self.evaluator.table().reserved_bytes()
    }

    /// Source code of a cell.
    #[inline]
    pub fn code(&self, cell: usize) -> u8 {
        let word = self.codes.get(cell / CODES_PER_WORD).copied().unwrap_or(0);
        ((word >> ((cell % CODES_PER_WORD) * 2)) & 3) as u8
    }

    #[inline]
    pub fn set_code(&mut self, cell: usize, code: u8) {
        if let Some(word) = self.codes.get_mut(cell / CODES_PER_WORD) {
            let shift = (cell % CODES_PER_WORD) * 2;
            *word = (*word & !(3 << shift)) | (u64::from(code & 3) << shift);
        }
    }

    /// The curve a code stands for.
    #[inline]
    pub fn curve_of(&self, code: u8) -> Option<usize> {
        match code {
            1 => Some(self.slots[0]),
            2 => Some(self.slots[1]),
            _ => None,
        }
    }

    /// The code for curve `curve`, given the code the window uses now
    /// (`current`, 0 when none): the same slot when the curve is unchanged,
    /// else the other slot, which no cell uses once a change is applied.
    pub fn code_for(&mut self, curve: usize, current: u8) -> u8 {
        if current != 0 && self.curve_of(current) == Some(curve) {
            return current;
        }
        let code = if current == 1 { 2 } else { 1 };
        self.slots[usize::from(code - 1)] = curve;
        self.code_sets[usize::from(code)] = self.evaluator.table().set_for(Some(curve));
        code
    }

    /// Cost of edge `edge = t * 8 + dir` (arriving at `t`) where `t` has
    /// source code `code` (the searches' innermost call: always inlined).
    #[inline(always)]
    pub fn cost_with(&self, edge: usize, code: u8) -> f32 {
        let record = self.records.get(edge).copied().unwrap_or(EdgeRecord::NONE);
        self.evaluator
            .table()
            .cost_in(record, edge % DIRECTIONS, self.code_sets[usize::from(code & 3)])
    }

    /// Refreshes the code sets after the tables changed (a profile change).
    pub fn refresh_code_sets(&mut self) {
        for code in 1..3u8 {
            self.code_sets[usize::from(code)] = self
                .evaluator
                .table()
                .set_for(Some(self.slots[usize::from(code - 1)]));
        }
    }

    /// Whether edge `edge` exists.
    #[inline]
    pub fn exists(&self, edge: usize) -> bool {
        self.records.get(edge).is_some_and(|r| r.exists())
    }
}

#[cfg(test)]
mod tests;
