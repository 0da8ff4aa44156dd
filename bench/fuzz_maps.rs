//! The soak's fuzz leg: map messages, each valid or broken in one known
//! way, through the planner core's checks (`PlannerCore::step`). Prints how
//! many were sent, how many invalid ones were accepted (must be 0), how
//! many valid ones were refused, and the panics caught (must be 0).
//!
//! `cargo bench --bench fuzz_maps -- [COUNT]` (default 1,000,000).
#![expect(clippy::unwrap_used, reason = "benchmark harness: a failed set-up aborts it")]

use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::nodes::ipc::Endpoint;
use slipnav::nodes::planner::{FaultRules, PlannerCore, PlannerInput, PlannerOptions};
use slipnav::rng::SplitMix64;
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, MapHeader, NO_SIM_TIME, Stamp, WIRE_VERSION, map_checksum,
};
use std::borrow::Cow;

const ROWS: usize = 40;
const COLS: usize = 40;
const T0: u64 = 10_000_000_000;

fn main() {
    let count: u64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let profile = Profile::builtin().unwrap();
    let mut core = PlannerCore::new(&PlannerOptions {
        endpoint: Endpoint::default(),
        traversability: profile.traversability,
        cost_model: CostModel::Proposed,
        config: profile.planner,
        goal_m: [3.5, 3.5],
        start_m: [0.5, 0.5],
        rules: FaultRules::DEFAULT,
    });
    let full = vec![0.0f32; ROWS * COLS];
    let mut header = MapHeader {
        stamp: Stamp::new(1, T0, NO_SIM_TIME),
        kind: MAP_KIND_FULL,
        origin_row: 0,
        origin_col: 0,
        rows: ROWS as u32,
        cols: COLS as u32,
        map_rows: ROWS as u32,
        map_cols: COLS as u32,
        reserved: 0,
        resolution_m: 0.1,
        checksum: 0,
    };
    header.checksum = map_checksum(&header, full.iter().copied());
    let input = |header: MapHeader, data: &[f32], seq_origin: u128| PlannerInput::Map {
        origin: seq_origin,
        header,
        data: Cow::Owned(data.to_vec()),
        received_ns: T0,
        queued_ns: 0,
    };
    core.step(&input(header, &full, 1)).unwrap();
    let mut rng = SplitMix64::new(15);
    let (mut invalid_accepted, mut valid_refused, mut panics) = (0u64, 0u64, 0u64);
    let mut seq = 1u64;
    let mut data = Vec::with_capacity(64);
    for n in 0..count {
        let (rows, cols) = (1 + rng.next_u64() % 8, 1 + rng.next_u64() % 8);
        let (r0, c0) = (
            rng.next_u64() % (ROWS as u64 - rows),
            rng.next_u64() % (COLS as u64 - cols),
        );
        data.clear();
        data.extend((0..rows * cols).map(|_| (rng.next_u64() % 1000) as f32 * 1e-5));
        seq += 1;
        let mut h = MapHeader {
            stamp: Stamp::new(seq, T0, NO_SIM_TIME),
            kind: MAP_KIND_PATCH,
            origin_row: r0 as u32,
            origin_col: c0 as u32,
            rows: rows as u32,
            cols: cols as u32,
            ..header
        };
        h.checksum = map_checksum(&h, data.iter().copied());
        // One corruption in eleven kinds, or none (every 12th message).
        let corruption = n % 12;
        match corruption {
            0 => {}
            1 => h.rows += 1,
            2 => h.origin_row = ROWS as u32 - 1 + (rng.next_u64() % 1000) as u32,
            3 => h.map_cols += 1,
            4 => h.resolution_m = [0.2, f64::NAN, -0.1, f64::INFINITY][(n / 12 % 4) as usize],
            5 => data[0] = [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][(n / 12 % 3) as usize],
            6 => h.checksum ^= 1 << (rng.next_u64() % 64),
            7 => h.stamp.seq = seq.saturating_sub(1 + rng.next_u64() % 3).min(seq - 1),
            8 => h.stamp.monotonic_ns = T0 - 5_000_000_000,
            9 => h.stamp.monotonic_ns = T0 + 5_000_000_000,
            10 => h.stamp.version = WIRE_VERSION + 1,
            _ => h.kind = 2 + (rng.next_u64() % 100) as u32,
        }
        if corruption == 5 || corruption == 7 {
            // A corrupt elevation or an old seq with its checksum right:
            // only the check itself can refuse it.
            h.checksum = map_checksum(&h, data.iter().copied());
        }
        if corruption != 0 {
            seq -= 1; // the next valid message takes the sequence number again
        }
        let message = input(h, &data, 1);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| core.step(&message)));
        match outcome {
            Err(_) => panics += 1,
            Ok(Ok(_)) if corruption != 0 => invalid_accepted += 1,
            Ok(Err(_)) if corruption == 0 => valid_refused += 1,
            Ok(_) => {}
        }
    }
    println!(
        "fuzzed map messages: {count} ({} valid), invalid accepted {invalid_accepted}, valid refused {valid_refused}, panics {panics}, planner map rebuilds {}",
        count.div_ceil(12),
        core.map_rebuilds()
    );
    if invalid_accepted > 0 || panics > 0 {
        std::process::exit(1);
    }
}
