//! Particle snapshots of a run: one compact binary file per output time, columnar (all x
//! positions, then all y, …), little-endian, with a JSON header that names the fields, so
//! that post-processing and the VTK export read any snapshot without the case.
//!
//! Layout: the 8 bytes `SFSNAP01`, a u32 header length, the JSON header
//! ([`Header`]), then the arrays in the header's order: `class` as u16, every other field as
//! f64 components, each component a whole column of `particles` values.

use anyhow::{bail, Context, Result};
use dem::World;
use serde::{Deserialize, Serialize};
use std::path::Path;

const MAGIC: &[u8; 8] = b"SFSNAP01";

/// What a snapshot file says about itself.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct Header {
    /// Simulated time, s.
    pub time: f64,
    /// DEM step.
    pub step: u64,
    /// Number of grains.
    pub particles: usize,
    /// Class names by index.
    pub classes: Vec<String>,
    /// Class diameters by index, m.
    pub diameters: Vec<f64>,
    /// The fields after `class`, each with 3 components: position (m), velocity (m/s),
    /// angular_velocity (rad/s), force (N).
    pub fields: Vec<String>,
}

/// A snapshot read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Its header.
    pub header: Header,
    /// Class index per grain.
    pub class: Vec<u16>,
    /// Per field of the header, per component, one value per grain.
    pub fields: Vec<[Vec<f64>; 3]>,
}

impl Snapshot {
    /// The named field's three columns.
    pub fn field(&self, name: &str) -> Option<&[Vec<f64>; 3]> {
        self.header
            .fields
            .iter()
            .position(|f| f == name)
            .map(|i| &self.fields[i])
    }
}

/// Writes the grains of `world` to `path` (atomically); a state with a non-finite value is
/// refused rather than written.
pub fn write(path: &Path, world: &World) -> Result<()> {
    let s = world.state();
    let n = s.len();
    let finite = |v: &[dem::Vec3]| v.iter().all(|x| x.iter().all(|c| c.is_finite()));
    if !(finite(&s.position) && finite(&s.velocity) && finite(&s.angular_velocity) && finite(world.forces())) {
        bail!(
            "not writing {}: the grains' state at t = {} s holds a non-finite value (the run has blown up; reduce the time step)",
            path.display(),
            world.time()
        );
    }
    let header = Header {
        time: world.time(),
        step: world.steps(),
        particles: n,
        classes: world.classes().iter().map(|c| c.name.clone()).collect(),
        diameters: world.class_constants().iter().map(|c| 2.0 * c.radius).collect(),
        fields: ["position", "velocity", "angular_velocity", "force"]
            .map(String::from)
            .to_vec(),
    };
    let json = serde_json::to_vec(&header)?;
    let mut bytes = Vec::with_capacity(16 + json.len() + n * (2 + 12 * 8));
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(json.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&json);
    for c in &s.class {
        bytes.extend_from_slice(&c.to_le_bytes());
    }
    for field in [&s.position, &s.velocity, &s.angular_velocity, &world.forces().to_vec()] {
        for k in 0..3 {
            for v in field.iter() {
                bytes.extend_from_slice(&v[k].to_le_bytes());
            }
        }
    }
    crate::files::write_atomically(path, &bytes)
}

/// Reads a snapshot, rejecting a file that is not one or is cut short.
pub fn read(path: &Path) -> Result<Snapshot> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read snapshot {}", path.display()))?;
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        bail!("{} is not a sheetflow snapshot (no SFSNAP01 mark)", path.display());
    }
    let len = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    let header: Header = serde_json::from_slice(bytes.get(12..12 + len).unwrap_or_default())
        .with_context(|| format!("{}: the snapshot header is corrupted", path.display()))?;
    let n = header.particles;
    let expected = 12 + len + 2 * n + header.fields.len() * 3 * 8 * n;
    if bytes.len() != expected {
        bail!(
            "{} has {} bytes where {n} grains need {expected}: the file is cut short or corrupted",
            path.display(),
            bytes.len()
        );
    }
    let mut at = 12 + len;
    let class = (0..n)
        .map(|i| u16::from_le_bytes(bytes[at + 2 * i..at + 2 * i + 2].try_into().unwrap()))
        .collect();
    at += 2 * n;
    let mut fields = Vec::new();
    for _ in &header.fields {
        let mut column = || {
            let v: Vec<f64> = (0..n)
                .map(|i| f64::from_le_bytes(bytes[at + 8 * i..at + 8 * i + 8].try_into().unwrap()))
                .collect();
            at += 8 * n;
            v
        };
        fields.push([column(), column(), column()]);
    }
    Ok(Snapshot { header, class, fields })
}
