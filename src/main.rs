//! The `slipnav` binary: argument parsing and subcommands (see cli.rs).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
