//! Hertz–Mindlin contact: Hertz's nonlinear normal force (the law behind the paper's eq. 11),
//! Mindlin's no-slip tangential stiffness, and the restitution-based viscous damping of
//! Tsuji et al. (1992) in the form used by EDEM and LIGGGHTS.

use super::{tangential_force, ContactForce, ContactLaw, Geometry, Linearised, Partner, Side, PAIR_NUMBERS};
use crate::lanes::Real;
use crate::Vec3;
use nalgebra::Vector3;

/// The Hertz–Mindlin law.
pub struct HertzMindlin;

/// Constants of one Hertz–Mindlin pair (or of one pair per lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzPair<R: Real = f64> {
    /// Contact modulus E* in Pa.
    pub e_star: R,
    /// Shear contact modulus G* in Pa.
    pub g_star: R,
    /// Effective radius R* in m.
    pub r_star: R,
    /// Reduced mass m* in kg.
    pub m_star: R,
    /// Damping factor 2 √(5/6) β with β = −ln e / √(ln² e + π²).
    pub damping: R,
    /// Friction coefficient μ.
    pub friction: R,
}

impl HertzMindlin {
    /// The constants of particle `a` against `b` for restitution coefficient `restitution`.
    pub fn pair(restitution: f64, friction: f64, a: &Side, b: &Partner) -> HertzPair {
        let ln_e = restitution.ln();
        let beta = -ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt();
        HertzPair {
            e_star: b.contact_modulus(a),
            g_star: b.shear_contact_modulus(a),
            r_star: b.effective_radius(a),
            m_star: b.reduced_mass(a),
            damping: 2.0 * (5.0f64 / 6.0).sqrt() * beta,
            friction,
        }
    }

    /// Normal and tangential tangent stiffnesses S_n = 2 E* √(R* δ), S_t = 8 G* √(R* δ).
    #[inline(always)]
    fn stiffness<R: Real>(p: &HertzPair<R>, overlap: R) -> (R, R) {
        let contact_radius = (p.r_star * overlap).sqrt();
        (
            R::splat(2.0) * p.e_star * contact_radius,
            R::splat(8.0) * p.g_star * contact_radius,
        )
    }
}

impl ContactLaw for HertzMindlin {
    type Pair<R: Real> = HertzPair<R>;

    /// Normal: F_n = (4/3) E* √R* δ^(3/2) + 2√(5/6) β √(S_n m*) v_n, clamped at zero (no
    /// tension). Tangential: F_t = −S_t ξ − 2√(5/6) β √(S_t m*) v_t, the spring capped at
    /// μ F_n.
    #[inline(always)]
    fn force<R: Real>(p: &HertzPair<R>, g: &Geometry<R>, spring: &mut Vector3<R>, dt: R) -> ContactForce<R> {
        let (sn, st) = Self::stiffness(p, g.overlap);
        let elastic = R::splat(2.0 / 3.0) * sn * g.overlap;
        let normal = elastic + p.damping * (sn * p.m_star).sqrt() * g.normal_speed;
        let normal = R::select(normal.lt(R::splat(0.0)), R::splat(0.0), normal);
        let ct = p.damping * (st * p.m_star).sqrt();
        let tangential = tangential_force(spring, g, st, ct, p.friction * normal, dt);
        ContactForce {
            force: tangential - g.normal * normal,
            tangential,
        }
    }

    fn numbers(p: &HertzPair) -> [f64; PAIR_NUMBERS] {
        [p.e_star, p.g_star, p.r_star, p.m_star, p.damping, p.friction, 0.0, 0.0]
    }

    #[inline(always)]
    fn from_numbers<R: Real>(n: &[R; PAIR_NUMBERS], _like: &HertzPair) -> HertzPair<R> {
        HertzPair {
            e_star: n[0],
            g_star: n[1],
            r_star: n[2],
            m_star: n[3],
            damping: n[4],
            friction: n[5],
        }
    }

    fn linearised(p: &HertzPair, overlap: f64) -> Linearised {
        let (sn, st) = Self::stiffness(p, overlap);
        Linearised {
            kn: sn,
            cn: p.damping * (sn * p.m_star).sqrt(),
            kt: st,
            ct: p.damping * (st * p.m_star).sqrt(),
        }
    }

    fn elastic_energy(p: &HertzPair, overlap: f64, spring: &Vec3) -> f64 {
        let (_, st) = Self::stiffness(p, overlap);
        8.0 / 15.0 * p.e_star * p.r_star.sqrt() * overlap.powf(2.5) + 0.5 * st * spring.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Material;

    #[test]
    fn elastic_normal_force_is_hertz() {
        let glass = Material {
            youngs_modulus: 48e9,
            poisson_ratio: 0.2,
        };
        let side = Side {
            radius: 0.01,
            mass: 0.0117,
            material: glass,
        };
        let p = HertzMindlin::pair(1.0, 0.0, &side, &Partner::Particle(side));
        let delta = 2.0e-4;
        let g = Geometry {
            normal: Vec3::x(),
            overlap: delta,
            normal_speed: 0.0,
            tangential_velocity: Vec3::zeros(),
        };
        let f = HertzMindlin::force(&p, &g, &mut Vec3::zeros(), 1e-8);
        let e_star = 48e9 / (2.0 * (1.0 - 0.04));
        let expected = 4.0 / 3.0 * e_star * (0.005f64).sqrt() * delta.powf(1.5);
        assert!((-f.force.x / expected - 1.0).abs() < 1e-12);
        assert_eq!(p.damping, 0.0);
    }

    #[test]
    fn rigid_wall_contact_modulus_is_that_of_the_sphere() {
        let al = Material {
            youngs_modulus: 70e9,
            poisson_ratio: 0.3,
        };
        let rigid = Material {
            youngs_modulus: f64::INFINITY,
            poisson_ratio: 0.3,
        };
        let side = Side {
            radius: 0.1,
            mass: 11.3,
            material: al,
        };
        let p = HertzMindlin::pair(1.0, 0.0, &side, &Partner::Wall(rigid));
        assert!((p.e_star - 70e9 / 0.91).abs() / p.e_star < 1e-12);
        assert_eq!(p.r_star, 0.1);
        assert_eq!(p.m_star, 11.3);
    }
}
