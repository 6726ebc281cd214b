//! `sheetflow ensemble CASE --members N`: N runs of one coupled case that differ only in their
//! seeds, the bed's (`bed.seed`) and the fluctuation's (`coupling.seed`), both the case's
//! plus the member's number from 0. A granular bed is chaotic, so a claim about its sorting
//! holds only against the spread of such members (`sheetflow post` on the folder).
//!
//! The folder holds `case.toml` (the case as given), `members/NN.toml` (member NN's case),
//! `members/NN/` (its run folder, as `sheetflow run` writes it), `members/NN.log` (its
//! output) and `ensemble.json` (each member's seeds, state and wall time). Each member is a
//! `sheetflow run` of this same program in a process of its own, at `threads` threads, as
//! many at once as `jobs`: a member that stops (an overlap the engine refuses, say) is
//! reported with its error while the others go on. Running the command again on the same
//! folder resumes member by member: a finished member is kept, a started one continues from
//! its last checkpoint, a new one starts.

use crate::case::Case;
use crate::checkpoint::write_atomically;
use crate::progress::Progress;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const FORMAT: &str = "sheetflow-ensemble";
const VERSION: u32 = 1;

/// How an ensemble is run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The members.
    pub members: usize,
    /// Members run at once.
    pub jobs: usize,
    /// Threads of each member.
    pub threads: usize,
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
    /// The wall time of its last attempt, s.
    pub wall_seconds: Option<f64>,
    /// Why it stopped, where it failed: the error line of its log.
    pub error: Option<String>,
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
    /// Members run at once and threads of each in the last invocation.
    pub jobs: usize,
    /// Threads per member.
    pub threads: usize,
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

/// Runs (or resumes) the ensemble of the case file `case_path` into `dir`.
pub fn run(case_path: &Path, dir: &Path, plan: &Plan, progress: &Progress) -> Result<Record> {
    let text =
        std::fs::read_to_string(case_path).with_context(|| format!("cannot read case file {}", case_path.display()))?;
    let case = Case::load(case_path)?;
    if case.flow.is_none() || case.classes.is_empty() {
        bail!(
            "an ensemble needs a coupled case ([[classes]] and [flow]); {} is not one",
            case_path.display()
        );
    }
    if plan.members == 0 {
        bail!("--members must be at least 1");
    }
    std::fs::create_dir_all(dir.join("members")).with_context(|| format!("cannot create {}", dir.display()))?;
    claim(dir, &text, case_path)?;
    let mut record = Record {
        format: FORMAT.into(),
        version: VERSION,
        case: case.name().into(),
        members: write_members(dir, &text, &case, plan.members)?,
        wall_seconds: 0.0,
        jobs: plan.jobs,
        threads: plan.threads,
    };
    record.save(dir)?;
    let started = Instant::now();
    run_waiting(&mut record, dir, &case, plan, progress)?;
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
/// seeds and whether it finished before (with the wall time recorded then).
fn write_members(dir: &Path, text: &str, case: &Case, count: usize) -> Result<Vec<Member>> {
    // A member finished before keeps its recorded wall time.
    let previous = dir
        .join("ensemble.json")
        .exists()
        .then(|| Record::load(dir))
        .transpose()?;
    let mut members = Vec::new();
    for number in 1..=count {
        let folder = format!("members/{number:02}");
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
        let before = previous
            .as_ref()
            .and_then(|r| r.members.iter().find(|m| m.number == number && m.state == State::Done));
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

/// Runs the members of `record` still waiting, `plan.jobs` at once, each a `sheetflow run`
/// of its own, saving the record as each ends.
fn run_waiting(record: &mut Record, dir: &Path, case: &Case, plan: &Plan, progress: &Progress) -> Result<()> {
    let program = std::env::current_exe().context("cannot find this program to run the members")?;
    let waiting: Vec<usize> = (0..record.members.len())
        .filter(|&m| record.members[m].state == State::Waiting)
        .collect();
    let done_before = record.members.len() - waiting.len();
    // The bar counts the simulated time of the members run now, s.
    let duration = case.coupling.periods * case.flow.as_ref().map_or(0.0, |f| f.period);
    let bar = progress.bar(
        &format!(
            "ensemble of {} members ({done_before} finished before), {} at once at {} thread(s) each, members' time",
            record.members.len(),
            plan.jobs,
            plan.threads
        ),
        waiting.len() as f64 * duration,
    );
    let mut queue = waiting.into_iter();
    let mut running: Vec<(usize, Child, Instant)> = Vec::new();
    let mut finished = 0.0;
    loop {
        while running.len() < plan.jobs.max(1) {
            let Some(m) = queue.next() else { break };
            let child = start(&program, dir, &record.members[m], plan.threads)?;
            running.push((m, child, Instant::now()));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(250));
        let mut still = Vec::new();
        for (m, mut child, since) in running {
            let member = &mut record.members[m];
            let log = std::fs::read_to_string(dir.join(format!("{}.log", member.folder))).unwrap_or_default();
            match child.try_wait()? {
                None => still.push((m, child, since)),
                Some(status) => {
                    member.wall_seconds = Some(since.elapsed().as_secs_f64());
                    finished += 1.0;
                    if status.success() {
                        member.state = State::Done;
                        bar.line(&format!("member {:02} done", member.number));
                    } else {
                        member.state = State::Failed;
                        let error = error_in_log(&log).unwrap_or_else(|| format!("it exited with {status}"));
                        bar.line(&format!("member {:02} failed: {error}", member.number));
                        member.error = Some(error);
                    }
                    record.save(dir)?;
                }
            }
        }
        running = still;
        let partial: f64 = running
            .iter()
            .map(|(m, _, _)| {
                let log = std::fs::read_to_string(dir.join(format!("{}.log", record.members[*m].folder)));
                progress_in_log(&log.unwrap_or_default())
            })
            .sum();
        bar.update(
            (finished + partial) * duration,
            &format!("{} running, {finished:.0} ended this time", running.len()),
        );
    }
    bar.finish("ensemble done");
    Ok(())
}

/// Starts one member: `sheetflow run` on its case, or `--resume` where it has a checkpoint.
fn start(program: &Path, dir: &Path, member: &Member, threads: usize) -> Result<Child> {
    let run_dir = dir.join(&member.folder);
    let case = dir.join(format!("{}.toml", member.folder));
    let log_path = dir.join(format!("{}.log", member.folder));
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    let mut command = Command::new(program);
    command.arg("run");
    if run_dir.join("checkpoint.json").exists() {
        command.arg("--resume").arg(&run_dir);
    } else {
        command.arg(&case).arg("--out").arg(&run_dir);
    }
    command
        .args(["--threads", &threads.to_string()])
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log);
    command
        .spawn()
        .with_context(|| format!("cannot start member {:02} ({})", member.number, program.display()))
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
}
