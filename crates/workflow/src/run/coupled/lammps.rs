//! A coupled run whose grains LAMMPS integrates (`engine.kind = "lammps"`): how its processes
//! are started (the launcher and their number), the schedule they keep (the run's last step
//! and the steps of its checkpoints, each with LAMMPS's restart file), and where they start
//! from (the settled bed, or the restart file of the checkpoint a run resumes from). The
//! bridge itself is `coupling::lammps`.

use super::Due;
use crate::case::{Case, CouplingMode, EngineName, LawName};
use crate::run::schedule::Schedule;
use anyhow::{bail, Context, Result};
use coupling::coupler::{Coupler, FluidSolver};
use coupling::lammps::bed::{Launch, Launcher, Plan};
use coupling::lammps::scene::Start;
use coupling::lammps::Setup;
use std::path::{Path, PathBuf};

/// The run's LAMMPS folder: the scene, the logs and the restart files.
pub const FOLDER: &str = "lammps";

/// Whether `case` asks for LAMMPS, refusing what it cannot take with the reason.
pub fn chosen(case: &Case) -> Result<bool> {
    if case.engine.kind != EngineName::Lammps {
        return Ok(false);
    }
    if case.contact.law == LawName::HertzMindlin {
        bail!("{}", coupling::lammps::scene::SceneError::Law);
    }
    if case.coupling.mode == CouplingMode::TwoWay {
        bail!(
            "engine.kind = \"lammps\" runs one-way coupling only: the two-way sources are summed step by step by the \
             built-in engine. Set coupling.mode = \"one-way\", or engine.kind = \"builtin\""
        );
    }
    if case.sleep.is_some() {
        bail!("engine.kind = \"lammps\" has no sleeping grains: remove the [sleep] section, or use engine.kind = \"builtin\"");
    }
    if case.shaking.is_some() {
        bail!("engine.kind = \"lammps\" takes no [shaking]: remove it, or use engine.kind = \"builtin\"");
    }
    Ok(true)
}

/// The processes' launcher and number: `srun` inside a Slurm allocation (`SLURM_JOB_ID`),
/// `mpirun` elsewhere; `engine.processes`, or the allocation's tasks (`SLURM_NTASKS`), or 1.
pub fn launch(case: &Case) -> Result<Launch> {
    let in_allocation = std::env::var_os("SLURM_JOB_ID").is_some();
    let tasks = std::env::var("SLURM_NTASKS").ok().and_then(|n| n.parse::<usize>().ok());
    let processes = case.engine.processes.or(tasks.filter(|_| in_allocation)).unwrap_or(1);
    let program = std::env::current_exe().context("cannot find this program's path to start its LAMMPS processes")?;
    Ok(Launch {
        launcher: if in_allocation {
            Launcher::Srun
        } else {
            Launcher::Mpirun
        },
        processes,
        program: vec![program.display().to_string(), "lammps-rank".into()],
    })
}

/// The schedule the processes keep: the run's last step and each checkpoint's step.
pub fn plan(schedule: &Schedule) -> Plan {
    let n = schedule.steps_per_exchange;
    Plan {
        end_step: schedule.exchanges * n,
        steps_per_exchange: n,
        restart_steps: (1..=schedule.exchanges)
            .filter(|&e| Due::after(schedule, e).checkpoint)
            .map(|e| e * n)
            .collect(),
        restart_every: schedule.checkpoint_every * n,
        gather_every: gcd(
            gcd(schedule.series_every, schedule.output_every),
            schedule.checkpoint_every,
        ),
    }
}

/// The greatest common divisor of `a` and `b`.
fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Starts the processes on the coupler's grains: a fresh run from the settled bed (step 0),
/// a resumed one from LAMMPS's restart file of its checkpoint's step.
pub fn start<F: FluidSolver>(coupler: &mut Coupler<F>, case: &Case, schedule: &Schedule, out: &Path) -> Result<()> {
    let folder = out.join(FOLDER);
    let step = coupler.world.steps();
    let start = if step == 0 {
        Start::Data
    } else {
        let file = folder.join(Setup::restart_name(step));
        if !file.is_file() {
            bail!(
                "{}: the checkpoint of step {step} has no LAMMPS restart file beside it; start the run again without --resume",
                file.display()
            );
        }
        Start::Restart(PathBuf::from(Setup::restart_name(step)))
    };
    coupler.start_lammps(&launch(case)?, &folder, start, &plan(schedule))?;
    Ok(())
}

/// After a checkpoint of step `step` is written: removes LAMMPS's restart files of earlier
/// steps, which no checkpoint names any more.
pub fn prune(out: &Path, step: u64) {
    let Ok(entries) = std::fs::read_dir(out.join(FOLDER)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let earlier = name
            .to_str()
            .and_then(|n| n.strip_prefix("restart."))
            .and_then(|s| s.parse::<u64>().ok())
            .is_some_and(|s| s < step);
        if earlier {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    //! The processes' schedule is the run's: a restart step at each checkpoint's exchange and
    //! at the end, none at the start.

    use super::*;

    #[test]
    fn restart_steps_are_the_checkpoints_steps() {
        let s = Schedule {
            dt: 1e-4,
            steps_per_exchange: 25,
            interval: 2.5e-3,
            fluid_dt: 2.5e-4,
            exchanges: 10,
            output_every: 5,
            series_every: 1,
            checkpoint_every: 4,
        };
        let p = plan(&s);
        assert_eq!(p.end_step, 250);
        assert_eq!(p.restart_steps, vec![100, 200, 250]);
        assert_eq!(p.restart_every, 100);
        assert_eq!(p.gather_every, 1);
        let sparse = Schedule {
            series_every: 2,
            output_every: 6,
            ..s
        };
        assert_eq!(plan(&sparse).gather_every, 2);
    }
}
