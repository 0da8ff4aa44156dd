//! The records of the sand's prediction ([`SlipPrediction::Sand`], the
//! default cost, issue 21): the slip-and-rate term computed from the
//! curves' slips read at the two ends' 16-bit pitch codes, so that an edge
//! is priced by table lookups instead of six sigmoids at the exact poses.
//!
//! The term is a function of the steady slips `s0` at both ends and of the
//! bracketing curves' slips at the destination (MODEL.md section 8). Each
//! is read from the single-curve sets of the table (linear between nodes
//! 16 codes apart, clamped after the interpolation) at the end's pitch
//! code, not at the exact pitch. The record is then a function of the two
//! pitch codes and the length alone, and a pose estimate decides it
//! exactly wherever its error bound decides both codes, as
//! [`CostTable::encode_within`] does for the paper's records. A source
//! pose beyond `max_pitch` (only the destination is bound by the limits)
//! has no code: its steady slip is then computed exactly.

use super::{CostTable, TERM_MAX};
use crate::model::cost::Traversability;
use crate::model::pose::Pose;
use crate::model::sand::{quasi_static_with, slip_by_rate};
use crate::plan::EdgeRecord;
use crate::plan::rounding::round_up_f32;

/// Bound on `|term from the codes - exact term|` per metre, relative to the
/// edge's per-metre cost `w_d + term`. The pitch code and the table's
/// interpolation move each curve's slip by up to the table's bound (2.5e-5,
/// [`SLIP_TERM_BOUND`](super::SLIP_TERM_BOUND)), so `s0` at both ends, so
/// the imposed rate; the slip follows the rate by the slope between the
/// bracketing curves (steepest between the curves of +-0.01 /s), and the
/// time objective multiplies by `g'(s) = 1 / (1 - s)^2`. The tests of
/// `table.rs` measure it over 200,000 random edges: at most 2.4e-4 for the
/// default profile, 3.7e-4 for the paper's rover per second with a rate
/// term. The f32 rounding of the carried cost
/// ([`CostTable::carried_cost_step`]) comes on top.
pub const SAND_TERM_BOUND: f64 = 5e-4;

/// Where a sand edge's source slips are read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum SourcePitch {
    /// At a pitch code's pitch, from the table.
    Code(u32),
    /// Beyond the codes' range: at the exact pitch, from the curves.
    Exact(f64),
}

impl CostTable {
    /// The slip of the curve at `position` of the rate order at `code`'s pitch.
    #[inline]
    fn slip_by_code(&self, code: u32, position: usize) -> f64 {
        // A position beyond the set cannot be asked for (`quasi_static_with`
        // reads the set's own positions); the conservative value stands in.
        self.rate_order
            .get(position)
            .map_or(1.0, |&set| f64::from(self.interpolate(set as usize, code)))
    }

    /// The source of a sand edge: its pitch code where the pitch has one,
    /// the exact pitch beyond `max_pitch` (a source is not bound by the limits).
    #[inline]
    pub(super) fn source_of(&self, pitch_from_rad: f64) -> SourcePitch {
        if pitch_from_rad.abs() <= self.max_pitch_rad {
            SourcePitch::Code(self.pitch_code(pitch_from_rad))
        } else {
            SourcePitch::Exact(pitch_from_rad)
        }
    }

    /// The slip of the curve at `position` of the rate order at a source.
    #[inline]
    fn source_slip(&self, t: &Traversability, source: SourcePitch, position: usize) -> f64 {
        match source {
            SourcePitch::Code(code) => self.slip_by_code(code, position),
            SourcePitch::Exact(pitch) => slip_by_rate(t.curves(), t.rover(), position, pitch),
        }
    }

    /// The sand's slip-and-rate term per metre of an edge of `length_m` into
    /// `code_to`'s pitch from `source`: [`Traversability::sand_term_with`]
    /// on the codes' slips.
    #[inline]
    pub(super) fn term_by_code(
        &self,
        t: &Traversability,
        source: SourcePitch,
        code_to: u32,
        length_m: f64,
    ) -> f64 {
        let from = |p| self.source_slip(t, source, p);
        let s0_from = quasi_static_with(t.curves(), 0.0, from);
        t.sand_term_with(Some(s0_from), length_m, |p| self.slip_by_code(code_to, p), from)
    }

    /// The record of an existing sand edge ([`records_carry_slip`](Self::records_carry_slip))
    /// of `length_m` from the source pitch `pitch_from_rad` to `pose_to`
    /// (within the limits): the slip-and-rate term read at the two pitch
    /// codes, within [`SAND_TERM_BOUND`] of [`Traversability::sand_term`] at
    /// the exact pitches.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostModel, Pose};
    /// use slipnav::plan::{CostTable, SAND_TERM_BOUND};
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    /// assert!(table.records_carry_slip());
    /// let to = Pose { roll_rad: 0.02, pitch_rad: -0.08 };
    /// let record = table.sand_record(&t, -0.06, to, 0.1);
    /// // The cost per metre is w_d + the term + the roll term, within the bound.
    /// let exact = t.sand_term(Some(-0.06), to.pitch_rad, 0.1);
    /// let c = t.cost();
    /// let roll = c.roll_scale * (1.0 - c.w_slip) * to.roll_rad / c.max_roll_rad;
    /// let per_metre = c.w_distance + exact + roll;
    /// let got = f64::from(table.cost(record, 0, None)) / 0.1;
    /// assert!((got - per_metre).abs() <= (SAND_TERM_BOUND + table.carried_cost_step()) * per_metre);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn sand_record(
        &self,
        t: &Traversability,
        pitch_from_rad: f64,
        pose_to: Pose,
        length_m: f64,
    ) -> EdgeRecord {
        let source = self.source_of(pitch_from_rad);
        let term = self.term_by_code(t, source, self.pitch_code(pose_to.pitch_rad), length_m);
        self.encode_term(pose_to, term)
    }

    /// [`sand_record`](Self::sand_record) of every pair of poses within the
    /// error bounds given (the destination's pitch and `|roll|`, the
    /// source's pitch), if they all have the same one; `None` when a box
    /// straddles a code boundary or leaves the codes' range.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostModel, Pose};
    /// use slipnav::plan::CostTable;
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    /// let to = Pose { roll_rad: 0.01, pitch_rad: -0.05 };
    /// // Boxes far inside one code: the record of the box's centre.
    /// let decided = table.sand_record_within(&t, (-0.03, 1e-9), to, (1e-9, 1e-9), 0.1);
    /// assert_eq!(decided, Some(table.sand_record(&t, -0.03, to, 0.1)));
    /// // A box wider than a code step is not decided.
    /// assert_eq!(table.sand_record_within(&t, (-0.03, 1e-3), to, (1e-9, 1e-9), 0.1), None);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn sand_record_within(
        &self,
        t: &Traversability,
        (pitch_from_rad, from_err): (f64, f64),
        pose_to: Pose,
        (pitch_err, roll_err): (f64, f64),
        length_m: f64,
    ) -> Option<EdgeRecord> {
        let code_to = self.pitch_code_within(pose_to.pitch_rad, pitch_err)?;
        let code_from = self.pitch_code_within(pitch_from_rad, from_err)?;
        let roll = pose_to.roll_rad.abs();
        let roll_low = self.roll_code((roll - roll_err).max(0.0));
        if roll_low != self.roll_code(roll + roll_err) {
            return None;
        }
        let term = self.term_by_code(t, SourcePitch::Code(code_from), code_to, length_m);
        Some(self.carrying(term, roll_low))
    }

    /// The code of every pitch within `err` of `pitch_rad`, if they all lie
    /// in `[-max_pitch, max_pitch]` and share one (`pitch_code` is monotone).
    #[inline]
    fn pitch_code_within(&self, pitch_rad: f64, err: f64) -> Option<u32> {
        let (low, high) = (pitch_rad - err, pitch_rad + err);
        let inside = low >= -self.max_pitch_rad && high <= self.max_pitch_rad;
        let code = self.pitch_code(low);
        (inside && code == self.pitch_code(high)).then_some(code)
    }

    /// The record of an existing edge whose slip-and-rate term `term`
    /// (per metre, >= 0: [`Traversability::sand_term`]) is carried
    /// ([`SlipPrediction::Sand`](crate::model::SlipPrediction::Sand)): the
    /// edge's whole cost per metre, `w_d + term + (1 - W_s) roll_scale |roll| /
    /// N_roll` with `|roll|` at its code, in f64 rounded up to f32
    /// (`term` clamped to `TERM_MAX`). A sand cost does not depend on the
    /// window, so the search multiplies it by the edge's length and is done.
    #[inline]
    pub fn encode_term(&self, pose_to: Pose, term: f64) -> EdgeRecord {
        self.carrying(term, self.roll_code(pose_to.roll_rad.abs()))
    }

    /// The record carrying the per-metre cost of `term` and a `|roll|` code.
    #[inline]
    fn carrying(&self, term: f64, roll_code: u32) -> EdgeRecord {
        let term = if term.is_finite() {
            term.clamp(0.0, TERM_MAX)
        } else {
            TERM_MAX
        };
        let per_metre = self.w_distance + term + self.roll_weight_per_code * f64::from(roll_code);
        EdgeRecord::carrying_cost(round_up_f32(per_metre))
    }

    /// The relative rounding of a carried cost (one f32 step): a carried
    /// cost is at most this far above the per-metre cost it carries.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostModel, Pose};
    /// use slipnav::plan::CostTable;
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    /// let level = Pose { roll_rad: 0.0, pitch_rad: 0.0 };
    /// // No slip term and no roll: the carried cost is w_d, rounded up.
    /// let per_metre = f64::from(table.cost(table.encode_term(level, 0.0), 0, None)) / 0.1;
    /// let w_d = t.cost().w_distance;
    /// assert!(per_metre >= w_d * (1.0 - 1e-6) && per_metre <= w_d * (1.0 + 2.0 * table.carried_cost_step()));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn carried_cost_step(&self) -> f64 {
        f64::from(f32::EPSILON)
    }
}
