//! What every port shares: the event service paired with each stream (so
//! a WaitSet can wake on it), the events it carries, the opening of a
//! stream's publish-subscribe service, and the stamps of a publisher.

use super::shm::mend_stuck_services;
use super::{Ipc, IpcError, monotonic_ns};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use slipnav_interfaces::{EVENT_RESYNC_REQUEST, EVENT_SENT_SAMPLE, Stamp};

/// The two ends every port holds of its stream's event service: a
/// notifier to announce (samples, resync requests) and a listener to wake on.
#[derive(Debug)]
pub(super) struct EventPorts {
    notifier: Notifier<Ipc>,
    listener: Listener<Ipc>,
}

impl EventPorts {
    /// Events on the stream since the last call.
    pub(super) fn events(&self) -> Events {
        drain_events(&self.listener)
    }

    /// The listener to attach to a WaitSet.
    pub(super) fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// Announces a new sample to the stream's listeners.
    pub(super) fn sent_sample(&self) {
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_SENT_SAMPLE));
    }

    /// Asks the stream's publishers to resend their current state.
    pub(super) fn request_resync(&self) {
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(EVENT_RESYNC_REQUEST));
    }
}

/// The event service paired with stream `name`.
pub(super) fn event_ports(node: &Node<Ipc>, name: &ServiceName) -> Result<EventPorts, IpcError> {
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
    Ok(EventPorts { notifier, listener })
}

/// Events seen on a stream's event service since the last drain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Events {
    /// A publisher announced a new sample.
    pub samples: bool,
    /// A subscriber asked the publishers to resend their current state.
    pub resync_requested: bool,
}

/// Takes every pending activation of `listener`, noting which events came.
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
                    && $crate::nodes::ipc::mend_stuck_services($node.config()) > 0 =>
            {
                open()
            }
            other => other,
        }
        .map_err(|e| $crate::nodes::ipc::IpcError::service(&$name, $qos, e))?
    }};
}

pub(super) use pubsub_service;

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
