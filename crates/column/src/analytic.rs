//! The closed-form solutions and correlations the column is verified against, one copy each
//! for the tests, `sheetflow validate fluid`, `run`'s reference and `post`'s Shields number.

use std::f64::consts::PI;

/// Stokes' second problem (an oscillating free stream over a smooth wall, laminar):
/// u(y, t) = U_max [sin ωt − e^(−y/δ) sin(ωt − y/δ)], δ = √(2ν/ω), ω = 2π/T; y in m above the
/// wall, t in s (Schlichting, Boundary-Layer Theory, ch. 5).
pub fn stokes_second_problem(u_max: f64, period: f64, nu: f64) -> impl Fn(f64, f64) -> f64 + Copy {
    let omega = 2.0 * PI / period;
    let delta = stokes_thickness(period, nu);
    move |y, t| u_max * ((omega * t).sin() - (-y / delta).exp() * (omega * t - y / delta).sin())
}

/// The Stokes layer's thickness δ = √(2ν/ω), m, for period `period` (s) and kinematic
/// viscosity `nu` (m²/s).
pub fn stokes_thickness(period: f64, nu: f64) -> f64 {
    (2.0 * nu / (2.0 * PI / period)).sqrt()
}

/// Stokes' wave friction factor f_w = 2√2 ν/(δ U_max) of the laminar layer.
pub fn stokes_friction_factor(u_max: f64, period: f64, nu: f64) -> f64 {
    2.0 * 2f64.sqrt() * nu / (stokes_thickness(period, nu) * u_max)
}

/// Tanaka & Thu's (1994) rough turbulent wave friction factor
/// f_w = exp(−7.53 + 8.07 (a_m/z₀)^−0.1), a_m = U_max T/2π, z₀ = k_s/30 (docs/physics.md §1),
/// for free-stream amplitude `u_max` (m/s), period `period` (s) and roughness `k_s` (m).
pub fn tanaka_thu(u_max: f64, period: f64, k_s: f64) -> f64 {
    let a_m = u_max * period / (2.0 * PI);
    (-7.53 + 8.07 * (a_m / (k_s / 30.0)).powf(-0.1)).exp()
}

/// Dean's (1978) friction velocity of a smooth channel, u_τ = U_m √(C_f/2) with
/// C_f = 0.073 Re_m^(−1/4), Re_m = U_m 2h/ν: bulk velocity `bulk` (m/s), the flow's Reynolds
/// number `re_m` on the full channel height.
pub fn dean_friction_velocity(bulk: f64, re_m: f64) -> f64 {
    bulk * (0.073 * re_m.powf(-0.25) / 2.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stokes' solution holds its boundary conditions (no slip at the wall, the free stream
    /// far above) and its friction factor is its own wall shear: ν ∂u/∂y at y = 0 has the
    /// amplitude √2 ν U_max/δ, so f_w = 2 τ/(ρ U_max²) = 2√2 ν/(δ U_max).
    #[test]
    fn stokes_meets_its_walls_and_its_friction_factor_is_its_shear() {
        let (u, t, nu) = (0.5, 4.0, 1e-6);
        let stokes = stokes_second_problem(u, t, nu);
        let delta = stokes_thickness(t, nu);
        for time in [0.3, 1.1, 2.9] {
            assert!(stokes(0.0, time).abs() < 1e-15);
            let free = u * (2.0 * PI * time / t).sin();
            assert!((stokes(40.0 * delta, time) - free).abs() < 1e-15);
        }
        let h = 1e-4 * delta;
        let peak = (0..400)
            .map(|i| {
                let time = t * i as f64 / 400.0;
                nu * (stokes(h, time) - stokes(0.0, time)) / h
            })
            .fold(0.0f64, |m, s| m.max(s.abs()));
        assert!((2.0 * peak / (u * u) / stokes_friction_factor(u, t, nu) - 1.0).abs() < 1e-3);
    }

    /// The paper's flow (U_max 0.85 m/s, T 5 s, k_s = d_m = 10.2 mm) gives Tanaka & Thu's
    /// f_w ≈ 0.023 (docs/physics.md §1); Dean's C_f at Re_m = 10⁴ is 0.0073.
    #[test]
    fn correlations_give_their_published_values() {
        assert!((tanaka_thu(0.85, 5.0, 10.2e-3) - 0.0234).abs() < 5e-4);
        let u_tau = dean_friction_velocity(1.0, 1e4);
        assert!((2.0 * u_tau * u_tau - 0.0073).abs() < 1e-12);
    }
}
