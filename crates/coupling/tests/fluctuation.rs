//! The Monte Carlo fluctuation is a property of the flow, not of the time step: grains in a
//! fixed, homogeneous turbulence (u = 0, k = 0.01 m²/s², ε = 0.015 m²/s³, so each
//! component's standard deviation σ = √(2k/3) = 0.082 m/s and an eddy lives 0.3 k/ε = 0.2 s)
//! reach a velocity variance that does not change when the DEM step is halved.
//!
//! 512 small grains of the paper's material, 6 cm apart and weightless (no gravity), feel
//! the quadratic drag C_D = 0.4 of their eddies for 3 s through the coupler and a frozen
//! fluid; their streamwise velocity variance is averaged over t = 1–3 s (after about two
//! response times τ_p ≈ 0.4 s). Both runs draw the same numbers for each (grain, eddy), and
//! an eddy's end falls on the first step at or after it, so the two differ by the shift of
//! eddy ends within one step (Δt/τ_e ≈ 1e-3) and the integration error: 2 % is far above
//! both and far below the factor 2 by which a draw renewed at every step would change (its
//! variance scales with Δt). The variance must also be a sizeable part of σ² (between 0.1
//! and 0.9; a linear-drag estimate τ_e/(τ_e + τ_p) gives about 0.35), where white noise at
//! this Δt would leave well under 1 %.
//!
//! A coupler rebuilt mid-run from the world's snapshot and the stored eddies (each grain's
//! eddy number and end time), as a resumed run is, goes on bit for bit; rebuilt without the
//! eddies, it does not (the grains would start their eddies afresh).

mod common;
use dem::presets::{paper_config, PAPER_MATERIAL};

use coupling::coupler::{Coupler, CouplingError, FluidSolver, FluidSources, Mode, Settings};
use coupling::exchange::{NearBed, Profile};
use coupling::protocol::Stamp;
use dem::{Config, Domain, ParticleClass, ParticleState, Vec3, World};

const SIDE: f64 = 0.48;
const K: f64 = 0.01;
const EPSILON: f64 = 0.015;

/// A fluid that never changes: the same profile at every exchange.
struct Frozen(Profile);

impl FluidSolver for Frozen {
    fn profile(&self, stamp: Stamp) -> Profile {
        Profile {
            stamp,
            ..self.0.clone()
        }
    }

    fn advance(&mut self, stamp: Stamp, _: Option<&FluidSources>) -> Result<Profile, CouplingError> {
        Ok(self.profile(stamp))
    }
}

fn small() -> ParticleClass {
    ParticleClass {
        name: "small".into(),
        diameter: 5.15e-3,
        density: 1318.0,
        material: PAPER_MATERIAL,
        rotates: true,
    }
}

/// 8 × 8 × 8 grains at rest, 6 cm apart, well inside the domain.
fn grains() -> ParticleState {
    let mut state = ParticleState::default();
    for i in 0..8 {
        for j in 0..8 {
            for k in 0..8 {
                let at = |n: i32| 0.03 + 0.06 * n as f64;
                state.position.push(Vec3::new(at(i), at(j), at(k)));
                state.velocity.push(Vec3::zeros());
                state.angular_velocity.push(Vec3::zeros());
                state.class.push(0);
            }
        }
    }
    state
}

fn config(dt: f64) -> Config {
    paper_config(dt, Vec3::zeros(), Domain::flume(SIDE, SIDE))
}

/// A coupler of the grains in the frozen homogeneous turbulence at DEM step `dt` (which
/// divides the 0.01 s exchange interval), from `world`, at exchange `exchange`.
fn coupler(world: World, dt: f64, exchange: u64) -> Coupler<Frozen> {
    let cells = 12;
    let faces: Vec<f64> = (0..=cells).map(|i| SIDE * i as f64 / cells as f64).collect();
    let profile = Profile {
        stamp: Stamp { exchange: 0, time: 0.0 },
        centres: faces.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect(),
        faces: faces.clone(),
        u: vec![0.0; cells],
        k: vec![K; cells],
        epsilon: vec![EPSILON; cells],
        bed_shear: None,
    };
    let steps = (0.01 / dt).round() as u64;
    let settings = Settings {
        mode: Mode::OneWay,
        steps_per_exchange: steps,
        bottom: -faces[1],
        near_bed: NearBed::Still,
        fluctuation: Some(column::Fluctuation::new(11)),
        eddy_lifetime: 0.3,
        density: 1000.0,
        cell_volume: vec![1.0; cells],
        fluid_fraction_floor: 1.0,
        return_flow: false,
        kernel: coupling::exchange::Kernel::Volume,
        forcing: None,
    };
    Coupler::new(world, Frozen(profile), settings, exchange)
}

/// The grains' streamwise velocity variance over t = 1–3 s, in units of σ², at DEM step `dt`.
fn variance(dt: f64) -> f64 {
    let world = World::new(config(dt), vec![small()], grains()).expect("a stable step");
    let mut coupler = coupler(world, dt, 0);
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for exchange in 1..=300 {
        coupler.exchange_step().expect("the grains stay apart");
        if exchange >= 100 && exchange % 5 == 0 {
            for v in &coupler.world.state().velocity {
                sum += v.x;
                sum2 += v.x * v.x;
                n += 1.0;
            }
        }
    }
    let mean = sum / n;
    (sum2 / n - mean * mean) / (2.0 * K / 3.0)
}

/// The largest step that divides the 0.01 s exchange interval and is stable.
fn step() -> f64 {
    let allowed = World::new(config(1e-12), vec![small()], grains())
        .unwrap()
        .stability()
        .dt_allowed();
    0.01 / (0.01 / allowed).ceil()
}

#[test]
fn grain_velocity_variance_converges_as_the_time_step_is_halved() {
    let dt = step();
    let (coarse, fine) = (variance(dt), variance(0.5 * dt));
    eprintln!("variance/σ² {coarse:.5} at Δt = {dt:.3e} s, {fine:.5} at Δt/2");
    assert!(
        (fine / coarse - 1.0).abs() < 0.02,
        "variance/σ² {coarse:.4} at Δt = {dt:.3e} s, {fine:.4} at Δt/2"
    );
    assert!((0.1..0.9).contains(&coarse), "variance/σ² {coarse:.4}");
}

#[test]
fn a_rebuilt_coupler_with_the_stored_eddies_goes_on_bit_for_bit() {
    let dt = step();
    let mut whole = coupler(World::new(config(dt), vec![small()], grains()).unwrap(), dt, 0);
    for _ in 0..40 {
        whole.exchange_step().unwrap();
    }
    let (snapshot, eddies) = (whole.world.snapshot(), whole.eddies().unwrap().clone());
    assert!(
        eddies.numbers().iter().all(|&n| n >= 2),
        "every grain has renewed its eddy by 0.4 s"
    );
    let rebuilt = |with_eddies: bool| {
        let world = World::resume(config(dt), vec![small()], snapshot.clone()).unwrap();
        let mut c = coupler(world, dt, 40);
        if with_eddies {
            let fluctuation = column::Fluctuation::new(11);
            let stored = column::Eddies::restore(&fluctuation, eddies.numbers().to_vec(), eddies.ends().to_vec());
            c.restore_eddies(stored.unwrap());
        }
        for _ in 0..20 {
            c.exchange_step().unwrap();
        }
        c.world.state().velocity.clone()
    };
    for _ in 0..20 {
        whole.exchange_step().unwrap();
    }
    let straight = whole.world.state().velocity.clone();
    assert!(rebuilt(true) == straight, "the resumed grains differ");
    assert!(
        rebuilt(false) != straight,
        "the eddies made no difference: the test checks nothing"
    );
}
