//! Profile loader: TOML parameter files (profiles/) into the model's typed
//! parameters. Strict: unknown keys are refused, every value is checked
//! against a plausible range ([`bounds`](crate::model::bounds)) with an error naming the key. A
//! profile need only hold the keys it changes; the rest come from the
//! built-in `paper-rover` profile, which is `profiles/paper-rover.toml`
//! compiled in.
//!
//! One description of the file: the `*File` structs below are read and
//! written by serde (TOML both ways with the `toml` crate, and the
//! `profile --json` contract, the same keys in snake_case), and
//! `validate` is the only place that checks them.

mod file;
mod load;
mod profile;
mod validate;
mod write;

pub use load::{PAPER_COST_TOML, PAPER_ROVER_TOML};
pub use profile::{MapDefaults, Profile, ProfileError};
pub use write::curves_to_toml;

#[cfg(test)]
mod tests;
