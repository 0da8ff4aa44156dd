//! The study's tables, from its rows alone (so that merged shards print
//! what the whole run prints): per terrain and true sand, every method's
//! mean and spread over the seeds and its paired difference to the
//! classical cost with a 95 % interval; and, where `W_s` was swept, the
//! analogue of the paper's Table 4.

use super::RunRow;
use super::stats::{Paired, Summary};
use std::fmt::Write as _;

/// The method every other is paired with.
pub const BASELINE: &str = "classical";

/// The label of the bound that every method's gap is reported against.
pub const ORACLE: &str = "oracle";

/// One metric of a run, as the tables name and print it.
#[derive(Debug, Clone, Copy)]
pub struct Metric {
    /// Column heading.
    pub name: &'static str,
    /// The value of a run.
    pub of: fn(&RunRow) -> f64,
    /// Decimals.
    pub decimals: usize,
}

/// The columns of the paired table (MODEL.md section 8).
pub const METRICS: [Metric; 8] = [
    Metric {
        name: "slip mean",
        of: |r| r.slip_mean,
        decimals: 4,
    },
    Metric {
        name: "slip std",
        of: |r| r.slip_std,
        decimals: 4,
    },
    Metric {
        name: "slip max",
        of: |r| r.slip_max,
        decimals: 4,
    },
    Metric {
        name: "|rate| mean 1/s",
        of: |r| r.rate_mean_per_s,
        decimals: 5,
    },
    Metric {
        name: "|rate| std 1/s",
        of: |r| r.rate_std_per_s,
        decimals: 5,
    },
    Metric {
        name: "distance m",
        of: |r| r.distance_m,
        decimals: 2,
    },
    Metric {
        name: "time s",
        of: |r| r.time_s,
        decimals: 1,
    },
    Metric {
        name: "turned rad",
        of: |r| r.heading_change_rad,
        decimals: 1,
    },
];

/// Labels in order of first appearance.
pub fn distinct<T: PartialEq>(values: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for value in values {
        if !out.contains(&value) {
            out.push(value);
        }
    }
    out
}

/// The runs of `rows` that did not reach the goal, by outcome, in order of
/// first appearance: `2 of 10 (time_limit 1, wandered 1)`.
fn excluded(rows: &[&RunRow]) -> String {
    let missed: Vec<&str> = rows
        .iter()
        .filter(|r| !r.reached_goal)
        .map(|r| r.outcome.as_str())
        .collect();
    let counts: Vec<String> = distinct(missed.iter().copied())
        .into_iter()
        .map(|o| format!("{o} {}", missed.iter().filter(|&&m| m == o).count()))
        .collect();
    format!("{} of {} ({})", missed.len(), rows.len(), counts.join(", "))
}

/// A method's label with its `W_s` when it sweeps it.
fn variant(row: &RunRow, swept: bool) -> String {
    match row.w_slip {
        Some(w) if swept => format!("{} W_s {w}", row.method),
        _ => row.method.clone(),
    }
}

/// The values of `metric` for rows of one variant, by seed, where the
/// baseline has a run of the same seed; only pairs whose runs both reached
/// the goal (a run that wandered or ran out of time is no sample of the
/// method's slip: it is counted, not pooled).
fn paired_values(rows: &[&RunRow], baseline: &[&RunRow], metric: Metric) -> (Vec<f64>, Vec<f64>) {
    let mut method = Vec::new();
    let mut base = Vec::new();
    for r in rows.iter().filter(|r| r.reached_goal) {
        if let Some(b) = baseline.iter().find(|b| b.seed == r.seed && b.reached_goal) {
            method.push((metric.of)(r));
            base.push((metric.of)(b));
        }
    }
    (method, base)
}

/// The paired comparison of one metric of `rows` against the baseline.
pub fn paired(rows: &[&RunRow], baseline: &[&RunRow], metric: Metric) -> Paired {
    let (m, b) = paired_values(rows, baseline, metric);
    Paired::of(&m, &b)
}

fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.1}%", 100.0 * x)
    } else {
        "-".to_string()
    }
}

/// Whether the rows hold more than one `W_s` for some method.
fn w_slip_swept(rows: &[RunRow]) -> bool {
    let mut seen: Vec<(&str, u64)> = Vec::new();
    for r in rows {
        if let Some(w) = r.w_slip {
            let key = (r.method.as_str(), w.to_bits());
            if !seen.contains(&key) {
                seen.push(key);
            }
        }
    }
    distinct(seen.iter().map(|(m, _)| *m)).len() < seen.len()
}

/// The paired table of every terrain and true sand.
pub fn paired_table(rows: &[RunRow]) -> String {
    let mut out = String::new();
    let swept = w_slip_swept(rows);
    for kind in distinct(rows.iter().map(|r| r.kind.as_str())) {
        for truth in distinct(rows.iter().filter(|r| r.kind == kind).map(|r| r.truth.as_str())) {
            let group: Vec<&RunRow> = rows
                .iter()
                .filter(|r| r.kind == kind && r.truth == truth)
                .collect();
            let seeds = distinct(
                group
                    .iter()
                    .map(|r| r.seed.to_string())
                    .collect::<Vec<_>>()
                    .iter()
                    .map(String::as_str),
            )
            .len();
            let _ = writeln!(
                out,
                "{kind}, true sand {truth}: {seeds} seeds; mean (std over seeds), then the paired difference to {BASELINE} with its 95 % t interval"
            );
            let _ = write!(out, "{:<36}", "method");
            for m in METRICS {
                let _ = write!(out, "{:>19}", m.name);
            }
            let _ = writeln!(out, "{:>9}", "reached");
            let baseline: Vec<&RunRow> = group.iter().copied().filter(|r| r.method == BASELINE).collect();
            let variants = distinct(group.iter().map(|r| r.method.as_str()));
            for method in variants {
                let of_method: Vec<&RunRow> = group.iter().copied().filter(|r| r.method == method).collect();
                let labels: Vec<String> = of_method.iter().map(|r| variant(r, swept)).collect();
                for label in distinct(labels.iter().map(String::as_str)) {
                    let rows_v: Vec<&RunRow> = of_method
                        .iter()
                        .copied()
                        .filter(|r| variant(r, swept) == label)
                        .collect();
                    let _ = write!(out, "{label:<36}");
                    for m in METRICS {
                        let values: Vec<f64> = rows_v
                            .iter()
                            .filter(|r| r.reached_goal)
                            .map(|r| (m.of)(r))
                            .collect();
                        let s = Summary::of(&values);
                        let cell = format!("{:.*} ({:.*})", m.decimals, s.mean, m.decimals, s.std);
                        let _ = write!(out, "{cell:>19}");
                    }
                    let reached = rows_v.iter().filter(|r| r.reached_goal).count();
                    let _ = writeln!(out, "{:>9}", format!("{reached}/{}", rows_v.len()));
                    if reached < rows_v.len() {
                        let _ = writeln!(out, "  not in the means: {}", excluded(&rows_v));
                    }
                    if method == BASELINE || baseline.is_empty() {
                        continue;
                    }
                    let mut diff_line = format!("{:<36}", "  vs classical");
                    let mut interval_line = format!("{:<36}", "  95 % interval");
                    for m in METRICS {
                        let p = paired(&rows_v, &baseline, m);
                        let (rel, [lo, hi]) = p.relative_95();
                        let mark = if p.significant() { "*" } else { " " };
                        let _ = write!(diff_line, "{:>19}", format!("{}{mark}", percent(rel)));
                        let _ = write!(
                            interval_line,
                            "{:>19}",
                            format!("[{:.1}, {:.1}]", 100.0 * lo, 100.0 * hi)
                        );
                    }
                    let _ = writeln!(out, "{diff_line}");
                    let _ = writeln!(out, "{interval_line}");
                }
            }
            let _ = writeln!(
                out,
                "(* the 95 % interval of the paired difference excludes 0; differences in % of {BASELINE}'s mean;\n\
                 means and pairs over the runs that reached the goal, the others counted under their method)\n"
            );
            oracle_gaps(&mut out, &group, swept);
        }
    }
    out
}

/// Every method's gap to the oracle bound (the method labelled `oracle`),
/// in mean true slip, paired by seed; nothing without an oracle.
fn oracle_gaps(out: &mut String, group: &[&RunRow], swept: bool) {
    let oracle: Vec<&RunRow> = group.iter().copied().filter(|r| r.method == ORACLE).collect();
    if oracle.is_empty() {
        return;
    }
    let slip = METRICS[0];
    let _ = writeln!(
        out,
        "gap to the {ORACLE} bound: {}, paired by seed, in % of the {ORACLE}'s mean (95 % t interval)",
        slip.name
    );
    let labels: Vec<String> = group
        .iter()
        .filter(|r| r.method != ORACLE)
        .map(|r| variant(r, swept))
        .collect();
    for label in distinct(labels.iter().map(String::as_str)) {
        let rows_v: Vec<&RunRow> = group
            .iter()
            .copied()
            .filter(|r| r.method != ORACLE && variant(r, swept) == label)
            .collect();
        let p = paired(&rows_v, &oracle, slip);
        let (rel, [lo, hi]) = p.relative_95();
        let _ = writeln!(
            out,
            "{label:<36}{:>10} [{:.1}, {:.1}]",
            percent(rel),
            100.0 * lo,
            100.0 * hi
        );
    }
    let _ = writeln!(out);
}

/// The analogue of the paper's Table 4: per terrain, sand and sweeping
/// method, the four statistics per `W_s` (means over seeds) and the slip's
/// paired difference to the baseline. Empty without a sweep.
pub fn w_slip_table(rows: &[RunRow]) -> String {
    let mut out = String::new();
    if !w_slip_swept(rows) {
        return out;
    }
    for kind in distinct(rows.iter().map(|r| r.kind.as_str())) {
        for truth in distinct(rows.iter().filter(|r| r.kind == kind).map(|r| r.truth.as_str())) {
            let group: Vec<&RunRow> = rows
                .iter()
                .filter(|r| r.kind == kind && r.truth == truth)
                .collect();
            let baseline: Vec<&RunRow> = group.iter().copied().filter(|r| r.method == BASELINE).collect();
            let sweeping = distinct(
                group
                    .iter()
                    .filter(|r| r.w_slip.is_some())
                    .map(|r| r.method.as_str()),
            );
            for method in sweeping {
                let _ = writeln!(
                    out,
                    "Table 4 analogue: {kind}, true sand {truth}, {method}; means over seeds (std over seeds)"
                );
                let _ = writeln!(
                    out,
                    "{:>6}{:>18}{:>18}{:>22}{:>22}{:>26}",
                    "W_s",
                    "slip mean",
                    "slip std",
                    "|rate| mean 1/s",
                    "|rate| std 1/s",
                    "slip mean vs classical"
                );
                let of_method: Vec<&RunRow> = group.iter().copied().filter(|r| r.method == method).collect();
                let mut ws: Vec<f64> = Vec::new();
                for r in &of_method {
                    if let Some(w) = r.w_slip
                        && !ws.contains(&w)
                    {
                        ws.push(w);
                    }
                }
                ws.sort_by(f64::total_cmp);
                for w in ws {
                    let rows_w: Vec<&RunRow> = of_method
                        .iter()
                        .copied()
                        .filter(|r| r.w_slip == Some(w))
                        .collect();
                    let cell = |f: fn(&RunRow) -> f64, d: usize| {
                        let values: Vec<f64> =
                            rows_w.iter().filter(|r| r.reached_goal).map(|r| f(r)).collect();
                        let s = Summary::of(&values);
                        format!("{:.*} ({:.*})", d, s.mean, d, s.std)
                    };
                    let versus = if baseline.is_empty() {
                        "-".to_string()
                    } else {
                        let p = paired(&rows_w, &baseline, METRICS[0]);
                        let (rel, [lo, hi]) = p.relative_95();
                        format!("{} [{:.1}, {:.1}]", percent(rel), 100.0 * lo, 100.0 * hi)
                    };
                    let _ = writeln!(
                        out,
                        "{w:>6}{:>18}{:>18}{:>22}{:>22}{versus:>26}",
                        cell(|r| r.slip_mean, 4),
                        cell(|r| r.slip_std, 4),
                        cell(|r| r.rate_mean_per_s, 5),
                        cell(|r| r.rate_std_per_s, 5),
                    );
                    if rows_w.iter().any(|r| !r.reached_goal) {
                        let _ = writeln!(out, "{:>6}  not in the means: {}", "", excluded(&rows_w));
                    }
                }
                let _ = writeln!(out);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(method: &str, seed: u64, w_slip: Option<f64>, slip: f64) -> RunRow {
        RunRow {
            index: 0,
            kind: "crater".into(),
            seed,
            truth: "profile".into(),
            method: method.into(),
            w_slip,
            reached_goal: true,
            outcome: "reached".into(),
            stuck: false,
            distance_m: 30.0,
            time_s: 2000.0,
            slip_mean: slip,
            slip_std: 0.05,
            slip_max: 0.3,
            rate_mean_per_s: 0.003,
            rate_std_per_s: 0.002,
            slip_time_s: slip * 2000.0,
            replans: 10,
            curve_switches: 1,
            planner_curve_changes: 2,
            heading_change_rad: 40.0,
            turning_s: 500.0,
        }
    }

    #[test]
    fn methods_pair_with_classical_by_seed() {
        let rows = vec![
            row("classical", 1, None, 0.10),
            row("paper", 1, Some(0.5), 0.08),
            row("classical", 2, None, 0.12),
            row("paper", 2, Some(0.5), 0.09),
            row("classical", 3, None, 0.11),
            row("paper", 3, Some(0.5), 0.085),
        ];
        let text = paired_table(&rows);
        assert!(text.contains("crater, true sand profile: 3 seeds"), "{text}");
        // Differences -0.02, -0.03, -0.025 on a mean of 0.11: -22.7 %, significant.
        assert!(text.contains("-22.7%*"), "{text}");
        assert!(w_slip_table(&rows).is_empty(), "one W_s is no sweep");
        let mut swept = rows.clone();
        swept.push(row("paper", 1, Some(0.9), 0.07));
        swept.push(row("paper", 2, Some(0.9), 0.075));
        swept.push(row("paper", 3, Some(0.9), 0.07));
        let t4 = w_slip_table(&swept);
        assert!(
            t4.contains("Table 4 analogue: crater") && t4.contains("0.9"),
            "{t4}"
        );
        assert!(paired_table(&swept).contains("paper W_s 0.9"));
        assert!(
            !paired_table(&swept).contains("gap to the oracle"),
            "no oracle, no gap"
        );
    }

    #[test]
    fn every_method_has_its_gap_to_the_oracle() {
        let mut rows = Vec::new();
        for (seed, c, p, o) in [
            (1, 0.10, 0.08, 0.05),
            (2, 0.12, 0.09, 0.06),
            (3, 0.11, 0.085, 0.055),
        ] {
            rows.push(row("classical", seed, None, c));
            rows.push(row("paper", seed, Some(0.5), p));
            rows.push(row(ORACLE, seed, Some(1.0), o));
        }
        let text = paired_table(&rows);
        let gaps = text.split("gap to the oracle bound").nth(1).unwrap_or_default();
        // classical: +0.05, +0.06, +0.055 over a mean of 0.055 = +100 %;
        // paper: +0.03, +0.03, +0.03 = +54.5 % with no spread.
        assert!(gaps.contains("classical") && gaps.contains("+100.0%"), "{text}");
        assert!(
            gaps.contains("paper") && gaps.contains("+54.5% [54.5, 54.5]"),
            "{text}"
        );
        assert!(!gaps.lines().any(|l| l.starts_with(ORACLE)), "{text}");
    }

    #[test]
    fn a_run_that_did_not_reach_the_goal_is_counted_not_pooled() {
        let mut rows = Vec::new();
        for (seed, c, p) in [(1, 0.10, 0.08), (2, 0.12, 0.09), (3, 0.11, 0.085), (4, 0.10, 0.5)] {
            rows.push(row("classical", seed, None, c));
            rows.push(row("paper", seed, Some(0.5), p));
        }
        // Seed 4's paper run ran out of time with a slip of 0.5: were it
        // pooled, the paper's mean would be 0.189 and its difference positive.
        let last = rows.len() - 1;
        rows[last].reached_goal = false;
        rows[last].outcome = "time_limit".into();
        let text = paired_table(&rows);
        assert!(text.contains("not in the means: 1 of 4 (time_limit 1)"), "{text}");
        assert!(text.contains("3/4"), "{text}");
        // The mean over the three that arrived, and the pairs of seeds 1-3: -22.7 %.
        assert!(text.contains("0.0850 ("), "{text}");
        assert!(text.contains("-22.7%*"), "{text}");
    }
}
