//! A stability map of the explicit integration, measured by actual runs: each point is a
//! small scene stepped at a given time step, marked stable or unstable by what the run does,
//! beside the bound the engine predicts ([`crate::stability`]) and the paper's eq. (16),
//! Δt ≤ 2 √(M/k_n).
//!
//! Two sweeps, both dry, under gravity, on the bed wall, with the paper's Voigt law
//! (eqs. 13–15 at the submerged weight of a d_m grain, μ = 0.4):
//! - damping: one 5.15 mm grain resting on the bed, damping ratio parameter 0 … 1.5;
//! - mass ratio: a 5.15 mm grain resting on a larger grain (size ratio 1 … 3, mass ratio
//!   1 … 27) resting on the bed, critical damping (the paper's).
//!
//! A grain starts compressed to 1.5 times its equilibrium overlap, with a small sideways
//! velocity and spin in the single-grain scene so that the tangential modes are excited
//! too. A run is unstable when the engine stops it (a NaN or an overlap beyond half the
//! diameter), or when the oscillation grows: the overlap's range, or the largest kinetic
//! energy, over the last tenth of the run above 1.5 times that over the first tenth. Runs
//! last 60 periods of the stiffest normal mode, whose 2 √(M/k_n) (eq. 16) scales the time
//! steps.

use crate::fluid::{FluidProperties, QuiescentFluid};
use crate::particles::{ParticleClass, ParticleState};
use crate::walls::Wall;
use crate::world::{Config, Domain, World};
use crate::Vec3;

/// One measured point of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The sweep's variable: the damping ratio ζ of the limiting normal mode, or the mass
    /// ratio of the two grains.
    pub x: f64,
    /// Δt over the paper's eq. (16) bound of the scene.
    pub dt_over_eq16: f64,
    /// The time step, s.
    pub dt: f64,
    /// Whether the run stayed stable.
    pub stable: bool,
    /// How an unstable run ended (the engine's error, or "oscillation grows").
    pub outcome: String,
}

/// The bounds at one value of the sweep's variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    /// The sweep's variable.
    pub x: f64,
    /// The engine's predicted stable step of the scene's stiffest normal mode, over eq. (16).
    pub predicted_normal: f64,
    /// The engine's predicted stable step over all the scene's modes (tangential ones with
    /// rotation included), over eq. (16): the step the engine allows at safety factor 1.
    pub predicted: f64,
    /// The largest stable measured step over eq. (16), the smallest unstable one just above.
    pub measured: (f64, f64),
}

/// A whole sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// What x is.
    pub variable: String,
    /// The points.
    pub points: Vec<Point>,
    /// The bounds per x.
    pub bounds: Vec<Bound>,
}

fn class(name: &str, diameter: f64) -> ParticleClass {
    ParticleClass {
        name: name.into(),
        diameter,
        density: 1318.0,
        material: crate::presets::PAPER_MATERIAL,
        rotates: true,
    }
}

/// The scene's configuration at time step `dt` and damping ratio parameter `zeta`.
pub fn config(dt: f64, zeta: f64) -> Config {
    let bed = Domain {
        periodic_length: None,
        walls: vec![Wall::bed()],
    };
    Config {
        fluid: FluidProperties::none(),
        contact: crate::presets::paper_voigt(zeta),
        safety_factor: 1.0,
        max_overlap_fraction: 0.5,
        ..crate::presets::paper_config(dt, Vec3::new(0.0, -9.81, 0.0), bed)
    }
}

/// The scene's classes: the small grain alone, or with a large one of `size_ratio`.
pub fn classes(size_ratio: Option<f64>) -> Vec<ParticleClass> {
    let mut c = vec![class("small", 5.15e-3)];
    if let Some(s) = size_ratio {
        c.push(class("large", 5.15e-3 * s));
    }
    c
}

/// The normal modes the scene's contacts use, from the engine's report.
fn scene_modes(world: &World, size_ratio: Option<f64>) -> Vec<crate::stability::Mode> {
    let labels: Vec<&str> = match size_ratio {
        None => vec!["small–wall"],
        Some(_) => vec!["small–large", "large–wall"],
    };
    world
        .stability()
        .modes
        .iter()
        .filter(|m| labels.iter().any(|l| m.label.starts_with(l)))
        .cloned()
        .collect()
}

/// The initial state: each grain compressed to 1.5 times its equilibrium overlap under the
/// weight it carries, the single grain also slid and spun.
pub fn state(world: &World, size_ratio: Option<f64>) -> ParticleState {
    let modes = world.stability().modes.clone();
    let omega = |label: &str| modes.iter().find(|m| m.label == label).map_or(1.0, |m| m.omega);
    let g = 9.81;
    let mut s = ParticleState::default();
    let r = 0.5 * 5.15e-3;
    match size_ratio {
        None => {
            let sag = 1.5 * g / omega("small–wall normal").powi(2);
            s.push_moving(
                0,
                Vec3::new(0.0, r - sag, 0.0),
                Vec3::new(1e-3, 0.0, 0.0),
                Vec3::new(0.0, 0.0, 0.5),
            );
        }
        Some(ratio) => {
            let big = r * ratio;
            let (ms, mb) = (1.0, ratio.powi(3));
            // The wall carries both weights on the large grain's contact; the pair carries the small one's.
            let wall_sag = 1.5 * g * (ms + mb) / (mb * omega("large–wall normal").powi(2));
            let pair_sag = 1.5 * g * (ms + mb) / (mb * omega("small–large normal").powi(2));
            let yb = big - wall_sag;
            s.push_moving(1, Vec3::new(0.0, yb, 0.0), Vec3::zeros(), Vec3::zeros());
            s.push_moving(
                0,
                Vec3::new(0.0, yb + big + r - pair_sag, 0.0),
                Vec3::zeros(),
                Vec3::zeros(),
            );
        }
    }
    s
}

/// The overlap of the scene's contacts summed (the oscillating quantity), m.
fn overlap(world: &World) -> f64 {
    let s = world.state();
    let k = world.class_constants();
    let r = |p: usize| k[s.class[p] as usize].radius;
    let lowest = (0..s.len())
        .min_by(|a, b| s.position[*a].y.total_cmp(&s.position[*b].y))
        .unwrap_or(0);
    let mut total = r(lowest) - s.position[lowest].y;
    if s.len() == 2 {
        total += r(0) + r(1) - (s.position[1] - s.position[0]).norm();
    }
    total
}

/// Runs one point: the scene at `dt_over_eq16` times its eq. (16) bound.
/// Returns the point, the predicted bounds (stiffest normal mode, all modes) and x.
pub fn run_point(zeta: f64, size_ratio: Option<f64>, dt_over_eq16: f64) -> (Point, (f64, f64), f64) {
    let probe = World::new_unchecked(config(1e-9, zeta), classes(size_ratio), ParticleState::default())
        .expect("the scene is a valid set-up");
    let modes = scene_modes(&probe, size_ratio);
    let normal = modes
        .iter()
        .filter(|m| m.label.ends_with("normal"))
        .max_by(|a, b| a.omega.total_cmp(&b.omega))
        .expect("a normal mode");
    let eq16 = normal.eq16;
    let predicted = (
        normal.dt_limit / eq16,
        modes.iter().map(|m| m.dt_limit).fold(f64::INFINITY, f64::min) / eq16,
    );
    let (omega, zeta_mode) = (normal.omega, normal.zeta);
    let dt = dt_over_eq16 * eq16;
    let x = match size_ratio {
        None => zeta_mode,
        Some(s) => s.powi(3),
    };
    let mut world = World::new_unchecked(config(dt, zeta), classes(size_ratio), state(&probe, size_ratio))
        .expect("the scene is a valid set-up");
    let steps = ((60.0 * 2.0 * std::f64::consts::PI / omega) / dt).ceil().max(50.0) as usize;
    let tenth = (steps / 10).max(1);
    let (mut lo_first, mut hi_first, mut lo_last, mut hi_last) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let (mut ke_first, mut ke_last) = (0.0f64, 0.0f64);
    let mut outcome = String::new();
    for step in 0..steps {
        if let Err(e) = world.step(&QuiescentFluid) {
            outcome = e.to_string();
            break;
        }
        let (o, ke) = (overlap(&world), world.kinetic_energy());
        if step < tenth {
            lo_first = lo_first.min(o);
            hi_first = hi_first.max(o);
            ke_first = ke_first.max(ke);
        }
        if step >= steps - tenth {
            lo_last = lo_last.min(o);
            hi_last = hi_last.max(o);
            ke_last = ke_last.max(ke);
        }
    }
    if outcome.is_empty() && (hi_last - lo_last) > 1.5 * (hi_first - lo_first) {
        outcome = "oscillation grows".into();
    }
    if outcome.is_empty() && ke_last > 1.5 * ke_first {
        outcome = "kinetic energy grows".into();
    }
    let point = Point {
        x,
        dt_over_eq16,
        dt,
        stable: outcome.is_empty(),
        outcome,
    };
    (point, predicted, x)
}

fn sweep(variable: &str, settings: &[(f64, Option<f64>)], ratios: &[f64]) -> Sweep {
    let mut points = Vec::new();
    let mut bounds = Vec::new();
    for &(zeta, size) in settings {
        let mut predicted = (0.0, 0.0);
        let mut x = 0.0;
        let mut at = Vec::new();
        for &r in ratios {
            let (p, pred, px) = run_point(zeta, size, r);
            predicted = pred;
            x = px;
            at.push(p);
        }
        let first_unstable = at.iter().find(|p| !p.stable).map_or(f64::INFINITY, |p| p.dt_over_eq16);
        let last_stable = at
            .iter()
            .filter(|p| p.stable && p.dt_over_eq16 < first_unstable)
            .map(|p| p.dt_over_eq16)
            .fold(0.0, f64::max);
        bounds.push(Bound {
            x,
            predicted_normal: predicted.0,
            predicted: predicted.1,
            measured: (last_stable, first_unstable),
        });
        points.extend(at);
    }
    Sweep {
        variable: variable.into(),
        points,
        bounds,
    }
}

/// The time steps swept, over eq. (16): 0.05 … 1.5.
pub fn ratios() -> Vec<f64> {
    (1..=30).map(|i| 0.05 * i as f64).collect()
}

/// The damping sweep.
pub fn damping_sweep() -> Sweep {
    let settings: Vec<(f64, Option<f64>)> = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5]
        .iter()
        .map(|&z| (z, None))
        .collect();
    sweep("damping ratio ζ of the grain–bed normal mode", &settings, &ratios())
}

/// The mass-ratio sweep (critical damping).
pub fn mass_ratio_sweep() -> Sweep {
    let settings: Vec<(f64, Option<f64>)> = [1.0, 1.5, 2.0, 2.5, 3.0].iter().map(|&s| (1.0, Some(s))).collect();
    sweep("mass ratio of the two grains", &settings, &ratios())
}
