//! A mission manager's goal against a planner restart, with `slipnav run`
//! as a script drives it: a peer publishes a goal on `planner/goal`, the
//! planner accepts it (a plan names it), the planner is SIGKILLed, and the
//! run is judged against the goal in force. With its checkpoint the
//! restarted planner resumes the peer's goal and the run reaches it; with
//! the checkpoint wiped it goes back to `--goal`, and the run says the
//! rover arrived at another goal (exit 8).
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test harness: a failed set-up aborts the test"
)]

use slipnav::nodes::inject::signal_role;
use slipnav::nodes::ipc::{Endpoint, GOAL_QOS, PLAN_QOS, Sender, SliceReceiver, monotonic_ns};
use slipnav_interfaces::{Goal, PLAN_VALID, PLAN_WAITING, PlanHeader, Waypoint, service};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;

const TEST_DOMAIN: &str = "slipnav_goaltest_";
/// One system at a time: each has five processes and the machine two cores.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
/// The launcher's own goal, and the mission manager's, 4 m from it.
const RUN_GOAL: [f64; 2] = [5.0, 5.0];
const PEER_GOAL: [f64; 2] = [5.0, 1.0];

/// A `slipnav run` of its own, and a mission manager beside it.
struct Mission {
    run: Option<Child>,
    endpoint: Endpoint,
    json: PathBuf,
    svg: PathBuf,
    _node: iceoryx2::prelude::Node<slipnav::nodes::ipc::Ipc>,
    goals: Sender<Goal>,
    plans: SliceReceiver<Waypoint, PlanHeader>,
}

impl Mission {
    fn start(name: &str) -> Self {
        let endpoint = Endpoint {
            service_prefix: format!("{name}{}", std::process::id()),
            domain: Some(TEST_DOMAIN.to_string()),
        };
        let dir = std::env::temp_dir();
        let json = dir.join(format!("slipnav-{name}-{}.json", std::process::id()));
        let svg = dir.join(format!("slipnav-{name}-{}.svg", std::process::id()));
        let goal = format!("{},{}", RUN_GOAL[0], RUN_GOAL[1]);
        let run = Command::new(env!("CARGO_BIN_EXE_slipnav"))
            .args([
                "run",
                "--headless",
                "--kind",
                "rough",
                "--seed",
                "3",
                "--size-m",
                "6",
            ])
            .args([
                "--start",
                "1,1",
                "--goal",
                &goal,
                "--speed-up",
                "25",
                "--timeout-s",
                "180",
            ])
            .args([
                "--service-prefix",
                &endpoint.service_prefix,
                "--domain",
                TEST_DOMAIN,
            ])
            .arg("--json")
            .arg(&json)
            .arg("--svg")
            .arg(&svg)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start slipnav run");
        // The mission manager: a goal publisher and a plan subscriber.
        let node = endpoint.node("slipnav-goaltest").unwrap();
        let goals = Sender::open(&node, &endpoint, service::PLANNER_GOAL, GOAL_QOS).unwrap();
        let plans = SliceReceiver::open(&node, &endpoint, service::PLANNER_PLAN, PLAN_QOS).unwrap();
        Self {
            run: Some(run),
            endpoint,
            json,
            svg,
            _node: node,
            goals,
            plans,
        }
    }

    /// Every plan that came since the last call, with its publisher.
    fn plans(&self) -> Vec<(u128, PlanHeader)> {
        let mut out = Vec::new();
        while self
            .plans
            .receive_with_origin(|origin, h, _| out.push((origin, *h)))
            .unwrap()
        {}
        out
    }

    /// Waits up to `timeout` for a plan that satisfies `want`.
    fn wait_for(
        &self,
        timeout: Duration,
        mut want: impl FnMut(u128, &PlanHeader) -> bool,
    ) -> (u128, PlanHeader) {
        let end = monotonic_ns() + timeout.as_nanos() as u64;
        while monotonic_ns() < end {
            if let Some(found) = self.plans().into_iter().find(|(o, h)| want(*o, h)) {
                return found;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("no such plan within {timeout:?}");
    }

    /// Publishes the peer's goal and waits for a plan that names it.
    fn send_peer_goal(&self) -> (u128, PlanHeader) {
        self.wait_for(Duration::from_secs(60), |_, h| {
            h.status & PLAN_VALID != 0 && h.status & PLAN_WAITING == 0
        });
        // The launcher sends its goal every 0.5 s until it sees a plan:
        // one of those still on its way must not overtake the peer's.
        std::thread::sleep(Duration::from_secs(1));
        let stamp = self.goals.stamps.next(f64::NAN);
        self.goals
            .send(Goal {
                stamp,
                x_m: PEER_GOAL[0],
                y_m: PEER_GOAL[1],
            })
            .unwrap();
        let accepted = self.wait_for(Duration::from_secs(30), |_, h| self.names_peer_goal(h));
        assert_eq!(
            (accepted.1.goal_x_m, accepted.1.goal_y_m),
            (PEER_GOAL[0], PEER_GOAL[1])
        );
        accepted
    }

    fn names_peer_goal(&self, h: &PlanHeader) -> bool {
        let publisher = u128::from(h.goal_publisher_hi) << 64 | u128::from(h.goal_publisher_lo);
        publisher == self.goals.publisher_id() && h.goal_seq == self.goals.stamps.last()
    }

    /// The planner's checkpoint in the run's directory.
    fn planner_checkpoint(&self) -> PathBuf {
        let pid = self.run.as_ref().unwrap().id();
        let prefix = format!("slipnav-run-{pid}-");
        let dir = std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .flatten()
            .find(|e| e.file_name().to_string_lossy().starts_with(&prefix))
            .expect("the run's directory");
        dir.path().join("planner.checkpoint")
    }

    /// SIGKILLs the planner through its heartbeat's pid; when the kill went out.
    fn kill_planner(&self) -> u64 {
        signal_role(&self.endpoint, "planner", rustix::process::Signal::KILL).unwrap();
        monotonic_ns()
    }

    /// Waits for the run to end: its exit code, stderr and JSON record.
    fn finish(&mut self) -> (Option<i32>, String, serde_json::Value) {
        let out = self.run.take().unwrap().wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        let json = std::fs::read_to_string(&self.json).unwrap_or_default();
        let record = serde_json::from_str(&json).unwrap_or(serde_json::Value::Null);
        (out.status.code(), stderr, record)
    }
}

impl Drop for Mission {
    fn drop(&mut self) {
        if let Some(mut run) = self.run.take() {
            let _ = rustix::process::kill_process(
                rustix::process::Pid::from_child(&run),
                rustix::process::Signal::TERM,
            );
            let _ = run.wait();
        }
        let _ = std::fs::remove_file(&self.json);
        let _ = std::fs::remove_file(&self.svg);
    }
}

fn publisher_hex(id: u128) -> String {
    format!("{id:032x}")
}

#[test]
fn a_peer_s_goal_survives_a_sigkill_of_the_planner_and_the_run_reaches_it() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut mission = Mission::start("goalkeep");
    let (old_planner, _) = mission.send_peer_goal();
    let killed = mission.kill_planner();
    // The restarted planner (another publisher) plans to the peer's goal:
    // its position, its publisher and its sequence number.
    let (new_planner, resumed) = mission.wait_for(Duration::from_secs(30), |origin, h| {
        origin != old_planner && h.stamp.monotonic_ns > killed && h.status & PLAN_WAITING == 0
    });
    assert!(
        mission.names_peer_goal(&resumed),
        "the restarted planner went back to another goal: {resumed:?}"
    );
    assert_eq!((resumed.goal_x_m, resumed.goal_y_m), (PEER_GOAL[0], PEER_GOAL[1]));
    // And every plan it makes after names it, to the end of the mission.
    let mut later = 0;
    loop {
        let plans = mission.plans();
        for (origin, h) in plans.iter().filter(|(o, _)| *o == new_planner) {
            assert!(
                mission.names_peer_goal(h),
                "plan {} of {origin:x}: {h:?}",
                h.stamp.seq
            );
            later += 1;
        }
        if mission.run.as_mut().unwrap().try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let (code, stderr, record) = mission.finish();
    println!("restarted planner: {later} more plans, all to the peer's goal; {stderr}");
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(record["reached_goal"], true, "{record}");
    assert_eq!(record["outcome"], "reached_goal");
    let goal = &record["goal_in_force"];
    assert_eq!(
        (goal["x_m"].as_f64(), goal["y_m"].as_f64()),
        (Some(PEER_GOAL[0]), Some(PEER_GOAL[1]))
    );
    assert_eq!(goal["publisher"], publisher_hex(mission.goals.publisher_id()));
    assert_eq!(goal["seq"], 1);
    assert!(record["goal_miss_m"].as_f64().unwrap() <= 0.1, "{record}");
    assert!(record["faults"]["role_restarts"].as_u64().unwrap() >= 1);
    assert_eq!(record["goal_regressions"], 0, "a plan named an older goal");
}

#[test]
fn a_run_whose_rover_ends_at_another_goal_than_the_goal_in_force_is_not_reached() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut mission = Mission::start("goallost");
    mission.send_peer_goal();
    // The checkpoint lost (a fault of the disk, say): the restarted planner
    // knows only its own --goal, and the rover drives there.
    let checkpoint = mission.planner_checkpoint();
    assert!(
        checkpoint.exists(),
        "no planner checkpoint at {}",
        checkpoint.display()
    );
    std::fs::write(&checkpoint, [0u8; 64]).unwrap();
    mission.kill_planner();
    let (code, stderr, record) = mission.finish();
    println!("{stderr}");
    assert_eq!(code, Some(8), "{stderr}");
    assert_eq!(record["reached_goal"], false, "{record}");
    assert_eq!(record["outcome"], "other_goal");
    assert_eq!(record["exit_code"], 8);
    let goal = &record["goal_in_force"];
    assert_eq!(
        (goal["x_m"].as_f64(), goal["y_m"].as_f64()),
        (Some(PEER_GOAL[0]), Some(PEER_GOAL[1]))
    );
    assert!(
        record["goal_regressions"].as_u64().unwrap() > 0,
        "the forgotten goal shows"
    );
    let miss = record["goal_miss_m"].as_f64().unwrap();
    assert!((miss - 4.0).abs() < 0.2, "arrived {miss} m from the peer's goal");
    let arrived = &record["arrived_at"];
    let at = [arrived["x_m"].as_f64().unwrap(), arrived["y_m"].as_f64().unwrap()];
    assert!((at[0] - RUN_GOAL[0]).hypot(at[1] - RUN_GOAL[1]) <= 0.1, "{at:?}");
    // One line on stderr, naming the goal in force.
    let line = stderr.trim_end();
    assert_eq!(line.lines().count(), 1, "{stderr}");
    assert!(
        line.starts_with("slipnav: error: the rover arrived at ("),
        "{line}"
    );
    assert!(
        line.contains("from the goal in force (5, 1) m, goal 1 of publisher"),
        "{line}"
    );
}
