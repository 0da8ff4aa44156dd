//! `slipnav plan` and `slipnav compare`: one or both cost models on one map.

use super::CliResult;
use super::common::{
    MapArgs, MissionArgs, load_map, load_profile, map_label, mission, mission_cell, no_path_json,
    parse_cost_model, plan_json, write_json,
};
use super::picture;
use clap::Args;
use serde_json::{Value, json};
use slipnav::config::{MAX_RISK_STD, Profile};
use slipnav::model::{CostModel, Traversability};
use slipnav::plan::{AStar, EdgeCosts, PlanError, PlanReport, evaluate_path};
use slipnav::terrain::Dem;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Cost model to minimise.
    #[arg(long, value_name = "MODEL", default_value = "proposed", value_parser = parse_cost_model)]
    pub cost: CostModel,
    /// Slip weight W_s of the proposed cost (profile default 0.5).
    #[arg(long, value_name = "W")]
    pub ws: Option<f64>,
    /// Risk weight kappa: the slip term becomes s_mean + kappa * s_std (profile default 0).
    #[arg(long, value_name = "K")]
    pub risk_std: Option<f64>,
    /// Write the plan as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Slip weight W_s of the proposed cost (profile default 0.5).
    #[arg(long, value_name = "W")]
    pub ws: Option<f64>,
    /// Risk weight kappa: the slip term becomes s_mean + kappa * s_std (profile default 0).
    #[arg(long, value_name = "K")]
    pub risk_std: Option<f64>,
    /// Draw terrain, both paths and the expected slip along them (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Write both plans and the reduction as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// One cost model planned on one map, with its timings.
#[derive(Debug)]
pub struct ModelRun {
    pub model: CostModel,
    pub outcome: Result<PlanReport, PlanError>,
    pub costs_ms: f64,
    pub search_ms: f64,
}

impl ModelRun {
    pub fn json(&self, dem: &Dem) -> Value {
        match &self.outcome {
            Ok(report) => plan_json(dem, report, self.search_ms),
            Err(PlanError::NoPath { expansions }) => no_path_json(*expansions, self.search_ms),
            Err(_) => no_path_json(0, self.search_ms),
        }
    }
}

/// Applies `--ws` and `--risk-std` to the profile's traversability.
pub fn with_ws(profile: &Profile, ws: Option<f64>, risk_std: Option<f64>) -> Result<Traversability, String> {
    let mut t = profile.traversability.clone();
    if let Some(w) = ws {
        if !(0.0..=1.0).contains(&w) {
            return Err(format!("--ws must be in [0, 1], got {w}"));
        }
        t.cost.w_slip = w;
    }
    if let Some(k) = risk_std {
        if !(0.0..=MAX_RISK_STD).contains(&k) {
            return Err(format!("--risk-std must be in [0, {MAX_RISK_STD}], got {k}"));
        }
        t.cost.risk_std = k;
    }
    Ok(t)
}

/// Builds the costs, checks start and goal, searches and evaluates.
pub fn run_model(
    dem: &Dem,
    traversability: &Traversability,
    model: CostModel,
    start_m: [f64; 2],
    goal_m: [f64; 2],
) -> Result<ModelRun, String> {
    let clock = Instant::now();
    let costs = EdgeCosts::build(dem, traversability, model, None);
    let costs_ms = clock.elapsed().as_secs_f64() * 1e3;
    let start = mission_cell(dem, &costs, start_m, "start")?;
    let goal = mission_cell(dem, &costs, goal_m, "goal")?;
    let mut search = AStar::new(dem.cell_count());
    let clock = Instant::now();
    let found = search.search(&costs, start, goal, traversability.cost.w_distance);
    let search_ms = clock.elapsed().as_secs_f64() * 1e3;
    let outcome = found.map(|path| PlanReport {
        evaluation: evaluate_path(dem, traversability, &costs, &path.cells),
        path,
    });
    Ok(ModelRun {
        model,
        outcome,
        costs_ms,
        search_ms,
    })
}

fn describe(dem: &Dem, label: &str) -> String {
    let [x, y] = dem.origin_m();
    let origin = if x == 0.0 && y == 0.0 {
        String::new()
    } else {
        format!(", cell (0, 0) centred at map origin ({x}, {y}) m")
    };
    format!(
        "{label}: {} x {} cells at {} m{origin}",
        dem.rows(),
        dem.cols(),
        dem.resolution_m()
    )
}

fn print_run(run: &ModelRun) {
    match &run.outcome {
        Ok(r) => {
            let e = &r.evaluation;
            println!(
                "found: yes  length {:.2} m  cost {:.4}  expansions {}  search {:.1} ms (edge costs {:.1} ms)",
                e.length_m, r.path.cost, r.path.expansions, run.search_ms, run.costs_ms
            );
            println!(
                "expected slip: mean {:.4}  max {:.4}  std {:.4}",
                e.slip.mean, e.slip.max, e.slip.std
            );
            println!(
                "max |roll| {:.2} deg  max |pitch| {:.2} deg",
                e.max_roll_rad.to_degrees(),
                e.max_pitch_rad.to_degrees()
            );
        }
        Err(e) => println!("found: no ({e})"),
    }
}

pub fn run_plan(args: &PlanArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let traversability = with_ws(&profile, args.ws, args.risk_std)?;
    let dem = load_map(&args.map, &profile)?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let run = run_model(&dem, &traversability, args.cost, start_m, goal_m)?;
    println!("{}", describe(&dem, &map_label(&args.map)));
    println!(
        "{} cost (W_s {}, risk-std {}), start ({}, {}) m -> goal ({}, {}) m",
        args.cost.name(),
        traversability.cost.w_slip,
        traversability.cost.risk_std,
        start_m[0],
        start_m[1],
        goal_m[0],
        goal_m[1]
    );
    print_run(&run);
    if let Some(path) = &args.json {
        write_json(path, &run.json(&dem))?;
    }
    match run.outcome {
        Ok(_) => Ok(()),
        Err(e) => Err(e.into()),
    }
}

/// Both cost models on one map: the table, the optional picture and JSON.
pub struct Comparison {
    pub dem: Dem,
    pub label: String,
    pub proposed: ModelRun,
    pub classical: ModelRun,
}

impl Comparison {
    /// Reduction of mean expected slip (MODEL.md section 5), if both found paths.
    pub fn reduction(&self) -> Option<f64> {
        let (Ok(p), Ok(c)) = (&self.proposed.outcome, &self.classical.outcome) else {
            return None;
        };
        let classical = c.evaluation.slip.mean;
        (classical > 0.0).then(|| 1.0 - p.evaluation.slip.mean / classical)
    }

    pub fn json(&self) -> Value {
        json!({
            "proposed": self.proposed.json(&self.dem),
            "classical": self.classical.json(&self.dem),
            "reduction": self.reduction(),
        })
    }

    pub fn print_table(&self) {
        println!("{}", describe(&self.dem, &self.label));
        let row = |name: &str, f: &dyn Fn(&PlanReport) -> String| {
            let cell = |run: &ModelRun| run.outcome.as_ref().map_or_else(|_| "no path".to_string(), f);
            println!(
                "{name:<22}{:>12}{:>12}",
                cell(&self.proposed),
                cell(&self.classical)
            );
        };
        println!("{:<22}{:>12}{:>12}", "", "proposed", "classical");
        row("length [m]", &|r| format!("{:.2}", r.evaluation.length_m));
        row("cost", &|r| format!("{:.4}", r.path.cost));
        row("expected slip mean", &|r| {
            format!("{:.4}", r.evaluation.slip.mean)
        });
        row("expected slip max", &|r| format!("{:.4}", r.evaluation.slip.max));
        row("expected slip std", &|r| format!("{:.4}", r.evaluation.slip.std));
        row("max |roll| [deg]", &|r| {
            format!("{:.2}", r.evaluation.max_roll_rad.to_degrees())
        });
        row("max |pitch| [deg]", &|r| {
            format!("{:.2}", r.evaluation.max_pitch_rad.to_degrees())
        });
        row("expansions", &|r| r.path.expansions.to_string());
        match self.reduction() {
            Some(r) => println!(
                "reduction of mean expected slip: {:.1}% (paper: 66% single crater, 58% rough)",
                r * 100.0
            ),
            None => println!("reduction of mean expected slip: n/a (a model found no path)"),
        }
    }
}

/// Plans both cost models on the map `args` names.
pub fn compare(
    map: &MapArgs,
    mission_args: &MissionArgs,
    ws: Option<f64>,
    profile: &Profile,
) -> Result<Comparison, Box<dyn std::error::Error>> {
    compare_with_risk(map, mission_args, (ws, None), profile)
}

/// [`compare`] with `--ws` and `--risk-std` overrides.
pub fn compare_with_risk(
    map: &MapArgs,
    mission_args: &MissionArgs,
    (ws, risk_std): (Option<f64>, Option<f64>),
    profile: &Profile,
) -> Result<Comparison, Box<dyn std::error::Error>> {
    let traversability = with_ws(profile, ws, risk_std)?;
    let dem = load_map(map, profile)?;
    let (start_m, goal_m) = mission(mission_args, profile);
    let proposed = run_model(&dem, &traversability, CostModel::Proposed, start_m, goal_m)?;
    let classical = run_model(&dem, &traversability, CostModel::Classical, start_m, goal_m)?;
    Ok(Comparison {
        dem,
        label: map_label(map),
        proposed,
        classical,
    })
}

pub fn run_compare(args: &CompareArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let comparison = compare_with_risk(&args.map, &args.mission, (args.ws, args.risk_std), &profile)?;
    comparison.print_table();
    if let Some(path) = &args.json {
        write_json(path, &comparison.json())?;
    }
    if let Some(path) = &args.svg {
        picture::draw_comparison(path, &comparison)?;
        println!("picture: {}", path.display());
    }
    Ok(())
}
