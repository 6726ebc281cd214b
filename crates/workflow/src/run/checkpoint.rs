//! The bed checkpoint: a versioned JSON file holding a [`dem::Snapshot`] and the fingerprint
//! of the case parameters it was made with, written atomically (a temporary file in the same
//! folder, renamed over the old one), so that a crash never leaves a half-written bed.

use crate::files::write_atomically;
use anyhow::{bail, Context, Result};
use dem::sleep::SleepState;
use dem::{ParticleState, Snapshot, Vec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format name written into every checkpoint.
pub const FORMAT: &str = "sheetflow-snapshot";
/// The current format version.
pub const VERSION: u32 = 1;

/// A snapshot as stored on disk.
#[derive(Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always [`FORMAT`].
    pub format: String,
    /// The format version, [`VERSION`].
    pub version: u32,
    /// The case it belongs to.
    pub case: String,
    /// The fingerprint of the case parameters that shaped it (see `case_fingerprint`).
    pub fingerprint: String,
    /// Class names, in class-index order.
    pub classes: Vec<String>,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Class index of each grain.
    pub class: Vec<u16>,
    /// Positions, m.
    pub position: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Angular velocities, rad/s.
    pub angular_velocity: Vec<[f64; 3]>,
    /// Forces at `time`, N.
    pub force: Vec<[f64; 3]>,
    /// Torques at `time`, N·m.
    pub torque: Vec<[f64; 3]>,
    /// (i, j, spring x, y, z) for each pair with a tangential spring, m.
    pub pair_springs: Vec<(u32, u32, [f64; 3])>,
    /// Wall springs, one per grain and wall, m.
    pub wall_springs: Vec<[f64; 3]>,
    /// The grains' sleep, where sleeping is on (absent otherwise, so that a run without it
    /// writes the file it always wrote).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep: Option<StoredSleep>,
}

/// The sleep of a snapshot ([`dem::sleep`]): who sleeps, each grain's quiet count, and the
/// forces the pairs of two sleepers keep.
#[derive(Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StoredSleep {
    /// The sleepers, ascending.
    pub sleepers: Vec<u32>,
    /// The steps in a row each grain has been quiet.
    pub quiet_steps: Vec<u32>,
    /// (i, j, force on i (N) x, y, z, lever n × F_t (N) x, y, z) of each touching pair of
    /// two sleepers.
    pub kept_pairs: Vec<(u32, u32, [f64; 6])>,
}

fn arr(v: &[Vec3]) -> Vec<[f64; 3]> {
    v.iter().map(|x| [x.x, x.y, x.z]).collect()
}

fn vecs(v: &[[f64; 3]]) -> Vec<Vec3> {
    v.iter().map(|x| Vec3::new(x[0], x[1], x[2])).collect()
}

impl Checkpoint {
    /// Wraps a snapshot.
    pub fn new(case: &str, fingerprint: &str, classes: Vec<String>, s: &Snapshot) -> Self {
        Checkpoint {
            format: FORMAT.into(),
            version: VERSION,
            case: case.into(),
            fingerprint: fingerprint.into(),
            classes,
            time: s.time,
            steps: s.steps,
            class: s.state.class.clone(),
            position: arr(&s.state.position),
            velocity: arr(&s.state.velocity),
            angular_velocity: arr(&s.state.angular_velocity),
            force: arr(&s.force),
            torque: arr(&s.torque),
            pair_springs: s
                .pair_springs
                .iter()
                .map(|(i, j, v)| (*i, *j, [v.x, v.y, v.z]))
                .collect(),
            wall_springs: arr(&s.wall_springs),
            sleep: (!s.sleep.asleep.is_empty()).then(|| StoredSleep {
                sleepers: (0..s.sleep.asleep.len() as u32)
                    .filter(|&p| s.sleep.asleep[p as usize])
                    .collect(),
                quiet_steps: s.sleep.quiet_steps.clone(),
                kept_pairs: s.kept_pairs.clone(),
            }),
        }
    }

    /// The snapshot inside.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: ParticleState {
                position: vecs(&self.position),
                velocity: vecs(&self.velocity),
                angular_velocity: vecs(&self.angular_velocity),
                class: self.class.clone(),
            },
            time: self.time,
            steps: self.steps,
            force: vecs(&self.force),
            torque: vecs(&self.torque),
            pair_springs: self
                .pair_springs
                .iter()
                .map(|(i, j, v)| (*i, *j, Vec3::new(v[0], v[1], v[2])))
                .collect(),
            wall_springs: vecs(&self.wall_springs),
            sleep: self.sleep.as_ref().map_or_else(SleepState::default, |stored| {
                let mut asleep = vec![false; stored.quiet_steps.len()];
                for &p in &stored.sleepers {
                    asleep[p as usize] = true;
                }
                SleepState {
                    asleep,
                    quiet_steps: stored.quiet_steps.clone(),
                }
            }),
            kept_pairs: self
                .sleep
                .as_ref()
                .map_or_else(Vec::new, |stored| stored.kept_pairs.clone()),
        }
    }

    /// Writes the checkpoint atomically to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec(self)?;
        write_atomically(path, &json)
    }

    /// Reads a checkpoint, rejecting other formats, versions and inconsistent arrays with an
    /// error that names the file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read checkpoint {}", path.display()))?;
        let c: Checkpoint = serde_json::from_slice(&bytes).with_context(|| {
            format!(
                "checkpoint {} is corrupted or not a sheetflow snapshot; delete it to regenerate the bed",
                path.display()
            )
        })?;
        if c.format != FORMAT || c.version != VERSION {
            bail!(
                "checkpoint {} is format {} version {}, this program reads {FORMAT} version {VERSION}; delete it to regenerate",
                path.display(),
                c.format,
                c.version
            );
        }
        let n = c.class.len();
        if [
            c.position.len(),
            c.velocity.len(),
            c.angular_velocity.len(),
            c.force.len(),
            c.torque.len(),
        ]
        .iter()
        .any(|&m| m != n)
        {
            bail!(
                "checkpoint {} has arrays of different lengths; delete it to regenerate",
                path.display()
            );
        }
        if let Some(sleep) = &c.sleep {
            if sleep.quiet_steps.len() != n || sleep.sleepers.iter().any(|&p| p as usize >= n) {
                bail!(
                    "checkpoint {}: its sleep state does not match its {n} grains; delete it to regenerate",
                    path.display()
                );
            }
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_round_trips_bit_for_bit() {
        let mut state = ParticleState::default();
        state.push_moving(
            1,
            Vec3::new(0.1, 1.0 / 3.0, 2e-17),
            Vec3::new(-1e-300, 0.7, 1.1),
            Vec3::new(3.0, 2.0, 1.0),
        );
        let s = Snapshot {
            state,
            time: 0.123456789,
            steps: 7,
            force: vec![Vec3::new(1.0, 2.0, std::f64::consts::PI)],
            torque: vec![Vec3::zeros()],
            pair_springs: vec![],
            wall_springs: vec![Vec3::new(1e-9, 0.0, 0.0); 3],
            sleep: SleepState {
                asleep: vec![true],
                quiet_steps: vec![0],
            },
            kept_pairs: vec![(0, 1, [1.0 / 3.0, -2e-300, 0.5, 0.0, 1e-9, -7.0])],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bed.json");
        Checkpoint::new("t", "f", vec!["a".into(), "b".into()], &s)
            .save(&path)
            .unwrap();
        assert_eq!(Checkpoint::load(&path).unwrap().snapshot(), s);
    }

    #[test]
    fn corrupted_checkpoint_is_named_and_explained() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bed.json");
        std::fs::write(&path, b"{\"format\": \"sheetflow-snapshot\", \"version\": 1, \"ca").unwrap();
        let err = format!("{:#}", Checkpoint::load(&path).unwrap_err());
        assert!(err.contains("bed.json") && err.contains("corrupted"), "{err}");
    }
}
