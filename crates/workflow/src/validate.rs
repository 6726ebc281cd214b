//! `sheetflow validate dem`: the engine's verification suite as a table.

use dem::verification::Check;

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
