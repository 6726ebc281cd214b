//! The built-in fluid column: the unsteady 1-D momentum equation of the oscillatory boundary
//! layer over the bed (Harada & Gotoh §3.3, model.md §5), solved by implicit finite volumes
//! on a grid stretched towards the bed. It knows nothing of particles: a coupling layer reads
//! its profile and (later) hands it momentum sources.
//!
//! Today the column is laminar (molecular viscosity only), verified against Stokes' second
//! problem; the k–ε closure with wall functions is the next step of its issue.

pub mod grid;
pub mod laminar;
pub mod tridiagonal;

pub use grid::Grid;
pub use laminar::{Column, Forcing};
