//! The resolved profile ([`Profile`]): the rover, its cost model and
//! curves, the default map ([`MapDefaults`]) and the planner's budget, and
//! why a profile could not be used ([`ProfileError`]).

use crate::model::Traversability;
use crate::plan::budget::PlannerConfig;
use thiserror::Error;

/// Why a profile could not be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The file could not be read.
    #[error("cannot read profile {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why not.
        reason: String,
    },
    /// Not TOML, an unknown key or a value of the wrong type.
    #[error("profile {origin}: {reason}")]
    Syntax {
        /// Where the text came from (a path, or a name).
        origin: String,
        /// What the parser said, on one line.
        reason: String,
    },
    /// A value outside its plausible range, or an inconsistent one.
    #[error("profile {origin}: {key} {reason}")]
    Invalid {
        /// Where the text came from.
        origin: String,
        /// The key, e.g. `cost.w-slip`.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The profile could not be written as TOML or JSON.
    #[error("cannot write profile {name:?}: {reason}")]
    Write {
        /// The profile's name.
        name: String,
        /// Why not.
        reason: String,
    },
}

/// Default map and mission of a profile (the paper's section 4.3 set-up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapDefaults {
    /// Side of a generated map, metres.
    pub size_m: f64,
    /// Cell size, metres.
    pub resolution_m: f64,
    /// Start `[x, y]`, metres.
    pub start_m: [f64; 2],
    /// Goal `[x, y]`, metres.
    pub goal_m: [f64; 2],
}

/// A resolved, validated profile: the rover, its cost model and curves,
/// the default map and the planner's budget.
///
/// ```
/// use slipnav::config::Profile;
///
/// let builtin = Profile::builtin()?;
/// // A profile holds only the keys it changes; the rest are built in.
/// let custom = Profile::from_toml_str("name = \"soft\"\n[cost]\nw-slip = 0.8\n", "example")?;
/// assert_eq!(custom.traversability.cost().w_slip, 0.8);
/// assert_eq!(custom.traversability.rover(), builtin.traversability.rover());
/// // It writes back as a complete profile that loads to the same values.
/// let again = Profile::from_toml_str(&custom.to_toml()?, "round trip")?;
/// assert_eq!(again, custom);
/// // A value outside its plausible range is refused by name.
/// let refused = Profile::from_toml_str("[cost]\nw-slip = 2\n", "bad").unwrap_err();
/// assert!(refused.to_string().contains("cost.w-slip"), "{refused}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The profile's name.
    pub name: String,
    /// The rover, cost and curves.
    pub traversability: Traversability,
    /// Default map and mission.
    pub map: MapDefaults,
    /// The incremental planner's budget and tuning.
    pub planner: PlannerConfig,
}
