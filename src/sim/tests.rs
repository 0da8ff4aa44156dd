use super::*;
use crate::config::Profile;

const RES: f64 = 0.1;

/// `rows x cols` cells whose elevation is `height(x_m)`.
fn dem_of(rows: usize, cols: usize, height: impl Fn(f64) -> f64) -> Dem {
    let mut z = Vec::with_capacity(rows * cols);
    for _ in 0..rows {
        for c in 0..cols {
            z.push(height(c as f64 * RES) as f32);
        }
    }
    Dem::new(rows, cols, RES, z).unwrap()
}

fn sim_on(dem: Dem, start: [f64; 2], heading: f64, seed: u64) -> SimRover {
    let t = Profile::builtin().unwrap().traversability;
    let config = SimConfig {
        seed,
        ..SimConfig::DEFAULT
    };
    SimRover::new(dem, *t.rover(), t.curves().clone(), config, start, heading).unwrap()
}

/// A straight line of waypoints at `y` from `x0` to `x1`, one per cell.
fn line(x0: f64, x1: f64, y: f64) -> Vec<[f64; 2]> {
    let n = ((x1 - x0).abs() / RES).round() as usize;
    let dir = (x1 - x0).signum();
    (0..=n).map(|i| [x0 + dir * i as f64 * RES, y]).collect()
}

/// Elevation of a ramp of `deg` degrees that starts at `x_start` and ends at `x_end`.
fn ramp(deg: f64, x_start: f64, x_end: f64) -> impl Fn(f64) -> f64 {
    move |x: f64| (x.clamp(x_start, x_end) - x_start) * deg.to_radians().tan()
}

#[test]
fn on_level_ground_the_true_slip_settles_at_the_curve_value() {
    // Start on a 6 degree climb, then level ground from x = 1.5 m.
    let dem = dem_of(20, 80, |x| -(x.min(1.5)) * 6f64.to_radians().tan());
    let mut sim = sim_on(dem, [0.6, 1.0], 0.0, 1);
    let on_ramp = sim.slip;
    sim.set_path(line(0.6, 7.0, 1.0));
    let mut last = None;
    for _ in 0..4000 {
        let (truth, _) = sim.step();
        last = Some(truth);
        if truth.position_m[0] > 4.0 {
            break;
        }
    }
    let truth = last.unwrap();
    assert!(truth.position_m[0] > 4.0, "rover did not reach level ground");
    // The Table 2 curves at rate 0 and level ground: midway between -1 and +1.
    let profile = Profile::builtin().unwrap();
    let t = profile.traversability;
    let index = |rate: f64| {
        t.curves()
            .curves()
            .iter()
            .position(|c| c.slip_rate_per_s() == rate)
            .unwrap()
    };
    let level = 0.5
        * (t.curves().slip_of(t.rover(), index(-0.01), 0.0).unwrap()
            + t.curves().slip_of(t.rover(), index(0.01), 0.0).unwrap());
    assert!(
        (on_ramp - level).abs() > 0.05,
        "the ramp must start from another slip"
    );
    assert!(
        (truth.slip - level).abs() < 1e-4,
        "slip {} vs curve value {level}",
        truth.slip
    );
    assert!(truth.slip_rate_per_s.abs() < 1e-4);
}

#[test]
fn onto_a_climb_the_imposed_rate_is_positive_and_onto_a_descent_negative() {
    // Level to x = 2 m, then a 6 degree rise to x = 4 m, then level.
    let dem = dem_of(20, 70, ramp(6.0, 2.0, 4.0));
    for (start, end, heading, climbing) in [(0.8, 3.0, 0.0, true), (6.0, 3.0, std::f64::consts::PI, false)] {
        let mut sim = sim_on(dem.clone(), [start, 1.0], heading, 1);
        let slip_before = sim.slip;
        sim.set_path(line(start, end, 1.0));
        let (mut max_rate, mut min_rate) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut last = None;
        for _ in 0..3000 {
            let (truth, _) = sim.step();
            max_rate = max_rate.max(truth.imposed_rate_per_s);
            min_rate = min_rate.min(truth.imposed_rate_per_s);
            last = Some(truth);
            if truth.status == RoverStatus::Arrived {
                break;
            }
        }
        assert_eq!(sim.status(), RoverStatus::Arrived);
        let truth = last.unwrap();
        if climbing {
            assert!(max_rate > 1e-3, "climb onset: max imposed rate {max_rate}");
            assert!(min_rate > -1e-6, "climb onset: imposed rate fell to {min_rate}");
            // On the climb the sand slips far more than on the level.
            assert!(
                truth.slip > slip_before + 0.2,
                "{} from {slip_before}",
                truth.slip
            );
        } else {
            // Descending from the upper level (heading west) onto the slope.
            assert!(min_rate < -1e-3, "descent onset: min imposed rate {min_rate}");
            assert!(max_rate < 1e-6, "descent onset: imposed rate rose to {max_rate}");
            assert!(truth.slip < slip_before, "{} from {slip_before}", truth.slip);
        }
    }
}

#[test]
fn on_steady_ground_the_slip_rate_does_not_chatter() {
    // A steady 4 degree climb, then level ground, then a steady 3 degree
    // descent: wherever the slope does not change, the slip settles
    // without its rate changing sign (the ill-posed loop that fed ds/dt
    // back into s* flipped it every step).
    let slope = |x: f64| {
        let rise = -(x.min(4.0)) * 4f64.to_radians().tan();
        let fall = -(x.clamp(8.0, 12.0) - 8.0) * 3f64.to_radians().tan();
        rise + fall
    };
    let dem = dem_of(20, 130, slope);
    let mut sim = sim_on(dem, [0.5, 1.0], 0.0, 3);
    sim.set_path(line(0.5, 12.5, 1.0));
    let steady = |x: f64| (1.0..3.5).contains(&x) || (5.0..7.5).contains(&x) || (9.0..11.5).contains(&x);
    let (mut steps, mut flips, mut last_sign) = (0, 0, 0.0f64);
    for _ in 0..20_000 {
        let (truth, _) = sim.step();
        if truth.status != RoverStatus::Driving {
            break;
        }
        if !steady(truth.position_m[0]) {
            last_sign = 0.0;
            continue;
        }
        steps += 1;
        let sign = truth.slip_rate_per_s.signum();
        if truth.slip_rate_per_s != 0.0 && last_sign != 0.0 && sign != last_sign {
            flips += 1;
        }
        if truth.slip_rate_per_s != 0.0 {
            last_sign = sign;
        }
    }
    assert_eq!(sim.status(), RoverStatus::Arrived);
    assert!(steps > 3000, "{steps} steady steps");
    // Each stretch may settle once from either side: at most one flip each.
    assert!(flips <= 3, "{flips} sign changes in {steps} steady steps");
}

#[test]
fn the_same_seed_gives_the_same_run_and_another_seed_other_noise() {
    let dem = dem_of(30, 60, ramp(5.0, 1.5, 3.5));
    let run = |seed: u64| {
        let mut sim = sim_on(dem.clone(), [0.5, 1.5], 0.0, seed);
        sim.set_path(line(0.5, 5.0, 1.5));
        (0..500).map(|_| sim.step()).collect::<Vec<_>>()
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b);
    assert_ne!(a, c);
    // The truth itself carries no noise: only the telemetry differs.
    let truths = |r: &Vec<(TrueState, WheelReading)>| r.iter().map(|(t, _)| *t).collect::<Vec<_>>();
    assert_eq!(truths(&a), truths(&c));
}

#[test]
fn the_rover_arrives_at_the_speed_eq_1_gives() {
    let dem = Dem::flat(20, 60, RES, 0.0).unwrap();
    let mut sim = sim_on(dem, [0.5, 1.0], 0.0, 1);
    sim.set_path(line(0.5, 4.5, 1.0));
    let slip = sim.slip;
    let mut arrived_at = None;
    for _ in 0..10_000 {
        let (truth, reading) = sim.step();
        if truth.status == RoverStatus::Driving {
            assert_eq!(reading.wheel_count, 4);
        }
        if truth.status == RoverStatus::Arrived {
            arrived_at = Some(truth.time_s);
            break;
        }
    }
    let t = Profile::builtin().unwrap().traversability;
    let speed = t.rover().rim_speed_m_s() * (1.0 - slip);
    let expected = 4.0 / speed;
    let at = arrived_at.expect("arrived");
    // The last waypoint counts as reached a tenth of a cell early, plus one step.
    let tolerance = 0.1 * RES / speed + SimConfig::DEFAULT.dt_s;
    assert!(
        (at - expected).abs() <= tolerance,
        "arrived at {at} s, expected {expected} s"
    );
}

#[test]
fn a_path_off_the_terrain_leaves_the_rover_stuck_at_the_edge() {
    let dem = Dem::flat(20, 30, RES, 0.0).unwrap();
    let mut sim = sim_on(dem, [1.0, 1.0], 0.0, 1);
    sim.set_path(line(1.0, 6.0, 1.0));
    for _ in 0..5000 {
        sim.step();
    }
    assert_eq!(sim.status(), RoverStatus::Stuck);
    // Stopped with the front wheels within a step of the map's edge (x = 2.9 m).
    let x = sim.position_m()[0];
    assert!(x <= 2.9 - 0.2 && x > 2.9 - 0.2 - 0.01, "stopped at x = {x}");
}

#[test]
fn waiting_does_not_advance_the_clock_and_holding_stands_still() {
    let dem = Dem::flat(20, 30, RES, 0.0).unwrap();
    let mut sim = sim_on(dem, [1.0, 1.0], 0.0, 1);
    let (truth, _) = sim.step();
    assert_eq!((truth.status, truth.time_s), (RoverStatus::Waiting, 0.0));
    sim.set_path(line(1.0, 2.0, 1.0));
    sim.step();
    sim.set_path(std::iter::empty());
    let (truth, reading) = sim.step();
    assert_eq!(truth.status, RoverStatus::Holding);
    assert!(truth.time_s > 0.0);
    assert_eq!(reading.wheel_angular_velocity_rad_s[0], 0.0);
    let (later, _) = sim.step();
    assert_eq!(later.position_m, truth.position_m);
}

#[test]
fn a_plan_that_starts_behind_the_rover_does_not_turn_it_back() {
    let dem = Dem::flat(20, 60, RES, 0.0).unwrap();
    let mut sim = sim_on(dem, [1.0, 1.0], 0.0, 1);
    sim.set_path(line(1.0, 4.0, 1.0));
    while sim.position_m()[0] < 1.46 {
        sim.step();
    }
    // A stale plan from x = 1.2 m, two cells back.
    sim.set_path(line(1.2, 4.0, 1.0));
    let mut x = sim.position_m()[0];
    for _ in 0..200 {
        let (truth, _) = sim.step();
        assert!(
            truth.position_m[0] >= x,
            "moved back from {x} to {}",
            truth.position_m[0]
        );
        x = truth.position_m[0];
    }
}

#[test]
fn a_turn_in_place_takes_its_time_at_the_yaw_rate_and_holds_the_slip() {
    // Facing east, told to go north: a quarter turn in place first.
    let dem = dem_of(40, 40, |_| 0.0);
    let mut sim = sim_on(dem, [2.0, 1.0], 0.0, 3);
    let yaw = sim.yaw_rate_rad_s();
    // 2 r w / T for the paper rover: 2 * 0.09 * (10 deg/s) / 0.4, 4.5 deg/s.
    assert!((yaw - 4.5f64.to_radians()).abs() < 1e-12, "{yaw}");
    sim.set_path((0..=10).map(|i| [2.0, 1.0 + 0.1 * f64::from(i)]));
    let slip_before = sim.slip;
    let turn_s = std::f64::consts::FRAC_PI_2 / yaw;
    let mut turning_steps = 0;
    let mut first_move = None;
    for step in 0..400 {
        let (truth, wheels) = sim.step();
        if truth.position_m == [2.0, 1.0] {
            turning_steps += 1;
            assert_eq!(truth.forward_velocity_m_s, 0.0);
            assert_eq!(truth.slip, slip_before, "the slip state holds in a turn");
            assert_eq!(wheels.body_forward_velocity_m_s, 0.0);
            assert!(wheels.wheel_angular_velocity_rad_s.iter().all(|&w| w == 0.0));
        } else if first_move.is_none() {
            first_move = Some((step, truth));
        }
    }
    let (_, moved) = first_move.expect("the rover drives after its turn");
    // It turned until within 5 degrees of north, at the yaw rate, then drove north.
    let needed = ((std::f64::consts::FRAC_PI_2 - TURN_TOLERANCE_RAD) / yaw / 0.1).ceil() as usize;
    assert!(
        turning_steps >= needed && turning_steps <= needed + 1,
        "{turning_steps} vs {needed}"
    );
    assert!((moved.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    let stats = moved.stats;
    assert!((stats.turning_s() - 0.1 * turning_steps as f64).abs() < 1e-9);
    assert!(stats.heading_change_rad() > std::f64::consts::FRAC_PI_2 - TURN_TOLERANCE_RAD - 1e-9);
    // The mission clock counts the turn; the slip statistics only the driving.
    assert!(moved.time_s >= turn_s - TURN_TOLERANCE_RAD / yaw);
    assert_eq!(stats.steps(), 1);
    assert!((stats.driving_time_s() - 0.1).abs() < 1e-12);
}
