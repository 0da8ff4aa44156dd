//! Quality of service of every service, the same for every participant.

// Each group's first constant carries the group's comment in the C header.

/// Quality of service of every stream, the same for every participant
/// (`QOS_<STREAM>_*`, one group per service below):
/// - `HISTORY`: samples each publisher keeps for subscribers that connect
///   later. In iceoryx2 0.10 a late subscriber gets them only when the
///   publisher next sends or calls `update_connections`, not on
///   connecting; a peer that needs the current state at once asks for it
///   (the map's [`EVENT_RESYNC_REQUEST`]) or waits for the next sample.
/// - `BUFFER`: samples a subscriber holds before the oldest is overwritten
///   (safe overflow on).
/// - `MAX_PUBLISHERS`, `MAX_SUBSCRIBERS`: the ports the service admits.
///
/// A peer that creates a service first must create it with at least
/// these; each stream's event service (same name) admits
/// [`QOS_EVENT_MAX_NOTIFIERS`] notifiers and [`QOS_EVENT_MAX_LISTENERS`]
/// listeners. Every other setting is iceoryx2's default.
///
/// Service `terrain/map` ([`service::TERRAIN_MAP`]):
pub const QOS_MAP_HISTORY: usize = 1;
pub const QOS_MAP_BUFFER: usize = 8;
pub const QOS_MAP_MAX_PUBLISHERS: usize = 2;
pub const QOS_MAP_MAX_SUBSCRIBERS: usize = 4;
/// Service `rover/state` ([`service::ROVER_STATE`]):
pub const QOS_STATE_HISTORY: usize = 1;
pub const QOS_STATE_BUFFER: usize = 64;
pub const QOS_STATE_MAX_PUBLISHERS: usize = 2;
pub const QOS_STATE_MAX_SUBSCRIBERS: usize = 8;
/// Service `rover/wheels` ([`service::ROVER_WHEELS`]):
pub const QOS_WHEELS_HISTORY: usize = 0;
pub const QOS_WHEELS_BUFFER: usize = 64;
pub const QOS_WHEELS_MAX_PUBLISHERS: usize = 2;
pub const QOS_WHEELS_MAX_SUBSCRIBERS: usize = 4;
/// Service `slip/estimate` ([`service::SLIP_ESTIMATE`]):
pub const QOS_ESTIMATE_HISTORY: usize = 1;
pub const QOS_ESTIMATE_BUFFER: usize = 64;
pub const QOS_ESTIMATE_MAX_PUBLISHERS: usize = 2;
pub const QOS_ESTIMATE_MAX_SUBSCRIBERS: usize = 4;
/// Service `planner/goal` ([`service::PLANNER_GOAL`]):
pub const QOS_GOAL_HISTORY: usize = 1;
pub const QOS_GOAL_BUFFER: usize = 4;
pub const QOS_GOAL_MAX_PUBLISHERS: usize = 4;
pub const QOS_GOAL_MAX_SUBSCRIBERS: usize = 4;
/// Service `planner/plan` ([`service::PLANNER_PLAN`]):
pub const QOS_PLAN_HISTORY: usize = 1;
pub const QOS_PLAN_BUFFER: usize = 8;
pub const QOS_PLAN_MAX_PUBLISHERS: usize = 2;
pub const QOS_PLAN_MAX_SUBSCRIBERS: usize = 6;
/// Every service `health/<role>` ([`service::HEALTH_PREFIX`] and a name of
/// [`ROLE_NAMES`]):
pub const QOS_HEALTH_HISTORY: usize = 1;
pub const QOS_HEALTH_BUFFER: usize = 16;
pub const QOS_HEALTH_MAX_PUBLISHERS: usize = 2;
pub const QOS_HEALTH_MAX_SUBSCRIBERS: usize = 6;
/// The event service of every stream above (the stream's name):
pub const QOS_EVENT_MAX_NOTIFIERS: usize = 16;
pub const QOS_EVENT_MAX_LISTENERS: usize = 16;

// For the doc links, whose text the C header copies.
#[cfg(doc)]
use crate::{EVENT_RESYNC_REQUEST, ROLE_NAMES, service};
