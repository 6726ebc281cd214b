//! The `sheetflow` program's library: case files, bed preparation, checkpoints, progress,
//! the verification table and the benchmark. The engine (`dem`) knows nothing of files; this
//! crate is where files are read and written.

pub mod bed;
pub mod bench;
pub mod budget;
pub mod case;
pub mod charts;
pub mod check;
pub mod checkpoint;
pub mod coupled;
pub mod ensemble;
pub mod export;
pub mod flow;
pub mod fluid_check;
pub mod overlap;
pub mod pareto;
pub mod peers;
pub mod post;
pub mod progress;
pub mod run;
pub mod run_dir;
pub mod slurm;
pub mod snapshots;
pub mod speed_chart;
pub mod stability_chart;
pub mod stats;
pub mod table;
pub mod validate;

/// Runs `f` on a rayon pool of `threads` threads (the machine's cores when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    Ok(pool.install(f))
}
