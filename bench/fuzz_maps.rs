//! The soak's fuzz leg: map messages through the planner core's checks
//! (`PlannerCore::step`), judged against an oracle written from the
//! specification (docs/faults.md, "The fault table": counts against the slice, inside the
//! map, the map's size and resolution, finite elevations and no NaN in a
//! patch, the checksum, the wire version, the stamp, the sequence per
//! publisher).
//!
//! Each message starts valid (a patch, or one full map in eight, from one
//! of two publishers) and then, except one in twelve, gets one to three
//! mutations: one of the eleven named corruptions, a field overwritten
//! with random bits, a field nudged by one, an elevation made huge, NaN or
//! infinite. After half of the mutated messages the checksum is made
//! right again, so that the checks behind it are reached.
//!
//! Every message is also checked for its effect: a refused one leaves the
//! planner's map (its digest) and observed cells as they were; an accepted
//! patch leaves its elevations in the map; an accepted full map leaves its
//! elevations in every cell not observed in a patch. Every 16 messages the
//! planner also decides (replans) on what it holds. Panics are caught and
//! counted.
//!
//! Prints the messages sent, the invalid accepted (must be 0), the valid
//! refused (must be 0), wrong effects (must be 0) and panics (must be 0);
//! exits 1 unless all are 0.
//!
//! `cargo bench --bench fuzz_maps -- [COUNT]` (default 1,000,000).
#![expect(clippy::unwrap_used, reason = "benchmark harness: a failed set-up aborts it")]

use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::rng::SplitMix64;
use slipnav::system::planner::{FaultRules, PlannerCore, PlannerInput, PlannerOptions};
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, MapHeader, NO_SIM_TIME, Stamp, WIRE_VERSION, map_checksum,
};
use std::borrow::Cow;
use std::collections::HashMap;

const ROWS: usize = 40;
const COLS: usize = 40;
const RESOLUTION_M: f64 = 0.1;
/// The planner's clock when it takes each message in.
const T0: u64 = 10_000_000_000;
const ORIGINS: [u128; 2] = [1, 2];

/// What the specification says about a message, given the last sequence
/// number taken from each publisher.
fn oracle(h: &MapHeader, data: &[f32], origin: u128, last: &HashMap<u128, u64>, rules: &FaultRules) -> bool {
    let stamp_ok = h.stamp.version == WIRE_VERSION
        && h.stamp.monotonic_ns <= T0 + rules.future_tolerance_ns
        && T0.saturating_sub(h.stamp.monotonic_ns) <= rules.map_deadline_ns;
    let (rows, cols) = (u64::from(h.rows), u64::from(h.cols));
    let counts_ok = rows > 0 && cols > 0 && rows * cols == data.len() as u64;
    let map_ok = (h.map_rows as usize, h.map_cols as usize) == (ROWS, COLS);
    let place_ok = match h.kind {
        MAP_KIND_FULL => (h.rows, h.cols, h.origin_row, h.origin_col) == (h.map_rows, h.map_cols, 0, 0),
        MAP_KIND_PATCH => {
            u64::from(h.origin_row) + rows <= u64::from(h.map_rows)
                && u64::from(h.origin_col) + cols <= u64::from(h.map_cols)
        }
        _ => false,
    };
    let resolution_ok = h.resolution_m == RESOLUTION_M;
    let values_ok = data
        .iter()
        .all(|z| !(z.is_infinite() || h.kind == MAP_KIND_PATCH && z.is_nan()));
    let checksum_ok = map_checksum(h, data.iter().copied()) == h.checksum;
    // A full map restarts a publisher's sequence; a patch must be newer
    // than the last message taken from its publisher (a gap is taken).
    let seq_ok = h.kind == MAP_KIND_FULL || last.get(&origin).is_none_or(|&l| h.stamp.seq > l);
    stamp_ok && counts_ok && map_ok && place_ok && resolution_ok && values_ok && checksum_ok && seq_ok
}

/// A random elevation: mostly small, sometimes large but finite.
fn elevation(rng: &mut SplitMix64) -> f32 {
    match rng.next_u64() % 64 {
        0 => f32::MAX,
        1 => -1e30,
        _ => (rng.next_u64() % 1000) as f32 * 1e-5,
    }
}

fn main() {
    let count: u64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let profile = Profile::builtin().unwrap();
    let rules = FaultRules::DEFAULT;
    let mut core = PlannerCore::new(&PlannerOptions {
        traversability: profile.traversability,
        cost_model: CostModel::Proposed,
        config: profile.planner,
        goal_m: [3.5, 3.5],
        start_m: [0.5, 0.5],
        rules,
    });
    let mut rng = SplitMix64::new(15);
    let mut seq: HashMap<u128, u64> = HashMap::new();
    let mut last: HashMap<u128, u64> = HashMap::new();
    let (mut invalid_accepted, mut valid_refused, mut wrong_effect, mut panics) = (0u64, 0u64, 0u64, 0u64);
    let (mut valid, mut full_maps) = (0u64, 0u64);
    let mut first_bad: Option<String> = None;
    let mut data: Vec<f32> = Vec::with_capacity(ROWS * COLS + 8);
    for n in 0..count {
        let origin = ORIGINS[rng.next_u64().is_multiple_of(8) as usize];
        // The first message is a full map: the planner builds on it.
        let full = n == 0 || rng.next_u64().is_multiple_of(8);
        let next_seq = seq.get(&origin).copied().unwrap_or(0).wrapping_add(1);
        let (rows, cols, r0, c0) = if full {
            (ROWS as u64, COLS as u64, 0, 0)
        } else {
            let (rows, cols) = (1 + rng.next_u64() % 8, 1 + rng.next_u64() % 8);
            (
                rows,
                cols,
                rng.next_u64() % (ROWS as u64 - rows + 1),
                rng.next_u64() % (COLS as u64 - cols + 1),
            )
        };
        data.clear();
        data.extend((0..rows * cols).map(|_| elevation(&mut rng)));
        let mut h = MapHeader {
            stamp: Stamp::new(next_seq, T0 - rng.next_u64() % 900_000_000, NO_SIM_TIME),
            kind: if full { MAP_KIND_FULL } else { MAP_KIND_PATCH },
            origin_row: r0 as u32,
            origin_col: c0 as u32,
            rows: rows as u32,
            cols: cols as u32,
            map_rows: ROWS as u32,
            map_cols: COLS as u32,
            reserved: 0,
            resolution_m: RESOLUTION_M,
            checksum: 0,
        };
        h.checksum = map_checksum(&h, data.iter().copied());
        if n > 0 && n % 12 != 0 {
            for _ in 0..1 + rng.next_u64() % 3 {
                mutate(
                    &mut h,
                    &mut data,
                    &mut rng,
                    last.get(&origin).copied().unwrap_or(0),
                );
            }
            if rng.next_u64().is_multiple_of(2) {
                h.checksum = map_checksum(&h, data.iter().copied());
            }
        }
        let expected = oracle(&h, &data, origin, &last, &rules);
        let digest_before = core.map_digest();
        let observed_before = core.observed_cells();
        let map_before: Vec<f32> = core.map().map_or_else(Vec::new, |m| m.elevations_m().to_vec());
        let message = PlannerInput::Map {
            origin,
            header: h,
            data: Cow::Borrowed(&data),
            received_ns: T0,
            queued_ns: 0,
        };
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| core.step(&message)));
        let accepted = match outcome {
            Err(_) => {
                panics += 1;
                continue;
            }
            Ok(result) => result.is_ok(),
        };
        let mut say = |what: &str| {
            if first_bad.is_none() {
                first_bad = Some(format!("message {n}: {what}: {h:?}, {} elevations", data.len()));
            }
        };
        match (expected, accepted) {
            (false, true) => {
                invalid_accepted += 1;
                say("invalid accepted");
            }
            (true, false) => {
                valid_refused += 1;
                say("valid refused");
            }
            _ => {}
        }
        if accepted {
            valid += 1;
            full_maps += u64::from(h.kind == MAP_KIND_FULL);
            *seq.entry(origin).or_default() = h.stamp.seq;
            last.insert(origin, h.stamp.seq);
            // The elevations are in the map: a patch's everywhere, a full
            // map's wherever no patch was observed.
            if let Some(map) = core.map() {
                let z = map.elevations_m();
                let (r0, c0) = (h.origin_row as usize, h.origin_col as usize);
                let held = (0..data.len()).all(|i| {
                    let (r, c) = (r0 + i / h.cols as usize, c0 + i % h.cols as usize);
                    let cell = z[r * COLS + c];
                    let kept = h.kind == MAP_KIND_FULL && core.is_observed(r, c) && !map_before.is_empty();
                    let want = if kept { map_before[r * COLS + c] } else { data[i] };
                    cell.to_bits() == want.to_bits()
                });
                if !held {
                    wrong_effect += 1;
                    say("an accepted message is not in the map");
                }
            }
        } else if core.map_digest() != digest_before || core.observed_cells() != observed_before {
            wrong_effect += 1;
            say("a refused message changed the map");
        }
        if n % 16 == 15 {
            let decide = PlannerInput::Decide { now_ns: T0 };
            if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| core.step(&decide))).is_err() {
                panics += 1;
            }
        }
    }
    println!(
        "fuzzed map messages: {count} ({valid} accepted, {full_maps} of them full maps), invalid accepted {invalid_accepted}, \
         valid refused {valid_refused}, wrong effects {wrong_effect}, panics {panics}, planner map rebuilds {}",
        core.map_rebuilds()
    );
    if let Some(line) = &first_bad {
        println!("first disagreement: {line}");
    }
    if invalid_accepted + valid_refused + wrong_effect + panics > 0 {
        std::process::exit(1);
    }
}

/// One mutation of a message: a named corruption or a random change of a
/// field or an elevation. `last` is the publisher's last sequence number taken.
fn mutate(h: &mut MapHeader, data: &mut Vec<f32>, rng: &mut SplitMix64, last: u64) {
    let bits = rng.next_u64();
    let pick = |n: u64| (bits >> 8) % n;
    match rng.next_u64() % 22 {
        // The named corruptions (`slipnav inject map --corrupt`).
        0 => h.rows = h.rows.wrapping_add(1),
        1 => h.origin_row = (ROWS as u32 - 1).wrapping_add(pick(1000) as u32),
        2 => h.map_cols = h.map_cols.wrapping_add(1),
        3 => h.resolution_m = [0.2, f64::NAN, -0.1, f64::INFINITY, 0.0][pick(5) as usize],
        4 => {
            if let Some(z) = data.get_mut(pick(64) as usize) {
                *z = [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][pick(3) as usize];
            }
        }
        5 => h.checksum ^= 1 << (bits % 64),
        6 => h.stamp.seq = last.saturating_sub(pick(3)),
        7 => h.stamp.monotonic_ns = T0 - 1_000_000_001 - pick(10_000_000_000),
        8 => h.stamp.monotonic_ns = T0 + 50_000_001 + pick(10_000_000_000),
        9 => h.stamp.version = WIRE_VERSION + 1 + pick(3) as u32,
        10 => h.kind = 2 + pick(100) as u32,
        // A field overwritten with random bits.
        11 => {
            let v = bits as u32;
            match pick(9) {
                0 => h.kind = v,
                1 => h.origin_row = v,
                2 => h.origin_col = v,
                3 => h.rows = v,
                4 => h.cols = v,
                5 => h.map_rows = v,
                6 => h.map_cols = v,
                7 => h.stamp.version = v,
                _ => h.reserved = v,
            }
        }
        12 => h.resolution_m = f64::from_bits(bits),
        13 => h.stamp.monotonic_ns = bits,
        14 => h.stamp.seq = bits,
        15 => h.checksum = bits,
        // A field nudged by one (the edges of each check).
        16 => {
            let up = bits & 1 == 0;
            let nudge = |x: u32| if up { x.wrapping_add(1) } else { x.wrapping_sub(1) };
            match pick(7) {
                0 => h.kind = nudge(h.kind),
                1 => h.origin_row = nudge(h.origin_row),
                2 => h.origin_col = nudge(h.origin_col),
                3 => h.rows = nudge(h.rows),
                4 => h.cols = nudge(h.cols),
                5 => h.map_rows = nudge(h.map_rows),
                _ => h.map_cols = nudge(h.map_cols),
            }
        }
        17 => h.stamp.monotonic_ns = T0 - 1_000_000_000 + pick(3) - 1,
        18 => h.stamp.monotonic_ns = T0 + 50_000_000 + pick(3) - 1,
        // Elevations: one more or one fewer than the header says, or one
        // made NaN (no data: allowed in a full map only), huge or random bits.
        19 => {
            if bits & 1 == 0 {
                data.push(0.0);
            } else {
                data.pop();
            }
        }
        20 => {
            if let Some(z) = data.get_mut(pick(64) as usize) {
                *z = f32::NAN;
            }
        }
        _ => {
            if !data.is_empty() {
                let i = pick(data.len() as u64) as usize;
                data[i] = f32::from_bits(bits as u32);
            }
        }
    }
}
