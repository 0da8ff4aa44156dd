//! The head of every message: wire version, sequence number and clocks.

use crate::WIRE_VERSION;
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `sim_time_s` of a message that has no sim time (not from the simulator).
pub const NO_SIM_TIME: f64 = f64::NAN;

/// Head of every message.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.Stamp.v5")]
pub struct Stamp {
    /// [`WIRE_VERSION`] of the writer.
    pub version: u32,
    /// Zero; keeps the layout free of implicit padding.
    pub reserved: u32,
    /// Per publisher, starting at 1 and increasing by one per message.
    pub seq: u64,
    /// Publication time, `CLOCK_MONOTONIC` nanoseconds.
    pub monotonic_ns: u64,
    /// Sim time of the simulated rover, seconds; [`NO_SIM_TIME`] (NaN) otherwise.
    pub sim_time_s: f64,
}

impl Stamp {
    /// A stamp of this wire version.
    ///
    /// ```rust
    /// use slipnav_interfaces::{NO_SIM_TIME, Stamp, WIRE_VERSION};
    ///
    /// let stamp = Stamp::new(7, 1_000_000, NO_SIM_TIME);
    /// assert_eq!((stamp.version, stamp.reserved, stamp.seq), (WIRE_VERSION, 0, 7));
    /// // No sim time is NaN, which no time compares equal to.
    /// assert!(stamp.sim_time_s.is_nan());
    /// assert_ne!(stamp, Stamp::new(7, 1_000_000, NO_SIM_TIME));
    /// ```
    pub const fn new(seq: u64, monotonic_ns: u64, sim_time_s: f64) -> Self {
        Self {
            version: WIRE_VERSION,
            reserved: 0,
            seq,
            monotonic_ns,
            sim_time_s,
        }
    }
}
