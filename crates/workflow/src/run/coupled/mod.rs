//! Coupled runs: `sheetflow run` on a case with both a bed ([[classes]]) and a flow
//! ([flow]) steps the DEM and the fluid column alternately (coupling crate), writes particle
//! snapshots, fluid profiles and per-class statistics, checkpoints atomically, and resumes
//! from the last checkpoint (`sheetflow run --resume DIR`) bit for bit.
//!
//! A run is one value, [`CoupledRun`], that owns its state from start to end: it starts from
//! its [`restart::Origin`] (fresh, or its checkpoint), steps one exchange at a time with the
//! outputs, budget samples and checkpoint each is due, and ends in its summary. Its pieces:
//! [`anchor`] (where the column meets the bed), [`fluid`] (the coupler's settings and
//! OpenFOAM), [`restart`] (the checkpoint), [`series`] (the rows written as it goes) and
//! [`stop`] (how a stop is told).
//!
//! The output folder holds `case.toml` (the case as run), `bed.json` (the settled bed),
//! `snapshots/NNNNNN.bin` (one per output interval, see [`crate::run::snapshots`]),
//! `fluid.csv` (the column's profile per output), `series.csv` (per-class statistics per
//! series interval), `checkpoint.json` and, at the end, `summary.json` with the wall time of
//! each stage.

pub mod anchor;
pub mod fluid;
pub mod lammps;
pub mod restart;
pub mod series;
pub mod stop;

use self::fluid::Checkpointed;
use self::restart::{Origin, RunCheckpoint, StoredEddies, FORMAT, VERSION};
use self::series::{class_heights, ClassStatistics};
use crate::case::{Case, CouplingMode, FlowSpec, FluidName};
use crate::files::{fingerprint, write_atomically};
use crate::progress::Progress;
use crate::run::checkpoint::Checkpoint;
use crate::run::force_budget;
use crate::run::overlap;
use crate::run::run_dir::{write_summary, CoupledSummary, LammpsSeconds, StageSeconds};
use crate::run::schedule::{schedule, Schedule};
use crate::run::snapshots;
use anyhow::{Context, Result};
use column::Eddies;
use coupling::coupler::{BuiltinFluid, Coupler, CouplingError, FluidSolver, StageTimes};
use coupling::trace::Trace;
use dem::{ForceBudget, StepError};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use self::anchor::{column_bottom, surface_elevation};
pub use self::restart::stored_bottom;
pub use self::series::FLUID_FRACTION_CSV;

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
    let Some(followed) = overlap_stop(&stopped) else {
        return Err(stopped);
    };
    if case.coupling.fluid != FluidName::Builtin {
        return Err(stopped);
    }
    progress.note(&format!(
        "the run stopped on an overlap; replaying it from {} to record the contact's history",
        out.join("checkpoint.json").display()
    ));
    match run_from(case, case_text, flow, out, Start::Replay(followed), progress) {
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
    /// From the last checkpoint, following these grains: those of a contact that stopped the
    /// run and those around it.
    Replay(Vec<usize>),
}

/// The grains to follow in a replay, where an overlap is why `e` stopped the run.
fn overlap_stop(e: &anyhow::Error) -> Option<Vec<usize>> {
    let watch = e.downcast_ref::<overlap::Stopped>()?.watch.clone();
    match e.downcast_ref::<CouplingError>() {
        Some(CouplingError::Dem(StepError::Overlap { .. })) => Some(watch),
        _ => None,
    }
}

/// Runs the case from `start` to its end, on the fluid the case names.
fn run_from(
    case: &Case,
    case_text: &str,
    flow: &FlowSpec,
    out: &Path,
    start: Start,
    progress: &Progress,
) -> Result<CoupledSummary> {
    std::fs::create_dir_all(out.join("snapshots")).with_context(|| format!("cannot create {}", out.display()))?;
    let config = case.engine_config()?;
    lammps::chosen(case)?;
    let plan = schedule(case, flow, config.dt)?;
    fluid::probe(case, out)?;
    let print = run_fingerprint(case);
    let origin = match start {
        Start::Fresh => restart::fresh(case, case_text, flow, &config, plan.fluid_dt, out, progress)?,
        Start::Resume | Start::Replay(_) => restart::from_checkpoint(case, flow, &config, plan.fluid_dt, out, &print)?,
    };
    let followed = match start {
        Start::Replay(grains) => Some(grains),
        _ => None,
    };
    let run = Identity { case, out, print };
    match case.coupling.fluid {
        FluidName::Builtin => {
            let shear_at = anchor::shear_plane(case, flow, origin.surface) - origin.bottom;
            let built = |column| {
                let fluid = BuiltinFluid::new(column, case.coupling.fluid_steps, plan.interval);
                Ok(match case.coupling.mode {
                    CouplingMode::TwoWay => fluid.with_shear_at(shear_at),
                    CouplingMode::OneWay => fluid,
                })
            };
            CoupledRun::start(run, plan.clone(), origin, built, followed)?.run_to_end(progress)
        }
        FluidName::Openfoam => {
            let started = |column: column::Column| fluid::start_openfoam(case, &plan, &column, out);
            CoupledRun::start(run, plan.clone(), origin, started, followed)?.run_to_end(progress)
        }
    }
}

/// The fingerprint a run's checkpoint must match: the case's, its name and post-processing
/// choices aside (neither changes the run), and a recorded free stream's rows (a file edited
/// between a checkpoint and its resume is another run).
fn run_fingerprint(case: &Case) -> String {
    let mut unnamed = case.clone();
    unnamed.name = None;
    unnamed.post = Default::default();
    match case.flow.as_ref().and_then(|f| f.record.as_ref()) {
        Some(record) => fingerprint(&(&unnamed, record.rows())),
        None => fingerprint(&unnamed),
    }
}

/// Which run a [`CoupledRun`] is: its case, its folder and the fingerprint its checkpoint
/// carries.
struct Identity<'a> {
    case: &'a Case,
    out: &'a Path,
    print: String,
}

/// What is due after an exchange: a series row (with a force-budget sample), a snapshot with
/// the fluid's profile, a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Due {
    series: bool,
    snapshot: bool,
    checkpoint: bool,
}

impl Due {
    /// Everything: a fresh run's outputs at t = 0, whose checkpoint lets a run that stops
    /// before its first regular one be replayed.
    const ALL: Due = Due {
        series: true,
        snapshot: true,
        checkpoint: true,
    };

    /// What `plan` has due after exchange `e`.
    fn after(plan: &Schedule, e: u64) -> Due {
        Due {
            series: e.is_multiple_of(plan.series_every),
            snapshot: e.is_multiple_of(plan.output_every),
            checkpoint: e.is_multiple_of(plan.checkpoint_every) || e == plan.exchanges,
        }
    }
}

/// A coupled run from its start to its end: the coupler (the grains and the fluid) and all
/// that the run keeps beside it to write its outputs, checkpoints and summary.
struct CoupledRun<'a, F: FluidSolver + Checkpointed> {
    run: Identity<'a>,
    plan: Schedule,
    coupler: Coupler<F>,
    /// The column's bottom in the DEM's y, m, and the settled surface that placed it, m.
    bottom: f64,
    surface: f64,
    /// The column's cells.
    cells: usize,
    /// The classes' names and their mean centre heights at the start, m.
    names: Vec<String>,
    initial_heights: Vec<f64>,
    /// The wall time spent writing outputs so far, s.
    output_seconds: f64,
    /// The force budget's sums so far.
    force_budget: ForceBudget,
    /// The exchange a resumed run went on from; none for a fresh one.
    resumed_from: Option<u64>,
    /// What the LAMMPS engine's bridge cost, once its processes have ended.
    lammps_seconds: Option<LammpsSeconds>,
}

impl<'a, F: FluidSolver + Checkpointed> CoupledRun<'a, F> {
    /// The run `run` on `plan` from `origin`: the fluid made from its column by `fluid`, the
    /// coupler built on the grains and restored to what the origin stored (the largest
    /// overlap, the eddies, the stage times), the `followed` grains of a replay traced.
    fn start(
        run: Identity<'a>,
        plan: Schedule,
        origin: Origin,
        fluid: impl FnOnce(column::Column) -> Result<F>,
        followed: Option<Vec<usize>>,
    ) -> Result<Self> {
        let Origin {
            mut world,
            column,
            bottom,
            surface,
            exchange,
            stage_seconds,
            initial_heights,
            force_budget,
            eddies,
            peak_overlap,
            resumed,
        } = origin;
        world.set_sleep(run.case.sleep(surface));
        let settings = fluid::settings(run.case, &plan, &column, bottom);
        let cells = column.grid().len();
        let mut coupler = Coupler::new(world, fluid(column)?, settings, exchange);
        coupler.peak_overlap = peak_overlap;
        coupler.trace = followed.map(Trace::new);
        coupler.times = StageTimes {
            dem: stage_seconds.dem,
            fluid: stage_seconds.fluid,
            exchange: stage_seconds.exchange,
        };
        let mut this = CoupledRun {
            names: coupler.world.classes().iter().map(|c| c.name.clone()).collect(),
            run,
            plan,
            coupler,
            bottom,
            surface,
            cells,
            initial_heights,
            output_seconds: stage_seconds.output,
            force_budget,
            resumed_from: resumed.then_some(exchange),
            lammps_seconds: None,
        };
        if let Some(stored) = eddies {
            this.restore_eddies(stored)?;
        }
        if lammps::chosen(this.run.case)? {
            lammps::start(&mut this.coupler, this.run.case, &this.plan, this.run.out)?;
        }
        Ok(this)
    }

    /// Puts a resumed run's stored eddies back, where the fluctuation is on.
    fn restore_eddies(&mut self, stored: StoredEddies) -> Result<()> {
        let Some(fluctuation) = self.coupler.settings().fluctuation.as_ref() else {
            return Ok(());
        };
        let grains = self.coupler.world.state().position.len();
        let restored = Eddies::restore(fluctuation, stored.number, stored.ends)
            .filter(|e| e.numbers().len() == grains)
            .with_context(|| {
                format!(
                    "{}: its eddies are not one per grain: start the run again without --resume",
                    self.checkpoint_path().display()
                )
            })?;
        self.coupler.restore_eddies(restored);
        Ok(())
    }

    /// Runs to the end: a fresh run's outputs at t = 0, every exchange with what it has due,
    /// the fluid's end and the summary, written to summary.json.
    fn run_to_end(mut self, progress: &Progress) -> Result<CoupledSummary> {
        if self.resumed_from.is_none() {
            self.record(Due::ALL)?;
        }
        self.exchanges(progress)?;
        self.coupler.fluid.finish()?;
        self.lammps_seconds = self.coupler.lammps.as_ref().map(|bed| {
            let s = bed.seconds;
            LammpsSeconds {
                processes: bed.processes(),
                orchestrator: s.orchestrator,
                callbacks: s.callbacks,
                waiting: s.waiting,
                bridge_fraction: (s.orchestrator + s.callbacks) / self.coupler.times.dem.max(1e-12),
            }
        });
        self.coupler.finish_lammps()?;
        let summary = self.summary();
        write_summary(self.run.out, &summary)?;
        Ok(summary)
    }

    /// The exchanges to the end of the schedule, each followed by what it has due, with the
    /// progress shown; a failing exchange stops the run with its error ([`stop::stopped`]).
    fn exchanges(&mut self, progress: &Progress) -> Result<()> {
        let total = self.plan.exchanges as f64 * self.plan.interval;
        let bar = progress.bar(
            &format!("coupled run, {} grains", self.coupler.world.state().len()),
            total,
        );
        let started = Instant::now();
        let first_step = self.coupler.world.steps();
        while self.coupler.exchange() < self.plan.exchanges {
            self.step()?;
            let e = self.coupler.exchange();
            let steps = self.coupler.world.steps() - first_step;
            let rate = steps as f64 / started.elapsed().as_secs_f64().max(1e-9);
            bar.update(self.coupler.world.time(), &format!("{rate:.0} steps/s"));
            if e.is_multiple_of(self.plan.output_every) && !stop::progress_is_terminal() {
                bar.line(&format!(
                    "t = {:.4} s: exchange {e} of {}, {rate:.0} DEM steps/s",
                    self.coupler.world.time(),
                    self.plan.exchanges
                ));
            }
        }
        bar.finish("coupled run done");
        Ok(())
    }

    /// One exchange and what it has due.
    fn step(&mut self) -> Result<()> {
        if let Err(e) = self.coupler.exchange_step() {
            let path = self.checkpoint_path();
            return Err(stop::stopped(self.run.case, self.run.out, &mut self.coupler, &path, e));
        }
        self.record(Due::after(&self.plan, self.coupler.exchange()))
    }

    /// Writes what `due` asks at the current exchange: the series row and a budget sample,
    /// the snapshot and the fluid's profile, then the checkpoint.
    fn record(&mut self, due: Due) -> Result<()> {
        let t = Instant::now();
        let (case, out) = (self.run.case, self.run.out);
        let time = self.coupler.world.time();
        let phase = 360.0 * (time / case.flow.as_ref().map_or(1.0, |f| f.period)).fract();
        if due.series {
            self.series_row(time, phase)?;
        }
        if due.snapshot {
            let e = self.coupler.exchange();
            snapshots::write(&out.join("snapshots").join(format!("{e:08}.bin")), &self.coupler.world)?;
            series::write_profile_rows(out, &self.coupler, time, phase)?;
        }
        if due.series && self.coupler.lammps.is_none() {
            self.coupler.sample_budget(&mut self.force_budget);
        }
        self.output_seconds += t.elapsed().as_secs_f64();
        if due.checkpoint {
            self.checkpoint()?;
        }
        Ok(())
    }

    /// Appends the current row of series.csv at simulated time `time` (s) and phase `phase`
    /// (degrees).
    fn series_row(&self, time: f64, phase: f64) -> Result<()> {
        let case = self.run.case;
        let world = &self.coupler.world;
        let stats = ClassStatistics::of(world, self.names.len(), case.domain.length * case.domain.width);
        let shear = self.coupler.profile().bed_shear.map(|tau| tau * case.fluid.density);
        let e = self.coupler.exchange();
        let row = series::series_row(
            (time, phase, e),
            world.kinetic_energy(),
            &stats,
            &self.initial_heights,
            shear,
        );
        series::append(
            &self.run.out.join("series.csv"),
            &series::series_header(&self.names, stats.asleep.is_some()),
            &row,
        )
    }

    /// The run's checkpoint file.
    fn checkpoint_path(&self) -> PathBuf {
        self.run.out.join("checkpoint.json")
    }

    /// The wall time per stage so far, s.
    fn stage_seconds(&self) -> StageSeconds {
        let t = self.coupler.times;
        StageSeconds {
            dem: t.dem,
            fluid: t.fluid,
            exchange: t.exchange,
            output: self.output_seconds,
        }
    }

    /// Saves the run's checkpoint, atomically: the grains, the column, the eddies, the wall
    /// time so far and the length of each output file.
    fn checkpoint(&mut self) -> Result<()> {
        let restart = self.coupler.lammps_restart()?;
        let (case, out, world) = (self.run.case, self.run.out, &self.coupler.world);
        let size = |f: &str| std::fs::metadata(out.join(f)).map(|m| m.len()).unwrap_or(0);
        let c = RunCheckpoint {
            format: FORMAT.into(),
            version: VERSION,
            fingerprint: self.run.print.clone(),
            exchange: self.coupler.exchange(),
            bottom: self.bottom,
            dem: Checkpoint::new(case.name(), &self.run.print, self.names.clone(), &world.snapshot()),
            column: self.coupler.fluid.stored(),
            series_bytes: size("series.csv"),
            fluid_bytes: size("fluid.csv"),
            fraction_bytes: size(FLUID_FRACTION_CSV),
            stage_seconds: self.stage_seconds(),
            initial_heights: self.initial_heights.clone(),
            budget: (&self.force_budget).into(),
            eddies: self.coupler.eddies().map(|e| StoredEddies {
                number: e.numbers().to_vec(),
                ends: e.ends().to_vec(),
            }),
            peak_overlap: self.coupler.peak_overlap,
            surface: self.surface,
        };
        write_atomically(&self.checkpoint_path(), &serde_json::to_vec(&c)?)?;
        if restart.is_some() {
            lammps::prune(out, world.steps());
        }
        Ok(())
    }

    /// The finished run's summary.
    fn summary(&self) -> CoupledSummary {
        let (case, coupler) = (self.run.case, &self.coupler);
        let stages = self.stage_seconds();
        let wall = stages.dem + stages.fluid + stages.exchange + stages.output;
        let particles = coupler.world.state().len();
        let now = class_heights(&coupler.world);
        let radii: Vec<f64> = coupler.world.class_constants().iter().map(|k| k.radius).collect();
        CoupledSummary {
            case: case.name().into(),
            out: self.run.out.to_path_buf(),
            particles,
            mode: format!("{:?}", case.coupling.mode),
            fluid: format!("{:?}", case.coupling.fluid),
            cells: self.cells,
            column_bottom: self.bottom,
            time: coupler.world.time(),
            resumed_from_exchange: self.resumed_from,
            stage_seconds: stages,
            non_dem_fraction: (wall - stages.dem) / wall.max(1e-12),
            ns_per_particle_step: stages.dem * 1e9 / (coupler.world.steps().max(1) as f64 * particles as f64),
            classes: self
                .names
                .iter()
                .zip(now.iter().zip(&self.initial_heights))
                .map(|(n, (h, h0))| (n.clone(), *h, h - h0))
                .collect(),
            last_momentum_exchange: (case.coupling.mode == CouplingMode::TwoWay)
                .then_some((coupler.last_impulse, coupler.last_handed_momentum)),
            max_overlap_fraction: coupler.world.max_overlap(),
            peak_overlap_fraction: coupler.peak_overlap,
            fluid_terms_missing: fluid::fluid_terms_missing(case),
            lammps: self.lammps_seconds,
            force_budget: force_budget::table(&self.force_budget, &self.names, &radii),
            schedule: self.plan.clone(),
        }
    }
}
