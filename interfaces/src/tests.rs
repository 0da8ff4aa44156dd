use super::*;

#[test]
fn checksum_changes_with_any_elevation_or_geometry() {
    let header = MapHeader {
        stamp: Stamp::new(1, 2, NO_SIM_TIME),
        kind: MAP_KIND_PATCH,
        origin_row: 3,
        origin_col: 4,
        rows: 2,
        cols: 2,
        map_rows: 10,
        map_cols: 10,
        reserved: 0,
        resolution_m: 0.1,
        checksum: 0,
    };
    let z = [0.0f32, 1.0, 2.0, 3.0];
    let base = map_checksum(&header, z);
    let mut changed = z;
    changed[2] = f32::from_bits(2.0f32.to_bits() ^ 1);
    assert_ne!(map_checksum(&header, changed), base);
    let moved = MapHeader {
        origin_col: 5,
        ..header
    };
    assert_ne!(map_checksum(&moved, z), base);
    // The stamp is not covered: a republished map keeps its checksum.
    let restamped = MapHeader {
        stamp: Stamp::new(9, 9, 1.0),
        ..header
    };
    assert_eq!(map_checksum(&restamped, z), base);
}

#[test]
fn layouts_have_no_implicit_padding() {
    // Every byte of a message belongs to a named field, so nothing
    // uninitialised crosses the process boundary and C sees the same bytes.
    for layout in LAYOUTS {
        let mut end = 0;
        for field in layout.fields {
            assert_eq!(field.offset, end, "{}.{} follows a gap", layout.name, field.name);
            end = field.offset + field.size;
        }
        assert_eq!(end, layout.size, "{} has tail padding", layout.name);
    }
}

#[test]
fn fixed_array_counts_are_clamped_on_read() {
    let telemetry = WheelTelemetry {
        stamp: Stamp::new(1, 1, 0.0),
        body_forward_velocity_m_s: 0.0,
        pitch_rad: 0.0,
        wheel_count: 1000,
        reserved: 0,
        wheel_angular_velocity_rad_s: [1.0; MAX_WHEELS],
    };
    assert_eq!(telemetry.wheels().len(), MAX_WHEELS);
    let beat = Heartbeat {
        stamp: Stamp::new(1, 1, NO_SIM_TIME),
        role: ROLE_PLANNER,
        mode: 0,
        pid: 1,
        reason_count: u32::MAX,
        cycle_last_ns: 0,
        cycle_max_ns: 0,
        deadline_misses: 0,
        messages_in: 0,
        messages_out: 0,
        rejected: [0; MAX_REJECT_REASONS],
    };
    assert_eq!(beat.rejected_counts().len(), MAX_REJECT_REASONS);
}
