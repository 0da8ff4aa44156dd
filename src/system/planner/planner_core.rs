//! [`PlannerCore`]: the planner role's state and its reactions to each
//! input (the folder's module doc lists the checks and degraded modes).

use super::input::{PlanOutput, PlannerInput, Unplannable};
use super::options::{FaultRules, PlannerOptions};
use super::rejection::Rejection;
use super::seq::SeqTable;
use crate::model::{CostModel, Traversability};
use crate::plan::budget::PlannerConfig;
use crate::plan::{IncrementalPlanner, PathSlips};
use crate::terrain::Dem;
use slipnav_interfaces::{MAX_REJECT_REASONS, NO_PATH_NONE, ROLE_ESTIMATOR, ROLE_MAP_PRODUCER};

/// The latency bookkeeping of the patch that triggered a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Trigger {
    pub(super) map_ns: u64,
    pub(super) received_ns: u64,
    pub(super) queued_ns: u64,
}

/// Steps of a published path whose slips [`PlannerCore`] keeps from plan
/// to plan, at most (about 0.8 MiB; 820 m of path at 0.1 m). A longer path
/// is evaluated in full at each plan, with the same figures.
pub(super) const PATH_SLIPS_RESERVED: usize = 1 << 13;

/// The planner role without IPC and clock.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::system::planner::{FaultRules, PlannerCore, PlannerInput, PlannerOptions, Rejection};
/// use slipnav_interfaces::{MAP_KIND_FULL, MapHeader, NO_SIM_TIME, PLAN_VALID, Stamp, map_checksum};
/// use std::borrow::Cow;
///
/// let profile = Profile::builtin().unwrap();
/// let mut core = PlannerCore::new(&PlannerOptions {
///     traversability: profile.traversability,
///     cost_model: CostModel::Proposed,
///     config: profile.planner,
///     goal_m: [3.5, 2.5],
///     start_m: [0.5, 0.5],
///     rules: FaultRules::DEFAULT,
/// });
/// // A flat 30 x 40 map at 0.1 m, stamped when it is taken in.
/// let now_ns = 5_000_000_000;
/// let flat = vec![0.0f32; 30 * 40];
/// let mut header = MapHeader {
///     stamp: Stamp::new(1, now_ns, NO_SIM_TIME),
///     kind: MAP_KIND_FULL,
///     rows: 30,
///     cols: 40,
///     map_rows: 30,
///     map_cols: 40,
///     resolution_m: 0.1,
///     ..MapHeader::default()
/// };
/// header.checksum = map_checksum(&header, flat.iter().copied());
/// let map = |header: MapHeader| PlannerInput::Map {
///     origin: 1,
///     header,
///     data: Cow::Borrowed(&flat),
///     received_ns: now_ns,
///     queued_ns: 0,
/// };
/// assert_eq!(core.step(&map(header)), Ok(None));
/// let plan = core.step(&PlannerInput::Decide { now_ns }).unwrap().expect("a first plan");
/// assert_ne!(plan.header.status & PLAN_VALID, 0);
/// assert!(plan.header.waypoint_count >= 2);
/// // A corrupted map is refused and counted; nothing changes.
/// let corrupted = MapHeader { checksum: header.checksum ^ 1, ..header };
/// assert_eq!(core.step(&map(corrupted)), Err(Rejection::MapChecksum));
/// assert_eq!(core.rejected()[Rejection::MapChecksum.code()], 1);
/// ```
#[derive(Debug)]
pub struct PlannerCore {
    pub(super) traversability: Traversability,
    pub(super) cost_model: CostModel,
    pub(super) config: PlannerConfig,
    pub(super) rules: FaultRules,
    pub(super) dem: Option<Dem>,
    pub(super) planner: Option<IncrementalPlanner>,
    pub(super) goal_m: [f64; 2],
    pub(super) goal_seq: u64,
    /// Publisher of the goal planned to (0: the options' goal).
    pub(super) goal_origin: u128,
    pub(super) goal_seqs: SeqTable,
    /// A goal was accepted since [`PlannerCore::take_goal_change`] last looked.
    pub(super) goal_changed: bool,
    /// The last refused goal: publisher, sequence number, position, reason.
    pub(super) refused_goal: Option<(u128, u64, [f64; 2], Rejection)>,
    /// `NO_PATH_*` of the last plan.
    pub(super) no_path_reason: u32,
    /// Per cell: its elevation came in a patch (true terrain), so a full
    /// map never overwrites it. Sized at the first build.
    pub(super) observed: Vec<bool>,
    pub(super) observed_count: u64,
    /// Room for one rectangle of the map (a full map's difference), reserved at the first build.
    pub(super) scratch: Vec<f32>,
    /// The published path's steps and their slips, kept from plan to plan
    /// for the plan's expected-slip figures; reserved at each full build.
    pub(super) path_slips: PathSlips,
    /// `map_digest` of the map, kept up to date patch by patch.
    pub(super) digest: u64,
    /// Full builds of the edge table by this core (the first included).
    pub(super) builds: u64,
    pub(super) rover_m: [f64; 2],
    /// The rover's heading from its state (radians; `None` before one).
    pub(super) rover_heading: Option<f64>,
    pub(super) state_seq: u64,
    /// Curve of the newest confident estimate and when it came.
    pub(super) estimate_curve: Option<usize>,
    pub(super) estimate_at_ns: u64,
    /// Curve in use in the window.
    pub(super) curve: Option<usize>,
    pub(super) estimate_seq: u64,
    pub(super) map_seqs: SeqTable,
    pub(super) estimate_seqs: SeqTable,
    /// Newest map sequence number applied (for the plan header).
    pub(super) map_seq: u64,
    pub(super) map_alive_ns: u64,
    pub(super) estimator_alive_ns: u64,
    pub(super) started_ns: Option<u64>,
    pub(super) rejected_estimates_in_row: u32,
    pub(super) mismatch_since_s: Option<f64>,
    pub(super) mismatch_clear_since_s: Option<f64>,
    pub(super) mismatch: bool,
    /// Something changed since the last replan (or the last one did not settle).
    pub(super) dirty: bool,
    /// The last plan is to be published again (a goal was refused).
    pub(super) republish_wanted: bool,
    pub(super) trigger: Option<Trigger>,
    pub(super) resync_wanted: bool,
    pub(super) rejected: [u64; MAX_REJECT_REASONS],
    pub(super) replans: u64,
    pub(super) unplannable: Option<Unplannable>,
    /// The base status of the last plan (valid, no path, exhausted) and its cost.
    pub(super) last_status: u32,
    pub(super) last_cost: f64,
    pub(super) last_flags: u32,
    pub(super) last_publish_ns: u64,
}

impl PlannerCore {
    /// A core with no map yet, heading for `options.goal_m` from `options.start_m`.
    pub fn new(options: &PlannerOptions) -> Self {
        Self {
            traversability: options.traversability.clone(),
            cost_model: options.cost_model,
            config: options.config,
            rules: options.rules,
            dem: None,
            planner: None,
            goal_m: options.goal_m,
            goal_seq: 0,
            goal_origin: 0,
            goal_seqs: SeqTable::default(),
            goal_changed: false,
            refused_goal: None,
            no_path_reason: NO_PATH_NONE,
            observed: Vec::new(),
            observed_count: 0,
            scratch: Vec::new(),
            // No map yet: made for the map's cell size at the first build.
            path_slips: PathSlips::new(0, options.traversability.rover(), 1.0),
            digest: 0,
            builds: 0,
            rover_m: options.start_m,
            rover_heading: None,
            state_seq: 0,
            estimate_curve: None,
            estimate_at_ns: 0,
            curve: None,
            estimate_seq: 0,
            map_seqs: SeqTable::default(),
            estimate_seqs: SeqTable::default(),
            map_seq: 0,
            map_alive_ns: 0,
            estimator_alive_ns: 0,
            started_ns: None,
            rejected_estimates_in_row: 0,
            mismatch_since_s: None,
            mismatch_clear_since_s: None,
            mismatch: false,
            dirty: false,
            republish_wanted: false,
            trigger: None,
            // The loop asks for a map while it has none.
            resync_wanted: false,
            rejected: [0; MAX_REJECT_REASONS],
            replans: 0,
            unplannable: None,
            last_status: 0,
            last_cost: f64::INFINITY,
            last_flags: 0,
            last_publish_ns: 0,
        }
    }

    /// Rejected inputs so far, by `REJECT_*` reason.
    pub fn rejected(&self) -> &[u64; MAX_REJECT_REASONS] {
        &self.rejected
    }

    /// Counts one refused input under `reason`.
    pub(super) fn count_rejection(&mut self, reason: Rejection) {
        if let Some(count) = self.rejected.get_mut(reason.code()) {
            *count += 1;
        }
    }

    /// True once, after something asked for a full map.
    pub fn take_resync_request(&mut self) -> bool {
        std::mem::take(&mut self.resync_wanted)
    }

    /// True once a map has been applied.
    pub fn has_map(&self) -> bool {
        self.planner.is_some()
    }

    /// Why the last full map could not be planned on, once.
    pub fn take_unplannable(&mut self) -> Option<Unplannable> {
        self.unplannable.take()
    }

    /// The search, once a full map has built it (for inspection).
    pub fn planner(&self) -> Option<&IncrementalPlanner> {
        self.planner.as_ref()
    }

    /// True while model mismatch holds.
    pub fn in_mismatch(&self) -> bool {
        self.mismatch
    }

    /// Status bits of the last plan, flags included.
    pub fn mode(&self) -> u32 {
        self.last_status | self.last_flags
    }

    /// The planner's map, once a full map has built it.
    pub fn map(&self) -> Option<&Dem> {
        self.dem.as_ref()
    }

    /// True when cell `(row, col)` came in a patch (observed true terrain).
    pub fn is_observed(&self, row: usize, col: usize) -> bool {
        self.dem
            .as_ref()
            .and_then(|dem| self.observed.get(row * dem.cols() + col))
            .copied()
            .unwrap_or(false)
    }

    /// Cells observed in patches so far.
    pub fn observed_cells(&self) -> u64 {
        self.observed_count
    }

    /// `slipnav_interfaces::map_digest` of the map (0 before the first map).
    pub fn map_digest(&self) -> u64 {
        self.digest
    }

    /// Times every edge of the map was recomputed: the first build, and
    /// each change the search could not apply incrementally.
    pub fn map_rebuilds(&self) -> u64 {
        self.builds + self.planner.as_ref().map_or(0, |p| p.full_replans() as u64)
    }

    /// Takes in one input; `Ok(Some(plan))` when a plan is to be published,
    /// `Err(reason)` when the input was refused (counted under
    /// [`Rejection::code`], nothing applied).
    pub fn step(&mut self, input: &PlannerInput<'_>) -> Result<Option<PlanOutput>, Rejection> {
        match input {
            PlannerInput::Map {
                origin,
                header,
                data,
                received_ns,
                queued_ns,
            } => self
                .on_map(*origin, header, data, *received_ns, *queued_ns)
                .map(|()| None),
            PlannerInput::State { state, .. } => {
                self.on_state(state);
                Ok(None)
            }
            PlannerInput::Estimate {
                origin,
                estimate,
                received_ns,
            } => self.on_estimate(*origin, estimate, *received_ns).map(|()| None),
            PlannerInput::Goal {
                origin,
                goal,
                received_ns,
            } => self.on_goal(*origin, goal, *received_ns).map(|()| None),
            PlannerInput::Resume { goal } => self.on_resume(goal).map(|()| None),
            PlannerInput::PeerAlive { role, received_ns } => {
                match *role {
                    ROLE_MAP_PRODUCER => self.map_alive_ns = self.map_alive_ns.max(*received_ns),
                    ROLE_ESTIMATOR => self.estimator_alive_ns = self.estimator_alive_ns.max(*received_ns),
                    _ => {}
                }
                Ok(None)
            }
            PlannerInput::Decide { now_ns } => Ok(self.decide(*now_ns)),
        }
    }
}
