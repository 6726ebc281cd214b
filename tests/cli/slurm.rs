//! The executor on a real Slurm (skipped with a printed reason where none answers;
//! scripts/test.sh starts a one-node cluster and requires it): an ensemble through Slurm gives
//! the local executor's folder byte for byte but the timings, a cancelled task is named and
//! `--resume` resubmits it alone, a failing task is named with its error and log, and the
//! speed–accuracy and fluid sweeps through Slurm give the local errors to the digit.

use crate::common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The JSON file `path` without its timings: every key whose name holds "seconds", and the
/// cost per particle-step and the share of it outside the DEM, wherever they are.
fn without_timings(path: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                map.retain(|k, _| !(k.contains("seconds") || k == "ns_per_particle_step" || k == "non_dem_fraction"));
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut value: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    strip(&mut value);
    value
}

/// The files under `dir`, relative to it, sorted.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    files.sort();
    files
}

/// Waits until the ensemble in `out` records a Slurm job, and returns its id.
fn submitted_job(out: &Path) -> String {
    let started = std::time::Instant::now();
    loop {
        let record = std::fs::read(out.join("ensemble.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok());
        if let Some(job) = record.as_ref().and_then(|r| r["slurm_jobs"][0]["job"].as_str()) {
            return job.to_string();
        }
        assert!(started.elapsed().as_secs() < 60, "no Slurm job was recorded");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// A 3-member ensemble of the quick case run as a Slurm job array gives the folder the
/// local executor gives, byte for byte: every case, bed, series, profile and snapshot, and
/// the summaries and checkpoints but their timings (each member is the same deterministic
/// `sheetflow run` in the same folder layout, whoever starts it). The record says Slurm ran
/// them, as one array of the three members.
#[test]
fn slurm_executor_gives_the_local_executors_folder_byte_for_byte() {
    let Some(dir) = slurm_folder() else { return };
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let local = dir.path().join("local");
    let slurm = dir.path().join("slurm");
    let three = ["--members", "3"];
    succeeded(&ensemble_command(dir.path(), &case, &local, &three).output().unwrap());
    let printed = succeeded(
        &ensemble_command(
            dir.path(),
            &case,
            &slurm,
            &[&three[..], &["--executor", "slurm"]].concat(),
        )
        .output()
        .unwrap(),
    );
    assert!(printed.contains("3 finished, 0 failed"), "{printed}");
    let files = files_under(&local);
    assert!(files.len() > 20, "{files:?}");
    for file in &files {
        let name = file.to_string_lossy();
        if name.ends_with(".log") || name == "ensemble.json" {
            continue;
        }
        if name.ends_with("summary.json") || name.ends_with("checkpoint.json") {
            assert_eq!(
                without_timings(&local.join(file)),
                without_timings(&slurm.join(file)),
                "{name} differs beyond its timings"
            );
        } else {
            assert!(
                std::fs::read(local.join(file)).unwrap() == std::fs::read(slurm.join(file)).unwrap(),
                "{name} differs between the executors"
            );
        }
    }
    let record = without_timings(&slurm.join("ensemble.json"));
    assert_eq!(record["executor"], "slurm");
    assert_eq!(record["slurm_jobs"].as_array().unwrap().len(), 1, "{record}");
    assert_eq!(record["slurm_jobs"][0]["members"], serde_json::json!([1, 2, 3]));
    assert_eq!(
        record["members"],
        without_timings(&local.join("ensemble.json"))["members"]
    );
    let script = std::fs::read_to_string(slurm.join("slurm/task.sh")).unwrap();
    assert!(script.contains(env!("CARGO_BIN_EXE_sheetflow")), "{script}");
}

/// The process that runs `sheetflow run` on `case_file` in the folder `folder` (read from
/// /proc: its working folder and its arguments), so that a test kills its own task's run
/// and no other test's.
fn run_process(folder: &Path, case_file: &str) -> u32 {
    let folder = folder.canonicalize().unwrap();
    let started = std::time::Instant::now();
    loop {
        for entry in std::fs::read_dir("/proc").unwrap().flatten() {
            let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
                continue;
            };
            let cwd = std::fs::read_link(entry.path().join("cwd")).ok();
            let args = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
            let args: Vec<String> = args
                .split(|&b| b == 0)
                .map(|a| String::from_utf8_lossy(a).into_owned())
                .collect();
            if cwd.as_deref() == Some(folder.as_path())
                && args.get(1).map(String::as_str) == Some("run")
                && args.iter().any(|a| a == case_file)
            {
                return pid;
            }
        }
        assert!(
            started.elapsed().as_secs() < 60,
            "no run of {case_file} in {}",
            folder.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Two tasks stopped mid-run: one cancelled (scancel, as a user or an administrator would),
/// one whose run is killed by a signal (as a crash or the out-of-memory killer would). Each
/// is reported with its reason and its log, the third member finishes, and `--resume`
/// resubmits only the two, which continue from their checkpoints: member 1 ends with the
/// same series and final snapshot as the member run here without a break.
#[test]
fn slurm_tasks_cancelled_or_killed_mid_run_are_reported_and_resume_resubmits_only_them() {
    let Some(dir) = slurm_folder() else { return };
    let text = quick_case(&[("coupling.periods", 0.4.into())]);
    let case = write_case(dir.path(), "quick.toml", &text);
    let out = dir.path().join("ens");
    let follower = ensemble_command(dir.path(), &case, &out, &["--members", "3", "--executor", "slurm"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let job = submitted_job(&out);
    wait_for_checkpoint_past_start(&out.join("members/01"));
    let cancelled = Command::new("scancel").arg(format!("{job}_1")).status().unwrap();
    assert!(cancelled.success());
    wait_for_checkpoint_past_start(&out.join("members/02"));
    let killed = Command::new("kill")
        .args(["-9", &run_process(&out, "members/02.toml").to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = follower.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("member 01 failed: Slurm cancelled it") && err.contains("members/01.log"),
        "{err}"
    );
    assert!(
        err.contains("member 02 failed: it stopped without an error line") && err.contains("members/02.log"),
        "{err}"
    );
    assert!(!out.join("members/01/summary.json").exists());
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    let states: Vec<&str> = (0..3)
        .map(|m| record["members"][m]["state"].as_str().unwrap())
        .collect();
    assert_eq!(states, ["failed", "failed", "done"], "{record}");

    let resumed = succeeded(&sheetflow(
        dir.path(),
        &["ensemble", "--resume", out.to_str().unwrap(), "--executor", "slurm"],
    ));
    assert!(resumed.contains("3 finished, 0 failed"), "{resumed}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    let jobs = record["slurm_jobs"].as_array().unwrap();
    assert_eq!(jobs.len(), 2, "{record}");
    assert_eq!(
        jobs[1]["members"],
        serde_json::json!([1, 2]),
        "only the stopped members are resubmitted"
    );
    for member in ["members/01", "members/02"] {
        assert!(summary(&out.join(member))["resumed_from_exchange"].as_u64().unwrap() > 0);
    }
    let whole = dir.path().join("whole");
    run_into(dir.path(), &out.join("members/01.toml"), &whole);
    for file in ["series.csv", "fluid.csv", "snapshots/00000800.bin"] {
        assert!(
            std::fs::read(whole.join(file)).unwrap() == std::fs::read(out.join("members/01").join(file)).unwrap(),
            "{file} of the resumed member differs from the member run without a break"
        );
    }
}

/// A member whose run fails in its task (the violent flow's overlap) is named with its
/// own error line and its log; a partition the cluster lacks is refused with sbatch's
/// words, and Slurm's options without `--executor slurm` naming the fix; and a follower that is killed leaves the job to Slurm: the
/// local executor then refuses the folder while the job runs, naming it, and `--resume`
/// follows the job it submitted instead of submitting the members again.
#[test]
fn slurm_failure_is_named_and_a_killed_follower_is_followed_again() {
    let Some(dir) = slurm_folder() else { return };
    let violent = write_case(dir.path(), "violent.toml", &violent_case());
    let out = dir.path().join("violent");
    let o = ensemble_command(dir.path(), &violent, &out, &["--members", "1", "--executor", "slurm"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("member 01 failed") && err.contains("overlap by"), "{err}");
    assert!(err.contains("members/01.log"), "{err}");
    let wrong = ["--members", "1", "--executor", "slurm", "--partition", "nosuch"];
    let err = refused(
        &ensemble_command(dir.path(), &violent, &dir.path().join("p"), &wrong)
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("sbatch refused the job array") && err.contains("nosuch") && err.contains("sinfo"),
        "{err}"
    );
    let local = ["--members", "1", "--partition", "nosuch"];
    let err = refused(
        &ensemble_command(dir.path(), &violent, &dir.path().join("p"), &local)
            .output()
            .unwrap(),
    );
    assert!(err.contains("add --executor slurm"), "{err}");

    let case = write_case(
        dir.path(),
        "quick.toml",
        &quick_case(&[("coupling.periods", 0.4.into())]),
    );
    let out = dir.path().join("ens");
    let mut follower = ensemble_command(dir.path(), &case, &out, &["--members", "2", "--executor", "slurm"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let job = submitted_job(&out);
    follower.kill().unwrap();
    follower.wait().unwrap();
    let err = refused(&sheetflow(dir.path(), &["ensemble", "--resume", out.to_str().unwrap()]));
    assert!(
        err.contains(&format!("still queued or running in Slurm job {job}")) && err.contains("--executor slurm"),
        "{err}"
    );
    let o = sheetflow(
        dir.path(),
        &["ensemble", "--resume", out.to_str().unwrap(), "--executor", "slurm"],
    );
    let printed = succeeded(&o);
    assert!(printed.contains("2 finished, 0 failed"), "{printed}");
    assert!(
        stderr(&o).contains(&format!("following member(s) 01, 02 still in Slurm job(s) {job}")),
        "{}",
        stderr(&o)
    );
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    assert_eq!(
        record["slurm_jobs"].as_array().unwrap().len(),
        1,
        "nothing was submitted twice: {record}"
    );
}

/// The speed–accuracy chart's beds and runs as Slurm tasks (an array of the beds, then one
/// of the runs, per sweep) give the errors the runs here give, to the digit, for the
/// precision sweep of two members; the same command again keeps every bed and run and
/// submits nothing.
#[test]
fn speed_accuracy_through_slurm_gives_the_local_errors_and_keeps_finished_runs() {
    let Some(dir) = slurm_folder() else { return };
    let text = sweep_case();
    let case = write_case(dir.path(), "quick.toml", &text);
    let chart = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "chart",
            "speed-accuracy",
            "--case",
            case.to_str().unwrap(),
            "--sweep",
            "precision",
            "--members",
            "2",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        succeeded(&sheetflow(dir.path(), &args))
    };
    let local = dir.path().join("local");
    let slurm = dir.path().join("slurm");
    chart(&local, &[]);
    chart(&slurm, &["--executor", "slurm"]);
    let errors = |out: &Path| {
        let text = std::fs::read_to_string(out.join("precision.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let columns: Vec<usize> = header
            .iter()
            .enumerate()
            .filter(|(_, h)| ["setting", "error", "standard_error", "transport_error"].contains(h))
            .map(|(i, _)| i)
            .collect();
        assert_eq!(columns.len(), 4, "{header:?}");
        // Rows only: the file ends with a comment line, the noise floor.
        lines
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                columns.iter().map(|&i| cells[i].to_string()).collect::<Vec<_>>()
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(errors(&local), errors(&slurm));
    let submitted = out_lines(&slurm.join("precision/slurm/submitted"));
    assert_eq!(submitted, 2, "one array for the beds, one for the sweep's runs");
    assert!(
        slurm.join("precision/beds/02.log").is_file(),
        "member 2's bed was settled by a task"
    );
    chart(&slurm, &["--executor", "slurm"]);
    assert_eq!(
        out_lines(&slurm.join("precision/slurm/submitted")),
        2,
        "settled beds and finished runs are kept, nothing is submitted again"
    );
    assert_eq!(errors(&local), errors(&slurm));
}

/// The number of lines of the file `path`.
fn out_lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

/// `validate fluid --sweep` through Slurm (a task a setting, each `--setting CELLSxSTEPS`)
/// gives the errors the sweep here gives, to the digit (each setting is the same
/// deterministic pair of runs; only the wall times differ), and the same command again
/// keeps every setting and submits nothing.
#[test]
fn fluid_sweep_through_slurm_gives_the_local_errors_and_keeps_finished_settings() {
    if !openfoam_installed() || !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let text = column_case(&[("flow.periods", 1.into()), ("flow.steps_per_period", 200.into())]);
    let case = write_case(dir.path(), "column.toml", &text);
    let sweep = |out: &str, extra: &[&str]| {
        let mut args = vec!["validate", "fluid", case.to_str().unwrap(), "--sweep", "--out", out];
        args.extend_from_slice(extra);
        sheetflow(dir.path(), &args)
    };
    // The sweep's verdict may be a pass or a fail; what is compared is its table.
    let errors = |out: &str| {
        let text = std::fs::read_to_string(dir.path().join(out).join("sweep.csv")).unwrap();
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let keep: Vec<usize> = header
            .iter()
            .enumerate()
            .filter(|(_, h)| !h.contains("seconds") && **h != "pareto")
            .map(|(i, _)| i)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                keep.iter().map(|&i| cells[i].to_string()).collect()
            })
            .collect();
        assert!(rows.len() >= 6, "{text}");
        rows
    };
    let local = sweep("local", &[]);
    assert!(local.status.code().is_some_and(|c| c <= 1), "{}", stderr(&local));
    let slurm = sweep("slurm", &["--executor", "slurm"]);
    assert_eq!(slurm.status.code(), local.status.code(), "{}", stderr(&slurm));
    assert_eq!(errors("local"), errors("slurm"));
    let submitted = dir.path().join("slurm/slurm/submitted");
    assert_eq!(out_lines(&submitted), 1);
    sweep("slurm", &["--executor", "slurm"]);
    assert_eq!(
        out_lines(&submitted),
        1,
        "finished settings are kept, nothing is submitted again"
    );
    assert_eq!(errors("local"), errors("slurm"));
}

/// A sweep whose command is interrupted leaves its array to Slurm; the same command again
/// refuses while that array still has live tasks (they would run the same runs beside the
/// new ones), naming the job and how to cancel it.
#[test]
fn slurm_sweep_refuses_while_an_interrupted_commands_array_is_live() {
    let Some(dir) = slurm_folder() else { return };
    let case = write_case(dir.path(), "quick.toml", &sweep_case());
    let out = dir.path().join("sa");
    let args = [
        "chart",
        "speed-accuracy",
        "--case",
        case.to_str().unwrap(),
        "--sweep",
        "precision",
        "--members",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--executor",
        "slurm",
    ];
    let mut first = Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(args)
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let submitted = out.join("precision/slurm/submitted");
    let started = std::time::Instant::now();
    while !std::fs::read_to_string(&submitted).is_ok_and(|t| t.ends_with('\n')) {
        assert!(started.elapsed().as_secs() < 60, "nothing was submitted");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    first.kill().unwrap();
    first.wait().unwrap();
    let job = std::fs::read_to_string(&submitted).unwrap()["job ".len()..]
        .split(':')
        .next()
        .unwrap()
        .to_string();
    // The chart notes its sweep before the refusal, so the error is its last line.
    let o = sheetflow(dir.path(), &args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.lines().last().is_some_and(|l| l.starts_with("error: Slurm job "))
            && err.contains(&format!("Slurm job {job}"))
            && err.contains(&format!("scancel {job}")),
        "{err}"
    );
    assert!(Command::new("scancel").arg(&job).status().unwrap().success());
}
