//! The report's rows in its order ([`observe`]): each row's function, with the figure it
//! judges, gets the members and what that figure measured of them ([`Evidence`]).

use super::calibration::{shields_against_tanaka_thu, uniform_transport_against_formulas};
use super::density::{
    layers_from_the_top, projection_overestimates_as_voids_open, surface_density_shifts_in_the_half_cycle, Layering,
    SurfaceDensity,
};
use super::excursion::{excursions_within_the_domain, Excursions};
use super::load::Run;
use super::onset::{hiding_follows_egiazaroff, Onset};
use super::rise::{grading_levels_off, large_centroid_fluctuates_most, small_fall_and_large_rise};
use super::sanity::{fluid_share_of_the_cost, overlaps_within_the_guard};
use super::transport::{transport_shifts_to_the_large, transport_slants_upward, Transport};
use super::velocity::{
    convex_profiles_when_developed, inflection_when_developing, sheet_reaches_five_diameters_down,
    small_grains_fastest, small_profile_stays_low, wall_slows_the_large_grains,
};
use super::verdict::{Observation, Runs};

/// A row: the members and the evidence in, the observation out (none where the runs cannot
/// judge it).
type Row = fn(&Runs, &Evidence) -> Option<Observation>;

/// What the observations are judged on, per member.
pub(super) struct Evidence<'a> {
    /// Per member and class, the whole-width centroid rise at t/T = 1 and at the end, in d
    /// (Fig. 5).
    pub(super) rises: &'a [Vec<(f64, f64)>],
    /// Per member, the small class's lead over the faster other class at the same heights,
    /// wall layer, φ = 2π/8, developing stage, m/s (Fig. 9); none without a shared height.
    pub(super) fastest: &'a [Option<f64>],
    /// Per member, its layering in its last stage against t = 0 (Fig. 12).
    pub(super) layers: &'a [Layering],
    /// Per member, its surface layer's density per stage and phase (Figs. 10, 12).
    pub(super) surface: &'a [SurfaceDensity],
    /// Per member and class, its half-period transport (Fig. 13).
    pub(super) transport: &'a [Vec<Transport>],
    /// Per member, its onset of motion (Fig. 6); none where no member has the bed shear.
    pub(super) onset: Option<&'a [Onset]>,
    /// Per member, its excursion check (§3.4).
    pub(super) excursions: &'a [Excursions],
}

/// The paper's claims, each judged over the members by its own function, in the order of
/// the report; a claim that the runs cannot judge (too short, nothing measured) is left out.
pub(super) fn observe(runs: &[Run], e: &Evidence) -> Vec<Observation> {
    let sorting: [Row; 15] = [
        |r, e| small_fall_and_large_rise(r, e.rises),
        |r, e| grading_levels_off(r, e.rises),
        |r, _| large_centroid_fluctuates_most(r),
        |r, e| layers_from_the_top(r, e.layers),
        |r, _| sheet_reaches_five_diameters_down(r),
        |r, e| transport_shifts_to_the_large(r, e.transport),
        |r, e| transport_slants_upward(r, e.transport),
        |r, e| small_grains_fastest(r, e.fastest),
        |r, _| small_profile_stays_low(r),
        |r, _| convex_profiles_when_developed(r),
        |r, _| inflection_when_developing(r),
        |r, e| surface_density_shifts_in_the_half_cycle(r, e.surface),
        |r, e| projection_overestimates_as_voids_open(r, e.surface),
        |r, _| wall_slows_the_large_grains(r),
        |r, e| hiding_follows_egiazaroff(r, e.onset),
    ];
    let always: [Row; 5] = [
        |r, _| shields_against_tanaka_thu(r),
        |r, e| uniform_transport_against_formulas(r, e.transport),
        |r, e| excursions_within_the_domain(r, e.excursions),
        |r, _| overlaps_within_the_guard(r),
        |r, _| fluid_share_of_the_cost(r),
    ];
    let graded = runs[0].names.len() > 1;
    let claims = sorting.iter().filter(|_| graded).chain(&always);
    claims.filter_map(|claim| claim(&Runs(runs), e)).collect()
}
