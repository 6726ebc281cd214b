//! The stability map's promise: every time step the map finds unstable in an actual run is
//! refused by the engine at set-up (its predicted bound is never above a measured unstable
//! step). Run anyway through `World::new_unchecked` for 200,000 steps, an unstable point
//! either is stopped by the run-time guard with an error that names the time step as the
//! cause, or saturates (the grain hops off the bed, as a contact without tension lets it, or
//! Coulomb friction caps a growing tangential spring) with a state that stays finite, so
//! nothing non-finite can reach a snapshot.
//! The first unstable step measured lies above the engine's all-mode bound in both sweeps
//! (the bound is safe), and, in the damping sweep, within 20 % (plus the sweep's step of
//! 0.05) of that bound or of the normal-mode bound: the engine predicts where its scheme
//! fails, not only somewhere below it.

use dem::stability_map::{classes, config, damping_sweep, mass_ratio_sweep, state, Point};
use dem::{ParticleState, QuiescentFluid, SetupError, World};

#[test]
fn every_unstable_point_is_refused_at_set_up_and_stopped_at_run_time() {
    let damping = damping_sweep();
    let settings = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5];
    let per = damping.points.len() / settings.len();
    let mut checked = 0;
    for (k, &z) in settings.iter().enumerate() {
        let points: &[Point] = &damping.points[k * per..(k + 1) * per];
        for p in points.iter().filter(|p| !p.stable).take(2) {
            let refused = World::new(config(p.dt, z), classes(None), ParticleState::default());
            assert!(
                matches!(refused, Err(SetupError::UnstableTimeStep { .. })),
                "ζ parameter {z}, Δt/eq16 {}: the engine accepted a step the map found unstable",
                p.dt_over_eq16
            );
            let message = refused.err().unwrap().to_string();
            assert!(message.contains("s") && message.contains("stable"), "{message}");
            let probe = World::new_unchecked(config(1e-9, z), classes(None), ParticleState::default()).unwrap();
            let mut w = World::new_unchecked(config(p.dt, z), classes(None), state(&probe, None)).unwrap();
            let stopped = (0..200_000).find_map(|_| w.step(&QuiescentFluid).err());
            match stopped {
                Some(e) => {
                    let text = e.to_string();
                    assert!(text.contains("time step"), "{text}");
                }
                None => {
                    let s = w.snapshot().state;
                    assert!(
                        s.position
                            .iter()
                            .chain(&s.velocity)
                            .chain(&s.angular_velocity)
                            .all(|v| v.iter().all(|c| c.is_finite())),
                        "a saturated run left a non-finite state"
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} unstable points checked");
    for b in &damping.bounds {
        assert!(b.measured.1 > b.predicted, "{b:?}: the engine allows an unstable step");
        let near = |bound: f64| (b.measured.1 - bound).abs() <= 0.2 * bound + 0.05;
        assert!(near(b.predicted) || near(b.predicted_normal), "{b:?}");
    }
    for b in &mass_ratio_sweep().bounds {
        assert!(b.measured.1 > b.predicted, "{b:?}: the engine allows an unstable step");
    }
}
