//! The iceoryx2 edge shared by every role: node creation (with stale
//! resources of dead nodes removed), service names under a prefix, one
//! quality of service per stream so that every participant opens a stream
//! the same way, and small typed senders and receivers that pair each
//! publish-subscribe stream with its event service (same name) so that a
//! WaitSet can wake on it (ARCHITECTURE.md, "Services").
//!
//! Ports stay on the thread that made them: `ipc::Service` ports are not
//! `Send`, and every role runs its loop on its main thread.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use slipnav_interfaces::{EVENT_RESYNC_REQUEST, EVENT_SENT_SAMPLE, Stamp};
use std::fmt::Debug;
use std::time::Duration;
use thiserror::Error;

/// The iceoryx2 service variant of every slipnav port.
pub type Ipc = ipc::Service;

/// An iceoryx2 operation failed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("iceoryx2: {what} failed: {detail}")]
pub struct IpcError {
    /// The operation, with the service or port it was on.
    pub what: String,
    /// iceoryx2's error, as its `Debug` text (or what a peer must change).
    pub detail: String,
    /// The service exists with settings slipnav cannot use (another
    /// peer's QoS or types): a configuration conflict that a restart does
    /// not mend.
    pub incompatible: bool,
}

impl IpcError {
    /// An error of operation `what`; `detail` is iceoryx2's error (kept as text
    /// so that `IpcError` stays `Clone` and `Eq`).
    pub fn new(what: impl Into<String>, detail: impl Debug) -> Self {
        Self {
            what: what.into(),
            detail: format!("{detail:?}"),
            incompatible: false,
        }
    }

    /// Opening service `name` with `qos` failed. When another participant
    /// created it with settings slipnav cannot use, the message names the
    /// service and what it needs (the `SLIPNAV_QOS_*` of `slipnav.h`).
    fn service(name: &ServiceName, qos: Qos, detail: impl Debug) -> Self {
        let need = format!(
            "slipnav needs history {}, subscriber buffer {}, {} publishers and {} subscribers \
             (slipnav.h SLIPNAV_QOS_*) and its own payload types",
            qos.history, qos.buffer, qos.max_publishers, qos.max_subscribers
        );
        Self::conflict(name, need, format!("{detail:?}"))
    }

    /// Opening event service `name` failed; as [`Self::service`].
    fn event_service(name: &ServiceName, detail: impl Debug) -> Self {
        let need = format!(
            "slipnav needs {} notifiers and {} listeners (slipnav.h SLIPNAV_QOS_EVENT_MAX_*)",
            slipnav_interfaces::QOS_EVENT_MAX_NOTIFIERS,
            slipnav_interfaces::QOS_EVENT_MAX_LISTENERS
        );
        Self::conflict(name, need, format!("{detail:?}"))
    }

    /// A conflict with what another participant created, when `text`
    /// (iceoryx2's error) names one; otherwise the plain error.
    fn conflict(name: &ServiceName, need: String, text: String) -> Self {
        let conflict = [
            (
                "DoesNotSupportRequestedMinBufferSize",
                "a smaller subscriber buffer",
            ),
            ("DoesNotSupportRequestedMinHistorySize", "a shorter history"),
            ("DoesNotSupportRequestedAmountOfPublishers", "fewer publishers"),
            ("DoesNotSupportRequestedAmountOfSubscribers", "fewer subscribers"),
            ("DoesNotSupportRequestedAmountOfNodes", "fewer nodes"),
            ("DoesNotSupportRequestedAmountOfNotifiers", "fewer notifiers"),
            ("DoesNotSupportRequestedAmountOfListeners", "fewer listeners"),
            ("DoesNotSupportRequestedMaxEventId", "a smaller largest event id"),
            ("IncompatibleTypes", "other payload or header types"),
            ("IncompatibleMessagingPattern", "another messaging pattern"),
            ("IncompatibleAttributes", "other attributes"),
            ("IncompatibleOverflowBehavior", "another overflow behaviour"),
        ]
        .iter()
        .find(|(key, _)| text.contains(key));
        match conflict {
            Some((key, what)) => Self {
                what: format!("service '{name}'"),
                detail: format!("it exists with {what} ({key}): {need}; remove or recreate it that way"),
                incompatible: true,
            },
            None => Self {
                what: format!("service '{name}'"),
                detail: text,
                incompatible: false,
            },
        }
    }
}

/// Now on the system-wide monotonic clock (`CLOCK_MONOTONIC`), nanoseconds:
/// the clock every message stamp uses, so latencies compare across processes.
pub fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    // Both parts are non-negative on CLOCK_MONOTONIC.
    (t.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(t.tv_nsec as u64)
}

/// Where a role's services live: the service-name prefix and the iceoryx2
/// domain (the file prefix of every iceoryx2 resource; `None` keeps
/// iceoryx2's own default, so C and C++ peers with a default configuration
/// see the same services).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// Prefix of every service name (`<prefix>/<suffix>`), so that systems can run side by side.
    pub service_prefix: String,
    /// The iceoryx2 domain; `None` for iceoryx2's default.
    pub domain: Option<String>,
}

impl Default for Endpoint {
    fn default() -> Self {
        Self {
            service_prefix: slipnav_interfaces::service::DEFAULT_PREFIX.to_string(),
            domain: None,
        }
    }
}

impl Endpoint {
    /// `<prefix>/<suffix>` as an iceoryx2 service name.
    pub fn service_name(&self, suffix: &str) -> Result<ServiceName, IpcError> {
        let name = format!("{}/{}", self.service_prefix, suffix);
        ServiceName::new(&name).map_err(|e| IpcError::new(format!("service name '{name}'"), e))
    }

    /// The iceoryx2 configuration of this endpoint.
    fn config(&self) -> Result<Config, IpcError> {
        let mut config = Config::default();
        if let Some(domain) = &self.domain {
            config.global.prefix = FileName::new(domain.as_bytes())
                .map_err(|e| IpcError::new(format!("domain '{domain}'"), e))?;
        }
        Ok(config)
    }

    /// A node for `role`. Creating a node removes the resources of dead
    /// nodes (a peer killed with SIGKILL leaves its files behind); the
    /// explicit call makes that independent of the configuration.
    pub fn node(&self, role: &str) -> Result<Node<Ipc>, IpcError> {
        init_logging();
        let config = self.config()?;
        let name = NodeName::new(role).map_err(|e| IpcError::new(format!("node name '{role}'"), e))?;
        // Before the node: creating it cleans up dead nodes, which is where
        // an unfinished file of a dead creator makes iceoryx2 wait for ever.
        start_shm_mender(&config);
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
            .create::<Ipc>()
            .map_err(|e| IpcError::new(format!("node '{role}'"), e))?;
        let _ = node.try_cleanup_dead_nodes();
        mend_stuck_services(&config);
        Ok(node)
    }
}

/// Services of the domain left "in creation" by a creator that died, now
/// removed so that they can be created again; returns how many.
///
/// iceoryx2 0.10 marks a service in creation by the permissions of its
/// static config file (`services/<prefix><hash>.service`, owner read-write
/// until the creator finishes, read-only after) and never removes one whose
/// creator died: its dead-node cleanup skips a service it cannot read, and
/// every later open fails with `HangsInCreation` (fixed upstream after 0.10,
/// iceoryx2 issue 1584). A creator makes its service tag
/// (`nodes/<node id>/<prefix><hash>.service_tag`) before the config file,
/// so a file in creation that no live node holds a tag for has a dead
/// creator. Such a file is removed under a lock file of the domain, so that
/// two processes mending at once cannot remove a fresh file the other's
/// creator just made (a new creator cannot make one while the dead one's
/// file exists). This reads iceoryx2's file layout of 0.10
/// (`tests/faults.rs` kills roles in their creation window to check it).
pub fn mend_stuck_services(config: &Config) -> usize {
    use iceoryx2::node::NodeView as _;
    use std::os::unix::fs::PermissionsExt as _;
    let path_of = |bytes: &[u8]| std::path::PathBuf::from(String::from_utf8_lossy(bytes).into_owned());
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    let services = path_of(config.global.service_dir().as_bytes());
    let nodes = path_of(config.global.node_dir().as_bytes());
    let in_creation = |entry: &std::fs::DirEntry| {
        let name = entry.file_name().to_string_lossy().into_owned();
        let hash = name.strip_prefix(&prefix)?.strip_suffix(".service")?.to_string();
        let mode = entry.metadata().ok()?.permissions().mode() & 0o777;
        (mode == 0o600).then_some(hash)
    };
    let Ok(entries) = std::fs::read_dir(&services) else {
        return 0;
    };
    let stuck: Vec<String> = entries.flatten().filter_map(|e| in_creation(&e)).collect();
    if stuck.is_empty() {
        return 0;
    }
    let Ok(lock) = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(services.join(format!("{prefix}slipnav-mend.lock")))
    else {
        return 0;
    };
    if rustix::fs::flock(&lock, rustix::fs::FlockOperation::LockExclusive).is_err() {
        return 0;
    }
    let mut alive = Vec::new();
    let listed = Node::<Ipc>::list(config, |state| {
        if let NodeState::Alive(view) = state {
            alive.push(view.id().value());
        }
        CallbackProgression::Continue
    });
    if listed.is_err() {
        return 0;
    }
    let mut removed = 0;
    for hash in stuck {
        let tag = format!("{prefix}{hash}.service_tag");
        let held = alive
            .iter()
            .any(|id| nodes.join(id.to_string()).join(&tag).exists());
        let file = services.join(format!("{prefix}{hash}.service"));
        let still = std::fs::metadata(&file).is_ok_and(|m| m.permissions().mode() & 0o777 == 0o600);
        if !held && still && std::fs::remove_file(&file).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Where iceoryx2 0.10 keeps the shared memory of a domain on Linux.
const SHM_DIR: &str = "/dev/shm";

/// How long a shared-memory file may stay empty and unreadable before it is
/// taken for the unfinished file of a dead creator.
pub const UNFINISHED_SHM_AGE: Duration = Duration::from_secs(2);

/// Shared-memory files of the domain with prefix `prefix` left unfinished
/// by a creator that died, now removed; returns how many.
///
/// iceoryx2 0.10 creates a shared memory (`shm_open`, owner write only),
/// then gives it its size, then makes it readable. A process killed
/// between the first two steps leaves an empty file, and every later open
/// of it (a publisher connecting, the dead-node cleanup of a node creation
/// or of a service open) waits for ever: the open loop of
/// `iceoryx2-cal`'s `posix_shared_memory` retries an empty mapping without
/// checking its timeout. The soak (`bench/soak.sh`) found the map producer,
/// the simulated rover and then the launcher waiting there after kills in
/// the creation window. A live creator sizes its file within microseconds
/// of making it, so an empty, unreadable file older than `older_than` has a
/// dead creator (or one stopped between two system calls for that long); a
/// waiting open sees it gone and goes on.
pub fn mend_unfinished_shm(prefix: &str, older_than: Duration) -> usize {
    use std::os::unix::fs::PermissionsExt as _;
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return 0;
    };
    let now = std::time::SystemTime::now();
    let mut removed = 0;
    for entry in entries.flatten() {
        if !entry.file_name().to_string_lossy().starts_with(prefix) {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        let unfinished = meta.is_file() && meta.len() == 0 && meta.permissions().mode() & 0o444 == 0;
        let old = meta
            .modified()
            .ok()
            .and_then(|made| now.duration_since(made).ok())
            .is_some_and(|age| age >= older_than);
        if unfinished && old && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Runs [`mend_unfinished_shm`] on `config`'s domain twice a second for the
/// rest of the process, in a thread of its own (started once per domain),
/// so that an open that waits on an unfinished file, in any thread of the
/// process or in a peer, goes on within seconds.
fn start_shm_mender(config: &Config) {
    static MENDED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    let Ok(mut mended) = MENDED.lock() else { return };
    if mended.contains(&prefix) {
        return;
    }
    let watched = prefix.clone();
    let started = std::thread::Builder::new()
        .name("slipnav-shm-mender".to_string())
        .spawn(move || {
            loop {
                let removed = mend_unfinished_shm(&watched, UNFINISHED_SHM_AGE);
                if removed > 0 {
                    eprintln!(
                        "slipnav: removed {removed} empty shared-memory file(s) of domain {watched} \
                         left by a dead creator"
                    );
                }
                std::thread::sleep(Duration::from_millis(500));
            }
        });
    if started.is_ok() {
        mended.push(prefix);
    }
}

/// Quiets iceoryx2's own logging to errors unless `IOX2_LOG_LEVEL` says
/// otherwise (it warns once per process that no config file exists), and
/// makes SIGINT and SIGTERM the only signals that end the process
/// ([`super::signals::absorb_signals`]).
pub fn init_logging() {
    set_log_level_from_env_or(LogLevel::Error);
    super::signals::absorb_signals();
}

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

/// The event service paired with stream `name`.
fn event_ports(node: &Node<Ipc>, name: &ServiceName) -> Result<(Notifier<Ipc>, Listener<Ipc>), IpcError> {
    let open = || {
        node.service_builder(name)
            .event()
            .max_notifiers(slipnav_interfaces::QOS_EVENT_MAX_NOTIFIERS)
            .max_listeners(slipnav_interfaces::QOS_EVENT_MAX_LISTENERS)
            .open_or_create()
    };
    // A service left in creation by a dead creator: mend it, try again once.
    let service = match open() {
        Err(e) if format!("{e:?}").contains("HangsInCreation") && mend_stuck_services(node.config()) > 0 => {
            open()
        }
        other => other,
    }
    .map_err(|e| IpcError::event_service(name, e))?;
    let notifier = service
        .notifier_builder()
        .create()
        .map_err(|e| IpcError::new(format!("notifier on '{name}'"), e))?;
    let listener = service
        .listener_builder()
        .create()
        .map_err(|e| IpcError::new(format!("listener on '{name}'"), e))?;
    Ok((notifier, listener))
}

/// Events seen on a stream's event service since the last drain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Events {
    /// A publisher announced a new sample.
    pub samples: bool,
    /// A subscriber asked the publishers to resend their current state.
    pub resync_requested: bool,
}

fn drain_events(listener: &Listener<Ipc>) -> Events {
    let mut events = Events::default();
    let _ = listener.try_wait(|activation| match activation.id.as_value() {
        EVENT_SENT_SAMPLE => events.samples = true,
        EVENT_RESYNC_REQUEST => events.resync_requested = true,
        _ => {}
    });
    events
}

/// Builds the publish-subscribe service of a stream.
macro_rules! pubsub_service {
    ($node:expr, $name:expr, $qos:expr, $builder:expr) => {{
        let open = || {
            $builder
                .history_size($qos.history)
                .subscriber_max_buffer_size($qos.buffer)
                .max_publishers($qos.max_publishers)
                .max_subscribers($qos.max_subscribers)
                .open_or_create()
        };
        // A service left in creation by a dead creator: mend it, try again once.
        match open() {
            Err(e)
                if format!("{e:?}").contains("HangsInCreation")
                    && mend_stuck_services($node.config()) > 0 =>
            {
                open()
            }
            other => other,
        }
        .map_err(|e| IpcError::service(&$name, $qos, e))?
    }};
}

/// Stamps for one publisher: sequence numbers from 1, monotonic time. (A
/// cell, because a WaitSet guard keeps its sender borrowed.)
#[derive(Debug, Default)]
pub struct Sequencer {
    seq: std::cell::Cell<u64>,
}

impl Sequencer {
    /// The next stamp, taken now.
    pub fn next(&self, sim_time_s: f64) -> Stamp {
        let seq = self.seq.get() + 1;
        self.seq.set(seq);
        Stamp::new(seq, monotonic_ns(), sim_time_s)
    }

    /// The last sequence number handed out.
    pub fn last(&self) -> u64 {
        self.seq.get()
    }
}

/// Publisher of a fixed-size message, with its notifier.
#[derive(Debug)]
pub struct Sender<T: Debug + ZeroCopySend + Copy + 'static> {
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
    listener: Listener<Ipc>,
    /// Stamps for this publisher's messages.
    pub stamps: Sequencer,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Sender<T> {
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a publisher.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name).publish_subscribe::<T>()
        );
        let publisher = service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new(format!("publisher on '{name}'"), e))?;
        let (notifier, listener) = event_ports(node, &name)?;
        Ok(Self {
            publisher,
            notifier,
            listener,
            stamps: Sequencer::default(),
        })
    }

    /// Publishes `message` and wakes the stream's listeners.
    pub fn send(&self, message: T) -> Result<(), IpcError> {
        self.publisher
            .send_copy(message)
            .map_err(|e| IpcError::new("send", e))?;
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_SENT_SAMPLE));
        Ok(())
    }

    /// Events on this stream (for example resync requests from subscribers).
    pub fn events(&self) -> Events {
        drain_events(&self.listener)
    }

    /// The listener to attach to a WaitSet, to wake on resync requests.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// This publisher's iceoryx2 id, as subscribers see it (`origin`).
    pub fn publisher_id(&self) -> u128 {
        self.publisher.id().value()
    }
}

/// Subscriber of a fixed-size message, with its listener.
#[derive(Debug)]
pub struct Receiver<T: Debug + ZeroCopySend + Copy + 'static> {
    subscriber: Subscriber<Ipc, T, ()>,
    listener: Listener<Ipc>,
    notifier: Notifier<Ipc>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Receiver<T> {
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a subscriber.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name).publish_subscribe::<T>()
        );
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new(format!("subscriber on '{name}'"), e))?;
        let (notifier, listener) = event_ports(node, &name)?;
        Ok(Self {
            subscriber,
            listener,
            notifier,
        })
    }

    /// The next queued message, copied out; `Ok(None)` when none is queued.
    pub fn receive(&self) -> Result<Option<T>, IpcError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => Ok(Some(*sample.payload())),
            Ok(None) => Ok(None),
            Err(e) => Err(IpcError::new("receive", e)),
        }
    }

    /// The next queued message with its publisher's id (`u128`).
    pub fn receive_with_origin(&self) -> Result<Option<(u128, T)>, IpcError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => Ok(Some((sample.origin().value(), *sample.payload()))),
            Ok(None) => Ok(None),
            Err(e) => Err(IpcError::new("receive", e)),
        }
    }

    /// Drains the wake-up events (call before draining the messages).
    pub fn events(&self) -> Events {
        drain_events(&self.listener)
    }

    /// The listener to attach to a WaitSet, to wake on new messages.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// Asks the publishers to resend their current state.
    pub fn request_resync(&self) {
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_RESYNC_REQUEST));
    }
}

/// Publisher of a slice of `E` with a user header `H` (maps, plans).
#[derive(Debug)]
pub struct SliceSender<
    E: Debug + ZeroCopySend + Copy + 'static,
    H: Debug + ZeroCopySend + Copy + Default + 'static,
> {
    publisher: Publisher<Ipc, [E], H>,
    notifier: Notifier<Ipc>,
    listener: Listener<Ipc>,
    /// Stamps for this publisher's headers.
    pub stamps: Sequencer,
}

impl<E: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Copy + Default + 'static>
    SliceSender<E, H>
{
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as
    /// a publisher whose first slices hold `initial_len` elements.
    pub fn open(
        node: &Node<Ipc>,
        endpoint: &Endpoint,
        suffix: &str,
        qos: Qos,
        initial_len: usize,
    ) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name)
                .publish_subscribe::<[E]>()
                .user_header::<H>()
        );
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(initial_len.max(1))
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(|e| IpcError::new(format!("publisher on '{name}'"), e))?;
        let (notifier, listener) = event_ports(node, &name)?;
        Ok(Self {
            publisher,
            notifier,
            listener,
            stamps: Sequencer::default(),
        })
    }

    /// Publishes `len` elements made by `element(i)`, with `header`.
    pub fn send_with(&self, header: H, len: usize, element: impl FnMut(usize) -> E) -> Result<(), IpcError> {
        let mut sample = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| IpcError::new("loan", e))?;
        *sample.user_header_mut() = header;
        sample
            .write_from_fn(element)
            .send()
            .map_err(|e| IpcError::new("send", e))?;
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_SENT_SAMPLE));
        Ok(())
    }

    /// Publishes `data` with `header`.
    pub fn send(&self, header: H, data: &[E]) -> Result<(), IpcError> {
        self.send_with(header, data.len(), |i| data[i])
    }

    /// Events on this stream (resync requests from subscribers).
    pub fn events(&self) -> Events {
        drain_events(&self.listener)
    }

    /// The listener to attach to a WaitSet, to wake on resync requests.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }
}

/// Subscriber of a slice of `E` with a user header `H`.
#[derive(Debug)]
pub struct SliceReceiver<
    E: Debug + ZeroCopySend + Copy + 'static,
    H: Debug + ZeroCopySend + Copy + Default + 'static,
> {
    subscriber: Subscriber<Ipc, [E], H>,
    listener: Listener<Ipc>,
    notifier: Notifier<Ipc>,
}

impl<E: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Copy + Default + 'static>
    SliceReceiver<E, H>
{
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a subscriber.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name)
                .publish_subscribe::<[E]>()
                .user_header::<H>()
        );
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new(format!("subscriber on '{name}'"), e))?;
        let (notifier, listener) = event_ports(node, &name)?;
        Ok(Self {
            subscriber,
            listener,
            notifier,
        })
    }

    /// Hands the next queued sample to `read` in place (zero copy);
    /// `Ok(false)` when none is queued.
    pub fn receive_with(&self, read: impl FnOnce(&H, &[E])) -> Result<bool, IpcError> {
        self.receive_with_origin(|_, header, data| read(header, data))
    }

    /// [`receive_with`](Self::receive_with), with the publisher's id (`u128`).
    pub fn receive_with_origin(&self, read: impl FnOnce(u128, &H, &[E])) -> Result<bool, IpcError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => {
                read(sample.origin().value(), sample.user_header(), sample.payload());
                Ok(true)
            }
            Ok(None) => Ok(false),
            Err(e) => Err(IpcError::new("receive", e)),
        }
    }

    /// Drains the wake-up events (call before draining the samples).
    pub fn events(&self) -> Events {
        drain_events(&self.listener)
    }

    /// The listener to attach to a WaitSet, to wake on new samples.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// Asks the publishers to resend their current state (a full map).
    pub fn request_resync(&self) {
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_RESYNC_REQUEST));
    }
}
