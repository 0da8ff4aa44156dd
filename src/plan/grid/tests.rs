use super::*;
use std::f64::consts::FRAC_PI_4;

/// Heading of direction `dir`, radians (direction 0 east, counter-clockwise).
fn heading_rad(dir: usize) -> f64 {
    dir as f64 * FRAC_PI_4
}

#[test]
fn headings_follow_atan2_of_the_offsets() {
    for (dir, &(dr, dc)) in OFFSETS.iter().enumerate() {
        let psi = (dr as f64)
            .atan2(dc as f64)
            .rem_euclid(2.0 * std::f64::consts::PI);
        assert!((psi - heading_rad(dir)).abs() < 1e-12, "dir {dir}");
        let (sin, cos) = HEADING_SIN_COS[dir];
        assert!(
            (sin - psi.sin()).abs() < 1e-15 && (cos - psi.cos()).abs() < 1e-15,
            "dir {dir}"
        );
        assert_eq!(OFFSETS[opposite(dir)], (-dr, -dc));
    }
}

#[test]
fn neighbours_stop_at_the_edges() {
    assert_eq!(neighbour(3, 3, 0, 0, 5), None);
    assert_eq!(neighbour(3, 3, 2, 2, 1), None);
    assert_eq!(neighbour(3, 3, 1, 1, 3), Some((2, 0)));
    assert_eq!(direction_between((1, 1), (0, 2)), Some(7));
    assert_eq!(direction_between((1, 1), (3, 1)), None);
}

#[test]
fn angles_wrap_into_minus_pi_to_pi() {
    use std::f64::consts::PI;
    for (a, want) in [
        (0.0, 0.0),
        (PI, PI),
        (-PI, PI),
        (3.0 * PI, PI),
        (1.5 * PI, -0.5 * PI),
        (-2.5 * PI, -0.5 * PI),
    ] {
        assert!((wrap_angle(a) - want).abs() < 1e-12, "{a}: {}", wrap_angle(a));
    }
}
