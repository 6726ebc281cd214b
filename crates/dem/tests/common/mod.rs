//! The engine tests' shared set-up: the paper's grain material, its classes, and the paper's
//! Voigt law in water over a single bed wall.

#![allow(dead_code)]

use dem::{Config, ContactModel, Domain, FluidProperties, Material, ParticleClass, Vec3, VoigtStiffness, Wall};

/// Diameter of the paper's small grains, m.
pub const SMALL: f64 = 5.15e-3;
/// Diameter of the paper's large grains, m.
pub const LARGE: f64 = 15.6e-3;

/// The paper's grain and wall material (docs/physics.md: E = 5.0e5 Pa, ν = 0.3).
pub fn material() -> Material {
    Material {
        youngs_modulus: 5.0e5,
        poisson_ratio: 0.3,
    }
}

/// Rotating classes of the paper's grains (σ = 1318 kg/m³), one per (name, diameter in m).
pub fn classes(sizes: &[(&str, f64)]) -> Vec<ParticleClass> {
    sizes
        .iter()
        .map(|&(name, diameter)| ParticleClass {
            name: name.into(),
            diameter,
            density: 1318.0,
            material: material(),
            rotates: true,
        })
        .collect()
}

/// The small and large classes.
pub fn small_and_large() -> Vec<ParticleClass> {
    classes(&[("small", SMALL), ("large", LARGE)])
}

/// The paper's Voigt law (eqs. 13–15 at a reference load of 1.7e-3 N, critical damping,
/// μ = 0.4) in water, an open x with the bed wall only, gravity 9.81 m/s², and the step `dt`.
pub fn bed_wall_config(dt: f64) -> Config {
    Config {
        dt,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        domain: Domain {
            periodic_length: None,
            walls: vec![Wall::bed()],
        },
        fluid: FluidProperties::water(),
        contact: ContactModel::Voigt {
            stiffness: VoigtStiffness::Hertz {
                reference_load: 1.7e-3,
                damping_ratio: 1.0,
            },
            friction: 0.4,
            clamp_tension: false,
        },
        wall_material: material(),
        skin: 1e-3,
        safety_factor: 0.5,
        max_overlap_fraction: 0.25,
        velocity_prediction: 0.5,
        background_damping: 0.0,
        precision: dem::Precision::Double,
    }
}

/// A seeded bed of 424 grains of `classes` (400, 16 and 8 of its three) on a grid in a flume
/// of `length` × `width` (m), with a seeded random stir of ±0.1 m/s, so that grains collide
/// with each other, the walls and across the periodic boundary within a few hundred steps.
pub fn stirred_bed(classes: &[ParticleClass], length: f64, width: f64) -> dem::ParticleState {
    use rand::{Rng, SeedableRng};
    let layout = dem::bed::GridLayout {
        counts: vec![400, 16, 8],
        length,
        width,
        gap: 0.0,
        jitter: 0.3,
        seed: 7,
    };
    let mut state = dem::bed::grid_bed(classes, &layout).expect("the grid fits the flume");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for v in &mut state.velocity {
        *v = Vec3::new(
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
        );
    }
    state
}
