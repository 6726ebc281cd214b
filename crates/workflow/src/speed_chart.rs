//! `sheetflow chart speed-accuracy`: cost against error for the choices that trade one for
//! the other, each measured on this machine in one run of the command. Today: the exchange
//! interval between the fluid and the DEM, on a coupled case (default cases/quick.toml):
//! the same case run with exchange intervals of 1 … 100 DEM steps, the error being the
//! largest difference of a class's centroid rise at the end from the run with the shortest
//! interval (in d_m), the cost the run's wall time. The chart is error against wall time
//! (log–log) with the Pareto front; the command prints the recommended interval: the cheapest
//! within the stated error.

use crate::case::Case;
use crate::charts::{self, Panel, Series, Style};
use crate::checkpoint::write_atomically;
use crate::progress::Progress;
use anyhow::{Context, Result};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One setting's cost and error.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// DEM steps per exchange.
    pub steps_per_exchange: u64,
    /// The exchange interval, s.
    pub interval: f64,
    /// Wall time of the run (all stages), s.
    pub seconds: f64,
    /// Largest |Δ rise| of a class at the end against the shortest interval, in d_m.
    pub error: f64,
    /// On the Pareto front (no other setting both cheaper and more accurate).
    pub pareto: bool,
}

/// The exchange-interval sweep of `case` (its text `text`), written into `out`; `tolerance`
/// is the error (in d_m) the recommendation must stay within.
pub fn exchange_interval(case: &Case, text: &str, out: &Path, tolerance: f64, progress: &Progress) -> Result<Vec<Row>> {
    let flow = case
        .flow
        .clone()
        .context("the speed-accuracy sweep needs a coupled case ([[classes]] and [flow])")?;
    anyhow::ensure!(
        !case.classes.is_empty(),
        "the speed-accuracy sweep needs a coupled case with [[classes]]"
    );
    std::fs::create_dir_all(out)?;
    let dt = case.engine_config()?.dt;
    let max_steps = ((flow.period / 20.0) / dt).floor() as u64;
    let settings: Vec<u64> = [1, 2, 5, 10, 25, 50, 100]
        .into_iter()
        .filter(|&m| m <= max_steps)
        .collect();
    let mut results = Vec::new();
    let bed = out.join("bed.json");
    for &m in &settings {
        let mut c = case.clone();
        c.coupling.exchange_interval = Some(m as f64 * dt);
        c.coupling.output_interval = None;
        c.coupling.series_interval = None;
        c.coupling.checkpoint_interval = Some(flow.period * c.coupling.periods);
        let dir = out.join(format!("exchange-{m}"));
        std::fs::create_dir_all(&dir)?;
        if bed.exists() {
            std::fs::copy(&bed, dir.join("bed.json"))?;
        }
        let text = format!(
            "{text}\n# speed-accuracy sweep: coupling.exchange_interval = {} s\n",
            m as f64 * dt
        );
        let s = crate::coupled::run(&c, &text, &flow, &dir, false, progress)?;
        if !bed.exists() {
            std::fs::copy(dir.join("bed.json"), &bed)?;
        }
        let st = &s.stage_seconds;
        let rises: Vec<f64> = s.classes.iter().map(|(_, _, rise)| *rise).collect();
        results.push((
            m,
            s.schedule.interval,
            st.dem + st.fluid + st.exchange + st.output,
            rises,
        ));
        progress.note(&format!(
            "  {m} DEM steps per exchange: {:.2} s",
            results.last().expect("pushed").2
        ));
    }
    let dm = case.mean_diameter();
    let reference = results.first().context("no setting fits the period")?.3.clone();
    let mut rows: Vec<Row> = results
        .iter()
        .map(|(m, interval, seconds, rises)| Row {
            steps_per_exchange: *m,
            interval: *interval,
            seconds: *seconds,
            error: rises
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / dm,
            pareto: false,
        })
        .collect();
    let snapshot = rows.clone();
    for r in &mut rows {
        r.pareto = !snapshot.iter().any(|o| o.seconds < r.seconds && o.error < r.error);
    }
    let mut csv = String::from("steps_per_exchange,interval_s,seconds,error_dm,pareto\n");
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{:.6e},{:.4},{:.6e},{}",
            r.steps_per_exchange, r.interval, r.seconds, r.error, r.pareto
        );
    }
    write_atomically(&out.join("exchange_interval.csv"), csv.as_bytes())?;
    let floor = 1e-6;
    let mut front: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.pareto)
        .map(|r| (r.seconds, r.error.max(floor)))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    charts::draw(
        &out.join("exchange_interval.png"),
        &[Panel {
            title: format!("exchange interval: error against wall time ({})", case.name()),
            x_label: "wall time of the run (s)".into(),
            y_label: "max |Δ centroid rise| / d_m against 1 DEM step per exchange".into(),
            series: vec![
                Series::new(
                    "settings (1, 2, 5, … DEM steps per exchange)",
                    rows.iter().skip(1).map(|r| (r.seconds, r.error.max(floor))).collect(),
                    Style::Points,
                    0,
                ),
                Series::new("Pareto front", front, Style::Line, 3),
                Series::new(
                    format!("tolerance {tolerance} d_m"),
                    vec![
                        (rows.iter().map(|r| r.seconds).fold(f64::INFINITY, f64::min), tolerance),
                        (rows.iter().map(|r| r.seconds).fold(0.0, f64::max), tolerance),
                    ],
                    Style::Line,
                    1,
                ),
            ],
            log_x: true,
            log_y: true,
        }],
        1,
        (800, 560),
    )?;
    Ok(rows)
}
