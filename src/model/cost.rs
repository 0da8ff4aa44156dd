//! Edge costs, eq. 8 and 16 as fixed by MODEL.md section 4, and the slip an
//! edge is expected to cause (section 3).
//!
//! proposed:  `c = l (w_d + W_s g(s_j) / N_s + rho (1 - W_s) |roll| / N_roll + w_t J_j)`
//! classical: `c = l (w_d + W_roll |roll| / N_roll + W_pitch |pitch| / N_pitch)`
//! with `N_roll = max_roll`, `N_pitch = max_pitch`. An edge whose pose at
//! the destination is invalid or beyond the limits does not exist.
//!
//! The paper's cost (eq. 16, MODEL.md section 4) is `g(s) = s` (slip per
//! metre of distance), `rho = 1` and `s_j` the mean of the curves that
//! apply ([`SlipPrediction::Curves`]). This project's options, each a
//! profile key: the slip predicted the way the simulated sand produces it
//! ([`SlipPrediction::Steady`], [`SlipPrediction::Sand`]; MODEL.md section
//! 8), slip over driving time ([`SlipObjective::Time`]: `g(s) = s / (1 - s)`,
//! since an edge of length `l` takes `l / (r w (1 - s))` to drive), and the
//! roll term's scale `rho` (`cost.roll-scale`), and the turn term `w_t J_j`
//! (`cost.turn-weight`, 0 in the paper's cost): `J_j` is the slip jump a
//! 45 degree turn in place causes at the destination pose,
//! `(pi / 4) |ds0/dtheta| |roll|` ([`crate::model::sand::turn_exposure`]),
//! since the rover turns in place at every cell and a turn on a cross
//! slope changes its pitch by about `|roll|` times the turn.
//!
//! Deviation, stated in MODEL.md: the paper's eq. 8 has no length term; the
//! length factor and `w_d` make the heuristic `w_d * euclid` admissible and
//! the path cost a path integral.

use super::bounds::ParamError;
use super::curve::{CurveMode, CurveSet, SlipStats};
use super::pose::{Heights, Pose, pose_facing};
use super::rover::RoverParams;
use super::sand::{quasi_static_slip, quasi_static_spread, steady_slip, turn_exposure};

/// Which cost function the planner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostModel {
    /// Slip-rate-aware cost (eq. 16 with the length term).
    Proposed,
    /// Roll/pitch cost (eq. 8 with the length term).
    Classical,
}

impl CostModel {
    /// The model's name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            CostModel::Proposed => "proposed",
            CostModel::Classical => "classical",
        }
    }

    /// The model of a name, `None` if unknown.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "proposed" => Some(CostModel::Proposed),
            "classical" => Some(CostModel::Classical),
            _ => None,
        }
    }
}

/// What the proposed cost takes as an edge's slip `s_j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipPrediction {
    /// The mean of the curves that apply by `curve_mode` (MODEL.md section
    /// 3: the paper's cost).
    Curves,
    /// The sand's steady slip at the destination, `s0(theta_j) =
    /// s*(theta_j, 0)` (MODEL.md section 8): the curves interpolated at slip
    /// rate 0.
    Steady,
    /// `s*(theta_j, q)` with `q` the rate that the edge's change of steady
    /// slip imposes at the rover's speed: `q = (s0(theta_j) - s0(theta_i))
    /// v / l`, `v = r w (1 - s0(theta_j))`, `theta_i` the pitch at the
    /// source facing the edge (0 when that pose is invalid). The selected
    /// curve of the transient window has no effect here: the edge's own
    /// imposed rate replaces the observed one.
    Sand,
}

impl SlipPrediction {
    /// The prediction's name in a profile.
    pub fn name(self) -> &'static str {
        match self {
            SlipPrediction::Curves => "curves",
            SlipPrediction::Steady => "steady",
            SlipPrediction::Sand => "sand",
        }
    }

    /// The prediction of a profile name, `None` if unknown.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "curves" => Some(SlipPrediction::Curves),
            "steady" => Some(SlipPrediction::Steady),
            "sand" => Some(SlipPrediction::Sand),
            _ => None,
        }
    }
}

/// What the proposed cost's slip term integrates along a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipObjective {
    /// Slip per metre of distance, `g(s) = s` (eq. 16 with the length term).
    Distance,
    /// Slip per second of driving, in metres at the no-slip speed:
    /// `g(s) = s / (1 - s)` with `s` capped at [`TIME_OBJECTIVE_MAX_SLIP`].
    /// An edge of length `l` takes `l / (r w (1 - s))` to drive, so the
    /// path sum is `r w` times the time integral of slip.
    Time,
}

impl SlipObjective {
    /// The objective's name in a profile.
    pub fn name(self) -> &'static str {
        match self {
            SlipObjective::Distance => "distance",
            SlipObjective::Time => "time",
        }
    }

    /// The objective of a profile name, `None` if unknown.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "distance" => Some(SlipObjective::Distance),
            "time" => Some(SlipObjective::Time),
            _ => None,
        }
    }

    /// The slip term `g(s)` of a slip ratio (or a risk-raised one).
    #[inline]
    pub fn term(self, slip: f64) -> f64 {
        match self {
            SlipObjective::Distance => slip,
            SlipObjective::Time => {
                let s = slip.clamp(0.0, TIME_OBJECTIVE_MAX_SLIP);
                s / (1.0 - s)
            }
        }
    }
}

/// The time objective caps the slip here (`g` = 19): a rover at higher slip
/// hardly moves, and the cap keeps every cost finite.
pub const TIME_OBJECTIVE_MAX_SLIP: f64 = 0.95;

/// Cost weights, normalisers and limits. Angles in radians.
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
            ..self
        }
    }

    /// These parameters if every one is finite and within its plausible
    /// range (the profile's [`bounds`](super::bounds), limits in
    /// radians): with `w_d > 0`, `0 <= W_s <= 1`, `N_s > 0` and positive
    /// limits, every edge cost is at least `w_d * l > 0`, which the
    /// searches' heuristic relies on.
    pub fn checked(self) -> Result<Self, ParamError> {
        use super::bounds::*;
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
        // A sand record carries its slip term in place of the pitch, which
        // the turn term's table reads; the rate term needs both poses,
        // which only the sand's records see.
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

/// Where an edge's slip `s_j` comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipSource {
    /// Mean over the curves that apply (MODEL.md section 3).
    Mean,
    /// One selected curve (online mode, inside the transient window).
    Curve(usize),
}

/// An evaluated edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeEval {
    /// The edge's cost.
    pub cost: f64,
    /// Slip used by the cost (`s_j`).
    pub slip: f64,
    /// Pose at the destination.
    pub pose: Pose,
}

/// The slip-and-cost model of one rover: everything an edge cost needs.
///
/// The fields are private so that every model in existence has passed
/// [`RoverParams::checked`] and [`CostParams::checked`]: only
/// [`Traversability::new`] and the checked setters build or change one,
/// which is what guarantees the searches' `c >= w_d * l`.
#[derive(Debug, Clone, PartialEq)]
pub struct Traversability {
    /// Geometry and drive of the rover.
    rover: RoverParams,
    /// Weights, normalisers and limits of the cost.
    cost: CostParams,
    /// The slip curves.
    curves: CurveSet,
}

/// Whether the climbed inclination does not decrease from `i` to `j`
/// (MODEL.md section 3); an invalid pose at `i` counts as no change.
#[inline]
pub fn climb_not_decreasing(pitch_from_rad: Option<f64>, pitch_to_rad: f64) -> bool {
    match pitch_from_rad {
        Some(from) => pitch_to_rad <= from,
        None => true,
    }
}

/// Edge cost from the destination pose, its slip, its turn exposure `J_j`
/// and the steady slip's change along it `|s0(theta_j) - s0(theta_i)|`;
/// `None` beyond the limits.
#[inline]
pub fn edge_cost(
    model: CostModel,
    params: &CostParams,
    length_m: f64,
    pose_to: Pose,
    slip_to: f64,
    turn_exposure: f64,
    steady_change: f64,
) -> Option<f64> {
    if !params.within_limits(pose_to) {
        return None;
    }
    let roll = pose_to.roll_rad.abs();
    let pitch = pose_to.pitch_rad.abs();
    let per_metre = match model {
        CostModel::Proposed => {
            params.w_distance
                + params.w_slip * params.slip_objective.term(slip_to) / params.n_slip
                + params.roll_scale * (1.0 - params.w_slip) * roll / params.max_roll_rad
                + params.turn_weight * turn_exposure
                + params.rate_weight * steady_change / length_m
        }
        CostModel::Classical => {
            params.w_distance
                + params.classical_w_roll * roll / params.max_roll_rad
                + params.classical_w_pitch * pitch / params.max_pitch_rad
        }
    };
    Some(length_m * per_metre)
}

impl Traversability {
    /// The model of one rover, its parameters checked
    /// ([`RoverParams::checked`], [`CostParams::checked`]).
    pub fn new(rover: RoverParams, cost: CostParams, curves: CurveSet) -> Result<Self, ParamError> {
        Ok(Self {
            rover: rover.checked()?,
            cost: cost.checked()?,
            curves,
        })
    }

    /// Checks the parameters again, as the planners do on entry. Every
    /// model was checked when it was built or changed, so with the same
    /// bounds this does not fail.
    pub fn check(&self) -> Result<(), ParamError> {
        self.rover.checked()?;
        self.cost.checked()?;
        Ok(())
    }

    /// Geometry and drive of the rover.
    #[inline]
    pub fn rover(&self) -> &RoverParams {
        &self.rover
    }

    /// Weights, normalisers and limits of the cost.
    #[inline]
    pub fn cost(&self) -> &CostParams {
        &self.cost
    }

    /// The slip curves.
    #[inline]
    pub fn curves(&self) -> &CurveSet {
        &self.curves
    }

    /// New rover parameters if they pass [`RoverParams::checked`]; on an
    /// error the model is unchanged.
    pub fn set_rover(&mut self, rover: RoverParams) -> Result<(), ParamError> {
        self.rover = rover.checked()?;
        Ok(())
    }

    /// New cost parameters if they pass [`CostParams::checked`]; on an
    /// error the model is unchanged.
    pub fn set_cost(&mut self, cost: CostParams) -> Result<(), ParamError> {
        self.cost = cost.checked()?;
        Ok(())
    }

    /// A new slip weight `W_s`, checked like [`CostParams::checked`].
    pub fn set_w_slip(&mut self, w_slip: f64) -> Result<(), ParamError> {
        self.set_cost(CostParams { w_slip, ..self.cost })
    }

    /// A new risk weight `kappa` (MODEL.md section 3), checked like
    /// [`CostParams::checked`].
    pub fn set_risk_std(&mut self, risk_std: f64) -> Result<(), ParamError> {
        self.set_cost(CostParams {
            risk_std,
            ..self.cost
        })
    }

    /// New slip curves. A [`CurveSet`] is validated when built and the
    /// cost's bounds do not involve it, so nothing can be refused here.
    pub fn set_curves(&mut self, curves: CurveSet) {
        self.curves = curves;
    }

    /// Pose at a cell facing the heading whose `(sin, cos)` is given.
    #[inline]
    pub fn pose_facing(
        &self,
        dem: &impl Heights,
        row: usize,
        col: usize,
        sin_cos: (f64, f64),
    ) -> Option<Pose> {
        pose_facing(dem, &self.rover, row, col, sin_cos)
    }

    /// Statistics of the applicable curves for an edge whose pitch goes
    /// from `pitch_from_rad` (None: invalid) to `pitch_to_rad`.
    pub fn edge_slip_stats(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64) -> SlipStats {
        let climbing = climb_not_decreasing(pitch_from_rad, pitch_to_rad);
        let indices = self.curves.applicable(self.cost.curve_mode, climbing);
        self.curves.stats_at(&self.rover, indices, pitch_to_rad)
    }

    /// The slip of mean mode (the cost's `s_j` outside the window), risk
    /// included: over the applicable curves `s_mean + kappa * s_std`
    /// (MODEL.md section 3, not clamped); for [`SlipPrediction::Steady`] the
    /// interpolated slip plus `kappa` times the spread of the two curves it
    /// interpolates between; for [`SlipPrediction::Sand`] the sand's own
    /// slip (kappa is 0 there: [`CostParams::checked`]).
    #[inline]
    fn edge_mean_slip(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64, length_m: f64) -> f64 {
        let kappa = self.cost.risk_std;
        let (curves, rover) = (&self.curves, &self.rover);
        match self.cost.slip_prediction {
            SlipPrediction::Curves => {
                let climbing = climb_not_decreasing(pitch_from_rad, pitch_to_rad);
                let indices = curves.applicable(self.cost.curve_mode, climbing);
                curves.risk_at(rover, indices, pitch_to_rad, kappa)
            }
            SlipPrediction::Steady => {
                steady_slip(curves, rover, pitch_to_rad)
                    + kappa * quasi_static_spread(curves, rover, pitch_to_rad, 0.0)
            }
            SlipPrediction::Sand => self.sand_slip(pitch_from_rad, pitch_to_rad, length_m),
        }
    }

    /// The slip [`SlipPrediction::Sand`] predicts for an edge of
    /// `length_m` from pitch `pitch_from_rad` (None: invalid, no change) to
    /// `pitch_to_rad` (risk has no effect on it).
    pub fn sand_slip(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64, length_m: f64) -> f64 {
        let (curves, rover) = (&self.curves, &self.rover);
        let steady_to = steady_slip(curves, rover, pitch_to_rad);
        let rate = match pitch_from_rad {
            Some(from) => {
                let speed = rover.rim_speed_m_s() * (1.0 - steady_to);
                super::sand::imposed_rate_per_s(steady_slip(curves, rover, from), steady_to, length_m, speed)
            }
            None => 0.0,
        };
        quasi_static_slip(curves, rover, pitch_to_rad, rate)
    }

    /// The slip-and-rate term per metre of a [`SlipPrediction::Sand`]
    /// edge, what its record carries: `W_s g(s*) / N_s + w_r |s0(theta_j) -
    /// s0(theta_i)| / l` ([`edge_cost`]'s terms that need both poses).
    pub fn sand_term(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64, length_m: f64) -> f64 {
        let c = &self.cost;
        let slip = self.sand_slip(pitch_from_rad, pitch_to_rad, length_m);
        let change = match pitch_from_rad {
            Some(from) if c.rate_weight > 0.0 => (steady_slip(&self.curves, &self.rover, pitch_to_rad)
                - steady_slip(&self.curves, &self.rover, from))
            .abs(),
            _ => 0.0,
        };
        c.w_slip * c.slip_objective.term(slip) / c.n_slip + c.rate_weight * change / length_m
    }

    /// Whether the slip an edge's cost uses depends on the pose at its
    /// source: the proposed cost's curves in mode `signed`, and the sand's
    /// imposed rate.
    #[inline]
    pub fn slip_needs_source_pitch(&self, model: CostModel) -> bool {
        model == CostModel::Proposed
            && match self.cost.slip_prediction {
                SlipPrediction::Curves => self.cost.curve_mode == CurveMode::Signed,
                SlipPrediction::Steady => false,
                SlipPrediction::Sand => true,
            }
    }

    /// Whether a selected curve (the transient window) replaces the mean:
    /// not for [`SlipPrediction::Sand`], whose edges carry their own rate.
    #[inline]
    pub fn uses_selected_curve(&self) -> bool {
        self.cost.slip_prediction != SlipPrediction::Sand
    }

    /// The slip `s_j` an edge of `length_m` uses (before the objective's `g`).
    #[inline]
    pub fn edge_slip(
        &self,
        pitch_from_rad: Option<f64>,
        pitch_to_rad: f64,
        length_m: f64,
        source: SlipSource,
    ) -> f64 {
        match source {
            SlipSource::Curve(k) if self.uses_selected_curve() => self
                .curves
                .slip_of(&self.rover, k, pitch_to_rad)
                // An index from another curve set: fall back to the mean.
                .unwrap_or_else(|| self.edge_mean_slip(pitch_from_rad, pitch_to_rad, length_m)),
            _ => self.edge_mean_slip(pitch_from_rad, pitch_to_rad, length_m),
        }
    }

    /// Cost of an edge from precomputed poses; `None` when it does not exist.
    #[inline]
    pub fn edge_from_poses(
        &self,
        model: CostModel,
        length_m: f64,
        pitch_from_rad: Option<f64>,
        pose_to: Option<Pose>,
        source: SlipSource,
    ) -> Option<EdgeEval> {
        let pose = pose_to.filter(|&p| self.cost.within_limits(p))?;
        // Classical costs ignore slip; skip the curve evaluation for them.
        let slip = match model {
            CostModel::Proposed => self.edge_slip(pitch_from_rad, pose.pitch_rad, length_m, source),
            CostModel::Classical => 0.0,
        };
        let turn = match model {
            CostModel::Proposed if self.cost.turn_weight > 0.0 => {
                turn_exposure(&self.curves, &self.rover, pose.pitch_rad, pose.roll_rad)
            }
            _ => 0.0,
        };
        let change = match (model, pitch_from_rad) {
            (CostModel::Proposed, Some(from)) if self.cost.rate_weight > 0.0 => {
                (steady_slip(&self.curves, &self.rover, pose.pitch_rad)
                    - steady_slip(&self.curves, &self.rover, from))
                .abs()
            }
            _ => 0.0,
        };
        let cost = edge_cost(model, &self.cost, length_m, pose, slip, turn, change)?;
        Some(EdgeEval { cost, slip, pose })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> CostParams {
        CostParams {
            w_distance: 0.2,
            w_slip: 0.5,
            n_slip: 1.0,
            classical_w_roll: 0.5,
            classical_w_pitch: 0.5,
            max_roll_rad: 10f64.to_radians(),
            max_pitch_rad: 10f64.to_radians(),
            transient_radius_m: 2.0,
            curve_mode: CurveMode::Signed,
            risk_std: 0.0,
            slip_prediction: SlipPrediction::Curves,
            slip_objective: SlipObjective::Distance,
            roll_scale: 1.0,
            turn_weight: 0.0,
            rate_weight: 0.0,
        }
    }

    #[test]
    fn parameters_out_of_range_are_refused_by_name() {
        assert_eq!(params().checked(), Ok(params()));
        let refused = |p: CostParams| match p.checked() {
            Err(ParamError::OutOfRange { name, .. }) => name,
            other => panic!("accepted {other:?}"),
        };
        assert_eq!(
            refused(CostParams {
                w_distance: 0.0,
                ..params()
            }),
            "cost.w_distance"
        );
        assert_eq!(
            refused(CostParams {
                w_slip: -0.1,
                ..params()
            }),
            "cost.w_slip"
        );
        assert_eq!(
            refused(CostParams {
                n_slip: f64::NAN,
                ..params()
            }),
            "cost.n_slip"
        );
        assert_eq!(
            refused(CostParams {
                max_roll_rad: 2.0,
                ..params()
            }),
            "cost.max_roll_rad"
        );
        assert_eq!(
            refused(CostParams {
                risk_std: f64::INFINITY,
                ..params()
            }),
            "cost.risk_std"
        );
        // The turn term reads the pitch that a sand record does not carry.
        assert_eq!(
            refused(CostParams {
                turn_weight: 1.0,
                slip_prediction: SlipPrediction::Sand,
                ..params()
            }),
            "cost.turn_weight"
        );
        let rover = crate::model::rover::paper_rover();
        assert_eq!(rover.checked(), Ok(rover));
        let long = RoverParams {
            l_front_m: 1e300,
            ..rover
        };
        let e = long.checked().unwrap_err();
        assert!(e.to_string().starts_with("rover.l_front_m must be in"), "{e}");
        let curves = crate::config::Profile::builtin().unwrap().traversability.curves;
        assert!(Traversability::new(long, params(), curves.clone()).is_err());
        let mut t = Traversability::new(rover, params(), curves).unwrap();
        // The setters refuse what the constructor refuses and leave the
        // model as it was.
        let before = t.clone();
        assert_eq!(t.set_rover(long).unwrap_err().name(), "rover.l_front_m");
        assert_eq!(t.set_w_slip(1.5).unwrap_err().name(), "cost.w_slip");
        assert_eq!(t.set_risk_std(f64::NAN).unwrap_err().name(), "cost.risk_std");
        let free = CostParams {
            w_distance: 0.0,
            ..params()
        };
        assert_eq!(t.set_cost(free).unwrap_err().name(), "cost.w_distance");
        assert_eq!(t, before);
        t.set_w_slip(0.9).unwrap();
        t.set_risk_std(2.0).unwrap();
        assert_eq!((t.cost().w_slip, t.cost().risk_std), (0.9, 2.0));
    }

    #[test]
    fn proposed_and_classical_costs_by_hand() {
        let p = params();
        let pose = Pose {
            roll_rad: 5f64.to_radians(),
            pitch_rad: -2.5f64.to_radians(),
        };
        let l = 0.1 * 2f64.sqrt();
        // proposed: l (0.2 + 0.5 * 0.3 + 0.5 * 0.5) = l * 0.6
        let c = edge_cost(CostModel::Proposed, &p, l, pose, 0.3, 0.0, 0.0).unwrap();
        assert!((c - l * 0.6).abs() < 1e-12);
        // classical: l (0.2 + 0.5 * 0.5 + 0.5 * 0.25) = l * 0.575
        let c = edge_cost(CostModel::Classical, &p, l, pose, 0.3, 0.0, 0.0).unwrap();
        assert!((c - l * 0.575).abs() < 1e-12);
    }

    #[test]
    fn an_edge_beyond_either_limit_does_not_exist() {
        let p = params();
        let steep = Pose {
            roll_rad: 0.0,
            pitch_rad: -10.5f64.to_radians(),
        };
        let tilted = Pose {
            roll_rad: 10.5f64.to_radians(),
            pitch_rad: 0.0,
        };
        for model in [CostModel::Proposed, CostModel::Classical] {
            assert_eq!(edge_cost(model, &p, 0.1, steep, 0.0, 0.0, 0.0), None);
            assert_eq!(edge_cost(model, &p, 0.1, tilted, 0.0, 0.0, 0.0), None);
            let at_limit = Pose {
                roll_rad: 10f64.to_radians(),
                pitch_rad: 0.0,
            };
            assert!(edge_cost(model, &p, 0.1, at_limit, 0.0, 0.0, 0.0).is_some());
        }
    }

    #[test]
    fn every_edge_costs_at_least_w_d_times_its_length() {
        let p = params();
        let level = Pose {
            roll_rad: 0.0,
            pitch_rad: 0.0,
        };
        for model in [CostModel::Proposed, CostModel::Classical] {
            assert!((edge_cost(model, &p, 0.1, level, 0.0, 0.0, 0.0).unwrap() - 0.02).abs() < 1e-15);
        }
    }

    #[test]
    fn kappa_raises_the_cost_by_exactly_its_share_of_the_curves_spread() {
        let base = crate::config::Profile::builtin_paper_cost()
            .unwrap()
            .traversability;
        let length = 0.1 * 2f64.sqrt();
        let pose = Pose {
            roll_rad: 3f64.to_radians(),
            pitch_rad: -6f64.to_radians(),
        };
        for (kappa, pitch_from) in [
            (1.0, Some(-2f64.to_radians())),
            (2.5, Some(-8f64.to_radians())),
            (0.7, None),
        ] {
            let mut risky = base.clone();
            risky.cost.risk_std = kappa;
            let plain = base
                .edge_from_poses(
                    CostModel::Proposed,
                    length,
                    pitch_from,
                    Some(pose),
                    SlipSource::Mean,
                )
                .unwrap();
            let raised = risky
                .edge_from_poses(
                    CostModel::Proposed,
                    length,
                    pitch_from,
                    Some(pose),
                    SlipSource::Mean,
                )
                .unwrap();
            // The population std by hand over the curves that apply.
            let climbing = climb_not_decreasing(pitch_from, pose.pitch_rad);
            let slips: Vec<f64> = base
                .curves
                .applicable(CurveMode::Signed, climbing)
                .iter()
                .map(|&k| base.curves.slip_of(&base.rover, k, pose.pitch_rad).unwrap())
                .collect();
            let mean = slips.iter().sum::<f64>() / slips.len() as f64;
            let std = (slips.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / slips.len() as f64).sqrt();
            assert!(std > 0.01, "the curves disagree here: std {std}");
            assert!((plain.slip - mean).abs() < 1e-12);
            assert!((raised.slip - (mean + kappa * std)).abs() < 1e-12);
            let closed_form = length * base.cost.w_slip * kappa * std / base.cost.n_slip;
            assert!(
                ((raised.cost - plain.cost) - closed_form).abs() < 1e-12,
                "kappa {kappa}: {} vs {closed_form}",
                raised.cost - plain.cost
            );
            // A selected curve has no spread: kappa changes nothing there.
            let selected = |t: &Traversability| {
                t.edge_from_poses(
                    CostModel::Proposed,
                    length,
                    pitch_from,
                    Some(pose),
                    SlipSource::Curve(3),
                )
                .unwrap()
                .cost
            };
            assert_eq!(selected(&base).to_bits(), selected(&risky).to_bits());
        }
    }

    #[test]
    fn climbing_is_judged_by_pitch_change() {
        // Ascending more steeply: pitch goes more negative.
        assert!(climb_not_decreasing(Some(-0.05), -0.1));
        assert!(climb_not_decreasing(Some(-0.05), -0.05));
        assert!(!climb_not_decreasing(Some(-0.1), -0.05));
        assert!(climb_not_decreasing(None, 0.3));
    }
}
