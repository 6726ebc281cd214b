//! Figs. 10–12: each class's volume concentration in 3-D layers (Fig. 12) and the wall
//! slice's projected-area fraction (Figs. 10, 11, measured in [`super::projection`]) per
//! stage, their table and charts, the surface layer's density and the bed's layering, and
//! the report's rows on them (§4.3).

use super::layers::layer_concentration;
use super::load::{grains_of, Run, STAGES, STAGE_FILES};
use super::projection::{slice_concentration, slice_projection};
use super::stats::{across, band, bin_centre, measured, minus, of_members, per_class, pm, ClassMembers};
use super::verdict::{judged, Group, Observation, Runs, Test};
use crate::charts::{self, Panel, Series, Style};
use crate::run::snapshots::Snapshot;
use crate::table::Csv;
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;

/// Figs. 10–12: per class, the volume concentration in 3-D layers of half a d (Fig. 12, each
/// grain with the volume of its part inside each layer) per stage, and the projected-area
/// fraction of the wall slice as seen through the z = 0 wall (Figs. 10, 11) per stage at
/// φ = 45°, 90°, 135°: measured ([`member_density`]), tabled ([`density_table`]) and drawn
/// ([`draw_density`]). Returns each member's [`Layering`].
pub(super) fn number_density(
    runs: &[Run],
    out: &Path,
    files: &mut Vec<String>,
) -> Result<Vec<(Layering, SurfaceDensity)>> {
    let members: Vec<MemberDensity> = runs.iter().map(member_density).collect();
    density_table(&members, &runs[0].names).write(&out.join("fig10_12_number_density.csv"))?;
    files.push("fig10_12_number_density.csv".into());
    draw_density(runs, &members, out, files)?;
    Ok(runs
        .iter()
        .zip(members)
        .map(|(r, m)| {
            let surface = surface_density(&m, r.case.post.top_layers, r.names.len());
            (m.layering, surface)
        })
        .collect())
}

/// The layers of Figs. 10–12: `post.bin` d thick from the initial surface down to the floor and
/// up to the top of the highest grain of the run: (the floor of the lowest layer, m; its
/// index in [`super::stats::bin_of`]'s numbering; the number of layers).
pub(super) fn layers(r: &Run) -> (f64, i64, usize) {
    let w = r.bin() * r.d;
    let lowest = -((r.surface / w).ceil() as i64);
    let top = r
        .snapshots
        .iter()
        .flat_map(|s| s.field("position").expect("positions")[1].iter().copied())
        .fold(0.0, f64::max)
        + 0.5 * r.d3();
    let highest = ((top - r.surface) / w).ceil() as i64;
    (
        r.surface + lowest as f64 * w,
        lowest,
        (highest - lowest).max(1) as usize,
    )
}

/// Fig. 12's 3-D volume concentration of class `c` of member `r` over its whole bed plan
/// L × W in its layers (`n` of them from `base`, m; [`layers`]), averaged over the snapshots
/// `chosen` ([`layer_concentration`]).
pub(super) fn class_concentration(r: &Run, chosen: &[&Snapshot], c: usize, (base, n): (f64, usize)) -> Vec<f64> {
    let (l, width) = (r.case.domain.length, r.width());
    let centres = chosen.iter().flat_map(|s| {
        grains_of(r, s)
            .filter(|g| g.0 == c)
            .map(|g| g.1 - base)
            .collect::<Vec<_>>()
    });
    layer_concentration(centres, 0.5 * r.diameters[c], r.bin() * r.d, n, l * width, chosen.len())
}

/// One member's density profiles in one stage, at the layers' centres `heights` (y/d from
/// the initial surface): per class the 3-D volume concentration, and per phase that has
/// snapshots (45°, 90°, 135°), per class the projected-area fraction of the wall slice.
struct StageDensity {
    heights: Vec<f64>,
    concentration: Vec<Vec<f64>>,
    projection: Vec<(f64, Vec<Vec<f64>>)>,
    /// Per phase of `projection`, per class, the 3-D volume concentration of the same wall
    /// slice in the same snapshots.
    slice: Vec<Vec<Vec<f64>>>,
}

/// One member's density profiles, stage by stage, and its [`Layering`].
struct MemberDensity<'a> {
    label: &'a str,
    stages: Vec<StageDensity>,
    layering: Layering,
}

/// The density profiles of member `r` in each of its stages ([`StageDensity`]) and its
/// layering.
fn member_density(r: &Run) -> MemberDensity<'_> {
    let classes = r.names.len();
    let (base, lowest, n) = layers(r);
    let heights: Vec<f64> = (0..n).map(|j| bin_centre(lowest + j as i64, r.bin())).collect();
    let pixel = 0.1 * r.diameters.iter().copied().fold(f64::INFINITY, f64::min);
    let stages = (0..=r.last_stage().min(1))
        .map(|stage| {
            let chosen = r.in_stage(stage);
            let concentration = (0..classes)
                .map(|c| class_concentration(r, &chosen, c, (base, n)))
                .collect();
            let projection = [45.0, 90.0, 135.0]
                .into_iter()
                .filter_map(|phase| {
                    let at: Vec<&Snapshot> = chosen
                        .iter()
                        .copied()
                        .filter(|s| r.at_phase(s.header.time, phase))
                        .collect();
                    (!at.is_empty()).then(|| (phase, slice_projection(r, &at, base, n, pixel), at))
                })
                .collect::<Vec<_>>();
            let slice = projection
                .iter()
                .map(|(_, _, at)| slice_concentration(r, at, base, n))
                .collect();
            let projection = projection.into_iter().map(|(phase, p, _)| (phase, p)).collect();
            StageDensity {
                heights: heights.clone(),
                concentration,
                projection,
                slice,
            }
        })
        .collect();
    MemberDensity {
        label: &r.label,
        stages,
        layering: layering(r),
    }
}

/// A member's evidence of layering in its last stage against t = 0, per class: the change of
/// its share of the top layers ([`top_shares`]) and the rise of its mean centre height, in d.
#[derive(Clone, Debug)]
pub(super) struct Layering {
    /// Per class, the change of its share of the top layers' volume.
    pub(super) share_change: Vec<f64>,
    /// Per class, the rise of its mean centre height, in d.
    pub(super) rise: Vec<f64>,
}

/// The top layers' composition: each class's share of the volume of the grains `(class,
/// centre height, radius)` whose centres lie above `floor` (m). Zeros where none does.
fn top_shares(grains: impl IntoIterator<Item = (usize, f64, f64)>, floor: f64, classes: usize) -> Vec<f64> {
    let mut volume = vec![0.0; classes];
    for (c, y, r) in grains {
        if y > floor {
            volume[c] += r.powi(3);
        }
    }
    let total: f64 = volume.iter().sum();
    volume
        .iter()
        .map(|v| if total > 0.0 { v / total } else { 0.0 })
        .collect()
}

/// Member `r`'s evidence of layering: its last stage against t = 0 ([`Layering`]).
pub(super) fn layering(r: &Run) -> Layering {
    let classes = r.names.len();
    let start = top_shares(
        grains_of(r, &r.snapshots[0]),
        r.surface_of(&r.snapshots[0]) - r.case.post.top_layers * r.d,
        classes,
    );
    let last = r.in_stage(r.last_stage());
    let mut shares = vec![0.0; classes];
    let mut heights = vec![0.0; classes];
    let initial = mean_heights(r, &r.snapshots[0]);
    for s in &last {
        for (a, b) in shares.iter_mut().zip(top_shares(
            grains_of(r, s),
            r.surface_of(s) - r.case.post.top_layers * r.d,
            classes,
        )) {
            *a += b / last.len() as f64;
        }
        for (a, b) in heights.iter_mut().zip(mean_heights(r, s)) {
            *a += b / last.len() as f64;
        }
    }
    Layering {
        share_change: minus(&shares, &start),
        rise: heights.iter().zip(&initial).map(|(h, h0)| (h - h0) / r.d).collect(),
    }
}

/// Mean centre height per class of a snapshot, m.
fn mean_heights(r: &Run, s: &Snapshot) -> Vec<f64> {
    let (mut sum, mut count) = (vec![0.0; r.names.len()], vec![0usize; r.names.len()]);
    for (c, y, _) in grains_of(r, s) {
        sum[c] += y;
        count[c] += 1;
    }
    sum.iter().zip(&count).map(|(s, &n)| s / n.max(1) as f64).collect()
}

/// The table of Figs. 10–12: a row per member, stage, class and layer, the concentration
/// (phase "all") or a phase's projected-area fraction.
fn density_table(members: &[MemberDensity], names: &[String]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "stage",
        "phase_deg",
        "class",
        "y_over_d",
        "concentration_3d",
        "projected_area_fraction",
    ]);
    for m in members {
        for (stage, d) in m.stages.iter().enumerate() {
            let stage = stage.to_string();
            let y: Vec<String> = d.heights.iter().map(|y| format!("{y:.3}")).collect();
            for (name, values) in names.iter().zip(&d.concentration) {
                for (y, v) in y.iter().zip(values) {
                    csv.row([m.label, &stage, "all", name, y, &format!("{v:.6e}"), ""]);
                }
            }
            for (phase, fractions) in &d.projection {
                let phase = phase.to_string();
                for (name, values) in names.iter().zip(fractions) {
                    for (y, v) in y.iter().zip(values) {
                        csv.row([m.label, &stage, &phase, name, y, "", &format!("{v:.6e}")]);
                    }
                }
            }
        }
    }
    csv
}

/// One member's surface layer (the layers whose centres lie within `post.top_layers` d of
/// the initial surface) per stage and phase (45°, 90°, 135°, NaN where the stage has no
/// snapshot there): per class the wall slice's projected-area fraction and its 3-D volume
/// concentration, each the mean over those layers.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct SurfaceDensity {
    /// The wall slice's projected-area fraction.
    pub(super) projection: PerStagePhase,
    /// The wall slice's 3-D volume concentration.
    pub(super) slice: PerStagePhase,
}

/// Per stage (developing, fully developed) and phase (45°, 90°, 135°), per class.
type PerStagePhase = [[Vec<f64>; 3]; 2];

/// The [`SurfaceDensity`] of a member's density profiles, its surface layers within `half`
/// d of y/d = 0.
fn surface_density(m: &MemberDensity, half: f64, classes: usize) -> SurfaceDensity {
    let empty = || std::array::from_fn(|_| std::array::from_fn(|_| vec![f64::NAN; classes]));
    let (mut projection, mut slice): (PerStagePhase, PerStagePhase) = (empty(), empty());
    for (stage, d) in m.stages.iter().enumerate().take(2) {
        let layers: Vec<usize> = (0..d.heights.len()).filter(|&j| d.heights[j].abs() < half).collect();
        let mean = |v: &[f64]| layers.iter().map(|&j| v[j]).sum::<f64>() / layers.len().max(1) as f64;
        for (k, (phase, fractions)) in d.projection.iter().enumerate() {
            let p = [45.0, 90.0, 135.0]
                .iter()
                .position(|q| q == phase)
                .expect("a phase of the three");
            projection[stage][p] = fractions.iter().map(|f| mean(f)).collect();
            slice[stage][p] = d.slice[k].iter().map(|f| mean(f)).collect();
        }
    }
    SurfaceDensity { projection, slice }
}

/// Per phase (degrees, as drawn) and stage, per class, each member's (y/d, projected-area
/// fraction) points.
type ProjectionMembers = BTreeMap<(usize, i64), ClassMembers>;

/// The charts of Figs. 10–12 from the members' profiles: per stage, each class's band over
/// the members.
fn draw_density(runs: &[Run], members: &[MemberDensity], out: &Path, files: &mut Vec<String>) -> Result<()> {
    let (conc, area) = gathered(members, runs[0].names.len());
    let stages = runs[0]
        .last_stage()
        .max(runs.iter().map(Run::last_stage).max().unwrap_or(0));
    let fig12: Vec<Panel> = (0..=stages)
        .map(|stage| Panel {
            title: format!("Fig. 12: 3-D layers, {} stage{}", STAGES[stage], of_members(runs)),
            x_label: "volume concentration of the class".into(),
            y_label: "y / d from the initial surface".into(),
            series: class_bands(&runs[0].names, &conc[stage]),
            ..Panel::default()
        })
        .collect();
    charts::draw(&out.join("fig12_concentration.png"), &fig12, 2, (600, 560))?;
    files.push("fig12_concentration.png".into());
    for stage in 0..=stages {
        draw_projection(runs, &area, stage, out, files)?;
    }
    Ok(())
}

/// The members' profiles regrouped for the charts: per stage, per class, each member's 3-D
/// concentration points, and each member's projected-area fraction points by phase and
/// stage ([`ProjectionMembers`]).
fn gathered(members: &[MemberDensity], classes: usize) -> ([ClassMembers; 2], ProjectionMembers) {
    let points = |d: &StageDensity, values: &[f64]| -> Vec<(f64, f64)> {
        d.heights.iter().copied().zip(values.iter().copied()).collect()
    };
    let mut conc: [ClassMembers; 2] = [vec![Vec::new(); classes], vec![Vec::new(); classes]];
    let mut area = ProjectionMembers::new();
    for m in members {
        for (stage, d) in m.stages.iter().enumerate() {
            for (c, values) in d.concentration.iter().enumerate() {
                conc[stage][c].push(points(d, values));
            }
            for (phase, fractions) in &d.projection {
                let slot = area
                    .entry((stage, *phase as i64))
                    .or_insert_with(|| vec![Vec::new(); classes]);
                for (c, values) in fractions.iter().enumerate() {
                    slot[c].push(points(d, values));
                }
            }
        }
    }
    (conc, area)
}

/// Each class's band over the members of its profiles `data`, against height.
fn class_bands(names: &[String], data: &[Vec<Vec<(f64, f64)>>]) -> Vec<Series> {
    names
        .iter()
        .enumerate()
        .flat_map(|(c, n)| band(n, c, &across(&data[c]), true, Style::Line))
        .collect()
}

/// Figs. 10, 11's chart of `stage`: a panel per phase that has snapshots; none without.
fn draw_projection(
    runs: &[Run],
    area: &ProjectionMembers,
    stage: usize,
    out: &Path,
    files: &mut Vec<String>,
) -> Result<()> {
    let panels: Vec<Panel> = area
        .iter()
        .filter(|((s, _), _)| *s == stage)
        .map(|((_, phase), data)| Panel {
            title: format!(
                "Figs. 10, 11: wall slice through z = 0, φ = {phase}°, {}{}",
                STAGES[stage],
                of_members(runs)
            ),
            x_label: "projected area fraction of the class".into(),
            y_label: "y / d from the initial surface".into(),
            series: class_bands(&runs[0].names, data),
            ..Panel::default()
        })
        .collect();
    if panels.is_empty() {
        return Ok(());
    }
    let name = format!("fig10_11_projection_{}.png", STAGE_FILES[stage]);
    charts::draw(&out.join(&name), &panels, 3, (520, 520))?;
    files.push(name);
    Ok(())
}

/// Fig. 12: in the fully developed stage the layers are, from the top, large, middle, small.
pub(super) fn layers_from_the_top(runs: &Runs, layers: &[Layering]) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let share = |c: usize| runs.every(&|m| layers[m].share_change[c]);
    let centroid = |c: usize| runs.every(&|m| layers[m].rise[c]);
    let gap = |a: usize, b: usize| minus(&centroid(a), &centroid(b));
    let middle = names.len() / 2;
    let stage = STAGES[runs.0[0].last_stage()];
    Some(judged(
        Group::Claims,
        "In the fully developed stage the layers are, from the top, large, middle, small",
        format!(
            "in the {stage} stage against t = 0: share of the top layers {}; centroid rise {}",
            per_class(names, share, ""),
            per_class(names, centroid, " d")
        ),
        &[
            Test::mean(share(large)),
            Test::mean(share(small).iter().map(|v| -v).collect()),
            Test::mean(gap(large, middle)),
            Test::mean(gap(middle, small)),
        ],
        "fig12_concentration.png",
    ))
}

/// Fig. 10, developing stage: in the surface layer (within `post.top_layers` d of the initial
/// surface) of the wall slice's projection, the small class's share falls and the large
/// class's rises from φ = 2π/8 to 6π/8.
pub(super) fn surface_density_shifts_in_the_half_cycle(runs: &Runs, surface: &[SurfaceDensity]) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let change = |c: usize| runs.every(&|m| surface[m].projection[0][2][c] - surface[m].projection[0][0][c]);
    if !measured(&change(small)) {
        return None;
    }
    Some(judged(
        Group::Claims,
        "Fig. 10, developing stage: in the surface layer the small class's density falls and the large class's rises \
         from φ = 2π/8 to 6π/8",
        format!(
            "wall slice's projected-area fraction in the surface layer, φ = 6π/8 less 2π/8: {}",
            per_class(names, change, "")
        ),
        &[
            Test::mean(change(small).iter().map(|v| -v).collect()),
            Test::mean(change(large)),
        ],
        "fig10_11_projection_developing.png",
    ))
}

/// Figs. 10 and 12 (§4.3): the projection "is an effective technique, when there is a
/// comparatively little void", "in the developing stage [...] rather precisely", while "in
/// the fully-developed stage, the overestimation of the particle number density is
/// unavoidable [...] because voids of the surface layer increase". The overestimation is the
/// wall slice's projected-area fraction in the surface layer less its 3-D volume
/// concentration (all classes, the mean over φ = 2π/8, 4π/8, 6π/8): positive in the fully
/// developed stage, and larger there than in the developing stage.
pub(super) fn projection_overestimates_as_voids_open(runs: &Runs, surface: &[SurfaceDensity]) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let over = |stage: usize| {
        runs.every(&|m| {
            let d = &surface[m];
            let phases: Vec<f64> = (0..3)
                .map(|p| d.projection[stage][p].iter().sum::<f64>() - d.slice[stage][p].iter().sum::<f64>())
                .filter(|v| v.is_finite())
                .collect();
            phases.iter().sum::<f64>() / phases.len() as f64
        })
    };
    let (developing, developed) = (over(0), over(1));
    if !measured(&developed) {
        return None;
    }
    Some(judged(
        Group::Claims,
        "Figs. 10, 12: the wall projection overestimates the surface layer's density, more so in the fully developed \
         stage as its voids open",
        format!(
            "surface layer, projected-area fraction less 3-D concentration of the wall slice: developing {}, fully \
             developed {}",
            pm(&developing, ""),
            pm(&developed, "")
        ),
        &[
            Test::mean(developed.clone()),
            Test::mean(minus(&developed, &developing)),
        ],
        "fig10_11_projection_developed.png",
    ))
}

#[cfg(test)]
mod tests {
    //! The top layers' composition by volume, on constructed grains (fractions of small
    //! integers, 1e-15).

    use super::*;

    /// The top layers' composition counts the volume of the grains above the floor only:
    /// two small grains (r = 1) and one large (r = 2) above it give the large 8/10.
    #[test]
    fn the_top_layers_share_is_by_volume_above_the_floor() {
        let g = [(0, 5.0, 1.0), (0, 6.0, 1.0), (1, 5.5, 2.0), (1, 1.0, 2.0)];
        let s = top_shares(g, 2.0, 2);
        assert!((s[0] - 0.2).abs() < 1e-15 && (s[1] - 0.8).abs() < 1e-15, "{s:?}");
        assert_eq!(top_shares([(0, 1.0, 1.0)], 2.0, 2), vec![0.0, 0.0]);
    }
}
