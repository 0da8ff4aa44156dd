//! The comparison picture (the paper's Figure 9): shaded terrain with both
//! paths, start and goal, and the expected slip along each path. SVG by
//! default, PNG when the file name ends in `.png`.

use super::common::draw_to_file;
use plotters::coord::Shift;
use plotters::prelude::*;
use slipnav::model::CostModel;
use slipnav::plan::compare::Comparison;
use slipnav::plan::{PlanError, PlanReport, direction_between, step_length_m};
use slipnav::system::run_record::RunRecord;
use slipnav::terrain::Dem;
use std::path::Path;

const PROPOSED: RGBColor = RGBColor(214, 39, 40);
const CLASSICAL: RGBColor = RGBColor(31, 119, 180);
/// Most terrain rectangles drawn along a side (keeps SVG files small).
const MAX_TILES_PER_SIDE: usize = 120;

fn drawing_error<E: std::fmt::Debug>(e: E) -> String {
    format!("cannot draw the picture: {e:?}")
}

/// Terrain colour: dark to light sand by elevation, shaded from the north-west.
fn terrain_colour(t: f64, shade: f64) -> RGBColor {
    let stops = [
        (0.0, [92.0, 74.0, 58.0]),
        (0.5, [190.0, 156.0, 108.0]),
        (1.0, [246.0, 228.0, 190.0]),
    ];
    let t = t.clamp(0.0, 1.0);
    let (a, b) = if t < 0.5 {
        (stops[0], stops[1])
    } else {
        (stops[1], stops[2])
    };
    let f = (t - a.0) / (b.0 - a.0);
    let light = 0.55 + 0.45 * shade.clamp(0.0, 1.0);
    let ch = |i: usize| ((a.1[i] + (b.1[i] - a.1[i]) * f) * light).clamp(0.0, 255.0) as u8;
    RGBColor(ch(0), ch(1), ch(2))
}

/// Lambertian hillshade of a cell, light from the north-west at 45 degrees.
fn hillshade(dem: &Dem, row: usize, col: usize) -> f64 {
    let z = |r: usize, c: usize| dem.get(r, c).map_or(f64::NAN, f64::from);
    let r0 = row.saturating_sub(1);
    let r1 = (row + 1).min(dem.rows() - 1);
    let c0 = col.saturating_sub(1);
    let c1 = (col + 1).min(dem.cols() - 1);
    let res = dem.resolution_m();
    let dzdx = (z(row, c1) - z(row, c0)) / ((c1 - c0).max(1) as f64 * res);
    let dzdy = (z(r1, col) - z(r0, col)) / ((r1 - r0).max(1) as f64 * res);
    let normal = [-dzdx, -dzdy, 1.0];
    let norm = (normal[0] * normal[0] + normal[1] * normal[1] + 1.0).sqrt();
    let light = [-0.5, 0.5, std::f64::consts::FRAC_1_SQRT_2];
    let shade = (normal[0] * light[0] + normal[1] * light[1] + normal[2] * light[2]) / norm;
    if shade.is_finite() { shade } else { 0.0 }
}

/// One model's plan, as the picture reads it.
type Outcome = Result<PlanReport, PlanError>;

fn path_points(dem: &Dem, outcome: &Outcome) -> Vec<(f64, f64)> {
    let res = dem.resolution_m();
    outcome
        .as_ref()
        .map(|r| {
            r.path
                .cells
                .iter()
                .map(|c| (c.col as f64 * res, c.row as f64 * res))
                .collect()
        })
        .unwrap_or_default()
}

/// (distance travelled, expected slip) at `p_1 .. p_n`.
fn slip_profile(dem: &Dem, outcome: &Outcome) -> Vec<(f64, f64)> {
    let Ok(report) = outcome else {
        return Vec::new();
    };
    let mut distance = 0.0;
    report
        .path
        .cells
        .windows(2)
        .zip(&report.evaluation.slip_along)
        .map(|(pair, &slip)| {
            let dir = direction_between(pair[0], pair[1]).unwrap_or(0);
            distance += step_length_m(dir, dem.resolution_m());
            (distance, slip)
        })
        .collect()
}

type MapChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Shaded terrain tiles, at most [`MAX_TILES_PER_SIDE`] a side.
fn draw_terrain<DB: DrawingBackend>(map: &mut MapChart<'_, DB>, dem: &Dem) -> Result<(), String> {
    let res = dem.resolution_m();
    let finite = dem.elevations_m().iter().copied().filter(|z| z.is_finite());
    let lo = f64::from(finite.clone().fold(f32::INFINITY, f32::min));
    let hi = f64::from(finite.fold(f32::NEG_INFINITY, f32::max));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let step = dem.rows().max(dem.cols()).div_ceil(MAX_TILES_PER_SIDE).max(1);
    let tiles = (0..dem.rows()).step_by(step).flat_map(|row| {
        (0..dem.cols()).step_by(step).map(move |col| {
            let z = dem.get(row, col).map_or(f64::NAN, f64::from);
            let colour = if z.is_finite() {
                terrain_colour((z - lo) / span, hillshade(dem, row, col))
            } else {
                RGBColor(40, 40, 40)
            };
            let x0 = (col as f64 - 0.5) * res;
            let y0 = (row as f64 - 0.5) * res;
            let side = step as f64 * res;
            Rectangle::new([(x0, y0), (x0 + side, y0 + side)], colour.filled())
        })
    });
    map.draw_series(tiles).map_err(drawing_error)?;
    Ok(())
}

/// The map panel's chart over the whole DEM, with axes and terrain.
fn map_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    dem: &Dem,
    caption: String,
) -> Result<MapChart<'a, DB>, String> {
    let res = dem.resolution_m();
    let width_m = (dem.cols() - 1) as f64 * res;
    let height_m = (dem.rows() - 1) as f64 * res;
    let mut map = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(0.0..width_m, 0.0..height_m)
        .map_err(drawing_error)?;
    map.configure_mesh()
        .disable_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(drawing_error)?;
    draw_terrain(&mut map, dem)?;
    Ok(map)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    dem: &Dem,
    label: &str,
    cmp: &Comparison,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let (left, right) = root.split_horizontally(640);
    let mut map = map_chart(&left, dem, format!("{label} - paths"))?;
    let models = [(CostModel::Classical, CLASSICAL), (CostModel::Proposed, PROPOSED)];
    for (model, colour) in models {
        map.draw_series(LineSeries::new(
            path_points(dem, cmp.outcome(model)),
            colour.stroke_width(3),
        ))
        .map_err(drawing_error)?
        .label(model.name())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    if let Some(first) = path_points(dem, &cmp.proposed).first().copied() {
        map.draw_series([Circle::new(first, 7, GREEN.filled())])
            .map_err(drawing_error)?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
    }
    if let Some(last) = path_points(dem, &cmp.proposed).last().copied() {
        map.draw_series([Cross::new(last, 8, BLACK.stroke_width(3))])
            .map_err(drawing_error)?
            .label("goal")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    }
    map.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(drawing_error)?;

    let proposed = slip_profile(dem, &cmp.proposed);
    let classical = slip_profile(dem, &cmp.classical);
    let max_distance = proposed.iter().chain(&classical).map(|p| p.0).fold(1.0, f64::max);
    let max_slip = proposed
        .iter()
        .chain(&classical)
        .map(|p| p.1)
        .fold(0.05, f64::max);
    let caption = match cmp.reduction() {
        Some(r) => format!("expected slip along the path (reduction {:.0}%)", r * 100.0),
        None => "expected slip along the path".to_string(),
    };
    let mut slip = ChartBuilder::on(&right)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..max_distance, 0.0..max_slip * 1.1)
        .map_err(drawing_error)?;
    slip.configure_mesh()
        .x_desc("distance travelled [m]")
        .y_desc("expected slip ratio")
        .draw()
        .map_err(drawing_error)?;
    for ((model, colour), points) in models.into_iter().zip([classical, proposed]) {
        let mean = cmp
            .outcome(model)
            .as_ref()
            .map_or(0.0, |r| r.evaluation.slip.mean);
        slip.draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(drawing_error)?
            .label(format!("{} (mean {mean:.3})", model.name()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    slip.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(drawing_error)?;
    root.present().map_err(drawing_error)
}

/// Draws the comparison of both cost models on `dem` to `path` (.png,
/// otherwise SVG).
pub fn draw_comparison(path: &Path, dem: &Dem, label: &str, cmp: &Comparison) -> Result<(), String> {
    draw_to_file!(path, (1280, 640), draw(dem, label, cmp)).map_err(|e| format!("{e} ({})", path.display()))
}

/// Slip colour: green at 0 through yellow to red at `max`.
fn slip_colour(slip: f64, max: f64) -> RGBColor {
    let t = (slip / max.max(1e-9)).clamp(0.0, 1.0);
    let (r, g) = if t < 0.5 {
        (2.0 * t, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - t))
    };
    RGBColor((r * 220.0) as u8, (g * 180.0) as u8, 30)
}

/// Colour of the curve in use: grey for the mean, one hue per curve.
fn curve_colour(curve: i32) -> RGBColor {
    const HUES: [RGBColor; 10] = [
        RGBColor(228, 26, 28),
        RGBColor(55, 126, 184),
        RGBColor(77, 175, 74),
        RGBColor(152, 78, 163),
        RGBColor(255, 127, 0),
        RGBColor(166, 86, 40),
        RGBColor(247, 129, 191),
        RGBColor(0, 139, 139),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    usize::try_from(curve).map_or(RGBColor(150, 150, 150), |k| HUES[k % HUES.len()])
}

/// How a curve index reads in the picture: its slip rate, or "mean".
fn curve_label(curve: i32, rates: &[f64]) -> String {
    usize::try_from(curve)
        .ok()
        .and_then(|k| rates.get(k))
        .map_or_else(|| "mean".to_string(), |r| format!("{r:+} /s"))
}

fn draw_run_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    dem: &Dem,
    record: &RunRecord,
    label: &str,
    rates: &[f64],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let (left, right) = root.split_horizontally(640);
    let mut map = map_chart(&left, dem, format!("{label} - driven path"))?;
    let max_slip = record.track.iter().map(|p| p.true_slip).fold(0.05, f64::max);
    if !record.first_plan.is_empty() {
        let planned: Vec<(f64, f64)> = record.first_plan.iter().map(|p| (p[0], p[1])).collect();
        map.draw_series(LineSeries::new(planned, CLASSICAL.mix(0.8).stroke_width(2)))
            .map_err(drawing_error)?
            .label("first plan")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], CLASSICAL.stroke_width(2)));
    }
    let segments = record.track.windows(2).map(|pair| {
        let from = (pair[0].position_m[0], pair[0].position_m[1]);
        let to = (pair[1].position_m[0], pair[1].position_m[1]);
        PathElement::new(
            vec![from, to],
            slip_colour(pair[1].true_slip, max_slip).stroke_width(4),
        )
    });
    map.draw_series(segments)
        .map_err(drawing_error)?
        .label(format!("driven; true slip green 0 .. red {max_slip:.2}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], slip_colour(0.5, 1.0).stroke_width(4)));
    let changes = record.curve_changes.iter().map(|c| {
        Circle::new(
            (c.position_m[0], c.position_m[1]),
            4,
            curve_colour(c.curve).filled(),
        )
    });
    map.draw_series(changes)
        .map_err(drawing_error)?
        .label("curve change (colour: curve now in use)")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    if let Some(first) = record.track.first() {
        map.draw_series([Circle::new(
            (first.position_m[0], first.position_m[1]),
            7,
            GREEN.filled(),
        )])
        .map_err(drawing_error)?
        .label("start")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
    }
    map.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(drawing_error)?;

    let distance = record.track.last().map_or(1.0, |p| p.odometer_m.max(1.0));
    let top = max_slip * 1.2;
    let mut slip = ChartBuilder::on(&right)
        .caption("true slip; strip: the curve the planner used", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..distance, 0.0..top)
        .map_err(drawing_error)?;
    slip.configure_mesh()
        .x_desc("distance travelled [m]")
        .y_desc("true slip ratio")
        .draw()
        .map_err(drawing_error)?;
    // A strip along the top: the curve the planner used, distance by distance.
    let strip = record.track.windows(2).map(|pair| {
        Rectangle::new(
            [(pair[0].odometer_m, top * 0.93), (pair[1].odometer_m, top)],
            curve_colour(pair[1].curve).filled(),
        )
    });
    slip.draw_series(strip).map_err(drawing_error)?;
    let mut used: Vec<i32> = record.track.iter().map(|p| p.curve).collect();
    used.sort_unstable();
    used.dedup();
    for curve in used {
        let colour = curve_colour(curve);
        slip.draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(drawing_error)?
            .label(format!("in use: {}", curve_label(curve, rates)))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.filled()));
    }
    let mean = record.true_slip_mean;
    slip.draw_series(LineSeries::new(
        record.track.iter().map(|p| (p.odometer_m, p.true_slip)),
        PROPOSED.stroke_width(2),
    ))
    .map_err(drawing_error)?
    .label(format!(
        "true slip (mean {mean:.3}, max {:.3})",
        record.true_slip_max
    ))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PROPOSED.stroke_width(2)));
    slip.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(drawing_error)?;
    root.present().map_err(drawing_error)
}

/// Draws a `slipnav run`: the driven path over the terrain coloured by the
/// true slip, the first plan, and the curve the planner used where it changed.
pub fn draw_run(
    path: &Path,
    dem: &Dem,
    record: &RunRecord,
    label: &str,
    rates: &[f64],
) -> Result<(), String> {
    draw_to_file!(path, (1280, 640), draw_run_panels(dem, record, label, rates))
}
