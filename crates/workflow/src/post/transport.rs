//! Fig. 13: each class's half-period mean transport rate against its Shields number, with
//! Madsen & Grant's Φ = 12.5 Ψ³: the measure, its table and chart, and the report's rows on
//! it (the rate shifts to the large class between the stages and slants upward with Ψ_k).

use super::bed_load;
use super::flow::{own_peak_shear, tanaka_thu};
use super::load::{Run, STAGES};
use super::stats::{measured, minus, per_class, pm};
use super::verdict::{judged, Group, Observation, Runs, Test};
use crate::charts::{self, Panel, Series, Style};
use crate::table::Csv;
use anyhow::{Context, Result};
use std::path::Path;

/// Fig. 13: half-period mean transport rate of each class against its Shields number, each
/// member's points, with Madsen & Grant's Φ = 12.5 Ψ³. Returns each member's rates.
pub(super) fn transport_rates(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Vec<Transport>>> {
    let mut result = Vec::new();
    let mut rates = Vec::new();
    for r in runs {
        let (per_class, rows) = member_rates(r)?;
        result.push(per_class);
        rates.extend(rows);
    }
    transport_table(&rates).write(&out.join("fig13_transport.csv"))?;
    draw_transport(runs.len(), &rates, &out.join("fig13_transport.png"))?;
    files.extend(["fig13_transport.csv".into(), "fig13_transport.png".into()]);
    Ok(result)
}

/// One class's transport in a stage.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Transport {
    /// Half-period mean |q|, m²/s, per stage (NaN where the stage was not reached).
    pub(super) q: [f64; 2],
    /// The same as Madsen & Grant's Φ = q/(w_s d), per stage.
    pub(super) phi: [f64; 2],
    /// The same as the unidirectional formulas' Φ = q/√((s − 1) g d³), per stage.
    pub(super) phi_sqrt: [f64; 2],
    /// The class's Shields number the rates are held against ([`class_shields`]).
    pub(super) shields: f64,
}

/// One class's half-period mean transport rate in one stage of one member: q (m²/s) over
/// `halves` half periods, as Φ = q/(w_s d) and q/√((s − 1) g d³), against the class's
/// Shields number and where that came from.
struct Rate<'a> {
    member: &'a str,
    class: &'a str,
    stage: usize,
    halves: usize,
    q: f64,
    phi: f64,
    phi_sqrt: f64,
    shields: f64,
    from: &'static str,
}

/// Fig. 13's measure: the half-period mean transport rate, m²/s, from the rates `q` (m²/s)
/// at the series' times `times` (s) of a flow of period `period` (s). Each half period's
/// rows give the half's signed mean (a row at a half's end belongs to the half it ends);
/// the result is the mean of those means' magnitudes, with the number of half periods that
/// had rows. None without rows.
fn half_period_mean_rate(times: &[f64], q: &[f64], period: f64) -> Option<(f64, usize)> {
    let half = 0.5 * period;
    let mut sums: Vec<(i64, f64, usize)> = Vec::new();
    for (&t, &v) in times.iter().zip(q) {
        let k = ((t / half) * (1.0 - 1e-12)).floor() as i64;
        match sums.last_mut() {
            Some(last) if last.0 == k => {
                last.1 += v;
                last.2 += 1;
            }
            _ => sums.push((k, v, 1)),
        }
    }
    let means: Vec<f64> = sums.iter().map(|&(_, s, n)| (s / n as f64).abs()).collect();
    (!means.is_empty()).then(|| (means.iter().sum::<f64>() / means.len() as f64, means.len()))
}

/// The run's Shields number of class `c`: from its own peak bed shear where series.csv has
/// it, else from Tanaka & Thu's f_w; with which it is.
fn class_shields(r: &Run, c: usize) -> (f64, &'static str) {
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let d = r.diameters[c];
    match own_peak_shear(r, (0.0, f64::INFINITY)) {
        Some((tau, _)) => (
            tau / ((s - 1.0) * g * r.case.fluid.density * d),
            "the run's own peak bed shear",
        ),
        None => {
            let fw = tanaka_thu(r);
            (0.5 * fw * r.u_max * r.u_max / ((s - 1.0) * g * d), "Tanaka & Thu's f_w")
        }
    }
}

/// Member `r`'s transport per class and stage ([`half_period_mean_rate`] of series.csv's
/// rates): its [`Transport`] per class and a [`Rate`] per class and stage reached.
fn member_rates(r: &Run) -> Result<(Vec<Transport>, Vec<Rate<'_>>)> {
    let t_col = r.column("time_s").context("series.csv has no time column")?;
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let cd = r.case.fluid.drag_coefficient;
    let mut per_class = Vec::new();
    let mut rates = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        let col = r
            .column(&format!("transport_{name}_m2_s"))
            .context("series.csv has no transport column")?;
        let d = r.diameters[c];
        let (shields, from) = class_shields(r, c);
        let ws = (4.0 * (s - 1.0) * g * d / (3.0 * cd)).sqrt();
        let mut t = Transport {
            q: [f64::NAN; 2],
            phi: [f64::NAN; 2],
            phi_sqrt: [f64::NAN; 2],
            shields,
        };
        for stage in 0..2 {
            let (times, values): (Vec<f64>, Vec<f64>) = r
                .series
                .iter()
                .filter(|row| row[t_col] > 0.0 && r.stage(row[t_col]) == stage)
                .map(|row| (row[t_col], row[col]))
                .unzip();
            let Some((q, halves)) = half_period_mean_rate(&times, &values, r.period) else {
                continue;
            };
            t.q[stage] = q;
            t.phi[stage] = q / (ws * d);
            t.phi_sqrt[stage] = q / ((s - 1.0) * g * d.powi(3)).sqrt();
            rates.push(Rate {
                member: &r.label,
                class: name,
                stage,
                halves,
                q,
                phi: q / (ws * d),
                phi_sqrt: q / ((s - 1.0) * g * d.powi(3)).sqrt(),
                shields,
                from,
            });
        }
        per_class.push(t);
    }
    Ok((per_class, rates))
}

/// Fig. 13's table: a row per [`Rate`].
fn transport_table(rates: &[Rate]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "class",
        "stage",
        "half_periods",
        "q_m2_s",
        "phi_ws",
        "phi_sqrt",
        "shields",
        "shields_from",
    ]);
    for r in rates {
        csv.row([
            r.member.to_string(),
            r.class.to_string(),
            r.stage.to_string(),
            r.halves.to_string(),
            format!("{:.6e}", r.q),
            format!("{:.6e}", r.phi),
            format!("{:.6e}", r.phi_sqrt),
            format!("{:.4}", r.shields),
            r.from.to_string(),
        ]);
    }
    csv
}

/// Fig. 13's chart at `png`: Φ against Ψ per stage, one point per member, class and stage,
/// with Madsen & Grant's Φ = 12.5 Ψ³ over the points' range.
fn draw_transport(members: usize, rates: &[Rate], png: &Path) -> Result<()> {
    let points: Vec<(usize, (f64, f64))> = rates.iter().map(|r| (r.stage, (r.shields, r.phi.max(1e-9)))).collect();
    let mut series: Vec<Series> = (0..2)
        .map(|stage| {
            Series::new(
                STAGES[stage],
                points.iter().filter(|p| p.0 == stage).map(|p| p.1).collect(),
                Style::Points,
                stage,
            )
        })
        .collect();
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), p| (l.min(p.1 .0), h.max(p.1 .0)));
    if lo.is_finite() {
        series.push(Series::new(
            "Madsen & Grant Φ = 12.5 Ψ³",
            (0..=20)
                .map(|i| {
                    let psi = lo * 0.8 * (hi * 1.25 / (lo * 0.8)).powf(i as f64 / 20.0);
                    (psi, 12.5 * psi.powi(3))
                })
                .collect(),
            Style::Line,
            3,
        ));
    }
    charts::draw(
        png,
        &[Panel {
            title: format!(
                "Fig. 13: half-period mean transport rate per class and stage ({} run(s), one point each)",
                members
            ),
            x_label: "Shields number Ψ_k of the class".into(),
            y_label: "Φ = q / (w_s d_k)".into(),
            series,
            log_x: true,
            log_y: true,
        }],
        1,
        (800, 600),
    )
}

/// Fig. 13: the small class's transport rate falls from the developing to the fully
/// developed stage, the large class's rises (runs into the fully developed stage only).
pub(super) fn transport_shifts_to_the_large(runs: &Runs, transport: &[Vec<Transport>]) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let (names, small, large) = runs.classes();
    let q = |c: usize, stage: usize| runs.every(&|m| transport[m][c].q[stage]);
    let fall = minus(&q(small, 0), &q(small, 1));
    let rise = minus(&q(large, 1), &q(large, 0));
    Some(judged(
        Group::Claims,
        "The small class's transport rate falls from the developing to the fully developed stage, the large class's rises",
        format!(
            "half-period mean q, stage 1 less stage 2: {} {} m²/s; stage 2 less stage 1: {} {} m²/s",
            names[small],
            pm(&fall.iter().map(|v| v * 1e6).collect::<Vec<_>>(), " × 10⁻⁶"),
            names[large],
            pm(&rise.iter().map(|v| v * 1e6).collect::<Vec<_>>(), " × 10⁻⁶")
        ),
        &[Test::mean(fall), Test::mean(rise)],
        "fig13_transport.png",
    ))
}

/// Fig. 13, developing stage: "the trend of the upward slant to the right found in the
/// experiment is well reproduced by the numerical simulation": Φ rises with the class's
/// Shields number Ψ_k, which is largest for the small class: ln Φ_small − ln Φ_middle and
/// ln Φ_middle − ln Φ_large both positive (each class's factor against Madsen & Grant shown).
pub(super) fn transport_slants_upward(runs: &Runs, transport: &[Vec<Transport>]) -> Option<Observation> {
    let (names, _, _) = runs.classes();
    let phi = |c: usize| runs.every(&|m| transport[m][c].phi[0]);
    let step = |a: usize, b: usize| -> Vec<f64> { phi(a).iter().zip(phi(b)).map(|(x, y)| x.ln() - y.ln()).collect() };
    if !measured(&phi(0)) {
        return None;
    }
    let tests: Vec<Test> = (1..names.len()).map(|c| Test::mean(step(c - 1, c))).collect();
    let against = |c: usize| {
        runs.every(&|m| {
            let t = &transport[m][c];
            t.phi[0] / bed_load::madsen_grant(t.shields)
        })
    };
    Some(judged(
        Group::Claims,
        "Fig. 13, developing stage: the transport rate slants upward to the right (Φ rises with Ψ_k across the classes)",
        format!(
            "developing stage, Φ = q/(w_s d): {}; Ψ_k {}; Φ over Madsen & Grant's 12.5 Ψ_k³: {}",
            per_class(names, phi, ""),
            per_class(names, |c| runs.every(&|m| transport[m][c].shields), ""),
            per_class(names, against, "")
        ),
        &tests,
        "fig13_transport.png",
    ))
}

#[cfg(test)]
mod tests {
    //! Fig. 13's half-period mean rate of a sampled sine: 2/π to 3e-3, the error of the
    //! right-endpoint rule at 20 samples a half period.

    use super::*;
    use std::f64::consts::PI;

    /// Regression: Fig. 13 averaged |q| row by row and counted half periods as if the series
    /// were written every T/100. A rate sin(ωt) + 0.5 sampled every T/40 over two periods
    /// has half-period means 2/π ± 0.5 (to 3e-3: 20 samples a half period, right-endpoint
    /// rule, give 0.2 % less than 2/π), so its half-period mean
    /// magnitude is 2/π, from 4 half periods; its row-by-row mean |q| is 13 % larger.
    #[test]
    fn transport_is_the_mean_of_the_half_periods_signed_means() {
        let period = 5.0;
        let times: Vec<f64> = (1..=80).map(|i| i as f64 * period / 40.0).collect();
        let q: Vec<f64> = times.iter().map(|t| (2.0 * PI * t / period).sin() + 0.5).collect();
        let (mean, halves) = half_period_mean_rate(&times, &q, period).unwrap();
        assert_eq!(halves, 4);
        assert!((mean - 2.0 / PI).abs() < 3e-3 * 2.0 / PI, "{mean}");
        let row_by_row = q.iter().map(|v| v.abs()).sum::<f64>() / q.len() as f64;
        assert!(row_by_row > 1.05 * mean, "{row_by_row} {mean}");
        assert_eq!(half_period_mean_rate(&[], &[], period), None);
    }
}
