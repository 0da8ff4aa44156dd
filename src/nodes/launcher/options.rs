//! How a run is launched: the roles in start order, the restart rules and
//! [`LaunchOptions`].

use crate::nodes::ipc::Endpoint;
use std::path::PathBuf;
use std::time::Duration;

/// The four roles, in start order (consumers first, so nothing is missed).
pub const ROLES: [&str; 4] = ["planner", "estimator", "map-producer", "sim-rover"];

/// Restarts of one role in a row, each dying within a second of its start
/// (a crash loop), after which the launcher gives up.
pub const MAX_RESTARTS: u32 = 1000;

/// The first back-off before a dead role starts again.
pub(super) const FIRST_BACKOFF_NS: u64 = 100_000_000;
/// The longest back-off (a role in a crash loop).
pub(super) const MAX_BACKOFF_NS: u64 = 5_000_000_000;
/// A role that ran this long before dying is not in a crash loop.
pub(super) const HEALTHY_RUN_NS: u64 = 1_000_000_000;
/// The rover standing arrived at another goal than the goal in force for
/// this long ends the run (a goal sent as the rover arrived has this long
/// to reach it).
pub const OTHER_GOAL_GRACE_NS: u64 = 3_000_000_000;

/// How to launch the system.
#[derive(Debug, Clone, PartialEq)]
pub struct LaunchOptions {
    /// The `slipnav` executable.
    pub exe: PathBuf,
    /// Where the system's services live (passed on to every role).
    pub endpoint: Endpoint,
    /// Arguments every role gets (profile, map source, mission, ...), after its subcommand.
    pub common_args: Vec<String>,
    /// Extra arguments per role, in [`ROLES`] order.
    pub role_args: [Vec<String>; 4],
    /// Goal to publish, map metres.
    pub goal_m: [f64; 2],
    /// Give up after this much wall time.
    pub timeout: Duration,
    /// Grace period between SIGTERM and SIGKILL when stopping.
    pub stop_grace: Duration,
    /// `PLAN_NO_PATH` for this long (wall time, the planner running) ends
    /// the run: no path to the goal.
    pub no_path_timeout: Duration,
}
