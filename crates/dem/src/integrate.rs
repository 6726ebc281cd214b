//! Velocity Verlet, split in its two half kicks around the drift:
//! v ← v + (F/m) Δt/2, ω ← ω + (T/I) Δt/2, x ← x + v Δt, then the forces at the new
//! positions, then v ← v + (F/m) Δt/2, ω ← ω + (T/I) Δt/2.
//!
//! Velocity-dependent forces (contact dashpots, drag) need the velocity at the new time,
//! which the scheme has not computed yet. They see v* = vₙ + λ Δt aₙ (Groot & Warren's
//! modified velocity Verlet). λ = 1/2 is the half-step velocity LAMMPS and LIGGGHTS use: the
//! dashpot lags by Δt/2 and restitution converges to first order only. λ = 1 predicts the
//! new velocity and keeps damped contacts second order (both measured in the verification
//! suite), at the price of a smaller stable step under heavy damping. [`crate::stability`]
//! derives the stable step for either.

use crate::particles::{ClassConstants, ParticleState};
use crate::Vec3;
use rayon::prelude::*;

const MIN_LEN: usize = 1024;

/// The velocities v* = vₙ + λ Δt aₙ and ω* = ωₙ + λ Δt αₙ the forces see.
#[derive(Clone, Debug, Default)]
pub struct Predicted {
    /// Predicted translational velocities, m/s.
    pub velocity: Vec<Vec3>,
    /// Predicted angular velocities, rad/s.
    pub angular_velocity: Vec<Vec3>,
}

/// The integrator's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scheme {
    /// Time step Δt in s.
    pub dt: f64,
    /// Velocity prediction λ of the force evaluation, in [1/2, 1].
    pub lambda: f64,
    /// The periodic x length in m, if any.
    pub period: Option<f64>,
}

/// A half kick followed by the drift; x is wrapped into [0, L) along a periodic x. Also
/// writes the predicted velocities for the force evaluation.
pub fn kick_drift(
    state: &mut ParticleState,
    force: &[Vec3],
    torque: &[Vec3],
    constants: &[ClassConstants],
    scheme: Scheme,
    predicted: &mut Predicted,
) {
    let Scheme { dt, lambda, period } = scheme;
    let half = 0.5 * dt;
    let extra = 2.0 * lambda - 1.0;
    let ParticleState {
        position,
        velocity,
        angular_velocity,
        class,
    } = state;
    let n = position.len();
    predicted.velocity.resize(n, Vec3::zeros());
    predicted.angular_velocity.resize(n, Vec3::zeros());
    let (pv, pw) = (&mut predicted.velocity, &mut predicted.angular_velocity);
    (position, velocity, angular_velocity, &*class, force, torque, pv, pw)
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .for_each(|(x, v, w, &c, f, t, pv, pw)| {
            let k = &constants[c as usize];
            let dv = f * (k.inv_mass * half);
            let dw = t * (k.inv_inertia * half);
            *v += dv;
            *w += dw;
            *pv = *v + dv * extra;
            *pw = *w + dw * extra;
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
