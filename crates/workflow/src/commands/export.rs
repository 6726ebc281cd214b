//! `sheetflow export`: a run folder as files for other tools.

use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;

/// What `sheetflow export` writes.
#[derive(Subcommand)]
pub enum Export {
    /// ParaView files (XML VTK) of a coupled run's snapshots, fluid profiles and walls, with a
    /// .pvd time series, into RUN_DIR/vtk.
    Vtk {
        /// The run folder (it holds case.toml and snapshots/).
        run: PathBuf,
    },
}

/// Writes the export and says where it went.
pub fn execute(what: Export) -> Result<ExitCode> {
    match what {
        Export::Vtk { run } => {
            let e = sheetflow::export::vtk(&run)?;
            println!(
                "{} snapshots exported to {}; open {} in ParaView",
                e.snapshots,
                e.dir.display(),
                e.series.display()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
