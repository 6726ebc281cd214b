//! The fluid side of a coupled run: the coupler's settings, OpenFOAM started as the run's
//! fluid (with `sheetflow-hook` beside this program for the socket transport), what each
//! fluid keeps in a checkpoint, and the two-way terms a solver leaves out.

use super::restart::StoredColumn;
use crate::case::{Case, CouplingMode, FluidName, TransportName};
use crate::run::schedule::Schedule;
use anyhow::{bail, Context, Result};
use column::Fluctuation;
use coupling::coupler::{BuiltinFluid, Mode, Settings};
use coupling::exchange::Kernel;
use coupling::foam_fluid::{FoamFluid, Launch, Transport};
use coupling::openfoam::case::{ColumnCase, InitialState};
use coupling::openfoam::Installation;
use std::path::{Path, PathBuf};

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

/// The coupler's fixed settings for `case` on `column`, whose bottom lies at DEM elevation
/// `bottom` (m).
pub(super) fn settings(case: &Case, plan: &Schedule, column: &column::Column, bottom: f64) -> Settings {
    let area = case.domain.length * case.domain.width;
    Settings {
        mode: match case.coupling.mode {
            CouplingMode::OneWay => Mode::OneWay,
            CouplingMode::TwoWay => Mode::TwoWay,
        },
        steps_per_exchange: plan.steps_per_exchange,
        bottom,
        near_bed: super::anchor::near_bed(case),
        fluctuation: case.coupling.fluctuation.then(|| Fluctuation::new(case.coupling.seed)),
        eddy_lifetime: case.coupling.eddy_lifetime,
        density: case.fluid.density,
        cell_volume: (0..column.grid().len())
            .map(|i| column.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: case.coupling.fluid_fraction_floor,
        forcing: column.forcing().cloned(),
        return_flow: case.coupling.return_flow,
        kernel: match case.coupling.kernel {
            crate::case::KernelName::Centre => Kernel::Centre,
            crate::case::KernelName::Volume => Kernel::Volume,
        },
    }
}

/// OpenFOAM as the run's fluid: its case written from `column` into `out`/openfoam and its
/// solver started on the case's transport.
pub(super) fn start_openfoam(case: &Case, plan: &Schedule, column: &column::Column, out: &Path) -> Result<FoamFluid> {
    let foam = Installation::locate()?;
    let (u, k, epsilon) = column.fields();
    let foam_case = ColumnCase {
        grid: column.grid().clone(),
        viscosity: column.viscosity(),
        closure: column.closure(),
        constants: *column.constants(),
        forcing: column
            .forcing()
            .expect("a [flow] column is driven by its forcing")
            .clone(),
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

/// Checks, before the bed settles, that a socket-coupled OpenFOAM run's solver can run its
/// hook from `out`/openfoam; other runs need nothing.
pub(super) fn probe(case: &Case, out: &Path) -> Result<()> {
    if case.coupling.fluid == FluidName::Openfoam && case.coupling.transport == TransportName::Socket {
        let dir = out.join("openfoam");
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        Launch::probe(&std::fs::canonicalize(&dir)?, &hook_path()?)?;
    }
    Ok(())
}

/// What a fluid keeps in a checkpoint.
pub(super) trait Checkpointed {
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
