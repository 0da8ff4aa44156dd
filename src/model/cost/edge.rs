//! One edge's cost, eq. 8 and 16 with the length term (MODEL.md section 4):
//!
//! proposed:  `c = l (w_d + W_s g(s_j) / N_s + rho (1 - W_s) |roll| / N_roll + w_t J_j + w_r |ds0| / l)`
//! classical: `c = l (w_d + W_roll |roll| / N_roll + W_pitch |pitch| / N_pitch)`
//!
//! `None` when the destination pose is beyond the limits; and which curves'
//! sign applies (the climbed inclination not decreasing, section 3).

use super::options::CostModel;
use super::params::CostParams;
use crate::model::pose::Pose;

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
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::{CostModel, Pose, edge_cost};
///
/// let cost = *Profile::builtin()?.traversability.cost();
/// let level = Pose { roll_rad: 0.0, pitch_rad: 0.0 };
/// // On level ground without slip an edge costs w_d per metre.
/// let c = edge_cost(CostModel::Proposed, &cost, 0.5, level, 0.0, 0.0, 0.0).unwrap();
/// assert!((c - 0.5 * cost.w_distance).abs() < 1e-15);
/// // Slip adds W_s g(s) / N_s per metre.
/// let slipping = edge_cost(CostModel::Proposed, &cost, 0.5, level, 0.2, 0.0, 0.0).unwrap();
/// assert!(slipping > c);
/// // Beyond the roll limit the edge does not exist.
/// let tilted = Pose { roll_rad: cost.max_roll_rad * 1.01, pitch_rad: 0.0 };
/// assert_eq!(edge_cost(CostModel::Classical, &cost, 0.5, tilted, 0.0, 0.0, 0.0), None);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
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
