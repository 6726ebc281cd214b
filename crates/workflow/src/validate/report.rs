//! `sheetflow validate dem`: the engine's verification suite as a table, and as a report
//! (JSON with every figure, Markdown with the table) for charts and records.

use crate::files::write_atomically;
use anyhow::Result;
use dem::verification::Check;
use serde::Serialize;
use std::path::Path;

/// One row of the report.
#[derive(Serialize)]
struct Row<'a> {
    test: &'a str,
    quantity: &'a str,
    expected: f64,
    got: f64,
    relative_error: f64,
    tolerance: f64,
    passed: bool,
}

/// The whole report.
#[derive(Serialize)]
struct Report<'a> {
    passed: usize,
    failed: usize,
    wall_seconds: f64,
    checks: Vec<Row<'a>>,
}

/// Writes `report.json` and `report.md` of the suite `suite` ("dem", "coupling") into
/// `dir`, atomically.
pub fn write_report(dir: &Path, suite: &str, checks: &[Check], table: &str, wall_seconds: f64) -> Result<()> {
    let failed = checks.iter().filter(|c| !c.passed()).count();
    let report = Report {
        passed: checks.len() - failed,
        failed,
        wall_seconds,
        checks: checks
            .iter()
            .map(|c| Row {
                test: &c.test,
                quantity: &c.quantity,
                expected: c.expected,
                got: c.got,
                relative_error: c.relative_error(),
                tolerance: c.tolerance,
                passed: c.passed(),
            })
            .collect(),
    };
    write_atomically(&dir.join("report.json"), &serde_json::to_vec_pretty(&report)?)?;
    let markdown = format!("# sheetflow validate {suite}\n\n```\n{table}```\n");
    write_atomically(&dir.join("report.md"), markdown.as_bytes())
}

/// Formats the checks as a table: test, quantity, expected, got, relative error, tolerance,
/// pass.
pub fn table(checks: &[Check]) -> String {
    let mut out = String::new();
    let w = checks.iter().map(|c| c.test.chars().count()).max().unwrap_or(4).max(4);
    let q = checks
        .iter()
        .map(|c| c.quantity.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    out.push_str(&format!(
        "{:<w$}  {:<q$}  {:>13}  {:>13}  {:>9}  {:>9}  pass\n",
        "test", "quantity", "expected", "got", "rel.error", "tolerance"
    ));
    for c in checks {
        out.push_str(&format!(
            "{:<w$}  {:<q$}  {:>13.6e}  {:>13.6e}  {:>9.2e}  {:>9.1e}  {}\n",
            c.test,
            c.quantity,
            c.expected,
            c.got,
            c.relative_error(),
            c.tolerance,
            if c.passed() { "yes" } else { "NO" }
        ));
    }
    let failed = checks.iter().filter(|c| !c.passed()).count();
    out.push_str(&format!("{} passed, {} failed\n", checks.len() - failed, failed));
    out
}
