use super::*;
use crate::config::Profile;
use crate::terrain::{TerrainKind, TerrainSpec, generate};

/// The figures as three passes over the steps gave them before a path's
/// steps were evaluated once: the reference, bit for bit.
pub(crate) fn three_passes(dem: &Dem, t: &Traversability, cells: &[Cell]) -> (SlipStats, f64) {
    let steps = cells
        .iter()
        .zip(&cells[1.min(cells.len())..])
        .filter_map(|(&from, &to)| {
            let (from, to) = (from.pair(), to.pair());
            let dir = direction_between(from, to)?;
            Some((dir, step_expected_slip(dem, t, from, to, dir)?.0))
        });
    let length_m = steps
        .clone()
        .map(|(dir, _)| step_length_m(dir, dem.resolution_m()))
        .sum();
    (SlipStats::of(steps.map(|(_, slip)| slip)), length_m)
}

/// The figures' bits.
pub(crate) fn bits((stats, length): (SlipStats, f64)) -> [u64; 5] {
    [stats.mean, stats.std, stats.max, stats.min, length].map(f64::to_bits)
}

/// A rough map, and a path over it with straight runs, diagonal steps,
/// turns back, the map's border (no pose there: steps left out), a jump
/// that is not a neighbour move, and a cell left twice.
pub(crate) fn map_and_path() -> (Dem, Traversability, Vec<Cell>) {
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
fn a_path_evaluated_in_one_pass_gives_the_bits_of_three_passes() {
    let (dem, t, path) = map_and_path();
    for cells in [&path[..], &path[..1], &[], &path[100..103]] {
        let got = expected_slip_of_path(&dem, &t, cells.iter().copied());
        assert_eq!(
            bits(got),
            bits(three_passes(&dem, &t, cells)),
            "{} cells",
            cells.len()
        );
    }
    let (stats, length) = expected_slip_of_path(&dem, &t, path.iter().copied());
    assert!(length > 10.0 && stats.max > stats.min);
}
