//! Fault tolerance with real processes: the roles are started by this test
//! (the crate's `slipnav` binary), killed with SIGKILL at random moments,
//! reaped and started again, flooded and fed corrupt input, while the test
//! watches the plans and heartbeats over iceoryx2.
//!
//! Times are measured and printed (`cargo test -- --nocapture`), never
//! asserted: a deadline here is behaviour (a stale flag, a fallback), and
//! the figures go to docs/faults.md.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test harness: a failed set-up aborts the test"
)]

use slipnav::nodes::health::open_health_receiver;
use slipnav::nodes::ipc::{Endpoint, PLAN_QOS, Receiver, STATE_QOS, SliceReceiver, monotonic_ns};
use slipnav::nodes::launcher::{LaunchOptions, launch};
use slipnav::rng::SplitMix64;
use slipnav_interfaces::{
    Heartbeat, PLAN_DEGRADED, PLAN_HOLD, PLAN_STALE, PLAN_TRUNCATED, PLAN_VALID, PLAN_WAITING, PlanHeader,
    REJECT_MAP_CHECKSUM, ROVER_DRIVING, ROVER_HOLDING, RoverState, Waypoint, service,
};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;

const TEST_DOMAIN: &str = "slipnav_faulttest_";
const ROLES: [&str; 4] = ["planner", "estimator", "map-producer", "sim-rover"];
/// One system at a time: each has four processes and the machine two cores.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
/// The planner's deadlines in these tests.
const DEADLINE_S: f64 = 0.3;

fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_slipnav"))
}

/// Four roles of one system, started and restarted by the test.
struct System {
    endpoint: Endpoint,
    deadline_s: f64,
    speed_up: f64,
    journal: PathBuf,
    sim_checkpoint: PathBuf,
    children: [Option<Child>; 4],
}

impl System {
    fn start(name: &str, deadline_s: f64) -> Self {
        Self::start_at(name, deadline_s, 10.0)
    }

    fn start_at(name: &str, deadline_s: f64, speed_up: f64) -> Self {
        let endpoint = Endpoint {
            service_prefix: format!("{name}{}", std::process::id()),
            domain: Some(TEST_DOMAIN.to_string()),
        };
        let journal = std::env::temp_dir().join(format!("slipnav-{name}-{}.journal", std::process::id()));
        let _ = std::fs::remove_file(&journal);
        let sim_checkpoint = journal.with_extension("rover");
        let _ = std::fs::remove_file(&sim_checkpoint);
        let mut system = Self {
            endpoint,
            deadline_s,
            speed_up,
            journal,
            sim_checkpoint,
            children: [None, None, None, None],
        };
        for i in 0..ROLES.len() {
            system.spawn(i);
        }
        system
    }

    fn role_args(&self, role: &str) -> Vec<String> {
        let map = ["--kind", "rough", "--seed", "3", "--size-m", "6"];
        let mission = ["--start", "1,1", "--goal", "5,5"];
        let deadline = self.deadline_s.to_string();
        let mut args: Vec<String> = vec![
            role.into(),
            "--service-prefix".into(),
            self.endpoint.service_prefix.clone(),
        ];
        args.extend([
            "--domain".to_string(),
            TEST_DOMAIN.to_string(),
            "--max-runtime-s".into(),
            "600".into(),
        ]);
        match role {
            "planner" => {
                args.extend(mission.map(String::from));
                args.extend(["--map-deadline-s".into(), deadline.clone()]);
                args.extend(["--estimate-deadline-s".into(), deadline]);
            }
            "map-producer" => {
                args.extend(map.map(String::from));
                args.extend(["--checkpoint".into(), self.journal.display().to_string()]);
            }
            "sim-rover" => {
                args.extend(map.map(String::from));
                args.extend(mission.map(String::from));
                args.extend(["--speed-up".into(), self.speed_up.to_string()]);
                args.extend(["--checkpoint".into(), self.sim_checkpoint.display().to_string()]);
            }
            _ => {}
        }
        args
    }

    fn spawn(&mut self, i: usize) {
        let child = Command::new(exe())
            .args(self.role_args(ROLES[i]))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start a role");
        self.children[i] = Some(child);
    }

    fn index(role: &str) -> usize {
        ROLES.iter().position(|r| *r == role).unwrap()
    }

    /// SIGKILL and reap.
    fn kill(&mut self, role: &str) {
        let mut child = self.children[Self::index(role)].take().expect("running");
        child.kill().unwrap();
        child.wait().unwrap();
    }

    fn restart(&mut self, role: &str) {
        self.spawn(Self::index(role));
    }

    fn pid(&self, role: &str) -> u32 {
        self.children[Self::index(role)].as_ref().unwrap().id()
    }

    /// SIGSTOP (`true`) or SIGCONT (`false`) to a role.
    fn freeze(&self, role: &str, stop: bool) {
        let pid = rustix::process::Pid::from_raw(self.pid(role) as i32).unwrap();
        let signal = if stop {
            rustix::process::Signal::STOP
        } else {
            rustix::process::Signal::CONT
        };
        rustix::process::kill_process(pid, signal).unwrap();
    }

    /// Every role still running (none crashed).
    fn assert_alive(&mut self) {
        for (i, child) in self.children.iter_mut().enumerate() {
            if let Some(child) = child {
                assert!(child.try_wait().unwrap().is_none(), "{} died", ROLES[i]);
            }
        }
    }
}

impl Drop for System {
    fn drop(&mut self) {
        for child in self.children.iter_mut().flatten() {
            let _ = rustix::process::kill_process(
                rustix::process::Pid::from_child(child),
                rustix::process::Signal::TERM,
            );
        }
        for child in self.children.iter_mut().flatten() {
            let _ = child.wait();
        }
        let _ = std::fs::remove_file(&self.journal);
        let _ = std::fs::remove_file(&self.sim_checkpoint);
    }
}

/// Watches the plan stream of a system.
struct PlanWatch {
    _node: iceoryx2::prelude::Node<slipnav::nodes::ipc::Ipc>,
    plans: SliceReceiver<Waypoint, PlanHeader>,
}

impl PlanWatch {
    fn new(endpoint: &Endpoint) -> Self {
        let node = endpoint.node("slipnav-faulttest").unwrap();
        let plans = SliceReceiver::open(&node, endpoint, service::PLANNER_PLAN, PLAN_QOS).unwrap();
        Self { _node: node, plans }
    }

    /// Waits up to `timeout` for a plan that satisfies `want`; returns it and when it came.
    fn wait_for(
        &self,
        timeout: Duration,
        mut want: impl FnMut(&PlanHeader) -> bool,
    ) -> Option<(PlanHeader, u64)> {
        let end = monotonic_ns() + timeout.as_nanos() as u64;
        while monotonic_ns() < end {
            let mut found = None;
            loop {
                let taken = self
                    .plans
                    .receive_with(|h, _| {
                        if found.is_none() && want(h) {
                            found = Some(*h);
                        }
                    })
                    .unwrap();
                if !taken {
                    break;
                }
            }
            if let Some(h) = found {
                return Some((h, monotonic_ns()));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        None
    }
}

const STARTUP: Duration = Duration::from_secs(60);
const WAIT: Duration = Duration::from_secs(30);

fn ms(ns: u64) -> f64 {
    ns as f64 * 1e-6
}

#[test]
fn killing_the_map_producer_fifty_times_never_stops_the_planner() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut system = System::start("faultmap", DEADLINE_S);
    let watch = PlanWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| {
            h.status & PLAN_VALID != 0 && h.status & PLAN_STALE == 0
        })
        .expect("a first valid plan");
    let mut rng = SplitMix64::new(2026);
    let (mut worst_stale_ms, mut worst_fresh_ms) = (0.0f64, 0.0f64);
    for round in 0..50 {
        std::thread::sleep(Duration::from_millis(20 + rng.next_u64() % 180));
        let planner_pid = system.pid("planner");
        system.kill("map-producer");
        let killed = monotonic_ns();
        // The last plan comes again, flagged stale.
        let (stale, at) = watch
            .wait_for(WAIT, |h| h.status & PLAN_STALE != 0)
            .unwrap_or_else(|| panic!("round {round}: no stale plan after the producer died"));
        // The last path stays, cut at the edge of the observed terrain, or
        // the rover holds where nothing ahead was observed.
        assert_ne!(
            stale.status & (PLAN_VALID | PLAN_HOLD),
            0,
            "round {round}: the last valid path stays, or the rover holds"
        );
        worst_stale_ms = worst_stale_ms.max(ms(at - killed));
        system.assert_alive();
        assert_eq!(system.pid("planner"), planner_pid);
        system.restart("map-producer");
        let restarted = monotonic_ns();
        // Fresh maps again: a plan that is not stale.
        let (_, at) = watch
            .wait_for(WAIT, |h| h.status & PLAN_STALE == 0 && h.status & PLAN_VALID != 0)
            .unwrap_or_else(|| panic!("round {round}: no fresh plan after the producer restarted"));
        worst_fresh_ms = worst_fresh_ms.max(ms(at - restarted));
    }
    system.assert_alive();
    println!(
        "producer killed 50 times: stale plan at most {worst_stale_ms:.0} ms after the kill \
         (deadline {:.0} ms), fresh plan at most {worst_fresh_ms:.0} ms after the restart",
        DEADLINE_S * 1e3
    );
}

#[test]
fn killing_the_estimator_falls_back_to_the_mean_curves() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut system = System::start("faultest", DEADLINE_S);
    let watch = PlanWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| h.status & PLAN_VALID != 0)
        .expect("a first plan");
    let mut rng = SplitMix64::new(7);
    for round in 0..10 {
        std::thread::sleep(Duration::from_millis(50 + rng.next_u64() % 200));
        system.kill("estimator");
        let (degraded, _) = watch
            .wait_for(WAIT, |h| h.status & PLAN_DEGRADED != 0)
            .unwrap_or_else(|| panic!("round {round}: no degraded plan without the estimator"));
        assert_eq!(
            degraded.selected_curve, -1,
            "round {round}: the mean curves without an estimator"
        );
        system.assert_alive();
        system.restart("estimator");
        watch
            .wait_for(WAIT, |h| h.status & PLAN_DEGRADED == 0)
            .unwrap_or_else(|| panic!("round {round}: still degraded after the estimator restarted"));
    }
    system.assert_alive();
}

#[test]
fn a_killed_planner_restarts_cleans_up_and_plans_again() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut system = System::start("faultplan", DEADLINE_S);
    let watch = PlanWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| h.status & PLAN_VALID != 0)
        .expect("a first plan");
    let mut rng = SplitMix64::new(11);
    let mut worst_ms = 0.0f64;
    for round in 0..10 {
        std::thread::sleep(Duration::from_millis(50 + rng.next_u64() % 200));
        system.kill("planner");
        // The killed planner is reaped: nothing it published is stamped later.
        let killed = monotonic_ns();
        system.restart("planner");
        let restarted = monotonic_ns();
        // A new planner counts from 1: its first valid plan. Plans the old
        // one published before it died may still be queued, with low seqs
        // too, so only a plan stamped after the kill counts; otherwise the
        // next kill could land while the new planner is still starting.
        let (_, at) = watch
            .wait_for(WAIT, |h| {
                h.status & PLAN_VALID != 0 && h.stamp.seq <= 3 && h.stamp.monotonic_ns > killed
            })
            .unwrap_or_else(|| panic!("round {round}: no valid plan from the restarted planner"));
        worst_ms = worst_ms.max(ms(at - restarted));
        system.assert_alive();
    }
    println!("planner killed 10 times: a valid plan at most {worst_ms:.0} ms after the restart");
}

/// `slipnav` with arguments; panics unless it succeeds.
fn slipnav_ok(args: &[&str]) -> String {
    let out = Command::new(exe()).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "slipnav {args:?} failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn a_flood_of_maps_and_corrupt_ones_leave_the_planner_on_the_newest_map() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // Deadlines of 5 s: a busy debug-build planner must not see the corrupt
    // maps as too old before it sees their checksums.
    let system = System::start("faultflood", 5.0);
    let watch = PlanWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| h.status & PLAN_VALID != 0)
        .expect("a first plan");
    let target = [
        "--service-prefix",
        &system.endpoint.service_prefix,
        "--domain",
        TEST_DOMAIN,
    ];
    // Corrupt maps are refused and counted in the planner's heartbeat.
    let mut args = vec!["inject"];
    args.extend(target);
    args.extend([
        "map",
        "--corrupt",
        "checksum",
        "--count",
        "4",
        "--interval-s",
        "0.05",
    ]);
    slipnav_ok(&args);
    let node = system.endpoint.node("slipnav-faulttest-health").unwrap();
    let beats = open_health_receiver(&node, &system.endpoint, "planner").unwrap();
    let end = monotonic_ns() + WAIT.as_nanos() as u64;
    let mut counted = 0;
    let mut last = Vec::new();
    while monotonic_ns() < end && counted < 4 {
        while let Some(beat) = beats.receive().unwrap() {
            let beat: Heartbeat = beat;
            counted = beat.rejected_counts()[REJECT_MAP_CHECKSUM];
            last = beat.rejected_counts().to_vec();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(counted, 4, "the planner counted the corrupt maps: {last:?}");

    // A flood at 10 times the normal rate (the rover here drives 0.16 m/s
    // wall time: a patch every 0.5 m is 0.3 Hz, so 10x is 3 Hz; at the demo's
    // speed-up 100, 3 Hz: flood at 30 Hz to cover both).
    let planner = system.pid("planner");
    let before = rss_kib(planner);
    let mut args = vec!["inject"];
    args.extend(target);
    args.extend(["flood", "--rate-hz", "30", "--seconds", "4", "--side", "16"]);
    let said = slipnav_ok(&args);
    let sent: u64 = said.split_whitespace().nth(1).unwrap().parse().unwrap();
    // The planner ends on the newest map: a plan that used the last flood patch.
    let (plan, _) = watch
        .wait_for(WAIT, |h| h.map_seq == sent && h.status & PLAN_VALID != 0)
        .expect("a plan on the newest flood map");
    let after = rss_kib(planner);
    println!(
        "flood: {sent} patches at 30 Hz; planner RSS {before} -> {after} KiB; last cycle {:.2} ms",
        ms(plan.cycle_ns)
    );
    assert!(
        after <= before + 2048,
        "planner memory grew from {before} to {after} KiB"
    );
}

#[test]
fn a_recorded_run_replays_bit_for_bit() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("slipnav-replay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let prefix = format!("faultreplay{}", std::process::id());
    let rec = dir.join("rec");
    let json = dir.join("run.json");
    let svg = dir.join("run.svg");
    slipnav_ok(&[
        "run",
        "--kind",
        "rough",
        "--seed",
        "4",
        "--size-m",
        "6",
        "--start",
        "1,1",
        "--goal",
        "5,4",
        "--speed-up",
        "200",
        "--headless",
        "--service-prefix",
        &prefix,
        "--domain",
        TEST_DOMAIN,
        "--record",
        rec.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let out = slipnav_ok(&["replay", rec.to_str().unwrap()]);
    // "replayed N inputs: K of K plans identical"
    let words: Vec<&str> = out.split_whitespace().collect();
    let (identical, of) = (words[3], words[5]);
    assert_eq!(identical, of, "{out}");
    assert!(of.parse::<u64>().unwrap() >= 5, "{out}");
    // A tampered recording does not replay as identical.
    let file = std::fs::read_dir(&rec)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with("planner-"))
        .unwrap();
    // Cut the last frame short by one byte: a cut at a frame boundary
    // would be a shorter but valid recording, so the cut must land inside
    // a frame for the replay to have to refuse it.
    let mut bytes = std::fs::read(&file).unwrap();
    bytes.pop();
    std::fs::write(&file, &bytes).unwrap();
    let tampered = Command::new(exe())
        .args(["replay", rec.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!tampered.status.success());
    let stderr = String::from_utf8_lossy(&tampered.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Watches the rover state stream of a system.
struct StateWatch {
    _node: iceoryx2::prelude::Node<slipnav::nodes::ipc::Ipc>,
    states: Receiver<RoverState>,
}

impl StateWatch {
    fn new(endpoint: &Endpoint) -> Self {
        let node = endpoint.node("slipnav-faulttest-states").unwrap();
        let states = Receiver::open(&node, endpoint, service::ROVER_STATE, STATE_QOS).unwrap();
        Self { _node: node, states }
    }

    /// The states that came in the next `span`.
    fn during(&self, span: Duration) -> Vec<RoverState> {
        let end = monotonic_ns() + span.as_nanos() as u64;
        let mut seen = Vec::new();
        while monotonic_ns() < end {
            while let Some(state) = self.states.receive().unwrap() {
                seen.push(state);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        seen
    }
}

#[test]
fn a_frozen_producer_holds_the_rover_at_the_observed_edge_and_it_resumes() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // Speed-up 50: 0.8 m/s wall time; the observed terrain reaches about
    // 3.5 m ahead of the rover, so an 8 s freeze outlasts it twice over.
    let system = System::start_at("faultfreeze", DEADLINE_S, 50.0);
    let watch = PlanWatch::new(&system.endpoint);
    let states = StateWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| h.status & PLAN_VALID != 0 && h.observed_cells > 0)
        .expect("a first plan on observed terrain");
    let driving = states.during(Duration::from_millis(500));
    assert!(
        driving.iter().any(|s| s.status == ROVER_DRIVING),
        "the rover drives"
    );
    system.freeze("map-producer", true);
    let frozen = states.during(Duration::from_secs(8));
    let cut = watch.wait_for(Duration::from_millis(100), |h| {
        h.status & (PLAN_HOLD | PLAN_TRUNCATED) != 0
    });
    system.freeze("map-producer", false);
    let resumed = states.during(Duration::from_secs(3));
    let odometer = |s: &[RoverState]| s.last().map_or(0.0, |s| s.odometer_m);
    let held = frozen.iter().filter(|s| s.status == ROVER_HOLDING).count();
    println!(
        "producer frozen 8 s at speed-up 50: {held} holding states of {}, odometer {:.2} -> {:.2} m, then {:.2} m after it resumed",
        frozen.len(),
        odometer(&driving),
        odometer(&frozen),
        odometer(&resumed)
    );
    assert!(held > 0, "the rover never held while the map was stale");
    assert_eq!(
        frozen.last().map(|s| s.status),
        Some(ROVER_HOLDING),
        "still holding at the end of the freeze"
    );
    assert!(cut.is_some() || held > 0);
    assert!(
        odometer(&resumed) > odometer(&frozen) + 0.05,
        "the rover did not resume once maps were fresh again"
    );
    assert!(resumed.iter().any(|s| s.status == ROVER_DRIVING));
}

#[test]
fn restarting_the_producer_or_the_planner_keeps_the_planner_s_map() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut system = System::start("faultknow", DEADLINE_S);
    let watch = PlanWatch::new(&system.endpoint);
    // Patches applied: the planner has observed true terrain.
    let (first, _) = watch
        .wait_for(STARTUP, |h| {
            h.status & PLAN_VALID != 0 && h.observed_cells >= 1024
        })
        .expect("a plan on observed terrain");
    // Freeze the rover, so that nothing new is revealed, and take the
    // planner's map from the last plan it makes (it has nothing to replan).
    system.freeze("sim-rover", true);
    let mut before = first;
    let _ = watch.wait_for(Duration::from_millis(1500), |h| {
        before = *h;
        false
    });
    // The producer dies and restarts (replaying its journal).
    system.kill("map-producer");
    let killed = monotonic_ns();
    system.restart("map-producer");
    let (after, _) = watch
        .wait_for(WAIT, |h| {
            h.stamp.monotonic_ns > killed && h.status & PLAN_STALE == 0 && h.map_seq <= 2
        })
        .expect("a fresh plan after the producer restarted");
    assert!(
        after.observed_cells >= before.observed_cells,
        "observed cells lost"
    );
    assert_eq!(
        after.map_rebuilds, before.map_rebuilds,
        "the producer's restart rebuilt the planner"
    );
    assert_eq!(after.map_digest, before.map_digest, "the planner's map changed");
    // The planner dies and restarts: it plans on the producer's knowledge,
    // which is the old planner's map, not on the prior.
    system.kill("planner");
    let killed = monotonic_ns();
    system.restart("planner");
    let (fresh, _) = watch
        .wait_for(WAIT, |h| {
            h.stamp.monotonic_ns > killed && h.status & PLAN_WAITING == 0
        })
        .expect("a plan from the restarted planner");
    assert_eq!(fresh.map_rebuilds, 1, "the new planner builds once");
    assert_eq!(
        fresh.map_digest, before.map_digest,
        "the new planner's map is not the old one's"
    );
    system.freeze("sim-rover", false);
    system.assert_alive();
}

/// An iceoryx2 domain used by one test process alone: on drop, every file
/// of it in `/dev/shm` and in iceoryx2's directory tree (three levels at
/// most) is removed. Only for a domain whose processes have all ended.
struct PrivateDomain(String);

impl Drop for PrivateDomain {
    fn drop(&mut self) {
        let mut dirs = vec![
            (PathBuf::from("/dev/shm"), 0),
            (std::env::temp_dir().join("iceoryx2"), 0),
        ];
        while let Some((dir, depth)) = dirs.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for entry in entries.flatten() {
                let path = entry.path();
                if entry.file_type().is_ok_and(|t| t.is_dir()) {
                    if depth < 2 {
                        dirs.push((path, depth + 1));
                    }
                } else if entry.file_name().to_string_lossy().starts_with(&self.0) {
                    let _ = std::fs::remove_file(path);
                }
            }
        }
    }
}

#[test]
fn a_role_killed_in_its_service_creation_window_starts_again() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let prefix = format!("faultcreate{}", std::process::id());
    let domain = format!("slipnav_create{}_", std::process::id());
    // The domain is this test's own: whatever the kills leave in it goes
    // with the test, pass or fail.
    let _cleanup = PrivateDomain(domain.clone());
    let role = |max_runtime: &str| {
        Command::new(exe())
            .args(["estimator", "--service-prefix", &prefix, "--domain", &domain])
            .args(["--max-runtime-s", max_runtime])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let stuck_files = || {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = std::env::temp_dir().join("iceoryx2").join("services");
        std::fs::read_dir(dir).map_or(0, |entries| {
            entries
                .flatten()
                .filter(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    name.starts_with(&domain)
                        && name.ends_with(".service")
                        && e.metadata()
                            .is_ok_and(|m| m.permissions().mode() & 0o777 == 0o600)
                })
                .count()
        })
    };
    let mut left_in_creation = 0;
    let mut kills = 0;
    // Kills from 0 to 79 ms after the start, 1 ms apart in two passes: the
    // role creates its services in that window. A creation lasts about a
    // millisecond and moves with the machine's load, so one pass of 40
    // kills hit none in about half the runs: at least 40 kills, then on
    // until two have landed inside a creation (at most 400).
    for round in 0..400u64 {
        if round >= 40 && left_in_creation >= 2 {
            break;
        }
        kills += 1;
        let mut child = role("60");
        std::thread::sleep(Duration::from_millis(2 * (round % 40) + (round / 40) % 2));
        child.kill().unwrap();
        child.wait().unwrap();
        left_in_creation += usize::from(stuck_files() > 0);
        let next = role("0.3").wait_with_output().unwrap();
        assert!(
            next.status.success(),
            "round {round}: the next start failed: {}",
            String::from_utf8_lossy(&next.stderr)
        );
    }
    println!(
        "{kills} kills in the creation window: {left_in_creation} left a service in creation, every next start succeeded"
    );
    assert!(left_in_creation > 0, "no kill landed inside a service creation");
}

#[test]
fn stopping_and_continuing_every_role_ends_none_and_restarts_none() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let endpoint = Endpoint {
        service_prefix: format!("faultstop{}", std::process::id()),
        domain: Some(TEST_DOMAIN.to_string()),
    };
    let map = ["--kind", "rough", "--seed", "3", "--size-m", "6"]
        .map(String::from)
        .to_vec();
    let mission = ["--start", "1,1", "--goal", "5,5"].map(String::from).to_vec();
    let mut sim = map.clone();
    sim.extend(mission.clone());
    sim.extend(["--speed-up".to_string(), "20".to_string()]);
    let options = LaunchOptions {
        exe: exe(),
        endpoint: endpoint.clone(),
        common_args: Vec::new(),
        role_args: [mission, Vec::new(), map, sim],
        goal_m: [5.0, 5.0],
        timeout: Duration::from_secs(300),
        stop_grace: Duration::from_secs(10),
        no_path_timeout: Duration::from_secs(60),
    };
    let stopper = std::thread::spawn(move || {
        let node = endpoint.node("slipnav-faulttest-stopper").unwrap();
        let beats: Vec<_> = ROLES
            .iter()
            .map(|role| open_health_receiver(&node, &endpoint, role).unwrap())
            .collect();
        let mut stopped = 0;
        for (role, receiver) in ROLES.iter().zip(&beats) {
            let end = monotonic_ns() + STARTUP.as_nanos() as u64;
            let mut pid = None;
            while pid.is_none() && monotonic_ns() < end {
                while let Some(beat) = receiver.receive().unwrap() {
                    pid = Some(beat.pid);
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let pid = pid.unwrap_or_else(|| panic!("no heartbeat of {role}"));
            let pid = rustix::process::Pid::from_raw(pid as i32).unwrap();
            for _ in 0..3 {
                rustix::process::kill_process(pid, rustix::process::Signal::STOP).unwrap();
                std::thread::sleep(Duration::from_millis(300));
                rustix::process::kill_process(pid, rustix::process::Signal::CONT).unwrap();
                std::thread::sleep(Duration::from_millis(300));
                stopped += 1;
            }
        }
        stopped
    });
    let record = launch(&options, &mut |_| {}).unwrap();
    let stopped = stopper.join().unwrap();
    println!(
        "{stopped} stops and continues: {} restarts, exits {:?}, reached the goal: {}",
        record.role_restarts, record.role_exits, record.reached_goal
    );
    assert_eq!(stopped, 12);
    assert!(
        record.role_exits.is_empty(),
        "a role exited: {:?}",
        record.role_exits
    );
    assert_eq!(record.role_restarts, 0);
    assert!(record.reached_goal, "{record:?}");
}

#[test]
fn a_killed_sim_rover_resumes_where_the_rover_stood() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut system = System::start("faultsim", DEADLINE_S);
    let watch = PlanWatch::new(&system.endpoint);
    let states = StateWatch::new(&system.endpoint);
    watch
        .wait_for(STARTUP, |h| h.status & PLAN_VALID != 0)
        .expect("a first plan");
    let mut seen = states.during(Duration::from_secs(2));
    let mut rng = SplitMix64::new(5);
    for _ in 0..5 {
        system.kill("sim-rover");
        system.restart("sim-rover");
        seen.extend(states.during(Duration::from_millis(1000 + rng.next_u64() % 1000)));
    }
    let driven = |s: &RoverState| s.odometer_m;
    let (first, last) = (seen.first().expect("states"), seen.last().expect("states"));
    // Across five restarts the rover never went back: odometer and sim
    // time never fall, and no state is farther than a step's travel from
    // the one before (a restart at the start would jump metres).
    let mut worst_jump = 0.0f64;
    for pair in seen.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(
            driven(b) >= driven(a),
            "the odometer fell from {} to {} m",
            driven(a),
            driven(b)
        );
        assert!(
            b.stamp.sim_time_s >= a.stamp.sim_time_s,
            "sim time fell from {} to {} s",
            a.stamp.sim_time_s,
            b.stamp.sim_time_s
        );
        let jump = (b.x_m - a.x_m).hypot(b.y_m - a.y_m);
        worst_jump = worst_jump.max(jump);
        assert!(
            jump <= (driven(b) - driven(a)) + 1e-6,
            "the rover moved {jump} m while driving {} m",
            driven(b) - driven(a)
        );
    }
    println!(
        "sim-rover killed 5 times: odometer {:.3} -> {:.3} m over {} states, largest step {worst_jump:.4} m",
        driven(first),
        driven(last),
        seen.len()
    );
    assert!(driven(last) > driven(first), "the rover did not drive on");
    system.assert_alive();
}

#[test]
fn an_empty_unreadable_shared_memory_file_of_a_dead_creator_is_removed() {
    use slipnav::nodes::ipc::{UNFINISHED_SHM_AGE, mend_unfinished_shm};
    use std::os::unix::fs::PermissionsExt as _;
    let prefix = format!("slipnav_mendtest{}_", std::process::id());
    let file = |name: &str, mode: u32, bytes: &[u8], age: Duration| {
        let path = PathBuf::from("/dev/shm").join(format!("{prefix}{name}"));
        std::fs::write(&path, bytes).unwrap();
        let made = std::time::SystemTime::now() - age;
        let f = std::fs::File::options().write(true).open(&path).unwrap();
        f.set_modified(made).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
        path
    };
    let old = UNFINISHED_SHM_AGE * 2;
    // What a creator killed between shm_open and ftruncate leaves.
    let dead = file("a.connection", 0o200, b"", old);
    // A creator still at work, a finished file, one with a size.
    let fresh = file("b.connection", 0o200, b"", Duration::ZERO);
    let readable = file("c.connection", 0o600, b"", old);
    let sized = file("d.connection", 0o200, b"0123", old);
    let removed = mend_unfinished_shm(&prefix, UNFINISHED_SHM_AGE);
    let exists = |p: &PathBuf| p.exists();
    let kept = [exists(&fresh), exists(&readable), exists(&sized)];
    for p in [&dead, &fresh, &readable, &sized] {
        let _ = std::fs::remove_file(p);
    }
    assert_eq!(removed, 1);
    assert!(!exists(&dead), "the dead creator's file is still there");
    assert_eq!(kept, [true; 3], "a file that is not a dead creator's was removed");
}
