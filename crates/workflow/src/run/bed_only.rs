//! `sheetflow run` of a case with a bed and no flow: prepares the case's settled bed
//! (generated and settled, or reused) and writes the run summary, with the run's cost and
//! its stability margins.

use crate::case::Case;
use crate::files::write_atomically;
use crate::progress::Progress;
use crate::run::bed_stats::{bed_stats, BedStats};
use crate::run::settled_bed::{self, BedReport};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The stable-step figures of a run.
#[derive(Clone, Debug, Serialize)]
pub struct StepReport {
    /// The time step used, s.
    pub dt: f64,
    /// The engine's stable step (limiting mode), s.
    pub stable_limit: f64,
    /// The limiting mode.
    pub limiting_mode: String,
    /// The safety factor.
    pub safety_factor: f64,
    /// The paper's eq. (16) bound, s.
    pub eq16: f64,
    /// Whether eq. (16) would be unstable for this set-up.
    pub eq16_unstable: bool,
}

/// The cost of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Cost {
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time per grain and step, ns (settling).
    pub ns_per_particle_step: f64,
    /// Rayon threads.
    pub threads: usize,
}

/// What `sheetflow run` writes to `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// Case name.
    pub case: String,
    /// Output folder.
    pub out: PathBuf,
    /// The settled bed file.
    pub bed_file: PathBuf,
    /// Time step and stability.
    pub time_step: StepReport,
    /// How the bed was prepared.
    pub bed: BedReport,
    /// The bed's statistics.
    pub stats: BedStats,
    /// The run's cost.
    pub cost: Cost,
}

/// The default output folder of a case: `output/<name>`.
pub fn default_out(case: &Case) -> PathBuf {
    Path::new("output").join(case.name())
}

/// Runs the case: its settled bed, its summary.
pub fn run(case: &Case, out: &Path, progress: &Progress) -> Result<RunSummary> {
    let started = Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("cannot create output folder {}", out.display()))?;
    let config = case.engine_config()?;
    let bed_file = out.join("bed.json");
    let (world, report) = settled_bed::prepare(case, &config, &bed_file, progress)?;
    let stability = world.stability();
    let limiting = stability.limiting();
    let particles = world.state().len();
    let summary = RunSummary {
        case: case.name().into(),
        out: out.to_path_buf(),
        bed_file,
        time_step: StepReport {
            dt: config.dt,
            stable_limit: limiting.dt_limit,
            limiting_mode: limiting.label.clone(),
            safety_factor: stability.safety_factor,
            eq16: stability.eq16(),
            eq16_unstable: stability.eq16() > limiting.dt_limit,
        },
        stats: bed_stats(&world, case.domain.length, case.domain.width),
        cost: Cost {
            wall_seconds: started.elapsed().as_secs_f64(),
            steps: report.settle_steps,
            ns_per_particle_step: report.settle_wall_seconds * 1e9
                / (report.settle_steps.max(1) as f64 * particles as f64),
            threads: rayon::current_num_threads(),
        },
        bed: report,
    };
    write_atomically(&out.join("summary.json"), &serde_json::to_vec_pretty(&summary)?)?;
    Ok(summary)
}
