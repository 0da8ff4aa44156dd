//! Sizes, alignments and field offsets of the wire types, for the layout
//! checks in `tests/`.

use crate::{
    Goal, Heartbeat, MapHeader, PlanHeader, RoverState, SlipEstimate, Stamp, Waypoint, WheelTelemetry,
};

/// Size, alignment and field offsets of one wire type, for layout checks
/// (the tests compare them with pinned values and with a C compiler's view
/// of `include/slipnav.h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeLayout {
    pub name: &'static str,
    pub size: usize,
    pub align: usize,
    /// Fields in declaration order.
    pub fields: &'static [FieldLayout],
}

/// One field of a [`TypeLayout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldLayout {
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
}

/// Size of a field's type, named through an accessor.
const fn field_size<T, F>(_field: fn(&T) -> &F) -> usize {
    core::mem::size_of::<F>()
}

macro_rules! layout_of {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        TypeLayout {
            name: stringify!($ty),
            size: core::mem::size_of::<$ty>(),
            align: core::mem::align_of::<$ty>(),
            fields: &[$(FieldLayout {
                name: stringify!($field),
                offset: core::mem::offset_of!($ty, $field),
                size: field_size(|v: &$ty| &v.$field),
            }),*],
        }
    };
}

/// The layout of every wire type.
///
/// ```rust
/// use slipnav_interfaces::{LAYOUTS, SIZE_MAP_HEADER};
///
/// assert_eq!(LAYOUTS.len(), 9);
/// let map = LAYOUTS.iter().find(|l| l.name == "MapHeader").ok_or("no MapHeader")?;
/// assert_eq!((map.size, map.align), (SIZE_MAP_HEADER, 8));
/// // The checksum is the last field, right after the resolution.
/// let last = map.fields.last().ok_or("no fields")?;
/// assert_eq!((last.name, last.offset, last.size), ("checksum", 72, 8));
/// # Ok::<(), &str>(())
/// ```
pub const LAYOUTS: &[TypeLayout] = &[
    layout_of!(Stamp {
        version,
        reserved,
        seq,
        monotonic_ns,
        sim_time_s
    }),
    layout_of!(MapHeader {
        stamp,
        kind,
        origin_row,
        origin_col,
        rows,
        cols,
        map_rows,
        map_cols,
        reserved,
        resolution_m,
        checksum
    }),
    layout_of!(RoverState {
        stamp,
        x_m,
        y_m,
        heading_rad,
        forward_velocity_m_s,
        pitch_rad,
        roll_rad,
        odometer_m,
        true_slip,
        true_slip_rate_per_s,
        true_slip_mean,
        true_slip_max,
        true_slip_rate_mean_abs_per_s,
        true_slip_std,
        true_slip_rate_std_per_s,
        true_heading_change_rad,
        true_turning_s,
        plan_seq,
        status,
        reserved
    }),
    layout_of!(WheelTelemetry {
        stamp,
        body_forward_velocity_m_s,
        pitch_rad,
        wheel_count,
        reserved,
        wheel_angular_velocity_rad_s
    }),
    layout_of!(SlipEstimate {
        stamp,
        telemetry_seq,
        slip_ratio,
        slip_rate_per_s,
        slip_rate_std_per_s,
        selected_slip_rate_per_s,
        confidence,
        residual,
        curve_switches,
        selected_curve,
        status
    }),
    layout_of!(Goal { stamp, x_m, y_m }),
    layout_of!(Waypoint { x_m, y_m, row, col }),
    layout_of!(PlanHeader {
        stamp,
        status,
        waypoint_count,
        goal_x_m,
        goal_y_m,
        cost,
        length_m,
        slip_mean,
        slip_max,
        slip_std,
        map_seq,
        estimate_seq,
        state_seq,
        goal_seq,
        trigger_map_ns,
        trigger_received_ns,
        trigger_queued_ns,
        cycle_ns,
        expansions,
        replan_count,
        selected_curve,
        cost_model,
        no_path_reason,
        refused_goal_reason,
        goal_publisher_hi,
        goal_publisher_lo,
        refused_goal_publisher_hi,
        refused_goal_publisher_lo,
        refused_goal_seq,
        refused_goal_x_m,
        refused_goal_y_m,
        map_digest,
        map_rebuilds,
        observed_cells
    }),
    layout_of!(Heartbeat {
        stamp,
        role,
        mode,
        pid,
        reason_count,
        cycle_last_ns,
        cycle_max_ns,
        deadline_misses,
        messages_in,
        messages_out,
        rejected
    }),
];
