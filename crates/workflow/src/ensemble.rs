//! `sheetflow ensemble CASE --members N`: N runs of one coupled case that differ only in their
//! seeds, the bed's (`bed.seed`) and the fluctuation's (`coupling.seed`), both the case's
//! plus the member's number from 0. A granular bed is chaotic, so a claim about its sorting
//! holds only against the spread of such members (`sheetflow post` on the folder).
//!
//! The folder holds `case.toml` (the case as given), `members/NN.toml` (member NN's case),
//! `members/NN/` (its run folder, as `sheetflow run` writes it), `members/NN.log` (its
//! output) and `ensemble.json` (each member's seeds, state and wall time). Each member is
//! `sheetflow run members/NN.toml --out members/NN --continue` of this same program, in the
//! ensemble's folder, at `threads` threads, whoever runs it ([`Executor`]): processes on this machine,
//! `jobs` at once, or the tasks of a Slurm job array ([`crate::executor::slurm`]). So the folder holds
//! the same results, byte for byte but the timings, whichever executor ran it, and can be
//! moved whole. A member that stops (an overlap the engine refuses, say) is reported with
//! its error while the others go on. Running the command again on the same folder (or
//! `--resume` on it) resumes member by member: a finished member is kept, a started one
//! continues from its last checkpoint, a new one starts, and one still queued or running in
//! a Slurm job submitted before is followed there, not submitted twice.

use crate::case::Case;
use crate::executor::slurm::{self, Task, TaskState};
use crate::files::write_atomically;
use crate::progress::{Bar, Progress};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

const FORMAT: &str = "sheetflow-ensemble";
const VERSION: u32 = 1;

/// The subfolder of an ensemble with the members' cases, logs and run folders.
const MEMBERS: &str = "members";

/// Who runs the members.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Executor {
    /// Processes of this program on this machine, `jobs` at once.
    Local {
        /// Members run at once.
        jobs: usize,
    },
    /// The tasks of one Slurm job array, one task a member.
    Slurm(slurm::Options),
}

/// How an ensemble is run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The members.
    pub members: usize,
    /// Threads of each member (with Slurm, also each task's CPUs).
    pub threads: usize,
    /// Who runs them.
    pub executor: Executor,
}

/// Where a member stands.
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

/// One member as `ensemble.json` records it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Member {
    /// Its number, from 1.
    pub number: usize,
    /// Its run folder, relative to the ensemble's.
    pub folder: String,
    /// Its bed seed.
    pub bed_seed: u64,
    /// Its fluctuation seed.
    pub coupling_seed: u64,
    /// Where it stands.
    pub state: State,
    /// The wall time of its last attempt, s (with Slurm, from when the follower first saw
    /// it running).
    pub wall_seconds: Option<f64>,
    /// Why it stopped, where it failed: the error line of its log, or what Slurm says.
    pub error: Option<String>,
}

impl Member {
    /// Its log, relative to the ensemble's folder.
    pub fn log(&self) -> String {
        format!("{}.log", self.folder)
    }
}

/// A Slurm job array the ensemble submitted: its id and the members it runs (task k is
/// member k).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct SlurmJob {
    /// The job id `sbatch` gave.
    pub job: String,
    /// The members' numbers, which are the array's task indices.
    pub members: Vec<usize>,
}

/// `ensemble.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Record {
    /// "sheetflow-ensemble".
    pub format: String,
    /// The layout's version.
    pub version: u32,
    /// The case's name.
    pub case: String,
    /// The members.
    pub members: Vec<Member>,
    /// The wall time of the last invocation, s.
    pub wall_seconds: f64,
    /// Members run at once in the last invocation (none where Slurm ran them).
    pub jobs: Option<usize>,
    /// Threads per member.
    pub threads: usize,
    /// Who ran the members in the last invocation: "local" or "slurm".
    #[serde(default = "local")]
    pub executor: String,
    /// The Slurm job arrays submitted for the folder, oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub slurm_jobs: Vec<SlurmJob>,
}

fn local() -> String {
    "local".into()
}

impl Record {
    /// Reads `ensemble.json` of the folder `dir`.
    pub fn load(dir: &Path) -> Result<Self> {
        let path = dir.join("ensemble.json");
        let bytes = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let record: Record = serde_json::from_slice(&bytes).with_context(|| {
            format!(
                "{} is corrupted (it is replaced atomically, so it was edited outside sheetflow): delete it and run \
                 the ensemble again, which keeps every finished member",
                path.display()
            )
        })?;
        if record.format != FORMAT || record.version != VERSION {
            bail!("{} is not a version {VERSION} ensemble record", path.display());
        }
        Ok(record)
    }

    /// Writes the record as `ensemble.json` of the folder `dir`, atomically.
    pub fn save(&self, dir: &Path) -> Result<()> {
        write_atomically(&dir.join("ensemble.json"), &serde_json::to_vec_pretty(self)?)
    }

    /// The members that ran to their end.
    pub fn finished(&self) -> impl Iterator<Item = &Member> {
        self.members.iter().filter(|m| m.state == State::Done)
    }
}

/// Member `number`'s seeds (from 1), the bed's and the fluctuation's: the case's moved on
/// by `number − 1`.
pub fn member_seeds(case: &Case, number: usize) -> (u64, u64) {
    let k = number as u64 - 1;
    (case.bed.seed + k, case.coupling.seed + k)
}

/// `case` with member `number`'s seeds ([`member_seeds`]), as the speed-accuracy sweeps run
/// each member of a setting.
pub fn with_member_seeds(case: &Case, number: usize) -> Case {
    let mut c = case.clone();
    (c.bed.seed, c.coupling.seed) = member_seeds(case, number);
    c
}

/// Member `number`'s case (from 1): the case text with its seeds those of
/// [`member_seeds`] and its name the case's with the member's number.
pub fn member_case(text: &str, case: &Case, number: usize) -> Result<String> {
    let mut table: toml::Table = toml::from_str(text).context("the case file is not TOML")?;
    let (bed_seed, coupling_seed) = member_seeds(case, number);
    let mut set = |section: &str, key: &str, value: u64| -> Result<()> {
        let entry = table
            .entry(section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let section_table = entry
            .as_table_mut()
            .with_context(|| format!("[{section}] of the case is not a table"))?;
        section_table.insert(key.into(), toml::Value::Integer(value as i64));
        Ok(())
    };
    set("bed", "seed", bed_seed)?;
    set("coupling", "seed", coupling_seed)?;
    table.insert(
        "name".into(),
        toml::Value::String(format!("{}-member-{number:02}", case.name())),
    );
    Ok(toml::to_string(&table)?)
}

/// A member's progress from its log: the fraction of its exchanges done, from the last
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

/// The last error line of a member's log, without its "error: ".
pub fn error_in_log(log: &str) -> Option<String> {
    log.lines()
        .rev()
        .find_map(|l| l.strip_prefix("error: "))
        .map(String::from)
}

/// How a member's attempt ended, as its executor saw it.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// The local process exited with this status.
    Exited(ExitStatus),
    /// Slurm's last word on the task; `None` where Slurm no longer knows it.
    Slurm(Option<Task>),
}

/// The member's state and error after an attempt that ended as `ending`, with `finished`
/// whether its run folder holds its summary and `log` the output of this attempt only.
pub fn judge(ending: &Ending, finished: bool, log: &str) -> (State, Option<String>) {
    let succeeded = match ending {
        Ending::Exited(status) => status.success(),
        Ending::Slurm(task) => task.as_ref().is_none_or(|t| t.state == TaskState::Completed),
    };
    if succeeded && finished {
        return (State::Done, None);
    }
    let error = match ending {
        // A task Slurm stopped (cancelled, past its time) has no error of its own to print.
        Ending::Slurm(Some(Task {
            state: state @ TaskState::Ended(word),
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

/// Runs (or resumes) the ensemble of the case file `case_path` into `dir`.
pub fn run(case_path: &Path, dir: &Path, plan: &Plan, progress: &Progress) -> Result<Record> {
    let text =
        std::fs::read_to_string(case_path).with_context(|| format!("cannot read case file {}", case_path.display()))?;
    let case = Case::load(case_path)?;
    run_case(&text, &case, case_path, dir, plan, progress)
}

/// Resumes the ensemble in `dir` from its own case.toml and record: every member that did
/// not finish runs (or is followed) again; `members`, where given, may add members.
pub fn resume(dir: &Path, members: Option<usize>, plan: &Plan, progress: &Progress) -> Result<Record> {
    let record = Record::load(dir).with_context(|| {
        format!(
            "{} holds no ensemble to resume: start one with `sheetflow ensemble CASE --members N --out {}`",
            dir.display(),
            dir.display()
        )
    })?;
    let path = dir.join("case.toml");
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut case = Case::load(&path)?;
    case.name = Some(record.case.clone());
    let plan = Plan {
        members: members.unwrap_or(record.members.len()),
        ..plan.clone()
    };
    run_case(&text, &case, &path, dir, &plan, progress)
}

fn run_case(text: &str, case: &Case, case_path: &Path, dir: &Path, plan: &Plan, progress: &Progress) -> Result<Record> {
    if case.flow.is_none() || case.classes.is_empty() {
        bail!(
            "an ensemble needs a coupled case ([[classes]] and [flow]); {} is not one",
            case_path.display()
        );
    }
    if plan.members == 0 {
        bail!("--members must be at least 1");
    }
    if let Executor::Slurm(_) = plan.executor {
        slurm::check_available()?;
    }
    std::fs::create_dir_all(dir.join(MEMBERS)).with_context(|| format!("cannot create {}", dir.display()))?;
    claim(dir, text, case_path)?;
    let previous = dir
        .join("ensemble.json")
        .exists()
        .then(|| Record::load(dir))
        .transpose()?;
    let mut record = Record {
        format: FORMAT.into(),
        version: VERSION,
        case: case.name().into(),
        members: write_members(dir, text, case, plan.members, previous.as_ref())?,
        wall_seconds: 0.0,
        jobs: match plan.executor {
            Executor::Local { jobs } => Some(jobs),
            Executor::Slurm(_) => None,
        },
        threads: plan.threads,
        executor: match plan.executor {
            Executor::Local { .. } => "local".into(),
            Executor::Slurm(_) => "slurm".into(),
        },
        slurm_jobs: previous.map(|p| p.slurm_jobs).unwrap_or_default(),
    };
    let live = live_in_slurm(&record)?;
    if let (Executor::Local { .. }, Some((job, members))) = (&plan.executor, live.iter().next()) {
        bail!(
            "member(s) {} of this ensemble are still queued or running in Slurm job {job}: follow them with \
             `sheetflow ensemble --resume {} --executor slurm`, or cancel them (scancel {job}) before running the \
             ensemble here",
            numbers(members.keys().copied()),
            dir.display()
        );
    }
    record.save(dir)?;
    let started = Instant::now();
    match &plan.executor {
        Executor::Local { jobs } => run_local(&mut record, dir, case, plan.threads, *jobs, progress)?,
        Executor::Slurm(options) => run_slurm(&mut record, dir, case, plan.threads, options, live, progress)?,
    }
    record.wall_seconds = started.elapsed().as_secs_f64();
    record.save(dir)?;
    Ok(record)
}

/// Makes `dir` the folder of the ensemble of the case `text` (from `case_path`): its
/// case.toml is written, or, where there is one, must be that case.
fn claim(dir: &Path, text: &str, case_path: &Path) -> Result<()> {
    let stored = dir.join("case.toml");
    match std::fs::read_to_string(&stored) {
        Ok(old) if old != text => bail!(
            "{} holds an ensemble of another case (its case.toml differs from {}): choose another --out, or remove \
             the folder",
            dir.display(),
            case_path.display()
        ),
        Ok(_) => {}
        Err(_) => write_atomically(&stored, text.as_bytes())?,
    }
    Ok(())
}

/// Each member's case file in `dir` (written, or, where there is one, checked unedited), its
/// seeds and whether it finished before (with the wall time `previous` recorded then).
fn write_members(dir: &Path, text: &str, case: &Case, count: usize, previous: Option<&Record>) -> Result<Vec<Member>> {
    let mut members = Vec::new();
    for number in 1..=count {
        let folder = format!("{MEMBERS}/{number:02}");
        let member_text = member_case(text, case, number)?;
        let file = dir.join(format!("{folder}.toml"));
        match std::fs::read_to_string(&file) {
            Ok(old) if old != member_text => {
                bail!("{} was edited: remove it to start that member again", file.display())
            }
            Ok(_) => {}
            Err(_) => write_atomically(&file, member_text.as_bytes())?,
        }
        let done = dir.join(&folder).join("summary.json").exists();
        let before = previous.and_then(|r| r.members.iter().find(|m| m.number == number && m.state == State::Done));
        let (bed_seed, coupling_seed) = member_seeds(case, number);
        members.push(Member {
            number,
            folder,
            bed_seed,
            coupling_seed,
            state: if done { State::Done } else { State::Waiting },
            wall_seconds: before.filter(|_| done).and_then(|m| m.wall_seconds),
            error: None,
        });
    }
    Ok(members)
}

/// The members that did not finish and are still queued or running in a Slurm job the
/// record lists: by job id, each member's number and state. Where Slurm cannot be asked
/// here (a folder brought from a cluster), none.
fn live_in_slurm(record: &Record) -> Result<BTreeMap<String, BTreeMap<usize, Task>>> {
    let open: Vec<&SlurmJob> = record
        .slurm_jobs
        .iter()
        .filter(|j| {
            j.members
                .iter()
                .any(|n| record.members.iter().any(|m| m.number == *n && m.state != State::Done))
        })
        .collect();
    if open.is_empty() || slurm::check_available().is_err() {
        return Ok(BTreeMap::new());
    }
    let mut live = BTreeMap::new();
    for job in open {
        let states: BTreeMap<usize, Task> = slurm::query(&job.job)?
            .into_iter()
            .filter(|(n, t)| t.state.is_live() && job.members.contains(n))
            .collect();
        if !states.is_empty() {
            live.insert(job.job.clone(), states);
        }
    }
    Ok(live)
}

/// Where member `number` is in the record.
fn index_of(record: &Record, number: usize) -> Option<usize> {
    record.members.iter().position(|m| m.number == number)
}

/// Member numbers as "01, 03".
fn numbers(numbers: impl Iterator<Item = usize>) -> String {
    numbers.map(|n| format!("{n:02}")).collect::<Vec<_>>().join(", ")
}

/// A member being run: where in the record, the length of its log when this attempt began
/// (so that its error is this attempt's), and since when it runs.
struct Attempt {
    index: usize,
    log_from: u64,
    since: Option<Instant>,
}

impl Attempt {
    fn new(index: usize, record: &Record, dir: &Path) -> Attempt {
        let log = dir.join(record.members[index].log());
        Attempt {
            index,
            log_from: std::fs::metadata(log).map_or(0, |m| m.len()),
            since: None,
        }
    }

    /// This attempt's part of the member's log.
    fn log(&self, record: &Record, dir: &Path) -> String {
        let bytes = std::fs::read(dir.join(record.members[self.index].log())).unwrap_or_default();
        let from = (self.log_from as usize).min(bytes.len());
        String::from_utf8_lossy(&bytes[from..]).into_owned()
    }

    /// Records how the attempt ended, says so on the bar and saves the record.
    fn end(self, ending: &Ending, record: &mut Record, dir: &Path, bar: &Bar) -> Result<()> {
        let log = self.log(record, dir);
        let member = &mut record.members[self.index];
        let finished = dir.join(&member.folder).join("summary.json").exists();
        let (state, error) = judge(ending, finished, &log);
        member.state = state;
        member.wall_seconds = match ending {
            Ending::Slurm(Some(Task { seconds: Some(s), .. })) => Some(*s),
            _ => self.since.map(|s| s.elapsed().as_secs_f64()),
        };
        match &error {
            None => bar.line(&format!("member {:02} done", member.number)),
            Some(e) => bar.line(&format!(
                "member {:02} failed: {e} (log: {})",
                member.number,
                member.log()
            )),
        }
        member.error = error;
        record.save(dir)
    }
}

/// The bar of an ensemble's run, which counts the members' simulated time, s.
fn members_bar(record: &Record, case: &Case, running: usize, how: &str, progress: &Progress) -> (Bar, f64) {
    let duration = case.coupling.periods * case.flow.as_ref().map_or(0.0, |f| f.period);
    let done_before = record.finished().count();
    let bar = progress.bar(
        &format!(
            "ensemble of {} members ({done_before} finished before), {how}, members' time",
            record.members.len()
        ),
        running as f64 * duration,
    );
    (bar, duration)
}

/// The members' simulated time the bar shows: the ended ones whole, the others from their
/// logs.
fn members_time(ended: f64, attempts: &[&Attempt], record: &Record, dir: &Path, duration: f64) -> f64 {
    let partial: f64 = attempts.iter().map(|a| progress_in_log(&a.log(record, dir))).sum();
    (ended + partial) * duration
}

/// Runs the members of `record` still waiting here, `jobs` at once, each a `sheetflow run`
/// of its own, saving the record as each ends.
fn run_local(
    record: &mut Record,
    dir: &Path,
    case: &Case,
    threads: usize,
    jobs: usize,
    progress: &Progress,
) -> Result<()> {
    let program = std::env::current_exe().context("cannot find this program to run the members")?;
    let waiting: Vec<usize> = (0..record.members.len())
        .filter(|&m| record.members[m].state != State::Done)
        .collect();
    let how = format!("{jobs} at once at {threads} thread(s) each");
    let (bar, duration) = members_bar(record, case, waiting.len(), &how, progress);
    let mut queue = waiting.into_iter();
    let mut running: Vec<(Attempt, Child)> = Vec::new();
    let mut ended = 0.0;
    loop {
        while running.len() < jobs.max(1) {
            let Some(m) = queue.next() else { break };
            let mut attempt = Attempt::new(m, record, dir);
            let child = start(&program, dir, &record.members[m], threads)?;
            attempt.since = Some(Instant::now());
            running.push((attempt, child));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(250));
        let mut still = Vec::new();
        for (attempt, mut child) in running {
            match child.try_wait()? {
                None => still.push((attempt, child)),
                Some(status) => {
                    ended += 1.0;
                    attempt.end(&Ending::Exited(status), record, dir, &bar)?;
                }
            }
        }
        running = still;
        let attempts: Vec<&Attempt> = running.iter().map(|(a, _)| a).collect();
        bar.update(
            members_time(ended, &attempts, record, dir, duration),
            &format!("{} running, {ended:.0} ended this time", running.len()),
        );
    }
    bar.finish("ensemble done");
    Ok(())
}

/// Starts one member in the ensemble's folder with the arguments a Slurm task gets
/// ([`slurm::run_task`]): `sheetflow run` on its case, continued from its checkpoint where
/// it has one.
fn start(program: &Path, dir: &Path, member: &Member, threads: usize) -> Result<Child> {
    let log_path = dir.join(member.log());
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    Command::new(program)
        .current_dir(dir)
        .args(slurm::run_task(
            &format!("{}.toml", member.folder),
            &member.folder,
            threads,
        ))
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("cannot start member {:02} ({})", member.number, program.display()))
}

/// Submits the members of `record` that did not finish and are not `live` in a job
/// submitted before as one Slurm job array, then follows that job and the live ones until
/// every task has ended, saving the record as each ends. Interrupting this leaves the jobs
/// to Slurm; the same command follows them again.
fn run_slurm(
    record: &mut Record,
    dir: &Path,
    case: &Case,
    threads: usize,
    options: &slurm::Options,
    live: BTreeMap<String, BTreeMap<usize, Task>>,
    progress: &Progress,
) -> Result<()> {
    let program = slurm::reachable_program(&std::env::current_exe()?)?;
    let folder = dir
        .canonicalize()
        .with_context(|| format!("cannot find {}", dir.display()))?;
    // Followed tasks: job id and member number → the attempt.
    let mut followed: BTreeMap<(String, usize), Attempt> = BTreeMap::new();
    for (job, members) in &live {
        for &number in members.keys() {
            if let Some(i) = index_of(record, number) {
                followed.insert((job.clone(), number), Attempt::new(i, record, dir));
            }
        }
    }
    let submit: Vec<usize> = record
        .members
        .iter()
        .filter(|m| m.state != State::Done && !followed.keys().any(|(_, n)| *n == m.number))
        .map(|m| m.number)
        .collect();
    if !live.is_empty() {
        eprintln!(
            "following member(s) {} still in Slurm job(s) {}",
            numbers(followed.keys().map(|(_, n)| *n)),
            live.keys().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    if !submit.is_empty() {
        // Task k is member k: the list holds every member, the array the ones to run.
        let tasks: Vec<Vec<String>> = record
            .members
            .iter()
            .map(|m| slurm::run_task(&format!("{}.toml", m.folder), &m.folder, threads))
            .collect();
        let array = slurm::Array {
            folder: &folder,
            tasks: &tasks,
            logs: MEMBERS,
            program: &program,
            name: &format!("sheetflow-{}", record.case),
        };
        let attempts: Vec<Attempt> = submit
            .iter()
            .map(|&n| Attempt::new(index_of(record, n).expect("a member to submit"), record, dir))
            .collect();
        let options = slurm::Options {
            cpus_per_task: threads,
            ..options.clone()
        };
        let job = slurm::submit(&array, &options, &submit)?;
        record.slurm_jobs.push(SlurmJob {
            job: job.clone(),
            members: submit.clone(),
        });
        record.save(dir)?;
        eprintln!(
            "submitted member(s) {} as Slurm job array {job} (sbatch's command is in {}); following it: \
             interrupting this leaves the job to Slurm, and `sheetflow ensemble --resume {} --executor slurm` \
             follows it again",
            numbers(submit.iter().copied()),
            folder.join("slurm/submitted").display(),
            dir.display()
        );
        for (number, attempt) in submit.into_iter().zip(attempts) {
            followed.insert((job.clone(), number), attempt);
        }
    }
    follow(record, dir, case, followed, progress)
}

/// Follows the members' Slurm tasks until each has ended ([`slurm::follow`]), ending each
/// one's attempt as it ends, with the progress from the members' logs on one bar.
fn follow(
    record: &mut Record,
    dir: &Path,
    case: &Case,
    mut followed: BTreeMap<(String, usize), Attempt>,
    progress: &Progress,
) -> Result<()> {
    let (bar, duration) = members_bar(record, case, followed.len(), "as Slurm tasks", progress);
    let ended = std::cell::Cell::new(0.0);
    let tasks: Vec<(String, usize)> = followed.keys().cloned().collect();
    // Both closures need the record and the attempts; a cell hands them to one at a time.
    let state = std::cell::RefCell::new((record, &mut followed));
    slurm::follow(
        tasks,
        |live| {
            let (record, followed) = &mut *state.borrow_mut();
            let running = live.iter().filter(|(_, t)| t.state == TaskState::Running);
            for (task, _) in running.clone() {
                if let Some(a) = followed.get_mut(task) {
                    a.since.get_or_insert_with(Instant::now);
                }
            }
            let attempts: Vec<&Attempt> = followed.values().collect();
            bar.update(
                members_time(ended.get(), &attempts, record, dir, duration),
                &format!(
                    "{} queued, {} running, {:.0} ended this time",
                    live.len() - running.clone().count(),
                    running.count(),
                    ended.get()
                ),
            );
            Ok(())
        },
        |task, last| {
            let (record, followed) = &mut *state.borrow_mut();
            ended.set(ended.get() + 1.0);
            let attempt = followed.remove(task).expect("a followed task");
            attempt.end(&Ending::Slurm(last), record, dir, &bar)
        },
    )?;
    bar.finish("ensemble done");
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The member cases and the reading of a member's log, on constructed text whose answer
    //! is exact.

    use super::*;

    #[test]
    fn a_member_differs_from_the_case_only_in_its_seeds_and_name() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        let mut case = Case::parse(&text).unwrap();
        case.name = Some("quick".into());
        let third = Case::parse(&member_case(&text, &case, 3).unwrap()).unwrap();
        assert_eq!(third.bed.seed, case.bed.seed + 2);
        assert_eq!(third.coupling.seed, case.coupling.seed + 2);
        assert_eq!(third.name.as_deref(), Some("quick-member-03"));
        let mut back = third.clone();
        back.bed.seed = case.bed.seed;
        back.coupling.seed = case.coupling.seed;
        back.name = case.name.clone();
        assert_eq!(back, case);
        let first = Case::parse(&member_case(&text, &case, 1).unwrap()).unwrap();
        assert_eq!(
            (first.bed.seed, first.coupling.seed),
            (case.bed.seed, case.coupling.seed)
        );
    }

    #[test]
    fn progress_is_the_last_exchange_the_member_printed() {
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
    fn a_member_is_done_only_when_its_run_ended_well_and_wrote_its_summary() {
        use std::os::unix::process::ExitStatusExt;
        let task = |word: &str| {
            Ending::Slurm(Some(Task {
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
        // A task Slurm has forgotten is judged by its summary alone.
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
}
