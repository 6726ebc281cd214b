//! The `sheetflow` program's library: case files, bed preparation, checkpoints, progress,
//! the verification table and the benchmark. The engine (`dem`) knows nothing of files; this
//! crate is where files are read and written.

pub mod bench;
pub mod case;
pub mod chart;
pub mod charts;
pub mod ensemble;
pub mod executor;
pub mod export;
pub mod files;
pub mod pareto;
pub mod post;
pub mod progress;
pub mod run;
pub mod suggest;
pub mod table;
pub mod validate;

/// Runs `f` on a rayon pool of `threads` threads (the machine's cores when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    Ok(pool.install(f))
}
