//! The degraded modes: a stale map, a silent estimator, model mismatch,
//! no path and an exhausted expansion bound.

use super::*;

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
