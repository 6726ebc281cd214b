//! `sheetflow run` of a bed and of a column alone, and the case file's refusals: a stored bed
//! is reused byte for byte and does not depend on the thread count; each refusal names the
//! key, the value, the range or the file (exact words, no tolerance).

use crate::common::*;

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
