//! The engine's view of the fluid: a field that gives the fluid velocity (and, where the
//! fluid inertia force is switched on, the fluid acceleration) at a particle centre, and the
//! fluid forces of eq. (1) computed from it.
//!
//! The engine does not know where the field comes from (the built-in column, OpenFOAM,
//! still water): a coupling layer implements [`FluidField`].

use crate::particles::{ClassConstants, ParticleClass};
use crate::Vec3;

/// The fluid velocity (and acceleration) the particles feel.
///
/// `velocity` is the locally averaged velocity at the particle centre plus whatever
/// fluctuation the implementor adds (the paper's Monte Carlo turbulence, §3.3). `particle` is
/// the particle's index, so that an implementor can draw a reproducible fluctuation per
/// particle independent of the thread that asks.
pub trait FluidField: Sync {
    /// The fluid velocity in m/s at `position` (m) at time `time` (s).
    fn velocity(&self, particle: usize, position: &Vec3, time: f64) -> Vec3;

    /// The fluid acceleration ∂u/∂t in m/s² at `position`; only asked for when the case
    /// switches the fluid inertia force on. Still water returns zero.
    fn acceleration(&self, _particle: usize, _position: &Vec3, _time: f64) -> Vec3 {
        Vec3::zeros()
    }

    /// The local fluid fraction α at `position` (1 in clear fluid): what a hindered drag law
    /// ([`DragLaw::DiFelice`], [`DragLaw::RichardsonZaki`]) corrects the drag by. A field
    /// that does not know the grains' volume returns 1.
    fn fluid_fraction(&self, _particle: usize, _position: &Vec3, _time: f64) -> f64 {
        1.0
    }

    /// Whether the field exerts a pressure force beyond buoyancy ([`FluidField::pressure_force`]);
    /// asked once per step, so that a field without one costs nothing.
    fn has_pressure_force(&self) -> bool {
        false
    }

    /// The force in N of the fluid's pressure beyond the hydrostatic (whose part is the
    /// buoyancy of eq. 1) on the particle at `position`: −V ∇p′, e.g. the vertical pressure
    /// gradient that carries the drag of a settling suspension in a two-way column. Only
    /// asked for when [`FluidField::has_pressure_force`] says so.
    fn pressure_force(&self, _particle: usize, _position: &Vec3, _time: f64) -> Vec3 {
        Vec3::zeros()
    }
}

/// Still water (or no fluid at all): zero velocity and acceleration everywhere.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuiescentFluid;

impl FluidField for QuiescentFluid {
    fn velocity(&self, _: usize, _: &Vec3, _: f64) -> Vec3 {
        Vec3::zeros()
    }
}

/// The drag coefficient law of eq. (1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DragLaw {
    /// No drag force (a dry granular scene). Costs nothing in the time loop.
    Off,
    /// A constant drag coefficient; the paper's model uses C_D = 0.4 (docs/physics.md §2).
    Constant {
        /// The drag coefficient C_D (dimensionless).
        cd: f64,
    },
    /// Schiller & Naumann (1935): C_D = 24/Re (1 + 0.15 Re^0.687) for Re < 1000 and 0.44
    /// above, with the particle Reynolds number Re = |u − v| d / ν.
    SchillerNaumann,
    /// Di Felice (1994), as CFDEMcoupling writes it: Dallavalle's C_D = (0.63 + 4.8/√Re_p)²
    /// with Re_p = α |u − v| d / ν, times the hindrance α^(2 − χ), χ = 3.7 − 0.65
    /// exp(−(1.5 − log₁₀ Re_p)²/2), α the local fluid fraction and u the interstitial
    /// velocity (docs/physics.md §8).
    DiFelice,
    /// The constant C_D law with Richardson & Zaki's (1954) hindrance α^(3 − 2n): the factor
    /// that makes a uniform suspension of quadratic-drag grains settle at w_t αⁿ
    /// (docs/physics.md §8).
    RichardsonZaki {
        /// The drag coefficient C_D of a lone grain.
        cd: f64,
        /// Richardson & Zaki's exponent n (2.39 for the paper's grains, Re_t > 500).
        n: f64,
    },
}

impl DragLaw {
    /// The drag coefficient times the hindrance, C_D f(α), at the particle Reynolds number
    /// `re` = |u − v| d / ν of the slip and the local fluid fraction `alpha`: the drag force
    /// is ½ ρ A₂ d² C_D f(α) |u − v| (u − v). The laws without hindrance take f = 1.
    pub fn coefficient(&self, re: f64, alpha: f64) -> f64 {
        match *self {
            DragLaw::Off => 0.0,
            DragLaw::Constant { cd } => cd,
            DragLaw::SchillerNaumann => {
                if re >= 1000.0 {
                    0.44
                } else {
                    24.0 / re.max(1e-12) * (1.0 + 0.15 * re.powf(0.687))
                }
            }
            DragLaw::DiFelice => {
                let re_p = (alpha * re).max(1e-12);
                let cd = (0.63 + 4.8 / re_p.sqrt()).powi(2);
                let chi = 3.7 - 0.65 * (-0.5 * (1.5 - re_p.log10()).powi(2)).exp();
                cd * alpha.powf(2.0 - chi)
            }
            DragLaw::RichardsonZaki { cd, n } => cd * alpha.powf(3.0 - 2.0 * n),
        }
    }

    /// Whether the law corrects the drag by the local fluid fraction.
    pub fn is_hindered(&self) -> bool {
        matches!(self, DragLaw::DiFelice | DragLaw::RichardsonZaki { .. })
    }
}

/// The fluid's properties and which fluid forces act on the grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidProperties {
    /// Fluid density ρ in kg/m³ (zero for a dry scene: no buoyancy, drag or added mass).
    pub density: f64,
    /// Kinematic viscosity ν in m²/s (used by Reynolds-number dependent drag laws).
    pub kinematic_viscosity: f64,
    /// Added-mass coefficient C_M (0.5 for a sphere, eq. 1).
    pub added_mass_coefficient: f64,
    /// The drag law.
    pub drag: DragLaw,
    /// Whether the fluid inertia (pressure-gradient plus added-mass) force
    /// ρ (1 + C_M) A₃ d³ ∂u/∂t acts. Eq. (1) of the paper leaves it out (docs/physics.md §2).
    pub inertia_force: bool,
}

impl FluidProperties {
    /// Water at 20 °C as in the paper, with C_D = 0.4 and C_M = 0.5.
    pub fn water() -> Self {
        FluidProperties {
            density: 1000.0,
            kinematic_viscosity: 1.0e-6,
            added_mass_coefficient: 0.5,
            drag: DragLaw::Constant { cd: 0.4 },
            inertia_force: false,
        }
    }

    /// No fluid: a dry granular scene.
    pub fn none() -> Self {
        FluidProperties {
            density: 0.0,
            kinematic_viscosity: 1.0e-6,
            added_mass_coefficient: 0.0,
            drag: DragLaw::Off,
            inertia_force: false,
        }
    }

    /// The constants of `class` in this fluid under gravity of magnitude `g` (m/s²).
    pub fn class_constants(&self, class: &ParticleClass, g: f64) -> ClassConstants {
        ClassConstants::new(class, self.density, self.added_mass_coefficient, g)
    }

    /// Whether any force needs the fluid field at all.
    pub fn needs_field(&self) -> bool {
        self.drag != DragLaw::Off || self.inertia_force
    }

    /// The drag force in N on a particle of class constants `c` moving at `v` in fluid moving
    /// at `u` of fluid fraction `alpha`: ½ ρ A₂ d² C_D f(α) |u − v| (u − v) (eq. 1, with the
    /// law's hindrance f, 1 for the paper's).
    #[inline]
    pub fn drag_force(&self, c: &ClassConstants, u: &Vec3, v: &Vec3, alpha: f64) -> Vec3 {
        let rel = u - v;
        rel * self.drag_coefficient(c, &rel, alpha)
    }

    /// The drag coefficient β = ½ ρ A₂ d² C_D f(α) |u − v| in kg/s at relative velocity
    /// `rel` = u − v and fluid fraction `alpha`, so that the drag force is β (u − v): what a
    /// two-way coupling hands the fluid as the implicit part of its momentum sink.
    #[inline]
    pub fn drag_coefficient(&self, c: &ClassConstants, rel: &Vec3, alpha: f64) -> f64 {
        let speed = rel.norm();
        let re = speed * 2.0 * c.radius / self.kinematic_viscosity;
        c.drag_factor * self.drag.coefficient(re, alpha) * speed
    }
}

/// Which terms of eq. (1) beyond the drag a step asks of the field, read once per step: the
/// local fluid fraction (a hindered drag law) and the return flow's pressure force (a field
/// that has one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidTerms {
    /// The fluid's properties (density, drag law, C_M, inertia force).
    pub props: FluidProperties,
    /// Whether the drag law reads the local fluid fraction.
    pub hindered: bool,
    /// Whether the field has a pressure force to add.
    pub pressure: bool,
}

impl FluidTerms {
    /// The terms of `props` in the field `field`.
    pub fn new(props: FluidProperties, field: &impl FluidField) -> Self {
        FluidTerms {
            props,
            hindered: props.drag.is_hindered(),
            pressure: props.needs_field() && field.has_pressure_force(),
        }
    }

    /// The fluid forces of eq. (1) in N on particle `p` of class constants `k` at `position`
    /// (m) moving at `velocity` (m/s, the velocity the dashpots see) at time `time` (s): the
    /// drag at the local fluid fraction where the law is hindered, the fluid inertia force
    /// where it is on, and the pressure force where the field has one. The buoyant weight is
    /// not among them. The one definition both engines use: the built-in engine's force
    /// stage and each LAMMPS process's grains (`coupling::lammps`).
    #[inline(always)]
    pub fn force(
        &self,
        field: &impl FluidField,
        k: &ClassConstants,
        p: usize,
        position: &Vec3,
        velocity: &Vec3,
        time: f64,
    ) -> Vec3 {
        let u = field.velocity(p, position, time);
        let alpha = if self.hindered {
            field.fluid_fraction(p, position, time)
        } else {
            1.0
        };
        let mut f = self.props.drag_force(k, &u, velocity, alpha);
        if self.props.inertia_force {
            f += field.acceleration(p, position, time) * k.fluid_inertia_factor;
        }
        if self.pressure {
            f += field.pressure_force(p, position, time);
        }
        f
    }
}

#[cfg(test)]
mod tests {
    //! The hindered drag laws against their formulas evaluated by hand (1e-12 relative: a few
    //! powers and a logarithm).

    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a / b - 1.0).abs() < 1e-12
    }

    /// Di Felice at Re_p = α Re = 100: C_D = (0.63 + 0.48)² = 1.2321 and χ = 3.7 − 0.65 e^(−1/8),
    /// so at α = 0.5 (Re = 200) the coefficient is 1.2321 × 0.5^(2 − χ); at α = 1 it is
    /// Dallavalle's C_D alone, whatever χ.
    #[test]
    fn di_felice_is_dallavalle_times_the_voidage_power() {
        let chi = 3.7 - 0.65 * (-0.125f64).exp();
        assert!(close(
            DragLaw::DiFelice.coefficient(200.0, 0.5),
            1.2321 * 0.5f64.powf(2.0 - chi)
        ));
        assert!(close(DragLaw::DiFelice.coefficient(100.0, 1.0), 1.2321));
        assert!(close(
            DragLaw::DiFelice.coefficient(1e4, 1.0),
            (0.63 + 0.048f64).powi(2)
        ));
    }

    /// Richardson–Zaki's factor α^(3 − 2n) on the constant law: with n = 2.39 and α = 0.6 the
    /// coefficient is 0.4 × 0.6^(−1.78); clear fluid keeps 0.4. The laws without hindrance
    /// ignore α.
    #[test]
    fn richardson_zaki_scales_the_constant_law() {
        let law = DragLaw::RichardsonZaki { cd: 0.4, n: 2.39 };
        assert!(close(law.coefficient(1e3, 0.6), 0.4 * 0.6f64.powf(-1.78)));
        assert!(close(law.coefficient(1e3, 1.0), 0.4));
        assert!(law.is_hindered() && DragLaw::DiFelice.is_hindered());
        for plain in [DragLaw::Constant { cd: 0.4 }, DragLaw::SchillerNaumann] {
            assert_eq!(plain.coefficient(50.0, 0.4), plain.coefficient(50.0, 1.0));
            assert!(!plain.is_hindered());
        }
    }
}
