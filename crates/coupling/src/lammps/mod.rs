//! LAMMPS as a second DEM engine of the same case: its GRANULAR package over MPI integrates
//! the grains, domain-decomposed over as many processes as the case asks, while this program
//! stays the orchestrator of the coupled run (its fluid, exchanges and outputs).
//!
//! The bridge, and why it is this one. Each MPI process is this program itself, started by
//! the launcher (`mpirun`, or `srun` in a Slurm allocation) as `sheetflow lammps-rank`; it
//! loads LAMMPS's C library at run time ([`library`]), builds the scene the orchestrator wrote
//! ([`scene`]) and registers a Rust function as the callback of `fix external pf/callback`
//! ([`rank`]). The callback computes the fluid forces of eq. (1) on the process's own grains
//! with the same function as the built-in engine ([`dem::fluid::FluidTerms::force`], with the
//! same field, [`crate::exchange::ColumnField`], and the same eddies): one definition, no
//! second implementation in another language. Each process holds one TCP connection to the
//! orchestrator ([`wire`]), which sends it the profile of each exchange and receives its
//! grains; the orchestrator sums and merges what the processes send, which is the reduction
//! ([`bed`]). So there are two moving parts, the launcher and LAMMPS's library, and no MPI
//! code of ours: LAMMPS's Python module would add Python, mpi4py and a second definition of
//! the forces; linking the C library at build time would make every build need LAMMPS.

pub mod bed;
pub mod library;
pub mod rank;
pub mod scene;
pub mod wire;

use crate::exchange::NearBed;
use column::Fluctuation;
use dem::particles::ClassConstants;
use dem::{DragLaw, FluidProperties, Material, ParticleClass, Vec3};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A class as the processes rebuild its constants ([`ClassConstants::new`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassSetup {
    /// Diameter, m.
    pub diameter: f64,
    /// Grain density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Whether the grains rotate.
    pub rotates: bool,
}

impl ClassSetup {
    /// The class as the engine has it.
    pub fn class(&self) -> ParticleClass {
        ParticleClass {
            name: String::new(),
            diameter: self.diameter,
            density: self.density,
            material: Material {
                youngs_modulus: self.youngs_modulus,
                poisson_ratio: self.poisson_ratio,
            },
            rotates: self.rotates,
        }
    }
}

impl From<&ParticleClass> for ClassSetup {
    fn from(c: &ParticleClass) -> Self {
        ClassSetup {
            diameter: c.diameter,
            density: c.density,
            youngs_modulus: c.material.youngs_modulus,
            poisson_ratio: c.material.poisson_ratio,
            rotates: c.rotates,
        }
    }
}

/// The drag law as the processes are told it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum DragSetup {
    /// No drag.
    Off,
    /// Constant C_D.
    Constant(f64),
    /// Schiller & Naumann.
    SchillerNaumann,
    /// Di Felice.
    DiFelice,
    /// Richardson & Zaki: C_D and n.
    RichardsonZaki(f64, f64),
}

impl From<DragLaw> for DragSetup {
    fn from(d: DragLaw) -> Self {
        match d {
            DragLaw::Off => DragSetup::Off,
            DragLaw::Constant { cd } => DragSetup::Constant(cd),
            DragLaw::SchillerNaumann => DragSetup::SchillerNaumann,
            DragLaw::DiFelice => DragSetup::DiFelice,
            DragLaw::RichardsonZaki { cd, n } => DragSetup::RichardsonZaki(cd, n),
        }
    }
}

impl From<DragSetup> for DragLaw {
    fn from(d: DragSetup) -> Self {
        match d {
            DragSetup::Off => DragLaw::Off,
            DragSetup::Constant(cd) => DragLaw::Constant { cd },
            DragSetup::SchillerNaumann => DragLaw::SchillerNaumann,
            DragSetup::DiFelice => DragLaw::DiFelice,
            DragSetup::RichardsonZaki(cd, n) => DragLaw::RichardsonZaki { cd, n },
        }
    }
}

/// The fluid's properties as the processes are told them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidSetup {
    /// ρ, kg/m³.
    pub density: f64,
    /// ν, m²/s.
    pub kinematic_viscosity: f64,
    /// C_M.
    pub added_mass_coefficient: f64,
    /// The drag law.
    pub drag: DragSetup,
    /// Whether the fluid inertia force acts.
    pub inertia_force: bool,
}

impl From<FluidProperties> for FluidSetup {
    fn from(f: FluidProperties) -> Self {
        FluidSetup {
            density: f.density,
            kinematic_viscosity: f.kinematic_viscosity,
            added_mass_coefficient: f.added_mass_coefficient,
            drag: f.drag.into(),
            inertia_force: f.inertia_force,
        }
    }
}

impl From<FluidSetup> for FluidProperties {
    fn from(f: FluidSetup) -> Self {
        FluidProperties {
            density: f.density,
            kinematic_viscosity: f.kinematic_viscosity,
            added_mass_coefficient: f.added_mass_coefficient,
            drag: f.drag.into(),
            inertia_force: f.inertia_force,
        }
    }
}

/// What of the coupling the processes' grains feel the field by: the column's bottom in the
/// DEM's y (m), what a grain below the first centre feels, the Monte Carlo fluctuation (or
/// none) and its eddies' lifetime in units of k/ε.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldSettings {
    /// The column's bottom, m.
    pub bottom: f64,
    /// Below the first centre.
    pub near_bed: NearBed,
    /// The fluctuation, or none.
    pub fluctuation: Option<Fluctuation>,
    /// The eddy lifetime in units of k/ε.
    pub eddy_lifetime: f64,
}

impl FieldSettings {
    /// Still fluid below the profile's first centre, no fluctuation, the column's bottom at
    /// the bed: a fixed profile's settings, as the cross-check and the bench use.
    pub fn still() -> Self {
        FieldSettings {
            bottom: 0.0,
            near_bed: NearBed::Still,
            fluctuation: None,
            eddy_lifetime: 0.3,
        }
    }
}

/// Everything a process needs besides the scene's input: the schedule of exchanges and
/// restart files, and the constants of the fluid forces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// The folder the processes work in (the scene, the log, the restart files).
    pub folder: PathBuf,
    /// The step the run starts from.
    pub start_step: u64,
    /// The step it ends at.
    pub end_step: u64,
    /// DEM steps per exchange.
    pub steps_per_exchange: u64,
    /// The steps after which LAMMPS writes its restart file (each a checkpoint of the run).
    pub restart_steps: Vec<u64>,
    /// The steps between checkpoints: every restart step but the last is a multiple of it.
    pub restart_every: u64,
    /// Δt, s.
    pub dt: f64,
    /// The number of grains.
    pub grains: usize,
    /// The classes, by LAMMPS type − 1.
    pub classes: Vec<ClassSetup>,
    /// Gravity, m/s².
    pub gravity: [f64; 3],
    /// The fluid.
    pub fluid: FluidSetup,
    /// The column's bottom in the DEM's y, m.
    pub bottom: f64,
    /// The log layer's zero above the bottom (m) of a one-way grain below the first centre,
    /// or none for still fluid there ([`crate::exchange::NearBed`]).
    pub log_layer_z0: Option<f64>,
    /// The fluctuation's seed, or none where it is off.
    pub fluctuation_seed: Option<u64>,
    /// The eddy lifetime in units of k/ε.
    pub eddy_lifetime: f64,
}

impl Setup {
    /// The classes' constants in the fluid, as the engine derives them.
    pub fn constants(&self) -> Vec<ClassConstants> {
        let fluid: FluidProperties = self.fluid.into();
        let g = Vec3::from(self.gravity).norm();
        self.classes
            .iter()
            .map(|c| fluid.class_constants(&c.class(), g))
            .collect()
    }

    /// The name of LAMMPS's restart file of step `step`, in [`Setup::folder`].
    pub fn restart_name(step: u64) -> String {
        format!("restart.{step}")
    }
}
