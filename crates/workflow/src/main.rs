//! The `sheetflow` command-line program: parses the command line and hands it to the
//! subcommand's module (`commands/`).

mod commands;

use clap::Parser;
use std::process::ExitCode;

/// sheetflow: a 3-D DEM numerical movable bed (Harada & Gotoh) for graded sediment in
/// oscillatory sheet flow.
#[derive(Parser)]
#[command(name = "sheetflow", version, about)]
struct Cli {
    #[command(subcommand)]
    command: commands::Command,
}

fn main() -> ExitCode {
    match commands::execute(Cli::parse().command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
