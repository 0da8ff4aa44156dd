//! Rover pose on the DEM, eq. 9-14 (MODEL.md section 2), evaluated at a
//! cell centre with a heading. Body frame: x forward, y left. Pitch is
//! negative when ascending (front higher), as in the paper.

use super::rover::RoverParams;
use crate::terrain::Dem;

/// Roll and pitch, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub roll_rad: f64,
    pub pitch_rad: f64,
}

/// `asin` that refuses arguments outside [-1, 1] (an invalid pose) and NaN.
#[inline]
fn checked_asin(x: f64) -> Option<f64> {
    (-1.0..=1.0).contains(&x).then(|| x.asin())
}

/// Pose of the rover centred on cell `(row, col)` facing `heading_rad`
/// (`atan2(d_row, d_col)`), or `None` when a wheel is off the map, touches
/// no-data, or an `asin` argument leaves [-1, 1].
#[inline]
pub fn pose_at(dem: &Dem, rover: &RoverParams, row: usize, col: usize, heading_rad: f64) -> Option<Pose> {
    pose_facing(dem, rover, row, col, heading_rad.sin_cos())
}

/// [`pose_at`] with the heading given as `(sin, cos)`, for callers that
/// keep them per direction.
#[inline]
pub fn pose_facing(
    dem: &Dem,
    rover: &RoverParams,
    row: usize,
    col: usize,
    sin_cos: (f64, f64),
) -> Option<Pose> {
    pose_at_point(dem, rover, dem.cell_centre_m(row, col), sin_cos)
}

/// The pose with the body centre at any map-frame point `centre_m` (the
/// simulated rover between cell centres), heading as `(sin, cos)`.
#[inline]
pub fn pose_at_point(
    dem: &Dem,
    rover: &RoverParams,
    centre_m: [f64; 2],
    (sin, cos): (f64, f64),
) -> Option<Pose> {
    let res = dem.resolution_m();
    let [cx, cy] = centre_m;
    let half_track = rover.track_m / 2.0;
    let wheel = |forward: f64, left: f64| {
        let x = cx + cos * forward - sin * left;
        let y = cy + sin * forward + cos * left;
        dem.bilinear(x / res, y / res)
    };
    let z_fl = wheel(rover.l_front_m, half_track)?;
    let z_fr = wheel(rover.l_front_m, -half_track)?;
    let z_rl = wheel(-rover.l_rear_m, half_track)?;
    let z_rr = wheel(-rover.l_rear_m, -half_track)?;
    pose_from_wheel_heights(rover, z_fl, z_fr, z_rl, z_rr)
}

/// Eq. 9-14 from the four wheel heights. `cos(asin(a)) = sqrt(1 - a^2)`
/// and `sin(asin(a)) = a` stand in for the trigonometry of eq. 11-12.
#[inline]
pub fn pose_from_wheel_heights(
    rover: &RoverParams,
    z_fl: f64,
    z_fr: f64,
    z_rl: f64,
    z_rr: f64,
) -> Option<Pose> {
    let wheelbase = rover.wheelbase_m();
    let sin_l = (z_rl - z_fl) / wheelbase;
    let sin_r = (z_rr - z_fr) / wheelbase;
    let theta_l = checked_asin(sin_l)?; // eq. 9
    let theta_r = checked_asin(sin_r)?; // eq. 10
    let lever = rover.body_height_m + 2.0 * rover.wheel_radius_m;
    let z_l = z_rl + lever * (1.0 - sin_l * sin_l).sqrt() - rover.l_rear_m * sin_l; // eq. 11
    let z_r = z_rr + lever * (1.0 - sin_r * sin_r).sqrt() - rover.l_rear_m * sin_r; // eq. 12
    let roll_rad = checked_asin((z_l - z_r) / rover.track_m)?; // eq. 13
    let pitch_rad = (theta_l + theta_r) / 2.0; // eq. 14
    Some(Pose { roll_rad, pitch_rad })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rover::paper_rover;
    use std::f64::consts::FRAC_PI_4;

    /// A plane `z = a x + b y` on a 21x21 grid at 0.1 m.
    fn plane(a: f64, b: f64) -> Dem {
        let n = 21;
        let res = 0.1;
        let z = (0..n * n)
            .map(|i| (a * (i % n) as f64 * res + b * (i / n) as f64 * res) as f32)
            .collect();
        Dem::new(n, n, res, z).unwrap()
    }

    #[test]
    fn tilted_plane_roll_and_pitch_match_the_closed_form() {
        // On z = a x + b y, eq. 9-10 give theta = -asin(grad . forward) for
        // both sides, and eq. 11-13 reduce to roll = asin(grad . left).
        let (a, b) = (0.10, -0.05);
        let dem = plane(a, b);
        for k in 0..8 {
            let psi = k as f64 * FRAC_PI_4;
            let pose = pose_at(&dem, &paper_rover(), 10, 10, psi).unwrap();
            let along = a * psi.cos() + b * psi.sin();
            let across = -a * psi.sin() + b * psi.cos();
            assert!(
                (pose.pitch_rad + along.asin()).abs() < 1e-6,
                "heading {k}: pitch {}",
                pose.pitch_rad
            );
            assert!(
                (pose.roll_rad - across.asin()).abs() < 1e-6,
                "heading {k}: roll {}",
                pose.roll_rad
            );
        }
    }

    #[test]
    fn pitch_is_negative_when_ascending_and_positive_when_descending() {
        // Ground rising towards +x (east).
        let dem = plane(0.15, 0.0);
        let east = pose_at(&dem, &paper_rover(), 10, 10, 0.0).unwrap();
        let west = pose_at(&dem, &paper_rover(), 10, 10, std::f64::consts::PI).unwrap();
        assert!(east.pitch_rad < 0.0 && west.pitch_rad > 0.0);
        assert!((east.pitch_rad + 0.15f64.asin()).abs() < 1e-6);
        assert!(east.roll_rad.abs() < 1e-9);
        // Facing north on the same slope, the left (west) side is lower.
        let north = pose_at(&dem, &paper_rover(), 10, 10, std::f64::consts::FRAC_PI_2).unwrap();
        assert!((north.roll_rad + 0.15f64.asin()).abs() < 1e-6);
        assert!(north.pitch_rad.abs() < 1e-9);
    }

    #[test]
    fn wheels_off_the_map_or_on_no_data_make_the_pose_invalid() {
        let mut dem = plane(0.0, 0.0);
        // At (0, 0) the rear wheels fall off the map facing east.
        assert_eq!(pose_at(&dem, &paper_rover(), 0, 10, 0.0), None);
        assert_eq!(pose_at(&dem, &paper_rover(), 10, 0, 0.0), None);
        assert!(pose_at(&dem, &paper_rover(), 10, 10, 0.0).is_some());
        // Front-left wheel facing east sits at (x+0.2, y+0.2) -> cell (12, 12).
        let i = dem.index(12, 12);
        dem.elevations_m_mut()[i] = f32::NAN;
        assert_eq!(pose_at(&dem, &paper_rover(), 10, 10, 0.0), None);
    }

    #[test]
    fn the_wheel_heights_follow_eq_11_to_13_literally() {
        // Rear-left 0.05 above front-left, right side level: eq. 9-14 by hand
        // with the paper's trigonometry.
        let r = paper_rover();
        let (z_fl, z_fr, z_rl, z_rr) = (0.0, 0.0, 0.05, 0.0);
        let theta_l = (0.05f64 / 0.4).asin();
        let lever = 0.15 + 2.0 * 0.09;
        let z_l = z_rl + lever * theta_l.cos() - 0.2 * theta_l.sin();
        let z_r = z_rr + lever;
        let pose = pose_from_wheel_heights(&r, z_fl, z_fr, z_rl, z_rr).unwrap();
        assert!((pose.roll_rad - ((z_l - z_r) / 0.4).asin()).abs() < 1e-12);
        assert!((pose.pitch_rad - theta_l / 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_wall_steeper_than_the_wheelbase_is_invalid() {
        // Rear higher than front by more than the wheelbase: asin(>1).
        assert_eq!(pose_from_wheel_heights(&paper_rover(), 0.0, 0.0, 0.5, 0.5), None);
        assert!(pose_from_wheel_heights(&paper_rover(), 0.0, 0.0, 0.1, 0.1).is_some());
    }
}
