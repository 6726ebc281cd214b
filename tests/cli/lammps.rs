//! The LAMMPS engine (`engine.kind = "lammps"`) as a user meets it: the quick case on two
//! LAMMPS processes runs coupled to its end with the outputs of the built-in engine (every
//! series row and snapshot) and `post` reads its folder; a LAMMPS process killed mid-run is
//! named with the logs' last lines, the checkpoint is kept and `--resume` finishes the run,
//! its rows up to the checkpoint byte for byte those of the killed run; a case LAMMPS cannot
//! take is refused before its bed settles, naming the laws it takes; a member through Slurm
//! with `--ntasks 2` runs its LAMMPS processes in the allocation's tasks. The engine's
//! physics against the built-in engine's is `validate dem --against lammps`'s (run by
//! scripts/test.sh).
//!
//! Skipped with a printed reason where LAMMPS is not installed; scripts/test.sh installs it
//! (scripts/install-lammps.sh) and requires it (SHEETFLOW_REQUIRE_LAMMPS).

use crate::common::*;
use std::path::Path;
use std::process::Command;

/// Whether LAMMPS's library and mpirun are here; prints why a test is skipped when not (and
/// fails when CI requires LAMMPS through SHEETFLOW_REQUIRE_LAMMPS).
fn lammps_installed() -> bool {
    let library = Command::new("sh")
        .args(["-c", "/sbin/ldconfig -p | grep -q 'liblammps.so.0 '"])
        .status()
        .is_ok_and(|s| s.success());
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mpirun = std::env::split_paths(&path).any(|d| d.join("mpirun").is_file());
    if !(library && mpirun) {
        assert!(
            std::env::var_os("SHEETFLOW_REQUIRE_LAMMPS").is_none(),
            "SHEETFLOW_REQUIRE_LAMMPS is set but liblammps.so.0 or mpirun is missing"
        );
        eprintln!("skipped: LAMMPS is not installed (scripts/install-lammps.sh installs it)");
    }
    library && mpirun
}

/// The quick case (a tenth of a period, checkpoints every 0.05 s) on two LAMMPS processes,
/// with `extra` overrides.
fn lammps_case(extra: &[(&str, toml::Value)]) -> String {
    let lammps = [("engine.kind", "lammps".into()), ("engine.processes", 2.into())];
    quick_case(&[&lammps[..], extra].concat())
}

/// The data rows of series.csv in `out`.
fn series_rows(out: &Path) -> Vec<String> {
    std::fs::read_to_string(out.join("series.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect()
}

#[test]
fn a_quick_run_on_two_lammps_processes_runs_to_its_end_and_post_reads_it() {
    if !lammps_installed() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick-lammps.toml", &lammps_case(&[]));
    let builtin = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let (out, reference) = (dir.path().join("lammps-run"), dir.path().join("builtin-run"));
    run_into(dir.path(), &case, &out);
    run_into(dir.path(), &builtin, &reference);
    let s = summary(&out);
    assert_eq!(s["particles"], 495);
    assert!((s["time"].as_f64().unwrap() - 0.5).abs() < 1e-9, "{s}");
    assert_eq!(series_rows(&out).len(), series_rows(&reference).len());
    let snapshots = |d: &Path| std::fs::read_dir(d.join("snapshots")).unwrap().count();
    assert_eq!(snapshots(&out), snapshots(&reference));
    let log = std::fs::read_to_string(out.join("lammps/log.lammps")).unwrap();
    assert!(log.contains("on 2 procs for 8000 steps with 495 atoms"), "{log}");
    succeeded(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(out.join("post/report.md").is_file());
}

/// The pid of a LAMMPS process (not its launcher) whose working folder is `folder`.
fn rank_in(folder: &Path) -> Option<String> {
    let listing = Command::new("pgrep")
        .args(["-f", "lammps-rank --connect"])
        .output()
        .ok()?;
    String::from_utf8_lossy(&listing.stdout)
        .lines()
        .filter(|pid| std::fs::read_to_string(format!("/proc/{pid}/comm")).is_ok_and(|c| c.trim() == "sheetflow"))
        .find(|pid| std::fs::read_link(format!("/proc/{pid}/cwd")).is_ok_and(|cwd| cwd == folder))
        .map(String::from)
}

#[test]
fn a_killed_lammps_process_is_named_with_its_logs_and_the_run_resumes_from_its_checkpoint() {
    if !lammps_installed() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "quick-lammps.toml",
        &lammps_case(&[("coupling.periods", 0.3.into())]),
    );
    let out = dir.path().join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_checkpoint_past_start(&out);
    let pid = rank_in(&out.join("lammps")).expect("a LAMMPS process of this run");
    assert!(Command::new("kill").args(["-9", &pid]).status().unwrap().success());
    let stopped = child.wait_with_output().unwrap();
    assert_eq!(stopped.status.code(), Some(1), "an error exit");
    let message = stderr(&stopped);
    assert!(message.contains("the LAMMPS engine process"), "{message}");
    assert!(
        message.contains("--resume") && message.contains("last lines of"),
        "{message}"
    );
    let checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    let kept = std::fs::read(out.join("series.csv")).unwrap();
    succeeded(&sheetflow(dir.path(), &["run", "--resume", out.to_str().unwrap()]));
    assert_eq!(
        series_rows(&out).len(),
        31,
        "0.3 periods of T = 5 s at T/100, and t = 0"
    );
    let resumed = std::fs::read(out.join("series.csv")).unwrap();
    let before = checkpoint["series_bytes"].as_u64().unwrap() as usize;
    assert!(
        before > 0 && resumed[..before] == kept[..before],
        "the rows up to the checkpoint are kept"
    );
    assert!((summary(&out)["time"].as_f64().unwrap() - 1.5).abs() < 1e-9);
}

#[test]
fn a_case_lammps_cannot_take_is_refused_before_its_bed_settles() {
    let dir = tempfile::tempdir().unwrap();
    for (overrides, words) in [
        (
            vec![("contact.law", "hertz-mindlin".into())],
            "contact.stiffness = \"paper\"",
        ),
        (vec![("coupling.mode", "two-way".into())], "one-way coupling only"),
    ] {
        let mut all = vec![("engine.kind", toml::Value::from("lammps"))];
        all.extend(overrides);
        let case = write_case(dir.path(), "refused.toml", &quick_case(&all));
        let out = dir.path().join("refused");
        let message = refused(&sheetflow(
            dir.path(),
            &["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()],
        ));
        assert!(message.contains(words), "{message}");
        assert!(!out.join("bed.json").exists(), "refused before settling");
    }
}

/// A member on the LAMMPS engine through Slurm with `--ntasks 2` starts its LAMMPS processes
/// with srun in the allocation's two tasks (no `engine.processes` given): the same command
/// goes to as many nodes as Slurm gives.
#[test]
fn a_lammps_run_through_slurm_takes_its_processes_from_the_allocations_tasks() {
    if !lammps_installed() {
        return;
    }
    let Some(dir) = slurm_folder() else { return };
    let case = write_case(
        dir.path(),
        "quick-lammps.toml",
        &quick_case(&[("engine.kind", "lammps".into())]),
    );
    let out = dir.path().join("slurm");
    let args = ["--members", "1", "--executor", "slurm", "--ntasks", "2"];
    let printed = succeeded(&ensemble_command(dir.path(), &case, &out, &args).output().unwrap());
    assert!(printed.contains("1 finished, 0 failed"), "{printed}");
    let log = std::fs::read_to_string(out.join("members/01/lammps/log.lammps")).unwrap();
    assert!(log.contains("on 2 procs for 8000 steps with 495 atoms"), "{log}");
    let submitted = std::fs::read_to_string(out.join("slurm/submitted")).unwrap();
    assert!(submitted.contains("--ntasks=2"), "{submitted}");
}
