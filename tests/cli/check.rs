//! `sheetflow check`: the cheapest adequate model, each suggestion with its number, and the
//! refusal of a case without grains.

use crate::common::*;

/// `check` on a coupled case after a run: each suggestion names its number. The fluid inertia
/// force, off in the paper's eq. (1), is about U_max ω ρ (1 + C_M)/((σ − ρ) g) ≈ 0.5 of the
/// buoyant weight at its peak, far above the 10 % that deserves switching on, so check must
/// suggest it; the settled bed fills the column's first cell, so the grains relax the fluid
/// there faster than the flow oscillates and check must suggest two-way coupling.
#[test]
fn check_suggests_the_model_with_its_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("run");
    run_into(dir.path(), &case, &out);
    let text = succeeded(&sheetflow(
        dir.path(),
        &["check", case.to_str().unwrap(), "--run", out.to_str().unwrap()],
    ));
    assert!(text.contains("coupling: one-way → two-way"), "{text}");
    assert!(text.contains("S/ω = "), "{text}");
    assert!(text.contains("force term: fluid_inertia: off → on"), "{text}");
    assert!(text.contains("fluid solver: "), "{text}");
    assert!(text.contains("DEM time step: "), "{text}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("output/quick/check.json")).unwrap()).unwrap();
    assert!(json.as_array().unwrap().len() >= 5, "{json}");
}

/// The speed-accuracy sweeps and check need a coupled case; a column-only case is refused
/// with exit status 1 and a message that says so.
#[test]
fn speed_accuracy_and_check_refuse_a_case_without_grains() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "column.toml", &column_case(&[]));
    let err = refused(&sheetflow(
        dir.path(),
        &[
            "chart",
            "speed-accuracy",
            "--case",
            case.to_str().unwrap(),
            "--sweep",
            "dt",
        ],
    ));
    assert!(err.contains("need a coupled case"), "{err}");
    let err = refused(&sheetflow(dir.path(), &["check", case.to_str().unwrap()]));
    assert!(err.contains("check needs a coupled case"), "{err}");
}
