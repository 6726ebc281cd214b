//! What every command's tests share: the shipped cases with overrides, running the binary
//! in a folder, reading what it printed, and the refusal check (status 1, a message that
//! says each clause once).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A case file of the repository (`cases/NAME`) with `overrides` applied: each a dotted key
/// (`bed.seed`, `classes.0.count` for the first class) and its value, set as the program
/// would read it. The tests thus run the shipped cases' physics, not copies of it.
pub(crate) fn case_from(name: &str, overrides: &[(&str, toml::Value)]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut case: toml::Value = toml::from_str(&text).expect("a shipped case parses");
    for (key, value) in overrides {
        let parts: Vec<&str> = key.split('.').collect();
        let mut at = &mut case;
        for part in &parts[..parts.len() - 1] {
            at = match part.parse::<usize>() {
                Ok(index) => &mut at.as_array_mut().expect("an array of tables")[index],
                Err(_) => at
                    .as_table_mut()
                    .expect("a table")
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(Default::default())),
            };
        }
        at.as_table_mut()
            .expect("a table")
            .insert(parts[parts.len() - 1].to_string(), value.clone());
    }
    toml::to_string(&case).expect("the case serialises")
}

/// cases/paper.toml (its grains, water, Voigt law and guards, its safety factor 0.3
/// included) in a 0.06 m × 0.04 m flume with 295 grains of its three classes, settling for at
/// most 10 s with a background damping of 2/s, and `extra` overrides.
pub(crate) fn wet_case(extra: &[(&str, toml::Value)]) -> String {
    let small = [
        ("domain.length", 0.06.into()),
        ("domain.width", 0.04.into()),
        ("classes.0.count", 250.into()),
        ("classes.1.count", 35.into()),
        ("classes.2.count", 10.into()),
        ("bed.settle_max_time", 10.0.into()),
        ("bed.settle_damping", 2.0.into()),
    ];
    case_from("paper.toml", &[&small[..], extra].concat())
}

/// cases/bench.toml's dry scene (explicit Voigt constants, Δt = 1e-4 s, shaking) with 140
/// grains in a 0.06 m × 0.04 m flume, settling to 5e-3 m/s for at most 10 s.
pub(crate) fn bench_case() -> String {
    case_from(
        "bench.toml",
        &[
            ("domain.length", 0.06.into()),
            ("domain.width", 0.04.into()),
            ("classes.0.count", 120.into()),
            ("classes.1.count", 16.into()),
            ("classes.2.count", 4.into()),
            ("bed.settle_rms_speed", 5.0e-3.into()),
            ("bed.settle_max_time", 10.0.into()),
        ],
    )
}

pub(crate) const WET_GRAINS: u64 = 250 + 35 + 10;

pub(crate) const BENCH_GRAINS: u64 = 120 + 16 + 4;

/// Writes `text` as `name` into `dir` and returns its path.
pub(crate) fn write_case(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("the case file is written");
    path
}

/// Runs the binary with `args` in `dir`.
pub(crate) fn sheetflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the sheetflow binary runs")
}

pub(crate) fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts a clean success and returns stdout.
pub(crate) fn succeeded(o: &Output) -> String {
    assert!(
        o.status.success(),
        "sheetflow failed ({}):\n{}\n{}",
        o.status,
        stdout(o),
        stderr(o)
    );
    stdout(o)
}

/// Asserts a refusal: exit status 1 (an error, not a panic) and no panic message; returns
/// stderr.
pub(crate) fn refused(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected an error exit:\nstdout: {}\nstderr: {err}",
        stdout(o)
    );
    assert!(!err.contains("panicked"), "a refusal must not be a panic: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert_said_once(&err);
    err
}

/// Asserts that no clause of an error message (the parts between ": ", "; " and line
/// breaks, 16 characters or more) comes twice: an error that prints its cause and also
/// hands it on as its source is printed twice by the error chain.
pub(crate) fn assert_said_once(message: &str) {
    let clauses: Vec<&str> = message
        .split(['\n', ';'])
        .flat_map(|part| part.split(": "))
        .map(str::trim)
        .filter(|c| c.chars().count() >= 16)
        .collect();
    for (i, clause) in clauses.iter().enumerate() {
        assert!(
            !clauses[i + 1..].contains(clause),
            "the message says {clause:?} twice:\n{message}"
        );
    }
}

pub(crate) fn summary(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json is written");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// `sheetflow run CASE --out OUT` in `dir`, which must succeed; what it printed.
pub(crate) fn run_into(dir: &Path, case: &Path, out: &Path) -> String {
    succeeded(&sheetflow(
        dir,
        &["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()],
    ))
}

pub(crate) fn run_case(dir: &Path, case: &Path, out: &Path, threads: &str) -> Output {
    sheetflow(
        dir,
        &[
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
        ],
    )
}

/// cases/column.toml (the paper's oscillatory flow over a rough bed, no grains) for three
/// periods of 1,000 steps, with `extra` overrides.
pub(crate) fn column_case(extra: &[(&str, toml::Value)]) -> String {
    let short = [("flow.periods", 3.into()), ("flow.steps_per_period", 1000.into())];
    case_from("column.toml", &[&short[..], extra].concat())
}

/// Whether OpenFOAM's pimpleFoam is on PATH; prints why a test is skipped when not (and
/// fails when CI requires OpenFOAM through SHEETFLOW_REQUIRE_OPENFOAM).
pub(crate) fn openfoam_installed() -> bool {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let found = std::env::split_paths(&path).any(|d| d.join("pimpleFoam").is_file());
    if !found {
        assert!(
            std::env::var_os("SHEETFLOW_REQUIRE_OPENFOAM").is_none(),
            "SHEETFLOW_REQUIRE_OPENFOAM is set but pimpleFoam is not on PATH"
        );
        eprintln!("skipped: OpenFOAM is not installed (scripts/install-openfoam.sh installs it)");
    }
    found
}

/// The refusals' check for repeated clauses catches the chain that prints a cause twice (the
/// checker itself could otherwise pass everything).
#[test]
#[should_panic(expected = "twice")]
fn a_cause_printed_twice_is_caught() {
    assert_said_once("error: the coupled run stopped at t = 0.0115 s: at t = 0.0115 s particles 4 and 8 overlap: at t = 0.0115 s particles 4 and 8 overlap");
}

/// The quick case under a flow 24 times the paper's with a period of 0.2 s, for half a
/// period: the bed overlaps beyond the guard within a few hundredths of a second.
pub(crate) fn violent_case() -> String {
    quick_case(&[
        ("flow.u_max", 20.0.into()),
        ("flow.period", 0.2.into()),
        ("coupling.periods", 0.5.into()),
    ])
}

/// cases/quick.toml for a tenth of a period, output and checkpoints every 0.05 s, with
/// `extra` overrides.
pub(crate) fn quick_case(extra: &[(&str, toml::Value)]) -> String {
    let short = [
        ("coupling.periods", 0.1.into()),
        ("coupling.output_interval", 0.05.into()),
        ("coupling.checkpoint_interval", 0.05.into()),
    ];
    case_from("quick.toml", &[&short[..], extra].concat())
}

/// cases/quick.toml for 0.02 s of flow, no snapshots in between: a sweep's setting in a few
/// tenths of a second.
pub(crate) fn sweep_case() -> String {
    case_from(
        "quick.toml",
        &[
            ("coupling.periods", 0.02.into()),
            ("coupling.output_interval", 0.1.into()),
        ],
    )
}

/// Whether a Slurm cluster answers here (`sinfo`); prints why a test is skipped when not
/// (and fails when CI requires one through SHEETFLOW_REQUIRE_SLURM, as scripts/test.sh does
/// after scripts/start-slurm.sh).
pub(crate) fn slurm_running() -> bool {
    let answers = Command::new("sinfo")
        .arg("-h")
        .output()
        .is_ok_and(|o| o.status.success());
    if !answers {
        assert!(
            std::env::var_os("SHEETFLOW_REQUIRE_SLURM").is_none(),
            "SHEETFLOW_REQUIRE_SLURM is set but no Slurm cluster answers sinfo here"
        );
        eprintln!("skipped: no Slurm cluster answers here (scripts/start-slurm.sh starts a one-node one)");
    }
    answers
}

/// A fresh folder for a test that needs Slurm, or none (the skip said) where no cluster
/// answers.
pub(crate) fn slurm_folder() -> Option<tempfile::TempDir> {
    slurm_running().then(|| tempfile::tempdir().unwrap())
}

/// `sheetflow ensemble` of `case` into `out` with `extra` arguments, in `dir`.
pub(crate) fn ensemble_command(dir: &Path, case: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_sheetflow"));
    command
        .args(["ensemble", case.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .current_dir(dir);
    command
}

/// The rows of report.md's observation table: the paper's words, the numbers, the verdict,
/// the chart.
pub(crate) fn report_rows(report: &str) -> Vec<Vec<String>> {
    let table = &report[report.find("| the paper observes |").expect("an observation table")..];
    table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect())
        .collect()
}

/// Waits until the run in `run_dir` has written a checkpoint past its start (a run
/// checkpoints its start too).
pub(crate) fn wait_for_checkpoint_past_start(run_dir: &Path) {
    let checkpoint = run_dir.join("checkpoint.json");
    let started = std::time::Instant::now();
    let past_start = || {
        std::fs::read(&checkpoint)
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|c| c["exchange"].as_u64() > Some(0))
    };
    while !past_start() {
        assert!(
            started.elapsed().as_secs() < 120,
            "{} wrote no checkpoint past its start",
            run_dir.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}
