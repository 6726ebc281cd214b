//! The local backend: the tasks as processes of this program on this machine, `jobs` at
//! once, each in the batch's folder with its output appended to its log.

use super::{Attempt, Batch, Ending, Observer, Outcome};
use anyhow::{Context, Result};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Runs the tasks `waiting` of `batch`, `jobs` at once, until each has ended, polling them
/// every 250 ms; returns how each ended.
pub fn run(batch: &Batch, waiting: &[usize], jobs: usize, observer: &mut dyn Observer) -> Result<Vec<Outcome>> {
    let program = std::env::current_exe().context("cannot find this program to run the tasks")?;
    let mut queue = waiting.iter().copied();
    let mut running: Vec<(Attempt, Child)> = Vec::new();
    let mut outcomes = Vec::new();
    observer.begun(batch);
    loop {
        while running.len() < jobs.max(1) {
            let Some(k) = queue.next() else { break };
            let mut attempt = Attempt::new(k, batch);
            let child = start(&program, batch, k)?;
            attempt.started();
            running.push((attempt, child));
        }
        if running.is_empty() {
            return Ok(outcomes);
        }
        std::thread::sleep(Duration::from_millis(250));
        let mut still = Vec::new();
        for (attempt, mut child) in running {
            match child.try_wait()? {
                None => still.push((attempt, child)),
                Some(status) => {
                    let outcome = attempt.end(&Ending::Exited(status), batch);
                    observer.ended(batch, &outcome)?;
                    outcomes.push(outcome);
                }
            }
        }
        running = still;
        let attempts: Vec<&Attempt> = running.iter().map(|(a, _)| a).collect();
        observer.tick(batch, &attempts);
    }
}

/// Starts task `k` of `batch` with `program`, its output appended to its log.
fn start(program: &Path, batch: &Batch, k: usize) -> Result<Child> {
    let log_path = batch.folder.join(batch.log(k));
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    Command::new(program)
        .current_dir(&batch.folder)
        .args(&batch.tasks[k - 1].args)
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("cannot start {} ({})", batch.name(k), program.display()))
}
