//! The heading-aware search's terms (issue 22; docs/closed-loop.md,
//! "Heading-aware search"): a state is a cell and the grid heading the
//! rover arrived with, and a turn in place is an action with its own cost,
//! so a path that weaves pays for its turns. The search itself is in
//! `heading_search.rs`, the incremental planner's use of it in
//! `heading_replan.rs`.
//!
//! - A move `dir` out of a cell entered with heading `a` costs the turn
//!   from `a` to `dir` ([`TurnCost`]) plus the grid's edge cost of the
//!   move; the edge is priced from the source pose facing it, which is
//!   where a turn leaves the rover. The first move turns from the rover's
//!   own heading (any angle, not only a grid heading).
//! - A goal is reached in any heading.
//! - Turns are priced within a horizon of the rover
//!   ([`TurnCost::within`]); beyond it the grid search's exact cost-to-go
//!   goes on ([`Remaining::end`]), so the search stays local.

use super::grid::{DIRECTIONS, wrap_angle};
use crate::model::Traversability;
use std::f64::consts::FRAC_PI_4;

/// Which search the incremental planner runs (profile key `planner.search`).
///
/// ```
/// use slipnav::plan::SearchKind;
///
/// assert_eq!(SearchKind::parse("heading"), Some(SearchKind::Heading));
/// assert_eq!(SearchKind::Grid.name(), "grid");
/// assert_eq!(SearchKind::default(), SearchKind::Grid);
/// assert_eq!(SearchKind::parse("lattice"), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SearchKind {
    /// A state is a cell; turns are free (MODEL.md section 4).
    #[default]
    Grid,
    /// A state is a cell and the heading it was entered with; a turn in
    /// place costs its time (docs/closed-loop.md, "Heading-aware search").
    Heading,
}

impl SearchKind {
    /// Every kind, in the order the profile documents them.
    pub const ALL: [Self; 2] = [Self::Grid, Self::Heading];

    /// The profile's spelling.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Grid => "grid",
            Self::Heading => "heading",
        }
    }

    /// The kind spelled `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// The cost of turning in place by an angle: the time the turn takes
/// (`|dpsi| T / (2 r w)` at the yaw rate `2 r w / T`, MODEL.md section 8)
/// at the distance weight of the ground the rover could have covered
/// meanwhile (`r w` per second): `w_d T / 2` per radian, the same for
/// both cost models.
///
/// ```
/// use slipnav::plan::TurnCost;
/// use std::f64::consts::FRAC_PI_4;
///
/// // w_d = 0.2, track 0.4 m: 0.04 per radian.
/// let turn = TurnCost::for_rover(0.2, 0.4);
/// assert!((turn.per_rad() - 0.04).abs() < 1e-12);
/// assert_eq!(turn.between(0, 0), 0.0);
/// // East to north-west is three eighths of a turn, either way round.
/// assert_eq!(turn.between(0, 3), turn.between(3, 0));
/// assert!((f64::from(turn.between(0, 3)) - 0.04 * 3.0 * FRAC_PI_4).abs() < 1e-7);
/// // From any heading, the shorter way.
/// assert!((f64::from(turn.from_heading(Some(-FRAC_PI_4), 0)) - 0.04 * FRAC_PI_4).abs() < 1e-7);
/// assert_eq!(turn.from_heading(None, 5), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnCost {
    per_rad: f64,
    /// The cost of `k` eighths of a turn, `k = 0..=4`.
    eighths: [f32; 5],
    /// Turns are priced at cells within this many cells (octile, whole
    /// moves) of the rover; 0: everywhere.
    horizon_cells: usize,
}

impl TurnCost {
    /// `per_rad` per radian of turn (finite, at least 0).
    pub fn new(per_rad: f64) -> Self {
        let per_rad = if per_rad.is_finite() {
            per_rad.max(0.0)
        } else {
            0.0
        };
        let mut eighths = [0f32; 5];
        for (k, slot) in eighths.iter_mut().enumerate() {
            *slot = (per_rad * k as f64 * FRAC_PI_4) as f32;
        }
        Self {
            per_rad,
            eighths,
            horizon_cells: 0,
        }
    }

    /// This cost, priced only at cells within `cells` moves of the rover
    /// (0: everywhere): the heading-aware planner's horizon.
    pub fn within(mut self, cells: usize) -> Self {
        self.horizon_cells = cells;
        self
    }

    /// The horizon in cells (0: none).
    pub fn horizon_cells(&self) -> usize {
        self.horizon_cells
    }

    /// Whether a turn at `cell` is priced for a rover at `rover` (both
    /// row-major in a grid `cols` wide).
    #[inline]
    pub fn prices_at(&self, rover: usize, cell: usize, cols: usize) -> bool {
        self.horizon_cells == 0
            || (rover / cols)
                .abs_diff(cell / cols)
                .max((rover % cols).abs_diff(cell % cols))
                <= self.horizon_cells
    }

    /// `w_d T / 2` per radian for a distance weight `w_distance` and a
    /// track `track_m` (docs/closed-loop.md, "Heading-aware search").
    pub fn for_rover(w_distance: f64, track_m: f64) -> Self {
        Self::new(w_distance * track_m / 2.0)
    }

    /// Cost per radian.
    pub fn per_rad(&self) -> f64 {
        self.per_rad
    }

    /// From grid heading `from` to grid heading `to` (both `0..8`).
    #[inline]
    pub fn between(&self, from: usize, to: usize) -> f32 {
        let k = (from % DIRECTIONS).abs_diff(to % DIRECTIONS);
        self.eighths[k.min(DIRECTIONS - k)]
    }

    /// From the rover's heading (radians; `None`: unknown, the first turn
    /// is free) to grid heading `to`.
    pub fn from_heading(&self, heading_rad: Option<f64>, to: usize) -> f32 {
        let Some(heading) = heading_rad.filter(|h| h.is_finite()) else {
            return 0.0;
        };
        (self.per_rad * wrap_angle(to as f64 * FRAC_PI_4 - heading).abs()) as f32
    }
}

/// The cost of `path` (row-major cells of a grid `cols` wide, the rover
/// first) summed in f64: each move's edge cost (`edge_cost(cell, dir)`)
/// and, with `turns`, the turn into it from the rover's heading or the
/// move before, at the cells the turn cost's horizon covers
/// ([`TurnCost::prices_at`]). Infinite if two cells are not neighbours or
/// an edge is missing. The grid planner's published cost is this without
/// turns.
///
/// ```
/// use slipnav::plan::{TurnCost, path_cost};
///
/// // East, east, north on a 10-wide grid, every move costing 1.
/// let path = [11u32, 12, 13, 23];
/// let flat = |_: usize, _: usize| 1.0f32;
/// assert_eq!(path_cost(&path, 10, None, flat), 3.0);
/// let turn = TurnCost::new(1.0);
/// let with_turns = path_cost(&path, 10, Some((&turn, Some(0.0))), flat);
/// assert!((with_turns - (3.0 + std::f64::consts::FRAC_PI_2)).abs() < 1e-6);
/// assert!(path_cost(&[11, 13], 10, None, flat).is_infinite());
/// ```
pub fn path_cost(
    path: &[u32],
    cols: usize,
    turns: Option<(&TurnCost, Option<f64>)>,
    edge_cost: impl Fn(usize, usize) -> f32,
) -> f64 {
    let mut cost = 0.0;
    let mut arrived: Option<usize> = None;
    for pair in path.windows(2) {
        let (a, b) = (pair[0] as usize, pair[1] as usize);
        let Some(dir) = super::grid::direction_between((a / cols, a % cols), (b / cols, b % cols)) else {
            return f64::INFINITY;
        };
        if let Some((turn, heading)) = turns
            && turn.prices_at(path[0] as usize, a, cols)
        {
            cost += f64::from(match arrived {
                Some(from) => turn.between(from, dir),
                None => turn.from_heading(heading, dir),
            });
        }
        cost += f64::from(edge_cost(a, dir));
        arrived = Some(dir);
    }
    cost
}

/// How a heading-aware search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeadingEnd {
    /// The goal, or a cell where the search may end ([`Remaining::end`]),
    /// was reached.
    Found {
        /// Cost of the path to the goal, turns included up to `end_cell`
        /// (f32 sums, as the search keeps them).
        cost: f32,
        /// The cell the search ended at: the goal, or the cell the caller
        /// goes on from.
        end_cell: usize,
        /// States taken off the open list.
        expansions: usize,
    },
    /// No move sequence reaches the goal.
    NoPath {
        /// States taken off the open list.
        expansions: usize,
    },
    /// The open list overflowed, or the pop bound or expansion limit was met.
    Exhausted {
        /// States taken off the open list.
        expansions: usize,
    },
}

/// What the caller knows of the cost from a cell to the goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Remaining {
    /// A lower bound on it.
    pub bound: f32,
    /// The bound is the exact cost of a route the caller can follow from
    /// this cell without the search: the search may end here (a horizon).
    pub end: bool,
}

impl Remaining {
    /// Only a lower bound.
    ///
    /// ```
    /// use slipnav::plan::Remaining;
    ///
    /// let r = Remaining::bound(2.5);
    /// assert_eq!((r.bound, r.end), (2.5, false));
    /// ```
    pub const fn bound(bound: f32) -> Self {
        Self { bound, end: false }
    }
}

/// What the heading-aware search found for the replan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Route {
    /// The grid search's path (the grid search, or a heading-aware search
    /// that ran out of its bounds).
    Grid,
    /// The heading-aware search's path, with its cost (turns included).
    Heading(f64),
}

/// The heading-aware horizon in whole cells (at least one for any
/// positive horizon; 0: none).
pub(super) fn horizon_cells(horizon_m: f64, resolution_m: f64) -> usize {
    if horizon_m > 0.0 && resolution_m > 0.0 {
        ((horizon_m / resolution_m).round() as usize).max(1)
    } else {
        0
    }
}

/// What a turn in place costs under `traversability`, priced within
/// `horizon_cells` of the rover.
pub(super) fn turn_cost(traversability: &Traversability, horizon_cells: usize) -> TurnCost {
    TurnCost::for_rover(traversability.cost().w_distance, traversability.rover().track_m)
        .within(horizon_cells)
}
