//! The running system as real processes: the launcher starts the four roles
//! (this crate's `slipnav` binary) over iceoryx2, with a service prefix of
//! this test's own and an iceoryx2 domain for tests, and drives a short
//! mission over a ramp.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers: a failed set-up aborts the test"
)]

use slipnav::nodes::ipc::Endpoint;
use slipnav::nodes::launcher::{LaunchOptions, launch};
use slipnav::system::run_record::RunRecord;
use slipnav::terrain::{Dem, write_ascii_grid};
use slipnav_interfaces::MAP_KIND_PATCH;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The iceoryx2 domain of the system tests (the file prefix of their resources).
const TEST_DOMAIN: &str = "slipnav_systest_";

/// 4 m x 8 m at 0.1 m: level up to x = 2.5 m, a 6 degree climb to x = 5 m, level beyond.
fn ramp_dem() -> Dem {
    let (rows, cols, res) = (40, 80, 0.1);
    let rise = 6f64.to_radians().tan();
    let mut z = Vec::with_capacity(rows * cols);
    for _ in 0..rows {
        for c in 0..cols {
            let x = c as f64 * res;
            z.push(((x.clamp(2.5, 5.0) - 2.5) * rise) as f32);
        }
    }
    Dem::new(rows, cols, res, z).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slipnav-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Files of the test domain in the shared-memory and iceoryx2 directories.
fn domain_files() -> Vec<String> {
    let mut found = Vec::new();
    for root in [
        Path::new("/dev/shm").to_path_buf(),
        std::env::temp_dir().join("iceoryx2"),
    ] {
        let mut stack = vec![root];
        while let Some(dir) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for entry in entries.flatten() {
                let path = entry.path();
                if path.is_dir() {
                    stack.push(path);
                } else if entry.file_name().to_string_lossy().starts_with(TEST_DOMAIN) {
                    found.push(path.display().to_string());
                }
            }
        }
    }
    found
}

fn run_mission(dir: &Path, prefix: &str) -> RunRecord {
    let dem_path = dir.join("ramp.asc");
    std::fs::write(&dem_path, write_ascii_grid(&ramp_dem())).unwrap();
    let dem = dem_path.display().to_string();
    let mission = ["--start", "1,2", "--goal", "7,2"].map(String::from).to_vec();
    let mut sim_args = vec![
        "--dem".to_string(),
        dem.clone(),
        "--speed-up".to_string(),
        "200".to_string(),
    ];
    sim_args.extend(mission.clone());
    let options = LaunchOptions {
        exe: PathBuf::from(env!("CARGO_BIN_EXE_slipnav")),
        endpoint: Endpoint {
            service_prefix: prefix.to_string(),
            domain: Some(TEST_DOMAIN.to_string()),
        },
        common_args: Vec::new(),
        role_args: [
            mission.clone(),
            Vec::new(),
            vec!["--dem".to_string(), dem],
            sim_args,
        ],
        goal_m: [7.0, 2.0],
        timeout: Duration::from_secs(240),
        stop_grace: Duration::from_secs(10),
        no_path_timeout: Duration::from_secs(60),
    };
    launch(&options, &mut |_| {}).expect("the system runs")
}

#[test]
fn four_roles_drive_a_ramp_mission_and_leave_nothing_behind() {
    let dir = temp_dir("system");
    let prefix = format!("systest{}", std::process::id());
    let record = run_mission(&dir, &prefix);
    assert!(record.role_failures.is_empty(), "{:?}", record.role_failures);
    assert!(record.reached_goal, "rover did not arrive: {record:?}");
    assert!(record.distance_m > 5.5, "drove only {} m", record.distance_m);

    // Plans came with increasing sequence numbers.
    assert!(
        record.plan_seqs.len() >= 5,
        "only {} plans",
        record.plan_seqs.len()
    );
    assert!(
        record.plan_seqs.windows(2).all(|w| w[0] < w[1]),
        "{:?}",
        record.plan_seqs
    );

    // The planner used patches the producer sent.
    let patches: Vec<u64> = record
        .maps_seen
        .iter()
        .filter(|&&(_, kind)| kind == MAP_KIND_PATCH)
        .map(|&(seq, _)| seq)
        .collect();
    assert!(!patches.is_empty(), "no patch seen on the map stream");
    assert!(
        record.map_seqs_used.iter().any(|seq| patches.contains(seq)),
        "no plan used a patch: used {:?}, patches {patches:?}",
        record.map_seqs_used
    );

    // The estimator changed curve on the slope.
    assert!(record.curve_switches >= 1, "no curve switch: {record:?}");
    assert!(
        !record.curve_changes.is_empty(),
        "the planner never used a selected curve"
    );

    // The true slip rose on the climb (the ramp's slip is well above level ground's).
    assert!(record.true_slip_max > record.true_slip_mean);

    // A clean stop leaves no iceoryx2 resource of this domain behind but
    // the node counter iceoryx2 keeps on purpose (16 bytes, one per
    // domain, `<domain>...global_mgmt`): removing it is safe only when no
    // process of any language uses the domain, which slipnav cannot know.
    let left: Vec<String> = domain_files()
        .into_iter()
        .filter(|f| !f.ends_with(".global_mgmt"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
