//! The roles' cores without IPC and without a clock: the planner core, the
//! map producer's core, the follower and checkpoint of the simulated rover,
//! the estimator's messages, the flight recorder's format and its replay,
//! the run record, and the lockstep loop that steps them all on sim time
//! (`slipnav run --lockstep`, `slipnav study`). `nodes` feeds the same
//! cores from iceoryx2 services.

pub mod checkpoint;
pub mod follower;
pub mod lockstep;
pub mod planner;
pub mod producer;
pub mod recording;
pub mod replay;
pub mod run_record;
pub mod slot_file;
pub mod telemetry;
