//! The coupling between the DEM engine and a fluid solver: the [`coupler`] steps the grains
//! in the fluid's profile and hands the fluid the grains' drag, one exchange at a time, with
//! the built-in column or OpenFOAM as the fluid. The OpenFOAM adapter ([`openfoam`]) writes
//! the column's problem as an OpenFOAM case and runs the stock solvers as separate processes:
//! as a coupled run's fluid (through files, or a socket held by `sheetflow-hook`) and for the
//! cross-check of the built-in column against pimpleFoam ([`crosscheck`]); [`foam_fluid`] is
//! OpenFOAM as a coupled run's fluid. The engine knows
//! none of this: it sees a [`dem::FluidField`].

pub mod coupler;
pub mod crosscheck;
pub mod exchange;
pub mod files;
pub mod foam_fluid;
pub mod hook;
pub mod lammps;
pub mod openfoam;
pub mod protocol;
pub mod trace;
pub mod verification;
