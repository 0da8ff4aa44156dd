use super::*;
use crate::config::Profile;
use crate::model::cost::climb_not_decreasing;
use crate::model::pose::Pose;
use crate::model::{Curve, CurveModel, CurveSet, OutputUnit, SlipSource};
use crate::plan::SAND_TERM_BOUND;
use crate::plan::rounding::round_up_f32;

/// Every pitch code (in steps) against the exact model, each mean set and
/// each curve, for the slip term; returns the worst error.
fn worst_slip_error(t: &Traversability) -> f64 {
    let table = CostTable::new(t, CostModel::Proposed, 0.1);
    let max = t.cost().max_pitch_rad;
    let mut worst: f64 = 0.0;
    // 65536 / 3 codes, each compared with the exact slip at the pitch
    // itself and half a code step either side (the rounding of `encode`).
    for q in (0..=PITCH_CODE_MAX).step_by(3) {
        let pitch = -max + f64::from(q) * table.pitch_step_rad;
        for climbing in [true, false] {
            let record = EdgeRecord::from_bits(q | u32::from(climbing) << 31);
            let from = if climbing {
                Some(pitch + 1.0)
            } else {
                Some(pitch - 1.0)
            };
            for source in
                std::iter::once(SlipSource::Mean).chain((0..t.curves().len()).map(SlipSource::Curve))
            {
                let curve = match source {
                    SlipSource::Curve(k) => Some(k),
                    SlipSource::Mean => None,
                };
                let got = table.slip(record, curve).unwrap();
                for shift in [-0.5, 0.0, 0.5] {
                    let p = (pitch + shift * table.pitch_step_rad).clamp(-max, max);
                    let exact = t.edge_slip(from, p, 0.1, source);
                    worst = worst.max((got - exact).abs());
                }
            }
        }
    }
    worst
}

#[test]
fn the_table_slip_is_within_its_bound_for_table2_with_and_without_risk() {
    for kappa in [0.0, 1.0, 3.0] {
        let mut t = Profile::builtin_paper_cost().unwrap().traversability;
        t.set_risk_std(kappa).unwrap();
        let worst = worst_slip_error(&t);
        assert!(worst <= slip_term_bound(kappa), "kappa {kappa}: {worst:e}");
        assert!(worst > 0.0, "a table is not exact");
    }
}

#[test]
fn the_table_slip_is_within_its_bound_for_every_curve_model() {
    // One curve of each model, with coefficients that keep the slip's
    // slope against pitch within SLOPE_LIMIT_PER_RAD over +-10 degrees.
    let specs: [(CurveModel, &[f64]); 6] = [
        (CurveModel::Sigmoid, &[99.64, -110.6, 0.1409, 13.72]),
        (CurveModel::Hill, &[2.0, 90.0, 12.0, 2.5]),
        (CurveModel::Boltzmann, &[5.0, 85.0, 10.0, 6.0]),
        (
            CurveModel::FiveParameterSigmoid,
            &[99.64, -110.6, 0.1409, 13.72, 1.3],
        ),
        (CurveModel::Logistic, &[90.0, 0.12, 9.0]),
        (CurveModel::Polynomial, &[10.0, 1.5, 0.02]),
    ];
    for (i, (model, k)) in specs.iter().enumerate() {
        let mut t = Profile::builtin_paper_cost().unwrap().traversability;
        let curves = vec![
            Curve::new(1.0 + i as f64, *model, k, OutputUnit::Percent, [0.0, 1.0]).unwrap(),
            Curve::new(-1.0 - i as f64, *model, k, OutputUnit::Percent, [0.0, 1.0]).unwrap(),
        ];
        t.set_curves(CurveSet::new(curves, CurveMode::Signed).unwrap())
            .unwrap();
        t.set_risk_std(1.0).unwrap();
        let worst = worst_slip_error(&t);
        assert!(worst <= slip_term_bound(1.0), "{model}: {worst:e}");
    }
}

#[test]
fn table_costs_are_within_1e4_of_the_exact_cost_for_the_paper_rover() {
    let t = Profile::builtin_paper_cost().unwrap().traversability;
    let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    let max_p = t.cost().max_pitch_rad;
    let max_r = t.cost().max_roll_rad;
    let mut worst: f64 = 0.0;
    // A grid of poses over the traversable range, both climb bits, every source.
    for i in 0..=200 {
        for j in 0..=20 {
            let pose = Pose {
                pitch_rad: -max_p + 2.0 * max_p * f64::from(i) / 200.0,
                roll_rad: max_r * f64::from(j) / 20.0 * if j % 2 == 0 { 1.0 } else { -1.0 },
            };
            for climbing in [true, false] {
                let from = Some(pose.pitch_rad + if climbing { 0.01 } else { -0.01 });
                let record = table.encode(pose, climbing);
                for (source, curve) in [(SlipSource::Mean, None), (SlipSource::Curve(7), Some(7))] {
                    for dir in [0, 1] {
                        let l = if dir == 0 { 0.1 } else { 0.1 * 2f64.sqrt() };
                        let exact = t
                            .edge_from_poses(CostModel::Proposed, l, from, Some(pose), source)
                            .unwrap()
                            .cost;
                        let got = f64::from(table.cost(record, dir, curve));
                        worst = worst.max((got - exact).abs() / exact);
                    }
                }
            }
        }
    }
    assert!(worst < 1e-4, "{worst:e}");
}

/// Worst relative error of table costs against the exact model over a
/// grid of edges (source pitch, destination pose, both lengths).
fn worst_cost_error(t: &Traversability) -> f64 {
    let table = CostTable::new(t, CostModel::Proposed, 0.1);
    let max_p = t.cost().max_pitch_rad;
    let max_r = t.cost().max_roll_rad;
    let mut worst: f64 = 0.0;
    for i in 0..=120 {
        for from_step in [-0.02, -0.004, 0.0, 0.003, 0.03] {
            for j in [0, 7, 20] {
                let pose = Pose {
                    pitch_rad: -max_p + 2.0 * max_p * f64::from(i) / 120.0,
                    roll_rad: max_r * f64::from(j) / 20.0,
                };
                let from = Some(pose.pitch_rad + from_step);
                for dir in [0, 1] {
                    let l = if dir == 0 { 0.1 } else { 0.1 * 2f64.sqrt() };
                    let record = if table.records_carry_slip() {
                        table.sand_record(t, pose.pitch_rad + from_step, pose, l)
                    } else {
                        table.encode(pose, climb_not_decreasing(from, pose.pitch_rad))
                    };
                    let exact = t
                        .edge_from_poses(CostModel::Proposed, l, from, Some(pose), SlipSource::Mean)
                        .unwrap()
                        .cost;
                    let got = f64::from(table.cost(record, dir, None));
                    worst = worst.max((got - exact).abs() / exact);
                }
            }
        }
    }
    worst
}

#[test]
fn the_sand_predictions_and_the_time_objective_price_as_their_exact_model() {
    let base = Profile::builtin_paper_cost().unwrap().traversability;
    for prediction in [
        SlipPrediction::Curves,
        SlipPrediction::Steady,
        SlipPrediction::Sand,
    ] {
        for (objective, bound) in [(SlipObjective::Distance, 1e-4f64), (SlipObjective::Time, 5e-4)] {
            // The sand's term is read at the pitch codes: its own bound.
            let bound = if prediction == SlipPrediction::Sand {
                bound.max(
                    SAND_TERM_BOUND + CostTable::new(&base, CostModel::Proposed, 0.1).carried_cost_step(),
                )
            } else {
                bound
            };
            let mut t = base.clone();
            let turn_weight = if prediction == SlipPrediction::Sand {
                0.0
            } else {
                2.0
            };
            t.set_cost(crate::model::CostParams {
                slip_prediction: prediction,
                slip_objective: objective,
                roll_scale: 0.5,
                w_distance: 0.05,
                turn_weight,
                ..*base.cost()
            })
            .unwrap();
            let worst = worst_cost_error(&t);
            assert!(worst < bound, "{prediction:?} {objective:?}: {worst:e}");
            assert!(worst > 0.0, "a table is not exact");
        }
    }
}

#[test]
fn the_sand_prediction_carries_its_slip_and_ignores_the_window_curve() {
    let mut t = Profile::builtin_paper_cost().unwrap().traversability;
    t.set_cost(crate::model::CostParams {
        slip_prediction: SlipPrediction::Sand,
        ..*t.cost()
    })
    .unwrap();
    let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    assert!(table.records_carry_slip() && !table.needs_climb_bit());
    let pose = Pose {
        roll_rad: 0.0,
        pitch_rad: -0.1,
    };
    // Onto a steeper climb the imposed rate is positive, so the sand
    // slips less than its steady value there; off it, more.
    let steady = crate::model::sand::steady_slip(t.curves(), t.rover(), -0.1);
    let onto = t.sand_slip(Some(-0.09), -0.1, 0.1);
    let off = t.sand_slip(Some(-0.11), -0.1, 0.1);
    assert!(onto < steady && steady < off, "{onto} {steady} {off}");
    // The record carries the slip term; a selected curve changes nothing.
    let term = t.sand_term(Some(-0.09), -0.1, 0.1);
    let expected = 0.1 * (0.2 + term) as f32;
    let record = table.encode_term(pose, term);
    let cost = table.cost(record, 0, None);
    assert!((cost - expected).abs() < 2e-5 * expected, "{cost} vs {expected}");
    assert_eq!(table.cost(record, 0, Some(3)), cost);
    assert_eq!(table.slip(record, None), None);
    assert_eq!(table.decode(record), None);
}

#[test]
fn rounding_up_never_lowers_a_cost() {
    for v in [0.1, 0.02, 1.0 / 3.0, 0.141_421_356_237_309_5, 123.456_789] {
        let r = round_up_f32(v);
        assert!(f64::from(r) >= v);
        assert!(f64::from(r) - v < 1e-6 * v.max(1.0));
    }
}

#[test]
fn a_record_within_an_error_box_is_the_record_of_every_pose_in_it() {
    let t = Profile::builtin_paper_cost().unwrap().traversability;
    let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    let mut decided = 0;
    for i in 0..2000 {
        let pose = Pose {
            roll_rad: -0.15 + 1.5e-4 * f64::from(i),
            pitch_rad: 0.17 - 1.7e-4 * f64::from(i),
        };
        // No error: exactly `encode`.
        assert_eq!(
            table.encode_within(pose, i % 2 == 0, 0.0, 0.0),
            Some(table.encode(pose, i % 2 == 0))
        );
        let (ep, er) = (1e-6, 5e-7);
        if let Some(r) = table.encode_within(pose, true, ep, er) {
            decided += 1;
            for (dp, dr) in [(-ep, -er), (ep, er), (-ep, er), (ep, -er), (0.3 * ep, -0.6 * er)] {
                let inside = Pose {
                    roll_rad: pose.roll_rad + pose.roll_rad.signum() * dr,
                    pitch_rad: pose.pitch_rad + dp,
                };
                assert_eq!(table.encode(inside, true), r, "{i}");
            }
        }
    }
    // A box of a fifth of a pitch step and a tenth of a roll step
    // straddles a boundary now and then, not mostly.
    assert!((1000..2000).contains(&decided), "{decided}");
}

#[test]
fn records_round_trip_to_within_half_a_step_and_none_is_distinct() {
    let t = Profile::builtin_paper_cost().unwrap().traversability;
    let table = CostTable::new(&t, CostModel::Classical, 0.1);
    let pose = Pose {
        roll_rad: -0.1234,
        pitch_rad: 0.0567,
    };
    let back = table.decode(table.encode(pose, false)).unwrap();
    assert!((back.pitch_rad - pose.pitch_rad).abs() <= table.pitch_step_rad / 2.0 + 1e-15);
    assert!((back.roll_rad - pose.roll_rad.abs()).abs() <= table.roll_step_rad / 2.0 + 1e-15);
    let extreme = Pose {
        roll_rad: t.cost().max_roll_rad,
        pitch_rad: t.cost().max_pitch_rad,
    };
    assert!(table.encode(extreme, true).exists());
    assert_eq!(table.cost(EdgeRecord::NONE, 0, None), f32::INFINITY);
    assert_eq!(table.decode(EdgeRecord::NONE), None);
}

#[test]
fn a_new_kappa_changes_only_the_mean_sets() {
    let mut t = Profile::builtin_paper_cost().unwrap().traversability;
    let mut table = CostTable::new(&t, CostModel::Proposed, 0.1);
    let record = table.encode(
        Pose {
            roll_rad: 0.0,
            pitch_rad: -0.05,
        },
        true,
    );
    let (mean0, curve0) = (
        table.slip(record, None).unwrap(),
        table.slip(record, Some(2)).unwrap(),
    );
    t.set_risk_std(2.0).unwrap();
    table.set_risk_std(&t);
    assert_eq!(table, CostTable::new(&t, CostModel::Proposed, 0.1));
    let mut other = CostTable::new(&t, CostModel::Classical, 0.5);
    other.refill(&t, CostModel::Proposed, 0.1);
    assert_eq!(other, table);
    assert!(table.slip(record, None).unwrap() > mean0);
    assert_eq!(table.slip(record, Some(2)).unwrap(), curve0);
}

/// The sand profiles the sand table is checked on: the default, and the
/// paper's rover and weights with the sand's prediction per metre, with
/// and without the rate term.
fn sand_profiles() -> Vec<Traversability> {
    let default = Profile::builtin().unwrap().traversability;
    let paper = Profile::builtin_paper_cost().unwrap().traversability;
    let mut along_edge = default.clone();
    along_edge
        .set_cost(crate::model::CostParams {
            slip_along: crate::model::SlipAlong::Edge,
            ..*default.cost()
        })
        .unwrap();
    let mut out = vec![default, along_edge];
    for (objective, rate_weight) in [(SlipObjective::Distance, 0.0), (SlipObjective::Time, 0.5)] {
        let mut t = paper.clone();
        t.set_cost(crate::model::CostParams {
            slip_prediction: SlipPrediction::Sand,
            slip_objective: objective,
            rate_weight,
            ..*paper.cost()
        })
        .unwrap();
        out.push(t);
    }
    out
}

#[test]
fn sand_terms_from_the_pitch_codes_are_within_the_stated_bound_of_the_exact_term() {
    let mut rng = crate::rng::SplitMix64::new(21);
    for t in sand_profiles() {
        let table = CostTable::new(&t, CostModel::Proposed, 0.1);
        assert!(table.records_carry_slip());
        let (max, w_d) = (t.cost().max_pitch_rad, t.cost().w_distance);
        let (mut worst, mut worst_record): (f64, f64) = (0.0, 0.0);
        // Sources beyond the limits too (only the destination is bound),
        // and small changes, where the imposed rate is near the curves'.
        for i in 0..200_000 {
            let to = max * (2.0 * rng.next_f64() - 1.0);
            let from = if i % 2 == 0 {
                1.3 * max * (2.0 * rng.next_f64() - 1.0)
            } else {
                (to + 0.02 * (2.0 * rng.next_f64() - 1.0)).clamp(-1.3 * max, 1.3 * max)
            };
            let l = if i % 3 == 0 { 0.1 * 2f64.sqrt() } else { 0.1 };
            let exact = t.sand_term(Some(from), to, l);
            let got = table.term_by_code(&t, table.source_of(from), table.pitch_code(to), l);
            worst = worst.max((got - exact).abs() / (w_d + exact));
            let pose = Pose {
                roll_rad: 0.0,
                pitch_rad: to,
            };
            let dir = usize::from(l > 0.1 + 1e-9);
            let record = table.sand_record(&t, from, pose, l);
            let carried = f64::from(table.cost(record, dir, None)) / l - w_d;
            worst_record = worst_record.max((carried - exact).abs() / (w_d + exact));
        }
        assert!(worst > 0.0 && worst <= SAND_TERM_BOUND, "{worst:e}");
        let bound = SAND_TERM_BOUND + 2.0 * table.carried_cost_step() + 1e-6;
        assert!(worst_record <= bound, "{worst_record:e} > {bound:e}");
    }
}

#[test]
fn a_sand_record_decided_by_error_boxes_is_the_record_of_every_pose_inside_them() {
    let mut rng = crate::rng::SplitMix64::new(8);
    let t = Profile::builtin().unwrap().traversability;
    let table = CostTable::new(&t, CostModel::Proposed, 0.1);
    let max = t.cost().max_pitch_rad;
    let (mut decided, mut undecided) = (0, 0);
    for _ in 0..20_000 {
        let pose = Pose {
            pitch_rad: 0.99 * max * (2.0 * rng.next_f64() - 1.0),
            roll_rad: 0.1 * rng.next_f64(),
        };
        let from = 1.1 * max * (2.0 * rng.next_f64() - 1.0);
        // Boxes of up to a code step, so that both outcomes happen.
        let step = table.pitch_step_rad;
        let errs = (
            0.2 * step * rng.next_f64(),
            0.2 * table.roll_step_rad * rng.next_f64(),
        );
        let from_err = 0.2 * step * rng.next_f64();
        let Some(record) = table.sand_record_within(&t, (from, from_err), pose, errs, 0.1) else {
            undecided += 1;
            continue;
        };
        decided += 1;
        for _ in 0..4 {
            let u = |r: &mut crate::rng::SplitMix64| 2.0 * r.next_f64() - 1.0;
            let inside = Pose {
                pitch_rad: pose.pitch_rad + errs.0 * u(&mut rng),
                roll_rad: (pose.roll_rad.abs() + errs.1 * u(&mut rng)).max(0.0),
            };
            let from_inside = from + from_err * u(&mut rng);
            assert_eq!(record, table.sand_record(&t, from_inside, inside, 0.1));
        }
    }
    assert!(decided > 1_000 && undecided > 1_000, "{decided} {undecided}");
}
