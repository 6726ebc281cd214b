//! The report's rows on constructed beds: each row of the paper's claims passes on a bed
//! built by hand to show the claim and fails on its control, a bed mixed at random or a bed
//! that shows nothing, so that no row passes whatever the bed does. Four members each, so a
//! row is judged by its two-standard-error rule; the numbers are exact or far from the rows'
//! thresholds (at least a factor 2), so no tolerance is at stake.

use super::bed_load;
use super::calibration::{shields_against_tanaka_thu, uniform_transport_against_formulas};
use super::density::{
    layers_from_the_top, projection_overestimates_as_voids_open, surface_density_shifts_in_the_half_cycle, Layering,
    SurfaceDensity,
};
use super::excursion::{self, excursions_within_the_domain, Excursions};
use super::flow::tanaka_thu;
use super::load::{positions, Run};
use super::observe::Evidence;
use super::onset::{hiding_follows_egiazaroff, Onset};
use super::rise::{grading_levels_off, large_centroid_fluctuates_most, small_fall_and_large_rise};
use super::sanity::{fluid_share_of_the_cost, overlaps_within_the_guard};
use super::transport::{transport_shifts_to_the_large, transport_slants_upward, Transport};
use super::velocity::{
    convex_profiles_when_developed, inflection_when_developing, sheet_reaches_five_diameters_down,
    small_grains_fastest, small_profile_stays_low, wall_slows_the_large_grains,
};
use super::verdict::{Observation, Runs};
use crate::case::Case;
use crate::run::coupled::surface_elevation;
use crate::run::snapshots::{self, Snapshot};
use std::f64::consts::PI;

/// Grains on a lattice of 6 × 4 columns 0.01 m apart, 16 levels each; level k's centre at
/// 3 mm + k × 0.5 d at t = 0 and k × 1 d later (the sheet dilated), so the top level lies
/// 7.5 d above the initial surface once the flow runs. Layered: levels 0–7 small, 8–11
/// middle, 12–15 large; mixed: the same counts at random (seeded). Every grain moves at
/// u = 0.05 exp((y/d + `deeper`)/2) m/s, reversed in the second half of each period (a
/// larger `deeper` moves the sheet's bottom down by as many d).
fn sheet_run(layered: bool, seed: u64, deeper: f64) -> Run {
    let quick = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/quick.toml")).unwrap();
    let case = Case::parse(&quick).unwrap();
    let (d, period) = (5.15e-3, 5.0);
    let grain_class = sheet_classes(layered, seed);
    let snapshot = |time: f64, spacing: f64| sheet_snapshot(&grain_class, time, spacing, deeper, period);
    let mut snapshots = vec![snapshot(0.0, 0.5 * d)];
    for stage in 0..2 {
        for phase in [45.0, 90.0, 135.0, 225.0, 270.0, 315.0] {
            snapshots.push(snapshot(period * (stage as f64 + phase / 360.0), d));
        }
    }
    snapshots.push(snapshot(2.0 * period, d));
    let surface = surface_elevation(&positions(&snapshots[0]), case.domain.length, case.domain.width, 0.01);
    Run {
        label: format!("members/{seed:02}"),
        period,
        u_max: 0.85,
        snapshots,
        series: Vec::new(),
        header: Vec::new(),
        names: vec!["small".into(), "middle".into(), "large".into()],
        diameters: vec![5.15e-3, 9.88e-3, 15.60e-3],
        dm: 10.2e-3,
        d,
        surface,
        budget: None,
        fluid: Vec::new(),
        column_alpha: Vec::new(),
        column_top: None,
        cost: None,
        case,
    }
}

/// The classes of [`sheet_run`]'s grains, column by column (24 columns of 16 levels, lowest
/// first): levels 0–7 small, 8–11 middle, 12–15 large where `layered`, else each column the
/// same counts shuffled by a generator seeded with `seed`.
fn sheet_classes(layered: bool, seed: u64) -> Vec<u16> {
    let mut classes: Vec<u16> = (0..16)
        .map(|k| {
            if k < 8 {
                0
            } else if k < 12 {
                1
            } else {
                2
            }
        })
        .collect();
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut grain_class = Vec::new();
    for _ in 0..24 {
        if !layered {
            for i in (1..classes.len()).rev() {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                classes.swap(i, (state >> 33) as usize % (i + 1));
            }
        }
        grain_class.extend(classes.iter().copied());
    }
    grain_class
}

/// [`sheet_run`]'s snapshot at `time` (s) of the grains of classes `grain_class`, its levels
/// `spacing` m apart, moving at u = 0.05 exp((y/d + `deeper`)/2) m/s, reversed in the second
/// half of each period of `period` s.
fn sheet_snapshot(grain_class: &[u16], time: f64, spacing: f64, deeper: f64, period: f64) -> Snapshot {
    let d = 5.15e-3;
    let n = grain_class.len();
    let (mut x, mut y, mut z, mut u) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let sign = if (time / period).fract() < 0.5 { 1.0 } else { -1.0 };
    for column in 0..24 {
        for level in 0..16 {
            x.push(0.005 + 0.01 * (column / 4) as f64);
            z.push(0.005 + 0.01 * (column % 4) as f64);
            let height = 0.003 + level as f64 * spacing;
            y.push(height);
            let above = (height - (0.003 + 15.0 * 0.5 * d)) / d;
            u.push(sign * 0.05 * ((above + deeper) / 2.0).exp());
        }
    }
    Snapshot {
        header: snapshots::Header {
            time,
            step: 0,
            particles: n,
            classes: vec!["small".into(), "middle".into(), "large".into()],
            diameters: vec![5.15e-3, 9.88e-3, 15.60e-3],
            fields: vec!["position".into(), "velocity".into()],
        },
        class: grain_class.to_vec(),
        fields: vec![[x, y, z], [u, vec![0.0; n], vec![0.0; n]]],
    }
}

/// [`sheet_run`] with the sheet's bottom at about y/d = −2.5.
fn constructed_run(layered: bool, seed: u64) -> Run {
    sheet_run(layered, seed, 0.0)
}

/// Four members of the constructed bed.
fn members(layered: bool) -> Vec<Run> {
    (1..=4).map(|seed| constructed_run(layered, seed)).collect()
}

/// Evidence of the centroids, the small class's lead and the layering (the rest empty).
fn sorting<'a>(
    rises: &'a [Vec<(f64, f64)>],
    fastest: &'a [Option<f64>],
    layers: &'a [Layering],
    transport: &'a [Vec<Transport>],
) -> Evidence<'a> {
    Evidence {
        rises,
        fastest,
        layers,
        surface: &[],
        transport,
        onset: None,
        excursions: &[],
    }
}

/// A sorted bed's centroids (small down 0.5 d by t/T = 1 and a little more by 2, large up
/// 0.8 d then 0.1 d more), its lead of the small class, its layering and its transport
/// (small falling, large rising between the stages) pass Fig. 5's, Fig. 9's, Fig. 12's and
/// Fig. 13's rows; a mixed bed whose numbers scatter about zero, member by member, fails each.
#[test]
fn the_sorting_rows_pass_a_sorted_bed_and_fail_a_mixed_one() {
    let runs = members(true);
    let jitter = |m: usize| 0.01 * (m as f64 - 1.5);
    let rises: Vec<Vec<(f64, f64)>> = (0..4)
        .map(|m| vec![(-0.5 + jitter(m), -0.55), (0.1, 0.2), (0.8 + jitter(m), 0.9)])
        .collect();
    let mixed_rises: Vec<Vec<(f64, f64)>> = (0..4)
        .map(|m| vec![(jitter(m), 2.0 * jitter(m)), (0.0, 0.0), (-jitter(m), 0.0)])
        .collect();
    let layering = |share: [f64; 3], rise: [f64; 3]| Layering {
        share_change: share.to_vec(),
        rise: rise.to_vec(),
    };
    let layered: Vec<Layering> = (0..4)
        .map(|m| layering([-0.2 + jitter(m), 0.05, 0.15], [-0.6, 0.2 + jitter(m), 0.9]))
        .collect();
    let mixed: Vec<Layering> = (0..4)
        .map(|m| layering([jitter(m), -jitter(m), 0.0], [jitter(m), 0.0, -jitter(m)]))
        .collect();
    let stages = |small: [f64; 2], large: [f64; 2]| -> Vec<Transport> {
        let t = |q: [f64; 2]| Transport {
            q,
            phi: q,
            phi_sqrt: q,
            shields: 0.3,
        };
        vec![t(small), t([1.0, 1.0]), t(large)]
    };
    let shifting: Vec<Vec<Transport>> = (0..4).map(|m| stages([3.0 + jitter(m), 2.0], [1.0, 2.0])).collect();
    let even: Vec<Vec<Transport>> = (0..4)
        .map(|m| stages([2.0 + jitter(m), 2.0], [2.0, 2.0 + jitter(m)]))
        .collect();
    let lead: Vec<Option<f64>> = (0..4).map(|m| Some(0.02 + 0.001 * m as f64)).collect();
    let no_lead: Vec<Option<f64>> = (0..4).map(|m| Some(jitter(m))).collect();
    let sorted = sorting(&rises, &lead, &layered, &shifting);
    let unsorted = sorting(&mixed_rises, &no_lead, &mixed, &even);
    let rows: [fn(&Runs, &Evidence) -> Option<Observation>; 5] = [
        |r, e| small_fall_and_large_rise(r, e.rises),
        |r, e| grading_levels_off(r, e.rises),
        |r, e| layers_from_the_top(r, e.layers),
        |r, e| transport_shifts_to_the_large(r, e.transport),
        |r, e| small_grains_fastest(r, e.fastest),
    ];
    for row in rows {
        let o = row(&Runs(&runs), &sorted).unwrap();
        assert!(o.matches, "{}: {}", o.paper, o.shown);
        let o = row(&Runs(&runs), &unsorted).unwrap();
        assert!(!o.matches, "{}: {}", o.paper, o.shown);
    }
}

/// A sheet moving down to y/d ≈ −5.5 reaches the paper's depth; one whose bottom lies at
/// about −2.5 does not.
#[test]
fn the_sheet_depth_row_needs_a_deep_moving_layer() {
    let deep: Vec<Run> = (1..=4).map(|seed| sheet_run(true, seed, 3.0)).collect();
    let o = sheet_reaches_five_diameters_down(&Runs(&deep)).unwrap();
    assert!(o.matches, "{}", o.shown);
    let o = sheet_reaches_five_diameters_down(&Runs(&members(true))).unwrap();
    assert!(!o.matches, "{}", o.shown);
}

/// Centroid series (series.csv's heights every T/100 over two periods) where the large
/// class swings 3 mm about its trend and the others 0.5 mm pass Fig. 5's fluctuation row;
/// the same swing for every class fails it.
#[test]
fn the_large_centroid_must_swing_most() {
    let with_series = |amplitude: [f64; 3]| -> Vec<Run> {
        (1..=4)
            .map(|seed| {
                let mut r = constructed_run(true, seed);
                r.header = ["time_s", "height_small_m", "height_middle_m", "height_large_m"]
                    .map(String::from)
                    .to_vec();
                r.series = (0..=200)
                    .map(|k| {
                        let t = 0.05 * k as f64;
                        let swing = (2.0 * PI * t / 2.5 + seed as f64).sin();
                        let mut row = vec![t];
                        row.extend(amplitude.iter().map(|a| 0.02 + 1e-4 * t + a * swing));
                        row
                    })
                    .collect();
                r
            })
            .collect()
    };
    let o = large_centroid_fluctuates_most(&Runs(&with_series([5e-4, 5e-4, 3e-3]))).unwrap();
    assert!(o.matches, "{}", o.shown);
    let o = large_centroid_fluctuates_most(&Runs(&with_series([1e-3, 1e-3, 1e-3]))).unwrap();
    assert!(!o.matches, "{}", o.shown);
}

/// Evidence with the given transport, onsets and surface densities (the rest empty).
fn evidence<'a>(
    transport: &'a [Vec<Transport>],
    onset: Option<&'a [Onset]>,
    surface: &'a [SurfaceDensity],
) -> Evidence<'a> {
    Evidence {
        rises: &[],
        fastest: &[],
        layers: &[],
        surface,
        transport,
        onset,
        excursions: &[],
    }
}

/// The layered bed's small grains stay below y/d = 0 at φ = 2π/8, so its profile does not
/// reach 4 d; the mixed bed's reach the top of the sheet, 7.5 d.
#[test]
fn the_small_profile_stays_low_on_a_layered_bed_only() {
    let (layered, mixed) = (members(true), members(false));
    assert!(small_profile_stays_low(&Runs(&layered)).unwrap().matches);
    let o = small_profile_stays_low(&Runs(&mixed)).unwrap();
    assert!(!o.matches, "{}", o.shown);
}

/// The constructed sheet's profile, u ∝ exp(y/2d), is upward convex at every phase, and
/// its classes share their velocity range only where they share their heights: on the
/// layered bed they do not, on the mixed one they do.
#[test]
fn an_exponential_sheet_is_upward_convex_and_layers_split_the_velocity_range() {
    let (layered, mixed) = (members(true), members(false));
    let o = convex_profiles_when_developed(&Runs(&mixed)).unwrap();
    assert!(o.matches, "{}", o.shown);
    let o = convex_profiles_when_developed(&Runs(&layered)).unwrap();
    assert!(!o.matches, "{}", o.shown);
    let o = inflection_when_developing(&Runs(&mixed)).unwrap();
    assert!(!o.matches, "an exponential has no inflection: {}", o.shown);
}

/// The wall and the central region of the constructed bed move alike, so the wall does not
/// slow the large grains (the row's control).
#[test]
fn a_bed_whose_regions_move_alike_shows_no_wall_lag() {
    let layered = members(true);
    let o = wall_slows_the_large_grains(&Runs(&layered)).unwrap();
    assert!(!o.matches, "{}", o.shown);
}

/// Transport rates per class (Φ in the developing stage, Ψ_k falling with size).
fn rates(phi: [f64; 3]) -> Vec<Transport> {
    phi.iter()
        .zip([0.53, 0.28, 0.17])
        .map(|(&p, shields)| Transport {
            q: [p; 2],
            phi: [p; 2],
            phi_sqrt: [p; 2],
            shields,
        })
        .collect()
}

/// Φ falling from the small to the large class slants upward against Ψ_k; the same Φ for
/// every class (a bed where size does not matter) does not.
#[test]
fn the_transport_slants_upward_only_where_the_small_class_moves_most() {
    let runs = members(true);
    let slanted: Vec<Vec<Transport>> = (0..4).map(|m| rates([0.9 + 0.01 * m as f64, 0.3, 0.1])).collect();
    assert!(
        transport_slants_upward(&Runs(&runs), evidence(&slanted, None, &[]).transport)
            .unwrap()
            .matches
    );
    let flat: Vec<Vec<Transport>> = (0..4)
        .map(|m| rates([0.3 + 0.01 * (m as f64 - 1.5), 0.3, 0.3]))
        .collect();
    assert!(
        !transport_slants_upward(&Runs(&runs), evidence(&flat, None, &[]).transport)
            .unwrap()
            .matches
    );
}

/// Onsets whose critical shear rises with size, within the hiding factor, follow
/// Egiazaroff; equal onsets (the same τ_c for every class) do not rise and fail.
#[test]
fn equal_onsets_fail_the_hiding_row() {
    let runs = members(true);
    let rising: Vec<Onset> = (0..4)
        .map(|m| Onset {
            off_curve: 1.2,
            rise: 0.3 + 0.01 * m as f64,
        })
        .collect();
    assert!(
        hiding_follows_egiazaroff(&Runs(&runs), evidence(&[], Some(&rising), &[]).onset)
            .unwrap()
            .matches
    );
    let equal: Vec<Onset> = (0..4)
        .map(|m| Onset {
            off_curve: 1.17,
            rise: 0.01 * (m as f64 - 1.5),
        })
        .collect();
    assert!(
        !hiding_follows_egiazaroff(&Runs(&runs), evidence(&[], Some(&equal), &[]).onset)
            .unwrap()
            .matches
    );
}

/// A surface density per stage and phase: `small` and `large` fractions at 2π/8 and 6π/8,
/// the 3-D slice a fixed 0.3 below the projection's total less `gap` per stage.
fn surface(small: [f64; 2], large: [f64; 2], over: [f64; 2]) -> SurfaceDensity {
    let at = |p: usize, stage: usize| {
        let k = usize::from(p == 2);
        let (s, l) = (small[k], large[k]);
        let projection = vec![s, 0.2, l];
        let slice = vec![s - over[stage], 0.2, l];
        (projection, slice)
    };
    SurfaceDensity {
        projection: std::array::from_fn(|stage| std::array::from_fn(|p| at(p, stage).0)),
        slice: std::array::from_fn(|stage| std::array::from_fn(|p| at(p, stage).1)),
    }
}

/// The small class's surface share falling and the large class's rising over the half
/// cycle passes Fig. 10's row; a bed whose surface does not change fails it. A projection
/// that overestimates more once developed passes the overestimation row; one that
/// overestimates alike in both stages fails it.
#[test]
fn the_surface_rows_need_a_changing_surface() {
    let runs = members(true);
    let shifting: Vec<SurfaceDensity> = (0..4)
        .map(|m| surface([0.4, 0.3 - 0.01 * m as f64], [0.2, 0.3], [0.05, 0.15]))
        .collect();
    let e = evidence(&[], None, &shifting);
    assert!(
        surface_density_shifts_in_the_half_cycle(&Runs(&runs), e.surface)
            .unwrap()
            .matches
    );
    assert!(
        projection_overestimates_as_voids_open(&Runs(&runs), e.surface)
            .unwrap()
            .matches
    );
    let still: Vec<SurfaceDensity> = (0..4)
        .map(|m| surface([0.3, 0.3 + 0.001 * (m as f64 - 1.5)], [0.3, 0.3], [0.1, 0.1]))
        .collect();
    let e = evidence(&[], None, &still);
    assert!(
        !surface_density_shifts_in_the_half_cycle(&Runs(&runs), e.surface)
            .unwrap()
            .matches
    );
    assert!(
        !projection_overestimates_as_voids_open(&Runs(&runs), e.surface)
            .unwrap()
            .matches
    );
}

/// A uniform bed carrying 1.1 times Madsen & Grant's rate in both stages matches the paper's
/// calibration; one carrying 3 times it does not. Under a steady current (U_max = 0) the
/// unidirectional formulas judge it: 0.9 of Meyer-Peter & Müller passes, a tenth fails.
#[test]
fn the_calibration_row_holds_a_uniform_bed_to_its_formula() {
    let uniform = |u_max: f64| -> Vec<Run> {
        (1..=4)
            .map(|seed| {
                let mut r = constructed_run(true, seed);
                r.names = vec!["mean".into()];
                r.diameters = vec![10.2e-3];
                r.u_max = u_max;
                r
            })
            .collect()
    };
    let carrying = |phi: f64, phi_sqrt: f64| -> Vec<Vec<Transport>> {
        (0..4)
            .map(|m| {
                let wobble = 1.0 + 0.01 * (m as f64 - 1.5);
                vec![Transport {
                    q: [1.0; 2],
                    phi: [phi * wobble; 2],
                    phi_sqrt: [phi_sqrt * wobble; 2],
                    shields: 0.27,
                }]
            })
            .collect()
    };
    let mg = bed_load::madsen_grant(0.27);
    let mpm = bed_load::meyer_peter_muller(0.27);
    let wave = uniform(0.85);
    let judge = |runs: &[Run], t: &[Vec<Transport>]| {
        uniform_transport_against_formulas(&Runs(runs), evidence(t, None, &[]).transport)
            .unwrap()
            .matches
    };
    assert!(judge(&wave, &carrying(1.1 * mg, 0.0)));
    assert!(!judge(&wave, &carrying(3.0 * mg, 0.0)));
    let steady = uniform(0.0);
    assert!(judge(&steady, &carrying(0.0, 0.9 * mpm)));
    assert!(!judge(&steady, &carrying(0.0, 0.1 * mpm)));
}

/// A run whose bed shear peaks at Tanaka & Thu's estimate for the paper's flow matches the
/// paper's Shields number; one whose peak is 30 % lower does not.
#[test]
fn the_shields_row_compares_the_runs_own_peak_with_tanaka_and_thu() {
    let peaking = |scale: f64| -> Vec<Run> {
        (1..=4)
            .map(|seed| {
                let mut r = constructed_run(true, seed);
                let fw = tanaka_thu(&r);
                let tau = 0.5 * fw * r.u_max * r.u_max * r.case.fluid.density * scale * (1.0 + 0.001 * seed as f64);
                r.header = ["time_s", "bed_shear_Pa"].map(String::from).to_vec();
                r.series = (0..=200)
                    .map(|k| {
                        let t = 0.05 * k as f64;
                        vec![t, tau * (2.0 * PI * t / r.period).sin()]
                    })
                    .collect();
                r
            })
            .collect()
    };
    let o = shields_against_tanaka_thu(&Runs(&peaking(1.0))).unwrap();
    assert!(o.matches, "{}", o.shown);
    let o = shields_against_tanaka_thu(&Runs(&peaking(0.7))).unwrap();
    assert!(!o.matches, "{}", o.shown);
}

/// Runs whose largest overlap stayed within the guard and whose fluid was cheap pass the
/// sanity bounds; one run past the guard, or one whose fluid took most of its time, fails.
#[test]
fn one_run_past_a_bound_fails_the_sanity_row() {
    let costing = |last: (f64, f64)| -> Vec<Run> {
        (1..=4)
            .map(|seed| {
                let mut r = constructed_run(true, seed);
                r.cost = Some(if seed == 4 { last } else { (0.1, 0.01) });
                r
            })
            .collect()
    };
    let fine = costing((0.12, 0.02));
    assert!(overlaps_within_the_guard(&Runs(&fine)).unwrap().matches);
    assert!(fluid_share_of_the_cost(&Runs(&fine)).unwrap().matches);
    let past = costing((0.3, 0.7));
    assert!(!overlaps_within_the_guard(&Runs(&past)).unwrap().matches);
    assert!(!fluid_share_of_the_cost(&Runs(&past)).unwrap().matches);
}

/// Surface grains whose furthest travel stays below L in every run pass the excursion
/// bound; one run with a grain carried 1.1 L fails it.
#[test]
fn one_grain_beyond_the_length_fails_the_excursion_bound() {
    let runs = members(true);
    let travelled = |last: f64| -> Vec<Excursions> {
        (0..4)
            .map(|m| Excursions {
                classes: (0..3)
                    .map(|c| excursion::ClassTravel {
                        count: 100,
                        median: 0.01,
                        p90: 0.02,
                        p99: 0.03,
                        largest: if m == 3 && c == 0 { last } else { 0.04 },
                    })
                    .collect(),
                furthest: None,
            })
            .collect()
    };
    let within = travelled(0.05);
    let e = Evidence {
        excursions: &within,
        ..evidence(&[], None, &[])
    };
    assert!(
        excursions_within_the_domain(&Runs(&runs), e.excursions)
            .unwrap()
            .matches
    );
    let beyond = travelled(1.1 * runs[0].case.domain.length);
    let e = Evidence {
        excursions: &beyond,
        ..evidence(&[], None, &[])
    };
    assert!(
        !excursions_within_the_domain(&Runs(&runs), e.excursions)
            .unwrap()
            .matches
    );
}
