//! `planner/goal` and `planner/plan`: goals in, plans (a header and its
//! waypoints) out.

use crate::{MAX_REJECT_REASONS, Stamp};
// For the doc links on `PlanHeader::map_digest`, whose text the C header copies.
#[cfg(doc)]
use crate::map_digest;
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `planner/goal`: where the rover should go, map metres. The planner
/// checks it like a map message (wire version, stamp, sequence per
/// publisher, finite, on the map, a cell some move enters) and names it in
/// every plan by the iceoryx2 id of its publisher and its sequence number,
/// so goals of two publishers never share an identity
/// ([`PlanHeader::goal_publisher_hi`]); a refused goal is echoed with its
/// reason ([`PlanHeader::refused_goal_reason`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.Goal.v5")]
pub struct Goal {
    pub stamp: Stamp,
    pub x_m: f64,
    pub y_m: f64,
}

/// `PlanHeader::status` bits (`PLAN_*`).
/// The waypoints are a path from the rover to the goal.
pub const PLAN_VALID: u32 = 1 << 0;
/// The map is older than its deadline: the path is the last one, republished.
pub const PLAN_STALE: u32 = 1 << 1;
/// No path exists: the rover must hold.
pub const PLAN_NO_PATH: u32 = 1 << 2;
/// The expansion bound was reached: the last valid path stays.
pub const PLAN_BUDGET_EXHAUSTED: u32 = 1 << 3;
/// An input is missing or distrusted (no estimate, model mismatch).
pub const PLAN_DEGRADED: u32 = 1 << 4;
/// The planner has no map or no plan yet.
pub const PLAN_WAITING: u32 = 1 << 5;
/// The map is stale and the rover stands at the edge of the terrain it has
/// observed: hold (no waypoints) until fresh maps come.
pub const PLAN_HOLD: u32 = 1 << 6;
/// The map is stale: the waypoints end at the edge of the observed terrain,
/// short of the goal; the rover follows them and holds at the last one.
pub const PLAN_TRUNCATED: u32 = 1 << 7;

/// `PlanHeader::no_path_reason` values (`NO_PATH_*`), with [`PLAN_NO_PATH`].
/// A path exists (or the plan is not `PLAN_NO_PATH`).
pub const NO_PATH_NONE: u32 = 0;
/// Start and goal are usable, but no path within the pose limits joins
/// them on the planner's current map.
pub const NO_PATH_UNREACHABLE: u32 = 1;
/// The rover's position is off the map.
pub const NO_PATH_START_OFF_MAP: u32 = 2;
/// The goal is off the map.
pub const NO_PATH_GOAL_OFF_MAP: u32 = 3;
/// No move out of the rover's cell is within the pose limits.
pub const NO_PATH_START_UNTRAVERSABLE: u32 = 4;
/// No move into the goal's cell is within the pose limits.
pub const NO_PATH_GOAL_UNTRAVERSABLE: u32 = 5;

/// `PlanHeader::refused_goal_reason` while no goal was refused: no
/// `REJECT_*` reason (each below [`MAX_REJECT_REASONS`]) can take this
/// value, so a refused goal of any sequence number, 0 included, shows.
pub const REFUSED_GOAL_NONE: u32 = u32::MAX;
const _: () = assert!(REFUSED_GOAL_NONE as usize >= MAX_REJECT_REASONS);

/// One waypoint of a plan: a cell centre.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.Waypoint.v5")]
pub struct Waypoint {
    pub x_m: f32,
    pub y_m: f32,
    pub row: u32,
    pub col: u32,
}

/// User header of `planner/plan`: the payload is `waypoint_count`
/// [`Waypoint`]s from the rover's cell to the goal.
// The example stays out of the C header, which gets every `///` line.
#[cfg_attr(
    any(doc, doctest),
    doc = r#"
```rust
use slipnav_interfaces::{PLAN_NO_PATH, PLAN_VALID, NO_PATH_GOAL_OFF_MAP, PlanHeader, SIZE_PLAN_HEADER, Waypoint};

assert_eq!(core::mem::size_of::<PlanHeader>(), SIZE_PLAN_HEADER);
let waypoints = [Waypoint { x_m: 0.05, y_m: 0.05, row: 0, col: 0 }, Waypoint { x_m: 0.15, y_m: 0.05, row: 0, col: 1 }];
let plan = PlanHeader { status: PLAN_VALID, waypoint_count: waypoints.len() as u32, ..PlanHeader::default() };
assert_eq!(plan.waypoint_count as usize, waypoints.len());
// No path: the bit, and the reason beside it.
let refused = PlanHeader { status: PLAN_NO_PATH, no_path_reason: NO_PATH_GOAL_OFF_MAP, ..PlanHeader::default() };
assert!(refused.status & PLAN_VALID == 0 && refused.status & PLAN_NO_PATH != 0);
```"#
)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.PlanHeader.v5")]
pub struct PlanHeader {
    pub stamp: Stamp,
    /// `PLAN_*` bits.
    pub status: u32,
    /// Waypoints in the payload.
    pub waypoint_count: u32,
    pub goal_x_m: f64,
    pub goal_y_m: f64,
    /// Path cost from the rover (MODEL.md section 4) and length, metres.
    pub cost: f64,
    pub length_m: f64,
    /// Expected slip along the path (MODEL.md section 5).
    pub slip_mean: f64,
    pub slip_max: f64,
    pub slip_std: f64,
    /// Sequence numbers of the newest inputs used (0: none).
    pub map_seq: u64,
    pub estimate_seq: u64,
    pub state_seq: u64,
    pub goal_seq: u64,
    /// Publication stamp of the oldest map message first used by this plan
    /// (0: the plan was not triggered by a map message).
    pub trigger_map_ns: u64,
    /// When the planner took that map message in.
    pub trigger_received_ns: u64,
    /// Of the time between publication and take-in, the part the planner
    /// was busy with earlier work (queueing, counted as planner time).
    pub trigger_queued_ns: u64,
    /// Wall time of this planning cycle (take-in to publication), ns.
    pub cycle_ns: u64,
    /// Vertices expanded by the replan.
    pub expansions: u64,
    /// Replans since start.
    pub replan_count: u64,
    /// Curve used inside the transient window; -1 = the mean.
    pub selected_curve: i32,
    /// 0 = proposed cost, 1 = classical (MODEL.md section 4).
    pub cost_model: u32,
    /// With [`PLAN_NO_PATH`]: why (`NO_PATH_*`).
    pub no_path_reason: u32,
    /// The `REJECT_*` reason of the last refused goal, or
    /// [`REFUSED_GOAL_NONE`] while none was refused.
    pub refused_goal_reason: u32,
    /// The goal planned to (`goal_x_m`, `goal_y_m`, `goal_seq`) is named by
    /// the iceoryx2 id of its publisher (`UniquePublisherId`, a u128: high
    /// and low halves; both 0 for the planner's own `--goal`) and its
    /// sequence number, which together never collide between publishers.
    pub goal_publisher_hi: u64,
    pub goal_publisher_lo: u64,
    /// The last refused goal: its publisher, sequence number and position
    /// (all 0 while none was refused; [`PlanHeader::refused_goal_reason`]
    /// tells).
    pub refused_goal_publisher_hi: u64,
    pub refused_goal_publisher_lo: u64,
    pub refused_goal_seq: u64,
    pub refused_goal_x_m: f64,
    pub refused_goal_y_m: f64,
    /// [`map_digest`] of the planner's whole map as it planned: the sum
    /// (mod 2^64) over every cell of the map, `i` its row-major index
    /// (`row * map_cols + col`) and `z` its elevation, of
    /// `cell_digest(i, z)`: with `b` the IEEE 754 bit pattern of `z`
    /// (zero-extended to 64 bits), `x = (i * CELL_DIGEST_MULTIPLIER) ^ b`,
    /// `x = (x ^ (x >> 30)) * CELL_DIGEST_MIX_1`,
    /// `x = (x ^ (x >> 27)) * CELL_DIGEST_MIX_2`, and the digest is
    /// `x ^ (x >> 31)` (all mod 2^64). A peer that sent the map can check
    /// the planner planned on exactly it.
    pub map_digest: u64,
    /// Times the planner recomputed every edge of its map (its first build
    /// included): a map change it could not apply incrementally.
    pub map_rebuilds: u64,
    /// Cells of the planner's map observed in patches (true terrain), which
    /// a full map never overwrites.
    pub observed_cells: u64,
}
