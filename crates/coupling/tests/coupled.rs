//! Two-way coupling hands the fluid exactly the momentum the grains lose to drag.
//!
//! The scene: 424 seeded grains of the paper's three sizes in a small periodic flume with the
//! paper's Voigt law, water with C_D = 0.4, and the built-in k–ε column placed with its bottom
//! inside the bed and a sheared profile, so that grains straddle several cells and feel
//! different fluid velocities. Over each exchange interval of 10 DEM steps:
//! - the drag impulse on the grains (summed here independently, grain by grain, from a twin
//!   world stepped in the same field) equals the coupler's per-cell impulse summed over the
//!   cells, and minus the momentum its source hands the fluid at the velocities the grains
//!   saw, to round-off (relative 1e-12: a few hundred terms of similar size);
//! - the grains' drag slows the fluid near the bed: after 20 exchanges the first cell of the
//!   two-way column (fluid fraction held at 1, so that the drag acts alone) is slower than the
//!   one-way one (the grains are slower than the flow).

use column::{Closure, Column, Drive, Forcing, Grid, Wall};
use coupling::coupler::{BuiltinFluid, Coupler, Mode, Settings};
use coupling::exchange::ColumnField;
use dem::bed::{grid_bed, GridLayout};
use dem::{Config, ContactModel, Domain, FluidProperties, Material, ParticleClass, Vec3, VoigtStiffness, World};

const LENGTH: f64 = 0.06;
const WIDTH: f64 = 0.04;
const BOTTOM: f64 = 0.012;

fn classes() -> Vec<ParticleClass> {
    [("small", 5.15e-3), ("middle", 9.88e-3), ("large", 15.6e-3)]
        .iter()
        .map(|&(name, diameter)| ParticleClass {
            name: name.into(),
            diameter,
            density: 1318.0,
            material: Material {
                youngs_modulus: 5.0e5,
                poisson_ratio: 0.3,
            },
            rotates: true,
        })
        .collect()
}

fn world() -> World {
    let dm: f64 = 10.2e-3;
    let mut config = Config {
        dt: 1e-12,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        domain: Domain::flume(LENGTH, WIDTH),
        fluid: FluidProperties::water(),
        contact: ContactModel::Voigt {
            stiffness: VoigtStiffness::Hertz {
                reference_load: (1318.0 - 1000.0) * dem::particles::A3 * dm.powi(3) * 9.81,
                damping_ratio: 1.0,
            },
            friction: 0.4,
            clamp_tension: false,
        },
        wall_material: classes()[0].material,
        skin: 1e-3,
        safety_factor: 0.3,
        max_overlap_fraction: 0.25,
        velocity_prediction: 0.5,
        background_damping: 0.0,
    };
    config.dt = World::new(config.clone(), classes(), Default::default())
        .unwrap()
        .stability()
        .dt_allowed();
    let layout = GridLayout {
        counts: vec![400, 16, 8],
        length: LENGTH,
        width: WIDTH,
        gap: 0.0,
        jitter: 0.3,
        seed: 7,
    };
    World::new(config, classes(), grid_bed(&classes(), &layout).unwrap()).unwrap()
}

fn column() -> Column {
    let forcing = Forcing::Oscillatory {
        u_max: 0.85,
        period: 5.0,
    };
    let mut c = Column::new(
        Grid::stretched(0.1, 20, 1.1),
        1e-6,
        Closure::KEpsilon(Wall::nikuradse(0.0102)),
        Drive::Pressure(forcing),
    );
    c.set_state(0.0, |y| 0.85 * (y / 0.02).min(1.0));
    c
}

fn coupler(mode: Mode, floor: f64) -> Coupler<BuiltinFluid> {
    let world = world();
    let interval = 10.0 * world.config().dt;
    let column = column();
    let area = LENGTH * WIDTH;
    let settings = Settings {
        mode,
        steps_per_exchange: 10,
        bottom: BOTTOM,
        fluctuation: None,
        density: 1000.0,
        cell_volume: (0..column.grid().len())
            .map(|i| column.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: floor,
    };
    Coupler::new(world, BuiltinFluid::new(column, 1, interval), settings, 0)
}

#[test]
fn momentum_handed_to_the_fluid_is_minus_the_drag_impulse() {
    let mut c = coupler(Mode::TwoWay, 0.2);
    let mut twin = world();
    let mut drag = Vec::new();
    for _ in 0..5 {
        let profile = c.profile().clone();
        let field = ColumnField {
            profile: &profile,
            bottom: BOTTOM,
            fluctuation: None,
            dt: twin.config().dt,
        };
        let mut impulse = 0.0;
        for _ in 0..10 {
            twin.step(&field).unwrap();
            twin.drag(&field, &mut drag);
            impulse += drag.iter().map(|(_, f)| f.x).sum::<f64>() * twin.config().dt;
        }
        c.exchange_step().unwrap();
        let scale = impulse.abs();
        assert!(scale > 0.0, "the grains feel no drag");
        assert!(
            (c.last_impulse - impulse).abs() <= 1e-12 * scale,
            "per-cell impulse {} against the grains' {impulse}",
            c.last_impulse
        );
        assert!(
            (c.last_handed_momentum + impulse).abs() <= 1e-12 * scale,
            "handed {} against the grains' {impulse}",
            c.last_handed_momentum
        );
    }
}

/// With the fluid fraction held at 1 (floor 1), the drag alone acts: it must slow the fluid.
#[test]
fn grain_drag_slows_the_fluid_near_the_bed_in_two_way_coupling() {
    let (mut one, mut two) = (coupler(Mode::OneWay, 1.0), coupler(Mode::TwoWay, 1.0));
    for _ in 0..20 {
        one.exchange_step().unwrap();
        two.exchange_step().unwrap();
    }
    let (u1, u2) = (one.profile().u[0], two.profile().u[0]);
    assert!(u2 < u1, "two-way first cell {u2} m/s, one-way {u1} m/s");
}

/// The installed OpenFOAM, or None with the reason printed (an error when CI requires it).
fn openfoam() -> Option<coupling::openfoam::Installation> {
    match coupling::openfoam::Installation::locate() {
        Ok(i) => Some(i),
        Err(e) if std::env::var_os("SHEETFLOW_REQUIRE_OPENFOAM").is_some() => {
            panic!("SHEETFLOW_REQUIRE_OPENFOAM is set but OpenFOAM is not usable: {e}")
        }
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

/// A folder other users may enter (a solver run as `nobody` must reach its case).
fn open_tempdir() -> tempfile::TempDir {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    dir
}

fn foam_coupler(
    foam: coupling::openfoam::Installation,
    mode: Mode,
    transport: coupling::openfoam::live::Transport,
    dir: &std::path::Path,
    exchanges: usize,
) -> Coupler<coupling::openfoam::live::FoamFluid> {
    let world = world();
    let dt = world.config().dt;
    let builtin = column();
    let (u, k, eps) = builtin.fields();
    let case = coupling::openfoam::case::ColumnCase {
        grid: builtin.grid().clone(),
        viscosity: 1e-6,
        closure: builtin.closure(),
        constants: *builtin.constants(),
        forcing: *builtin.forcing().unwrap(),
        dt: 10.0 * dt,
        steps: exchanges,
        write_every: 1,
        initial: coupling::openfoam::case::InitialState {
            u: u.to_vec(),
            k: k.to_vec(),
            epsilon: eps.to_vec(),
        },
    };
    let fluid =
        coupling::openfoam::live::FoamFluid::start(foam, case, dir, 1, transport, std::time::Duration::from_secs(120))
            .unwrap();
    let area = LENGTH * WIDTH;
    let settings = Settings {
        mode,
        steps_per_exchange: 10,
        bottom: BOTTOM,
        fluctuation: None,
        density: 1000.0,
        cell_volume: (0..builtin.grid().len())
            .map(|i| builtin.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: 1.0,
    };
    Coupler::new(world, fluid, settings, 0)
}

#[test]
fn file_and_socket_transports_give_the_same_run() {
    let Some(foam) = openfoam() else { return };
    let hook = std::path::PathBuf::from(env!("CARGO_BIN_EXE_sheetflow-hook"));
    let n = 6;
    let (d1, d2) = (open_tempdir(), open_tempdir());
    let mut file = foam_coupler(
        foam.clone(),
        Mode::OneWay,
        coupling::openfoam::live::Transport::File,
        d1.path(),
        n,
    );
    let mut socket = foam_coupler(
        foam,
        Mode::OneWay,
        coupling::openfoam::live::Transport::Socket { hook },
        d2.path(),
        n,
    );
    let mut builtin = coupler(Mode::OneWay, 1.0);
    for _ in 0..n {
        file.exchange_step().unwrap();
        socket.exchange_step().unwrap();
        builtin.exchange_step().unwrap();
    }
    socket.fluid.finish().unwrap();
    let (a, b, c) = (&file.profile().u, &socket.profile().u, &builtin.profile().u);
    let d_fs = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let d_fb = a.iter().zip(c).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    eprintln!("file vs socket {d_fs:.3e} m/s, file vs built-in {d_fb:.3e} m/s");
    assert!(d_fs < 1e-9, "file and socket transports differ by {d_fs} m/s");
}
