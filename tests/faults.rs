//! Fault tolerance with real processes: the roles are started by this test
//! (the crate's `slipnav` binary), killed with SIGKILL at random moments,
//! reaped and started again, flooded and fed corrupt input, while the test
//! watches the plans and heartbeats over iceoryx2.
//!
//! Times are measured and printed (`cargo test -- --nocapture`), never
//! asserted: a deadline here is behaviour (a stale flag, a fallback), and
//! the figures go to README.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test harness: a failed set-up aborts the test"
)]

use slipnav::nodes::health::open_health_receiver;
use slipnav::nodes::ipc::{Endpoint, PLAN_QOS, SliceReceiver, monotonic_ns};
use slipnav::rng::SplitMix64;
use slipnav_interfaces::{
    Heartbeat, PLAN_DEGRADED, PLAN_HOLD, PLAN_STALE, PLAN_VALID, PlanHeader, REJECT_MAP_CHECKSUM, Waypoint,
    service,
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
    children: [Option<Child>; 4],
}

impl System {
    fn start(name: &str, deadline_s: f64) -> Self {
        let endpoint = Endpoint {
            service_prefix: format!("{name}{}", std::process::id()),
            domain: Some(TEST_DOMAIN.to_string()),
        };
        let mut system = Self {
            endpoint,
            deadline_s,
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
            "map-producer" => args.extend(map.map(String::from)),
            "sim-rover" => {
                args.extend(map.map(String::from));
                args.extend(mission.map(String::from));
                args.extend(["--speed-up".into(), "10".into()]);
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
    fn wait_for(&self, timeout: Duration, want: impl Fn(&PlanHeader) -> bool) -> Option<(PlanHeader, u64)> {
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
