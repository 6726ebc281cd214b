//! Contact laws. Following Yade's split, a contact is computed in three parts:
//!
//! 1. geometry ([`Geometry`]): the unit normal, the overlap and the relative velocity at the
//!    contact point, computed by the engine for a particle pair or a particle and a wall;
//! 2. pair constants (each law's `Pair` type): stiffness, damping and friction from the two
//!    materials, sizes and masses, computed once per pair of classes at set-up;
//! 3. the force law: one pure function per law ([`ContactLaw::force`]) that maps geometry,
//!    pair constants and the tangential spring to the force.
//!
//! Each law lives in its own file: [`voigt`] (the paper's eqs. 4–10 with constants from
//! eqs. 13–15 at a fixed reference load), [`own_load`] (the same at each contact's own load,
//! eq. 12) and [`hertz_mindlin`]. [`ContactModel`] is the one place where a case's choice
//! of law maps to a law.

pub mod hertz_mindlin;
pub mod own_load;
pub mod voigt;

pub use hertz_mindlin::{HertzMindlin, HertzPair};
pub use own_load::{OwnLoad, OwnLoadPair};
pub use voigt::{Voigt, VoigtPair, VoigtStiffness};

use crate::lanes::{Lanes, Real};
use crate::particles::{ClassConstants, Material, ParticleClass};
use nalgebra::Vector3;

/// The kinematics of one contact (or, with `R` a [`Lanes`] type, of one contact per lane),
/// seen from particle i.
#[derive(Clone, Copy, Debug)]
pub struct Geometry<R: Real = f64> {
    /// Unit normal from the centre of i towards its partner (the other centre, or into the
    /// wall).
    pub normal: Vector3<R>,
    /// Overlap δ = r_i + r_j − |x_j − x_i| (or r_i − distance to the wall), in m; positive.
    pub overlap: R,
    /// Normal approach speed (v_i − v_j)·n in m/s: positive while the two approach.
    pub normal_speed: R,
    /// Tangential velocity of i's contact point relative to its partner's, in m/s.
    pub tangential_velocity: Vector3<R>,
}

/// The force a contact exerts on particle i (its partner gets the opposite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce<R: Real = f64> {
    /// Total contact force on i in N.
    pub force: Vector3<R>,
    /// The tangential part of that force in N; the moment on i is r_i n × this (eq. 10).
    pub tangential: Vector3<R>,
}

/// The linearised stiffness and damping of a contact's normal and tangential modes, used to
/// find the stable time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearised {
    /// Normal stiffness in N/m.
    pub kn: f64,
    /// Normal damping coefficient in N·s/m.
    pub cn: f64,
    /// Tangential stiffness in N/m.
    pub kt: f64,
    /// Tangential damping coefficient in N·s/m.
    pub ct: f64,
}

/// A contact force law: pair constants plus one pure force function, written once for one
/// contact (`R` = `f64`) and for several contacts side by side (`R` a [`Lanes`] type).
pub trait ContactLaw {
    /// The constants of one pair of classes (or of a class and the wall), or of one pair per
    /// lane.
    type Pair<R: Real>: Copy + Send + Sync + std::fmt::Debug;

    /// The force on i for geometry `g`. `spring` is the contact's tangential spring
    /// displacement in m (zero at first touch), which the caller has turned into the current
    /// tangent plane ([`rotate_into_tangent_plane`]); the law advances it by the tangential
    /// velocity over `dt` (s) and truncates it at the Coulomb limit. It has no branch that
    /// [`Real::select`] does not express, so that contacts computed together in lanes give
    /// the bits each gives alone.
    fn force<R: Real>(pair: &Self::Pair<R>, g: &Geometry<R>, spring: &mut Vector3<R>, dt: R) -> ContactForce<R>;

    /// The constants of one pair as numbers, in the layout [`ContactLaw::from_numbers`]
    /// reads; the pair kernel gathers them lane by lane from a table of these rows.
    fn numbers(pair: &Self::Pair<f64>) -> [f64; PAIR_NUMBERS];

    /// Pair constants from their numbers (one value, or one vector of lanes, per number),
    /// with the law's switches taken from `like`: a switch is the same for every pair of a
    /// case.
    fn from_numbers<R: Real>(numbers: &[R; PAIR_NUMBERS], like: &Self::Pair<f64>) -> Self::Pair<R>;

    /// The constants of `pairs`, one per lane (the first [`Lanes::N`]).
    fn lanes<R: Lanes>(pairs: &[Self::Pair<f64>]) -> Self::Pair<R> {
        let numbers = std::array::from_fn(|c| {
            R::from_array(std::array::from_fn(|l| {
                pairs.get(l).map_or(0.0, |p| Self::numbers(p)[c])
            }))
        });
        Self::from_numbers(&numbers, &pairs[0])
    }

    /// The stiffness and damping of the normal and tangential modes at overlap `overlap` (m).
    fn linearised(pair: &Self::Pair<f64>, overlap: f64) -> Linearised;

    /// The elastic energy in J stored in a contact with overlap `overlap` and tangential
    /// spring `spring`.
    fn elastic_energy(pair: &Self::Pair<f64>, overlap: f64, spring: &crate::Vec3) -> f64;
}

/// The most numbers a law's pair constants may have (see [`ContactLaw::numbers`]).
pub const PAIR_NUMBERS: usize = 8;

/// One side of a contact, as the pair constants see it.
#[derive(Clone, Copy, Debug)]
pub struct Side {
    /// Radius in m.
    pub radius: f64,
    /// Inertial mass of translation in kg (with added mass, eq. 1).
    pub mass: f64,
    /// Elastic constants.
    pub material: Material,
}

impl Side {
    /// The side of a particle of class `class` with derived constants `c`.
    pub fn of(class: &ParticleClass, c: &ClassConstants) -> Self {
        Side {
            radius: c.radius,
            mass: c.mass,
            material: class.material,
        }
    }
}

/// What a particle touches: another particle, or a flat wall (infinite radius and mass).
#[derive(Clone, Copy, Debug)]
pub enum Partner {
    /// Another particle.
    Particle(Side),
    /// A flat wall of the given material.
    Wall(Material),
}

impl Partner {
    /// The effective radius R* = R_i R_j / (R_i + R_j), or R_i at a wall, in m.
    pub fn effective_radius(&self, a: &Side) -> f64 {
        match self {
            Partner::Particle(b) => a.radius * b.radius / (a.radius + b.radius),
            Partner::Wall(_) => a.radius,
        }
    }

    /// The reduced mass m_i m_j / (m_i + m_j), or m_i at a wall, in kg.
    pub fn reduced_mass(&self, a: &Side) -> f64 {
        match self {
            Partner::Particle(b) => a.mass * b.mass / (a.mass + b.mass),
            Partner::Wall(_) => a.mass,
        }
    }

    /// The partner's material.
    pub fn material(&self) -> Material {
        match self {
            Partner::Particle(b) => b.material,
            Partner::Wall(m) => *m,
        }
    }

    /// The Hertz contact modulus E* with 1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j, in Pa.
    pub fn contact_modulus(&self, a: &Side) -> f64 {
        1.0 / (a.material.compliance() + self.material().compliance())
    }

    /// Mindlin's shear modulus G* with 1/G* = (2 − ν_i)/G_i + (2 − ν_j)/G_j, in Pa.
    pub fn shear_contact_modulus(&self, a: &Side) -> f64 {
        1.0 / (a.material.shear_compliance() + self.material().shear_compliance())
    }
}

/// Pair constants for every pair of classes and for each class against the walls, and the
/// particle pairs' constants as rows of numbers for the pair kernel.
#[derive(Clone, Debug)]
pub struct PairTable<P> {
    classes: usize,
    particle: Vec<P>,
    numbers: Vec<[f64; PAIR_NUMBERS]>,
    uniform: [Option<f64>; PAIR_NUMBERS],
    wall: Vec<P>,
}

impl<P: Copy> PairTable<P> {
    /// Builds the table by calling `make` for every (class, partner) combination, and
    /// `numbers` for the rows of each particle pair.
    pub fn build(
        sides: &[Side],
        wall: Material,
        make: impl Fn(&Side, &Partner) -> P,
        numbers: impl Fn(&P) -> [f64; PAIR_NUMBERS],
    ) -> Self {
        let mut particle = Vec::with_capacity(sides.len() * sides.len());
        for a in sides {
            for b in sides {
                particle.push(make(a, &Partner::Particle(*b)));
            }
        }
        let wall = sides.iter().map(|a| make(a, &Partner::Wall(wall))).collect();
        let numbers: Vec<[f64; PAIR_NUMBERS]> = particle.iter().map(numbers).collect();
        let uniform = std::array::from_fn(|k| {
            let first = numbers.first().map(|row| row[k]);
            first.filter(|v| numbers.iter().all(|row| row[k].to_bits() == v.to_bits()))
        });
        PairTable {
            classes: sides.len(),
            numbers,
            uniform,
            particle,
            wall,
        }
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// The rows of numbers of the particle pairs, indexed by c_i × classes + c_j.
    pub fn particle_numbers(&self) -> &[[f64; PAIR_NUMBERS]] {
        &self.numbers
    }

    /// For each number of the rows, its value where every particle pair has the same (the
    /// pair kernel then needs no gather for it), or `None`.
    pub fn uniform_numbers(&self) -> &[Option<f64>; PAIR_NUMBERS] {
        &self.uniform
    }

    /// The constants of a particle pair of classes `a` and `b`.
    #[inline]
    pub fn particle(&self, a: u16, b: u16) -> &P {
        &self.particle[a as usize * self.classes + b as usize]
    }

    /// The constants of class `a` against the walls.
    #[inline]
    pub fn wall(&self, a: u16) -> &P {
        &self.wall[a as usize]
    }
}

/// The case's choice of contact law, with its parameters. This is the one place where a
/// model name becomes a law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel {
    /// The paper's linear Voigt model (eqs. 4–10).
    Voigt {
        /// How k and c are found.
        stiffness: VoigtStiffness,
        /// Coulomb friction coefficient μ (docs/physics.md: 0.4).
        friction: f64,
        /// Clamp the total normal force (spring plus dashpot) at zero. The paper only
        /// forbids a tensile spring, letting the dashpot pull (docs/physics.md §3).
        clamp_tension: bool,
    },
    /// The paper's Voigt model with eq. 13's stiffness at each contact's own load (eq. 12):
    /// Hertz's spring, critically damped at its load ([`own_load`]).
    OwnLoad {
        /// Damping ratio ζ of the normal mode (1 in eq. 15).
        damping_ratio: f64,
        /// Coulomb friction coefficient μ.
        friction: f64,
        /// Clamp the total normal force at zero, as in [`ContactModel::Voigt`].
        clamp_tension: bool,
    },
    /// Nonlinear Hertz normal force with Mindlin's no-slip tangential stiffness and the
    /// restitution-based damping of Tsuji et al. (1992) as used by EDEM and LIGGGHTS.
    HertzMindlin {
        /// Normal coefficient of restitution e (1: elastic).
        restitution: f64,
        /// Coulomb friction coefficient μ.
        friction: f64,
    },
}

/// Work on the pair table of whichever law a case chose, written once and generic over the
/// law (the pattern of the lanes' `LaneTask`): the force stage, the stable step, the elastic
/// energy and the force budget are each one of these, and [`Contacts::run`] is the one place
/// that matches on the law.
pub trait TableTask {
    /// What the work gives.
    type Output;
    /// Does the work with law `L` and its pair table.
    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) -> Self::Output;
}

/// The registration table of the laws: each line a variant of [`Contacts`] and the law whose
/// pair table it holds. A new law is its file, a [`ContactModel`] variant with its arm in
/// [`ContactModel::pair_table`], and its line here.
macro_rules! laws {
    ($($(#[$doc:meta])* $variant:ident => $law:ty),* $(,)?) => {
        /// The pair table of the chosen law; the time loop dispatches on it once per step
        /// ([`Contacts::run`]).
        #[derive(Clone, Debug)]
        pub enum Contacts {
            $($(#[$doc])* $variant(PairTable<<$law as ContactLaw>::Pair<f64>>),)*
        }

        impl Contacts {
            /// Runs `task` with the chosen law and its table.
            #[inline]
            pub fn run<T: TableTask>(&self, task: T) -> T::Output {
                match self {
                    $(Contacts::$variant(table) => task.run::<$law>(table),)*
                }
            }
        }
    };
}

laws! {
    /// Voigt pair constants.
    Voigt => Voigt,
    /// Own-load Voigt pair constants.
    OwnLoad => OwnLoad,
    /// Hertz–Mindlin pair constants.
    HertzMindlin => HertzMindlin,
}

impl ContactModel {
    /// Computes the pair constants of every class pair and class–wall pair.
    pub fn pair_table(&self, sides: &[Side], wall: Material) -> Contacts {
        match *self {
            ContactModel::Voigt {
                stiffness,
                friction,
                clamp_tension,
            } => Contacts::Voigt(PairTable::build(
                sides,
                wall,
                |a, b| Voigt::pair(&stiffness, friction, clamp_tension, a, b),
                Voigt::numbers,
            )),
            ContactModel::OwnLoad {
                damping_ratio,
                friction,
                clamp_tension,
            } => Contacts::OwnLoad(PairTable::build(
                sides,
                wall,
                |a, b| OwnLoad::pair(damping_ratio, friction, clamp_tension, a, b),
                OwnLoad::numbers,
            )),
            ContactModel::HertzMindlin { restitution, friction } => Contacts::HertzMindlin(PairTable::build(
                sides,
                wall,
                |a, b| HertzMindlin::pair(restitution, friction, a, b),
                HertzMindlin::numbers,
            )),
        }
    }

    /// The friction coefficient.
    pub fn friction(&self) -> f64 {
        match *self {
            ContactModel::Voigt { friction, .. }
            | ContactModel::OwnLoad { friction, .. }
            | ContactModel::HertzMindlin { friction, .. } => friction,
        }
    }
}

/// Rotates a tangential spring into the tangent plane of normal `n`, keeping its length (the
/// contact frame turns with the pair; docs/physics.md §3): the spring is projected onto the plane
/// and scaled back by √q, q = |ξ|²/|ξ_p|² ≥ 1. A zero spring stays zero, and a spring along
/// the normal (within [`ALONG_NORMAL`]) becomes zero: its projection is rounding, which has
/// no direction to scale back. The pair kernel does the same with the separation in place of
/// `n`, sharing one division with the normal's (`world/pairs.rs`).
#[inline(always)]
pub fn rotate_into_tangent_plane<R: Real>(spring: &mut Vector3<R>, n: &Vector3<R>) {
    let length2 = spring.dot(spring);
    let projected = *spring - n * spring.dot(n);
    let p2 = projected.dot(&projected);
    let zero = R::splat(0.0);
    // A spring that is not turned takes q = 1 and is zeroed.
    let turned = p2.gt(R::splat(ALONG_NORMAL) * length2);
    let q = R::select(turned, length2 / p2, R::splat(1.0));
    *spring = projected * R::select(turned, sqrt_near_one(q), zero);
}

/// √q for the rescaling of a turned spring, q ≥ 1 (up to rounding).
///
/// The normal turns little in a step, so q is within [`NEAR_ONE`] of one in nearly every
/// contact, and there √q is q/√q with 1/√q from two Newton steps started at one: the error of
/// 1/√q falls from (q − 1)/2 to below 0.2 (q − 1)⁴ < 1e-16, the rounding of the steps. Square
/// roots and divisions share one unit of the processor, which the pair kernel keeps busy; the
/// exact root is computed only where some lane turned further, and kept in those lanes alone,
/// so that a lane's result does not depend on the contacts beside it (a lane of NaN takes the
/// steps and stays NaN).
#[inline(always)]
pub fn sqrt_near_one<R: Real>(q: R) -> R {
    let (half_q, three_halves) = (R::splat(0.5) * q, R::splat(1.5));
    let y = three_halves - half_q;
    let y = y * (three_halves - half_q * y * y);
    let steps = q * y;
    let far = q.gt(R::splat(1.0 + NEAR_ONE));
    if R::any(far) {
        R::select(far, q.sqrt(), steps)
    } else {
        steps
    }
}

/// The largest |ξ_p|²/|ξ|² of a spring taken to lie along the normal: a projection onto the
/// tangent plane shorter than 1e-12 of the spring's length is within 1e4 times the rounding
/// of the projection (a few times 1e-16 of the length), and has no direction to keep.
pub const ALONG_NORMAL: f64 = 1e-24;

/// The largest q − 1 for which [`sqrt_near_one`] takes Newton steps: a turn of the normal by
/// up to about 0.01 rad in one step.
pub const NEAR_ONE: f64 = 1e-4;

/// Advances the tangential spring and applies Coulomb's limit to it (eqs. 8–9): the spring,
/// already in the tangent plane, is extended by `vt · dt`, and, when its elastic force `kt |ξ|`
/// exceeds `limit` (N), truncated to it; a sliding contact carries the limit force alone,
/// without the dashpot. Returns the tangential force on i in N.
#[inline(always)]
pub fn tangential_force<R: Real>(
    spring: &mut Vector3<R>,
    g: &Geometry<R>,
    kt: R,
    ct: R,
    limit: R,
    dt: R,
) -> Vector3<R> {
    *spring += g.tangential_velocity * dt;
    let elastic2 = kt * kt * spring.dot(spring);
    let sliding = elastic2.gt(limit * limit);
    // The cap's scale is below one exactly where the contact slides and exactly one
    // elsewhere (√(fl(x²)) = x), so it is computed only where some lane slides; written as a
    // minimum, not a choice, so that the lanes compute it at once instead of branching.
    if R::any(sliding) {
        *spring *= (limit / elastic2.sqrt()).min(R::splat(1.0));
    }
    // −ξ k_t written as ξ (−k_t): the same bits (a product's sign is its factors' sign
    // product), and no negation of a vector, which the lanes' compilers do not inline.
    *spring * -kt - g.tangential_velocity * R::select(sliding, R::splat(0.0), ct)
}

#[cfg(test)]
pub(crate) mod tests {
    //! The turn of a spring into the tangent plane keeps its length and leaves it in the plane,
    //! and the Newton root it uses near one is the square root to two units in the last place
    //! (the rounding of its five operations). Seeded random springs and normals; the normal
    //! turns by up to 0.02 rad, so that both the Newton steps and the exact root are taken.

    use super::*;
    use crate::lanes::F64x4;
    use crate::Vec3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random spring of 1 nm to 1 mm in the tangent plane of a random normal, and the unit
    /// normal of the next step, turned from it by up to 0.02 rad: for the tests of the turn
    /// here and in the pair kernel.
    pub(crate) fn turned_contact(rng: &mut ChaCha8Rng) -> (Vec3, Vec3) {
        let old = unit(rng);
        let spring = old.cross(&unit(rng)).normalize() * rng.gen_range(1e-9..1e-3);
        (spring, (old + unit(rng) * rng.gen_range(0.0..0.02)).normalize())
    }

    /// A random unit vector.
    pub(crate) fn unit(rng: &mut ChaCha8Rng) -> Vec3 {
        Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        )
        .normalize()
    }

    #[test]
    fn newton_root_near_one_is_the_square_root_to_two_ulps() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..100_000 {
            let q = 1.0 + rng.gen_range(-4.0 * f64::EPSILON..2.0 * NEAR_ONE);
            let exact = q.sqrt();
            assert!(
                (sqrt_near_one(q) - exact).abs() <= 2.0 * f64::EPSILON * exact,
                "q = {q:e}: {} against {exact}",
                sqrt_near_one(q)
            );
        }
    }

    /// Each lane takes the Newton steps or the exact root by its own q alone, whatever the
    /// other lanes hold: a batch of contacts with one that turned far must give the others the
    /// bits they get alone (and so the same bits with 16, 8 or 4 lanes).
    #[test]
    fn a_lane_near_one_keeps_its_newton_root_beside_a_lane_that_turned_far() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // Values whose Newton root differs from the correctly rounded one in the last bit.
        let near: Vec<f64> = std::iter::repeat_with(|| 1.0 + rng.gen_range(0.0..NEAR_ONE))
            .filter(|&q| sqrt_near_one(q) != q.sqrt())
            .take(3)
            .collect();
        let lanes = F64x4([near[0], 1.5, near[1], near[2]]);
        let root = sqrt_near_one(lanes);
        for (l, &q) in lanes.0.iter().enumerate() {
            assert_eq!(root.0[l].to_bits(), sqrt_near_one(q).to_bits(), "lane {l}, q = {q}");
        }
    }

    #[test]
    fn a_turned_spring_keeps_its_length_and_lies_in_the_plane() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..10_000 {
            let (spring, n) = turned_contact(&mut rng);
            let mut turned = spring;
            rotate_into_tangent_plane(&mut turned, &n);
            let length = spring.norm();
            assert!((turned.norm() - length).abs() <= 4.0 * f64::EPSILON * length);
            assert!(turned.dot(&n).abs() <= 4.0 * f64::EPSILON * length);
        }
        let n = unit(&mut rng);
        for (spring, what) in [
            (Vec3::zeros(), "a zero spring"),
            (n * 1e-4, "a spring along the normal"),
        ] {
            let mut turned = spring;
            rotate_into_tangent_plane(&mut turned, &n);
            assert_eq!(turned, Vec3::zeros(), "{what} becomes zero");
        }
    }
}
