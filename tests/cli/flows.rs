//! The flows users bring (issue 36): each free-stream shape (velocity- and
//! acceleration-skewed, second-order Stokes, a recorded series), the velocity-skewed wave
//! with its mean flow held, and the paper's wave on a current run coupled on the quick bed with the built-in column and with OpenFOAM over the
//! socket, and `validate fluid` cross-checks the built-in column against pimpleFoam for each
//! within the case's default tolerances (velocity 2 % of U_max over the phases, the bed
//! shear's f_w, crest and trough peaks, phase lead and k). A malformed series file is refused
//! naming its line and the fix, before anything is written. A run whose column starts with
//! a current's spin-up and a held mean flow's gradients, killed and resumed, ends byte for
//! byte as the run left alone (the resume finds the same drive); an ensemble of a case whose
//! series file is named relative to it runs its members in their own folders.

use crate::common::*;
use std::path::{Path, PathBuf};

/// The example series shipped under cases/, by its absolute path.
fn example_series() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/series-example.csv")
}

/// A flow as overrides of cases/quick.toml: its name, the keys set, and the keys dropped (a
/// series carries its own U_max and T).
type Flow = (&'static str, Vec<(&'static str, toml::Value)>, Vec<&'static str>);

/// Each flow.
fn flows() -> Vec<Flow> {
    let series = example_series().display().to_string();
    vec![
        (
            "velocity-skewed",
            vec![
                ("flow.shape", "skewed".into()),
                ("flow.nonlinearity", 0.5.into()),
                ("flow.skew_phase", (-90.0).into()),
            ],
            vec![],
        ),
        (
            "velocity-skewed-held",
            vec![
                ("flow.shape", "skewed".into()),
                ("flow.nonlinearity", 0.5.into()),
                ("flow.skew_phase", (-90.0).into()),
                ("flow.mean_flow", "held".into()),
            ],
            vec![],
        ),
        (
            "acceleration-skewed",
            vec![("flow.shape", "skewed".into()), ("flow.nonlinearity", 0.5.into())],
            vec![],
        ),
        (
            "stokes2",
            vec![("flow.shape", "stokes2".into()), ("flow.second_harmonic", 0.15.into())],
            vec![],
        ),
        (
            "series",
            vec![("flow.shape", "series".into()), ("flow.series", series.into())],
            vec!["u_max", "period"],
        ),
        (
            "wave-on-current",
            vec![("flow.current", 0.2.into()), ("flow.spin_up", 10.0.into())],
            vec![],
        ),
    ]
}

/// `text` without the `[flow]` keys `dropped`.
fn without(text: &str, dropped: &[&str]) -> String {
    let mut table: toml::Table = toml::from_str(text).unwrap();
    let flow = table.get_mut("flow").and_then(|f| f.as_table_mut()).unwrap();
    for key in dropped {
        flow.remove(*key);
    }
    toml::to_string(&table).unwrap()
}

/// Every flow runs coupled for 8 exchanges with the built-in column and with OpenFOAM over
/// the socket (the bed settled once and reused), and the two fluids' velocity at the top of
/// the column agree at the last exchange to 2 % of U_max: OpenFOAM's forcing is the same
/// shape's dU∞/dt (plus the current's own gradient, from the same spun-up start).
#[test]
fn every_flow_runs_coupled_with_either_fluid() {
    let foam = openfoam_installed();
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o700)).unwrap();
    let bed = dir.path().join("bed");
    let mut bed_file = None;
    for (name, set, dropped) in flows() {
        let mut tops = Vec::new();
        for fluid in ["builtin", "openfoam"].into_iter().filter(|f| foam || *f == "builtin") {
            let mut keys = set.clone();
            let period = if name == "series" { 6.0 } else { 5.0 };
            keys.extend([
                ("coupling.periods", 0.004.into()),
                ("coupling.output_interval", (0.004 * period).into()),
                ("coupling.checkpoint_interval", (0.004 * period).into()),
                ("coupling.fluid", fluid.into()),
                ("coupling.transport", "socket".into()),
            ]);
            let text = without(&quick_case(&keys), &dropped);
            let case = write_case(dir.path(), &format!("{name}-{fluid}.toml"), &text);
            let out = dir.path().join(format!("{name}-{fluid}"));
            std::fs::create_dir_all(&out).unwrap();
            if let Some(stored) = &bed_file {
                std::fs::copy(stored, out.join("bed.json")).unwrap();
            }
            run_into(dir.path(), &case, &out);
            if bed_file.is_none() {
                std::fs::copy(out.join("bed.json"), &bed).unwrap();
                bed_file = Some(bed.clone());
            }
            let s = summary(&out);
            assert!(s["schedule"]["exchanges"].as_u64().unwrap() >= 8, "{name} {fluid}");
            tops.push(last_top_velocity(&out));
        }
        if let [builtin, foam] = tops[..] {
            let case: toml::Table = toml::from_str(&without(&quick_case(&set), &dropped)).unwrap();
            let u_max = case["flow"].get("u_max").and_then(|v| v.as_float()).unwrap_or(0.673);
            assert!(
                (builtin - foam).abs() < 0.02 * u_max,
                "{name}: top velocity built-in {builtin}, OpenFOAM {foam}"
            );
        }
    }
}

/// The fluid's velocity at the column's top at the run's last profile (fluid.csv's last
/// line, its last velocity), m/s.
fn last_top_velocity(out: &Path) -> f64 {
    let text = std::fs::read_to_string(out.join("fluid.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let column = header
        .iter()
        .rposition(|h| h.starts_with('u'))
        .expect("a velocity column");
    last[column]
}

/// `validate fluid` on each flow's column (2 periods of 400 steps): every check within the
/// default tolerances, against pimpleFoam driven by the same shape's acceleration table.
#[test]
fn validate_fluid_cross_checks_every_flow() {
    if !openfoam_installed() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, mut set, dropped) in flows() {
        set.extend([("flow.periods", 2.into()), ("flow.steps_per_period", 400.into())]);
        let text = without(&quick_case(&set), &dropped);
        let case = write_case(dir.path(), &format!("{name}.toml"), &text);
        let out = dir.path().join(name);
        let o = sheetflow(
            dir.path(),
            &[
                "validate",
                "fluid",
                case.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert!(o.status.success(), "{name}:\n{}\n{}", stdout(&o), stderr(&o));
        assert!(stdout(&o).contains("6 passed, 0 failed"), "{name}: {}", stdout(&o));
    }
}

/// A series file with a row out of order is refused naming the file, the line and the fix,
/// and the run's folder is not even created.
#[test]
fn a_malformed_series_is_refused_naming_its_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(example_series()).unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    lines.swap(20, 21);
    std::fs::write(dir.path().join("bad.csv"), lines.join("\n")).unwrap();
    let text = without(
        &quick_case(&[("flow.shape", "series".into()), ("flow.series", "bad.csv".into())]),
        &["u_max", "period"],
    );
    let case = write_case(dir.path(), "series.toml", &text);
    let out = dir.path().join("out");
    let err = refused(&sheetflow(
        dir.path(),
        &["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()],
    ));
    assert!(
        err.contains("bad.csv line 22: time") && err.contains("times must increase; sort the rows"),
        "{err}"
    );
    assert!(!out.exists(), "a refused case writes nothing");
}

/// A velocity-skewed wave on a current with its mean flow held, killed after a checkpoint
/// and resumed: the resumed column takes back the drive of the fresh start (the current's
/// spin-up and the held gradients found again from the case), so series.csv, fluid.csv and
/// the last snapshot equal the unbroken run's byte for byte.
#[test]
fn killed_run_of_a_held_skewed_wave_on_a_current_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let text = quick_case(&[
        ("flow.shape", "skewed".into()),
        ("flow.nonlinearity", 0.5.into()),
        ("flow.skew_phase", (-90.0).into()),
        ("flow.mean_flow", "held".into()),
        ("flow.current", 0.2.into()),
        ("flow.spin_up", 10.0.into()),
    ]);
    let (whole, cut) = crate::coupled::killed_and_resumed(dir.path(), &text);
    crate::coupled::assert_resumed_identically(&whole, &cut);
}

/// An ensemble of a case in its own folder whose series file is named relative to it: each
/// member's case file, written elsewhere, still finds the record (the run folder keeps its
/// absolute path), and both members finish.
#[test]
fn an_ensemble_of_a_series_case_finds_its_file_from_every_member() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("my-cases");
    std::fs::create_dir_all(&cases).unwrap();
    std::fs::copy(example_series(), cases.join("wave.csv")).unwrap();
    let text = without(
        &quick_case(&[
            ("flow.shape", "series".into()),
            ("flow.series", "wave.csv".into()),
            ("coupling.periods", 0.004.into()),
            ("coupling.output_interval", 0.024.into()),
            ("coupling.checkpoint_interval", 0.024.into()),
        ]),
        &["u_max", "period"],
    );
    let case = write_case(&cases, "series.toml", &text);
    let out = dir.path().join("ens");
    let printed = succeeded(&sheetflow(
        dir.path(),
        &[
            "ensemble",
            case.to_str().unwrap(),
            "--members",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(printed.contains("2 finished, 0 failed"), "{printed}");
    let member = std::fs::read_to_string(out.join("members/01.toml")).unwrap();
    assert!(
        member.contains("wave.csv") && !member.contains("\"wave.csv\""),
        "{member}"
    );
}
