use super::*;
use crate::config::Profile;
use crate::model::CostModel;
use crate::plan::{AStar, EdgeCosts, PlanError, check_usable_ends, evaluate_path, plan_on_dem};
use crate::terrain::{TerrainKind, TerrainSpec, generate};

/// Rough terrain of 200 x 200 cells cut to `rows` x `cols`: tiles cut by
/// both edges of the map.
fn rough(rows: usize, cols: usize) -> Dem {
    let spec = TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 3,
        size_m: 20.0,
        resolution_m: 0.1,
    };
    let full = generate(&spec).unwrap();
    let heights = (0..rows * cols)
        .map(|i| full.get(i / cols, i % cols).unwrap())
        .collect();
    Dem::new(rows, cols, 0.1, heights).unwrap()
}

/// A fixed shuffle of `0..n` (a full-period LCG walk), so reads jump between tiles.
fn scattered(n: usize) -> impl Iterator<Item = usize> {
    let mut x = 12_345usize;
    (0..n).map(move |_| {
        x = (x.wrapping_mul(1_103_515_245).wrapping_add(12_345)) % (1 << 31);
        x % n
    })
}

/// Runs `f` for both cost models over the tiles of a 171 x 200 rough map
/// through the smallest budget, beside the map's full table.
fn through_nine_tiles(mut f: impl FnMut(CostModel, &EdgeCosts, &mut TiledEdgeCosts<'_>)) {
    let t = Profile::builtin().unwrap().traversability;
    let dem = rough(171, 200);
    for model in [CostModel::Proposed, CostModel::Classical] {
        let evaluator = EdgeEvaluator::new(&t, model, dem.resolution_m());
        let table = EdgeCosts::build_with(&evaluator, &dem, None);
        let budget = TiledEdgeCosts::MIN_BUDGET_BYTES;
        TiledEdgeCosts::scoped(&dem, &evaluator, None, budget, |tiles| f(model, &table, tiles));
    }
}

/// Asserts that `cost` is the table's for the edge, bit for bit; whether it is finite.
fn table_cost(model: CostModel, table: &EdgeCosts, cell: usize, dir: usize, cost: f32) -> bool {
    assert_eq!(
        cost.to_bits(),
        table.cost(cell, dir).to_bits(),
        "{model:?} cell {cell} dir {dir}"
    );
    cost.is_finite()
}

#[test]
fn tiles_give_the_table_bit_for_bit_in_any_order() {
    through_nine_tiles(|model, table, tiles| {
        let n = table.cell_count();
        let mut finite = 0usize;
        for cell in (0..n).chain(scattered(n).take(1500)) {
            let out = tiles.out_costs(cell);
            for (dir, &cost) in out.iter().enumerate() {
                finite += usize::from(table_cost(model, table, cell, dir, cost));
            }
        }
        assert!(finite > 5 * n, "{model:?}: {finite} finite costs");
        // 3 x 4 tiles through 9 slots in a scattered order: tiles were
        // priced again, and never more held than the budget.
        assert!(tiles.tiles_priced() > 12, "{}", tiles.tiles_priced());
        assert_eq!(tiles.reserved_bytes(), TiledEdgeCosts::MIN_BUDGET_BYTES);
        assert_eq!(tiles.out_costs(n), [f32::INFINITY; DIRECTIONS]);
    });
}

#[test]
fn one_edge_read_alone_is_the_table_and_prices_no_tile() {
    through_nine_tiles(|model, table, tiles| {
        let n = table.cell_count();
        // Some tiles held (the first rows'), most not.
        for cell in 0..64 * table.cols() {
            tiles.out_costs(cell);
        }
        let priced = tiles.tiles_priced();
        let mut finite = 0usize;
        for cell in scattered(n).take(3000).chain(0..n) {
            for dir in 0..DIRECTIONS {
                finite += usize::from(table_cost(model, table, cell, dir, tiles.edge_cost(cell, dir)));
            }
        }
        assert!(finite > 5 * n, "{model:?}: {finite} finite costs");
        assert_eq!(tiles.tiles_priced(), priced);
        assert_eq!(tiles.edge_cost(n, 0), f32::INFINITY);
        assert_eq!(tiles.edge_cost(0, DIRECTIONS), f32::INFINITY);
    });
}

#[test]
fn the_budget_holds_what_it_can_and_never_more() {
    let t = Profile::builtin().unwrap().traversability;
    let dem = rough(200, 200);
    let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
    let tiles_held = |budget: usize| {
        TiledEdgeCosts::scoped(&dem, &evaluator, None, budget, |tiles| {
            for cell in 0..dem.cell_count() {
                tiles.out_costs(cell);
            }
            (tiles.reserved_bytes() / TILE_BYTES, tiles.tiles_priced())
        })
    };
    // 16 tiles read in turn: a budget below nine tiles holds nine, one of
    // ten tiles ten, and a larger one holds all, each priced once.
    for (budget, held) in [(0, 9), (10 * TILE_BYTES + 1, 10)] {
        let (tiles, priced) = tiles_held(budget);
        assert_eq!(tiles, held, "budget {budget}");
        assert!(priced >= 16, "budget {budget}: {priced} tiles priced");
    }
    assert_eq!(tiles_held(TiledEdgeCosts::DEFAULT_BUDGET_BYTES), (16, 16));
}

#[test]
fn a_plan_over_tiles_is_the_plan_over_the_table() {
    let t = Profile::builtin().unwrap().traversability;
    let dem = rough(200, 190);
    let ends = [
        ((2, 2), (195, 185)),
        ((190, 10), (5, 180)),
        ((100, 100), (100, 101)),
        ((0, 0), (199, 189)),
    ];
    for model in [CostModel::Proposed, CostModel::Classical] {
        let table = EdgeCosts::build(&dem, &t, model, None);
        let mut search = AStar::new(dem.cell_count());
        for (start, goal) in ends {
            let tiled = plan_on_dem(&dem, &t, model, start, goal);
            let whole = check_usable_ends(&table, start.into(), goal.into())
                .and_then(|()| search.search(&table, start, goal));
            match (&tiled, whole) {
                (Ok(report), Ok(path)) => {
                    assert_eq!(report.path, path, "{model:?} {start:?} -> {goal:?}");
                    assert_eq!(report.evaluation, evaluate_path(&dem, &t, &table, &path.cells));
                }
                (Err(a), Err(b)) => assert_eq!(*a, b),
                (a, b) => panic!("{model:?} {start:?} -> {goal:?}: tiles {a:?}, table {b:?}"),
            }
        }
    }
    // Through the smallest budget (9 of 12 tiles) the search is the same.
    let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
    let table = EdgeCosts::build_with(&evaluator, &dem, None);
    let mut search = AStar::new(dem.cell_count());
    for (start, goal) in ends {
        let tiled = TiledEdgeCosts::scoped(&dem, &evaluator, None, 0, |tiles| {
            search.search_in(tiles, start, goal)
        });
        assert_eq!(tiled, search.search(&table, start, goal), "{start:?} -> {goal:?}");
    }
    // Ends the table refuses are refused the same way over tiles.
    let mut walled = dem.clone();
    for col in 0..walled.cols() {
        let i = walled.index(100, col);
        walled.elevations_m_mut()[i] = f32::NAN;
    }
    let refused = plan_on_dem(&walled, &t, CostModel::Proposed, (10, 10), (150, 150));
    assert!(matches!(refused, Err(PlanError::NoPath { .. })), "{refused:?}");
}

/// Reads every cell of `dem` through `tiles` and checks it against the table.
fn assert_all_match(tiles: &mut TiledEdgeCosts<'_>, table: &EdgeCosts) {
    for cell in 0..table.cell_count() {
        let expected: Vec<u32> = (0..DIRECTIONS)
            .map(|dir| table.cost(cell, dir).to_bits())
            .collect();
        let got: Vec<u32> = tiles.out_costs(cell).iter().map(|c| c.to_bits()).collect();
        assert_eq!(got, expected, "cell {cell}");
    }
}

#[test]
fn without_a_helper_or_with_one_that_stops_every_tile_is_priced_here() {
    let t = Profile::builtin().unwrap().traversability;
    let dem = rough(150, 200);
    let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
    let table = EdgeCosts::build_with(&evaluator, &dem, None);
    let budget = TiledEdgeCosts::DEFAULT_BUDGET_BYTES;
    // One core: no helper, each of the 3 x 4 tiles priced once.
    let mut alone = TiledEdgeCosts::new(&dem, &evaluator, None, budget, None);
    assert_all_match(&mut alone, &table);
    assert_eq!(alone.tiles_priced(), 12);
    // A helper that takes tiles and stops without pricing them: the
    // search waits for none of them for ever, and prices them itself.
    let (priced, done) = mpsc::channel::<TileJob>();
    drop(priced);
    let jobs = Arc::new(JobQueue::new(MAX_AHEAD));
    let taker = Arc::clone(&jobs);
    std::thread::scope(|scope| {
        scope.spawn(move || while taker.next().is_some() {});
        let mut stopped = TiledEdgeCosts::new(&dem, &evaluator, None, budget, Some(Helper { jobs, done }));
        assert_all_match(&mut stopped, &table);
        assert!(stopped.helper.is_none());
        assert_eq!(stopped.ahead, 0);
        assert!(stopped.reserved_bytes() <= 12 * TILE_BYTES);
        // Dropping the costs closes the queue: the taker ends.
    });
}

#[test]
fn a_tile_the_helper_has_not_started_is_taken_back_and_priced_here() {
    // A helper that never takes a tile but is alive (its sender is held):
    // waiting for a tile would never end, so the reads run on a thread
    // of their own and the test gives them two minutes.
    let (result, reads_ended) = mpsc::channel();
    std::thread::spawn(move || {
        let t = Profile::builtin().unwrap().traversability;
        let dem = rough(150, 200);
        let evaluator = EdgeEvaluator::new(&t, CostModel::Proposed, dem.resolution_m());
        let table = EdgeCosts::build_with(&evaluator, &dem, None);
        let (priced, done) = mpsc::channel::<TileJob>();
        let jobs = Arc::new(JobQueue::new(MAX_AHEAD));
        let budget = TiledEdgeCosts::DEFAULT_BUDGET_BYTES;
        let mut idle = TiledEdgeCosts::new(&dem, &evaluator, None, budget, Some(Helper { jobs, done }));
        assert_all_match(&mut idle, &table);
        let _ = result.send((idle.helper.is_some(), idle.tiles_priced(), idle.ahead));
        drop(priced);
    });
    let got = reads_ended.recv_timeout(std::time::Duration::from_secs(120));
    // Every tile of the 3 x 4 priced here once; the helper still trusted.
    assert_eq!(got.ok(), Some((true, 12, 0)));
}
