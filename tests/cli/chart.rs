//! `sheetflow chart speed-accuracy`: each sweep writes its table and chart and recommends the
//! cheapest setting within the larger of its tolerance and noise floor.

use crate::common::*;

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
