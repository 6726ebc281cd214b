//! `sheetflow run` of a coupled case: its outputs, its stops and its resumes. A killed run
//! resumes bit for bit (files compared byte for byte); an overlap stop and an interval that
//! does not fit say what to change, once; OpenFOAM runs in both transports where installed.

use crate::common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Regression: the DEM's overlap stop in a coupled run printed its whole sentence twice
/// (the coupling error both quoted the engine's error and handed it on as its source). A
/// flow 24 times the paper's, with a period of 0.2 s, drives the bed into an overlap beyond
/// the guard within a few hundredths of a second; the message says where, once, and that the
/// checkpoint is kept. The run is replayed from its checkpoint with the contact's grains
/// followed: the history file ends at the stop, with the pair's overlap there beyond the
/// guard's 0.25 of the small diameter (5.15 mm) and under it one step earlier.
#[test]
fn overlap_stop_in_a_coupled_run_says_its_sentence_once() {
    let dir = tempfile::tempdir().unwrap();
    let text = violent_case();
    let case = write_case(dir.path(), "violent.toml", &text);
    let o = run_case(dir.path(), &case, &dir.path().join("out"), "1");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let printed = stderr(&o);
    let err = &printed[printed.find("error: ").expect("an error line")..];
    assert_said_once(err);
    assert_eq!(err.matches("overlap by").count(), 1, "{err}");
    assert!(err.contains("the last checkpoint") && err.contains("is kept"), "{err}");
    assert!(
        err.contains("the contact lies at x = ") && err.contains("in contact since t = "),
        "{err}"
    );
    let history = std::fs::read_to_string(dir.path().join("out/overlap-history.csv")).unwrap();
    assert!(err.contains("overlap-history.csv"), "{err}");
    let rows: Vec<Vec<f64>> = history
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let stop: f64 = err
        .split("stopped at t = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let last = rows.last().unwrap();
    assert!(
        (last[0] - stop).abs() < 1e-9,
        "the history ends at {}, the stop at {stop}",
        last[0]
    );
    let limit = 0.25 * 5.15e-3;
    assert!(last[18] > limit, "overlap at the stop {} m", last[18]);
    let earlier = rows.iter().rev().find(|r| r[0] < last[0] - 1e-12).unwrap();
    assert!(earlier[18] <= limit, "overlap a step before the stop {} m", earlier[18]);
}

/// Runs the case `text` twice in `dir`: once left alone (`whole`), once killed after its
/// first checkpoint past the start and resumed (`cut`); returns the two folders.
pub(crate) fn killed_and_resumed(dir: &Path, text: &str) -> (PathBuf, PathBuf) {
    let case = write_case(dir, "quick.toml", text);
    let whole = dir.join("whole");
    run_into(dir, &case, &whole);
    let cut = dir.join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(["run", case.to_str().unwrap(), "--out", cut.to_str().unwrap()])
        .current_dir(dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    wait_for_checkpoint_past_start(&cut);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!cut.join("summary.json").exists(), "the run ended before it was killed");
    let text = succeeded(&sheetflow(dir, &["run", "--resume", cut.to_str().unwrap()]));
    assert!(text.contains("coupled"), "{text}");
    (whole, cut)
}

/// The files of a resumed run `cut` that must equal those of the run left alone, `whole`,
/// byte for byte, and the force budget of their summaries.
pub(crate) fn assert_resumed_identically(whole: &Path, cut: &Path) {
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(cut.join("summary.json")).unwrap()).unwrap();
    assert!(summary["resumed_from_exchange"].as_u64().unwrap() > 0);
    for file in ["series.csv", "fluid.csv", "snapshots/00000200.bin"] {
        assert!(
            std::fs::read(whole.join(file)).unwrap() == std::fs::read(cut.join(file)).unwrap(),
            "{file} differs after the resume"
        );
    }
    let straight: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        straight["force_budget"], summary["force_budget"],
        "the force budget differs after the resume"
    );
}

/// A coupled run killed mid-way and resumed from its last checkpoint ends with the same
/// snapshot, statistics and profiles, byte for byte, as the run left alone (the built-in
/// fluid and the engine are deterministic, and the checkpoint holds all their state).
#[test]
fn killed_coupled_run_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, cut) = killed_and_resumed(dir.path(), &quick_case(&[]));
    assert_resumed_identically(&whole, &cut);
}

/// The same with sleeping grains (`[sleep]` below 1 cm/s over 10 ms, a d_m below the
/// surface): the checkpoint holds who sleeps, the quiet counts and the forces the sleepers'
/// contacts keep, so the resumed run is the same to the byte; and grains did sleep, before
/// and after the checkpoint (series.csv's share asleep).
#[test]
fn killed_coupled_run_with_sleeping_grains_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let text = quick_case(&[
        ("sleep.speed", 1e-2.into()),
        ("sleep.window", 0.01.into()),
        ("sleep.depth", 1.0.into()),
    ]);
    let (whole, cut) = killed_and_resumed(dir.path(), &text);
    assert_resumed_identically(&whole, &cut);
    let series = std::fs::read_to_string(whole.join("series.csv")).unwrap();
    let asleep: Vec<f64> = series
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(series.lines().next().unwrap().ends_with(",asleep_fraction"), "{series}");
    let (first, last) = (asleep[..asleep.len() / 2].iter(), asleep[asleep.len() / 2..].iter());
    assert!(first.clone().fold(0.0f64, |a, &b| a.max(b)) > 0.1, "{asleep:?}");
    assert!(last.fold(0.0f64, |a, &b| a.max(b)) > 0.1, "{asleep:?}");
}

/// A coupled run writes its folder: the case, snapshots, profiles, statistics, a summary
/// with the wall time of each stage.
#[test]
fn coupled_run_writes_snapshots_series_and_stage_times() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("out");
    run_into(dir.path(), &case, &out);
    assert!(out.join("case.toml").is_file());
    let snapshots = std::fs::read_dir(out.join("snapshots")).unwrap().count();
    assert_eq!(snapshots, 11, "one snapshot at the start and one per 0.05 s");
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(series.starts_with("time_s,phase_deg,exchange,kinetic_energy_J,height_small_m"));
    assert_eq!(
        series.lines().count(),
        1 + 1 + 10,
        "a header, a row at the start and one every T/100"
    );
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    for stage in ["dem", "fluid", "exchange", "output"] {
        assert!(s["stage_seconds"][stage].as_f64().unwrap() >= 0.0);
    }
    assert_eq!(s["schedule"]["exchanges"].as_u64().unwrap(), 200);
    // The force budget: one row per class; the contacts carry at least the buoyant weight
    // (a bed at rest carries exactly it, a moving one more), and the fluid inertia force,
    // off in eq. (1), is estimated but marked inactive.
    let budget = s["force_budget"].as_array().unwrap();
    assert_eq!(budget.len(), 3);
    for class in budget {
        let term = |name: &str| {
            class["terms"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| t["term"] == name)
                .unwrap_or_else(|| panic!("no {name} in the budget"))
                .clone()
        };
        assert!(term("net_contact")["of_weight"].as_f64().unwrap() > 0.9, "{class}");
        assert!(term("drag")["mean"].as_f64().unwrap() > 0.0, "{class}");
        assert_eq!(term("fluid_inertia")["active"], false);
        assert!(term("fluid_inertia")["of_weight"].as_f64().unwrap() > 0.1, "{class}");
    }
}

/// An exchange interval that is not a whole number of DEM steps is refused, naming the
/// nearest ones.
#[test]
fn exchange_interval_off_the_dem_step_is_refused_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "quick.toml",
        &quick_case(&[("coupling.exchange_interval", 2.55e-3.into())]),
    );
    let err = refused(&sheetflow(dir.path(), &["run", case.to_str().unwrap()]));
    assert!(
        err.contains("coupling.exchange_interval = 0.00255 s is not a whole number of DEM steps"),
        "{err}"
    );
    assert!(
        err.contains("Δt = 6.25e-5 s") && err.contains("2.5e-3 s (40 steps)") && err.contains("2.5625e-3 s (41 steps)"),
        "{err}"
    );
}

/// The quick case with OpenFOAM, for 0.02 s (8 exchanges), in both transports: it runs, and
/// the two give the same statistics to 1e-9 m of class height.
#[test]
fn quick_case_runs_with_openfoam_in_both_transports() {
    if !openfoam_installed() {
        return;
    }
    // A private (0700) folder, as a user's home or `mktemp -d` is (tempfile's are 0755): the
    // socket transport must work in it as root too (coupling::foam_fluid::Launch).
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o700)).unwrap();
    let mut heights = Vec::new();
    for transport in ["file", "socket"] {
        let text = quick_case(&[
            ("coupling.periods", 0.004.into()),
            ("coupling.fluid", "openfoam".into()),
            ("coupling.transport", transport.into()),
        ]);
        let case = write_case(dir.path(), &format!("{transport}.toml"), &text);
        let out = dir.path().join(transport);
        let printed = run_into(dir.path(), &case, &out);
        assert!(printed.contains("Openfoam column"), "{printed}");
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["schedule"]["exchanges"].as_u64().unwrap(), 8);
        heights.push(s["classes"][0][1].as_f64().unwrap());
    }
    assert!((heights[0] - heights[1]).abs() < 1e-9, "{heights:?}");
}

/// Where user namespaces are not allowed (here: an `unshare` on PATH that always fails, as
/// a container's seccomp filter makes it), a root orchestrator runs the socket transport's
/// solver as nobody. In a private (0700) folder nobody cannot reach the case, and the run is
/// refused before anything starts, saying why and naming the fixes; in a folder open to
/// others it runs. Not root, the solver runs as this user and both run.
#[test]
fn socket_transport_without_user_namespaces_runs_as_nobody_or_says_why() {
    if !openfoam_installed() {
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    let fake = tempfile::tempdir().unwrap();
    let unshare = fake.path().join("unshare");
    std::fs::write(
        &unshare,
        "#!/bin/sh\necho 'unshare: unshare failed: Operation not permitted' >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&unshare, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::set_permissions(fake.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        fake.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"));
    let text = quick_case(&[
        ("coupling.periods", 0.004.into()),
        ("coupling.fluid", "openfoam".into()),
        ("coupling.transport", "socket".into()),
    ]);
    for open in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let mode = if open { 0o755 } else { 0o700 };
        std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(mode)).unwrap();
        let case = write_case(dir.path(), "socket.toml", &text);
        let out = dir.path().join("run");
        let o = Command::new(env!("CARGO_BIN_EXE_sheetflow"))
            .args(["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .current_dir(dir.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        if open || !root {
            succeeded(&o);
        } else {
            let err = refused(&o);
            assert!(
                err.contains("refuses to run as root") && err.contains("Operation not permitted"),
                "{err}"
            );
            assert!(err.contains("as the user nobody (it cannot write in"), "{err}");
            assert!(
                err.contains("--out") && err.contains("coupling.transport = \"file\""),
                "{err}"
            );
        }
    }
}

/// An output interval that is not a whole number of exchanges is refused, naming the nearest
/// ones (rounding it would put the snapshots off the phases the post-processing averages).
#[test]
fn output_interval_off_the_exchanges_is_refused_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "quick.toml",
        &quick_case(&[("coupling.output_interval", 0.15625.into())]),
    );
    let err = refused(&sheetflow(dir.path(), &["run", case.to_str().unwrap()]));
    assert!(
        err.contains("coupling.output_interval = 0.15625 s is not a whole number of exchange intervals (2.5e-3 s)"),
        "{err}"
    );
    assert!(err.contains("0.155 s") || err.contains("1.55e-1 s"), "{err}");
}

/// `run --continue` goes on from the folder's checkpoint of the same case (a finished run
/// continues from its last checkpoint to the same series), and refuses a folder whose
/// checkpoint is another case's, naming the fix.
#[test]
fn run_continue_resumes_the_same_case_and_refuses_another() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("run");
    run_into(dir.path(), &case, &out);
    let series = std::fs::read(out.join("series.csv")).unwrap();
    let args = |case: &Path| {
        vec![
            "run".to_string(),
            case.display().to_string(),
            "--out".into(),
            out.display().to_string(),
            "--continue".into(),
        ]
    };
    let continued = sheetflow(dir.path(), &args(&case).iter().map(String::as_str).collect::<Vec<_>>());
    succeeded(&continued);
    assert!(summary(&out)["resumed_from_exchange"].as_u64().unwrap() > 0);
    assert!(std::fs::read(out.join("series.csv")).unwrap() == series);
    let other = write_case(dir.path(), "other.toml", &quick_case(&[("bed.seed", 7.into())]));
    let err = refused(&sheetflow(
        dir.path(),
        &args(&other).iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    assert!(err.contains("holds a checkpoint of another case"), "{err}");
}
