//! Fig. 6: the critical bed shear for the onset of motion of each class against d_k/d_m, as
//! τ*_ck/τ*_cm, with Egiazaroff's (1965) hiding curve: the measure, its table and chart, and
//! the report's row on it.

use super::load::Run;
use super::stats::pm;
use super::verdict::{judged, Group, Observation, Runs, Test};
use crate::charts::{self, Panel, Series, Style};
use crate::table::Csv;
use anyhow::Result;
use std::path::Path;

/// Fig. 6: the critical bed shear for the onset of motion of each class against d_k/d_m, as
/// τ*_ck/τ*_cm, every member's points, with Egiazaroff's curve. Returns each member's
/// [`Onset`]; none where no member has the bed shear.
pub(super) fn onset_of_motion(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Option<Vec<Onset>>> {
    let all: Vec<(usize, OnsetRatios)> = runs
        .iter()
        .enumerate()
        .filter_map(|(m, r)| onset_ratios(r).map(|o| (m, o)))
        .collect();
    if all.is_empty() {
        return Ok(None);
    }
    let worst = all
        .iter()
        .map(|(m, ratios)| Onset {
            off_curve: ratios
                .iter()
                .map(|&(_, x, y)| (y / egiazaroff(x)).ln().abs())
                .fold(0.0, f64::max)
                .exp(),
            rise: critical_shear_rise(ratios, runs[*m].names.len()),
        })
        .collect();
    onset_table(runs, &all).write(&out.join("fig6_onset.csv"))?;
    draw_onset(&all, &out.join("fig6_onset.png"))?;
    files.extend(["fig6_onset.csv".into(), "fig6_onset.png".into()]);
    Ok(Some(worst))
}

/// Fig. 6's table: a row per member and class that moved, its ratio and Egiazaroff's.
fn onset_table(runs: &[Run], all: &[(usize, OnsetRatios)]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "class",
        "d_over_dm",
        "shields_ratio_run",
        "shields_ratio_egiazaroff",
    ]);
    for (m, ratios) in all {
        let r = &runs[*m];
        for &(c, x, y) in ratios {
            csv.row([
                r.label.clone(),
                r.names[c].clone(),
                format!("{x:.4}"),
                format!("{y:.6e}"),
                format!("{:.6e}", egiazaroff(x)),
            ]);
        }
    }
    csv
}

/// Fig. 6's chart at `png`: every member's (d_k/d_m, τ*_ck/τ*_cm) points and Egiazaroff's
/// curve over d_k/d_m = 0.3–3.
fn draw_onset(all: &[(usize, OnsetRatios)], png: &Path) -> Result<()> {
    let points: Vec<(f64, f64)> = all
        .iter()
        .flat_map(|(_, ratios)| ratios.iter().map(|&(_, x, y)| (x, y)))
        .collect();
    let curve: Vec<(f64, f64)> = (0..=40)
        .map(|i| 0.3 * (3.0f64 / 0.3).powf(i as f64 / 40.0))
        .map(|x| (x, egiazaroff(x)))
        .collect();
    charts::draw(
        png,
        &[Panel {
            title: format!(
                "Fig. 6: critical bed shear for the onset of motion ({} run(s))",
                all.len()
            ),
            x_label: "d_k / d_m".into(),
            y_label: "τ*_ck / τ*_cm".into(),
            series: vec![
                Series::new("each run's classes", points, Style::Points, 1),
                Series::new("Egiazaroff (1965)", curve, Style::Line, 3),
            ],
            log_x: true,
            log_y: true,
        }],
        1,
        (700, 520),
    )
}

/// A run's onset of motion: per class that moved, (class, d_k/d_m, τ*_ck/τ*_cm).
type OnsetRatios = Vec<(usize, f64, f64)>;

/// One run's onset of motion as the report judges it: the largest factor off Egiazaroff's
/// curve over the classes, and ln(τ_c,large/τ_c,small), how much the critical bed shear
/// rises from the smallest to the largest class (NaN where either did not start from rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Onset {
    /// The largest factor off Egiazaroff's curve over the classes (≥ 1).
    pub(super) off_curve: f64,
    /// ln(τ_c,large/τ_c,small).
    pub(super) rise: f64,
}

/// Egiazaroff's (1965) hiding function τ*_ck/τ*_cm = [log 19 / log(19 d_k/d_m)]².
fn egiazaroff(x: f64) -> f64 {
    (19f64.log10() / (19.0 * x).log10()).powi(2)
}

/// Fig. 6's onset of one class: in each accelerating quarter (the first half of each half
/// period of `period` s) among the series' rows (times `times` s, ascending), the bed shear
/// |τ_b| (`tau`, Pa) at the first row whose top-layer speed (`speed`, m/s) exceeds
/// `threshold` after a row at or below it: a class still moving from the last half period
/// has not started in this one. Their mean, or none where the class never started from rest.
fn onset_shear(times: &[f64], speed: &[f64], tau: &[f64], threshold: f64, period: f64) -> Option<f64> {
    let end = times.last().copied().unwrap_or(0.0);
    let quarters = (end / (0.5 * period)).floor() as usize;
    let found: Vec<f64> = (0..quarters)
        .filter_map(|h| {
            let (t0, t1) = (h as f64 * 0.5 * period, (h as f64 + 0.5) * 0.5 * period);
            (0..times.len())
                .filter(|&k| times[k] > t0 && times[k] <= t1)
                .skip_while(|&k| speed[k] > threshold)
                .find(|&k| speed[k] > threshold)
                .map(|k| tau[k].abs())
        })
        .collect();
    (!found.is_empty()).then(|| found.iter().sum::<f64>() / found.len() as f64)
}

/// Fig. 6's ratios: the critical Shields numbers `shields` of the classes that moved, as
/// (class, ln(d_k/d_m), τ*_ck) in ascending size, over d_m's, interpolated linearly in
/// ln d between the two classes around d_m (extrapolated from the nearest two): (class,
/// d_k/d_m, τ*_ck/τ*_cm). None for fewer than two classes.
fn hiding_ratios(shields: &[(usize, f64, f64)]) -> Option<OnsetRatios> {
    if shields.len() < 2 {
        return None;
    }
    let i = shields.partition_point(|p| p.1 < 0.0).clamp(1, shields.len() - 1);
    let (a, b) = (shields[i - 1], shields[i]);
    let at_dm = a.2 + (b.2 - a.2) * (0.0 - a.1) / (b.1 - a.1);
    Some(shields.iter().map(|&(c, x, v)| (c, x.exp(), v / at_dm)).collect())
}

/// Fig. 6's measure for one run: per class, (d_k/d_m, τ*_ck/τ*_cm), where the class started
/// to move ([`onset_shear`], [`hiding_ratios`]). None where the run lacks the bed shear or
/// fewer than two classes moved.
pub(super) fn onset_ratios(r: &Run) -> Option<OnsetRatios> {
    let (t_col, tau_col) = (r.column("time_s")?, r.column("bed_shear_Pa")?);
    if r.series.iter().all(|row| row[tau_col].is_nan()) {
        return None;
    }
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let times: Vec<f64> = r.series.iter().map(|row| row[t_col]).collect();
    let tau: Vec<f64> = r.series.iter().map(|row| row[tau_col]).collect();
    let mut shields = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        let col = r.column(&format!("top_speed_{name}_m_s"))?;
        let speed: Vec<f64> = r.series.iter().map(|row| row[col]).collect();
        let threshold = r.case.post.onset_speed * ((s - 1.0) * g * r.diameters[c]).sqrt();
        if let Some(critical) = onset_shear(&times, &speed, &tau, threshold, r.period) {
            shields.push((
                c,
                (r.diameters[c] / r.dm).ln(),
                critical / ((s - 1.0) * g * r.case.fluid.density * r.diameters[c]),
            ));
        }
    }
    hiding_ratios(&shields)
}

/// ln(τ_c,large/τ_c,small) from a run's ratios τ*_ck/τ*_cm at d_k/d_m (`ratios`, of
/// `classes` classes): τ_ck = τ*_ck (σ − ρ) g d_k, so the ratio of two critical shears is
/// that of (τ*_ck/τ*_cm) d_k/d_m. NaN where the smallest or the largest class is missing.
fn critical_shear_rise(ratios: &[(usize, f64, f64)], classes: usize) -> f64 {
    let shear = |c: usize| ratios.iter().find(|r| r.0 == c).map(|&(_, x, y)| y * x);
    match (shear(0), shear(classes.saturating_sub(1))) {
        (Some(small), Some(large)) if classes > 1 => (large / small).ln(),
        _ => f64::NAN,
    }
}

/// Fig. 6: "Both the results of the experiment and the numerical simulation show an
/// increased tendency of critical bottom shear with an increase in normalized particle
/// diameter", as Egiazaroff's curve: the critical bed shear rises from the small to the large
/// class (by more than two standard errors), and every class lies within `post.hiding_factor`
/// of the curve (where the runs' onsets could be measured; an onset counts only from rest).
pub(super) fn hiding_follows_egiazaroff(runs: &Runs, onset: Option<&[Onset]>) -> Option<Observation> {
    let onset = onset.as_ref()?;
    let worst: Vec<f64> = onset.iter().map(|o| o.off_curve).collect();
    let rise: Vec<f64> = onset.iter().map(|o| o.rise).collect();
    let (names, small, large) = runs.classes();
    Some(judged(
        Group::Claims,
        "The critical bed shear rises with the grain size, following Egiazaroff's hiding curve (Fig. 6)",
        format!(
            "ln(τ_c {} / τ_c {}) {} ({} of {} run(s) with both onsets from rest); largest factor off Egiazaroff's \
             curve over the classes {}",
            names[large],
            names[small],
            pm(&rise, ""),
            rise.iter().filter(|v| v.is_finite()).count(),
            onset.len(),
            pm(&worst, "")
        ),
        &[
            Test::mean(rise.clone()),
            Test::mean(worst.iter().map(|w| runs.0[0].case.post.hiding_factor - w).collect()),
        ],
        "fig6_onset.png",
    ))
}

#[cfg(test)]
mod tests {
    //! Fig. 6's onset of motion and hiding ratios on hand-made series and Shields numbers whose
    //! answer is exact to round-off (1e-12: a few logarithms and divisions).

    use super::*;

    /// The onset of motion with T = 4 s: the accelerating quarters are (0, 1] and (2, 3] s.
    /// The class first exceeds the threshold at t = 0.75 s (3 Pa) and at t = 2.5 s (−5 Pa),
    /// so its critical shear is 4 Pa; its fast rows in the decelerating quarter (1, 2] do not
    /// count, and a class that never exceeds it has none.
    #[test]
    fn the_onset_is_the_shear_where_the_class_first_moves_in_each_accelerating_quarter() {
        let period = 4.0;
        let times: Vec<f64> = (1..=16).map(|k| 0.25 * k as f64).collect();
        let tau: Vec<f64> = times
            .iter()
            .map(|&t| match t {
                0.75 => 3.0,
                2.5 => -5.0,
                _ => 100.0,
            })
            .collect();
        let speed: Vec<f64> = times
            .iter()
            .map(|&t| {
                if (0.75..=2.0).contains(&t) || t >= 2.5 {
                    0.5
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(onset_shear(&times, &speed, &tau, 0.1, period), Some(4.0));
        assert_eq!(onset_shear(&times, &[0.05; 16], &tau, 0.1, period), None);
    }

    /// The critical shears' rise from the small to the large class: equal onsets for every
    /// class (the same τ_c) give τ*_ck/τ*_cm = d_m/d_k and no rise; Egiazaroff's own ratios
    /// give a rise of ln of (its ratio × d/d_m) between the ends; a missing end gives NaN.
    #[test]
    fn equal_onsets_do_not_rise_and_egiazaroff_does() {
        let x = [0.505, 0.969, 1.529];
        let equal: Vec<(usize, f64, f64)> = x.iter().enumerate().map(|(c, &x)| (c, x, 1.0 / x)).collect();
        assert!(critical_shear_rise(&equal, 3).abs() < 1e-12);
        let curve: Vec<(usize, f64, f64)> = x.iter().enumerate().map(|(c, &x)| (c, x, egiazaroff(x))).collect();
        let rise = critical_shear_rise(&curve, 3);
        assert!((rise - (egiazaroff(x[2]) * x[2] / (egiazaroff(x[0]) * x[0])).ln()).abs() < 1e-12 && rise > 0.3);
        assert!(critical_shear_rise(&curve[1..], 3).is_nan());
    }

    /// Regression: an onset was the first row above the threshold in each accelerating
    /// quarter, with no check that the class had been at rest, so a class that never stops
    /// had an onset at the quarter's first row, whatever the shear: every class the same
    /// factor off Egiazaroff's curve on any bed. A class always moving has none; one that
    /// stops at t = 2.25 s and starts at 2.5 s has that one.
    #[test]
    fn a_class_that_never_rests_has_no_onset() {
        let period = 4.0;
        let times: Vec<f64> = (1..=16).map(|k| 0.25 * k as f64).collect();
        let tau: Vec<f64> = times.iter().map(|&t| if t == 2.5 { 6.0 } else { 1.0 }).collect();
        assert_eq!(onset_shear(&times, &[0.5; 16], &tau, 0.1, period), None);
        let speed: Vec<f64> = times.iter().map(|&t| if t == 2.25 { 0.0 } else { 0.5 }).collect();
        assert_eq!(onset_shear(&times, &speed, &tau, 0.1, period), Some(6.0));
    }

    /// The hiding ratios of Shields numbers 0.06, 0.04, 0.03 at d/d_m = 0.5, 1, 1.5 are
    /// 1.5, 1, 0.75 (d_m itself a class, so no interpolation error).
    #[test]
    fn hiding_ratios_are_over_the_interpolated_shields_number_of_d_m() {
        let shields = [(0, 0.5f64.ln(), 0.06), (1, 0.0, 0.04), (2, 1.5f64.ln(), 0.03)];
        let r = hiding_ratios(&shields).unwrap();
        for (got, want) in r.iter().zip([(0usize, 0.5, 1.5), (1, 1.0, 1.0), (2, 1.5, 0.75)]) {
            assert_eq!(got.0, want.0);
            assert!(
                (got.1 - want.1).abs() < 1e-12 && (got.2 - want.2).abs() < 1e-12,
                "{got:?}"
            );
        }
        assert_eq!(hiding_ratios(&shields[..1]), None);
    }
}
