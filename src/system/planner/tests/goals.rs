//! Goals: checked like maps, and a refusal is echoed to the sender.

use super::*;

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
    assert_eq!(
        strict.step(&too_old).map_err(Rejection::code),
        Err(REJECT_STAMP_TOO_OLD)
    );
    assert_eq!(strict.rejected()[REJECT_STAMP_TOO_OLD], 1);
    // Before any refusal the plan says so with a value no reason takes.
    let mut fresh = core_with(FaultRules::DEFAULT);
    let flat = vec![0.0f32; ROWS * COLS];
    let h = header(MAP_KIND_FULL, 1, T0, (0, 0, ROWS as u32, COLS as u32), &flat);
    fresh.step(&map(&h, &flat, T0)).unwrap();
    let plan = decide(&mut fresh, T0).expect("a first plan");
    assert_eq!(plan.header.refused_goal_reason, REFUSED_GOAL_NONE);
    // A refused goal of sequence number 0 is told from none refused.
    refused(&mut fresh, &goal_from(3, 0, T0, 99.0, 2.0), REJECT_GOAL_OUTSIDE);
    let plan = decide(&mut fresh, T0 + 2 * MS).expect("the refusal is republished");
    assert_eq!(
        (
            plan.header.refused_goal_reason as usize,
            plan.header.refused_goal_seq
        ),
        (REJECT_GOAL_OUTSIDE, 0)
    );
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

#[test]
fn a_restarted_planner_resumes_the_goal_in_force_and_its_publishers_sequence_numbers() {
    let mut core = with_map();
    let manager: u128 = (3 << 64) | 5;
    assert_eq!(core.take_goal_change(), None, "the options' goal is not kept");
    assert_eq!(core.step(&goal_from(manager, 2, T0, 3.0, 1.0)), Ok(None));
    let kept = core.take_goal_change().expect("an accepted goal is to be kept");
    assert_eq!(core.take_goal_change(), None, "once");
    assert_eq!((kept.goal_m, kept.publisher, kept.seq), ([3.0, 1.0], manager, 2));
    // Through the checkpoint's words into a new planner, which plans to it
    // and names it as the old one did.
    let resumed = GoalInForce::from_words(&kept.to_words()).expect("whole");
    assert_eq!(resumed, kept);
    let mut restarted = with_map();
    assert_eq!(restarted.step(&PlannerInput::Resume { goal: resumed }), Ok(None));
    assert_eq!(
        restarted.take_goal_change(),
        None,
        "a resumed goal is kept already"
    );
    let plan = decide(&mut restarted, T0 + MS).expect("a plan to the resumed goal");
    let h = plan.header;
    assert_eq!((h.goal_x_m, h.goal_y_m, h.goal_seq), (3.0, 1.0, 2));
    assert_eq!((h.goal_publisher_hi, h.goal_publisher_lo), (3, 5));
    // The goal in force handed again (iceoryx2's history to the new
    // subscriber, however old) changes nothing and is not refused.
    let old = goal_from(manager, 2, 1, 3.0, 1.0);
    assert_eq!(restarted.step(&old), Ok(None));
    assert_eq!(restarted.rejected().iter().sum::<u64>(), 0);
    assert_eq!(restarted.take_goal_change(), None);
    // An older goal of that publisher stays refused after the restart.
    refused(
        &mut restarted,
        &goal_from(manager, 1, T0, 2.0, 2.0),
        REJECT_SEQ_REGRESSION,
    );
    // The same sequence number at another place is no repeat.
    refused(
        &mut restarted,
        &goal_from(manager, 2, T0, 2.0, 2.0),
        REJECT_SEQ_REGRESSION,
    );
    // A resumed goal that is not finite is refused, and the goal stays.
    let bad = GoalInForce {
        goal_m: [f64::NAN, 1.0],
        ..resumed
    };
    assert_eq!(
        restarted
            .step(&PlannerInput::Resume { goal: bad })
            .map_err(Rejection::code),
        Err(REJECT_GOAL_INVALID)
    );
    assert_eq!(restarted.goal_in_force(), resumed);
}
