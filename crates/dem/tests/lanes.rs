//! The pair kernel computes several contacts at once (here the portable `F64x4` lanes; the
//! AVX2 and AVX-512 lanes are compared with these in `determinism.rs`); the walls, the budget
//! and the stability analysis compute one (`f64`). Both run the same generic law, so a
//! contact must give the same bits in a lane as alone: the tolerance is zero. Checked for both laws
//! over seeded random contacts that cover first touch (zero spring), sticking and gross
//! sliding, approach and separation, with four different pairs of constants in the lanes.

use dem::contact::{ContactLaw, Geometry, HertzPair, VoigtPair};
use dem::lanes::{self, F64x4, Lanes};
use dem::{HertzMindlin, Vec3, Voigt};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const LANES: usize = F64x4::N;

/// A random unit normal, overlap (m), approach speed (m/s), tangential velocity (m/s) and
/// spring (m): a third of the springs are zero (first touch), the rest up to 1 mm, long
/// enough for many to slide.
fn random_contact(rng: &mut ChaCha8Rng) -> (Geometry, Vec3) {
    let unit = |rng: &mut ChaCha8Rng| {
        Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        )
    };
    let normal = unit(rng).normalize();
    let velocity = unit(rng) * 0.2;
    let spring = if rng.gen_bool(1.0 / 3.0) {
        Vec3::zeros()
    } else {
        unit(rng) * 1e-3
    };
    let normal_speed = velocity.dot(&normal);
    let geometry = Geometry {
        normal,
        overlap: rng.gen_range(1e-6..5e-4),
        normal_speed,
        tangential_velocity: velocity - normal * normal_speed,
    };
    (geometry, spring)
}

/// Computes `LANES` random contacts alone and in lanes, with the pair constants `pairs`, and
/// asserts that forces and springs agree bit for bit; returns how many slid.
fn compare<L: ContactLaw>(pairs: [L::Pair<f64>; LANES], rng: &mut ChaCha8Rng) -> usize {
    let dt = 1e-4;
    let contacts: [(Geometry, Vec3); LANES] = std::array::from_fn(|_| random_contact(rng));
    let lanes_geometry = Geometry {
        normal: lanes::gather(|l| contacts[l].0.normal),
        overlap: F64x4::from_fn(|l| contacts[l].0.overlap),
        normal_speed: F64x4::from_fn(|l| contacts[l].0.normal_speed),
        tangential_velocity: lanes::gather(|l| contacts[l].0.tangential_velocity),
    };
    let mut lanes_spring: Vector3<F64x4> = lanes::gather(|l| contacts[l].1);
    let together = L::force(
        &L::lanes(&pairs),
        &lanes_geometry,
        &mut lanes_spring,
        F64x4([dt; LANES]),
    );
    let mut slid = 0;
    for l in 0..LANES {
        let (geometry, mut spring) = contacts[l];
        let before = spring;
        let alone = L::force(&pairs[l], &geometry, &mut spring, dt);
        assert_eq!(lanes::lane(&together.force, l), alone.force, "force of lane {l}");
        assert_eq!(
            lanes::lane(&together.tangential, l),
            alone.tangential,
            "tangential force of lane {l}"
        );
        assert_eq!(lanes::lane(&lanes_spring, l), spring, "spring of lane {l}");
        let extended = before.norm() + geometry.tangential_velocity.norm() * dt;
        if spring.norm() < 0.999 * extended {
            slid += 1;
        }
    }
    slid
}

#[test]
fn a_contact_in_a_lane_gives_the_bits_it_gives_alone() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut voigt_slid, mut hertz_slid) = (0, 0);
    for _ in 0..2000 {
        let voigt: [VoigtPair; LANES] = std::array::from_fn(|_| VoigtPair {
            kn: rng.gen_range(50.0..500.0),
            kt: rng.gen_range(20.0..200.0),
            cn: rng.gen_range(0.0..0.05),
            ct: rng.gen_range(0.0..0.02),
            friction: rng.gen_range(0.1..0.8),
            clamp_tension: true,
        });
        voigt_slid += compare::<Voigt>(voigt, &mut rng);
        let hertz: [HertzPair; LANES] = std::array::from_fn(|_| HertzPair {
            e_star: rng.gen_range(1e5..1e6),
            g_star: rng.gen_range(4e4..4e5),
            r_star: rng.gen_range(1e-3..8e-3),
            m_star: rng.gen_range(1e-5..1e-3),
            damping: rng.gen_range(0.0..1.5),
            friction: rng.gen_range(0.1..0.8),
        });
        hertz_slid += compare::<HertzMindlin>(hertz, &mut rng);
    }
    // Both regimes of the Coulomb cap must have been exercised for the comparison to mean
    // anything: some contacts slide, most do not.
    for slid in [voigt_slid, hertz_slid] {
        assert!(slid > 500 && slid < 7500, "{slid} of 8000 contacts slid");
    }
}
