//! Particle classes (size, density, material) and the particle state, kept as a structure of
//! flat arrays: one array per quantity, indexed by particle.

use crate::Vec3;
use std::f64::consts::PI;

/// Sphere shape factors of the paper's eq. (1): projected area A₂ d² and volume A₃ d³.
pub const A2: f64 = PI / 4.0;
/// Volume shape factor of a sphere, A₃ = π/6 (eq. 1).
pub const A3: f64 = PI / 6.0;

/// The elastic constants of a material: Young's modulus E (Pa) and Poisson's ratio ν.
/// A rigid wall has `youngs_modulus = f64::INFINITY`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus E in Pa (the paper's "modulus of longitudinal elasticity").
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (dimensionless).
    pub poisson_ratio: f64,
}

impl Material {
    /// The plane-strain compliance (1 − ν²)/E in 1/Pa; zero for a rigid material.
    pub fn compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus
    }

    /// The shear modulus G = E / (2 (1 + ν)) in Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// The shear compliance (2 − ν)/G of Mindlin's tangential stiffness, in 1/Pa.
    pub fn shear_compliance(&self) -> f64 {
        (2.0 - self.poisson_ratio) / self.shear_modulus()
    }
}

/// One size class of grains: every particle of a class has the same diameter, density and
/// material, so that the pair constants are computed once per pair of classes.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleClass {
    /// A short name used in reports ("small", "middle", "large").
    pub name: String,
    /// Diameter d in m.
    pub diameter: f64,
    /// Grain density σ in kg/m³.
    pub density: f64,
    /// Elastic constants of the grain material.
    pub material: Material,
    /// Whether the grains may rotate. A class with rotation locked has an infinite moment of
    /// inertia; the engine uses it to model a rigid sliding block in its incline test.
    pub rotates: bool,
}

/// Constants derived once from a class and the fluid, used in the time loop. The loops over
/// particles in lanes gather them by their place in the record ([`ClassConstants::NUMBERS`]
/// numbers per class).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct ClassConstants {
    /// Radius d/2 in m.
    pub radius: f64,
    /// Inertial mass of translation, (σ + C_M ρ) A₃ d³ in kg (eq. 1, with added mass).
    pub mass: f64,
    /// 1 / mass in 1/kg.
    pub inv_mass: f64,
    /// Grain mass σ A₃ d³ in kg (no added mass), used for the moment of inertia.
    pub grain_mass: f64,
    /// 1 / I with I = σ A₃ d³ · d²/10, the solid sphere (eq. 2); zero when rotation is locked.
    pub inv_inertia: f64,
    /// Buoyant weight (σ − ρ) A₃ d³ |g| in N (its direction is that of gravity).
    pub buoyant_weight: f64,
    /// Drag prefactor ½ ρ A₂ d² in kg/m (multiplied by C_D |u − v| (u − v) in eq. 1).
    pub drag_factor: f64,
    /// Fluid inertia prefactor ρ (1 + C_M) A₃ d³ in kg (pressure-gradient and added-mass
    /// force of an accelerating fluid; off in the paper's case).
    pub fluid_inertia_factor: f64,
}

// The loops in lanes gather the constants by their place in the record.
const _: () = assert!(std::mem::size_of::<ClassConstants>() == 8 * ClassConstants::NUMBERS);

impl ClassConstants {
    /// The size of a record in `f64`: the stride of the gathers by class.
    pub const NUMBERS: usize = 8;

    /// The place of `radius` in the record, in `f64`.
    pub const RADIUS: usize = std::mem::offset_of!(ClassConstants, radius) / 8;

    /// The place of `inv_mass` in the record, in `f64`.
    pub const INV_MASS: usize = std::mem::offset_of!(ClassConstants, inv_mass) / 8;

    /// The place of `inv_inertia` in the record, in `f64`.
    pub const INV_INERTIA: usize = std::mem::offset_of!(ClassConstants, inv_inertia) / 8;

    /// Derives the constants of `class` in a fluid of density `rho` (kg/m³, zero when dry)
    /// and added-mass coefficient `c_m` (eq. 1), under gravity of magnitude `g` (m/s²).
    pub fn new(class: &ParticleClass, rho: f64, c_m: f64, g: f64) -> Self {
        let d = class.diameter;
        let volume = A3 * d * d * d;
        let grain_mass = class.density * volume;
        let mass = (class.density + c_m * rho) * volume;
        let inertia = grain_mass * d * d / 10.0;
        ClassConstants {
            radius: d / 2.0,
            mass,
            inv_mass: 1.0 / mass,
            grain_mass,
            inv_inertia: if class.rotates { 1.0 / inertia } else { 0.0 },
            buoyant_weight: (class.density - rho) * volume * g,
            drag_factor: 0.5 * rho * A2 * d * d,
            fluid_inertia_factor: rho * (1.0 + c_m) * volume,
        }
    }
}

/// The state of every particle as flat arrays (structure of arrays), indexed by particle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleState {
    /// Centre positions in m. With a periodic x the engine keeps x in [0, L).
    pub position: Vec<Vec3>,
    /// Translational velocities in m/s.
    pub velocity: Vec<Vec3>,
    /// Angular velocities in rad/s.
    pub angular_velocity: Vec<Vec3>,
    /// Class index of each particle into the world's class list.
    pub class: Vec<u16>,
}

impl ParticleState {
    /// The number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The same particles numbered anew: particle k of the result is particle `order[k]` of
    /// this state.
    ///
    /// # Panics
    /// If `order` is not a permutation of the particles.
    pub fn renumbered(&self, order: &[usize]) -> ParticleState {
        assert_permutation(order, self.len());
        ParticleState {
            position: order.iter().map(|&p| self.position[p]).collect(),
            velocity: order.iter().map(|&p| self.velocity[p]).collect(),
            angular_velocity: order.iter().map(|&p| self.angular_velocity[p]).collect(),
            class: order.iter().map(|&p| self.class[p]).collect(),
        }
    }

    /// Appends a particle of class `class` at rest at `position`.
    pub fn push(&mut self, class: u16, position: Vec3) {
        self.push_moving(class, position, Vec3::zeros(), Vec3::zeros());
    }

    /// Appends a particle with a given velocity and angular velocity.
    pub fn push_moving(&mut self, class: u16, position: Vec3, velocity: Vec3, spin: Vec3) {
        self.position.push(position);
        self.velocity.push(velocity);
        self.angular_velocity.push(spin);
        self.class.push(class);
    }
}

/// Panics unless `order` holds each of 0..n exactly once.
fn assert_permutation(order: &[usize], n: usize) {
    let mut seen = vec![false; n];
    assert!(
        order.len() == n && order.iter().all(|&p| p < n && !std::mem::replace(&mut seen[p], true)),
        "a renumbering must list each of the {n} particles once"
    );
}
