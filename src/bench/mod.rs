//! The benchmark harness that `slipnav bench replan` and the `bench/`
//! targets share (feature `harness`): the replanning scenarios, the
//! baselines they are compared with, and the measuring edge (a counting
//! allocator, a wall-clock meter, the percentile of every reported
//! figure). Not a pure core: the clock and the `unsafe` allocator live
//! here so that `plan` never touches them (ARCHITECTURE.md, "Pure cores").

pub mod baseline;
pub mod measure;
pub mod scenario;
