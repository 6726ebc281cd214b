//! `sheetflow bench --engine lammps`: the reference scene's settled phase on both engines,
//! side by side in one run: the built-in engine on 1 and 2 threads (or the counts asked)
//! and LAMMPS through this program's bridge on as many processes, from the same settled
//! bed. LAMMPS's own loop time (`Loop time of …` in its log) is the step's cost; the bridge's
//! start (the launcher, the scene, the set-up) is left out, as LAMMPS's own set-up is.

use super::{time_phase, PhaseTiming};
use crate::case::Case;
use crate::progress::Progress;
use crate::run::settled_bed;
use crate::with_threads;
use anyhow::{Context, Result};
use coupling::exchange::Profile;
use coupling::lammps::bed::{LammpsBed, Launch, Launcher, Plan, LAMMPS_LOG};
use coupling::lammps::scene::Start;
use coupling::lammps::FieldSettings;
use coupling::protocol::Stamp;
use std::path::Path;

/// One engine's timing of the settled phase.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EngineTiming {
    /// "builtin" or "lammps".
    pub engine: String,
    /// Threads (built-in) or processes (LAMMPS).
    pub workers: usize,
    /// Grains.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall time per grain and step, ns.
    pub ns_per_particle_step: f64,
}

/// LAMMPS's loop time in s from its log `text`: the last `Loop time of T on P procs for N
/// steps with M atoms` line.
pub fn loop_seconds(text: &str) -> Option<f64> {
    text.lines()
        .rev()
        .find_map(|l| l.strip_prefix("Loop time of "))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|t| t.parse().ok())
}

/// Times the settled phase of `case`'s bed (settled into `out`) on each engine for each
/// count of `workers`, `steps` steps each, alternating the engines.
pub fn run(case: &Case, out: &Path, workers: &[usize], steps: u64, progress: &Progress) -> Result<Vec<EngineTiming>> {
    let config = case.engine_config()?;
    let (bed, _) = settled_bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    let snapshot = bed.snapshot();
    let mut timings = Vec::new();
    for &w in workers {
        let mut world = dem::World::resume(config.clone(), case.particle_classes(), snapshot.clone())?;
        let phase: PhaseTiming = with_threads(Some(w), || time_phase(&mut world, "settled", steps))??;
        timings.push(EngineTiming {
            engine: "builtin".into(),
            workers: w,
            particles: phase.particles,
            steps,
            ns_per_particle_step: phase.ns_per_particle_step,
        });
        let world = dem::World::resume(config.clone(), case.particle_classes(), snapshot.clone())?;
        let folder = out.join(format!("lammps-{w}"));
        timings.push(lammps(world, &folder, w, steps)?);
    }
    Ok(timings)
}

/// The settled phase of `world` on LAMMPS with `processes` processes, in `folder`.
fn lammps(mut world: dem::World, folder: &Path, processes: usize, steps: u64) -> Result<EngineTiming> {
    let launch = Launch {
        launcher: Launcher::Mpirun,
        processes,
        program: vec![std::env::current_exe()?.display().to_string(), "lammps-rank".into()],
    };
    let start = world.steps();
    let plan = Plan {
        end_step: start + steps,
        steps_per_exchange: steps,
        restart_steps: Vec::new(),
        restart_every: 0,
        gather_every: 1,
    };
    let still = Profile {
        stamp: Stamp {
            exchange: 0,
            time: world.time(),
        },
        centres: vec![0.5],
        faces: vec![0.0, 1.0],
        u: vec![0.0],
        k: vec![0.0],
        epsilon: vec![0.0],
        bed_shear: None,
    };
    let mut bed = LammpsBed::start(
        &launch,
        folder,
        &world,
        &FieldSettings::still(),
        Start::Data,
        &plan,
        (&still, &[]),
    )?;
    bed.receive(&mut world, None)?;
    bed.finish()?;
    let log = std::fs::read_to_string(folder.join(LAMMPS_LOG)).context("LAMMPS wrote no log")?;
    let seconds = loop_seconds(&log).context("LAMMPS's log has no loop time")?;
    let particles = world.state().len();
    Ok(EngineTiming {
        engine: "lammps".into(),
        workers: processes,
        particles,
        steps,
        ns_per_particle_step: seconds * 1e9 / (steps as f64 * particles as f64),
    })
}

#[cfg(test)]
mod tests {
    //! LAMMPS's loop time is read from the last `Loop time` line of its log.

    use super::*;

    #[test]
    fn reads_the_last_loop_time_of_a_log() {
        let log = "Loop time of 0.5 on 2 procs for 100 steps with 10 atoms\n\nLoop time of 3.43694 on 2 procs for 20000 steps with 495 atoms\n";
        assert_eq!(loop_seconds(log), Some(3.43694));
        assert_eq!(loop_seconds("no loop here"), None);
    }
}
