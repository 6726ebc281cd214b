//! The report's sanity bounds on the numerics: the largest overlap of two grains below the
//! guard, and the fluid's share of the wall time. They bound the runs and are no evidence of
//! sorting.

use super::load::Run;
use super::stats::pm;
use super::verdict::{judged, Group, Observation, Rule, Runs, Test};

/// Run `r`'s margin below the overlap guard: `stability.max_overlap_fraction` less its
/// largest overlap over the smaller diameter of the pair; none without a summary.
fn overlap_margin(r: &Run) -> Option<f64> {
    r.cost.map(|(peak, _)| r.case.stability.max_overlap_fraction - peak)
}

/// Sanity: the runs' largest overlap, over the smaller diameter of the pair, stays below the
/// guard `stability.max_overlap_fraction` in every run (a run that passes it stops; the row
/// gives the margin).
pub(super) fn overlaps_within_the_guard(runs: &Runs) -> Option<Observation> {
    let margin: Vec<f64> = runs.0.iter().filter_map(overlap_margin).collect();
    if margin.is_empty() {
        return None;
    }
    let peak: Vec<f64> = runs.0.iter().filter_map(|r| r.cost.map(|c| c.0)).collect();
    Some(judged(
        Group::Sanity,
        "The largest overlap of two grains stays below the guard (stability.max_overlap_fraction)",
        format!(
            "largest overlap over the smaller diameter {} (guard {})",
            pm(&peak, ""),
            runs.0[0].case.stability.max_overlap_fraction
        ),
        &[Test {
            values: margin,
            rule: Rule::Every,
        }],
        "report.md",
    ))
}

/// Sanity: the fluid takes less than half of every run's wall time (a coupled run of the
/// paper is bound by its grains; one whose fluid costs more is bound by its coupling).
pub(super) fn fluid_share_of_the_cost(runs: &Runs) -> Option<Observation> {
    let share: Vec<f64> = runs.0.iter().filter_map(|r| r.cost.map(|c| c.1)).collect();
    if share.is_empty() {
        return None;
    }
    Some(judged(
        Group::Sanity,
        "The fluid takes less than half of a run's wall time",
        format!("the fluid's share of the wall time {}", pm(&share, "")),
        &[Test {
            values: share.iter().map(|s| 0.5 - s).collect(),
            rule: Rule::Every,
        }],
        "report.md",
    ))
}
