//! The 8-connected move set (MODEL.md section 1): direction `k` has
//! heading `k * 45` degrees, `psi = atan2(d_row, d_col)`.

use std::f64::consts::{FRAC_1_SQRT_2, SQRT_2};
use thiserror::Error;

/// A cell of the grid: `row` grows north, `col` grows east (the cell's
/// centre is at `x = col * res`, `y = row * res` from the map origin).
///
/// ```
/// use slipnav::plan::{Cell, direction_between};
///
/// let c = Cell::new(3, 5);
/// assert_eq!(c, Cell::from((3, 5)));
/// assert_eq!(<(usize, usize)>::from(c), (3, 5));
/// assert_eq!(c.pair(), (3, 5));
/// assert_eq!(c.to_string(), "(3, 5)");
///
/// let cell = Cell::new(3, 4);
/// // Direction 0 is east (one column up), then counter-clockwise by 45 degrees.
/// assert_eq!(direction_between(cell, Cell::new(3, 5)), Some(0));
/// assert_eq!(direction_between(cell, (4, 4)), Some(2));
/// assert_eq!(direction_between(cell, (2, 5)), Some(7));
/// assert_eq!(direction_between(cell, (5, 4)), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Cell {
    /// Row index, 0 southernmost.
    pub row: usize,
    /// Column index, 0 westernmost.
    pub col: usize,
}

impl Cell {
    /// The cell at `row`, `col`.
    pub const fn new(row: usize, col: usize) -> Self {
        Self { row, col }
    }

    /// `(row, col)`.
    pub const fn pair(self) -> (usize, usize) {
        (self.row, self.col)
    }
}

impl From<(usize, usize)> for Cell {
    fn from((row, col): (usize, usize)) -> Self {
        Self { row, col }
    }
}

impl From<Cell> for (usize, usize) {
    fn from(cell: Cell) -> Self {
        cell.pair()
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.row, self.col)
    }
}

/// Number of moves per cell.
pub const DIRECTIONS: usize = 8;

/// `(d_row, d_col)` of each direction, counter-clockwise from east.
pub const OFFSETS: [(isize, isize); DIRECTIONS] = [
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
];

/// The search heuristic: `h = w_d * octile(n, goal)` in metres, the
/// length of the shortest 8-connected path (`max + (sqrt 2 - 1) min` of the
/// row and column differences) instead of MODEL.md section 4's straight
/// line, which it never falls below (issue 21: up to 8 % stronger, the
/// same optimum). Scaled by `HEURISTIC_SCALE` so that it stays below the
/// f32 rounding of the stored edge costs: admissible and consistent
/// because every edge costs at least `w_d * l` and every grid path between
/// two cells is at least their octile distance long. The least per-metre
/// cost over a map's edges is `w_d` itself on every map measured (downhill
/// edges without slip or roll), so no larger factor is admissible there.
///
/// ```
/// use slipnav::plan::Heuristic;
///
/// let h = Heuristic::new(0.2, 0.1);
/// // Three cells east and four north: three diagonals and one straight move.
/// let octile = 0.2 * 0.1 * (3.0 * 2f64.sqrt() + 1.0);
/// assert!((h.across(4.0, 3.0) - octile).abs() < 2e-6 * octile);
/// // Never below the straight line.
/// assert!(h.across(4.0, 3.0) > 0.2 * 0.5 * (1.0 - 1e-6));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heuristic {
    per_cell: f64,
}

impl Heuristic {
    /// The heuristic of distance weight `w_distance` on cells of `resolution_m`.
    pub fn new(w_distance: f64, resolution_m: f64) -> Self {
        Self {
            per_cell: w_distance * resolution_m * super::rounding::HEURISTIC_SCALE,
        }
    }

    /// `h` between cells `d_row` rows and `d_col` columns apart.
    #[inline]
    pub fn across(self, d_row: f64, d_col: f64) -> f64 {
        self.per_cell * octile(d_row.abs(), d_col.abs())
    }
}

/// The length, in cells, of the shortest 8-connected path between cells
/// `d_row` and `d_col` apart (both >= 0).
#[inline]
pub fn octile(d_row: f64, d_col: f64) -> f64 {
    let (long, short) = if d_row >= d_col {
        (d_row, d_col)
    } else {
        (d_col, d_row)
    };
    long + (SQRT_2 - 1.0) * short
}

/// `(sin, cos)` of each direction's heading, exact (no rounding of pi/4).
pub const HEADING_SIN_COS: [(f64, f64); DIRECTIONS] = [
    (0.0, 1.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (1.0, 0.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (-1.0, 0.0),
    (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
];

/// Length of a move in direction `dir` on cells of `resolution_m`.
#[inline]
pub fn step_length_m(dir: usize, resolution_m: f64) -> f64 {
    if dir.is_multiple_of(2) {
        resolution_m
    } else {
        resolution_m * SQRT_2
    }
}

/// The opposite direction.
#[inline]
pub fn opposite(dir: usize) -> usize {
    (dir + DIRECTIONS / 2) % DIRECTIONS
}

/// The neighbour of `(row, col)` in direction `dir`, if inside the grid.
#[inline]
pub fn neighbour(rows: usize, cols: usize, row: usize, col: usize, dir: usize) -> Option<(usize, usize)> {
    let (dr, dc) = OFFSETS[dir % DIRECTIONS];
    let r = row.checked_add_signed(dr)?;
    let c = col.checked_add_signed(dc)?;
    (r < rows && c < cols).then_some((r, c))
}

/// Whether some move enters the row-major `cell` of a `rows x cols` grid:
/// a neighbour whose edge `(neighbour, dir)` towards it has a finite
/// `cost(neighbour, dir)`. The one test of "a goal the rover can reach".
pub fn has_entry(rows: usize, cols: usize, cell: usize, mut cost: impl FnMut(usize, usize) -> f32) -> bool {
    (0..DIRECTIONS).any(|dir| {
        neighbour(rows, cols, cell / cols, cell % cols, opposite(dir))
            .is_some_and(|(r, c)| cost(r * cols + c, dir).is_finite())
    })
}

/// A start or goal cell off the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("{which} cell ({row}, {col}) is outside the {rows}x{cols} map")]
pub struct OutsideMap {
    /// "start" or "goal".
    pub which: &'static str,
    /// Row of the cell.
    pub row: usize,
    /// Column of the cell.
    pub col: usize,
    /// Rows of the map.
    pub rows: usize,
    /// Columns of the map.
    pub cols: usize,
}

/// Refuses a cell (`which`: "start" or "goal") outside a `rows x cols` grid.
pub fn check_inside(
    rows: usize,
    cols: usize,
    which: &'static str,
    cell: impl Into<Cell>,
) -> Result<(), OutsideMap> {
    let Cell { row, col } = cell.into();
    if row < rows && col < cols {
        Ok(())
    } else {
        Err(OutsideMap {
            which,
            row,
            col,
            rows,
            cols,
        })
    }
}

/// The direction of a single move from `from` to `to`, if they are neighbours.
pub fn direction_between(from: impl Into<Cell>, to: impl Into<Cell>) -> Option<usize> {
    let (from, to) = (from.into(), to.into());
    let dr = to.row as isize - from.row as isize;
    let dc = to.col as isize - from.col as isize;
    OFFSETS.iter().position(|&o| o == (dr, dc))
}

/// An angle in `(-pi, pi]`: the signed turn from one heading to another
/// is `wrap_angle(to - from)`.
///
/// ```
/// use slipnav::plan::wrap_angle;
/// use std::f64::consts::PI;
///
/// assert_eq!(wrap_angle(-PI), PI);
/// assert!((wrap_angle(1.5 * PI) + 0.5 * PI).abs() < 1e-12);
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    let turns = (a / std::f64::consts::TAU).round();
    let w = a - turns * std::f64::consts::TAU;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

#[cfg(test)]
mod tests;
