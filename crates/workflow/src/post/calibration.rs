//! The formulas the paper's calibration stands on (§3.2: E = 5.0e5 Pa was tuned "to reproduce
//! the sediment transport rate of uniform sediment, the diameter of which is the mean
//! diameter d_m", in a previous experiment in unidirectional flow; Fig. 13 compares each
//! class's oscillatory transport with Madsen & Grant). Each is a pure function of the Shields
//! number Ψ; docs/physics.md §7 gives the sources.
//!
//! Two dimensionless rates: Madsen & Grant's Φ = q/(w_s d) with the settling velocity w_s
//! (Fig. 13's), and the unidirectional formulas' Φ = q/√((s − 1) g d³).
//!
//! The report's calibration rows live here too: the flow's Shields number against Tanaka &
//! Thu's (§2), and a uniform bed's transport against these formulas (§3.2).

use super::flow::{own_peak_shear, tanaka_thu};
use super::observe::{judged, Evidence, Group, Observation, Runs, Test};
use super::stats::pm;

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

/// The flow's Shields number (§2: "Ψ = 0.27 in Shields number for mean diameter, in which
/// frictional coefficient is estimated following Tanaka and Thu"): each run's own, from its
/// peak bed shear for d_m, within `post.shields_tolerance` of Tanaka & Thu's estimate (an
/// oscillatory run with the built-in column's bed shear only).
pub(super) fn shields_against_tanaka_thu(runs: &Runs, _: &Evidence) -> Option<Observation> {
    let first = &runs.0[0];
    if first.u_max <= 0.0 {
        return None;
    }
    let own: Vec<f64> = runs.every(&|m| {
        let r = &runs.0[m];
        let s = r.case.grains.density / r.case.fluid.density;
        own_peak_shear(r, (0.0, f64::INFINITY)).map_or(f64::NAN, |(tau, _)| {
            tau / ((s - 1.0) * r.case.domain.gravity * r.case.fluid.density * r.dm)
        })
    });
    if own.iter().all(|v| !v.is_finite()) {
        return None;
    }
    let s = first.case.grains.density / first.case.fluid.density;
    let estimate =
        0.5 * tanaka_thu(first) * first.u_max * first.u_max / ((s - 1.0) * first.case.domain.gravity * first.dm);
    let tolerance = first.case.post.shields_tolerance;
    Some(judged(
        Group::Calibration,
        "The flow's Shields number for d_m is the paper's, Ψ = 0.27 with Tanaka & Thu's f_w (§2)",
        format!(
            "the runs' own Ψ from their peak bed shear {} against Tanaka & Thu's {estimate:.3} (within {:.0} %)",
            pm(&own, ""),
            100.0 * tolerance
        ),
        &[Test::mean(
            own.iter().map(|v| tolerance - (v / estimate - 1.0).abs()).collect(),
        )],
        "fig13_transport.csv",
    ))
}

/// A transport formula: Φ of the Shields number.
type Formula = fn(f64) -> f64;

/// §3.2's calibration on a bed of one class (cases/uniform-dm.toml): E was tuned "to
/// reproduce the sediment transport rate of uniform sediment, the diameter of which is the
/// mean diameter d_m". In oscillatory flow, each stage's half-period Φ = q/(w_s d) against
/// Madsen & Grant's 12.5 Ψ³ at the run's own Ψ; in a steady flow, Φ = q/√((s − 1) g d³)
/// against Meyer-Peter & Müller, Einstein–Brown and Ashida & Michiue. Each within
/// `post.calibration_factor` (the unidirectional one: of the nearest formula).
pub(super) fn uniform_transport_against_formulas(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let first = &runs.0[0];
    if first.names.len() != 1 {
        return None;
    }
    let stages: Vec<usize> = (0..2)
        .filter(|&k| e.transport.iter().any(|t| t[0].phi[k].is_finite()))
        .collect();
    if stages.is_empty() {
        return None;
    }
    let shields = runs.every(&|m| e.transport[m][0].shields);
    Some(if first.u_max > 0.0 {
        oscillatory_calibration(runs, e, &stages, &shields)
    } else {
        unidirectional_calibration(runs, e, &stages, &shields)
    })
}

/// The test that each member's factor off its formula (`off`) lies within
/// `post.calibration_factor` (`factor`).
fn within(factor: f64, off: Vec<f64>) -> Test {
    Test::mean(off.iter().map(|f| factor.ln() - f.ln()).collect())
}

/// The oscillatory calibration row: each of `stages`' Φ = q/(w_s d) over Madsen & Grant's at
/// each member's own Ψ (`shields`).
fn oscillatory_calibration(runs: &Runs, e: &Evidence, stages: &[usize], shields: &[f64]) -> Observation {
    let factor = runs.0[0].case.post.calibration_factor;
    let ratio = |k: usize| runs.every(&|m| e.transport[m][0].phi[k] / madsen_grant(shields[m]));
    let shown = stages
        .iter()
        .map(|&k| {
            format!(
                "{} stage Φ/(12.5 Ψ³) {}",
                ["developing", "developed"][k],
                pm(&ratio(k), "")
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let tests: Vec<Test> = stages
        .iter()
        .map(|&k| within(factor, ratio(k).iter().map(|&r| factor_off(r, 1.0)).collect()))
        .collect();
    judged(
        Group::Calibration,
        "Uniform d_m grains carry Madsen & Grant's oscillatory rate Φ = 12.5 Ψ³ (E tuned to it, §3.2; Fig. 13)",
        format!(
            "at the runs' own Ψ {}: {shown} (within a factor {factor})",
            pm(shields, "")
        ),
        &tests,
        "fig13_transport.png",
    )
}

/// The steady-flow calibration row: the last of `stages`' Φ = q/√((s − 1) g d³) over each
/// unidirectional formula at each member's own Ψ (`shields`), judged on the nearest.
fn unidirectional_calibration(runs: &Runs, e: &Evidence, stages: &[usize], shields: &[f64]) -> Observation {
    let factor = runs.0[0].case.post.calibration_factor;
    let formulas: [(&str, Formula); 3] = [
        ("Meyer-Peter & Müller", meyer_peter_muller),
        ("Einstein–Brown", einstein_brown),
        ("Ashida & Michiue", ashida_michiue),
    ];
    let k = *stages.last().expect("a stage");
    let ratio = |f: Formula| runs.every(&|m| e.transport[m][0].phi_sqrt[k] / f(shields[m]));
    let nearest: Vec<f64> = runs.every(&|m| {
        formulas
            .iter()
            .map(|(_, f)| factor_off(e.transport[m][0].phi_sqrt[k], f(shields[m])))
            .fold(f64::INFINITY, f64::min)
    });
    judged(
        Group::Calibration,
        "Uniform d_m grains carry the unidirectional bed-load rate the paper's tuning used (§3.2)",
        format!(
            "at the runs' own Ψ {}, Φ = q/√((s − 1) g d³) over {} (within a factor {factor} of the nearest)",
            pm(shields, ""),
            formulas
                .iter()
                .map(|(name, f)| format!("{name} {}", pm(&ratio(*f), "")))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        &[within(factor, nearest)],
        "fig13_transport.csv",
    )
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
