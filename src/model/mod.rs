//! The paper's math, pure: slip (eq. 1-4), traction force (eq. 7), slip
//! curves (eq. 15, 17-21), rover pose on the DEM (eq. 9-14) and the edge
//! costs (eq. 8, 16), as fixed by MODEL.md. No I/O, no clocks.

pub mod bounds;
pub mod cost;
pub mod curve;
pub mod pose;
pub mod rover;
pub mod sand;
pub mod slip;
pub mod stencil;
pub mod traction;

pub use bounds::{ParamError, Range};
pub use cost::{
    CostModel, CostParams, EdgeEval, SlipAlong, SlipObjective, SlipPrediction, SlipSource, Traversability,
    edge_cost,
};
pub use curve::{Curve, CurveError, CurveMode, CurveModel, CurveSet, OutputUnit, RateBracket, SlipStats};
pub use pose::{GridView, HeightRegion, Heights, Pose, pose_at, pose_at_point, pose_facing};
pub use rover::RoverParams;
pub use stencil::{PoseEstimate, PoseStencil};
