//! [`IpcError`]: an iceoryx2 operation that failed, and the conflict a
//! service created by another participant with other settings is.

use super::Qos;
use iceoryx2::prelude::*;
use std::fmt::Debug;
use thiserror::Error;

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
    pub(super) fn service(name: &ServiceName, qos: Qos, detail: impl Debug) -> Self {
        let need = format!(
            "slipnav needs history {}, subscriber buffer {}, {} publishers and {} subscribers \
             (slipnav.h SLIPNAV_QOS_*) and its own payload types",
            qos.history, qos.buffer, qos.max_publishers, qos.max_subscribers
        );
        Self::conflict(name, need, format!("{detail:?}"))
    }

    /// Opening event service `name` failed; as [`Self::service`].
    pub(super) fn event_service(name: &ServiceName, detail: impl Debug) -> Self {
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
