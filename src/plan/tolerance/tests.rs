use super::*;

#[test]
fn costs_disagree_beyond_the_tolerance_or_when_only_one_exists() {
    assert!(!costs_disagree(Some(10.0), Some(10.0 + 1e-6), 10));
    assert!(costs_disagree(Some(10.0), Some(10.01), 10));
    assert!(costs_disagree(Some(1.0), None, 3));
    assert!(!costs_disagree(None, None, 0));
}
