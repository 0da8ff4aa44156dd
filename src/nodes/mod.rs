//! The roles of the running system (ARCHITECTURE.md, "Roles"), one file
//! each, and the only code that touches iceoryx2. Each adapts a pure core
//! (`plan`, `estimate`, `sim`) to its services:
//!
//! - [`map_producer`]: the prior map, then patches of true terrain ahead of the rover;
//! - [`planner`]: incremental replanning with the slip-rate cost;
//! - [`estimator`]: the online slip estimate from wheel telemetry;
//! - [`sim_rover`]: the simulated vehicle;
//! - [`launcher`]: starts, watches and stops the four as child processes.
//!
//! Around them: [`ipc`] (the iceoryx2 edge they share), [`health`]
//! (heartbeats), [`crate::system::recording`] and [`crate::system::replay`] (the flight recorder and its
//! check), and [`inject`] (a misbehaving peer for fault tests).

pub mod estimator;
pub mod health;
pub mod inject;
pub mod ipc;
pub mod launcher;
pub mod map_producer;
pub mod planner;
pub mod signals;
pub mod sim_rover;

use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use ipc::{Ipc, IpcError, monotonic_ns};
pub use signals::{absorb_signals, termination_requested};
use std::time::Duration;
use thiserror::Error;

/// The exit status of a role that refused its configuration (options,
/// profile, map, mission, or a service another peer created with settings
/// slipnav cannot use): starting it again cannot help, so the launcher does
/// not, and ends the run with the role's error line. Other errors exit 1.
pub const EXIT_CONFIGURATION: u8 = 3;

/// A role stopped with an error.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RoleError {
    /// An iceoryx2 port or service failed.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The role could not start from its options or inputs (the message says why).
    #[error("{0}")]
    Setup(String),
}

/// Optional limits on how long a role runs: a wall-clock bound, and
/// stopping when the process that started it is gone (so no role outlives
/// a launcher that was killed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunUntil {
    /// Stop after this much wall time.
    pub max_runtime: Option<Duration>,
    /// Stop once the parent process has exited.
    pub exit_with_parent: bool,
}

impl RunUntil {
    /// Arranges for SIGTERM when the parent dies (Linux), if asked.
    pub fn arm(&self) {
        if self.exit_with_parent {
            let _ = rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::TERM));
        }
    }

    /// True once the limits say stop.
    pub fn expired(&self, started_ns: u64) -> bool {
        let over_time = self
            .max_runtime
            .is_some_and(|limit| monotonic_ns().saturating_sub(started_ns) >= limit.as_nanos() as u64);
        // Re-parented to init (or a subreaper) means the launcher is gone.
        let orphaned =
            self.exit_with_parent && rustix::process::getppid().is_none_or(|p| p.as_raw_nonzero().get() == 1);
        over_time || orphaned
    }
}

/// How a role runs: its limits, its flight recorder, and the profile it
/// records.
#[derive(Debug, Clone, Copy)]
pub struct RoleRun<'a> {
    /// When the role's loop stops on its own.
    pub until: RunUntil,
    /// Where to record the role's messages; `None` records nothing.
    pub record: Option<&'a crate::system::recording::RecordOptions>,
    /// The resolved profile as TOML, written into the recording's start frame.
    pub profile_toml: &'a str,
}

impl RoleRun<'_> {
    /// The start of every role: logging, the parent-death signal, and the
    /// recorder (with its start frame) if asked for.
    pub fn begin(
        &self,
        role: &str,
        options_text: &str,
        frame_capacity: usize,
    ) -> Result<Option<crate::system::recording::Recorder>, RoleError> {
        ipc::init_logging();
        self.until.arm();
        crate::system::recording::start_recording(
            self.record,
            role,
            self.profile_toml,
            options_text,
            frame_capacity,
        )
        .map_err(|e| RoleError::Setup(e.to_string()))
    }
}

/// Attaches a listener to a WaitSet.
pub fn attach<'w, 'a>(
    waitset: &'w WaitSet<Ipc>,
    listener: &'a iceoryx2::port::listener::Listener<Ipc>,
) -> Result<WaitSetGuard<'w, 'a, Ipc>, IpcError> {
    waitset
        .attach_notification(listener)
        .map_err(|e| IpcError::new("attach", e))
}

/// Attaches a periodic wake-up to a WaitSet.
pub fn attach_tick(
    waitset: &WaitSet<Ipc>,
    period: Duration,
) -> Result<WaitSetGuard<'_, 'static, Ipc>, IpcError> {
    waitset
        .attach_interval(period)
        .map_err(|e| IpcError::new("attach", e))
}

/// Waits on `waitset` for an event or `timeout`; `Ok(false)` only when
/// SIGINT or SIGTERM asks the role to stop.
///
/// Any other signal that interrupts the wait goes on: a stop and continue
/// (SIGSTOP, SIGTSTP, then SIGCONT, as a debugger, job control or a cgroup
/// freezer does) returns the wait early with `Interrupt`, and so does a
/// signal whose handler [`absorb_signals`] installed. iceoryx2 notes a
/// termination request in its signal handler and reports it at the start of
/// the next wait, so a SIGTERM that interrupted this one is seen by the next.
pub fn wait_once(waitset: &WaitSet<Ipc>, timeout: Duration) -> Result<bool, IpcError> {
    if termination_requested() {
        return Ok(false);
    }
    match waitset.wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, timeout) {
        Ok(WaitSetRunResult::TerminationRequest) => Ok(false),
        Ok(_) => Ok(!termination_requested()),
        Err(e) => Err(IpcError::new("waitset wait", e)),
    }
}

/// A WaitSet that turns SIGINT and SIGTERM into a stop.
pub fn waitset() -> Result<WaitSet<Ipc>, IpcError> {
    WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(|e| IpcError::new("waitset", e))
}
