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
//! length factor and `w_d` make the heuristic `w_d * euclid` (the planners
//! use the octile distance, never less) admissible and
//! the path cost a path integral.

mod edge;
mod options;
mod params;
mod traversability;

pub use edge::{EdgeEval, SlipSource, climb_not_decreasing, edge_cost};
pub use options::{CostModel, SlipAlong, SlipObjective, SlipPrediction, TIME_OBJECTIVE_MAX_SLIP};
pub use params::CostParams;
pub use traversability::Traversability;

#[cfg(test)]
mod tests;
