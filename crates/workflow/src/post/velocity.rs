//! Figs. 9 (wall layer) and 14 (central region): the phase-averaged streamwise velocity of
//! each class against y/d, its table and charts, and the report's rows on the profiles'
//! shape (§4.2, §4.3) and on the wall's lag behind the central region (§4.4).

use super::load::{Run, STAGE_FILES};
use super::profile_shape;
use super::stats::{across, band, bin_centre, bin_of, measured, minus, of_members, pm};
use super::verdict::{judged, Group, Observation, Runs, Test};
use crate::charts::{self, Panel, Style};
use crate::run::snapshots::Snapshot;
use crate::table::Csv;
use anyhow::Result;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Figs. 9 (wall layer) and 14 (central region): the phase-averaged streamwise velocity of
/// each class against y/d at φ = 45°, 90°, 135°, per stage. Returns, per member, the small
/// class's lead at the same heights in the wall layer at φ = 2π/8 in the developing stage
/// ([`small_lead`]).
pub(super) fn velocity_profiles(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Option<f64>>> {
    let mut leads = vec![None; runs.len()];
    for (figure, region) in [(9, "wall layer"), (14, "central region")] {
        let mut csv = Csv::new([
            "member",
            "stage",
            "phase_deg",
            "class",
            "y_over_d",
            "mean_u_m_s",
            "samples",
        ]);
        for (stage, stage_file) in STAGE_FILES.iter().enumerate() {
            let mut panels = Vec::new();
            for phase in [45.0, 90.0, 135.0] {
                let measured: Vec<(VelocityProfile, usize)> = runs
                    .iter()
                    .map(|r| member_velocity(r, figure == 9, stage, phase))
                    .collect();
                if figure == 9 && stage == 0 && phase == 45.0 {
                    for (lead, (profile, _)) in leads.iter_mut().zip(&measured) {
                        *lead = small_lead(profile);
                    }
                }
                velocity_rows(&mut csv, runs, stage, phase, &measured);
                panels.push(velocity_panel(runs, (figure, region), phase, &measured));
            }
            let name = format!("fig{figure}_velocity_{stage_file}.png");
            charts::draw(&out.join(&name), &panels, 3, (520, 440))?;
            files.push(name);
        }
        let name = format!("fig{figure}_velocity.csv");
        csv.write(&out.join(&name))?;
        files.push(name);
    }
    Ok(leads)
}

/// One member's velocity profile ([`velocity_profile`]): per class, (y/d, mean u, samples).
type VelocityProfile = Vec<Vec<(f64, f64, usize)>>;

/// Member `r`'s velocity profile in `stage` at `phase` (degrees) of the grains in the wall
/// layer (`wall`) or the central region, and the number of snapshots it averages: those of
/// both half cycles, the second with u's sign flipped ([`Run::phase_sign`]).
fn member_velocity(r: &Run, wall: bool, stage: usize, phase: f64) -> (VelocityProfile, usize) {
    let chosen: Vec<(&Snapshot, f64)> = r
        .in_stage(stage)
        .into_iter()
        .filter_map(|s| r.phase_sign(s.header.time, phase).map(|sign| (s, sign)))
        .collect();
    let grains = chosen.iter().flat_map(|&(s, sign)| {
        let x = s.field("position").expect("positions");
        let v = s.field("velocity").expect("velocities");
        (0..s.header.particles).filter_map(move |i| {
            let keep = if wall {
                r.wall_layer(x[2][i])
            } else {
                r.central(x[2][i])
            };
            keep.then(|| (s.class[i] as usize, r.y_over_d(x[1][i]), sign * v[0][i]))
        })
    });
    (velocity_profile(grains, r.names.len(), r.bin()), chosen.len())
}

/// Figs. 9, 14's measure: the mean streamwise velocity per class and height bin ([`bin_of`],
/// `bin` d thick) of the grains `(class, y/d, u)`: per class, (bin centre in y/d, mean u,
/// samples).
fn velocity_profile(
    grains: impl IntoIterator<Item = (usize, f64, f64)>,
    classes: usize,
    bin: f64,
) -> Vec<Vec<(f64, f64, usize)>> {
    let mut sums: Vec<BTreeMap<i64, (f64, usize)>> = vec![BTreeMap::new(); classes];
    for (c, y, u) in grains {
        let e = sums[c].entry(bin_of(y, bin)).or_insert((0.0, 0));
        e.0 += u;
        e.1 += 1;
    }
    sums.iter()
        .map(|m| {
            m.iter()
                .map(|(&b, &(s, n))| (bin_centre(b, bin), s / n as f64, n))
                .collect()
        })
        .collect()
}

/// The rows of Figs. 9, 14's table for `stage` and `phase`: per member and class, a row per
/// height bin.
fn velocity_rows(csv: &mut Csv, runs: &[Run], stage: usize, phase: f64, measured: &[(VelocityProfile, usize)]) {
    for (r, (profile, _)) in runs.iter().zip(measured) {
        for (c, pts) in profile.iter().enumerate() {
            for &(y, u, n) in pts {
                csv.row([
                    r.label.clone(),
                    stage.to_string(),
                    phase.to_string(),
                    runs[0].names[c].clone(),
                    format!("{y:.3}"),
                    format!("{u:.6e}"),
                    n.to_string(),
                ]);
            }
        }
    }
}

/// The panel of Fig. `figure` (of the `region`) at `phase`: each class's band over the
/// members.
fn velocity_panel(
    runs: &[Run],
    (figure, region): (u32, &str),
    phase: f64,
    measured: &[(VelocityProfile, usize)],
) -> Panel {
    let first = &runs[0];
    let mut per_class: Vec<Vec<Vec<(f64, f64)>>> = vec![Vec::new(); first.names.len()];
    for (profile, _) in measured {
        for (c, pts) in profile.iter().enumerate() {
            per_class[c].push(pts.iter().map(|&(y, u, _)| (y, u)).collect());
        }
    }
    let chosen: usize = measured.iter().map(|m| m.1).sum();
    Panel {
        title: format!(
            "Fig. {figure}: {region}, φ = {phase:.0}°, {chosen} snapshot(s){}",
            of_members(runs)
        ),
        x_label: "mean streamwise velocity u (m/s)".into(),
        y_label: "y / d from the initial surface".into(),
        series: first
            .names
            .iter()
            .enumerate()
            .flat_map(|(c, n)| band(n, c, &across(&per_class[c]), true, Style::LinePoints))
            .collect(),
        ..Panel::default()
    }
}

/// Fig. 9's observation: how much faster the small class (class 0) moves than the faster of
/// the others at the same heights, m/s: the mean over the height bins where every class has
/// grains of u_small − max(u_others). None without such a bin.
fn small_lead(profile: &[Vec<(f64, f64, usize)>]) -> Option<f64> {
    let at = |c: usize, y: f64| profile[c].iter().find(|p| (p.0 - y).abs() < 1e-9).map(|p| p.1);
    let leads: Vec<f64> = profile
        .first()?
        .iter()
        .filter_map(|&(y, u_small, _)| {
            let others: Option<Vec<f64>> = (1..profile.len()).map(|c| at(c, y)).collect();
            let fastest = others?.into_iter().fold(f64::NEG_INFINITY, f64::max);
            Some(u_small - fastest)
        })
        .collect();
    (!leads.is_empty()).then(|| leads.iter().sum::<f64>() / leads.len() as f64)
}

/// A bin of a phase-averaged profile counts in the shape rows when it holds this many grain
/// samples (grains × snapshots): fewer say more about one grain than about the class.
const MIN_SAMPLES: usize = 5;

/// Each member's wall-layer (`wall`) or central-region velocity profile in `stage` at
/// `phase` (degrees), over both half cycles ([`member_velocity`]).
fn profiles(runs: &Runs, wall: bool, stage: usize, phase: f64) -> Vec<VelocityProfile> {
    runs.0
        .iter()
        .map(|r| member_velocity(r, wall, stage, phase).0)
        .collect()
}

/// Fig. 9: the small grains move fastest in the accelerating phase.
pub(super) fn small_grains_fastest(runs: &Runs, fastest: &[Option<f64>]) -> Option<Observation> {
    let lead: Vec<f64> = fastest.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    Some(judged(
        Group::Claims,
        "The small grains move fastest in the accelerating phase",
        format!(
            "wall layer, developing stage, φ = 2π/8: u_small less the faster other class at the same heights {} m/s \
             ({} of {} run(s) with heights all classes share)",
            pm(&lead, ""),
            lead.iter().filter(|v| v.is_finite()).count(),
            runs.0.len()
        ),
        &[Test::mean(lead.clone())],
        "fig9_velocity_developing.png",
    ))
}

/// §4.2: "the layer occupied by small particles at the bottom of the sheetflow layer (−5.0 <
/// y/d < 0.0)": the sheet flow reaches down to about y/d = −5 at the crests. The moving
/// layer's bottom is the lowest height bin of the wall layer's phase-averaged profile of all
/// classes at φ = 4π/8 (both crests) in the fully developed stage from which every bin above
/// moves faster than `post.onset_speed` √((s − 1) g d) ([`profile_shape::moving_bottom`]);
/// it must lie below y/d = −4, within a diameter of −5.
pub(super) fn sheet_reaches_five_diameters_down(runs: &Runs) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let r = &runs.0[0];
    let s = r.case.grains.density / r.case.fluid.density;
    let speed = r.case.post.onset_speed * ((s - 1.0) * r.case.domain.gravity * r.d).sqrt();
    let bottom: Vec<f64> = profiles(runs, true, 1, 90.0)
        .iter()
        .map(|p| profile_shape::moving_bottom(&profile_shape::pooled(p), speed, MIN_SAMPLES, r.bin()))
        .collect();
    if !measured(&bottom) {
        return None;
    }
    let floor = -r.surface / r.d;
    Some(judged(
        Group::Claims,
        "§4.2: the sheet-flow layer reaches down to about y/d = −5 at the crests",
        format!(
            "bottom of the layer moving faster than {speed:.3} m/s, wall layer, φ = 4π/8, fully developed stage: {} \
             (the floor at {floor:.1} d)",
            pm(&bottom, " d")
        ),
        &[Test::mean(bottom.iter().map(|b| -4.0 - b).collect())],
        "fig9_velocity_developed.png",
    ))
}

/// Fig. 9, fully developed stage (§4.3): "in the accelerating phase (φ = 2π/8), the velocity
/// profile of small particle does not reach the upper layer (y/d > 4.0)": the height below
/// which 95 % of the small grains of the wall layer lie at that phase
/// ([`profile_shape::reach`]) is below 4 d.
pub(super) fn small_profile_stays_low(runs: &Runs) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let bin = runs.0[0].bin();
    let top: Vec<f64> = profiles(runs, true, 1, 45.0)
        .iter()
        .map(|p| profile_shape::reach(&p[0], 0.95, bin))
        .collect();
    if !measured(&top) {
        return None;
    }
    Some(judged(
        Group::Claims,
        "Fig. 9, fully developed stage, φ = 2π/8: the small class's profile does not reach y/d > 4",
        format!(
            "height below which 95 % of the small grains lie, wall layer: {}",
            pm(&top, " d")
        ),
        &[Test::mean(top.iter().map(|t| 4.0 - t).collect())],
        "fig9_velocity_developed.png",
    ))
}

/// Fig. 9, fully developed stage (§4.3): "At the maximum velocity phase (φ = 4/8π), an
/// upward convex velocity profile is formed, and all classes of particles move almost in the
/// same velocity range. [...] In the decelerating phase (φ = 6/8π), the upward convex
/// velocity profile is also evident." The wall layer's profile of all classes has a positive
/// chord gap at both phases ([`profile_shape::chord_gap`]), and at φ = 4π/8 the classes'
/// velocity ranges share more than half of their joint span
/// ([`profile_shape::range_overlap`]).
pub(super) fn convex_profiles_when_developed(runs: &Runs) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let gap = |phase: f64| -> Vec<f64> {
        profiles(runs, true, 1, phase)
            .iter()
            .map(|p| profile_shape::chord_gap(&profile_shape::pooled(p), MIN_SAMPLES))
            .collect()
    };
    let overlap: Vec<f64> = profiles(runs, true, 1, 90.0)
        .iter()
        .map(|p| profile_shape::range_overlap(p, MIN_SAMPLES))
        .collect();
    let (crest, decelerating) = (gap(90.0), gap(135.0));
    if !measured(&crest) && !measured(&decelerating) {
        return None;
    }
    Some(judged(
        Group::Claims,
        "Fig. 9, fully developed stage: upward-convex profiles at φ = 4π/8 and 6π/8, all classes in about the same \
         velocity range at 4π/8",
        format!(
            "wall layer, all classes: chord gap at 4π/8 {}, at 6π/8 {}; share of the joint velocity span all classes \
             cover at 4π/8 {}",
            pm(&crest, ""),
            pm(&decelerating, ""),
            pm(&overlap, "")
        ),
        &[
            Test::mean(crest),
            Test::mean(decelerating),
            Test::mean(overlap.iter().map(|o| o - 0.5).collect()),
        ],
        "fig9_velocity_developed.png",
    ))
}

/// Fig. 9, developing stage (§4.3): "with focusing on the phase (φ = 4/8π), [...] the
/// velocity profile of particle has an inflection point in the developing stage of
/// grading": the wall layer's profile of all classes bends one way below its middle and the
/// other way above ([`profile_shape::half_gaps`] of opposite signs: −g_lower g_upper > 0).
pub(super) fn inflection_when_developing(runs: &Runs) -> Option<Observation> {
    let halves: Vec<(f64, f64)> = profiles(runs, true, 0, 90.0)
        .iter()
        .map(|p| profile_shape::half_gaps(&profile_shape::pooled(p), MIN_SAMPLES))
        .collect();
    let product: Vec<f64> = halves.iter().map(|(lo, hi)| -lo * hi).collect();
    if !measured(&product) {
        return None;
    }
    Some(judged(
        Group::Claims,
        "Fig. 9, developing stage, φ = 4π/8: the velocity profile has an inflection point",
        format!(
            "wall layer, all classes: chord gap of the lower half {}, of the upper half {}",
            pm(&halves.iter().map(|h| h.0).collect::<Vec<_>>(), ""),
            pm(&halves.iter().map(|h| h.1).collect::<Vec<_>>(), "")
        ),
        &[Test::mean(product)],
        "fig9_velocity_developing.png",
    ))
}

/// Fig. 14 (§4.4), φ = 2π/8: "The velocities of large and middle particles in the wall
/// neighborhood are smaller than those in the central region, in the developing stage", and
/// "the difference [...] is smaller in the fully-developed stage". Per class, the mean over
/// the height bins both regions have of u_central − u_wall; positive for the middle and the
/// large class in the developing stage, and their mean smaller in the fully developed stage.
pub(super) fn wall_slows_the_large_grains(runs: &Runs) -> Option<Observation> {
    let (names, _, large) = runs.classes();
    let middle = names.len() / 2;
    // Per stage, each member's lag of every class, measured once.
    let lags: Vec<Vec<Vec<f64>>> = (0..=usize::from(runs.developed()))
        .map(|stage| {
            profiles(runs, true, stage, 45.0)
                .iter()
                .zip(profiles(runs, false, stage, 45.0))
                .map(|(wall, central)| (0..names.len()).map(|c| region_lag(&wall[c], &central[c])).collect())
                .collect()
        })
        .collect();
    let lag = |stage: usize, c: usize| -> Vec<f64> { lags[stage].iter().map(|m| m[c]).collect() };
    if !measured(&lag(0, middle)) && !measured(&lag(0, large)) {
        return None;
    }
    let mut tests = vec![Test::mean(lag(0, middle)), Test::mean(lag(0, large))];
    let both = |stage: usize| -> Vec<f64> {
        lag(stage, middle)
            .iter()
            .zip(lag(stage, large))
            .map(|(a, b)| 0.5 * (a + b))
            .collect()
    };
    let mut shown = format!(
        "φ = 2π/8, u_central − u_wall at the same heights, developing stage: {} {} m/s, {} {} m/s",
        names[middle],
        pm(&lag(0, middle), ""),
        names[large],
        pm(&lag(0, large), "")
    );
    if runs.developed() {
        let shrink = minus(&both(0), &both(1));
        let _ = write!(
            shown,
            "; the two classes' mean, developing less fully developed {} m/s",
            pm(&shrink, "")
        );
        tests.push(Test::mean(shrink));
    }
    Some(judged(
        Group::Claims,
        "Fig. 14: large and middle grains move slower in the wall layer than in the central region in the developing \
         stage, less so when fully developed",
        shown,
        &tests,
        "fig14_velocity_developing.png",
    ))
}

/// How much slower a class moves in the wall layer than in the central region: the mean
/// over the height bins both profiles have (each with [`MIN_SAMPLES`]) of u_central − u_wall,
/// m/s; NaN where they share none.
fn region_lag(wall: &[(f64, f64, usize)], central: &[(f64, f64, usize)]) -> f64 {
    let lags: Vec<f64> = wall
        .iter()
        .filter(|w| w.2 >= MIN_SAMPLES)
        .filter_map(|w| {
            central
                .iter()
                .find(|c| (c.0 - w.0).abs() < 1e-9 && c.2 >= MIN_SAMPLES)
                .map(|c| c.1 - w.1)
        })
        .collect();
    if lags.is_empty() {
        f64::NAN
    } else {
        lags.iter().sum::<f64>() / lags.len() as f64
    }
}

#[cfg(test)]
mod tests {
    //! Binning and the small class's lead on hand-placed grains: the bins' edges are exact,
    //! the lead holds to 1e-12 (sums of a few decimal fractions).

    use super::*;

    /// Profiles are binned by half a d from the initial surface, and the small class's lead
    /// is taken at the heights every class has: a small class 0.1 m/s faster than the
    /// faster of two others where all three are, and alone above them, leads by 0.1 m/s.
    #[test]
    fn the_small_class_is_compared_at_the_same_heights() {
        assert_eq!((bin_of(0.0, 0.5), bin_of(0.49, 0.5), bin_of(-0.01, 0.5)), (0, 0, -1));
        assert_eq!((bin_centre(0, 0.5), bin_centre(-1, 0.5)), (0.25, -0.25));
        let grains = [
            (0, 0.1, 0.5),
            (0, 0.2, 0.7),
            (1, 0.3, 0.4),
            (2, 0.4, 0.5),
            (0, -0.3, 0.2),
            (1, -0.2, 0.05),
            (2, -0.4, 0.1),
            (0, 3.0, 2.0),
        ];
        let p = velocity_profile(grains, 3, 0.5);
        assert_eq!(p[0], vec![(-0.25, 0.2, 1), (0.25, 0.6, 2), (3.25, 2.0, 1)]);
        let lead = small_lead(&p).unwrap();
        assert!((lead - 0.1).abs() < 1e-12, "{lead}");
        assert_eq!(
            small_lead(&velocity_profile([(0, 0.1, 1.0), (1, 2.0, 1.0)], 2, 0.5)),
            None
        );
    }
}
