//! The OpenFOAM adapter against the real solvers, and its errors for a missing, crashing or
//! silent solver and for corrupted output.
//!
//! With OpenFOAM installed (scripts/install-openfoam.sh; CI installs it and sets
//! SHEETFLOW_REQUIRE_OPENFOAM=1 so that a missing solver fails instead of skipping):
//! - the paper's rough-bed k–ε column (8 cells, 3 periods of 400 steps): built-in and
//!   pimpleFoam agree to 2 % of U_max in velocity and 5 % in f_w and k — the default
//!   tolerances; with the formulations matched they agree to about 0.2 % at this step (0.04 %
//!   at 2000 steps per period), the rest being the two time schemes (Crank–Nicolson
//!   against backward differences);
//! - the laminar column started from Stokes' solution: both within 0.5 % of U_max of it
//!   after 2 periods (the spatial error of 60 graded cells is about 0.1 %);
//! - the steady smooth half channel: built-in and boundaryFoam give the same u_τ to 1e-6
//!   (both converge to the same discrete steady state).
//!
//! Always (fake solvers written as shell scripts, so no OpenFOAM is needed): a missing
//! solver names the install script; a solver that exits non-zero or prints FOAM FATAL ERROR
//! is quoted from its log; one that writes nothing, or a field file that is cut short, is
//! named with its file (and line).

mod common;
use common::openfoam;

use column::{Closure, Column, Drive, Forcing, Grid, Wall};
use coupling::crosscheck::{self, Setup};
use coupling::openfoam::case::{ChannelCase, ColumnCase};
use coupling::openfoam::{FoamError, Installation};
use std::path::Path;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(300);

fn paper_column() -> Column {
    let forcing = Forcing::Oscillatory {
        u_max: 0.85,
        period: 5.0,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    };
    let grid = Grid::from_first_cell(0.10, 0.0102, 1.05);
    Column::new(
        grid,
        1e-6,
        Closure::KEpsilon(Wall::nikuradse(0.0102)),
        Drive::Pressure(forcing),
    )
}

#[test]
fn paper_column_agrees_with_pimple_foam() {
    let Some(foam) = openfoam() else { return };
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup {
        column: paper_column(),
        periods: 3,
        steps_per_period: 400,
        phases: 8,
        sinks: Vec::new(),
    };
    let c = crosscheck::run(&setup, &foam, dir.path(), TIMEOUT).unwrap();
    eprintln!(
        "paper column: velocity {:.2e} U_max, f_w {:.5} vs {:.5} ({:+.2e}), lead {:.2}° vs {:.2}°, k {:.2e}",
        c.velocity_error(),
        c.builtin.friction_factor,
        c.foam.friction_factor,
        c.friction_factor_error(),
        c.builtin.phase_lead_degrees,
        c.foam.phase_lead_degrees,
        c.k_error()
    );
    assert!(
        c.velocity_error() < 0.02,
        "velocity differs by {} U_max",
        c.velocity_error()
    );
    assert!(c.friction_factor_error().abs() < 0.05);
    assert!(c.k_error() < 0.05);
    assert!(c.phase_lead_difference().abs() < 2.0);
    assert_eq!(c.phases.len(), 8);
    assert_eq!(c.shear.times.len(), 400);
}

#[test]
fn laminar_columns_follow_stokes() {
    let Some(foam) = openfoam() else { return };
    let (u_max, period, nu) = (0.85, 5.0, 1e-6);
    let exact = column::analytic::stokes_second_problem(u_max, period, nu);
    let forcing = Forcing::Oscillatory {
        u_max,
        period,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    };
    let mut column = Column::new(
        Grid::stretched(0.02, 60, 100f64.powf(1.0 / 59.0)),
        nu,
        Closure::Laminar,
        Drive::Pressure(forcing),
    );
    column.set_state(0.0, |y| exact(y, 0.0));
    let setup = Setup {
        column,
        periods: 2,
        steps_per_period: 800,
        phases: 8,
        sinks: Vec::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let c = crosscheck::run(&setup, &foam, dir.path(), TIMEOUT).unwrap();
    let worst = |builtin: bool| {
        c.phases
            .iter()
            .flat_map(|p| {
                let t = period + p.phase_degrees / 360.0 * period;
                let u = if builtin { &p.builtin_u } else { &p.foam_u };
                c.centres
                    .iter()
                    .zip(u)
                    .map(move |(&y, &v)| (v - exact(y, t)).abs() / u_max)
            })
            .fold(0.0, f64::max)
    };
    let (b, f) = (worst(true), worst(false));
    eprintln!(
        "laminar: built-in {b:.2e}, OpenFOAM {f:.2e} of U_max from Stokes; between them {:.2e}",
        c.velocity_error()
    );
    assert!(b < 0.005 && f < 0.005, "built-in {b}, OpenFOAM {f}");
}

#[test]
fn steady_channel_agrees_with_boundary_foam() {
    let Some(foam) = openfoam() else { return };
    let grid = Grid::stretched(0.05, 20, 1.0);
    let mut builtin = Column::new(
        grid.clone(),
        1e-6,
        Closure::KEpsilon(Wall::Smooth),
        Drive::MeanVelocity(0.5),
    );
    for _ in 0..40_000 {
        builtin.step(1e-3);
    }
    let channel = ChannelCase {
        grid,
        viscosity: 1e-6,
        wall: Wall::Smooth,
        constants: *builtin.constants(),
        bulk_velocity: 0.5,
        iterations: 3000,
    };
    let dir = tempfile::tempdir().unwrap();
    channel.write(dir.path()).unwrap();
    let r = channel.run(&foam, dir.path(), TIMEOUT).unwrap();
    eprintln!(
        "channel: u_tau built-in {:.6}, boundaryFoam {:.6}",
        builtin.friction_velocity(),
        r.friction_velocity
    );
    assert!((builtin.friction_velocity() / r.friction_velocity - 1.0).abs() < 1e-6);
}

/// A folder of fake OpenFOAM utilities: `blockMesh` and `postProcess` succeed (the latter
/// writing the centres of `grid`), `pimpleFoam` runs `solver` (a shell script body).
fn fake_installation(root: &Path, grid: &Grid, solver: &str) -> Installation {
    let bin = root.join("bin");
    let project = root.join("share");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(project.join("etc")).unwrap();
    std::fs::write(project.join("etc/controlDict"), "").unwrap();
    let centres: String = grid.centres.iter().map(|c| format!("{c:e}\n")).collect();
    let scripts = [
        ("blockMesh", "echo mesh; exit 0".to_string()),
        (
            "postProcess",
            format!(
                "printf 'internalField nonuniform List<scalar> {}\\n(\\n{})\\n;\\n' > 0/Cy",
                grid.len(),
                centres.replace('\n', "\\n")
            ),
        ),
        ("pimpleFoam", solver.to_string()),
    ];
    for (name, body) in scripts {
        let path = bin.join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    Installation {
        bin,
        project_dir: project,
    }
}

fn small_case() -> ColumnCase {
    crosscheck::foam_case(&Setup {
        column: paper_column(),
        periods: 1,
        steps_per_period: 8,
        phases: 8,
        sinks: Vec::new(),
    })
}

#[test]
fn missing_solver_names_the_install_script() {
    let root = tempfile::tempdir().unwrap();
    let empty = root.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let foam = Installation {
        bin: empty,
        project_dir: root.path().into(),
    };
    let case = small_case();
    case.write(&root.path().join("case")).unwrap();
    let e = case.run(&foam, &root.path().join("case"), TIMEOUT).unwrap_err();
    assert!(matches!(e, FoamError::NotInstalled { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("blockMesh") && text.contains("scripts/install-openfoam.sh"),
        "{text}"
    );
}

#[test]
fn crashing_solver_is_quoted_from_its_log() {
    let root = tempfile::tempdir().unwrap();
    let case = small_case();
    let solver = "echo 'Time = 0.625'; echo; echo '--> FOAM FATAL ERROR: '; echo 'Maximum number of iterations exceeded'; echo; echo 'FOAM aborting'; exit 134";
    let foam = fake_installation(root.path(), &case.grid, solver);
    let dir = root.path().join("case");
    case.write(&dir).unwrap();
    let text = case.run(&foam, &dir, TIMEOUT).unwrap_err().to_string();
    assert!(
        text.contains("pimpleFoam failed") && text.contains("exit status 134"),
        "{text}"
    );
    assert!(
        text.contains("Maximum number of iterations exceeded") && !text.contains("Time = 0.625"),
        "{text}"
    );
}

#[test]
fn fatal_error_with_exit_status_zero_is_still_a_failure() {
    let root = tempfile::tempdir().unwrap();
    let case = small_case();
    let foam = fake_installation(
        root.path(),
        &case.grid,
        "echo '--> FOAM FATAL IO ERROR: cannot open file'; exit 0",
    );
    let dir = root.path().join("case");
    case.write(&dir).unwrap();
    let text = case.run(&foam, &dir, TIMEOUT).unwrap_err().to_string();
    assert!(
        text.contains("printed FOAM FATAL ERROR") && text.contains("cannot open file"),
        "{text}"
    );
}

#[test]
fn solver_that_writes_nothing_is_reported() {
    let root = tempfile::tempdir().unwrap();
    let case = small_case();
    let foam = fake_installation(root.path(), &case.grid, "echo End; exit 0");
    let dir = root.path().join("case");
    case.write(&dir).unwrap();
    let e = case.run(&foam, &dir, TIMEOUT).unwrap_err();
    assert!(matches!(e, FoamError::NoOutput { .. }), "{e}");
    assert!(e.to_string().contains("produced no output"), "{e}");
}

#[test]
fn hanging_solver_is_stopped_at_the_timeout() {
    let root = tempfile::tempdir().unwrap();
    let case = small_case();
    let foam = fake_installation(root.path(), &case.grid, "sleep 30");
    let dir = root.path().join("case");
    case.write(&dir).unwrap();
    let started = std::time::Instant::now();
    let e = case.run(&foam, &dir, Duration::from_millis(300)).unwrap_err();
    assert!(matches!(e, FoamError::Timeout { .. }), "{e}");
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn truncated_field_file_is_named_with_its_line() {
    let Some(foam) = openfoam() else { return };
    let case = small_case();
    let dir = tempfile::tempdir().unwrap();
    case.write(dir.path()).unwrap();
    case.run(&foam, dir.path(), TIMEOUT).unwrap();
    let u = dir.path().join("5/U");
    let text = std::fs::read_to_string(&u).unwrap();
    let cut = text.find("internalField").unwrap() + 60;
    std::fs::write(&u, &text[..cut]).unwrap();
    let e = case.read(dir.path()).unwrap_err();
    let message = e.to_string();
    assert!(matches!(e, FoamError::Malformed { .. }), "{message}");
    assert!(
        message.contains("5/U, line") && message.contains("truncated"),
        "{message}"
    );
}
