//! The planner core on its own: every refused input is counted under its
//! reason and leaves the state as it was; the degraded modes follow their
//! rules. No IPC and no clock: times are given.

use super::*;
use crate::config::Profile;
use crate::model::CostModel;
use slipnav_interfaces::*;
use std::borrow::Cow;

mod degraded;
mod estimates;
mod goals;
mod maps;
mod options;

const ROWS: usize = 30;
const COLS: usize = 40;
const PRODUCER: u128 = 7;
const ESTIMATOR: u128 = 9;
const MS: u64 = 1_000_000;
/// A start time well clear of zero, so that "too old" is checkable.
const T0: u64 = 10_000 * MS;

fn core_with(rules: FaultRules) -> PlannerCore {
    core_of(Profile::builtin().unwrap(), rules)
}

fn core_of(profile: Profile, rules: FaultRules) -> PlannerCore {
    PlannerCore::new(&PlannerOptions {
        traversability: profile.traversability,
        cost_model: CostModel::Proposed,
        config: profile.planner,
        goal_m: [3.5, 2.5],
        start_m: [0.5, 0.5],
        rules,
    })
}

fn header(kind: u32, seq: u64, at_ns: u64, rect: (u32, u32, u32, u32), data: &[f32]) -> MapHeader {
    let mut h = MapHeader {
        stamp: Stamp::new(seq, at_ns, NO_SIM_TIME),
        kind,
        origin_row: rect.0,
        origin_col: rect.1,
        rows: rect.2,
        cols: rect.3,
        map_rows: ROWS as u32,
        map_cols: COLS as u32,
        reserved: 0,
        resolution_m: 0.1,
        checksum: 0,
    };
    h.checksum = map_checksum(&h, data.iter().copied());
    h
}

fn map<'a>(h: &MapHeader, data: &'a [f32], now_ns: u64) -> PlannerInput<'a> {
    PlannerInput::Map {
        origin: PRODUCER,
        header: *h,
        data: Cow::Borrowed(data),
        received_ns: now_ns,
        queued_ns: 0,
    }
}

fn alive(core: &mut PlannerCore, role: u32, now_ns: u64) {
    core.step(&PlannerInput::PeerAlive {
        role,
        received_ns: now_ns,
    })
    .unwrap();
}

fn decide(core: &mut PlannerCore, now_ns: u64) -> Option<PlanOutput> {
    core.step(&PlannerInput::Decide { now_ns }).unwrap()
}

/// A core with a flat map and a first plan at `T0`.
fn with_map() -> PlannerCore {
    with_map_of(Profile::builtin().unwrap())
}

/// [`with_map`] for a core of `profile`.
fn with_map_of(profile: Profile) -> PlannerCore {
    let mut core = core_of(profile, FaultRules::DEFAULT);
    let flat = vec![0.0f32; ROWS * COLS];
    let h = header(MAP_KIND_FULL, 1, T0, (0, 0, ROWS as u32, COLS as u32), &flat);
    core.step(&map(&h, &flat, T0)).unwrap();
    alive(&mut core, ROLE_ESTIMATOR, T0);
    let plan = decide(&mut core, T0).expect("a first plan");
    assert_ne!(plan.header.status & PLAN_VALID, 0);
    core
}

fn snapshot(core: &PlannerCore) -> (Vec<f32>, Vec<u32>, [f64; 2]) {
    let planner = core.planner.as_ref().unwrap();
    (
        core.dem.as_ref().unwrap().elevations_m().to_vec(),
        planner.published_path().to_vec(),
        core.goal_m,
    )
}

/// Asserts that `input` is refused for `reason`, counted once, and changes nothing.
fn refused(core: &mut PlannerCore, input: &PlannerInput<'_>, reason: usize) {
    let before = snapshot(core);
    let count = core.rejected()[reason];
    assert_eq!(core.step(input).map_err(Rejection::code), Err(reason));
    assert_eq!(core.rejected()[reason], count + 1);
    assert_eq!(snapshot(core), before);
    assert!(!core.dirty, "a refused input must not ask for a replan");
}

fn estimate(seq: u64, at_ns: u64, curve: i32, status: u32) -> SlipEstimate {
    SlipEstimate {
        stamp: Stamp::new(seq, at_ns, seq as f64 * 0.1),
        selected_curve: curve,
        status,
        confidence: 1.0,
        residual: 0.0,
        ..SlipEstimate::default()
    }
}

fn est_input(e: SlipEstimate, now_ns: u64) -> PlannerInput<'static> {
    PlannerInput::Estimate {
        origin: ESTIMATOR,
        estimate: e,
        received_ns: now_ns,
    }
}

fn goal_from(origin: u128, seq: u64, at_ns: u64, x: f64, y: f64) -> PlannerInput<'static> {
    PlannerInput::Goal {
        origin,
        goal: Goal {
            stamp: Stamp::new(seq, at_ns, NO_SIM_TIME),
            x_m: x,
            y_m: y,
        },
        received_ns: T0,
    }
}

/// A patch of `value` over `rect` with sequence number `seq`.
fn patch(core: &mut PlannerCore, seq: u64, rect: (u32, u32, u32, u32), value: f32, now_ns: u64) {
    let data = vec![value; (rect.2 * rect.3) as usize];
    let h = header(MAP_KIND_PATCH, seq, now_ns, rect, &data);
    core.step(&map(&h, &data, now_ns)).unwrap();
}
