//! A case as the engine takes it: the particle classes, the contact law with its constants,
//! and the engine's configuration with the time step chosen or checked against the stable
//! one (the engine's stability analysis, asked without building a world).

use super::{Case, CaseError, DragName, LawName, StiffnessName};
use dem::{
    contact::ContactModel, Config, Domain, DragLaw, FluidProperties, Material, ParticleClass, Vec3, VoigtStiffness,
    World,
};

impl Case {
    /// The paper's reference diameter d, m: given, or the smallest class's diameter (d₁).
    pub fn reference_diameter(&self) -> f64 {
        self.grains
            .reference_diameter
            .unwrap_or_else(|| self.classes.iter().map(|c| c.diameter).fold(f64::INFINITY, f64::min))
    }

    /// The index of the class with the smallest diameter (0 for a case without classes).
    pub fn smallest_class(&self) -> u16 {
        self.classes
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.diameter.total_cmp(&b.1.diameter))
            .map_or(0, |(i, _)| i as u16)
    }

    /// The engine's particle classes.
    pub fn particle_classes(&self) -> Vec<ParticleClass> {
        let material = Material {
            youngs_modulus: self.grains.youngs_modulus,
            poisson_ratio: self.grains.poisson_ratio,
        };
        self.classes
            .iter()
            .map(|c| ParticleClass {
                name: c.name.clone(),
                diameter: c.diameter,
                density: c.density.unwrap_or(self.grains.density),
                material,
                rotates: true,
            })
            .collect()
    }

    /// The mean diameter d_m: given, or the volume-weighted mean of the classes, m.
    pub fn mean_diameter(&self) -> f64 {
        self.grains.mean_diameter.unwrap_or_else(|| {
            let volume: f64 = self.classes.iter().map(|c| c.count as f64 * c.diameter.powi(3)).sum();
            self.classes
                .iter()
                .map(|c| c.count as f64 * c.diameter.powi(4))
                .sum::<f64>()
                / volume
        })
    }

    /// The reference load P_n of eq. (13): given, or the submerged weight of a grain of
    /// diameter d_m, N.
    pub fn reference_load(&self) -> f64 {
        self.contact.reference_load.unwrap_or_else(|| {
            let dm = self.mean_diameter();
            (self.grains.density - self.fluid.density) * dem::particles::A3 * dm.powi(3) * self.domain.gravity
        })
    }

    /// Whether the contact law is linear (the Voigt law at a reference load or with given
    /// constants), so that its head-on impact has a closed form.
    pub fn linear_contact(&self) -> bool {
        self.contact.law == LawName::Voigt && self.contact.stiffness != StiffnessName::OwnLoad
    }

    fn contact_model(&self) -> Result<ContactModel, CaseError> {
        let c = &self.contact;
        let voigt = |stiffness| ContactModel::Voigt {
            stiffness,
            friction: c.friction,
            clamp_tension: c.clamp_tension,
        };
        Ok(match (c.law, c.stiffness) {
            (LawName::HertzMindlin, _) => ContactModel::HertzMindlin {
                restitution: c.restitution,
                friction: c.friction,
            },
            (LawName::Voigt, StiffnessName::Paper) => {
                let reference_load = self.reference_load();
                if reference_load.is_nan() || reference_load <= 0.0 {
                    return Err(CaseError::Inconsistent(format!(
                        "the reference load P_n = {reference_load} N (submerged weight of a d_m grain) is not positive: \
                         grains lighter than the fluid need contact.reference_load set"
                    )));
                }
                voigt(VoigtStiffness::Hertz {
                    reference_load,
                    damping_ratio: c.damping_ratio,
                })
            }
            (LawName::Voigt, StiffnessName::OwnLoad) => ContactModel::OwnLoad {
                damping_ratio: c.damping_ratio,
                friction: c.friction,
                clamp_tension: c.clamp_tension,
            },
            (LawName::Voigt, StiffnessName::Explicit) => voigt(VoigtStiffness::Explicit {
                kn: c.kn.unwrap_or_default(),
                kt: c.kt.unwrap_or_default(),
                gamma_n: c.gamma_n.unwrap_or_default(),
                gamma_t: c.gamma_t.unwrap_or_default(),
            }),
        })
    }

    /// The engine's sleep of a coupled run on a settled bed whose surface lies at `surface`
    /// (m, the DEM's y): `[sleep]` with its depth below the surface as the ceiling, or none
    /// where the case has no `[sleep]`.
    pub fn sleep(&self, surface: f64) -> Option<dem::Sleep> {
        self.sleep.as_ref().map(|s| dem::Sleep {
            speed: s.speed,
            window: s.window,
            ceiling: surface - s.depth * self.mean_diameter(),
        })
    }

    /// The engine configuration. Without `time.dt` the step is the largest the engine
    /// allows; with it, the engine checks it (and refuses an unstable one).
    pub fn engine_config(&self) -> Result<Config, CaseError> {
        let f = &self.fluid;
        let fluid = FluidProperties {
            density: f.density,
            kinematic_viscosity: f.kinematic_viscosity,
            added_mass_coefficient: f.added_mass_coefficient,
            drag: if f.density == 0.0 {
                DragLaw::Off
            } else {
                match f.drag {
                    DragName::Constant => DragLaw::Constant { cd: f.drag_coefficient },
                    DragName::SchillerNaumann => DragLaw::SchillerNaumann,
                    DragName::DiFelice => DragLaw::DiFelice,
                    DragName::RichardsonZaki => DragLaw::RichardsonZaki {
                        cd: f.drag_coefficient,
                        n: f.hindrance_exponent,
                    },
                    DragName::Off => DragLaw::Off,
                }
            },
            inertia_force: f.inertia_force && f.density > 0.0,
        };
        let d_min = self.classes.iter().map(|c| c.diameter).fold(f64::INFINITY, f64::min);
        let mut config = Config {
            dt: self.time.dt.unwrap_or(1e-12),
            gravity: Vec3::new(0.0, -self.domain.gravity, 0.0),
            domain: Domain::flume(self.domain.length, self.domain.width),
            fluid,
            contact: self.contact_model()?,
            wall_material: Material {
                youngs_modulus: self.walls.youngs_modulus,
                poisson_ratio: self.walls.poisson_ratio,
            },
            skin: self.neighbour.skin.unwrap_or(0.2 * d_min),
            safety_factor: self.stability.safety_factor,
            max_overlap_fraction: self.stability.max_overlap_fraction,
            velocity_prediction: self.time.velocity_prediction,
            background_damping: 0.0,
            precision: match self.numerics.precision {
                super::PrecisionName::Double => dem::Precision::Double,
                super::PrecisionName::Mixed => dem::Precision::Mixed,
            },
        };
        let classes = self.particle_classes();
        match self.time.dt {
            None => config.dt = round_down(World::stability_of(&config, &classes, false)?.dt_allowed()),
            Some(_) => {
                World::stability_of(&config, &classes, true)?;
            }
        }
        Ok(config)
    }
}

/// Rounds a positive step down to two significant digits, so that a chosen step reads well.
fn round_down(dt: f64) -> f64 {
    let scale = 10f64.powf(dt.log10().floor() - 1.0);
    (dt / scale).floor() * scale
}
