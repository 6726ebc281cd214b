//! The program's own file primitives, shared by every command: the one atomic writer (a
//! temporary file in the same folder, renamed over the old one, so that a crash never leaves
//! a half-written result), the typed JSON reader that names a file it cannot read, and the
//! fingerprint that ties a stored bed or checkpoint to the case parameters it was made with.

use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;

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

/// Writes `bytes` to `path` atomically, by the project's one writer
/// ([`coupling::files::write_atomically`]).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(coupling::files::write_atomically(path, bytes)?)
}

/// A 64-bit FNV-1a hash of the case parameters that shape a bed, as hex: a stored bed is
/// reused only when it matches.
pub fn fingerprint(parts: &impl Serialize) -> String {
    let json = serde_json::to_vec(parts).expect("case parts serialise");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in json {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    //! The typed reader's NaN convention, on a constructed value whose JSON text is exact.

    use super::*;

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
