//! Slip estimates: a fresh confident one selects the window's curve, and
//! refused ones degrade the plan.

use super::*;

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
fn a_curve_the_cost_does_not_read_is_republished_without_a_replan_and_one_it_reads_replans() {
    // The default cost predicts the sand's slip: the curve enters no edge.
    let mut core = with_map();
    let replans = core.replans;
    core.step(&est_input(estimate(1, T0, 2, ESTIMATE_CONFIDENT), T0))
        .unwrap();
    let plan = decide(&mut core, T0 + MS).expect("republished with the new curve");
    assert_eq!(plan.header.selected_curve, 2);
    assert_eq!(
        core.replans, replans,
        "no replan for a curve the cost does not read"
    );
    assert!(!core.dirty);
    // The same estimate again is news to nobody: nothing is published.
    core.step(&est_input(estimate(2, T0 + MS, 2, ESTIMATE_CONFIDENT), T0 + MS))
        .unwrap();
    assert!(decide(&mut core, T0 + 2 * MS).is_none());
    assert_eq!(core.replans, replans);
    // The paper's cost reads the selected curve: its change is a replan.
    let mut paper = with_map_of(Profile::builtin_paper_cost().unwrap());
    let replans = paper.replans;
    paper
        .step(&est_input(estimate(1, T0, 2, ESTIMATE_CONFIDENT), T0))
        .unwrap();
    assert_eq!(decide(&mut paper, T0 + MS).unwrap().header.selected_curve, 2);
    assert_eq!(paper.replans, replans + 1);
}
