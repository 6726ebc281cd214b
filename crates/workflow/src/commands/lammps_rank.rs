//! `sheetflow lammps-rank --connect ADDRESS`: one MPI process of a coupled run on the LAMMPS
//! engine, started by the run itself through `mpirun` or `srun` (not by hand). It connects to
//! the run at ADDRESS and integrates its share of the grains (`coupling::lammps::rank`).

use anyhow::Result;
use std::process::ExitCode;

/// The arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The run's address, host:port.
    #[arg(long)]
    connect: String,
}

/// Runs the process to the run's end.
pub fn execute(args: Args) -> Result<ExitCode> {
    coupling::lammps::rank::main(&args.connect)?;
    Ok(ExitCode::SUCCESS)
}
