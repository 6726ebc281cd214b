//! A coupled run's folder as typed files, each written and read by the same code: the
//! summary (`summary.json`, [`CoupledSummary`]) and, through [`crate::run::coupled`], the
//! checkpoint. Readers (`post`, `export`, `check`) get these structs, never untyped JSON; a
//! file that is there but does not read is an error that names it. The reports of
//! `validate fluid` and `chart speed-accuracy` read back through [`read_json`] too.

use crate::files::{read_json, write_atomically};
use crate::run::force_budget;
use crate::run::schedule::Schedule;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The summary's file name in a run folder.
pub const SUMMARY: &str = "summary.json";

/// The summary file of the run folder `dir`.
pub fn summary_path(dir: &Path) -> PathBuf {
    dir.join(SUMMARY)
}

/// Writes a finished run's summary into its folder `dir`, atomically.
pub fn write_summary(dir: &Path, summary: &CoupledSummary) -> Result<()> {
    write_atomically(&summary_path(dir), &serde_json::to_vec_pretty(summary)?)
}

/// The summary of the run folder `dir`, or none where the run has not finished (no file).
pub fn read_summary(dir: &Path) -> Result<Option<CoupledSummary>> {
    read_json(&summary_path(dir), "run the case again (`sheetflow run CASE`)")
}

/// What a coupled run writes to summary.json ([`write_summary`]).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct CoupledSummary {
    /// Case name.
    pub case: String,
    /// Output folder.
    pub out: PathBuf,
    /// Grains.
    pub particles: usize,
    /// "one-way" or "two-way".
    pub mode: String,
    /// "builtin" or "openfoam".
    pub fluid: String,
    /// Fluid cells.
    pub cells: usize,
    /// The time cuts.
    pub schedule: Schedule,
    /// The DEM elevation of the column's bottom, m.
    pub column_bottom: f64,
    /// Simulated time at the end, s.
    pub time: f64,
    /// Whether the run was resumed from a checkpoint.
    pub resumed_from_exchange: Option<u64>,
    /// Wall time per stage, s: dem, fluid, exchange, output.
    pub stage_seconds: StageSeconds,
    /// Share of the wall time outside the DEM.
    pub non_dem_fraction: f64,
    /// DEM cost, ns per particle-step.
    pub ns_per_particle_step: f64,
    /// Per class at the end: name, mean centre height (m), its rise since the start (m).
    pub classes: Vec<(String, f64, f64)>,
    /// Two-way only: the drag impulse on the grains over the last interval, N·s, and the
    /// momentum the source handed the fluid at the velocity the grains saw, N·s.
    pub last_momentum_exchange: Option<(f64, f64)>,
    /// Per class, the mean magnitude of each force term over the series samples.
    pub force_budget: Vec<force_budget::ClassRow>,
    /// The largest overlap at the end, over the smaller diameter of its pair.
    pub max_overlap_fraction: f64,
    /// The largest overlap at any step of the run, over the smaller diameter of its pair.
    pub peak_overlap_fraction: f64,
    /// The terms of the two-way column that the fluid solver leaves out (OpenFOAM's stock
    /// pimpleFoam takes the grains' drag only); empty where it has them all.
    pub fluid_terms_missing: Vec<String>,
    /// Where LAMMPS integrated the grains (`engine.kind = "lammps"`): its processes and what
    /// the bridge cost; none for the built-in engine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps: Option<LammpsSeconds>,
}

/// What a run on the LAMMPS engine spent, s (since its start or its last resume).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct LammpsSeconds {
    /// The number of LAMMPS processes.
    pub processes: usize,
    /// The orchestrator's part of the bridge: encoding and sending profiles, decoding and
    /// merging the grains.
    pub orchestrator: f64,
    /// The processes' callbacks, the slowest process per exchange summed: the fluid forces,
    /// the weights and the reports.
    pub callbacks: f64,
    /// Waiting for the processes' reports: their LAMMPS steps and callbacks.
    pub waiting: f64,
    /// The bridge's share of the DEM stage: (orchestrator + callbacks) / DEM stage.
    pub bridge_fraction: f64,
}

/// Wall time per stage, s.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct StageSeconds {
    /// DEM steps.
    pub dem: f64,
    /// The fluid.
    pub fluid: f64,
    /// Building the exchanged fields.
    pub exchange: f64,
    /// Snapshots, profiles, statistics and checkpoints.
    pub output: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run folder without a summary has none (the run has not finished); one whose summary
    /// does not read is refused naming the file and the fix, not taken as unfinished.
    #[test]
    fn a_missing_summary_is_none_and_a_damaged_one_an_error_that_names_it() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read_summary(dir.path()).unwrap().is_none());
        std::fs::write(summary_path(dir.path()), b"{\"case\": 3").unwrap();
        let e = format!("{:#}", read_summary(dir.path()).unwrap_err());
        assert!(e.contains("summary.json") && e.contains("sheetflow run"), "{e}");
    }
}
