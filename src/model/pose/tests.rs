//! Tests of the rover pose on the DEM.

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
fn a_region_copy_gives_the_poses_of_the_whole_map_bit_for_bit() {
    let n = 21;
    let z = (0..n * n)
        .map(|i| (0.03 * ((i % n) as f64 * 0.7).sin() + 0.02 * ((i / n) as f64 * 0.4).cos()) as f32)
        .collect();
    let dem = Dem::new(n, n, 0.1, z).unwrap();
    let mut region = HeightRegion::with_capacity(n, n, 0.1, 15 * 15);
    assert!(region.copy_from(&dem, (3, 17), (2, 16)));
    for (row, col) in [(10, 10), (8, 9), (12, 11)] {
        for k in 0..8 {
            let psi = k as f64 * FRAC_PI_4;
            let whole = pose_at(&dem, &paper_rover(), row, col, psi).unwrap();
            let part = pose_at(&region, &paper_rover(), row, col, psi).unwrap();
            assert_eq!(whole.roll_rad.to_bits(), part.roll_rad.to_bits());
            assert_eq!(whole.pitch_rad.to_bits(), part.pitch_rad.to_bits());
        }
    }
    // Outside the copy nothing is known, and a copy beyond the capacity is refused.
    assert_eq!(pose_at(&region, &paper_rover(), 1, 1, 0.0), None);
    assert!(!region.copy_from(&dem, (0, 20), (0, 20)));
    // The trait's bilinear is Dem::bilinear.
    for (u, v) in [(3.3, 7.9), (20.0, 20.0), (0.0, 0.5)] {
        assert_eq!(Heights::bilinear(&dem, u, v), dem.bilinear(u, v));
    }
}

#[test]
fn a_wall_steeper_than_the_wheelbase_is_invalid() {
    // Rear higher than front by more than the wheelbase: asin(>1).
    assert_eq!(pose_from_wheel_heights(&paper_rover(), 0.0, 0.0, 0.5, 0.5), None);
    assert!(pose_from_wheel_heights(&paper_rover(), 0.0, 0.0, 0.1, 0.1).is_some());
}
