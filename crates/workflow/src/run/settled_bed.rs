//! Preparing the initial bed of a case: reuse the stored settled bed when it was made with
//! the same parameters, otherwise generate it on the grid and settle it in still water, number
//! its grains along a space-filling curve (see [`dem::bed::grain_order`]), then store it
//! atomically.

use crate::case::Case;
use crate::files::fingerprint;
use crate::progress::Progress;
use crate::run::checkpoint::Checkpoint;
use anyhow::{Context, Result};
use dem::bed::{grain_order, grid_bed, settle, GridLayout, SettleCriteria, Settled};
use dem::{Config, World};
use serde::Serialize;
use std::path::Path;

/// What preparing the bed did.
#[derive(Clone, Debug, Serialize)]
pub struct BedReport {
    /// Whether a stored bed was reused.
    pub reused: bool,
    /// Simulated settling time, s (0 when reused).
    pub settle_time: f64,
    /// Settling steps (0 when reused).
    pub settle_steps: u64,
    /// Wall-clock settling time, s.
    pub settle_wall_seconds: f64,
    /// The rms translational grain speed at the end, m/s.
    pub rms_speed: f64,
}

/// The fingerprint of the case's bed: every key of the case except those that do not shape
/// the settled bed (its name, the shaking, the sleep of a coupled run, the benchmark lengths,
/// the flow, the coupling, the cross-check and the post-processing), and the time step. (Not
/// the numbering of the grains: a bed stored before they were numbered along the curve is
/// reused as it is.)
pub fn bed_fingerprint(case: &Case, config: &Config) -> String {
    let mut shape = serde_json::to_value(case).expect("a case serialises");
    if let Some(map) = shape.as_object_mut() {
        for key in [
            "name",
            "shaking",
            "sleep",
            "bench",
            "flow",
            "coupling",
            "crosscheck",
            "post",
        ] {
            map.remove(key);
        }
        map.insert("dt".into(), serde_json::json!(config.dt));
    }
    fingerprint(&shape)
}

/// Loads the settled bed of `case` from `path`, or makes and stores it. Returns a world
/// ready to run with `config` (no settling damping).
pub fn prepare(case: &Case, config: &Config, path: &Path, progress: &Progress) -> Result<(World, BedReport)> {
    let print = bed_fingerprint(case, config);
    if let Some(reused) = reuse(case, config, path, &print, progress)? {
        return Ok(reused);
    }
    let classes = case.particle_classes();
    let started = std::time::Instant::now();
    let (world, settled) = settle_new(case, config, progress)?;
    // Numbered anew along the curve: settling moved the grains away from their grid order.
    let snapshot = world.snapshot();
    let snapshot = snapshot.renumbered(&grain_order(&snapshot.state, &classes));
    let names = classes.iter().map(|c| c.name.clone()).collect();
    Checkpoint::new(case.name(), &print, names, &snapshot).save(path)?;
    let world = World::resume(config.clone(), classes, snapshot)?;
    Ok((
        world,
        BedReport {
            reused: false,
            settle_time: settled.time,
            settle_steps: settled.steps,
            settle_wall_seconds: started.elapsed().as_secs_f64(),
            rms_speed: settled.rms_speed,
        },
    ))
}

/// The bed stored at `path`, where its fingerprint is `print` (the case's); none where there
/// is none or it was made with other parameters (said on `progress`).
fn reuse(
    case: &Case,
    config: &Config,
    path: &Path,
    print: &str,
    progress: &Progress,
) -> Result<Option<(World, BedReport)>> {
    if !path.exists() {
        return Ok(None);
    }
    let stored = Checkpoint::load(path)?;
    if stored.fingerprint != print {
        progress.note(&format!(
            "the stored bed {} was made with other parameters: settling a new one",
            path.display()
        ));
        return Ok(None);
    }
    progress.note(&format!("reusing the settled bed {}", path.display()));
    let world = World::resume(config.clone(), case.particle_classes(), stored.snapshot())
        .with_context(|| format!("stored bed {} does not fit the case", path.display()))?;
    let rms = dem::bed::rms_speed(&world);
    Ok(Some((
        world,
        BedReport {
            reused: true,
            settle_time: 0.0,
            settle_steps: 0,
            settle_wall_seconds: 0.0,
            rms_speed: rms,
        },
    )))
}

/// The case's bed generated on its grid and settled in still water (with the settling's
/// background damping), its progress on a bar.
fn settle_new(case: &Case, config: &Config, progress: &Progress) -> Result<(World, Settled)> {
    let classes = case.particle_classes();
    let layout = GridLayout {
        counts: case.classes.iter().map(|c| c.count).collect(),
        length: case.domain.length,
        width: case.domain.width,
        gap: case.bed.gap,
        jitter: case.bed.jitter,
        seed: case.bed.seed,
    };
    let state = grid_bed(&classes, &layout).map_err(anyhow::Error::msg)?;
    let mut settling = config.clone();
    settling.background_damping = case.bed.settle_damping;
    let mut world = World::new(settling, classes, state)?;
    let criteria = SettleCriteria {
        rms_speed: case.bed.settle_rms_speed,
        max_time: case.bed.settle_max_time,
        check_interval: case.bed.settle_check_interval,
    };
    let bar = progress.bar(&format!("settling {} grains", world.state().len()), criteria.max_time);
    let settled = settle(&mut world, &criteria, |w, speed| {
        bar.update(
            w.time(),
            &format!("rms speed {speed:.2e} m/s (target {:.1e})", criteria.rms_speed),
        );
    })?;
    bar.finish(&format!(
        "settled in {:.2} s simulated, {} steps",
        settled.time, settled.steps
    ));
    Ok((world, settled))
}
