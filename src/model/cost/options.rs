//! The proposed cost's options, each a profile key: which cost the
//! planner minimises ([`CostModel`]), what an edge's slip `s_j` is
//! ([`SlipPrediction`]) and what the slip term `g(s)` integrates
//! ([`SlipObjective`]: `g(s) = s` per metre, or `s / (1 - s)` per second).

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

/// Where along an edge the sand's prediction takes its slip (issue 22).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipAlong {
    /// At the destination pose only (MODEL.md section 4's `s_j`).
    Destination,
    /// Over the whole edge: the mean of the slip at the source pose facing
    /// the edge and at the destination, both at the edge's imposed rate, so
    /// that a path cannot score low slip at its nodes while the rover
    /// drives the stretch between them at the source side's pitch.
    Edge,
}

impl SlipAlong {
    /// The choice's name in a profile.
    pub fn name(self) -> &'static str {
        match self {
            SlipAlong::Destination => "destination",
            SlipAlong::Edge => "edge",
        }
    }

    /// The choice of a profile name, `None` if unknown.
    ///
    /// ```
    /// use slipnav::model::SlipAlong;
    ///
    /// for along in [SlipAlong::Destination, SlipAlong::Edge] {
    ///     assert_eq!(SlipAlong::from_name(along.name()), Some(along));
    /// }
    /// assert_eq!(SlipAlong::from_name("source"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "destination" => Some(SlipAlong::Destination),
            "edge" => Some(SlipAlong::Edge),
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
