use super::*;
use proptest::prelude::*;

fn key(k1: f32) -> Key {
    Key { k1, k2: 0.0 }
}

#[test]
fn pops_in_key_order_and_breaks_ties_by_k2_then_item() {
    let mut h = IndexedHeap::new(8);
    h.insert_or_update(3, Key { k1: 1.0, k2: 2.0 }).unwrap();
    h.insert_or_update(1, Key { k1: 1.0, k2: 1.0 }).unwrap();
    h.insert_or_update(5, key(0.5)).unwrap();
    h.insert_or_update(2, Key { k1: 1.0, k2: 1.0 }).unwrap();
    let order: Vec<u32> = std::iter::from_fn(|| h.pop().map(|(_, i)| i)).collect();
    assert_eq!(order, vec![5, 1, 2, 3]);
    assert!(h.is_empty());
}

#[test]
fn a_full_heap_hands_the_item_back() {
    let mut h = IndexedHeap::new(2);
    h.insert_or_update(0, key(1.0)).unwrap();
    h.insert_or_update(1, key(2.0)).unwrap();
    assert_eq!(
        h.insert_or_update(2, key(0.0)),
        Err(HeapFull { item: 2, capacity: 2 })
    );
    // Updating an item already present is fine when full.
    h.insert_or_update(1, key(0.0)).unwrap();
    assert_eq!(h.top().map(|t| t.1), Some(1));
}

proptest! {
    #[test]
    fn matches_a_sorted_model_under_random_operations(
        ops in proptest::collection::vec((0u32..32, -50i32..50, 0u8..3), 1..200)
    ) {
        let mut h = IndexedHeap::new(32);
        let mut model: Vec<Option<f32>> = vec![None; 32];
        for (item, k, op) in ops {
            match op {
                0 | 1 => {
                    h.insert_or_update(item, key(k as f32)).unwrap();
                    model[item as usize] = Some(k as f32);
                }
                _ => {
                    h.remove(item);
                    model[item as usize] = None;
                }
            }
            let best = model
                .iter()
                .enumerate()
                .filter_map(|(i, k)| k.map(|k| (k, i as u32)))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            prop_assert_eq!(h.top().map(|(k, i)| (k.k1, i)), best);
            prop_assert_eq!(h.len(), model.iter().filter(|k| k.is_some()).count());
        }
        h.clear();
        prop_assert!(h.is_empty());
        prop_assert!((0..32).all(|i| !h.contains(i)));
    }

    #[test]
    fn lazy_mode_pops_in_order_and_finishes_as_an_indexed_heap(
        pushes in proptest::collection::vec((0u32..16, 0i32..40), 1..400),
        pops in 0usize..400,
    ) {
        // Up to 400 entries: four levels of the 4-ary lazy heap, full and partial.
        let mut h = IndexedHeap::new(512);
        let mut model: Vec<(f32, u32)> = Vec::new();
        for &(item, k1) in &pushes {
            h.lazy_push(item, k1 as f32).unwrap();
            model.push((k1 as f32, item));
        }
        // Lazy order: k1 up, item up.
        model.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for want in model.iter().take(pops) {
            prop_assert_eq!(h.lazy_pop(), Some(*want));
        }
        // The caller's live keys: even items, at a key of their own.
        let live = |item: u32| item.is_multiple_of(2).then_some(Key { k1: (item % 5) as f32, k2: item as f32 });
        let left: std::collections::HashSet<u32> = model.iter().skip(pops).map(|m| m.1).collect();
        h.finish_lazy(live);
        let mut seen = std::collections::HashSet::new();
        let mut last: Option<Key> = None;
        while let Some((k, i)) = h.pop() {
            prop_assert!(i % 2 == 0 && seen.insert(i), "kept once: {}", i);
            prop_assert_eq!(Some(k), live(i), "kept with the caller's key");
            if let Some(l) = last {
                prop_assert!(!k.less(&l), "indexed order after finish_lazy");
            }
            last = Some(k);
        }
        let want: std::collections::HashSet<u32> = left.into_iter().filter(|i| i % 2 == 0).collect();
        prop_assert_eq!(seen, want, "every live item left is kept");
    }

    #[test]
    fn a_compacted_lazy_heap_keeps_one_live_entry_per_item_in_order(
        pushes in proptest::collection::vec((0u32..8, 0i32..40), 8..64),
    ) {
        let mut h = IndexedHeap::new(64);
        for &(item, k1) in &pushes {
            h.lazy_push(item, k1 as f32).unwrap();
        }
        // Live: odd items, at k1 = 3 * item.
        h.lazy_compact(|item| (item % 2 == 1).then_some(Key { k1: (3 * item) as f32, k2: 0.0 }));
        let mut want: Vec<(f32, u32)> = pushes.iter().map(|p| p.0).filter(|i| i % 2 == 1)
            .collect::<std::collections::BTreeSet<u32>>().into_iter().map(|i| ((3 * i) as f32, i)).collect();
        want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let got: Vec<(f32, u32)> = std::iter::from_fn(|| h.lazy_pop()).collect();
        prop_assert_eq!(got, want);
    }

    #[test]
    fn a_rank_gives_its_key_back_bit_for_bit_and_orders_as_cmp_key(
        a in proptest::num::f32::ANY, b in proptest::num::f32::ANY,
        c in proptest::num::f32::ANY, d in proptest::num::f32::ANY,
    ) {
        let (x, y) = (Key { k1: a, k2: b }, Key { k1: c, k2: d });
        let back = Key::of_rank(x.rank());
        prop_assert_eq!((back.k1.to_bits(), back.k2.to_bits()), (a.to_bits(), b.to_bits()));
        prop_assert_eq!(x.rank().cmp(&y.rank()), x.cmp_key(&y));
    }
}
