//! Figs. 10, 11's measure: the wall slice (the grains within the wall layer of z = 0)
//! projected onto the z = 0 wall as a camera there sees it, grains behind others hidden, and
//! the same slice's 3-D volume concentration that the projection is held against.

use super::layers::layer_concentration;
use super::load::Run;
use crate::run::snapshots::Snapshot;

/// A grain of the wall slice: centre (m), radius (m) and class.
#[derive(Clone, Copy, Debug)]
pub(super) struct SliceGrain {
    /// Streamwise centre, m.
    pub(super) x: f64,
    /// Vertical centre, m above the bottom of the picture (the lowest layer's floor, or the
    /// flume's floor in a cross-section).
    pub(super) y: f64,
    /// Transverse centre, m from the z = 0 wall.
    pub(super) z: f64,
    /// Radius, m.
    pub(super) radius: f64,
    /// Class index.
    pub(super) class: usize,
}

/// Per class, the projected-area fraction of the wall slice of member `r` in its layers
/// (`n` of them from `base`), seen through the z = 0 wall at `pixel` m, averaged over the
/// snapshots `at`.
pub(super) fn slice_projection(r: &Run, at: &[&Snapshot], base: f64, n: usize, pixel: f64) -> Vec<Vec<f64>> {
    let classes = r.names.len();
    let (l, w, wall) = (r.case.domain.length, r.bin() * r.d, r.wall_width());
    let mut sum = vec![vec![0.0; n]; classes];
    for s in at {
        let x = s.field("position").expect("positions");
        let slice: Vec<SliceGrain> = (0..s.header.particles)
            .filter(|&i| x[2][i] < wall)
            .map(|i| SliceGrain {
                x: x[0][i],
                y: x[1][i] - base,
                z: x[2][i],
                radius: 0.5 * r.diameters[s.class[i] as usize],
                class: s.class[i] as usize,
            })
            .collect();
        for (acc, f) in sum
            .iter_mut()
            .zip(projected_area_fractions(&slice, l, w, n, classes, pixel))
        {
            for (a, b) in acc.iter_mut().zip(f) {
                *a += b / at.len() as f64;
            }
        }
    }
    sum
}

/// Per class, the 3-D volume concentration of the wall slice (the grains whose centres lie
/// within the wall layer of z = 0) of member `r` in its layers (`n` of them from `base`),
/// over the slice's volume L × wall layer × layer, averaged over the snapshots `at`: what the
/// projection of the same slice would give with no grain hidden behind a void.
pub(super) fn slice_concentration(r: &Run, at: &[&Snapshot], base: f64, n: usize) -> Vec<Vec<f64>> {
    let (w, wall) = (r.bin() * r.d, r.wall_width());
    let plan = r.case.domain.length * wall;
    (0..r.names.len())
        .map(|c| {
            let centres = at.iter().flat_map(|s| {
                let x = s.field("position").expect("positions");
                (0..s.header.particles)
                    .filter(|&i| s.class[i] as usize == c && x[2][i] < wall)
                    .map(|i| x[1][i] - base)
                    .collect::<Vec<_>>()
            });
            layer_concentration(centres, 0.5 * r.diameters[c], w, n, plan, at.len())
        })
        .collect()
}

/// Figs. 10, 11's measure: the slice's grains projected onto the wall plane z = 0 (x periodic
/// over `length`, y from 0), as a picture of square pixels of side `pixel` (m): each pixel
/// belongs to the grain whose surface is nearest the wall there (the one a camera at the wall
/// sees), so grains behind others are hidden. Returns, per class and per layer of thickness
/// `width` (n layers from y = 0), the share of the layer's pixels that the class owns; the
/// classes' shares in a layer sum to at most one.
fn projected_area_fractions(
    grains: &[SliceGrain],
    length: f64,
    width: f64,
    n: usize,
    classes: usize,
    pixel: f64,
) -> Vec<Vec<f64>> {
    let columns = ((length / pixel).round() as usize).max(1);
    let px = length / columns as f64;
    let rows = ((n as f64 * width / pixel).round() as usize).max(1);
    let py = n as f64 * width / rows as f64;
    // The nearest surface seen so far in each pixel, and its grain's class.
    let mut depth = vec![f64::INFINITY; columns * rows];
    let mut owner = vec![usize::MAX; columns * rows];
    for g in grains {
        let (j0, j1) = (((g.y - g.radius) / py).floor(), ((g.y + g.radius) / py).ceil());
        let (i0, i1) = (((g.x - g.radius) / px).floor(), ((g.x + g.radius) / px).ceil());
        for j in (j0.max(0.0) as usize)..(j1.max(0.0) as usize).min(rows) {
            let dy = (j as f64 + 0.5) * py - g.y;
            for i in i0 as i64..i1 as i64 {
                let dx = (i as f64 + 0.5) * px - g.x;
                let h = g.radius * g.radius - dx * dx - dy * dy;
                if h <= 0.0 {
                    continue;
                }
                let cell = j * columns + i.rem_euclid(columns as i64) as usize;
                let front = g.z - h.sqrt();
                if front < depth[cell] {
                    depth[cell] = front;
                    owner[cell] = g.class;
                }
            }
        }
    }
    let mut owned = vec![vec![0.0; n]; classes];
    let mut total = vec![0.0; n];
    for j in 0..rows {
        let b = (((j as f64 + 0.5) * py / width) as usize).min(n - 1);
        total[b] += columns as f64;
        for &o in &owner[j * columns..(j + 1) * columns] {
            if o < classes {
                owned[o][b] += 1.0;
            }
        }
    }
    owned
        .iter()
        .map(|row| {
            row.iter()
                .zip(&total)
                .map(|(o, t)| if *t > 0.0 { o / t } else { 0.0 })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! The wall projection on hand-placed grains: a disc's area to 1 % (a disc 40 or more
    //! pixels across, sampled at pixel centres), grains behind others hidden, and no layer more
    //! than full (1e-12: pixel counts over their total).

    use super::*;
    use std::f64::consts::PI;

    fn grain(x: f64, y: f64, z: f64, radius: f64, class: usize) -> SliceGrain {
        SliceGrain { x, y, z, radius, class }
    }

    /// One grain seen alone owns its disc: πr² of the picture, to the pixels' resolution
    /// (1 %: a disc 40 or more pixels across, sampled at pixel centres), within the layers it
    /// spans.
    #[test]
    fn a_lone_grain_owns_its_disc() {
        let (r, width, length) = (0.004, 0.008, 0.1);
        let f = projected_area_fractions(&[grain(0.05, 0.008, 0.005, r, 0)], length, width, 2, 1, 2e-4);
        let area: f64 = f[0].iter().map(|s| s * length * width).sum();
        assert!((area / (PI * r * r) - 1.0).abs() < 1e-2, "{f:?}");
        assert!(
            (f[0][0] - f[0][1]).abs() < 1e-3,
            "symmetric about the layer boundary: {f:?}"
        );
    }

    /// Regression: the chords of every grain in the slice were summed, so grains behind
    /// others counted too and a layer could be more than full. A small grain in front of a
    /// large one hides its share of it, and a layer packed with overlapping discs is at most
    /// full; a grain across the periodic end shows on both sides.
    #[test]
    fn grains_behind_others_are_hidden_and_no_layer_is_more_than_full() {
        let (width, length, pixel) = (0.02, 0.1, 1e-4);
        let (rs, rl) = (0.0025, 0.0075);
        let pair = [grain(0.05, 0.01, 0.010, rl, 1), grain(0.05, 0.01, 0.003, rs, 0)];
        let f = projected_area_fractions(&pair, length, width, 1, 2, pixel);
        let plane = length * width;
        assert!((f[0][0] * plane / (PI * rs * rs) - 1.0).abs() < 1e-2, "{f:?}");
        assert!(
            (f[1][0] * plane / (PI * (rl * rl - rs * rs)) - 1.0).abs() < 1e-2,
            "{f:?}"
        );
        let crowd: Vec<SliceGrain> = (0..200)
            .map(|k| grain(0.0005 * k as f64, 0.01, 0.001 * (k % 7) as f64, rl, k % 2))
            .collect();
        let full = projected_area_fractions(&crowd, length, width, 1, 2, pixel);
        assert!(full[0][0] + full[1][0] <= 1.0 + 1e-12, "{full:?}");
        let wrapped = projected_area_fractions(&[grain(0.001, 0.01, 0.005, rs, 0)], length, width, 1, 1, pixel);
        assert!(
            (wrapped[0][0] * plane / (PI * rs * rs) - 1.0).abs() < 1e-2,
            "{wrapped:?}"
        );
    }
}
