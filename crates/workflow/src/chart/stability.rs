//! `sheetflow chart stability`: the stability map of the explicit DEM integration
//! ([`dem::stability_map`]) as a chart and a CSV: time step over the paper's eq. (16) bound
//! against the damping ratio and against the mass ratio of a contact pair, each point stable
//! or unstable from an actual run, with the engine's predicted bound and eq. (16) drawn over
//! it; and the fluid side of a two-way coupling: the growth per exchange of the fluid's
//! velocity under the grains' drag against the exchange interval over the drag relaxation
//! time, for the explicit drag source (what a running OpenFOAM gets over the socket) and the
//! semi-implicit one (the built-in column, OpenFOAM through files).

use crate::charts::{self, Panel, Series, Style};
use crate::table::Csv;
use anyhow::Result;
use dem::stability_map::{damping_sweep, mass_ratio_sweep, Sweep};
use std::path::Path;

/// Runs both sweeps, writes `stability.csv` and `stability.png` into `out`, and returns the
/// sweeps.
pub fn run(out: &Path) -> Result<Vec<Sweep>> {
    std::fs::create_dir_all(out)?;
    let sweeps = vec![damping_sweep(), mass_ratio_sweep()];
    let drag = drag_sweep();
    stability_table(&sweeps, &drag).write(&out.join("stability.csv"))?;
    let mut panels: Vec<Panel> = sweeps.iter().map(map_panel).collect();
    panels.push(drag_panel(&drag));
    charts::draw(&out.join("stability.png"), &panels, 3, (700, 520))?;
    Ok(sweeps)
}

/// The table of the map's runs (a row per sweep point) and, as a second section, of the
/// drag source's growth per exchange.
fn stability_table(sweeps: &[Sweep], drag: &[DragPoint]) -> Csv {
    let mut csv = Csv::new(["sweep", "x", "dt_over_eq16", "dt_s", "stable", "outcome"]);
    for s in sweeps {
        for p in &s.points {
            csv.row([
                s.variable.clone(),
                format!("{:.6}", p.x),
                format!("{:.4}", p.dt_over_eq16),
                format!("{:.6e}", p.dt),
                p.stable.to_string(),
                p.outcome.clone(),
            ]);
        }
    }
    csv.section([
        "drag source",
        "exchange_over_relaxation",
        "measured_growth",
        "predicted_growth",
    ]);
    for d in drag {
        csv.row([
            d.form.to_string(),
            format!("{:.4}", d.ratio),
            format!("{:.6e}", d.measured),
            format!("{:.6e}", d.predicted),
        ]);
    }
    csv
}

/// One sweep's panel: its stable and unstable runs, the engine's bounds and eq. (16).
fn map_panel(s: &Sweep) -> Panel {
    let pick = |stable: bool| {
        s.points
            .iter()
            .filter(|p| p.stable == stable)
            .map(|p| (p.x, p.dt_over_eq16))
            .collect()
    };
    let xs: Vec<f64> = s.bounds.iter().map(|b| b.x).collect();
    let (x0, x1) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(0.0, f64::max),
    );
    Panel {
        title: format!("stability against the {}", s.variable),
        x_label: s.variable.clone(),
        y_label: "Δt / (2 √(M/k_n)), eq. (16)".into(),
        series: vec![
            Series::new("stable run", pick(true), Style::Points, 2),
            Series::new("unstable run", pick(false), Style::Points, 1),
            Series::new(
                "engine's bound, normal mode",
                s.bounds.iter().map(|b| (b.x, b.predicted_normal)).collect(),
                Style::Line,
                0,
            ),
            Series::new(
                "engine's bound, all modes (what it allows)",
                s.bounds.iter().map(|b| (b.x, b.predicted)).collect(),
                Style::LinePoints,
                4,
            ),
            Series::new("eq. (16)", vec![(x0, 1.0), (x1, 1.0)], Style::Line, 3),
        ],
        ..Panel::default()
    }
}

/// The drag source's panel: the fluid's growth per exchange, measured and predicted, for
/// the explicit and the semi-implicit source.
fn drag_panel(drag: &[DragPoint]) -> Panel {
    let line = |form: &str, f: fn(&DragPoint) -> f64| {
        drag.iter()
            .filter(|d| d.form == form)
            .map(|d| (d.ratio, f(d)))
            .collect()
    };
    Panel {
        title: "fluid velocity under the grains' drag, growth per exchange".into(),
        x_label: "exchange interval / drag relaxation time (S_i Δt)".into(),
        y_label: "|u(n+1) / u(n)|".into(),
        series: vec![
            Series::new(
                "explicit source, measured",
                line("explicit", |d| d.measured),
                Style::Points,
                1,
            ),
            Series::new(
                "explicit, |1 − S_i Δt|",
                line("explicit", |d| d.predicted),
                Style::Line,
                1,
            ),
            Series::new(
                "semi-implicit source, measured",
                line("semi-implicit", |d| d.measured),
                Style::Points,
                0,
            ),
            Series::new(
                "semi-implicit, 1/(1 + S_i Δt)",
                line("semi-implicit", |d| d.predicted),
                Style::Line,
                0,
            ),
            Series::new("neutral", vec![(0.0, 1.0), (4.0, 1.0)], Style::Line, 3),
        ],
        ..Panel::default()
    }
}

/// One point of the drag sweep.
#[derive(Clone, Debug)]
pub struct DragPoint {
    /// "explicit" or "semi-implicit".
    pub form: &'static str,
    /// S_i Δt.
    pub ratio: f64,
    /// The measured mean growth factor per exchange.
    pub measured: f64,
    /// The scheme's amplification of the drag term alone.
    pub predicted: f64,
}

/// The built-in column (laminar, 20 cells, still water moving at 1 m/s, no pressure
/// gradient) under a uniform drag towards grains at rest, S = −S_i u, for 40 exchanges of
/// Δt = 1 ms, the source either semi-implicit (S_i in the matrix) or explicit (−S_i u_seen
/// with the velocity of the last exchange, as a running solver gets it).
pub fn drag_sweep() -> Vec<DragPoint> {
    use column::{Closure, Column, Drive, Forcing, Grid};
    let dt = 1e-3;
    let mut points = Vec::new();
    for i in 1..=16 {
        let ratio = 0.25 * i as f64;
        let s_i = ratio / dt;
        for form in ["explicit", "semi-implicit"] {
            let mut c = Column::new(
                Grid::stretched(0.1, 20, 1.0),
                1e-6,
                Closure::Laminar,
                Drive::Pressure(Forcing::Steady { gradient: 0.0 }),
            );
            c.set_state(0.0, |_| 1.0);
            let n = c.grid().len();
            let probe = n / 2;
            let start = c.velocity()[probe].abs();
            let exchanges = 40;
            for _ in 0..exchanges {
                if form == "explicit" {
                    let seen: Vec<f64> = c.velocity().iter().map(|u| -s_i * u).collect();
                    c.set_sources(&seen, &vec![0.0; n]);
                } else {
                    c.set_sources(&vec![0.0; n], &vec![s_i; n]);
                }
                c.step(dt);
            }
            let end = c.velocity()[probe].abs();
            let measured = if end.is_finite() {
                (end / start).powf(1.0 / exchanges as f64)
            } else {
                f64::INFINITY
            };
            let predicted = if form == "explicit" {
                (1.0 - ratio).abs()
            } else {
                1.0 / (1.0 + ratio)
            };
            points.push(DragPoint {
                form,
                ratio,
                measured,
                predicted,
            });
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The measured growth of the drag sweep is the scheme's amplification, |1 − S_i Δt| for
    /// the explicit source (unstable beyond S_i Δt = 2) and 1/(1 + S_i Δt) for the
    /// semi-implicit one (stable for any interval), to 1e-3 (the viscous diffusion of a
    /// uniform profile is nil away from the wall; the probe is mid-column).
    #[test]
    fn drag_growth_follows_the_amplification_of_each_form() {
        for d in drag_sweep() {
            if d.predicted > 1e-3 {
                assert!((d.measured / d.predicted - 1.0).abs() < 1e-3, "{d:?}");
            }
            if d.form == "semi-implicit" {
                assert!(d.measured < 1.0, "{d:?}");
            } else if d.ratio > 2.0 {
                assert!(d.measured > 1.0, "{d:?}");
            }
        }
    }
}
