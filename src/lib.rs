//! slipnav: slip-rate-aware path planning for wheeled rovers on sandy
//! terrain, after Sakayori & Ishigami, Frontiers in Robotics and AI (2024).
//!
//! Pure cores (`model`, `terrain`, `plan`, `estimate`, `sim`, `fit`)
//! compute what `MODEL.md` specifies; `config` builds their parameters
//! from TOML profiles. The library core builds without default features
//! (README, "Embedding the planner"); `fit` needs the `fit` feature and
//! `nodes` (the roles over iceoryx2) the `ipc` feature. Every public item
//! is documented.

#![warn(missing_docs)]

#[cfg(feature = "harness")]
pub mod bench;
pub mod config;
pub mod estimate;
#[cfg(feature = "fit")]
pub mod fit;
pub mod model;
#[cfg(feature = "ipc")]
pub mod nodes;
pub mod plan;
pub mod rng;
pub mod sim;
#[cfg(all(feature = "system", feature = "synthetic-terrain"))]
pub mod study;
#[cfg(feature = "system")]
pub mod system;
pub mod terrain;
pub mod text;
