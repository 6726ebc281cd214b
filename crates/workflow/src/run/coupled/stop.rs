//! How a coupled run that stops says so: the time to the nanosecond, the exchange, the
//! checkpoint kept and, for an overlap, where the contact lies and how it came about
//! ([`crate::run::overlap`]).

use super::anchor::surface_elevation;
use super::fluid::Checkpointed;
use crate::case::Case;
use crate::run::overlap;
use anyhow::Result;
use coupling::coupler::{Coupler, CouplingError, FluidSolver};
use dem::{StepError, Touching};
use std::fmt::Write as _;
use std::path::Path;

/// A simulated time in seconds to the nanosecond, without trailing zeros (0.0363125, 3.9164):
/// every step of a time step given to 1e-9 s is told apart, as overlap-history.csv has it.
fn step_time(t: f64) -> String {
    let s = format!("{t:.9}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The error of a run stopped by `e` at its current exchange: it names the time, the
/// exchange and the checkpoint kept; an overlap stop adds where the contact lies and which
/// grains a replay would follow.
pub(super) fn stopped<F: FluidSolver + Checkpointed>(
    case: &Case,
    out: &Path,
    coupler: &mut Coupler<F>,
    checkpoint_path: &Path,
    e: CouplingError,
) -> anyhow::Error {
    let _ = coupler.fluid.finish();
    let mut context = format!(
        "the coupled run stopped at t = {} s (exchange {}); the last checkpoint, {}, is kept",
        step_time(coupler.world.time()),
        coupler.exchange(),
        checkpoint_path.display()
    );
    if let CouplingError::Dem(StepError::Overlap { contact, .. }) = &e {
        match overlap_report(case, out, coupler, *contact) {
            Ok(report) => context.push_str(&report),
            Err(report_error) => return report_error,
        }
        let watch = overlap::watched(&coupler.world, *contact);
        let stopped = overlap::Stopped {
            message: context,
            watch,
        };
        return anyhow::Error::new(e).context(stopped);
    }
    anyhow::Error::new(e).context(context)
}

/// Whether standard error is a terminal (the bar then shows the progress in place).
pub(super) fn progress_is_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

/// Where an overlap stop's contact lies and, after a replay, how it came about (with its
/// history written to `overlap-history.csv`), as a clause of the stop's message.
fn overlap_report<F: FluidSolver>(case: &Case, out: &Path, coupler: &Coupler<F>, contact: Touching) -> Result<String> {
    let world = &coupler.world;
    let patch = case.coupling.surface_patch * case.mean_diameter();
    let (length, width) = (case.domain.length, case.domain.width);
    let surface = surface_elevation(&world.state().position, length, width, patch);
    let d = case.reference_diameter();
    let mut text = format!(
        "; the contact lies {} (d = {:.2} mm, the reference diameter)",
        overlap::place(world, contact, surface, width, d),
        d * 1e3
    );
    if let Some(trace) = &coupler.trace {
        let overlaps = overlap::overlaps(trace, world, contact);
        let times: Vec<f64> = trace.rows.iter().map(|(t, _)| *t).collect();
        let history = overlap::contact_history(&times, &overlaps);
        let path = out.join("overlap-history.csv");
        overlap::write_history(&path, trace, &overlaps)?;
        let own = overlap::grains(contact).len();
        let _ = write!(text, "; it was {}", overlap::describe(history.as_ref(), trace, own));
        let since = history.map_or(f64::NEG_INFINITY, |h| h.since);
        if let Some((p, delta, speed)) = overlap::presser(trace, world, contact, since) {
            let class = &world.classes()[world.state().class[p] as usize].name;
            let _ = write!(
                text,
                "; particle {p} ({class}) pressed on them hardest, overlapping by {:.2} mm, after moving at up to {speed:.3} m/s",
                delta * 1e3
            );
        }
        let _ = write!(
            text,
            " (every step since the checkpoint, for these and the grains touching them: {})",
            path.display()
        );
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    //! A stop's time as printed, exact text.

    use super::*;

    /// Regression: a stop's time was printed to the microsecond, so a stop at t = 0.0363125 s
    /// (a step of 6.25e-5 s) read 0.036312, a step off overlap-history.csv's last row.
    #[test]
    fn a_stop_time_names_its_step() {
        assert_eq!(step_time(0.0363125), "0.0363125");
        assert_eq!(step_time(580.0 * 6.25e-5), "0.03625");
        assert_eq!(step_time(3.9164), "3.9164");
        assert_eq!(step_time(2.0), "2");
    }
}
