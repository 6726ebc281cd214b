//! `sheetflow validate`'s library: [`fluid`] holds the built-in column against OpenFOAM (and
//! against Stokes, the steady channel and Jensen's measurements); [`report`] writes the
//! engine's and the coupling's verification suites as a table and a report. The suites
//! themselves live with what they verify (`dem::verification`, `coupling::verification`).

pub mod fluid;
pub mod lammps;
pub mod lammps_ensemble;
pub mod report;
