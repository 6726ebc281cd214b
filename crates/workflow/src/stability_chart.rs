//! `sheetflow chart stability`: the stability map of the explicit DEM integration
//! ([`dem::stability_map`]) as a chart and a CSV: time step over the paper's eq. (16) bound
//! against the damping ratio and against the mass ratio of a contact pair, each point stable
//! or unstable from an actual run, with the engine's predicted bound and eq. (16) drawn over
//! it.

use crate::charts::{self, Panel, Series, Style};
use crate::checkpoint::write_atomically;
use anyhow::Result;
use dem::stability_map::{damping_sweep, mass_ratio_sweep, Sweep};
use std::fmt::Write as _;
use std::path::Path;

/// Runs both sweeps, writes `stability.csv` and `stability.png` into `out`, and returns the
/// sweeps.
pub fn run(out: &Path) -> Result<Vec<Sweep>> {
    std::fs::create_dir_all(out)?;
    let sweeps = vec![damping_sweep(), mass_ratio_sweep()];
    let mut csv = String::from("sweep,x,dt_over_eq16,dt_s,stable,outcome\n");
    let mut panels = Vec::new();
    for s in &sweeps {
        for p in &s.points {
            let _ = writeln!(
                csv,
                "{:?},{:.6},{:.4},{:.6e},{},{:?}",
                s.variable, p.x, p.dt_over_eq16, p.dt, p.stable, p.outcome
            );
        }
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
        panels.push(Panel {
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
        });
    }
    write_atomically(&out.join("stability.csv"), csv.as_bytes())?;
    charts::draw(&out.join("stability.png"), &panels, 2, (700, 520))?;
    Ok(sweeps)
}
