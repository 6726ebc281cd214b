//! Coupled runs: `sheetflow run` on a case with both a bed ([[classes]]) and a flow
//! ([flow]) steps the DEM and the fluid column alternately (coupling crate), writes particle
//! snapshots, fluid profiles and per-class statistics, checkpoints atomically, and resumes
//! from the last checkpoint (`sheetflow run --resume DIR`) bit for bit.
//!
//! The output folder holds `case.toml` (the case as run), `bed.json` (the settled bed),
//! `snapshots/NNNNNN.bin` (one per output interval, see [`crate::run::snapshots`]),
//! `fluid.csv` (the column's profile per output), `series.csv` (per-class statistics per
//! series interval), `checkpoint.json` and, at the end, `summary.json` with the wall time of
//! each stage.

use crate::case::{AnchorName, Case, CouplingMode, FlowSpec, FluidName, TransportName};
use crate::files::{fingerprint, write_atomically};
use crate::progress::Progress;
use crate::run::checkpoint::Checkpoint;
use crate::run::force_budget::{self, StoredBudget};
use crate::run::overlap;
use crate::run::run_dir::{CoupledSummary, StageSeconds};
use crate::run::schedule::{schedule, Schedule};
use crate::run::settled_bed;
use crate::run::snapshots;
use anyhow::{bail, Context, Result};
use column::{ColumnState, Eddies, Fluctuation};
use coupling::coupler::{BuiltinFluid, Coupler, CouplingError, FluidSolver, Mode, Settings, StageTimes};
use coupling::exchange::{Kernel, NearBed};
use coupling::openfoam::case::{ColumnCase, InitialState};
use coupling::openfoam::live::{FoamFluid, Launch, Transport};
use coupling::openfoam::Installation;
use coupling::trace::Trace;
use dem::{ForceBudget, StepError, Touching, Vec3, World};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A simulated time in seconds to the nanosecond, without trailing zeros (0.0363125, 3.9164):
/// every step of a time step given to 1e-9 s is told apart, as overlap-history.csv has it.
fn step_time(t: f64) -> String {
    let s = format!("{t:.9}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The column's bottom in the DEM's y, placed so that its first grid point lies
/// `bottom_offset` reference diameters d below the bed surface, the mean centre height of the
/// highest grain of each `surface_patch` d_m square of the bed's plan: the first cell centre
/// (`first_centre` m above the bottom) or the bottom itself, as `coupling.anchor` says
/// (docs/physics.md §5).
pub fn column_bottom(case: &Case, world: &World, first_centre: f64) -> f64 {
    bottom_below(case, bed_surface(case, world), first_centre)
}

/// The one-way column's bottom below the bed surface `surface` (m) for a first cell centre
/// `first_centre` m above it ([`column_bottom`]).
fn bottom_below(case: &Case, surface: f64, first_centre: f64) -> f64 {
    let first_point = surface - case.coupling.bottom_offset * case.reference_diameter();
    match case.coupling.anchor {
        AnchorName::FirstCentre => first_point - first_centre,
        AnchorName::Wall => first_point,
    }
}

/// What a one-way grain below the column's first cell centre feels, as `coupling.anchor`
/// says: still fluid, or the rough wall's log layer down to its zero z₀ = C_s k_s/E
/// (docs/physics.md §5). A two-way grain sees the cells through the bed instead.
pub fn near_bed(case: &Case) -> NearBed {
    match (case.coupling.anchor, case.coupling.mode, &case.flow) {
        (AnchorName::Wall, CouplingMode::OneWay, Some(flow)) => NearBed::LogLayer {
            z0: crate::run::flow::log_law_zero(case, flow),
        },
        _ => NearBed::Still,
    }
}

/// The plane a two-way run's bed shear is taken on, m in the DEM's y: where the one-way
/// column of the same case on the same bed has its wall, so that both report the stress on
/// one plane (docs/physics.md §8).
fn shear_plane(case: &Case, flow: &FlowSpec, surface: f64) -> f64 {
    bottom_below(
        case,
        surface,
        crate::run::flow::build_column(case, flow).grid().centres[0],
    )
}

/// The bed surface of `world` in the DEM's y, m: the mean centre height of the highest grain
/// of each `coupling.surface_patch` d_m square of the bed's plan ([`surface_elevation`]).
pub fn bed_surface(case: &Case, world: &World) -> f64 {
    let patch = case.coupling.surface_patch * case.mean_diameter();
    surface_elevation(&world.state().position, case.domain.length, case.domain.width, patch)
}

/// The column of a run on `world`'s bed, and its bottom in the DEM's y (m). One-way, the
/// case's column over the bed, its first centre `coupling.bottom_offset` d below the surface
/// grains ([`column_bottom`]); two-way, the column through the bed from the bed wall at
/// y = 0 ([`crate::run::flow::build_bed_column`]), built on the bed surface `surface` (m).
fn column_on(case: &Case, flow: &FlowSpec, world: &World, surface: f64) -> (column::Column, f64) {
    match case.coupling.mode {
        CouplingMode::OneWay => {
            let column = crate::run::flow::build_column(case, flow);
            let bottom = column_bottom(case, world, column.grid().centres[0]);
            (column, bottom)
        }
        CouplingMode::TwoWay => (crate::run::flow::build_bed_column(case, flow, surface), 0.0),
    }
}

/// The mean centre height (m) of the surface grains of a bed of plan `length` × `width` (m,
/// x periodic from 0, z from 0): the plan is cut into the whole number of squares of side
/// nearest `patch` (m) that tile it, and each square that holds a grain centre gives its
/// highest one. A grain resting on the surface then moves the mean by its own height over
/// the number of squares, where a "within a layer of the highest" rule moves by a diameter.
pub fn surface_elevation(positions: &[Vec3], length: f64, width: f64, patch: f64) -> f64 {
    let nx = ((length / patch).round() as usize).max(1);
    let nz = ((width / patch).round() as usize).max(1);
    let mut highest = vec![f64::NEG_INFINITY; nx * nz];
    for p in positions {
        let i = ((p.x.rem_euclid(length) / length * nx as f64) as usize).min(nx - 1);
        let k = ((p.z / width * nz as f64).max(0.0) as usize).min(nz - 1);
        highest[i * nz + k] = highest[i * nz + k].max(p.y);
    }
    let tops: Vec<f64> = highest.into_iter().filter(|y| y.is_finite()).collect();
    tops.iter().sum::<f64>() / tops.len().max(1) as f64
}

/// The column's state as stored.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct StoredColumn {
    time: f64,
    u: Vec<f64>,
    k: Vec<f64>,
    epsilon: Vec<f64>,
    wall_viscosity: f64,
    gradient: f64,
}

impl From<ColumnState> for StoredColumn {
    fn from(s: ColumnState) -> Self {
        StoredColumn {
            time: s.time,
            u: s.u,
            k: s.k,
            epsilon: s.epsilon,
            wall_viscosity: s.wall_viscosity,
            gradient: s.gradient,
        }
    }
}

impl From<StoredColumn> for ColumnState {
    fn from(s: StoredColumn) -> Self {
        ColumnState {
            time: s.time,
            u: s.u,
            k: s.k,
            epsilon: s.epsilon,
            wall_viscosity: s.wall_viscosity,
            gradient: s.gradient,
        }
    }
}

/// The two-way column's fluid fraction per cell at each output (time, phase, cell, height
/// above the column's bottom, α).
pub const FLUID_FRACTION_CSV: &str = "column-fluid-fraction.csv";

const FORMAT: &str = "sheetflow-coupled-checkpoint";
const VERSION: u32 = 2;

/// The DEM elevation of the column's bottom (m) that the checkpoint in the run folder `dir`
/// holds, or none where the run has no checkpoint yet.
pub fn stored_bottom(dir: &Path) -> Result<Option<f64>> {
    let path = dir.join("checkpoint.json");
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let c: RunCheckpoint = serde_json::from_slice(&bytes)
        .with_context(|| format!("{} is not a coupled checkpoint of this version", path.display()))?;
    Ok(Some(c.bottom))
}

/// A coupled run's checkpoint: the grains, the column, where the outputs stood.
#[derive(Debug, Serialize, Deserialize)]
struct RunCheckpoint {
    format: String,
    version: u32,
    fingerprint: String,
    exchange: u64,
    bottom: f64,
    dem: Checkpoint,
    /// The built-in column's state (none with OpenFOAM, whose runs cannot be resumed yet).
    column: Option<StoredColumn>,
    series_bytes: u64,
    fluid_bytes: u64,
    /// The length of the two-way column's fluid fraction file.
    #[serde(default)]
    fraction_bytes: u64,
    /// The wall time spent so far in each stage, s.
    stage_seconds: StageSeconds,
    initial_heights: Vec<f64>,
    /// The force budget's sums so far.
    #[serde(default)]
    budget: StoredBudget,
    /// The grains' eddies of the fluctuation (none where it is off).
    #[serde(default)]
    eddies: Option<StoredEddies>,
    /// The largest overlap so far, over the smaller diameter of its pair.
    #[serde(default)]
    peak_overlap: f64,
    /// The settled bed's surface in the DEM's y, m, that placed the column.
    #[serde(default)]
    surface: f64,
}

/// The grains' eddies as stored: each grain's eddy number and the time its eddy ends, s
/// (the draws follow from the case's seed).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct StoredEddies {
    number: Vec<u64>,
    ends: Vec<f64>,
}

/// The terms of the volume-averaged two-way column (docs/physics.md §5) that a two-way run's
/// fluid solver leaves out: none for the built-in column; the fluid fraction and the bed's
/// damped mixing for OpenFOAM, whose stock incompressible pimpleFoam solves the clear-fluid
/// equations with the grains' drag as its only source (v1912's DPMFoam and MPPICFoam carry
/// α, but compute it from the parcels they track and move themselves, with their own drag;
/// a porosity source is a drag, not a fluid fraction; docs/physics.md §5).
pub fn fluid_terms_missing(case: &Case) -> Vec<String> {
    if case.coupling.mode != CouplingMode::TwoWay || case.coupling.fluid != FluidName::Openfoam {
        return Vec::new();
    }
    vec![
        "the fluid fraction in the inertia, stress and pressure-gradient terms of the momentum equation".into(),
        "the fluid fraction in the k–ε equations and the bed's damped mixing (coupling.bed_mixing)".into(),
        "the grains' drag on k and ε (coupling.drag_turbulence)".into(),
        "the suspension's buoyancy flux in k and ε (coupling.stratification)".into(),
    ]
}

/// Runs (or, with `resume`, continues) the coupled case in `out`. `case_text` is the case
/// file as given, copied into the folder.
///
/// A run that stops on an overlap is replayed from its last checkpoint, bit for bit, with the
/// contact's grains followed step by step: the error then says where the contact lies and how
/// it came about, and `overlap-history.csv` holds the history ([`crate::run::overlap`]). A run
/// with OpenFOAM, which cannot be resumed, says where only.
pub fn run(
    case: &Case,
    case_text: &str,
    flow: &FlowSpec,
    out: &Path,
    resume: bool,
    progress: &Progress,
) -> Result<CoupledSummary> {
    let start = if resume { Start::Resume } else { Start::Fresh };
    let stopped = match run_from(case, case_text, flow, out, start, progress) {
        Err(e) => e,
        done => return done,
    };
    let Some((contact, watch)) = overlap_stop(&stopped) else {
        return Err(stopped);
    };
    if case.coupling.fluid != FluidName::Builtin {
        return Err(stopped);
    }
    progress.note(&format!(
        "the run stopped on an overlap; replaying it from {} to record the contact's history",
        out.join("checkpoint.json").display()
    ));
    match run_from(case, case_text, flow, out, Start::Replay(contact, watch), progress) {
        Err(replayed) => Err(replayed),
        Ok(_) => Err(stopped.context(
            "its replay from the last checkpoint ran to the end: the run is not reproducible (please report it)",
        )),
    }
}

/// How a run begins.
#[derive(Clone, Debug, PartialEq)]
enum Start {
    /// From the settled bed.
    Fresh,
    /// From the last checkpoint.
    Resume,
    /// From the last checkpoint, following the grains of a contact that stopped the run
    /// (and those around it).
    Replay(Touching, Vec<usize>),
}

/// The contact of an overlap stop, where that is why `e` stopped the run.
fn overlap_stop(e: &anyhow::Error) -> Option<(Touching, Vec<usize>)> {
    let watch = e.downcast_ref::<overlap::Stopped>()?.watch.clone();
    match e.downcast_ref::<CouplingError>() {
        Some(CouplingError::Dem(StepError::Overlap { contact, .. })) => Some((*contact, watch)),
        _ => None,
    }
}

fn run_from(
    case: &Case,
    case_text: &str,
    flow: &FlowSpec,
    out: &Path,
    start_as: Start,
    progress: &Progress,
) -> Result<CoupledSummary> {
    let resume = start_as != Start::Fresh;
    std::fs::create_dir_all(out.join("snapshots")).with_context(|| format!("cannot create {}", out.display()))?;
    let config = case.engine_config()?;
    let plan = schedule(case, flow, config.dt)?;
    if case.coupling.fluid == FluidName::Openfoam && case.coupling.transport == TransportName::Socket {
        // A run whose solver cannot run its hook says so before the bed settles.
        let dir = out.join("openfoam");
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        Launch::probe(&std::fs::canonicalize(&dir)?, &hook_path()?)?;
    }
    let print = {
        // Neither the name nor the post-processing choices change the run.
        let mut unnamed = case.clone();
        unnamed.name = None;
        unnamed.post = Default::default();
        fingerprint(&unnamed)
    };
    let starting = if resume {
        from_checkpoint(case, flow, &config, out, &print)?
    } else {
        fresh(case, case_text, flow, &config, out, progress)?
    };
    let Starting {
        mut world,
        column: (column, bottom),
        surface,
        start,
        stored_times,
        initial_heights,
        force_budget,
        eddies,
        peak_overlap,
    } = starting;
    world.set_sleep(case.sleep(surface));
    let settings = settings(case, &plan, &column, bottom);
    let begin = Begin {
        start,
        stored_times,
        initial_heights,
        force_budget,
        bottom,
        surface,
        print,
        resume,
        cells: column.grid().len(),
        eddies,
        peak_overlap,
        watch: match start_as {
            Start::Replay(contact, grains) => Some((contact, grains)),
            _ => None,
        },
    };
    match case.coupling.fluid {
        FluidName::Builtin => {
            let mut fluid = BuiltinFluid::new(column, case.coupling.fluid_steps, plan.interval);
            if case.coupling.mode == CouplingMode::TwoWay {
                fluid = fluid.with_shear_at(shear_plane(case, flow, surface) - bottom);
            }
            let coupler = Coupler::new(world, fluid, settings, start);
            drive(case, out, plan, coupler, begin, progress)
        }
        FluidName::Openfoam => {
            let fluid = start_openfoam(case, &plan, &column, out)?;
            let coupler = Coupler::new(world, fluid, settings, start);
            drive(case, out, plan, coupler, begin, progress)
        }
    }
}

/// A resumed run's start: the checkpoint in `out` checked against the case (format,
/// version, fingerprint `print`, the column's place), the grains and column restored, and
/// the output files cut back to what the checkpoint had written.
fn from_checkpoint(case: &Case, flow: &FlowSpec, config: &dem::Config, out: &Path, print: &str) -> Result<Starting> {
    let checkpoint_path = out.join("checkpoint.json");
    let bytes = std::fs::read(&checkpoint_path).with_context(|| {
        format!(
            "cannot resume: no checkpoint {} (was the run started?)",
            checkpoint_path.display()
        )
    })?;
    let c: RunCheckpoint = serde_json::from_slice(&bytes).with_context(|| {
        format!(
            "checkpoint {} is corrupted; the previous one was replaced atomically, so this file was edited or \
             damaged outside sheetflow: start the run again without --resume",
            checkpoint_path.display()
        )
    })?;
    if c.format != FORMAT || c.version != VERSION {
        bail!(
            "{} is not a version {VERSION} coupled checkpoint",
            checkpoint_path.display()
        );
    }
    if c.fingerprint != print {
        bail!(
            "{} was written for other case parameters than {}: resume with the case.toml of that run",
            checkpoint_path.display(),
            out.join("case.toml").display()
        );
    }
    let Some(stored) = c.column else {
        bail!(
            "{} is from a run with OpenFOAM, which cannot be resumed yet: start it again, or use \
             coupling.fluid = \"builtin\"",
            checkpoint_path.display()
        );
    };
    let world = World::resume(config.clone(), case.particle_classes(), c.dem.snapshot())?;
    let (mut column, bottom) = column_on(case, flow, &world, c.surface);
    if case.coupling.mode == CouplingMode::TwoWay && bottom != c.bottom {
        bail!(
            "{} places the column elsewhere than this case does",
            checkpoint_path.display()
        );
    }
    column
        .restore(stored.into())
        .map_err(|e| anyhow::anyhow!("{}: {e}", checkpoint_path.display()))?;
    truncate(&out.join("series.csv"), c.series_bytes)?;
    truncate(&out.join("fluid.csv"), c.fluid_bytes)?;
    if case.coupling.mode == CouplingMode::TwoWay {
        truncate(&out.join(FLUID_FRACTION_CSV), c.fraction_bytes)?;
    }
    let force_budget = c
        .budget
        .restore()
        .map_err(|e| anyhow::anyhow!("{}: {e}", checkpoint_path.display()))?;
    Ok(Starting {
        world,
        column: (column, c.bottom),
        surface: c.surface,
        start: c.exchange,
        stored_times: c.stage_seconds,
        initial_heights: c.initial_heights,
        force_budget,
        eddies: c.eddies,
        peak_overlap: c.peak_overlap,
    })
}

/// Runs a one-way `column` alone for `seconds` (whole steps of `dt` s, the run's fluid step)
/// and sets its clock back to zero, where the grains start (`flow.spin_up`: a steady current
/// grown over the column before the grains feel it; docs/physics.md §5).
fn spin_up(column: &mut column::Column, seconds: f64, dt: f64) {
    if seconds <= 0.0 {
        return;
    }
    for _ in 0..(seconds / dt).round() as u64 {
        column.step(dt);
    }
    let mut state = column.state();
    state.time = 0.0;
    column.restore(state).expect("a column's own state fits it");
}

/// The run's fluid step, s ([`schedule`]).
fn plan_fluid_dt(case: &Case, flow: &FlowSpec, config: &dem::Config) -> Result<f64> {
    Ok(schedule(case, flow, config.dt)?.fluid_dt)
}

/// A fresh run's start: the case's copy in `out`, the settled bed (settled here or read from
/// bed.json) with its clock at zero, the column placed on its surface, and no output yet.
fn fresh(
    case: &Case,
    case_text: &str,
    flow: &FlowSpec,
    config: &dem::Config,
    out: &Path,
    progress: &Progress,
) -> Result<Starting> {
    // The copy keeps the case's name, which came from its file name.
    let named = if toml::from_str::<toml::Table>(case_text).is_ok_and(|t| t.contains_key("name")) {
        case_text.to_string()
    } else {
        format!("name = {:?}\n{case_text}", case.name())
    };
    write_atomically(&out.join("case.toml"), named.as_bytes())?;
    let (settled, _) = settled_bed::prepare(case, config, &out.join("bed.json"), progress)?;
    // The flow starts at t = 0 on the settled bed: the run's clock starts there too.
    let mut snapshot = settled.snapshot();
    snapshot.time = 0.0;
    snapshot.steps = 0;
    let world = World::resume(config.clone(), case.particle_classes(), snapshot)?;
    let surface = bed_surface(case, &world);
    let mut column = column_on(case, flow, &world, surface);
    spin_up(&mut column.0, flow.spin_up, plan_fluid_dt(case, flow, config)?);
    for f in ["series.csv", "fluid.csv", FLUID_FRACTION_CSV] {
        let _ = std::fs::remove_file(out.join(f));
    }
    let heights = class_heights(&world);
    Ok(Starting {
        world,
        column,
        surface,
        start: 0,
        stored_times: StageSeconds::default(),
        initial_heights: heights,
        force_budget: ForceBudget::default(),
        eddies: None,
        peak_overlap: 0.0,
    })
}

/// The coupler's fixed settings for `case` on `column`, whose bottom lies at DEM elevation
/// `bottom` (m).
fn settings(case: &Case, plan: &Schedule, column: &column::Column, bottom: f64) -> Settings {
    let area = case.domain.length * case.domain.width;
    Settings {
        mode: match case.coupling.mode {
            CouplingMode::OneWay => Mode::OneWay,
            CouplingMode::TwoWay => Mode::TwoWay,
        },
        steps_per_exchange: plan.steps_per_exchange,
        bottom,
        near_bed: near_bed(case),
        fluctuation: case.coupling.fluctuation.then(|| Fluctuation::new(case.coupling.seed)),
        eddy_lifetime: case.coupling.eddy_lifetime,
        density: case.fluid.density,
        cell_volume: (0..column.grid().len())
            .map(|i| column.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: case.coupling.fluid_fraction_floor,
        forcing: column.forcing().copied(),
        return_flow: case.coupling.return_flow,
        kernel: match case.coupling.kernel {
            crate::case::KernelName::Centre => Kernel::Centre,
            crate::case::KernelName::Volume => Kernel::Volume,
        },
    }
}

/// OpenFOAM as the run's fluid: its case written from `column` into `out`/openfoam and its
/// solver started on the case's transport.
fn start_openfoam(case: &Case, plan: &Schedule, column: &column::Column, out: &Path) -> Result<FoamFluid> {
    let foam = Installation::locate()?;
    let (u, k, epsilon) = column.fields();
    let foam_case = ColumnCase {
        grid: column.grid().clone(),
        viscosity: column.viscosity(),
        closure: column.closure(),
        constants: *column.constants(),
        forcing: *column.forcing().expect("a [flow] column is driven by its forcing"),
        dt: plan.fluid_dt,
        steps: (plan.exchanges * case.coupling.fluid_steps) as usize,
        write_every: case.coupling.fluid_steps as usize,
        initial: InitialState {
            u: u.to_vec(),
            k: k.to_vec(),
            epsilon: epsilon.to_vec(),
        },
    };
    let transport = match case.coupling.transport {
        TransportName::File => Transport::File,
        TransportName::Socket => Transport::Socket { hook: hook_path()? },
    };
    let timeout = std::time::Duration::from_secs_f64(case.coupling.timeout);
    let dir = out.join("openfoam");
    std::fs::create_dir_all(&dir)?;
    Ok(FoamFluid::start(
        foam,
        foam_case,
        &dir,
        case.coupling.fluid_steps,
        transport,
        timeout,
    )?)
}

/// The hook program, beside this one.
fn hook_path() -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot find the running program")?;
    let hook = exe.with_file_name("sheetflow-hook");
    if !hook.is_file() {
        bail!(
            "{} is missing: the socket transport needs it beside sheetflow (cargo build --release builds both), \
             or use coupling.transport = \"file\"",
            hook.display()
        );
    }
    Ok(hook)
}

/// What a run starts from, fresh or from its checkpoint: the grains, the column with the
/// DEM elevation of its bottom (m), the settled surface that placed it (m), the exchange
/// number, the wall time spent so far, the classes' initial heights and the force budget's
/// sums.
struct Starting {
    world: World,
    column: (column::Column, f64),
    surface: f64,
    start: u64,
    stored_times: StageSeconds,
    initial_heights: Vec<f64>,
    force_budget: ForceBudget,
    /// The stored eddies of a resumed run.
    eddies: Option<StoredEddies>,
    /// The largest overlap of a resumed run so far.
    peak_overlap: f64,
}

/// Where a run starts from.
struct Begin {
    start: u64,
    stored_times: StageSeconds,
    initial_heights: Vec<f64>,
    force_budget: ForceBudget,
    bottom: f64,
    /// The settled bed's surface that placed the column, m.
    surface: f64,
    print: String,
    resume: bool,
    cells: usize,
    /// The stored eddies of a resumed run.
    eddies: Option<StoredEddies>,
    /// The largest overlap of a resumed run so far.
    peak_overlap: f64,
    /// The contact whose grains (and those around it) a replay follows.
    watch: Option<(Touching, Vec<usize>)>,
}

/// What a fluid keeps in a checkpoint.
trait Checkpointed {
    /// The state to store, or none where the fluid cannot be resumed.
    fn stored(&self) -> Option<StoredColumn>;
    /// Ends the fluid (a running solver) and checks how it ended.
    fn finish(&mut self) -> Result<()>;
}

impl Checkpointed for BuiltinFluid {
    fn stored(&self) -> Option<StoredColumn> {
        Some(self.state().into())
    }
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

impl Checkpointed for FoamFluid {
    fn stored(&self) -> Option<StoredColumn> {
        None
    }
    fn finish(&mut self) -> Result<()> {
        Ok(FoamFluid::finish(self)?)
    }
}

/// Runs the coupled loop to the end, with outputs and checkpoints, and writes the summary.
fn drive<F: FluidSolver + Checkpointed>(
    case: &Case,
    out: &Path,
    plan: Schedule,
    mut coupler: Coupler<F>,
    begin: Begin,
    progress: &Progress,
) -> Result<CoupledSummary> {
    let mut recorder = Recorder::restore(case, out, &plan, &mut coupler, begin)?;
    if !recorder.resume {
        recorder.first_outputs(&mut coupler)?;
    }
    recorder.run(&mut coupler, progress)?;
    coupler.fluid.finish()?;
    let summary = recorder.summarize(&coupler);
    crate::run::run_dir::write_summary(out, &summary)?;
    Ok(summary)
}

/// What a coupled run keeps beside its coupler to write its outputs, checkpoints and
/// summary: the case, the folder and the schedule, what placed the column, the classes'
/// names and initial heights, the output wall time so far (s) and the force budget's sums.
struct Recorder<'a> {
    case: &'a Case,
    out: &'a Path,
    plan: &'a Schedule,
    checkpoint_path: PathBuf,
    start: u64,
    resume: bool,
    print: String,
    bottom: f64,
    surface: f64,
    cells: usize,
    names: Vec<String>,
    initial_heights: Vec<f64>,
    output_seconds: f64,
    force_budget: ForceBudget,
}

impl<'a> Recorder<'a> {
    /// Puts what `begin` stored of a run back into `coupler` (its largest overlap, the
    /// followed grains, the eddies of a resumed run, the stage times) and keeps the rest.
    fn restore<F: FluidSolver + Checkpointed>(
        case: &'a Case,
        out: &'a Path,
        plan: &'a Schedule,
        coupler: &mut Coupler<F>,
        begin: Begin,
    ) -> Result<Self> {
        let checkpoint_path = out.join("checkpoint.json");
        coupler.peak_overlap = begin.peak_overlap;
        coupler.trace = begin.watch.map(|(_, grains)| Trace::new(grains));
        if let (Some(stored), Some(fluctuation)) = (begin.eddies, coupler.settings().fluctuation.as_ref()) {
            let grains = coupler.world.state().position.len();
            let restored = Eddies::restore(fluctuation, stored.number, stored.ends)
                .filter(|e| e.numbers().len() == grains)
                .with_context(|| {
                    format!(
                        "{}: its eddies are not one per grain: start the run again without --resume",
                        checkpoint_path.display()
                    )
                })?;
            coupler.restore_eddies(restored);
        }
        let stored = begin.stored_times;
        coupler.times = StageTimes {
            dem: stored.dem,
            fluid: stored.fluid,
            exchange: stored.exchange,
        };
        Ok(Recorder {
            case,
            out,
            plan,
            checkpoint_path,
            start: begin.start,
            resume: begin.resume,
            print: begin.print,
            bottom: begin.bottom,
            surface: begin.surface,
            cells: begin.cells,
            names: coupler.world.classes().iter().map(|c| c.name.clone()).collect(),
            initial_heights: begin.initial_heights,
            output_seconds: stored.output,
            force_budget: begin.force_budget,
        })
    }

    /// A fresh run's outputs at t = 0 and its first checkpoint, from which a run that stops
    /// before its first regular checkpoint can still be replayed.
    fn first_outputs<F: FluidSolver + Checkpointed>(&mut self, coupler: &mut Coupler<F>) -> Result<()> {
        let t = Instant::now();
        write_outputs(
            self.out,
            coupler,
            self.plan,
            &self.names,
            &self.initial_heights,
            self.case,
            true,
        )?;
        coupler.sample_budget(&mut self.force_budget);
        self.output_seconds += t.elapsed().as_secs_f64();
        self.checkpoint(coupler)
    }

    /// The exchanges to the end of the schedule, each followed by the outputs, budget
    /// samples and checkpoint it is due, with the progress shown; a failing exchange stops
    /// the run with its error ([`stopped`]).
    fn run<F: FluidSolver + Checkpointed>(&mut self, coupler: &mut Coupler<F>, progress: &Progress) -> Result<()> {
        let plan = self.plan;
        let total = plan.exchanges as f64 * plan.interval;
        let bar = progress.bar(&format!("coupled run, {} grains", coupler.world.state().len()), total);
        let started = Instant::now();
        let first_step = coupler.world.steps();
        while coupler.exchange() < plan.exchanges {
            if let Err(e) = coupler.exchange_step() {
                return Err(stopped(self.case, self.out, coupler, &self.checkpoint_path, e));
            }
            self.after_exchange(coupler)?;
            let e = coupler.exchange();
            let steps = coupler.world.steps() - first_step;
            let rate = steps as f64 / started.elapsed().as_secs_f64().max(1e-9);
            bar.update(coupler.world.time(), &format!("{rate:.0} steps/s"));
            if e.is_multiple_of(plan.output_every) && !progress_is_terminal() {
                bar.line(&format!(
                    "t = {:.4} s: exchange {e} of {}, {rate:.0} DEM steps/s",
                    coupler.world.time(),
                    plan.exchanges
                ));
            }
        }
        bar.finish("coupled run done");
        Ok(())
    }

    /// The outputs, budget sample and checkpoint due after the coupler's latest exchange.
    fn after_exchange<F: FluidSolver + Checkpointed>(&mut self, coupler: &mut Coupler<F>) -> Result<()> {
        let (plan, e) = (self.plan, coupler.exchange());
        let t = Instant::now();
        if e.is_multiple_of(plan.series_every) || e.is_multiple_of(plan.output_every) {
            write_outputs(
                self.out,
                coupler,
                plan,
                &self.names,
                &self.initial_heights,
                self.case,
                false,
            )?;
        }
        if e.is_multiple_of(plan.series_every) {
            coupler.sample_budget(&mut self.force_budget);
        }
        self.output_seconds += t.elapsed().as_secs_f64();
        if e.is_multiple_of(plan.checkpoint_every) || e == plan.exchanges {
            self.checkpoint(coupler)?;
        }
        Ok(())
    }

    /// Saves the run's checkpoint.
    fn checkpoint<F: FluidSolver + Checkpointed>(&self, coupler: &Coupler<F>) -> Result<()> {
        let stored = StoredRun {
            print: &self.print,
            bottom: self.bottom,
            surface: self.surface,
            output_seconds: self.output_seconds,
            initial_heights: &self.initial_heights,
            budget: &self.force_budget,
        };
        save_checkpoint(&self.checkpoint_path, coupler, self.case, self.out, &stored)
    }

    /// The finished run's summary ([`summarize`]).
    fn summarize<F: FluidSolver>(&self, coupler: &Coupler<F>) -> CoupledSummary {
        summarize(
            self.case,
            self.out,
            self.plan,
            coupler,
            Tally {
                start: self.resume.then_some(self.start),
                bottom: self.bottom,
                cells: self.cells,
                output_seconds: self.output_seconds,
                initial_heights: &self.initial_heights,
                names: &self.names,
                force_budget: &self.force_budget,
            },
        )
    }
}

/// What a finished run tallied besides its coupler: where it resumed from (if it did), the
/// column's bottom (m) and cells, its output wall time (s), the classes' initial heights
/// (m), their names and the force budget's sums.
struct Tally<'a> {
    start: Option<u64>,
    bottom: f64,
    cells: usize,
    output_seconds: f64,
    initial_heights: &'a [f64],
    names: &'a [String],
    force_budget: &'a ForceBudget,
}

/// The summary of a finished run.
fn summarize<F: FluidSolver>(
    case: &Case,
    out: &Path,
    plan: &Schedule,
    coupler: &Coupler<F>,
    tally: Tally,
) -> CoupledSummary {
    let Tally {
        start,
        bottom,
        cells,
        output_seconds,
        initial_heights,
        names,
        force_budget,
    } = tally;
    let times = coupler.times;
    let wall = times.dem + times.fluid + times.exchange + output_seconds;
    let particles = coupler.world.state().len();
    let now = class_heights(&coupler.world);
    CoupledSummary {
        case: case.name().into(),
        out: out.to_path_buf(),
        particles,
        mode: format!("{:?}", case.coupling.mode),
        fluid: format!("{:?}", case.coupling.fluid),
        cells,
        column_bottom: bottom,
        time: coupler.world.time(),
        resumed_from_exchange: start,
        stage_seconds: StageSeconds {
            dem: times.dem,
            fluid: times.fluid,
            exchange: times.exchange,
            output: output_seconds,
        },
        non_dem_fraction: (wall - times.dem) / wall.max(1e-12),
        ns_per_particle_step: times.dem * 1e9 / (coupler.world.steps().max(1) as f64 * particles as f64),
        classes: names
            .iter()
            .zip(now.iter().zip(initial_heights))
            .map(|(n, (h, h0))| (n.clone(), *h, h - h0))
            .collect(),
        last_momentum_exchange: (case.coupling.mode == CouplingMode::TwoWay)
            .then_some((coupler.last_impulse, coupler.last_handed_momentum)),
        max_overlap_fraction: coupler.world.max_overlap(),
        peak_overlap_fraction: coupler.peak_overlap,
        fluid_terms_missing: fluid_terms_missing(case),
        force_budget: force_budget::table(
            force_budget,
            names,
            &coupler
                .world
                .class_constants()
                .iter()
                .map(|k| k.radius)
                .collect::<Vec<_>>(),
        ),
        schedule: plan.clone(),
    }
}

/// The error of a run stopped by `e` at its current exchange: it names the time, the
/// exchange and the checkpoint kept; an overlap stop adds where the contact lies and which
/// grains a replay would follow.
fn stopped<F: FluidSolver + Checkpointed>(
    case: &Case,
    out: &Path,
    coupler: &mut Coupler<F>,
    checkpoint_path: &Path,
    e: CouplingError,
) -> anyhow::Error {
    let _ = coupler.fluid.finish();
    let mut context = format!(
        "the coupled run stopped at t = {} s (exchange {}); the last checkpoint, {}, is kept",
        step_time(coupler.world.time()),
        coupler.exchange(),
        checkpoint_path.display()
    );
    if let CouplingError::Dem(StepError::Overlap { contact, .. }) = &e {
        match overlap_report(case, out, coupler, *contact) {
            Ok(report) => context.push_str(&report),
            Err(report_error) => return report_error,
        }
        let watch = overlap::watched(&coupler.world, *contact);
        let stopped = overlap::Stopped {
            message: context,
            watch,
        };
        return anyhow::Error::new(e).context(stopped);
    }
    anyhow::Error::new(e).context(context)
}

fn progress_is_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

/// Where an overlap stop's contact lies and, after a replay, how it came about (with its
/// history written to `overlap-history.csv`), as a clause of the stop's message.
fn overlap_report<F: FluidSolver>(case: &Case, out: &Path, coupler: &Coupler<F>, contact: Touching) -> Result<String> {
    let world = &coupler.world;
    let patch = case.coupling.surface_patch * case.mean_diameter();
    let (length, width) = (case.domain.length, case.domain.width);
    let surface = surface_elevation(&world.state().position, length, width, patch);
    let d = case.reference_diameter();
    let mut text = format!(
        "; the contact lies {} (d = {:.2} mm, the reference diameter)",
        overlap::place(world, contact, surface, width, d),
        d * 1e3
    );
    if let Some(trace) = &coupler.trace {
        let overlaps = overlap::overlaps(trace, world, contact);
        let times: Vec<f64> = trace.rows.iter().map(|(t, _)| *t).collect();
        let history = overlap::contact_history(&times, &overlaps);
        let path = out.join("overlap-history.csv");
        overlap::write_history(&path, trace, &overlaps)?;
        let own = overlap::grains(contact).len();
        let _ = write!(text, "; it was {}", overlap::describe(history.as_ref(), trace, own));
        let since = history.map_or(f64::NEG_INFINITY, |h| h.since);
        if let Some((p, delta, speed)) = overlap::presser(trace, world, contact, since) {
            let class = &world.classes()[world.state().class[p] as usize].name;
            let _ = write!(
                text,
                "; particle {p} ({class}) pressed on them hardest, overlapping by {:.2} mm, after moving at up to {speed:.3} m/s",
                delta * 1e3
            );
        }
        let _ = write!(
            text,
            " (every step since the checkpoint, for these and the grains touching them: {})",
            path.display()
        );
    }
    Ok(text)
}

/// Mean centre height per class, m.
fn class_heights(world: &World) -> Vec<f64> {
    let s = world.state();
    let n = world.classes().len();
    let (mut sum, mut count) = (vec![0.0; n], vec![0usize; n]);
    for (x, &c) in s.position.iter().zip(&s.class) {
        sum[c as usize] += x.y;
        count[c as usize] += 1;
    }
    sum.iter().zip(&count).map(|(s, &c)| s / c.max(1) as f64).collect()
}

fn truncate(path: &Path, len: u64) -> Result<()> {
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .with_context(|| format!("cannot resume: {} is missing", path.display()))?;
    f.set_len(len)?;
    Ok(())
}

fn append(path: &Path, header: &str, text: &str) -> Result<()> {
    let new = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    if new {
        f.write_all(header.as_bytes())?;
    }
    f.write_all(text.as_bytes())?;
    f.sync_data()?;
    Ok(())
}

/// The per-class statistics row (and, at output times, the snapshot and profile).
fn write_outputs<F: FluidSolver>(
    out: &Path,
    coupler: &Coupler<F>,
    plan: &Schedule,
    names: &[String],
    initial: &[f64],
    case: &Case,
    force_all: bool,
) -> Result<()> {
    let e = coupler.exchange();
    let time = coupler.world.time();
    let phase = 360.0 * (time / case.flow.as_ref().map_or(1.0, |f| f.period)).fract();
    if force_all || e.is_multiple_of(plan.series_every) {
        let stats = ClassStatistics::of(&coupler.world, names.len(), case.domain.length * case.domain.width);
        let shear = coupler.profile().bed_shear.map(|tau| tau * case.fluid.density);
        let row = series_row((time, phase, e), coupler.world.kinetic_energy(), &stats, initial, shear);
        append(
            &out.join("series.csv"),
            &series_header(names, stats.asleep.is_some()),
            &row,
        )?;
    }
    if force_all || e.is_multiple_of(plan.output_every) {
        snapshots::write(&out.join("snapshots").join(format!("{e:08}.bin")), &coupler.world)?;
        write_profile_rows(out, coupler, time, phase)?;
    }
    Ok(())
}

/// Per class, what series.csv records of the bed: the mean centre height (m), the volume
/// transport rate per unit plan area `area` (m²/s, A₃ d³ u summed over the grains), and the
/// mean speed of the top layer (m/s; grains whose centre lies within the largest diameter of
/// the highest).
struct ClassStatistics {
    height: Vec<f64>,
    transport: Vec<f64>,
    top_speed: Vec<f64>,
    /// The share of the grains asleep, where sleeping is on (`[sleep]`).
    asleep: Option<f64>,
}

impl ClassStatistics {
    fn of(world: &World, n: usize, area: f64) -> Self {
        let s = world.state();
        let k = world.class_constants();
        let (mut height, mut count, mut transport) = (vec![0.0; n], vec![0usize; n], vec![0.0; n]);
        for ((x, v), &c) in s.position.iter().zip(&s.velocity).zip(&s.class) {
            let c = c as usize;
            height[c] += x.y;
            count[c] += 1;
            transport[c] += dem::particles::A3 * (2.0 * k[c].radius).powi(3) * v.x / area;
        }
        let d3 = k.iter().map(|c| 2.0 * c.radius).fold(0.0, f64::max);
        let top = s.position.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
        let (mut speed, mut in_top) = (vec![0.0; n], vec![0usize; n]);
        for ((x, v), &c) in s.position.iter().zip(&s.velocity).zip(&s.class) {
            if x.y > top - d3 {
                speed[c as usize] += v.norm();
                in_top[c as usize] += 1;
            }
        }
        ClassStatistics {
            height: height.iter().zip(&count).map(|(h, &c)| h / c.max(1) as f64).collect(),
            transport,
            top_speed: speed.iter().zip(&in_top).map(|(v, &c)| v / c.max(1) as f64).collect(),
            asleep: (!world.sleep_state().asleep.is_empty())
                .then(|| world.sleep_state().sleepers() as f64 / s.len().max(1) as f64),
        }
    }
}

/// series.csv's header for the classes `names`, with the share of grains asleep last where
/// `sleeping`.
fn series_header(names: &[String], sleeping: bool) -> String {
    let mut header = String::from("time_s,phase_deg,exchange,kinetic_energy_J");
    for name in names {
        let _ = write!(header, ",height_{name}_m,rise_{name}_m,transport_{name}_m2_s");
    }
    header.push_str(",bed_shear_Pa");
    for name in names {
        let _ = write!(header, ",top_speed_{name}_m_s");
    }
    if sleeping {
        header.push_str(",asleep_fraction");
    }
    header.push('\n');
    header
}

/// One row of series.csv at (time s, phase °, exchange): the kinetic energy (J), each
/// class's height, rise from `initial` (m) and transport, the bed shear (Pa; nan where the
/// fluid reports none), each class's top-layer speed and, where sleeping is on, the share of
/// grains asleep.
fn series_row(
    (time, phase, e): (f64, f64, u64),
    kinetic: f64,
    stats: &ClassStatistics,
    initial: &[f64],
    bed_shear: Option<f64>,
) -> String {
    let mut row = format!("{time:.9},{phase:.3},{e},{kinetic:.9e}");
    for ((h, h0), q) in stats.height.iter().zip(initial).zip(&stats.transport) {
        let _ = write!(row, ",{h:.9e},{:.9e},{q:.9e}", h - h0);
    }
    match bed_shear {
        Some(tau) => {
            let _ = write!(row, ",{tau:.9e}");
        }
        None => row.push_str(",nan"),
    }
    for v in &stats.top_speed {
        let _ = write!(row, ",{v:.9e}");
    }
    if let Some(a) = stats.asleep {
        let _ = write!(row, ",{a:.6}");
    }
    row.push('\n');
    row
}

/// The fluid's profile rows (fluid.csv) and, in a two-way run, its cells' fluid fraction.
fn write_profile_rows<F: FluidSolver>(out: &Path, coupler: &Coupler<F>, time: f64, phase: f64) -> Result<()> {
    let p = coupler.profile();
    let mut rows = String::new();
    for (i, y) in p.centres.iter().enumerate() {
        let _ = writeln!(rows, "{time:.9},{phase:.3},{i},{y:.6e},{:.9e},{:.9e}", p.u[i], p.k[i]);
    }
    append(
        &out.join("fluid.csv"),
        "time_s,phase_deg,cell,y_above_bottom_m,u_m_s,k_m2_s2\n",
        &rows,
    )?;
    let alpha = coupler.fluid_fraction();
    if !alpha.is_empty() {
        let mut rows = String::new();
        for (i, y) in p.centres.iter().enumerate() {
            let _ = writeln!(rows, "{time:.9},{phase:.3},{i},{y:.6e},{:.9e}", alpha[i]);
        }
        append(
            &out.join(FLUID_FRACTION_CSV),
            "time_s,phase_deg,cell,y_above_bottom_m,fluid_fraction\n",
            &rows,
        )?;
    }
    Ok(())
}

/// What a checkpoint keeps besides the grains and the column.
struct StoredRun<'a> {
    print: &'a str,
    bottom: f64,
    surface: f64,
    output_seconds: f64,
    initial_heights: &'a [f64],
    budget: &'a ForceBudget,
}

fn save_checkpoint<F: FluidSolver + Checkpointed>(
    path: &Path,
    coupler: &Coupler<F>,
    case: &Case,
    out: &Path,
    run: &StoredRun,
) -> Result<()> {
    let (print, bottom, output_seconds) = (run.print, run.bottom, run.output_seconds);
    let world = &coupler.world;
    let names = world.classes().iter().map(|c| c.name.clone()).collect();
    let size = |f: &str| std::fs::metadata(out.join(f)).map(|m| m.len()).unwrap_or(0);
    let t = coupler.times;
    let c = RunCheckpoint {
        format: FORMAT.into(),
        version: VERSION,
        fingerprint: print.into(),
        exchange: coupler.exchange(),
        bottom,
        dem: Checkpoint::new(case.name(), print, names, &world.snapshot()),
        column: coupler.fluid.stored(),
        series_bytes: size("series.csv"),
        fluid_bytes: size("fluid.csv"),
        fraction_bytes: size(FLUID_FRACTION_CSV),
        stage_seconds: StageSeconds {
            dem: t.dem,
            fluid: t.fluid,
            exchange: t.exchange,
            output: output_seconds,
        },
        initial_heights: run.initial_heights.to_vec(),
        budget: run.budget.into(),
        eddies: coupler.eddies().map(|e| StoredEddies {
            number: e.numbers().to_vec(),
            ends: e.ends().to_vec(),
        }),
        peak_overlap: coupler.peak_overlap,
        surface: run.surface,
    };
    write_atomically(path, &serde_json::to_vec(&c)?)
}

#[cfg(test)]
mod tests {
    //! The bed surface that places the column, on constructed beds whose answer is known to
    //! round-off (1e-12 m: sums of a few dozen heights of order 1e-2 m); and series.csv's
    //! header and row on constructed statistics, exact text.

    use super::*;

    /// Two classes: the row holds each class's height, rise and transport in the header's
    /// order, the bed shear or nan, and the top-layer speeds.
    #[test]
    fn a_series_row_follows_its_header() {
        let names = ["small".to_string(), "large".to_string()];
        let header = series_header(&names, false);
        assert_eq!(
            header,
            "time_s,phase_deg,exchange,kinetic_energy_J,height_small_m,rise_small_m,transport_small_m2_s,\
             height_large_m,rise_large_m,transport_large_m2_s,bed_shear_Pa,top_speed_small_m_s,top_speed_large_m_s\n"
        );
        let stats = ClassStatistics {
            height: vec![0.02, 0.03],
            transport: vec![1e-5, 2e-5],
            top_speed: vec![0.5, 0.25],
            asleep: None,
        };
        let row = series_row((0.125, 9.0, 50), 1e-3, &stats, &[0.01, 0.04], Some(8.0));
        assert_eq!(
            row,
            "0.125000000,9.000,50,1.000000000e-3,2.000000000e-2,1.000000000e-2,1.000000000e-5,\
             3.000000000e-2,-1.000000000e-2,2.000000000e-5,8.000000000e0,5.000000000e-1,2.500000000e-1\n"
        );
        assert_eq!(header.split(',').count(), row.split(',').count());
        let row = series_row((0.125, 9.0, 50), 1e-3, &stats, &[0.01, 0.04], None);
        assert!(row.contains(",nan,"), "{row}");
        let sleeping = ClassStatistics {
            asleep: Some(0.25),
            ..stats
        };
        let row = series_row((0.125, 9.0, 50), 1e-3, &sleeping, &[0.01, 0.04], None);
        assert!(row.ends_with(",0.250000\n"), "{row}");
        let header = series_header(&names, true);
        assert!(header.ends_with(",asleep_fraction\n"), "{header}");
        assert_eq!(header.split(',').count(), row.split(',').count());
    }

    /// A flat top layer: one grain at height `top` in the middle of each of nx × nz squares
    /// of side `side`, over a buried layer 5 mm lower.
    fn layered(nx: usize, nz: usize, side: f64, top: f64) -> Vec<Vec3> {
        let mut grains = Vec::new();
        for i in 0..nx {
            for k in 0..nz {
                let (x, z) = ((i as f64 + 0.5) * side, (k as f64 + 0.5) * side);
                grains.push(Vec3::new(x, top, z));
                grains.push(Vec3::new(x, top - 5e-3, z));
            }
        }
        grains
    }

    /// The two anchorings of the paper's first grid point, d/4 below the surface grains: the
    /// first cell centre there puts the column's bottom a further first centre lower; the wall
    /// there puts the bottom itself d/4 below, with the log layer from z₀ = k_s/30 (C_s = E/30)
    /// to the first centre. Exact to round-off (1e-15 m).
    #[test]
    fn the_anchoring_places_the_first_centre_or_the_wall_at_d_over_4() {
        let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
        let anchored = |value: &str| {
            let text = quick.replacen(
                "mode = \"one-way\"",
                &format!("mode = \"one-way\"\nanchor = \"{value}\""),
                1,
            );
            Case::parse(&text).unwrap()
        };
        let (centre, wall) = (anchored("first-centre"), anchored("wall"));
        let (surface, first_centre) = (0.02, 5.1e-3);
        let d4 = 0.25 * centre.reference_diameter();
        assert!((bottom_below(&centre, surface, first_centre) - (surface - d4 - first_centre)).abs() < 1e-15);
        assert!((bottom_below(&wall, surface, first_centre) - (surface - d4)).abs() < 1e-15);
        assert_eq!(near_bed(&centre), NearBed::Still);
        let NearBed::LogLayer { z0 } = near_bed(&wall) else {
            panic!("the wall anchoring gives the log layer");
        };
        assert!((z0 - wall.mean_diameter() / 30.0).abs() < 1e-15, "{z0}");
    }

    /// The spin-up grows a steady current to its equilibrium before the grains start: after
    /// 30 s alone the column's wall shear balances its mean pressure gradient over its height
    /// (G H = τ_b/ρ, the steady momentum balance, to 1e-3), its clock is back at zero, and a
    /// column not spun up is still far from it (its plug start).
    #[test]
    fn a_spun_up_current_is_steady_when_the_grains_start() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/uniform-dm-steady.toml"
        ))
        .unwrap();
        let case = Case::parse(&text).unwrap();
        let flow = case.flow.clone().unwrap();
        let balance = |column: &column::Column| {
            let height = *column.grid().faces.last().unwrap();
            column.state().gradient * height / column.wall_shear() - 1.0
        };
        let mut column = crate::run::flow::build_column(&case, &flow);
        spin_up(&mut column, flow.spin_up, 2.5e-3);
        assert_eq!(column.time(), 0.0);
        assert!(balance(&column).abs() < 1e-3, "{}", balance(&column));
        let mut fresh = crate::run::flow::build_column(&case, &flow);
        spin_up(&mut fresh, 0.25, 2.5e-3);
        assert!(balance(&fresh).abs() > 0.1, "{}", balance(&fresh));
    }

    /// Regression: a stop's time was printed to the microsecond, so a stop at t = 0.0363125 s
    /// (a step of 6.25e-5 s) read 0.036312, a step off overlap-history.csv's last row.
    #[test]
    fn a_stop_time_names_its_step() {
        assert_eq!(step_time(0.0363125), "0.0363125");
        assert_eq!(step_time(580.0 * 6.25e-5), "0.03625");
        assert_eq!(step_time(3.9164), "3.9164");
        assert_eq!(step_time(2.0), "2");
    }

    #[test]
    fn a_flat_surface_is_its_top_layer() {
        let bed = layered(6, 4, 0.01, 0.03);
        assert!((surface_elevation(&bed, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
    }

    /// Regression: the surface grains were those within d_m of the single highest centre,
    /// so one grain resting on the bed lifted the column by most of a diameter. Now it lifts
    /// the surface by its height above the layer over the number of squares (24 here).
    #[test]
    fn one_protruding_grain_moves_the_surface_by_its_share() {
        let mut bed = layered(6, 4, 0.01, 0.03);
        bed.push(Vec3::new(0.025, 0.03 + 0.012, 0.015));
        let surface = surface_elevation(&bed, 0.06, 0.04, 0.01);
        assert!((surface - (0.03 + 0.012 / 24.0)).abs() < 1e-12, "{surface}");
    }

    /// Grains whose x lies past the periodic length count in the square they wrap into; a
    /// square with no grain is left out of the mean rather than counted as zero.
    #[test]
    fn wrapped_grains_count_and_empty_squares_do_not() {
        let mut bed = layered(6, 4, 0.01, 0.03);
        bed.retain(|p| !(p.x < 0.01 && p.z < 0.01));
        bed.push(Vec3::new(0.065, 0.03, 0.005));
        assert!((surface_elevation(&bed, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
        let sparse = vec![Vec3::new(0.005, 0.02, 0.005), Vec3::new(0.055, 0.04, 0.035)];
        assert!((surface_elevation(&sparse, 0.06, 0.04, 0.01) - 0.03).abs() < 1e-12);
    }
}
