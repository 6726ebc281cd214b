//! The paper's model as the engine's types, one copy for the verification suite, the
//! stability map and the tests (Harada & Gotoh §3.2, docs/physics.md §1, §4): its material,
//! its Voigt law and a configuration in water. A scene that differs states its differences
//! with struct update syntax on these.

use crate::{Config, ContactModel, Domain, FluidProperties, Material, Vec3, VoigtStiffness};

/// The paper's grains and walls: acrylic as modelled, E = 5.0e5 Pa, ν = 0.3.
pub const PAPER_MATERIAL: Material = Material {
    youngs_modulus: 5.0e5,
    poisson_ratio: 0.3,
};

/// The paper's reference load of eq. (12), N: the submerged weight (σ − ρ) A₃ d_m³ g of a
/// grain of the mean diameter d_m = 10.2 mm, σ = 1318 kg/m³, in water under g = 9.81 m/s².
pub fn paper_reference_load() -> f64 {
    let dm: f64 = 10.2e-3;
    (1318.0 - 1000.0) * crate::particles::A3 * dm.powi(3) * 9.81
}

/// The paper's Voigt law (eqs. 13–15): Hertz's stiffness at [`paper_reference_load`], the
/// dashpots at damping ratio `damping_ratio` (the paper's is 1, critical), μ = 0.4.
pub fn paper_voigt(damping_ratio: f64) -> ContactModel {
    ContactModel::Voigt {
        stiffness: VoigtStiffness::Hertz {
            reference_load: paper_reference_load(),
            damping_ratio,
        },
        friction: 0.4,
        clamp_tension: false,
    }
}

/// The paper's model in water on `domain`: its Voigt law at critical damping, its material
/// for the walls, step `dt` and gravity `gravity`, with the guards of cases/paper.toml
/// (safety factor 0.3, overlap limit 0.25 d) and a skin of 1 mm.
pub fn paper_config(dt: f64, gravity: Vec3, domain: Domain) -> Config {
    Config {
        dt,
        gravity,
        domain,
        fluid: FluidProperties::water(),
        contact: paper_voigt(1.0),
        wall_material: PAPER_MATERIAL,
        skin: 1e-3,
        safety_factor: 0.3,
        max_overlap_fraction: 0.25,
        velocity_prediction: 0.5,
        background_damping: 0.0,
        precision: crate::world::Precision::Double,
    }
}
