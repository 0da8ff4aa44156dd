//! `slipnav terrain`: generate a test environment and write it as `.asc`.

use super::CliResult;
use super::common::{GeneratedArgs, load_profile, outln, write_text};
use clap::Args;
use slipnav::terrain;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct TerrainArgs {
    #[command(flatten)]
    pub generated: GeneratedArgs,
    /// Output ESRI ASCII grid.
    #[arg(long, value_name = "FILE.asc")]
    pub out: PathBuf,
}

pub fn run(args: &TerrainArgs, profile_path: Option<&Path>) -> CliResult {
    let profile = load_profile(profile_path)?;
    let spec = args.generated.spec(&profile);
    let dem = terrain::generate(&spec).map_err(|e| format!("cannot generate terrain: {e}"))?;
    write_text(&args.out, &terrain::write_ascii_grid(&dem))?;
    let z = dem.elevations_m();
    let lo = z.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    outln!(
        "wrote {}: {} terrain, seed {}, {} x {} cells at {} m, elevation {:.3} .. {:.3} m",
        args.out.display(),
        spec.kind.name(),
        spec.seed,
        dem.rows(),
        dem.cols(),
        dem.resolution_m(),
        lo,
        hi
    );
    Ok(())
}
