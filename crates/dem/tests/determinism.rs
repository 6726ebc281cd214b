//! Bit-for-bit reproducibility of a run: the result must not depend on the number of rayon
//! threads, nor on whether the run was stopped at a snapshot and resumed. The engine promises
//! both (fixed-order per-particle sums over a half neighbour list, a snapshot that holds the
//! forces and tangential springs), so the tolerance is zero: every position, velocity and
//! angular velocity is compared through `f64::to_bits`.
//!
//! The scene is a few hundred grains of the paper's three sizes on a seeded grid in a small
//! periodic flume, with the paper's Voigt law (eqs. 13–15, critical damping, μ = 0.4), still
//! water with drag, and a seeded random initial stir, run for a few hundred steps of settling.
//! Each test first checks that the scene really exercised what it guards: grain–grain
//! contacts with tangential springs, wall contacts, grains crossing the periodic boundary,
//! and neighbour-list rebuilds that carry springs over. Nor may the result depend on the
//! instruction set of the pair kernel (AVX-512, AVX2 or the portable lanes), and the largest
//! overlap the engine reports for its guard must be, to the bit, the largest of the contacts
//! recomputed here from the positions.

mod common;

use dem::{Config, ContactModel, Domain, LaneSet, ParticleClass, ParticleState, QuiescentFluid, Snapshot, Vec3, World};

const LENGTH: f64 = 0.06;
const WIDTH: f64 = 0.04;
const STEPS: u64 = 300;

fn classes() -> Vec<ParticleClass> {
    common::classes(&[("small", 5.15e-3), ("middle", 9.88e-3), ("large", 15.6e-3)])
}

/// The paper's set-up: Voigt with eqs. 13–15 at the reference load of a submerged d_m grain,
/// water with C_D = 0.4, the safety factor and overlap limit of cases/paper.toml, and the
/// time step the engine allows. The skin is small so that the list is rebuilt often.
fn config() -> Config {
    let mut config = Config {
        skin: 0.1 * 5.15e-3,
        safety_factor: 0.5,
        ..dem::presets::paper_config(1e-12, Vec3::new(0.0, -9.81, 0.0), Domain::flume(LENGTH, WIDTH))
    };
    let probe = World::new(config.clone(), classes(), Default::default()).expect("the probe set-up is valid");
    config.dt = probe.stability().dt_allowed();
    config
}

/// The shared stirred bed of 424 grains ([`common::stirred_bed`]).
fn initial_state() -> ParticleState {
    common::stirred_bed(&classes(), LENGTH, WIDTH)
}

fn world() -> World {
    World::new(config(), classes(), initial_state()).expect("the scene is a valid set-up")
}

/// What a run did, for the preconditions of the tests.
#[derive(Default, Debug)]
struct Coverage {
    most_contacts: usize,
    wall_contacts: usize,
    periodic_crossings: usize,
}

/// Runs `steps` steps, recording whether contacts, walls and the periodic boundary acted.
fn run(world: &mut World, steps: u64) -> Coverage {
    let mut seen = Coverage::default();
    let radius: Vec<f64> = world.class_constants().iter().map(|c| c.radius).collect();
    for _ in 0..steps {
        let before: Vec<f64> = world.state().position.iter().map(|x| x.x).collect();
        world.step(&QuiescentFluid).expect("the scene runs without error");
        let s = world.state();
        seen.most_contacts = seen.most_contacts.max(world.contact_count());
        seen.periodic_crossings += before
            .iter()
            .zip(&s.position)
            .filter(|(a, b)| (*a - b.x).abs() > 0.5 * LENGTH)
            .count();
        seen.wall_contacts += s
            .position
            .iter()
            .zip(&s.class)
            .filter(|(x, &c)| {
                let r = radius[c as usize];
                x.y < r || x.z < r || x.z > WIDTH - r
            })
            .count();
    }
    seen
}

/// The bits of every position, velocity and angular velocity.
fn bits(world: &World) -> Vec<[u64; 9]> {
    let s = world.state();
    (0..s.len())
        .map(|p| {
            let (x, v, w) = (s.position[p], s.velocity[p], s.angular_velocity[p]);
            [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z].map(f64::to_bits)
        })
        .collect()
}

/// The bits of the whole snapshot: state, time, forces, torques and springs.
fn snapshot_bits(s: &Snapshot) -> Vec<u64> {
    let v3 = |v: &Vec3| [v.x, v.y, v.z].map(f64::to_bits);
    let mut out = vec![s.time.to_bits(), s.steps];
    for list in [
        &s.state.position,
        &s.state.velocity,
        &s.state.angular_velocity,
        &s.force,
        &s.torque,
        &s.wall_springs,
    ] {
        out.push(list.len() as u64);
        out.extend(list.iter().flat_map(v3));
    }
    out.push(s.pair_springs.len() as u64);
    for (i, j, spring) in &s.pair_springs {
        out.extend([*i as u64, *j as u64]);
        out.extend(v3(spring));
    }
    out
}

/// The first particle whose bits differ, for the failure message.
fn first_difference(a: &[[u64; 9]], b: &[[u64; 9]]) -> Option<usize> {
    a.iter().zip(b).position(|(x, y)| x != y)
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}

/// One run of the scene in a pool of some size.
struct Outcome {
    state: Vec<[u64; 9]>,
    snapshot: Vec<u64>,
    seen: Coverage,
    builds: u64,
}

#[test]
fn thread_count_gives_bit_identical_trajectory() {
    let runs: Vec<Outcome> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            in_pool(threads, || {
                let mut w = world();
                let seen = run(&mut w, STEPS);
                Outcome {
                    state: bits(&w),
                    snapshot: snapshot_bits(&w.snapshot()),
                    seen,
                    builds: w.neighbours().builds,
                }
            })
        })
        .collect();
    let Outcome {
        state,
        snapshot,
        seen,
        builds,
    } = &runs[0];
    assert!(seen.most_contacts >= 40, "the scene must have grain contacts: {seen:?}");
    assert!(seen.wall_contacts > 0, "the scene must touch the walls: {seen:?}");
    assert!(
        seen.periodic_crossings > 0,
        "grains must cross the periodic boundary: {seen:?}"
    );
    assert!(
        *builds > 2,
        "the neighbour list must be rebuilt during the run ({builds} builds)"
    );
    for (other, threads) in runs.iter().zip(1..).skip(1) {
        assert_eq!(
            first_difference(state, &other.state),
            None,
            "{threads} threads: first differing particle"
        );
        assert!(
            *snapshot == other.snapshot,
            "{threads} threads: forces or springs differ"
        );
        assert_eq!(other.builds, *builds, "{threads} threads: neighbour builds differ");
    }
}

#[test]
fn restart_gives_bit_identical_trajectory() {
    let mut straight = world();
    run(&mut straight, STEPS);
    let halfway = straight.snapshot();
    assert!(
        !halfway.pair_springs.is_empty(),
        "the snapshot must carry tangential springs"
    );
    let builds_at_half = straight.neighbours().builds;
    run(&mut straight, STEPS);
    assert!(
        straight.neighbours().builds > builds_at_half,
        "the list must be rebuilt after the snapshot, so that resumed springs are carried over"
    );

    let mut resumed = World::resume(straight.config().clone(), classes(), halfway).expect("the snapshot resumes");
    run(&mut resumed, STEPS);
    assert_eq!(resumed.steps(), straight.steps());
    assert_eq!(
        first_difference(&bits(&straight), &bits(&resumed)),
        None,
        "first differing particle"
    );
    assert!(
        snapshot_bits(&straight.snapshot()) == snapshot_bits(&resumed.snapshot()),
        "forces, torques or springs differ after the restart"
    );
}

/// A pair in the list that does not touch adds exactly zero, so a run whose list is rebuilt
/// every few steps must match, bit for bit, a run whose list is built once with a skin wide
/// enough to hold every pair that ever touches. A tangential spring lost or mixed up at a
/// rebuild would change the tangential force and show.
#[test]
fn neighbour_rebuilds_carry_springs_over_exactly() {
    // Half the run, so that no grain moves half the wide skin (6 mm) from the first list.
    let steps = STEPS / 2;
    let mut rebuilt = world();
    let seen = run(&mut rebuilt, steps);
    assert!(seen.most_contacts >= 40, "the scene must have grain contacts: {seen:?}");
    assert!(
        rebuilt.neighbours().builds > 2,
        "the small skin must force rebuilds ({} builds)",
        rebuilt.neighbours().builds
    );

    let mut wide = config();
    wide.skin = 0.012;
    let mut once = World::new(wide, classes(), initial_state()).expect("a wide skin is a valid set-up");
    run(&mut once, steps);
    assert_eq!(
        once.neighbours().builds,
        1,
        "the wide skin must hold the first list for the whole run"
    );
    assert_eq!(
        first_difference(&bits(&rebuilt), &bits(&once)),
        None,
        "first differing particle"
    );
}

/// The pair kernel runs with the best instruction set the processor has (AVX-512, AVX2 or
/// the portable lanes, of 16, 8 and 4 contacts per batch); each must give the same bits, for
/// every contact law. Compared on every set this processor has (the portable one always).
#[test]
fn lane_sets_give_bit_identical_trajectory() {
    let laws = [
        config().contact,
        ContactModel::OwnLoad {
            damping_ratio: 1.0,
            friction: 0.4,
            clamp_tension: false,
        },
        ContactModel::HertzMindlin {
            restitution: 0.5,
            friction: 0.4,
        },
    ];
    for law in laws {
        let mut cfg = config();
        cfg.contact = law;
        cfg.dt = World::new_unchecked(cfg.clone(), classes(), Default::default())
            .expect("a valid set-up")
            .stability()
            .dt_allowed();
        let outcomes: Vec<(LaneSet, Vec<[u64; 9]>, Vec<u64>)> = LaneSet::ALL
            .into_iter()
            .filter(|set| set.available())
            .map(|set| {
                let mut w = World::new(cfg.clone(), classes(), initial_state()).expect("a valid set-up");
                w.set_lanes(set).expect("the set is available");
                let seen = run(&mut w, STEPS);
                assert!(seen.most_contacts >= 40, "the scene must have grain contacts: {seen:?}");
                (set, bits(&w), snapshot_bits(&w.snapshot()))
            })
            .collect();
        let (_, state, snapshot) = outcomes.last().expect("the portable set is always available");
        for (set, other_state, other_snapshot) in &outcomes {
            assert_eq!(
                first_difference(state, other_state),
                None,
                "{law:?} with {set:?}: first differing particle"
            );
            assert!(
                snapshot == other_snapshot,
                "{law:?} with {set:?}: forces or springs differ"
            );
        }
    }
}

/// Every set the processor has is accepted, and any other is refused with an error that
/// names the sets it has. The refusal can only be reached on a processor that lacks a set
/// (on one with AVX-512 every set is accepted, and only the first half is checked).
#[test]
fn available_lane_sets_are_accepted_and_others_refused() {
    let mut w = world();
    for set in LaneSet::ALL {
        match w.set_lanes(set) {
            Ok(()) => assert!(set.available()),
            Err(e) => {
                assert!(!set.available());
                assert!(e.to_string().contains("portable"), "{e}");
            }
        }
    }
}

/// The largest overlap ratio δ / (2 min(r_i, r_j)) over the touching pairs and the wall
/// contacts, computed here from the positions with the kernel's own operations (minimum
/// image, δ = r_i + r_j − √(d·d), one division per contact).
fn largest_overlap_ratio(world: &World) -> f64 {
    let s = world.state();
    let radius: Vec<f64> = world.class_constants().iter().map(|c| c.radius).collect();
    let period = world.config().domain.periodic_length;
    let nl = world.neighbours();
    let mut worst = 0.0f64;
    for k in 0..nl.len() {
        let (i, j) = (nl.owner[k] as usize, nl.partner[k] as usize);
        let (ri, rj) = (radius[s.class[i] as usize], radius[s.class[j] as usize]);
        let d = dem::neighbour::minimum_image(s.position[j] - s.position[i], period);
        let (dist2, reach) = (d.dot(&d), ri + rj);
        if dist2 < reach * reach {
            worst = worst.max((reach - dist2.sqrt()) / (2.0 * ri.min(rj)));
        }
    }
    for (x, &c) in s.position.iter().zip(&s.class) {
        let r = radius[c as usize];
        for wall in &world.config().domain.walls {
            let gap = wall.distance(x);
            if gap < r {
                worst = worst.max((r - gap) / (2.0 * r));
            }
        }
    }
    worst
}

/// The overlap the guard checks is the largest ratio of any contact, to the bit, whichever
/// lane set computes it and however its lanes are batched: a ratio computed another way (as
/// δ · (1 / 2r), say) or a contact left out shows. Compared after every step of the settling
/// scene.
#[test]
fn largest_overlap_is_bit_identical_to_the_largest_ratio_of_any_contact() {
    for set in LaneSet::ALL.into_iter().filter(|set| set.available()) {
        let mut w = world();
        w.set_lanes(set).expect("the set is available");
        let mut touching = 0;
        for step in 0..STEPS / 3 {
            w.step(&QuiescentFluid).expect("the scene runs without error");
            let expected = largest_overlap_ratio(&w);
            assert_eq!(
                w.max_overlap().to_bits(),
                expected.to_bits(),
                "{set:?}, step {step}: {} against {expected}",
                w.max_overlap()
            );
            touching += usize::from(expected > 0.0);
        }
        assert!(touching > 0, "the scene must have overlapping contacts");
    }
}
