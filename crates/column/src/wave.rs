//! The free stream's shape over one period: the paper's sine, the skewed wave of Abreu et al.
//! (2010) in its two parameters, the second-order Stokes wave, and a record (measured or
//! designed, [`Record`]). Each closed form is U∞(t) = U_w g(ωt) with ω = 2π/T, periodic, of
//! zero mean, and crossing zero upwards at t = 0; a record starts at rest. The column's
//! forcing is the shape's exact derivative dU∞/dt (docs/physics.md §5).

use crate::record::Record;
use std::f64::consts::PI;
use std::sync::Arc;

/// The free stream's shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Wave {
    /// U∞ = U_w sin ωt (the paper's, §2).
    Sine,
    /// Abreu et al. (2010, Coastal Engineering 57, eq. 7): U∞ = U_w f [sin θ + r sin φ/(1 + f)]
    /// / [1 − r cos(θ + φ)] with f = √(1 − r²), so that (U_max − U_min)/2 = U_w, shifted in
    /// phase (θ = ωt − asin(r sin φ/(1 + f))) to cross zero upwards at t = 0.
    Skewed {
        /// The non-linearity r, 0 ≤ r < 1 (0: the sine).
        r: f64,
        /// The phase φ, rad: −π/2 velocity-skewed (high crests, shallow troughs), 0
        /// acceleration-skewed (steep fronts).
        phi: f64,
    },
    /// Second-order Stokes: U∞ = U_w sin θ − U₂ cos 2θ, the crest U_w + U₂ at θ = π/2 and the
    /// trough −(U_w − U₂) at θ = 3π/2, with θ = ωt + θ₀ and sin θ₀ = (√(U_w² + 8U₂²) − U_w)/(4U₂)
    /// the phase of its zero up-crossing, so that U∞(0) = 0 like the other shapes.
    Stokes2 {
        /// The second harmonic's amplitude U₂, m/s (at most U_w/4, where the trough keeps one
        /// minimum).
        second: f64,
    },
    /// A record of U∞(t), its own amplitude and period (or length, run once): the amplitude
    /// and period handed to [`Wave::velocity`] are the record's and not read.
    Series(Arc<Record>),
}

impl Wave {
    /// U∞ at time `t` (s) of a wave of amplitude `u_w` (m/s) and period `period` (s), m/s.
    pub fn velocity(&self, u_w: f64, period: f64, t: f64) -> f64 {
        let wt = 2.0 * PI * t / period;
        match self {
            Wave::Sine => u_w * wt.sin(),
            &Wave::Skewed { r, phi } => {
                let (f, c) = skew_constants(r, phi);
                let theta = wt - c.asin();
                u_w * f * (theta.sin() + c) / (1.0 - r * (theta + phi).cos())
            }
            &Wave::Stokes2 { second } => {
                let theta = wt + stokes_start(u_w, second);
                u_w * theta.sin() - second * (2.0 * theta).cos()
            }
            Wave::Series(record) => record.velocity(t),
        }
    }

    /// dU∞/dt at time `t` (s) of a wave of amplitude `u_w` (m/s) and period `period` (s),
    /// m/s²: the exact derivative of [`Wave::velocity`].
    pub fn acceleration(&self, u_w: f64, period: f64, t: f64) -> f64 {
        let omega = 2.0 * PI / period;
        let wt = omega * t;
        match self {
            Wave::Sine => u_w * omega * wt.cos(),
            &Wave::Skewed { r, phi } => {
                let (f, c) = skew_constants(r, phi);
                let theta = wt - c.asin();
                let below = 1.0 - r * (theta + phi).cos();
                let above = theta.sin() + c;
                u_w * f * omega * (theta.cos() * below - above * r * (theta + phi).sin()) / (below * below)
            }
            &Wave::Stokes2 { second } => {
                let theta = wt + stokes_start(u_w, second);
                u_w * omega * theta.cos() + 2.0 * omega * second * (2.0 * theta).sin()
            }
            Wave::Series(record) => record.acceleration(t),
        }
    }
}

/// The Stokes wave's phase θ₀ at its zero up-crossing, rad: the root of
/// U_w sin θ₀ − U₂ cos 2θ₀ = 0 with 2U₂ sin²θ₀ + U_w sin θ₀ − U₂ = 0 (0 for U₂ = 0).
fn stokes_start(u_w: f64, second: f64) -> f64 {
    if second == 0.0 {
        return 0.0;
    }
    (((u_w * u_w + 8.0 * second * second).sqrt() - u_w) / (4.0 * second)).asin()
}

/// Abreu et al.'s f = √(1 − r²) and the offset r sin φ/(1 + f) of their eq. 7.
fn skew_constants(r: f64, phi: f64) -> (f64, f64) {
    let f = (1.0 - r * r).sqrt();
    (f, r * phi.sin() / (1.0 + f))
}

#[cfg(test)]
mod tests {
    //! Each shape's defining properties on a fine sampling of one period (4000 points): zero
    //! mean (1e-12 of U_w, the sum of a periodic function's samples), the zero up-crossing at
    //! t = 0 (1e-12), the amplitude (U_max − U_min)/2 (1e-6 of U_w: the sampling's reach of
    //! the extremes), and the acceleration against a central difference of the velocity
    //! (1e-6 of U_w ω: the difference's O(h²) error at h = T/10⁶).

    use super::*;

    const SAMPLES: usize = 4000;

    fn samples(wave: &Wave, f: impl Fn(&Wave, f64, f64, f64) -> f64) -> Vec<f64> {
        (0..SAMPLES)
            .map(|i| f(wave, 1.0, 5.0, 5.0 * i as f64 / SAMPLES as f64))
            .collect()
    }

    fn shapes() -> [Wave; 5] {
        [
            Wave::Sine,
            Wave::Skewed { r: 0.5, phi: -PI / 2.0 },
            Wave::Skewed { r: 0.5, phi: 0.0 },
            Wave::Skewed { r: 0.3, phi: -PI / 4.0 },
            Wave::Stokes2 { second: 0.2 },
        ]
    }

    #[test]
    fn every_shape_has_zero_mean_and_crosses_zero_upwards_at_the_start() {
        for wave in shapes() {
            let u = samples(&wave, Wave::velocity);
            let mean = u.iter().sum::<f64>() / SAMPLES as f64;
            assert!(mean.abs() < 1e-12, "{wave:?}: mean {mean}");
            assert!(u[0].abs() < 1e-12 && u[1] > 0.0, "{wave:?}: u(0) = {}", u[0]);
        }
    }

    #[test]
    fn a_skewed_wave_keeps_its_amplitude_and_skews_the_way_its_phase_says() {
        let extremes = |u: &[f64]| {
            let hi = u.iter().cloned().fold(f64::MIN, f64::max);
            let lo = u.iter().cloned().fold(f64::MAX, f64::min);
            (hi, lo)
        };
        for wave in [
            Wave::Skewed { r: 0.5, phi: -PI / 2.0 },
            Wave::Skewed { r: 0.5, phi: 0.0 },
        ] {
            let (hi, lo) = extremes(&samples(&wave, Wave::velocity));
            assert!(((hi - lo) / 2.0 - 1.0).abs() < 1e-6, "{wave:?}: {hi} {lo}");
        }
        let (crest, trough) = extremes(&samples(&Wave::Skewed { r: 0.5, phi: -PI / 2.0 }, Wave::velocity));
        assert!(crest > 1.3 * -trough, "velocity-skewed: crest {crest}, trough {trough}");
        let (crest, trough) = extremes(&samples(&Wave::Skewed { r: 0.5, phi: 0.0 }, Wave::velocity));
        assert!(
            (crest + trough).abs() < 1e-6,
            "acceleration-skewed keeps crest = trough"
        );
        let (front, back) = extremes(&samples(&Wave::Skewed { r: 0.5, phi: 0.0 }, Wave::acceleration));
        assert!(front > 1.3 * -back, "acceleration-skewed: {front} {back}");
        let sine = samples(&Wave::Sine, Wave::velocity);
        let flat = samples(&Wave::Skewed { r: 0.0, phi: -PI / 2.0 }, Wave::velocity);
        assert!(sine.iter().zip(&flat).all(|(a, b)| (a - b).abs() < 1e-15));
    }

    #[test]
    fn the_acceleration_is_the_velocitys_derivative() {
        let (period, h) = (5.0, 5.0e-6);
        let omega = 2.0 * PI / period;
        for wave in shapes() {
            for i in 0..200 {
                let t = period * i as f64 / 200.0;
                let difference = (wave.velocity(1.0, period, t + h) - wave.velocity(1.0, period, t - h)) / (2.0 * h);
                let exact = wave.acceleration(1.0, period, t);
                assert!(
                    (difference - exact).abs() < 1e-6 * omega,
                    "{wave:?} at t = {t}: {difference} {exact}"
                );
            }
        }
    }

    /// The crest U_w + U₂ and the trough −(U_w − U₂), a quarter period either side of the
    /// trough's, wherever the zero up-crossing put them.
    #[test]
    fn the_stokes_wave_has_its_crest_and_trough_where_stated() {
        let (wave, period) = (Wave::Stokes2 { second: 0.2 }, 4.0);
        let start = stokes_start(1.0, 0.2);
        let at = |theta: f64| wave.velocity(1.0, period, (theta - start) * period / (2.0 * PI));
        assert!((at(PI / 2.0) - 1.2).abs() < 1e-12);
        assert!((at(1.5 * PI) + 0.8).abs() < 1e-12);
    }
}
