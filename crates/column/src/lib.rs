//! The built-in fluid column: the unsteady 1-D momentum equation of the oscillatory boundary
//! layer over the bed (Harada & Gotoh §3.3, docs/physics.md §5), solved by implicit finite volumes
//! on a grid stretched towards the bed. It knows nothing of particles: a coupling layer reads
//! its profile and (later) hands it momentum sources.
//!
//! Two closures ([`Closure`]): laminar (molecular viscosity only, verified against Stokes'
//! second problem) and the standard k–ε model with smooth or rough wall functions (verified
//! against Dean's channel correlation and Tanaka & Thu's wave friction factor).

pub mod analytic;
pub mod column;
pub mod fluctuation;
pub mod grid;
pub mod record;
pub mod tridiagonal;
pub mod wave;

pub use column::{
    BedMixing, Closure, Column, ColumnState, Constants, DragTurbulence, Drive, Forcing, MeanGradient, PeriodStats,
    Stratification, Wall,
};
pub use fluctuation::{Eddies, Fluctuation};
pub use grid::Grid;
pub use record::{Record, RecordError, Repeat};
pub use wave::Wave;
