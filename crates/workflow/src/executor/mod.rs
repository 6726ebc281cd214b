//! The one place that runs a folder's independent runs: an ensemble's members, a sweep's
//! settings and the beds they start from. Each run is a [`Task`], a command of this same
//! program run in the folder (`sheetflow run CASE --out DIR --continue`, say) with its output
//! appended to its log. A [`Backend`] runs the tasks: processes on this machine, `jobs` at
//! once ([`local`]), or the tasks of one Slurm job array ([`slurm`]), submitted and followed
//! there. Either way each attempt is judged alike ([`judge`]): a task has finished when its
//! command ended well and its result file is there. The caller keeps what finished before
//! and hands [`run`] the rest, so that the same command again resumes; whichever backend ran
//! the tasks, the folder holds the same results, byte for byte but the timings.
//!
//! The executor runs and judges; what a task means (a member, a setting) and what to say of
//! it as it goes are its caller's, through an [`Observer`].

pub mod local;
pub mod slurm;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitStatus;
use std::time::Instant;

/// One run of a folder: a command of this program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Task {
    /// What the caller calls it in messages ("member 01", "bed of member 2").
    pub name: String,
    /// The program's arguments, paths relative to the folder.
    pub args: Vec<String>,
    /// The file, relative to the folder, whose presence says the run finished.
    pub result: String,
}

/// What [`run`] does with tasks still queued or running in a Slurm job that an earlier
/// command submitted into the folder (one interrupted, say).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Earlier {
    /// Follow them rather than submit them again: a task's command cannot have changed since
    /// (an ensemble checks its member cases unedited). `resume` is the command that follows
    /// them, named where the local backend refuses to run beside them.
    Follow {
        /// The command line that follows them, e.g. `sheetflow ensemble --resume DIR --executor slurm`.
        resume: String,
    },
    /// Refuse while any of them lives: a task's command may have changed since (a sweep's
    /// setting), and the old task would write beside the new.
    Refuse,
}

/// A folder's tasks, task k (from 1) being `tasks[k - 1]`.
#[derive(Clone, Debug)]
pub struct Batch {
    /// The folder the tasks run in, absolute.
    pub folder: PathBuf,
    /// The tasks.
    pub tasks: Vec<Task>,
    /// The subfolder of `folder` with the logs: task k's is `LOGS/kk.log`.
    pub logs: String,
    /// The Slurm job's name in the queue.
    pub job_name: String,
    /// What to do with an earlier command's live Slurm tasks.
    pub earlier: Earlier,
}

impl Batch {
    /// An empty batch in `folder` (created where missing), logs in its subfolder `logs`.
    pub fn new(folder: &Path, logs: &str, job_name: &str, earlier: Earlier) -> Result<Batch> {
        std::fs::create_dir_all(folder.join(logs)).with_context(|| format!("cannot create {}", folder.display()))?;
        Ok(Batch {
            folder: folder
                .canonicalize()
                .with_context(|| format!("cannot find {}", folder.display()))?,
            tasks: Vec::new(),
            logs: logs.into(),
            job_name: job_name.into(),
            earlier,
        })
    }

    /// Adds a task and returns its number, from 1.
    pub fn push(&mut self, task: Task) -> usize {
        self.tasks.push(task);
        self.tasks.len()
    }

    /// Task `k`'s log, relative to the folder.
    pub fn log(&self, k: usize) -> String {
        format!("{}/{k:02}.log", self.logs)
    }

    /// Task `k`'s result file, absolute.
    pub fn result(&self, k: usize) -> PathBuf {
        self.folder.join(&self.tasks[k - 1].result)
    }

    /// Whether task `k`'s result file is there.
    pub fn finished(&self, k: usize) -> bool {
        self.result(k).exists()
    }

    /// Task `k`'s name.
    pub fn name(&self, k: usize) -> &str {
        &self.tasks[k - 1].name
    }
}

/// Who runs the tasks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Processes of this program on this machine, `jobs` at once.
    Local {
        /// Tasks run at once.
        jobs: usize,
    },
    /// The tasks of one Slurm job array.
    Slurm(slurm::Options),
}

impl Backend {
    /// Its name as records write it: "local" or "slurm".
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Local { .. } => "local",
            Backend::Slurm(_) => "slurm",
        }
    }

    /// Checks that the backend can run here (Slurm's commands on PATH), naming the fix.
    pub fn check(&self) -> Result<()> {
        match self {
            Backend::Local { .. } => Ok(()),
            Backend::Slurm(_) => slurm::check_available(),
        }
    }
}

/// Where a task stands.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum State {
    /// Not started, or stopped before its first checkpoint.
    Waiting,
    /// Ran to its end.
    Done,
    /// Stopped with an error.
    Failed,
}

/// How a task's attempt ended, as its backend saw it.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// The local process exited with this status.
    Exited(ExitStatus),
    /// Slurm's last word on the task; `None` where Slurm no longer knows it.
    Slurm(Option<slurm::Task>),
}

/// How one task's attempt ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The task's number, from 1.
    pub index: usize,
    /// Done or failed.
    pub state: State,
    /// Why it failed: its log's error line, or Slurm's reason.
    pub error: Option<String>,
    /// The attempt's wall time, s: Slurm's where it says, else from when it was first seen
    /// running.
    pub seconds: Option<f64>,
}

/// A task being run: its number, the length of its log when this attempt began (so that its
/// error is this attempt's), and since when it runs.
#[derive(Debug)]
pub struct Attempt {
    /// The task's number, from 1.
    pub index: usize,
    log_from: u64,
    since: Option<Instant>,
}

impl Attempt {
    fn new(index: usize, batch: &Batch) -> Attempt {
        Attempt {
            index,
            log_from: std::fs::metadata(batch.folder.join(batch.log(index))).map_or(0, |m| m.len()),
            since: None,
        }
    }

    /// Marks the attempt running, from now unless it was already.
    fn started(&mut self) {
        self.since.get_or_insert_with(Instant::now);
    }

    /// Whether it has been seen running (not only queued).
    pub fn running(&self) -> bool {
        self.since.is_some()
    }

    /// This attempt's part of the task's log.
    pub fn log(&self, batch: &Batch) -> String {
        let bytes = std::fs::read(batch.folder.join(batch.log(self.index))).unwrap_or_default();
        let from = (self.log_from as usize).min(bytes.len());
        String::from_utf8_lossy(&bytes[from..]).into_owned()
    }

    /// Judges the attempt that ended as `ending`.
    fn end(self, ending: &Ending, batch: &Batch) -> Outcome {
        let (state, error) = judge(ending, batch.finished(self.index), &self.log(batch));
        let seconds = match ending {
            Ending::Slurm(Some(slurm::Task { seconds: Some(s), .. })) => Some(*s),
            _ => self.since.map(|s| s.elapsed().as_secs_f64()),
        };
        Outcome {
            index: self.index,
            state,
            error,
            seconds,
        }
    }
}

/// What a caller hears of its tasks as [`run`] goes.
pub trait Observer {
    /// Tasks of earlier Slurm jobs that are followed, not submitted again: by job id, the
    /// task numbers.
    fn following(&mut self, _batch: &Batch, _live: &BTreeMap<String, Vec<usize>>) -> Result<()> {
        Ok(())
    }

    /// The tasks are under way: about to start here, or submitted to (or followed in) Slurm.
    fn begun(&mut self, _batch: &Batch) {}

    /// The tasks `indices` were submitted as Slurm job `job`.
    fn submitted(&mut self, _batch: &Batch, _job: &str, _indices: &[usize]) -> Result<()> {
        Ok(())
    }

    /// After each poll: the attempts not yet ended.
    fn tick(&mut self, _batch: &Batch, _attempts: &[&Attempt]) {}

    /// A task's attempt ended.
    fn ended(&mut self, batch: &Batch, outcome: &Outcome) -> Result<()>;
}

/// Runs the tasks `waiting` (numbers from 1; none: nothing to do) of `batch` on `backend`,
/// telling `observer` as they go, and returns how each ended, in the order they ended.
pub fn run(batch: &Batch, backend: &Backend, waiting: &[usize], observer: &mut dyn Observer) -> Result<Vec<Outcome>> {
    backend.check()?;
    if waiting.is_empty() {
        return Ok(Vec::new());
    }
    let live = live_earlier(batch)?;
    let followed: BTreeMap<String, Vec<usize>> = live
        .iter()
        .map(|(job, tasks)| {
            (
                job.clone(),
                tasks
                    .iter()
                    .copied()
                    .filter(|k| waiting.contains(k))
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|(_, tasks)| !tasks.is_empty())
        .collect();
    match (&batch.earlier, backend) {
        (Earlier::Refuse, _) => refuse_beside_live(batch, &live)?,
        (Earlier::Follow { resume }, Backend::Local { .. }) => refuse_to_run_here(batch, &followed, resume)?,
        (Earlier::Follow { .. }, Backend::Slurm(_)) => {}
    }
    match backend {
        Backend::Local { jobs } => local::run(batch, waiting, *jobs, observer),
        Backend::Slurm(options) => slurm::run(batch, options, waiting, &followed, observer),
    }
}

/// Runs the tasks `waiting` of `batch` on `backend` and fails, once all have ended, naming
/// each task that did not finish with its reason and its log: the sweeps' rule, where every
/// setting is needed. Each task that finishes is noted on `progress` by its name.
pub fn run_all(
    batch: &Batch,
    backend: &Backend,
    waiting: &[usize],
    progress: &crate::progress::Progress,
) -> Result<()> {
    struct Notes<'a>(&'a crate::progress::Progress);
    impl Observer for Notes<'_> {
        fn submitted(&mut self, batch: &Batch, job: &str, indices: &[usize]) -> Result<()> {
            self.0.note(&format!(
                "  submitted {} of {} task(s) as Slurm job array {job} (the others finished before); following it",
                indices.len(),
                batch.tasks.len()
            ));
            Ok(())
        }

        fn ended(&mut self, batch: &Batch, outcome: &Outcome) -> Result<()> {
            if outcome.state == State::Done {
                self.0.note(&format!("  {} done", batch.name(outcome.index)));
            }
            Ok(())
        }
    }
    let failed: Vec<String> = run(batch, backend, waiting, &mut Notes(progress))?
        .into_iter()
        .filter_map(|o| {
            let error = o.error?;
            let log = batch.folder.join(batch.log(o.index));
            Some(format!(
                "{} failed: {error} (log: {})",
                batch.name(o.index),
                log.display()
            ))
        })
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} of the tasks failed: {}; the same command again keeps what finished and runs the others",
            failed.len(),
            failed.join("; ")
        );
    }
    Ok(())
}

/// The task's state and error after an attempt that ended as `ending`, with `finished`
/// whether its result file is there and `log` the output of this attempt only.
pub fn judge(ending: &Ending, finished: bool, log: &str) -> (State, Option<String>) {
    let succeeded = match ending {
        Ending::Exited(status) => status.success(),
        Ending::Slurm(task) => task.as_ref().is_none_or(|t| t.state == slurm::TaskState::Completed),
    };
    if succeeded && finished {
        return (State::Done, None);
    }
    let error = match ending {
        // A task Slurm stopped (cancelled, past its time) has no error of its own to print.
        Ending::Slurm(Some(slurm::Task {
            state: state @ slurm::TaskState::Ended(word),
            ..
        })) if word != "FAILED" => state.explain(),
        _ => error_in_log(log).unwrap_or_else(|| match ending {
            Ending::Exited(status) => format!("it exited with {status}"),
            Ending::Slurm(Some(task)) => task.state.explain(),
            Ending::Slurm(None) => "it ended without its summary, and Slurm no longer knows how".into(),
        }),
    };
    (State::Failed, Some(error))
}

/// The last error line of a task's log, without its "error: ".
pub fn error_in_log(log: &str) -> Option<String> {
    log.lines()
        .rev()
        .find_map(|l| l.strip_prefix("error: "))
        .map(String::from)
}

/// A run's progress from its log: the fraction of its exchanges done, from the last
/// "exchange E of N" the run printed (0 before the first).
pub fn progress_in_log(log: &str) -> f64 {
    log.rmatch_indices("exchange ")
        .find_map(|(at, _)| {
            let rest = &log[at + "exchange ".len()..];
            let mut words = rest.split_whitespace();
            let done: f64 = words.next()?.parse().ok()?;
            (words.next()? == "of").then_some(())?;
            let total: f64 = words.next()?.trim_end_matches(',').parse().ok()?;
            (total > 0.0).then(|| (done / total).clamp(0.0, 1.0))
        })
        .unwrap_or(0.0)
}

/// The tasks still queued or running in the Slurm jobs submitted into the folder before (its
/// `slurm/submitted`): by job id, the task numbers. Where Slurm cannot be asked here (a
/// folder brought from a cluster), none.
fn live_earlier(batch: &Batch) -> Result<BTreeMap<String, Vec<usize>>> {
    let earlier = std::fs::read_to_string(batch.folder.join("slurm/submitted")).unwrap_or_default();
    let jobs = slurm::submitted_jobs(&earlier);
    if jobs.is_empty() || slurm::check_available().is_err() {
        return Ok(BTreeMap::new());
    }
    let mut live = BTreeMap::new();
    for job in jobs {
        let tasks: Vec<usize> = slurm::query(&job)?
            .into_iter()
            .filter(|(_, t)| t.state.is_live())
            .map(|(k, _)| k)
            .collect();
        if !tasks.is_empty() {
            live.insert(job, tasks);
        }
    }
    Ok(live)
}

/// Refuses while a job an earlier command submitted into the folder still has live tasks
/// (`live`, by job id).
fn refuse_beside_live(batch: &Batch, live: &BTreeMap<String, Vec<usize>>) -> Result<()> {
    if let Some(job) = live.keys().next() {
        bail!(
            "Slurm job {job}, submitted for {} by an earlier command, still has tasks queued or running: wait for it \
             to end, or cancel it (scancel {job}), then run the command again",
            batch.folder.display()
        );
    }
    Ok(())
}

/// Refuses to run tasks here that are still queued or running in Slurm (`live`, by job id),
/// naming the command that follows them there.
fn refuse_to_run_here(batch: &Batch, live: &BTreeMap<String, Vec<usize>>, resume: &str) -> Result<()> {
    if let Some((job, tasks)) = live.iter().next() {
        let names: Vec<&str> = tasks.iter().map(|&k| batch.name(k)).collect();
        bail!(
            "{} still queued or running in Slurm job {job}: follow them with `{resume}`, or cancel them (scancel \
             {job}) before running them here",
            names.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The judgement of an attempt and the reading of a task's log, on constructed endings
    //! and text whose answer is exact.

    use super::*;
    use slurm::{Task as SlurmTask, TaskState};

    #[test]
    fn progress_is_the_last_exchange_the_run_printed() {
        assert_eq!(progress_in_log(""), 0.0);
        assert_eq!(progress_in_log("settling 495 grains\n"), 0.0);
        let log = "  t = 0.1250 s: exchange 50 of 200, 9000 DEM steps/s\n  t = 0.2500 s: exchange 100 of 200, 9000 DEM steps/s\n";
        assert_eq!(progress_in_log(log), 0.5);
        assert_eq!(progress_in_log("exchange 3 of"), 0.0);
    }

    #[test]
    fn the_error_is_the_last_error_line() {
        let log = "settling\nerror: first\nmore\nerror: the coupled run stopped at t = 1 s\n";
        assert_eq!(error_in_log(log).as_deref(), Some("the coupled run stopped at t = 1 s"));
        assert_eq!(error_in_log("fine\n"), None);
    }

    #[test]
    fn a_task_is_done_only_when_its_command_ended_well_and_wrote_its_result() {
        use std::os::unix::process::ExitStatusExt;
        let task = |word: &str| {
            Ending::Slurm(Some(SlurmTask {
                state: TaskState::from_word(word),
                seconds: Some(3.0),
            }))
        };
        let log = "settling\nerror: the contact lies 40 % deep\n";
        assert_eq!(
            judge(&Ending::Exited(ExitStatus::from_raw(0)), true, ""),
            (State::Done, None)
        );
        assert_eq!(judge(&task("COMPLETED"), true, ""), (State::Done, None));
        // A task Slurm has forgotten is judged by its result alone.
        assert_eq!(judge(&Ending::Slurm(None), true, ""), (State::Done, None));
        let failed = |ending: &Ending, finished: bool, log: &str| judge(ending, finished, log).1.unwrap();
        assert_eq!(
            failed(&Ending::Exited(ExitStatus::from_raw(256)), false, log),
            "the contact lies 40 % deep"
        );
        assert!(failed(&Ending::Exited(ExitStatus::from_raw(256)), false, "").contains("exited with"));
        assert_eq!(failed(&task("FAILED"), false, log), "the contact lies 40 % deep");
        // Slurm's own stop is its reason, whatever an earlier line of the log says.
        assert!(failed(&task("CANCELLED by 0"), false, log).starts_with("Slurm cancelled it"));
        assert!(failed(&task("TIMEOUT"), false, "").contains("--time"));
        assert!(failed(&task("COMPLETED"), false, "").contains("without writing its summary"));
        assert!(failed(&Ending::Slurm(None), false, "").contains("no longer knows"));
    }

    /// An attempt's log is what the task wrote after the attempt began, so that an earlier
    /// attempt's error is not taken for this one's.
    #[test]
    fn an_attempt_reads_only_its_own_part_of_the_log() {
        let dir = tempfile::tempdir().unwrap();
        let mut batch = Batch::new(dir.path(), "logs", "t", Earlier::Refuse).unwrap();
        let k = batch.push(Task {
            name: "one".into(),
            args: vec![],
            result: "one/summary.json".into(),
        });
        let log = batch.folder.join(batch.log(k));
        std::fs::write(&log, "error: the first attempt's\n").unwrap();
        let attempt = Attempt::new(k, &batch);
        std::fs::write(&log, "error: the first attempt's\nsettling\n").unwrap();
        use std::os::unix::process::ExitStatusExt;
        let outcome = attempt.end(&Ending::Exited(ExitStatus::from_raw(256)), &batch);
        assert_eq!(outcome.state, State::Failed);
        assert!(outcome.error.unwrap().contains("exited with"));
    }
}
