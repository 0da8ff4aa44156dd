//! The roles' processes: starting one with its error line read aside,
//! reaping and restarting the dead after their back-off, and stopping all.

use super::options::{FIRST_BACKOFF_NS, HEALTHY_RUN_NS, LaunchOptions, MAX_BACKOFF_NS, MAX_RESTARTS, ROLES};
use crate::nodes::ipc::monotonic_ns;
use crate::nodes::{EXIT_CONFIGURATION, RoleError};
use crate::system::run_record::RunRecord;
use std::io::BufRead as _;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

#[derive(Debug)]
pub(super) struct ErrorLine {
    last: Arc<Mutex<Option<String>>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl ErrorLine {
    fn watch(child: &mut Child) -> Self {
        let last = Arc::new(Mutex::new(None));
        let reader = child.stderr.take().map(|stderr| {
            let last = Arc::clone(&last);
            std::thread::spawn(move || {
                // Ends at the end of the pipe, when the role has exited.
                for line in std::io::BufReader::new(stderr).lines() {
                    let Ok(line) = line else { break };
                    match line.strip_prefix("slipnav: error: ") {
                        Some(message) => {
                            if let Ok(mut slot) = last.lock() {
                                *slot = Some(message.to_string());
                            }
                        }
                        None => eprintln!("{line}"),
                    }
                }
            })
        });
        Self { last, reader }
    }

    /// The role's error line, once it has exited (its stderr read to the end).
    fn take(mut self) -> Option<String> {
        if let Some(reader) = self.reader.take() {
            let _ = reader.join();
        }
        self.last.lock().ok().and_then(|mut slot| slot.take())
    }
}

/// One role's process and its restart bookkeeping.
#[derive(Debug)]
pub(super) struct RoleProcess {
    pub(super) index: usize,
    pub(super) child: Option<Child>,
    pub(super) errors: Option<ErrorLine>,
    /// Restarts since the role last ran a second (its crash loop).
    pub(super) restarts: u32,
    pub(super) restart_at_ns: Option<u64>,
    pub(super) spawned_ns: u64,
    pub(super) backoff_ns: u64,
}

/// The map producer's journal of revealed terrain, the planner's goal in
/// force and the sim-rover's checkpoint for one run (restart recovery): in
/// a directory of the run's own, removed after the run.
pub(super) fn journal_dir() -> PathBuf {
    std::env::temp_dir().join(format!("slipnav-run-{}-{}", std::process::id(), monotonic_ns()))
}

/// The planner's checkpoint (its goal in force) in a run's directory.
pub const PLANNER_CHECKPOINT: &str = "planner.checkpoint";

pub(super) fn spawn(
    options: &LaunchOptions,
    index: usize,
    journal: &std::path::Path,
) -> Result<(Child, ErrorLine), RoleError> {
    let role = ROLES[index];
    let mut command = Command::new(&options.exe);
    match role {
        "map-producer" => command.arg(role).arg("--checkpoint").arg(journal),
        "sim-rover" => command
            .arg(role)
            .arg("--checkpoint")
            .arg(journal.with_file_name("sim-rover.checkpoint")),
        "planner" => command
            .arg(role)
            .arg("--checkpoint")
            .arg(journal.with_file_name(PLANNER_CHECKPOINT)),
        _ => command.arg(role),
    };
    command
        .args([
            "--service-prefix",
            &options.endpoint.service_prefix,
            "--exit-with-parent",
        ])
        .args(&options.common_args)
        .args(&options.role_args[index])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(domain) = &options.endpoint.domain {
        command.args(["--domain", domain]);
    }
    let mut child = command
        .spawn()
        .map_err(|e| RoleError::Setup(format!("cannot start {role} ({}): {e}", options.exe.display())))?;
    let errors = ErrorLine::watch(&mut child);
    Ok((child, errors))
}

/// Sends SIGTERM, waits up to `grace`, then SIGKILL; always reaps.
pub(super) fn stop(children: &mut [RoleProcess], grace: Duration) {
    for child in children.iter().filter_map(|p| p.child.as_ref()) {
        let _ = rustix::process::kill_process(
            rustix::process::Pid::from_child(child),
            rustix::process::Signal::TERM,
        );
    }
    let deadline = monotonic_ns() + grace.as_nanos() as u64;
    for child in children.iter_mut().filter_map(|p| p.child.as_mut()) {
        loop {
            match child.try_wait() {
                Ok(Some(_)) | Err(_) => break,
                Ok(None) if monotonic_ns() >= deadline => {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            }
        }
    }
    // Every role has exited: its stderr is read to the end. Error lines of
    // roles stopped here are not repeated (the run's own line says why it
    // ended; a role refusing the same configuration says the same).
    for process in children.iter_mut() {
        let _ = process.errors.take().and_then(ErrorLine::take);
    }
}

/// Reaps dead roles and starts them again after their back-off; the role
/// given up on, if any.
pub(super) fn supervise(
    options: &LaunchOptions,
    children: &mut [RoleProcess],
    now: u64,
    record: &mut RunRecord,
    journal: &std::path::Path,
) -> Result<Option<(String, String)>, RoleError> {
    for process in children.iter_mut() {
        let role = ROLES[process.index];
        if let Some(child) = process.child.as_mut()
            && let Ok(Some(status)) = child.try_wait()
        {
            process.child = None;
            let line = process.errors.take().and_then(ErrorLine::take);
            if status.code() == Some(i32::from(EXIT_CONFIGURATION)) {
                let line = line.unwrap_or_else(|| format!("{role} refused its configuration ({status})"));
                record.config_failure = Some((role.to_string(), line));
                return Ok(None);
            }
            let said = line.map_or_else(String::new, |l| format!(": {l}"));
            record
                .role_exits
                .push((role.to_string(), format!("{status}{said}")));
            if now.saturating_sub(process.spawned_ns) >= HEALTHY_RUN_NS {
                process.backoff_ns = FIRST_BACKOFF_NS;
                process.restarts = 0;
            }
            if process.restarts >= MAX_RESTARTS {
                return Ok(Some((role.to_string(), status.to_string())));
            }
            process.restart_at_ns = Some(now + process.backoff_ns);
            process.backoff_ns = (process.backoff_ns * 2).min(MAX_BACKOFF_NS);
        }
        if process.child.is_none() && process.restart_at_ns.is_some_and(|at| now >= at) {
            let (child, errors) = spawn(options, process.index, journal)?;
            process.child = Some(child);
            process.errors = Some(errors);
            process.restart_at_ns = None;
            process.restarts += 1;
            process.spawned_ns = now;
            record.role_restarts += 1;
        }
    }
    Ok(None)
}
