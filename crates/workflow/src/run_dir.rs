//! A coupled run's folder as typed files, each written and read by the same code: the
//! summary (`summary.json`, [`CoupledSummary`]) and, through [`crate::coupled`], the
//! checkpoint. Readers (`post`, `export`, `check`) get these structs, never untyped JSON; a
//! file that is there but does not read is an error that names it. The reports of
//! `validate fluid` and `chart speed-accuracy` read back through [`read_json`] too.

use crate::checkpoint::write_atomically;
use crate::coupled::CoupledSummary;
use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The JSON file `path` as a `T`, or none where there is no file; a file that does not read
/// as a `T` is an error naming it and `fix`, the command that writes it anew.
pub fn read_json<T: DeserializeOwned>(path: &Path, fix: &str) -> Result<Option<T>> {
    let bytes = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    serde_json::from_slice(&bytes)
        .map(Some)
        .with_context(|| format!("{} was not written by this version: {fix}", path.display()))
}

/// serde readers for figures that may be NaN (not measured): serde_json writes a NaN as
/// null, and these read a null back as NaN.
pub mod nan {
    use serde::{Deserialize, Deserializer};

    /// One figure.
    pub fn figure<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    /// Named figures.
    pub fn named<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, f64)>, D::Error> {
        let pairs = Vec::<(String, Option<f64>)>::deserialize(d)?;
        Ok(pairs.into_iter().map(|(n, v)| (n, v.unwrap_or(f64::NAN))).collect())
    }
}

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

    /// A figure that was not measured (NaN) is written as null and read back as NaN, alone
    /// and among named figures; a measured one comes back bit for bit.
    #[test]
    fn a_figure_not_measured_reads_back_as_nan() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct Figures {
            #[serde(deserialize_with = "nan::figure")]
            one: f64,
            #[serde(deserialize_with = "nan::named")]
            named: Vec<(String, f64)>,
        }
        let json = serde_json::to_vec(&Figures {
            one: f64::NAN,
            named: vec![("a".into(), 0.1), ("b".into(), f64::NAN)],
        })
        .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&json),
            r#"{"one":null,"named":[["a",0.1],["b",null]]}"#
        );
        let back: Figures = serde_json::from_slice(&json).unwrap();
        assert!(back.one.is_nan() && back.named[1].1.is_nan());
        assert_eq!(back.named[0].1.to_bits(), 0.1f64.to_bits());
    }
}
