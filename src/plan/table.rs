//! Table-based edge costs (issue 8): eq. 8 and 16 (MODEL.md section 4) from
//! a compact record of the destination pose and a lookup table of the slip
//! term per curve set (section 3), instead of five `exp` per edge.
//!
//! Once the curve set of an edge is chosen (positive or negative rates in
//! mode `signed`, every curve in mode `all`, or the selected curve inside the
//! transient window) its slip is a function of one number, the destination
//! pitch, over `[-max_pitch, max_pitch]` (beyond it the edge does not exist).
//!
//! - **Record** (4 bytes per edge): pitch as a 16-bit code over the
//!   traversable range (steps of `2 max_pitch / 65535`, 5.3e-6 rad at 10
//!   degrees), `|roll|` as a 15-bit code over `[0, max_roll]`, and the
//!   signed-mode bit `theta_y(j) <= theta_y(i)` computed from the exact f64
//!   poses, so the discontinuous choice of curves is made at full precision.
//! - **Table**: per set, 4097 nodes, one every 16 pitch codes, linearly
//!   interpolated. Mean sets hold `s_mean + kappa * s_std` over the clamped
//!   curves (positive, negative, every curve) and the sand's steady slip
//!   `s0 + kappa * spread` ([`SlipPrediction::Steady`]); a single curve's
//!   table holds its raw ratio and is clamped after the interpolation, so
//!   the clamp's kink costs no interpolation error.
//! - **The sand's prediction** ([`SlipPrediction::Sand`]) depends on the
//!   pitch at both ends of an edge and on its length, not on the window:
//!   its record carries the edge's whole cost per metre as an f32, its
//!   slip-and-rate term read at both ends' pitch codes
//!   (`table/sand_records.rs`).
//! - **The turn term** `w_t (pi/4) |ds0/dtheta| |roll|` has its own set of
//!   `(pi/4) |ds0/dtheta|` by pitch, times the record's `|roll|`.
//! - **The objective** `g(s)` ([`SlipObjective`]) is applied to the slip
//!   after the interpolation; with the time objective the error of the slip
//!   term grows by `g'(s) = 1 / (1 - s)^2` (4 at s = 0.5).
//!
//! Error against the exact model (stated bound, checked by the tests in
//! this file for every curve model and by `tests/plan_oracle.rs` on plans):
//! the slip term is within [`slip_term_bound`]`(kappa) = 2.5e-5 (1 + kappa)`
//! (about 1.4e-5 is the pitch code's rounding, the rest interpolation across
//! the kinks that clamps put into means and spreads), `|roll|` within
//! half a roll step (2.7e-6 rad at 10 degrees). For the paper rover with
//! `kappa <= 1` this keeps every edge cost within 1e-4 of the exact cost,
//! relatively (`W_s * bound / w_d` plus the roll term's share), so optimal
//! plans agree with the exact optimum within 1e-4.

use crate::model::cost::{CostModel, SlipObjective, SlipPrediction, TIME_OBJECTIVE_MAX_SLIP, Traversability};
use crate::model::curve::CurveMode;

use super::record::{EdgeRecord, PITCH_CODE_MAX, ROLL_CODE_MAX};
pub use sand_records::SAND_TERM_BOUND;

/// Pitch codes per table node (a power of two).
const CODES_PER_NODE_SHIFT: u32 = 4;
/// Nodes per set: one every 16 codes, plus the end node.
pub const TABLE_NODES: usize = ((PITCH_CODE_MAX >> CODES_PER_NODE_SHIFT) + 2) as usize;
/// Mean sets before the single-curve sets: positive, negative, every
/// curve, the sand's steady slip; then the turn term's `(pi/4) |ds0/dtheta|`.
const MEAN_SETS: usize = 5;
/// The mean set of [`SlipPrediction::Steady`].
const STEADY_SET: u32 = 3;
/// The set of the turn term's pitch factor (times `|roll|`: the term).
const TURN_SET: usize = 4;
/// The largest slip-and-rate term a sand record's cost holds, per metre
/// (the time objective's slip term alone is at most 19).
pub const TERM_MAX: f64 = 1_000.0;
/// Bound on `|table slip term - exact slip term|` at `kappa = 0` for curves
/// whose slip changes by at most [`SLOPE_LIMIT_PER_RAD`] per radian of
/// pitch (Table 2: at most 5.2 per radian; the tests check it for every
/// curve model).
pub const SLIP_TERM_BOUND: f64 = 2.5e-5;

/// The bound at risk weight `kappa`: the spread's kinks scale with it.
pub fn slip_term_bound(kappa: f64) -> f64 {
    SLIP_TERM_BOUND * (1.0 + kappa)
}
/// The slope of slip against pitch that [`SLIP_TERM_BOUND`] assumes.
pub const SLOPE_LIMIT_PER_RAD: f64 = 6.0;

/// Edge costs of one rover and cost model from [`EdgeRecord`]s.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::{CostModel, Pose};
/// use slipnav::plan::CostTable;
///
/// // The paper's cost: slip from the curves by the destination pitch (the
/// // default profile's sand prediction carries its slip in the record).
/// let t = Profile::builtin_paper_cost()?.traversability;
/// let table = CostTable::new(&t, CostModel::Proposed, 0.1);
/// assert!(!table.records_carry_slip());
/// let level = Pose { roll_rad: 0.0, pitch_rad: 0.0 };
/// let record = table.encode(level, true);
/// assert!(record.exists());
/// // The record holds the pose within half a code step.
/// let back = table.decode(record).expect("the record holds a pose");
/// assert!(back.pitch_rad.abs() < 1e-5 && back.roll_rad.abs() < 1e-5);
/// // A move east (direction 0) of 0.1 m costs at least w_d times its
/// // length; the diagonal (direction 1) is longer and costs more.
/// let east = table.cost(record, 0, None);
/// assert!(f64::from(east) >= t.cost().w_distance * 0.1 * (1.0 - 1e-6));
/// assert!(table.cost(record, 1, None) > east);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CostTable {
    model: CostModel,
    curve_mode: CurveMode,
    prediction: SlipPrediction,
    objective: SlipObjective,
    curve_count: usize,
    /// Edge length of axis and diagonal moves, metres.
    length_m: [f64; 2],
    w_distance: f64,
    /// `W_s / N_s`.
    slip_weight: f64,
    /// Proposed: `(1 - W_s) / N_roll` per roll code.
    roll_weight_per_code: f64,
    /// Classical: `W_roll / N_roll` per roll code and `W_pitch / N_pitch` per radian.
    classical_roll_per_code: f64,
    classical_pitch_per_rad: f64,
    max_pitch_rad: f64,
    pitch_step_rad: f64,
    roll_step_rad: f64,
    /// `[set][node]`: mean sets, then one raw-ratio set per curve.
    nodes: Vec<f32>,
    /// Clamp of each set, as a ratio (the mean sets: none).
    clamps: Vec<[f32; 2]>,
    /// The mean set for a record's signed-mode bit `[falling, climbing]`.
    mean_set: [u32; 2],
    /// f32 copies of the weights for the hot path.
    hot: HotWeights,
    /// The single-curve sets in the curves' rate order
    /// ([`CurveSet::by_rate`](crate::model::CurveSet::by_rate)): what the
    /// sand's records read.
    rate_order: Vec<u32>,
}

/// Weights in f32, what [`CostTable::cost_in`] multiplies with.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct HotWeights {
    length_m: [f32; 2],
    w_distance: f32,
    slip_weight: f32,
    roll_per_code: f32,
    classical_roll_per_code: f32,
    classical_pitch_per_rad: f32,
    max_pitch_rad: f32,
    pitch_step_rad: f32,
    /// `w_t` per roll code (the turn term), 0 without it.
    turn_per_code: f32,
}

/// The set index that means "the mean set of the record's signed-mode bit".
pub const MEAN_SET: u32 = u32::MAX;

impl CostTable {
    /// Builds the tables for `traversability` on cells of `resolution_m`.
    pub fn new(traversability: &Traversability, model: CostModel, resolution_m: f64) -> Self {
        let mut table = Self {
            model,
            curve_mode: CurveMode::Signed,
            prediction: SlipPrediction::Curves,
            objective: SlipObjective::Distance,
            curve_count: 0,
            length_m: [0.0; 2],
            w_distance: 0.0,
            slip_weight: 0.0,
            roll_weight_per_code: 0.0,
            classical_roll_per_code: 0.0,
            classical_pitch_per_rad: 0.0,
            max_pitch_rad: 0.0,
            pitch_step_rad: 0.0,
            roll_step_rad: 0.0,
            nodes: Vec::new(),
            clamps: Vec::new(),
            mean_set: [1, 0],
            hot: HotWeights::default(),
            rate_order: Vec::new(),
        };
        table.refill(traversability, model, resolution_m);
        table
    }

    /// Rebuilds the tables in place for new parameters; allocates only when
    /// the new curve set is larger than any before.
    pub fn refill(&mut self, traversability: &Traversability, model: CostModel, resolution_m: f64) {
        let c = traversability.cost();
        let curve_count = traversability.curves().len();
        let pitch_step_rad = 2.0 * c.max_pitch_rad / f64::from(PITCH_CODE_MAX);
        let roll_step_rad = c.max_roll_rad / f64::from(ROLL_CODE_MAX);
        self.model = model;
        self.curve_mode = c.curve_mode;
        self.prediction = c.slip_prediction;
        self.objective = c.slip_objective;
        self.curve_count = curve_count;
        self.length_m = [resolution_m, resolution_m * std::f64::consts::SQRT_2];
        self.w_distance = c.w_distance;
        self.slip_weight = c.w_slip / c.n_slip;
        self.roll_weight_per_code = c.roll_scale * (1.0 - c.w_slip) / c.max_roll_rad * roll_step_rad;
        self.classical_roll_per_code = c.classical_w_roll / c.max_roll_rad * roll_step_rad;
        self.classical_pitch_per_rad = c.classical_w_pitch / c.max_pitch_rad;
        self.max_pitch_rad = c.max_pitch_rad;
        self.pitch_step_rad = pitch_step_rad;
        self.roll_step_rad = roll_step_rad;
        self.nodes.clear();
        self.nodes.resize((MEAN_SETS + curve_count) * TABLE_NODES, 0.0);
        self.clamps.clear();
        self.clamps.extend([[f32::MIN, f32::MAX]; MEAN_SETS]);
        self.clamps.extend(
            traversability
                .curves()
                .curves()
                .iter()
                .map(|k| k.clamp().map(|v| v as f32)),
        );
        self.mean_set = match (c.slip_prediction, c.curve_mode) {
            (SlipPrediction::Curves, CurveMode::Signed) => [1, 0],
            (SlipPrediction::Curves, CurveMode::All) => [2, 2],
            // Sand records carry their slip; the set is not read for them.
            (SlipPrediction::Steady | SlipPrediction::Sand, _) => [STEADY_SET, STEADY_SET],
        };
        self.hot = HotWeights {
            length_m: self.length_m.map(|l| l as f32),
            w_distance: self.w_distance as f32,
            slip_weight: self.slip_weight as f32,
            roll_per_code: match model {
                CostModel::Proposed => self.roll_weight_per_code as f32,
                CostModel::Classical => self.classical_roll_per_code as f32,
            },
            classical_roll_per_code: self.classical_roll_per_code as f32,
            classical_pitch_per_rad: self.classical_pitch_per_rad as f32,
            max_pitch_rad: self.max_pitch_rad as f32,
            pitch_step_rad: self.pitch_step_rad as f32,
            turn_per_code: match model {
                CostModel::Proposed => (c.turn_weight * roll_step_rad) as f32,
                CostModel::Classical => 0.0,
            },
        };
        self.fill_curve_sets(traversability);
        self.fill_mean_sets(traversability, c.risk_std);
        self.rate_order.clear();
        self.rate_order.extend(
            traversability
                .curves()
                .by_rate()
                .iter()
                .map(|&k| (MEAN_SETS + k) as u32),
        );
    }

    /// Pitch of node `j`, radians.
    fn node_pitch(&self, j: usize) -> f64 {
        -self.max_pitch_rad + (j << CODES_PER_NODE_SHIFT) as f64 * self.pitch_step_rad
    }

    fn fill_curve_sets(&mut self, t: &Traversability) {
        let (curves, rover) = (t.curves(), t.rover());
        // (curves) x TABLE_NODES evaluations.
        for k in 0..self.curve_count {
            for j in 0..TABLE_NODES {
                let pitch = self.node_pitch(j);
                let raw = curves.raw_ratio_of(rover, k, pitch).unwrap_or(f64::NAN) as f32;
                // A non-finite output counts as the upper clamp (curve.rs).
                self.nodes[(MEAN_SETS + k) * TABLE_NODES + j] = if raw.is_finite() { raw } else { f32::MAX };
            }
        }
    }

    /// (Re)fills the mean sets with `s_mean + kappa * s_std`, and the
    /// steady set with `s0 + kappa * spread` (MODEL.md section 8).
    fn fill_mean_sets(&mut self, t: &Traversability, kappa: f64) {
        let (curves, rover) = (t.curves(), t.rover());
        let sets = [
            curves.applicable(CurveMode::Signed, true),
            curves.applicable(CurveMode::Signed, false),
            curves.applicable(CurveMode::All, true),
        ];
        // 3 x TABLE_NODES evaluations of every applicable curve.
        for (set, indices) in sets.iter().enumerate() {
            for j in 0..TABLE_NODES {
                let pitch = self.node_pitch(j);
                let v = curves.risk_at(rover, indices, pitch, kappa);
                self.nodes[set * TABLE_NODES + j] = v as f32;
            }
        }
        for j in 0..TABLE_NODES {
            let pitch = self.node_pitch(j);
            let v = crate::model::sand::steady_slip(curves, rover, pitch)
                + kappa * crate::model::sand::quasi_static_spread(curves, rover, pitch, 0.0);
            self.nodes[STEADY_SET as usize * TABLE_NODES + j] = v as f32;
            // The exposure of a unit |roll|.
            let turn = crate::model::sand::turn_exposure(curves, rover, pitch, 1.0);
            self.nodes[TURN_SET * TABLE_NODES + j] = turn as f32;
        }
    }

    /// A new risk weight `kappa`: only the mean sets change.
    pub fn set_risk_std(&mut self, traversability: &Traversability) {
        self.fill_mean_sets(traversability, traversability.cost().risk_std);
    }

    /// Bytes the tables hold.
    pub fn reserved_bytes(&self) -> usize {
        self.nodes.capacity() * size_of::<f32>()
            + self.clamps.capacity() * size_of::<[f32; 2]>()
            + self.rate_order.capacity() * size_of::<u32>()
    }

    /// Bytes [`new`](Self::new) reserves for a set of `curve_count` curves.
    pub fn bytes_for(curve_count: usize) -> usize {
        (MEAN_SETS + curve_count) * (TABLE_NODES * size_of::<f32>() + size_of::<[f32; 2]>())
            + curve_count * size_of::<u32>()
    }

    /// Whether records carry the predicted slip instead of the pitch.
    #[inline]
    pub fn records_carry_slip(&self) -> bool {
        self.model == CostModel::Proposed && self.prediction == SlipPrediction::Sand
    }

    /// The table set of a source: the selected curve's (inside the
    /// window), or `MEAN_SET` (the mean set the record's bit picks). The
    /// sand's prediction takes no selected curve.
    #[inline]
    pub fn set_for(&self, curve: Option<usize>) -> u32 {
        match curve {
            Some(k) if k < self.curve_count && self.prediction != SlipPrediction::Sand => {
                (MEAN_SETS + k) as u32
            }
            _ => MEAN_SET,
        }
    }

    /// The slip term interpolated in set `set` (not [`MEAN_SET`]); a single
    /// curve's set is clamped after the interpolation.
    #[inline]
    fn interpolate(&self, set: usize, q: u32) -> f32 {
        let at = set * TABLE_NODES + (q >> CODES_PER_NODE_SHIFT) as usize;
        let frac =
            (q & ((1 << CODES_PER_NODE_SHIFT) - 1)) as f32 * (1.0 / (1 << CODES_PER_NODE_SHIFT) as f32);
        // `at + 1` is within the set: the last code's node has a successor.
        let Some(&[a, b]) = self.nodes.get(at..at + 2) else {
            return f32::MAX;
        };
        let v = a + frac * (b - a);
        if set < MEAN_SETS {
            return v;
        }
        let [lo, hi] = self.clamps.get(set).copied().unwrap_or([0.0, 1.0]);
        v.max(lo).min(hi)
    }

    #[inline]
    fn resolve(&self, record: EdgeRecord, set: u32) -> usize {
        if set == MEAN_SET {
            self.mean_set[usize::from(record.climbing())] as usize
        } else {
            set as usize
        }
    }

    /// The slip of a record in set `set` (not a sand record).
    #[inline]
    fn slip_in(&self, record: EdgeRecord, set: u32) -> f32 {
        self.interpolate(self.resolve(record, set), record.pitch_code())
    }

    /// The slip `s_j` of an existing edge: the selected curve `curve`
    /// (inside the window) or the mean set (`s_mean + kappa * s_std`);
    /// before the objective's `g`. `None` for a record that carries its
    /// slip term instead ([`records_carry_slip`](Self::records_carry_slip)).
    pub fn slip(&self, record: EdgeRecord, curve: Option<usize>) -> Option<f64> {
        (!self.records_carry_slip()).then(|| f64::from(self.slip_in(record, self.set_for(curve))))
    }

    /// Cost of the edge in direction `dir` (odd: diagonal) with `record`;
    /// `INFINITY` when it does not exist. `curve`: the selected curve when
    /// the destination is inside the transient window.
    #[inline]
    pub fn cost(&self, record: EdgeRecord, dir: usize, curve: Option<usize>) -> f32 {
        self.cost_in(record, dir, self.set_for(curve))
    }

    /// [`cost`](Self::cost) with the source given as a table set
    /// ([`set_for`](Self::set_for)): the search's hot path, in f32.
    #[inline(always)]
    pub fn cost_in(&self, record: EdgeRecord, dir: usize, set: u32) -> f32 {
        if !record.exists() {
            return f32::INFINITY;
        }
        let h = &self.hot;
        // Not of a sand record, whose bits are its cost.
        let roll = || record.roll_code() as f32;
        let per_metre = match self.model {
            // The record carries the whole cost per metre.
            CostModel::Proposed if self.prediction == SlipPrediction::Sand => record.carried_cost(),
            CostModel::Proposed => {
                let roll = roll();
                let slip = self.slip_in(record, set);
                let term = match self.objective {
                    SlipObjective::Distance => slip,
                    SlipObjective::Time => {
                        let s = slip.clamp(0.0, TIME_OBJECTIVE_MAX_SLIP as f32);
                        s / (1.0 - s)
                    }
                };
                let turn = if h.turn_per_code > 0.0 {
                    h.turn_per_code * roll * self.interpolate(TURN_SET, record.pitch_code())
                } else {
                    0.0
                };
                h.w_distance + h.slip_weight * term + h.roll_per_code * roll + turn
            }
            CostModel::Classical => {
                let pitch = (record.pitch_code() as f32 * h.pitch_step_rad - h.max_pitch_rad).abs();
                h.w_distance + h.roll_per_code * roll() + h.classical_pitch_per_rad * pitch
            }
        };
        per_metre * h.length_m[dir & 1]
    }

    /// Whether the cost uses the signed-mode bit (and so the source pose).
    pub fn needs_climb_bit(&self) -> bool {
        self.model == CostModel::Proposed
            && self.prediction == SlipPrediction::Curves
            && self.curve_mode == CurveMode::Signed
    }

    /// The cost model the tables price.
    pub fn model(&self) -> CostModel {
        self.model
    }
}

mod codes;
mod sand_records;
#[cfg(test)]
mod tests;
