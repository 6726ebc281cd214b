//! `sheetflow validate`: the DEM suite passes every check, and the fluid cross-check against
//! the real OpenFOAM writes its report, fails beyond its tolerance with status 1, and is
//! refused without OpenFOAM or without a [flow] naming the fix.

use crate::common::*;
use std::process::Command;

#[test]
fn validate_dem_passes_every_check() {
    let dir = tempfile::tempdir().unwrap();
    let table = succeeded(&sheetflow(dir.path(), &["validate", "dem", "--threads", "1"]));
    let last = table.lines().last().expect("a table");
    let passed: usize = last
        .strip_suffix(" passed, 0 failed")
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("closing line {last:?} is not \"N passed, 0 failed\"\n{table}"));
    let rows = table.lines().filter(|l| l.ends_with("  yes")).count();
    assert!(
        passed > 0 && rows == passed,
        "{passed} passed but {rows} rows say yes:\n{table}"
    );
    assert!(!table.lines().any(|l| l.ends_with("  NO")), "{table}");
}

/// A short cross-check of the paper's column (2 periods of 400 steps): within the default
/// tolerances, with the report folder complete.
#[test]
fn validate_fluid_writes_report_and_charts() {
    if !openfoam_installed() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let text = column_case(&[("flow.periods", 2.into()), ("flow.steps_per_period", 400.into())]);
    let case = write_case(dir.path(), "column.toml", &text);
    let out = dir.path().join("report");
    let printed = succeeded(&sheetflow(
        dir.path(),
        &[
            "validate",
            "fluid",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(printed.contains("6 passed, 0 failed"), "{printed}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["checks"].as_array().unwrap().len(), 6);
    for chart in ["profiles.png", "k.png", "shear.png", "report.md"] {
        assert!(out.join(chart).is_file(), "{chart} is missing");
    }
}

/// A difference beyond the case's tolerance makes the command fail (status 1) and says which.
#[test]
fn validate_fluid_fails_beyond_the_tolerance() {
    if !openfoam_installed() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let text = column_case(&[
        ("flow.periods", 1.into()),
        ("flow.steps_per_period", 200.into()),
        ("crosscheck.velocity_tolerance", 1e-9.into()),
    ]);
    let case = write_case(dir.path(), "column.toml", &text);
    let o = sheetflow(dir.path(), &["validate", "fluid", case.to_str().unwrap(), "--out", "r"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("velocity: max |Δu|/U_max over the phases") && stdout(&o).contains("FAIL"));
}

/// Without OpenFOAM the cross-check says how to install it.
#[test]
fn validate_fluid_without_openfoam_names_the_install_script() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "column.toml", &column_case(&[]));
    std::fs::create_dir_all(dir.path().join("nothing")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(["validate", "fluid", case.to_str().unwrap()])
        .current_dir(dir.path())
        .env("SHEETFLOW_OPENFOAM_BIN", dir.path().join("nothing"))
        .output()
        .unwrap();
    let err = refused(&o);
    assert!(err.contains("scripts/install-openfoam.sh"), "{err}");
}

/// A case without a [flow] section has nothing to cross-check.
#[test]
fn validate_fluid_needs_a_flow_section() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "bed.toml", &wet_case(&[]));
    let err = refused(&sheetflow(dir.path(), &["validate", "fluid", case.to_str().unwrap()]));
    assert!(err.contains("no [flow] section"), "{err}");
}

/// `--laminar` holds the models against Stokes' closed form, which only the sine has: a
/// skewed wave is refused there, naming the fix, before anything runs.
#[test]
fn laminar_check_of_a_skewed_wave_is_refused_naming_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let skewed = [
        ("flow.shape", "skewed".into()),
        ("flow.nonlinearity", 0.5.into()),
        ("flow.skew_phase", (-90.0).into()),
    ];
    let case = write_case(dir.path(), "skewed.toml", &column_case(&skewed));
    let err = refused(&sheetflow(
        dir.path(),
        &["validate", "fluid", case.to_str().unwrap(), "--laminar"],
    ));
    assert!(err.contains("Stokes") && err.contains("without --laminar"), "{err}");
}
