//! The runs' own flow: the peak bed shear of series.csv, Tanaka & Thu's friction factor, the
//! fluid's speed at the crests of fluid.csv, and the report's sentences on them, stage by
//! stage (docs/physics.md §1, §7).

use super::load::Run;
use super::stats::pm;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Tanaka & Thu's (1994) rough-bed friction factor for k_s = d_m (docs/physics.md §1).
pub(super) fn tanaka_thu(r: &Run) -> f64 {
    column::analytic::tanaka_thu(r.u_max, r.period, r.dm)
}

/// The run's own peak bed shear, Pa: the largest |τ_b| of each half period of `period` (s)
/// among the series' rows (times `times`, s; shear `tau`, Pa), averaged over the half
/// periods, with their number. Only half periods the rows cover from start to end count
/// (the first row within a twentieth of a half period of its start, the last of its end), so
/// that a run's cut-off half does not lower the mean. Only rows within the time window
/// `(from, to)` (s) count, so that a half period reaching outside it is not whole. None
/// without such a half period.
fn peak_bed_shear(times: &[f64], tau: &[f64], period: f64, (from, to): (f64, f64)) -> Option<(f64, usize)> {
    let half = 0.5 * period;
    let mut halves: Vec<(i64, f64, f64, f64)> = Vec::new();
    for (&t, &v) in times.iter().zip(tau).filter(|(&t, _)| t >= from && t <= to) {
        let k = ((t / half) * (1.0 - 1e-12)).floor() as i64;
        match halves.last_mut() {
            Some(h) if h.0 == k => {
                h.1 = h.1.max(v.abs());
                h.3 = t;
            }
            _ => halves.push((k, v.abs(), t, t)),
        }
    }
    let whole: Vec<f64> = halves
        .iter()
        .filter(|&&(k, _, first, last)| {
            first - k as f64 * half <= 0.05 * half && (k + 1) as f64 * half - last <= 0.05 * half
        })
        .map(|h| h.1)
        .collect();
    (!whole.is_empty()).then(|| (whole.iter().sum::<f64>() / whole.len() as f64, whole.len()))
}

/// The run's peak bed shear from series.csv ([`peak_bed_shear`]).
pub(super) fn own_peak_shear(r: &Run, window: (f64, f64)) -> Option<(f64, usize)> {
    let (t, b) = (r.column("time_s")?, r.column("bed_shear_Pa")?);
    let (times, tau): (Vec<f64>, Vec<f64>) = r.series.iter().map(|row| (row[t], row[b])).unzip();
    if tau.iter().all(|v| v.is_nan()) {
        return None;
    }
    peak_bed_shear(&times, &tau, r.period, window)
}

/// The fluid's speed |u| (m/s) at elevation `y` (m) over the outputs within the time window
/// `(from, to)` (s) at the crests of the free stream (|sin 2πt/T| > 0.99 for period
/// `period`, s), averaged over them: `profiles` holds each output's time (s) and cells
/// (elevation m, u m/s), linear between cell centres. None without a crest output or where
/// `y` lies outside the cells.
fn crest_speed(profiles: &[(f64, Vec<(f64, f64)>)], y: f64, period: f64, (from, to): (f64, f64)) -> Option<f64> {
    let speeds: Vec<f64> = profiles
        .iter()
        .filter(|(t, _)| *t >= from && *t <= to && (2.0 * PI * t / period).sin().abs() > 0.99)
        .filter_map(|(_, cells)| {
            let j = cells.windows(2).position(|w| w[0].0 <= y && y <= w[1].0)?;
            let ((y0, u0), (y1, u1)) = (cells[j], cells[j + 1]);
            Some((u0 + (y - y0) / (y1 - y0) * (u1 - u0)).abs())
        })
        .collect();
    (!speeds.is_empty()).then(|| speeds.iter().sum::<f64>() / speeds.len() as f64)
}

/// The stages the report's flow figures are given for, with their time windows (s): the
/// developing stage (t/T 0–1, docs/physics.md §7), and the fully developed stage (t/T ≥ 1)
/// when every run holds a whole half period of it. A two-way column starts from still,
/// nearly laminar fluid and develops its turbulence over the first period, so the two
/// stages differ.
fn flow_stages(runs: &[Run]) -> Vec<(&'static str, (f64, f64))> {
    let period = runs[0].period;
    let developed = runs.iter().all(|r| {
        let last = r.column("time_s").zip(r.series.last()).map(|(t, row)| row[t]);
        last.is_some_and(|t| t >= 1.5 * period * (1.0 - 1e-9))
    });
    let mut stages = vec![("the developing stage, t/T 0–1", (0.0, period * (1.0 + 1e-9)))];
    if developed {
        stages.push((
            "the fully developed stage, t/T ≥ 1",
            (period * (1.0 - 1e-9), f64::INFINITY),
        ));
    }
    stages
}

/// The report's sentences on the runs' own flow, stage by stage: the peak bed shear (with
/// its f_w and Ψ) and the fluid's speed d_m above the initial surface at the crests.
pub(super) fn flow_figures(runs: &[Run]) -> String {
    let r = &runs[0];
    let s = r.case.grains.density / r.case.fluid.density;
    let rho = r.case.fluid.density;
    let mut text = String::new();
    for (stage, window) in flow_stages(runs) {
        let own: Vec<(f64, usize)> = runs.iter().filter_map(|r| own_peak_shear(r, window)).collect();
        if !own.is_empty() {
            let tau: Vec<f64> = own.iter().map(|o| o.0).collect();
            let f: Vec<f64> = tau.iter().map(|t| 2.0 * t / (rho * r.u_max * r.u_max)).collect();
            let psi: Vec<f64> = tau
                .iter()
                .map(|t| t / ((s - 1.0) * rho * r.case.domain.gravity * r.dm))
                .collect();
            let _ = write!(
                text,
                " From the runs' own bed shear (the built-in column's, series.csv; {} run(s), {} half periods each, in \
                 {stage}): peak |τ_b| {} Pa, so f_w = 2 τ_b/(ρ U_max²) = {} and Ψ = {}.",
                own.len(),
                own[0].1,
                pm(&tau, ""),
                pm(&f, ""),
                pm(&psi, "")
            );
        }
        let crest: Vec<f64> = runs
            .iter()
            .filter_map(|r| crest_speed(&r.fluid, r.surface + r.dm, r.period, window))
            .collect();
        if !crest.is_empty() {
            let _ = write!(
                text,
                " The fluid's speed d_m above the initial surface at the crests of the free stream (|sin ωt| > 0.99, \
                 fluid.csv, in {stage}): {} m/s over {} run(s), against U_max = {} m/s.",
                pm(&crest, ""),
                crest.len(),
                r.u_max
            );
        }
    }
    if r.case.coupling.mode == crate::case::CouplingMode::TwoWay {
        let g = r.case.domain.gravity;
        let theta = column::analytic::wilson_mobile_bed_shields(r.u_max, r.period, r.dm, s, g);
        let fixed = 0.5 * tanaka_thu(r) * r.u_max * r.u_max / ((s - 1.0) * g * r.dm);
        let tau = |psi: f64| psi * (s - 1.0) * rho * g * r.dm;
        let _ = write!(
            text,
            " A bed in sheet flow is rougher than its resting grains: Wilson's (1989) mobile-bed roughness k_s = 5Ψ d_m \
             in Tanaka & Thu's f_w gives Ψ = {theta:.3} (τ_b = {:.2} Pa), against Ψ = {fixed:.3} (τ_b = {:.2} Pa) for \
             the fixed bed's k_s = d_m of the one-way wall (docs/physics.md, \"Bed shear of a two-way run\").",
            tau(theta),
            tau(fixed)
        );
    }
    text
}

#[cfg(test)]
mod tests {
    //! The run's own peak bed shear and crest speed on sampled sines whose answer is known: the
    //! peak to the sampling's 1e-3, the crest speed, interpolated linearly, to 1e-12.

    use super::*;

    /// The peak bed shear of a shear 2 |sin(ωt + 0.3)| Pa sampled every T/200 over two and a
    /// quarter periods is 2 Pa (to the sampling's 1e-3) over the 4 whole half periods; the
    /// cut-off last quarter is left out; five times that shear before t = T counts in the
    /// window (0, T) alone, from t = T two half periods of 2 Pa do.
    #[test]
    fn peak_bed_shear_averages_the_whole_half_periods() {
        let period = 5.0;
        let times: Vec<f64> = (1..=450).map(|i| i as f64 * period / 200.0).collect();
        let tau: Vec<f64> = times
            .iter()
            .map(|t| 2.0 * (2.0 * PI * t / period + 0.3).sin())
            .collect();
        let (peak, halves) = peak_bed_shear(&times, &tau, period, (0.0, f64::INFINITY)).unwrap();
        assert_eq!(halves, 4);
        assert!((peak / 2.0 - 1.0).abs() < 1e-3, "{peak}");
        assert_eq!(
            peak_bed_shear(&times[..50], &tau[..50], period, (0.0, f64::INFINITY)),
            None
        );
        let scaled: Vec<f64> = times
            .iter()
            .zip(&tau)
            .map(|(t, v)| if *t < period { 5.0 * v } else { *v })
            .collect();
        let (peak, halves) = peak_bed_shear(&times, &scaled, period, (period, f64::INFINITY)).unwrap();
        assert_eq!(halves, 2);
        assert!((peak / 2.0 - 1.0).abs() < 1e-3, "{peak}");
        let (peak, halves) = peak_bed_shear(&times, &scaled, period, (0.0, period)).unwrap();
        assert_eq!(halves, 2);
        assert!((peak / 10.0 - 1.0).abs() < 1e-3, "{peak}");
    }

    /// The crest speed interpolates between cells and keeps only the outputs at the crests:
    /// at t = T/4 and 3T/4 the profile u = ±(10 y) read at y = 0.015 m gives 0.15 m/s, the
    /// output at t = T/8 (|sin| = 0.71) is left out, and so is each output outside the window.
    #[test]
    fn crest_speed_reads_the_crests_only_between_cells() {
        let cells = |sign: f64| vec![(0.01, sign * 0.1), (0.02, sign * 0.2)];
        let profiles = vec![
            (0.625, vec![(0.01, 9.0), (0.02, 9.0)]),
            (1.25, cells(1.0)),
            (3.75, cells(-1.0)),
        ];
        let got = crest_speed(&profiles, 0.015, 5.0, (0.0, f64::INFINITY)).unwrap();
        assert!((got - 0.15).abs() < 1e-12, "{got}");
        assert_eq!(crest_speed(&profiles, 0.05, 5.0, (0.0, f64::INFINITY)), None);
        assert_eq!(crest_speed(&profiles, 0.015, 5.0, (3.0, 5.0)), Some(0.15));
        assert_eq!(crest_speed(&profiles, 0.015, 5.0, (1.3, 3.7)), None);
    }
}
