//! The executor options of the commands that run many independent runs (`ensemble`,
//! `chart speed-accuracy`, `validate fluid --sweep`): here, or as one Slurm job array
//! ([`sheetflow::executor`]).

use anyhow::{bail, Result};
use sheetflow::executor::{slurm, Backend};

/// Who runs the runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExecutorName {
    /// This machine.
    Local,
    /// One Slurm job array, a task a run, submitted with sbatch and followed with squeue.
    Slurm,
}

/// `--executor` and Slurm's options.
#[derive(clap::Args, Clone, Debug)]
pub struct ExecutorArgs {
    /// Who runs the runs: this machine, or Slurm (one job array, a task a run).
    #[arg(long, value_enum, default_value = "local")]
    pub executor: ExecutorName,
    /// Slurm: the partition (default: the cluster's default).
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm: each task's time limit, HH:MM:SS (default: the partition's).
    #[arg(long)]
    pub time: Option<String>,
    /// Slurm: CPUs of each task, also its run's threads.
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// Slurm: tasks of each run (default 1): a run on `engine.kind = "lammps"` starts its
    /// LAMMPS processes in them with srun, on as many nodes as Slurm gives.
    #[arg(long)]
    pub ntasks: Option<usize>,
}

impl ExecutorArgs {
    /// Slurm's options where `--executor slurm` is given (each task `threads` CPUs unless
    /// `--cpus-per-task` says otherwise), none for the local executor; Slurm's options
    /// without `--executor slurm` are refused, naming the fix.
    pub fn slurm(&self, threads: usize) -> Result<Option<slurm::Options>> {
        let slurm_only =
            self.partition.is_some() || self.time.is_some() || self.cpus_per_task.is_some() || self.ntasks.is_some();
        match self.executor {
            ExecutorName::Local if slurm_only => {
                bail!("--partition, --time, --cpus-per-task and --ntasks are Slurm's: add --executor slurm")
            }
            ExecutorName::Local => Ok(None),
            ExecutorName::Slurm => Ok(Some(slurm::Options {
                partition: self.partition.clone(),
                time: self.time.clone(),
                cpus_per_task: self.cpus_per_task.unwrap_or(threads).max(1),
                ntasks: self.ntasks.unwrap_or(1).max(1),
            })),
        }
    }

    /// The backend and each run's threads: here `jobs` runs at once of `threads` threads
    /// each; with `--executor slurm`, each task `--cpus-per-task` CPUs (default
    /// `slurm_cpus`) and as many threads.
    pub fn backend(&self, threads: usize, jobs: usize, slurm_cpus: usize) -> Result<(Backend, usize)> {
        Ok(match self.slurm(slurm_cpus)? {
            None => (Backend::Local { jobs }, threads),
            Some(options) => {
                let cpus = options.cpus_per_task;
                (Backend::Slurm(options), cpus)
            }
        })
    }
}
