//! Smoothing a DEM: the prior map of the simulated world.

use super::{Dem, DemError};

/// Separable box filter of `radius` cells, edges clamped: a prior map (what
/// orbital imagery gives: the large slopes without the rover-scale
/// roughness), for the map producer and the replanning benchmark.
///
/// ```rust
/// use slipnav::terrain::{Dem, box_smoothed};
///
/// // A single 1 m spike in the middle of a 3 x 3 level grid.
/// let mut z = vec![0.0f32; 9];
/// z[4] = 1.0;
/// let spiky = Dem::new(3, 3, 0.1, z)?;
/// let smooth = box_smoothed(&spiky, 1)?;
/// // Spread over its 3 x 3 neighbourhood: 1/9 at the centre.
/// assert!((smooth.get(1, 1).unwrap_or(0.0) - 1.0 / 9.0).abs() < 1e-6);
/// // Radius 0 leaves the grid as it is.
/// assert_eq!(box_smoothed(&spiky, 0)?, spiky);
/// # Ok::<(), slipnav::terrain::DemError>(())
/// ```
pub fn box_smoothed(dem: &Dem, radius: usize) -> Result<Dem, DemError> {
    let (rows, cols) = (dem.rows(), dem.cols());
    let z = dem.elevations_m();
    let mut horizontal = vec![0f64; rows * cols];
    let r = radius as isize;
    let width = (2 * radius + 1) as f64;
    // rows x cols x (2 radius + 1) reads per pass.
    for row in 0..rows {
        for col in 0..cols {
            let sum: f64 = (-r..=r)
                .map(|k| f64::from(z[row * cols + (col as isize + k).clamp(0, cols as isize - 1) as usize]))
                .sum();
            horizontal[row * cols + col] = sum / width;
        }
    }
    let mut out = vec![0f32; rows * cols];
    for row in 0..rows {
        for col in 0..cols {
            let sum: f64 = (-r..=r)
                .map(|k| horizontal[(row as isize + k).clamp(0, rows as isize - 1) as usize * cols + col])
                .sum();
            out[row * cols + col] = (sum / width) as f32;
        }
    }
    Dem::new(rows, cols, dem.resolution_m(), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_keeps_a_plane_and_flattens_a_spike() {
        let mut dem = Dem::flat(9, 9, 0.1, 1.0).unwrap();
        let i = dem.index(4, 4);
        dem.elevations_m_mut()[i] = 10.0;
        let s = box_smoothed(&dem, 1).unwrap();
        assert!((s.get(4, 4).unwrap() - 2.0).abs() < 1e-6);
        assert!((s.get(0, 0).unwrap() - 1.0).abs() < 1e-6);
    }
}
