//! What goes into the planner core and what comes out: one input as taken
//! in (the unit of recording and replay) and a plan ready to publish.

use super::goal_in_force::GoalInForce;
use serde::{Deserialize, Serialize};
use slipnav_interfaces::{Goal, MapHeader, PlanHeader, RoverState, SlipEstimate};
use std::borrow::Cow;

/// One input to the planner core, as taken in (the unit of recording and replay).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PlannerInput<'a> {
    /// A map message from publisher `origin`; `queued_ns` of its wait the
    /// planner was busy with earlier work.
    Map {
        /// The publisher's id, for its own sequence numbers.
        origin: u128,
        /// Full map or patch, with its place in the map and checksum.
        header: MapHeader,
        /// The elevations, row-major, `header.rows * header.cols` of them.
        data: Cow<'a, [f32]>,
        /// When the planner took it in, monotonic ns (checked against the stamp).
        received_ns: u64,
        /// Of the wait since publication, the part spent behind earlier work, ns.
        queued_ns: u64,
    },
    /// A rover state: moves the start and the transient window.
    State {
        /// The state as received.
        state: RoverState,
        /// When the planner took it in, monotonic ns.
        received_ns: u64,
    },
    /// A slip estimate: selects the curve used inside the window.
    Estimate {
        /// The publisher's id, for its own sequence numbers.
        origin: u128,
        /// The estimate as received.
        estimate: SlipEstimate,
        /// When the planner took it in, monotonic ns (its freshness counts from here).
        received_ns: u64,
    },
    /// A new goal for the search.
    Goal {
        /// The publisher's id, for its own sequence numbers and the goal's identity.
        origin: u128,
        /// The goal as received.
        goal: Goal,
        /// When the planner took it in, monotonic ns.
        received_ns: u64,
    },
    /// A heartbeat of a peer role.
    PeerAlive {
        /// The peer's `ROLE_*` id (the producer's and estimator's count).
        role: u32,
        /// When the heartbeat was taken in, monotonic ns.
        received_ns: u64,
    },
    /// Apply what came in, check the deadlines, replan or republish.
    Decide {
        /// The planner's clock, monotonic ns, for the deadlines.
        now_ns: u64,
    },
    /// The goal in force of the planner that ran before (its checkpoint),
    /// given to a restarted planner before anything else.
    Resume {
        /// The goal, its publisher and sequence number, and the goal
        /// publishers' last sequence numbers.
        goal: GoalInForce,
    },
}

/// Why a planner could not be built on a full map (reported once, the role waits for another map).
#[derive(Debug, Clone, PartialEq)]
pub struct Unplannable(pub String);

/// A plan ready to publish (the stamp and cycle time are the caller's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOutput {
    /// The plan's header; its waypoints come from [`PlannerCore::waypoint`](super::PlannerCore::waypoint).
    pub header: PlanHeader,
}
