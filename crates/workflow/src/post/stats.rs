//! The members' statistics and how the figures and the report show them: the mean and its
//! standard error over the members, the mean ± SE bands of a chart, the "mean ± SE" of a
//! report row, and the height bins of the profiles.

use super::load::Run;
use crate::charts::{Series, Style};
use std::collections::BTreeMap;

/// The mean of `values` and its standard error s/√n (NaN for fewer than two values);
/// non-finite values are left out.
pub fn mean_se(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Per key, the mean and standard error over the members that have it of each member's value
/// there: `members[m]` is member m's (key, value) pairs, keys equal to 1e-9.
pub fn across(members: &[Vec<(f64, f64)>]) -> Vec<(f64, f64, f64)> {
    let mut at: BTreeMap<i64, (f64, Vec<f64>)> = BTreeMap::new();
    for m in members {
        for &(k, v) in m {
            at.entry((k * 1e9).round() as i64).or_insert((k, Vec::new())).1.push(v);
        }
    }
    at.into_values()
        .map(|(k, v)| {
            let (mean, se) = mean_se(&v);
            (k, mean, se)
        })
        .collect()
}

/// Per member, (key, value) points: what [`across`] takes.
pub(super) type Members = Vec<Vec<(f64, f64)>>;

/// Per class, each member's points.
pub(super) type ClassMembers = Vec<Members>;

/// The chart series of one class over the members: the mean as a line in the class's colour,
/// named, and, with more than one member, the mean ± one standard error as thin unnamed
/// lines. `profile` puts the key on the y axis (a profile against height).
pub(super) fn band(name: &str, colour: usize, stats: &[(f64, f64, f64)], profile: bool, style: Style) -> Vec<Series> {
    let point = |k: f64, v: f64| if profile { (v, k) } else { (k, v) };
    let mut out = vec![Series::new(
        name,
        stats.iter().map(|&(k, m, _)| point(k, m)).collect(),
        style,
        colour,
    )];
    if stats.iter().any(|s| s.2.is_finite()) {
        for sign in [-1.0, 1.0] {
            out.push(Series::new(
                "",
                stats
                    .iter()
                    .filter(|s| s.2.is_finite())
                    .map(|&(k, m, se)| point(k, m + sign * se))
                    .collect(),
                Style::Thin,
                colour,
            ));
        }
    }
    out
}

/// "mean ± SE unit" (or the value alone for one member), the mean to the standard error's
/// second significant digit (four significant digits where the spread is nil).
pub(super) fn pm(values: &[f64], unit: &str) -> String {
    let (m, se) = mean_se(values);
    let digits = |v: f64, significant: i32| (significant - 1 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    if se.is_finite() && se > 0.0 {
        let p = digits(se, 2);
        format!("{m:+.p$} ± {se:.p$}{unit}")
    } else {
        let p = if m.is_finite() && m != 0.0 { digits(m, 4) } else { 3 };
        let spread = if se == 0.0 { " ± 0" } else { "" };
        format!("{m:+.p$}{spread}{unit}")
    }
}

/// The members' line of a chart title.
pub(super) fn of_members(runs: &[Run]) -> String {
    match runs.len() {
        1 => String::new(),
        n => format!(", mean ± SE of {n} members"),
    }
}

/// Member by member, `a − b`.
pub(super) fn minus(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// "name mean ± SE unit" for each class, `values(c)` being class c's numbers over the members.
pub(super) fn per_class(names: &[String], values: impl Fn(usize) -> Vec<f64>, unit: &str) -> String {
    names
        .iter()
        .enumerate()
        .map(|(c, n)| format!("{n} {}", pm(&values(c), unit)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Whether any member measured a value: a row whose every value is NaN (a run too short, a
/// phase with no snapshot) is left out of the report rather than judged.
pub(super) fn measured(values: &[f64]) -> bool {
    values.iter().any(|v| v.is_finite())
}

/// The height bins of the profiles: `bin` d thick, counted from the initial surface (bin 0
/// spans 0 ≤ y/d < bin). The bin of y/d.
pub(super) fn bin_of(y_over_d: f64, bin: f64) -> i64 {
    (y_over_d / bin).floor() as i64
}

/// The centre of bin `b` ([`bin_of`]) in y/d.
pub(super) fn bin_centre(b: i64, bin: f64) -> f64 {
    (b as f64 + 0.5) * bin
}

#[cfg(test)]
mod tests {
    //! The members' statistics on numbers whose mean and standard error are known exactly
    //! (1e-15: a few roundings of small integers).

    use super::*;

    /// The members' statistics on numbers whose mean and standard error are known exactly:
    /// 1, 2, 3, 4 have mean 2.5 and standard error √(5/3)/2.
    #[test]
    fn mean_and_standard_error_of_the_members() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-15 && (se - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-15);
        let (one, none) = mean_se(&[7.0, f64::NAN]);
        assert_eq!(one, 7.0);
        assert!(none.is_nan());
        let a = across(&[vec![(0.25, 1.0), (0.75, 2.0)], vec![(0.25, 3.0)]]);
        assert_eq!(a.len(), 2);
        assert_eq!((a[0].0, a[0].1), (0.25, 2.0));
        assert!((a[0].2 - 1.0).abs() < 1e-15);
        assert_eq!((a[1].0, a[1].1), (0.75, 2.0));
        assert!(a[1].2.is_nan());
    }
}
