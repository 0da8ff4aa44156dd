//! A planning method of a study: a cost model and the options that the
//! ablations vary, written as `NAME[:key=value;...]` on the command line.
//!
//! Names: `classical` (eq. 8), `paper` (eq. 16 exactly as the paper and
//! MODEL.md section 4 have it: the curves in the profile's `signed` or
//! `all` mode, slip per metre of distance, `N_s = 1`, the profile's `w_d`
//! and `W_s`, no roll scale, turn, rate or risk term:
//! [`CostParams::with_paper_options`](crate::model::CostParams::with_paper_options)), `proposed` (the proposed cost as the profile configures it: what
//! `slipnav run` uses by default), `oracle` (a bound: the planner knows the
//! true DEM and the true sand, predicts slip as the sand produces it and
//! minimises slip over driving time alone: `prior=truth`, `belief=truth`,
//! `predict=sand`, `objective=time`, `ws=1`, `wd=0.02`). Keys override one
//! option each:
//!
//! | key | value | what it changes |
//! |---|---|---|
//! | `cost` | `proposed`, `classical` | the cost model |
//! | `mode` | `signed`, `all` | which curves apply (MODEL.md section 3) |
//! | `wd`, `ws`, `ns` | number | `w_d`, `W_s`, `N_s` |
//! | `window` | metres | the transient window's radius (0: off) |
//! | `risk` | number | `kappa` of the risk term |
//! | `predict` | `curves`, `steady`, `sand` | what `s_j` is (`SlipPrediction`) |
//! | `objective` | `distance`, `time` | slip per metre or per second (`SlipObjective`) |
//! | `roll` | number | `rho`, the scale of the proposed roll term |
//! | `turn` | number | `w_t`, the weight of the turn term |
//! | `rate` | number | `w_r`, the weight of the rate term (with `predict=sand`) |
//! | `search` | `grid`, `heading` | the planner's search: cells, or cells and headings with turns priced (docs/closed-loop.md, "Heading-aware search") |
//! | `corners` | `cut`, `strict` | whether a rover that crossed a diagonal move's corner into the cell beside it keeps its path (`planner.cut-corners`) |
//! | `horizon` | metres | how far from the rover the heading-aware search prices turns (0: the whole route; `planner.heading-horizon-m`) |
//! | `along` | `destination`, `edge` | where the sand's slip is taken: at the destination, or the mean of both ends (with `predict=sand`) |
//! | `prior` | `smoothed`, `truth`, or cells | what the planner knows before the rover sees it: the producer's smoothed prior, the true DEM, or a box filter of that radius |
//! | `belief` | `profile`, `truth` | the planner's curves: its profile's, or the true sand's |

use crate::config::Profile;
use crate::model::{CostModel, CurveMode, SlipAlong, SlipObjective, SlipPrediction, Traversability};
use crate::plan::SearchKind;
use crate::system::producer::RevealRule;

/// One method of a study, parsed from its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// The label it was given, as the tables print it.
    pub label: String,
    /// The cost the planner minimises.
    pub cost_model: CostModel,
    /// Whether this is the paper's cost as MODEL.md fixes it (the preset
    /// `paper`): the profile's own cost options are then reset to the
    /// paper's before the keys apply.
    paper: bool,
    overrides: Vec<Override>,
    /// Radius of the prior's box filter, cells (0: the true DEM).
    pub prior_smoothing_cells: usize,
    /// The planner believes the true sand's curves.
    pub belief_is_truth: bool,
    /// The planner's search (`None`: its profile's).
    pub search: Option<SearchKind>,
    /// Whether a rover that cut a corner keeps its path (`None`: its profile's).
    pub cut_corners: Option<bool>,
    /// The heading-aware search's horizon, metres (`None`: its profile's).
    pub heading_horizon_m: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Override {
    CurveMode(CurveMode),
    WDistance(f64),
    WSlip(f64),
    NSlip(f64),
    Window(f64),
    Risk(f64),
    Predict(SlipPrediction),
    Objective(SlipObjective),
    RollScale(f64),
    TurnWeight(f64),
    RateWeight(f64),
    Along(SlipAlong),
}

impl Method {
    /// Parses `NAME[:key=value;...]`; the error names the part refused.
    pub fn parse(label: &str) -> Result<Self, String> {
        let (name, keys) = label.split_once(':').unwrap_or((label, ""));
        let (cost_model, paper) = match name {
            "classical" => (CostModel::Classical, false),
            "paper" => (CostModel::Proposed, true),
            "proposed" | "oracle" => (CostModel::Proposed, false),
            other => {
                return Err(format!(
                    "method {label:?}: unknown name {other:?} (classical, paper, proposed or oracle)"
                ));
            }
        };
        // The oracle's options come first, so that keys can still change them.
        let preset = if name == "oracle" {
            "prior=truth;belief=truth;predict=sand;objective=time;ws=1;wd=0.02;"
        } else {
            ""
        };
        let keys = format!("{preset}{keys}");
        let mut method = Self {
            label: label.to_string(),
            cost_model,
            paper,
            overrides: Vec::new(),
            prior_smoothing_cells: RevealRule::DEFAULT.prior_smoothing_cells,
            belief_is_truth: false,
            search: None,
            cut_corners: None,
            heading_horizon_m: None,
        };
        for pair in keys.split(';').filter(|p| !p.is_empty()) {
            let (key, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("method {label:?}: {pair:?} is not key=value"))?;
            let number = || {
                value
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("method {label:?}: {key} must be a number, got {value:?}"))
            };
            match key {
                "cost" => {
                    method.cost_model = CostModel::from_name(value).ok_or_else(|| {
                        format!("method {label:?}: cost must be proposed or classical, got {value:?}")
                    })?;
                }
                "mode" => {
                    let mode = CurveMode::from_name(value).ok_or_else(|| {
                        format!("method {label:?}: mode must be signed or all, got {value:?}")
                    })?;
                    method.overrides.push(Override::CurveMode(mode));
                }
                "wd" => method.overrides.push(Override::WDistance(number()?)),
                "ws" => method.overrides.push(Override::WSlip(number()?)),
                "ns" => method.overrides.push(Override::NSlip(number()?)),
                "window" => method.overrides.push(Override::Window(number()?)),
                "risk" => method.overrides.push(Override::Risk(number()?)),
                "roll" => method.overrides.push(Override::RollScale(number()?)),
                "turn" => method.overrides.push(Override::TurnWeight(number()?)),
                "rate" => method.overrides.push(Override::RateWeight(number()?)),
                "search" => {
                    method.search = Some(SearchKind::parse(value).ok_or_else(|| {
                        format!("method {label:?}: search must be grid or heading, got {value:?}")
                    })?);
                }
                "horizon" => {
                    let metres = number()?;
                    if !(0.0..=1000.0).contains(&metres) {
                        return Err(format!(
                            "method {label:?}: horizon must be 0 to 1000 m, got {value:?}"
                        ));
                    }
                    method.heading_horizon_m = Some(metres);
                }
                "corners" => {
                    method.cut_corners = Some(match value {
                        "cut" => true,
                        "strict" => false,
                        _ => {
                            return Err(format!(
                                "method {label:?}: corners must be cut or strict, got {value:?}"
                            ));
                        }
                    });
                }
                "along" => {
                    let a = SlipAlong::from_name(value).ok_or_else(|| {
                        format!("method {label:?}: along must be destination or edge, got {value:?}")
                    })?;
                    method.overrides.push(Override::Along(a));
                }
                "predict" => {
                    let p = SlipPrediction::from_name(value).ok_or_else(|| {
                        format!("method {label:?}: predict must be curves, steady or sand, got {value:?}")
                    })?;
                    method.overrides.push(Override::Predict(p));
                }
                "objective" => {
                    let o = SlipObjective::from_name(value).ok_or_else(|| {
                        format!("method {label:?}: objective must be distance or time, got {value:?}")
                    })?;
                    method.overrides.push(Override::Objective(o));
                }
                "prior" => {
                    method.prior_smoothing_cells = match value {
                        "smoothed" => RevealRule::DEFAULT.prior_smoothing_cells,
                        "truth" => 0,
                        cells => cells.parse().map_err(|_| {
                            format!("method {label:?}: prior must be smoothed, truth or a radius in cells, got {value:?}")
                        })?,
                    };
                }
                "belief" => {
                    method.belief_is_truth = match value {
                        "profile" => false,
                        "truth" => true,
                        _ => {
                            return Err(format!(
                                "method {label:?}: belief must be profile or truth, got {value:?}"
                            ));
                        }
                    };
                }
                _ => return Err(format!("method {label:?}: unknown key {key:?}")),
            }
        }
        Ok(method)
    }

    /// Whether `W_s` is one of its options (a W_s sweep varies it): the
    /// proposed cost without a `ws` key of its own.
    pub fn sweeps_w_slip(&self) -> bool {
        self.cost_model == CostModel::Proposed
            && !self.overrides.iter().any(|o| matches!(o, Override::WSlip(_)))
    }

    /// The planner's model: `planner`'s profile (or the true sand's curves
    /// with `belief=truth`), reset to the paper's cost for `paper`, with the
    /// keys applied and `w_slip` (if given and the method sweeps it).
    pub fn traversability(
        &self,
        planner: &Profile,
        truth: &Profile,
        w_slip: Option<f64>,
    ) -> Result<Traversability, String> {
        let base = &planner.traversability;
        let curves = if self.belief_is_truth {
            truth.traversability.curves().clone()
        } else {
            base.curves().clone()
        };
        let mut cost = *base.cost();
        if self.paper {
            cost = cost.with_paper_options();
        }
        if let Some(ws) = w_slip.filter(|_| self.sweeps_w_slip()) {
            cost.w_slip = ws;
        }
        for o in &self.overrides {
            match *o {
                Override::CurveMode(mode) => cost.curve_mode = mode,
                Override::WDistance(v) => cost.w_distance = v,
                Override::WSlip(v) => cost.w_slip = v,
                Override::NSlip(v) => cost.n_slip = v,
                Override::Window(v) => cost.transient_radius_m = v,
                Override::Risk(v) => cost.risk_std = v,
                Override::Predict(p) => cost.slip_prediction = p,
                Override::Objective(o) => cost.slip_objective = o,
                Override::RollScale(v) => cost.roll_scale = v,
                Override::TurnWeight(v) => cost.turn_weight = v,
                Override::RateWeight(v) => cost.rate_weight = v,
                Override::Along(a) => cost.slip_along = a,
            }
        }
        Traversability::new(*base.rover(), cost, curves).map_err(|e| format!("method {:?}: {e}", self.label))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_override_one_option_each_and_bad_ones_are_named() {
        let profile = Profile::builtin().unwrap();
        let m = Method::parse("paper:wd=0.02;window=0;prior=truth").unwrap();
        assert_eq!(m.cost_model, CostModel::Proposed);
        assert_eq!(m.prior_smoothing_cells, 0);
        assert!(m.sweeps_w_slip());
        let t = m.traversability(&profile, &profile, Some(0.9)).unwrap();
        assert_eq!(t.cost().w_distance, 0.02);
        assert_eq!(t.cost().transient_radius_m, 0.0);
        assert_eq!(t.cost().w_slip, 0.9);
        let h = Method::parse("classical:search=grid;corners=strict;horizon=0").unwrap();
        assert_eq!(
            (h.search, h.cut_corners, h.heading_horizon_m),
            (Some(SearchKind::Grid), Some(false), Some(0.0))
        );
        let c = Method::parse("classical").unwrap();
        assert!(!c.sweeps_w_slip());
        assert!(!Method::parse("proposed:ws=0.3").unwrap().sweeps_w_slip());
        for (bad, named) in [
            ("fastest", "unknown name"),
            ("paper:wd", "key=value"),
            ("paper:wd=x", "wd must be a number"),
            ("paper:colour=red", "unknown key"),
            ("paper:prior=blurry", "prior must be"),
            ("classical:search=lattice", "search must be grid or heading"),
            ("classical:corners=round", "corners must be cut or strict"),
            ("classical:horizon=-1", "horizon must be 0 to 1000 m"),
        ] {
            let e = Method::parse(bad).unwrap_err();
            assert!(e.contains(named), "{bad}: {e}");
        }
        // The preset is the paper's cost whatever the profile's default is,
        // and profiles/paper-cost.toml is the same cost for `slipnav run`.
        let paper = Method::parse("paper")
            .unwrap()
            .traversability(&profile, &profile, None)
            .unwrap();
        let overlay = Profile::builtin_paper_cost().unwrap();
        assert_eq!(paper.cost(), overlay.traversability.cost());
        assert_eq!(paper.cost().n_slip, 1.0);
        assert_eq!(paper.cost().slip_prediction, SlipPrediction::Curves);
        assert_ne!(profile.traversability.cost(), paper.cost());
        // A value out of the model's range is refused by the model's check.
        let e = Method::parse("paper:wd=0")
            .unwrap()
            .traversability(&profile, &profile, None)
            .unwrap_err();
        assert!(e.contains("w_distance"), "{e}");
    }
}
