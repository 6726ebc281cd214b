//! Figs. 7, 8: the side view through the z = 0 wall and the top view from above of one run
//! at the start and the end of each stage, the grains at true size.

use super::load::Run;
use crate::charts;
use crate::run::snapshots::Snapshot;
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea};
use plotters::style::TextStyle;
use std::path::Path;

/// Figs. 7, 8: side view (grains within d₃ of the z = 0 wall, in x–y, as seen through that
/// wall: the grains nearest it drawn last) and top view (the top layer, in x–z, as seen from
/// above: the highest drawn last) at the start and at the end of each stage the run reached;
/// each picture says which view is which, of which run, and at what t/T, with a class legend
/// and a 5 cm scale bar.
pub(super) fn views(r: &Run, out: &Path, files: &mut Vec<String>) -> Result<()> {
    charts::font()?;
    for t in [0.0, 0.5, 1.0, 1.5, 2.0].map(|k| k * r.period) {
        let Some(s) = r.snapshots.iter().find(|s| (s.header.time - t).abs() < 1e-6) else {
            continue;
        };
        let name = format!("fig7_8_views_t{}T.png", t / r.period);
        draw_views(r, s, t / r.period, &out.join(&name))?;
        files.push(name);
    }
    Ok(())
}

/// The grains of a snapshot at positions `x` seen through the z = 0 wall (those within `d3`
/// of it, farthest first so that the nearest are drawn on top) and from above (those within
/// `d3` of the highest, `top`, lowest first).
fn visible_grains(x: &[Vec<f64>; 3], top: f64, d3: f64) -> (Vec<usize>, Vec<usize>) {
    let mut wall: Vec<usize> = (0..x[0].len()).filter(|&i| x[2][i] < d3).collect();
    wall.sort_by(|&a, &b| x[2][b].total_cmp(&x[2][a]));
    let mut layer: Vec<usize> = (0..x[0].len()).filter(|&i| x[1][i] > top - d3).collect();
    layer.sort_by(|&a, &b| x[1][a].total_cmp(&x[1][b]));
    (wall, layer)
}

/// Figs. 7 and 8 of snapshot `s` at t/T = `phase` into `path` (written atomically): a
/// heading with the classes' colours and a 5 cm bar, the side view and the top view, the
/// grains at true size.
fn draw_views(r: &Run, s: &Snapshot, phase: f64, path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let (l, w) = (r.case.domain.length, r.width());
    let text = ("sans-serif", 26).into_font().color(&BLACK);
    let x = s.field("position").context("positions")?;
    let top = x[1].iter().copied().fold(0.0, f64::max);
    let scale = 2400.0 / l;
    let band = 44u32;
    let (pw, side_h, top_h) = (2400u32, (top * 1.1 * scale) as u32 + 20, (w * scale) as u32 + 20);
    let partial = path.with_extension("partial.png");
    {
        let root = BitMapBackend::new(&partial, (pw, 2 * band + side_h + top_h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, rest) = root.split_vertically(band);
        let (side, rest) = rest.split_vertically(side_h);
        let (mid, topv) = rest.split_vertically(band);
        headings((&head, &mid), r, phase, &text)?;
        scale_bar(&head, scale, pw as i32 - 20, &text)?;
        let (wall, layer) = visible_grains(x, top, r.d3());
        let radius = |i: usize| (0.5 * r.diameters[s.class[i] as usize] * scale) as i32;
        for i in wall {
            let p = ((x[0][i] * scale) as i32, side_h as i32 - 10 - (x[1][i] * scale) as i32);
            side.draw(&Circle::new(p, radius(i), colour(s.class[i] as usize).filled()))?;
        }
        for i in layer {
            let p = ((x[0][i] * scale) as i32, 10 + (x[2][i] * scale) as i32);
            topv.draw(&Circle::new(p, radius(i), colour(s.class[i] as usize).filled()))?;
        }
        root.present()?;
    }
    std::fs::rename(&partial, path)?;
    Ok(())
}

/// A class's colour in the pictures.
fn colour(c: usize) -> plotters::style::RGBColor {
    charts::PALETTE[c % 3]
}

/// The headings of the side view (`head`: its title and the classes' colours and diameters)
/// and of the top view (`mid`: its title) of the snapshot at t/T = `phase`.
fn headings((head, mid): (&Area, &Area), r: &Run, phase: f64, text: &TextStyle) -> Result<()> {
    use plotters::prelude::*;
    head.draw(&Text::new(
        format!(
            "Fig. 7: side view through the z = 0 wall (grains within d₃ of it), t/T = {phase}, {}",
            r.label
        ),
        (10, 8),
        text.clone(),
    ))?;
    mid.draw(&Text::new(
        format!("Fig. 8: top view from above (the grains within d₃ of the highest), t/T = {phase}"),
        (10, 8),
        text.clone(),
    ))?;
    let mut at = 1350;
    for (c, label) in r.names.iter().enumerate() {
        head.draw(&Circle::new((at, 22), 10, colour(c).filled()))?;
        head.draw(&Text::new(
            format!("{label} ({:.2} mm)", 1000.0 * r.diameters[c]),
            (at + 18, 8),
            text.clone(),
        ))?;
        at += 260;
    }
    Ok(())
}

/// A picture's drawing area.
pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A 5 cm scale bar at `scale` pixels a metre in a heading, ending `end` pixels from its left,
/// with its label.
pub(super) fn scale_bar(head: &Area, scale: f64, end: i32, text: &TextStyle) -> Result<()> {
    use plotters::prelude::*;
    let bar = (0.05 * scale) as i32;
    head.draw(&PathElement::new(
        vec![(end - bar, 22), (end, 22)],
        BLACK.stroke_width(4),
    ))?;
    head.draw(&Text::new("5 cm", (end - bar - 80, 8), text.clone()))?;
    Ok(())
}
