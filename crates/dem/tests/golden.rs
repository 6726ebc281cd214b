//! Golden pair forces, one file per contact law (`tests/golden/<law>.txt`), as LAMMPS's unit
//! tests keep theirs: for a fixed set of contacts (a small and a large grain of the paper's
//! material, and the small grain against the acrylic wall; approaching, sticking, sliding past
//! Coulomb's limit and separating while the dashpot pulls) each file holds the inputs, the pair
//! constants the law derives from the two materials (its row of numbers) and the exact force,
//! tangential force and advanced spring the law's pure function gives.
//!
//! The tolerance is zero: every number is written in Rust's shortest round-trip form, so the
//! text is equal exactly where every bit is, and any change to a law, to its pair constants or
//! to the shared tangential spring shows here as the first line that differs. The same
//! contacts computed four to a vector of lanes must give each lane the bits it gets alone
//! (the pair kernel computes them that way). A deliberate change of a law is blessed with
//! `SHEETFLOW_BLESS=1 cargo test -p sheetflow-dem --test golden`, which rewrites the files;
//! the commit then says why the forces changed.

use dem::contact::{ContactForce, ContactLaw, Geometry, PairTable, Side, TableTask};
use dem::lanes::F64x4;
use dem::presets::{paper_voigt, PAPER_MATERIAL};
use dem::{ContactModel, Material, Vec3, VoigtStiffness};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The paper's grains (σ = 1318 kg/m³, E = 0.5 MPa, ν = 0.3, added mass C_M = 0.5 in water)
/// of diameters 5.15 mm and 15.6 mm.
fn sides() -> Vec<Side> {
    let material = PAPER_MATERIAL;
    [5.15e-3, 15.6e-3]
        .iter()
        .map(|d: &f64| {
            let volume = std::f64::consts::PI / 6.0 * d.powi(3);
            Side {
                radius: 0.5 * d,
                mass: (1318.0 + 0.5 * 1000.0) * volume,
                material,
            }
        })
        .collect()
}

/// The flume's acrylic walls as the paper models them.
const WALL: Material = PAPER_MATERIAL;

/// The time step of the contacts, s (cases/paper.toml's).
const DT: f64 = 6.25e-5;

/// One contact: its name, whether it is the two grains or the small grain and the wall, its
/// geometry and the tangential spring it starts from (in the tangent plane, m).
struct Contact {
    name: &'static str,
    wall: bool,
    overlap: f64,
    normal_speed: f64,
    tangential_velocity: [f64; 3],
    spring: [f64; 3],
}

/// The unit normal of every contact: off the axes, so that every component is exercised.
fn normal() -> Vec3 {
    Vec3::new(0.3, -0.2, 0.9).normalize()
}

/// A tangent of [`normal`] scaled to `length`.
fn tangent(length: f64) -> [f64; 3] {
    let t = normal().cross(&Vec3::new(1.0, 0.0, 0.0)).normalize() * length;
    [t.x, t.y, t.z]
}

fn contacts() -> Vec<Contact> {
    let mut all = Vec::new();
    for wall in [false, true] {
        all.extend([
            Contact {
                name: "approaching",
                wall,
                overlap: 1.0e-4,
                normal_speed: 0.05,
                tangential_velocity: [0.0; 3],
                spring: [0.0; 3],
            },
            Contact {
                name: "sticking",
                wall,
                overlap: 2.0e-4,
                normal_speed: 0.01,
                tangential_velocity: tangent(0.02),
                spring: tangent(1.0e-6),
            },
            Contact {
                name: "sliding",
                wall,
                overlap: 2.0e-4,
                normal_speed: 0.0,
                tangential_velocity: tangent(0.3),
                spring: tangent(2.0e-3),
            },
            Contact {
                name: "separating",
                wall,
                overlap: 2.0e-6,
                normal_speed: -0.2,
                tangential_velocity: tangent(-0.01),
                spring: tangent(1.0e-7),
            },
        ]);
    }
    all
}

/// The laws' files and the case choices they hold.
fn laws() -> Vec<(&'static str, ContactModel)> {
    vec![
        ("voigt", paper_voigt(1.0)),
        (
            "voigt-explicit",
            ContactModel::Voigt {
                stiffness: VoigtStiffness::Explicit {
                    kn: 1.0e4,
                    kt: 2.857e3,
                    gamma_n: 50.0,
                    gamma_t: 25.0,
                },
                friction: 0.4,
                clamp_tension: true,
            },
        ),
        (
            "own-load",
            // Clamped, so that the separating contacts, whose dashpot outpulls the spring,
            // exercise the clamp; the paper's Voigt law above does not clamp.
            ContactModel::OwnLoad {
                damping_ratio: 1.0,
                friction: 0.4,
                clamp_tension: true,
            },
        ),
        (
            "hertz-mindlin",
            ContactModel::HertzMindlin {
                restitution: 0.5,
                friction: 0.4,
            },
        ),
    ]
}

fn v(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn geometry(c: &Contact) -> Geometry {
    Geometry {
        normal: normal(),
        overlap: c.overlap,
        normal_speed: c.normal_speed,
        tangential_velocity: v(c.tangential_velocity),
    }
}

fn list(values: impl IntoIterator<Item = f64>) -> String {
    values
        .into_iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The golden text of one law: its contacts, each with its inputs, its pair numbers and its
/// outputs; and the check that four contacts in lanes give each the bits it gets alone.
struct Golden<'a>(&'a [Contact]);

impl TableTask for Golden<'_> {
    type Output = String;

    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) -> String {
        let mut text = String::new();
        let mut alone = Vec::new();
        for c in self.0 {
            let pair = if c.wall { table.wall(0) } else { table.particle(0, 1) };
            let mut spring = v(c.spring);
            let f = L::force(pair, &geometry(c), &mut spring, DT);
            let _ = writeln!(
                text,
                "{} {}: overlap {:?} m, normal ({}), normal speed {:?} m/s, tangential velocity ({}) m/s, spring ({}) m, dt {DT:?} s\n  \
                 pair numbers {}\n  force ({}) N, tangential ({}) N, spring ({}) m",
                c.name,
                if c.wall { "small grain and wall" } else { "small and large grain" },
                c.overlap,
                list(normal().iter().copied()),
                c.normal_speed,
                list(c.tangential_velocity),
                list(c.spring),
                list(L::numbers(pair)),
                list(f.force.iter().copied()),
                list(f.tangential.iter().copied()),
                list(spring.iter().copied()),
            );
            alone.push((pair, f, spring));
        }
        for (batch, results) in self.0.chunks(4).zip(alone.chunks(4)) {
            let pairs: Vec<L::Pair<f64>> = results.iter().map(|r| *r.0).collect();
            let lanes = L::lanes::<F64x4>(&pairs);
            let g: Vec<Geometry> = batch.iter().map(geometry).collect();
            let at = |f: &dyn Fn(usize) -> f64| F64x4::from_fn(|l| f(l.min(batch.len() - 1)));
            let vec3 = |f: &dyn Fn(usize) -> Vec3| Vector3::new(at(&|l| f(l).x), at(&|l| f(l).y), at(&|l| f(l).z));
            let gl = Geometry {
                normal: vec3(&|l| g[l].normal),
                overlap: at(&|l| g[l].overlap),
                normal_speed: at(&|l| g[l].normal_speed),
                tangential_velocity: vec3(&|l| g[l].tangential_velocity),
            };
            let mut spring = vec3(&|l| v(batch[l].spring));
            let f: ContactForce<F64x4> = L::force(&lanes, &gl, &mut spring, F64x4::from_fn(|_| DT));
            for (l, (_, alone, alone_spring)) in results.iter().enumerate() {
                let lane = |x: &Vector3<F64x4>| Vec3::new(x.x.0[l], x.y.0[l], x.z.0[l]);
                for (what, a, b) in [
                    ("force", lane(&f.force), alone.force),
                    ("tangential", lane(&f.tangential), alone.tangential),
                    ("spring", lane(&spring), *alone_spring),
                ] {
                    assert!(
                        a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{}: the {what} of lane {l} is {a:?} in lanes and {b:?} alone",
                        batch[l].name
                    );
                }
            }
        }
        text
    }
}

#[test]
fn every_law_gives_its_golden_forces_to_the_bit() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let bless = std::env::var_os("SHEETFLOW_BLESS").is_some();
    let contacts = contacts();
    for (name, model) in laws() {
        let table = model.pair_table(&sides(), WALL);
        let text = format!(
            "# The golden pair forces of {model:?}. Written by SHEETFLOW_BLESS=1 cargo test -p sheetflow-dem --test golden \
             (tests/golden.rs says what they guard); do not edit by hand.\n{}",
            table.run(Golden(&contacts))
        );
        let path = dir.join(format!("{name}.txt"));
        if bless {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &text).unwrap();
            continue;
        }
        let stored = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (SHEETFLOW_BLESS=1 writes it)", path.display()));
        if let Some((k, (now, was))) = text.lines().zip(stored.lines()).enumerate().find(|(_, (a, b))| a != b) {
            panic!(
                "{name}: line {} of {} differs\n  now: {now}\n  was: {was}\n(a deliberate change of the law is blessed with \
                 SHEETFLOW_BLESS=1, and its commit says why)",
                k + 1,
                path.display()
            );
        }
        assert_eq!(
            text.lines().count(),
            stored.lines().count(),
            "{name}: the number of lines"
        );
    }
}
