//! One LAMMPS process of a run (`sheetflow lammps-rank`): it opens LAMMPS, says its rank to
//! the orchestrator, takes the set-up and the first profile, builds the scene and runs it, and
//! in `fix external`'s callback, every step, sets the fluid forces and buoyant weight of its
//! own grains. At each exchange the callback sends the grains' state and waits for the next
//! profile; after each restart step LAMMPS writes its restart file.
//!
//! The callback sees a step's positions x(n), the half-step velocities v(n−½) + Δt/2 a(n−1),
//! which are the velocities the built-in engine's dashpots and drag see at λ = 1/2, and the
//! step's other forces (pairs and walls, defined before it). At an exchange it completes the
//! step as `fix nve/sphere` will, v(n) = v + (Δt/2 / m) (F + F_ext) in LAMMPS's own
//! arithmetic, so that the state it sends is the step's end.

use super::library::{Lammps, LibraryError};
use super::wire::{self, Decoder, Encoder, Tag};
use super::{scene, Setup};
use crate::exchange::{eddy_lifetime, ColumnField, NearBed, Profile};
use crate::protocol::Stamp;
use column::{Eddies, Fluctuation};
use dem::fluid::FluidTerms;
use dem::particles::ClassConstants;
use dem::{FluidField, FluidProperties, Vec3};
use std::ffi::{c_int, c_void};
use std::io;
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// Why a process stopped.
#[derive(Debug, thiserror::Error)]
pub enum RankError {
    /// LAMMPS refused something.
    #[error(transparent)]
    Lammps(#[from] LibraryError),
    /// The connection to the orchestrator failed.
    #[error("the connection to the orchestrator at {address}: {error}")]
    Link {
        /// Where it was.
        address: String,
        /// Why.
        error: io::Error,
    },
    /// A message that is not what the schedule expects.
    #[error("{0}")]
    Protocol(String),
}

/// A field of the exchange's profile whose fluid acceleration is the free stream's at the step
/// (the orchestrator sends the interval's values, the column's forcing being its own).
struct StepField<'a> {
    column: ColumnField<'a>,
    acceleration: f64,
}

impl FluidField for StepField<'_> {
    fn velocity(&self, particle: usize, position: &Vec3, time: f64) -> Vec3 {
        self.column.velocity(particle, position, time)
    }

    fn acceleration(&self, _particle: usize, _position: &Vec3, _time: f64) -> Vec3 {
        Vec3::new(self.acceleration, 0.0, 0.0)
    }
}

/// A profile message: the profile, the free stream's acceleration at each step of the
/// interval from its start (m/s², empty where the fluid inertia force is off), and whether
/// the processes send their grains at the interval's end (`gather`; otherwise only the step).
pub fn encode_profile(profile: &Profile, accelerations: &[f64], gather: bool) -> Vec<u8> {
    let mut e = Encoder::default();
    e.u64(profile.stamp.exchange)
        .f64(profile.stamp.time)
        .f64s(&profile.centres)
        .f64s(&profile.faces)
        .f64s(&profile.u)
        .f64s(&profile.k)
        .f64s(&profile.epsilon)
        .f64(profile.bed_shear.unwrap_or(f64::NAN))
        .f64s(accelerations)
        .u64(u64::from(gather));
    e.0
}

/// An interval as a profile message gives it: the profile, the accelerations and whether to
/// gather the grains at its end.
pub type Interval = (Profile, Vec<f64>, bool);

/// Reads a profile message written by [`encode_profile`].
pub fn decode_profile(bytes: &[u8]) -> io::Result<Interval> {
    let mut d = Decoder::new(bytes);
    let stamp = Stamp {
        exchange: d.u64()?,
        time: d.f64()?,
    };
    let profile = Profile {
        stamp,
        centres: d.f64s()?,
        faces: d.f64s()?,
        u: d.f64s()?,
        k: d.f64s()?,
        epsilon: d.f64s()?,
        bed_shear: Some(d.f64()?).filter(|s| !s.is_nan()),
    };
    let accelerations = d.f64s()?;
    Ok((profile, accelerations, d.u64()? == 1))
}

/// The state of one process's grains at an exchange.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The step.
    pub step: u64,
    /// The wall time this process spent in its callbacks since the last report, waiting
    /// for the orchestrator aside, s.
    pub callback_seconds: f64,
    /// Each grain's index (LAMMPS id − 1).
    pub grains: Vec<u32>,
    /// Positions, velocities and angular velocities, three numbers per grain each.
    pub position: Vec<f64>,
    /// m/s.
    pub velocity: Vec<f64>,
    /// rad/s.
    pub spin: Vec<f64>,
    /// Each grain's eddy number and when its eddy ends (s).
    pub eddy_number: Vec<f64>,
    /// s.
    pub eddy_end: Vec<f64>,
}

impl Report {
    /// The message.
    pub fn encode(&self) -> Vec<u8> {
        let mut e = Encoder::default();
        e.u64(self.step)
            .f64(self.callback_seconds)
            .u32s(&self.grains)
            .f64s(&self.position)
            .f64s(&self.velocity)
            .f64s(&self.spin)
            .f64s(&self.eddy_number)
            .f64s(&self.eddy_end);
        e.0
    }

    /// Reads a message written by [`Report::encode`].
    pub fn decode(bytes: &[u8]) -> io::Result<Report> {
        let mut d = Decoder::new(bytes);
        Ok(Report {
            step: d.u64()?,
            callback_seconds: d.f64()?,
            grains: d.u32s()?,
            position: d.f64s()?,
            velocity: d.f64s()?,
            spin: d.f64s()?,
            eddy_number: d.f64s()?,
            eddy_end: d.f64s()?,
        })
    }
}

/// What the callback keeps between steps.
struct Rank<'a> {
    lmp: &'a Lammps,
    link: TcpStream,
    setup: Setup,
    constants: Vec<ClassConstants>,
    terms: FluidTerms,
    /// Per class: the buoyant weight (N) and the share σ/(σ + C_M ρ) of a force that
    /// accelerates the grain's own mass.
    weight: Vec<Vec3>,
    share: Vec<f64>,
    profile: Profile,
    accelerations: Vec<f64>,
    /// Whether the grains go to the orchestrator at this interval's end.
    gather: bool,
    near: NearBed,
    fluctuation: Option<Fluctuation>,
    eddies: Option<Eddies>,
    /// The step of the last exchange (the run's start before the first).
    last_exchange: u64,
    /// Whether the next call is a run's set-up (LAMMPS recomputes the forces of the current
    /// step before a run's first step).
    setting_up: bool,
    seconds: f64,
}

/// Runs one process: connects to the orchestrator at `address` and runs the scene it sets up
/// to its end.
pub fn main(address: &str) -> Result<(), RankError> {
    let lmp = Lammps::open(&["-log", "none", "-screen", "none", "-nocite"])?;
    let (rank, size) = (lmp.setting("world_rank"), lmp.setting("world_size"));
    let link_error = |error| RankError::Link {
        address: address.into(),
        error,
    };
    let mut link = connect(address).map_err(link_error)?;
    let mut hello = Encoder::default();
    hello.u64(rank as u64).u64(size as u64);
    wire::send(&mut link, Tag::Hello, &hello.0).map_err(link_error)?;
    let setup: Setup = match wire::receive(&mut link).map_err(link_error)? {
        (Tag::Setup, bytes) => serde_json::from_slice(&bytes).map_err(|e| RankError::Protocol(e.to_string()))?,
        (tag, _) => return Err(RankError::Protocol(format!("expected the set-up, got {tag:?}"))),
    };
    let first = receive_profile(&mut link).map_err(link_error)?;
    if rank == 0 {
        lmp.command("log log.lammps append")?;
    }
    lmp.file(&setup.folder.join(scene::INPUT))?;
    let mut state = Rank::new(&lmp, link, setup, first);
    // SAFETY: `state` outlives every run below, the only time LAMMPS calls back.
    unsafe { lmp.set_callback("fluid", callback, &mut state as *mut Rank as *mut c_void)? };
    state.run_all()
}

/// Connects, trying for up to a minute (the orchestrator listens before it starts the
/// launcher, but a cluster's nodes may take a while to reach it).
fn connect(address: &str) -> io::Result<TcpStream> {
    let started = Instant::now();
    loop {
        match TcpStream::connect(address) {
            Ok(s) => {
                s.set_nodelay(true)?;
                return Ok(s);
            }
            Err(e) if started.elapsed() > Duration::from_secs(60) => return Err(e),
            Err(_) => std::thread::sleep(Duration::from_millis(100)),
        }
    }
}

fn receive_profile(link: &mut TcpStream) -> io::Result<Interval> {
    match wire::receive(link)? {
        (Tag::Profile, bytes) => decode_profile(&bytes),
        (tag, _) => Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("expected a profile, got {tag:?}"),
        )),
    }
}

impl<'a> Rank<'a> {
    fn new(lmp: &'a Lammps, link: TcpStream, setup: Setup, (profile, accelerations, gather): Interval) -> Self {
        let constants = setup.constants();
        let props: FluidProperties = setup.fluid.into();
        let g = Vec3::from(setup.gravity);
        let g_hat = if g.norm() > 0.0 { g / g.norm() } else { Vec3::zeros() };
        let fluctuation = setup.fluctuation_seed.map(Fluctuation::new);
        Rank {
            lmp,
            link,
            terms: FluidTerms {
                props,
                hindered: props.drag.is_hindered(),
                pressure: false,
            },
            weight: constants.iter().map(|k| g_hat * k.buoyant_weight).collect(),
            share: constants.iter().map(|k| k.grain_mass / k.mass).collect(),
            constants,
            near: match setup.log_layer_z0 {
                Some(z0) => NearBed::LogLayer { z0 },
                None => NearBed::Still,
            },
            eddies: fluctuation.as_ref().map(|_| Eddies::new(setup.grains)),
            fluctuation,
            last_exchange: setup.start_step,
            setting_up: true,
            seconds: 0.0,
            profile,
            accelerations,
            gather,
            setup,
        }
    }

    /// Runs the whole run as one LAMMPS `run`, LAMMPS writing its restart file at each
    /// checkpoint's step (`restart`) and once more at the end. One run, not one per
    /// checkpoint: each `run` re-initialises LAMMPS, which recomputes the forces with the
    /// step's full velocities (no longer the dashpots' half-step ones) and, in LAMMPS
    /// 20220106, applies Tsuji's polynomial to a wall's damping again at every
    /// initialisation (`FixWallGran::init`).
    fn run_all(&mut self) -> Result<(), RankError> {
        let (start, end) = (self.setup.start_step, self.setup.end_step);
        if self.setup.restart_every > 0 {
            self.lmp
                .command(&format!("restart {} restart.*", self.setup.restart_every))?;
        }
        self.lmp.command(&format!("run {} post no", end - start))?;
        if self.setup.restart_steps.contains(&end) {
            self.lmp
                .command(&format!("write_restart {}", Setup::restart_name(end)))?;
            self.restarted(end)?;
        }
        Ok(())
    }

    /// Tells the orchestrator that LAMMPS's restart file of step `step` is written.
    fn restarted(&mut self, step: u64) -> Result<(), RankError> {
        let mut e = Encoder::default();
        e.u64(step);
        wire::send(&mut self.link, Tag::Restarted, &e.0).map_err(|error| RankError::Link {
            address: "the orchestrator".into(),
            error,
        })
    }

    /// One call of the callback at step `step` for the `n` local grains with ids `ids`,
    /// positions `x` and the external forces to set `fext`.
    fn call(&mut self, step: u64, n: usize, ids: &[c_int], x: &[f64], fext: &mut [f64]) -> Result<(), RankError> {
        let started = Instant::now();
        let dt = self.setup.dt;
        let time = step as f64 * dt;
        // SAFETY: LAMMPS's arrays hold n local atoms during the callback, which returns
        // before LAMMPS moves them.
        let (v, f, class) = unsafe {
            (
                self.lmp.atoms_f64("v", 3, n)?,
                self.lmp.atoms_f64("f", 3, n)?,
                self.lmp.atoms_i32("type", n)?,
            )
        };
        let (number, end) = unsafe {
            (
                self.lmp.atoms_f64("d_eddy_number", 1, n)?,
                self.lmp.atoms_f64("d_eddy_end", 1, n)?,
            )
        };
        if let (Some(eddies), Some(fl)) = (self.eddies.as_mut(), self.fluctuation.as_ref()) {
            for i in 0..n {
                eddies.adopt(fl, (ids[i] - 1) as usize, number[i] as u64, end[i]);
            }
        }
        let with_fluid = !(self.setting_up && step == 0);
        self.set_forces(step, time, (n, ids, x, v, f, class), fext, with_fluid);
        let setting_up = std::mem::replace(&mut self.setting_up, false);
        let written = step.wrapping_sub(1);
        if !setting_up
            && written > self.setup.start_step
            && written < self.setup.end_step
            && self.setup.restart_steps.contains(&written)
        {
            self.restarted(step - 1)?;
        }
        let mut waited = 0.0;
        if !setting_up && step - self.last_exchange == self.setup.steps_per_exchange {
            self.seconds += started.elapsed().as_secs_f64();
            waited = self.exchange(step, (n, ids, x, v, f, class), fext)?;
        }
        self.renew(time, n, ids, x, number, end);
        self.seconds += started.elapsed().as_secs_f64() - waited;
        Ok(())
    }

    /// Sets each local grain's external force: the buoyant weight and (`with_fluid`) the
    /// fluid forces of eq. (1), with every force of the step scaled to the grain's own mass.
    fn set_forces(&self, step: u64, time: f64, grains: Grains, fext: &mut [f64], with_fluid: bool) {
        let (n, ids, x, v, f, class) = grains;
        let column = ColumnField {
            profile: &self.profile,
            bottom: self.setup.bottom,
            near_bed: self.near,
            fluctuation: self.eddies.as_ref(),
            forcing: None,
            bed: None,
        };
        let index = (step - self.last_exchange) as usize;
        let field = StepField {
            column,
            acceleration: self.accelerations.get(index).copied().unwrap_or(0.0),
        };
        for i in 0..n {
            let c = (class[i] - 1) as usize;
            let k = &self.constants[c];
            let p = (ids[i] - 1) as usize;
            let position = Vec3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
            let velocity = Vec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            let mut load = self.weight[c];
            if with_fluid && self.terms.props.needs_field() {
                load += self.terms.force(&field, k, p, &position, &velocity, time);
            }
            let share = self.share[c];
            for d in 0..3 {
                fext[3 * i + d] = if share == 1.0 {
                    load[d]
                } else {
                    share * (f[3 * i + d] + load[d]) - f[3 * i + d]
                };
            }
        }
    }

    /// At an exchange: completes the step's velocities and sends the grains (where the
    /// interval gathers them; otherwise its step alone), and (before the end) takes the next
    /// profile. Returns the time spent waiting for it, s.
    fn exchange(&mut self, step: u64, grains: Grains, fext: &[f64]) -> Result<f64, RankError> {
        let (n, ids, x, v, f, _) = grains;
        let n = if self.gather { n } else { 0 };
        // SAFETY: as in `call`.
        let (rmass, radius, omega, torque) = unsafe {
            (
                self.lmp.atoms_f64("rmass", 1, n)?,
                self.lmp.atoms_f64("radius", 1, n)?,
                self.lmp.atoms_f64("omega", 3, n)?,
                self.lmp.atoms_f64("torque", 3, n)?,
            )
        };
        let dtf = 0.5 * self.setup.dt;
        let dtfrotate = dtf / 0.4;
        let mut report = Report {
            step,
            callback_seconds: self.seconds,
            grains: ids[..n].iter().map(|&id| (id - 1) as u32).collect(),
            position: x[..3 * n].to_vec(),
            velocity: vec![0.0; 3 * n],
            spin: vec![0.0; 3 * n],
            ..Report::default()
        };
        for i in 0..n {
            let dtfm = dtf / rmass[i];
            let dtirotate = dtfrotate / (radius[i] * radius[i] * rmass[i]);
            for d in 0..3 {
                let total = f[3 * i + d] + fext[3 * i + d];
                report.velocity[3 * i + d] = v[3 * i + d] + dtfm * total;
                report.spin[3 * i + d] = omega[3 * i + d] + dtirotate * torque[3 * i + d];
            }
        }
        if let Some(eddies) = self.eddies.as_ref() {
            for &p in &report.grains {
                report.eddy_number.push(eddies.numbers()[p as usize] as f64);
                report.eddy_end.push(eddies.ends()[p as usize]);
            }
        }
        self.seconds = 0.0;
        let link_error = |error| RankError::Link {
            address: "the orchestrator".into(),
            error,
        };
        wire::send(&mut self.link, Tag::Report, &report.encode()).map_err(link_error)?;
        self.last_exchange = step;
        let waiting = Instant::now();
        if step < self.setup.end_step {
            (self.profile, self.accelerations, self.gather) = receive_profile(&mut self.link).map_err(link_error)?;
        }
        Ok(waiting.elapsed().as_secs_f64())
    }

    /// Moves each local grain whose eddy has ended at `time` (s) into its next one, as the
    /// built-in engine does before its next step, and stores its eddy with the grain.
    fn renew(&mut self, time: f64, n: usize, ids: &[c_int], x: &[f64], number: &mut [f64], end: &mut [f64]) {
        let (Some(eddies), Some(fl)) = (self.eddies.as_mut(), self.fluctuation.as_ref()) else {
            return;
        };
        let (profile, near, bottom, constant) = (&self.profile, self.near, self.setup.bottom, self.setup.eddy_lifetime);
        let grains = (0..n).map(|i| ((ids[i] - 1) as usize, x[3 * i + 1] - bottom));
        eddies.renew_listed(fl, time, grains, |y| eddy_lifetime(profile, near, y, constant));
        for i in 0..n {
            let p = (ids[i] - 1) as usize;
            number[i] = eddies.numbers()[p] as f64;
            end[i] = eddies.ends()[p];
        }
    }
}

/// A step's local grains as the callback reads them: their number, ids, positions,
/// velocities, forces and types.
type Grains<'g> = (usize, &'g [c_int], &'g [f64], &'g [f64], &'g [f64], &'g [i32]);

/// `fix external`'s callback: [`Rank::call`], and on any failure the reason to the
/// orchestrator and to the log, then the process's end (LAMMPS cannot take an error back from
/// a callback; the launcher then stops the others).
unsafe extern "C" fn callback(
    context: *mut c_void,
    timestep: i64,
    nlocal: c_int,
    ids: *mut c_int,
    x: *mut *mut f64,
    fext: *mut *mut f64,
) {
    let rank = &mut *(context as *mut Rank);
    let n = nlocal.max(0) as usize;
    let (ids, x, fext) = if n == 0 {
        (&[][..], &[][..], &mut [][..])
    } else {
        (
            std::slice::from_raw_parts(ids, n),
            std::slice::from_raw_parts(*x, 3 * n),
            std::slice::from_raw_parts_mut(*fext, 3 * n),
        )
    };
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        rank.call(timestep as u64, n, ids, x, fext)
    }));
    let failure = match outcome {
        Ok(Ok(())) => return,
        Ok(Err(e)) => e.to_string(),
        Err(_) => "the callback panicked".to_string(),
    };
    eprintln!("sheetflow lammps-rank: at step {timestep}: {failure}");
    let _ = wire::send(&mut rank.link, Tag::Failed, failure.as_bytes());
    std::process::exit(3);
}
