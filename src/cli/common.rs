//! What several subcommands share: the map source, the mission, profile
//! loading and its overrides, planning a mission, the `plan --json`
//! object, writing to stdout and to picture files.

use clap::Args;
use serde_json::{Value, json};
use slipnav::config::Profile;
use slipnav::model::{CostModel, Traversability};
use slipnav::plan::{Cell, PlanError, PlanReport, check_on_data, plan_on_dem};
use slipnav::terrain::{self, Dem, TerrainKind, TerrainSpec};
use std::fs::File;
use std::io::{BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Stdout was closed by its reader (`slipnav curves | head -1`): the
/// command stops, and the process exits 0 as a pipeline expects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stdout was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Writes to stdout and flushes: a closed pipe is [`StdoutClosed`], any
/// other failure an error that names stdout (never the panic of `print!`).
pub fn write_stdout(text: std::fmt::Arguments<'_>) -> Result<(), Box<dyn std::error::Error>> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(text).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Box::new(StdoutClosed)),
        Err(e) => Err(format!("cannot write to stdout: {e}").into()),
    }
}

/// `print!` that returns from the enclosing function with an error when
/// stdout cannot be written (see [`write_stdout`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::common::write_stdout(format_args!($($arg)*))?
    };
}

/// `println!` that returns from the enclosing function with an error when
/// stdout cannot be written (see [`write_stdout`]).
macro_rules! outln {
    () => {
        $crate::cli::common::write_stdout(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::cli::common::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// Calls the backend-generic `$draw(&root, args..)` on a PNG backend when
/// the file name ends in `.png`, on an SVG backend otherwise.
macro_rules! draw_to_file {
    ($path:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        let path: &std::path::Path = $path;
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
            let backend = plotters::prelude::BitMapBackend::new(path, $size);
            $draw(&plotters::prelude::IntoDrawingArea::into_drawing_area(backend), $($arg),*)
        } else {
            let backend = plotters::prelude::SVGBackend::new(path, $size);
            $draw(&plotters::prelude::IntoDrawingArea::into_drawing_area(backend), $($arg),*)
        }
    }};
}

pub(crate) use {draw_to_file, out, outln};

/// A generated terrain: kind, seed and extent (profile defaults fill the rest).
#[derive(Debug, Clone, Args)]
pub struct GeneratedArgs {
    /// Terrain kind: crater, rough or flat.
    #[arg(long, value_name = "K", default_value = "crater", value_parser = parse_kind)]
    pub kind: TerrainKind,
    /// Seed; the same seed gives the same map.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Side of the map, metres (profile default: 20).
    #[arg(long, value_name = "M")]
    pub size_m: Option<f64>,
    /// Cell size, metres (profile default: 0.1); with --dem, the cell size
    /// of a GeoTIFF that has no pixel-scale tag.
    #[arg(long, value_name = "M")]
    pub resolution_m: Option<f64>,
}

impl GeneratedArgs {
    /// The default-crater map of a seed.
    pub fn of(kind: TerrainKind, seed: u64) -> Self {
        Self {
            kind,
            seed,
            size_m: None,
            resolution_m: None,
        }
    }

    /// The generator spec, profile defaults filled in.
    pub fn spec(&self, profile: &Profile) -> TerrainSpec {
        TerrainSpec {
            kind: self.kind,
            seed: self.seed,
            size_m: self.size_m.unwrap_or(profile.map.size_m),
            resolution_m: self.resolution_m.unwrap_or(profile.map.resolution_m),
        }
    }
}

/// Where the DEM comes from: a file, or a generated terrain.
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// DEM file: ESRI ASCII grid (.asc) or single-band GeoTIFF (.tif, .tiff).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["kind", "seed", "size_m"])]
    pub dem: Option<PathBuf>,
    /// Band of a multi-band GeoTIFF --dem, 1-based as in GDAL.
    #[arg(long, value_name = "N", requires = "dem")]
    pub band: Option<usize>,
    #[command(flatten)]
    pub generated: GeneratedArgs,
}

impl MapArgs {
    /// A generated map with profile defaults.
    pub fn generated(kind: TerrainKind, seed: u64) -> Self {
        Self {
            dem: None,
            band: None,
            generated: GeneratedArgs::of(kind, seed),
        }
    }
}

/// Which system's services: the service-name prefix and the iceoryx2 domain.
#[derive(Debug, Clone, Args)]
pub struct EndpointArgs {
    /// Prefix of every service name (two systems with different prefixes never meet).
    #[arg(long, value_name = "P", default_value = slipnav_interfaces::service::DEFAULT_PREFIX)]
    pub service_prefix: String,
    /// iceoryx2 domain: the prefix of every iceoryx2 file (default: iceoryx2's own, iox2_).
    #[arg(long, value_name = "NAME")]
    pub domain: Option<String>,
}

impl EndpointArgs {
    pub fn endpoint(&self) -> slipnav::nodes::ipc::Endpoint {
        slipnav::nodes::ipc::Endpoint {
            service_prefix: self.service_prefix.clone(),
            domain: self.domain.clone(),
        }
    }
}

/// Start and goal in map metres (profile defaults: 1,1 and 18,18).
#[derive(Debug, Clone, Args)]
pub struct MissionArgs {
    /// Start position X,Y in metres.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    pub start: Option<[f64; 2]>,
    /// Goal position X,Y in metres.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    pub goal: Option<[f64; 2]>,
}

pub fn parse_kind(s: &str) -> Result<TerrainKind, String> {
    s.parse()
}

pub fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let mut parts = s.split(',').map(str::trim);
    let (Some(x), Some(y), None) = (parts.next(), parts.next(), parts.next()) else {
        return Err(format!("'{s}' is not X,Y"));
    };
    let num = |v: &str| {
        v.parse::<f64>()
            .ok()
            .filter(|n| n.is_finite())
            .ok_or_else(|| format!("'{v}' in '{s}' is not a finite number"))
    };
    Ok([num(x)?, num(y)?])
}

pub fn parse_cost_model(s: &str) -> Result<CostModel, String> {
    CostModel::from_name(s).ok_or_else(|| format!("unknown cost model '{s}' (want proposed or classical)"))
}

/// Loads `--profile` or the built-in profile.
pub fn load_profile(path: Option<&Path>) -> Result<Profile, Box<dyn std::error::Error>> {
    Ok(Profile::load_or_builtin(path)?)
}

/// Label of the map for tables and pictures.
pub fn map_label(args: &MapArgs) -> String {
    match &args.dem {
        Some(path) => path.display().to_string(),
        None => format!(
            "{} terrain, seed {}",
            args.generated.kind.name(),
            args.generated.seed
        ),
    }
}

/// Reads or generates the DEM.
pub fn load_map(args: &MapArgs, profile: &Profile) -> Result<Dem, Box<dyn std::error::Error>> {
    if let Some(path) = &args.dem {
        return Ok(read_dem(path, args.generated.resolution_m, args.band)?);
    }
    terrain::generate(&args.generated.spec(profile))
        .map_err(|e| format!("cannot generate terrain: {e}").into())
}

/// Reads a DEM file by extension, with the file named in any error.
pub fn read_dem(path: &Path, resolution_m: Option<f64>, band: Option<usize>) -> Result<Dem, String> {
    let shown = path.display();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let dem = match ext.as_str() {
        "tif" | "tiff" => {
            let file = File::open(path).map_err(|e| format!("cannot open DEM {shown}: {e}"))?;
            let options = terrain::GeoTiffOptions { resolution_m, band };
            terrain::read_geotiff_with(BufReader::new(file), &options)
        }
        _ => {
            if let Some(n) = band.filter(|&n| n != 1) {
                return Err(format!("DEM {shown}: --band {n} but an ASCII grid has one band"));
            }
            if let Some(r) = resolution_m {
                return Err(format!(
                    "DEM {shown}: --resolution-m {r} does not apply to an ASCII grid (its cellsize is in the file)"
                ));
            }
            let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read DEM {shown}: {e}"))?;
            terrain::read_ascii_grid(&text)
        }
    };
    dem.map_err(|e| format!("DEM {shown}: {e}"))
}

/// The CRS and units a DEM file was read in, for the map line; empty for
/// a generated map.
pub fn reference_note(dem: &Dem) -> String {
    dem.spatial_reference().map_or_else(String::new, |r| {
        format!(
            "; CRS {}, horizontal unit {}, elevations in {}",
            r.crs, r.horizontal_unit, r.vertical_unit
        )
    })
}

/// Snaps a point to its cell and checks that the cell is on the map and
/// has data (`plan::check_on_data`).
pub fn mission_cell(dem: &Dem, point_m: [f64; 2], which: &'static str) -> Result<Cell, String> {
    let [x, y] = point_m;
    // Rounded to a micrometre so that 199 * 0.1 prints as 19.9.
    let extent = |n: usize| ((n - 1) as f64 * dem.resolution_m() * 1e6).round() / 1e6;
    let cell = dem.nearest_cell(x, y).map(Cell::from).ok_or_else(|| {
        format!(
            "{which} ({x}, {y}) m is outside the map (x 0..{}, y 0..{} m)",
            extent(dem.cols()),
            extent(dem.rows())
        )
    })?;
    check_on_data(dem, which, cell).map_err(|e| end_message(&e, point_m))?;
    Ok(cell)
}

/// The library's refusal of a start or goal cell, with the point it was
/// snapped from.
fn end_message(e: &PlanError, [x, y]: [f64; 2]) -> String {
    match e {
        PlanError::NoData { which, cell } => format!("{which} ({x}, {y}) m is on a no-data cell {cell}"),
        PlanError::Untraversable { which, cell } => {
            let way = if *which == "goal" { "into" } else { "out of" };
            format!(
                "{which} ({x}, {y}) m is on an untraversable cell {cell}: no move {way} it is within the pose limits"
            )
        }
        other => other.to_string(),
    }
}

/// One cost model planned for a mission, with its wall time.
#[derive(Debug)]
pub struct MissionPlan {
    pub outcome: Result<PlanReport, PlanError>,
    /// Edge costs and search, milliseconds.
    pub plan_ms: f64,
}

/// Snaps start and goal to cells, plans with `plan_on_dem` and evaluates
/// the path. Start or goal off the map, on no data or on an untraversable
/// cell is an error; "no path" between usable ends is an outcome.
pub fn plan_mission(
    dem: &Dem,
    traversability: &Traversability,
    model: CostModel,
    start_m: [f64; 2],
    goal_m: [f64; 2],
) -> Result<MissionPlan, String> {
    let start = mission_cell(dem, start_m, "start")?;
    let goal = mission_cell(dem, goal_m, "goal")?;
    let clock = Instant::now();
    let outcome = plan_on_dem(dem, traversability, model, start, goal);
    let plan_ms = clock.elapsed().as_secs_f64() * 1e3;
    if let Err(e @ PlanError::Untraversable { which, .. }) = &outcome {
        let point = if *which == "goal" { goal_m } else { start_m };
        return Err(end_message(e, point));
    }
    Ok(MissionPlan { outcome, plan_ms })
}

/// The profile's traversability with `--ws` and `--risk-std` applied,
/// each checked against the profile's own range for it.
pub fn traversability_with(
    profile: &Profile,
    ws: Option<f64>,
    risk_std: Option<f64>,
) -> Result<Traversability, String> {
    let mut t = profile.traversability.clone();
    if let Some(w) = ws {
        t.set_w_slip(w).map_err(|e| format!("--ws {}", e.reason()))?;
    }
    if let Some(k) = risk_std {
        t.set_risk_std(k)
            .map_err(|e| format!("--risk-std {}", e.reason()))?;
    }
    Ok(t)
}

/// Start and goal of the mission, profile defaults filled in.
pub fn mission(args: &MissionArgs, profile: &Profile) -> ([f64; 2], [f64; 2]) {
    (
        args.start.unwrap_or(profile.map.start_m),
        args.goal.unwrap_or(profile.map.goal_m),
    )
}

/// The `plan --json` object of a mission's plan, found or not.
pub fn plan_json(dem: &Dem, plan: &MissionPlan) -> Value {
    let Ok(report) = &plan.outcome else {
        let expansions = match plan.outcome {
            Err(PlanError::NoPath { expansions }) => expansions,
            _ => 0,
        };
        return json!({
            "found": false,
            "cost": null,
            "length_m": null,
            "path": [],
            "cells": [],
            "slip": null,
            "max_roll_deg": null,
            "max_pitch_deg": null,
            "expansions": expansions,
            "plan_ms": plan.plan_ms,
        });
    };
    let res = dem.resolution_m();
    let path: Vec<[f64; 2]> = report
        .path
        .cells
        .iter()
        .map(|c| [c.col as f64 * res, c.row as f64 * res])
        .collect();
    let cells: Vec<[usize; 2]> = report.path.cells.iter().map(|c| [c.row, c.col]).collect();
    let e = &report.evaluation;
    json!({
        "found": true,
        "cost": report.path.cost,
        "length_m": e.length_m,
        "path": path,
        "cells": cells,
        "slip": { "mean": e.slip.mean, "max": e.slip.max, "std": e.slip.std },
        "max_roll_deg": e.max_roll_rad.to_degrees(),
        "max_pitch_deg": e.max_pitch_rad.to_degrees(),
        "expansions": report.path.expansions,
        "plan_ms": plan.plan_ms,
        "origin_m": dem.origin_m(),
    })
}

/// Writes compact JSON and a newline to a file, naming it in any error.
pub fn write_json(path: &Path, value: &Value) -> Result<(), String> {
    let text = serde_json::to_string(value).map_err(|e| format!("cannot encode JSON: {e}"))?;
    write_text(path, &(text + "\n"))
}

/// Writes a text file, naming it in any error.
pub fn write_text(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
