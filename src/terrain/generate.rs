//! Seeded generators for the paper's test environments (section 4.3):
//! fractal rough terrain (fBm of Perlin noise), a single crater (bowl,
//! raised rim, fractal roughness on top), and flat ground.
//!
//! The paper does not give its generator parameters; the ones here are
//! this project's, chosen so that the 20 m maps at 0.1 m carry slopes on
//! both sides of the 10 degree limits, which is what makes the two cost
//! models choose different paths.

use super::{Dem, DemError};
use noise::{Fbm, MultiFractal, NoiseFn, Perlin};
use std::str::FromStr;

/// Which environment to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TerrainKind {
    /// Level ground.
    Flat,
    /// Fractal (fBm) rough terrain.
    Rough,
    /// A single crater (the paper's first environment).
    Crater,
}

impl TerrainKind {
    /// Every kind.
    pub const ALL: [TerrainKind; 3] = [TerrainKind::Flat, TerrainKind::Rough, TerrainKind::Crater];

    /// The kind's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TerrainKind::Flat => "flat",
            TerrainKind::Rough => "rough",
            TerrainKind::Crater => "crater",
        }
    }
}

impl FromStr for TerrainKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown terrain kind '{s}' (want flat, rough or crater)"))
    }
}

/// A generated map: kind, seed and extent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainSpec {
    /// Which environment.
    pub kind: TerrainKind,
    /// Seed of the noise.
    pub seed: u64,
    /// Side of the square map, metres.
    pub size_m: f64,
    /// Cell size, metres.
    pub resolution_m: f64,
}

/// Rough terrain: fBm amplitude and the wavelength of its first octave.
const ROUGH_AMPLITUDE_M: f64 = 0.5;
const ROUGH_WAVELENGTH_M: f64 = 8.0;
const ROUGH_PERSISTENCE: f64 = 0.4;
/// Crater: radius and depth relative to the map, rim height and width.
const CRATER_RADIUS_FRACTION: f64 = 0.28;
const CRATER_DEPTH_M: f64 = 0.9;
const CRATER_RIM_HEIGHT_M: f64 = 0.25;
const CRATER_RIM_WIDTH_FRACTION: f64 = 0.22;
/// Roughness laid over the crater.
const CRATER_ROUGHNESS_M: f64 = 0.08;
const CRATER_ROUGHNESS_WAVELENGTH_M: f64 = 3.0;
/// Largest side generated, in cells: planning on 4096^2 cells already needs
/// about 1.2 GB of edge costs and search state (keeps a typo from asking
/// for terabytes).
const MAX_SIDE_CELLS: usize = 4096;

fn fbm(seed: u64, wavelength_m: f64, octaves: usize, persistence: f64) -> Fbm<Perlin> {
    // Fold the 64-bit seed into the generator's 32 bits so every bit counts.
    let folded = (seed ^ (seed >> 32)) as u32;
    Fbm::<Perlin>::new(folded)
        .set_octaves(octaves)
        .set_frequency(1.0 / wavelength_m)
        .set_lacunarity(2.0)
        .set_persistence(persistence)
}

/// A deterministic offset in [-1, 1) drawn from the seed (SplitMix64).
fn seeded_unit(seed: u64, salt: u64) -> f64 {
    let mut z = seed.wrapping_add(salt.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Generates the DEM a spec describes: `size_m / resolution_m` cells a side.
///
/// ```rust
/// use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
///
/// let spec = TerrainSpec { kind: TerrainKind::Crater, seed: 7, size_m: 4.0, resolution_m: 0.1 };
/// let crater = generate(&spec)?;
/// assert_eq!((crater.rows(), crater.cols()), (40, 40));
/// // Seeded: the same spec gives the same map, another seed another one.
/// assert_eq!(generate(&spec)?, crater);
/// assert_ne!(generate(&TerrainSpec { seed: 8, ..spec })?, crater);
/// // The bowl lies below the level ground at the corner.
/// let (centre, corner) = (crater.get(20, 20).unwrap_or(0.0), crater.get(0, 0).unwrap_or(0.0));
/// assert!(centre < corner - 0.3, "{centre} vs {corner}");
/// # Ok::<(), slipnav::terrain::DemError>(())
/// ```
pub fn generate(spec: &TerrainSpec) -> Result<Dem, DemError> {
    if !(spec.resolution_m.is_finite() && spec.resolution_m > 0.0) {
        return Err(DemError::BadResolution(spec.resolution_m));
    }
    let side = (spec.size_m / spec.resolution_m).round();
    if !(side.is_finite() && side >= 2.0) {
        return Err(DemError::TooSmall { rows: 0, cols: 0 });
    }
    if side > MAX_SIDE_CELLS as f64 {
        return Err(DemError::TooLarge {
            rows: side as usize,
            cols: side as usize,
            limit: MAX_SIDE_CELLS * MAX_SIDE_CELLS,
        });
    }
    let n = side as usize;
    let res = spec.resolution_m;
    let extent_m = (n - 1) as f64 * res;
    let mut z = vec![0.0f32; n * n];
    match spec.kind {
        TerrainKind::Flat => {}
        TerrainKind::Rough => {
            let field = fbm(spec.seed, ROUGH_WAVELENGTH_M, 5, ROUGH_PERSISTENCE);
            fill_cells(&mut z, n, |i| {
                let (x, y) = ((i % n) as f64 * res, (i / n) as f64 * res);
                (ROUGH_AMPLITUDE_M * field.get([x, y])) as f32
            });
        }
        TerrainKind::Crater => {
            // Centre jitters by up to 5% of the map, radius by 10%.
            let cx = extent_m * (0.5 + 0.05 * seeded_unit(spec.seed, 1));
            let cy = extent_m * (0.5 + 0.05 * seeded_unit(spec.seed, 2));
            let radius = extent_m * CRATER_RADIUS_FRACTION * (1.0 + 0.1 * seeded_unit(spec.seed, 3));
            let rim_width = radius * CRATER_RIM_WIDTH_FRACTION;
            let rough = fbm(spec.seed, CRATER_ROUGHNESS_WAVELENGTH_M, 4, ROUGH_PERSISTENCE);
            fill_cells(&mut z, n, |i| {
                let (x, y) = ((i % n) as f64 * res, (i / n) as f64 * res);
                let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() / radius;
                // Parabolic bowl inside the rim, level outside it.
                let bowl = if d < 1.0 {
                    -CRATER_DEPTH_M * (1.0 - d * d)
                } else {
                    0.0
                };
                let rim = CRATER_RIM_HEIGHT_M * (-((d - 1.0) * radius / rim_width).powi(2)).exp();
                (bowl + rim + CRATER_ROUGHNESS_M * rough.get([x, y])) as f32
            });
        }
    }
    Dem::new(n, n, res, z)
}

/// Cells of a map at least this large are generated on two threads.
const TWO_THREADS_FROM_CELLS: usize = 1 << 20;

/// `z[i] = height(i)` for every cell. A large map's second half of rows is
/// filled on a second thread where there is one: each cell is a function
/// of its index alone, so the map is the same either way.
fn fill_cells(z: &mut [f32], cols: usize, height: impl Fn(usize) -> f32 + Sync) {
    let fill = |part: &mut [f32], first: usize| {
        for (i, cell) in (first..).zip(part.iter_mut()) {
            *cell = height(i);
        }
    };
    // Small maps (every study run's) never ask how many cores there are.
    if z.len() < TWO_THREADS_FROM_CELLS || std::thread::available_parallelism().map_or(1, |c| c.get()) < 2 {
        return fill(z, 0);
    }
    let split = (z.len() / cols.max(1) / 2) * cols;
    let (first, second) = z.split_at_mut(split);
    let helped = std::thread::scope(|scope| {
        let helper = std::thread::Builder::new().spawn_scoped(scope, || fill(second, split));
        fill(first, 0);
        helper.is_ok_and(|h| h.join().is_ok())
    });
    // No thread to be had (or it failed): the second half here.
    if !helped && let Some(second) = z.get_mut(split..) {
        fill(second, split);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: TerrainKind, seed: u64) -> TerrainSpec {
        TerrainSpec {
            kind,
            seed,
            size_m: 20.0,
            resolution_m: 0.1,
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_map_and_another_seed_another() {
        for kind in [TerrainKind::Rough, TerrainKind::Crater] {
            let a = generate(&spec(kind, 7)).unwrap();
            let b = generate(&spec(kind, 7)).unwrap();
            let c = generate(&spec(kind, 8)).unwrap();
            assert_eq!(a, b);
            assert_ne!(a, c);
            assert_eq!((a.rows(), a.cols()), (200, 200));
        }
    }

    #[test]
    fn a_large_map_filled_on_two_threads_is_the_map_filled_cell_by_cell() {
        // An odd number of rows: the halves differ in size.
        let (rows, cols) = (1025, 1024);
        assert!(rows * cols >= TWO_THREADS_FROM_CELLS);
        let height = |i: usize| ((i as f64 * 0.37).sin() * 10.0) as f32;
        let mut z = vec![f32::NAN; rows * cols];
        fill_cells(&mut z, cols, height);
        let wrong = z
            .iter()
            .enumerate()
            .filter(|&(i, v)| v.to_bits() != height(i).to_bits())
            .count();
        assert_eq!(wrong, 0);
    }

    #[test]
    fn the_crater_is_lowest_near_the_centre_with_a_rim_above_the_plain() {
        let dem = generate(&spec(TerrainKind::Crater, 3)).unwrap();
        let centre = dem.get(100, 100).unwrap();
        let corner = dem.get(5, 5).unwrap();
        assert!(centre < corner - 0.6, "centre {centre} corner {corner}");
        let max = dem.elevations_m().iter().copied().fold(f32::MIN, f32::max);
        assert!(max > corner + 0.1, "rim {max} corner {corner}");
    }

    #[test]
    fn flat_is_level_and_bad_specs_are_refused() {
        let dem = generate(&spec(TerrainKind::Flat, 0)).unwrap();
        assert!(dem.elevations_m().iter().all(|&z| z == 0.0));
        let mut bad = spec(TerrainKind::Flat, 0);
        bad.resolution_m = -1.0;
        assert!(generate(&bad).is_err());
        bad.resolution_m = 1e-6;
        assert!(matches!(generate(&bad), Err(DemError::TooLarge { .. })));
        assert_eq!("crater".parse::<TerrainKind>(), Ok(TerrainKind::Crater));
        assert!("moon".parse::<TerrainKind>().is_err());
    }
}
