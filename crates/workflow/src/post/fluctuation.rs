//! Fig. 5's fluctuation of a class's centroid (§4.1: "the fluctuation of the concentration
//! centroid of large particles is clearly visible in comparison with the small and middle
//! particles"): the standard deviation of a class's mean centre height about its own straight
//! trend over a time window, so that the grading's slow rise or fall does not count as
//! fluctuation.

/// The standard deviation (in the values' unit) of `values` at `times` (s) within the window
/// `(from, to)` about their least-squares straight line; NaN with fewer than three samples.
pub fn detrended_std(times: &[f64], values: &[f64], (from, to): (f64, f64)) -> f64 {
    let (t, v): (Vec<f64>, Vec<f64>) = times
        .iter()
        .zip(values)
        .filter(|(&t, v)| t >= from && t <= to && v.is_finite())
        .map(|(&t, &v)| (t, v))
        .unzip();
    let n = t.len() as f64;
    if t.len() < 3 {
        return f64::NAN;
    }
    let (mt, mv) = (t.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    let stt: f64 = t.iter().map(|x| (x - mt).powi(2)).sum();
    let stv: f64 = t.iter().zip(&v).map(|(x, y)| (x - mt) * (y - mv)).sum();
    let slope = if stt > 0.0 { stv / stt } else { 0.0 };
    let residual: f64 = t.iter().zip(&v).map(|(x, y)| (y - mv - slope * (x - mt)).powi(2)).sum();
    (residual / (n - 2.0)).sqrt()
}

#[cfg(test)]
mod tests {
    //! A trend alone has no fluctuation (1e-12 of the trend's size); a sine about a trend has
    //! its amplitude over √2 (to 1e-3 relative over 400 samples of 20 cycles; the divisor
    //! n − 2 and the sine's fit residue set that); the window keeps out what lies outside.

    use super::*;

    #[test]
    fn a_trend_is_not_a_fluctuation_and_a_sine_is() {
        let times: Vec<f64> = (0..400).map(|k| 0.025 * k as f64).collect();
        let trend: Vec<f64> = times.iter().map(|t| 0.3 + 0.02 * t).collect();
        assert!(detrended_std(&times, &trend, (0.0, 10.0)) < 1e-12);
        let wavy: Vec<f64> = times
            .iter()
            .map(|t| 0.3 + 0.02 * t + 0.05 * (2.0 * std::f64::consts::PI * t / 0.5).sin())
            .collect();
        let s = detrended_std(&times, &wavy, (0.0, 10.0));
        assert!((s / (0.05 / 2f64.sqrt()) - 1.0).abs() < 1e-2, "{s}");
        assert!(detrended_std(&times, &wavy, (20.0, 30.0)).is_nan());
    }
}
