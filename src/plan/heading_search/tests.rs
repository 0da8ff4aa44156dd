use super::*;
use crate::plan::grid::OFFSETS;
use crate::plan::heading::path_cost;

/// Edge costs of a `rows x cols` grid, `cell * 8 + dir`: a move within
/// the grid costs its length times `factor()`, or is missing where that
/// gives `None`; a move off the grid is missing.
fn grid_costs(rows: usize, cols: usize, mut factor: impl FnMut() -> Option<f64>) -> Vec<f32> {
    let mut costs = vec![f32::INFINITY; rows * cols * DIRECTIONS];
    for cell in 0..rows * cols {
        for dir in 0..DIRECTIONS {
            let (r, c) = ((cell / cols) as isize, (cell % cols) as isize);
            let (dr, dc) = OFFSETS[dir];
            let (nr, nc) = (r + dr, c + dc);
            if nr < 0 || nc < 0 || nr >= rows as isize || nc >= cols as isize {
                continue;
            }
            let Some(factor) = factor() else {
                continue;
            };
            let length = if dir % 2 == 0 {
                1.0
            } else {
                std::f64::consts::SQRT_2
            };
            costs[cell * DIRECTIONS + dir] = (length * factor) as f32;
        }
    }
    costs
}

/// A random grid of edge costs: each move costs its length times a factor
/// in [1, 4), some moves are missing.
fn random_costs(rows: usize, cols: usize, seed: u64) -> Vec<f32> {
    let mut rng = crate::rng::SplitMix64::new(seed);
    grid_costs(rows, cols, || {
        (rng.next_f64() >= 0.1).then(|| 1.0 + 3.0 * rng.next_f64())
    })
}

/// Every move costs its length.
fn uniform_costs(rows: usize, cols: usize) -> Vec<f32> {
    grid_costs(rows, cols, || Some(1.0))
}

fn edge_of(costs: &[f32], cols: usize) -> impl Fn(usize, usize) -> Option<(usize, f32)> + Copy + '_ {
    move |cell, dir| {
        let c = costs[cell * DIRECTIONS + dir];
        c.is_finite().then(|| {
            let (dr, dc) = OFFSETS[dir];
            ((cell as isize + dr * cols as isize + dc) as usize, c)
        })
    }
}

/// Dijkstra over (cell, heading) in f64, by brute force: the optimum.
fn oracle(
    costs: &[f32],
    cols: usize,
    start: usize,
    heading: Option<f64>,
    goal: usize,
    turn: &TurnCost,
) -> Option<f64> {
    if start == goal {
        return Some(0.0);
    }
    let n = costs.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    let edge = edge_of(costs, cols);
    for dir in 0..DIRECTIONS {
        if let Some((t, c)) = edge(start, dir) {
            let s = t * DIRECTIONS + dir;
            dist[s] = dist[s].min(f64::from(turn.from_heading(heading, dir)) + f64::from(c));
        }
    }
    for _ in 0..n {
        let Some(s) = (0..n)
            .filter(|&s| !done[s] && dist[s].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        else {
            break;
        };
        done[s] = true;
        let (cell, arrived) = (s / DIRECTIONS, s % DIRECTIONS);
        if cell == goal {
            return Some(dist[s]);
        }
        for dir in 0..DIRECTIONS {
            if let Some((t, c)) = edge(cell, dir) {
                if t == start {
                    continue;
                }
                let next = dist[s] + f64::from(turn.between(arrived, dir)) + f64::from(c);
                let u = t * DIRECTIONS + dir;
                if next < dist[u] {
                    dist[u] = next;
                }
            }
        }
    }
    None
}

#[test]
fn the_search_finds_the_optimum_over_cells_and_headings_and_a_path_of_that_cost() {
    let (rows, cols) = (9, 11);
    let mut search = HeadingSearch::new(rows, cols);
    let mut found = 0;
    for seed in 0..40u64 {
        let costs = random_costs(rows, cols, seed);
        let turn = TurnCost::new(0.3 * (seed % 4) as f64);
        let start = (seed as usize * 7) % (rows * cols);
        let goal = (seed as usize * 31 + 5) % (rows * cols);
        let heading = (seed % 3 != 0).then_some(seed as f64 * 0.7 - 3.0);
        let want = oracle(&costs, cols, start, heading, goal, &turn);
        // The weakest admissible heuristic (0) and a strong one (the grid
        // optimum without turns would be one; 0.9 of the straight line is
        // admissible here since every move costs at least its length).
        for strong in [false, true] {
            let (gr, gc) = ((goal / cols) as f64, (goal % cols) as f64);
            let h = |cell: usize| {
                Remaining::bound(if strong {
                    let (r, c) = ((cell / cols) as f64, (cell % cols) as f64);
                    (0.9 * ((r - gr).powi(2) + (c - gc).powi(2)).sqrt()) as f32
                } else {
                    0.0
                })
            };
            let end = search.search(start, heading, goal, &turn, edge_of(&costs, cols), h, 0);
            match (end, want) {
                (HeadingEnd::Found { cost, .. }, Some(want)) => {
                    assert!(
                        (f64::from(cost) - want).abs() <= 1e-4 * want.max(1.0),
                        "seed {seed}: {cost} vs {want}"
                    );
                    let mut path = vec![0u32; rows * cols * DIRECTIONS];
                    let len = search.path_into(&mut path).unwrap();
                    assert_eq!(path[0] as usize, start);
                    assert_eq!(path[len - 1] as usize, goal);
                    let priced = path_cost(&path[..len], cols, Some((&turn, heading)), |c, d| {
                        costs[c * DIRECTIONS + d]
                    });
                    assert!(
                        (priced - want).abs() <= 1e-4 * want.max(1.0),
                        "seed {seed}: path {priced} vs {want}"
                    );
                    found += 1;
                }
                (HeadingEnd::NoPath { .. }, None) => {}
                (end, want) => panic!("seed {seed}: {end:?} against {want:?}"),
            }
        }
    }
    assert!(found > 40, "{found} of 80 searches found a path");
}

#[test]
fn turns_are_priced_so_the_straighter_of_two_equal_paths_wins() {
    // Every move costs its length: east four cells is as long as any
    // monotone staircase of the same moves, but only the straight one
    // does not turn.
    let (rows, cols) = (3, 8);
    let costs = uniform_costs(rows, cols);
    let edge = edge_of(&costs, cols);
    let mut search = HeadingSearch::new(rows, cols);
    let turn = TurnCost::new(0.1);
    let (start, goal) = (cols + 1, cols + 6);
    let end = search.search(start, Some(0.0), goal, &turn, edge, |_| Remaining::bound(0.0), 0);
    assert!(
        matches!(end, HeadingEnd::Found { cost, .. } if (cost - 5.0).abs() < 1e-5),
        "{end:?}"
    );
    let mut path = [0u32; 24];
    let len = search.path_into(&mut path).unwrap();
    assert_eq!(&path[..len], &[9, 10, 11, 12, 13, 14]);
}

#[test]
fn a_full_open_list_or_the_expansion_limit_ends_exhausted_not_wrong() {
    let (rows, cols) = (12, 12);
    let costs = random_costs(rows, cols, 7);
    let mut search = HeadingSearch::new(rows, cols);
    let turn = TurnCost::new(0.2);
    let end = search.search(
        0,
        None,
        rows * cols - 1,
        &turn,
        edge_of(&costs, cols),
        |_| Remaining::bound(0.0),
        5,
    );
    assert_eq!(end, HeadingEnd::Exhausted { expansions: 5 });
    assert_eq!(search.path_into(&mut [0u32; 144]), Err(0));
    // The same search without a limit finds the goal, and the buffers did
    // not grow.
    let bytes = search.reserved_bytes();
    let end = search.search(
        0,
        None,
        rows * cols - 1,
        &turn,
        edge_of(&costs, cols),
        |_| Remaining::bound(0.0),
        0,
    );
    assert!(matches!(end, HeadingEnd::Found { .. }), "{end:?}");
    assert_eq!(search.reserved_bytes(), bytes);
    assert_eq!(
        bytes as u64,
        HeadingSearch::BYTES_PER_CELL * (rows * cols) as u64 + HeadingSearch::FIXED_BYTES
    );
    // A path that does not fit its buffer is refused with the capacity.
    assert_eq!(search.path_into(&mut [0u32; 2]), Err(2));
}

#[test]
fn a_search_around_the_rover_stays_in_its_frame_and_ends_where_told() {
    let (rows, cols) = (30, 30);
    let costs = uniform_costs(rows, cols);
    let edge = edge_of(&costs, cols);
    let turn = TurnCost::new(0.1).within(3);
    let mut near = HeadingSearch::around(rows, cols, 3);
    assert_eq!(HeadingSearch::frame_for(rows, cols, 3), (9, 9));
    assert_eq!(
        near.reserved_bytes() as u64,
        HeadingSearch::bytes_for(rows, cols, 3)
    );
    assert!(HeadingSearch::bytes_for(rows, cols, 3) < HeadingSearch::bytes_for(rows, cols, 0));
    let start = 15 * cols + 15;
    // A goal inside the frame: the same answer as the whole-map search.
    let goal = 17 * cols + 17;
    let mut whole = HeadingSearch::new(rows, cols);
    let a = near.search(start, Some(0.0), goal, &turn, edge, |_| Remaining::bound(0.0), 0);
    let b = whole.search(start, Some(0.0), goal, &turn, edge, |_| Remaining::bound(0.0), 0);
    assert_eq!(a, b);
    // A goal beyond it, with no end cell: no path inside the frame.
    let far = 2 * cols + 2;
    let end = near.search(start, Some(0.0), far, &turn, edge, |_| Remaining::bound(0.0), 0);
    assert!(matches!(end, HeadingEnd::NoPath { .. }), "{end:?}");
    // The same goal, the cells beyond the horizon marked as ends with
    // their straight-line distance: the search ends at one of them, just
    // past the horizon, and the path to it stays in the frame.
    let (gr, gc) = (2.0f64, 2.0f64);
    let remaining = |cell: usize| {
        let (r, c) = ((cell / cols) as f64, (cell % cols) as f64);
        let chebyshev = (r - 15.0).abs().max((c - 15.0).abs());
        let octile = {
            let (dr, dc) = ((r - gr).abs(), (c - gc).abs());
            dr.max(dc) + (std::f64::consts::SQRT_2 - 1.0) * dr.min(dc)
        };
        Remaining {
            bound: octile as f32,
            end: chebyshev > 3.0,
        }
    };
    let HeadingEnd::Found { end_cell, cost, .. } =
        near.search(start, Some(0.0), far, &turn, edge, remaining, 0)
    else {
        panic!("no end reached");
    };
    let (er, ec) = (end_cell / cols, end_cell % cols);
    assert_eq!(er.abs_diff(15).max(ec.abs_diff(15)), 4, "ended at ({er}, {ec})");
    assert!(cost >= 13.0 * std::f32::consts::SQRT_2 * 0.999);
    let mut path = [0u32; 900];
    let len = near.path_into(&mut path).unwrap();
    assert_eq!(path[len - 1] as usize, end_cell);
    assert!(path[..len].iter().all(|&c| {
        let (r, c) = (c as usize / cols, c as usize % cols);
        r.abs_diff(15) <= 4 && c.abs_diff(15) <= 4
    }));
}

/// The open list's entry orders as the comparison it replaced: the smaller
/// `f` (`total_cmp`) first, then the larger `g`, then the smaller state,
/// with `g` given back bit for bit. Values include both zeros and ties.
#[test]
fn open_entries_order_as_f_then_deeper_g_then_state() {
    use open::Open;
    use std::cmp::Ordering;
    let reference = |a: (f32, f32, u32), b: (f32, f32, u32)| {
        // Greater is popped first, as in a max-heap.
        b.0.total_cmp(&a.0)
            .then_with(|| a.1.total_cmp(&b.1))
            .then_with(|| b.2.cmp(&a.2))
    };
    let values = [0.0f32, -0.0, 1.0, 1.5, 2.25, 1e-30, 7.0e6, f32::MAX];
    let mut entries = Vec::new();
    for &f in &values {
        for &g in &values {
            for state in [0u32, 3, u32::MAX] {
                entries.push((f, g, state));
            }
        }
    }
    let mut tested = 0;
    for &a in &entries {
        let ea = Open::new(a.0, a.1, a.2);
        assert_eq!(ea.g().to_bits(), a.1.to_bits());
        for &b in &entries {
            let eb = Open::new(b.0, b.1, b.2);
            assert_eq!(ea.cmp(&eb), reference(a, b), "{a:?} against {b:?}");
            tested += usize::from(ea.cmp(&eb) != Ordering::Equal);
        }
    }
    assert!(tested > entries.len() * (entries.len() - 2));
}
