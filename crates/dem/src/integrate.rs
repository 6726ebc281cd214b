//! Velocity Verlet, split in its two half kicks around the drift:
//! v ← v + (F/m) Δt/2, ω ← ω + (T/I) Δt/2, x ← x + v Δt (then the forces at the new
//! positions), v ← v + (F/m) Δt/2, ω ← ω + (T/I) Δt/2. Second order for conservative
//! forces; velocity-dependent forces (dashpots, drag) see the half-step velocity.

use crate::particles::{ClassConstants, ParticleState};
use crate::Vec3;
use rayon::prelude::*;

const MIN_LEN: usize = 1024;

/// A half kick followed by the drift; x is wrapped into [0, L) along a periodic x.
pub fn kick_drift(
    state: &mut ParticleState,
    force: &[Vec3],
    torque: &[Vec3],
    constants: &[ClassConstants],
    dt: f64,
    period: Option<f64>,
) {
    let half = 0.5 * dt;
    let ParticleState {
        position,
        velocity,
        angular_velocity,
        class,
    } = state;
    (position, velocity, angular_velocity, &*class, force, torque)
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .for_each(|(x, v, w, &c, f, t)| {
            let k = &constants[c as usize];
            *v += f * (k.inv_mass * half);
            *w += t * (k.inv_inertia * half);
            *x += *v * dt;
            if let Some(l) = period {
                x.x = x.x.rem_euclid(l);
                if x.x >= l {
                    x.x = 0.0;
                }
            }
        });
}

/// The closing half kick. Returns the first particle whose state is not finite, if any.
pub fn kick(
    state: &mut ParticleState,
    force: &[Vec3],
    torque: &[Vec3],
    constants: &[ClassConstants],
    dt: f64,
) -> Option<usize> {
    let half = 0.5 * dt;
    let ParticleState {
        position,
        velocity,
        angular_velocity,
        class,
    } = state;
    (&*position, velocity, angular_velocity, &*class, force, torque)
        .into_par_iter()
        .enumerate()
        .with_min_len(MIN_LEN)
        .filter_map(|(i, (x, v, w, &c, f, t))| {
            let k = &constants[c as usize];
            *v += f * (k.inv_mass * half);
            *w += t * (k.inv_inertia * half);
            let finite = x.iter().chain(v.iter()).chain(w.iter()).all(|q| q.is_finite());
            (!finite).then_some(i)
        })
        .min()
}
