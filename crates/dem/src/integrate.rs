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

use crate::lanes::{self, LaneLoop, LaneSet, LaneTask, Lanes, MAX_LANES};
use crate::particles::{ClassConstants, ParticleState};
use crate::Vec3;
use nalgebra::Vector3;
use rayon::prelude::*;

/// What the force stage reads of a grain, packed in one record so that a pair costs one
/// lookup and few cache lines: the position and radius, and the velocities the forces see
/// (v* = vₙ + λ Δt aₙ, and ω* = ωₙ + λ Δt αₙ as the rim speed ω* r, which is all a contact
/// uses of it). Rewritten by every drift from the flat state arrays.
///
/// The numbers are kept as rows of `f64` so that the pair kernel gathers them by their place
/// in the record (`NUMBERS` apart from one grain to the next).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct Kinematics {
    /// Position x, y, z in m, then the radius in m.
    pub place: [f64; 4],
    /// Velocity seen by the dashpots and the drag (m/s), then the rim speed ω* r seen by the
    /// dashpots (m/s), each x, y, z.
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

    /// A record from its parts: angular velocity `spin` in rad/s.
    #[inline(always)]
    pub fn new(position: Vec3, radius: f64, velocity: Vec3, spin: Vec3) -> Self {
        let rim = spin * radius;
        Kinematics {
            place: [position.x, position.y, position.z, radius],
            motion: [velocity.x, velocity.y, velocity.z, rim.x, rim.y, rim.z],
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

    /// The rim speed ω* r seen by the dashpots, m/s: ω* r × n is the velocity of the surface
    /// point in direction n relative to the centre.
    #[inline(always)]
    pub fn rim_speed(&self) -> Vec3 {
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
    /// The instruction set of the loops over particles (the same bits with any).
    pub lanes: LaneSet,
}

/// Particles per parallel task of the integration loops, each block a task of its own as in
/// the force stage (see `BLOCK` in `world.rs`). The work per grain is the same here, and
/// blocks of 128 measured no faster.
const BLOCK: usize = 256;

/// What a kick reads of the whole world: the forces and torques at the current time, and the
/// classes and their constants.
#[derive(Clone, Copy)]
struct Loads<'a> {
    force: &'a [Vec3],
    torque: &'a [Vec3],
    class: &'a [u16],
    constants: &'a [ClassConstants],
}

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
    let n = state.len();
    kinematics.resize(n, Kinematics::default());
    let stale = reference.len() != n;
    let loads = Loads {
        force,
        torque,
        class: &state.class,
        constants,
    };
    state
        .position
        .par_chunks_mut(BLOCK)
        .zip(state.velocity.par_chunks_mut(BLOCK))
        .zip(state.angular_velocity.par_chunks_mut(BLOCK))
        .zip(kinematics.par_chunks_mut(BLOCK))
        .enumerate()
        .with_max_len(1)
        .map(|(b, (((x, v), w), kinematics))| {
            let first = b * BLOCK;
            let reference = (!stale).then(|| &reference[first..first + x.len()]);
            scheme.lanes.run(Drift {
                first,
                x,
                v,
                w,
                kinematics,
                loads,
                reference,
                scheme,
            })
        })
        .reduce(|| if stale { f64::INFINITY } else { 0.0 }, f64::max)
}

/// The closing half kick. Returns the first particle whose position or velocities are not
/// finite, if any.
pub fn kick(
    state: &mut ParticleState,
    force: &[Vec3],
    torque: &[Vec3],
    constants: &[ClassConstants],
    dt: f64,
    lanes: LaneSet,
) -> Option<usize> {
    let (x, class) = (&state.position, &state.class);
    let loads = Loads {
        force,
        torque,
        class,
        constants,
    };
    state
        .velocity
        .par_chunks_mut(BLOCK)
        .zip(state.angular_velocity.par_chunks_mut(BLOCK))
        .enumerate()
        .with_max_len(1)
        .map(|(b, (v, w))| {
            let first = b * BLOCK;
            lanes.run(Kick {
                first,
                x: &x[first..first + v.len()],
                v,
                w,
                loads,
                dt,
            })
        })
        .reduce(|| None, |a, b| a.or(b))
}

/// The constants of the classes of particles `first..first + R::N`, gathered: the record's
/// number at `place` for each.
#[inline(always)]
fn class_numbers<R: Lanes, const K: usize>(loads: &Loads, first: usize, places: [usize; K]) -> [R; K] {
    let class = &loads.class[first..first + R::N];
    let mut offsets = [0u32; MAX_LANES];
    for (o, &c) in offsets.iter_mut().zip(class) {
        *o = c as u32 * ClassConstants::NUMBERS as u32;
    }
    let base = loads.constants.as_ptr().cast::<f64>();
    assert!(class.iter().all(|&c| (c as usize) < loads.constants.len()));
    let mut out = [R::splat(0.0); K];
    for (o, place) in out.iter_mut().zip(places) {
        // SAFETY: every class is in range (asserted above) and `place` lies inside a record.
        *o = unsafe { R::gather(base.add(place), &offsets) };
    }
    out
}

/// `N` consecutive 3-vectors of `v` from `at` as lanes.
///
/// # Panics
/// If `v` has fewer than `at + N`.
#[inline(always)]
fn load<R: Lanes>(v: &[Vec3], at: usize) -> Vector3<R> {
    let v = &v[at..at + R::N];
    // SAFETY: `v` holds `N` 3-vectors, three `f64` each.
    unsafe { R::load_vec3s(v.as_ptr().cast()) }
}

/// Stores lanes as `N` consecutive 3-vectors of `v` from `at`.
///
/// # Panics
/// If `v` has fewer than `at + N`.
#[inline(always)]
fn store<R: Lanes>(value: &Vector3<R>, v: &mut [Vec3], at: usize) {
    let v = &mut v[at..at + R::N];
    // SAFETY: `v` holds `N` 3-vectors, three `f64` each.
    unsafe { R::store_vec3s(value, v.as_mut_ptr().cast()) }
}

/// The kick and drift of one block of particles (its slices of the state from particle
/// `first` on), in lanes.
struct Drift<'a> {
    first: usize,
    x: &'a mut [Vec3],
    v: &'a mut [Vec3],
    w: &'a mut [Vec3],
    kinematics: &'a mut [Kinematics],
    loads: Loads<'a>,
    /// The block's positions at the last neighbour build, unless the list is stale.
    reference: Option<&'a [Vec3]>,
    scheme: Scheme,
}

impl LaneTask for Drift<'_> {
    type Output = f64;

    #[inline(always)]
    fn run<R: Lanes>(mut self) -> f64 {
        let n = self.x.len();
        lanes::in_lanes::<R, _>(&mut self, n).into_iter().fold(0.0, f64::max)
    }
}

impl LaneLoop for Drift<'_> {
    /// Particles `q..q + N` of the block; returns `moved` raised, lane by lane, by their
    /// squared displacements since the last build.
    #[inline(always)]
    fn items<R: Lanes>(&mut self, q: usize, moved: R) -> R {
        let Scheme { dt, lambda, period, .. } = self.scheme;
        let (half, extra) = (R::splat(0.5 * dt), R::splat(2.0 * lambda - 1.0));
        let [inv_mass, inv_inertia, radius] = class_numbers::<R, 3>(
            &self.loads,
            self.first + q,
            [
                ClassConstants::INV_MASS,
                ClassConstants::INV_INERTIA,
                ClassConstants::RADIUS,
            ],
        );
        let dv = load::<R>(self.loads.force, self.first + q) * (inv_mass * half);
        let dw = load::<R>(self.loads.torque, self.first + q) * (inv_inertia * half);
        let v = load::<R>(self.v, q) + dv;
        let w = load::<R>(self.w, q) + dw;
        let mut x = load::<R>(self.x, q) + v * R::splat(dt);
        if let Some(l) = period {
            // A grain moves far less than L in a step: one shift wraps it (and one that
            // lands on L after the shift up is put at 0).
            let (zero, l) = (R::splat(0.0), R::splat(l));
            let up = x.x + l;
            let wrapped = R::select(x.x.lt(zero), R::select(up.lt(l), up, zero), x.x);
            x.x = R::select(x.x.lt(l), wrapped, x.x - l);
        }
        let moved = match self.reference {
            Some(reference) => {
                let mut d = x - load::<R>(reference, q);
                if let Some(l) = period {
                    d.x = lanes::minimum_image(d.x, l);
                }
                let d2 = d.dot(&d);
                R::select(d2.gt(moved), d2, moved)
            }
            None => moved,
        };
        store(&v, self.v, q);
        store(&w, self.w, q);
        store(&x, self.x, q);
        let (v, w) = (v + dv * extra, w + dw * extra);
        let records = &mut self.kinematics[q..q + R::N];
        let p = records.as_mut_ptr().cast::<f64>();
        const STRIDE: usize = Kinematics::NUMBERS;
        // SAFETY: `records` holds `N` records of `STRIDE` numbers: x, y, z, r, then v and ω r.
        unsafe {
            R::store_rows(&[x.x, x.y, x.z, radius], p, STRIDE);
            R::store_rows(&[v.x, v.y, v.z, w.x * radius], p.add(4), STRIDE);
            R::store_pairs(&[w.y * radius, w.z * radius], p.add(8), STRIDE);
        }
        moved
    }
}

/// The closing half kick of one block of particles, in lanes.
struct Kick<'a> {
    first: usize,
    x: &'a [Vec3],
    v: &'a mut [Vec3],
    w: &'a mut [Vec3],
    loads: Loads<'a>,
    dt: f64,
}

impl LaneTask for Kick<'_> {
    type Output = Option<usize>;

    #[inline(always)]
    fn run<R: Lanes>(mut self) -> Option<usize> {
        let n = self.v.len();
        // 0 x is zero for a finite x and NaN otherwise, and a NaN survives the sum: one
        // sum per block tells whether a grain must be looked for.
        if lanes::in_lanes::<R, _>(&mut self, n).iter().all(|b| *b == 0.0) {
            return None;
        }
        let finite = |v: &Vec3| v.iter().all(|c| c.is_finite());
        (0..n)
            .find(|&q| !(finite(&self.x[q]) && finite(&self.v[q]) && finite(&self.w[q])))
            .map(|q| self.first + q)
    }
}

impl LaneLoop for Kick<'_> {
    /// Particles `q..q + N` of the block; returns `bad` plus 0 x of each of their numbers.
    #[inline(always)]
    fn items<R: Lanes>(&mut self, q: usize, bad: R) -> R {
        let half = R::splat(0.5 * self.dt);
        let [inv_mass, inv_inertia] = class_numbers::<R, 2>(
            &self.loads,
            self.first + q,
            [ClassConstants::INV_MASS, ClassConstants::INV_INERTIA],
        );
        let v = load::<R>(self.v, q) + load::<R>(self.loads.force, self.first + q) * (inv_mass * half);
        let w = load::<R>(self.w, q) + load::<R>(self.loads.torque, self.first + q) * (inv_inertia * half);
        store(&v, self.v, q);
        store(&w, self.w, q);
        bad + not_finite(&load::<R>(self.x, q)) + not_finite(&v) + not_finite(&w)
    }
}

/// Zero in each lane where the three components are finite, NaN elsewhere (a function, not
/// a closure, so that it is inlined into the lanes' instruction set).
#[inline(always)]
fn not_finite<R: Lanes>(a: &Vector3<R>) -> R {
    let zero = R::splat(0.0);
    a.x * zero + a.y * zero + a.z * zero
}
