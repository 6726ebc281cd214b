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

use crate::neighbour::minimum_image;
use crate::particles::{ClassConstants, ParticleState};
use crate::Vec3;
use rayon::prelude::*;

/// What the force stage reads of a grain, packed in one record so that a pair costs one
/// lookup and few cache lines: the position and radius, and the velocities the forces see
/// (v* = vₙ + λ Δt aₙ, ω* = ωₙ + λ Δt αₙ). Rewritten by every drift from the flat state
/// arrays.
///
/// The numbers are kept as rows of `f64` so that the pair kernel gathers them by their place
/// in the record (`NUMBERS` apart from one grain to the next).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct Kinematics {
    /// Position x, y, z in m, then the radius in m.
    pub place: [f64; 4],
    /// Velocity seen by the dashpots and the drag (m/s), then the angular velocity seen by
    /// the dashpots (rad/s), each x, y, z.
    pub motion: [f64; 6],
}

// The pair kernel gathers the records' numbers by their place: x, y, z, r, then v and ω.
const _: () = assert!(std::mem::offset_of!(Kinematics, place) == 0);
const _: () = assert!(std::mem::offset_of!(Kinematics, motion) == 32);
const _: () = assert!(std::mem::size_of::<Kinematics>() == 8 * Kinematics::NUMBERS);

impl Kinematics {
    /// The size of a record in `f64`: the stride of the pair kernel's gathers. Numbers 0–3
    /// are `place`, 4–9 `motion`.
    pub const NUMBERS: usize = 10;

    /// A record from its parts.
    #[inline(always)]
    pub fn new(position: Vec3, radius: f64, velocity: Vec3, spin: Vec3) -> Self {
        Kinematics {
            place: [position.x, position.y, position.z, radius],
            motion: [velocity.x, velocity.y, velocity.z, spin.x, spin.y, spin.z],
        }
    }

    /// Position, m.
    #[inline(always)]
    pub fn position(&self) -> Vec3 {
        Vec3::new(self.place[0], self.place[1], self.place[2])
    }

    /// Velocity seen by the dashpots and the drag, m/s.
    #[inline(always)]
    pub fn velocity(&self) -> Vec3 {
        Vec3::new(self.motion[0], self.motion[1], self.motion[2])
    }

    /// Angular velocity seen by the dashpots, rad/s.
    #[inline(always)]
    pub fn spin(&self) -> Vec3 {
        Vec3::new(self.motion[3], self.motion[4], self.motion[5])
    }
}

/// Packs the state as it is (no prediction), for the first force evaluation.
pub fn pack(state: &ParticleState, constants: &[ClassConstants]) -> Vec<Kinematics> {
    (0..state.len())
        .map(|p| {
            Kinematics::new(
                state.position[p],
                constants[state.class[p] as usize].radius,
                state.velocity[p],
                state.angular_velocity[p],
            )
        })
        .collect()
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

/// Particles per parallel task of the integration loops.
const BLOCK: usize = 256;

/// A half kick followed by the drift; x is wrapped into [0, L) along a periodic x. Also
/// packs the grains' [`Kinematics`] for the force evaluation, and returns the largest squared
/// displacement (m²) from `reference` (the positions at the last neighbour build), which
/// decides whether the neighbour list is stale.
pub fn kick_drift(
    state: &mut ParticleState,
    force: &[Vec3],
    torque: &[Vec3],
    constants: &[ClassConstants],
    scheme: Scheme,
    kinematics: &mut Vec<Kinematics>,
    reference: &[Vec3],
) -> f64 {
    let Scheme { dt, lambda, period } = scheme;
    let half = 0.5 * dt;
    let extra = 2.0 * lambda - 1.0;
    let n = state.len();
    kinematics.resize(n, Kinematics::default());
    let stale = reference.len() != n;
    let class = &state.class;
    state
        .position
        .par_chunks_mut(BLOCK)
        .zip(state.velocity.par_chunks_mut(BLOCK))
        .zip(state.angular_velocity.par_chunks_mut(BLOCK))
        .zip(kinematics.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, (((x, v), w), kin))| {
            let first = b * BLOCK;
            let mut moved = 0.0f64;
            for q in 0..x.len() {
                let p = first + q;

                let k = &constants[class[p] as usize];
                let dv = force[p] * (k.inv_mass * half);
                let dw = torque[p] * (k.inv_inertia * half);
                v[q] += dv;
                w[q] += dw;
                x[q] += v[q] * dt;
                if let Some(l) = period {
                    // A grain moves far less than L in a step: one shift wraps it.
                    if x[q].x >= l {
                        x[q].x -= l;
                    } else if x[q].x < 0.0 {
                        x[q].x += l;
                        if x[q].x >= l {
                            x[q].x = 0.0;
                        }
                    }
                }
                if !stale {
                    moved = moved.max(minimum_image(x[q] - reference[p], period).norm_squared());
                }
                kin[q] = Kinematics::new(x[q], k.radius, v[q] + dv * extra, w[q] + dw * extra);
            }
            moved
        })
        .reduce(|| if stale { f64::INFINITY } else { 0.0 }, f64::max)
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
    let (x, class) = (&state.position, &state.class);
    state
        .velocity
        .par_chunks_mut(BLOCK)
        .zip(state.angular_velocity.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, (v, w))| {
            let first = b * BLOCK;
            let mut bad = None;
            for q in 0..v.len() {
                let p = first + q;
                let k = &constants[class[p] as usize];
                v[q] += force[p] * (k.inv_mass * half);
                w[q] += torque[p] * (k.inv_inertia * half);
                // NaN and infinities survive a sum: one test per grain.
                if bad.is_none() && !(x[p].sum() + v[q].sum() + w[q].sum()).is_finite() {
                    bad = Some(p);
                }
            }
            bad
        })
        .reduce(|| None, |a, b| a.or(b))
}
