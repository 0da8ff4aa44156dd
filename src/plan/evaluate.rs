//! Path evaluation (MODEL.md section 5): the expected slip at `p_i` is the
//! mean slip of the edge `p_{i-1} -> p_i` in the profile's curve mode, the
//! same for both cost models so that their paths compare.

use super::edge_costs::EdgeCosts;
use super::edges::EdgeEvaluator;
use super::grid::{Cell, direction_between, step_length_m};
use crate::model::{Pose, SlipStats, Traversability};
use crate::terrain::Dem;

/// What a path is expected to do to the rover.
#[derive(Debug, Clone, PartialEq)]
pub struct PathEvaluation {
    /// Length of the path, metres.
    pub length_m: f64,
    /// Sum of the path's edge costs.
    pub cost: f64,
    /// Statistics of the expected slip over `p_1 .. p_n`.
    pub slip: SlipStats,
    /// Expected slip at each point `p_1 .. p_n`.
    pub slip_along: Vec<f64>,
    /// Largest `|roll|` of the rover along the path.
    pub max_roll_rad: f64,
    /// Largest `|pitch|` of the rover along the path.
    pub max_pitch_rad: f64,
}

/// Expected slip of the step `from -> to` in direction `dir` (the mean slip
/// of the edge in the profile's curve mode) and the pose at `to`; `None`
/// when the pose at `to` is invalid.
#[inline]
pub fn step_expected_slip(
    dem: &Dem,
    traversability: &Traversability,
    from: (usize, usize),
    to: (usize, usize),
    dir: usize,
) -> Option<(f64, Pose)> {
    let pose = EdgeEvaluator::pose_for(dem, traversability, to.0, to.1, dir)?;
    let pitch_from = EdgeEvaluator::pose_for(dem, traversability, from.0, from.1, dir).map(|p| p.pitch_rad);
    Some((
        traversability.edge_slip_stats(pitch_from, pose.pitch_rad).mean,
        pose,
    ))
}

/// Expected slip over a path of neighbouring cells, start first, without
/// collecting anything (for a running planner): `(stats, length_m)`. A step
/// that is not a neighbour move or has no valid pose is left out.
pub fn expected_slip_of_path<I>(dem: &Dem, traversability: &Traversability, cells: I) -> (SlipStats, f64)
where
    I: Iterator + Clone,
    I::Item: Into<Cell>,
{
    expected_slip_of_path_into(dem, traversability, cells, &mut Vec::new())
}

/// [`expected_slip_of_path`] with each step evaluated once, its slip kept
/// in `slips` for the spread (a running planner's buffer: the capacity is
/// never exceeded; a longer path is evaluated again for its statistics,
/// with the same values), and the pose at a cell computed once for the
/// step arriving and the step leaving in the same heading. The same bits
/// as [`expected_slip_of_path`] whatever the capacity.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::plan::{Cell, expected_slip_of_path, expected_slip_of_path_into};
/// use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
///
/// let spec = TerrainSpec { kind: TerrainKind::Rough, seed: 3, size_m: 6.0, resolution_m: 0.1 };
/// let dem = generate(&spec)?;
/// let t = Profile::builtin()?.traversability;
/// let path: Vec<Cell> = (5..50).map(|i| Cell::new(5 + i / 3, i)).collect();
/// let once = expected_slip_of_path(&dem, &t, path.iter().copied());
/// let mut slips = Vec::with_capacity(64);
/// assert_eq!(expected_slip_of_path_into(&dem, &t, path.iter().copied(), &mut slips), once);
/// assert_eq!(slips.len(), 44);
/// // A buffer too small for the path gives the same figures.
/// let mut small = Vec::with_capacity(8);
/// assert_eq!(expected_slip_of_path_into(&dem, &t, path.iter().copied(), &mut small), once);
/// assert_eq!(small.capacity(), 8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn expected_slip_of_path_into<I>(
    dem: &Dem,
    traversability: &Traversability,
    cells: I,
    slips: &mut Vec<f64>,
) -> (SlipStats, f64)
where
    I: Iterator + Clone,
    I::Item: Into<Cell>,
{
    let neighbour_steps = cells.clone().zip(cells.skip(1)).filter_map(|(from, to)| {
        let (from, to) = (from.into().pair(), to.into().pair());
        Some((from, to, direction_between(from, to)?))
    });
    slips.clear();
    let mut fits = true;
    // `Iterator::sum`'s start, so that the length is the same bits.
    let mut length_m: f64 = std::iter::empty::<f64>().sum();
    // The last step's destination, heading and pose: the next step's
    // source pose when it leaves in the same heading.
    let mut arrived: Option<((usize, usize), usize, Pose)> = None;
    for (from, to, dir) in neighbour_steps.clone() {
        let Some(pose) = EdgeEvaluator::pose_for(dem, traversability, to.0, to.1, dir) else {
            continue;
        };
        let pitch_from = match arrived {
            Some((cell, heading, held)) if cell == from && heading == dir => Some(held.pitch_rad),
            _ => EdgeEvaluator::pose_for(dem, traversability, from.0, from.1, dir).map(|p| p.pitch_rad),
        };
        arrived = Some((to, dir, pose));
        length_m += step_length_m(dir, dem.resolution_m());
        if slips.len() < slips.capacity() {
            slips.push(traversability.edge_slip_stats(pitch_from, pose.pitch_rad).mean);
        } else {
            fits = false;
        }
    }
    let stats =
        if fits {
            SlipStats::of(slips.iter().copied())
        } else {
            SlipStats::of(neighbour_steps.filter_map(|(from, to, dir)| {
                Some(step_expected_slip(dem, traversability, from, to, dir)?.0)
            }))
        };
    (stats, length_m)
}

/// Evaluates a path of neighbouring cells, start first. A step between
/// cells that are not neighbours, or whose pose is invalid, counts as
/// infinite cost (it cannot come from the planner).
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::model::CostModel;
/// use slipnav::plan::{AStar, Cell, EdgeCosts, evaluate_path};
/// use slipnav::terrain::Dem;
///
/// let dem = Dem::flat(40, 40, 0.1, 0.0)?;
/// let t = Profile::builtin()?.traversability;
/// let costs = EdgeCosts::build(&dem, &t, CostModel::Proposed, None);
/// let path = AStar::new(dem.cell_count()).search(&costs, (10, 10), (10, 30))?;
/// let evaluation = evaluate_path(&dem, &t, &costs, &path.cells);
/// // Straight east on flat ground: 20 moves of 0.1 m, level all the way.
/// assert!((evaluation.length_m - 2.0).abs() < 1e-9);
/// assert_eq!(evaluation.slip_along.len(), 20);
/// assert!(evaluation.max_pitch_rad.abs() < 1e-9 && evaluation.max_roll_rad.abs() < 1e-9);
/// assert!((evaluation.cost - path.cost).abs() < 1e-9);
/// // A jump between cells that are not neighbours cannot come from a planner.
/// let jump = evaluate_path(&dem, &t, &costs, &[Cell::new(10, 10), Cell::new(10, 12)]);
/// assert!(jump.cost.is_infinite());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn evaluate_path(
    dem: &Dem,
    traversability: &Traversability,
    costs: &EdgeCosts,
    cells: &[Cell],
) -> PathEvaluation {
    evaluate_path_with(dem, traversability, cells, |cell, dir| costs.cost(cell, dir))
}

/// [`evaluate_path`] with each step's stored cost read by `cost(cell, dir)`.
pub(super) fn evaluate_path_with(
    dem: &Dem,
    traversability: &Traversability,
    cells: &[Cell],
    mut cost_of: impl FnMut(usize, usize) -> f32,
) -> PathEvaluation {
    let mut length_m = 0.0;
    let mut cost = 0.0;
    let mut slip_along = Vec::with_capacity(cells.len().saturating_sub(1));
    let mut max_roll_rad: f64 = 0.0;
    let mut max_pitch_rad: f64 = 0.0;
    for pair in cells.windows(2) {
        let (from, to) = (pair[0].pair(), pair[1].pair());
        let Some(dir) = direction_between(from, to) else {
            cost = f64::INFINITY;
            continue;
        };
        length_m += step_length_m(dir, dem.resolution_m());
        cost += f64::from(cost_of(from.0 * dem.cols() + from.1, dir));
        let Some((slip, pose)) = step_expected_slip(dem, traversability, from, to, dir) else {
            cost = f64::INFINITY;
            continue;
        };
        slip_along.push(slip);
        max_roll_rad = max_roll_rad.max(pose.roll_rad.abs());
        max_pitch_rad = max_pitch_rad.max(pose.pitch_rad.abs());
    }
    PathEvaluation {
        length_m,
        cost,
        slip: SlipStats::of(slip_along.iter().copied()),
        slip_along,
        max_roll_rad,
        max_pitch_rad,
    }
}

#[cfg(test)]
mod tests;
