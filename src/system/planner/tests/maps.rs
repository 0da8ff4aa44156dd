//! Map messages: each refused map or patch is counted under its reason and
//! changes nothing; an accepted one is in the map, a resent prior loses no
//! observation.

use super::*;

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
