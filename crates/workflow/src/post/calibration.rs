//! The report's calibration rows (§3.2): the flow's Shields number against Tanaka & Thu's
//! (§2), and a uniform bed's transport against the bed-load formulas ([`super::bed_load`]).

use super::bed_load::{ashida_michiue, einstein_brown, factor_off, madsen_grant, meyer_peter_muller};
use super::flow::{own_peak_shear, tanaka_thu};
use super::stats::pm;
use super::transport::Transport;
use super::verdict::{judged, Group, Observation, Runs, Test};

/// The flow's Shields number (§2: "Ψ = 0.27 in Shields number for mean diameter, in which
/// frictional coefficient is estimated following Tanaka and Thu"): each run's own, from its
/// peak bed shear for d_m, within `post.shields_tolerance` of Tanaka & Thu's estimate (an
/// oscillatory run with the built-in column's bed shear only).
pub(super) fn shields_against_tanaka_thu(runs: &Runs) -> Option<Observation> {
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
pub(super) fn uniform_transport_against_formulas(runs: &Runs, transport: &[Vec<Transport>]) -> Option<Observation> {
    let first = &runs.0[0];
    if first.names.len() != 1 {
        return None;
    }
    let stages: Vec<usize> = (0..2)
        .filter(|&k| transport.iter().any(|t| t[0].phi[k].is_finite()))
        .collect();
    if stages.is_empty() {
        return None;
    }
    let shields = runs.every(&|m| transport[m][0].shields);
    Some(if first.u_max > 0.0 {
        oscillatory_calibration(runs, transport, &stages, &shields)
    } else {
        unidirectional_calibration(runs, transport, &stages, &shields)
    })
}

/// The test that each member's factor off its formula (`off`) lies within
/// `post.calibration_factor` (`factor`).
fn within(factor: f64, off: Vec<f64>) -> Test {
    Test::mean(off.iter().map(|f| factor.ln() - f.ln()).collect())
}

/// The oscillatory calibration row: each of `stages`' Φ = q/(w_s d) over Madsen & Grant's at
/// each member's own Ψ (`shields`).
fn oscillatory_calibration(
    runs: &Runs,
    transport: &[Vec<Transport>],
    stages: &[usize],
    shields: &[f64],
) -> Observation {
    let factor = runs.0[0].case.post.calibration_factor;
    let ratio = |k: usize| runs.every(&|m| transport[m][0].phi[k] / madsen_grant(shields[m]));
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
fn unidirectional_calibration(
    runs: &Runs,
    transport: &[Vec<Transport>],
    stages: &[usize],
    shields: &[f64],
) -> Observation {
    let factor = runs.0[0].case.post.calibration_factor;
    let formulas: [(&str, Formula); 3] = [
        ("Meyer-Peter & Müller", meyer_peter_muller),
        ("Einstein–Brown", einstein_brown),
        ("Ashida & Michiue", ashida_michiue),
    ];
    let k = *stages.last().expect("a stage");
    let ratio = |f: Formula| runs.every(&|m| transport[m][0].phi_sqrt[k] / f(shields[m]));
    let nearest: Vec<f64> = runs.every(&|m| {
        formulas
            .iter()
            .map(|(_, f)| factor_off(transport[m][0].phi_sqrt[k], f(shields[m])))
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
