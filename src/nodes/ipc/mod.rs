//! The iceoryx2 edge shared by every role: node creation (with stale
//! resources of dead nodes removed), service names under a prefix, one
//! quality of service per stream so that every participant opens a stream
//! the same way, and small typed senders and receivers that pair each
//! publish-subscribe stream with its event service (same name) so that a
//! WaitSet can wake on it (ARCHITECTURE.md, "Services").
//!
//! Ports stay on the thread that made them: `ipc::Service` ports are not
//! `Send`, and every role runs its loop on its main thread.

mod drain;
mod endpoint;
mod error;
mod ports;
mod qos;
mod receiver;
mod sender;
mod shm;

pub use drain::{Queue, drain};
pub use endpoint::Endpoint;
pub use error::IpcError;
pub use ports::{Events, Sequencer};
pub use qos::*;
pub use receiver::{Receiver, SliceReceiver};
pub use sender::{Sender, SliceSender};
pub use shm::{UNFINISHED_SHM_AGE, mend_stuck_services, mend_unfinished_shm};

use iceoryx2::prelude::*;

/// The iceoryx2 service variant of every slipnav port.
pub type Ipc = ipc::Service;

/// Now on the system-wide monotonic clock (`CLOCK_MONOTONIC`), nanoseconds:
/// the clock every message stamp uses, so latencies compare across processes.
pub fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    // Both parts are non-negative on CLOCK_MONOTONIC.
    (t.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(t.tv_nsec as u64)
}

/// Quiets iceoryx2's own logging to errors unless `IOX2_LOG_LEVEL` says
/// otherwise (it warns once per process that no config file exists), and
/// makes SIGINT and SIGTERM the only signals that end the process
/// ([`super::signals::absorb_signals`]).
pub fn init_logging() {
    set_log_level_from_env_or(LogLevel::Error);
    super::signals::absorb_signals();
}
