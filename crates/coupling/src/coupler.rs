//! The coupled run: the DEM engine and a fluid solver stepped alternately. Each exchange
//! interval the grains take `steps_per_exchange` DEM steps in the fluid profile of the last
//! exchange; then (two-way only) their accumulated drag per cell is handed to the fluid,
//! which advances over the same interval and returns its new profile:
//!
//! ```text
//! profile(tₙ) → DEM steps tₙ … tₙ₊₁ → sources(tₙ₊₁) → fluid tₙ … tₙ₊₁ → profile(tₙ₊₁)
//! ```
//!
//! The fluid is a [`FluidSolver`]: the built-in column in process ([`BuiltinFluid`]), or
//! OpenFOAM in a separate process.

use crate::exchange::{eddy_lifetime, BedView, ColumnField, Kernel, NearBed, Profile, ReturnFlow, Sources};
use crate::lammps::bed::{BedError, LammpsBed, Launch, Plan};
use crate::lammps::scene::Start;
use crate::lammps::FieldSettings;
use crate::openfoam::FoamError;
use crate::protocol::{ExchangeError, Stamp};
use crate::trace::Trace;
use column::{Column, ColumnState, Eddies, Fluctuation, Forcing};
use dem::{FluidField, ForceBudget, StepError, Vec3, World};
use std::f64::consts::PI;
use std::time::Instant;

/// Whether the grains act back on the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The paper: the fluid moves the grains, not back.
    OneWay,
    /// The grains' drag (and added mass) is a momentum sink of the fluid, and their volume
    /// sets its fluid fraction, cell by cell through the bed.
    TwoWay,
}

/// Why a coupled run stopped.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    /// The DEM stopped (its message says where and why).
    #[error(transparent)]
    Dem(#[from] StepError),
    /// A message out of order.
    #[error(transparent)]
    Exchange(#[from] ExchangeError),
    /// OpenFOAM failed (its message names the utility and the case folder).
    #[error(transparent)]
    Foam(#[from] FoamError),
    /// The fluid produced something unusable.
    #[error("fluid: {0}")]
    Fluid(String),
    /// The LAMMPS engine stopped (its message holds the last lines of its logs).
    #[error(transparent)]
    Lammps(#[from] BedError),
}

/// A fluid solver the coupler can drive.
pub trait FluidSolver {
    /// The profile at the current state, stamped `stamp`.
    fn profile(&self, stamp: Stamp) -> Profile;

    /// Advances the fluid to `stamp.time` with the two-way sources (`explicit` m/s²,
    /// `implicit` 1/s and the fluid fraction per cell), or none; returns the new profile.
    fn advance(&mut self, stamp: Stamp, sources: Option<&FluidSources>) -> Result<Profile, CouplingError>;
}

/// The per-cell inputs of a two-way step.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidSources {
    /// S_e, m/s².
    pub explicit: Vec<f64>,
    /// S_i, 1/s.
    pub implicit: Vec<f64>,
    /// Fluid volume fraction.
    pub fluid_fraction: Vec<f64>,
}

/// The built-in column, stepped `substeps` times per exchange.
#[derive(Clone, Debug)]
pub struct BuiltinFluid {
    /// The column.
    pub column: Column,
    /// Fluid steps per exchange interval.
    pub substeps: u64,
    /// The exchange interval, s.
    interval: f64,
    /// Where the profile's bed shear is taken, m above the column's bottom: the wall (none),
    /// or a plane inside a column through the bed ([`Column::shear_stress`]).
    shear_height: Option<f64>,
}

impl BuiltinFluid {
    /// The column, stepping `substeps` times per exchange interval of `interval` s.
    pub fn new(column: Column, substeps: u64, interval: f64) -> Self {
        BuiltinFluid {
            column,
            substeps,
            interval,
            shear_height: None,
        }
    }

    /// The same fluid reporting as its bed shear what the fluid above the plane `height` m
    /// above the column's bottom hands down (two-way: the plane of the one-way column's wall):
    /// its stress on the plane and its drag on the grains above it ([`Column::stress_above`]),
    /// not the wall's stress.
    pub fn with_shear_at(mut self, height: f64) -> Self {
        self.shear_height = Some(height);
        self
    }

    /// The evolving state, for a checkpoint.
    pub fn state(&self) -> ColumnState {
        self.column.state()
    }
}

impl FluidSolver for BuiltinFluid {
    fn profile(&self, stamp: Stamp) -> Profile {
        let (u, k, epsilon) = self.column.fields();
        let g = self.column.grid();
        let or_zeros = |v: &[f64]| if v.is_empty() { vec![0.0; u.len()] } else { v.to_vec() };
        Profile {
            stamp,
            centres: g.centres.clone(),
            faces: g.faces.clone(),
            u: u.to_vec(),
            k: or_zeros(k),
            epsilon: or_zeros(epsilon),
            bed_shear: Some(match self.shear_height {
                Some(h) => self.column.stress_above(h),
                None => self.column.wall_shear(),
            }),
        }
    }

    fn advance(&mut self, stamp: Stamp, sources: Option<&FluidSources>) -> Result<Profile, CouplingError> {
        if let Some(s) = sources {
            self.column.set_sources(&s.explicit, &s.implicit);
            self.column.set_fluid_fraction(&s.fluid_fraction);
        }
        let dt = self.interval / self.substeps as f64;
        for _ in 0..self.substeps {
            self.column.step(dt);
        }
        if self.column.velocity().iter().any(|u| !u.is_finite()) {
            return Err(CouplingError::Fluid(format!(
                "the built-in column's velocity is not finite at t = {} s",
                self.column.time()
            )));
        }
        let mut p = self.profile(stamp);
        p.stamp.time = self.column.time();
        Ok(p)
    }
}

/// Fixed settings of a coupled run.
#[derive(Clone, Debug)]
pub struct Settings {
    /// One-way or two-way.
    pub mode: Mode,
    /// DEM steps per exchange.
    pub steps_per_exchange: u64,
    /// The DEM elevation of the column's bottom, m.
    pub bottom: f64,
    /// What a one-way grain below the profile's first cell centre feels
    /// (docs/physics.md §5, `coupling.anchor`).
    pub near_bed: NearBed,
    /// The Monte Carlo fluctuation, or none.
    pub fluctuation: Option<Fluctuation>,
    /// The eddy lifetime of the fluctuation in units of k/ε at the grain (docs/physics.md §5).
    pub eddy_lifetime: f64,
    /// Fluid density, kg/m³.
    pub density: f64,
    /// The volume of each fluid cell, m³ (its thickness times the flume's length and width).
    pub cell_volume: Vec<f64>,
    /// The smallest fluid fraction handed to the fluid.
    pub fluid_fraction_floor: f64,
    /// The column's forcing: its dU∞/dt is the fluid acceleration of the inertia force.
    pub forcing: Option<Forcing>,
    /// Two-way: the fluid's vertical return flow and its pressure gradient on the grains
    /// ([`ReturnFlow`]).
    pub return_flow: bool,
    /// Two-way: the weights by which grains and cells exchange.
    pub kernel: Kernel,
}

/// Wall time per stage, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// DEM steps.
    pub dem: f64,
    /// The fluid solver.
    pub fluid: f64,
    /// Building the exchanged fields (profiles, drag per cell, sources).
    pub exchange: f64,
}

/// The coupled DEM and fluid.
pub struct Coupler<F: FluidSolver> {
    /// The grains.
    pub world: World,
    /// The fluid.
    pub fluid: F,
    settings: Settings,
    profile: Profile,
    /// The grains' eddies, where the settings draw a fluctuation.
    eddies: Option<Eddies>,
    exchange: u64,
    sources: Sources,
    drag: Vec<(f64, Vec3)>,
    /// The grains' velocities before the current DEM step (two-way with the fluid inertia
    /// force on: their change is the acceleration of the added-mass force).
    before: Vec<Vec3>,
    /// The fluid fraction per cell of the last exchange (two-way), or empty (clear fluid).
    fluid_fraction: Vec<f64>,
    /// Each grain's radius, m (two-way: the grains see the column over their volume).
    radii: Vec<f64>,
    /// The return flow of this interval (two-way with it on), from the state at its start.
    return_flow: ReturnFlow,
    /// The impulse of the fluid's interaction forces (drag, and added mass when the fluid
    /// inertia force is on) on the grains over the last interval, N·s (x).
    pub last_impulse: f64,
    /// The momentum the last source handed the fluid at the cell velocities the grains saw,
    /// Σ ρ V Δt (S_e − S_i u_seen), N·s (x): minus [`Coupler::last_impulse`] to round-off.
    pub last_handed_momentum: f64,
    /// Wall time per stage so far.
    pub times: StageTimes,
    /// The grains followed step by step, where a replay asked for them (none costs nothing).
    pub trace: Option<Trace>,
    /// The largest overlap over the smaller diameter of its pair at any step so far.
    pub peak_overlap: f64,
    /// The LAMMPS engine that integrates the grains, where the case chose it; `world` then
    /// mirrors its grains at each exchange.
    pub lammps: Option<LammpsBed>,
}

impl<F: FluidSolver> Coupler<F> {
    /// Couples `world` and `fluid` at exchange number `exchange` (0 for a new run).
    pub fn new(world: World, fluid: F, settings: Settings, exchange: u64) -> Self {
        let stamp = Stamp {
            exchange,
            time: world.time(),
        };
        let profile = fluid.profile(stamp);
        let cells = profile.u.len();
        let eddies = settings
            .fluctuation
            .as_ref()
            .map(|_| Eddies::new(world.state().position.len()));
        let mut sources = Sources::new(cells);
        let (fluid_fraction, radii) = if settings.mode == Mode::TwoWay {
            sources.set_solid_volume(&profile.faces, grains(&world, settings.bottom));
            let radii = grains(&world, settings.bottom).map(|(_, r)| r).collect();
            (
                sources.fluid_fraction(&settings.cell_volume, settings.fluid_fraction_floor),
                radii,
            )
        } else {
            (Vec::new(), Vec::new())
        };
        Coupler {
            world,
            fluid,
            settings,
            profile,
            eddies,
            exchange,
            sources,
            drag: Vec::new(),
            before: Vec::new(),
            fluid_fraction,
            radii,
            return_flow: ReturnFlow::default(),
            last_impulse: 0.0,
            last_handed_momentum: 0.0,
            times: StageTimes::default(),
            trace: None,
            peak_overlap: 0.0,
            lammps: None,
        }
    }

    /// Hands the grains to LAMMPS: writes the scene of the world into `folder`, starts its
    /// processes as `launch` says from `start`, with the schedule `plan`, and sends them the
    /// profile of the coming interval. One-way only: the two-way sources are summed per step
    /// by the built-in engine alone.
    pub fn start_lammps(
        &mut self,
        launch: &Launch,
        folder: &std::path::Path,
        start: Start,
        plan: &Plan,
    ) -> Result<(), CouplingError> {
        if self.settings.mode == Mode::TwoWay {
            return Err(CouplingError::Fluid(
                "the LAMMPS engine runs one-way coupling only (coupling.mode = \"one-way\"); use engine.kind = \"builtin\" for a two-way run".into(),
            ));
        }
        let accelerations = self.accelerations();
        let field = FieldSettings {
            bottom: self.settings.bottom,
            near_bed: self.settings.near_bed,
            fluctuation: self.settings.fluctuation.clone(),
            eddy_lifetime: self.settings.eddy_lifetime,
        };
        let bed = LammpsBed::start(
            launch,
            folder,
            &self.world,
            &field,
            start,
            plan,
            (&self.profile, &accelerations),
        )?;
        self.lammps = Some(bed);
        Ok(())
    }

    /// The free stream's acceleration (m/s²) at each step of the coming interval from its
    /// start, where the fluid inertia force is on (empty otherwise): what a LAMMPS process's
    /// grains feel of the column's forcing.
    fn accelerations(&self) -> Vec<f64> {
        let config = self.world.config();
        match (&self.settings.forcing, config.fluid.inertia_force) {
            (Some(forcing), true) => (0..=self.settings.steps_per_exchange)
                .map(|k| forcing.acceleration((self.world.steps() + k) as f64 * config.dt))
                .collect(),
            _ => Vec::new(),
        }
    }

    /// Where the grains are LAMMPS's: waits for its restart file of the current step, which a
    /// checkpoint of this step needs, and returns it (none for the built-in engine, or at the
    /// start of the run).
    pub fn lammps_restart(&mut self) -> Result<Option<std::path::PathBuf>, CouplingError> {
        match self.lammps.as_mut() {
            Some(bed) => Ok(bed.await_restart()?),
            None => Ok(None),
        }
    }

    /// Where the grains are LAMMPS's: waits for its processes to end after the last step.
    pub fn finish_lammps(&mut self) -> Result<(), CouplingError> {
        match self.lammps.take() {
            Some(bed) => Ok(bed.finish()?),
            None => Ok(()),
        }
    }

    /// The exchange number reached.
    pub fn exchange(&self) -> u64 {
        self.exchange
    }

    /// The profile of the last exchange.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The grains' eddies of the fluctuation (none where it is off), for a checkpoint.
    pub fn eddies(&self) -> Option<&Eddies> {
        self.eddies.as_ref()
    }

    /// Puts back the eddies of a checkpoint, so that a resumed run draws what the run left
    /// alone would have drawn.
    pub fn restore_eddies(&mut self, eddies: Eddies) {
        self.eddies = Some(eddies);
    }

    /// Moves every grain whose eddy has ended into its next one, whose lifetime is the
    /// settings' constant times k/ε at the grain's height in the last profile.
    fn renew_eddies(&mut self) {
        let (Some(eddies), Some(fluctuation)) = (self.eddies.as_mut(), self.settings.fluctuation.as_ref()) else {
            return;
        };
        let position = &self.world.state().position;
        let (profile, bottom, constant) = (&self.profile, self.settings.bottom, self.settings.eddy_lifetime);
        let near = self.settings.near_bed;
        eddies.renew(fluctuation, self.world.time(), |p| {
            eddy_lifetime(profile, near, position[p].y - bottom, constant)
        });
    }

    /// The sources of the last two-way interval.
    pub fn sources(&self) -> &Sources {
        &self.sources
    }

    /// The fluid fraction per cell the grains and the fluid use (two-way), or empty.
    pub fn fluid_fraction(&self) -> &[f64] {
        &self.fluid_fraction
    }

    /// Adds a sample of the grains' force budget, in the field of the last DEM step.
    pub fn sample_budget(&self, budget: &mut ForceBudget) {
        let mean = field(
            &self.profile,
            &self.settings,
            None,
            bed(&self.settings, &self.fluid_fraction, &self.radii, &self.return_flow),
        );
        let with_fluctuation = self.eddies.is_some().then_some(&mean);
        let field = field(
            &self.profile,
            &self.settings,
            self.eddies.as_ref(),
            bed(&self.settings, &self.fluid_fraction, &self.radii, &self.return_flow),
        );
        self.world.sample_budget(&field, with_fluctuation, budget);
    }

    /// One exchange interval: DEM steps in the last profile, then the fluid.
    pub fn exchange_step(&mut self) -> Result<(), CouplingError> {
        let started = Instant::now();
        let plan = self.interval_plan();
        self.sources.clear();
        let mut exchange_seconds = self.return_flow_stage(plan);
        exchange_seconds += self.dem_stage(plan)?;
        self.times.dem += started.elapsed().as_secs_f64() - exchange_seconds;
        let (stamp, inputs) = self.fluid_sources(plan, exchange_seconds);
        let profile = self.fluid_step(stamp, inputs.as_ref())?;
        self.accept_profile(plan, stamp, profile)
    }

    /// What the coming interval reads of the set-up once: the DEM step, whether the run is
    /// two-way and whether the added-mass force is handed to the fluid.
    fn interval_plan(&self) -> IntervalPlan {
        let two_way = self.settings.mode == Mode::TwoWay;
        IntervalPlan {
            dt: self.world.config().dt,
            two_way,
            added_mass: two_way && self.world.config().fluid.inertia_force,
        }
    }

    /// The return flow of the coming interval, where the run is two-way with it on; returns
    /// the wall time it took (s), an exchange stage's.
    fn return_flow_stage(&mut self, plan: IntervalPlan) -> f64 {
        let mut seconds = 0.0;
        if plan.two_way && self.settings.return_flow {
            let t = Instant::now();
            self.update_return_flow();
            seconds += t.elapsed().as_secs_f64();
        }
        seconds
    }

    /// The interval's DEM steps in the last profile: taken here, or by LAMMPS, whose grains
    /// the world then mirrors. Returns the wall time of the two-way sources (s).
    fn dem_stage(&mut self, plan: IntervalPlan) -> Result<f64, CouplingError> {
        if let Some(bed) = self.lammps.as_mut() {
            let eddies = self.eddies.as_mut().zip(self.settings.fluctuation.as_ref());
            bed.receive(&mut self.world, eddies)?;
            return Ok(0.0);
        }
        let mut seconds = 0.0;
        for _ in 0..self.settings.steps_per_exchange {
            seconds += self.dem_step(plan)?;
        }
        Ok(seconds)
    }

    /// One DEM step in the last profile: the grains' eddies renewed, the step taken in the
    /// field they feel, the peak overlap and any trace recorded (also for a step that
    /// failed), then, two-way, the step's interaction forces added to the sources. Returns
    /// the wall time of the sources (s), an exchange stage's.
    fn dem_step(&mut self, plan: IntervalPlan) -> Result<f64, CouplingError> {
        self.renew_eddies();
        if plan.added_mass {
            self.before.clone_from(&self.world.state().velocity);
        }
        let field = field(
            &self.profile,
            &self.settings,
            self.eddies.as_ref(),
            bed(&self.settings, &self.fluid_fraction, &self.radii, &self.return_flow),
        );
        let stepped = self.world.step(&field);
        self.peak_overlap = self.peak_overlap.max(self.world.max_overlap());
        if let Some(trace) = self.trace.as_mut() {
            trace.record(&self.world, &field);
        }
        stepped?;
        let mut seconds = 0.0;
        if plan.two_way {
            let t = Instant::now();
            self.world.drag(&field, &mut self.drag);
            if plan.added_mass {
                add_added_mass(&self.world, &field, &self.before, &mut self.drag);
            }
            let faces = &self.profile.faces;
            add_step_sources(
                &mut self.sources,
                &self.world,
                &self.drag,
                faces,
                &self.settings,
                plan.dt,
            );
            seconds += t.elapsed().as_secs_f64();
        }
        Ok(seconds)
    }

    /// The fluid's inputs at the interval's end: its stamp and, two-way, its sources and
    /// fluid fraction. Their wall time, with the interval's `exchange_seconds` (s), adds to
    /// the exchange stage's.
    fn fluid_sources(&mut self, plan: IntervalPlan, exchange_seconds: f64) -> (Stamp, Option<FluidSources>) {
        let t = Instant::now();
        let stamp = Stamp {
            exchange: self.exchange + 1,
            time: self.world.time(),
        };
        self.sources.stamp = stamp;
        let inputs = plan.two_way.then(|| self.two_way_inputs());
        self.times.exchange += exchange_seconds + t.elapsed().as_secs_f64();
        (stamp, inputs)
    }

    /// Advances the fluid to `stamp` with `inputs`; its wall time adds to the fluid stage's.
    fn fluid_step(&mut self, stamp: Stamp, inputs: Option<&FluidSources>) -> Result<Profile, CouplingError> {
        let t = Instant::now();
        let profile = self.fluid.advance(stamp, inputs)?;
        self.times.fluid += t.elapsed().as_secs_f64();
        Ok(profile)
    }

    /// Takes the fluid's new `profile` for the next interval, once its stamp is `stamp` (in
    /// time to 1e-6 of the interval), and counts the exchange.
    fn accept_profile(&mut self, plan: IntervalPlan, stamp: Stamp, profile: Profile) -> Result<(), CouplingError> {
        let interval = plan.dt * self.settings.steps_per_exchange as f64;
        stamp.expect(&profile.stamp, "fluid profile", interval)?;
        self.profile = profile;
        self.exchange += 1;
        let accelerations = if self.lammps.is_some() {
            self.accelerations()
        } else {
            Vec::new()
        };
        if let Some(bed) = self.lammps.as_mut() {
            bed.send_profile(&self.profile, &accelerations)?;
        }
        Ok(())
    }

    /// The return flow of the coming interval from the grains as they are: their vertical
    /// velocities and their vertical drag in the field without it (so that a resumed run,
    /// which starts from the same state, finds the same).
    fn update_return_flow(&mut self) {
        self.return_flow = ReturnFlow::default();
        let faces = &self.profile.faces;
        let state = self.world.state();
        let velocity: Vec<f64> = state.velocity.iter().map(|v| v.y).collect();
        let still = ReturnFlow::of_grains(
            faces,
            &self.settings.cell_volume,
            &self.fluid_fraction,
            self.settings.kernel,
            grains(&self.world, self.settings.bottom)
                .zip(&velocity)
                .map(|((y, r), &w)| (y, r, w, 0.0)),
        );
        let moving = BedView {
            fluid_fraction: &self.fluid_fraction,
            radii: &self.radii,
            return_flow: (&still.velocity, &[]),
            kernel: self.settings.kernel,
        };
        let field = field(&self.profile, &self.settings, self.eddies.as_ref(), Some(moving));
        self.world.drag(&field, &mut self.drag);
        let drag: Vec<f64> = self.drag.iter().map(|d| d.1.y).collect();
        self.return_flow = ReturnFlow::of_grains(
            faces,
            &self.settings.cell_volume,
            &self.fluid_fraction,
            self.settings.kernel,
            grains(&self.world, self.settings.bottom)
                .zip(velocity.iter().zip(&drag))
                .map(|((y, r), (&w, &f))| (y, r, w, f)),
        );
    }

    /// The sources and fluid fraction of the interval just stepped, for the fluid; keeps the
    /// new fluid fraction for the grains of the next interval.
    fn two_way_inputs(&mut self) -> FluidSources {
        let bottom = self.settings.bottom;
        self.sources
            .set_solid_volume(&self.profile.faces, grains(&self.world, bottom));
        self.last_impulse = self.sources.impulse.iter().sum();
        let (explicit, implicit) =
            self.sources
                .column_source(&self.settings.cell_volume, self.settings.density, &self.profile.u);
        let (rho, t) = (self.settings.density, self.sources.interval);
        self.last_handed_momentum = (0..explicit.len())
            .map(|i| rho * self.settings.cell_volume[i] * t * (explicit[i] - implicit[i] * self.profile.u[i]))
            .sum();
        self.fluid_fraction = self
            .sources
            .fluid_fraction(&self.settings.cell_volume, self.settings.fluid_fraction_floor);
        FluidSources {
            explicit,
            implicit,
            fluid_fraction: self.fluid_fraction.clone(),
        }
    }
}

/// What an exchange interval reads of the set-up once, at its start.
#[derive(Clone, Copy, Debug)]
struct IntervalPlan {
    /// The DEM step Δt, s.
    dt: f64,
    /// Whether the grains act back on the fluid.
    two_way: bool,
    /// Whether the added-mass force is part of the grains' interaction force (two-way with
    /// the fluid inertia force on).
    added_mass: bool,
}

/// Adds to `sources` the interaction forces `drag` of the last DEM step (over `dt`, s) on
/// the grains of `world`, each spread over the cells of `faces` by the settings' kernel at
/// its height above the column's bottom (m) and over its radius (m).
fn add_step_sources(
    sources: &mut Sources,
    world: &World,
    drag: &[(f64, Vec3)],
    faces: &[f64],
    settings: &Settings,
    dt: f64,
) {
    let radius = world.class_constants();
    let state = world.state();
    let bottom = settings.bottom;
    let grains = state
        .position
        .iter()
        .zip(&state.class)
        .zip(drag)
        .map(|((x, &c), d)| (x.y - bottom, radius[c as usize].radius, *d));
    sources.add_step(faces, settings.kernel, grains, dt);
}

/// Adds to each grain's interaction force of the last step the added-mass force
/// C_M ρ V (du/dt − dv/dt), with du/dt at the step's end (where the engine evaluated the
/// fluid inertia force) and dv/dt the grain's velocity change over the step: the part of the
/// fluid inertia force that is an exchange with the fluid. Its pressure-gradient part
/// ρ V du/dt is the grains' share (1 − α) of the forcing, which the volume-averaged
/// column (form A) does not give the fluid (docs/physics.md §8).
fn add_added_mass(world: &World, field: &ColumnField, before: &[Vec3], drag: &mut [(f64, Vec3)]) {
    let (fluid, dt) = (world.config().fluid, world.config().dt);
    let constants = world.class_constants();
    let state = world.state();
    let time = world.time();
    for (p, drag) in drag.iter_mut().enumerate() {
        let r = constants[state.class[p] as usize].radius;
        let factor = fluid.added_mass_coefficient * fluid.density * 4.0 / 3.0 * PI * r * r * r;
        let du = field.acceleration(p, &state.position[p], time).x;
        let dv = (state.velocity[p].x - before[p].x) / dt;
        drag.1.x += factor * (du - dv);
    }
}

/// What two-way grains see of the column through the bed (the cells' fluid fraction
/// `fluid_fraction`, the grains' `radii`); none one-way.
fn bed<'a>(
    settings: &Settings,
    fluid_fraction: &'a [f64],
    radii: &'a [f64],
    return_flow: &'a ReturnFlow,
) -> Option<BedView<'a>> {
    (settings.mode == Mode::TwoWay).then_some(BedView {
        fluid_fraction,
        radii,
        return_flow: (&return_flow.velocity, &return_flow.gradient),
        kernel: settings.kernel,
    })
}

/// Each grain's centre height above the column's `bottom` (m) and radius (m).
fn grains(world: &World, bottom: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
    let state = world.state();
    let constants = world.class_constants();
    state
        .position
        .iter()
        .zip(&state.class)
        .map(move |(x, &c)| (x.y - bottom, constants[c as usize].radius))
}

/// The field the grains feel until the next exchange: `profile` placed at the settings'
/// bottom, with the turbulent fluctuation of `eddies` (none gives the mean field of the
/// force budget).
fn field<'a>(
    profile: &'a Profile,
    settings: &'a Settings,
    eddies: Option<&'a Eddies>,
    bed: Option<BedView<'a>>,
) -> ColumnField<'a> {
    ColumnField {
        profile,
        bottom: settings.bottom,
        near_bed: settings.near_bed,
        fluctuation: eddies,
        forcing: settings.forcing.clone(),
        bed,
    }
}

#[cfg(test)]
mod error_tests {
    //! Regression: a coupling error that quoted its cause and also handed it on as its source
    //! was printed twice by an error chain (the program prints `error: {e:#}`, each source
    //! after a ": "). One error of each kind, in its chain, says each clause once.

    use super::*;
    use crate::openfoam::FoamError;
    use std::error::Error;
    use std::path::PathBuf;

    /// The error and its sources, joined as anyhow's `{:#}` joins them.
    fn chain(e: &dyn Error) -> String {
        let mut text = e.to_string();
        let mut source = e.source();
        while let Some(s) = source {
            text = format!("{text}: {s}");
            source = s.source();
        }
        text
    }

    fn said_once(e: CouplingError, clause: &str) {
        let text = chain(&e);
        assert_eq!(text.matches(clause).count(), 1, "{clause:?} in {text:?}");
    }

    #[test]
    fn each_kind_of_coupling_error_says_its_cause_once() {
        said_once(
            StepError::Overlap {
                time: 0.0115,
                step: 115,
                what: "particles 4 and 8".into(),
                contact: dem::Touching::Particles(4, 8),
                fraction: 0.253,
                limit: 0.25,
            }
            .into(),
            "overlap by 0.253",
        );
        said_once(
            StepError::NonFinite {
                time: 0.5,
                step: 9,
                particle: 3,
            }
            .into(),
            "non-finite position",
        );
        said_once(
            ExchangeError::OutOfOrder {
                what: "profile",
                expected: 2,
                expected_time: 0.5,
                got: 1,
                got_time: 0.25,
            }
            .into(),
            "out of order",
        );
        said_once(
            FoamError::Io {
                path: PathBuf::from("/r/openfoam/constant/sources"),
                error: std::io::Error::from(std::io::ErrorKind::PermissionDenied),
            }
            .into(),
            "permission denied",
        );
        said_once(
            FoamError::NoOutput {
                program: "pimpleFoam".into(),
                case: PathBuf::from("/r/openfoam"),
                what: "it reached its end time before the coupled run did".into(),
                log: PathBuf::from("/r/openfoam/log.pimpleFoam"),
            }
            .into(),
            "reached its end time",
        );
        said_once(CouplingError::Fluid("the profile is not finite".into()), "not finite");
    }
}
