//! Smoothing a DEM: the prior map of the simulated world.

use super::{Dem, DemError};

/// Separable box filter of `radius` cells, edges clamped: a prior map (what
/// orbital imagery gives: the large slopes without the rover-scale
/// roughness), for the map producer and the replanning benchmark.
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
