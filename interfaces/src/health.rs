//! `health/<role>`: every role's heartbeat and its rejection counters.

use crate::{MAX_REJECT_REASONS, Stamp};
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `Heartbeat::role` values (`ROLE_*`); each role's heartbeats go on the
/// service `health/<name>` ([`ROLE_NAMES`], `SERVICE_HEALTH_*`).
/// `health/map-producer`:
pub const ROLE_MAP_PRODUCER: u32 = 0;
/// `health/planner`:
pub const ROLE_PLANNER: u32 = 1;
/// `health/estimator`:
pub const ROLE_ESTIMATOR: u32 = 2;
/// `health/sim-rover`:
pub const ROLE_SIM_ROVER: u32 = 3;
/// `health/launcher`: kept for the launcher of `slipnav run`, which sends
/// no heartbeat in this version:
pub const ROLE_LAUNCHER: u32 = 4;

/// The name of each role, by `ROLE_*` value: its health service is
/// `health/<name>` under the prefix, and its subcommand is `slipnav <name>`
/// (the launcher's is `run`).
pub const ROLE_NAMES: [&str; 5] = ["map-producer", "planner", "estimator", "sim-rover", "launcher"];

/// Reasons an input is rejected; index into `Heartbeat::rejected`.
/// A map header whose counts do not match its slice.
pub const REJECT_MAP_SLICE_MISMATCH: usize = 0;
/// A patch that does not lie inside the map.
pub const REJECT_MAP_PATCH_OUTSIDE: usize = 1;
/// Map dimensions other than the planner's grid.
pub const REJECT_MAP_DIMENSIONS: usize = 2;
/// A resolution that is not finite and positive, or not the planner's.
pub const REJECT_MAP_RESOLUTION: usize = 3;
/// An infinite elevation (NaN is no-data and allowed).
pub const REJECT_MAP_NON_FINITE: usize = 4;
/// The checksum does not match the payload.
pub const REJECT_MAP_CHECKSUM: usize = 5;
/// A sequence number not above the last one.
pub const REJECT_SEQ_REGRESSION: usize = 6;
/// Sequence numbers skipped (counted, the message itself is applied).
pub const REJECT_SEQ_GAP: usize = 7;
/// A timestamp older than the staleness deadline.
pub const REJECT_STAMP_TOO_OLD: usize = 8;
/// A timestamp in the future.
pub const REJECT_STAMP_IN_FUTURE: usize = 9;
/// Another wire version.
pub const REJECT_WIRE_VERSION: usize = 10;
/// Telemetry with NaN, out-of-range or non-positive wheel speeds.
pub const REJECT_TELEMETRY_INVALID: usize = 11;
/// An estimate with NaN or out-of-range values.
pub const REJECT_ESTIMATE_INVALID: usize = 12;
/// A goal with a non-finite position.
pub const REJECT_GOAL_INVALID: usize = 13;
/// Sim time going backwards.
pub const REJECT_TIME_BACKWARDS: usize = 14;
/// Values frozen over many samples.
pub const REJECT_FROZEN: usize = 15;
/// A goal outside the map.
pub const REJECT_GOAL_OUTSIDE: usize = 16;
/// A goal on a cell no move enters within the pose limits.
pub const REJECT_GOAL_UNTRAVERSABLE: usize = 17;

/// `slipnav/health/<role>`: a role's heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.Heartbeat.v5")]
pub struct Heartbeat {
    pub stamp: Stamp,
    /// A `ROLE_*` value.
    pub role: u32,
    /// Role-specific mode bits (for the planner: `PLAN_*` of its last plan).
    pub mode: u32,
    /// Process id of the role.
    pub pid: u32,
    /// Valid entries of `rejected`; clamped to [`MAX_REJECT_REASONS`] on read.
    pub reason_count: u32,
    /// Duration of the last and the longest work cycle, ns.
    pub cycle_last_ns: u64,
    pub cycle_max_ns: u64,
    /// Cycles that overran the role's deadline.
    pub deadline_misses: u64,
    /// Messages handled since start.
    pub messages_in: u64,
    pub messages_out: u64,
    /// Rejected inputs by `REJECT_*` reason.
    pub rejected: [u64; MAX_REJECT_REASONS],
}

impl Heartbeat {
    /// The valid rejection counters (`reason_count` clamped to the array).
    ///
    /// ```rust
    /// use slipnav_interfaces::{Heartbeat, MAX_REJECT_REASONS, REJECT_MAP_CHECKSUM};
    ///
    /// let mut beat = Heartbeat { reason_count: 18, ..Heartbeat::default() };
    /// beat.rejected[REJECT_MAP_CHECKSUM] = 3;
    /// assert_eq!(beat.rejected_counts().len(), 18);
    /// assert_eq!(beat.rejected_counts()[REJECT_MAP_CHECKSUM], 3);
    /// beat.reason_count = u32::MAX;
    /// assert_eq!(beat.rejected_counts().len(), MAX_REJECT_REASONS);
    /// ```
    pub fn rejected_counts(&self) -> &[u64] {
        let n = (self.reason_count as usize).min(MAX_REJECT_REASONS);
        &self.rejected[..n]
    }
}
