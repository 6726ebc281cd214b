//! The engine's refusals at set-up and its stops at run time. A time step above the stable
//! step times the safety factor is refused with a message that gives both numbers, and the
//! boundary is exact (the step the engine allows is accepted, one a part in 10⁹ above it is
//! not). At run time, the overlap guard is checked after each step's force evaluation and the
//! non-finite guard after each closing kick: a run stops at the first step that crosses
//! either, naming the step, the time and the particles (or wall), and no state the run handed
//! back before the error holds a NaN. Overlap fractions are recomputed from the positions to
//! 1e-12 relative (the same formula, up to rounding of the wall distance).
//!
//! The same analysis asked without building a world (`World::stability_of`, what a case
//! uses to choose its step) gives the world's stable step to the bit.
//!
//! The safety factor cannot exceed 1, so no set-up can run above the scheme's stable step;
//! the run-time stops are provoked instead by grains hurled into a wall and into each other,
//! by grains placed overlapping, and by a fluid field that turns non-finite mid-run.

use dem::{FluidField, ParticleState, QuiescentFluid, SetupError, StepError, Touching, Vec3, World};

mod common;

use common::{bed_wall_config as config, small_and_large as classes, LARGE, SMALL};

/// The largest step the engine allows for this set-up.
fn allowed() -> f64 {
    World::new(config(1e-12), classes(), ParticleState::default())
        .expect("a tiny step is accepted")
        .stability()
        .dt_allowed()
}

/// A world at the allowed step.
fn world(state: ParticleState) -> World {
    World::new(config(allowed()), classes(), state).expect("the set-up is valid")
}

fn finite(world: &World) -> bool {
    let s = world.state();
    s.position
        .iter()
        .chain(&s.velocity)
        .chain(&s.angular_velocity)
        .all(|v| v.iter().all(|q| q.is_finite()))
}

/// Steps until the run stops, asserting that every state handed back before is finite.
fn run_until_stopped(world: &mut World, fluid: &impl FluidField, most: u64) -> StepError {
    for _ in 0..most {
        match world.step(fluid) {
            Ok(()) => assert!(
                finite(world),
                "step {} returned Ok with a non-finite state",
                world.steps()
            ),
            Err(e) => return e,
        }
    }
    panic!("the run did not stop within {most} steps");
}

#[test]
fn unstable_time_step_is_refused_naming_requested_and_allowed_step() {
    let allowed = allowed();
    let requested = 3.0 * allowed;
    let err = World::new(config(requested), classes(), ParticleState::default())
        .err()
        .expect("3× the allowed step is refused");
    let message = err.to_string();
    match err {
        SetupError::UnstableTimeStep {
            dt,
            allowed: a,
            limit,
            safety,
            ..
        } => {
            assert_eq!(dt, requested);
            assert_eq!(a, allowed);
            assert_eq!(safety, 0.5);
            assert_eq!(a, safety * limit);
        }
        other => panic!("expected UnstableTimeStep, got {other:?}"),
    }
    for number in [format!("{requested:.3e}"), format!("{allowed:.3e}")] {
        assert!(
            message.contains(&number),
            "the message must contain {number}: {message}"
        );
    }
    assert!(message.contains("too large"), "{message}");
}

#[test]
fn allowed_time_step_is_accepted_and_one_just_above_refused() {
    let allowed = allowed();
    assert!(
        World::new(config(allowed), classes(), ParticleState::default()).is_ok(),
        "the allowed step itself"
    );
    assert!(
        World::new(config(allowed * (1.0 - 1e-9)), classes(), ParticleState::default()).is_ok(),
        "just below"
    );
    let above = World::new(config(allowed * (1.0 + 1e-9)), classes(), ParticleState::default());
    assert!(
        matches!(above, Err(SetupError::UnstableTimeStep { .. })),
        "just above: {:?}",
        above.err()
    );
}

/// The stability of a set-up asked without a world is the world's own, to the bit, and its
/// check refuses exactly what `World::new` refuses.
#[test]
fn stability_without_a_world_is_the_worlds_and_refuses_the_same_step() {
    let report = World::stability_of(&config(1e-12), &classes(), true).expect("a tiny step is accepted");
    assert_eq!(report.dt_allowed().to_bits(), allowed().to_bits());
    let above = World::stability_of(&config(allowed() * (1.0 + 1e-9)), &classes(), true);
    assert!(
        matches!(above, Err(SetupError::UnstableTimeStep { .. })),
        "{:?}",
        above.err()
    );
    assert!(World::stability_of(&config(allowed() * (1.0 + 1e-9)), &classes(), false).is_ok());
}

#[test]
fn safety_factor_above_one_is_refused() {
    // The premise of the run-time tests: no configuration lets a run step above the
    // scheme's own stable step.
    let mut c = config(1e-12);
    c.safety_factor = 1.0 + 1e-12;
    let err = World::new(c, classes(), ParticleState::default())
        .err()
        .expect("a safety factor above 1 is refused");
    assert!(
        matches!(&err, SetupError::Invalid(m) if m.contains("safety factor")),
        "{err:?}"
    );
    let mut c = config(1e-12);
    c.safety_factor = 1.0;
    let limit = World::new(c.clone(), classes(), ParticleState::default())
        .unwrap()
        .stability()
        .limiting()
        .dt_limit;
    c.dt = limit;
    assert!(
        World::new(c.clone(), classes(), ParticleState::default()).is_ok(),
        "safety 1 allows the stable step"
    );
    c.dt = limit * (1.0 + 1e-9);
    assert!(
        World::new(c, classes(), ParticleState::default()).is_err(),
        "but nothing above it"
    );
}

#[test]
fn non_finite_initial_state_is_refused() {
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.0, 0.01, 0.0));
    s.push_moving(
        0,
        Vec3::new(0.02, 0.01, 0.0),
        Vec3::new(0.0, f64::NAN, 0.0),
        Vec3::zeros(),
    );
    let err = World::new(config(allowed()), classes(), s)
        .err()
        .expect("a NaN velocity is refused");
    assert!(
        matches!(&err, SetupError::Invalid(m) if m.contains("particle 1")),
        "{err:?}"
    );
}

#[test]
fn grain_hurled_into_wall_stops_at_first_step_beyond_overlap_limit() {
    // A small grain at 5 m/s onto the bed, 5 mm above it (water drag, about 500 m/s² at
    // 4 m/s, takes less than 1 m/s off): its critically damped wall contact (k_n ≈ 84 N/m,
    // ω ≈ 800 rad/s, peak overlap about 0.37 v/ω) cannot stop it within a quarter diameter. Two resting grains sit elsewhere so that the
    // guard must name the right one.
    let r = SMALL / 2.0;
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.0, r, 0.0));
    s.push(1, Vec3::new(0.05, LARGE / 2.0, 0.0));
    s.push_moving(
        0,
        Vec3::new(0.1, r + 5e-3, 0.0),
        Vec3::new(0.0, -5.0, 0.0),
        Vec3::zeros(),
    );
    let mut w = world(s);
    let ratio = |w: &World| (r - w.state().position[2].y) / (2.0 * r);
    let mut before = ratio(&w);
    let mut error = None;
    for _ in 0..10_000 {
        let result = w.step(&QuiescentFluid);
        if let Err(e) = result {
            error = Some(e);
            break;
        }
        assert!(finite(&w));
        assert!(
            w.max_overlap() <= 0.25,
            "step {} passed with overlap {}",
            w.steps(),
            w.max_overlap()
        );
        before = ratio(&w);
    }
    let err = error.expect("the impact must stop the run");
    assert!(
        w.steps() > 3,
        "the grain needs some steps to reach the bed ({} steps)",
        w.steps()
    );
    assert!(
        before <= 0.25,
        "the step before the stop was within the limit: {before}"
    );
    let message = err.to_string();
    match err {
        StepError::Overlap {
            time,
            step,
            what,
            contact,
            fraction,
            limit,
        } => {
            assert_eq!(step, w.steps());
            assert_eq!(contact, Touching::Wall { particle: 2, wall: 0 });
            assert_eq!(time, w.time());
            assert_eq!(time, step as f64 * w.config().dt);
            assert_eq!(limit, 0.25);
            assert!(fraction > limit);
            assert!(
                (fraction / ratio(&w) - 1.0).abs() < 1e-12,
                "reported {fraction}, recomputed {}",
                ratio(&w)
            );
            assert_eq!(what, "particle 2 (small) and wall bed y=0");
        }
        other => panic!("expected Overlap, got {other:?}"),
    }
    assert!(
        message.contains(&format!("step {}", w.steps())) && message.contains("particle 2"),
        "{message}"
    );
    assert!(finite(&w), "an overlap stop leaves a finite state");
}

#[test]
fn head_on_collision_too_fast_for_the_contacts_names_both_grains() {
    // A small grain at 4 m/s into a resting large one 3 mm away: the peak overlap of the
    // critically damped small–large contact, about 0.37 v/ω with ω ≈ 780 rad/s, is some 0.37
    // of the small diameter. Two more grains rest far away.
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.0, 0.05, 0.0));
    s.push(0, Vec3::new(0.2, 0.05, 0.0));
    s.push(1, Vec3::new(0.1, 0.05, 0.0));
    s.push_moving(
        0,
        Vec3::new(0.1 + LARGE / 2.0 + SMALL / 2.0 + 3e-3, 0.05, 0.0),
        Vec3::new(-4.0, 0.0, 0.0),
        Vec3::zeros(),
    );
    let mut w = world(s);
    let err = run_until_stopped(&mut w, &QuiescentFluid, 10_000);
    let x = &w.state().position;
    let overlap = (SMALL / 2.0 + LARGE / 2.0 - (x[3] - x[2]).norm()) / SMALL;
    match err {
        StepError::Overlap {
            step,
            what,
            contact,
            fraction,
            ..
        } => {
            assert_eq!(step, w.steps());
            assert_eq!(what, "particles 2 (large) and 3 (small)");
            assert_eq!(contact, Touching::Particles(2, 3));
            assert!(
                (fraction / overlap - 1.0).abs() < 1e-12,
                "reported {fraction}, recomputed {overlap}"
            );
        }
        other => panic!("expected Overlap, got {other:?}"),
    }
}

#[test]
fn grains_placed_overlapping_stop_at_first_step_naming_both() {
    // Centres 0.6 d_small apart: an overlap of 0.4 of the smaller diameter, beyond 0.25.
    let mut s = ParticleState::default();
    s.push(1, Vec3::new(0.0, 0.05, 0.0));
    s.push(0, Vec3::new(0.05, 0.05, 0.0));
    s.push(0, Vec3::new(LARGE / 2.0 + SMALL / 2.0 - 0.4 * SMALL, 0.05, 0.0));
    let mut w = world(s);
    let err = w
        .step(&QuiescentFluid)
        .expect_err("the overlap must stop the first step");
    let message = err.to_string();
    match err {
        StepError::Overlap {
            step,
            what,
            fraction,
            limit,
            ..
        } => {
            assert_eq!(step, 1);
            assert_eq!(what, "particles 0 (large) and 2 (small)");
            assert!((fraction - 0.4).abs() < 0.01, "{fraction}");
            assert_eq!(limit, 0.25);
        }
        other => panic!("expected Overlap, got {other:?}"),
    }
    assert!(
        message.contains("particles 0 (large) and 2 (small)") && message.contains("0.25"),
        "{message}"
    );
}

#[test]
fn grain_placed_deep_in_wall_stops_at_first_step() {
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.0, 0.05, 0.0));
    s.push(0, Vec3::new(0.02, SMALL / 2.0 - 0.3 * SMALL, 0.0));
    let err = world(s)
        .step(&QuiescentFluid)
        .expect_err("the wall overlap must stop the first step");
    assert!(
        matches!(&err, StepError::Overlap { step: 1, what, contact: Touching::Wall { particle: 1, wall: 0 }, .. }
            if what == "particle 1 (small) and wall bed y=0"),
        "{err:?}"
    );
}

#[test]
fn overlap_below_limit_is_allowed_to_run() {
    // The other side of the guard: 0.2 of the smaller diameter, under 0.25, runs on and the
    // grains push apart.
    let mut s = ParticleState::default();
    s.push(1, Vec3::new(0.0, 0.05, 0.0));
    s.push(0, Vec3::new(LARGE / 2.0 + SMALL / 2.0 - 0.2 * SMALL, 0.05, 0.0));
    let mut w = world(s);
    let first = w.max_overlap();
    assert!((first - 0.2).abs() < 1e-9, "{first}");
    w.run(50, &QuiescentFluid).expect("an overlap under the limit runs");
    assert!(w.max_overlap() < first);
}

/// Still water that turns NaN at one particle after `after` seconds, as a diverged coupled
/// fluid solver would.
struct Diverging {
    particle: usize,
    after: f64,
}

impl FluidField for Diverging {
    fn velocity(&self, particle: usize, _: &Vec3, time: f64) -> Vec3 {
        if particle == self.particle && time > self.after {
            Vec3::new(f64::NAN, 0.0, 0.0)
        } else {
            Vec3::zeros()
        }
    }
}

#[test]
fn non_finite_force_stops_the_run_at_that_step_naming_the_particle() {
    let mut s = ParticleState::default();
    for k in 0..600 {
        s.push(
            (k % 2) as u16,
            Vec3::new(0.02 * (k % 30) as f64, 0.01 + 0.02 * (k / 30) as f64, 0.0),
        );
    }
    let mut w = world(s);
    let dt = w.config().dt;
    let fluid = Diverging {
        particle: 517,
        after: 20.5 * dt,
    };
    let err = run_until_stopped(&mut w, &fluid, 1_000);
    assert_eq!(
        err,
        StepError::NonFinite {
            time: 21.0 * dt,
            step: 21,
            particle: 517
        }
    );
    assert!(err.to_string().contains("particle 517"), "{err}");
    let s = w.state();
    let bad: Vec<usize> = (0..s.len())
        .filter(|&p| !s.velocity[p].iter().all(|q| q.is_finite()))
        .collect();
    assert_eq!(bad, vec![517], "only the particle named has a non-finite velocity");
    assert!(
        s.position.iter().all(|x| x.iter().all(|q| q.is_finite())),
        "positions stay finite"
    );
}
