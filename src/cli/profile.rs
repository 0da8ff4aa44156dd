//! `slipnav profile`: the resolved profile with every default filled in.

use super::CliResult;
use super::common::{load_profile, out, outln};
use clap::Args;
use std::path::Path;

#[derive(Debug, Args)]
pub struct ProfileArgs {
    /// Print JSON (the contract keys) instead of TOML.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ProfileArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&profile.to_json()?)?);
    } else {
        out!("{}", profile.to_toml()?);
    }
    Ok(())
}
