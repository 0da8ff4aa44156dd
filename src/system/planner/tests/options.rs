//! The options as a recording's start frame holds them.

use super::*;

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
