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

/// The Shields number of a mobile plane bed whose roughness is Wilson's (1989, "Mobile-bed
/// friction at high shear stress", J. Hydraul. Eng. 115(6)) k_s = 5 θ d: the fixed point of
/// θ = ½ f_w(k_s) U_max²/((s − 1) g d) with [`tanaka_thu`]'s f_w, for free-stream amplitude
/// `u_max` (m/s), period `period` (s), grain diameter `d` (m), specific gravity `s` and
/// gravity `g` (m/s²). Sheet flow roughens the bed as it thickens; this is the reference a
/// two-way run's bed shear is set against (docs/physics.md, "Bed shear of a two-way run").
/// The iteration starts from the fixed bed's k_s = d and contracts (f_w grows as k_s^~0.2).
pub fn wilson_mobile_bed_shields(u_max: f64, period: f64, d: f64, s: f64, g: f64) -> f64 {
    let shields_of = |k_s: f64| 0.5 * tanaka_thu(u_max, period, k_s) * u_max * u_max / ((s - 1.0) * g * d);
    let mut theta = shields_of(d);
    for _ in 0..200 {
        let next = shields_of(5.0 * theta * d);
        if (next - theta).abs() <= 1e-14 * theta {
            return next;
        }
        theta = next;
    }
    theta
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

    /// Wilson's mobile bed on the paper's flow (d_m = 10.2 mm, s = 1.318) is the fixed point to
    /// round-off, and lies near the hand iteration's Ψ ≈ 0.32 (five steps from k_s = d_m,
    /// to 0.01); it is rougher than the fixed bed (5Ψ > 1), so its Ψ is the larger.
    #[test]
    fn wilsons_mobile_bed_is_the_fixed_point_of_its_own_roughness() {
        let (u, t, d, s, g) = (0.85, 5.0, 10.2e-3, 1.318, 9.81);
        let theta = wilson_mobile_bed_shields(u, t, d, s, g);
        let again = 0.5 * tanaka_thu(u, t, 5.0 * theta * d) * u * u / ((s - 1.0) * g * d);
        assert!((again / theta - 1.0).abs() < 1e-12, "{theta} against {again}");
        assert!((theta - 0.32).abs() < 0.01, "{theta}");
        let fixed = 0.5 * tanaka_thu(u, t, d) * u * u / ((s - 1.0) * g * d);
        assert!(theta > fixed, "{theta} against the fixed bed's {fixed}");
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
