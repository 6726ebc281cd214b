//! The engine's verification suite: small scenes with analytic or published answers. Each
//! function runs its scenes and returns one [`Check`] per compared quantity; the tests and
//! `sheetflow validate dem` both run them, so that the table a user sees is what CI checks.
//!
//! Tolerances are stated per check and explained where the check is built.

use crate::contact::{ContactModel, VoigtStiffness};
use crate::fluid::{DragLaw, FluidProperties, QuiescentFluid};
use crate::particles::{Material, ParticleClass, ParticleState, A2, A3};
use crate::walls::Wall;
use crate::world::{Config, Domain, Precision, World};
use crate::Vec3;
use std::f64::consts::PI;

/// One compared quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// The scene, e.g. "Voigt sphere–wall impact ζ = 0.3".
    pub test: String,
    /// The quantity compared, with its unit, e.g. "restitution".
    pub quantity: String,
    /// The analytic or published value.
    pub expected: f64,
    /// The engine's value.
    pub got: f64,
    /// The scale the error is measured against (|expected| unless that is zero).
    pub scale: f64,
    /// The largest relative error that passes.
    pub tolerance: f64,
}

impl Check {
    /// A check of `got` against `expected` within the relative `tolerance` of |expected|.
    pub fn new(test: impl Into<String>, quantity: impl Into<String>, expected: f64, got: f64, tolerance: f64) -> Self {
        Check {
            test: test.into(),
            quantity: quantity.into(),
            expected,
            got,
            scale: expected.abs(),
            tolerance,
        }
    }

    /// The same check with its error measured against `scale` instead of |expected|.
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// |got − expected| / scale.
    pub fn relative_error(&self) -> f64 {
        (self.got - self.expected).abs() / self.scale
    }

    /// Whether the error is within the tolerance.
    pub fn passed(&self) -> bool {
        self.relative_error() <= self.tolerance
    }
}

/// One line per failed check: scene, quantity, expected, got, error and tolerance (what a
/// test prints when a suite fails).
pub fn failures(checks: &[Check]) -> Vec<String> {
    checks
        .iter()
        .filter(|c| !c.passed())
        .map(|c| {
            format!(
                "{} / {}: expected {:.6e}, got {:.6e}, error {:.2e} > {:.1e}",
                c.test,
                c.quantity,
                c.expected,
                c.got,
                c.relative_error(),
                c.tolerance
            )
        })
        .collect()
}

/// Every check of the suite, with the pair kernel's law in `precision` (the walls, the
/// integration and the fluid forces are always double).
pub fn all(precision: Precision) -> Vec<Check> {
    [
        voigt_normal_impacts(precision),
        hertz_chung_ooi(precision),
        own_load_is_hertz(precision),
        oblique_impacts(precision),
        rolling_without_slip(precision),
        block_on_incline(precision),
        free_fall(precision),
        settling_velocity(precision),
        periodic_contact(precision),
        conservation(precision),
    ]
    .concat()
}

/// The grains of the paper: acrylic-like constants E = 5.0e5 Pa, ν = 0.3 (docs/physics.md §4).
fn paper_material() -> Material {
    Material {
        youngs_modulus: 5.0e5,
        poisson_ratio: 0.3,
    }
}

fn class(name: &str, diameter: f64, density: f64, material: Material) -> ParticleClass {
    ParticleClass {
        name: name.into(),
        diameter,
        density,
        material,
        rotates: true,
    }
}

fn config(precision: Precision, dt: f64, contact: ContactModel, domain: Domain, wall: Material) -> Config {
    Config {
        dt,
        gravity: Vec3::zeros(),
        domain,
        fluid: FluidProperties::none(),
        contact,
        wall_material: wall,
        skin: 1e-3,
        safety_factor: 1.0,
        max_overlap_fraction: 0.5,
        velocity_prediction: 0.5,
        background_damping: 0.0,
        precision,
    }
}

fn open(walls: Vec<Wall>) -> Domain {
    Domain {
        periodic_length: None,
        walls,
    }
}

/// What one binary impact did: contact duration, restitution, peaks, and the final state.
struct Impact {
    duration: f64,
    restitution: f64,
    peak_force: f64,
    peak_overlap: f64,
    world: World,
}

/// Runs a one- or two-particle impact until the contact has ended. The overlap δ(t) is
/// followed step by step and its zero crossings interpolated linearly, so that the contact
/// time is resolved to O(Δt²). The normal direction is `normal` (from particle 0 towards its
/// partner); the partner is particle 1 or, with one particle, the wall.
fn impact(mut world: World, normal: Vec3, overlap_of: impl Fn(&World) -> f64) -> Impact {
    let approach = |w: &World| {
        let v = &w.state().velocity;
        let rel = if v.len() > 1 { v[0] - v[1] } else { v[0] };
        rel.dot(&normal)
    };
    let v_in = approach(&world);
    let dt = world.config().dt;
    let (mut start, mut end) = (None, None);
    let (mut peak_force, mut peak_overlap) = (0.0f64, 0.0f64);
    let mut previous = overlap_of(&world);
    for _ in 0..10_000_000u64 {
        world.step(&QuiescentFluid).expect("an impact scene is stable");
        let now = overlap_of(&world);
        let t = world.time();
        if previous <= 0.0 && now > 0.0 && start.is_none() {
            start = Some(t - dt * now / (now - previous));
        }
        if start.is_some() && previous > 0.0 && now <= 0.0 {
            end = Some(t - dt * now / (now - previous));
            break;
        }
        peak_force = peak_force.max(world.forces()[0].norm());
        peak_overlap = peak_overlap.max(now);
        previous = now;
    }
    let (start, end) = (start.expect("the grains touch"), end.expect("the grains separate"));
    // Take the exit velocity a few steps after separation, when no contact force acts.
    world.run(3, &QuiescentFluid).expect("free flight is stable");
    Impact {
        duration: end - start,
        restitution: -approach(&world) / v_in,
        peak_force,
        peak_overlap,
        world,
    }
}

fn pair_overlap(w: &World) -> f64 {
    let s = w.state();
    let r: Vec<f64> = s
        .class
        .iter()
        .map(|&c| w.class_constants()[c as usize].radius)
        .collect();
    r[0] + r[1]
        - crate::neighbour::minimum_image(s.position[1] - s.position[0], w.config().domain.periodic_length).norm()
}

fn bed_overlap(w: &World) -> f64 {
    let s = w.state();
    w.class_constants()[s.class[0] as usize].radius - s.position[0].y
}

/// The closed forms of a linear spring–dashpot impact, and the engine's result.
struct VoigtImpact {
    restitution: f64,
    contact_time: f64,
    result: Impact,
}

/// One Voigt normal impact at damping ratio `zeta`, sphere–sphere (d = 5.15 and 15.6 mm, the
/// paper's size ratio 3) or sphere–bed, with velocity prediction `lambda` and the contact
/// resolved by `steps` steps.
fn voigt_impact(precision: Precision, zeta: f64, wall: bool, lambda: f64, steps: f64) -> VoigtImpact {
    let m = paper_material();
    let classes = vec![class("small", 5.15e-3, 1318.0, m), class("large", 15.6e-3, 1318.0, m)];
    let contact = voigt(1.7e-3, zeta, 0.4);
    let probe = World::new(
        config(precision, 1e-7, contact, open(vec![Wall::bed()]), m),
        classes.clone(),
        ParticleState::default(),
    )
    .unwrap();
    let label = if wall { "small–wall" } else { "small–large" };
    let mode = probe
        .stability()
        .modes
        .iter()
        .find(|md| md.label == format!("{label} normal"))
        .unwrap();
    let damped = (1.0 - mode.zeta * mode.zeta).sqrt();
    let contact_time = PI / (mode.omega * damped);
    let restitution = (-mode.zeta * PI / damped).exp();
    let dt = contact_time / steps;
    let speed = 0.1;
    let gap = 4.0 * speed * dt;
    let mut s = ParticleState::default();
    let mut cfg = config(
        precision,
        dt,
        contact,
        open(if wall { vec![Wall::bed()] } else { vec![] }),
        m,
    );
    cfg.velocity_prediction = lambda;
    let result = if wall {
        s.push_moving(
            0,
            Vec3::new(0.0, 2.575e-3 + gap, 0.0),
            Vec3::new(0.0, -speed, 0.0),
            Vec3::zeros(),
        );
        impact(World::new(cfg, classes, s).unwrap(), -Vec3::y(), bed_overlap)
    } else {
        s.push_moving(0, Vec3::zeros(), Vec3::new(speed, 0.0, 0.0), Vec3::zeros());
        s.push_moving(
            1,
            Vec3::new(2.575e-3 + 7.8e-3 + gap, 0.0, 0.0),
            Vec3::zeros(),
            Vec3::zeros(),
        );
        impact(World::new(cfg, classes, s).unwrap(), Vec3::x(), pair_overlap)
    };
    VoigtImpact {
        restitution,
        contact_time,
        result,
    }
}

/// Linear spring–dashpot normal impacts, sphere–sphere and sphere–bed, for ζ = 0.05 … 0.9:
/// restitution e = exp(−ζπ/√(1 − ζ²)) and contact time t_c = π/(ω₀ √(1 − ζ²)) with
/// ω₀ = √(k_n/M), within the 0.5 %, for both velocity predictions. The contact
/// crossings are interpolated, so t_c is resolved to O(Δt²). With λ = 1/2 (LAMMPS's
/// half-step dashpot) the error in e is first order, about 5 % at ζ = 0.9 with t_c/2000,
/// hence t_c/40000; with λ = 1 it is second order and t_c/4000 suffices. The observed orders
/// (from the ζ = 0.9 wall impact at t_c/2000 and t_c/4000) are checked to ±0.2.
pub fn voigt_normal_impacts(precision: Precision) -> Vec<Check> {
    let mut checks = Vec::new();
    for (lambda, steps) in [(0.5, 40_000.0), (1.0, 4_000.0)] {
        for &zeta in &[0.05, 0.1, 0.3, 0.5, 0.7, 0.9] {
            for wall in [false, true] {
                let r = voigt_impact(precision, zeta, wall, lambda, steps);
                let label = if wall { "small–wall" } else { "small–large" };
                let test = format!("Voigt {label} impact, ζ = {zeta}, λ = {lambda}");
                checks.push(Check::new(
                    &test,
                    "restitution e",
                    r.restitution,
                    r.result.restitution,
                    5e-3,
                ));
                checks.push(Check::new(
                    &test,
                    "contact time t_c (s)",
                    r.contact_time,
                    r.result.duration,
                    5e-3,
                ));
            }
        }
        let error = |steps| {
            let r = voigt_impact(precision, 0.9, true, lambda, steps);
            (r.result.restitution / r.restitution - 1.0).abs()
        };
        let order = (error(2000.0) / error(4000.0)).log2();
        let expected = if lambda == 0.5 { 1.0 } else { 2.0 };
        checks.push(
            Check::new(
                format!("Voigt restitution convergence, λ = {lambda}"),
                "observed order in Δt",
                expected,
                order,
                0.2,
            )
            .with_scale(1.0),
        );
    }
    checks
}

/// The Hertz closed forms for an elastic normal impact at relative speed v:
/// δ_max = (15 m* v² / (16 E* √R*))^(2/5), F_max = (4/3) E* √R* δ_max^(3/2) and
/// t_c = 2.9432 δ_max / v.
fn hertz_closed_form(e_star: f64, r_star: f64, m_star: f64, v: f64) -> (f64, f64, f64) {
    let delta = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let force = 4.0 / 3.0 * e_star * r_star.sqrt() * delta.powf(1.5);
    (delta, force, 2.943_2 * delta / v)
}

/// Chung & Ooi (2011) tests 1 and 2 with the Hertz–Mindlin law, elastic (e = 1): two glass
/// spheres at ±10 m/s (published F_max ≈ 10.7 kN, t_c ≈ 40.3 µs, δ_max ≈ 0.274 mm) and an
/// aluminium-alloy sphere on a rigid wall at 0.2 m/s (F_max ≈ 11.4 kN, t_c ≈ 0.73 ms). The
/// published values carry three digits, hence 1 %; against the closed form, computed to full
/// precision, the step t_c/4000 gives errors near 1e-4, checked at 0.2 %.
pub fn hertz_chung_ooi(precision: Precision) -> Vec<Check> {
    let contact = ContactModel::HertzMindlin {
        restitution: 1.0,
        friction: 0.0,
    };
    let mut checks = chung_ooi_spheres(precision, contact);
    checks.extend(chung_ooi_wall(precision, contact));
    checks
}

/// Chung & Ooi (2011) test 1 with the law `contact`: two glass spheres (R = 0.01 m,
/// E = 48 GPa, ν = 0.2, 2800 kg/m³) meet head-on at ±10 m/s; the peak force, contact time
/// and peak overlap against the published values (1 %) and the Hertz closed form (0.2 %),
/// and the elastic restitution.
fn chung_ooi_spheres(precision: Precision, contact: ContactModel) -> Vec<Check> {
    let mut checks = Vec::new();
    let glass = Material {
        youngs_modulus: 48e9,
        poisson_ratio: 0.2,
    };
    let classes = vec![class("glass", 0.02, 2800.0, glass)];
    let m = 2800.0 * A3 * 0.02f64.powi(3);
    let (delta, force, tc) = hertz_closed_form(1.0 / (2.0 * glass.compliance()), 0.005, m / 2.0, 20.0);
    let dt = tc / 4000.0;
    let mut s = ParticleState::default();
    s.push_moving(0, Vec3::zeros(), Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
    s.push_moving(
        0,
        Vec3::new(0.02 + 60.0 * dt, 0.0, 0.0),
        Vec3::new(-10.0, 0.0, 0.0),
        Vec3::zeros(),
    );
    let r = impact(
        World::new(config(precision, dt, contact, open(vec![]), glass), classes, s).unwrap(),
        Vec3::x(),
        pair_overlap,
    );
    let t = "Hertz, Chung & Ooi test 1 (glass spheres ±10 m/s)";
    checks.push(Check::new(t, "F_max (N), published", 10.7e3, r.peak_force, 1e-2));
    checks.push(Check::new(t, "t_c (s), published", 40.3e-6, r.duration, 1e-2));
    checks.push(Check::new(t, "δ_max (m), published", 0.274e-3, r.peak_overlap, 1e-2));
    checks.push(Check::new(t, "F_max (N), closed form", force, r.peak_force, 2e-3));
    checks.push(Check::new(t, "t_c (s), closed form", tc, r.duration, 2e-3));
    checks.push(Check::new(t, "δ_max (m), closed form", delta, r.peak_overlap, 2e-3));
    checks.push(Check::new(t, "restitution (elastic)", 1.0, r.restitution, 2e-3));
    checks
}

/// Chung & Ooi (2011) test 2 with the law `contact`: an aluminium-alloy sphere (R = 0.1 m,
/// E = 70 GPa, ν = 0.3, 2699 kg/m³) falls on a rigid wall at 0.2 m/s; the peak force and
/// contact time against the published values (1 %), and those and the peak overlap against
/// the Hertz closed form (0.2 %).
fn chung_ooi_wall(precision: Precision, contact: ContactModel) -> Vec<Check> {
    let mut checks = Vec::new();
    let al = Material {
        youngs_modulus: 70e9,
        poisson_ratio: 0.3,
    };
    let rigid = Material {
        youngs_modulus: f64::INFINITY,
        poisson_ratio: 0.3,
    };
    let classes = vec![class("Al alloy", 0.2, 2699.0, al)];
    let m = 2699.0 * A3 * 0.2f64.powi(3);
    let (delta, force, tc) = hertz_closed_form(1.0 / al.compliance(), 0.1, m, 0.2);
    let dt = tc / 4000.0;
    let mut s = ParticleState::default();
    s.push_moving(
        0,
        Vec3::new(0.0, 0.1 + 4.0 * 0.2 * dt, 0.0),
        Vec3::new(0.0, -0.2, 0.0),
        Vec3::zeros(),
    );
    let r = impact(
        World::new(
            config(precision, dt, contact, open(vec![Wall::bed()]), rigid),
            classes,
            s,
        )
        .unwrap(),
        -Vec3::y(),
        bed_overlap,
    );
    let t = "Hertz, Chung & Ooi test 2 (Al sphere on rigid wall 0.2 m/s)";
    checks.push(Check::new(t, "F_max (N), published", 11.4e3, r.peak_force, 1e-2));
    checks.push(Check::new(t, "t_c (s), published", 0.73e-3, r.duration, 1e-2));
    checks.push(Check::new(t, "F_max (N), closed form", force, r.peak_force, 2e-3));
    checks.push(Check::new(t, "t_c (s), closed form", tc, r.duration, 2e-3));
    checks.push(Check::new(t, "δ_max (m), closed form", delta, r.peak_overlap, 2e-3));
    checks
}

/// The paper's Voigt law at each contact's own load (eq. 12) is Hertz's spring: undamped
/// (ζ = 0), two of the paper's small grains (d₁ = 5.15 mm, E = 5.0e5 Pa) meeting at U_max =
/// 0.85 m/s follow Hertz's closed forms, and one on the bed wall at 0.85 m/s too; the step
/// t_c/4000 gives errors near 1e-4, checked at 0.2 % as for Chung & Ooi's tests.
pub fn own_load_is_hertz(precision: Precision) -> Vec<Check> {
    let mut checks = Vec::new();
    let contact = ContactModel::OwnLoad {
        damping_ratio: 0.0,
        friction: 0.0,
        clamp_tension: false,
    };
    let paper = paper_material();
    let (d, density, v): (f64, f64, f64) = (5.15e-3, 1318.0, 0.85);
    let m = density * A3 * d.powi(3);
    let classes = vec![class("small", d, density, paper)];
    let (delta, force, tc) = hertz_closed_form(1.0 / (2.0 * paper.compliance()), d / 4.0, m / 2.0, v);
    let dt = tc / 4000.0;
    let mut s = ParticleState::default();
    s.push_moving(0, Vec3::zeros(), Vec3::new(v / 2.0, 0.0, 0.0), Vec3::zeros());
    s.push_moving(
        0,
        Vec3::new(d + 60.0 * dt, 0.0, 0.0),
        Vec3::new(-v / 2.0, 0.0, 0.0),
        Vec3::zeros(),
    );
    let r = impact(
        World::new(config(precision, dt, contact, open(vec![]), paper), classes.clone(), s).unwrap(),
        Vec3::x(),
        pair_overlap,
    );
    let t = "Voigt at the own load, undamped: two small grains at U_max";
    checks.extend(against_hertz(t, (delta, force, tc), &r));
    checks.push(Check::new(t, "restitution (elastic)", 1.0, r.restitution, 2e-3));
    let (delta, force, tc) = hertz_closed_form(1.0 / (2.0 * paper.compliance()), d / 2.0, m, v);
    let dt = tc / 4000.0;
    let mut s = ParticleState::default();
    s.push_moving(
        0,
        Vec3::new(0.0, d / 2.0 + 4.0 * v * dt, 0.0),
        Vec3::new(0.0, -v, 0.0),
        Vec3::zeros(),
    );
    let r = impact(
        World::new(
            config(precision, dt, contact, open(vec![Wall::bed()]), paper),
            classes,
            s,
        )
        .unwrap(),
        -Vec3::y(),
        bed_overlap,
    );
    let t = "Voigt at the own load, undamped: a small grain on the bed wall at U_max";
    checks.extend(against_hertz(t, (delta, force, tc), &r));
    checks
}

/// An impact's peak force, contact time and peak overlap against Hertz's closed forms
/// `(δ_max, F_max, t_c)` ([`hertz_closed_form`]), at 0.2 %.
fn against_hertz(test: &str, (delta, force, tc): (f64, f64, f64), r: &Impact) -> [Check; 3] {
    [
        Check::new(test, "F_max (N), Hertz closed form", force, r.peak_force, 2e-3),
        Check::new(test, "t_c (s), Hertz closed form", tc, r.duration, 2e-3),
        Check::new(test, "δ_max (m), Hertz closed form", delta, r.peak_overlap, 2e-3),
    ]
}

/// Oblique impacts on a flat wall in the gross-sliding regime (Chung & Ooi test 4 set-up:
/// alumina, R = 2.55 mm, E = 380 GPa, ν = 0.23, μ = 0.092, e = 0.98, |v| = 3.9 m/s): a
/// sphere that slides throughout the contact leaves with v_x' = v_x − μ (1 + e) v_z and
/// ω = (5/2) μ (1 + e) v_z / r, with e the normal restitution the run itself measures. Both
/// laws are checked: Hertz–Mindlin as in the paper's test, and the Voigt law undamped (e = 1,
/// where its Coulomb limit μ e_n equals μ F_n). Sliding holds for tan θ > (7/2) μ (1 + e), so
/// the angles are 45°–80° from the normal. The closed form is exact for sliding throughout;
/// the 1 % tolerance covers the first steps of contact, where the spring builds up.
pub fn oblique_impacts(precision: Precision) -> Vec<Check> {
    let alumina = Material {
        youngs_modulus: 380e9,
        poisson_ratio: 0.23,
    };
    let (radius, speed, mu) = (2.55e-3, 3.9, 0.092);
    let classes = vec![class("alumina", 2.0 * radius, 4000.0, alumina)];
    let m = 4000.0 * A3 * (2.0 * radius).powi(3);
    let laws = [
        (
            "Hertz–Mindlin",
            ContactModel::HertzMindlin {
                restitution: 0.98,
                friction: mu,
            },
        ),
        ("Voigt, undamped", voigt(50.0, 0.0, mu)),
    ];
    let mut checks = Vec::new();
    for (name, contact) in laws {
        for &angle in &[45.0f64, 60.0, 80.0] {
            let (vx, vz) = (speed * angle.to_radians().sin(), speed * angle.to_radians().cos());
            let (_, _, tc) = hertz_closed_form(1.0 / (2.0 * alumina.compliance()), radius, m, vz);
            let dt = tc / 4000.0;
            let mut s = ParticleState::default();
            s.push_moving(
                0,
                Vec3::new(0.0, radius + 4.0 * vz * dt, 0.0),
                Vec3::new(vx, -vz, 0.0),
                Vec3::zeros(),
            );
            let w = World::new(
                config(precision, dt, contact, open(vec![Wall::bed()]), alumina),
                classes.clone(),
                s,
            )
            .unwrap();
            let r = impact(w, -Vec3::y(), bed_overlap);
            let e = r.restitution;
            let out = &r.world.state();
            let test = format!("{name} oblique impact {angle}° from normal");
            checks.push(Check::new(
                &test,
                "tangential exit speed v_x' (m/s)",
                vx - mu * (1.0 + e) * vz,
                out.velocity[0].x,
                1e-2,
            ));
            checks.push(Check::new(
                &test,
                "spin ω (rad/s)",
                2.5 * mu * (1.0 + e) * vz / radius,
                -out.angular_velocity[0].z,
                1e-2,
            ));
        }
    }
    checks
}

/// The Voigt law with the paper's constants (eqs. 13–15) at reference load `load` (N),
/// damping ratio `zeta` and friction `friction`; the dashpot may pull (docs/physics.md §3).
fn voigt(load: f64, zeta: f64, friction: f64) -> ContactModel {
    ContactModel::Voigt {
        stiffness: VoigtStiffness::Hertz {
            reference_load: load,
            damping_ratio: zeta,
        },
        friction,
        clamp_tension: false,
    }
}

/// The paper's Voigt contact with critical damping, for a bed-level scene.
fn paper_voigt() -> ContactModel {
    voigt(1.733e-3, 1.0, 0.4)
}

/// A sphere launched sliding along the bed without spin ends rolling without slip at
/// u = 5 u₀ / 7 (friction's impulse on a solid sphere, I = m d²/10). The spring and dashpot
/// of the tangential contact leave a small ringing; averaged over the last 0.05 s, the
/// velocity is within 0.5 %.
pub fn rolling_without_slip(precision: Precision) -> Vec<Check> {
    let m = paper_material();
    let classes = vec![class("small", 5.15e-3, 1318.0, m)];
    let u0 = 0.1;
    let mut cfg = config(precision, 2e-4, paper_voigt(), open(vec![Wall::bed()]), m);
    cfg.gravity = Vec3::new(0.0, -9.81, 0.0);
    let c = cfg.fluid.class_constants(&classes[0], 9.81);
    let mut s = ParticleState::default();
    let k_wall = (16.0 / 9.0 * (1.0 / (2.0 * m.compliance())).powi(2) * c.radius * 1.733e-3).cbrt();
    s.push_moving(
        0,
        Vec3::new(0.0, c.radius - c.mass * 9.81 / k_wall, 0.0),
        Vec3::new(u0, 0.0, 0.0),
        Vec3::zeros(),
    );
    let mut world = World::new(cfg, classes, s).unwrap();
    world.run(1000, &QuiescentFluid).unwrap();
    let (mut u, mut spin, n) = (0.0, 0.0, 250);
    for _ in 0..n {
        world.step(&QuiescentFluid).unwrap();
        u += world.state().velocity[0].x / n as f64;
        spin += -world.state().angular_velocity[0].z * c.radius / n as f64;
    }
    let test = "Voigt sphere launched sliding on the bed";
    vec![
        Check::new(test, "rolling speed u (m/s)", 5.0 * u0 / 7.0, u, 5e-3),
        Check::new(test, "contact-point slip ωr (m/s)", 5.0 * u0 / 7.0, spin, 5e-3),
    ]
}

/// A block of four spheres with rotation locked (a rigid block) on the bed with gravity
/// tilted by θ: it stays put for tan θ < μ and slides with a = g (sin θ − μ cos θ) above.
/// Below the limit the block only creeps by the elastic stretch of its tangential springs,
/// |x| < m g sin θ / k_t, which is checked against 1e-3 of a diameter; above it the measured
/// acceleration (from velocities 0.1 s apart, after the contacts have settled) is within
/// 0.5 % of the closed form.
pub fn block_on_incline(precision: Precision) -> Vec<Check> {
    let m = paper_material();
    let mu: f64 = 0.4;
    let mut block = class("block", 5.15e-3, 1318.0, m);
    block.rotates = false;
    let d = block.diameter;
    let mut checks = Vec::new();
    let limit = mu.atan().to_degrees();
    for &theta in &[limit - 3.0, limit + 3.0, limit + 15.0] {
        let mut cfg = config(precision, 2e-4, paper_voigt(), open(vec![Wall::bed()]), m);
        let th = theta.to_radians();
        cfg.gravity = Vec3::new(9.81 * th.sin(), -9.81 * th.cos(), 0.0);
        let mut s = ParticleState::default();
        for (i, k) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            s.push(0, Vec3::new(i * d, d / 2.0, k * d));
        }
        let mut world = World::new(cfg, vec![block.clone()], s).unwrap();
        world.run(1000, &QuiescentFluid).unwrap();
        let (x0, v0) = (world.state().position[0].x, world.state().velocity[0].x);
        world.run(500, &QuiescentFluid).unwrap();
        let (x1, v1) = (world.state().position[0].x, world.state().velocity[0].x);
        let test = format!("Voigt rigid block on a {theta:.1}° incline (atan μ = {limit:.1}°)");
        if theta < limit {
            checks.push(Check::new(&test, "creep over 0.1 s (m)", 0.0, x1 - x0, 1e-3).with_scale(d));
        } else {
            let a = 9.81 * (th.sin() - mu * th.cos());
            checks.push(Check::new(
                &test,
                "sliding acceleration (m/s²)",
                a,
                (v1 - v0) / 0.1,
                5e-3,
            ));
        }
    }
    checks
}

/// Free fall from rest: y = y₀ − g t²/2. Velocity Verlet integrates a constant force exactly,
/// so the only error is round-off (1e-12 of the drop).
pub fn free_fall(precision: Precision) -> Vec<Check> {
    let m = paper_material();
    let classes = vec![class("small", 5.15e-3, 1318.0, m)];
    let mut cfg = config(precision, 1e-4, paper_voigt(), open(vec![]), m);
    cfg.gravity = Vec3::new(0.0, -9.81, 0.0);
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.0, 1.0, 0.0));
    let mut world = World::new(cfg, classes, s).unwrap();
    world.run(5000, &QuiescentFluid).unwrap();
    let t = world.time();
    let drop = 0.5 * 9.81 * t * t;
    vec![
        Check::new(
            "free fall, 0.5 s",
            "height (m)",
            1.0 - drop,
            world.state().position[0].y,
            1e-12,
        )
        .with_scale(drop),
        Check::new(
            "free fall, 0.5 s",
            "velocity (m/s)",
            -9.81 * t,
            world.state().velocity[0].y,
            1e-12,
        ),
    ]
}

/// Settling of one grain in still water under eq. (1): (σ + C_M ρ) V dv/dt = (σ − ρ) V g −
/// ½ ρ A₂ d² C_D v². With constant C_D = 0.4 the terminal speed is
/// w = √(4 (σ/ρ − 1) g d / (3 C_D)) and v(t) = w tanh(t/τ), τ = m'/(b w); with Schiller–
/// Naumann, and Di Felice in clear fluid (CFDEMcoupling's settlingTestMPI), the terminal
/// speed solves the same balance with C_D(Re). The drag sees the
/// half-step velocity, an O(Δt/τ) = 1e-3 effect: 0.1 % at terminal speed, 0.5 % in the
/// transient.
pub fn settling_velocity(precision: Precision) -> Vec<Check> {
    let (d, sigma) = (5.15e-3, 1318.0);
    let classes = vec![class("small", d, sigma, paper_material())];
    let mut checks = Vec::new();
    for drag in [
        DragLaw::Constant { cd: 0.4 },
        DragLaw::SchillerNaumann,
        DragLaw::DiFelice,
    ] {
        let (w, tau) = terminal_speed(drag, d, sigma);
        let mut s = ParticleState::default();
        s.push(0, Vec3::new(0.0, 10.0, 0.0));
        let mut world = World::new(settling_config(precision, drag), classes.clone(), s).unwrap();
        let name = match drag {
            DragLaw::SchillerNaumann => "settling in still water, Schiller–Naumann",
            DragLaw::DiFelice => "settling in still water, Di Felice (clear fluid: Dallavalle's C_D)",
            _ => "settling in still water, C_D = 0.4",
        };
        if let DragLaw::Constant { .. } = drag {
            world.run((tau / 1e-4).round() as u64, &QuiescentFluid).unwrap();
            let t = world.time();
            checks.push(Check::new(
                name,
                "speed at t = τ (m/s)",
                w * (t / tau).tanh(),
                -world.state().velocity[0].y,
                5e-3,
            ));
        }
        world.run((20.0 * tau / 1e-4) as u64, &QuiescentFluid).unwrap();
        checks.push(Check::new(
            name,
            "terminal speed (m/s)",
            w,
            -world.state().velocity[0].y,
            1e-3,
        ));
    }
    checks
}

/// The set-up of [`settling_velocity`]: the paper's material and Voigt law, Δt = 0.1 ms,
/// gravity 9.81 m/s² downwards and still water with the drag law `drag`.
fn settling_config(precision: Precision, drag: DragLaw) -> Config {
    let m = paper_material();
    let mut cfg = config(precision, 1e-4, paper_voigt(), open(vec![]), m);
    cfg.gravity = Vec3::new(0.0, -9.81, 0.0);
    cfg.fluid = FluidProperties {
        drag,
        ..FluidProperties::water()
    };
    cfg
}

/// The terminal speed w (m/s) of a grain of diameter `d` (m) and density `sigma` (kg/m³) in
/// still water (1000 kg/m³, ν = 1e-6 m²/s) under eq. (1) with the drag law `drag`: the root
/// of (σ − ρ) A₃ d³ g = b C_D(Re) w² with b = ½ ρ A₂ d², found by bisection. Returns it
/// with the time scale τ = m'/(0.4 b w) of the transient at C_D = 0.4, s, where
/// m' = (σ + ρ/2) A₃ d³ (C_M = 0.5).
fn terminal_speed(drag: DragLaw, d: f64, sigma: f64) -> (f64, f64) {
    let volume = A3 * d * d * d;
    let weight = (sigma - 1000.0) * volume * 9.81;
    let b = 0.5 * 1000.0 * A2 * d * d;
    let mass = (sigma + 500.0) * volume;
    let (mut lo, mut hi) = (1e-6, 10.0);
    for _ in 0..200 {
        let w = 0.5 * (lo + hi);
        if b * drag.coefficient(w * d / 1e-6, 1.0) * w * w > weight {
            hi = w
        } else {
            lo = w
        }
    }
    let w = 0.5 * (lo + hi);
    (w, mass / (b * 0.4 * w))
}

/// Two grains that meet across the periodic boundary collide as if the boundary were not
/// there: the same restitution as the direct Voigt impact closed form (0.5 %), and both
/// positions stay wrapped into [0, L).
pub fn periodic_contact(precision: Precision) -> Vec<Check> {
    let m = paper_material();
    let classes = vec![class("small", 5.15e-3, 1318.0, m), class("large", 15.6e-3, 1318.0, m)];
    let zeta = 0.3;
    let contact = voigt(1.7e-3, zeta, 0.4);
    let length = 0.05;
    let domain = Domain {
        periodic_length: Some(length),
        walls: vec![],
    };
    let dt = 2e-6;
    let mut s = ParticleState::default();
    s.push_moving(
        0,
        Vec3::new(length - 0.002, 0.0, 0.0),
        Vec3::new(0.1, 0.0, 0.0),
        Vec3::zeros(),
    );
    s.push_moving(1, Vec3::new(0.0084, 0.0, 0.0), Vec3::zeros(), Vec3::zeros());
    let r = impact(
        World::new(config(precision, dt, contact, domain, m), classes, s).unwrap(),
        Vec3::x(),
        pair_overlap,
    );
    let e = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    let inside = r.world.state().position.iter().all(|p| (0.0..length).contains(&p.x));
    vec![
        Check::new(
            "Voigt impact across the periodic boundary",
            "restitution e",
            e,
            r.restitution,
            5e-3,
        ),
        Check::new(
            "Voigt impact across the periodic boundary",
            "positions wrapped (1 = yes)",
            1.0,
            inside as u8 as f64,
            0.0,
        ),
    ]
}

/// A jittered lattice of grains of two sizes with random velocities, periodic in x, no walls,
/// no gravity: with damping and friction the total momentum is conserved to round-off
/// (1e-12 of Σ m|v|, pair forces being equal and opposite); without damping and friction the
/// energy (kinetic plus elastic) drifts by less than 1e-4 over 2000 steps at Δt = 0.01 of the
/// stable step.
pub fn conservation(precision: Precision) -> Vec<Check> {
    let m = paper_material();
    let classes = vec![class("small", 5.15e-3, 1318.0, m), class("middle", 9.88e-3, 1318.0, m)];
    let mut checks = Vec::new();
    for (damped, contact) in [(true, paper_voigt()), (false, voigt(1.733e-3, 0.0, 0.0))] {
        let (s, length) = periodic_gas();
        let domain = Domain {
            periodic_length: Some(length),
            walls: vec![],
        };
        let probe = World::new(
            config(precision, 1e-6, contact, domain.clone(), m),
            classes.clone(),
            ParticleState::default(),
        )
        .unwrap();
        let dt = 0.01 * probe.stability().limiting().dt_limit;
        let world = World::new(config(precision, dt, contact, domain, m), classes.clone(), s).unwrap();
        checks.push(gas_check(world, damped));
    }
    checks
}

/// The periodic gas of [`conservation`]: 8 × 5 × 5 lattice nodes 10.5 mm apart, each with a
/// grain of a random class of two, its position jittered by up to 0.3 mm and its velocity
/// uniform in ±0.2 m/s per component (seeded, so every call draws the same). Returns the
/// grains and the periodic length (m).
fn periodic_gas() -> (ParticleState, f64) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let (nx, ny, nz, h) = (8, 5, 5, 10.5e-3);
    let length = nx as f64 * h;
    let mut s = ParticleState::default();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let jitter = Vec3::new(rng.gen(), rng.gen(), rng.gen()) * 0.3e-3;
                let v = Vec3::new(rng.gen(), rng.gen(), rng.gen()).add_scalar(-0.5) * 0.4;
                s.push_moving(
                    rng.gen_range(0..2),
                    Vec3::new(i as f64, j as f64, k as f64) * h + jitter,
                    v,
                    Vec3::zeros(),
                );
            }
        }
    }
    (s, length)
}

/// Runs the gas `world` 2000 steps and checks, where `damped`, its momentum change against
/// 1e-12 of Σ m|v| at the start, or else its energy (kinetic plus elastic, J) to 1e-4.
fn gas_check(mut world: World, damped: bool) -> Check {
    let p0 = world.momentum();
    let e0 = world.kinetic_energy() + world.elastic_energy();
    let scale: f64 = {
        let st = world.state();
        (0..st.len())
            .map(|p| world.class_constants()[st.class[p] as usize].mass * st.velocity[p].norm())
            .sum()
    };
    world.run(2000, &QuiescentFluid).unwrap();
    if damped {
        let dp = (world.momentum() - p0).norm();
        Check::new(
            "periodic gas, damped with friction",
            "momentum change |ΔP| / Σ m|v|",
            0.0,
            dp,
            1e-12,
        )
        .with_scale(scale)
    } else {
        let e1 = world.kinetic_energy() + world.elastic_energy();
        Check::new("periodic gas, undamped frictionless", "energy (J)", e0, e1, 1e-4)
    }
}

/// What a head-on impact measures: the peak overlap, and, where the grains part, the
/// restitution coefficient and the contact time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactMeasure {
    /// The largest overlap δ_max, m.
    pub peak_overlap: f64,
    /// The restitution coefficient e (separation over approach speed), where the grains part.
    pub restitution: Option<f64>,
    /// The contact time t_c, s, where the grains part.
    pub contact_time: Option<f64>,
}

/// The closed forms of a linear spring–dashpot impact with natural frequency ω₀ = `omega`
/// (rad/s), damping ratio ζ = `zeta` and approach speed v₀ = `speed` (m/s), the overlap
/// obeying δ'' + 2ζω₀δ' + ω₀²δ = 0 from δ = 0, δ' = v₀. The peak overlap comes at δ' = 0:
/// for ζ < 1 at t* = atan2(√(1−ζ²), ζ)/ω_d with δ_max = v₀/ω_d e^(−ζω₀t*) sin(ω_d t*),
/// ω_d = ω₀√(1−ζ²); for ζ = 1 at t* = 1/ω₀ with δ_max = v₀/(e ω₀); for ζ > 1 at
/// t* = ln(r₂/r₁)/(r₁ − r₂) with r₁,₂ = −ζω₀ ± ω₀√(ζ²−1). Only for ζ < 1 do the grains
/// part: e = exp(−ζπ/√(1−ζ²)), t_c = π/ω_d. A ζ within 1e-6 of 1 (critical damping computed
/// with round-off) is taken as critical.
pub fn linear_impact(omega: f64, zeta: f64, speed: f64) -> ImpactMeasure {
    if (zeta - 1.0).abs() <= 1e-6 {
        ImpactMeasure {
            peak_overlap: speed / (std::f64::consts::E * omega),
            restitution: None,
            contact_time: None,
        }
    } else if zeta < 1.0 {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let t = (1.0 - zeta * zeta).sqrt().atan2(zeta) / wd;
        ImpactMeasure {
            peak_overlap: speed / wd * (-zeta * omega * t).exp() * (wd * t).sin(),
            restitution: Some((-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp()),
            contact_time: Some(PI / wd),
        }
    } else {
        let s = omega * (zeta * zeta - 1.0).sqrt();
        let (r1, r2) = (-zeta * omega + s, -zeta * omega - s);
        let t = (r2 / r1).ln() / (r1 - r2);
        ImpactMeasure {
            peak_overlap: speed / (2.0 * s) * ((r1 * t).exp() - (r2 * t).exp()),
            restitution: None,
            contact_time: None,
        }
    }
}

/// Two grains of class `class` meeting head-on at relative speed `speed` (m/s) under
/// `config`'s contact law and time step, with gravity, walls and fluid forces removed (the
/// added mass stays in the inertia, as in the bed). Followed until they part or for twenty
/// natural periods of the pair's normal mode: the peak overlap, and the restitution and
/// contact time (its crossings interpolated, O(Δt²)) where they part. The time step is not
/// checked against the stable one, so that a sweep may go up to it.
pub fn head_on_impact(config: &Config, classes: &[ParticleClass], class: u16, speed: f64) -> ImpactMeasure {
    let mut cfg = config.clone();
    cfg.gravity = Vec3::zeros();
    cfg.domain = open(vec![]);
    cfg.fluid.drag = DragLaw::Off;
    cfg.fluid.inertia_force = false;
    cfg.background_damping = 0.0;
    let d = classes[class as usize].diameter;
    let gap = 4.0 * speed * cfg.dt;
    let mut s = ParticleState::default();
    s.push_moving(class, Vec3::zeros(), Vec3::new(speed / 2.0, 0.0, 0.0), Vec3::zeros());
    s.push_moving(
        class,
        Vec3::new(d + gap, 0.0, 0.0),
        Vec3::new(-speed / 2.0, 0.0, 0.0),
        Vec3::zeros(),
    );
    let mut world = World::new_unchecked(cfg, classes.to_vec(), s).expect("an impact scene is valid");
    let name = &classes[class as usize].name;
    let omega = world
        .stability()
        .modes
        .iter()
        .find(|m| m.label == format!("{name}–{name} normal"))
        .map_or(1.0, |m| m.omega);
    let dt = world.config().dt;
    let steps = ((40.0 * PI / omega) / dt).ceil() as u64 + 10;
    let (mut start, mut end, mut peak) = (None, None, 0.0f64);
    let mut previous = pair_overlap(&world);
    for _ in 0..steps {
        if world.step(&QuiescentFluid).is_err() {
            break;
        }
        let now = pair_overlap(&world);
        let t = world.time();
        if previous <= 0.0 && now > 0.0 && start.is_none() {
            start = Some(t - dt * now / (now - previous));
        }
        if start.is_some() && previous > 0.0 && now <= 0.0 {
            end = Some(t - dt * now / (now - previous));
            break;
        }
        peak = peak.max(now);
        previous = now;
    }
    let parted = start.zip(end).map(|(a, b)| b - a);
    let restitution = parted.map(|_| {
        let _ = world.run(3, &QuiescentFluid);
        let v = &world.state().velocity;
        (v[1].x - v[0].x) / speed
    });
    ImpactMeasure {
        peak_overlap: peak,
        restitution,
        contact_time: parted,
    }
}
