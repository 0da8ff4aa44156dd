//! The planner core on its own: every refused input is counted under its
//! reason and leaves the state as it was; the degraded modes follow their
//! rules. No IPC and no clock: times are given.

use super::*;
use crate::config::Profile;
use crate::model::CostModel;
use slipnav_interfaces::*;
use std::borrow::Cow;

const ROWS: usize = 30;
const COLS: usize = 40;
const PRODUCER: u128 = 7;
const ESTIMATOR: u128 = 9;
const MS: u64 = 1_000_000;
/// A start time well clear of zero, so that "too old" is checkable.
const T0: u64 = 10_000 * MS;

fn core_with(rules: FaultRules) -> PlannerCore {
    let profile = Profile::builtin().unwrap();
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
    let mut core = core_with(FaultRules::DEFAULT);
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
    assert_eq!(core.step(input), Err(reason));
    assert_eq!(core.rejected()[reason], count + 1);
    assert_eq!(snapshot(core), before);
    assert!(!core.dirty, "a refused input must not ask for a replan");
}

#[test]
fn a_patch_that_does_not_match_its_slice_is_refused() {
    let mut core = with_map();
    let bump = vec![0.05f32; 16];
    // The header says 5 x 4 cells, the slice has 16.
    let h = header(MAP_KIND_PATCH, 2, T0, (10, 10, 5, 4), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_SLICE_MISMATCH);
}

#[test]
fn a_patch_outside_the_map_is_refused_even_with_overflowing_offsets() {
    let mut core = with_map();
    let bump = vec![0.05f32; 16];
    let h = header(MAP_KIND_PATCH, 2, T0, (ROWS as u32 - 2, 10, 4, 4), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_PATCH_OUTSIDE);
    let h = header(MAP_KIND_PATCH, 2, T0, (u32::MAX, u32::MAX, 4, 4), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_PATCH_OUTSIDE);
}

#[test]
fn a_corrupted_patch_fails_its_checksum_and_the_good_one_is_applied() {
    let mut core = with_map();
    let bump = vec![0.05f32; 16];
    let mut h = header(MAP_KIND_PATCH, 2, T0, (10, 10, 4, 4), &bump);
    h.checksum ^= 1;
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_CHECKSUM);
    let h = header(MAP_KIND_PATCH, 2, T0, (10, 10, 4, 4), &bump);
    assert_eq!(core.step(&map(&h, &bump, T0)), Ok(None));
    assert_eq!(snapshot(&core).0[10 * COLS + 10], 0.05);
    assert!(decide(&mut core, T0).is_some());
}

#[test]
fn a_map_of_another_size_or_resolution_is_refused() {
    let mut core = with_map();
    let other = vec![0.0f32; 10 * 10];
    let mut h = header(MAP_KIND_FULL, 9, T0, (0, 0, 10, 10), &other);
    h.map_rows = 10;
    h.map_cols = 10;
    h.checksum = map_checksum(&h, other.iter().copied());
    refused(&mut core, &map(&h, &other, T0), REJECT_MAP_DIMENSIONS);
    let bump = vec![0.05f32; 4];
    let mut h = header(MAP_KIND_PATCH, 2, T0, (5, 5, 2, 2), &bump);
    h.resolution_m = 0.2;
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_RESOLUTION);
    h.resolution_m = f64::NAN;
    refused(&mut core, &map(&h, &bump, T0), REJECT_MAP_RESOLUTION);
}

#[test]
fn infinite_elevations_and_no_data_in_a_patch_are_refused() {
    let mut core = with_map();
    let inf = vec![0.0, f32::INFINITY, 0.0, 0.0];
    let h = header(MAP_KIND_PATCH, 2, T0, (5, 5, 2, 2), &inf);
    refused(&mut core, &map(&h, &inf, T0), REJECT_MAP_NON_FINITE);
    let nan = vec![0.0, f32::NAN, 0.0, 0.0];
    let h = header(MAP_KIND_PATCH, 2, T0, (5, 5, 2, 2), &nan);
    refused(&mut core, &map(&h, &nan, T0), REJECT_MAP_NON_FINITE);
}

#[test]
fn another_wire_version_and_stamps_from_the_future_or_too_old_are_refused() {
    let mut core = with_map();
    let bump = vec![0.05f32; 4];
    let mut h = header(MAP_KIND_PATCH, 2, T0, (5, 5, 2, 2), &bump);
    h.stamp.version = WIRE_VERSION + 1;
    refused(&mut core, &map(&h, &bump, T0), REJECT_WIRE_VERSION);
    let h = header(MAP_KIND_PATCH, 2, T0 + 500 * MS, (5, 5, 2, 2), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_STAMP_IN_FUTURE);
    let h = header(MAP_KIND_PATCH, 2, T0 - 2_000 * MS, (5, 5, 2, 2), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_STAMP_TOO_OLD);
}

#[test]
fn an_old_patch_is_refused_and_a_lost_one_asks_for_a_full_map() {
    let mut core = with_map();
    let _ = core.take_resync_request();
    let bump = vec![0.02f32; 4];
    let h = header(MAP_KIND_PATCH, 3, T0, (5, 5, 2, 2), &bump);
    assert_eq!(core.step(&map(&h, &bump, T0)), Ok(None));
    assert_eq!(core.rejected()[REJECT_SEQ_GAP], 1);
    assert!(core.take_resync_request());
    let _ = decide(&mut core, T0);
    let h = header(MAP_KIND_PATCH, 3, T0, (5, 5, 2, 2), &bump);
    refused(&mut core, &map(&h, &bump, T0), REJECT_SEQ_REGRESSION);
    // Another publisher's numbering is its own.
    let other = PlannerInput::Map {
        origin: PRODUCER + 1,
        header: header(MAP_KIND_PATCH, 1, T0, (5, 5, 2, 2), &bump),
        data: Cow::Borrowed(&bump),
        received_ns: T0,
        queued_ns: 0,
    };
    assert_eq!(core.step(&other), Ok(None));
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

#[test]
fn a_fresh_confident_estimate_puts_its_curve_in_the_window_and_a_stale_one_does_not() {
    let mut core = with_map();
    core.step(&est_input(estimate(1, T0, 2, ESTIMATE_CONFIDENT), T0))
        .unwrap();
    let plan = decide(&mut core, T0 + MS).expect("the curve changed");
    assert_eq!(plan.header.selected_curve, 2);
    assert_eq!(core.planner().unwrap().window().map(|w| w.curve), Some(2));
    core.step(&est_input(
        estimate(2, T0 + MS, 2, ESTIMATE_NONE_TOO_NOISY),
        T0 + MS,
    ))
    .unwrap();
    let plan = decide(&mut core, T0 + 2 * MS).expect("the window went away");
    assert_eq!(plan.header.selected_curve, -1);
    assert!(core.planner().unwrap().window().is_none());
    // Confident again, then no estimate for longer than the deadline: the mean.
    core.step(&est_input(
        estimate(3, T0 + 2 * MS, 4, ESTIMATE_CONFIDENT),
        T0 + 2 * MS,
    ))
    .unwrap();
    assert_eq!(decide(&mut core, T0 + 3 * MS).unwrap().header.selected_curve, 4);
    alive(&mut core, ROLE_ESTIMATOR, T0 + 1_500 * MS);
    alive(&mut core, ROLE_MAP_PRODUCER, T0 + 1_500 * MS);
    let plan = decide(&mut core, T0 + 1_500 * MS).expect("the estimate went stale");
    assert_eq!(plan.header.selected_curve, -1);
}

#[test]
fn invalid_estimates_are_refused_and_three_in_a_row_degrade_the_plan() {
    let mut core = with_map();
    let bad_curve = estimate(1, T0, 99, ESTIMATE_CONFIDENT);
    refused(&mut core, &est_input(bad_curve, T0), REJECT_ESTIMATE_INVALID);
    let mut nan = estimate(1, T0, 2, ESTIMATE_CONFIDENT);
    nan.confidence = f64::NAN;
    refused(&mut core, &est_input(nan, T0), REJECT_ESTIMATE_INVALID);
    let unknown_status = estimate(1, T0, 2, 77);
    refused(&mut core, &est_input(unknown_status, T0), REJECT_ESTIMATE_INVALID);
    let plan = decide(&mut core, T0 + MS).expect("degraded is news");
    assert_ne!(plan.header.status & PLAN_DEGRADED, 0);
    assert_eq!(plan.header.selected_curve, -1);
    // A good one clears it; an older one after it is refused.
    core.step(&est_input(estimate(5, T0 + MS, 2, ESTIMATE_CONFIDENT), T0 + MS))
        .unwrap();
    let plan = decide(&mut core, T0 + 2 * MS).unwrap();
    assert_eq!(plan.header.status & PLAN_DEGRADED, 0);
    refused(
        &mut core,
        &est_input(estimate(4, T0 + 2 * MS, 2, ESTIMATE_CONFIDENT), T0 + 2 * MS),
        REJECT_SEQ_REGRESSION,
    );
}

#[test]
fn a_silent_map_producer_makes_the_plan_stale_until_it_speaks_again() {
    let mut core = with_map();
    let deadline = FaultRules::DEFAULT.map_deadline_ns;
    alive(&mut core, ROLE_ESTIMATOR, T0 + deadline);
    assert!(
        decide(&mut core, T0 + deadline).is_none(),
        "not stale at the deadline"
    );
    let later = T0 + deadline + MS;
    alive(&mut core, ROLE_ESTIMATOR, later);
    let plan = decide(&mut core, later).expect("republished as stale");
    assert_ne!(plan.header.status & PLAN_STALE, 0);
    // Nothing was observed in patches: the rover holds where it is
    // (a_stale_map_cuts_the_plan_at_the_observed_edge_and_holds_without_one).
    assert_ne!(plan.header.status & PLAN_HOLD, 0, "no blind driving");
    assert_eq!(plan.header.waypoint_count, 0);
    // Republished while stale, every republish period.
    let again = later + FaultRules::DEFAULT.republish_ns;
    alive(&mut core, ROLE_ESTIMATOR, again);
    assert!(decide(&mut core, again).is_some());
    // The producer's heartbeat clears it.
    alive(&mut core, ROLE_MAP_PRODUCER, again + MS);
    let plan = decide(&mut core, again + MS).expect("no longer stale");
    assert_eq!(plan.header.status & PLAN_STALE, 0);
}

#[test]
fn a_silent_estimator_degrades_the_plan_and_turns_the_window_off() {
    let mut core = with_map();
    core.step(&est_input(estimate(1, T0, 2, ESTIMATE_CONFIDENT), T0))
        .unwrap();
    assert_eq!(decide(&mut core, T0 + MS).unwrap().header.selected_curve, 2);
    let later = T0 + FaultRules::DEFAULT.estimate_deadline_ns + 10 * MS;
    alive(&mut core, ROLE_MAP_PRODUCER, later);
    let plan = decide(&mut core, later).expect("degraded");
    assert_ne!(plan.header.status & PLAN_DEGRADED, 0);
    assert_eq!(plan.header.selected_curve, -1);
    assert!(core.planner().unwrap().window().is_none());
}

#[test]
fn a_lasting_model_mismatch_degrades_and_a_lasting_match_clears_it() {
    let mut core = with_map();
    let rules = FaultRules::DEFAULT;
    let mut seq = 0;
    let mut feed = |core: &mut PlannerCore, residual: f64, seconds: f64| {
        // 10 Hz estimates over `seconds` of sim time, fresh on the wall clock.
        for _ in 0..(seconds * 10.0) as usize {
            seq += 1;
            let mut e = estimate(seq, T0, -1, ESTIMATE_NONE_TOO_NOISY);
            e.residual = residual;
            core.step(&est_input(e, T0)).unwrap();
        }
    };
    feed(&mut core, 0.3, rules.mismatch_duration_s * 0.5);
    assert!(!core.in_mismatch(), "half the duration is not yet a mismatch");
    feed(&mut core, 0.3, rules.mismatch_duration_s);
    assert!(core.in_mismatch());
    let plan = decide(&mut core, T0 + MS).expect("replanned with kappa");
    assert_ne!(plan.header.status & PLAN_DEGRADED, 0);
    feed(&mut core, 0.01, rules.mismatch_duration_s * 0.5);
    assert!(core.in_mismatch(), "the way back has the same hysteresis");
    feed(&mut core, 0.01, rules.mismatch_duration_s);
    assert!(!core.in_mismatch());
    let plan = decide(&mut core, T0 + 2 * MS).expect("replanned without kappa");
    assert_eq!(plan.header.status & PLAN_DEGRADED, 0);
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

#[test]
fn goals_off_the_map_or_on_an_unreachable_cell_are_refused() {
    let mut core = with_map();
    let goal = |x: f64, y: f64| goal_from(5, 1, T0, x, y);
    refused(&mut core, &goal(50.0, 1.0), REJECT_GOAL_OUTSIDE);
    refused(&mut core, &goal(f64::NAN, 1.0), REJECT_GOAL_INVALID);
    // A 30 degree bank from x = 1.5 to 2.5 m: in any heading the pose at
    // its middle exceeds the 10 degree limits, so no move reaches it.
    let mut core = core_with(FaultRules::DEFAULT);
    let mut z = vec![0.0f32; ROWS * COLS];
    for row in 0..ROWS {
        for col in 0..COLS {
            let x = col as f64 * 0.1;
            z[row * COLS + col] = ((x.clamp(1.5, 2.5) - 1.5) * 30f64.to_radians().tan()) as f32;
        }
    }
    let h = header(MAP_KIND_FULL, 1, T0, (0, 0, ROWS as u32, COLS as u32), &z);
    core.step(&map(&h, &z, T0)).unwrap();
    let _ = decide(&mut core, T0);
    refused(&mut core, &goal(2.0, 1.5), REJECT_GOAL_UNTRAVERSABLE);
    assert_eq!(core.step(&goal(3.0, 1.0)), Ok(None));
}

#[test]
fn goals_are_checked_like_maps_and_a_refusal_is_echoed_to_the_sender() {
    let mut core = with_map();
    let mut version = goal_from(5, 1, T0, 3.0, 2.0);
    if let PlannerInput::Goal { goal, .. } = &mut version {
        goal.stamp.version = WIRE_VERSION + 1;
    }
    refused(&mut core, &version, REJECT_WIRE_VERSION);
    refused(
        &mut core,
        &goal_from(5, 1, T0 + 500 * MS, 3.0, 2.0),
        REJECT_STAMP_IN_FUTURE,
    );
    let mut strict = core_with(FaultRules {
        goal_max_age_ns: 1_000 * MS,
        ..FaultRules::DEFAULT
    });
    let too_old = goal_from(5, 1, T0 - 1_001 * MS, 3.0, 2.0);
    assert_eq!(strict.step(&too_old), Err(REJECT_STAMP_TOO_OLD));
    assert_eq!(strict.rejected()[REJECT_STAMP_TOO_OLD], 1);
    // The refusal reaches the sender in the next plan: who, which, where, why.
    let origin: u128 = (7 << 64) | 9;
    refused(
        &mut core,
        &goal_from(origin, 4, T0, 99.0, 2.0),
        REJECT_GOAL_OUTSIDE,
    );
    let plan = decide(&mut core, T0).expect("the refusal is republished");
    let h = plan.header;
    assert_eq!(h.refused_goal_reason as usize, REJECT_GOAL_OUTSIDE);
    assert_eq!((h.refused_goal_publisher_hi, h.refused_goal_publisher_lo), (7, 9));
    assert_eq!((h.refused_goal_seq, h.refused_goal_x_m), (4, 99.0));
    // Two publishers both at seq 1: each goal is named by its publisher too.
    assert_eq!(core.step(&goal_from(1, 1, T0, 3.0, 2.0)), Ok(None));
    let plan = decide(&mut core, T0 + MS).expect("a plan to the new goal");
    assert_eq!((plan.header.goal_publisher_lo, plan.header.goal_seq), (1, 1));
    assert_eq!(core.step(&goal_from(2, 1, T0, 3.5, 2.0)), Ok(None));
    let plan = decide(&mut core, T0 + 2 * MS).expect("a plan to the other goal");
    assert_eq!((plan.header.goal_publisher_lo, plan.header.goal_seq), (2, 1));
    assert_eq!(plan.header.goal_x_m, 3.5);
    // An old goal of a publisher is refused, another publisher's seq 1 is not.
    refused(&mut core, &goal_from(2, 1, T0, 3.0, 2.0), REJECT_SEQ_REGRESSION);
}

/// A patch of `value` over `rect` with sequence number `seq`.
fn patch(core: &mut PlannerCore, seq: u64, rect: (u32, u32, u32, u32), value: f32, now_ns: u64) {
    let data = vec![value; (rect.2 * rect.3) as usize];
    let h = header(MAP_KIND_PATCH, seq, now_ns, rect, &data);
    core.step(&map(&h, &data, now_ns)).unwrap();
}

#[test]
fn a_restarted_producer_s_prior_keeps_every_patch_and_rebuilds_nothing() {
    let mut core = with_map();
    patch(&mut core, 2, (5, 5, 4, 4), 0.03, T0);
    patch(&mut core, 3, (12, 20, 4, 4), -0.02, T0);
    let _ = decide(&mut core, T0);
    let before = core.map().unwrap().elevations_m().to_vec();
    let (digest, rebuilds, observed) = (core.map_digest(), core.map_rebuilds(), core.observed_cells());
    assert_eq!((rebuilds, observed), (1, 32));
    assert_eq!(digest, map_digest(before.iter().copied()));
    // The producer restarts: a new publisher, seq 1, its prior (flat) as a full map.
    let flat = vec![0.0f32; ROWS * COLS];
    let h = header(MAP_KIND_FULL, 1, T0 + MS, (0, 0, ROWS as u32, COLS as u32), &flat);
    let restarted = PlannerInput::Map {
        origin: PRODUCER + 100,
        header: h,
        data: Cow::Borrowed(&flat),
        received_ns: T0 + MS,
        queued_ns: 0,
    };
    assert_eq!(core.step(&restarted), Ok(None));
    assert_eq!(
        core.map().unwrap().elevations_m(),
        before.as_slice(),
        "a patch was lost"
    );
    assert_eq!(core.map_rebuilds(), 1, "the resent map rebuilt the planner");
    assert_eq!(core.map_digest(), digest);
    // A full map that differs where nothing was observed is applied, as a repair.
    let mut changed = flat.clone();
    changed[25 * COLS + 35] = 0.01;
    changed[5 * COLS + 5] = 0.5; // observed: kept
    let h = header(
        MAP_KIND_FULL,
        2,
        T0 + 2 * MS,
        (0, 0, ROWS as u32, COLS as u32),
        &changed,
    );
    let again = PlannerInput::Map {
        origin: PRODUCER + 100,
        header: h,
        data: Cow::Borrowed(&changed),
        received_ns: T0 + 2 * MS,
        queued_ns: 0,
    };
    assert_eq!(core.step(&again), Ok(None));
    let after = core.map().unwrap().elevations_m();
    assert_eq!(after[25 * COLS + 35], 0.01);
    assert_eq!(after[5 * COLS + 5], 0.03);
    assert_eq!(core.map_rebuilds(), 1);
    assert_eq!(core.map_digest(), map_digest(after.iter().copied()));
    assert!(decide(&mut core, T0 + 2 * MS).is_some());
}

#[test]
fn a_stale_map_cuts_the_plan_at_the_observed_edge_and_holds_without_one() {
    let rules = FaultRules::DEFAULT;
    let mut core = with_map();
    alive(&mut core, ROLE_MAP_PRODUCER, T0);
    // Observed: a band of rows 4..7 from the start's column 5 to column 15.
    patch(&mut core, 2, (3, 4, 4, 12), 0.0, T0);
    let fresh = decide(&mut core, T0).expect("a plan").header;
    assert_eq!(
        fresh.status & (PLAN_TRUNCATED | PLAN_HOLD),
        0,
        "fresh plans are whole"
    );
    // Silence past the deadline: stale, cut where the observed band ends.
    let late = T0 + rules.map_deadline_ns + MS;
    alive(&mut core, ROLE_ESTIMATOR, late);
    let stale = decide(&mut core, late).expect("a stale plan").header;
    assert_ne!(stale.status & PLAN_STALE, 0);
    assert_ne!(stale.status & PLAN_TRUNCATED, 0, "{:#x}", stale.status);
    assert!(stale.waypoint_count >= 2 && stale.waypoint_count < fresh.waypoint_count);
    for i in 1..stale.waypoint_count as usize {
        let w = core.waypoint(i);
        assert!(
            core.is_observed(w.row as usize, w.col as usize),
            "waypoint {i} not observed"
        );
    }
    // A planner that has observed nothing ahead holds.
    let mut blind = with_map();
    alive(&mut blind, ROLE_MAP_PRODUCER, T0);
    alive(&mut blind, ROLE_ESTIMATOR, late);
    let hold = decide(&mut blind, late).expect("a hold").header;
    assert_ne!(hold.status & PLAN_HOLD, 0);
    assert_eq!((hold.status & PLAN_VALID, hold.waypoint_count), (0, 0));
}

#[test]
fn no_path_is_published_as_no_path_with_no_waypoints() {
    let mut core = core_with(FaultRules::DEFAULT);
    // A wall of 1 m across the whole map between start and goal.
    let mut z = vec![0.0f32; ROWS * COLS];
    for row in 0..ROWS {
        z[row * COLS + 20] = 1.0;
    }
    let h = header(MAP_KIND_FULL, 1, T0, (0, 0, ROWS as u32, COLS as u32), &z);
    core.step(&map(&h, &z, T0)).unwrap();
    let plan = decide(&mut core, T0).expect("a plan message");
    assert_ne!(plan.header.status & PLAN_NO_PATH, 0);
    assert_eq!(plan.header.status & PLAN_VALID, 0);
    assert_eq!(plan.header.waypoint_count, 0);
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// Arbitrary headers and payloads never panic the checks, and are
        /// never taken as a map unless they are self-consistent.
        #[test]
        fn arbitrary_map_messages_never_panic_and_are_never_taken_blindly(
            kind in 0u32..4,
            origin_row in prop_oneof![0u32..40, any::<u32>()],
            origin_col in prop_oneof![0u32..40, any::<u32>()],
            rows in prop_oneof![0u32..8, any::<u32>()],
            cols in prop_oneof![0u32..8, any::<u32>()],
            resolution_m in prop_oneof![Just(0.1), any::<f64>()],
            checksum in any::<u64>(),
            seq in any::<u64>(),
            at_ns in prop_oneof![Just(T0), any::<u64>()],
            data in proptest::collection::vec(any::<f32>(), 0..80),
        ) {
            let mut core = with_map();
            let before = snapshot(&core);
            let header = MapHeader {
                stamp: Stamp::new(seq, at_ns, NO_SIM_TIME),
                kind,
                origin_row,
                origin_col,
                rows,
                cols,
                map_rows: ROWS as u32,
                map_cols: COLS as u32,
                reserved: 0,
                resolution_m,
                checksum,
            };
            let accepted = core.step(&map(&header, &data, T0)).is_ok();
            if accepted {
                // Only a message consistent in every respect gets in.
                prop_assert_eq!(map_checksum(&header, data.iter().copied()), checksum);
                prop_assert_eq!(rows as usize * cols as usize, data.len());
            } else {
                prop_assert_eq!(snapshot(&core), before);
            }
        }
    }
}

#[test]
fn an_exhausted_expansion_bound_keeps_the_last_path_flagged_and_resumes() {
    let profile = Profile::builtin().unwrap();
    let mut config = profile.planner;
    config.max_expansions_per_replan = 50;
    let mut core = PlannerCore::new(&PlannerOptions {
        traversability: profile.traversability,
        cost_model: CostModel::Proposed,
        config,
        goal_m: [3.5, 2.5],
        start_m: [0.5, 0.5],
        rules: FaultRules::DEFAULT,
    });
    let flat = vec![0.0f32; ROWS * COLS];
    let h = header(MAP_KIND_FULL, 1, T0, (0, 0, ROWS as u32, COLS as u32), &flat);
    core.step(&map(&h, &flat, T0)).unwrap();
    alive(&mut core, ROLE_ESTIMATOR, T0);
    let first = decide(&mut core, T0).expect("a plan message");
    assert_ne!(first.header.status & PLAN_BUDGET_EXHAUSTED, 0);
    assert_eq!(first.header.status & PLAN_VALID, 0, "no path is known yet");
    // Each Decide resumes the same repair until it settles.
    let mut decides = 1;
    let settled = loop {
        decides += 1;
        let plan = decide(&mut core, T0).expect("still working");
        if plan.header.status & PLAN_BUDGET_EXHAUSTED == 0 {
            break plan;
        }
        assert!(decides < 10_000, "never settled");
    };
    assert_ne!(settled.header.status & PLAN_VALID, 0);
    assert!(
        decides > 2,
        "a 50-expansion bound cannot settle {} cells at once",
        ROWS * COLS
    );
    // A patch on the path: the bound runs out again, the known path stays, flagged.
    let bump: Vec<f32> = (0..20 * 30).map(|i| 0.01 * (i % 7) as f32).collect();
    let h = header(MAP_KIND_PATCH, 2, T0, (0, 0, 20, 30), &bump);
    core.step(&map(&h, &bump, T0)).unwrap();
    let plan = decide(&mut core, T0).unwrap();
    assert_ne!(plan.header.status & PLAN_BUDGET_EXHAUSTED, 0);
    assert_ne!(plan.header.status & PLAN_VALID, 0, "the last valid path stays");
    assert!(plan.header.waypoint_count > 0);
}

#[test]
fn a_resent_full_map_that_matches_rebuilds_nothing_and_a_changed_one_is_repaired() {
    let mut core = with_map();
    let rebuilds = core.map_rebuilds();
    let flat = vec![0.0f32; ROWS * COLS];
    let h = header(MAP_KIND_FULL, 5, T0, (0, 0, ROWS as u32, COLS as u32), &flat);
    core.step(&map(&h, &flat, T0)).unwrap();
    assert_eq!(core.map_rebuilds(), rebuilds);
    let mut bumped = flat.clone();
    bumped[3 * COLS + 4] = 0.01;
    let h = header(MAP_KIND_FULL, 6, T0, (0, 0, ROWS as u32, COLS as u32), &bumped);
    core.step(&map(&h, &bumped, T0)).unwrap();
    // Applied as a patch over what changed, not as a rebuild.
    assert_eq!(core.map().unwrap().elevations_m()[3 * COLS + 4], 0.01);
    assert_eq!(core.map_rebuilds(), rebuilds);
}

/// A recorded options line with a risk weight beyond the profile's bound is
/// refused by name; one within it comes back as written.
#[test]
fn an_options_line_with_an_out_of_bound_risk_weight_is_refused() {
    let base = "cost=proposed\ngoal=1,1\nstart=0,0\n";
    let (_, _, _, rules) = parse_options_text(&format!("{base}mismatch_risk_std=2.5\n")).unwrap();
    assert_eq!(rules.mismatch_risk_std, 2.5);
    let err = parse_options_text(&format!("{base}mismatch_risk_std=11\n")).unwrap_err();
    assert!(err.contains("mismatch_risk_std"), "{err}");
}
