//! Pins the wire layout: a change to any size, alignment or offset must be
//! deliberate (bump `WIRE_VERSION`, regenerate the header, update this table).

use slipnav_interfaces::{LAYOUTS, WIRE_VERSION};

/// `(type, size, align, [(field, offset)])`.
type Pinned = (&'static str, usize, usize, &'static [(&'static str, usize)]);

/// As shipped with wire version 5 (RoverState gained the heading turned in
/// place and the time turning; version 4 the slip and slip-rate std).
const PINNED: &[Pinned] = &[
    (
        "Stamp",
        32,
        8,
        &[
            ("version", 0),
            ("reserved", 4),
            ("seq", 8),
            ("monotonic_ns", 16),
            ("sim_time_s", 24),
        ],
    ),
    (
        "MapHeader",
        80,
        8,
        &[
            ("stamp", 0),
            ("kind", 32),
            ("origin_row", 36),
            ("origin_col", 40),
            ("rows", 44),
            ("cols", 48),
            ("map_rows", 52),
            ("map_cols", 56),
            ("reserved", 60),
            ("resolution_m", 64),
            ("checksum", 72),
        ],
    ),
    (
        "RoverState",
        176,
        8,
        &[
            ("stamp", 0),
            ("x_m", 32),
            ("y_m", 40),
            ("heading_rad", 48),
            ("forward_velocity_m_s", 56),
            ("pitch_rad", 64),
            ("roll_rad", 72),
            ("odometer_m", 80),
            ("true_slip", 88),
            ("true_slip_rate_per_s", 96),
            ("true_slip_mean", 104),
            ("true_slip_max", 112),
            ("true_slip_rate_mean_abs_per_s", 120),
            ("true_slip_std", 128),
            ("true_slip_rate_std_per_s", 136),
            ("true_heading_change_rad", 144),
            ("true_turning_s", 152),
            ("plan_seq", 160),
            ("status", 168),
            ("reserved", 172),
        ],
    ),
    (
        "WheelTelemetry",
        120,
        8,
        &[
            ("stamp", 0),
            ("body_forward_velocity_m_s", 32),
            ("pitch_rad", 40),
            ("wheel_count", 48),
            ("reserved", 52),
            ("wheel_angular_velocity_rad_s", 56),
        ],
    ),
    (
        "SlipEstimate",
        104,
        8,
        &[
            ("stamp", 0),
            ("telemetry_seq", 32),
            ("slip_ratio", 40),
            ("slip_rate_per_s", 48),
            ("slip_rate_std_per_s", 56),
            ("selected_slip_rate_per_s", 64),
            ("confidence", 72),
            ("residual", 80),
            ("curve_switches", 88),
            ("selected_curve", 96),
            ("status", 100),
        ],
    ),
    ("Goal", 48, 8, &[("stamp", 0), ("x_m", 32), ("y_m", 40)]),
    (
        "Waypoint",
        16,
        4,
        &[("x_m", 0), ("y_m", 4), ("row", 8), ("col", 12)],
    ),
    (
        "PlanHeader",
        272,
        8,
        &[
            ("stamp", 0),
            ("status", 32),
            ("waypoint_count", 36),
            ("goal_x_m", 40),
            ("goal_y_m", 48),
            ("cost", 56),
            ("length_m", 64),
            ("slip_mean", 72),
            ("slip_max", 80),
            ("slip_std", 88),
            ("map_seq", 96),
            ("estimate_seq", 104),
            ("state_seq", 112),
            ("goal_seq", 120),
            ("trigger_map_ns", 128),
            ("trigger_received_ns", 136),
            ("trigger_queued_ns", 144),
            ("cycle_ns", 152),
            ("expansions", 160),
            ("replan_count", 168),
            ("selected_curve", 176),
            ("cost_model", 180),
            ("no_path_reason", 184),
            ("refused_goal_reason", 188),
            ("goal_publisher_hi", 192),
            ("goal_publisher_lo", 200),
            ("refused_goal_publisher_hi", 208),
            ("refused_goal_publisher_lo", 216),
            ("refused_goal_seq", 224),
            ("refused_goal_x_m", 232),
            ("refused_goal_y_m", 240),
            ("map_digest", 248),
            ("map_rebuilds", 256),
            ("observed_cells", 264),
        ],
    ),
    (
        "Heartbeat",
        248,
        8,
        &[
            ("stamp", 0),
            ("role", 32),
            ("mode", 36),
            ("pid", 40),
            ("reason_count", 44),
            ("cycle_last_ns", 48),
            ("cycle_max_ns", 56),
            ("deadline_misses", 64),
            ("messages_in", 72),
            ("messages_out", 80),
            ("rejected", 88),
        ],
    ),
];

#[test]
fn every_wire_type_keeps_its_pinned_layout() {
    assert_eq!(WIRE_VERSION, 5, "a new wire version needs a new pinned table");
    assert_eq!(LAYOUTS.len(), PINNED.len());
    for (layout, &(name, size, align, fields)) in LAYOUTS.iter().zip(PINNED) {
        assert_eq!(layout.name, name);
        assert_eq!((layout.size, layout.align), (size, align), "{name}");
        let actual: Vec<(&str, usize)> = layout.fields.iter().map(|f| (f.name, f.offset)).collect();
        assert_eq!(actual, fields, "{name}");
    }
}
