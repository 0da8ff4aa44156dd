//! A C peer against a running planner. `tests/c/peer.c` is written from
//! `interfaces/include/slipnav.h` and `slipnav_checksum.h` alone: it makes
//! a full map message (header and elevations, stamped, with its checksum)
//! and reads a plan message. This test compiles it with the system's `cc`,
//! starts `slipnav planner`, and carries the C program's bytes over real
//! iceoryx2 services: the map on `terrain/map` and the plan back from
//! `planner/plan`, as opaque bytes registered under the header's type
//! names, sizes and alignments, which is what iceoryx2's C bindings would
//! do for the C program (they are not built here). The planner must take
//! the C map (its checksum valid), plan on exactly it (the plan's map
//! digest is the one the C program computed), and the C program must read
//! the plan; a C map with its checksum one bit off is refused.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test harness: a failed set-up aborts the test"
)]

use iceoryx2::prelude::*;
use slipnav::nodes::health::open_health_receiver;
use slipnav::nodes::ipc::{Endpoint, MAP_QOS, PLAN_QOS, SliceReceiver, SliceSender, monotonic_ns};
use slipnav_interfaces::{
    PLAN_VALID, PLAN_WAITING, REJECT_MAP_CHECKSUM, SIZE_MAP_HEADER, SIZE_PLAN_HEADER, SIZE_WAYPOINT, service,
};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const TEST_DOMAIN: &str = "slipnav_cpeertest_";

/// A map header as the C program wrote it: bytes, under the header's type
/// name (`SLIPNAV_TYPE_NAME_MAP_HEADER`), size and alignment.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[repr(align(8))]
#[type_name("slipnav.MapHeader.v5")]
struct MapHeaderBytes([u8; SIZE_MAP_HEADER]);

/// A plan header as bytes (`SLIPNAV_TYPE_NAME_PLAN_HEADER`).
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[repr(align(8))]
#[type_name("slipnav.PlanHeader.v5")]
struct PlanHeaderBytes([u8; SIZE_PLAN_HEADER]);

/// A waypoint as bytes (`SLIPNAV_TYPE_NAME_WAYPOINT`, alignment 4).
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[repr(align(4))]
#[type_name("slipnav.Waypoint.v5")]
struct WaypointBytes([u8; SIZE_WAYPOINT]);

impl Default for MapHeaderBytes {
    fn default() -> Self {
        Self([0; SIZE_MAP_HEADER])
    }
}

impl Default for PlanHeaderBytes {
    fn default() -> Self {
        Self([0; SIZE_PLAN_HEADER])
    }
}

fn interfaces_include() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("interfaces/include")
}

/// The header's `#define NAME "value"`.
fn header_string(name: &str) -> String {
    let header = std::fs::read_to_string(interfaces_include().join("slipnav.h")).unwrap();
    header
        .lines()
        .find_map(|l| l.strip_prefix(&format!("#define {name} \"")))
        .and_then(|v| v.strip_suffix('"'))
        .unwrap_or_else(|| panic!("{name} missing"))
        .to_string()
}

/// Compiles tests/c/peer.c against the interfaces' headers only.
fn compile_peer(dir: &Path) -> PathBuf {
    let exe = dir.join("peer");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/peer.c");
    let out = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-I"])
        .arg(interfaces_include())
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("the system C compiler `cc` runs");
    assert!(
        out.status.success(),
        "cc failed on tests/c/peer.c: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Runs the C peer; its stdout.
fn peer(exe: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(exe).args(args).output().expect("the C peer runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).trim().to_string(),
    )
}

struct Planner(Child);

impl Drop for Planner {
    fn drop(&mut self) {
        let _ = rustix::process::kill_process(
            rustix::process::Pid::from_child(&self.0),
            rustix::process::Signal::TERM,
        );
        let _ = self.0.wait();
    }
}

#[test]
fn a_c_peer_publishes_a_map_the_planner_takes_and_reads_the_plan_made_on_it() {
    for (name, rust) in [
        ("SLIPNAV_TYPE_NAME_MAP_HEADER", "slipnav.MapHeader.v5"),
        ("SLIPNAV_TYPE_NAME_PLAN_HEADER", "slipnav.PlanHeader.v5"),
        ("SLIPNAV_TYPE_NAME_WAYPOINT", "slipnav.Waypoint.v5"),
    ] {
        assert_eq!(
            header_string(name),
            rust,
            "the byte types carry the header's names"
        );
    }
    let dir = std::env::temp_dir().join(format!("slipnav-c-peer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = compile_peer(&dir);
    let endpoint = Endpoint {
        service_prefix: format!("cpeer{}", std::process::id()),
        domain: Some(TEST_DOMAIN.to_string()),
    };
    let _planner = Planner(
        Command::new(env!("CARGO_BIN_EXE_slipnav"))
            .args([
                "planner",
                "--service-prefix",
                &endpoint.service_prefix,
                "--domain",
                TEST_DOMAIN,
            ])
            .args([
                "--start",
                "0.5,0.5",
                "--goal",
                "3.5,3.5",
                "--max-runtime-s",
                "120",
            ])
            .args(["--map-deadline-s", "60", "--estimate-deadline-s", "60"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start the planner"),
    );
    let node = endpoint.node("slipnav-cpeertest").unwrap();
    let maps: SliceSender<f32, MapHeaderBytes> =
        SliceSender::open(&node, &endpoint, service::TERRAIN_MAP, MAP_QOS, 40 * 40).unwrap();
    let plans: SliceReceiver<WaypointBytes, PlanHeaderBytes> =
        SliceReceiver::open(&node, &endpoint, service::PLANNER_PLAN, PLAN_QOS).unwrap();
    // Where the plan's status lies in its bytes.
    let status_at = slipnav_interfaces::LAYOUTS
        .iter()
        .find(|l| l.name == "PlanHeader")
        .and_then(|l| l.fields.iter().find(|f| f.name == "status"))
        .map(|f| f.offset)
        .unwrap();
    let map_file = dir.join("map.bin");
    let plan_file = dir.join("plan.bin");
    let map_path = map_file.to_str().unwrap();
    // Publishes one C map message with sequence number `seq`; its digest.
    let publish = |seq: u64, corrupt: bool| {
        let seq = seq.to_string();
        let mut args = vec!["map", map_path, &seq];
        if corrupt {
            args.push("corrupt");
        }
        let (ok, digest) = peer(&exe, &args);
        assert!(ok, "the C peer could not write its map");
        let bytes = std::fs::read(&map_file).unwrap();
        let mut header = MapHeaderBytes::default();
        header.0.copy_from_slice(&bytes[..SIZE_MAP_HEADER]);
        let elevations: Vec<f32> = bytes[SIZE_MAP_HEADER..]
            .chunks_exact(4)
            .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        assert_eq!(elevations.len(), 40 * 40);
        maps.send(header, &elevations).unwrap();
        digest
    };
    // The planner may not be subscribed yet (iceoryx2 hands history to a
    // late subscriber only at the next send): a fresh map every 0.5 s
    // until a plan on it comes.
    let end = monotonic_ns() + 60_000_000_000;
    let mut seq = 0;
    let mut found = None;
    while found.is_none() && monotonic_ns() < end {
        seq += 1;
        let digest = publish(seq, false);
        let until = monotonic_ns() + 500_000_000;
        while found.is_none() && monotonic_ns() < until {
            plans
                .receive_with(|header, waypoints| {
                    let status = u32::from_ne_bytes(header.0[status_at..status_at + 4].try_into().unwrap());
                    if status & PLAN_VALID != 0 && status & PLAN_WAITING == 0 {
                        let mut bytes = header.0.to_vec();
                        for w in waypoints {
                            bytes.extend_from_slice(&w.0);
                        }
                        found = Some((bytes, digest.clone()));
                    }
                })
                .unwrap();
            std::thread::sleep(Duration::from_millis(5));
        }
    }
    let (bytes, digest) = found.expect("a valid plan on the C peer's map");
    std::fs::write(&plan_file, &bytes).unwrap();
    let (ok, said) = peer(&exe, &["plan", plan_file.to_str().unwrap(), &digest]);
    println!("C peer: {said}");
    assert!(ok, "the C peer refused the plan: {said}");
    assert!(
        said.contains("goal (3.50, 3.50) m") && said.contains("on the map sent"),
        "{said}"
    );
    // A peer that subscribes later, while the planner has nothing to
    // replan, still gets the current plan: the planner hands its history
    // to new subscribers at every wake-up (iceoryx2 0.10 would wait for
    // its next send).
    let late: SliceReceiver<WaypointBytes, PlanHeaderBytes> =
        SliceReceiver::open(&node, &endpoint, service::PLANNER_PLAN, PLAN_QOS).unwrap();
    let end = monotonic_ns() + 5_000_000_000;
    let mut got = false;
    while !got && monotonic_ns() < end {
        got = late.receive_with(|_, _| ()).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(got, "a late plan subscriber got no plan");
    // A map whose checksum is one bit off is refused, and counted.
    let beats = open_health_receiver(&node, &endpoint, "planner").unwrap();
    publish(seq + 1, true);
    let end = monotonic_ns() + 10_000_000_000;
    let mut refused = 0;
    while refused == 0 && monotonic_ns() < end {
        while let Some(beat) = beats.receive().unwrap() {
            refused = beat.rejected[REJECT_MAP_CHECKSUM];
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(refused, 1, "the corrupt C map was not refused for its checksum");
    std::fs::remove_dir_all(&dir).unwrap();
}
