//! One replan of the incremental planner: the D* Lite repair after the
//! changes since the last call (abandoned for a fresh search once it costs
//! a good share of one), then the hysteresis decision whether the new path
//! replaces the published one (a new path must be cheaper by
//! `hysteresis_fraction` of the published path's current cost).

use super::dstar::{SearchEnd, SearchLimit};
use super::heading::Route;
use super::incremental::IncrementalPlanner;
use super::planner_errors::ReplanError;
use super::replan_report::{ReplanReport, ReplanStatus};

/// A repair that reads more than this fraction of the edge costs the last
/// fresh search read is abandoned for a fresh search. A fresh search's
/// read costs about twice a repair's (most of its reads also push onto the
/// open list: about 27 against 11 to 14 ns on the bench's maps,
/// docs/replan.md), so an abandoned repair costs about a quarter of a fresh
/// search, and the worst case is about 1.25 fresh searches. (A fresh search
/// cut short by `max-expansions-per-replan` goes on in the repair loop,
/// which reads more per expansion, so its count, and then the budget, can
/// come out up to about twice as large.)
pub const REPAIR_READ_FRACTION: f64 = 0.5;

/// A repair may always read this many edge costs (about 900 to 2,700
/// expansions at the measured 9 to 28 reads each) before it is abandoned:
/// a fresh search also resets every vertex.
pub(super) const MIN_REPAIR_READS: u64 = 24_000;

impl IncrementalPlanner {
    /// Repairs the search after the changes since the last call and decides,
    /// with hysteresis, whether to publish the new path.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{AStar, EdgeCosts, IncrementalPlanner, PlannerConfig, ReplanStatus, costs_disagree};
    /// use slipnav::terrain::Dem;
    ///
    /// // 40 x 40 cells of 0.1 m, rising gently to the north.
    /// let n = 40;
    /// let dem = Dem::new(n, n, 0.1, (0..n * n).map(|i| 0.003 * (i / n) as f32).collect())?;
    /// let profile = Profile::builtin()?;
    /// let t = profile.traversability;
    /// let model = CostModel::Proposed;
    /// // The grid search: its optimum is A*'s.
    /// let mut planner = IncrementalPlanner::new(&dem, t.clone(), model, PlannerConfig::DEFAULT, (8, 8), (30, 25), None)?;
    /// let first = planner.replan()?;
    /// assert_eq!(first.status, ReplanStatus::Replaced);
    /// // The optimum of a from-scratch A* on the same costs.
    /// let costs = EdgeCosts::build(&dem, &t, model, None);
    /// let astar = AStar::new(dem.cell_count()).search(&costs, planner.start(), planner.goal())?;
    /// assert!(!costs_disagree(first.search_cost, Some(astar.cost), astar.cells.len() - 1));
    /// // Nothing changed: the published path is kept.
    /// let again = planner.replan()?;
    /// assert_eq!(again.status, ReplanStatus::Kept);
    /// assert_eq!(again.published_cost, first.published_cost);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn replan(&mut self) -> Result<ReplanReport, ReplanError> {
        let no_path = |expansions| ReplanReport {
            status: ReplanStatus::NoPath,
            expansions,
            search_cost: None,
            published_cost: f64::INFINITY,
        };
        let start = self.search.start;
        // No edge out of the rover's cell: no path, whatever the search says.
        if start != self.search.goal && !self.search.start_has_exit(&self.store) {
            self.published.clear();
            return Ok(no_path(0));
        }
        let limit = self.config.max_expansions_per_replan;
        let mut expansions = 0usize;
        if !self.fresh_pending {
            // A repair, abandoned for a fresh search once it costs a good
            // share of one.
            let reads = ((REPAIR_READ_FRACTION * self.last_fresh_reads as f64) as u64).max(MIN_REPAIR_READS);
            let bound = SearchLimit {
                expansions: limit,
                reads,
            };
            let (end, work) = self.search.compute_shortest_path(&self.store, bound)?;
            expansions += work.expansions;
            if end == SearchEnd::Exhausted {
                if SearchLimit::expansions(limit).reached(&work) {
                    return Ok(self.exhausted(expansions));
                }
                self.restart_search();
            }
        }
        if self.fresh_pending {
            let remaining = if limit > 0 {
                limit.saturating_sub(expansions as u64).max(1)
            } else {
                0
            };
            let (end, work) = self
                .search
                .compute_shortest_path(&self.store, SearchLimit::expansions(remaining))?;
            expansions += work.expansions;
            self.last_fresh_reads += work.reads;
            if end == SearchEnd::Exhausted {
                return Ok(self.exhausted(expansions));
            }
            self.fresh_pending = false;
        }
        if !self.search.nodes[start as usize].rhs.is_finite() && start != self.search.goal {
            self.published.clear();
            return Ok(no_path(expansions));
        }
        let route = self.heading_route(&mut expansions);
        let candidate = match route {
            Route::Heading(cost) => cost,
            Route::Grid => {
                let Some((cost, _)) = self
                    .search
                    .walk(&self.store, None)
                    .map_err(|capacity| ReplanError::PathTooLong { capacity })?
                else {
                    self.published.clear();
                    return Ok(no_path(expansions));
                };
                cost
            }
        };
        let published = self.published_cost_now();
        let margin = 1.0 - self.config.hysteresis_fraction;
        if published.is_finite() && candidate >= published * margin {
            return Ok(ReplanReport {
                status: ReplanStatus::Kept,
                expansions,
                search_cost: Some(candidate),
                published_cost: published,
            });
        }
        let cost = match route {
            Route::Heading(_) => {
                self.publish_heading_path()
                    .map_err(|capacity| ReplanError::PathTooLong { capacity })?;
                self.published_cost_now()
            }
            Route::Grid => {
                let replaced = self
                    .published
                    .replace(&self.search, &self.store)
                    .map_err(|capacity| ReplanError::PathTooLong { capacity })?;
                let Some(cost) = replaced else {
                    return Ok(no_path(expansions));
                };
                cost
            }
        };
        Ok(ReplanReport {
            status: ReplanStatus::Replaced,
            expansions,
            search_cost: Some(candidate),
            published_cost: cost,
        })
    }

    fn exhausted(&self, expansions: usize) -> ReplanReport {
        ReplanReport {
            status: ReplanStatus::Exhausted {
                limit: self.config.max_expansions_per_replan,
            },
            expansions,
            search_cost: None,
            published_cost: self.published_cost_now(),
        }
    }
}
