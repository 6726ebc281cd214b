//! The force budget against closed forms. A grain resting on another on the bed carries, net,
//! its own buoyant weight through its contacts (the lower grain passes the upper one's weight
//! on to the wall), so its net normal contact force equals its buoyant weight once the pile
//! has settled: to 1e-6 relative, the residual motion left after 2 s of critically damped
//! settling. A grain released in a uniform stream without gravity feels, at its first step,
//! eq. (1)'s drag ½ ρ A₂ d² C_D u² and an added-mass reaction C_M ρ/(σ + C_M ρ) of it; the
//! fluid inertia term, switched off, is estimated as ρ (1 + C_M) A₃ d³ |∂u/∂t| and marked
//! inactive; the fluctuation term is the drag in the instantaneous velocity less the drag in
//! the mean. The closed forms use the grain's velocity v after its first step where the force
//! stage used its predicted velocity, which differs by less than |v|; the tolerance is
//! 4 |v|/|u − v| (about 1e-3 here) and 1e-12 for the inertia term, which does not depend on v.

use dem::{Config, FluidField, ForceBudget, ParticleState, QuiescentFluid, Term, Vec3, World};
use std::f64::consts::PI;

mod common;

use common::{small_and_large as classes, LARGE, SMALL};

/// The shared bed-wall set-up at Δt = 2e-5 s with gravity `gravity` (m/s²) and second-order
/// dashpots (λ = 1).
fn config(gravity: f64) -> Config {
    Config {
        gravity: Vec3::new(0.0, -gravity, 0.0),
        velocity_prediction: 1.0,
        ..common::bed_wall_config(2e-5)
    }
}

#[test]
fn settled_pile_carries_each_grains_buoyant_weight_through_its_contacts() {
    let mut state = ParticleState::default();
    state.push(1, Vec3::new(0.0, LARGE / 2.0, 0.0));
    state.push(0, Vec3::new(0.0, LARGE + SMALL / 2.0, 0.0));
    let mut world = World::new(config(9.81), classes(), state).unwrap();
    world.run(100_000, &QuiescentFluid).unwrap();
    let mut budget = ForceBudget::default();
    world.sample_budget(&QuiescentFluid, None::<&QuiescentFluid>, &mut budget);
    for class in 0..2 {
        let weight = budget.mean(class, Term::BuoyantWeight);
        let contact = budget.mean(class, Term::NormalContact);
        let net = budget.mean(class, Term::NetContact);
        assert!((net / weight - 1.0).abs() < 1e-6, "class {class}: net contact {net} N");
        assert!(
            (contact / weight - 1.0).abs() < 1e-6,
            "class {class}: contact {contact} N, weight {weight} N"
        );
        assert!(budget.mean(class, Term::TangentialContact) < 1e-9 * weight);
        assert!(budget.mean(class, Term::Drag) < 1e-9 * weight);
        assert!(budget.mean(class, Term::AddedMass) < 1e-6 * weight);
    }
    assert!(!budget.is_active(Term::Fluctuation));
    assert!(!budget.is_active(Term::FluidInertia));
}

/// A uniform stream (u, 0, 0) accelerating at `a`, with a fixed fluctuation `kick` added when
/// asked.
struct Stream {
    u: f64,
    a: f64,
    kick: Vec3,
}

impl FluidField for Stream {
    fn velocity(&self, _: usize, _: &Vec3, _: f64) -> Vec3 {
        Vec3::new(self.u, 0.0, 0.0) + self.kick
    }
    fn acceleration(&self, _: usize, _: &Vec3, _: f64) -> Vec3 {
        Vec3::new(self.a, 0.0, 0.0)
    }
}

#[test]
fn grain_in_a_stream_feels_eq1_drag_and_its_added_mass_reaction() {
    let mut state = ParticleState::default();
    state.push(0, Vec3::new(0.0, 0.05, 0.0));
    let mut world = World::new(config(0.0), classes(), state).unwrap();
    let kick = Vec3::new(0.02, 0.01, -0.01);
    let (u, a) = (0.3, 1.07);
    let stream = Stream { u, a, kick };
    let mean = Stream {
        u,
        a,
        kick: Vec3::zeros(),
    };
    world.step(&stream).unwrap();
    let mut budget = ForceBudget::default();
    world.sample_budget(&stream, Some(&mean), &mut budget);
    let (rho, sigma, cd, cm) = (1000.0, 1318.0, 0.4, 0.5);
    let v = world.state().velocity[0];
    let rel = Vec3::new(u, 0.0, 0.0) + kick - v;
    let drag = 0.5 * rho * PI / 4.0 * SMALL * SMALL * cd * rel.norm() * rel.norm();
    let tolerance = 4.0 * v.norm() / rel.norm();
    assert!(
        tolerance < 2e-3,
        "the grain moved too far in one step for the test: |v| = {}",
        v.norm()
    );
    let close = |got: f64, want: f64, tolerance: f64, what: &str| {
        assert!(
            (got / want - 1.0).abs() < tolerance,
            "{what}: got {got}, closed form {want}"
        );
    };
    close(budget.mean(0, Term::Drag), drag, tolerance, "drag");
    close(
        budget.mean(0, Term::AddedMass),
        cm * rho / (sigma + cm * rho) * drag,
        tolerance,
        "added mass",
    );
    let volume = PI / 6.0 * SMALL.powi(3);
    close(
        budget.mean(0, Term::FluidInertia),
        rho * (1.0 + cm) * volume * a,
        1e-12,
        "fluid inertia",
    );
    let rel_mean = Vec3::new(u, 0.0, 0.0) - v;
    let mean_drag = rel_mean * (0.5 * rho * PI / 4.0 * SMALL * SMALL * cd * rel_mean.norm());
    let full = rel * (0.5 * rho * PI / 4.0 * SMALL * SMALL * cd * rel.norm());
    close(
        budget.mean(0, Term::Fluctuation),
        (full - mean_drag).norm(),
        tolerance,
        "fluctuation",
    );
    assert!(budget.is_active(Term::Drag) && budget.is_active(Term::Fluctuation));
    assert!(
        !budget.is_active(Term::FluidInertia),
        "the inertia force is off in eq. 1"
    );
    assert_eq!(budget.mean(0, Term::NormalContact), 0.0);
}
