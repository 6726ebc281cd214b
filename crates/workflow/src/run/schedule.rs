//! How a coupled run's time is cut ([`Schedule`]): DEM steps per exchange, fluid steps,
//! exchanges in the run and between its outputs. Every interval of the case that does not
//! fit is refused with what to change.

use crate::case::{Case, FlowSpec};
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

/// How the run's time is cut: DEM steps per exchange, exchanges per output and so on.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Schedule {
    /// DEM time step, s.
    pub dt: f64,
    /// DEM steps per exchange.
    pub steps_per_exchange: u64,
    /// Exchange interval, s.
    pub interval: f64,
    /// Fluid time step, s.
    pub fluid_dt: f64,
    /// Exchanges in the run.
    pub exchanges: u64,
    /// Exchanges between snapshots and profiles.
    pub output_every: u64,
    /// Exchanges between statistics rows.
    pub series_every: u64,
    /// Exchanges between checkpoints.
    pub checkpoint_every: u64,
}

/// Cuts the run's time; every interval that does not fit is an error saying what to change.
pub fn schedule(case: &Case, flow: &FlowSpec, dt: f64) -> Result<Schedule> {
    let c = &case.coupling;
    let period = flow.period;
    let steps_per_exchange = steps_per_exchange(c.exchange_interval, period, dt)?;
    let interval = steps_per_exchange as f64 * dt;
    if interval > period / 20.0 {
        bail!(
            "the exchange interval {interval} s resolves the period T = {period} s in only {:.1} exchanges: the grains \
             would see a stale flow; use coupling.exchange_interval ≤ T/20 = {} s",
            period / interval,
            period / 20.0
        );
    }
    let fluid_dt = interval / c.fluid_steps as f64;
    let exchanges = (c.periods * period / interval).round().max(1.0) as u64;
    let every = |key: &str, value: Option<f64>, default: f64| whole_exchanges(key, value, default, interval);
    Ok(Schedule {
        dt,
        steps_per_exchange,
        interval,
        fluid_dt,
        exchanges,
        output_every: every("coupling.output_interval", c.output_interval, period / 8.0)?,
        series_every: every("coupling.series_interval", c.series_interval, period / 100.0)?,
        checkpoint_every: every("coupling.checkpoint_interval", c.checkpoint_interval, period / 4.0)?,
    })
}

/// DEM steps per exchange: the given interval (`coupling.exchange_interval`, s), which must be
/// a whole number of steps of `dt` (s), or the whole number nearest T/2000 of the period
/// `period` (s).
fn steps_per_exchange(given: Option<f64>, period: f64, dt: f64) -> Result<u64> {
    Ok(match given {
        None => ((period / 2000.0) / dt).round().max(1.0) as u64,
        Some(interval) => {
            let n = (interval / dt).round();
            if n < 1.0 {
                bail!(
                    "coupling.exchange_interval = {interval} s is shorter than the DEM time step {dt:e} s: the fluid \
                     cannot be exchanged more often than the grains step; use at least {dt:e} s"
                );
            }
            if (n * dt - interval).abs() > 1e-6 * dt {
                let lo = (interval / dt).floor().max(1.0);
                bail!(
                    "coupling.exchange_interval = {interval} s is not a whole number of DEM steps (Δt = {} s): use \
                     {} s ({lo} steps) or {} s ({} steps), or leave it out for the multiple nearest T/2000",
                    short(dt),
                    short(lo * dt),
                    short((lo + 1.0) * dt),
                    lo + 1.0
                );
            }
            n as u64
        }
    })
}

/// The exchanges between two events of the interval `value` (s) of the key `key`, or of
/// `default` (s) where the case leaves it out: a given interval must be a whole number of
/// exchange intervals `interval` (s); a default is rounded to one.
fn whole_exchanges(key: &str, value: Option<f64>, default: f64, interval: f64) -> Result<u64> {
    let v = value.unwrap_or(default);
    let n = (v / interval).round();
    if n < 1.0 {
        bail!("{key} = {v} s is shorter than the exchange interval {interval} s: use at least {interval} s");
    }
    if value.is_some() && (n * interval - v).abs() > 1e-6 * interval {
        let lo = (v / interval).floor().max(1.0);
        bail!(
            "{key} = {v} s is not a whole number of exchange intervals ({} s): use {} s or {} s",
            short(interval),
            short(lo * interval),
            short((lo + 1.0) * interval)
        );
    }
    Ok(n as u64)
}

/// A number in scientific notation with at most 10 significant digits and no trailing
/// zeros (2.6e-3, not 2.6000000000000003e-3).
fn short(x: f64) -> String {
    let s = format!("{x:.9e}");
    let (mantissa, exponent) = s.split_once('e').expect("scientific notation");
    let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
    format!("{mantissa}e{exponent}")
}
