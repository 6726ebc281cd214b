//! Fig. 5: each class's centroid rise against t/T, whole width and wall layer, its table and
//! chart, and the report's rows on it (§4.1): the small grains fall and the large rise by
//! t/T ≈ 1, the grading levels off, the large class's centroid fluctuates most.

use super::fluctuation;
use super::load::Run;
use super::stats::{across, band, measured, minus, of_members, per_class, pm};
use super::verdict::{judged, Group, Observation, Runs, Test};
use crate::charts::{self, Panel, Style};
use crate::run::snapshots::Snapshot;
use crate::table::Csv;
use anyhow::{Context, Result};
use std::path::Path;

/// Per class, each member's centroid rise against t/T, in d: what [`across`] takes.
type ClassRises = Vec<Vec<Vec<(f64, f64)>>>;

/// Fig. 5: each class's centroid rise against t/T (in d), whole width (series.csv) and wall
/// layer (snapshots), tabled and drawn. Returns, per member and class, the whole-width rise
/// at t/T = 1 and at the end, in d.
pub(super) fn centroid_rise(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Vec<(f64, f64)>>> {
    let classes = runs[0].names.len();
    let mut csv = Csv::new(["member", "t_over_T", "class", "rise_whole_width_d", "rise_wall_layer_d"]);
    let mut result = Vec::new();
    let (mut whole, mut wall): (ClassRises, ClassRises) = (vec![Vec::new(); classes], vec![Vec::new(); classes]);
    for r in runs {
        let t_col = r.column("time_s").context("series.csv has no time column")?;
        let wall_series = wall_rise(r);
        let mut per_class = Vec::new();
        for (c, name) in r.names.iter().enumerate() {
            let pts = whole_width_rise(r, t_col, name)?;
            let at = |tt: f64| {
                pts.iter()
                    .min_by(|a, b| (a.0 - tt).abs().total_cmp(&(b.0 - tt).abs()))
                    .map_or(0.0, |p| p.1)
            };
            per_class.push((at(1.0), pts.last().map_or(0.0, |p| p.1)));
            rise_rows(&mut csv, r, name, &pts, &wall_series[c]);
            whole[c].push(pts);
            wall[c].push(wall_series[c].clone());
        }
        result.push(per_class);
    }
    csv.write(&out.join("fig5_centroid_rise.csv"))?;
    draw_rise(runs, &whole, &wall, &out.join("fig5_centroid_rise.png"))?;
    files.extend(["fig5_centroid_rise.csv".into(), "fig5_centroid_rise.png".into()]);
    Ok(result)
}

/// Member `r`'s whole-width centroid rise of class `name` (series.csv, its time in column
/// `t_col`): (t/T, rise in d).
fn whole_width_rise(r: &Run, t_col: usize, name: &str) -> Result<Vec<(f64, f64)>> {
    let col = r
        .column(&format!("rise_{name}_m"))
        .context("series.csv has no rise column")?;
    Ok(r.series
        .iter()
        .map(|row| (row[t_col] / r.period, row[col] / r.d))
        .collect())
}

/// Member `r`'s wall-layer centroid rise per class over its snapshots ([`wall_heights`]):
/// (t/T, rise in d).
fn wall_rise(r: &Run) -> Vec<Vec<(f64, f64)>> {
    let initial_wall = wall_heights(r, &r.snapshots[0]);
    let mut wall_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); r.names.len()];
    for s in &r.snapshots {
        let h = wall_heights(r, s);
        for c in 0..r.names.len() {
            wall_series[c].push((s.header.time / r.period, (h[c] - initial_wall[c]) / r.d));
        }
    }
    wall_series
}

/// Fig. 5's table rows of member `r`'s class `name`: a row per series.csv row, the wall
/// layer's rise where a snapshot falls at the same t/T.
fn rise_rows(csv: &mut Csv, r: &Run, name: &str, whole: &[(f64, f64)], wall: &[(f64, f64)]) {
    for p in whole {
        let w = wall
            .iter()
            .find(|w| (w.0 - p.0).abs() < 1e-9)
            .map(|w| format!("{:.6e}", w.1))
            .unwrap_or_default();
        csv.row([
            r.label.clone(),
            format!("{:.6}", p.0),
            name.to_string(),
            format!("{:.6e}", p.1),
            w,
        ]);
    }
}

/// Fig. 5's chart at `png`: the whole-width and the wall-layer rise, each class's band over
/// the members.
fn draw_rise(runs: &[Run], whole: &[Vec<Vec<(f64, f64)>>], wall: &[Vec<Vec<(f64, f64)>>], png: &Path) -> Result<()> {
    let panel = |title: &str, data: &[Vec<Vec<(f64, f64)>>], style: Style| Panel {
        title: format!("{title}{}", of_members(runs)),
        x_label: "t/T".into(),
        y_label: "centroid rise / d".into(),
        series: runs[0]
            .names
            .iter()
            .enumerate()
            .flat_map(|(c, n)| band(n, c, &across(&data[c]), false, style))
            .collect(),
        ..Panel::default()
    };
    charts::draw(
        png,
        &[
            panel("Fig. 5: centroid rise, whole width", whole, Style::Line),
            panel(
                "centroid rise, wall layer (d₃ next to a side wall)",
                wall,
                Style::LinePoints,
            ),
        ],
        2,
        (640, 480),
    )
}

/// Mean centre height per class of the grains in the wall layer of a snapshot, m.
fn wall_heights(r: &Run, s: &Snapshot) -> Vec<f64> {
    let x = s.field("position").expect("snapshots hold positions");
    let mut sum = vec![0.0; r.names.len()];
    let mut count = vec![0usize; r.names.len()];
    for (i, &c) in s.class.iter().enumerate() {
        if r.wall_layer(x[2][i]) {
            sum[c as usize] += x[1][i];
            count[c as usize] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &n)| s / n.max(1) as f64).collect()
}

/// Fig. 5: by t/T ≈ 1 the small grains' centroid has fallen and the large grains' risen.
pub(super) fn small_fall_and_large_rise(runs: &Runs, rises: &[Vec<(f64, f64)>]) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let rise1 = |c: usize| runs.every(&|m| rises[m][c].0);
    Some(judged(
        Group::Claims,
        "By t/T ≈ 1 the small grains' centroid has fallen and the large grains' risen",
        format!("rise at t/T = 1: {}", per_class(names, rise1, " d")),
        &[
            Test::mean(rise1(small).iter().map(|v| -v).collect()),
            Test::mean(rise1(large)),
        ],
        "fig5_centroid_rise.png",
    ))
}

/// Fig. 5: the grading develops within the first period, then levels off (runs into the
/// fully developed stage only).
pub(super) fn grading_levels_off(runs: &Runs, rises: &[Vec<(f64, f64)>]) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let (names, small, large) = runs.classes();
    let first_period = |c: usize| runs.every(&|m| rises[m][c].0.abs());
    let second_period = |c: usize| runs.every(&|m| (rises[m][c].1 - rises[m][c].0).abs());
    let diff = |c: usize| minus(&first_period(c), &second_period(c));
    Some(judged(
        Group::Claims,
        "The grading develops within the first period, then levels off",
        format!(
            "size of the rise in period 1 less that of its change in period 2: {} {}, {} {}",
            names[small],
            pm(&diff(small), " d"),
            names[large],
            pm(&diff(large), " d")
        ),
        &[Test::mean(diff(small)), Test::mean(diff(large))],
        "fig5_centroid_rise.png",
    ))
}

/// Fig. 5 (§4.1): "the fluctuation of the concentration centroid of large particles is
/// clearly visible in comparison with the small and middle particles": each class's mean
/// centre height (series.csv) about its straight trend in each stage
/// ([`fluctuation::detrended_std`]), averaged over the stages; the large class's exceeds
/// each other class's.
pub(super) fn large_centroid_fluctuates_most(runs: &Runs) -> Option<Observation> {
    let (names, _, large) = runs.classes();
    let spread = |c: usize| {
        runs.every(&|m| {
            let r = &runs.0[m];
            let (Some(t), Some(h)) = (r.column("time_s"), r.column(&format!("height_{}_m", r.names[c]))) else {
                return f64::NAN;
            };
            let (times, heights): (Vec<f64>, Vec<f64>) = r.series.iter().map(|row| (row[t], row[h])).unzip();
            let stages: Vec<f64> = (0..=r.last_stage().min(1))
                .map(|k| fluctuation::detrended_std(&times, &heights, (k as f64 * r.period, (k + 1) as f64 * r.period)))
                .filter(|v| v.is_finite())
                .collect();
            stages.iter().sum::<f64>() / stages.len() as f64 / r.d
        })
    };
    if !measured(&spread(large)) {
        return None;
    }
    let tests: Vec<Test> = (0..large)
        .map(|c| Test::mean(minus(&spread(large), &spread(c))))
        .collect();
    Some(judged(
        Group::Claims,
        "Fig. 5: the large class's centroid fluctuates more than the small and middle classes'",
        format!(
            "standard deviation of each class's centroid about its trend in each stage: {}",
            per_class(names, spread, " d")
        ),
        &tests,
        "fig5_centroid_rise.png",
    ))
}
