//! The Slurm backend of the executor: a batch's tasks as one Slurm job array. The program
//! writes the task list and script, submits them with `sbatch`, follows the tasks with
//! `squeue` (and `sacct` for those Slurm has stopped listing) and leaves queueing, placement
//! and retries to Slurm; each task is the command the local backend would start, so a folder
//! holds the same results whichever ran it.
//!
//! [`run`] submits and follows; [`follow`] is the one loop that waits on a job. The
//! commands' output is read by the pure functions below ([`parse_submitted`],
//! [`parse_queue`], [`parse_elapsed`], [`parse_accounting`]), each unit-tested on text as
//! Slurm 22.05 prints it.

use super::{Attempt, Batch, Ending, Observer, Outcome};
use crate::files::write_atomically;
use anyhow::{bail, Context, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// What a user asks of Slurm for each task (`--executor slurm`'s options).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// The partition (`sbatch --partition`); the cluster's default where none is given.
    pub partition: Option<String>,
    /// Each task's time limit, `HH:MM:SS` (or any form `sbatch --time` takes); the
    /// partition's where none is given.
    pub time: Option<String>,
    /// CPUs of each task, which is also the run's thread count.
    pub cpus_per_task: usize,
    /// Slurm tasks of each run (`sbatch --ntasks`): 1, or the LAMMPS processes of a run on
    /// `engine.kind = "lammps"`, which it starts with `srun` in its allocation.
    pub ntasks: usize,
}

/// One job array of this program's commands: task k (from 1) runs `program` with the
/// arguments `tasks[k - 1]` in `folder`, its output appended to `LOGS/kk.log`, where LOGS
/// is `logs` inside `folder`. The arguments are listed in `slurm/tasks` of the folder, a
/// line a task, for the script to read.
#[derive(Clone, Debug)]
pub struct Array<'a> {
    /// The folder the tasks work in, absolute.
    pub folder: &'a Path,
    /// Each task's arguments, task 1 first (paths relative to `folder`, or absolute).
    pub tasks: &'a [Vec<String>],
    /// The subfolder of `folder` that holds the tasks' logs.
    pub logs: &'a str,
    /// The program the tasks run, absolute: the one that submits.
    pub program: &'a Path,
    /// The job's name in the queue.
    pub name: &'a str,
}

/// The arguments of a task that runs the case file `case` into the run folder `out` at
/// `threads` threads, continuing it from its checkpoint where it has one of that case
/// (`sheetflow run --continue`), so that a task Slurm requeues or a resubmitted one goes
/// on where it stopped.
pub fn run_task(case: &str, out: &str, threads: usize) -> Vec<String> {
    [
        "run",
        case,
        "--out",
        out,
        "--continue",
        "--threads",
        &threads.to_string(),
    ]
    .map(String::from)
    .to_vec()
}

impl Array<'_> {
    /// Task `index`'s log, relative to the folder.
    pub fn log(&self, index: usize) -> String {
        format!("{}/{index:02}.log", self.logs)
    }
}

/// Where a task stands, as Slurm reports it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TaskState {
    /// Waiting in the queue (PENDING, CONFIGURING, REQUEUED, SUSPENDED, ...).
    Queued,
    /// Running, or cleaning up after its run (RUNNING, COMPLETING).
    Running,
    /// Ended with exit code 0 (COMPLETED).
    Completed,
    /// Ended otherwise: Slurm's state word (FAILED, CANCELLED, TIMEOUT, OUT_OF_MEMORY,
    /// NODE_FAIL, ...).
    Ended(String),
}

impl TaskState {
    /// The state of Slurm's word for it (the first word: sacct prints "CANCELLED by 0").
    pub fn from_word(word: &str) -> TaskState {
        let word = word.split_whitespace().next().unwrap_or("").trim_end_matches('+');
        match word {
            "PENDING" | "CONFIGURING" | "REQUEUED" | "REQUEUE_FED" | "REQUEUE_HOLD" | "RESIZING" | "SUSPENDED"
            | "STOPPED" | "SIGNALING" | "STAGE_OUT" | "RESV_DEL_HOLD" => TaskState::Queued,
            "RUNNING" | "COMPLETING" => TaskState::Running,
            "COMPLETED" => TaskState::Completed,
            other => TaskState::Ended(other.to_string()),
        }
    }

    /// Whether the task may still run: queued or running.
    pub fn is_live(&self) -> bool {
        matches!(self, TaskState::Queued | TaskState::Running)
    }

    /// Why a task that ended without its results did, in words with the fix.
    pub fn explain(&self) -> String {
        match self {
            TaskState::Ended(s) if s == "TIMEOUT" => "it ran past the job's time limit (--time): resume the ensemble \
                 with a longer --time, and the member continues from its last checkpoint"
                .into(),
            TaskState::Ended(s) if s == "CANCELLED" => {
                "Slurm cancelled it (scancel, or the cluster's administrator); resuming the ensemble continues it \
                 from its last checkpoint"
                    .into()
            }
            TaskState::Ended(s) if s == "OUT_OF_MEMORY" => {
                "it ran out of the memory Slurm gave it: ask the partition for more".into()
            }
            TaskState::Ended(s) if s == "NODE_FAIL" || s == "BOOT_FAIL" => {
                "its node failed; resuming the ensemble continues it from its last checkpoint".into()
            }
            TaskState::Ended(s) if s == "PREEMPTED" => {
                "Slurm preempted it for other work; resuming the ensemble continues it from its last checkpoint".into()
            }
            TaskState::Ended(s) if s == "FAILED" => "it stopped without an error line in its log (killed by a \
                 signal, or a crash); resuming the ensemble continues it from its last checkpoint"
                .into(),
            TaskState::Ended(s) => format!("Slurm ended it as {s}"),
            TaskState::Completed => "it ended without writing its summary".into(),
            TaskState::Queued | TaskState::Running => "it has not ended".into(),
        }
    }
}

/// Quotes `text` for a POSIX shell: between single quotes, each single quote written as
/// `'\''`.
pub fn shell_quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The task list of `array`, `slurm/tasks`: a line per task, its arguments separated by
/// tabs. An argument with a tab or a line break is refused.
pub fn task_list(array: &Array) -> Result<String> {
    let mut text = String::new();
    for args in array.tasks {
        if let Some(bad) = args.iter().find(|a| a.contains(['\t', '\n', '\r'])) {
            bail!("the argument {bad:?} has a tab or a line break, which Slurm's task list cannot hold");
        }
        text.push_str(&args.join("\t"));
        text.push('\n');
    }
    Ok(text)
}

/// The task script: it enters the folder, checks that the program is there, and runs it
/// with the arguments of its array index's line in `slurm/tasks`.
pub fn task_script(array: &Array) -> String {
    let folder = shell_quoted(&array.folder.to_string_lossy());
    let program = shell_quoted(&array.program.to_string_lossy());
    format!(
        "#!/bin/sh\n\
         # Written by sheetflow: task k of the job array runs the program that submitted the array\n\
         # with the arguments of line k of slurm/tasks (a tab between two). Its options (--array,\n\
         # --output, --cpus-per-task, ...) are on sbatch's command line, in slurm/submitted.\n\
         program={program}\n\
         folder={folder}\n\
         cd \"$folder\" || {{ echo \"error: the task cannot enter $folder on node $(hostname): run in a folder \
         every node of the cluster sees (a shared file system)\"; exit 2; }}\n\
         if [ ! -x \"$program\" ]; then\n\
         \x20   echo \"error: the program $program that submitted this array is not reachable on node $(hostname): \
         install sheetflow on a file system the nodes share and submit from there\"\n\
         \x20   exit 2\n\
         fi\n\
         line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" slurm/tasks)\n\
         if [ -z \"$line\" ]; then\n\
         \x20   echo \"error: task $SLURM_ARRAY_TASK_ID has no line in $folder/slurm/tasks: submit the array again\"\n\
         \x20   exit 2\n\
         fi\n\
         set -f\n\
         IFS=$(printf '\\t')\n\
         set -- $line\n\
         exec \"$program\" \"$@\"\n"
    )
}

/// The `sbatch` arguments that submit `script` as the array of the task numbers `indices`.
pub fn sbatch_arguments(array: &Array, options: &Options, indices: &[usize], script: &Path) -> Vec<String> {
    let list: Vec<String> = indices.iter().map(|i| i.to_string()).collect();
    let mut args = vec![
        "--parsable".to_string(),
        format!("--job-name={}", array.name),
        format!("--array={}", list.join(",")),
        format!("--chdir={}", array.folder.display()),
        // %2a: the array index with two digits, as the logs are numbered.
        format!("--output={}", array.folder.join(array.logs).join("%2a.log").display()),
        "--open-mode=append".to_string(),
        format!("--ntasks={}", options.ntasks.max(1)),
        format!("--cpus-per-task={}", options.cpus_per_task.max(1)),
    ];
    if let Some(p) = &options.partition {
        args.push(format!("--partition={p}"));
    }
    if let Some(t) = &options.time {
        args.push(format!("--time={t}"));
    }
    args.push(script.display().to_string());
    args
}

/// The job id in what `sbatch --parsable` printed: "ID" or "ID;CLUSTER".
pub fn parse_submitted(stdout: &str) -> Result<String> {
    let id = stdout.trim().split(';').next().unwrap_or("").trim();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed no job id (it printed {:?})", stdout.trim());
    }
    Ok(id.to_string())
}

/// A task as Slurm reports it: its state and the wall time it has run, s (where given).
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Where it stands.
    pub state: TaskState,
    /// How long it has run or ran, s.
    pub seconds: Option<f64>,
}

/// A wall time as squeue's `%M` prints it: "S", "M:SS", "H:MM:SS" or "D-HH:MM:SS", in
/// seconds; `None` for anything else ("INVALID", "N/A").
pub fn parse_elapsed(text: &str) -> Option<f64> {
    let text = text.trim();
    let (days, clock) = match text.split_once('-') {
        Some((d, rest)) => (d.parse::<f64>().ok()?, rest),
        None => (0.0, text),
    };
    let mut seconds = 0.0;
    for part in clock.split(':') {
        seconds = seconds * 60.0 + part.parse::<f64>().ok()?;
    }
    Some(days * 86_400.0 + seconds)
}

/// The tasks in what `squeue -h -r -j JOB --states=all -o '%K|%T|%M'` printed, by task
/// index. A line whose index is not a number (a job that is not an array) is left out.
pub fn parse_queue(stdout: &str) -> BTreeMap<usize, Task> {
    stdout
        .lines()
        .filter_map(|line| {
            let mut fields = line.trim().split('|');
            let index = fields.next()?.trim().parse().ok()?;
            let state = TaskState::from_word(fields.next()?);
            let seconds = fields.next().and_then(parse_elapsed);
            Some((index, Task { state, seconds }))
        })
        .collect()
}

/// The tasks of job `job` in what `sacct -n -X -P -j JOB -o JobID,State,ElapsedRaw`
/// printed, by task index ("4_1|COMPLETED|12", "4_3|CANCELLED by 0|3"); lines of pending
/// ranges ("4_[5-7]|PENDING|0") and of other jobs are left out.
pub fn parse_accounting(stdout: &str, job: &str) -> BTreeMap<usize, Task> {
    stdout
        .lines()
        .filter_map(|line| {
            let mut fields = line.trim().split('|');
            let (of, index) = fields.next()?.split_once('_')?;
            (of == job).then_some(())?;
            let state = TaskState::from_word(fields.next()?);
            let seconds = fields.next().and_then(|s| s.trim().parse().ok());
            Some((index.parse().ok()?, Task { state, seconds }))
        })
        .collect()
}

/// The absolute path of `program`, checked to be a file: the tasks run it from elsewhere.
pub fn reachable_program(program: &Path) -> Result<PathBuf> {
    let path = program
        .canonicalize()
        .with_context(|| format!("cannot find this program ({}) to hand to Slurm", program.display()))?;
    if !path.is_file() {
        bail!("{} is not a file that Slurm's tasks could run", path.display());
    }
    Ok(path)
}

/// Checks that Slurm's commands are here, naming the fix where they are not.
pub fn check_available() -> Result<()> {
    for tool in ["sbatch", "squeue"] {
        let found = Command::new(tool).arg("--version").output();
        if !found.is_ok_and(|o| o.status.success()) {
            bail!(
                "--executor slurm needs Slurm's {tool}, which is not on PATH here: run on a machine of the cluster \
                 (a login node), or start a one-node cluster on this machine with scripts/start-slurm.sh"
            );
        }
    }
    Ok(())
}

/// Submits the tasks `indices` of `array` (from 1) as one job array of tasks of `threads`
/// threads, returning the job id: writes `slurm/tasks` and `slurm/task.sh` into the folder,
/// and appends the exact sbatch command to `slurm/submitted`, for the user to read or
/// repeat.
pub fn submit_array(array: &Array, options: &Options, indices: &[usize]) -> Result<String> {
    let dir = array.folder.join("slurm");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::create_dir_all(array.folder.join(array.logs))?;
    write_atomically(&dir.join("tasks"), task_list(array)?.as_bytes())?;
    let script = dir.join("task.sh");
    write_atomically(&script, task_script(array).as_bytes())?;
    let args = sbatch_arguments(array, options, indices, &script);
    let output = Command::new("sbatch")
        .args(&args)
        .output()
        .context("cannot run sbatch")?;
    if !output.status.success() {
        bail!(
            "sbatch refused the job array: {} (check --partition, --time and --cpus-per-task against `sinfo`)",
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let id = parse_submitted(&String::from_utf8_lossy(&output.stdout))?;
    let line = format!(
        "job {id}: sbatch {}\n",
        args.iter().map(|a| shell_quoted(a)).collect::<Vec<_>>().join(" ")
    );
    use std::io::Write;
    let log = dir.join("submitted");
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log)
        .and_then(|mut f| f.write_all(line.as_bytes()))
        .with_context(|| format!("cannot write {}", log.display()))?;
    Ok(id)
}

/// One poll of [`follow`]: the tasks that ended since the last, with Slurm's last word on
/// each (`None` where Slurm no longer knows it), and those still queued or running.
pub struct Poll {
    /// Ended tasks (job id, task index).
    pub ended: Vec<((String, usize), Option<Task>)>,
    /// Live tasks with their state.
    pub live: Vec<((String, usize), Task)>,
}

/// Follows the tasks `tasks` (job id, task index) until each has ended, polling Slurm at a
/// growing interval (1 s at first, at most 15 s, so as not to load a cluster's
/// controller) and handing each poll to `each`; a task appears among the ended once.
pub fn follow(mut tasks: Vec<(String, usize)>, mut each: impl FnMut(Poll) -> Result<()>) -> Result<()> {
    let mut interval = Duration::from_secs(1);
    while !tasks.is_empty() {
        std::thread::sleep(interval);
        interval = interval.mul_f64(1.5).min(Duration::from_secs(15));
        let jobs: BTreeSet<&String> = tasks.iter().map(|(j, _)| j).collect();
        let states = jobs
            .into_iter()
            .map(|job| Ok((job.clone(), query(job)?)))
            .collect::<Result<BTreeMap<String, BTreeMap<usize, Task>>>>()?;
        let mut poll = Poll {
            ended: Vec::new(),
            live: Vec::new(),
        };
        for task in tasks {
            match states.get(&task.0).and_then(|s| s.get(&task.1)).cloned() {
                Some(t) if t.state.is_live() => poll.live.push((task, t)),
                other => poll.ended.push((task, other)),
            }
        }
        tasks = poll.live.iter().map(|(task, _)| task.clone()).collect();
        each(poll)?;
    }
    Ok(())
}

/// The Slurm backend: submits the tasks `waiting` of `batch` that are not among `followed`
/// (tasks of earlier jobs still live, by job id) as one job array, then follows those and
/// the followed ones until each has ended, telling `observer`; returns how each ended.
/// Interrupting this leaves the jobs to Slurm; the same command follows them again.
pub fn run(
    batch: &Batch,
    options: &Options,
    waiting: &[usize],
    followed: &BTreeMap<String, Vec<usize>>,
    observer: &mut dyn Observer,
) -> Result<Vec<Outcome>> {
    let program = reachable_program(&std::env::current_exe()?)?;
    let mut attempts: BTreeMap<(String, usize), Attempt> = BTreeMap::new();
    for (job, tasks) in followed {
        for &k in tasks {
            attempts.insert((job.clone(), k), Attempt::new(k, batch));
        }
    }
    if !attempts.is_empty() {
        observer.following(batch, followed)?;
    }
    let submit: Vec<usize> = waiting
        .iter()
        .copied()
        .filter(|k| !attempts.keys().any(|(_, n)| n == k))
        .collect();
    if !submit.is_empty() {
        let tasks: Vec<Vec<String>> = batch.tasks.iter().map(|t| t.args.clone()).collect();
        let array = Array {
            folder: &batch.folder,
            tasks: &tasks,
            logs: &batch.logs,
            program: &program,
            name: &batch.job_name,
        };
        let fresh: Vec<Attempt> = submit.iter().map(|&k| Attempt::new(k, batch)).collect();
        let job = submit_array(&array, options, &submit)?;
        observer.submitted(batch, &job, &submit)?;
        for attempt in fresh {
            attempts.insert((job.clone(), attempt.index), attempt);
        }
    }
    let mut outcomes = Vec::new();
    observer.begun(batch);
    follow(attempts.keys().cloned().collect(), |poll| {
        for (task, last) in poll.ended {
            let attempt = attempts.remove(&task).expect("a followed task");
            let outcome = attempt.end(&Ending::Slurm(last), batch);
            observer.ended(batch, &outcome)?;
            outcomes.push(outcome);
        }
        for (task, t) in &poll.live {
            if t.state == TaskState::Running {
                if let Some(a) = attempts.get_mut(task) {
                    a.started();
                }
            }
        }
        let running: Vec<&Attempt> = attempts.values().collect();
        observer.tick(batch, &running);
        Ok(())
    })?;
    Ok(outcomes)
}

/// The job ids in a folder's `slurm/submitted` ("job ID: sbatch ..." a line), oldest first.
pub fn submitted_jobs(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("job ")?.split_once(':').map(|(id, _)| id.to_string()))
        .collect()
}

/// The states of job `job`'s tasks that Slurm still knows: `squeue` first; for a task it
/// no longer lists, `sacct` where the cluster keeps accounts. A task neither knows is left
/// out (it ended long ago).
pub fn query(job: &str) -> Result<BTreeMap<usize, Task>> {
    let queue = Command::new("squeue")
        .args(["-h", "-r", "-j", job, "--states=all", "-o", "%K|%T|%M"])
        .output()
        .context("cannot run squeue")?;
    // squeue fails with "Invalid job id" once the whole job has left slurmctld's memory.
    let mut states = if queue.status.success() {
        parse_queue(&String::from_utf8_lossy(&queue.stdout))
    } else {
        BTreeMap::new()
    };
    if let Ok(accounts) = Command::new("sacct")
        .args(["-n", "-X", "-P", "-j", job, "-o", "JobID,State,ElapsedRaw"])
        .output()
    {
        if accounts.status.success() {
            for (index, task) in parse_accounting(&String::from_utf8_lossy(&accounts.stdout), job) {
                states.entry(index).or_insert(task);
            }
        }
    }
    Ok(states)
}

#[cfg(test)]
mod tests {
    //! The script, the sbatch command line and the reading of Slurm's output, on text as
    //! Slurm 22.05 prints it; every answer is exact.

    use super::*;

    fn array<'a>(folder: &'a Path, program: &'a Path, tasks: &'a [Vec<String>]) -> Array<'a> {
        Array {
            folder,
            tasks,
            logs: "members",
            program,
            name: "sheetflow-quick",
        }
    }

    #[test]
    fn the_script_runs_the_submitting_program_in_the_folder() {
        let folder = Path::new("/scratch/it's here");
        let program = Path::new("/opt/sheetflow/bin/sheetflow");
        let script = task_script(&array(folder, program, &[]));
        assert!(script.starts_with("#!/bin/sh\n"));
        assert!(script.contains("program='/opt/sheetflow/bin/sheetflow'\n"), "{script}");
        assert!(script.contains(r"folder='/scratch/it'\''s here'"), "{script}");
        assert!(script.ends_with("exec \"$program\" \"$@\"\n"));
        assert!(script.contains("error: the program $program that submitted this array is not reachable"));
    }

    /// The script itself, run by sh with a stand-in program that prints each argument on a
    /// line: task 2 gets its line's arguments whole, spaces, quotes and a star included.
    #[test]
    fn the_script_hands_its_line_of_the_task_list_to_the_program_in_sh() {
        let dir = tempfile::tempdir().unwrap();
        let program = dir.path().join("sheetflow");
        std::fs::write(&program, "#!/bin/sh\nprintf '%s\\n' \"$@\"\n").unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&program, std::fs::Permissions::from_mode(0o755)).unwrap();
        let tasks = [
            run_task("members/01.toml", "members/01", 1),
            run_task("dt/0.3 of 'stable' */02.toml", "dt/0.3 of 'stable' */02", 2),
        ];
        let a = array(dir.path(), &program, &tasks);
        std::fs::create_dir_all(dir.path().join("slurm")).unwrap();
        std::fs::write(dir.path().join("slurm/tasks"), task_list(&a).unwrap()).unwrap();
        let run = |task: &str| {
            let out = Command::new("sh")
                .arg("-c")
                .arg(task_script(&a))
                .env("SLURM_ARRAY_TASK_ID", task)
                .output()
                .unwrap();
            String::from_utf8_lossy(&out.stdout).into_owned()
        };
        assert_eq!(
            run("2"),
            "run\ndt/0.3 of 'stable' */02.toml\n--out\ndt/0.3 of 'stable' */02\n--continue\n--threads\n2\n"
        );
        assert!(run("3").contains("error: task 3 has no line"));
        let bad = [vec!["a\tb.toml".to_string()]];
        assert!(task_list(&array(dir.path(), &program, &bad)).is_err());
    }

    #[test]
    fn sbatch_gets_the_indices_the_logs_and_only_the_options_given() {
        let folder = Path::new("/scratch/ens");
        let program = Path::new("/bin/sheetflow");
        let options = Options {
            partition: None,
            time: Some("01:30:00".into()),
            cpus_per_task: 2,
            ntasks: 1,
        };
        let args = sbatch_arguments(
            &array(folder, program, &[]),
            &options,
            &[1, 3, 4],
            Path::new("/scratch/ens/slurm/t.sh"),
        );
        assert_eq!(
            args,
            [
                "--parsable",
                "--job-name=sheetflow-quick",
                "--array=1,3,4",
                "--chdir=/scratch/ens",
                "--output=/scratch/ens/members/%2a.log",
                "--open-mode=append",
                "--ntasks=1",
                "--cpus-per-task=2",
                "--time=01:30:00",
                "/scratch/ens/slurm/t.sh",
            ]
        );
    }

    #[test]
    fn the_submitted_jobs_are_read_from_the_folders_record() {
        let text = "job 12: sbatch '--parsable' '--array=1,2'\njob 15: sbatch '--array=3'\n";
        assert_eq!(submitted_jobs(text), ["12", "15"]);
        assert!(submitted_jobs("").is_empty());
    }

    #[test]
    fn the_job_id_is_read_with_or_without_a_cluster_name() {
        assert_eq!(parse_submitted("4\n").unwrap(), "4");
        assert_eq!(parse_submitted("1234;cluster\n").unwrap(), "1234");
        assert!(parse_submitted("").is_err());
        assert!(parse_submitted("Submitted batch job 4").is_err());
    }

    #[test]
    fn the_queue_gives_each_task_its_state() {
        let printed = "1|COMPLETED|0:03\n3|FAILED|1:02:03\n7|RUNNING|1-00:00:10\n8|PENDING|0:00\n9|COMPLETING|7\nN/A|RUNNING|0:01\n";
        let tasks = parse_queue(printed);
        assert_eq!(tasks.len(), 5);
        let state = |k: usize| tasks[&k].state.clone();
        assert_eq!(state(1), TaskState::Completed);
        assert_eq!(state(3), TaskState::Ended("FAILED".into()));
        assert_eq!(state(7), TaskState::Running);
        assert_eq!(state(8), TaskState::Queued);
        assert!(state(9).is_live() && state(8).is_live() && !state(3).is_live());
        let seconds: Vec<Option<f64>> = [1, 3, 7, 8, 9].iter().map(|k| tasks[k].seconds).collect();
        assert_eq!(seconds, [Some(3.0), Some(3723.0), Some(86_410.0), Some(0.0), Some(7.0)]);
        assert_eq!(parse_elapsed("INVALID"), None);
    }

    #[test]
    fn accounting_gives_ended_tasks_and_skips_pending_ranges_and_other_jobs() {
        let printed = "4_1|COMPLETED|12\n4_3|CANCELLED by 0|3\n4_[5-7]|PENDING|0\n5_1|FAILED|1\n4_2|TIMEOUT|60\n";
        let tasks = parse_accounting(printed, "4");
        assert_eq!(tasks.len(), 3);
        assert_eq!(
            tasks[&1],
            Task {
                state: TaskState::Completed,
                seconds: Some(12.0)
            }
        );
        assert_eq!(tasks[&3].state, TaskState::Ended("CANCELLED".into()));
        assert!(tasks[&2].state.explain().contains("longer --time"));
        assert!(tasks[&3].state.explain().contains("cancelled"));
        assert!(TaskState::from_word("FAILED")
            .explain()
            .contains("without an error line"));
        assert_eq!(TaskState::from_word("DEADLINE").explain(), "Slurm ended it as DEADLINE");
    }

    #[test]
    fn a_quote_in_a_path_survives_the_shell() {
        let quoted = shell_quoted("a'b c");
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!("printf %s {quoted}"))
            .output()
            .unwrap();
        assert_eq!(String::from_utf8_lossy(&out.stdout), "a'b c");
    }
}
