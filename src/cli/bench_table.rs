//! The side-by-side table of `slipnav bench replan --compare-profile`: the
//! same scenarios under two profiles in one run, each as percentiles and as
//! ratios to the baselines measured in the same scenario run.

use slipnav::bench::scenario::{LatencySummary, ScenarioReport};

/// One scenario's figures under one profile: incremental, A*, pathfinding.
pub struct Row {
    pub scenario: String,
    pub summaries: [LatencySummary; 3],
}

impl Row {
    pub fn of(scenario: &str, report: &ScenarioReport) -> Self {
        Self {
            scenario: scenario.to_string(),
            summaries: report.summaries(),
        }
    }

    /// `p50 / p99 | x A* at p50 | x pathfinding at p50 | p99 / A*'s p99`.
    fn cells(&self) -> String {
        let [inc, astar, pf] = self.summaries;
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
        format!(
            "{:>8.3} / {:>8.3} | {:>6.1}x | {:>6.1}x | {:>5.2}x",
            inc.p50_ms,
            inc.p99_ms,
            ratio(astar.p50_ms, inc.p50_ms),
            ratio(pf.p50_ms, inc.p50_ms),
            ratio(inc.p99_ms, astar.p99_ms),
        )
    }
}

/// The table of two profiles' rows, scenario by scenario.
pub fn side_by_side(names: [&str; 2], rows: &[(Row, Row)]) -> String {
    let mut text = format!(
        "side by side: incremental p50 / p99 ms | speed-up vs A* at p50 | vs pathfinding at p50 | p99 / A*'s p99\n\
         {:<10} | {:<51} | {}\n",
        "scenario", names[0], names[1]
    );
    for (a, b) in rows {
        text.push_str(&format!("{:<10} | {} | {}\n", a.scenario, a.cells(), b.cells()));
    }
    text
}
