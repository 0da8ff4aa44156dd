//! [`Qos`]: one quality of service per stream, so that every participant
//! opens a stream the same way; the numbers are the interfaces'
//! `QOS_<STREAM>_*` (`slipnav.h` `SLIPNAV_QOS_*`).

/// Quality of service of one stream, the same for every participant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Samples a late subscriber receives on connecting.
    pub history: usize,
    /// Samples a subscriber holds before the oldest is overwritten.
    pub buffer: usize,
    /// Publishers the service admits (room for a restarted or injecting peer).
    pub max_publishers: usize,
    /// Subscribers the service admits.
    pub max_subscribers: usize,
}

/// Maps: one full map plus patches queue up while the planner replans; a
/// subscriber that loses one asks for a full map again (`EVENT_RESYNC_REQUEST`).
pub const MAP_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_MAP_HISTORY,
    buffer: slipnav_interfaces::QOS_MAP_BUFFER,
    max_publishers: slipnav_interfaces::QOS_MAP_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_MAP_MAX_SUBSCRIBERS,
};
/// Rover state at 10 Hz sim time, up to a few kHz wall time with `--speed-up`.
pub const STATE_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_STATE_HISTORY,
    buffer: slipnav_interfaces::QOS_STATE_BUFFER,
    max_publishers: slipnav_interfaces::QOS_STATE_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_STATE_MAX_SUBSCRIBERS,
};
/// Wheel telemetry, same rates as the state.
pub const WHEELS_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_WHEELS_HISTORY,
    buffer: slipnav_interfaces::QOS_WHEELS_BUFFER,
    max_publishers: slipnav_interfaces::QOS_WHEELS_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_WHEELS_MAX_SUBSCRIBERS,
};
/// Slip estimates, one per telemetry sample.
pub const ESTIMATE_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_ESTIMATE_HISTORY,
    buffer: slipnav_interfaces::QOS_ESTIMATE_BUFFER,
    max_publishers: slipnav_interfaces::QOS_ESTIMATE_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_ESTIMATE_MAX_SUBSCRIBERS,
};
/// Goals: rare; the newest counts.
pub const GOAL_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_GOAL_HISTORY,
    buffer: slipnav_interfaces::QOS_GOAL_BUFFER,
    max_publishers: slipnav_interfaces::QOS_GOAL_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_GOAL_MAX_SUBSCRIBERS,
};
/// Plans: a late subscriber gets the current one at once.
pub const PLAN_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_PLAN_HISTORY,
    buffer: slipnav_interfaces::QOS_PLAN_BUFFER,
    max_publishers: slipnav_interfaces::QOS_PLAN_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_PLAN_MAX_SUBSCRIBERS,
};
/// Heartbeats at a few Hz per role.
pub const HEALTH_QOS: Qos = Qos {
    history: slipnav_interfaces::QOS_HEALTH_HISTORY,
    buffer: slipnav_interfaces::QOS_HEALTH_BUFFER,
    max_publishers: slipnav_interfaces::QOS_HEALTH_MAX_PUBLISHERS,
    max_subscribers: slipnav_interfaces::QOS_HEALTH_MAX_SUBSCRIBERS,
};

/// Slice length a plan publisher starts with (it grows for longer paths).
pub const PLAN_INITIAL_WAYPOINTS: usize = 4096;
