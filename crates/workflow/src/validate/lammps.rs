//! `sheetflow validate dem --against lammps`: the LAMMPS engine against the built-in engine on
//! deterministic scenes, each run by both from the same grains in the same fixed profile,
//! under the paper's fixed-load Voigt law and under the own-load law:
//!
//! - one grain settling through a linear shear profile (drag of eq. 1 with C_D = 0.4, added
//!   mass, buoyant weight: the forces the bridge sets, no contact);
//! - a normal impact of a 10 mm and a 5 mm grain (dry, no gravity);
//! - a grazing and an oblique impact of the two, undamped, whose contacts slide;
//! - a grain on the bed wall pushed along it by the profile (a wall contact with its spring).
//!
//! Each row compares one quantity at the end of the scene, the largest difference over the
//! grains, against a scale (the larger diameter for positions, the scene's speed for
//! velocities, that speed over the smaller radius for spins). The tolerance is 1e-6: the two
//! engines integrate the same equations in the same order (velocity Verlet, the dashpots and
//! the drag at the half-step velocity), so they differ by round-off, grown by the contacts
//! over a few thousand steps. Two differences are by construction. LAMMPS's `pair granular`
//! puts a pair's moment arm at r − δ/2 (the middle of the overlap), eq. 10 at r: where two
//! grains' contact carries a tangential force, the rows' tolerance is twice the largest
//! overlap over the smaller diameter the scene reached, the relative size of that
//! difference (its walls use r, and their rows keep 1e-6). And a damped contact that slides:
//! LAMMPS caps the tangential spring and dashpot together at μ times the whole
//! normal force, eqs. 8–9 cap the spring alone at μ times the spring's normal force. So the
//! sliding impacts are checked undamped, where the two caps are one, and the damped ones are
//! reported beside the table, unchecked, with their differences.

use anyhow::{Context, Result};
use coupling::exchange::{ColumnField, NearBed, Profile};
use coupling::lammps::bed::{LammpsBed, Launch, Launcher, Plan};
use coupling::lammps::scene::Start;
use coupling::lammps::FieldSettings;
use coupling::protocol::Stamp;
use dem::verification::Check;
use dem::{
    Config, ContactModel, Domain, DragLaw, FluidProperties, Material, ParticleClass, ParticleState, Precision, Vec3,
    VoigtStiffness, World,
};
use std::path::Path;

/// The tolerance of a scene both engines integrate alike.
pub const TOLERANCE: f64 = 1e-6;

/// The paper's grain material (E = 5.0e5 Pa, ν = 0.3, docs/physics.md §4).
fn material() -> Material {
    Material {
        youngs_modulus: 5.0e5,
        poisson_ratio: 0.3,
    }
}

/// A 10 mm and a 5 mm class of the paper's density.
fn classes() -> Vec<ParticleClass> {
    [("large", 10e-3), ("small", 5e-3)]
        .into_iter()
        .map(|(name, diameter)| ParticleClass {
            name: name.into(),
            diameter,
            density: 2650.0,
            material: material(),
            rotates: true,
        })
        .collect()
}

/// The two laws at damping ratio `zeta`: the paper's fixed-load Voigt law at the submerged
/// weight of a 10 mm grain, and the own-load law.
fn laws(zeta: f64) -> [(&'static str, ContactModel); 2] {
    let load = 1650.0 * dem::particles::A3 * 1e-6 * 9.81;
    [
        (
            "fixed-load Voigt",
            ContactModel::Voigt {
                stiffness: VoigtStiffness::Hertz {
                    reference_load: load,
                    damping_ratio: zeta,
                },
                friction: 0.4,
                clamp_tension: false,
            },
        ),
        (
            "own-load Voigt",
            ContactModel::OwnLoad {
                damping_ratio: zeta,
                friction: 0.4,
                clamp_tension: false,
            },
        ),
    ]
}

/// A scene: its grains, whether it is wet (water, gravity), its profile's speed at the top
/// (m/s), its length in steps, its speed scale (m/s) and its contacts' damping ratio.
struct Scene {
    name: &'static str,
    grains: ParticleState,
    wet: bool,
    top_speed: f64,
    steps: u64,
    speed_scale: f64,
    damping_ratio: f64,
    /// Whether a contact of two grains carries a tangential force, and so a moment (LAMMPS's
    /// `pair granular` puts its lever at r − δ/2; its walls, as eq. 10, at r).
    pair_moment: bool,
}

/// The flume the scenes lie in: 0.1 m long, periodic, 0.1 m wide.
const SIZE: f64 = 0.1;

/// A 10 mm and a 5 mm grain 0.2 mm apart in x at mid-flume, their centres `offset` (m)
/// apart in y, approaching each other at `speed` (m/s) each.
fn pair(offset: f64, speed: f64) -> ParticleState {
    let mid = Vec3::new(0.5 * SIZE, 0.05, 0.5 * SIZE);
    let apart = Vec3::new(0.5 * (7.5e-3 + 2e-4), 0.5 * offset, 0.0);
    let mut s = ParticleState::default();
    s.push_moving(0, mid - apart, Vec3::new(speed, 0.0, 0.0), Vec3::zeros());
    s.push_moving(1, mid + apart, Vec3::new(-speed, 0.0, 0.0), Vec3::zeros());
    s
}

/// One 10 mm grain at `height` (m) in the middle of the flume.
fn one(height: f64) -> ParticleState {
    let mut s = ParticleState::default();
    s.push(0, Vec3::new(0.5 * SIZE, height, 0.5 * SIZE));
    s
}

/// A scene of 2,000 steps: wet in a profile of `top` (m/s) at 0.1 m where given, dry
/// otherwise; an undamped oblique impact, whose pair contact carries a moment, where
/// `oblique`.
fn scene(name: &'static str, grains: ParticleState, top: Option<f64>, speed_scale: f64, oblique: bool) -> Scene {
    Scene {
        name,
        grains,
        wet: top.is_some(),
        top_speed: top.unwrap_or(0.0),
        steps: 2000,
        speed_scale,
        damping_ratio: if oblique { 0.0 } else { 1.0 },
        pair_moment: oblique,
    }
}

/// The scenes.
fn scenes() -> Vec<Scene> {
    vec![
        scene(
            "one grain settling through a shear profile",
            one(0.05),
            Some(0.5),
            0.5,
            false,
        ),
        scene(
            "normal impact of a 10 mm and a 5 mm grain",
            pair(0.0, 0.2),
            None,
            0.2,
            false,
        ),
        scene(
            "grazing impact, undamped (slides as it unloads)",
            pair(0.3e-3, 0.2),
            None,
            0.2,
            true,
        ),
        scene(
            "oblique impact at 42°, undamped (slides)",
            pair(5e-3, 0.2),
            None,
            0.2,
            true,
        ),
        scene(
            "a grain on the bed wall under the flow",
            one(5e-3 - 1e-6),
            Some(10.0),
            0.5,
            false,
        ),
    ]
}

/// The scene's engine set-up under `contact`: Δt = 1e-5 s, λ = 1/2 (LAMMPS's), water with
/// C_D = 0.4 and C_M = 0.5 under gravity where wet, nothing where dry.
fn config(scene: &Scene, contact: ContactModel) -> Config {
    let fluid = if scene.wet {
        FluidProperties {
            drag: DragLaw::Constant { cd: 0.4 },
            ..FluidProperties::water()
        }
    } else {
        FluidProperties::none()
    };
    Config {
        dt: 1e-5,
        gravity: if scene.wet {
            Vec3::new(0.0, -9.81, 0.0)
        } else {
            Vec3::zeros()
        },
        domain: Domain::flume(SIZE, SIZE),
        fluid,
        contact,
        wall_material: material(),
        skin: 1e-3,
        safety_factor: 1.0,
        max_overlap_fraction: 0.5,
        velocity_prediction: 0.5,
        background_damping: 0.0,
        precision: Precision::Double,
    }
}

/// The fixed profile: u rising linearly from 0 at the bed to `top` (m/s) at 0.1 m, in 20
/// cells, no turbulence.
fn profile(top: f64) -> Profile {
    let cells = 20;
    let h = SIZE / cells as f64;
    let faces: Vec<f64> = (0..=cells).map(|i| i as f64 * h).collect();
    let centres: Vec<f64> = (0..cells).map(|i| (i as f64 + 0.5) * h).collect();
    Profile {
        stamp: Stamp { exchange: 0, time: 0.0 },
        u: centres.iter().map(|y| top * y / SIZE).collect(),
        k: vec![0.0; cells],
        epsilon: vec![0.0; cells],
        centres,
        faces,
        bed_shear: None,
    }
}

/// The scene run by the built-in engine, and the largest overlap it saw over the smaller
/// diameter of its pair.
fn builtin(scene: &Scene, contact: ContactModel) -> Result<(ParticleState, f64)> {
    let mut world = World::new(config(scene, contact), classes(), scene.grains.clone())?;
    let profile = profile(scene.top_speed);
    let field = ColumnField {
        profile: &profile,
        bottom: 0.0,
        near_bed: NearBed::Still,
        fluctuation: None,
        forcing: None,
        bed: None,
    };
    let mut peak = 0.0f64;
    for _ in 0..scene.steps {
        world.step(&field)?;
        peak = peak.max(world.max_overlap());
    }
    Ok((world.state().clone(), peak))
}

/// The scene run by LAMMPS on one process, in `folder`.
fn lammps(scene: &Scene, contact: ContactModel, folder: &Path) -> Result<ParticleState> {
    let mut world = World::new(config(scene, contact), classes(), scene.grains.clone())?;
    let launch = Launch {
        launcher: Launcher::Mpirun,
        processes: 1,
        program: vec![std::env::current_exe()?.display().to_string(), "lammps-rank".into()],
    };
    let plan = Plan {
        end_step: scene.steps,
        steps_per_exchange: scene.steps,
        restart_steps: Vec::new(),
        restart_every: 0,
        gather_every: 1,
    };
    let profile = profile(scene.top_speed);
    let mut bed = LammpsBed::start(
        &launch,
        folder,
        &world,
        &FieldSettings::still(),
        Start::Data,
        &plan,
        (&profile, &[]),
    )?;
    bed.receive(&mut world, None)?;
    bed.finish()?;
    Ok(world.state().clone())
}

/// The largest difference over the grains of their positions (m), velocities (m/s) and
/// spins (rad/s).
fn differences(ours: &ParticleState, theirs: &ParticleState) -> [f64; 3] {
    let largest = |a: &[Vec3], b: &[Vec3]| a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
    [
        largest(&ours.position, &theirs.position),
        largest(&ours.velocity, &theirs.velocity),
        largest(&ours.angular_velocity, &theirs.angular_velocity),
    ]
}

/// The scales the differences are measured against: the larger diameter (m), the scene's
/// speed (m/s), that speed over the smaller radius (rad/s).
fn scales(scene: &Scene) -> [f64; 3] {
    [10e-3, scene.speed_scale, scene.speed_scale / 2.5e-3]
}

/// The rows of one scene under one law: the largest difference over the grains of the
/// position, velocity and spin at its end, each within [`TOLERANCE`] of its scale; where a
/// contact of two grains carries a tangential force, within twice the largest overlap over
/// the smaller diameter `peak`, the relative difference of the two engines' moments
/// (LAMMPS's `pair granular` puts the lever at r − δ/2, eq. 10 at r).
fn rows(scene: &Scene, law: &str, ours: &ParticleState, theirs: &ParticleState, peak: f64) -> Vec<Check> {
    let test = format!("{law}: {}", scene.name);
    let names = ["position (m), scale 10 mm", "velocity (m/s)", "spin (rad/s)"];
    let (tolerance, why) = if scene.pair_moment {
        (
            2.0 * peak,
            format!(" (2 δ/d = {:.1e}: LAMMPS's moment arm is r − δ/2)", 2.0 * peak),
        )
    } else {
        (TOLERANCE, String::new())
    };
    names
        .into_iter()
        .zip(differences(ours, theirs).into_iter().zip(scales(scene)))
        .map(|(quantity, (difference, scale))| {
            Check::new(
                &test,
                format!("largest difference of {quantity}{why}"),
                0.0,
                difference,
                tolerance,
            )
            .with_scale(scale)
        })
        .collect()
}

/// Every scene under both laws, LAMMPS's runs in `folder`/NN; and, not checked, the damped
/// sliding impacts, whose caps differ by construction (the note says by how much).
pub fn deterministic(folder: &Path) -> Result<(Vec<Check>, String)> {
    let mut checks = Vec::new();
    for (s, scene) in scenes().iter().enumerate() {
        for (l, (law, contact)) in laws(scene.damping_ratio).into_iter().enumerate() {
            let ((ours, peak), theirs) = both(scene, law, contact, &folder.join(format!("{s}{l}")))?;
            checks.extend(rows(scene, law, &ours, &theirs, peak));
        }
    }
    let mut note = String::from(
        "\nNot checked, by construction different: the same impacts critically damped (ζ = 1). LAMMPS caps the \
         tangential spring and dashpot together at μ times the whole normal force (spring and dashpot); eqs. 8–9 \
         cap the spring alone at μ times the spring's normal force and drop the dashpot while the contact slides. \
         Largest differences at the end, over the scales above:\n\n| scene | law | position | velocity | spin |\n|---|---|---|---|---|\n",
    );
    for (s, scene) in scenes()
        .iter_mut()
        .enumerate()
        .filter(|(_, sc)| sc.damping_ratio == 0.0)
    {
        scene.damping_ratio = 1.0;
        for (l, (law, contact)) in laws(1.0).into_iter().enumerate() {
            let ((ours, _), theirs) = both(scene, law, contact, &folder.join(format!("{s}{l}-damped")))?;
            let [p, v, w] = differences(&ours, &theirs);
            let [sp, sv, sw] = scales(scene);
            note.push_str(&format!(
                "| {} (ζ = 1) | {law} | {:.2e} | {:.2e} | {:.2e} |\n",
                scene.name.split(',').next().unwrap_or(scene.name),
                p / sp,
                v / sv,
                w / sw
            ));
        }
    }
    Ok((checks, note))
}

/// The scene under `contact` on both engines, LAMMPS's in `folder`.
fn both(
    scene: &Scene,
    law: &str,
    contact: ContactModel,
    folder: &Path,
) -> Result<((ParticleState, f64), ParticleState)> {
    let ours = builtin(scene, contact).with_context(|| format!("{law}: {}", scene.name))?;
    let theirs = lammps(scene, contact, folder).with_context(|| format!("{law}: {} on LAMMPS", scene.name))?;
    Ok((ours, theirs))
}
