//! Health telemetry: each role sends a heartbeat on `health/<role>` four
//! times a second with its mode, its rejected inputs by reason, the last and
//! longest work cycle, and the cycles that overran its deadline
//! (ARCHITECTURE.md, "Services").

use super::ipc::{Endpoint, HEALTH_QOS, Ipc, IpcError, Receiver, Sender, drain};
use crate::system::planner::Rejection;
use iceoryx2::prelude::Node;
use slipnav_interfaces::{
    Heartbeat, MAX_REJECT_REASONS, NO_SIM_TIME, ROLE_ESTIMATOR, ROLE_LAUNCHER, ROLE_MAP_PRODUCER, ROLE_NAMES,
    ROLE_PLANNER, ROLE_SIM_ROVER, service,
};

/// Time between heartbeats.
pub const HEARTBEAT_PERIOD_NS: u64 = 250_000_000;

/// The roles with their `ROLE_*` id and service name.
pub const ROLES: [(u32, &str); 5] = [
    (ROLE_MAP_PRODUCER, ROLE_NAMES[ROLE_MAP_PRODUCER as usize]),
    (ROLE_PLANNER, ROLE_NAMES[ROLE_PLANNER as usize]),
    (ROLE_ESTIMATOR, ROLE_NAMES[ROLE_ESTIMATOR as usize]),
    (ROLE_SIM_ROVER, ROLE_NAMES[ROLE_SIM_ROVER as usize]),
    (ROLE_LAUNCHER, ROLE_NAMES[ROLE_LAUNCHER as usize]),
];

/// The name of a `ROLE_*` id.
pub fn role_name(role: u32) -> &'static str {
    ROLES
        .iter()
        .find(|(id, _)| *id == role)
        .map_or("unknown", |(_, name)| name)
}

/// Short names of the `REJECT_*` reasons, by index: the planner core's
/// own ([`Rejection::name`]) and the other roles' reasons.
pub const REJECT_NAMES: [&str; slipnav_interfaces::MAX_REJECT_REASONS] = [
    Rejection::MapSliceMismatch.name(),
    Rejection::MapPatchOutside.name(),
    Rejection::MapDimensions.name(),
    Rejection::MapResolution.name(),
    Rejection::MapNonFinite.name(),
    Rejection::MapChecksum.name(),
    Rejection::SeqRegression.name(),
    Rejection::SeqGap.name(),
    Rejection::StampTooOld.name(),
    Rejection::StampInFuture.name(),
    Rejection::WireVersion.name(),
    "telemetry_invalid",
    Rejection::EstimateInvalid.name(),
    Rejection::GoalInvalid.name(),
    "time_backwards",
    "frozen",
    Rejection::GoalOutside.name(),
    Rejection::GoalUntraversable.name(),
    "unused_18",
    "unused_19",
];

/// The name of a `REJECT_*` reason.
pub fn reject_name(reason: usize) -> &'static str {
    REJECT_NAMES.get(reason).copied().unwrap_or("unknown")
}

/// `health/<role>`.
pub fn health_service(role: &str) -> String {
    format!("{}{role}", service::HEALTH_PREFIX)
}

/// A subscriber to one role's heartbeats.
pub fn open_health_receiver(
    node: &Node<Ipc>,
    endpoint: &Endpoint,
    role: &str,
) -> Result<Receiver<Heartbeat>, IpcError> {
    Receiver::open(node, endpoint, &health_service(role), HEALTH_QOS)
}

/// Keeps a role's health counters and sends its heartbeat when due.
#[derive(Debug)]
pub struct HealthReporter {
    sender: Sender<Heartbeat>,
    role: u32,
    deadline_ns: u64,
    last_beat_ns: u64,
    cycle_last_ns: u64,
    cycle_max_ns: u64,
    deadline_misses: u64,
    /// Messages the role took in so far (sent with each heartbeat).
    pub messages_in: u64,
    /// Messages the role published so far (sent with each heartbeat).
    pub messages_out: u64,
}

impl HealthReporter {
    /// A reporter for `role` whose work cycles should end within `deadline_ns`.
    pub fn open(
        node: &Node<Ipc>,
        endpoint: &Endpoint,
        role: u32,
        deadline_ns: u64,
    ) -> Result<Self, IpcError> {
        let sender = Sender::open(node, endpoint, &health_service(role_name(role)), HEALTH_QOS)?;
        Ok(Self {
            sender,
            role,
            deadline_ns,
            last_beat_ns: 0,
            cycle_last_ns: 0,
            cycle_max_ns: 0,
            deadline_misses: 0,
            messages_in: 0,
            messages_out: 0,
        })
    }

    /// Notes one work cycle of `ns`.
    pub fn cycle(&mut self, ns: u64) {
        self.cycle_last_ns = ns;
        self.cycle_max_ns = self.cycle_max_ns.max(ns);
        if ns > self.deadline_ns {
            self.deadline_misses += 1;
        }
    }

    /// Notes a missed deadline that is not a cycle (a late wake-up).
    pub fn missed_deadline(&mut self) {
        self.deadline_misses += 1;
    }

    /// Sends a heartbeat if one is due at `now_ns`.
    pub fn beat_if_due(
        &mut self,
        now_ns: u64,
        mode: u32,
        rejected: &[u64; MAX_REJECT_REASONS],
    ) -> Result<(), IpcError> {
        if now_ns.saturating_sub(self.last_beat_ns) < HEARTBEAT_PERIOD_NS {
            return Ok(());
        }
        self.last_beat_ns = now_ns;
        let stamp = self.sender.stamps.next(NO_SIM_TIME);
        self.sender.send(Heartbeat {
            stamp,
            role: self.role,
            mode,
            pid: std::process::id(),
            reason_count: MAX_REJECT_REASONS as u32,
            cycle_last_ns: self.cycle_last_ns,
            cycle_max_ns: self.cycle_max_ns,
            deadline_misses: self.deadline_misses,
            messages_in: self.messages_in,
            messages_out: self.messages_out,
            rejected: *rejected,
        })
    }
}

/// The newest heartbeat of each role and when it came.
pub type HealthView = Vec<(&'static str, Option<(Heartbeat, u64)>)>;

/// Watches every role's heartbeats; calls `show` every `interval`,
/// `count` times (0 = until SIGINT or SIGTERM).
pub fn watch(
    endpoint: &Endpoint,
    interval: std::time::Duration,
    count: u64,
    show: &mut dyn FnMut(&HealthView, u64),
) -> Result<(), IpcError> {
    super::ipc::init_logging();
    let node = endpoint.node("slipnav-health")?;
    // The four roles (the launcher sends no heartbeat of its own).
    let receivers: Vec<(&'static str, Receiver<Heartbeat>)> = ROLES
        .iter()
        .filter(|&&(role, _)| role != ROLE_LAUNCHER)
        .map(|&(_, name)| open_health_receiver(&node, endpoint, name).map(|r| (name, r)))
        .collect::<Result<_, _>>()?;
    let waitset = super::waitset()?;
    let _tick = waitset
        .attach_interval(interval)
        .map_err(|e| IpcError::new("attach", e))?;
    let mut view: HealthView = receivers.iter().map(|(name, _)| (*name, None)).collect();
    let mut shown = 0u64;
    let mut next_ns = super::ipc::monotonic_ns() + interval.as_nanos() as u64;
    while count == 0 || shown < count {
        if !super::wait_once(&waitset, interval)? {
            break;
        }
        let now = super::ipc::monotonic_ns();
        for ((_, receiver), (_, slot)) in receivers.iter().zip(view.iter_mut()) {
            let _ = receiver.events();
            drain(receiver, 4 * HEALTH_QOS.buffer, |(_, beat)| {
                *slot = Some((beat, now));
                Ok(())
            })?;
        }
        if now >= next_ns {
            show(&view, now);
            shown += 1;
            next_ns = now + interval.as_nanos() as u64;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use slipnav_interfaces::{REJECT_FROZEN, REJECT_MAP_CHECKSUM, REJECT_MAP_SLICE_MISMATCH, REJECT_SEQ_GAP};

    #[test]
    fn reason_names_follow_the_reason_indices() {
        assert_eq!(reject_name(REJECT_MAP_SLICE_MISMATCH), "map_slice_mismatch");
        assert_eq!(reject_name(REJECT_MAP_CHECKSUM), "map_checksum");
        assert_eq!(reject_name(REJECT_SEQ_GAP), "seq_gap");
        assert_eq!(reject_name(REJECT_FROZEN), "frozen");
        assert_eq!(reject_name(99), "unknown");
    }

    #[test]
    fn the_planner_core_s_rejections_carry_the_names_heartbeats_print() {
        for reason in crate::system::planner::Rejection::ALL {
            assert_eq!(reject_name(reason.code()), reason.name(), "{reason:?}");
        }
    }
}
