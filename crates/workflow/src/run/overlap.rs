//! What a coupled run that stopped on an overlap reports about the contact: where it lies in
//! the bed, and how it came about, from the step-by-step history of its grains that a replay
//! from the last checkpoint recorded ([`coupling::trace::Trace`]). The measures are pure
//! functions of that history; [`write_history`] is their one writer.

use anyhow::Result;
use coupling::trace::Trace;
use dem::neighbour::minimum_image;
use dem::{Touching, World};
use std::fmt::Write as _;
use std::path::Path;

/// How a contact's overlap grew up to the stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactHistory {
    /// When the uninterrupted contact that ended in the stop began, s.
    pub since: f64,
    /// How many steps it lasted, the stop's included.
    pub steps: usize,
    /// The rate of approach dδ/dt over the first step of the contact, m/s.
    pub first_approach: f64,
    /// The largest rate of approach during the contact, m/s.
    pub peak_approach: f64,
}

/// The history of a contact from its overlap δ (m) at each time (s, increasing), the stop's
/// the last: `None` where the last row has no overlap or there are fewer than two rows. The
/// rate of approach is the overlap's backward difference, so a step of Δt that opens the
/// contact from a gap g to an overlap δ approaches at (δ + g)/Δt.
pub fn contact_history(times: &[f64], overlaps: &[f64]) -> Option<ContactHistory> {
    let n = overlaps.len().min(times.len());
    if n < 2 || overlaps[n - 1] <= 0.0 {
        return None;
    }
    let start = (0..n).rev().take_while(|&k| overlaps[k] > 0.0).last()?;
    let rate = |k: usize| (overlaps[k] - overlaps[k - 1]) / (times[k] - times[k - 1]);
    let first = start.max(1);
    Some(ContactHistory {
        since: times[start],
        steps: n - start,
        first_approach: rate(first),
        peak_approach: (first..n).map(rate).fold(f64::NEG_INFINITY, f64::max),
    })
}

/// The overlap (m) of the stopped contact in each row of `trace`, whose particles are the
/// contact's (the pair's two, or the grain touching a wall).
pub fn overlaps(trace: &Trace, world: &World, contact: Touching) -> Vec<f64> {
    let radius = |p: usize| world.class_constants()[world.state().class[p] as usize].radius;
    let period = world.config().domain.periodic_length;
    trace
        .rows
        .iter()
        .map(|(_, g)| match contact {
            Touching::Particles(i, j) => {
                radius(i) + radius(j) - minimum_image(g[1].position - g[0].position, period).norm()
            }
            Touching::Wall { particle, wall } => {
                radius(particle) - world.config().domain.walls[wall].distance(&g[0].position)
            }
        })
        .collect()
}

/// The grains a contact involves, in the order a trace follows them.
pub fn grains(contact: Touching) -> Vec<usize> {
    match contact {
        Touching::Particles(i, j) => vec![i, j],
        Touching::Wall { particle, .. } => vec![particle],
    }
}

/// The grains a replay follows: the contact's, then every grain that touches one of them in
/// `world` (at the stop), in index order.
pub fn watched(world: &World, contact: Touching) -> Vec<usize> {
    let mut watch = grains(contact);
    let state = world.state();
    let radius = |p: usize| world.class_constants()[state.class[p] as usize].radius;
    let period = world.config().domain.periodic_length;
    let list = world.neighbours();
    let mut others: Vec<usize> = (0..list.len())
        .filter_map(|k| {
            let (i, j) = (list.owner[k] as usize, list.partner[k] as usize);
            let touching = minimum_image(state.position[j] - state.position[i], period).norm() < radius(i) + radius(j);
            match (watch.contains(&i), watch.contains(&j)) {
                (true, false) if touching => Some(j),
                (false, true) if touching => Some(i),
                _ => None,
            }
        })
        .collect();
    others.sort_unstable();
    others.dedup();
    watch.extend(others);
    watch
}

/// Why a coupled run stopped on an overlap: the message, and the grains a replay should
/// follow ([`watched`]). It travels as the context of the engine's error.
#[derive(Debug)]
pub struct Stopped {
    /// The stop's message.
    pub message: String,
    /// The grains to follow.
    pub watch: Vec<usize>,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The grain that presses hardest on the contact's grains at the stop, among the others a
/// trace follows: its index, its overlap with them (m) and its largest speed over the rows
/// from `since` (s) on, m/s.
pub fn presser(trace: &Trace, world: &World, contact: Touching, since: f64) -> Option<(usize, f64, f64)> {
    let (_, last) = trace.rows.last()?;
    let own = grains(contact).len();
    let state = world.state();
    let radius = |p: usize| world.class_constants()[state.class[p] as usize].radius;
    let period = world.config().domain.periodic_length;
    let (mut best, mut deepest) = (None, 0.0);
    for (slot, &n) in trace.particles.iter().enumerate().skip(own) {
        for (g, &p) in trace.particles[..own].iter().enumerate() {
            let delta = radius(n) + radius(p) - minimum_image(last[slot].position - last[g].position, period).norm();
            if delta > deepest {
                (best, deepest) = (Some(slot), delta);
            }
        }
    }
    let slot = best?;
    let speed = trace
        .rows
        .iter()
        .filter(|(t, _)| *t >= since)
        .map(|(_, g)| g[slot].velocity.norm())
        .fold(0.0, f64::max);
    Some((trace.particles[slot], deepest, speed))
}

/// Where the contact lies: its point (the middle of the two centres, or the grain's centre)
/// in the flume, its height above the bed surface `surface` (m) and its distance from the
/// nearer side wall, both in reference diameters `d` (m).
pub fn place(world: &World, contact: Touching, surface: f64, width: f64, d: f64) -> String {
    let x = &world.state().position;
    let period = world.config().domain.periodic_length;
    let point = match contact {
        Touching::Particles(i, j) => x[i] + minimum_image(x[j] - x[i], period) / 2.0,
        Touching::Wall { particle, .. } => x[particle],
    };
    format!(
        "at x = {:.4} m, {:+.2} d from the bed surface, {:.2} d from the nearer side wall",
        point.x,
        (point.y - surface) / d,
        point.z.min(width - point.z) / d
    )
}

/// The history in words: when the contact began, how fast its grains closed, how many
/// contacts each had at the stop.
pub fn describe(history: Option<&ContactHistory>, trace: &Trace, own: usize) -> String {
    let mut text = match history {
        Some(h) => format!(
            "in contact since t = {:.6} s ({} steps), closing at {:.3} m/s over its first step and at up to {:.3} m/s",
            h.since, h.steps, h.first_approach, h.peak_approach
        ),
        None => "no history was recorded".into(),
    };
    if let Some((_, last)) = trace.rows.last() {
        let counts: Vec<String> = last[..own].iter().map(|g| g.contacts.to_string()).collect();
        let _ = write!(text, "; at the stop touching {} grains or walls", counts.join(" and "));
    }
    text
}

/// Writes the trace as CSV, one row per step and grain, with the contact's overlap (m).
pub fn write_history(path: &Path, trace: &Trace, overlaps: &[f64]) -> Result<()> {
    let mut text = String::from(
        "time_s,particle,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,fz_N,\
         ux_fluid_m_s,uy_fluid_m_s,uz_fluid_m_s,contacts,overlap_m\n",
    );
    for ((t, grains), delta) in trace.rows.iter().zip(overlaps) {
        for (p, g) in trace.particles.iter().zip(grains) {
            let _ = write!(text, "{t:.9},{p}");
            for v in [g.position, g.velocity, g.spin, g.force, g.fluid] {
                let _ = write!(text, ",{:.9e},{:.9e},{:.9e}", v.x, v.y, v.z);
            }
            let _ = writeln!(text, ",{},{delta:.9e}", g.contacts);
        }
    }
    crate::files::write_atomically(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    //! The contact history on constructed overlap series whose answer is exact to round-off
    //! (1e-12 m/s: differences of numbers of order 1e-3 m over steps of 1e-4 s).

    use super::*;

    #[test]
    fn a_contact_that_opened_and_grew_reports_its_start_and_speeds() {
        // A gap of 0.2 mm closes to an overlap of 0.1 mm in one step of 1e-4 s (3 m/s),
        // then grows by 0.1 mm a step (1 m/s) for three more steps.
        let times = [0.0, 1e-4, 2e-4, 3e-4, 4e-4, 5e-4];
        let overlaps = [-0.4e-3, -0.2e-3, 0.1e-3, 0.2e-3, 0.3e-3, 0.4e-3];
        let h = contact_history(&times, &overlaps).expect("the last row overlaps");
        assert_eq!(h.since, 2e-4);
        assert_eq!(h.steps, 4);
        assert!((h.first_approach - 3.0).abs() < 1e-9, "{}", h.first_approach);
        assert!((h.peak_approach - 3.0).abs() < 1e-9, "{}", h.peak_approach);
    }

    #[test]
    fn an_earlier_contact_that_parted_does_not_count() {
        let times = [0.0, 1.0, 2.0, 3.0, 4.0];
        let overlaps = [1e-3, 2e-3, -1e-3, 1e-3, 1.5e-3];
        let h = contact_history(&times, &overlaps).expect("the last row overlaps");
        assert_eq!((h.since, h.steps), (3.0, 2));
        assert!((h.first_approach - 2e-3).abs() < 1e-12);
        assert!((h.peak_approach - 2e-3).abs() < 1e-12);
    }

    #[test]
    fn a_slow_squeeze_peaks_late() {
        let times: Vec<f64> = (0..5).map(|k| k as f64).collect();
        let overlaps = [1e-3, 1.1e-3, 1.3e-3, 1.6e-3, 2.0e-3];
        let h = contact_history(&times, &overlaps).expect("the last row overlaps");
        assert_eq!((h.since, h.steps), (0.0, 5));
        assert!((h.first_approach - 0.1e-3).abs() < 1e-12);
        assert!((h.peak_approach - 0.4e-3).abs() < 1e-12);
    }

    #[test]
    fn no_history_without_an_overlap_at_the_end() {
        assert_eq!(contact_history(&[0.0, 1.0], &[1e-3, -1e-3]), None);
        assert_eq!(contact_history(&[0.0], &[1e-3]), None);
    }
}
