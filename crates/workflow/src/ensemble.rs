//! `sheetflow ensemble CASE --members N`: N runs of one coupled case that differ only in their
//! seeds, the bed's (`bed.seed`) and the fluctuation's (`coupling.seed`), both the case's
//! plus the member's number from 0. A granular bed is chaotic, so a claim about its sorting
//! holds only against the spread of such members (`sheetflow post` on the folder).
//!
//! The folder holds `case.toml` (the case as given), `members/NN.toml` (member NN's case),
//! `members/NN/` (its run folder, as `sheetflow run` writes it), `members/NN.log` (its
//! output) and `ensemble.json` (each member's seeds, state and wall time). Each member is
//! `sheetflow run members/NN.toml --out members/NN --continue` of this same program, in the
//! ensemble's folder, at `threads` threads, whoever runs it ([`crate::executor`]): processes on this
//! machine, `jobs` at once, or the tasks of a Slurm job array. So the folder holds
//! the same results, byte for byte but the timings, whichever executor ran it, and can be
//! moved whole. A member that stops (an overlap the engine refuses, say) is reported with
//! its error while the others go on. Running the command again on the same folder (or
//! `--resume` on it) resumes member by member: a finished member is kept, a started one
//! continues from its last checkpoint, a new one starts, and one still queued or running in
//! a Slurm job submitted before is followed there, not submitted twice.

use crate::case::Case;
use crate::executor::{self, progress_in_log, Attempt, Backend, Batch, Earlier, Observer, Outcome, Task};
use crate::files::write_atomically;
use crate::progress::{Bar, Progress};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Where a member stands: the executor's state of its task, as `ensemble.json` records it.
pub use crate::executor::State;

const FORMAT: &str = "sheetflow-ensemble";
const VERSION: u32 = 1;

/// The subfolder of an ensemble with the members' cases, logs and run folders.
const MEMBERS: &str = "members";

/// How an ensemble is run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The members.
    pub members: usize,
    /// Threads of each member (with Slurm, also each task's CPUs).
    pub threads: usize,
    /// Who runs them.
    pub executor: Backend,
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

/// Runs (or resumes) the ensemble of the case file `case_path` into `dir`.
pub fn run(case_path: &Path, dir: &Path, plan: &Plan, progress: &Progress) -> Result<Record> {
    let text =
        std::fs::read_to_string(case_path).with_context(|| format!("cannot read case file {}", case_path.display()))?;
    let case = Case::load(case_path)?;
    let text = case.portable_text(&text)?;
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
    plan.executor.check()?;
    std::fs::create_dir_all(dir.join(MEMBERS)).with_context(|| format!("cannot create {}", dir.display()))?;
    claim(dir, text, case_path)?;
    let mut record = start_record(dir, text, case, plan)?;
    record.save(dir)?;
    let batch = member_batch(dir, &record, plan.threads)?;
    let waiting: Vec<usize> = record
        .members
        .iter()
        .filter(|m| m.state != State::Done)
        .map(|m| m.number)
        .collect();
    let how = match &plan.executor {
        Backend::Local { jobs } => format!("{jobs} at once at {} thread(s) each", plan.threads),
        Backend::Slurm(_) => "as Slurm tasks".into(),
    };
    let started = Instant::now();
    let mut watch = Watch {
        record: &mut record,
        dir,
        case,
        how,
        progress,
        bar: None,
        ended: 0,
        slurm: matches!(plan.executor, Backend::Slurm(_)),
    };
    executor::run(&batch, &plan.executor, &waiting, &mut watch)?;
    // With nothing left to run the bar still says so: every member finished before.
    let (bar, _) = match watch.bar.take() {
        Some(bar) => bar,
        None => members_bar(watch.record, case, 0, &watch.how, progress),
    };
    bar.finish("ensemble done");
    record.wall_seconds = started.elapsed().as_secs_f64();
    record.save(dir)?;
    Ok(record)
}

/// The folder's record at the start of this invocation: its members written (or checked
/// unedited), each done where its run folder holds its summary, and the Slurm jobs the
/// previous record lists kept.
fn start_record(dir: &Path, text: &str, case: &Case, plan: &Plan) -> Result<Record> {
    let previous = dir
        .join("ensemble.json")
        .exists()
        .then(|| Record::load(dir))
        .transpose()?;
    Ok(Record {
        format: FORMAT.into(),
        version: VERSION,
        case: case.name().into(),
        members: write_members(dir, text, case, plan.members, previous.as_ref())?,
        wall_seconds: 0.0,
        jobs: match plan.executor {
            Backend::Local { jobs } => Some(jobs),
            Backend::Slurm(_) => None,
        },
        threads: plan.threads,
        executor: plan.executor.name().into(),
        slurm_jobs: previous.map(|p| p.slurm_jobs).unwrap_or_default(),
    })
}

/// The members as the executor's tasks: task k is member k, `sheetflow run` on its case
/// file into its run folder at `threads` threads, continued from its checkpoint where it has
/// one ([`executor::slurm::run_task`]); its log is `members/NN.log`, its result its summary.
fn member_batch(dir: &Path, record: &Record, threads: usize) -> Result<Batch> {
    let resume = format!("sheetflow ensemble --resume {} --executor slurm", dir.display());
    let mut batch = Batch::new(
        dir,
        MEMBERS,
        &format!("sheetflow-{}", record.case),
        Earlier::Follow { resume },
    )?;
    for m in &record.members {
        let k = batch.push(Task {
            name: format!("member {:02}", m.number),
            args: executor::slurm::run_task(&format!("{}.toml", m.folder), &m.folder, threads),
            result: format!("{}/summary.json", m.folder),
        });
        debug_assert_eq!(k, m.number, "task k is member k");
    }
    Ok(batch)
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

/// Member numbers as "01, 03".
fn numbers(numbers: impl Iterator<Item = usize>) -> String {
    numbers.map(|n| format!("{n:02}")).collect::<Vec<_>>().join(", ")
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

/// What the ensemble does as its members run: records each member's end in ensemble.json,
/// each Slurm job submitted for it, and shows the members' simulated time on its bar.
struct Watch<'a> {
    record: &'a mut Record,
    dir: &'a Path,
    case: &'a Case,
    /// How the members run, for the bar's title.
    how: String,
    progress: &'a Progress,
    /// The bar, once the members are under way, with one member's simulated time, s.
    bar: Option<(Bar, f64)>,
    /// Members ended in this invocation.
    ended: usize,
    /// Whether Slurm runs them (the bar then counts the queued too).
    slurm: bool,
}

impl Observer for Watch<'_> {
    fn following(&mut self, _: &Batch, live: &BTreeMap<String, Vec<usize>>) -> Result<()> {
        eprintln!(
            "following member(s) {} still in Slurm job(s) {}",
            numbers(live.values().flatten().copied()),
            live.keys().cloned().collect::<Vec<_>>().join(", ")
        );
        Ok(())
    }

    fn submitted(&mut self, batch: &Batch, job: &str, indices: &[usize]) -> Result<()> {
        self.record.slurm_jobs.push(SlurmJob {
            job: job.into(),
            members: indices.to_vec(),
        });
        self.record.save(self.dir)?;
        eprintln!(
            "submitted member(s) {} as Slurm job array {job} (sbatch's command is in {}); following it: \
             interrupting this leaves the job to Slurm, and `sheetflow ensemble --resume {} --executor slurm` \
             follows it again",
            numbers(indices.iter().copied()),
            batch.folder.join("slurm/submitted").display(),
            self.dir.display()
        );
        Ok(())
    }

    fn begun(&mut self, _: &Batch) {
        let running = self.record.members.iter().filter(|m| m.state != State::Done).count();
        self.bar = Some(members_bar(self.record, self.case, running, &self.how, self.progress));
    }

    fn tick(&mut self, batch: &Batch, attempts: &[&Attempt]) {
        let Some((bar, duration)) = &self.bar else {
            return;
        };
        let partial: f64 = attempts.iter().map(|a| progress_in_log(&a.log(batch))).sum();
        let running = attempts.iter().filter(|a| a.running()).count();
        let state = if self.slurm {
            format!("{} queued, {running} running", attempts.len() - running)
        } else {
            format!("{running} running")
        };
        bar.update(
            (self.ended as f64 + partial) * duration,
            &format!("{state}, {} ended this time", self.ended),
        );
    }

    fn ended(&mut self, _: &Batch, outcome: &Outcome) -> Result<()> {
        self.ended += 1;
        let member = &mut self.record.members[outcome.index - 1];
        member.state = outcome.state;
        member.wall_seconds = outcome.seconds;
        let say = |line: &str| match &self.bar {
            Some((bar, _)) => bar.line(line),
            None => eprintln!("{line}"),
        };
        match &outcome.error {
            None => say(&format!("member {:02} done", member.number)),
            Some(e) => say(&format!(
                "member {:02} failed: {e} (log: {})",
                member.number,
                member.log()
            )),
        }
        member.error = outcome.error.clone();
        self.record.save(self.dir)
    }
}

#[cfg(test)]
mod tests {
    //! The member cases, on constructed text whose answer is exact.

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
}
