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
/// collecting anything: `(stats, length_m)`. A step that is not a neighbour
/// move or has no valid pose is left out. Every step is evaluated for the
/// length and twice for the statistics; a running planner keeps its path's
/// steps from plan to plan instead ([`PathSlips`](super::PathSlips), the
/// same figures).
pub fn expected_slip_of_path<I>(dem: &Dem, traversability: &Traversability, cells: I) -> (SlipStats, f64)
where
    I: Iterator + Clone,
    I::Item: Into<Cell>,
{
    let steps = neighbour_steps(cells);
    let length_m = steps
        .clone()
        .filter(|&(from, to, dir)| step_expected_slip(dem, traversability, from, to, dir).is_some())
        .map(|(_, _, dir)| step_length_m(dir, dem.resolution_m()))
        .sum();
    (slips_again(dem, traversability, steps), length_m)
}

/// The neighbour moves of a path of cells: `(from, to, direction)`, a step
/// that is not a neighbour move left out.
pub(super) fn neighbour_steps<I>(cells: I) -> impl Iterator<Item = Step> + Clone
where
    I: Iterator + Clone,
    I::Item: Into<Cell>,
{
    cells.clone().zip(cells.skip(1)).filter_map(|(from, to)| {
        let (from, to) = (from.into().pair(), to.into().pair());
        Some((from, to, direction_between(from, to)?))
    })
}

/// A neighbour move: source cell, destination cell, direction.
pub(super) type Step = ((usize, usize), (usize, usize), usize);

/// `Iterator::sum`'s start for f64, so that a length summed step by step
/// is the same bits as the sum of the same steps.
pub(super) fn empty_sum() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// The statistics of the steps' slips, each computed from its poses (what
/// [`expected_slip_of_path`] reports, and [`PathSlips`](super::PathSlips)
/// for a path longer than the steps it keeps).
pub(super) fn slips_again(
    dem: &Dem,
    traversability: &Traversability,
    steps: impl Iterator<Item = Step> + Clone,
) -> SlipStats {
    SlipStats::of(
        steps.filter_map(|(from, to, dir)| Some(step_expected_slip(dem, traversability, from, to, dir)?.0)),
    )
}

/// [`step_expected_slip`]'s slip step after step along a path, the pose at
/// a cell computed once for the step arriving and the step leaving in the
/// same heading (the same pose: a function of the cell and heading).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SharedPoses {
    /// The last step's destination, heading and pose.
    arrived: Option<((usize, usize), usize, Pose)>,
}

impl SharedPoses {
    /// The step's expected slip, `None` when the pose at `to` is invalid.
    #[inline]
    pub(super) fn step(
        &mut self,
        dem: &Dem,
        traversability: &Traversability,
        from: (usize, usize),
        to: (usize, usize),
        dir: usize,
    ) -> Option<f64> {
        let pose = EdgeEvaluator::pose_for(dem, traversability, to.0, to.1, dir)?;
        let pitch_from = match self.arrived {
            Some((cell, heading, held)) if cell == from && heading == dir => Some(held.pitch_rad),
            _ => EdgeEvaluator::pose_for(dem, traversability, from.0, from.1, dir).map(|p| p.pitch_rad),
        };
        self.arrived = Some((to, dir, pose));
        Some(traversability.edge_slip_stats(pitch_from, pose.pitch_rad).mean)
    }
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
