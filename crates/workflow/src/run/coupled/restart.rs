//! Where a coupled run starts ([`Origin`]): fresh from its settled bed ([`fresh`]), or from
//! its checkpoint ([`from_checkpoint`]), which holds the grains, the column, the eddies, the
//! wall time so far and where each output file stood, so that a resumed run goes on bit for
//! bit with the built-in fluid.

use super::series::{class_heights, FLUID_FRACTION_CSV};
use crate::case::{Case, CouplingMode, FlowSpec};
use crate::files::write_atomically;
use crate::progress::Progress;
use crate::run::checkpoint::Checkpoint;
use crate::run::force_budget::StoredBudget;
use crate::run::run_dir::StageSeconds;
use crate::run::settled_bed;
use anyhow::{bail, Context, Result};
use column::ColumnState;
use dem::{ForceBudget, World};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The column's state as stored.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(super) struct StoredColumn {
    time: f64,
    u: Vec<f64>,
    k: Vec<f64>,
    epsilon: Vec<f64>,
    wall_viscosity: f64,
    gradient: f64,
}

impl From<ColumnState> for StoredColumn {
    fn from(s: ColumnState) -> Self {
        StoredColumn {
            time: s.time,
            u: s.u,
            k: s.k,
            epsilon: s.epsilon,
            wall_viscosity: s.wall_viscosity,
            gradient: s.gradient,
        }
    }
}

impl From<StoredColumn> for ColumnState {
    fn from(s: StoredColumn) -> Self {
        ColumnState {
            time: s.time,
            u: s.u,
            k: s.k,
            epsilon: s.epsilon,
            wall_viscosity: s.wall_viscosity,
            gradient: s.gradient,
        }
    }
}

/// The checkpoint's format name.
pub(super) const FORMAT: &str = "sheetflow-coupled-checkpoint";
/// The checkpoint layout's version.
pub(super) const VERSION: u32 = 2;

/// The DEM elevation of the column's bottom (m) that the checkpoint in the run folder `dir`
/// holds, or none where the run has no checkpoint yet.
pub fn stored_bottom(dir: &Path) -> Result<Option<f64>> {
    let path = dir.join("checkpoint.json");
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let c: RunCheckpoint = serde_json::from_slice(&bytes)
        .with_context(|| format!("{} is not a coupled checkpoint of this version", path.display()))?;
    Ok(Some(c.bottom))
}

/// A coupled run's checkpoint: the grains, the column, where the outputs stood.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct RunCheckpoint {
    pub(super) format: String,
    pub(super) version: u32,
    pub(super) fingerprint: String,
    pub(super) exchange: u64,
    pub(super) bottom: f64,
    pub(super) dem: Checkpoint,
    /// The built-in column's state (none with OpenFOAM, whose runs cannot be resumed yet).
    pub(super) column: Option<StoredColumn>,
    pub(super) series_bytes: u64,
    pub(super) fluid_bytes: u64,
    /// The length of the two-way column's fluid fraction file.
    #[serde(default)]
    pub(super) fraction_bytes: u64,
    /// The wall time spent so far in each stage, s.
    pub(super) stage_seconds: StageSeconds,
    pub(super) initial_heights: Vec<f64>,
    /// The force budget's sums so far.
    #[serde(default)]
    pub(super) budget: StoredBudget,
    /// The grains' eddies of the fluctuation (none where it is off).
    #[serde(default)]
    pub(super) eddies: Option<StoredEddies>,
    /// The largest overlap so far, over the smaller diameter of its pair.
    #[serde(default)]
    pub(super) peak_overlap: f64,
    /// The settled bed's surface in the DEM's y, m, that placed the column.
    #[serde(default)]
    pub(super) surface: f64,
}

/// The grains' eddies as stored: each grain's eddy number and the time its eddy ends, s
/// (the draws follow from the case's seed).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(super) struct StoredEddies {
    pub(super) number: Vec<u64>,
    pub(super) ends: Vec<f64>,
}

/// What a run starts from, fresh or from its checkpoint.
pub(super) struct Origin {
    /// The grains.
    pub(super) world: World,
    /// The column, its state restored on a resumed run.
    pub(super) column: column::Column,
    /// The DEM elevation of the column's bottom, m.
    pub(super) bottom: f64,
    /// The settled bed's surface that placed the column, m.
    pub(super) surface: f64,
    /// The exchange it starts at.
    pub(super) exchange: u64,
    /// The wall time spent so far in each stage, s.
    pub(super) stage_seconds: StageSeconds,
    /// The classes' mean centre heights at the run's start, m.
    pub(super) initial_heights: Vec<f64>,
    /// The force budget's sums so far.
    pub(super) force_budget: ForceBudget,
    /// The stored eddies of a resumed run.
    pub(super) eddies: Option<StoredEddies>,
    /// The largest overlap of a resumed run so far, over the smaller diameter of its pair.
    pub(super) peak_overlap: f64,
    /// Whether it is a checkpoint's.
    pub(super) resumed: bool,
}

/// A resumed run's start: the checkpoint in `out` checked against the case (format,
/// version, fingerprint `print`, the column's place), the grains and column restored, and
/// the output files cut back to what the checkpoint had written.
pub(super) fn from_checkpoint(
    case: &Case,
    flow: &FlowSpec,
    config: &dem::Config,
    fluid_dt: f64,
    out: &Path,
    print: &str,
) -> Result<Origin> {
    let checkpoint_path = out.join("checkpoint.json");
    let c = read_checkpoint(&checkpoint_path, out, print)?;
    let Some(stored) = c.column else {
        bail!(
            "{} is from a run with OpenFOAM, which cannot be resumed yet: start it again, or use \
             coupling.fluid = \"builtin\"",
            checkpoint_path.display()
        );
    };
    let world = World::resume(config.clone(), case.particle_classes(), c.dem.snapshot())?;
    let (mut column, bottom) = super::anchor::column_on(case, flow, &world, c.surface);
    if case.coupling.mode == CouplingMode::TwoWay && bottom != c.bottom {
        bail!(
            "{} places the column elsewhere than this case does",
            checkpoint_path.display()
        );
    }
    // The drive a fresh start gives (a current's gradient, the held mean flow's), the same
    // on each resume: the start is a function of the case alone.
    let mut started = column.clone();
    crate::run::flow::start_flow(&mut started, flow, fluid_dt, case.coupling.periods.ceil() as usize);
    column
        .restore(stored.into())
        .map_err(|e| anyhow::anyhow!("{}: {e}", checkpoint_path.display()))?;
    if let Some(forcing) = started.forcing() {
        column.drive_by(forcing.clone());
    }
    truncate(&out.join("series.csv"), c.series_bytes)?;
    truncate(&out.join("fluid.csv"), c.fluid_bytes)?;
    if case.coupling.mode == CouplingMode::TwoWay {
        truncate(&out.join(FLUID_FRACTION_CSV), c.fraction_bytes)?;
    }
    let force_budget = c
        .budget
        .restore()
        .map_err(|e| anyhow::anyhow!("{}: {e}", checkpoint_path.display()))?;
    Ok(Origin {
        world,
        column,
        bottom: c.bottom,
        surface: c.surface,
        exchange: c.exchange,
        stage_seconds: c.stage_seconds,
        initial_heights: c.initial_heights,
        force_budget,
        eddies: c.eddies,
        peak_overlap: c.peak_overlap,
        resumed: true,
    })
}

/// The checkpoint at `checkpoint_path` of the run in `out`, checked: its format, version and
/// fingerprint (`print`, the case's).
fn read_checkpoint(checkpoint_path: &Path, out: &Path, print: &str) -> Result<RunCheckpoint> {
    let bytes = std::fs::read(checkpoint_path).with_context(|| {
        format!(
            "cannot resume: no checkpoint {} (was the run started?)",
            checkpoint_path.display()
        )
    })?;
    let c: RunCheckpoint = serde_json::from_slice(&bytes).with_context(|| {
        format!(
            "checkpoint {} is corrupted; the previous one was replaced atomically, so this file was edited or \
             damaged outside sheetflow: start the run again without --resume",
            checkpoint_path.display()
        )
    })?;
    if c.format != FORMAT || c.version != VERSION {
        bail!(
            "{} is not a version {VERSION} coupled checkpoint",
            checkpoint_path.display()
        );
    }
    if c.fingerprint != print {
        bail!(
            "{} was written for other case parameters than {}: resume with the case.toml of that run",
            checkpoint_path.display(),
            out.join("case.toml").display()
        );
    }
    Ok(c)
}

/// A fresh run's start: the case's copy in `out`, the settled bed (settled here or read from
/// bed.json) with its clock at zero, the column placed on its surface (and spun up at the
/// fluid step `fluid_dt`, s, where the case asks), and no output yet.
pub(super) fn fresh(
    case: &Case,
    case_text: &str,
    flow: &FlowSpec,
    config: &dem::Config,
    fluid_dt: f64,
    out: &Path,
    progress: &Progress,
) -> Result<Origin> {
    // The copy keeps the case's name, which came from its file name.
    let named = if toml::from_str::<toml::Table>(case_text).is_ok_and(|t| t.contains_key("name")) {
        case_text.to_string()
    } else {
        format!("name = {:?}\n{case_text}", case.name())
    };
    write_atomically(&out.join("case.toml"), named.as_bytes())?;
    let (settled, _) = settled_bed::prepare(case, config, &out.join("bed.json"), progress)?;
    // The flow starts at t = 0 on the settled bed: the run's clock starts there too.
    let mut snapshot = settled.snapshot();
    snapshot.time = 0.0;
    snapshot.steps = 0;
    let world = World::resume(config.clone(), case.particle_classes(), snapshot)?;
    let surface = super::anchor::bed_surface(case, &world);
    let (mut column, bottom) = super::anchor::column_on(case, flow, &world, surface);
    crate::run::flow::start_flow(&mut column, flow, fluid_dt, case.coupling.periods.ceil() as usize);
    for f in ["series.csv", "fluid.csv", FLUID_FRACTION_CSV] {
        let _ = std::fs::remove_file(out.join(f));
    }
    let initial_heights = class_heights(&world);
    Ok(Origin {
        world,
        column,
        bottom,
        surface,
        exchange: 0,
        stage_seconds: StageSeconds::default(),
        initial_heights,
        force_budget: ForceBudget::default(),
        eddies: None,
        peak_overlap: 0.0,
        resumed: false,
    })
}

/// Cuts the output file `path` back to `len` bytes, where the checkpoint left it.
fn truncate(path: &Path, len: u64) -> Result<()> {
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .with_context(|| format!("cannot resume: {} is missing", path.display()))?;
    f.set_len(len)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The spin-up of a steady current, against the steady momentum balance (1e-3).

    use super::*;

    /// The spin-up grows a steady current to its equilibrium before the grains start: after
    /// 30 s alone the column's wall shear balances its mean pressure gradient over its height
    /// (G H = τ_b/ρ, the steady momentum balance, to 1e-3), its clock is back at zero, and a
    /// column not spun up is still far from it (its plug start).
    #[test]
    fn a_spun_up_current_is_steady_when_the_grains_start() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/uniform-dm-steady.toml"
        ))
        .unwrap();
        let case = Case::parse(&text).unwrap();
        let flow = case.flow.clone().unwrap();
        let balance = |column: &column::Column| {
            let height = *column.grid().faces.last().unwrap();
            column.state().gradient * height / column.wall_shear() - 1.0
        };
        let mut column = crate::run::flow::build_column(&case, &flow);
        crate::run::flow::spin_up(&mut column, flow.spin_up, 2.5e-3);
        assert_eq!(column.time(), 0.0);
        assert!(balance(&column).abs() < 1e-3, "{}", balance(&column));
        let mut fresh = crate::run::flow::build_column(&case, &flow);
        crate::run::flow::spin_up(&mut fresh, 0.25, 2.5e-3);
        assert!(balance(&fresh).abs() > 0.1, "{}", balance(&fresh));
    }
}
