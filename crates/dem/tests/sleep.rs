//! Sleeping grains (`dem::sleep`): a settled bed falls asleep and its sleepers keep their
//! bits; a grain dropped on it wakes the sleepers it hits, and only those near it; the flow
//! wakes the sleepers it reaches and no others; and a run with sleepers is the same to the
//! bit on any thread count and instruction set, and when stopped at a snapshot and resumed.
//!
//! The scene is 800 small grains of the paper's material (about nine layers) on a seeded grid
//! in a small periodic flume, settled under a background damping and then run without it,
//! with the paper's Voigt law in still water. Such a bed never rests completely: a quarter
//! of its grains rattle at about 1e-3 m/s and fall asleep and wake in turn, so the waking
//! tests compare with a control run of the same bed left alone. The comparisons of bits have
//! zero tolerance, as the engine promises; the counts (most of a settled bed asleep, waking
//! only near a disturbance) are loose bounds of what the scene shows, each far from its
//! failure.

mod common;

use dem::bed::{grid_bed, GridLayout};
use dem::{Domain, FluidField, LaneSet, ParticleClass, ParticleState, QuiescentFluid, Sleep, Snapshot, Vec3, World};

const LENGTH: f64 = 0.06;
const WIDTH: f64 = 0.04;

fn classes() -> Vec<ParticleClass> {
    common::classes(&[("small", common::SMALL)])
}

/// The paper's set-up in the flume at the step the engine allows, with a background damping
/// rate `damping` (1/s).
fn config(damping: f64) -> dem::Config {
    let mut config = dem::Config {
        background_damping: damping,
        ..dem::presets::paper_config(1e-12, Vec3::new(0.0, -9.81, 0.0), Domain::flume(LENGTH, WIDTH))
    };
    config.dt = World::stability_of(&config, &classes(), false)
        .expect("a valid set-up")
        .dt_allowed();
    config
}

/// Sleep at 1 mm/s over 10 ms, anywhere below `ceiling` (m).
fn sleep(ceiling: f64) -> Sleep {
    Sleep {
        speed: 1e-3,
        window: 0.01,
        ceiling,
    }
}

/// The scene settled for 1 s under damping, as a snapshot to start the tests from (its
/// median grain speed is then below 1e-4 m/s).
fn settled() -> Snapshot {
    let layout = GridLayout {
        counts: vec![800],
        length: LENGTH,
        width: WIDTH,
        gap: 0.0,
        jitter: 0.3,
        seed: 3,
    };
    let state = grid_bed(&classes(), &layout).expect("the grid fits the flume");
    let config = config(50.0);
    let steps = (1.0 / config.dt) as u64;
    let mut world = World::new(config, classes(), state).expect("a valid scene");
    world.run(steps, &QuiescentFluid).expect("the bed settles");
    world.snapshot()
}

/// The settled bed run undamped with sleep below `ceiling` for `seconds`.
fn asleep_for(snapshot: Snapshot, ceiling: f64, seconds: f64) -> World {
    let config = config(0.0);
    let steps = (seconds / config.dt) as u64;
    let mut world = World::resume(config, classes(), snapshot).expect("the snapshot fits");
    world.set_sleep(Some(sleep(ceiling)));
    world.run(steps, &QuiescentFluid).expect("the bed rests");
    world
}

/// One grain's bits: its position, velocity and angular velocity, whether it sleeps and its
/// quiet count.
type GrainBits = ([u64; 9], bool, u32);

/// The bits of every position, velocity and angular velocity, and each grain's sleep.
fn bits(world: &World) -> Vec<GrainBits> {
    let (s, sleep) = (world.state(), world.sleep_state());
    (0..s.len())
        .map(|p| {
            let (x, v, w) = (s.position[p], s.velocity[p], s.angular_velocity[p]);
            (
                [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z].map(f64::to_bits),
                sleep.asleep[p],
                sleep.quiet_steps[p],
            )
        })
        .collect()
}

#[test]
fn a_settled_bed_falls_asleep_and_its_sleepers_keep_their_bits() {
    let mut world = asleep_for(settled(), 1.0, 0.1);
    let n = world.state().len();
    let sleepers = world.sleep_state().sleepers();
    assert!(sleepers > n / 2, "only {sleepers} of {n} grains sleep");
    let before = bits(&world);
    let mut throughout: Vec<bool> = world.sleep_state().asleep.clone();
    for _ in 0..(0.05 / world.config().dt) as u64 {
        world.step(&QuiescentFluid).unwrap();
        for (t, &a) in throughout.iter_mut().zip(&world.sleep_state().asleep) {
            *t &= a;
        }
    }
    let after = bits(&world);
    let still: Vec<usize> = (0..n).filter(|&p| throughout[p]).collect();
    assert!(still.len() > n / 4, "only {} grains slept throughout", still.len());
    for &p in &still {
        assert_eq!(
            before[p].0, after[p].0,
            "grain {p} slept throughout but its bits changed"
        );
    }
    for p in (0..n).filter(|&p| after[p].1) {
        assert_eq!(world.state().velocity[p], Vec3::zeros(), "sleeper {p} has a velocity");
    }
}

/// The run of `snapshot` with sleep everywhere, from a world resumed from it.
fn resumed_with_sleep(snapshot: Snapshot) -> World {
    let mut world = World::resume(config(0.0), classes(), snapshot).unwrap();
    world.set_sleep(Some(sleep(1.0)));
    world
}

/// The sleeping bed with a grain dropped onto it at 0.1 m/s, a diameter above the middle of
/// its top, against the same bed without it (the control: appended last, the new grain
/// changes no other grain's bits until it touches one). The sleepers the impact woke are
/// those awake in the first run and asleep in the control; every grain the dropped grain
/// touches is awake, and none of those it woke lies beyond 8 diameters 30 steps after the
/// impact (the scene shows up to 5.4).
#[test]
fn a_grain_dropped_on_a_sleeping_bed_wakes_the_sleepers_it_hits_and_not_the_far_ones() {
    let bed = asleep_for(settled(), 1.0, 0.1).snapshot();
    let mut control = resumed_with_sleep(bed.clone());
    let mut snapshot = bed;
    let top = snapshot.state.position.iter().map(|x| x.y).fold(0.0, f64::max);
    let d = common::SMALL;
    let drop = Vec3::new(LENGTH / 2.0, top + d, WIDTH / 2.0);
    snapshot
        .state
        .push_moving(0, drop, Vec3::new(0.0, -0.1, 0.0), Vec3::zeros());
    snapshot.force.push(Vec3::zeros());
    snapshot.torque.push(Vec3::zeros());
    let walls = snapshot.wall_springs.len() / (snapshot.state.len() - 1);
    snapshot.wall_springs.extend(std::iter::repeat_n(Vec3::zeros(), walls));
    snapshot.sleep.asleep.push(false);
    snapshot.sleep.quiet_steps.push(0);
    let mut world = resumed_with_sleep(snapshot);
    let dropped = world.state().len() - 1;
    let touching = |w: &World| -> Vec<usize> {
        let x = w.state().position[dropped];
        (0..dropped)
            .filter(|&p| (w.state().position[p] - x).norm() < d)
            .collect()
    };
    let mut impact = None;
    for step in 0..(0.1 / world.config().dt) as u64 {
        world.step(&QuiescentFluid).unwrap();
        control.step(&QuiescentFluid).unwrap();
        if impact.is_none() && !touching(&world).is_empty() {
            impact = Some(step);
        }
        if impact.is_some_and(|i| step == i + 30) {
            break;
        }
    }
    assert!(impact.is_some(), "the dropped grain never reached the bed");
    for p in touching(&world) {
        assert!(
            !world.sleep_state().asleep[p],
            "grain {p}, hit by the dropped grain, sleeps"
        );
    }
    let x = world.state().position[dropped];
    let woken: Vec<usize> = (0..dropped)
        .filter(|&p| !world.sleep_state().asleep[p] && control.sleep_state().asleep[p])
        .collect();
    assert!(!woken.is_empty(), "the impact woke no sleeper");
    let far: Vec<(usize, f64)> = woken
        .iter()
        .map(|&p| (p, (world.state().position[p] - x).norm() / d))
        .filter(|&(_, r)| r > 8.0)
        .collect();
    assert!(
        far.is_empty(),
        "sleepers far from the impact woke (grain, diameters): {far:?}"
    );
    assert!(
        (0..dropped).any(|p| (world.state().position[p] - x).norm() > 8.0 * d && world.sleep_state().asleep[p]),
        "the scene has sleepers far from the impact"
    );
}

/// A uniform stream of 0.1 m/s above `level` (m) from time `from` (s) on, still water
/// elsewhere.
struct Rising {
    level: f64,
    from: f64,
}

impl FluidField for Rising {
    fn velocity(&self, _: usize, x: &Vec3, time: f64) -> Vec3 {
        if time >= self.from && x.y > self.level {
            Vec3::new(0.1, 0.0, 0.0)
        } else {
            Vec3::zeros()
        }
    }
}

/// The sleeping bed with a stream over its top two diameters from the second step on,
/// against the same bed in still water (the control). After that step every sleeper in the
/// stream has woken (the drag on it, |F| τ/m = 4e-3 m/s, is four times the threshold), and
/// none more than 2.5 diameters below it woke that the control did not wake (the sleepers
/// touching a woken one wake with it, one diameter deep).
#[test]
fn the_flow_wakes_the_sleepers_it_reaches_and_no_others() {
    let bed = asleep_for(settled(), 1.0, 0.1).snapshot();
    let top = bed.state.position.iter().map(|x| x.y).fold(0.0, f64::max);
    let level = top - 2.0 * common::SMALL;
    let asleep_before = bed.sleep.asleep.clone();
    let mut control = resumed_with_sleep(bed.clone());
    let mut world = resumed_with_sleep(bed);
    let flow = Rising {
        level,
        from: world.time() + 1.5 * world.config().dt,
    };
    world.run(2, &flow).unwrap();
    control.run(2, &QuiescentFluid).unwrap();
    let s = world.state();
    let reached: Vec<usize> = (0..s.len())
        .filter(|&p| asleep_before[p] && s.position[p].y > level)
        .collect();
    assert!(!reached.is_empty(), "the scene has sleepers in the flow");
    for &p in &reached {
        assert!(!world.sleep_state().asleep[p], "sleeper {p} in the flow still sleeps");
    }
    let deep: Vec<usize> = (0..s.len())
        .filter(|&p| asleep_before[p] && s.position[p].y < level - 2.5 * common::SMALL)
        .collect();
    assert!(!deep.is_empty(), "the scene has sleepers deep below the flow");
    for p in deep {
        assert_eq!(
            world.sleep_state().asleep[p],
            control.sleep_state().asleep[p],
            "sleeper {p}, {:.1} diameters below the flow, woke with it",
            (level - s.position[p].y) / common::SMALL
        );
    }
}

/// Runs the settled bed with sleep in a pool of `threads` threads on lane set `lanes` for
/// 0.08 s, stopping at a snapshot at 0.05 s and resuming from it where `resume` is set.
fn run_with_sleep(threads: usize, lanes: LaneSet, resume: bool) -> (Vec<GrainBits>, usize, u64) {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let snapshot = settled();
            let top = snapshot.state.position.iter().map(|x| x.y).fold(0.0, f64::max);
            // Sleep below the top layer, with a stream over it, so that grains wake and fall
            // asleep while the test runs.
            let (ceiling, flow) = (
                top - 1.5 * common::SMALL,
                Rising {
                    level: top - common::SMALL,
                    from: 0.0,
                },
            );
            let config = config(0.0);
            let mut world = World::resume(config.clone(), classes(), snapshot).unwrap();
            world.set_lanes(lanes).unwrap();
            world.set_sleep(Some(sleep(ceiling)));
            let (first, second) = ((0.05 / config.dt) as u64, (0.03 / config.dt) as u64);
            world.run(first, &flow).unwrap();
            let sleepers = world.sleep_state().sleepers();
            if resume {
                let mut resumed = World::resume(config, classes(), world.snapshot()).unwrap();
                resumed.set_lanes(lanes).unwrap();
                resumed.set_sleep(Some(sleep(ceiling)));
                world = resumed;
            }
            let builds = world.neighbours().builds;
            world.run(second, &flow).unwrap();
            (bits(&world), sleepers, world.neighbours().builds - builds)
        })
}

#[test]
fn a_run_with_sleepers_is_the_same_on_any_thread_count_lane_set_and_after_a_resume() {
    let (reference, sleepers, builds) = run_with_sleep(1, LaneSet::Portable, false);
    let n = reference.len();
    assert!(sleepers > n / 2, "only {sleepers} of {n} grains sleep at the snapshot");
    assert!(builds > 0, "the neighbour list must be rebuilt after the snapshot");
    let mut runs = vec![("2 threads", run_with_sleep(2, LaneSet::Portable, false).0)];
    runs.push(("resumed", run_with_sleep(1, LaneSet::Portable, true).0));
    for set in [LaneSet::Avx2, LaneSet::Avx512].into_iter().filter(|s| s.available()) {
        runs.push((set.name(), run_with_sleep(2, set, true).0));
    }
    for (name, bits) in runs {
        let first = reference.iter().zip(&bits).position(|(a, b)| a != b);
        assert_eq!(first, None, "{name}: first differing grain");
    }
}

/// Resuming keeps the sleepers asleep only when sleep is given again: a world resumed
/// without it integrates every grain.
#[test]
fn a_world_without_sleep_integrates_every_grain() {
    let world = asleep_for(settled(), 1.0, 0.1);
    let snapshot = world.snapshot();
    assert!(snapshot.sleep.sleepers() > 0 && !snapshot.kept_pairs.is_empty());
    let mut resumed = World::resume(config(0.0), classes(), snapshot).unwrap();
    resumed.set_sleep(None);
    assert_eq!(resumed.sleep_state().sleepers(), 0);
    let state: &ParticleState = resumed.state();
    let before = state.position.clone();
    resumed.run(200, &QuiescentFluid).unwrap();
    let moved = before
        .iter()
        .zip(&resumed.state().position)
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > before.len() / 2, "only {moved} grains moved once awake");
}
