//! Why the planner core refused an input: one [`Rejection`] per
//! `REJECT_*` reason the core gives, with the reason's number on the wire
//! (a heartbeat's `rejected` counters, a plan's `refused_goal_reason`).

use slipnav_interfaces::{
    REJECT_ESTIMATE_INVALID, REJECT_GOAL_INVALID, REJECT_GOAL_OUTSIDE, REJECT_GOAL_UNTRAVERSABLE,
    REJECT_MAP_CHECKSUM, REJECT_MAP_DIMENSIONS, REJECT_MAP_NON_FINITE, REJECT_MAP_PATCH_OUTSIDE,
    REJECT_MAP_RESOLUTION, REJECT_MAP_SLICE_MISMATCH, REJECT_SEQ_GAP, REJECT_SEQ_REGRESSION,
    REJECT_STAMP_IN_FUTURE, REJECT_STAMP_TOO_OLD, REJECT_WIRE_VERSION,
};
use std::fmt;

/// A refused input's reason (a lost patch, [`Rejection::SeqGap`], is
/// counted but applied).
///
/// ```
/// use slipnav::system::planner::Rejection;
///
/// assert_eq!(Rejection::MapChecksum.code(), slipnav_interfaces::REJECT_MAP_CHECKSUM);
/// assert_eq!(Rejection::MapChecksum.to_string(), "map_checksum");
/// assert!(Rejection::ALL.iter().all(|r| Rejection::from_code(r.code()) == Some(*r)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rejection {
    /// The element count does not match the map header, or a full map is not whole.
    MapSliceMismatch,
    /// A patch reaches outside the map.
    MapPatchOutside,
    /// The map's size differs from the planner's grid.
    MapDimensions,
    /// The resolution is not positive and finite, or differs from the grid's.
    MapResolution,
    /// An infinite elevation, or no-data in a patch.
    MapNonFinite,
    /// The checksum does not match the header and elevations.
    MapChecksum,
    /// A sequence number not newer than the publisher's last.
    SeqRegression,
    /// A sequence number that skips some (counted; the input is applied).
    SeqGap,
    /// Stamped longer ago than the input's deadline.
    StampTooOld,
    /// Stamped ahead of the planner's clock beyond the tolerance.
    StampInFuture,
    /// Another wire version.
    WireVersion,
    /// An estimate with an unknown status or curve, or non-finite values.
    EstimateInvalid,
    /// A goal with non-finite coordinates.
    GoalInvalid,
    /// A goal off the map.
    GoalOutside,
    /// A goal on a cell no move enters.
    GoalUntraversable,
}

impl Rejection {
    /// Every reason, in wire order.
    pub const ALL: [Self; 15] = [
        Self::MapSliceMismatch,
        Self::MapPatchOutside,
        Self::MapDimensions,
        Self::MapResolution,
        Self::MapNonFinite,
        Self::MapChecksum,
        Self::SeqRegression,
        Self::SeqGap,
        Self::StampTooOld,
        Self::StampInFuture,
        Self::WireVersion,
        Self::EstimateInvalid,
        Self::GoalInvalid,
        Self::GoalOutside,
        Self::GoalUntraversable,
    ];

    /// The reason's `REJECT_*` number on the wire.
    pub const fn code(self) -> usize {
        match self {
            Self::MapSliceMismatch => REJECT_MAP_SLICE_MISMATCH,
            Self::MapPatchOutside => REJECT_MAP_PATCH_OUTSIDE,
            Self::MapDimensions => REJECT_MAP_DIMENSIONS,
            Self::MapResolution => REJECT_MAP_RESOLUTION,
            Self::MapNonFinite => REJECT_MAP_NON_FINITE,
            Self::MapChecksum => REJECT_MAP_CHECKSUM,
            Self::SeqRegression => REJECT_SEQ_REGRESSION,
            Self::SeqGap => REJECT_SEQ_GAP,
            Self::StampTooOld => REJECT_STAMP_TOO_OLD,
            Self::StampInFuture => REJECT_STAMP_IN_FUTURE,
            Self::WireVersion => REJECT_WIRE_VERSION,
            Self::EstimateInvalid => REJECT_ESTIMATE_INVALID,
            Self::GoalInvalid => REJECT_GOAL_INVALID,
            Self::GoalOutside => REJECT_GOAL_OUTSIDE,
            Self::GoalUntraversable => REJECT_GOAL_UNTRAVERSABLE,
        }
    }

    /// The reason with wire number `code`, if the core gives it.
    pub fn from_code(code: usize) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.code() == code)
    }

    /// The reason's short name, as heartbeats and reports print it
    /// (`nodes::health::REJECT_NAMES`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::MapSliceMismatch => "map_slice_mismatch",
            Self::MapPatchOutside => "map_patch_outside",
            Self::MapDimensions => "map_dimensions",
            Self::MapResolution => "map_resolution",
            Self::MapNonFinite => "map_non_finite",
            Self::MapChecksum => "map_checksum",
            Self::SeqRegression => "seq_regression",
            Self::SeqGap => "seq_gap",
            Self::StampTooOld => "stamp_too_old",
            Self::StampInFuture => "stamp_in_future",
            Self::WireVersion => "wire_version",
            Self::EstimateInvalid => "estimate_invalid",
            Self::GoalInvalid => "goal_invalid",
            Self::GoalOutside => "goal_outside",
            Self::GoalUntraversable => "goal_untraversable",
        }
    }
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
