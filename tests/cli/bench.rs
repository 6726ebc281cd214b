//! `sheetflow bench`: the reference scene's settled and shaken lines, and a coupled case timed
//! end to end per stage (the figures' presence and consistency, never their speed).

use crate::common::*;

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
