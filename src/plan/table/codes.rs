//! The codes a record keeps of its destination's pose: a 16-bit pitch
//! code and a 15-bit `|roll|` code, with the exact climbing bit; encoding
//! a pose, a pose within error bounds (a pose estimate), and decoding.

use super::CostTable;
use crate::model::pose::Pose;
use crate::plan::record::{EdgeRecord, PITCH_CODE_MAX, ROLL_CODE_MAX};

impl CostTable {
    /// The record of an existing edge: `pose_to` within the limits (the
    /// caller checks them exactly), `climbing` from the exact poses.
    #[inline]
    pub fn encode(&self, pose_to: Pose, climbing: bool) -> EdgeRecord {
        self.with_roll(self.pitch_code(pose_to.pitch_rad), pose_to, climbing)
    }

    /// The 16-bit code of a pitch (clamped to `[-max_pitch, max_pitch]`).
    #[inline]
    pub(super) fn pitch_code(&self, pitch_rad: f64) -> u32 {
        // Both quotients are >= 0 within the limits: `+ 0.5` then truncation rounds.
        ((pitch_rad + self.max_pitch_rad) / self.pitch_step_rad + 0.5).clamp(0.0, f64::from(PITCH_CODE_MAX))
            as u32
    }

    /// The record of every pose within `pitch_err` of `pose.pitch_rad` and
    /// `roll_err` of `|pose.roll_rad|`, if they all have the same one;
    /// `None` when the box straddles a code boundary. [`encode`](Self::encode)
    /// is monotone in the pitch and in `|roll|`, so equal records at the
    /// box's corners are the record of every pose inside it: with a pose
    /// estimate and its error bound ([`PoseEstimate`](crate::model::PoseEstimate))
    /// this is exactly the record of the pose estimated.
    #[inline]
    pub fn encode_within(
        &self,
        pose: Pose,
        climbing: bool,
        pitch_err: f64,
        roll_err: f64,
    ) -> Option<EdgeRecord> {
        let roll = pose.roll_rad.abs();
        let low = self.encode(
            Pose {
                roll_rad: (roll - roll_err).max(0.0),
                pitch_rad: pose.pitch_rad - pitch_err,
            },
            climbing,
        );
        let high = self.encode(
            Pose {
                roll_rad: roll + roll_err,
                pitch_rad: pose.pitch_rad + pitch_err,
            },
            climbing,
        );
        (low == high).then_some(low)
    }

    #[inline]
    fn with_roll(&self, low: u32, pose_to: Pose, climbing: bool) -> EdgeRecord {
        EdgeRecord::pack(low, self.roll_code(pose_to.roll_rad.abs()), climbing)
    }

    /// The 15-bit code of `|roll|`.
    #[inline]
    pub(super) fn roll_code(&self, roll_abs_rad: f64) -> u32 {
        (roll_abs_rad / self.roll_step_rad + 0.5).clamp(0.0, f64::from(ROLL_CODE_MAX)) as u32
    }

    /// The pose a record stands for (quantized); `None` for a record that
    /// carries its slip instead of the pitch.
    pub fn decode(&self, record: EdgeRecord) -> Option<Pose> {
        (record.exists() && !self.records_carry_slip()).then(|| Pose {
            roll_rad: f64::from(record.roll_code()) * self.roll_step_rad,
            pitch_rad: -self.max_pitch_rad + f64::from(record.pitch_code()) * self.pitch_step_rad,
        })
    }
}
