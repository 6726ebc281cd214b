//! The built-in fluid column: the unsteady 1-D momentum equation of the oscillatory boundary
//! layer over the bed (Harada & Gotoh §3.3, model.md §5), solved by implicit finite volumes
//! on a grid stretched towards the bed. It knows nothing of particles: a coupling layer reads
//! its profile and (later) hands it momentum sources.
//!
//! Two closures: laminar (molecular viscosity only, [`Column`], verified against Stokes'
//! second problem) and the standard k–ε model with smooth or rough wall functions
//! ([`KEpsilonColumn`], verified against Dean's channel correlation and Tanaka & Thu's wave
//! friction factor).

pub mod grid;
pub mod kepsilon;
pub mod laminar;
pub mod tridiagonal;

pub use grid::Grid;
pub use kepsilon::{Drive, KEpsilonColumn, Wall};
pub use laminar::{Column, Forcing};
