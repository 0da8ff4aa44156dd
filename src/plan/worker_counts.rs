//! What the incremental planner's record worker (`worker.rs`) did: the
//! patch repairs it shared, and those whose share it had not started in
//! time, so that a bench or a test can tell the two threads' work apart.

use super::incremental::IncrementalPlanner;

impl IncrementalPlanner {
    /// Whether the record worker runs (`worker-threads = 2` and it started).
    pub fn has_worker(&self) -> bool {
        self.worker.is_some()
    }

    /// Patch repairs whose records the worker shared.
    pub fn worker_jobs(&self) -> usize {
        self.worker_jobs
    }

    /// Patch repairs whose share the worker had not started by the time the
    /// planner's thread was done with its own (its thread waiting for a
    /// core), so the planner's thread computed it too: the same records, no
    /// wait. With [`worker_jobs`](Self::worker_jobs), every repair posted
    /// to the worker but one whose records did not fit its buffer (a repair
    /// whose rows do not fit the worker's DEM window is not posted).
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{ElevationPatch, IncrementalPlanner, PlannerConfig};
    /// use slipnav::terrain::Dem;
    ///
    /// let mut dem = Dem::flat(128, 128, 0.1, 0.0)?;
    /// let t = Profile::builtin()?.traversability;
    /// let config = PlannerConfig { worker_threads: 2, ..PlannerConfig::DEFAULT };
    /// let mut planner = IncrementalPlanner::new(&dem, t, CostModel::Proposed, config, (10, 10), (110, 110), None)?;
    /// planner.replan()?;
    /// // A 48 x 48 mound: large enough to share with the worker.
    /// let heights: Vec<f32> = (0..48 * 48).map(|i| 0.002 * ((i % 48) as f32)).collect();
    /// let patch = ElevationPatch { row0: 40, col0: 40, rows: 48, cols: 48, elevations_m: &heights };
    /// planner.apply_patch(&mut dem, &patch)?;
    /// assert!(planner.has_worker());
    /// assert_eq!(planner.worker_jobs() + planner.worker_taken_back(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn worker_taken_back(&self) -> usize {
        self.worker_taken_back
    }
}
