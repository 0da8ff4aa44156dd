//! What one replan of the incremental planner did: the status of the
//! published path and the report with its costs and expansions.

/// What a replan did with the published path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplanStatus {
    /// The new optimal path is published.
    Replaced,
    /// The published path is still valid and the new one is not better by
    /// the hysteresis margin.
    Kept,
    /// No path exists on the current map; nothing is published.
    NoPath,
    /// The expansion bound was reached before the search settled; the
    /// published path (if any) is kept and the next replan resumes.
    Exhausted {
        /// The expansion bound that was reached.
        limit: u64,
    },
}

/// Result of one replan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanReport {
    /// What happened to the published path.
    pub status: ReplanStatus,
    /// Vertices expanded by this replan.
    pub expansions: usize,
    /// Cost of the search's optimal path from the rover (f64 sum of the
    /// path's f32 edge costs); `None` for `NoPath` and `Exhausted`.
    pub search_cost: Option<f64>,
    /// Cost of the published path from the rover on the current map, after
    /// this replan; infinite when there is none or it became invalid.
    pub published_cost: f64,
}
