//! From-scratch plan time: slipnav's A* next to the `pathfinding` crate's
//! `astar` on the same edge costs and heuristic, in the same run.
//!
//! `cargo bench --bench plan [-- --sizes 256,512,1024 --reps 5]`
//!
//! Both searches read one prebuilt `EdgeCosts` table, so the figures
//! compare search alone; the table's build time is printed beside them.

use slipnav::bench::baseline::pathfinding_astar;
use slipnav::bench::measure::nearest_rank;
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::{AStar, EdgeCosts};
use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
use std::time::Instant;

/// The nearest-rank percentile every slipnav figure uses (`reps >= 1`).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    nearest_rank(sorted, q).unwrap_or(f64::NAN)
}

fn parse_list(args: &[String], flag: &str, default: &[usize]) -> Vec<usize> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sizes = parse_list(&args, "--sizes", &[256, 512, 1024]);
    let reps = parse_list(&args, "--reps", &[5])
        .first()
        .copied()
        .unwrap_or(5)
        .max(1);
    let Ok(profile) = Profile::builtin() else {
        eprintln!("built-in profile does not load");
        std::process::exit(1);
    };
    let t = &profile.traversability;
    let res = 0.1;
    println!(
        "from-scratch plan, rough terrain at {res} m, proposed cost, {reps} runs each (nearest-rank p50 / p90 / max ms)"
    );
    println!(
        "{:>6} {:>10} {:>26} {:>26} {:>9} {:>10} {:>12}",
        "size", "costs ms", "slipnav A*", "pathfinding::astar", "speedup", "expanded", "cost equal"
    );
    for &n in &sizes {
        // A path from near one corner to near the other, first seed that has one.
        let margin = 10usize.min(n / 4);
        let (start, goal) = ((margin, margin), (n - 1 - margin, n - 1 - margin));
        let mut chosen = None;
        for seed in 1..=20u64 {
            let spec = TerrainSpec {
                kind: TerrainKind::Rough,
                seed,
                size_m: n as f64 * res,
                resolution_m: res,
            };
            let Ok(dem) = generate(&spec) else { continue };
            let clock = Instant::now();
            let costs = EdgeCosts::build(&dem, t, CostModel::Proposed, None);
            let build_ms = clock.elapsed().as_secs_f64() * 1e3;
            if AStar::new(dem.cell_count()).search(&costs, start, goal).is_ok() {
                chosen = Some((costs, build_ms, dem.cell_count()));
                break;
            }
        }
        let Some((costs, build_ms, cells)) = chosen else {
            println!("{n:>6} no seed in 1..=20 has a path; skipped");
            continue;
        };
        let mut ours = Vec::with_capacity(reps);
        let mut theirs = Vec::with_capacity(reps);
        let mut search = AStar::new(cells);
        let mut expanded = 0;
        let mut equal = true;
        for _ in 0..reps {
            let clock = Instant::now();
            let a = search.search(&costs, start, goal);
            ours.push(clock.elapsed().as_secs_f64() * 1e3);
            let clock = Instant::now();
            let (b, _) = pathfinding_astar(&costs, start, goal);
            theirs.push(clock.elapsed().as_secs_f64() * 1e3);
            if let (Ok(a), Some((_, b))) = (&a, &b) {
                expanded = a.expansions;
                equal &= (a.cost - b).abs() <= 1e-9 * b.max(1.0);
            } else {
                equal = false;
            }
        }
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        let fmt = |v: &[f64]| {
            format!(
                "{:.1} / {:.1} / {:.1}",
                percentile(v, 0.5),
                percentile(v, 0.9),
                percentile(v, 1.0)
            )
        };
        println!(
            "{n:>6} {build_ms:>10.0} {:>26} {:>26} {:>8.2}x {expanded:>10} {:>12}",
            fmt(&ours),
            fmt(&theirs),
            percentile(&theirs, 0.5) / percentile(&ours, 0.5),
            if equal { "yes" } else { "NO" }
        );
    }
}
