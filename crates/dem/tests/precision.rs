//! Mixed precision (`Precision::Mixed`: the pair's geometry and contact law in `f32`,
//! positions, velocities, springs and sums in `f64`). From the same state, one force stage
//! in mixed precision gives every grain's force within 1e-4 of the largest grain force of
//! the double stage: single precision carries 6e-8 relative, and an overlap, the difference
//! of a reach of 5e-3 m and a distance, loses about three digits of it (overlaps of 1e-5 m).
//! And a mixed run is, like a double one, the same to the bit on any thread count and
//! instruction set (each lane is the IEEE single operation, whatever the lane count), and
//! when stopped at a snapshot and resumed (the snapshot holds the `f64` state, as in double).
//!
//! The scene is a few hundred grains of the paper's three sizes on a seeded grid in a small
//! periodic flume, the paper's Voigt law in still water, stirred at ±0.1 m/s and run for a few
//! hundred steps so that contacts with springs, walls and the periodic boundary all act.

mod common;

use dem::{Config, Domain, LaneSet, ParticleClass, Precision, QuiescentFluid, Snapshot, Vec3, World};

const LENGTH: f64 = 0.06;
const WIDTH: f64 = 0.04;

fn classes() -> Vec<ParticleClass> {
    common::classes(&[("small", 5.15e-3), ("middle", 9.88e-3), ("large", 15.6e-3)])
}

fn config(precision: Precision) -> Config {
    let mut config = Config {
        precision,
        ..dem::presets::paper_config(1e-12, Vec3::new(0.0, -9.81, 0.0), Domain::flume(LENGTH, WIDTH))
    };
    config.dt = World::stability_of(&config, &classes(), false).unwrap().dt_allowed();
    config
}

/// The stirred scene after 300 double steps.
fn stirred() -> Snapshot {
    let state = common::stirred_bed(&classes(), LENGTH, WIDTH);
    let mut world = World::new(config(Precision::Double), classes(), state).unwrap();
    world.run(300, &QuiescentFluid).unwrap();
    world.snapshot()
}

#[test]
fn a_mixed_force_stage_is_the_double_one_within_single_precision() {
    let start = stirred();
    let forces = |precision| {
        let mut world = World::resume(config(precision), classes(), start.clone()).unwrap();
        world.step(&QuiescentFluid).unwrap();
        (world.snapshot().force, world.contact_count())
    };
    let ((double, contacts), (mixed, _)) = (forces(Precision::Double), forces(Precision::Mixed));
    assert!(contacts >= 40, "the scene must have contacts: {contacts}");
    let largest = double.iter().map(|f| f.norm()).fold(0.0, f64::max);
    let worst = double
        .iter()
        .zip(&mixed)
        .map(|(d, m)| (d - m).norm() / largest)
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-4,
        "mixed differs from double by {worst:.2e} of the largest force"
    );
    assert!(worst > 0.0, "the mixed stage must not be the double one");
}

/// The bits of every position, velocity and angular velocity.
fn bits(world: &World) -> Vec<u64> {
    let s = world.state();
    s.position
        .iter()
        .chain(&s.velocity)
        .chain(&s.angular_velocity)
        .flat_map(|v| [v.x, v.y, v.z].map(f64::to_bits))
        .collect()
}

#[test]
fn a_mixed_run_is_the_same_on_any_thread_count_and_lane_set_and_after_a_resume() {
    let start = stirred();
    let run = |threads: usize, lanes: LaneSet| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut world = World::resume(config(Precision::Mixed), classes(), start.clone()).unwrap();
                world.set_lanes(lanes).unwrap();
                world.run(200, &QuiescentFluid).unwrap();
                bits(&world)
            })
    };
    let reference = run(1, LaneSet::Portable);
    let resumed = {
        let mut world = World::resume(config(Precision::Mixed), classes(), start.clone()).unwrap();
        world.run(100, &QuiescentFluid).unwrap();
        let mut world = World::resume(config(Precision::Mixed), classes(), world.snapshot()).unwrap();
        world.run(100, &QuiescentFluid).unwrap();
        bits(&world)
    };
    let mut others = vec![("2 threads", run(2, LaneSet::Portable)), ("resumed", resumed)];
    for set in [LaneSet::Avx2, LaneSet::Avx512].into_iter().filter(|s| s.available()) {
        others.push((set.name(), run(2, set)));
    }
    for (name, bits) in others {
        assert!(bits == reference, "{name}: the mixed run differs");
    }
}
