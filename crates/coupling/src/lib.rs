//! The coupling between the DEM engine and a fluid solver. Today it holds the OpenFOAM
//! adapter: it writes the built-in column's problem as an OpenFOAM case, runs the stock
//! solvers as separate processes and reads their fields back, so that the built-in column can
//! be cross-checked against OpenFOAM and, later, replaced by it in a coupled run.

pub mod coupler;
pub mod crosscheck;
pub mod exchange;
pub mod files;
pub mod hook;
pub mod openfoam;
pub mod protocol;
pub mod trace;
pub mod verification;
