//! A coupled run's folder as typed files, each written and read by the same code: the
//! summary (`summary.json`, [`CoupledSummary`]) and, through [`crate::coupled`], the
//! checkpoint. Readers (`post`, `export`, `check`) get these structs, never untyped JSON; a
//! file that is there but does not read is an error that names it.

use crate::checkpoint::write_atomically;
use crate::coupled::CoupledSummary;
use anyhow::{Context, Result};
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
    let path = summary_path(dir);
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    serde_json::from_slice(&bytes).map(Some).with_context(|| {
        format!(
            "{} is not the summary of a run of this version: run the case again (`sheetflow run CASE`)",
            path.display()
        )
    })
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
