//! The `slipnav` binary: argument parsing and subcommands (see cli.rs).

mod cli;
#[path = "../bench/measure.rs"]
mod measure;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
