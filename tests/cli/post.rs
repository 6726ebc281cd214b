//! `sheetflow post`: the figures and report.md of a coupled run (each file written, each row
//! of the report there with its verdict).

use crate::common::*;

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
