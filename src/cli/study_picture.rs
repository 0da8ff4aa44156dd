//! The picture of `slipnav study`: the W_s sweep and the paired
//! differences against classical, per terrain.

use plotters::coord::Shift;
use plotters::prelude::*;
use slipnav::study::RunRow;
use slipnav::study::report::{BASELINE, METRICS, distinct, paired};
use slipnav::study::stats::Summary;

fn drawing_error<E: std::fmt::Debug>(e: E) -> String {
    format!("cannot draw the study plot: {e:?}")
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Left: mean true slip against W_s for every sweeping method (95 %
/// intervals over the seeds), classical as a dashed line, per terrain.
/// Right: every method's paired difference in mean true slip to classical,
/// in % with its 95 % interval, per terrain.
pub fn draw_study<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[RunRow]) -> Result<(), String> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let (left, right) = root.split_horizontally(640);
    let kinds: Vec<&str> = distinct(rows.iter().map(|r| r.kind.as_str()));
    let methods: Vec<&str> = distinct(rows.iter().map(|r| r.method.as_str()));
    let colour = |m: &str| PALETTE[methods.iter().position(|x| *x == m).unwrap_or(0) % PALETTE.len()];
    // Left panel.
    let ws: Vec<f64> = rows.iter().filter_map(|r| r.w_slip).collect();
    let (w_lo, w_hi) = ws
        .iter()
        .fold((0.0f64, 1.0f64), |(lo, hi), &w| (lo.min(w), hi.max(w)));
    let slip_hi = rows.iter().map(|r| r.slip_mean).fold(0.0f64, f64::max) * 1.2 + 1e-3;
    let mut chart = ChartBuilder::on(&left)
        .caption("mean true slip against W_s (95 % intervals)", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(w_lo - 0.05..w_hi + 0.05, 0.0..slip_hi)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc("W_s")
        .y_desc("mean true slip over driving time")
        .draw()
        .map_err(drawing_error)?;
    for (k, kind) in kinds.iter().enumerate() {
        let style = |c: RGBColor| {
            if k == 0 {
                c.stroke_width(2)
            } else {
                c.mix(0.6).stroke_width(1)
            }
        };
        let base: Vec<f64> = rows
            .iter()
            // As in the tables: only the runs that reached the goal.
            .filter(|r| r.kind == *kind && r.method == BASELINE && r.reached_goal)
            .map(|r| r.slip_mean)
            .collect();
        if !base.is_empty() {
            let m = Summary::of(&base).mean;
            chart
                .draw_series(DashedLineSeries::new(
                    [(w_lo - 0.05, m), (w_hi + 0.05, m)],
                    6,
                    4,
                    style(BLACK),
                ))
                .map_err(drawing_error)?
                .label(format!("{kind}: {BASELINE}"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
        }
        for method in &methods {
            let mut points: Vec<(f64, Summary)> = Vec::new();
            let mut w_values: Vec<f64> = rows
                .iter()
                .filter(|r| r.kind == *kind && r.method == *method)
                .filter_map(|r| r.w_slip)
                .collect();
            w_values.sort_by(f64::total_cmp);
            w_values.dedup();
            for w in w_values {
                let v: Vec<f64> = rows
                    .iter()
                    .filter(|r| {
                        r.kind == *kind && r.method == *method && r.w_slip == Some(w) && r.reached_goal
                    })
                    .map(|r| r.slip_mean)
                    .collect();
                points.push((w, Summary::of(&v)));
            }
            if points.is_empty() {
                continue;
            }
            let c = colour(method);
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|(w, s)| (*w, s.mean)),
                    style(c),
                ))
                .map_err(drawing_error)?
                .label(format!("{kind}: {method}"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
            chart
                .draw_series(points.iter().map(|(w, s)| {
                    let [lo, hi] = s.interval_95();
                    let (lo, hi) = (lo.max(0.0), hi.min(slip_hi));
                    ErrorBar::new_vertical(*w, lo, s.mean, hi, c.filled(), 6)
                }))
                .map_err(drawing_error)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(drawing_error)?;
    // Right panel: one bar per (terrain, variant).
    let mut bars: Vec<(String, RGBColor, f64, [f64; 2])> = Vec::new();
    for kind in &kinds {
        let baseline: Vec<&RunRow> = rows
            .iter()
            .filter(|r| r.kind == *kind && r.method == BASELINE)
            .collect();
        if baseline.is_empty() {
            continue;
        }
        for method in methods.iter().filter(|m| **m != BASELINE) {
            let of: Vec<&RunRow> = rows
                .iter()
                .filter(|r| r.kind == *kind && r.method == *method)
                .collect();
            let mut w_values: Vec<Option<f64>> = of.iter().map(|r| r.w_slip).collect();
            w_values.dedup();
            for w in distinct(w_values.iter().copied()) {
                let rows_w: Vec<&RunRow> = of.iter().copied().filter(|r| r.w_slip == w).collect();
                let p = paired(&rows_w, &baseline, METRICS[0]);
                let (rel, [lo, hi]) = p.relative_95();
                let label = match w {
                    Some(w) if w_values.len() > 1 => format!("{kind} {method} {w}"),
                    _ => format!("{kind} {method}"),
                };
                bars.push((label, colour(method), 100.0 * rel, [100.0 * lo, 100.0 * hi]));
            }
        }
    }
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let y_lo = bars.iter().map(|b| finite(b.3[0])).fold(-10.0f64, f64::min) - 5.0;
    let y_hi = bars.iter().map(|b| finite(b.3[1])).fold(10.0f64, f64::max) + 5.0;
    let n = bars.len().max(1);
    let mut chart = ChartBuilder::on(&right)
        .caption(
            "mean true slip, paired difference to classical",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, y_lo..y_hi)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("% of classical (95 % interval)")
        .draw()
        .map_err(drawing_error)?;
    chart
        .draw_series(LineSeries::new([(-0.5, 0.0), (n as f64 - 0.5, 0.0)], BLACK))
        .map_err(drawing_error)?;
    for (i, (label, c, mean, [lo, hi])) in bars.iter().enumerate() {
        let x = i as f64;
        chart
            .draw_series([Rectangle::new(
                [(x - 0.3, 0.0), (x + 0.3, finite(*mean))],
                c.mix(0.7).filled(),
            )])
            .map_err(drawing_error)?;
        chart
            .draw_series([ErrorBar::new_vertical(
                x,
                finite(*lo),
                finite(*mean),
                finite(*hi),
                BLACK.filled(),
                8,
            )])
            .map_err(drawing_error)?;
        chart
            .draw_series([Text::new(
                label.clone(),
                (x - 0.3, y_lo + 0.04 * (y_hi - y_lo) * (1 + i % 3) as f64),
                ("sans-serif", 11),
            )])
            .map_err(drawing_error)?;
    }
    root.present().map_err(drawing_error)
}
