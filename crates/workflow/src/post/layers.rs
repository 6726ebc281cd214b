//! Fig. 12's layer measure: the volume concentration of grains in horizontal layers, each
//! grain counted with the part of its volume inside each layer. Shared by the number density
//! (Fig. 12), the wall slice's concentration (Figs. 10, 11) and the bed's fluid fraction.

use coupling::exchange::slice_volume;

/// Fig. 12's measure: the volume concentration of grains of radius `radius` (m) with centres
/// at heights `centres` (m, gathered over `samples` snapshots) in `n` horizontal layers of
/// thickness `width` (m) from y = 0 over a bed plan of area `plan` (m²): each grain counts
/// with the volume of the part of it inside each layer, not whole at its centre's layer, so
/// that a layer thinner than a grain gets its true share. Volume outside the layers is left
/// out (the caller's layers cover the bed).
pub(super) fn layer_concentration(
    centres: impl IntoIterator<Item = f64>,
    radius: f64,
    width: f64,
    n: usize,
    plan: f64,
    samples: usize,
) -> Vec<f64> {
    let mut volume = vec![0.0; n];
    for y in centres {
        let lo = ((y - radius) / width).floor().max(0.0) as usize;
        let hi = (((y + radius) / width).floor() as usize).min(n.saturating_sub(1));
        for (b, v) in volume.iter_mut().enumerate().take(hi + 1).skip(lo) {
            *v += slice_volume(y, radius, b as f64 * width, (b + 1) as f64 * width);
        }
    }
    volume
        .iter()
        .map(|v| v / (plan * width * samples.max(1) as f64))
        .collect()
}

#[cfg(test)]
mod tests {
    //! The layer concentration on constructed grains whose answer is known to round-off
    //! (1e-12 relative: a few sphere-cap volumes).

    use super::*;
    use std::f64::consts::PI;

    /// Regression: Fig. 12 counted each grain whole in its centre's layer. A grain centred on
    /// a layer boundary now puts half its volume in each of the two layers, none in the
    /// others, and the layers hold its whole volume.
    #[test]
    fn a_grain_counts_in_each_layer_with_the_volume_inside_it() {
        let (r, width, plan) = (0.004, 0.005, 0.02);
        let c = layer_concentration([0.01], r, width, 4, plan, 1);
        let half = 0.5 * 4.0 / 3.0 * PI * r.powi(3) / (plan * width);
        assert_eq!(c[0], 0.0);
        assert!(
            (c[1] / half - 1.0).abs() < 1e-12 && (c[2] / half - 1.0).abs() < 1e-12,
            "{c:?}"
        );
        assert_eq!(c[3], 0.0);
    }

    /// A grain straddling three layers: the shares follow the sphere's slices, sum to its
    /// volume, and two snapshots of it average to one.
    #[test]
    fn layer_shares_sum_to_the_grain_and_average_over_snapshots() {
        let (r, width, plan) = (0.004, 0.003, 0.01);
        let one = layer_concentration([0.0045], r, width, 5, plan, 1);
        let total: f64 = one.iter().map(|c| c * plan * width).sum();
        assert!((total / (4.0 / 3.0 * PI * r.powi(3)) - 1.0).abs() < 1e-12, "{one:?}");
        assert!((one[1] * plan * width - slice_volume(0.0045, r, 0.003, 0.006)).abs() < 1e-18);
        let two = layer_concentration([0.0045, 0.0045], r, width, 5, plan, 2);
        for (a, b) in one.iter().zip(&two) {
            assert!((a - b).abs() <= 1e-12 * a.abs(), "{one:?} {two:?}");
        }
    }
}
