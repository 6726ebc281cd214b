//! The discrete element engine of the numerical movable bed (Harada & Gotoh, after Gotoh's
//! 3-D movable-bed model): polydisperse spheres under gravity, buoyancy, drag and added mass,
//! with the paper's Voigt contact (eqs. 4–10, constants of eqs. 13–15) or Hertz–Mindlin,
//! flat walls and a periodic streamwise direction.
//!
//! The engine knows nothing of files, fluid solvers or output formats. A caller builds a
//! [`World`] from a [`Config`], the particle [`classes`](ParticleClass) and an initial
//! [`ParticleState`], then calls [`World::step`] with anything that implements
//! [`FluidField`].
//!
//! Axes follow the paper: x streamwise (periodic), y vertical (up), z transverse.

pub mod bed;
pub mod contact;
pub mod fluid;
pub mod integrate;
pub mod lanes;
pub mod neighbour;
pub mod particles;
pub mod presets;
pub mod sleep;
pub mod stability;
pub mod stability_map;
pub mod verification;
pub mod walls;
pub mod world;

/// A vector in metres, metres per second, newtons… (SI throughout).
pub type Vec3 = nalgebra::Vector3<f64>;

pub use contact::{ContactLaw, ContactModel, HertzMindlin, OwnLoad, Voigt, VoigtStiffness};
pub use fluid::{DragLaw, FluidField, FluidProperties, QuiescentFluid};
pub use lanes::LaneSet;
pub use particles::{Material, ParticleClass, ParticleState};
pub use sleep::{Sleep, SleepState};
pub use stability::StabilityReport;
pub use walls::Wall;
pub use world::{
    ClassBudget, Config, Domain, ForceBudget, Precision, SetupError, Shaking, Snapshot, StepError, Term, Touching,
    World,
};
