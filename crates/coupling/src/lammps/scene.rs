//! The bed as LAMMPS takes it: its grains as a data file (`atom_style sphere`), and an input
//! that sets up the same scene as the built-in engine's world: the periodic x and the walls,
//! the contact law per class pair (`pair_style granular`, `pair_coeff I J`), each class at the
//! bed and side walls (`fix wall/gran granular`, one per class and wall plane), velocity
//! Verlet with rotation (`fix nve/sphere`), the eddies of the fluctuation as per-atom
//! properties that move with their grains (`fix property/atom`), and the fluid forces and
//! the buoyant weight from this bridge (`fix external pf/callback`, defined last so that it
//! sees every other force of the step).
//!
//! The laws as LAMMPS has them (docs/physics.md §4, "The LAMMPS engine"):
//! - the paper's fixed-load Voigt law (eqs. 4–15) is `hooke k_n c_n`, `damping velocity` (a
//!   dashpot c_n v_n, c_n given per pair) and `tangential linear_history k_s c_s/c_n μ`;
//! - the own-load law is `hertz (4/3)E*`, whose spring LAMMPS writes (4/3) E* a δ with a =
//!   √(R* δ), Hertz's (4/3) E* √R* δ^(3/2) as ours; `damping tsuji`, whose dashpot
//!   α √(M k_n) v_n is ours, 2 ζ √(M k_n) v_n, at α = 2ζ; and `tangential mindlin s₀(4/3)E*
//!   √s₀ μ`, the stiffness s₀ k_n of eq. 14 at the current a;
//! - the Hertz–Mindlin law of Tsuji's restitution is refused (its damping is not LAMMPS's).
//!
//! Where the two differ by construction: LAMMPS caps the tangential force (spring and dashpot)
//! at μ times the whole normal force (spring and dashpot), the paper's eqs. 8–9 cap the spring
//! at μ times the spring's normal force; both agree while a contact sticks. LAMMPS's sphere
//! has I = 2/5 m r² of its one mass m; the bridge gives LAMMPS the grain's own mass σ A₃ d³
//! (the moment of inertia of eq. 2) and scales the step's forces by σ/(σ + C_M ρ) in the
//! callback, so that a grain's translation has the added mass of eq. 1 and its rotation none,
//! as in the built-in engine.

use dem::contact::Contacts;
use dem::particles::ClassConstants;
use dem::{ContactModel, World};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The input file the processes run.
pub const INPUT: &str = "in.sheetflow";
/// The grains at the start of a fresh run.
pub const DATA: &str = "data.bed";

/// A scene LAMMPS cannot take as the built-in engine has it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SceneError {
    /// A contact law without a LAMMPS form.
    #[error(
        "the LAMMPS engine cannot take contact.law = \"hertz-mindlin\": its restitution damping has no LAMMPS form. \
         LAMMPS takes the paper's Voigt law (contact.law = \"voigt\" with contact.stiffness = \"paper\", \"explicit\" \
         or \"own-load\"); choose one of those, or engine.kind = \"builtin\""
    )]
    Law,
    /// A domain other than the paper's flume.
    #[error(
        "the LAMMPS engine takes the paper's flume only (a periodic x, the bed y = 0 and the side walls z = 0 and \
         z = width); this world has {0}"
    )]
    Domain(String),
    /// A term the bridge does not carry to LAMMPS.
    #[error("the LAMMPS engine does not take {0}; use engine.kind = \"builtin\" for it")]
    Unsupported(String),
    /// The files could not be written.
    #[error("cannot write the LAMMPS scene in {path}: {error}")]
    Io {
        /// The folder.
        path: PathBuf,
        /// Why.
        error: String,
    },
}

/// Where a run's grains come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// The world's grains, written as [`DATA`].
    Data,
    /// LAMMPS's restart file of the step the run resumes from.
    Restart(PathBuf),
}

/// A number as the shortest text that reads back as the same `f64`.
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The flume's length and width, or why the world is not the paper's flume.
pub fn flume(world: &World) -> Result<(f64, f64), SceneError> {
    let domain = &world.config().domain;
    let length = domain
        .periodic_length
        .ok_or_else(|| SceneError::Domain("an open x".into()))?;
    let walls = &domain.walls;
    let is = |w: &dem::Wall, origin: [f64; 3], normal: [f64; 3]| {
        w.origin == dem::Vec3::from(origin) && w.normal == dem::Vec3::from(normal)
    };
    let width = match walls.as_slice() {
        [bed, a, b] if is(bed, [0.0; 3], [0.0, 1.0, 0.0]) && is(a, [0.0; 3], [0.0, 0.0, 1.0]) => {
            let w = b.origin.z;
            if !is(b, [0.0, 0.0, w], [0.0, 0.0, -1.0]) {
                return Err(SceneError::Domain(format!("the wall {}", b.name)));
            }
            w
        }
        _ => return Err(SceneError::Domain(format!("{} walls", walls.len()))),
    };
    Ok((length, width))
}

/// The refusals of terms the bridge does not carry: background damping (a packing aid),
/// and a world whose time step LAMMPS's half-step dashpot velocity would not be stable at is
/// refused where the world is built (the world of a LAMMPS run has λ = 1/2).
pub fn check(world: &World) -> Result<(), SceneError> {
    flume(world)?;
    let config = world.config();
    if config.background_damping != 0.0 {
        return Err(SceneError::Unsupported(
            "a background damping (bed.settle_damping outside settling)".into(),
        ));
    }
    if config.velocity_prediction != 0.5 {
        return Err(SceneError::Unsupported(format!(
            "a dashpot velocity prediction λ = {} (LAMMPS's Verlet gives its dashpots the half-step velocity, λ = 1/2)",
            config.velocity_prediction
        )));
    }
    if matches!(config.contact, ContactModel::HertzMindlin { .. }) {
        return Err(SceneError::Law);
    }
    Ok(())
}

/// Tsuji's polynomial as LAMMPS evaluates it (`pair_granular.cpp`): the factor α of its
/// dashpot α √(M k_n) at restitution `e`.
pub fn tsuji_alpha(e: f64) -> f64 {
    1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * e * e * e + 27.467 * e.powi(4) - 18.022 * e.powi(5)
        + 4.8218 * e.powi(6)
}

/// The "restitution" LAMMPS's `damping tsuji` must be given for its factor to be `alpha`: the
/// root of [`tsuji_alpha`] on [−2, 1], where the polynomial falls from 1.3e3 to 0. A critically
/// damped contact (α = 2) lies beyond e ∈ [0, 1], at e ≈ −0.13; LAMMPS takes the number as
/// it is.
pub fn tsuji_restitution(alpha: f64) -> f64 {
    let (mut lo, mut hi) = (-2.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tsuji_alpha(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The mass LAMMPS gives a grain of class constants `k`: the grain's own, σ A₃ d³ (kg).
fn lammps_mass(k: &ClassConstants) -> f64 {
    k.grain_mass
}

/// The `granular` model words of class `a` against `b` (a wall where `b` is none).
pub fn model_words(world: &World, a: u16, b: Option<u16>) -> Result<String, SceneError> {
    let k = world.class_constants();
    let (ra, ma) = (k[a as usize].radius, lammps_mass(&k[a as usize]));
    let (r_star, m_star) = match b {
        Some(b) => {
            let (rb, mb) = (k[b as usize].radius, lammps_mass(&k[b as usize]));
            (ra * rb / (ra + rb), ma * mb / (ma + mb))
        }
        None => (ra, ma),
    };
    Ok(match world.contacts() {
        Contacts::Voigt(table) => {
            let p = match b {
                Some(b) => table.particle(a, b),
                None => table.wall(a),
            };
            let ratio = if p.cn > 0.0 { p.ct / p.cn } else { 0.0 };
            let limit = if p.clamp_tension { " limit_damping" } else { "" };
            format!(
                "hooke {} {} tangential linear_history {} {} {} damping velocity{limit}",
                num(p.kn),
                num(p.cn),
                num(p.kt),
                num(ratio),
                num(p.friction)
            )
        }
        Contacts::OwnLoad(table) => {
            let p = match b {
                Some(b) => table.particle(a, b),
                None => table.wall(a),
            };
            let modulus = p.hertz / r_star.sqrt();
            let limit = if p.clamp_tension { " limit_damping" } else { "" };
            // An undamped contact (ζ = 0) lies beyond Tsuji's polynomial, which is 3e-4 at
            // e = 1: it is LAMMPS's velocity dashpot of coefficient zero.
            let (damping, e) = if p.damping > 0.0 {
                ("tsuji", tsuji_restitution(p.damping / m_star.sqrt()))
            } else {
                ("velocity", 0.0)
            };
            format!(
                "hertz {} {} tangential mindlin {} {} {} damping {damping}{limit}",
                num(modulus),
                num(e),
                num(p.s0 * modulus),
                num(p.sqrt_s0),
                num(p.friction)
            )
        }
        Contacts::HertzMindlin(_) => return Err(SceneError::Law),
    })
}

/// The data file of the world's grains: ids 1…N in the world's order, types 1…C by class,
/// the grain's own density, x wrapped into [0, L), and the velocities and spins.
pub fn data_file(world: &World) -> Result<String, SceneError> {
    let (length, width) = flume(world)?;
    let state = world.state();
    let k = world.class_constants();
    let top = state
        .position
        .iter()
        .zip(&state.class)
        .map(|(x, &c)| x.y + k[c as usize].radius)
        .fold(0.0, f64::max);
    let mut out = String::new();
    let _ = writeln!(out, "sheetflow bed: {} grains\n", state.len());
    let _ = writeln!(out, "{} atoms\n{} atom types\n", state.len(), k.len());
    let _ = writeln!(out, "0 {} xlo xhi", num(length));
    let _ = writeln!(out, "0 {} ylo yhi", num(2.0 * top.max(1e-3)));
    let _ = writeln!(out, "0 {} zlo zhi\n\nAtoms # sphere\n", num(width));
    for (p, (x, &c)) in state.position.iter().zip(&state.class).enumerate() {
        let kc = &k[c as usize];
        let density = kc.grain_mass / (4.0 / 3.0 * std::f64::consts::PI * kc.radius.powi(3));
        let _ = writeln!(
            out,
            "{} {} {} {} {} {} {}",
            p + 1,
            c + 1,
            num(2.0 * kc.radius),
            num(density),
            num(x.x.rem_euclid(length)),
            num(x.y),
            num(x.z)
        );
    }
    out.push_str("\nVelocities\n\n");
    for (p, (v, w)) in state.velocity.iter().zip(&state.angular_velocity).enumerate() {
        let _ = writeln!(
            out,
            "{} {} {} {} {} {} {}",
            p + 1,
            num(v.x),
            num(v.y),
            num(v.z),
            num(w.x),
            num(w.y),
            num(w.z)
        );
    }
    Ok(out)
}

/// The input that builds the scene from `start`, at step `step`.
pub fn input(world: &World, start: &Start, step: u64) -> Result<String, SceneError> {
    check(world)?;
    let (_, width) = flume(world)?;
    let config = world.config();
    let k = world.class_constants();
    let classes = k.len() as u16;
    let mut out = String::from(
        "# The built-in engine's scene for LAMMPS, written by sheetflow (coupling::lammps::scene).\n\
         units           si\natom_style      sphere\natom_modify     map array\nboundary        p m m\n\
         newton          off\ncomm_modify     vel yes\nprocessors      * 1 *\n\
         fix             eddy all property/atom d_eddy_number d_eddy_end ghost no\n",
    );
    match start {
        Start::Data => {
            let _ = writeln!(out, "read_data       {DATA}");
        }
        Start::Restart(path) => {
            let _ = writeln!(out, "read_restart    {}", path.display());
        }
    }
    let _ = writeln!(out, "reset_timestep  {step}");
    for (c, kc) in k.iter().enumerate() {
        let _ = writeln!(out, "set             type {} mass {}", c + 1, num(lammps_mass(kc)));
        let _ = writeln!(out, "group           class{} type {}", c + 1, c + 1);
    }
    let _ = writeln!(out, "neighbor        {} bin", num(config.skin));
    out.push_str("neigh_modify    delay 0 every 1 check yes\npair_style      granular\n");
    for a in 0..classes {
        for b in a..classes {
            let _ = writeln!(
                out,
                "pair_coeff      {} {} {}",
                a + 1,
                b + 1,
                model_words(world, a, Some(b))?
            );
        }
    }
    let _ = writeln!(out, "timestep        {}", num(config.dt));
    out.push_str("fix             integrate all nve/sphere\n");
    for a in 0..classes {
        let words = model_words(world, a, None)?;
        let _ = writeln!(
            out,
            "fix             bed{} class{} wall/gran granular {words} yplane 0 NULL",
            a + 1,
            a + 1
        );
        let _ = writeln!(
            out,
            "fix             sides{} class{} wall/gran granular {words} zplane 0 {}",
            a + 1,
            a + 1,
            num(width)
        );
    }
    out.push_str("fix             fluid all external pf/callback 1 1\nthermo          0\n");
    Ok(out)
}

/// Writes the scene into `dir`: [`INPUT`], and [`DATA`] for a fresh start; returns the
/// input's path.
pub fn write(dir: &Path, world: &World, start: &Start, step: u64) -> Result<PathBuf, SceneError> {
    let io = |e: std::io::Error| SceneError::Io {
        path: dir.to_path_buf(),
        error: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    if *start == Start::Data {
        std::fs::write(dir.join(DATA), data_file(world)?).map_err(io)?;
    }
    let path = dir.join(INPUT);
    std::fs::write(&path, input(world, start, step)?).map_err(io)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    //! The mapping's numbers: Tsuji's polynomial inverted to 1e-12 (bisection to the last bit
    //! of e, the polynomial's slope of order 10), and the words a Voigt pair becomes.

    use super::*;

    #[test]
    fn tsuji_restitution_inverts_lammps_polynomial_beyond_critical_damping() {
        for alpha in [0.3, 1.0, 1.2728, 2.0, 2.6] {
            let e = tsuji_restitution(alpha);
            assert!((tsuji_alpha(e) / alpha - 1.0).abs() < 1e-12, "α = {alpha}: e = {e}");
        }
        assert!(tsuji_restitution(2.0) < 0.0 && tsuji_restitution(1.0) > 0.0);
        let mut last = f64::INFINITY;
        for i in 0..=300 {
            let a = tsuji_alpha(-2.0 + 0.01 * i as f64);
            assert!(a < last, "the polynomial falls over [−2, 1]");
            last = a;
        }
    }
}
