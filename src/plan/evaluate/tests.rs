use super::*;
use crate::config::Profile;
use crate::terrain::{TerrainKind, TerrainSpec, generate};

/// The figures as three passes over the steps gave them before the
/// steps were evaluated once: the reference, bit for bit.
fn three_passes(dem: &Dem, t: &Traversability, cells: &[Cell]) -> (SlipStats, f64) {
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

fn bits((stats, length): (SlipStats, f64)) -> [u64; 5] {
    [stats.mean, stats.std, stats.max, stats.min, length].map(f64::to_bits)
}

#[test]
fn a_path_evaluated_once_gives_the_bits_of_three_passes_whatever_the_buffer() {
    let spec = TerrainSpec {
        kind: TerrainKind::Rough,
        seed: 11,
        size_m: 8.0,
        resolution_m: 0.1,
    };
    let dem = generate(&spec).unwrap();
    let t = Profile::builtin().unwrap().traversability;
    // Straight runs, diagonal steps, turns back, the map's border (no pose
    // there: steps left out), a jump that is not a neighbour move, and a
    // cell visited twice in the same heading.
    let mut zigzag: Vec<Cell> = (0..70).map(|i| Cell::new(10 + i / 4, 2 + i)).collect();
    zigzag.extend((0..30).map(|i| Cell::new(27 - i / 2, 71 - i)));
    zigzag.push(Cell::new(40, 40));
    zigzag.extend((0..45).map(|i| Cell::new(40 + i, 40)));
    zigzag.extend([
        Cell::new(0, 0),
        Cell::new(0, 1),
        Cell::new(1, 1),
        Cell::new(84, 40),
        Cell::new(85, 40),
    ]);
    let paths: [&[Cell]; 4] = [&zigzag, &zigzag[..1], &[], &zigzag[100..103]];
    for path in paths {
        let reference = bits(three_passes(&dem, &t, path));
        for capacity in [0, 1, 7, 64, 1000] {
            let mut slips = Vec::with_capacity(capacity);
            let reserved = slips.capacity();
            let got = expected_slip_of_path_into(&dem, &t, path.iter().copied(), &mut slips);
            assert_eq!(bits(got), reference, "{} cells, capacity {capacity}", path.len());
            assert_eq!(slips.capacity(), reserved, "the buffer never grows");
        }
        assert_eq!(
            bits(expected_slip_of_path(&dem, &t, path.iter().copied())),
            reference
        );
    }
    // The long path has steps left out (the border) and steps kept.
    let mut slips = Vec::with_capacity(1000);
    let (stats, length) = expected_slip_of_path_into(&dem, &t, zigzag.iter().copied(), &mut slips);
    assert!(
        slips.len() > 100 && slips.len() < zigzag.len() - 2,
        "{}",
        slips.len()
    );
    assert!(length > 10.0 && stats.max > stats.min);
}
