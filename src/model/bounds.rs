//! The model's parameter bounds: the plausible range of every number a
//! profile or a caller can set, and the one error a parameter out of its
//! range gives. The model checks its own parameters against these (rover
//! geometry, cost weights, curves); the profile loader above reports them
//! with the profile's key names.
//!
//! The upper ends are an order
//! of magnitude or more beyond any wheeled rover or test bed, so that they
//! catch typos and unit slips without judging a design; with them, every
//! size the planner derives from a profile stays far from overflow.
//!
//! ```
//! use slipnav::model::bounds::{self, in_range};
//!
//! assert!(bounds::W_SLIP.contains(0.5));
//! assert_eq!(bounds::W_SLIP.to_string(), "[0, 1]");
//! let refused = in_range("cost.w_slip", 1.5, bounds::W_SLIP).unwrap_err();
//! assert_eq!(refused.to_string(), "cost.w_slip must be in [0, 1], got 1.5");
//! ```

use super::curve::CurveError;
use std::borrow::Cow;
use std::fmt;
use thiserror::Error;

/// Largest `cost.risk-std` (kappa) accepted: beyond it the spread term
/// outweighs the slip itself by an order of magnitude (the curves' std is
/// at most 0.5), which is a typo rather than a risk attitude.
pub const MAX_RISK_STD: f64 = 10.0;

/// An interval of plausible values, each end open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
    /// Whether `hi` itself is excluded.
    pub hi_open: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            hi_open: false,
        }
    }

    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: false,
        }
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: true,
        }
    }

    /// `[lo, hi)`.
    pub const fn below(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            hi_open: true,
        }
    }

    /// The same range of angles in radians, from degrees.
    pub fn to_radians(self) -> Self {
        Self {
            lo: self.lo.to_radians(),
            hi: self.hi.to_radians(),
            ..self
        }
    }

    /// Whether `v` lies in the range (never for NaN).
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open { v > self.lo } else { v >= self.lo };
        let below = if self.hi_open { v < self.hi } else { v <= self.hi };
        above && below
    }

    /// `v` when it is finite and in the range, else why not, as the end of
    /// a sentence that starts with the value's name.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if !v.is_finite() {
            Err(format!("must be a finite number, got {v}"))
        } else if self.contains(v) {
            Ok(v)
        } else {
            Err(format!("must be in {self}, got {}", readable(v)))
        }
    }
}

/// A number as a person reads it: exponent notation when it is very large
/// or very small (`1e300`, not three hundred zeros).
fn readable(v: f64) -> String {
    let magnitude = v.abs();
    if magnitude >= 1e9 || (magnitude > 0.0 && magnitude < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        let close = if self.hi_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", readable(self.lo), readable(self.hi))
    }
}

/// A model parameter outside its plausible range (the bounds of this
/// file), or parameters that cannot hold together.
///
/// ```
/// use slipnav::model::ParamError;
/// use slipnav::model::bounds::{W_SLIP, in_range};
///
/// let e = in_range("cost.w_slip", f64::NAN, W_SLIP).unwrap_err();
/// assert_eq!(e.name(), "cost.w_slip");
/// assert_eq!(e.reason(), "must be a finite number, got NaN");
/// let e = ParamError::CurveMode { missing: "negative" };
/// assert_eq!(e.name(), "curves");
/// assert!(e.to_string().starts_with("curves curve mode 'signed' needs curves of both signs"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum ParamError {
    /// The named parameter (its field name) and why it is refused.
    #[error("{name} {reason}")]
    OutOfRange {
        /// The field, e.g. `cost.w_slip`.
        name: &'static str,
        /// What was wrong, with the range.
        reason: String,
    },
    /// A rover whose axles coincide (`l_f + l_r = 0`): no pitch.
    #[error("rover.l_front_m plus l_rear_m must be > 0")]
    NoWheelbase,
    /// A curve set that the cost's curve mode cannot use: mode `signed`
    /// with no curve of one sign of slip rate (MODEL.md section 3).
    #[error("curves {}", CurveError::MissingSign(missing))]
    CurveMode {
        /// The sign missing, `"positive"` or `"negative"`.
        missing: &'static str,
    },
}

impl ParamError {
    /// The refused parameter's field name, e.g. `cost.w_slip`.
    pub fn name(&self) -> &'static str {
        match self {
            ParamError::OutOfRange { name, .. } => name,
            ParamError::NoWheelbase => "rover.l_front_m",
            ParamError::CurveMode { .. } => "curves",
        }
    }

    /// Why it was refused, with the range, without the name.
    pub fn reason(&self) -> Cow<'_, str> {
        match self {
            ParamError::OutOfRange { reason, .. } => Cow::Borrowed(reason),
            ParamError::NoWheelbase => Cow::Borrowed("plus l_rear_m must be > 0"),
            ParamError::CurveMode { missing } => Cow::Owned(CurveError::MissingSign(missing).to_string()),
        }
    }
}

/// `value` if it lies in `range`, else an error naming `name`.
pub fn in_range(name: &'static str, value: f64, range: Range) -> Result<f64, ParamError> {
    range
        .check(value)
        .map_err(|reason| ParamError::OutOfRange { name, reason })
}

/// Rover mass, kg (Perseverance: 1,025 kg).
pub const MASS_KG: Range = Range::above(0.0, 10_000.0);
/// Wheels sharing the load (MODEL.md section 3).
pub const WHEEL_COUNT: [u32; 2] = [1, 16];
/// Wheel radius, m.
pub const WHEEL_RADIUS_M: Range = Range::above(0.0, 5.0);
/// Body centre to an axle, m (`l_f`, `l_r`).
pub const AXLE_OFFSET_M: Range = Range::closed(0.0, 20.0);
/// Track width `T`, m.
pub const TRACK_M: Range = Range::above(0.0, 20.0);
/// Body height `H`, m.
pub const BODY_HEIGHT_M: Range = Range::closed(0.0, 20.0);
/// Wheel angular velocity, deg/s (ten turns a second).
pub const WHEEL_ANGULAR_VELOCITY_DEG_S: Range = Range::above(0.0, 3_600.0);
/// Gravity, m/s^2 (Jupiter's cloud tops: 24.8).
pub const GRAVITY_M_S2: Range = Range::above(0.0, 100.0);
/// Roll and pitch limits, deg.
pub const LIMIT_DEG: Range = Range::above(0.0, 90.0);
/// `w_d`: the distance weight; positive so that the heuristic is admissible.
pub const W_DISTANCE: Range = Range::above(0.0, 1_000.0);
/// `W_s` of the proposed cost.
pub const W_SLIP: Range = Range::closed(0.0, 1.0);
/// `N_s`: the slip normaliser (slip ratios are in [0, 1]).
pub const N_SLIP: Range = Range::closed(1e-3, 1_000.0);
/// `W_roll`, `W_pitch` of the classical cost.
pub const CLASSICAL_WEIGHT: Range = Range::closed(0.0, 1_000.0);
/// Radius of the transient window, m.
pub const TRANSIENT_RADIUS_M: Range = Range::closed(0.0, 1_000.0);
/// kappa of the risk term.
pub const RISK_STD: Range = Range::closed(0.0, MAX_RISK_STD);
/// `rho`, the scale of the proposed cost's roll term.
pub const ROLL_SCALE: Range = Range::closed(0.0, 10.0);
/// `w_t`, the weight of the proposed cost's turn term.
pub const TURN_WEIGHT: Range = Range::closed(0.0, 100.0);
/// Side of the default map, m.
pub const MAP_SIZE_M: Range = Range::above(0.0, 100_000.0);
/// Cell size of the default map, m.
pub const RESOLUTION_M: Range = Range::closed(1e-3, 1_000.0);
/// A coordinate of the default start or goal, m.
pub const POINT_M: Range = Range::closed(-1e6, 1e6);
/// The planner's memory budget, MiB (1 TiB).
pub const MEMORY_BUDGET_MIB: Range = Range::above(0.0, 1_048_576.0);
/// The replacement margin of a new path.
pub const HYSTERESIS_FRACTION: Range = Range::below(0.0, 1.0);
/// The heading-aware search's horizon, metres (0: the whole route).
pub const HEADING_HORIZON_M: Range = Range::closed(0.0, 1_000.0);
/// Planner threads (the flight computer has 2 cores).
pub const WORKER_THREADS: [i64; 2] = [1, 2];
/// A curve's slip rate, 1/s (Table 2 spans -0.2 to 0.2). A test-bed run
/// at rate `q` lasts `1/q` s, so at 1 /s or more a 10 Hz log has at most
/// ten samples; a value that large is a label in percent per second
/// (MODEL.md section 6), refused with that hint.
pub const SLIP_RATE_PER_S: Range = Range::open(-1.0, 1.0);
/// A curve coefficient (Table 2's largest is 2921).
pub const COEFFICIENT: Range = Range::closed(-1e12, 1e12);
