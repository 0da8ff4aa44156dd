//! The options as a recording's start frame holds them, and the bounds of
//! the degraded-mode rules.

use super::*;

fn options_with(rules: FaultRules) -> PlannerOptions {
    let profile = Profile::builtin().unwrap();
    PlannerOptions {
        traversability: profile.traversability,
        cost_model: CostModel::Classical,
        config: profile.planner,
        goal_m: [1.0, 1.0],
        start_m: [0.0, 0.0],
        rules,
    }
}

/// Recorded options with a risk weight beyond the profile's bound are
/// refused by name; ones within it come back as written.
#[test]
fn an_options_line_with_an_out_of_bound_risk_weight_is_refused() {
    let risky = |kappa| {
        options_text(&options_with(FaultRules {
            mismatch_risk_std: kappa,
            ..FaultRules::DEFAULT
        }))
    };
    let (_, _, _, rules) = parse_options_text(&risky(2.5)).unwrap();
    assert_eq!(rules.mismatch_risk_std, 2.5);
    let err = parse_options_text(&risky(11.0)).unwrap_err();
    assert!(err.contains("mismatch_risk_std"), "{err}");
}

/// Every number comes back bit for bit, so a replay builds the same core.
#[test]
fn recorded_options_come_back_bit_for_bit() {
    let mut options = options_with(FaultRules {
        mismatch_residual: 0.1 + 0.2,
        mismatch_duration_s: 1.0 / 3.0,
        mismatch_risk_std: 0.7,
        map_deadline_ns: 123_456_789,
        ..FaultRules::DEFAULT
    });
    options.goal_m = [3.000_000_000_000_000_4, -0.0];
    options.start_m = [1e-300, 12.345_678_901_234_567];
    let (cost, goal, start, rules) = parse_options_text(&options_text(&options)).unwrap();
    assert_eq!(cost, CostModel::Classical);
    assert_eq!(goal.map(f64::to_bits), options.goal_m.map(f64::to_bits));
    assert_eq!(start.map(f64::to_bits), options.start_m.map(f64::to_bits));
    assert_eq!(rules, options.rules);
    assert_eq!(rules.mismatch_residual.to_bits(), (0.1f64 + 0.2).to_bits());
}

/// A key the format does not have, or one missing, is refused.
#[test]
fn unknown_or_missing_keys_are_refused() {
    let text = options_text(&options_with(FaultRules::DEFAULT));
    let err = parse_options_text(&format!("colour = \"red\"\n{text}")).unwrap_err();
    assert!(err.contains("colour"), "{err}");
    let without_start: String = text
        .lines()
        .filter(|l| !l.starts_with("start"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(parse_options_text(&without_start).is_err());
    let err = parse_options_text(&text.replace("cost = \"classical\"", "cost = \"cheapest\"")).unwrap_err();
    assert!(err.contains("cheapest"), "{err}");
}

/// Each bound refuses its field by name, at the first value beyond it.
#[test]
fn fault_rules_are_checked_field_by_field() {
    let d = FaultRules::DEFAULT;
    assert_eq!(d.checked(), Ok(d));
    let refused = |rules: FaultRules| rules.checked().unwrap_err().field;
    let hour_ns = (MAX_DEADLINE_S * 1e9) as u64;
    assert!(
        FaultRules {
            map_deadline_ns: hour_ns,
            ..d
        }
        .checked()
        .is_ok()
    );
    assert_eq!(
        refused(FaultRules {
            map_deadline_ns: hour_ns + 1,
            ..d
        }),
        "map_deadline_ns"
    );
    assert_eq!(
        refused(FaultRules {
            estimate_deadline_ns: u64::MAX,
            ..d
        }),
        "estimate_deadline_ns"
    );
    assert_eq!(
        refused(FaultRules {
            mismatch_duration_s: 0.0,
            ..d
        }),
        "mismatch_duration_s"
    );
    assert_eq!(
        refused(FaultRules {
            mismatch_duration_s: f64::NAN,
            ..d
        }),
        "mismatch_duration_s"
    );
    assert_eq!(
        refused(FaultRules {
            mismatch_residual: 1.5,
            ..d
        }),
        "mismatch_residual"
    );
    assert_eq!(
        refused(FaultRules {
            mismatch_risk_std: -0.1,
            ..d
        }),
        "mismatch_risk_std"
    );
    assert!(
        FaultRules {
            mismatch_residual: 1.0,
            mismatch_risk_std: 10.0,
            ..d
        }
        .checked()
        .is_ok()
    );
    let e = FaultRules {
        mismatch_residual: 2.0,
        ..d
    }
    .checked()
    .unwrap_err();
    assert_eq!(e.bound, MISMATCH_RESIDUAL);
    assert_eq!(e.to_string(), "mismatch_residual must be in (0, 1], got 2");
}
