//! Fig. 14's cross-section: the grains the plane z = W/2 (the middle of the central region)
//! cuts, drawn at true size at t/T = 0, 1 and 2.

use super::load::Run;
use super::projection::SliceGrain;
use super::views::{scale_bar, Area};
use crate::charts;
use crate::run::snapshots::Snapshot;
use anyhow::{Context, Result};
use plotters::style::TextStyle;
use std::path::Path;

/// Fig. 14's cross-sections: the grains the plane z = W/2 cuts (the middle of the central
/// region), at t/T = 0, 1 and 2 where the run reached them, in one picture, with a class
/// legend and a 5 cm scale bar.
pub(super) fn cross_sections(r: &Run, out: &Path, files: &mut Vec<String>) -> Result<()> {
    use plotters::prelude::*;
    charts::font()?;
    let (l, plane) = (r.case.domain.length, 0.5 * r.width());
    let chosen: Vec<&Snapshot> = [0.0, 1.0, 2.0]
        .iter()
        .filter_map(|k| r.snapshots.iter().find(|s| (s.header.time - k * r.period).abs() < 1e-6))
        .collect();
    let top = r
        .snapshots
        .iter()
        .flat_map(|s| s.field("position").expect("positions")[1].iter().copied())
        .fold(0.0, f64::max)
        + r.d3();
    let scale = 2400.0 / l;
    let (band_h, strip) = (44u32, (top * scale) as u32 + 20);
    let text = ("sans-serif", 26).into_font().color(&BLACK);
    let path = out.join("fig14_cross_section.png");
    let partial = path.with_extension("partial.png");
    {
        let root =
            BitMapBackend::new(&partial, (2400, (band_h + strip) * chosen.len().max(1) as u32)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut rest = root;
        for s in &chosen {
            let (head, below) = rest.split_vertically(band_h);
            let (picture, after) = below.split_vertically(strip);
            rest = after;
            heading(&head, r, s, (plane, scale), &text)?;
            cut(&picture, r, s, (plane, scale), strip)?;
        }
        rest.present()?;
    }
    std::fs::rename(&partial, &path)?;
    files.push("fig14_cross_section.png".into());
    Ok(())
}

/// The heading of snapshot `s`'s cross-section at z = `plane` (m) drawn at `scale` pixels a
/// metre: its title, the classes' colours and a 5 cm bar.
fn heading(head: &Area, r: &Run, s: &Snapshot, (plane, scale): (f64, f64), text: &TextStyle) -> Result<()> {
    use plotters::prelude::*;
    head.draw(&Text::new(
        format!(
            "Fig. 14: cross-section at z = {plane:.4} m (the middle of the central region), t/T = {}, {}",
            s.header.time / r.period,
            r.label
        ),
        (10, 8),
        text.clone(),
    ))?;
    let mut at = 1500;
    for (c, label) in r.names.iter().enumerate() {
        head.draw(&Circle::new((at, 22), 10, charts::PALETTE[c % 3].filled()))?;
        head.draw(&Text::new(label.as_str(), (at + 18, 8), text.clone()))?;
        at += 200;
    }
    scale_bar(head, scale, 2380, text)
}

/// Snapshot `s`'s grains cut by the plane z = `plane` (m), drawn at `scale` pixels a metre in
/// a strip `strip` pixels high over the initial surface's line.
fn cut(picture: &Area, r: &Run, s: &Snapshot, (plane, scale): (f64, f64), strip: u32) -> Result<()> {
    use plotters::prelude::*;
    let x = s.field("position").context("positions")?;
    let grains: Vec<SliceGrain> = (0..s.header.particles)
        .map(|i| SliceGrain {
            x: x[0][i],
            y: x[1][i],
            z: x[2][i],
            radius: 0.5 * r.diameters[s.class[i] as usize],
            class: s.class[i] as usize,
        })
        .collect();
    let surface = strip as i32 - 10 - (r.surface * scale) as i32;
    picture.draw(&PathElement::new(
        vec![(0, surface), (2400, surface)],
        BLACK.mix(0.4).stroke_width(1),
    ))?;
    for (gx, gy, radius, c) in cross_section(&grains, plane) {
        let p = ((gx * scale) as i32, strip as i32 - 10 - (gy * scale) as i32);
        picture.draw(&Circle::new(
            p,
            (radius * scale).max(1.0) as i32,
            charts::PALETTE[c % 3].filled(),
        ))?;
    }
    Ok(())
}

/// The grains a plane z = `plane` cuts, seen in it: (x, y, the radius of the cut disc, class)
/// of each grain `(x, y, z, radius, class)` whose sphere the plane crosses.
fn cross_section(grains: &[SliceGrain], plane: f64) -> Vec<(f64, f64, f64, usize)> {
    grains
        .iter()
        .filter_map(|g| {
            let h = g.radius * g.radius - (g.z - plane).powi(2);
            (h > 0.0).then(|| (g.x, g.y, h.sqrt(), g.class))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! The discs a plane cuts from spheres at known offsets from it: their radii to round-off
    //! (1e-12).

    use super::*;

    /// A plane through a sphere's centre cuts its full radius; one 3/5 of the radius off it
    /// cuts 4/5 of it; one beyond it cuts nothing.
    #[test]
    fn a_cross_section_cuts_discs_of_the_right_radius() {
        let grain = |x: f64, y: f64, z: f64, radius: f64, class: usize| SliceGrain { x, y, z, radius, class };
        let g = [
            grain(0.01, 0.02, 0.05, 0.005, 0),
            grain(0.03, 0.02, 0.053, 0.005, 1),
            grain(0.05, 0.02, 0.056, 0.005, 2),
        ];
        let cut = cross_section(&g, 0.05);
        assert_eq!(cut.len(), 2);
        assert!((cut[0].2 - 0.005).abs() < 1e-15);
        assert!((cut[1].2 - 0.004).abs() < 1e-12 && cut[1].3 == 1, "{cut:?}");
    }
}
