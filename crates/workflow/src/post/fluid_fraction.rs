//! The bed's fluid fraction against y/d from the grains' volume in Fig. 12's layers, at t = 0
//! and per stage, against a two-way column's own cells: its table and chart.

use super::density::{class_concentration, layers};
use super::load::{Run, STAGES};
use super::stats::{across, band, bin_centre, of_members, Members};
use crate::charts::{self, Panel, Series, Style};
use crate::run::snapshots::Snapshot;
use crate::table::Csv;
use anyhow::Result;
use std::path::Path;

/// The bed's fluid fraction against y/d, from the grains' volume in the layers of Fig. 12
/// ([`fluid_fractions`]), of the settled bed at t = 0 and per stage: what a two-way column
/// through the bed would see (0.4 or so inside a packed bed, 1 above it).
pub(super) fn fluid_fraction_profiles(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<()> {
    let profiles: Vec<Moments> = runs.iter().map(member_fluid_fractions).collect();
    // The two-way column's own cells at the first output, where the runs have them.
    let cells: Vec<(&str, Vec<(f64, f64)>)> = runs
        .iter()
        .filter(|r| !r.column_alpha.is_empty())
        .map(|r| {
            let points = r
                .column_alpha
                .iter()
                .map(|&(y, a)| ((y - r.surface) / r.d, a))
                .collect();
            (r.label.as_str(), points)
        })
        .collect();
    fluid_fraction_table(runs, &profiles, &cells).write(&out.join("fluid_fraction.csv"))?;
    draw_fluid_fraction(runs, &profiles, &cells, &out.join("fluid_fraction.png"))?;
    files.extend(["fluid_fraction.csv".into(), "fluid_fraction.png".into()]);
    Ok(())
}

/// A member's fluid-fraction profiles: per moment (t = 0, then each stage), its label and
/// its (y/d, α) points.
type Moments = Vec<(String, Vec<(f64, f64)>)>;

/// Member `r`'s fluid fraction against y/d per moment (t = 0, then each stage it reached):
/// the moment's label and its (y/d, α) points where α is defined.
fn member_fluid_fractions(r: &Run) -> Moments {
    let mut moments = Vec::new();
    let (base, lowest, n) = layers(r);
    let w = r.bin() * r.d;
    let mut when: Vec<(String, Vec<&Snapshot>)> = vec![("t = 0 (the settled bed)".into(), vec![&r.snapshots[0]])];
    for (stage, name) in STAGES.iter().enumerate().take(r.last_stage() + 1) {
        when.push((format!("{name} stage"), r.in_stage(stage)));
    }
    for (label, chosen) in when {
        let mut solid = vec![0.0; n];
        for c in 0..r.names.len() {
            for (a, b) in solid.iter_mut().zip(class_concentration(r, &chosen, c, (base, n))) {
                *a += b;
            }
        }
        let alpha = fluid_fractions(&solid, base, w);
        let points: Vec<(f64, f64)> = alpha
            .iter()
            .enumerate()
            .filter(|(_, a)| a.is_finite())
            .map(|(j, &a)| (bin_centre(lowest + j as i64, r.bin()), a))
            .collect();
        moments.push((label, points));
    }
    moments
}

/// The fluid fraction of layers `width` m thick whose lowest starts at `base` m (at or below
/// the floor y = 0), from the grains' volume concentration `solid` in each (its volume over
/// the whole layer's, [`super::density::layer_concentration`]): 1 − solid over the share of
/// the layer above the floor, so that a layer the floor cuts is not counted as fluid below it.
fn fluid_fractions(solid: &[f64], base: f64, width: f64) -> Vec<f64> {
    solid
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let (lo, hi) = (base + j as f64 * width, base + (j + 1) as f64 * width);
            let inside = ((hi - lo.max(0.0)) / width).clamp(0.0, 1.0);
            if inside > 0.0 {
                1.0 - c / inside
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The fluid fraction's table: a row per member, moment and layer, then the two-way
/// column's own cells.
fn fluid_fraction_table(runs: &[Run], profiles: &[Moments], cells: &[(&str, Vec<(f64, f64)>)]) -> Csv {
    let mut csv = Csv::new(["member", "when", "y_over_d", "fluid_fraction"]);
    for (r, moments) in runs.iter().zip(profiles) {
        for (label, points) in moments {
            for (y, a) in points {
                csv.row([r.label.clone(), label.clone(), format!("{y:.3}"), format!("{a:.6e}")]);
            }
        }
    }
    for (label, points) in cells {
        for (y, a) in points {
            csv.row([
                label.to_string(),
                "two-way column's cells at t = 0".into(),
                format!("{y:.3}"),
                format!("{a:.6e}"),
            ]);
        }
    }
    csv
}

/// The fluid fraction's chart at `png`: each moment's band over the members, and the first
/// two-way run's own cells.
fn draw_fluid_fraction(
    runs: &[Run],
    profiles: &[Moments],
    cells: &[(&str, Vec<(f64, f64)>)],
    png: &Path,
) -> Result<()> {
    // Per moment (t = 0, then each stage): its label and each member's profile.
    let mut sets: Vec<(String, Members)> = Vec::new();
    for moments in profiles {
        for (k, (label, points)) in moments.iter().enumerate() {
            if sets.len() <= k {
                sets.push((label.clone(), Vec::new()));
            }
            sets[k].1.push(points.clone());
        }
    }
    let mut series: Vec<Series> = sets
        .iter()
        .enumerate()
        .flat_map(|(k, (label, data))| band(label, k + 3, &across(data), true, Style::Line))
        .collect();
    if let Some((_, first)) = cells.first() {
        series.push(Series::new(
            "the two-way column's cells at t = 0",
            first.iter().map(|&(y, a)| (a, y)).collect(),
            Style::Points,
            0,
        ));
    }
    // Clear fluid above the bed is drawn up to a few d only: a grain thrown far up would
    // otherwise stretch the height axis over empty layers (the CSV keeps them all).
    let top = chart_top(series.iter().flat_map(|s| s.points.iter().copied()), 5.0);
    for s in &mut series {
        s.points.retain(|&(_, y)| y <= top);
    }
    charts::draw(
        png,
        &[Panel {
            title: format!(
                "fluid fraction of the bed, from the grains' volume in layers{}",
                of_members(runs)
            ),
            x_label: "fluid fraction α".into(),
            y_label: "y / d from the initial surface".into(),
            series,
            ..Panel::default()
        }],
        1,
        (700, 600),
    )
}

/// The height (y/d) up to which the fluid fraction chart draws its (α, y/d) `points`:
/// `margin` d above the highest point where α < 0.99, the top of the bed and of the grains
/// above it in any profile.
fn chart_top(points: impl Iterator<Item = (f64, f64)>, margin: f64) -> f64 {
    points
        .filter(|&(a, _)| a < 0.99)
        .map(|(_, y)| y)
        .fold(f64::NEG_INFINITY, f64::max)
        + margin
}

#[cfg(test)]
mod tests {
    //! The fluid fraction of layers the floor cuts, and the chart's top, on numbers whose answer
    //! is exact to round-off (1e-12).

    use super::*;

    /// The chart's top lies the margin above the highest layer that holds grains, whatever
    /// lies above it in clear fluid.
    #[test]
    fn the_fluid_fraction_chart_stops_a_few_d_above_the_grains() {
        let points = [(0.4, -3.0), (0.7, 0.5), (0.995, 2.0), (1.0, 150.0)];
        assert_eq!(chart_top(points.into_iter(), 5.0), 5.5);
    }

    /// The fluid fraction of layers 2 mm thick from 1 mm below the floor: a solid
    /// concentration 0.3 of the first layer, half of which lies above the floor, leaves 0.4
    /// of fluid there; 0.6 of a whole layer leaves 0.4; a layer without grains is all fluid.
    #[test]
    fn the_fluid_fraction_counts_only_the_layer_above_the_floor() {
        let a = fluid_fractions(&[0.3, 0.6, 0.0], -1e-3, 2e-3);
        assert!(
            (a[0] - 0.4).abs() < 1e-12 && (a[1] - 0.4).abs() < 1e-12 && a[2] == 1.0,
            "{a:?}"
        );
    }
}
