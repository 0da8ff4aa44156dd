//! Why the incremental planner refuses an input or a replan stops: the
//! typed errors of [`IncrementalPlanner`](super::IncrementalPlanner), and
//! the one check of its tuning that both `new` and `set_tuning` make.

use super::budget::BudgetExceeded;
use super::dstar::SearchFault;
use super::grid::OutsideMap;
use super::heap::HeapFull;
use crate::model::ParamError;
use crate::model::bounds::HYSTERESIS_FRACTION;
use thiserror::Error;

/// Why the planner could not be built or an input was refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// The grid does not fit the memory budget.
    #[error(transparent)]
    Budget(#[from] BudgetExceeded),
    /// A model parameter outside its plausible range.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A start or goal cell off the map.
    #[error(transparent)]
    OutsideMap(#[from] OutsideMap),
    /// A map of another size than the planner's.
    #[error("map is {rows}x{cols} but the planner was built for {expected_rows}x{expected_cols}")]
    MapMismatch {
        /// Rows of the map given.
        rows: usize,
        /// Columns of the map given.
        cols: usize,
        /// Rows the planner was built for.
        expected_rows: usize,
        /// Columns the planner was built for.
        expected_cols: usize,
    },
    /// A patch that reaches past the map.
    #[error("patch of {rows}x{cols} at ({row0}, {col0}) does not fit the {map_rows}x{map_cols} map")]
    PatchOutside {
        /// First row of the patch.
        row0: usize,
        /// First column of the patch.
        col0: usize,
        /// Rows of the patch.
        rows: usize,
        /// Columns of the patch.
        cols: usize,
        /// Rows of the map.
        map_rows: usize,
        /// Columns of the map.
        map_cols: usize,
    },
    /// A patch whose elevations do not fill its rectangle.
    #[error("patch of {rows}x{cols} cells carries {found} elevations")]
    PatchLength {
        /// Rows of the patch.
        rows: usize,
        /// Columns of the patch.
        cols: usize,
        /// Elevations it carries.
        found: usize,
    },
    /// A risk weight `kappa` that is negative or not a number.
    #[error("risk-std must be a finite number >= 0, got {0}")]
    BadRiskStd(f64),
    /// The open list reached its reserved size.
    #[error(transparent)]
    OpenListFull(#[from] HeapFull),
    /// Tuning out of its range in the planner's configuration.
    #[error(transparent)]
    Tuning(#[from] TuningError),
}

/// A replan that broke one of its bounds; the published path stays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum ReplanError {
    /// The open list reached its reserved size.
    #[error(transparent)]
    OpenListFull(#[from] HeapFull),
    /// The search loop reached its iteration bound (a defect guard).
    #[error("search did not settle within its bound of {bound} iterations")]
    IterationBound {
        /// The bound.
        bound: usize,
    },
    /// The path does not fit the reserved path buffer.
    #[error("path longer than the {capacity}-cell path buffer")]
    PathTooLong {
        /// Cells the buffer holds.
        capacity: usize,
    },
}

impl From<SearchFault> for ReplanError {
    fn from(f: SearchFault) -> Self {
        match f {
            SearchFault::OpenListFull(e) => Self::OpenListFull(e),
            SearchFault::IterationBound { bound } => Self::IterationBound { bound },
        }
    }
}

/// Tuning that [`IncrementalPlanner::new`](super::IncrementalPlanner::new)
/// and [`IncrementalPlanner::set_tuning`](super::IncrementalPlanner::set_tuning) refuse.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum TuningError {
    #[error("hysteresis fraction must be a finite number in [0, 1), got {0}")]
    /// A hysteresis fraction outside `[0, 1)`.
    HysteresisFraction(f64),
}

/// Refuses a hysteresis fraction outside
/// [`HYSTERESIS_FRACTION`] (`[0, 1)`, the profile loader's bound).
pub fn check_hysteresis(hysteresis_fraction: f64) -> Result<(), TuningError> {
    if HYSTERESIS_FRACTION.contains(hysteresis_fraction) {
        Ok(())
    } else {
        Err(TuningError::HysteresisFraction(hysteresis_fraction))
    }
}
