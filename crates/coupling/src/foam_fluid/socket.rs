//! The socket transport (persistent mode): one pimpleFoam runs the whole time. A `probes`
//! function object samples U, k and ε at every cell centre at the end of each exchange
//! interval, and a `systemCall` function object then runs `sheetflow-hook`, which connects
//! to this process's Unix socket, says `ready` and blocks until it is told `go`
//! (`crate::protocol`). Sources are rewritten atomically between exchanges and re-read by the
//! running solver (timeStamp checking, zero skew). A rewritten source takes effect one fluid
//! step late, and `systemCall` refuses to run as root, so a root orchestrator runs the
//! solver unprivileged, as [`Launch`] decides (docs/openfoam.md).

use super::{io, Channel, Fields, Solver};
use crate::coupler::CouplingError;
use crate::openfoam::case::{entry, num, Extras, WIDTH};
use crate::openfoam::fields::parse_probes;
use crate::openfoam::{excerpt, FoamError};
use crate::protocol::{line, GO, READY};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader};
use tokio::net::{UnixListener, UnixStream};

/// How the socket transport starts pimpleFoam. OpenFOAM's `systemCall`, which runs the
/// hook, refuses to run as root (its `isAdministrator` test on the effective uid), so a root
/// orchestrator cannot simply start the solver as itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Launch {
    /// Not root: the solver runs as this user, like any other utility.
    Direct,
    /// Root, in a new user namespace (`unshare --user`, no uid map): the solver sees the
    /// overflow uid (nobody) and so runs its hook, while the kernel still checks its file
    /// access as root's owner, so the run folder, the hook and the socket may lie anywhere,
    /// a 0700 home or `mktemp -d` folder included, and nothing needs opening to others.
    UserNamespace,
    /// Root where user namespaces are not allowed (some containers): the solver runs as the
    /// user `nobody` (setpriv), the hook copied into the case folder and the folder opened to
    /// others. Works only where every folder above the case lets others through.
    Nobody,
}

impl Launch {
    /// The way to use, from what this process is and what the probes found: whether we are
    /// root, whether a solver in a user namespace can write `dir` and run the hook, and
    /// whether `nobody` can (with the hook copied into `dir`). `namespace` and `nobody` are
    /// `Err(reason)` where the probe failed. The error says what was tried and what to do.
    pub fn choose(
        dir: &Path,
        root: bool,
        namespace: impl FnOnce() -> Result<(), String>,
        nobody: impl FnOnce() -> Result<(), String>,
    ) -> Result<Self, FoamError> {
        if !root {
            return Ok(Launch::Direct);
        }
        let namespace = match namespace() {
            Ok(()) => return Ok(Launch::UserNamespace),
            Err(why) => why,
        };
        let nobody = match nobody() {
            Ok(()) => return Ok(Launch::Nobody),
            Err(why) => why,
        };
        Err(FoamError::SolverUnreachable {
            case: dir.to_path_buf(),
            why: format!(
                "OpenFOAM's systemCall, which runs the hook, refuses to run as root, so the solver must run \
                 unprivileged, and neither way works here: in a user namespace ({namespace}), or as the user \
                 nobody ({nobody})"
            ),
            fix: "run sheetflow as an ordinary user, or give the run an output folder (--out) whose every parent \
                  folder others may enter (mode 755, e.g. under /tmp or /srv, not under a 0700 home or mktemp -d \
                  folder), or allow user namespaces (sysctl user.max_user_namespaces > 0), or use \
                  coupling.transport = \"file\""
                .into(),
        })
    }

    /// Probes the system and decides for the case folder `dir` (which exists) and the hook
    /// program `hook`; returns the way and the hook path the solver is to run (for
    /// [`Launch::Nobody`], the copy in `dir`). [`super::FoamFluid::start`] calls it; a program may
    /// call it earlier too, to refuse a run that cannot start its solver before the long
    /// work begins.
    pub fn probe(dir: &Path, hook: &Path) -> Result<(Self, PathBuf), FoamError> {
        let copy = dir.join("sheetflow-hook");
        let launch = Self::choose(
            dir,
            effective_uid() == Some(0),
            || can_reach(Command::new("unshare").args(["--user", "--"]), dir, hook),
            || {
                std::fs::copy(hook, &copy).map_err(|e| format!("cannot copy the hook into the case folder: {e}"))?;
                open_to_others(dir).map_err(|e| format!("cannot open the case folder to others: {e}"))?;
                can_reach(Command::new("setpriv").args(NOBODY), dir, &copy)
            },
        )?;
        Ok((
            launch,
            if launch == Launch::Nobody {
                copy
            } else {
                hook.to_path_buf()
            },
        ))
    }

    /// The command that starts `exe` this way, with `WM_PROJECT_DIR` = `project`. Each
    /// wrapper executes the solver in place (no fork), so the solver heads the process group
    /// this program kills on a timeout.
    fn command(self, exe: &Path, project: &Path) -> Command {
        let mut c = match self {
            Launch::Direct => Command::new(exe),
            Launch::UserNamespace => {
                let mut c = Command::new("unshare");
                c.args(["--user", "--"]).arg(exe);
                c
            }
            Launch::Nobody => {
                let mut c = Command::new("setpriv");
                c.args(NOBODY).arg(exe);
                c
            }
        };
        c.env("WM_PROJECT_DIR", project);
        c
    }
}

/// setpriv's arguments that run a command as `nobody`.
const NOBODY: [&str; 4] = ["--reuid=nobody", "--regid=nogroup", "--clear-groups", "--"];

/// Whether `wrapper` (a command that runs its trailing arguments) can write in `dir` and run
/// `hook`; the reason where it cannot.
fn can_reach(wrapper: &mut Command, dir: &Path, hook: &Path) -> Result<(), String> {
    let out = wrapper
        .args(["sh", "-c", "test -w \"$1\" || exit 3; test -x \"$2\" || exit 4", "sh"])
        .arg(dir)
        .arg(hook)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("{} could not be started: {e}", wrapper.get_program().to_string_lossy()))?;
    match out.status.code() {
        Some(0) => Ok(()),
        Some(3) => Err(format!("it cannot write in {}", dir.display())),
        Some(4) => Err(format!("it cannot run {}", hook.display())),
        _ => {
            let said = String::from_utf8_lossy(&out.stderr);
            Err(format!(
                "{} failed: {}",
                wrapper.get_program().to_string_lossy(),
                said.lines().next().unwrap_or("no message").trim()
            ))
        }
    }
}

/// The effective user id of this process, from /proc (0 for root).
fn effective_uid() -> Option<u32> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("Uid:"))?;
    line.split_whitespace().nth(2)?.parse().ok()
}

/// Opens `dir` and everything in it to other users (the solver run as `nobody`).
fn open_to_others(dir: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let meta = std::fs::metadata(dir)?;
    // Files keep their execute bits (the hook's copy must stay a program).
    let mode = if meta.is_dir() {
        0o777
    } else {
        meta.permissions().mode() | 0o666
    };
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(mode))?;
    if meta.is_dir() {
        for entry in std::fs::read_dir(dir)? {
            open_to_others(&entry?.path())?;
        }
    }
    Ok(())
}

/// Tells the held hook `previous` (if any) to go on, then waits for the solver's next hook
/// on `listener`, polling every 50 ms: the hook's connection once it has said `ready`, or
/// `None` where the solver `child` ended or `timeout` passed first.
async fn next_ready(
    previous: Option<UnixStream>,
    listener: &UnixListener,
    child: &mut Child,
    timeout: Duration,
) -> std::io::Result<Option<UnixStream>> {
    if let Some(mut stream) = previous {
        stream.write_all(&line(GO)).await?;
    }
    let deadline = tokio::time::Instant::now() + timeout;
    loop {
        match tokio::time::timeout(Duration::from_millis(50), listener.accept()).await {
            Ok(accepted) => {
                let (stream, _) = accepted?;
                return read_ready(stream, timeout).await.map(Some);
            }
            Err(_) => {
                if child.try_wait()?.is_some() || tokio::time::Instant::now() > deadline {
                    return Ok(None);
                }
            }
        }
    }
}

/// Reads the first line of a hook's connection `stream` within `timeout`; the stream back
/// where the line is `ready`, an error where it is anything else or does not come.
async fn read_ready(stream: UnixStream, timeout: Duration) -> std::io::Result<UnixStream> {
    let mut reader = BufReader::new(stream);
    let mut said = String::new();
    tokio::time::timeout(timeout, reader.read_line(&mut said))
        .await
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::TimedOut, "hook said nothing"))??;
    if said.trim() != READY {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("the hook said {said:?} instead of {READY}"),
        ));
    }
    Ok(reader.into_inner())
}

/// Why the solver `child` of the case `dir` sent no `ready`: where it ended, the hook's own
/// words in its log, else its failure status, else that it reached its end time early;
/// where it still runs, a timeout after `timeout` (and its process group killed).
fn not_ready(dir: &Path, child: &mut Child, timeout: Duration) -> FoamError {
    match child.try_wait() {
        Err(e) => io(dir)(e),
        Ok(Some(status)) => {
            // The hook's own words first: a hook that cannot reach the socket stops
            // the solver, which then also ends with a failure status.
            let log = dir.join("log.pimpleFoam");
            let lines = hook_lines(&std::fs::read_to_string(&log).unwrap_or_default());
            if !lines.is_empty() {
                return FoamError::HookFailed {
                    case: dir.to_path_buf(),
                    log,
                    lines,
                };
            }
            if let Err(e) = check_exit(dir, status.success(), status.code()) {
                return e;
            }
            FoamError::NoOutput {
                program: "pimpleFoam".into(),
                case: dir.to_path_buf(),
                what: "it reached its end time before the coupled run did".into(),
                log,
            }
        }
        Ok(None) => {
            kill_group(child);
            FoamError::Timeout {
                program: "pimpleFoam".into(),
                case: dir.to_path_buf(),
                seconds: timeout.as_secs_f64(),
                log: dir.join("log.pimpleFoam"),
            }
        }
    }
}

/// The case's function objects of an exchange every `substeps` fluid steps: `profile`, the
/// probes of U (with k and ε where the case is turbulent) at every cell centre, at mid-width
/// of the section, and `exchange`, which runs the hook `hook_run` on the socket `socket`.
fn exchange_functions(solver: &Solver, substeps: u64, hook_run: &Path, socket: &Path) -> Result<String, FoamError> {
    let case = &solver.case;
    let points: String = case
        .grid
        .centres
        .iter()
        .map(|y| format!("({} {} {})", num(0.5 * WIDTH), num(*y), num(0.5 * WIDTH)))
        .collect::<Vec<_>>()
        .join(" ");
    let fields = if case.turbulent() { "U k epsilon" } else { "U" };
    let profile = entry(
        "profile",
        &[
            ("interval", substeps.to_string()),
            ("fields", fields.into()),
            ("points", points),
        ],
    )?;
    let exchange = entry(
        "exchange",
        &[
            ("interval", substeps.to_string()),
            ("hook", hook_run.display().to_string()),
            ("socket", socket.display().to_string()),
        ],
    )?;
    Ok(format!("{profile}\n{exchange}"))
}

/// A single-threaded runtime and a listener bound to `socket` (any stale socket file
/// removed first) in the case folder `dir`.
fn listen(dir: &Path, socket: &Path) -> Result<(tokio::runtime::Runtime, UnixListener), FoamError> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(io(dir))?;
    let _ = std::fs::remove_file(socket);
    let listener = {
        let _guard = runtime.enter();
        UnixListener::bind(socket).map_err(io(socket))?
    };
    Ok((runtime, listener))
}

/// A pimpleFoam that runs the whole coupled run, stopped by its hook at each exchange.
pub(super) struct Persistent {
    runtime: tokio::runtime::Runtime,
    listener: UnixListener,
    launch: Launch,
    /// The solver, once the first exchange has started it.
    child: Option<Child>,
    /// The hook's connection while the solver waits at an exchange.
    held: Option<UnixStream>,
}

impl Persistent {
    /// Writes and meshes the case for one solver run to the end (`case.steps` fluid steps)
    /// with the probes and the hook every `substeps` steps, after checking that the hook
    /// `hook` exists and that a solver can be started to run it, and opens the socket.
    pub(super) fn open(solver: &Solver, substeps: u64, hook: &Path) -> Result<Self, FoamError> {
        if !hook.is_file() {
            return Err(FoamError::NotInstalled {
                program: "sheetflow-hook".into(),
                searched: hook.display().to_string(),
            });
        }
        let dir = &solver.dir;
        let case = &solver.case;
        let socket = dir.join("exchange.sock");
        let (launch, hook_run) = Launch::probe(dir, hook)?;
        solver.write_case(&Extras {
            end_time: Some(case.dt * case.steps as f64),
            write_every: Some(case.steps + 1),
            functions: exchange_functions(solver, substeps, &hook_run, &socket)?,
            switches: entry("OptimisationSwitches", &[])? + "\n",
            modifiable: true,
            sources: "#include \"sources\"".into(),
            no_wall_probes: true,
        })?;
        if launch == Launch::Nobody {
            // Writing the case emptied the folder: the hook's copy goes back in.
            std::fs::copy(hook, &hook_run).map_err(io(&hook_run))?;
        }
        let (runtime, listener) = listen(dir, &socket)?;
        Ok(Persistent {
            runtime,
            listener,
            launch,
            child: None,
            held: None,
        })
    }

    /// Socket mode: starts the solver on the first call, the way [`Launch`] chose.
    fn spawn_solver(&mut self, solver: &Solver) -> Result<(), FoamError> {
        if self.child.is_some() {
            return Ok(());
        }
        let exe = solver.foam.program("pimpleFoam")?;
        let log = solver.dir.join("log.pimpleFoam");
        let out = std::fs::File::create(&log).map_err(io(&log))?;
        let err = out.try_clone().map_err(io(&log))?;
        if self.launch == Launch::Nobody {
            // The case, its socket and the log, all written as root, opened to the solver.
            open_to_others(&solver.dir).map_err(io(&solver.dir))?;
        }
        use std::os::unix::process::CommandExt;
        let spawned = self
            .launch
            .command(&exe, &solver.foam.project_dir)
            .process_group(0)
            .current_dir(&solver.dir)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(io(&exe))?;
        self.child = Some(spawned);
        Ok(())
    }

    /// Socket mode: lets the solver go on (if it is held) and waits for its next `ready`.
    fn step_socket(&mut self, solver: &Solver) -> Result<(), FoamError> {
        let dir = &solver.dir;
        let timeout = solver.timeout;
        let Persistent {
            runtime,
            listener,
            held,
            child,
            ..
        } = self;
        let previous = held.take();
        let child = child.as_mut().expect("the solver was started");
        let waited = runtime.block_on(next_ready(previous, listener, child, timeout));
        match waited.map_err(io(&dir.join("exchange.sock")))? {
            Some(stream) => {
                *held = Some(stream);
                Ok(())
            }
            None => Err(not_ready(dir, child, timeout)),
        }
    }

    /// The last sample of the probes of `field`, which must be at the time `t` of U's.
    fn probe_at(solver: &Solver, field: &str, t: f64) -> Result<Vec<f64>, CouplingError> {
        let (tf, values) = Self::last_probe(solver, field)?;
        if (tf - t).abs() > 1e-9 * solver.interval {
            return Err(CouplingError::Fluid(format!(
                "the probes of U (t = {t} s) and {field} (t = {tf} s) disagree: a probe file is truncated"
            )));
        }
        Ok(values)
    }

    /// The last sample of a probes file: its time and one value per probe.
    fn last_probe(solver: &Solver, field: &str) -> Result<(f64, Vec<f64>), FoamError> {
        use std::io::{Read, Seek, SeekFrom};
        let path = solver.dir.join("postProcessing/profile/0").join(field);
        // Only the file's tail is read: the probes file grows by a line per exchange, and
        // reading it whole each time would cost the square of the run's length.
        let mut file = std::fs::File::open(&path).map_err(io(&path))?;
        let len = file.metadata().map_err(io(&path))?.len();
        let tail = (200 * solver.case.grid.len() as u64 + 4096).max(65_536);
        file.seek(SeekFrom::Start(len.saturating_sub(tail)))
            .map_err(io(&path))?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(io(&path))?;
        let text = String::from_utf8_lossy(&bytes);
        let last = text
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .unwrap_or("");
        let series = parse_probes(last, &path)?;
        let values = series.values[0].clone();
        if values.len() != solver.case.grid.len() {
            return Err(FoamError::Malformed {
                path,
                line: text.lines().count(),
                what: format!(
                    "{} probe values for {} cells (truncated line?)",
                    values.len(),
                    solver.case.grid.len()
                ),
            });
        }
        Ok((series.times[0], values))
    }
}

impl Channel for Persistent {
    /// A running solver does not re-read porosity coefficients.
    fn implicit_drag(&self) -> bool {
        false
    }

    /// Starts the solver on the first exchange, lets it go on to the next exchange's hook,
    /// and reads the probes it wrote there. The solver runs to its own end time, so `until`
    /// is where it is expected to stop, not an instruction.
    fn run_to(&mut self, solver: &Solver, _until: f64) -> Result<Fields, CouplingError> {
        self.spawn_solver(solver)?;
        self.step_socket(solver)?;
        let (time, u) = Self::last_probe(solver, "U")?;
        let (k, epsilon) = if solver.case.turbulent() {
            (
                Self::probe_at(solver, "k", time)?,
                Self::probe_at(solver, "epsilon", time)?,
            )
        } else {
            (vec![0.0; u.len()], vec![0.0; u.len()])
        };
        Ok(Fields { time, u, k, epsilon })
    }

    /// Lets the held solver go on to its end time and checks that it finished cleanly.
    fn finish(&mut self, solver: &Solver) -> Result<(), FoamError> {
        let dir = &solver.dir;
        if let Some(mut stream) = self.held.take() {
            let _ = self.runtime.block_on(stream.write_all(&line(GO)));
        }
        if let Some(mut c) = self.child.take() {
            let started = std::time::Instant::now();
            loop {
                if let Some(status) = c.try_wait().map_err(io(dir))? {
                    return check_exit(dir, status.success(), status.code());
                }
                if started.elapsed() > solver.timeout {
                    kill_group(&mut c);
                    return Err(FoamError::Timeout {
                        program: "pimpleFoam".into(),
                        case: dir.clone(),
                        seconds: solver.timeout.as_secs_f64(),
                        log: dir.join("log.pimpleFoam"),
                    });
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        Ok(())
    }
}

/// The lines of a solver log that the hook, or the shell that runs it, wrote: the hook's own
/// messages start with its name, and the shell names the program it could not run.
/// Each line is quoted once (the shell repeats its complaint at every exchange).
fn hook_lines(log: &str) -> String {
    let mut lines: Vec<&str> = Vec::new();
    for line in log.lines().map(str::trim_end) {
        if line.contains("sheetflow-hook") && !lines.contains(&line) && lines.len() < 5 {
            lines.push(line);
        }
    }
    lines.iter().map(|l| format!("    {l}")).collect::<Vec<_>>().join("\n")
}

/// Kills the solver's whole process group (the solver, the shell and hook it runs) and reaps it.
fn kill_group(child: &mut Child) {
    let _ = Command::new("kill")
        .args(["-KILL", "--", &format!("-{}", child.id())])
        .status();
    let _ = child.kill();
    let _ = child.wait();
}

impl Drop for Persistent {
    /// A solver still running when the run ends early (an error elsewhere) is stopped.
    fn drop(&mut self) {
        if let Some(c) = &mut self.child {
            if matches!(c.try_wait(), Ok(None)) {
                kill_group(c);
            }
        }
    }
}

/// A finished solver's status as an error where it failed.
fn check_exit(dir: &Path, success: bool, code: Option<i32>) -> Result<(), FoamError> {
    let log = dir.join("log.pimpleFoam");
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    if !success || text.contains("FOAM FATAL") {
        return Err(FoamError::Failed {
            program: "pimpleFoam".into(),
            case: dir.to_path_buf(),
            status: match code {
                Some(c) => format!("exit status {c}"),
                None => "killed by a signal".into(),
            },
            log,
            excerpt: excerpt(&text),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The choice of how to start the socket transport's solver, on every combination of
    //! what the probes can find, and the quoting of the hook's failure from a solver log.

    use super::*;

    fn choose(root: bool, namespace: Result<(), &str>, nobody: Result<(), &str>) -> Result<Launch, FoamError> {
        Launch::choose(
            Path::new("/runs/a/openfoam"),
            root,
            || namespace.map_err(String::from),
            || nobody.map_err(String::from),
        )
    }

    #[test]
    fn not_root_runs_directly_without_probing() {
        let launch = Launch::choose(
            Path::new("/x"),
            false,
            || panic!("no probe for a non-root user"),
            || panic!("no probe for a non-root user"),
        );
        assert_eq!(launch.unwrap(), Launch::Direct);
    }

    #[test]
    fn root_prefers_a_user_namespace_then_nobody() {
        assert_eq!(choose(true, Ok(()), Ok(())).unwrap(), Launch::UserNamespace);
        assert_eq!(choose(true, Ok(()), Err("unused")).unwrap(), Launch::UserNamespace);
        assert_eq!(choose(true, Err("unshare failed"), Ok(())).unwrap(), Launch::Nobody);
    }

    #[test]
    fn root_with_no_way_says_why_each_failed_and_the_fixes() {
        let e = choose(
            true,
            Err("unshare failed: Operation not permitted"),
            Err("it cannot write in /runs/a/openfoam"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("cannot start pimpleFoam for the socket transport in /runs/a/openfoam"),
            "{e}"
        );
        assert!(e.contains("refuses to run as root"), "{e}");
        assert!(
            e.contains("user namespace (unshare failed: Operation not permitted)"),
            "{e}"
        );
        assert!(
            e.contains("as the user nobody (it cannot write in /runs/a/openfoam)"),
            "{e}"
        );
        for fix in [
            "ordinary user",
            "--out",
            "user.max_user_namespaces",
            "coupling.transport = \"file\"",
        ] {
            assert!(e.contains(fix), "the fix {fix:?}: {e}");
        }
    }

    #[test]
    fn the_hooks_failure_is_quoted_once_from_the_log() {
        let log = "Time = 0.0025\nsh: 1: /r/openfoam/sheetflow-hook: not found\nTime = 0.005\n\
                   sh: 1: /r/openfoam/sheetflow-hook: not found\nsheetflow-hook: the orchestrator at /r/s is gone\n";
        assert_eq!(
            hook_lines(log),
            "    sh: 1: /r/openfoam/sheetflow-hook: not found\n    sheetflow-hook: the orchestrator at /r/s is gone"
        );
        assert_eq!(hook_lines("Time = 0.0025\nEnd\n"), "");
    }
}
