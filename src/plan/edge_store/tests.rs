use super::*;
use crate::config::Profile;
use crate::model::CostModel;

#[test]
fn codes_pack_two_bits_per_cell_and_slots_alternate() {
    let t = Profile::builtin().unwrap().traversability;
    let mut store = EdgeStore::new(100, EdgeEvaluator::new(&t, CostModel::Proposed, 0.1));
    for cell in 0..100 {
        store.set_code(cell, (cell % 3) as u8);
    }
    for cell in 0..100 {
        assert_eq!(store.code(cell), (cell % 3) as u8, "{cell}");
    }
    let a = store.code_for(4, 0);
    assert_eq!(store.code_for(4, a), a, "same curve, same slot");
    let b = store.code_for(7, a);
    assert_ne!(a, b);
    assert_eq!((store.curve_of(a), store.curve_of(b)), (Some(4), Some(7)));
    assert_eq!(store.curve_of(0), None);
}
