//! Numbering the grains anew changes no physics: a snapshot renumbered and resumed has the
//! same contacts, and every grain feels the same force and torque as in the world it came
//! from, to rounding. The renumbered world sums each grain's contacts in another order, so
//! the forces may differ in their last bits, and only there: the tolerance is 1e-12 of the
//! largest force (or torque) of the scene, some thousand times the rounding of a sum of a
//! dozen contacts, and far below what a spring carried to the wrong pair or with the wrong
//! sign would change (a tangential force, up to μ times a normal one). Renumbering back gives
//! the original snapshot to the bit.
//!
//! The scene: a seeded bed of 300 small and 20 large grains stirred at random over the bed
//! wall, run until contacts carry tangential springs; then the order is reversed (every pair
//! swaps its first and second grain) and, separately, shuffled with a seed.

mod common;

use dem::bed::{grid_bed, GridLayout};
use dem::{QuiescentFluid, Snapshot, Vec3, World};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

/// The stirred bed after 200 steps, and its snapshot.
fn stirred() -> (World, Snapshot) {
    let classes = common::small_and_large();
    let layout = GridLayout {
        counts: vec![300, 20],
        length: 0.05,
        width: 0.04,
        gap: 0.0,
        jitter: 0.3,
        seed: 3,
    };
    let mut state = grid_bed(&classes, &layout).expect("the grid fits");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for v in &mut state.velocity {
        *v = Vec3::new(rng.gen_range(-0.1..0.1), 0.0, rng.gen_range(-0.1..0.1));
    }
    let probe = World::new(common::bed_wall_config(1e-12), classes.clone(), state.clone()).expect("a valid set-up");
    let config = common::bed_wall_config(probe.stability().dt_allowed());
    let mut world = World::new(config, classes, state).expect("a valid set-up");
    world.run(200, &QuiescentFluid).expect("the stir runs");
    let snapshot = world.snapshot();
    (world, snapshot)
}

/// The largest norm of a list of vectors.
fn largest(v: &[Vec3]) -> f64 {
    v.iter().map(|x| x.norm()).fold(0.0, f64::max)
}

#[test]
fn a_renumbered_world_feels_the_same_forces() {
    let (world, snapshot) = stirred();
    let sliding = snapshot.pair_springs.iter().filter(|(_, _, s)| s.norm() > 0.0).count();
    assert!(sliding >= 50, "the stir must leave springs to carry over ({sliding})");
    let n = snapshot.state.len();
    let mut shuffled: Vec<usize> = (0..n).collect();
    shuffled.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(9));
    for (what, order) in [("reversed", (0..n).rev().collect::<Vec<_>>()), ("shuffled", shuffled)] {
        let renumbered = snapshot.renumbered(&order);
        let mut back = vec![0; n];
        for (k, &p) in order.iter().enumerate() {
            back[p] = k;
        }
        let mut again = renumbered.renumbered(&back);
        again.pair_springs.sort_by_key(|&(i, j, _)| (i, j));
        assert!(again == snapshot, "{what}: renumbering back must give the snapshot");

        let mut original = World::resume(world.config().clone(), world.classes().to_vec(), snapshot.clone())
            .expect("the snapshot resumes");
        let mut moved = World::resume(world.config().clone(), world.classes().to_vec(), renumbered)
            .unwrap_or_else(|e| panic!("{what}: the renumbered snapshot must resume: {e}"));
        assert_eq!(moved.contact_count(), original.contact_count(), "{what}: contacts");
        original.step(&QuiescentFluid).expect("a step");
        moved.step(&QuiescentFluid).expect("a step");
        let (f, t) = (largest(original.forces()), largest(original.torques()));
        for (k, &p) in order.iter().enumerate() {
            let df = (moved.forces()[k] - original.forces()[p]).norm();
            let dt = (moved.torques()[k] - original.torques()[p]).norm();
            assert!(
                df <= 1e-12 * f,
                "{what}: grain {p} (now {k}): force differs by {df:e} N of {f:e}"
            );
            assert!(
                dt <= 1e-12 * t,
                "{what}: grain {p} (now {k}): torque differs by {dt:e} N m of {t:e}"
            );
        }
    }
}
