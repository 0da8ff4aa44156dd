//! The planner role's core allocates nothing after its first map
//! (ARCHITECTURE.md "Allocate in `new`, never in `step`"): a counting
//! global allocator, per thread, sees zero allocations across a mission's
//! worth of patches, rover states and plans, each plan's expected slip
//! kept from the last (`plan::PathSlips`) and computed again near patches.

use slipnav::bench::measure::{CountingAllocator, allocations_on_this_thread};
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::system::planner::{FaultRules, PlannerCore, PlannerInput, PlannerOptions};
use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, MapHeader, NO_SIM_TIME, PLAN_VALID, RoverState, Stamp,
};
use std::borrow::Cow;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const N: usize = 64;
const MS: u64 = 1_000_000;

fn header(
    kind: u32,
    seq: u64,
    at_ns: u64,
    (row, col, rows, cols): (usize, usize, usize, usize),
    data: &[f32],
) -> MapHeader {
    let mut h = MapHeader {
        stamp: Stamp::new(seq, at_ns, NO_SIM_TIME),
        kind,
        origin_row: row as u32,
        origin_col: col as u32,
        rows: rows as u32,
        cols: cols as u32,
        map_rows: N as u32,
        map_cols: N as u32,
        resolution_m: 0.1,
        ..MapHeader::default()
    };
    h.checksum = slipnav_interfaces::map_checksum(&h, data.iter().copied());
    h
}

#[test]
fn a_mission_of_patches_states_and_plans_allocates_nothing_after_the_first_map() {
    let truth = generate(&TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 4,
        size_m: N as f64 * 0.1,
        resolution_m: 0.1,
    })
    .unwrap();
    let profile = Profile::builtin().unwrap();
    let mut core = PlannerCore::new(&PlannerOptions {
        traversability: profile.traversability,
        cost_model: CostModel::Proposed,
        config: profile.planner,
        goal_m: [5.85, 5.65],
        start_m: [0.55, 0.65],
        rules: FaultRules::DEFAULT,
    });
    let t0 = 10_000 * MS;
    let prior: Vec<f32> = truth.elevations_m().iter().map(|z| z * 0.5).collect();
    let full = header(MAP_KIND_FULL, 1, t0, (0, 0, N, N), &prior);
    let map = PlannerInput::Map {
        origin: 7,
        header: full,
        data: Cow::Borrowed(&prior),
        received_ns: t0,
        queued_ns: 0,
    };
    assert_eq!(core.step(&map), Ok(None));
    let first = core
        .step(&PlannerInput::Decide { now_ns: t0 + MS })
        .unwrap()
        .unwrap();
    assert_ne!(first.header.status & PLAN_VALID, 0);
    // Patches of the truth over the map, 8 x 8 cells each, in buffers made
    // before counting.
    let side = 8;
    let patches: Vec<((usize, usize), Vec<f32>)> = (0..N / side)
        .flat_map(|i| (0..N / side).map(move |j| (i * side, j * side)))
        .map(|(r, c)| {
            let data = (r..r + side)
                .flat_map(|row| (c..c + side).map(move |col| (row, col)))
                .map(|(row, col)| truth.get(row, col).unwrap_or(0.0))
                .collect();
            ((r, c), data)
        })
        .collect();
    let before = allocations_on_this_thread();
    let mut plans = 0;
    for (k, ((r, c), data)) in patches.iter().enumerate() {
        let now = t0 + (k as u64 + 2) * 20 * MS;
        let x = 0.55 + 0.05 * k as f64;
        let state = PlannerInput::State {
            state: RoverState {
                stamp: Stamp::new(k as u64 + 1, now, 0.1 * k as f64),
                x_m: x,
                y_m: 0.65 + 0.04 * k as f64,
                ..RoverState::default()
            },
            received_ns: now,
        };
        let _ = core.step(&state);
        let patch = PlannerInput::Map {
            origin: 7,
            header: header(MAP_KIND_PATCH, k as u64 + 2, now, (*r, *c, side, side), data),
            data: Cow::Borrowed(data),
            received_ns: now,
            queued_ns: 0,
        };
        assert_eq!(core.step(&patch), Ok(None), "patch {k}");
        if let Ok(Some(plan)) = core.step(&PlannerInput::Decide { now_ns: now + MS }) {
            plans += 1;
            assert!(plan.header.slip_mean.is_finite() || plan.header.status & PLAN_VALID == 0);
        }
    }
    assert!(plans > 30, "{plans} plans");
    assert_eq!(allocations_on_this_thread() - before, 0);
}
