//! The orchestrator's side of the LAMMPS engine: it writes the scene, starts the processes
//! through the launcher, hands each its set-up and every exchange's profile, and receives
//! their grains, merged into the run's world (a mirror that the outputs, statistics and
//! checkpoints read as they read the built-in engine's).

use super::rank::{encode_profile, Report};
use super::scene::{self, SceneError, Start};
use super::wire::{self, Decoder, Tag};
use super::{ClassSetup, FieldSettings, Setup};
use crate::exchange::{NearBed, Profile};
use column::Eddies;
use dem::{ParticleState, Vec3, World};
use std::io;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How the processes are started.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Launcher {
    /// Open MPI's `mpirun -np P` on this machine.
    Mpirun,
    /// Slurm's `srun --mpi=pmix -n P` inside an allocation (its nodes reach the orchestrator
    /// by this machine's host name; `SHEETFLOW_SRUN_MPI` names another MPI interface).
    Srun,
}

/// What starts the processes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Launch {
    /// The launcher.
    pub launcher: Launcher,
    /// The number of processes.
    pub processes: usize,
    /// The program each process runs and its arguments before `--connect ADDRESS`
    /// (`sheetflow lammps-rank`).
    pub program: Vec<String>,
}

/// The launcher's own output, in the run's LAMMPS folder.
pub const LAUNCHER_LOG: &str = "launcher.log";
/// LAMMPS's log (rank 0's), in the run's LAMMPS folder.
pub const LAMMPS_LOG: &str = "log.lammps";

/// Why the LAMMPS engine stopped.
#[derive(Debug, thiserror::Error)]
pub enum BedError {
    /// The scene has no LAMMPS form.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The processes did not start or one stopped.
    #[error("the LAMMPS engine {what}{}", log_tail(.folder))]
    Stopped {
        /// What happened, in words.
        what: String,
        /// The folder with the logs.
        folder: PathBuf,
    },
}

/// The last lines of the launcher's and LAMMPS's logs in `folder`, as a message's end.
fn log_tail(folder: &Path) -> String {
    let mut out = String::new();
    for name in [LAUNCHER_LOG, LAMMPS_LOG] {
        let path = folder.join(name);
        if let Ok(text) = std::fs::read_to_string(&path) {
            let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
            let tail = &lines[lines.len().saturating_sub(8)..];
            if !tail.is_empty() {
                out.push_str(&format!(
                    "\n--- last lines of {} ---\n{}",
                    path.display(),
                    tail.join("\n")
                ));
            }
        }
    }
    out
}

/// The wall time the bridge costs, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BridgeSeconds {
    /// The orchestrator's: encoding and sending profiles, decoding and merging reports.
    pub orchestrator: f64,
    /// The processes' callbacks, the slowest process's per exchange summed: the fluid forces
    /// and the reports (waiting for the orchestrator aside).
    pub callbacks: f64,
    /// Waiting for the processes' reports (their LAMMPS steps and callbacks).
    pub waiting: f64,
}

/// The running LAMMPS engine of a coupled run.
pub struct LammpsBed {
    folder: PathBuf,
    launcher: Child,
    links: Vec<TcpStream>,
    setup: Setup,
    /// The step the grains have reached.
    step: u64,
    /// Exchanges between gathers of the grains.
    gather_every: u64,
    /// The bridge's cost so far.
    pub seconds: BridgeSeconds,
}

/// The schedule the processes keep: the step the run ends at, the steps per exchange and the
/// steps after which a checkpoint needs LAMMPS's restart file.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The last step.
    pub end_step: u64,
    /// Steps per exchange.
    pub steps_per_exchange: u64,
    /// The checkpoints' steps.
    pub restart_steps: Vec<u64>,
    /// The steps between checkpoints (every checkpoint's step but the last is a multiple).
    pub restart_every: u64,
    /// The exchanges between the outputs that read the grains (series rows, snapshots,
    /// checkpoints): the processes send their grains at those and at the last, and only
    /// their step at the others.
    pub gather_every: u64,
}

impl LammpsBed {
    /// Writes the scene of `world` into `folder`, starts the processes from `start` and sends
    /// each its set-up and the first `profile` (with the interval's `accelerations`).
    pub fn start(
        launch: &Launch,
        folder: &Path,
        world: &World,
        settings: &FieldSettings,
        start: Start,
        plan: &Plan,
        first: (&Profile, &[f64]),
    ) -> Result<Self, BedError> {
        let step = world.steps();
        scene::write(folder, world, &start, step)?;
        // The processes work in the folder and are told it: absolute, whatever the caller's
        // working folder.
        let folder = &std::path::absolute(folder).unwrap_or_else(|_| folder.to_path_buf());
        let stopped = |what: String| BedError::Stopped {
            what,
            folder: folder.to_path_buf(),
        };
        let listener =
            listen(&launch.launcher).map_err(|e| stopped(format!("cannot listen for its processes: {e}")))?;
        let address = advertised(&launch.launcher, &listener).map_err(|e| stopped(e.to_string()))?;
        let launcher = spawn(launch, folder, &address).map_err(stopped)?;
        let mut bed = LammpsBed {
            folder: folder.to_path_buf(),
            launcher,
            links: Vec::new(),
            setup: setup_of(world, settings, folder, plan),
            step,
            gather_every: plan.gather_every.max(1),
            seconds: BridgeSeconds::default(),
        };
        bed.links = bed.accept(&listener, launch.processes)?;
        let json = serde_json::to_vec(&bed.setup).expect("a set-up serialises");
        let profile = encode_profile(first.0, first.1, bed.gathers(step + plan.steps_per_exchange));
        for link in &mut bed.links {
            wire::send(link, Tag::Setup, &json)
                .and_then(|_| wire::send(link, Tag::Profile, &profile))
                .map_err(|e| BedError::Stopped {
                    what: format!("process did not take its set-up: {e}"),
                    folder: folder.to_path_buf(),
                })?;
        }
        Ok(bed)
    }

    /// Whether the processes send their grains at the end of the interval that ends at `step`.
    fn gathers(&self, step: u64) -> bool {
        let exchange = step / self.setup.steps_per_exchange;
        exchange.is_multiple_of(self.gather_every) || step >= self.setup.end_step
    }

    /// The folder of the scene and the logs.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// The number of processes.
    pub fn processes(&self) -> usize {
        self.links.len()
    }

    /// An error of the engine, with its logs, after `what` (the launcher's exit status where
    /// it has ended).
    fn stopped(&mut self, what: String) -> BedError {
        std::thread::sleep(Duration::from_millis(300));
        let status = match self.launcher.try_wait() {
            Ok(Some(status)) => format!(" (the launcher exited: {status})"),
            _ => String::new(),
        };
        BedError::Stopped {
            what: format!("{what}{status}"),
            folder: self.folder.clone(),
        }
    }

    /// Accepts one connection per process, each saying its rank first, within two minutes,
    /// while the launcher runs.
    fn accept(&mut self, listener: &TcpListener, processes: usize) -> Result<Vec<TcpStream>, BedError> {
        listener.set_nonblocking(true).expect("a listener can be non-blocking");
        let mut links: Vec<Option<TcpStream>> = (0..processes).map(|_| None).collect();
        let started = Instant::now();
        let mut connected = 0;
        while connected < processes {
            match listener.accept() {
                Ok((mut link, _)) => {
                    link.set_nonblocking(false).and_then(|_| link.set_nodelay(true)).ok();
                    let (rank, size) =
                        hello(&mut link).map_err(|e| self.stopped(format!("process did not say its rank: {e}")))?;
                    if size != processes || rank >= processes || links[rank].is_some() {
                        return Err(self.stopped(format!(
                            "started {size} processes (rank {rank}), not the {processes} asked for: is the launcher's MPI \
                             the one LAMMPS was built with?"
                        )));
                    }
                    links[rank] = Some(link);
                    connected += 1;
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    if let Ok(Some(_)) = self.launcher.try_wait() {
                        return Err(self.stopped("processes did not start".into()));
                    }
                    if started.elapsed() > Duration::from_secs(120) {
                        let _ = self.launcher.kill();
                        return Err(self.stopped(format!(
                            "processes did not connect within two minutes ({connected} of {processes})"
                        )));
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                Err(e) => return Err(self.stopped(format!("cannot accept its processes: {e}"))),
            }
        }
        Ok(links.into_iter().map(|l| l.expect("every rank connected")).collect())
    }

    /// Sends the profile of the coming interval (with its `accelerations`) to every process,
    /// unless the grains have reached the end.
    pub fn send_profile(&mut self, profile: &Profile, accelerations: &[f64]) -> Result<(), BedError> {
        if self.step >= self.setup.end_step {
            return Ok(());
        }
        let started = Instant::now();
        let bytes = encode_profile(
            profile,
            accelerations,
            self.gathers(self.step + self.setup.steps_per_exchange),
        );
        for r in 0..self.links.len() {
            if let Err(e) = wire::send(&mut self.links[r], Tag::Profile, &bytes) {
                return Err(self.stopped(format!(
                    "process {r} stopped: its connection closed before it took the profile ({e}); resume the run from its last checkpoint with --resume"
                )));
            }
        }
        self.seconds.orchestrator += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Receives every process's report at the end of the interval: where the interval
    /// gathers the grains, puts them into `world` (and their eddies into `eddies`, where the
    /// fluctuation is on); otherwise moves `world`'s clock to the processes' step.
    pub fn receive(
        &mut self,
        world: &mut World,
        eddies: Option<(&mut Eddies, &column::Fluctuation)>,
    ) -> Result<(), BedError> {
        let expected = self.step + self.setup.steps_per_exchange;
        let mut reports = Vec::with_capacity(self.links.len());
        let mut waited = 0.0;
        for r in 0..self.links.len() {
            let t = Instant::now();
            let frame = wire::receive(&mut self.links[r]);
            waited += t.elapsed().as_secs_f64();
            let report = match frame {
                Ok((Tag::Report, bytes)) => Report::decode(&bytes).map_err(|e| self.stopped(format!("process {r} sent a bad report: {e}")))?,
                Ok((Tag::Failed, why)) => {
                    return Err(self.stopped(format!("process {r} failed: {}", String::from_utf8_lossy(&why))))
                }
                Ok((tag, _)) => return Err(self.stopped(format!("process {r} sent {tag:?} where its grains were due"))),
                Err(e) => {
                    return Err(self.stopped(format!(
                        "process {r} stopped before step {expected} (its connection closed: {e}); resume the run from its last checkpoint with --resume"
                    )))
                }
            };
            if report.step != expected {
                return Err(self.stopped(format!(
                    "process {r} reported step {} where {expected} was due",
                    report.step
                )));
            }
            reports.push(report);
        }
        let started = Instant::now();
        if self.gathers(expected) {
            let length = world.config().domain.periodic_length;
            let state = merge(world.state(), &reports, length).map_err(|what| self.stopped(what))?;
            world.mirror(state, expected);
        } else {
            world.mirror_clock(expected);
        }
        if let Some((eddies, fluctuation)) = eddies {
            for report in &reports {
                for (i, &p) in report.grains.iter().enumerate() {
                    eddies.adopt(
                        fluctuation,
                        p as usize,
                        report.eddy_number[i] as u64,
                        report.eddy_end[i],
                    );
                }
            }
        }
        self.step = expected;
        self.seconds.waiting += waited;
        self.seconds.callbacks += reports.iter().map(|r| r.callback_seconds).fold(0.0, f64::max);
        self.seconds.orchestrator += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Waits until every process has written LAMMPS's restart file of the current step, where
    /// a checkpoint needs it; returns the file (none at the run's start, which resumes from its
    /// own start).
    pub fn await_restart(&mut self) -> Result<Option<PathBuf>, BedError> {
        if !self.setup.restart_steps.contains(&self.step) || self.step == self.setup.start_step {
            return Ok(None);
        }
        for r in 0..self.links.len() {
            match wire::receive(&mut self.links[r]) {
                Ok((Tag::Restarted, bytes)) if Decoder::new(&bytes).u64().ok() == Some(self.step) => {}
                Ok((Tag::Failed, why)) => {
                    return Err(self.stopped(format!("process {r} failed: {}", String::from_utf8_lossy(&why))))
                }
                Ok((tag, _)) => {
                    return Err(self.stopped(format!(
                        "process {r} sent {tag:?} where its restart of step {} was due",
                        self.step
                    )))
                }
                Err(e) => return Err(self.stopped(format!("process {r} stopped writing its restart file ({e})"))),
            }
        }
        Ok(Some(self.folder.join(Setup::restart_name(self.step))))
    }

    /// Waits for the processes to end (after the last step) and checks that they ended well.
    pub fn finish(mut self) -> Result<(), BedError> {
        let started = Instant::now();
        loop {
            match self.launcher.try_wait() {
                Ok(Some(status)) if status.success() => return Ok(()),
                Ok(Some(status)) => return Err(self.stopped(format!("ended with {status}"))),
                Ok(None) if started.elapsed() > Duration::from_secs(60) => {
                    let _ = self.launcher.kill();
                    return Err(self.stopped("did not end within a minute of its last step".into()));
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => return Err(self.stopped(format!("cannot be waited for: {e}"))),
            }
        }
    }
}

impl Drop for LammpsBed {
    /// A bed dropped before its end (a failed run) takes its processes with it.
    fn drop(&mut self) {
        if let Ok(None) = self.launcher.try_wait() {
            let _ = self.launcher.kill();
            let _ = self.launcher.wait();
        }
    }
}

/// The set-up the processes are sent.
fn setup_of(world: &World, settings: &FieldSettings, folder: &Path, plan: &Plan) -> Setup {
    let config = world.config();
    Setup {
        folder: folder.to_path_buf(),
        start_step: world.steps(),
        end_step: plan.end_step,
        steps_per_exchange: plan.steps_per_exchange,
        restart_steps: plan.restart_steps.clone(),
        restart_every: plan.restart_every,
        dt: config.dt,
        grains: world.state().len(),
        classes: world.classes().iter().map(ClassSetup::from).collect(),
        gravity: [config.gravity.x, config.gravity.y, config.gravity.z],
        fluid: config.fluid.into(),
        bottom: settings.bottom,
        log_layer_z0: match settings.near_bed {
            NearBed::LogLayer { z0 } => Some(z0),
            NearBed::Still => None,
        },
        fluctuation_seed: settings.fluctuation.as_ref().map(|f| f.seed()),
        eddy_lifetime: settings.eddy_lifetime,
    }
}

/// A listener on any port: of this machine only for `mpirun`, of every interface for `srun`
/// (whose processes may run on other nodes).
fn listen(launcher: &Launcher) -> io::Result<TcpListener> {
    match launcher {
        Launcher::Mpirun => TcpListener::bind("127.0.0.1:0"),
        Launcher::Srun => TcpListener::bind("0.0.0.0:0"),
    }
}

/// The address the processes connect to.
fn advertised(launcher: &Launcher, listener: &TcpListener) -> io::Result<String> {
    let port = listener.local_addr()?.port();
    Ok(match launcher {
        Launcher::Mpirun => format!("127.0.0.1:{port}"),
        Launcher::Srun => {
            let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_else(|_| "localhost".into());
            format!("{}:{port}", host.trim())
        }
    })
}

/// Starts the launcher in `folder`, its output in [`LAUNCHER_LOG`].
fn spawn(launch: &Launch, folder: &Path, address: &str) -> Result<Child, String> {
    let log = std::fs::File::create(folder.join(LAUNCHER_LOG)).map_err(|e| format!("cannot write its log: {e}"))?;
    let err = log.try_clone().map_err(|e| e.to_string())?;
    let n = launch.processes.to_string();
    let mut command = match launch.launcher {
        Launcher::Mpirun => {
            let mut c = Command::new("mpirun");
            c.args(["-np", &n])
                .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
                .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
            c
        }
        Launcher::Srun => {
            // Debian's Open MPI is started by srun through PMIx; a cluster whose MPI takes
            // another interface names it in SHEETFLOW_SRUN_MPI (e.g. pmi2).
            let mpi = std::env::var("SHEETFLOW_SRUN_MPI").unwrap_or_else(|_| "pmix".into());
            let mut c = Command::new("srun");
            c.args([
                format!("--mpi={mpi}"),
                "-n".into(),
                n.clone(),
                "--kill-on-bad-exit=1".into(),
            ]);
            c
        }
    };
    command
        .args(&launch.program)
        .args(["--connect", address])
        .current_dir(folder)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err);
    let name = match launch.launcher {
        Launcher::Mpirun => "mpirun",
        Launcher::Srun => "srun",
    };
    command.spawn().map_err(|e| {
        format!("cannot start {name}: {e}. Install Open MPI and LAMMPS with `bash scripts/install-lammps.sh`")
    })
}

/// A process's first frame: its rank and the number of processes.
fn hello(link: &mut TcpStream) -> io::Result<(usize, usize)> {
    link.set_read_timeout(Some(Duration::from_secs(60)))?;
    let (tag, bytes) = wire::receive(link)?;
    link.set_read_timeout(None)?;
    if tag != Tag::Hello {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{tag:?} before its rank"),
        ));
    }
    let mut d = Decoder::new(&bytes);
    Ok((d.u64()? as usize, d.u64()? as usize))
}

/// The world's state with every grain's position, velocity and spin from `reports`, x wrapped
/// into [0, L) along a periodic `length`; or what is wrong (a grain lost or sent twice).
pub fn merge(like: &ParticleState, reports: &[Report], length: Option<f64>) -> Result<ParticleState, String> {
    let n = like.len();
    let mut state = like.clone();
    let mut seen = vec![false; n];
    for report in reports {
        for (i, &p) in report.grains.iter().enumerate() {
            let p = p as usize;
            if p >= n || std::mem::replace(&mut seen[p], true) {
                return Err(format!("sent grain {p} twice or a grain beyond the bed's {n}"));
            }
            let at = |a: &[f64]| Vec3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
            let mut x = at(&report.position);
            if let Some(l) = length {
                x.x = x.x.rem_euclid(l);
            }
            state.position[p] = x;
            state.velocity[p] = at(&report.velocity);
            state.angular_velocity[p] = at(&report.spin);
        }
    }
    match seen.iter().position(|s| !s) {
        Some(p) => Err(format!(
            "lost grain {p} (and {} in all): LAMMPS drops a grain that leaves its box",
            seen.iter().filter(|s| !**s).count()
        )),
        None => Ok(state),
    }
}
