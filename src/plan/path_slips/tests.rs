use super::*;
use crate::config::Profile;
use crate::plan::expected_slip_of_path;
use crate::terrain::{TerrainKind, TerrainSpec, generate};

/// The figures' bits.
fn bits((stats, length): (SlipStats, f64)) -> [u64; 5] {
    [stats.mean, stats.std, stats.max, stats.min, length].map(f64::to_bits)
}

/// A rough map, and a path over it with straight runs, diagonal steps,
/// turns back, the map's border (no pose there: steps left out), jumps
/// that are not a neighbour move, and cells left twice.
fn map_and_path() -> (Dem, Traversability, Vec<Cell>) {
    let spec = TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 11,
        size_m: 8.0,
        resolution_m: 0.1,
    };
    let dem = generate(&spec).unwrap();
    let t = Profile::builtin().unwrap().traversability;
    let mut path: Vec<Cell> = (0..70).map(|i| Cell::new(10 + i / 4, 2 + i)).collect();
    path.extend((0..30).map(|i| Cell::new(27 - i / 2, 71 - i)));
    path.push(Cell::new(40, 40));
    path.extend((0..45).map(|i| Cell::new(40 + i, 40)));
    path.extend([
        Cell::new(0, 0),
        Cell::new(0, 1),
        Cell::new(1, 1),
        Cell::new(84, 40),
        Cell::new(85, 40),
    ]);
    (dem, t, path)
}

#[test]
fn kept_steps_give_the_bits_of_a_full_evaluation_plan_after_plan() {
    let (mut dem, t, path) = map_and_path();
    let cols = dem.cols();
    let neighbour_moves = neighbour_steps(path.iter().copied()).count();
    assert!(
        neighbour_moves < path.len() - 2,
        "the path has moves that are not a neighbour's"
    );
    for capacity in [0, 5, 40, 1000] {
        let mut kept = PathSlips::new(capacity, t.rover(), dem.resolution_m());
        let check = |kept: &mut PathSlips, dem: &Dem, cells: &[Cell], what: &str| {
            let got = kept.expected_slip(dem, &t, cells.iter().copied());
            let full = expected_slip_of_path(dem, &t, cells.iter().copied());
            assert_eq!(bits(got), bits(full), "{what}, capacity {capacity}");
        };
        check(&mut kept, &dem, &path, "first plan");
        assert_eq!(
            kept.computed_last(),
            neighbour_moves,
            "every neighbour move computed"
        );
        // The rover a few cells on: nothing to compute when the path fits,
        // but the steps from a cell the path leaves a second time (the
        // index keeps a cell's first step).
        check(&mut kept, &dem, &path[3..], "the rover moved");
        if capacity >= path.len() {
            let mut seen = std::collections::HashSet::new();
            let again = neighbour_steps(path[3..].iter().copied())
                .filter(|&(from, _, _)| !seen.insert(from))
                .count();
            assert!(again > 0, "the path leaves some cell twice");
            assert_eq!(kept.computed_last(), again);
        }
        // A detour: the new steps are computed, the rest known.
        let mut detour = path[3..20].to_vec();
        detour.extend((0..6).map(|i| Cell::new(15 + i % 2, 23 + i)));
        detour.extend_from_slice(&path[28..]);
        check(&mut kept, &dem, &detour, "a detour");
        // A patch under the path: heights change, the steps it reaches are
        // forgotten and computed again.
        for r in 14..18 {
            for c in 30..34 {
                dem.elevations_m_mut()[r * cols + c] += 0.05;
            }
        }
        kept.forget_around(14, 30, 4, 4);
        check(&mut kept, &dem, &detour, "after a patch");
        if capacity >= path.len() {
            let computed = kept.computed_last();
            assert!(
                computed > 0 && computed < 30,
                "{computed} steps computed after the patch"
            );
        }
        // Everything forgotten.
        kept.forget_all();
        check(&mut kept, &dem, &path, "forgotten");
        assert_eq!(kept.computed_last(), neighbour_moves);
        check(&mut kept, &dem, &[], "no path");
        check(&mut kept, &dem, &path[..1], "the rover at the goal");
        let (stats, length) = kept.expected_slip(&dem, &t, path.iter().copied());
        assert!(length > 10.0 && stats.max > stats.min);
    }
}
