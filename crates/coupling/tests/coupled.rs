//! Coupled runs: two-way coupling hands the fluid exactly the momentum the grains lose to
//! drag, and OpenFOAM's two transports (file, socket) give the same run as each other and as
//! the built-in column within the stated tolerances (each test says its own).
//!
//! The scene: 424 seeded grains of the paper's three sizes in a small periodic flume with the
//! paper's Voigt law, water with C_D = 0.4, and the built-in k–ε column placed with its bottom
//! inside the bed and a sheared profile, so that grains straddle several cells and feel
//! different fluid velocities. Over each exchange interval of 10 DEM steps:
//! - with the column through the bed (fluid fraction about 0.75 in its lowest cells, those of a loose lattice, Di Felice
//!   drag, the fluid inertia force on), the impulse of the drag and added-mass forces on the
//!   grains (summed here independently, grain by grain, from a twin world stepped in the same
//!   field) equals the coupler's per-cell impulse summed over the cells, and minus the
//!   momentum its source hands the fluid at the velocities the grains saw, to round-off
//!   (relative 1e-12: a few hundred terms of similar size);
//! - the grains' drag slows the fluid near the bed: after 20 exchanges the first cell of the
//!   two-way column (fluid fraction held at 1, so that the drag acts alone) is slower than the
//!   one-way one (the grains are slower than the flow).
//!
//! And a socket-coupled solver that dies, hangs, writes garbage, or runs without its hook
//! (the hook cannot start, or cannot reach the socket) stops the run with an error that says
//! which, quoting the log; these run against fake OpenFOAM utilities in a private folder.

mod common;
use common::openfoam;
use common::private_tempdir;
use dem::presets::{paper_config, PAPER_MATERIAL};

use column::{BedMixing, Closure, Column, Drive, Forcing, Grid, Wall};
use coupling::coupler::{BuiltinFluid, Coupler, Mode, Settings};
use coupling::exchange::{BedView, ColumnField, NearBed};
use dem::bed::{grid_bed, GridLayout};
use dem::{Domain, FluidField, ParticleClass, Vec3, World};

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
            material: PAPER_MATERIAL,
            rotates: true,
        })
        .collect()
}

fn world() -> World {
    let mut config = paper_config(1e-12, Vec3::new(0.0, -9.81, 0.0), Domain::flume(LENGTH, WIDTH));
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
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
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
        near_bed: NearBed::Still,
        fluctuation: None,
        eddy_lifetime: 0.3,
        density: 1000.0,
        cell_volume: (0..column.grid().len())
            .map(|i| column.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: floor,
        return_flow: false,
        kernel: coupling::exchange::Kernel::Volume,
        forcing: None,
    };
    Coupler::new(world, BuiltinFluid::new(column, 1, interval), settings, 0)
}

/// The scene of the conservation test: the column through the bed from the bed wall (y = 0)
/// in cells of d₁ with a Di Felice drag (hindered by the cells' fluid fraction) and the
/// fluid inertia force on, under the oscillatory forcing, so that the added-mass force
/// acts too.
fn bed_coupler() -> Coupler<BuiltinFluid> {
    let mut world = world();
    let mut config = world.config().clone();
    config.fluid.drag = dem::DragLaw::DiFelice;
    config.fluid.inertia_force = true;
    world = World::resume(config, classes(), world.snapshot()).unwrap();
    let interval = 10.0 * world.config().dt;
    let top = world.state().position.iter().map(|p| p.y).fold(0.0, f64::max);
    let forcing = Forcing::Oscillatory {
        u_max: 0.85,
        period: 5.0,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    };
    let mut column = Column::new(
        Grid::through_bed(top, 5.15e-3, top + 0.08, 1.1),
        1e-6,
        Closure::KEpsilon(Wall::Smooth),
        Drive::Pressure(forcing.clone()),
    );
    column.set_bed_mixing(BedMixing::Damped { packed: 0.4 });
    let surface = top - 0.01;
    column.set_state(0.0, |y| 0.85 * ((y - surface) / 0.02).clamp(0.0, 1.0));
    let area = LENGTH * WIDTH;
    let settings = Settings {
        mode: Mode::TwoWay,
        steps_per_exchange: 10,
        bottom: 0.0,
        near_bed: NearBed::Still,
        fluctuation: None,
        eddy_lifetime: 0.3,
        density: 1000.0,
        cell_volume: (0..column.grid().len())
            .map(|i| column.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: 0.05,
        return_flow: false,
        kernel: coupling::exchange::Kernel::Centre,
        forcing: Some(forcing),
    };
    Coupler::new(world, BuiltinFluid::new(column, 1, interval), settings, 0)
}

#[test]
fn momentum_handed_to_the_fluid_is_minus_the_grains_drag_and_added_mass_in_a_bed() {
    let mut c = bed_coupler();
    let mut twin = World::resume(c.world.config().clone(), classes(), c.world.snapshot()).unwrap();
    let radii: Vec<f64> = twin
        .state()
        .class
        .iter()
        .map(|&k| twin.class_constants()[k as usize].radius)
        .collect();
    let inside = c.fluid_fraction()[..4].iter().fold(1.0f64, |a, &b| a.min(b));
    assert!(inside < 0.8, "the bed's cells hold fluid fraction {inside}: not a bed");
    let (rho, cm) = (1000.0, twin.config().fluid.added_mass_coefficient);
    let mut drag = Vec::new();
    for _ in 0..5 {
        let (profile, alpha) = (c.profile().clone(), c.fluid_fraction().to_vec());
        let field = ColumnField {
            profile: &profile,
            bottom: 0.0,
            near_bed: NearBed::Still,
            fluctuation: None,
            forcing: c.settings().forcing.clone(),
            bed: Some(BedView {
                fluid_fraction: &alpha,
                radii: &radii,
                return_flow: (&[], &[]),
                kernel: coupling::exchange::Kernel::Centre,
            }),
        };
        let mut impulse = 0.0;
        for _ in 0..10 {
            let before = twin.state().velocity.clone();
            twin.step(&field).unwrap();
            twin.drag(&field, &mut drag);
            let dt = twin.config().dt;
            let du = field.acceleration(0, &Vec3::zeros(), twin.time()).x;
            for (p, (_, f)) in drag.iter().enumerate() {
                let volume = 4.0 / 3.0 * std::f64::consts::PI * radii[p].powi(3);
                let dv = (twin.state().velocity[p].x - before[p].x) / dt;
                impulse += (f.x + cm * rho * volume * (du - dv)) * dt;
            }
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

/// The OpenFOAM coupler of `mode` over `exchanges` exchanges through the file transport
/// and through the socket transport (the test hook), each in a private folder, returned with
/// them: the caller keeps the folders while the couplers run.
fn both_transports(
    foam: coupling::openfoam::Installation,
    mode: Mode,
    exchanges: usize,
) -> (
    [tempfile::TempDir; 2],
    Coupler<coupling::foam_fluid::FoamFluid>,
    Coupler<coupling::foam_fluid::FoamFluid>,
) {
    use coupling::foam_fluid::Transport;
    let hook = std::path::PathBuf::from(env!("CARGO_BIN_EXE_coupling-test-hook"));
    let dirs = [private_tempdir(), private_tempdir()];
    let file = foam_coupler(foam.clone(), mode, Transport::File, dirs[0].path(), exchanges);
    let socket = foam_coupler(foam, mode, Transport::Socket { hook }, dirs[1].path(), exchanges);
    (dirs, file, socket)
}

fn foam_coupler(
    foam: coupling::openfoam::Installation,
    mode: Mode,
    transport: coupling::foam_fluid::Transport,
    dir: &std::path::Path,
    exchanges: usize,
) -> Coupler<coupling::foam_fluid::FoamFluid> {
    let world = world();
    let dt = world.config().dt;
    let builtin = column();
    let (u, k, eps) = builtin.fields();
    let case = coupling::openfoam::case::ColumnCase {
        grid: builtin.grid().clone(),
        viscosity: 1e-6,
        closure: builtin.closure(),
        constants: *builtin.constants(),
        forcing: builtin.forcing().unwrap().clone(),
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
        coupling::foam_fluid::FoamFluid::start(foam, case, dir, 1, transport, std::time::Duration::from_secs(120))
            .unwrap();
    let area = LENGTH * WIDTH;
    let settings = Settings {
        mode,
        steps_per_exchange: 10,
        bottom: BOTTOM,
        near_bed: NearBed::Still,
        fluctuation: None,
        eddy_lifetime: 0.3,
        density: 1000.0,
        cell_volume: (0..builtin.grid().len())
            .map(|i| builtin.grid().width(i) * area)
            .collect(),
        fluid_fraction_floor: 1.0,
        return_flow: false,
        kernel: coupling::exchange::Kernel::Volume,
        forcing: None,
    };
    Coupler::new(world, fluid, settings, 0)
}

/// One-way with OpenFOAM over 6 exchanges: the file and socket transports give the same
/// profile to 1e-9 m/s (the file transport restarts from fields written with 15 digits; the
/// socket transport reads probes with 15 digits).
#[test]
fn file_and_socket_transports_give_the_same_run() {
    let Some(foam) = openfoam() else { return };
    let n = 6;
    let (_dirs, mut file, mut socket) = both_transports(foam, Mode::OneWay, n);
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

/// Two-way with OpenFOAM over 20 exchanges: the grains' drag changes the near-bed flow by
/// about 0.19 m/s (the built-in two-way column against its one-way twin). The file transport
/// (implicit drag through a porosity source per cell) stays within 0.01 m/s of the built-in
/// column (the same difference as one-way: the time schemes during the start-up from a
/// steep profile). The socket transport hands a running solver its sources one fluid step
/// late (here one exchange, with one fluid step per exchange): it stays within a tenth of the
/// two-way effect of the file transport (measured 1.5e-2 m/s), the stated tolerance for the
/// lag.
#[test]
fn two_way_transports_agree_with_the_built_in_column() {
    let Some(foam) = openfoam() else { return };
    let n = 20;
    let (_dirs, mut file, mut socket) = both_transports(foam, Mode::TwoWay, n);
    let (mut builtin, mut one_way) = (coupler(Mode::TwoWay, 1.0), coupler(Mode::OneWay, 1.0));
    for _ in 0..n {
        file.exchange_step().unwrap();
        socket.exchange_step().unwrap();
        builtin.exchange_step().unwrap();
        one_way.exchange_step().unwrap();
    }
    socket.fluid.finish().unwrap();
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let (f, s, b, o) = (
        &file.profile().u,
        &socket.profile().u,
        &builtin.profile().u,
        &one_way.profile().u,
    );
    eprintln!(
        "two-way: file vs socket {:.3e}, file vs built-in {:.3e}, built-in two-way vs one-way {:.3e} m/s",
        diff(f, s),
        diff(f, b),
        diff(b, o)
    );
    let effect = diff(b, o);
    assert!(effect > 0.05, "the two-way drag changes the flow by only {effect} m/s");
    assert!(
        diff(f, b) < 0.01,
        "file transport against the built-in column: {} m/s",
        diff(f, b)
    );
    assert!(
        diff(f, s) < 0.1 * effect,
        "socket against file transport: {} m/s, the two-way effect {effect} m/s",
        diff(f, s)
    );
}

/// A folder of fake OpenFOAM utilities for `FoamFluid`: meshing succeeds (postProcess
/// writing the centres of `column()`), topoSet does nothing, `pimpleFoam` runs `solver`.
fn fake_openfoam(root: &std::path::Path, solver: &str) -> coupling::openfoam::Installation {
    use std::os::unix::fs::PermissionsExt;
    let bin = root.join("bin");
    let project = root.join("share");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(project.join("etc")).unwrap();
    std::fs::write(project.join("etc/controlDict"), "").unwrap();
    let grid = column().grid().clone();
    let centres: String = grid.centres.iter().map(|c| format!("{c:e}\\n")).collect();
    let scripts = [
        ("blockMesh", "exit 0".to_string()),
        ("topoSet", "exit 0".to_string()),
        (
            "postProcess",
            format!(
                "printf 'internalField nonuniform List<scalar> {}\\n(\\n{centres})\\n;\\n' > 0/Cy",
                grid.len()
            ),
        ),
        ("pimpleFoam", solver.to_string()),
    ];
    for (name, body) in scripts {
        let path = bin.join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    for dir in [root.to_path_buf(), bin.clone()] {
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    coupling::openfoam::Installation {
        bin,
        project_dir: project,
    }
}

/// Runs one exchange of the socket transport against the fake `solver`; its error text.
fn socket_failure(solver: &str, timeout: std::time::Duration) -> String {
    let root = private_tempdir();
    let foam = fake_openfoam(root.path(), solver);
    let world = world();
    let builtin = column();
    let (u, k, eps) = builtin.fields();
    let case = coupling::openfoam::case::ColumnCase {
        grid: builtin.grid().clone(),
        viscosity: 1e-6,
        closure: builtin.closure(),
        constants: *builtin.constants(),
        forcing: builtin.forcing().unwrap().clone(),
        dt: 10.0 * world.config().dt,
        steps: 4,
        write_every: 1,
        initial: coupling::openfoam::case::InitialState {
            u: u.to_vec(),
            k: k.to_vec(),
            epsilon: eps.to_vec(),
        },
    };
    let hook = std::path::PathBuf::from(env!("CARGO_BIN_EXE_coupling-test-hook"));
    let transport = coupling::foam_fluid::Transport::Socket { hook };
    let fluid =
        coupling::foam_fluid::FoamFluid::start(foam, case, &root.path().join("case"), 1, transport, timeout).unwrap();
    let settings = Settings {
        mode: Mode::OneWay,
        steps_per_exchange: 10,
        bottom: BOTTOM,
        near_bed: NearBed::Still,
        fluctuation: None,
        eddy_lifetime: 0.3,
        density: 1000.0,
        cell_volume: vec![1e-6; builtin.grid().len()],
        fluid_fraction_floor: 1.0,
        return_flow: false,
        kernel: coupling::exchange::Kernel::Volume,
        forcing: None,
    };
    let mut c = Coupler::new(world, fluid, settings, 0);
    let e = c.exchange_step().expect_err("the fake solver must fail the exchange");
    e.to_string()
}

/// The hook command the case asks pimpleFoam to run, from its controlDict.
const HOOK: &str = "hook=$(sed -n 's/.*executeCalls *(\"\\(.*\\)\");/\\1/p' system/controlDict)";

#[test]
fn solver_that_dies_stops_the_run_quoting_its_log() {
    let e = socket_failure(
        "echo 'Time = 0.001'; echo '--> FOAM FATAL ERROR: Maximum number of iterations exceeded'; exit 1",
        std::time::Duration::from_secs(30),
    );
    assert!(
        e.contains("pimpleFoam failed") && e.contains("Maximum number of iterations exceeded"),
        "{e}"
    );
}

/// The solver's hook cannot reach the orchestrator's socket (here: it is handed another
/// path): the run stops quoting the hook's own words from the solver's log.
#[test]
fn hook_that_cannot_reach_the_socket_is_quoted_from_the_log() {
    let solver = format!("{HOOK}\nset -- $hook\n\"$1\" /nowhere/exchange.sock\nexit 0");
    let e = socket_failure(&solver, std::time::Duration::from_secs(30));
    assert!(e.contains("ran on without its hook holding it in step"), "{e}");
    assert!(
        e.contains("sheetflow-hook: cannot reach the orchestrator's socket /nowhere/exchange.sock"),
        "{e}"
    );
    assert_eq!(e.matches("cannot reach").count(), 1, "{e}");
}

/// The shell that the solver's systemCall runs cannot start the hook: the run stops quoting
/// the shell's complaint, once, however many exchanges it was repeated for.
#[test]
fn hook_that_cannot_start_is_quoted_from_the_log() {
    let solver = "for i in 1 2 3; do sh -c '/nowhere/sheetflow-hook /nowhere/exchange.sock'; done; exit 0";
    let e = socket_failure(solver, std::time::Duration::from_secs(30));
    assert!(e.contains("ran on without its hook holding it in step"), "{e}");
    assert_eq!(e.matches("/nowhere/sheetflow-hook").count(), 1, "{e}");
}

#[test]
fn solver_that_hangs_is_stopped_at_the_timeout() {
    let started = std::time::Instant::now();
    let e = socket_failure("sleep 60", std::time::Duration::from_millis(500));
    assert!(e.contains("did not finish within 0.5 s"), "{e}");
    assert!(started.elapsed().as_secs() < 20);
}

#[test]
fn solver_that_writes_garbage_is_named_with_the_file() {
    let solver = format!(
        "{HOOK}\nmkdir -p postProcessing/profile/0\nprintf '# Probe\\n0.001 (0.1 0 0) (0.2 0 0) garbage\\n' > \
         postProcessing/profile/0/U\ncp postProcessing/profile/0/U postProcessing/profile/0/k\n$hook\nsleep 5"
    );
    let e = socket_failure(&solver, std::time::Duration::from_secs(30));
    assert!(
        e.contains("postProcessing/profile/0/U") && e.contains("\"garbage\""),
        "{e}"
    );
}
