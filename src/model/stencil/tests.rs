//! Tests of the pose stencil against the exact pose.

use super::*;
use crate::model::pose::{Heights, pose_facing};
use crate::model::rover::paper_rover;
use crate::terrain::Dem;
use std::f64::consts::FRAC_1_SQRT_2;

const HEADINGS: [(f64, f64); 8] = [
    (0.0, 1.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (1.0, 0.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (-1.0, 0.0),
    (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
];

fn bumpy(n: usize, res: f64, offset_m: f32) -> Dem {
    let z = (0..n * n)
        .map(|i| {
            let (r, c) = ((i / n) as f32, (i % n) as f32);
            offset_m + 0.05 * (r * 0.31).sin() + 0.04 * (c * 0.23).cos() + 0.003 * ((r * c) % 5.0)
        })
        .collect();
    Dem::new(n, n, res, z).unwrap()
}

#[test]
fn the_asin_approximation_is_within_its_bound() {
    let mut worst: f64 = 0.0;
    // 2 million arguments over [-0.5, 0.5], and the ends.
    for i in 0..=2_000_000u32 {
        let x = -0.5 + f64::from(i) / 2_000_000.0;
        worst = worst.max((asin_small(x) - x.asin()).abs());
    }
    assert!(worst <= ASIN_ERR / 2.0, "{worst:e}");
    assert_eq!(asin_small(0.0), 0.0);
    assert_eq!(asin_small(-0.25), -asin_small(0.25));
}

/// Every estimate the stencil gives covers the reference's pose within
/// its bound, on maps of several sizes, resolutions and elevations.
#[test]
fn every_estimate_covers_the_reference_pose() {
    let rover = paper_rover();
    for (n, res, offset) in [(40, 0.1, 0.0), (33, 0.07, 1500.0), (50, 0.25, -20.0)] {
        let mut dem = bumpy(n, res, offset);
        let hole = dem.index(n / 2, n / 3);
        dem.elevations_m_mut()[hole] = f32::NAN;
        let stencil = PoseStencil::new(&rover, res, &HEADINGS);
        let view = dem.grid_view().unwrap();
        let (mut estimated, mut worst) = (0, 0.0f64);
        for row in 0..n {
            for col in 0..n {
                for (k, &sc) in HEADINGS.iter().enumerate() {
                    let exact = pose_facing(&dem, &rover, row, col, sc);
                    let Some(e) = stencil.estimate(&view, row, col, k) else {
                        continue;
                    };
                    let exact = exact.expect("an estimated pose is a valid reference pose");
                    estimated += 1;
                    let dp = (e.pose.pitch_rad - exact.pitch_rad).abs();
                    let dr = (e.pose.roll_rad - exact.roll_rad).abs();
                    assert!(dp <= f64::from(e.pitch_err_rad), "{n} {row},{col},{k}: {dp:e}");
                    assert!(dr <= f64::from(e.roll_err_rad), "{n} {row},{col},{k}: {dr:e}");
                    worst = worst.max(f64::from(e.pitch_err_rad.max(e.roll_err_rad)));
                }
            }
        }
        assert!(estimated > n * n * 4, "most poses are estimated: {estimated}");
        // The bound is tiny against a pitch code step (5.3e-6 rad).
        assert!(worst < 1e-9, "{worst:e}");
    }
}

#[test]
fn poses_near_the_edge_or_no_data_are_left_to_the_reference() {
    let rover = paper_rover();
    let mut dem = bumpy(30, 0.1, 0.0);
    let stencil = PoseStencil::new(&rover, 0.1, &HEADINGS);
    let view = dem.grid_view().unwrap();
    assert!(stencil.estimate(&view, 1, 15, 0).is_none());
    assert!(stencil.estimate(&view, 15, 15, 0).is_some());
    let i = dem.index(17, 17);
    dem.elevations_m_mut()[i] = f32::NAN;
    let view = dem.grid_view().unwrap();
    // The front-left wheel facing east reads (17, 17) from (15, 15).
    assert!(stencil.estimate(&view, 15, 15, 0).is_none());
    // A rover without wheelbase is never estimated.
    let flat = RoverParams {
        l_front_m: 0.0,
        l_rear_m: 0.0,
        ..rover
    };
    let none = PoseStencil::new(&flat, 0.1, &HEADINGS);
    assert!(none.estimate(&view, 10, 10, 0).is_none());
}
