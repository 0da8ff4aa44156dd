//! The incremental planner's heading-aware route (`search = heading`,
//! `heading.rs`): once D* Lite has settled the grid search, a forward
//! search over cells and headings from the rover, with D* Lite's
//! cost-to-goal as its heuristic (no turn can make a route cheaper than
//! the grid's), so the grid repair stays incremental and the heading
//! layer expands little beyond the states near the best route.

use super::heading::{HeadingEnd, Remaining, Route};
use super::incremental::IncrementalPlanner;

impl IncrementalPlanner {
    /// The rover's heading (radians, `atan2` of north over east, the grid's
    /// direction convention; `None` or not finite: unknown). It prices the
    /// first turn of the heading-aware search and needs no replan: a rover
    /// turning in place on its path keeps the path.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{IncrementalPlanner, PlannerConfig, SearchKind};
    /// use slipnav::terrain::Dem;
    ///
    /// let dem = Dem::flat(40, 40, 0.1, 0.0)?;
    /// let t = Profile::builtin()?.traversability;
    /// let config = PlannerConfig { search: SearchKind::Heading, ..PlannerConfig::DEFAULT };
    /// let mut planner = IncrementalPlanner::new(&dem, t, CostModel::Proposed, config, (20, 8), (20, 30), None)?;
    /// // Facing west, the rover must turn round before it drives east.
    /// planner.set_heading(Some(std::f64::consts::PI));
    /// let facing_away = planner.replan()?.published_cost;
    /// planner.set_heading(Some(0.0));
    /// let facing_goal = planner.published_cost_now();
    /// assert!(facing_away > facing_goal);
    /// assert_eq!(planner.heading_fallbacks(), 0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_heading(&mut self, heading_rad: Option<f64>) {
        let heading = heading_rad.filter(|h| h.is_finite());
        if heading.map(f64::to_bits) != self.rover_heading.map(f64::to_bits) {
            self.heading_route_kept = None;
        }
        self.rover_heading = heading;
    }

    /// Heading-aware searches that ran out of their bounds, or found no way
    /// out of their frame, and published the grid path instead.
    pub fn heading_fallbacks(&self) -> usize {
        self.heading_fallbacks
    }

    /// The heading-aware route after a settled grid search; `Route::Grid`
    /// with the grid search. `expansions` counts its expansions too, within
    /// the replan's limit.
    pub(super) fn heading_route(&mut self, expansions: &mut usize) -> Route {
        if let Some(kept) = self.heading_route_kept
            && *expansions == 0
        {
            // Nothing the search reads changed, and the grid search did
            // not move: the same route, without a search.
            return kept;
        }
        let Some(mut heading) = self.heading.take() else {
            return Route::Grid;
        };
        let limit = self.config.max_expansions_per_replan;
        let limit_left = if limit > 0 {
            limit.saturating_sub(*expansions as u64).max(1)
        } else {
            0
        };
        let (search, store, turn, cols) = (&self.search, &self.store, self.turn, self.cols);
        let edge = |cell: usize, dir: usize| {
            let (t, e) = search.out_edge(cell, dir)?;
            store.exists(e).then(|| (t, store.cost_with(e, store.code(t))))
        };
        let start = search.start as usize;
        // Beyond the horizon, a cell whose grid cost-to-go is exact ends
        // the search: the grid path goes on from there.
        let remaining = |cell: usize| {
            let (bound, exact) = search.cost_to_goal(cell);
            Remaining {
                bound,
                end: exact && turn.horizon_cells() > 0 && !turn.prices_at(start, cell, cols),
            }
        };
        let end = heading.search(
            start,
            self.rover_heading,
            search.goal as usize,
            &self.turn,
            edge,
            remaining,
            limit_left,
        );
        self.heading = Some(heading);
        match end {
            HeadingEnd::Found {
                cost,
                end_cell,
                expansions: n,
            } => {
                *expansions += n;
                self.heading_end = end_cell as u32;
                self.heading_route_kept = Some(Route::Heading(f64::from(cost)));
                Route::Heading(f64::from(cost))
            }
            // The grid search found a path (the replan checked), so a
            // heading search without one was boxed in by its frame: the
            // grid path, as for one that ran out of its bounds.
            HeadingEnd::NoPath { expansions: n } | HeadingEnd::Exhausted { expansions: n } => {
                *expansions += n;
                self.heading_fallbacks += 1;
                Route::Grid
            }
        }
    }

    /// Publishes the heading-aware search's last path, and the grid path
    /// on from where it ended; the buffer's capacity when it does not fit.
    pub(super) fn publish_heading_path(&mut self) -> Result<(), usize> {
        let (goal, end) = (self.search.goal, self.heading_end as usize);
        let (search, store) = (&self.search, &self.store);
        let Some(heading) = self.heading.as_ref() else {
            return Err(0);
        };
        self.published.replace_with(goal, |out| {
            let capacity = out.len();
            let near = heading.path_into(out)?;
            if end == goal as usize {
                return Ok(near);
            }
            // The end cell is the near part's last and the grid part's first.
            let rest = out.get_mut(near - 1..).ok_or(capacity)?;
            let room = rest.len();
            match search.walk_from(end, store, Some(rest)) {
                Ok(Some((_, far))) if far <= room => Ok(near - 1 + far),
                _ => Err(capacity),
            }
        })
    }

    /// The published path's cost from the rover on the current map, its
    /// turns included with the heading-aware search.
    pub fn published_cost_now(&self) -> f64 {
        let (start, goal) = (self.search.start, self.search.goal);
        let turns = self.heading.as_ref().map(|_| (&self.turn, self.rover_heading));
        self.published
            .cost_now(start, goal, self.cols, turns, |cell, dir| {
                self.edge_cost(cell, dir)
            })
    }
}
