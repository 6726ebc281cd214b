//! The paper's Voigt contact with its stiffness at the contact's own load: eqs. 11–15 of
//! Harada & Gotoh read with P_n the contact's normal force (eq. 12, P_n = k_n δ) instead of a
//! fixed reference load. Eliminating P_n from eqs. 12 and 13 gives Hertz's secant stiffness
//! k_n = (4/3) E* √(R* δ), so the spring force is Hertz's (4/3) E* √R* δ^(3/2): the
//! "control of a significant overlap between particles" of different sizes that the paper
//! adopts Hertz's theory for (§3.2). Tangential stiffness k_s = s₀ k_n (eq. 14) and the
//! dashpots c_n = 2 ζ √(M k_n), c_s = c_n √s₀ (eq. 15) follow the current k_n, so every contact
//! stays critically damped at its load; the spring's Coulomb cap, the no-tension rule and the
//! moment are those of [`super::voigt`] (eqs. 4–10). docs/physics.md §4 says why a case would
//! choose it: a grain moving at sheet-flow speed that drives a small grain into a large one
//! overlaps it by a quarter of its diameter under the fixed-load stiffness.

use super::{tangential_force, ContactForce, ContactLaw, Geometry, Linearised, Partner, Side, PAIR_NUMBERS};
use crate::lanes::Real;
use crate::Vec3;
use nalgebra::Vector3;

/// The Voigt law at the contact's own load.
pub struct OwnLoad;

/// Constants of one own-load pair (or of one pair per lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnLoadPair<R: Real = f64> {
    /// Hertz's coefficient (4/3) E* √R* in N/m^(3/2): k_n = this × √δ.
    pub hertz: R,
    /// s₀ = k_s/k_n = 1/(2(1 + ν)) (eq. 14).
    pub s0: R,
    /// √s₀ = c_s/c_n (eq. 15).
    pub sqrt_s0: R,
    /// 2 ζ √M in √kg: c_n = this × √k_n (eq. 15).
    pub damping: R,
    /// Friction coefficient μ.
    pub friction: R,
    /// Whether the total normal force is clamped at zero.
    pub clamp_tension: bool,
}

impl OwnLoad {
    /// The constants of particle `a` against `b`, with damping ratio `damping_ratio` (1 in
    /// eq. 15) and M the pair's reduced inertial mass, as in the fixed-load law.
    pub fn pair(damping_ratio: f64, friction: f64, clamp_tension: bool, a: &Side, b: &Partner) -> OwnLoadPair {
        let nu = 0.5 * (a.material.poisson_ratio + b.material().poisson_ratio);
        let s0 = 1.0 / (2.0 * (1.0 + nu));
        OwnLoadPair {
            hertz: 4.0 / 3.0 * b.contact_modulus(a) * b.effective_radius(a).sqrt(),
            s0,
            sqrt_s0: s0.sqrt(),
            damping: 2.0 * damping_ratio * b.reduced_mass(a).sqrt(),
            friction,
            clamp_tension,
        }
    }
}

impl ContactLaw for OwnLoad {
    type Pair<R: Real> = OwnLoadPair<R>;

    /// Normal: F_n = k_n δ + c_n v_n with k_n = (4/3) E* √(R* δ) and c_n = 2 ζ √(M k_n); no
    /// tension in the spring (eq. 7). Tangential: spring with history k_s ξ, k_s = s₀ k_n,
    /// and dashpot c_s v_t, c_s = c_n √s₀, capped at μ k_n δ (eqs. 5–9).
    #[inline(always)]
    fn force<R: Real>(p: &OwnLoadPair<R>, g: &Geometry<R>, spring: &mut Vector3<R>, dt: R) -> ContactForce<R> {
        let kn = p.hertz * g.overlap.sqrt();
        let cn = p.damping * kn.sqrt();
        let spring_normal = kn * g.overlap;
        let mut normal = spring_normal + cn * g.normal_speed;
        if p.clamp_tension {
            normal = R::select(normal.lt(R::splat(0.0)), R::splat(0.0), normal);
        }
        let tangential = tangential_force(spring, g, p.s0 * kn, p.sqrt_s0 * cn, p.friction * spring_normal, dt);
        ContactForce {
            force: tangential - g.normal * normal,
            tangential,
        }
    }

    fn numbers(p: &OwnLoadPair) -> [f64; PAIR_NUMBERS] {
        [p.hertz, p.s0, p.sqrt_s0, p.damping, p.friction, 0.0, 0.0, 0.0]
    }

    #[inline(always)]
    fn from_numbers<R: Real>(n: &[R; PAIR_NUMBERS], like: &OwnLoadPair) -> OwnLoadPair<R> {
        OwnLoadPair {
            hertz: n[0],
            s0: n[1],
            sqrt_s0: n[2],
            damping: n[3],
            friction: n[4],
            clamp_tension: like.clamp_tension,
        }
    }

    /// The tangent stiffness dF/dδ = (3/2) k_n of the spring at `overlap`, with the dashpot
    /// and the tangential mode at the same load: what bounds the explicit step there.
    fn linearised(p: &OwnLoadPair, overlap: f64) -> Linearised {
        let kn = p.hertz * overlap.sqrt();
        let cn = p.damping * kn.sqrt();
        Linearised {
            kn: 1.5 * kn,
            cn,
            kt: p.s0 * kn,
            ct: p.sqrt_s0 * cn,
        }
    }

    fn elastic_energy(p: &OwnLoadPair, overlap: f64, spring: &Vec3) -> f64 {
        let kn = p.hertz * overlap.sqrt();
        0.4 * kn * overlap * overlap + 0.5 * p.s0 * kn * spring.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    //! The own-load law against eqs. 12–13 solved by hand and against Hertz's force, to
    //! round-off (1e-12 relative: a few products and roots), and its tangent stiffness against
    //! a central difference of its force (1e-6: the difference's truncation at a step of
    //! 1e-6 of the overlap).

    use super::*;
    use crate::contact::voigt::{Voigt, VoigtStiffness};
    use crate::particles::Material;

    const PAPER: Material = Material {
        youngs_modulus: 5.0e5,
        poisson_ratio: 0.3,
    };

    fn sides() -> (Side, Side) {
        let a = Side {
            radius: 5.15e-3 / 2.0,
            mass: 1.3e-4,
            material: PAPER,
        };
        let b = Side {
            radius: 15.6e-3 / 2.0,
            mass: 3.6e-3,
            material: PAPER,
        };
        (a, b)
    }

    fn geometry(overlap: f64, normal_speed: f64, tangential: Vec3) -> Geometry {
        Geometry {
            normal: Vec3::new(0.0, -1.0, 0.0),
            overlap,
            normal_speed,
            tangential_velocity: tangential,
        }
    }

    /// At the overlap where its load is P, the own-load contact has exactly the fixed-load
    /// law's constants for the reference load P: eq. 13 at the contact's own load.
    #[test]
    fn at_its_own_load_the_stiffness_is_eq13_at_that_load() {
        let (a, b) = sides();
        let p = OwnLoad::pair(1.0, 0.4, false, &a, &Partner::Particle(b));
        let delta = 4e-4;
        let load = OwnLoad::force(&p, &geometry(delta, 0.0, Vec3::zeros()), &mut Vec3::zeros(), 1e-4)
            .force
            .y;
        let fixed = Voigt::pair(
            &VoigtStiffness::Hertz {
                reference_load: load,
                damping_ratio: 1.0,
            },
            0.4,
            false,
            &a,
            &Partner::Particle(b),
        );
        assert!((load / (fixed.kn * delta) - 1.0).abs() < 1e-12, "P_n = k_n δ, eq. 12");
        let moving = OwnLoad::force(&p, &geometry(delta, 0.2, Vec3::zeros()), &mut Vec3::zeros(), 1e-4);
        let dashpot = moving.force.y - load;
        assert!((dashpot / (fixed.cn * 0.2) - 1.0).abs() < 1e-12, "{dashpot}");
        let mut spring = Vec3::new(1e-5, 0.0, 0.0);
        let sticking = OwnLoad::force(&p, &geometry(delta, 0.0, Vec3::zeros()), &mut spring, 1e-4);
        assert!((-sticking.tangential.x / (fixed.kt * 1e-5) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_spring_force_is_hertz() {
        let (a, b) = sides();
        let p = OwnLoad::pair(1.0, 0.4, false, &a, &Partner::Particle(b));
        let delta = 1e-3;
        let f = OwnLoad::force(&p, &geometry(delta, 0.0, Vec3::zeros()), &mut Vec3::zeros(), 1e-4);
        let e_star = 5.0e5 / (2.0 * (1.0 - 0.09));
        let r_star = a.radius * b.radius / (a.radius + b.radius);
        let hertz = 4.0 / 3.0 * e_star * r_star.sqrt() * delta.powf(1.5);
        assert!((f.force.y / hertz - 1.0).abs() < 1e-12);
        let energy = OwnLoad::elastic_energy(&p, delta, &Vec3::zeros());
        assert!(
            (energy / (0.4 * hertz * delta) - 1.0).abs() < 1e-12,
            "∫ F dδ = (2/5) F δ"
        );
    }

    #[test]
    fn the_tangent_stiffness_bounds_the_step() {
        let (a, b) = sides();
        let p = OwnLoad::pair(1.0, 0.4, false, &a, &Partner::Particle(b));
        let (d1, d2) = (1e-3, 1e-3 * (1.0 + 1e-6));
        let force = |d: f64| {
            OwnLoad::force(&p, &geometry(d, 0.0, Vec3::zeros()), &mut Vec3::zeros(), 1e-4)
                .force
                .y
        };
        let slope = (force(d2) - force(d1)) / (d2 - d1);
        let lin = OwnLoad::linearised(&p, 0.5 * (d1 + d2));
        assert!((slope / lin.kn - 1.0).abs() < 1e-6, "{slope} against {}", lin.kn);
    }
}
