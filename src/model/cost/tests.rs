//! Tests of the edge costs and the traversability model.

use super::*;
use crate::model::bounds::ParamError;
use crate::model::curve::{CurveMode, CurveSet};
use crate::model::pose::Pose;
use crate::model::rover::RoverParams;

fn params() -> CostParams {
    CostParams {
        w_distance: 0.2,
        w_slip: 0.5,
        n_slip: 1.0,
        classical_w_roll: 0.5,
        classical_w_pitch: 0.5,
        max_roll_rad: 10f64.to_radians(),
        max_pitch_rad: 10f64.to_radians(),
        transient_radius_m: 2.0,
        curve_mode: CurveMode::Signed,
        risk_std: 0.0,
        slip_prediction: SlipPrediction::Curves,
        slip_objective: SlipObjective::Distance,
        roll_scale: 1.0,
        turn_weight: 0.0,
        rate_weight: 0.0,
        slip_along: SlipAlong::Destination,
    }
}

#[test]
fn parameters_out_of_range_are_refused_by_name() {
    assert_eq!(params().checked(), Ok(params()));
    let refused = |p: CostParams| match p.checked() {
        Err(ParamError::OutOfRange { name, .. }) => name,
        other => panic!("accepted {other:?}"),
    };
    assert_eq!(
        refused(CostParams {
            w_distance: 0.0,
            ..params()
        }),
        "cost.w_distance"
    );
    assert_eq!(
        refused(CostParams {
            w_slip: -0.1,
            ..params()
        }),
        "cost.w_slip"
    );
    assert_eq!(
        refused(CostParams {
            n_slip: f64::NAN,
            ..params()
        }),
        "cost.n_slip"
    );
    assert_eq!(
        refused(CostParams {
            max_roll_rad: 2.0,
            ..params()
        }),
        "cost.max_roll_rad"
    );
    assert_eq!(
        refused(CostParams {
            risk_std: f64::INFINITY,
            ..params()
        }),
        "cost.risk_std"
    );
    // The turn term reads the pitch that a sand record does not carry.
    assert_eq!(
        refused(CostParams {
            turn_weight: 1.0,
            slip_prediction: SlipPrediction::Sand,
            ..params()
        }),
        "cost.turn_weight"
    );
    let rover = crate::model::rover::paper_rover();
    assert_eq!(rover.checked(), Ok(rover));
    let long = RoverParams {
        l_front_m: 1e300,
        ..rover
    };
    let e = long.checked().unwrap_err();
    assert!(e.to_string().starts_with("rover.l_front_m must be in"), "{e}");
    let curves = crate::config::Profile::builtin()
        .unwrap()
        .traversability
        .curves()
        .clone();
    assert!(Traversability::new(long, params(), curves.clone()).is_err());
    let mut t = Traversability::new(rover, params(), curves).unwrap();
    // The setters refuse what the constructor refuses and leave the
    // model as it was.
    let before = t.clone();
    assert_eq!(t.set_rover(long).unwrap_err().name(), "rover.l_front_m");
    assert_eq!(t.set_w_slip(1.5).unwrap_err().name(), "cost.w_slip");
    assert_eq!(t.set_risk_std(f64::NAN).unwrap_err().name(), "cost.risk_std");
    let free = CostParams {
        w_distance: 0.0,
        ..params()
    };
    assert_eq!(t.set_cost(free).unwrap_err().name(), "cost.w_distance");
    assert_eq!(t, before);
    t.set_w_slip(0.9).unwrap();
    t.set_risk_std(2.0).unwrap();
    assert_eq!((t.cost().w_slip, t.cost().risk_std), (0.9, 2.0));
}

#[test]
fn proposed_and_classical_costs_by_hand() {
    let p = params();
    let pose = Pose {
        roll_rad: 5f64.to_radians(),
        pitch_rad: -2.5f64.to_radians(),
    };
    let l = 0.1 * 2f64.sqrt();
    // proposed: l (0.2 + 0.5 * 0.3 + 0.5 * 0.5) = l * 0.6
    let c = edge_cost(CostModel::Proposed, &p, l, pose, 0.3, 0.0, 0.0).unwrap();
    assert!((c - l * 0.6).abs() < 1e-12);
    // classical: l (0.2 + 0.5 * 0.5 + 0.5 * 0.25) = l * 0.575
    let c = edge_cost(CostModel::Classical, &p, l, pose, 0.3, 0.0, 0.0).unwrap();
    assert!((c - l * 0.575).abs() < 1e-12);
}

#[test]
fn an_edge_beyond_either_limit_does_not_exist() {
    let p = params();
    let steep = Pose {
        roll_rad: 0.0,
        pitch_rad: -10.5f64.to_radians(),
    };
    let tilted = Pose {
        roll_rad: 10.5f64.to_radians(),
        pitch_rad: 0.0,
    };
    for model in [CostModel::Proposed, CostModel::Classical] {
        assert_eq!(edge_cost(model, &p, 0.1, steep, 0.0, 0.0, 0.0), None);
        assert_eq!(edge_cost(model, &p, 0.1, tilted, 0.0, 0.0, 0.0), None);
        let at_limit = Pose {
            roll_rad: 10f64.to_radians(),
            pitch_rad: 0.0,
        };
        assert!(edge_cost(model, &p, 0.1, at_limit, 0.0, 0.0, 0.0).is_some());
    }
}

#[test]
fn every_edge_costs_at_least_w_d_times_its_length() {
    let p = params();
    let level = Pose {
        roll_rad: 0.0,
        pitch_rad: 0.0,
    };
    for model in [CostModel::Proposed, CostModel::Classical] {
        assert!((edge_cost(model, &p, 0.1, level, 0.0, 0.0, 0.0).unwrap() - 0.02).abs() < 1e-15);
    }
}

#[test]
fn kappa_raises_the_cost_by_exactly_its_share_of_the_curves_spread() {
    let base = crate::config::Profile::builtin_paper_cost()
        .unwrap()
        .traversability;
    let length = 0.1 * 2f64.sqrt();
    let pose = Pose {
        roll_rad: 3f64.to_radians(),
        pitch_rad: -6f64.to_radians(),
    };
    for (kappa, pitch_from) in [
        (1.0, Some(-2f64.to_radians())),
        (2.5, Some(-8f64.to_radians())),
        (0.7, None),
    ] {
        let mut risky = base.clone();
        risky.set_risk_std(kappa).unwrap();
        let plain = base
            .edge_from_poses(
                CostModel::Proposed,
                length,
                pitch_from,
                Some(pose),
                SlipSource::Mean,
            )
            .unwrap();
        let raised = risky
            .edge_from_poses(
                CostModel::Proposed,
                length,
                pitch_from,
                Some(pose),
                SlipSource::Mean,
            )
            .unwrap();
        // The population std by hand over the curves that apply.
        let climbing = climb_not_decreasing(pitch_from, pose.pitch_rad);
        let slips: Vec<f64> = base
            .curves()
            .applicable(CurveMode::Signed, climbing)
            .iter()
            .map(|&k| base.curves().slip_of(base.rover(), k, pose.pitch_rad).unwrap())
            .collect();
        let mean = slips.iter().sum::<f64>() / slips.len() as f64;
        let std = (slips.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / slips.len() as f64).sqrt();
        assert!(std > 0.01, "the curves disagree here: std {std}");
        assert!((plain.slip - mean).abs() < 1e-12);
        assert!((raised.slip - (mean + kappa * std)).abs() < 1e-12);
        let closed_form = length * base.cost().w_slip * kappa * std / base.cost().n_slip;
        assert!(
            ((raised.cost - plain.cost) - closed_form).abs() < 1e-12,
            "kappa {kappa}: {} vs {closed_form}",
            raised.cost - plain.cost
        );
        // A selected curve has no spread: kappa changes nothing there.
        let selected = |t: &Traversability| {
            t.edge_from_poses(
                CostModel::Proposed,
                length,
                pitch_from,
                Some(pose),
                SlipSource::Curve(3),
            )
            .unwrap()
            .cost
        };
        assert_eq!(selected(&base).to_bits(), selected(&risky).to_bits());
    }
}

#[test]
fn climbing_is_judged_by_pitch_change() {
    // Ascending more steeply: pitch goes more negative.
    assert!(climb_not_decreasing(Some(-0.05), -0.1));
    assert!(climb_not_decreasing(Some(-0.05), -0.05));
    assert!(!climb_not_decreasing(Some(-0.1), -0.05));
    assert!(climb_not_decreasing(None, 0.3));
}

#[test]
fn a_curve_set_that_the_curve_mode_cannot_use_is_refused() {
    let paper = crate::config::Profile::builtin().unwrap().traversability;
    let (rover, cost) = (*paper.rover(), *paper.cost());
    assert_eq!(cost.curve_mode, CurveMode::Signed);
    let sign = |positive: bool| {
        let curves: Vec<_> = paper
            .curves()
            .curves()
            .iter()
            .filter(|c| (c.slip_rate_per_s() > 0.0) == positive)
            .cloned()
            .collect();
        CurveSet::new(curves, CurveMode::All).unwrap()
    };
    assert_eq!(
        Traversability::new(rover, cost, sign(true)),
        Err(ParamError::CurveMode { missing: "negative" })
    );
    assert_eq!(
        Traversability::new(rover, cost, sign(false)),
        Err(ParamError::CurveMode { missing: "positive" })
    );
    let all = CostParams {
        curve_mode: CurveMode::All,
        ..cost
    };
    let mut t = Traversability::new(rover, all, sign(true)).unwrap();
    let before = t.clone();
    // Back to mode `signed` with one sign only, or curves of one sign under
    // `signed`: refused, the model unchanged.
    assert_eq!(
        t.set_cost(cost),
        Err(ParamError::CurveMode { missing: "negative" })
    );
    assert_eq!(t, before);
    let mut signed = paper.clone();
    assert_eq!(
        signed.set_curves(sign(false)),
        Err(ParamError::CurveMode { missing: "positive" })
    );
    assert_eq!(signed, paper);
    t.set_curves(paper.curves().clone()).unwrap();
    t.set_cost(cost).unwrap();
    assert_eq!(t, paper);
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "without a source both options compute the same expression"
)]
fn the_sand_slip_over_the_whole_edge_is_the_mean_of_both_ends_at_the_edge_rate() {
    use crate::config::Profile;
    let default = Profile::builtin().unwrap().traversability;
    let mut edge = default.clone();
    edge.set_cost(CostParams {
        slip_along: SlipAlong::Edge,
        ..*default.cost()
    })
    .unwrap();
    let (curves, rover) = (default.curves(), default.rover());
    // Onto a steeper climb: the two ends differ, and so do the two options.
    let (from, to, l) = (-0.02, -0.09, 0.1);
    let at_end = default.sand_slip(Some(from), to, l);
    let steady_to = crate::model::sand::steady_slip(curves, rover, to);
    let speed = rover.rim_speed_m_s() * (1.0 - steady_to);
    let rate = crate::model::sand::imposed_rate_per_s(
        crate::model::sand::steady_slip(curves, rover, from),
        steady_to,
        l,
        speed,
    );
    let at_source = crate::model::sand::quasi_static_slip(curves, rover, from, rate);
    assert!((at_end - crate::model::sand::quasi_static_slip(curves, rover, to, rate)).abs() < 1e-15);
    let whole = edge.sand_slip(Some(from), to, l);
    assert!((whole - 0.5 * (at_source + at_end)).abs() < 1e-15, "{whole}");
    assert!(whole < at_end, "the flatter source slips less: {whole} {at_end}");
    // Without a source pose there is only the destination.
    assert_eq!(edge.sand_slip(None, to, l), default.sand_slip(None, to, l));
    // Only the sand's records see both poses.
    let paper = Profile::builtin_paper_cost().unwrap().traversability;
    let refused = CostParams {
        slip_along: SlipAlong::Edge,
        ..*paper.cost()
    }
    .checked();
    assert!(
        matches!(
            refused,
            Err(ParamError::OutOfRange {
                name: "cost.slip_along",
                ..
            })
        ),
        "{refused:?}"
    );
}
