//! The stable time step of the explicit integration.
//!
//! The engine's scheme is velocity Verlet with the dashpot and drag evaluated at the
//! half-step velocity, which for one contact is leapfrog with the dashpot on the lagged
//! velocity. For a mode of natural frequency ω = √(k/m) and damping ratio ζ = c/(2√(k m)) its
//! amplification matrix has determinant 1 − 2ζωΔt and trace 2 − (ωΔt)² − 2ζωΔt, and Jury's
//! criterion gives the exact bound
//!
//! ω Δt ≤ 2 (√(1 + ζ²) − ζ) = 2 / (ζ + √(1 + ζ²)),
//!
//! 2 for an undamped spring, 0.83 at critical damping. The paper's eq. (16),
//! Δt ≤ 2 √(M_min/k_n), is the undamped bound and overestimates the stable step as soon as
//! the contact is damped. Each contact has a normal mode (reduced mass) and a tangential
//! mode whose effective mass includes the rotation of both spheres,
//! 1/m_t = Σ (1/m + R²/I); the tangential mode is often the stiffer one.

use crate::contact::{ContactLaw, Linearised, PairTable};
use crate::particles::{ClassConstants, ParticleClass};

/// The exact stability bound ω Δt ≤ 2/(ζ + √(1 + ζ²)) of the scheme, as a time step in s.
pub fn leapfrog_limit(omega: f64, zeta: f64) -> f64 {
    2.0 / (omega * (zeta + (1.0 + zeta * zeta).sqrt()))
}

/// The spectral radius of the scheme's amplification matrix for one mode at step `dt`:
/// stable when at most 1. Used by tests to check [`leapfrog_limit`].
pub fn amplification(omega: f64, zeta: f64, dt: f64) -> f64 {
    let s = omega * dt;
    let det = 1.0 - 2.0 * zeta * s;
    let tr = 2.0 - s * s - 2.0 * zeta * s;
    let disc = tr * tr - 4.0 * det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        ((tr + r) / 2.0).abs().max(((tr - r) / 2.0).abs())
    } else {
        det.abs().sqrt()
    }
}

/// One oscillation mode of one contact type.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// What the mode is, e.g. "small–large tangential".
    pub label: String,
    /// Natural frequency ω in rad/s.
    pub omega: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// The scheme's exact stable step for this mode, s.
    pub dt_limit: f64,
    /// The paper's eq. (16) for this mode, 2 √(m/k), s.
    pub eq16: f64,
}

/// The stable time step of a set-up, mode by mode.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityReport {
    /// Every normal and tangential mode of every class pair and class–wall pair.
    pub modes: Vec<Mode>,
    /// The fraction of the smallest limit that a run may use.
    pub safety_factor: f64,
}

impl StabilityReport {
    /// Analyses every pair of the table. Nonlinear laws are linearised at an overlap of
    /// `overlap_fraction` of the smaller diameter of the pair (the largest the engine
    /// allows, so the bound is conservative).
    pub fn analyse<L: ContactLaw>(
        table: &PairTable<L::Pair>,
        classes: &[ParticleClass],
        constants: &[ClassConstants],
        overlap_fraction: f64,
        safety_factor: f64,
    ) -> Self {
        let mut modes = Vec::new();
        let rotational = |c: &ClassConstants| 1.0 / c.mass + c.radius * c.radius * c.inv_inertia;
        let mut push = |label: String, lin: Linearised, normal_mass: f64, tangential_mass: f64| {
            for (kind, k, c, m) in [
                ("normal", lin.kn, lin.cn, normal_mass),
                ("tangential", lin.kt, lin.ct, tangential_mass),
            ] {
                if k <= 0.0 {
                    continue;
                }
                let omega = (k / m).sqrt();
                let zeta = c / (2.0 * (k * m).sqrt());
                modes.push(Mode {
                    label: format!("{label} {kind}"),
                    omega,
                    zeta,
                    dt_limit: leapfrog_limit(omega, zeta),
                    eq16: 2.0 / omega,
                });
            }
        };
        for (a, (ca, ka)) in classes.iter().zip(constants).enumerate() {
            for (b, (cb, kb)) in classes.iter().zip(constants).enumerate().skip(a) {
                let d_min = ka.radius.min(kb.radius) * 2.0;
                let lin = L::linearised(table.particle(a as u16, b as u16), overlap_fraction * d_min);
                let reduced = ka.mass * kb.mass / (ka.mass + kb.mass);
                let tangential = 1.0 / (rotational(ka) + rotational(kb));
                push(format!("{}–{}", ca.name, cb.name), lin, reduced, tangential);
            }
            let lin = L::linearised(table.wall(a as u16), overlap_fraction * 2.0 * ka.radius);
            push(format!("{}–wall", ca.name), lin, ka.mass, 1.0 / rotational(ka));
        }
        StabilityReport {
            modes,
            safety_factor,
        }
    }

    /// The mode with the smallest stable step.
    pub fn limiting(&self) -> &Mode {
        self.modes
            .iter()
            .min_by(|a, b| a.dt_limit.total_cmp(&b.dt_limit))
            .expect("a set-up has at least one contact mode")
    }

    /// The largest time step a run may use: the safety factor times the smallest limit, s.
    pub fn dt_allowed(&self) -> f64 {
        self.safety_factor * self.limiting().dt_limit
    }

    /// The paper's eq. (16) for the set-up: the smallest 2 √(m/k) over all modes, s.
    pub fn eq16(&self) -> f64 {
        self.modes.iter().map(|m| m.eq16).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form limit sits exactly where the amplification matrix's spectral radius
    /// crosses 1, for damping ratios from 0 to well past critical.
    #[test]
    fn closed_form_limit_is_where_the_amplification_crosses_one() {
        for &zeta in &[0.0, 0.05, 0.3, 0.9, 1.0, 2.0, 5.0] {
            let limit = leapfrog_limit(1.0, zeta);
            assert!(amplification(1.0, zeta, limit * (1.0 - 1e-6)) <= 1.0 + 1e-9, "zeta {zeta}");
            assert!(amplification(1.0, zeta, limit * (1.0 + 1e-4)) > 1.0, "zeta {zeta}");
        }
        assert!((leapfrog_limit(1.0, 1.0) - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-15);
    }
}
