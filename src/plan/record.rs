//! [`EdgeRecord`], the 4 bytes an edge keeps (issue 8, `plan::table`): the
//! destination pitch as a 16-bit code over `[-max_pitch, max_pitch]`,
//! `|roll|` as a 15-bit code over `[0, max_roll]`, and the signed-mode bit
//! of MODEL.md section 3; or, for the sand's prediction, the edge's whole
//! cost per metre as an f32.

/// Largest pitch code: codes `0..=65535` cover `[-max_pitch, max_pitch]`.
pub const PITCH_CODE_MAX: u32 = 0xFFFF;
/// Largest `|roll|` code (`0x7FFF` is reserved for "no edge").
pub const ROLL_CODE_MAX: u32 = 0x7FFE;

/// One edge: quantized destination pose and the signed-mode bit, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeRecord(u32);

impl EdgeRecord {
    /// The edge does not exist (invalid pose, beyond the limits, off the map).
    pub const NONE: Self = Self(u32::MAX);

    /// Whether the edge exists.
    #[inline]
    pub fn exists(self) -> bool {
        self != Self::NONE
    }

    /// The packed record.
    #[inline]
    pub fn bits(self) -> u32 {
        self.0
    }

    /// The pack of a 16-bit pitch code, a `|roll|` code and the
    /// signed-mode bit.
    #[inline]
    pub(super) fn pack(low: u32, roll: u32, climbing: bool) -> Self {
        Self(low | roll << 16 | u32::from(climbing) << 31)
    }

    /// The record of a sand edge: its cost per metre (finite, > 0: never
    /// the bits of [`NONE`](Self::NONE)).
    #[inline]
    pub(super) fn carrying_cost(per_metre: f32) -> Self {
        Self(per_metre.to_bits())
    }

    /// The cost per metre a sand record carries.
    #[inline]
    pub(super) fn carried_cost(self) -> f32 {
        f32::from_bits(self.0)
    }

    /// The record of raw bits (tests).
    #[cfg(test)]
    pub(super) fn from_bits(bits: u32) -> Self {
        Self(bits)
    }

    /// The 16-bit pitch code (not of a sand record, which carries a cost).
    #[inline]
    pub(super) fn pitch_code(self) -> u32 {
        self.0 & PITCH_CODE_MAX
    }

    /// The `|roll|` code.
    #[inline]
    pub(super) fn roll_code(self) -> u32 {
        (self.0 >> 16) & 0x7FFF
    }

    /// The climbed inclination does not decrease (MODEL.md section 3).
    #[inline]
    pub fn climbing(self) -> bool {
        self.0 >> 31 != 0
    }
}
