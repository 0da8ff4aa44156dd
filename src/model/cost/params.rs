//! The cost's weights, normalisers and limits (`w_d`, `W_s`, `N_s`,
//! `rho`, `w_t`, `w_r`, `W_roll`, `W_pitch`, `N_roll`, `N_pitch`) and their
//! check against the model's bounds, which makes every edge cost at least
//! `w_d * l > 0`.

use super::options::{SlipAlong, SlipObjective, SlipPrediction};
use crate::model::bounds::ParamError;
use crate::model::curve::CurveMode;
use crate::model::pose::Pose;

/// Cost weights, normalisers and limits. Angles in radians.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::{CostParams, SlipPrediction};
///
/// let cost = *Profile::builtin()?.traversability.cost();
/// assert_eq!(cost.checked(), Ok(cost));
/// // The paper's cost: N_s = 1, the curves' mean, no turn, rate or risk term.
/// let paper = cost.with_paper_options();
/// assert_eq!((paper.n_slip, paper.slip_prediction), (1.0, SlipPrediction::Curves));
/// // The turn term needs a pitch that the sand's records do not carry.
/// let sand = CostParams { slip_prediction: SlipPrediction::Sand, turn_weight: 1.0, ..cost };
/// assert_eq!(sand.checked().unwrap_err().name(), "cost.turn_weight");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostParams {
    /// `w_d`, the cost per metre of distance (makes the heuristic admissible).
    pub w_distance: f64,
    /// `W_s` of the proposed cost.
    pub w_slip: f64,
    /// `N_s`.
    pub n_slip: f64,
    /// `W_roll` of the classical cost.
    pub classical_w_roll: f64,
    /// `W_pitch` of the classical cost.
    pub classical_w_pitch: f64,
    /// Limit and normaliser `N_roll`.
    pub max_roll_rad: f64,
    /// Limit and normaliser `N_pitch`.
    pub max_pitch_rad: f64,
    /// Radius around the rover where the selected curve replaces the mean.
    pub transient_radius_m: f64,
    /// Which curves apply to an edge (MODEL.md section 3).
    pub curve_mode: CurveMode,
    /// `kappa` of the risk term: where the cost uses the mean slip it uses
    /// `s_mean + kappa * s_std` (MODEL.md section 3); 0 = the paper's cost.
    pub risk_std: f64,
    /// What `s_j` is: the curves' mean (the paper), or the sand's slip.
    pub slip_prediction: SlipPrediction,
    /// What the slip term integrates: slip per metre (the paper) or per second.
    pub slip_objective: SlipObjective,
    /// `rho`, the scale of the proposed cost's roll term `(1 - W_s) |roll| /
    /// N_roll`; 1 = the paper's cost, 0 = no roll term.
    pub roll_scale: f64,
    /// `w_t`, the weight of the turn term (the slip jump of a 45 degree
    /// turn at the destination, per metre); 0 = the paper's cost.
    pub turn_weight: f64,
    /// `w_r`, the weight of the rate term `|s0(theta_j) - s0(theta_i)| / l`
    /// (the steady slip's change along the edge: the slip rate the terrain
    /// imposes, integrated over the drive); 0 = the paper's cost. Only with
    /// [`SlipPrediction::Sand`], whose records see both poses.
    pub rate_weight: f64,
    /// Where along an edge the sand's prediction takes its slip: at the
    /// destination (MODEL.md section 4) or over the whole edge. Only with
    /// [`SlipPrediction::Sand`].
    pub slip_along: SlipAlong,
}

impl CostParams {
    /// The paper's cost (eq. 16 as MODEL.md section 4 fixes it) with these
    /// weights: `N_s = 1`, slip predicted by the curves, per metre of
    /// distance, the roll term unscaled, no turn, rate or risk term. `w_d`,
    /// `W_s`, the curve mode, the window and the limits stay. The fidelity
    /// reference that the study's `paper` method and `profiles/paper-cost.toml`
    /// reproduce, whatever the profile's default cost is.
    pub fn with_paper_options(self) -> Self {
        Self {
            n_slip: 1.0,
            risk_std: 0.0,
            slip_prediction: SlipPrediction::Curves,
            slip_objective: SlipObjective::Distance,
            roll_scale: 1.0,
            turn_weight: 0.0,
            rate_weight: 0.0,
            slip_along: SlipAlong::Destination,
            ..self
        }
    }

    /// Every parameter finite and within its plausible range (the
    /// profile's [`bounds`](crate::model::bounds), limits in radians), in
    /// the order of the fields; the options' combinations are
    /// [`checked`](Self::checked)'s.
    pub fn check_ranges(&self) -> Result<(), ParamError> {
        use crate::model::bounds::*;
        in_range("cost.w_distance", self.w_distance, W_DISTANCE)?;
        in_range("cost.w_slip", self.w_slip, W_SLIP)?;
        in_range("cost.n_slip", self.n_slip, N_SLIP)?;
        in_range("cost.classical_w_roll", self.classical_w_roll, CLASSICAL_WEIGHT)?;
        in_range("cost.classical_w_pitch", self.classical_w_pitch, CLASSICAL_WEIGHT)?;
        in_range("cost.max_roll_rad", self.max_roll_rad, LIMIT_DEG.to_radians())?;
        in_range("cost.max_pitch_rad", self.max_pitch_rad, LIMIT_DEG.to_radians())?;
        in_range(
            "cost.transient_radius_m",
            self.transient_radius_m,
            TRANSIENT_RADIUS_M,
        )?;
        in_range("cost.risk_std", self.risk_std, RISK_STD)?;
        in_range("cost.roll_scale", self.roll_scale, ROLL_SCALE)?;
        in_range("cost.turn_weight", self.turn_weight, TURN_WEIGHT)?;
        in_range("cost.rate_weight", self.rate_weight, TURN_WEIGHT)?;
        Ok(())
    }

    /// These parameters if every one is finite and within its plausible
    /// range (the profile's [`bounds`](crate::model::bounds), limits in
    /// radians): with `w_d > 0`, `0 <= W_s <= 1`, `N_s > 0` and positive
    /// limits, every edge cost is at least `w_d * l > 0`, which the
    /// searches' heuristic relies on.
    pub fn checked(self) -> Result<Self, ParamError> {
        self.check_ranges()?;
        // A sand record carries its whole cost, not the pitch the turn
        // term's table reads; the rate term needs both poses, which only
        // the sand's records see.
        if self.turn_weight > 0.0 && self.slip_prediction == SlipPrediction::Sand {
            return Err(ParamError::OutOfRange {
                name: "cost.turn_weight",
                reason: "must be 0 with slip-prediction \"sand\" (use \"steady\" or \"curves\")".to_string(),
            });
        }
        // The sand's prediction is one slip, not a mean over curves: it has
        // no spread for kappa to weigh, and its records carry the term, so a
        // kappa would silently change nothing.
        if self.risk_std > 0.0 && self.slip_prediction == SlipPrediction::Sand {
            return Err(ParamError::OutOfRange {
                name: "cost.risk_std",
                reason: "must be 0 with slip-prediction \"sand\", which has no spread (use \"steady\" or \"curves\")"
                    .to_string(),
            });
        }
        if self.slip_along == SlipAlong::Edge && self.slip_prediction != SlipPrediction::Sand {
            return Err(ParamError::OutOfRange {
                name: "cost.slip_along",
                reason:
                    "\"edge\" needs slip-prediction \"sand\" (the other predictions' records carry one pitch)"
                        .to_string(),
            });
        }
        if self.rate_weight > 0.0 && self.slip_prediction != SlipPrediction::Sand {
            return Err(ParamError::OutOfRange {
                name: "cost.rate_weight",
                reason: "must be 0 unless slip-prediction is \"sand\"".to_string(),
            });
        }
        Ok(self)
    }

    /// Whether a pose is within `|roll| <= max_roll`, `|pitch| <= max_pitch`.
    #[inline]
    pub fn within_limits(&self, pose: Pose) -> bool {
        pose.roll_rad.abs() <= self.max_roll_rad && pose.pitch_rad.abs() <= self.max_pitch_rad
    }
}
