//! The bed-load formulas the paper's calibration stands on (§3.2: E = 5.0e5 Pa was tuned "to
//! reproduce the sediment transport rate of uniform sediment, the diameter of which is the
//! mean diameter d_m", in a previous experiment in unidirectional flow; Fig. 13 compares each
//! class's oscillatory transport with Madsen & Grant). Each is a pure function of the Shields
//! number Ψ; docs/physics.md §7 gives the sources.
//!
//! Two dimensionless rates: Madsen & Grant's Φ = q/(w_s d) with the settling velocity w_s
//! (Fig. 13's), and the unidirectional formulas' Φ = q/√((s − 1) g d³).

/// Madsen & Grant (1976), the half-period mean rate in oscillatory flow: Φ = 12.5 Ψ³, with
/// Φ = q/(w_s d) and Ψ from the peak bed shear (the paper's Fig. 13).
pub fn madsen_grant(shields: f64) -> f64 {
    12.5 * shields.powi(3)
}

/// Meyer-Peter & Müller (1948), steady bed load: Φ = 8 (Ψ − 0.047)^{3/2} above the critical
/// 0.047, else 0; Φ = q/√((s − 1) g d³).
pub fn meyer_peter_muller(shields: f64) -> f64 {
    8.0 * (shields - 0.047).max(0.0).powf(1.5)
}

/// Einstein–Brown (Brown 1950), steady bed load at high shear: Φ = 40 Ψ³;
/// Φ = q/√((s − 1) g d³).
pub fn einstein_brown(shields: f64) -> f64 {
    40.0 * shields.powi(3)
}

/// Ashida & Michiue (1972), the steady bed-load formula of Japanese practice:
/// Φ = 17 Ψ^{3/2} (1 − Ψ_c/Ψ)(1 − √(Ψ_c/Ψ)) with Ψ_c = 0.05 for uniform sediment, 0 at or
/// below it; Φ = q/√((s − 1) g d³).
pub fn ashida_michiue(shields: f64) -> f64 {
    const CRITICAL: f64 = 0.05;
    if shields <= CRITICAL {
        return 0.0;
    }
    let r = CRITICAL / shields;
    17.0 * shields.powf(1.5) * (1.0 - r) * (1.0 - r.sqrt())
}

/// How far `value` lies from `reference` as a factor (≥ 1); infinite when either is not
/// positive.
pub fn factor_off(value: f64, reference: f64) -> f64 {
    if value > 0.0 && reference > 0.0 {
        (value / reference).ln().abs().exp()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    //! Each formula at Shields numbers where its value is known by hand (exact to 1e-12 of
    //! the value), and below its threshold.

    use super::*;

    #[test]
    fn the_formulas_at_known_shields_numbers() {
        assert!((madsen_grant(0.2) - 0.1).abs() < 1e-12);
        assert!((einstein_brown(0.5) - 5.0).abs() < 1e-12);
        assert!((meyer_peter_muller(0.047 + 0.25) - 8.0 * 0.125).abs() < 1e-12);
        assert_eq!(meyer_peter_muller(0.04), 0.0);
        let am = 17.0 * 0.2f64.powf(1.5) * 0.75 * 0.5;
        assert!((ashida_michiue(0.2) - am).abs() < 1e-12, "{}", ashida_michiue(0.2));
        assert_eq!(ashida_michiue(0.05), 0.0);
    }

    /// A factor is symmetric: twice and half the reference are both a factor of 2; nothing
    /// against something is infinitely far.
    #[test]
    fn a_factor_off_is_symmetric() {
        assert!((factor_off(2.0, 1.0) - 2.0).abs() < 1e-12);
        assert!((factor_off(0.5, 1.0) - 2.0).abs() < 1e-12);
        assert_eq!(factor_off(0.0, 1.0), f64::INFINITY);
    }
}
