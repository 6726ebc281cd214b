//! The `sheetflow` program as a user meets it: each test runs the real binary on a case file
//! written into a temporary folder and checks its exit status, its output files and what it
//! prints. A refused input must exit with status 1 (an error, not a panic's 101) and a message
//! that names what is wrong and where (the key, the value, the allowed range, the file), so
//! the checks are on those words and numbers. Output files are compared byte for byte: a
//! stored bed is reused unchanged, and the bed does not depend on the thread count.
//!
//! The cases are small (under 300 grains in a 0.06 m × 0.04 m flume) so that a bed settles in
//! a few seconds. The wet case is cases/paper.toml's physics, its safety factor 0.3 included,
//! plus a background damping of 2/s while settling: without it, one grain of an unlucky bed
//! can keep rocking in its pocket for good (seed 2 does at 0.3, whatever the step), and a
//! test of the program must not hang on that. The dry bench case is cases/bench.toml's, but
//! stops settling at an rms speed of 5e-3 m/s instead of 1e-3: its translation comes to rest,
//! but a few grains on the bed keep spinning about the vertical (nothing in the model damps
//! spin about a contact normal), and the rms speed counts that rotational energy.
//!
//! The slurm executor runs against a real Slurm (skipped with a printed reason where none
//! answers; scripts/test.sh starts a one-node cluster and requires it): an ensemble through
//! Slurm gives the local executor's folder byte for byte but the timings, a cancelled task is
//! named and `--resume` resubmits it alone, a failing task is named with its error and log,
//! and the speed–accuracy and fluid sweeps through Slurm give the local errors to the digit.
//!
//! `validate fluid` runs the paper's column against the real OpenFOAM (skipped with a printed
//! reason where it is not installed; scripts/test.sh requires it): a short run within the
//! default tolerances writes the whole report folder, a tolerance of 1e-9 fails it with
//! status 1, and a missing OpenFOAM or a case without [flow] is refused naming the fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A case file of the repository (`cases/NAME`) with `overrides` applied: each a dotted key
/// (`bed.seed`, `classes.0.count` for the first class) and its value, set as the program
/// would read it. The tests thus run the shipped cases' physics, not copies of it.
fn case_from(name: &str, overrides: &[(&str, toml::Value)]) -> String {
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
fn wet_case(extra: &[(&str, toml::Value)]) -> String {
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
fn bench_case() -> String {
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

const WET_GRAINS: u64 = 250 + 35 + 10;
const BENCH_GRAINS: u64 = 120 + 16 + 4;

/// Writes `text` as `name` into `dir` and returns its path.
fn write_case(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("the case file is written");
    path
}

/// Runs the binary with `args` in `dir`.
fn sheetflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sheetflow"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the sheetflow binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts a clean success and returns stdout.
fn succeeded(o: &Output) -> String {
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
fn refused(o: &Output) -> String {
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
fn assert_said_once(message: &str) {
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

fn summary(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json is written");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// `sheetflow run CASE --out OUT` in `dir`, which must succeed; what it printed.
fn run_into(dir: &Path, case: &Path, out: &Path) -> String {
    succeeded(&sheetflow(
        dir,
        &["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()],
    ))
}

fn run_case(dir: &Path, case: &Path, out: &Path, threads: &str) -> Output {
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

#[test]
fn run_settles_bed_then_reuses_it_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "small.toml", &wet_case(&[]));
    let out = dir.path().join("out");

    let first = succeeded(&run_case(dir.path(), &case, &out, "1"));
    assert!(first.contains("bed: settled in"), "{first}");
    let s = summary(&out);
    assert_eq!(s["stats"]["particles"], WET_GRAINS, "{s}");
    assert_eq!(s["bed"]["reused"], false, "{s}");
    assert_eq!(s["case"], "small", "the name defaults to the file stem: {s}");
    assert_eq!(s["cost"]["threads"], 1, "{s}");
    let counts: Vec<u64> = s["stats"]["classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["count"].as_u64().unwrap())
        .collect();
    assert_eq!(counts, [250, 35, 10]);
    assert!(s["bed"]["rms_speed"].as_f64().unwrap() < 1e-3, "{s}");
    let bed = std::fs::read(out.join("bed.json")).expect("bed.json is written");

    let second = succeeded(&run_case(dir.path(), &case, &out, "1"));
    assert!(second.contains("bed: reused"), "{second}");
    let s = summary(&out);
    assert_eq!(s["bed"]["reused"], true, "{s}");
    assert_eq!(s["stats"]["particles"], WET_GRAINS, "{s}");
    assert!(
        std::fs::read(out.join("bed.json")).unwrap() == bed,
        "a reused bed.json must keep its bytes"
    );
}

#[test]
fn changed_bed_parameters_settle_a_new_bed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let case = write_case(dir.path(), "small.toml", &wet_case(&[]));
    succeeded(&run_case(dir.path(), &case, &out, "1"));
    let bed = std::fs::read(out.join("bed.json")).unwrap();
    let reseeded = write_case(dir.path(), "small.toml", &wet_case(&[("bed.seed", 2.into())]));
    let o = run_case(dir.path(), &reseeded, &out, "1");
    succeeded(&o);
    assert!(stderr(&o).contains("made with other parameters"), "{}", stderr(&o));
    assert_eq!(summary(&out)["bed"]["reused"], false);
    assert!(
        std::fs::read(out.join("bed.json")).unwrap() != bed,
        "another seed gives another bed"
    );
}

#[test]
fn bed_file_is_byte_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "small.toml", &wet_case(&[]));
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    succeeded(&run_case(dir.path(), &case, &one, "1"));
    succeeded(&run_case(dir.path(), &case, &two, "2"));
    assert_eq!(summary(&two)["cost"]["threads"], 2);
    let (a, b) = (
        std::fs::read(one.join("bed.json")).unwrap(),
        std::fs::read(two.join("bed.json")).unwrap(),
    );
    assert!(a == b, "bed.json differs between 1 and 2 threads");
}

#[test]
fn unknown_key_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "typo.toml",
        &wet_case(&[]).replace("friction = 0.4", "friciton = 0.4"),
    );
    let err = refused(&run_case(dir.path(), &case, &dir.path().join("out"), "1"));
    assert!(err.contains("friciton") && err.contains("typo.toml"), "{err}");
    assert!(!dir.path().join("out").join("bed.json").exists());
}

#[test]
fn out_of_range_value_is_refused_naming_key_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "range.toml",
        &wet_case(&[("contact.friction", (-1).into())]),
    );
    let err = refused(&run_case(dir.path(), &case, &dir.path().join("out"), "1"));
    assert!(err.contains("contact.friction = -1"), "key and value: {err}");
    assert!(err.contains("0 ≤ contact.friction ≤ 2"), "allowed range: {err}");
}

#[test]
fn malformed_toml_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "broken.toml",
        &wet_case(&[]).replace("[contact]", "[contact"),
    );
    let err = refused(&run_case(dir.path(), &case, &dir.path().join("out"), "1"));
    assert!(err.contains(case.to_str().unwrap()), "the file: {err}");
    assert!(err.contains("line"), "the parser's position: {err}");
}

#[test]
fn missing_case_file_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let err = refused(&sheetflow(dir.path(), &["run", "nowhere.toml"]));
    assert!(err.contains("nowhere.toml"), "{err}");
}

#[test]
fn unstable_time_step_is_refused_with_allowed_step() {
    let dir = tempfile::tempdir().unwrap();
    // The step the engine allows for this case, through the same library the program uses.
    let parsed = sheetflow::case::Case::parse(&wet_case(&[])).expect("the wet case parses");
    let config = parsed.engine_config().expect("the wet case has a stable default step");
    let allowed = dem::World::new(config, parsed.particle_classes(), Default::default())
        .expect("a probe world")
        .stability()
        .dt_allowed();
    let case = write_case(dir.path(), "fast.toml", &wet_case(&[("time.dt", 5.0e-3.into())]));
    let err = refused(&run_case(dir.path(), &case, &dir.path().join("out"), "1"));
    assert!(err.contains("too large"), "{err}");
    assert!(err.contains("5.000e-3"), "the requested step: {err}");
    assert!(
        err.contains(&format!("allows at most {allowed:.3e} s")),
        "the allowed step {allowed:.3e}: {err}"
    );
}

#[test]
fn corrupted_bed_file_is_named_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "small.toml", &wet_case(&[]));
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let junk = br#"{"format": "sheetflow-snapshot", "version": 1, "case": "sm"#;
    std::fs::write(out.join("bed.json"), junk).unwrap();
    let err = refused(&run_case(dir.path(), &case, &out, "1"));
    assert!(err.contains(out.join("bed.json").to_str().unwrap()), "the file: {err}");
    assert!(
        err.contains("corrupted") && err.contains("delete it"),
        "what is wrong and how to fix it: {err}"
    );
    assert_eq!(
        std::fs::read(out.join("bed.json")).unwrap(),
        junk,
        "the corrupted file must not be overwritten"
    );
    assert!(!out.join("summary.json").exists());
}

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

#[test]
fn bench_prints_settled_and_shaken_lines() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "bench-small.toml", &bench_case());
    let out = dir.path().join("out");
    let text = succeeded(&sheetflow(
        dir.path(),
        &[
            "bench",
            "--case",
            case.to_str().unwrap(),
            "--steps",
            "50",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(out.join("bed.json").exists(), "the bench stores its settled bed");
    for phase in ["settled", "shaken"] {
        let prefix = format!("BENCH phase={phase} threads=1 particles={BENCH_GRAINS} steps=50 ns_per_particle_step=");
        let line = text
            .lines()
            .find(|l| l.starts_with(&prefix))
            .unwrap_or_else(|| panic!("no line {prefix}…:\n{text}"));
        let ns: f64 = line[prefix.len()..]
            .parse()
            .unwrap_or_else(|_| panic!("not a number: {line}"));
        assert!(ns.is_finite() && ns > 0.0, "{line}");
    }
    assert_eq!(text.lines().filter(|l| l.starts_with("BENCH ")).count(), 2, "{text}");
    // The report names the instruction set the pair kernel ran with, so that figures can be
    // compared on like machines.
    assert!(
        text.lines()
            .any(|l| l.starts_with("pair kernel: ") && l.contains("contacts per batch")),
        "{text}"
    );
    // The terms benchmark reuses the bed and times eight variants, the first the reference.
    let terms = succeeded(&sheetflow(
        dir.path(),
        &[
            "bench",
            "--case",
            case.to_str().unwrap(),
            "--terms",
            "--steps",
            "20",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    let csv = std::fs::read_to_string(out.join("terms.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");
    assert!(csv.lines().nth(1).unwrap().ends_with(",1.0000"), "{csv}");
    assert!(terms.contains("water, every fluid term off"), "{terms}");
}

/// cases/column.toml (the paper's oscillatory flow over a rough bed, no grains) for three
/// periods of 1,000 steps, with `extra` overrides.
fn column_case(extra: &[(&str, toml::Value)]) -> String {
    let short = [("flow.periods", 3.into()), ("flow.steps_per_period", 1000.into())];
    case_from("column.toml", &[&short[..], extra].concat())
}

/// `sheetflow run` on a case with a [flow] section and no grains runs the column alone: the
/// profiles (one row per cell per output), the per-period summary, and f_w within 15 % of
/// Tanaka & Thu (the issue's tolerance for the paper's flow).
#[test]
fn column_only_run_writes_profiles_and_periods() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "column.toml", &column_case(&[]));
    let out = dir.path().join("out");
    let text = run_into(dir.path(), &case, &out);
    assert!(text.contains("Tanaka & Thu"), "{text}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let cells = summary["cells"].as_u64().unwrap() as usize;
    assert_eq!(summary["periods"].as_array().unwrap().len(), 3);
    let error = summary["reference"]["relative_error"].as_f64().unwrap();
    assert!(error.abs() < 0.15, "f_w error {error}");
    let csv = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + cells * 8 * 3);
    assert!(out.join("periods.json").exists());
}

/// Bad fluid parameters are refused with the key, the value and the range.
#[test]
fn bad_flow_parameters_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (key, value) in [
        ("fluid.kinematic_viscosity", toml::Value::from(-1e-6)),
        ("flow.period", 0.0.into()),
        ("flow.first_cell", 0.5.into()),
    ] {
        let case = write_case(dir.path(), "bad.toml", &column_case(&[(key, value)]));
        let err = refused(&sheetflow(dir.path(), &["run", case.to_str().unwrap()]));
        assert!(err.contains(key), "{key}: {err}");
    }
}

/// Whether OpenFOAM's pimpleFoam is on PATH; prints why a test is skipped when not (and
/// fails when CI requires OpenFOAM through SHEETFLOW_REQUIRE_OPENFOAM).
fn openfoam_installed() -> bool {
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
    assert!(printed.contains("4 passed, 0 failed"), "{printed}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["checks"].as_array().unwrap().len(), 4);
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

/// The refusals' check for repeated clauses catches the chain that prints a cause twice (the
/// checker itself could otherwise pass everything).
#[test]
#[should_panic(expected = "twice")]
fn a_cause_printed_twice_is_caught() {
    assert_said_once("error: the coupled run stopped at t = 0.0115 s: at t = 0.0115 s particles 4 and 8 overlap: at t = 0.0115 s particles 4 and 8 overlap");
}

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

/// A case without a [flow] section has nothing to cross-check.
#[test]
fn validate_fluid_needs_a_flow_section() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "bed.toml", &wet_case(&[]));
    let err = refused(&sheetflow(dir.path(), &["validate", "fluid", case.to_str().unwrap()]));
    assert!(err.contains("no [flow] section"), "{err}");
}

/// The quick case under a flow 24 times the paper's with a period of 0.2 s, for half a
/// period: the bed overlaps beyond the guard within a few hundredths of a second.
fn violent_case() -> String {
    quick_case(&[
        ("flow.u_max", 20.0.into()),
        ("flow.period", 0.2.into()),
        ("coupling.periods", 0.5.into()),
    ])
}

/// cases/quick.toml for a tenth of a period, output and checkpoints every 0.05 s, with
/// `extra` overrides.
fn quick_case(extra: &[(&str, toml::Value)]) -> String {
    let short = [
        ("coupling.periods", 0.1.into()),
        ("coupling.output_interval", 0.05.into()),
        ("coupling.checkpoint_interval", 0.05.into()),
    ];
    case_from("quick.toml", &[&short[..], extra].concat())
}

/// Waits until the run in `run_dir` has written a checkpoint past its start (a run
/// checkpoints its start too).
fn wait_for_checkpoint_past_start(run_dir: &Path) {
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

/// Runs the case `text` twice in `dir`: once left alone (`whole`), once killed after its
/// first checkpoint past the start and resumed (`cut`); returns the two folders.
fn killed_and_resumed(dir: &Path, text: &str) -> (PathBuf, PathBuf) {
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
fn assert_resumed_identically(whole: &Path, cut: &Path) {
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
    // socket transport must work in it as root too (coupling::openfoam::live::Launch).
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

/// `export vtk` writes a ParaView series that an independent reader, VTK's own Python
/// bindings (Debian's python3-vtk9 through /usr/bin/python3), reads back: every file of the
/// .pvd opens, the particle files have one point per grain, and a field's values (velocity
/// x of every grain of the last snapshot) equal the snapshot's to 1e-12 relative (vtkio
/// writes f64 arrays). Skipped with the reason where VTK's Python is missing; test.sh
/// installs it and requires the test (SHEETFLOW_REQUIRE_VTK).
#[test]
fn exported_vtk_series_reads_back_in_python_vtk() {
    let has_vtk = Command::new("/usr/bin/python3")
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_vtk {
        assert!(
            std::env::var_os("SHEETFLOW_REQUIRE_VTK").is_none(),
            "SHEETFLOW_REQUIRE_VTK is set but /usr/bin/python3 cannot import vtk"
        );
        eprintln!("skipped: /usr/bin/python3 cannot import vtk (scripts/install-python-vtk.sh installs python3-vtk9)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "quick.toml",
        &quick_case(&[("coupling.periods", 0.02.into())]),
    );
    let out = dir.path().join("run");
    run_into(dir.path(), &case, &out);
    let printed = succeeded(&sheetflow(dir.path(), &["export", "vtk", out.to_str().unwrap()]));
    assert!(printed.contains("3 snapshots exported"), "{printed}");
    let last = sheetflow::run::snapshots::read(&out.join("snapshots/00000040.bin")).unwrap();
    let expected: Vec<String> = last.field("velocity").unwrap()[0]
        .iter()
        .map(|v| format!("{v:e}"))
        .collect();
    std::fs::write(dir.path().join("expected.txt"), expected.join("\n")).unwrap();
    let script = r#"
import sys, os, xml.etree.ElementTree as ET
import vtk
folder = sys.argv[1]
expected = [float(v) for v in open(sys.argv[2]).read().split()]
files = [d.get("file") for d in ET.parse(os.path.join(folder, "series.pvd")).getroot().iter("DataSet")]
assert len(files) == 9, files
for name in files:
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(folder, name))
    r.Update()
    g = r.GetOutput()
    if name.startswith("particles"):
        assert g.GetNumberOfPoints() == 495, (name, g.GetNumberOfPoints())
        for field in ["diameter", "class", "velocity", "angular_velocity", "force_magnitude"]:
            assert g.GetPointData().GetArray(field) is not None, (name, field)
    elif name.startswith("fluid"):
        assert g.GetNumberOfPoints() > 0 and g.GetPointData().GetArray("u") is not None, name
    else:
        assert g.GetNumberOfCells() == 3, name
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(os.path.join(folder, "particles_00000040.vtu"))
r.Update()
v = r.GetOutput().GetPointData().GetArray("velocity")
for i, e in enumerate(expected):
    got = v.GetComponent(i, 0)
    assert abs(got - e) <= 1e-12 * max(abs(e), 1e-300), (i, got, e)
print("read", len(files), "files")
"#;
    let o = Command::new("/usr/bin/python3")
        .args([
            "-c",
            script,
            out.join("vtk").to_str().unwrap(),
            dir.path().join("expected.txt").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "VTK could not read the series back:\n{}\n{}",
        stdout(&o),
        stderr(&o)
    );
    assert!(stdout(&o).contains("read 9 files"), "{}", stdout(&o));
}

/// `post` turns a coupled run into the paper's figures and a report: every chart and table
/// is written, and the report names each observation with a yes or no.
#[test]
fn post_writes_the_figures_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("run");
    run_into(dir.path(), &case, &out);
    let printed = succeeded(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(printed.contains("the paper observes"), "{printed}");
    for file in [
        "fig5_centroid_rise.csv",
        "fig5_centroid_rise.png",
        "fig9_velocity.csv",
        "fig9_velocity_developing.png",
        "fig14_velocity.csv",
        "fig14_velocity_developing.png",
        "fig14_cross_section.png",
        "fig10_12_number_density.csv",
        "fig12_concentration.png",
        "fluid_fraction.csv",
        "fluid_fraction.png",
        "fig13_transport.csv",
        "fig13_transport.png",
        "fig7_8_views_t0T.png",
        "report.md",
    ] {
        assert!(out.join("post").join(file).is_file(), "{file} is missing");
    }
    let report = std::fs::read_to_string(out.join("post/report.md")).unwrap();
    assert!(
        report.contains("Shields number of the flow") && report.contains("| the paper observes |"),
        "{report}"
    );
    assert!(
        report.contains("One run: a verdict below is the sign of one sample"),
        "{report}"
    );
    // Each observation row holds the paper's words, the run's numbers, a verdict and a chart
    // that post wrote (a row without numbers, an unknown verdict or a dangling link fails).
    let table = &report[report.find("| the paper observes |").unwrap()..];
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    assert!(rows.len() >= 3, "{table}");
    for row in &rows {
        assert_eq!(row.len(), 4, "{row:?}");
        assert!(row[1].chars().any(|c| c.is_ascii_digit()), "no number in {row:?}");
        assert!(["yes", "**no**"].contains(&row[2]), "verdict {:?}", row[2]);
        let chart = row[3].trim_start_matches('[').split(']').next().unwrap();
        assert!(out.join("post").join(chart).is_file(), "{chart} of {row:?} is missing");
    }
    assert!(
        report.contains("## Force budget") && report.contains("| fluid_inertia (off) |"),
        "{report}"
    );
}

/// The rows of report.md's observation table: the paper's words, the numbers, the verdict,
/// the chart.
fn report_rows(report: &str) -> Vec<Vec<String>> {
    let table = &report[report.find("| the paper observes |").expect("an observation table")..];
    table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect())
        .collect()
}

/// An ensemble of three members of the quick case: three run folders whose cases differ
/// only in their seeds, one record, and `post` on the folder judging each observation by the
/// members' mean ± standard error. Asked again for four members, it keeps the three finished
/// ones (their summaries untouched) and runs only the fourth.
#[test]
fn ensemble_runs_members_that_differ_in_their_seeds_and_resumes_member_by_member() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("ens");
    let ensemble = |n: &str| {
        sheetflow(
            dir.path(),
            &[
                "ensemble",
                case.to_str().unwrap(),
                "--members",
                n,
                "--out",
                out.to_str().unwrap(),
            ],
        )
    };
    let printed = succeeded(&ensemble("3"));
    assert!(printed.contains("3 finished, 0 failed"), "{printed}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    let members = record["members"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    for (k, m) in members.iter().enumerate() {
        assert_eq!(m["state"], "done", "{m}");
        assert_eq!(m["bed_seed"].as_u64(), Some(1 + k as u64), "{m}");
        let folder = out.join(m["folder"].as_str().unwrap());
        assert!(folder.join("summary.json").is_file() && folder.join("snapshots").is_dir());
    }
    let beds: Vec<Vec<u8>> = (1..=3)
        .map(|k| std::fs::read(out.join(format!("members/{k:02}/bed.json"))).unwrap())
        .collect();
    assert!(
        beds[0] != beds[1] && beds[1] != beds[2],
        "the members' beds must differ"
    );
    let posted = succeeded(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(posted.contains("the paper observes"), "{posted}");
    let report = std::fs::read_to_string(out.join("post/report.md")).unwrap();
    assert!(report.contains("An ensemble of 3 members"), "{report}");
    let rows = report_rows(&report);
    assert!(rows.iter().any(|r| r[1].contains(" ± ")), "no mean ± SE in {rows:?}");
    for row in &rows {
        assert!(["yes", "**no**"].contains(&row[2].as_str()), "verdict {:?}", row[2]);
    }
    let kept = std::fs::read(out.join("members/01/summary.json")).unwrap();
    let printed = succeeded(&ensemble("4"));
    assert!(printed.contains("4 finished"), "{printed}");
    assert_eq!(std::fs::read(out.join("members/01/summary.json")).unwrap(), kept);
    assert!(stderr(&ensemble("4")).contains("4 members (4 finished before)"));
}

/// Members that stop are reported with their error, and the ensemble says the others are
/// kept: the violent flow of the overlap test stops every member on an overlap, so the
/// command fails naming it, the record holds each member's error, and `post` refuses a
/// folder with no finished member, saying how to finish them.
#[test]
fn ensemble_reports_a_member_that_stops_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = violent_case();
    let case = write_case(dir.path(), "violent.toml", &text);
    let out = dir.path().join("ens");
    let o = sheetflow(
        dir.path(),
        &[
            "ensemble",
            case.to_str().unwrap(),
            "--members",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("member 01 failed") && err.contains("overlap by"), "{err}");
    assert!(err.contains("the other members are kept"), "{err}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    for m in record["members"].as_array().unwrap() {
        assert_eq!(m["state"], "failed", "{m}");
        assert!(m["error"].as_str().unwrap().contains("the contact lies"), "{m}");
    }
    let refused = refused(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(refused.contains("no member of the ensemble"), "{refused}");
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

/// cases/quick.toml for 0.02 s of flow, no snapshots in between: a sweep's setting in a few
/// tenths of a second.
fn sweep_case() -> String {
    case_from(
        "quick.toml",
        &[
            ("coupling.periods", 0.02.into()),
            ("coupling.output_interval", 0.1.into()),
        ],
    )
}

/// `chart speed-accuracy` on a short coupled case with two members a setting: each sweep
/// asked for writes its CSV and chart, its reference has error 0, every point rests on the
/// two members and (but the reference) has a standard error, the noise floor is there, the
/// Pareto flags mark exactly the settings no other beats in both cost and error, and the
/// recommendation is the cheapest setting within the larger of the tolerance and the floor.
#[test]
fn speed_accuracy_sweeps_write_charts_and_recommend_the_cheapest_adequate_setting() {
    let dir = tempfile::tempdir().unwrap();
    let text = sweep_case();
    let case = write_case(dir.path(), "quick.toml", &text);
    let out = dir.path().join("sa");
    let printed = succeeded(&sheetflow(
        dir.path(),
        &[
            "chart",
            "speed-accuracy",
            "--case",
            case.to_str().unwrap(),
            "--sweep",
            "dt",
            "--sweep",
            "contact",
            "--members",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(printed.contains("recommended:"), "{printed}");
    assert!(out.join("dt/beds/02.json").is_file(), "member 2's bed");
    for file in [
        "dt.csv",
        "dt.png",
        "contact_law.csv",
        "contact_law.png",
        "speed_accuracy.json",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let sweeps: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("speed_accuracy.json")).unwrap()).unwrap();
    assert_eq!(sweeps["case"], "quick");
    for sweep in sweeps["sweeps"].as_array().unwrap() {
        let rows = sweep["rows"].as_array().unwrap();
        let field = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
        let reference: Vec<_> = rows.iter().filter(|r| r["reference"] == true).collect();
        assert_eq!(reference.len(), 1, "{sweep}");
        assert_eq!(field(reference[0], "error"), 0.0);
        assert!(field(sweep, "floor") > 0.0, "two members give a floor: {sweep}");
        for r in rows {
            assert_eq!(r["members"], 2, "{r}");
            assert_eq!(r["standard_error"].is_null(), r["reference"] == true, "{r}");
            let beaten = rows
                .iter()
                .any(|o| field(o, "seconds") < field(r, "seconds") && field(o, "error") < field(r, "error"));
            assert_eq!(r["pareto"] == true, !beaten, "{r}");
            assert!(field(r, "error").is_finite() && field(r, "error") >= 0.0);
        }
        let threshold = field(sweep, "threshold");
        assert!(threshold >= field(sweep, "tolerance"));
        let best = &rows[sweep["recommended"].as_u64().unwrap() as usize];
        assert!(field(best, "error") <= threshold);
        assert!(rows
            .iter()
            .filter(|r| field(r, "error") <= threshold)
            .all(|r| field(r, "seconds") >= field(best, "seconds")));
    }
    let dt = std::fs::read_to_string(out.join("dt.csv")).unwrap();
    let header = dt.lines().next().unwrap();
    for column in ["impact_error", "transport_error", "max_overlap_fraction"] {
        assert!(header.contains(column), "no {column}: {dt}");
    }
}

/// `bench --periods` times a coupled case end to end in a fresh folder: its JSON names the
/// seven stages in order (settling, the run's DEM, fluid, exchange, output and set-up, post),
/// each non-negative and together no more than the whole (the gaps between them are not a
/// stage); the folder holds the run and its post-processing; a second call on the same
/// folder is refused, naming the fix, since an end-to-end time settles a fresh bed.
#[test]
fn bench_periods_times_a_coupled_case_end_to_end_per_stage() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &case_from("quick.toml", &[]));
    let out = dir.path().join("e2e");
    let args = [
        "bench",
        "--case",
        case.to_str().unwrap(),
        "--periods",
        "0.02",
        "--out",
        out.to_str().unwrap(),
    ];
    let printed = succeeded(&sheetflow(dir.path(), &args));
    assert!(printed.contains("run: DEM"), "{printed}");
    let e: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("end_to_end.json")).unwrap()).unwrap();
    let stages: Vec<&str> = e["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stages,
        [
            "settle",
            "run: DEM",
            "run: fluid",
            "run: exchange",
            "run: output",
            "run: set-up",
            "post"
        ]
    );
    let seconds: Vec<f64> = e["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["seconds"].as_f64().unwrap())
        .collect();
    assert!(seconds.iter().all(|&s| s >= 0.0), "{e}");
    assert!(
        seconds.iter().sum::<f64>() <= e["total_seconds"].as_f64().unwrap() + 1e-9,
        "{e}"
    );
    assert_eq!(e["periods"], 0.02);
    assert!(out.join("summary.json").is_file() && out.join("post/report.md").is_file());
    let err = refused(&sheetflow(dir.path(), &args));
    assert!(err.contains("holds a run already") && err.contains("--out"), "{err}");
}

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

/// Whether a Slurm cluster answers here (`sinfo`); prints why a test is skipped when not
/// (and fails when CI requires one through SHEETFLOW_REQUIRE_SLURM, as scripts/test.sh does
/// after scripts/start-slurm.sh).
fn slurm_running() -> bool {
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

/// `sheetflow ensemble` of `case` into `out` with `extra` arguments, in `dir`.
fn ensemble_command(dir: &Path, case: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_sheetflow"));
    command
        .args(["ensemble", case.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .current_dir(dir);
    command
}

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
    if !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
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
    if !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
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
    if !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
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
    if !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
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
    if !slurm_running() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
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
