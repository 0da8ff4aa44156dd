//! Loading a profile: TOML text laid over the built-in `paper-rover`
//! profile (`profiles/paper-rover.toml` compiled in) table by table, then
//! read strictly and validated; from a file, a string or built in.

use super::file::ProfileFile;
use super::profile::{Profile, ProfileError};
use super::validate::validate;
use crate::text::one_line;
use std::path::Path;

/// The built-in profile.
pub const PAPER_ROVER_TOML: &str = include_str!("../../profiles/paper-rover.toml");

/// The overlay that turns the built-in cost into the paper's own (eq. 16).
pub const PAPER_COST_TOML: &str = include_str!("../../profiles/paper-cost.toml");

/// Overlays `top` on `base`: tables merge key by key, anything else
/// (values, arrays such as `curves`) replaces. Iterative, depth-bounded by
/// the document.
fn overlay(base: &mut toml::Table, top: toml::Table) {
    let mut stack = vec![(base, top)];
    while let Some((into, from)) = stack.pop() {
        let mut nested = toml::Table::new();
        for (key, value) in from {
            match value {
                toml::Value::Table(t) if into.get(&key).is_some_and(toml::Value::is_table) => {
                    nested.insert(key, toml::Value::Table(t));
                }
                v => {
                    into.insert(key, v);
                }
            }
        }
        // `iter_mut` hands out disjoint borrows, so nested pairs can be queued.
        for (key, value) in into.iter_mut() {
            if let (toml::Value::Table(inner), Some(toml::Value::Table(t))) =
                (value, nested.remove(key.as_str()))
            {
                stack.push((inner, t));
            }
        }
    }
}

impl Profile {
    /// The built-in `paper-rover` profile.
    ///
    /// ```
    /// use slipnav::config::Profile;
    ///
    /// let p = Profile::builtin()?;
    /// assert_eq!(p.name, "paper-rover");
    /// assert_eq!(p.traversability.rover().mass_kg, 38.5);
    /// assert_eq!(p.traversability.curves().len(), 10);
    /// assert_eq!(p.map.start_m, [1.0, 1.0]);
    /// # Ok::<(), slipnav::config::ProfileError>(())
    /// ```
    pub fn builtin() -> Result<Self, ProfileError> {
        Self::from_toml_str("", "built-in paper-rover")
    }

    /// The built-in profile with the paper's own cost
    /// (`profiles/paper-cost.toml`): the fidelity reference.
    pub fn builtin_paper_cost() -> Result<Self, ProfileError> {
        Self::from_toml_str(PAPER_COST_TOML, "built-in paper-cost")
    }

    /// Loads a profile file over the built-in defaults.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use std::path::Path;
    ///
    /// let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    /// let p = Profile::load(&dir.join("paper-rover.toml"))?;
    /// assert_eq!(p, Profile::builtin()?);
    /// let e = Profile::load(&dir.join("absent.toml")).unwrap_err();
    /// assert!(e.to_string().starts_with("cannot read profile "), "{e}");
    /// # Ok::<(), slipnav::config::ProfileError>(())
    /// ```
    pub fn load(path: &Path) -> Result<Self, ProfileError> {
        let text = std::fs::read_to_string(path).map_err(|e| ProfileError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Loads the profile at `path`, or the built-in one for `None`.
    pub fn load_or_builtin(path: Option<&Path>) -> Result<Self, ProfileError> {
        match path {
            Some(p) => Self::load(p),
            None => Self::builtin(),
        }
    }

    /// Parses profile text laid over the built-in defaults; `origin` names
    /// it in errors.
    ///
    /// ```
    /// use slipnav::config::Profile;
    ///
    /// let p = Profile::from_toml_str("[limits]\nmax-roll-deg = 12\n", "example")?;
    /// assert_eq!(p.traversability.cost().max_roll_rad, 12f64.to_radians());
    /// let e = Profile::from_toml_str("[rover]\nmass-kg = -1\n", "bad.toml").unwrap_err();
    /// assert_eq!(e.to_string(), "profile bad.toml: rover.mass-kg must be in (0, 10000], got -1");
    /// let e = Profile::from_toml_str("[limits]\nmax-roll-deg = 95\n", "bad.toml").unwrap_err();
    /// assert_eq!(e.to_string(), "profile bad.toml: limits.max-roll-deg must be in (0, 90], got 95");
    /// # Ok::<(), slipnav::config::ProfileError>(())
    /// ```
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ProfileError> {
        let syntax = |origin: &str, e: toml::de::Error| ProfileError::Syntax {
            origin: origin.to_string(),
            // toml's messages span lines; keep the first, which names the
            // line and the problem, and the message proper.
            reason: one_line(&e.to_string()),
        };
        let mut merged: toml::Table =
            toml::from_str(PAPER_ROVER_TOML).map_err(|e| syntax("built-in paper-rover", e))?;
        let top: toml::Table = toml::from_str(text).map_err(|e| syntax(origin, e))?;
        overlay(&mut merged, top);
        let file: ProfileFile = toml::Value::Table(merged)
            .try_into()
            .map_err(|e| syntax(origin, e))?;
        validate(&file, origin)
    }
}
