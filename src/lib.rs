//! slipnav: slip-rate-aware path planning for wheeled rovers on sandy
//! terrain, after Sakayori & Ishigami, Frontiers in Robotics and AI (2024).
//!
//! Pure cores (`model`, `terrain`, `plan`, `fit`) compute what `MODEL.md`
//! specifies; `config` builds their parameters from TOML profiles.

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
pub mod terrain;
