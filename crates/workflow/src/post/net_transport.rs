//! The net transport a wave drives (issue 36; docs/physics.md §7): each class's transport rate
//! q_k (series.csv, m²/s, positive onshore, +x) averaged over the run's whole periods, with
//! its means over the onshore (U∞ > 0) and offshore (U∞ < 0) parts of the wave, and the bed
//! shear's crest and trough peaks (each period's largest and smallest τ_b, averaged over the
//! periods); for an ensemble each as mean ± standard error. The table net_transport.csv, the
//! chart net_transport.png (q_k phase-averaged over the periods against U∞), and the
//! report's net-transport table, which stands in for the paper's rows where the flow is not
//! the paper's sine.

use super::load::Run;
use super::stats::{across, band, mean_se, of_members, pm};
use crate::case::ShapeName;
use crate::charts::{self, Panel, Series, Style};
use crate::table::Csv;
use anyhow::Result;
use std::fmt::Write;
use std::path::Path;

/// One class's net transport over whole periods, m²/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Net {
    /// The mean of q over the whole periods.
    pub(super) net: f64,
    /// The mean of q over the last whole period (the fully developed stage of a run of two
    /// or more: the first starts from rest).
    pub(super) last: f64,
    /// The mean of q while U∞ > 0.
    pub(super) onshore: f64,
    /// The mean of q while U∞ < 0.
    pub(super) offshore: f64,
}

/// One member's net transport: per class, and the bed shear's peaks.
#[derive(Clone, Debug)]
pub(super) struct MemberNet {
    /// Per class, smallest first.
    pub(super) classes: Vec<Net>,
    /// The mean over the periods of each period's largest τ_b, Pa (NaN where the run has no
    /// bed shear).
    pub(super) crest_shear: f64,
    /// The mean over the periods of each period's smallest τ_b, Pa (NaN likewise).
    pub(super) trough_shear: f64,
    /// The whole periods averaged over.
    pub(super) periods: usize,
}

/// The whole periods in a series ending at `end` (s) of period `period` (s).
fn whole_periods(end: f64, period: f64) -> usize {
    (end / period + 1e-9).floor() as usize
}

/// The measure: the net transport of rates `q` (m²/s) sampled evenly at `times` (s), under a
/// free stream `u` (m/s) at the same times, over the whole periods of `period` (s) the samples
/// cover (those with 0 < t ≤ nT, the rectangle rule, exact for evenly spaced samples of a
/// periodic rate); `None` without a whole period.
pub(super) fn net_transport(times: &[f64], q: &[f64], u: &[f64], period: f64) -> Option<Net> {
    let n = whole_periods(*times.last()?, period);
    let end = n as f64 * period + 1e-9;
    let mean = |from: f64, keep: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = (0..times.len())
            .filter(|&i| times[i] > from + 1e-12 && times[i] <= end && keep(u[i]))
            .map(|i| q[i])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    (n > 0).then(|| Net {
        net: mean(0.0, &|_| true),
        last: mean((n - 1) as f64 * period, &|_| true),
        onshore: mean(0.0, &|u| u > 0.0),
        offshore: mean(0.0, &|u| u < 0.0),
    })
}

/// The bed shear's crest and trough peaks, Pa: each whole period's largest and smallest
/// `tau` (Pa) at `times` (s), averaged over the periods of `period` (s); `None` where a
/// period has no finite sample (OpenFOAM's runs write none).
pub(super) fn shear_peaks(times: &[f64], tau: &[f64], period: f64) -> Option<(f64, f64)> {
    let n = whole_periods(*times.last()?, period);
    let (mut crest, mut trough) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    for (&t, &s) in times.iter().zip(tau) {
        if s.is_finite() && t > 1e-12 && t <= n as f64 * period + 1e-9 {
            let k = (((t / period) - 1e-9).floor() as usize).min(n - 1);
            crest[k] = crest[k].max(s);
            trough[k] = trough[k].min(s);
        }
    }
    let whole = |v: &[f64]| v.iter().all(|x| x.is_finite());
    (n > 0 && whole(&crest) && whole(&trough)).then(|| (mean_se(&crest).0, mean_se(&trough).0))
}

/// The phase average over the periods of `values` at `times` (s): per phase (degrees) of
/// the samples' first period, the mean of every period's sample at that phase.
pub(super) fn phase_average(times: &[f64], values: &[f64], period: f64) -> Vec<(f64, f64)> {
    let n = whole_periods(times.last().copied().unwrap_or(0.0), period);
    let step = times.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    if n == 0 || !step.is_finite() || step <= 0.0 {
        return Vec::new();
    }
    let bins = (period / step).round() as usize;
    if bins == 0 {
        return Vec::new();
    }
    let mut sums = vec![(0.0, 0usize); bins];
    for (&t, &v) in times.iter().zip(values) {
        if t > 1e-12 && t <= n as f64 * period + 1e-9 {
            let b = ((t / period).fract() * bins as f64).round() as usize % bins;
            sums[b].0 += v;
            sums[b].1 += 1;
        }
    }
    (0..bins)
        .filter(|&b| sums[b].1 > 0)
        .map(|b| (360.0 * b as f64 / bins as f64, sums[b].0 / sums[b].1 as f64))
        .collect()
}

/// Whether the run's flow is the paper's: a sine wave without a current (or a steady
/// current alone, which the paper's rows already treat as such).
pub(super) fn paper_flow(r: &Run) -> bool {
    r.case
        .flow
        .as_ref()
        .is_none_or(|f| f.u_max == 0.0 || (f.shape == ShapeName::Sine && f.current == 0.0))
}

/// The free stream U∞ of the run's wave at time `t` (s), m/s (0 for a current alone).
fn free_stream(r: &Run, t: f64) -> f64 {
    r.case
        .flow
        .as_ref()
        .filter(|f| f.u_max != 0.0)
        .and_then(|f| f.forcing().free_stream(t))
        .unwrap_or(0.0)
}

/// A member's net transport from its series.csv, where it covers a whole period.
fn member_net(r: &Run) -> Option<MemberNet> {
    let times: Vec<f64> = r.series.iter().map(|row| row[0]).collect();
    let u: Vec<f64> = times.iter().map(|&t| free_stream(r, t)).collect();
    let classes = r
        .names
        .iter()
        .map(|name| {
            let c = r.column(&format!("transport_{name}_m2_s"))?;
            let q: Vec<f64> = r.series.iter().map(|row| row[c]).collect();
            net_transport(&times, &q, &u, r.period)
        })
        .collect::<Option<Vec<Net>>>()?;
    let tau: Vec<f64> = r
        .column("bed_shear_Pa")
        .map_or_else(Vec::new, |c| r.series.iter().map(|row| row[c]).collect());
    let (crest_shear, trough_shear) = shear_peaks(&times, &tau, r.period).unwrap_or((f64::NAN, f64::NAN));
    Some(MemberNet {
        classes,
        crest_shear,
        trough_shear,
        periods: whole_periods(*times.last()?, r.period),
    })
}

/// Each member's net transport (members without a whole period left out), its table and
/// chart; nothing where no member ran a whole period or the flow has no wave.
pub(super) fn net_transport_of(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<MemberNet>> {
    if runs[0].u_max == 0.0 {
        return Ok(Vec::new());
    }
    let nets: Vec<(usize, MemberNet)> = runs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| Some((i, member_net(r)?)))
        .collect();
    if nets.is_empty() {
        return Ok(Vec::new());
    }
    table(runs, &nets).write(&out.join("net_transport.csv"))?;
    draw(runs, &out.join("net_transport.png"))?;
    files.extend(["net_transport.csv".into(), "net_transport.png".into()]);
    Ok(nets.into_iter().map(|(_, n)| n).collect())
}

/// net_transport.csv: each member's numbers, class by class.
fn table(runs: &[Run], nets: &[(usize, MemberNet)]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "periods",
        "class",
        "net_m2_s",
        "net_last_period_m2_s",
        "onshore_half_m2_s",
        "offshore_half_m2_s",
        "crest_shear_Pa",
        "trough_shear_Pa",
    ]);
    csv.comment("net: q_k averaged over the whole periods; the halves: while U∞ > 0 and U∞ < 0; +x onshore");
    for (i, n) in nets {
        for (name, c) in runs[*i].names.iter().zip(&n.classes) {
            csv.row([
                runs[*i].label.clone(),
                n.periods.to_string(),
                name.clone(),
                format!("{:e}", c.net),
                format!("{:e}", c.last),
                format!("{:e}", c.onshore),
                format!("{:e}", c.offshore),
                format!("{:e}", n.crest_shear),
                format!("{:e}", n.trough_shear),
            ]);
        }
    }
    csv
}

/// net_transport.png: U∞ over a period above each class's q_k phase-averaged over the
/// periods (members' mean ± SE).
fn draw(runs: &[Run], png: &Path) -> Result<()> {
    let r = &runs[0];
    let wave: Vec<(f64, f64)> = (0..=360)
        .map(|deg| (deg as f64, free_stream(r, r.period * deg as f64 / 360.0)))
        .collect();
    let times: Vec<Vec<f64>> = runs
        .iter()
        .map(|m| m.series.iter().map(|row| row[0]).collect())
        .collect();
    let mut series = Vec::new();
    for (k, name) in r.names.iter().enumerate() {
        let members: Vec<Vec<(f64, f64)>> = runs
            .iter()
            .zip(&times)
            .filter_map(|(m, t)| {
                let c = m.column(&format!("transport_{name}_m2_s"))?;
                let q: Vec<f64> = m.series.iter().map(|row| row[c]).collect();
                Some(phase_average(t, &q, m.period))
            })
            .collect();
        series.extend(band(name, k, &across(&members), false, Style::Line));
    }
    charts::draw(
        png,
        &[
            Panel {
                title: "the free stream over a period".into(),
                x_label: "phase ωt, degrees".into(),
                y_label: "U∞, m/s".into(),
                series: vec![Series::new("U∞", wave, Style::Line, 3)],
                ..Panel::default()
            },
            Panel {
                title: format!(
                    "each class's transport rate, phase-averaged over the periods{}",
                    of_members(runs)
                ),
                x_label: "phase ωt, degrees".into(),
                y_label: "q_k, m²/s (+ onshore)".into(),
                series,
                ..Panel::default()
            },
        ],
        1,
        (900, 900),
    )
}

/// The report's net-transport section: per class the net rate and its halves in mm²/s (mean ±
/// SE over the members), its direction where it is beyond two standard errors, and the shear's peaks.
pub(super) fn section(runs: &[Run], nets: &[MemberNet], paper_flow: bool) -> String {
    let mut md = if paper_flow {
        String::new()
    } else {
        "\nThe paper's observations are of its sine wave (U_max sin ωt, no current), and this flow is another: its \
         rows are not stated (the sanity bounds above still are); the net transport below is what this flow drives.\n"
            .to_string()
    };
    if nets.is_empty() {
        return md;
    }
    md += &format!(
        "\n## Net transport\n\nEach class's transport rate q_k (+x onshore) averaged over the whole periods ({} of \
         them), and over the onshore (U∞ > 0) and offshore (U∞ < 0) parts of the wave; mean ± standard error of {} \
         run(s). A direction is stated where the mean is beyond two standard errors. \
         The last whole period is the fully developed stage where the run has two or more (the first starts from \
         rest). [net_transport.png](net_transport.png)\n\n| class | net q, mm²/s | direction | last period, mm²/s | \
         direction | onshore part, mm²/s | offshore part, mm²/s |\n| --- | --- | --- | --- | --- | --- | --- |\n",
        nets.iter().map(|n| n.periods).min().unwrap_or(0),
        nets.len()
    );
    for (k, name) in runs[0].names.iter().enumerate() {
        let of = |f: fn(&Net) -> f64| nets.iter().map(|n| 1e6 * f(&n.classes[k])).collect::<Vec<f64>>();
        let (net, last) = (of(|c| c.net), of(|c| c.last));
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} |",
            pm(&net, ""),
            direction(&net),
            pm(&last, ""),
            direction(&last),
            pm(&of(|c| c.onshore), ""),
            pm(&of(|c| c.offshore), "")
        );
    }
    let crest: Vec<f64> = nets.iter().map(|n| n.crest_shear).collect();
    let trough: Vec<f64> = nets.iter().map(|n| n.trough_shear).collect();
    if crest.iter().all(|c| c.is_nan()) {
        return md;
    }
    let _ = writeln!(
        md,
        "\nThe bed shear's crest peak {} and trough peak {} (each period's largest and smallest τ_b, averaged over the \
         periods).",
        pm(&crest, " Pa"),
        pm(&trough, " Pa")
    );
    md
}

/// "onshore" or "offshore" where the members' mean is beyond two standard errors (one run: by
/// its sign, said so), else "none beyond 2 SE".
pub(super) fn direction(values: &[f64]) -> &'static str {
    let (m, se) = mean_se(values);
    match (se.is_finite(), m > 0.0) {
        (false, true) => "onshore (one run)",
        (false, false) => "offshore (one run)",
        _ if m.abs() <= 2.0 * se => "none beyond 2 SE",
        (true, true) => "onshore",
        (true, false) => "offshore",
    }
}

#[cfg(test)]
mod tests {
    //! The measures on constructed series: a rate that follows the wave's sign has no net
    //! transport under a sine and the sign of its skew under a skewed wave (1e-12: the
    //! rectangle rule is exact on whole periods of evenly spaced samples), the shear's peaks
    //! are the constructed ones, and the phase average recovers one period.

    use super::*;
    use std::f64::consts::PI;

    fn sampled(f: impl Fn(f64) -> f64, periods: usize) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=periods * 40).map(|i| i as f64 * 0.125).collect();
        let v = t.iter().map(|&t| f(t)).collect();
        (t, v)
    }

    #[test]
    fn a_rate_that_follows_a_sine_has_no_net_transport_and_a_skewed_one_has() {
        let sine = |t: f64| (2.0 * PI * t / 5.0).sin();
        let (t, u) = sampled(sine, 2);
        let q: Vec<f64> = u.iter().map(|u| u * u.abs()).collect();
        let n = net_transport(&t, &q, &u, 5.0).unwrap();
        assert!(n.net.abs() < 1e-12 && n.last.abs() < 1e-12, "{n:?}");
        let growing: Vec<f64> = t
            .iter()
            .zip(&q)
            .map(|(t, q)| if *t <= 5.0 { 0.5 * q.max(0.0) } else { *q })
            .collect();
        let g = net_transport(&t, &growing, &u, 5.0).unwrap();
        assert!(
            g.net > 0.0 && g.last.abs() < 1e-12,
            "a first period's start leaves the last alone: {g:?}"
        );
        assert!(n.onshore > 0.0 && (n.onshore + n.offshore).abs() < 1e-12, "{n:?}");
        let skewed = |t: f64| sine(t) + 0.3 * (4.0 * PI * t / 5.0 - PI / 2.0).sin() + 0.3;
        let (_, u) = sampled(skewed, 2);
        let q: Vec<f64> = u.iter().map(|u| u.powi(3)).collect();
        assert!(net_transport(&t, &q, &u, 5.0).unwrap().net > 0.0);
        let flipped: Vec<f64> = q.iter().map(|q| -q).collect();
        assert!(net_transport(&t, &flipped, &u, 5.0).unwrap().net < 0.0);
        assert!(
            net_transport(&t[..20], &q[..20], &u[..20], 5.0).is_none(),
            "half a period is none"
        );
    }

    #[test]
    fn the_shear_peaks_are_each_periods_extremes_averaged() {
        let (t, _) = sampled(|_| 0.0, 2);
        let tau: Vec<f64> = t
            .iter()
            .map(|&t| if t <= 5.0 { 2.0 } else { 4.0 } * (2.0 * PI * t / 5.0).sin())
            .collect();
        let (crest, trough) = shear_peaks(&t, &tau, 5.0).unwrap();
        assert!(
            (crest - 3.0).abs() < 1e-12 && (trough + 3.0).abs() < 1e-12,
            "{crest} {trough}"
        );
    }

    #[test]
    fn the_phase_average_of_a_periodic_series_is_its_period() {
        let f = |t: f64| (2.0 * PI * t / 5.0).cos();
        let (t, v) = sampled(f, 3);
        let avg = phase_average(&t, &v, 5.0);
        assert_eq!(avg.len(), 40);
        let sparse: Vec<f64> = (0..4).map(|i| 11.0 * i as f64).collect();
        assert!(
            phase_average(&sparse, &[0.0; 4], 5.0).is_empty(),
            "samples sparser than half a period"
        );
        for (phase, value) in avg {
            assert!((value - (phase.to_radians()).cos()).abs() < 1e-12, "{phase}: {value}");
        }
    }

    #[test]
    fn a_direction_is_stated_only_beyond_two_standard_errors() {
        assert_eq!(direction(&[1.0, 1.1, 0.9]), "onshore");
        assert_eq!(direction(&[-1.0, -1.1, -0.9]), "offshore");
        assert_eq!(direction(&[1.0, -1.1, 0.2]), "none beyond 2 SE");
        assert_eq!(direction(&[0.5]), "onshore (one run)");
    }
}
