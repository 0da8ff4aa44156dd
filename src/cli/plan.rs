//! `slipnav plan` and `slipnav compare`: one or both cost models on one map.

use super::CliResult;
use super::common::{
    MapArgs, MissionArgs, MissionPlan, load_map, load_profile, map_label, mission, outln, parse_cost_model,
    plan_json, plan_mission, traversability_with, write_json,
};
use super::picture;
use clap::Args;
use serde_json::json;
use slipnav::model::CostModel;
use slipnav::plan::PlanReport;
use slipnav::plan::compare::Comparison;
use slipnav::terrain::Dem;
use std::path::{Path, PathBuf};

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

fn describe(dem: &Dem, label: &str) -> String {
    let [x, y] = dem.origin_m();
    let origin = if x == 0.0 && y == 0.0 {
        String::new()
    } else {
        format!(", cell (0, 0) centred at map origin ({x}, {y}) m")
    };
    format!(
        "{label}: {} x {} cells at {} m{origin}{}",
        dem.rows(),
        dem.cols(),
        dem.resolution_m(),
        super::common::reference_note(dem)
    )
}

fn print_plan(plan: &MissionPlan) -> CliResult {
    match &plan.outcome {
        Ok(r) => {
            let e = &r.evaluation;
            outln!(
                "found: yes  length {:.2} m  cost {:.4}  expansions {}  plan {:.1} ms (edge costs and search)",
                e.length_m,
                r.path.cost,
                r.path.expansions,
                plan.plan_ms
            );
            outln!(
                "expected slip: mean {:.4}  max {:.4}  std {:.4}",
                e.slip.mean,
                e.slip.max,
                e.slip.std
            );
            outln!(
                "max |roll| {:.2} deg  max |pitch| {:.2} deg",
                e.max_roll_rad.to_degrees(),
                e.max_pitch_rad.to_degrees()
            );
        }
        Err(e) => outln!("found: no ({e})"),
    }
    Ok(())
}

pub fn run_plan(args: &PlanArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let traversability = traversability_with(&profile, args.ws, args.risk_std)?;
    let dem = load_map(&args.map, &profile)?;
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let plan = plan_mission(&dem, &traversability, args.cost, start_m, goal_m)?;
    outln!("{}", describe(&dem, &map_label(&args.map)));
    outln!(
        "{} cost (W_s {}, risk-std {}), start ({}, {}) m -> goal ({}, {}) m",
        args.cost.name(),
        traversability.cost().w_slip,
        traversability.cost().risk_std,
        start_m[0],
        start_m[1],
        goal_m[0],
        goal_m[1]
    );
    print_plan(&plan)?;
    if let Some(path) = &args.json {
        write_json(path, &plan_json(&dem, &plan))?;
    }
    match plan.outcome {
        Ok(_) => Ok(()),
        Err(e) => Err(e.into()),
    }
}

/// A row of the comparison table: its label and how a plan fills it.
type TableRow<'a> = (&'a str, &'a dyn Fn(&PlanReport) -> String);

/// The comparison table: one column per cost model, then the reduction.
fn print_table(dem: &Dem, label: &str, cmp: &Comparison) -> CliResult {
    outln!("{}", describe(dem, label));
    outln!("{:<22}{:>12}{:>12}", "", "proposed", "classical");
    let rows: [TableRow<'_>; 8] = [
        ("length [m]", &|r| format!("{:.2}", r.evaluation.length_m)),
        ("cost", &|r| format!("{:.4}", r.path.cost)),
        ("expected slip mean", &|r| {
            format!("{:.4}", r.evaluation.slip.mean)
        }),
        ("expected slip max", &|r| format!("{:.4}", r.evaluation.slip.max)),
        ("expected slip std", &|r| format!("{:.4}", r.evaluation.slip.std)),
        ("max |roll| [deg]", &|r| {
            format!("{:.2}", r.evaluation.max_roll_rad.to_degrees())
        }),
        ("max |pitch| [deg]", &|r| {
            format!("{:.2}", r.evaluation.max_pitch_rad.to_degrees())
        }),
        ("expansions", &|r| r.path.expansions.to_string()),
    ];
    for (name, cell) in rows {
        let column = |model| {
            cmp.outcome(model)
                .as_ref()
                .map_or_else(|_| "no path".to_string(), cell)
        };
        outln!(
            "{name:<22}{:>12}{:>12}",
            column(CostModel::Proposed),
            column(CostModel::Classical)
        );
    }
    match cmp.reduction() {
        Some(r) => outln!(
            "reduction of mean expected slip: {:.1}% (paper: 66% single crater, 58% rough)",
            r * 100.0
        ),
        None => outln!("reduction of mean expected slip: n/a (a model found no path)"),
    }
    Ok(())
}

pub fn run_compare(args: &CompareArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let traversability = traversability_with(&profile, args.ws, args.risk_std)?;
    let dem = load_map(&args.map, &profile)?;
    let label = map_label(&args.map);
    let (start_m, goal_m) = mission(&args.mission, &profile);
    let proposed = plan_mission(&dem, &traversability, CostModel::Proposed, start_m, goal_m)?;
    let classical = plan_mission(&dem, &traversability, CostModel::Classical, start_m, goal_m)?;
    let mut json = json!({
        "proposed": plan_json(&dem, &proposed),
        "classical": plan_json(&dem, &classical),
    });
    let comparison = Comparison {
        proposed: proposed.outcome,
        classical: classical.outcome,
    };
    print_table(&dem, &label, &comparison)?;
    if let Some(path) = &args.json {
        json["reduction"] = json!(comparison.reduction());
        write_json(path, &json)?;
    }
    if let Some(path) = &args.svg {
        picture::draw_comparison(path, &dem, &label, &comparison)?;
        outln!("picture: {}", path.display());
    }
    Ok(())
}
