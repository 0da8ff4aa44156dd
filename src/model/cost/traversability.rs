//! The slip-and-cost model of one rover ([`Traversability`]): the rover,
//! the cost's parameters and the slip curves, checked together when built
//! or changed, and an edge's slip `s_j` (MODEL.md section 3 and 8) and cost
//! (eq. 8, 16) from its poses.

use super::edge::{EdgeEval, SlipSource, climb_not_decreasing, edge_cost};
use super::options::{CostModel, SlipAlong, SlipPrediction};
use super::params::CostParams;
use crate::model::bounds::ParamError;
use crate::model::curve::{CurveMode, CurveSet, SlipStats};
use crate::model::pose::{Heights, Pose, pose_facing};
use crate::model::rover::RoverParams;
use crate::model::sand::{
    imposed_rate_per_s, quasi_static_spread, quasi_static_with, slip_by_rate, steady_slip, turn_exposure,
};

/// `Ok` if `curves` has what `mode` needs (a curve of each sign of slip
/// rate for mode `signed`).
fn fits_mode(curves: &CurveSet, mode: CurveMode) -> Result<(), ParamError> {
    match curves.missing_sign(mode) {
        Some(missing) => Err(ParamError::CurveMode { missing }),
        None => Ok(()),
    }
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

impl Traversability {
    /// The model of one rover, its parameters checked
    /// ([`RoverParams::checked`], [`CostParams::checked`]) and its curves
    /// usable in the cost's curve mode ([`CurveSet::missing_sign`]).
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostParams, CurveMode, CurveSet, ParamError, Traversability};
    ///
    /// let paper = Profile::builtin()?.traversability;
    /// let (rover, cost) = (*paper.rover(), *paper.cost());
    /// let t = Traversability::new(rover, cost, paper.curves().clone())?;
    /// assert_eq!(t, paper);
    /// // A weight out of its range is refused by the model's field name.
    /// let heavy = CostParams { w_slip: 1.5, ..cost };
    /// let e = Traversability::new(rover, heavy, paper.curves().clone()).unwrap_err();
    /// assert_eq!(e.to_string(), "cost.w_slip must be in [0, 1], got 1.5");
    /// // Mode `signed` needs curves of both signs of slip rate.
    /// let rising: Vec<_> = paper.curves().curves().iter().filter(|c| c.slip_rate_per_s() > 0.0).cloned().collect();
    /// let rising = CurveSet::new(rising, CurveMode::All)?;
    /// assert_eq!(cost.curve_mode, CurveMode::Signed);
    /// let e = Traversability::new(rover, cost, rising).unwrap_err();
    /// assert_eq!(e, ParamError::CurveMode { missing: "negative" });
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(rover: RoverParams, cost: CostParams, curves: CurveSet) -> Result<Self, ParamError> {
        let rover = rover.checked()?;
        let cost = cost.checked()?;
        fits_mode(&curves, cost.curve_mode)?;
        Ok(Self { rover, cost, curves })
    }

    /// Checks the parameters again, as the planners do on entry. Every
    /// model was checked when it was built or changed, so with the same
    /// bounds this does not fail.
    pub fn check(&self) -> Result<(), ParamError> {
        self.rover.checked()?;
        self.cost.checked()?;
        fits_mode(&self.curves, self.cost.curve_mode)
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
        let cost = cost.checked()?;
        fits_mode(&self.curves, cost.curve_mode)?;
        self.cost = cost;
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

    /// New slip curves if they are usable in the cost's curve mode
    /// ([`CurveSet::missing_sign`]); on an error the model is unchanged.
    pub fn set_curves(&mut self, curves: CurveSet) -> Result<(), ParamError> {
        fits_mode(&curves, self.cost.curve_mode)?;
        self.curves = curves;
        Ok(())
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
    /// `pitch_to_rad` (risk has no effect on it); over the whole edge with
    /// [`SlipAlong::Edge`].
    pub fn sand_slip(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64, length_m: f64) -> f64 {
        self.exact_sand(pitch_from_rad, pitch_to_rad, length_m).0
    }

    /// [`sand_slip_with`](Self::sand_slip_with) on the curves' slips at the
    /// exact pitches: the slip, the destination's steady slip and the
    /// source's (`None` without a source pose).
    fn exact_sand(
        &self,
        pitch_from_rad: Option<f64>,
        pitch_to_rad: f64,
        length_m: f64,
    ) -> (f64, f64, Option<f64>) {
        let (curves, rover) = (&self.curves, &self.rover);
        let s0_from = pitch_from_rad.map(|from| steady_slip(curves, rover, from));
        // Read only with a source pose (`s0_from` is `Some` then).
        let from = pitch_from_rad.unwrap_or(pitch_to_rad);
        let (slip, steady_to) = self.sand_slip_with(
            s0_from,
            length_m,
            |p| slip_by_rate(curves, rover, p, pitch_to_rad),
            |p| slip_by_rate(curves, rover, p, from),
        );
        (slip, steady_to, s0_from)
    }

    /// [`sand_slip`](Self::sand_slip) from the steady slip at the source
    /// (`None`: no change) and the curves' slips at the destination and at
    /// the source read through `slip_at(position)` and
    /// `slip_from_at(position)` ([`quasi_static_with`]; the source's only
    /// with [`SlipAlong::Edge`] and a source); with the destination's steady
    /// slip `s0(theta_j)`. A planner's table of the curves' slips by pitch
    /// code computes the same through its own readers.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::sand::{slip_by_rate, steady_slip};
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let (curves, rover) = (t.curves(), t.rover());
    /// let (from, to, l) = (-0.03, -0.08, 0.1);
    /// let (slip, steady_to) = t.sand_slip_with(
    ///     Some(steady_slip(curves, rover, from)),
    ///     l,
    ///     |p| slip_by_rate(curves, rover, p, to),
    ///     |p| slip_by_rate(curves, rover, p, from),
    /// );
    /// assert_eq!(slip, t.sand_slip(Some(from), to, l));
    /// assert_eq!(steady_to, steady_slip(curves, rover, to));
    /// // Onto a steeper climb the imposed rate is positive: less than steady.
    /// assert!(slip < steady_to);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn sand_slip_with(
        &self,
        s0_from: Option<f64>,
        length_m: f64,
        slip_at: impl Fn(usize) -> f64,
        slip_from_at: impl Fn(usize) -> f64,
    ) -> (f64, f64) {
        let curves = &self.curves;
        let steady_to = quasi_static_with(curves, 0.0, &slip_at);
        let rate = match s0_from {
            Some(from) => {
                let speed = self.rover.rim_speed_m_s() * (1.0 - steady_to);
                imposed_rate_per_s(from, steady_to, length_m, speed)
            }
            None => 0.0,
        };
        // Both ends interpolate between the same two curves: found once.
        let moving = curves.bracket(rate);
        let at_destination = moving.slip(slip_at);
        let slip = match (self.cost.slip_along, s0_from) {
            // Over the whole edge: the mean of both ends at the edge's rate.
            (SlipAlong::Edge, Some(_)) => 0.5 * (moving.slip(slip_from_at) + at_destination),
            _ => at_destination,
        };
        (slip, steady_to)
    }

    /// The slip-and-rate term per metre of a [`SlipPrediction::Sand`]
    /// edge, what its record carries: `W_s g(s*) / N_s + w_r |s0(theta_j) -
    /// s0(theta_i)| / l` ([`edge_cost`]'s terms that need both poses).
    pub fn sand_term(&self, pitch_from_rad: Option<f64>, pitch_to_rad: f64, length_m: f64) -> f64 {
        let (slip, steady_to, s0_from) = self.exact_sand(pitch_from_rad, pitch_to_rad, length_m);
        self.sand_term_of(slip, steady_to, s0_from, length_m)
    }

    /// [`sand_term`](Self::sand_term) from the steady slip at the source and
    /// the curve slips at both ends read through `slip_at` and
    /// `slip_from_at`, as [`sand_slip_with`](Self::sand_slip_with).
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::sand::{slip_by_rate, steady_slip};
    ///
    /// let t = Profile::builtin()?.traversability;
    /// let (curves, rover) = (t.curves(), t.rover());
    /// let (from, to, l) = (0.02, -0.05, 0.1);
    /// let term = t.sand_term_with(
    ///     Some(steady_slip(curves, rover, from)),
    ///     l,
    ///     |p| slip_by_rate(curves, rover, p, to),
    ///     |p| slip_by_rate(curves, rover, p, from),
    /// );
    /// assert_eq!(term, t.sand_term(Some(from), to, l));
    /// assert!(term >= 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn sand_term_with(
        &self,
        s0_from: Option<f64>,
        length_m: f64,
        slip_at: impl Fn(usize) -> f64,
        slip_from_at: impl Fn(usize) -> f64,
    ) -> f64 {
        let (slip, steady_to) = self.sand_slip_with(s0_from, length_m, slip_at, slip_from_at);
        self.sand_term_of(slip, steady_to, s0_from, length_m)
    }

    /// The slip-and-rate term of a sand edge's slip and steady slips.
    #[inline]
    fn sand_term_of(&self, slip: f64, steady_to: f64, s0_from: Option<f64>, length_m: f64) -> f64 {
        let c = &self.cost;
        let change = match s0_from {
            Some(from) if c.rate_weight > 0.0 => (steady_to - from).abs(),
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

    /// Whether a cost of `model` reads the transient window's selected
    /// curve at all: only the proposed cost, and only when the curve
    /// replaces the mean ([`uses_selected_curve`](Self::uses_selected_curve)).
    /// A curve change under any other cost changes no edge, so the
    /// planner neither re-prices nor replans for it.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostModel, SlipPrediction};
    ///
    /// let mut t = Profile::builtin()?.traversability;
    /// // The default predicts the sand's slip: the edge carries its own rate.
    /// assert!(!t.cost_reads_curve(CostModel::Proposed));
    /// assert!(!t.cost_reads_curve(CostModel::Classical));
    /// let mut cost = t.cost().clone();
    /// cost.slip_prediction = SlipPrediction::Curves;
    /// t.set_cost(cost)?;
    /// assert!(t.cost_reads_curve(CostModel::Proposed));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn cost_reads_curve(&self, model: CostModel) -> bool {
        model == CostModel::Proposed && self.uses_selected_curve()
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
