use super::*;
use crate::plan::grid::step_length_m;

fn uniform(rows: usize, cols: usize) -> EdgeCosts {
    let mut costs = Vec::with_capacity(rows * cols * DIRECTIONS);
    for cell in 0..rows * cols {
        for dir in 0..DIRECTIONS {
            let inside = crate::plan::grid::neighbour(rows, cols, cell / cols, cell % cols, dir).is_some();
            costs.push(if inside {
                (0.2 * step_length_m(dir, 1.0)) as f32
            } else {
                f32::INFINITY
            });
        }
    }
    EdgeCosts::from_raw(rows, cols, 1.0, 0.2, costs).unwrap()
}

#[test]
fn on_uniform_costs_the_path_is_the_octile_shortest() {
    let costs = uniform(6, 9);
    let mut a = AStar::new(54);
    let p = a.search(&costs, Cell::new(0, 0), Cell::new(3, 8)).unwrap();
    let octile = 0.2 * (3.0 * std::f64::consts::SQRT_2 + 5.0);
    assert!((p.cost - octile).abs() < 1e-5, "{}", p.cost);
    assert_eq!(p.cells.first(), Some(&Cell::new(0, 0)));
    assert_eq!(p.cells.last(), Some(&Cell::new(3, 8)));
    assert_eq!(p.cells.len(), 9);
}

#[test]
fn a_wall_without_a_gap_means_no_path() {
    let mut raw = uniform(5, 5).as_slice().to_vec();
    // Remove every edge into or out of column 2.
    for cell in 0..25 {
        for dir in 0..DIRECTIONS {
            let (r, c) = (cell / 5, cell % 5);
            let to = crate::plan::grid::neighbour(5, 5, r, c, dir);
            if c == 2 || to.is_some_and(|t| t.1 == 2) {
                raw[cell * DIRECTIONS + dir] = f32::INFINITY;
            }
        }
    }
    let costs = EdgeCosts::from_raw(5, 5, 1.0, 0.2, raw).unwrap();
    let mut a = AStar::new(25);
    assert!(matches!(
        a.search(&costs, Cell::new(0, 0), Cell::new(4, 4)),
        Err(PlanError::NoPath { .. })
    ));
    // The state is reusable after a failed search.
    let p = a
        .search(&uniform(5, 5), Cell::new(0, 0), Cell::new(4, 4))
        .unwrap();
    assert_eq!(p.cells.len(), 5);
}

#[test]
fn start_and_goal_outside_the_map_are_refused() {
    let costs = uniform(3, 3);
    let mut a = AStar::new(9);
    assert!(matches!(
        a.search(&costs, Cell::new(3, 0), Cell::new(0, 0)),
        Err(PlanError::OutsideMap(OutsideMap { which: "start", .. }))
    ));
    assert!(matches!(
        a.search(&costs, Cell::new(0, 0), Cell::new(0, 7)),
        Err(PlanError::OutsideMap(OutsideMap { which: "goal", .. }))
    ));
    assert!(matches!(
        AStar::new(4).search(&costs, Cell::new(0, 0), Cell::new(1, 1)),
        Err(PlanError::MapTooLarge { .. })
    ));
}

#[test]
fn start_equal_to_goal_is_a_one_cell_path() {
    let p = AStar::new(9)
        .search(&uniform(3, 3), Cell::new(1, 1), Cell::new(1, 1))
        .unwrap();
    assert_eq!(p.cells, vec![Cell::new(1, 1)]);
    assert_eq!(p.cost, 0.0);
}
