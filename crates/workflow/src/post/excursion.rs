//! The paper's excursion check on its top layer (§3.4: the largest excursion of a top-layer
//! grain in a half period is shorter than the domain length L; docs/physics.md §1, §7): a
//! bound on the domain, not evidence of sorting, so the report holds it among the sanity
//! bounds.
//!
//! The top layer is the surface grains at the start of each half period by the rule that
//! places the column: the plan cut into the squares of side nearest `coupling.surface_patch`
//! d_m, and in each square the grains within one d_m of its highest centre. A rule taken from
//! the single highest centre makes one grain thrown up the whole top layer. Each surface
//! grain's streamwise travel over the half period is the sum of its shortest periodic
//! displacements between consecutive snapshots; per class the report gives its median, 90th
//! and 99th percentile and its largest, and the story of the grain that travels furthest:
//! how high it rose above the surface, whether it left the column, and the grains it touched
//! in the last snapshot before it left the bed.
//!
//! [`excursion_check`] runs the check over every member and writes excursion.csv;
//! [`excursions_within_the_domain`] is the report's row on it.

use super::load::Run;
use super::stats::pm;
use super::verdict::{judged, Group, Observation, Rule, Runs, Test};
use crate::table::Csv;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

/// One snapshot as the check reads it: time (s) and each grain's centre (m) and class.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Streamwise centres, m (periodic over the length).
    pub x: &'a [f64],
    /// Vertical centres, m above the floor.
    pub y: &'a [f64],
    /// Transverse centres, m from the z = 0 wall.
    pub z: &'a [f64],
}

/// The bed's plan and the surface rule.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Periodic length L, m.
    pub length: f64,
    /// Width W, m.
    pub width: f64,
    /// Side of the surface squares, m (`coupling.surface_patch` × d_m).
    pub patch: f64,
    /// How far below its square's highest centre a surface grain's centre may lie, m (d_m).
    pub depth: f64,
}

/// The surface grains of `frame`: in each square of the plan (the whole number of squares of
/// side nearest `plan.patch` that tile it), the grains whose centres lie within `plan.depth`
/// of the square's highest centre.
pub fn surface_grains(frame: &Frame, plan: &Plan) -> Vec<usize> {
    let nx = ((plan.length / plan.patch).round() as usize).max(1);
    let nz = ((plan.width / plan.patch).round() as usize).max(1);
    let square = |i: usize| {
        let a = ((frame.x[i].rem_euclid(plan.length) / plan.length * nx as f64) as usize).min(nx - 1);
        let b = ((frame.z[i] / plan.width * nz as f64).max(0.0) as usize).min(nz - 1);
        a * nz + b
    };
    let mut highest = vec![f64::NEG_INFINITY; nx * nz];
    for (i, &y) in frame.y.iter().enumerate() {
        let s = square(i);
        highest[s] = highest[s].max(y);
    }
    (0..frame.y.len())
        .filter(|&i| frame.y[i] >= highest[square(i)] - plan.depth)
        .collect()
}

/// One surface grain's half period.
#[derive(Clone, Debug, PartialEq)]
pub struct Travel {
    /// The grain's index.
    pub grain: usize,
    /// The half period, counted from 0 at t = 0.
    pub half: usize,
    /// The magnitude of its streamwise travel over the half period, m.
    pub distance: f64,
    /// Its highest centre in the half period's snapshots, m above the floor.
    pub highest: f64,
    /// The index of the half period's snapshot before the one where its centre first stood
    /// more than one diameter above where it began (none if it never did): the last one in
    /// which it lay on the bed.
    pub launched_after: Option<usize>,
}

/// Every surface grain's [`Travel`] in each half period of `period` (s) that holds at least
/// two of `frames` (in time order), the surface taken at the half's first snapshot by
/// [`surface_grains`]; `diameters` per grain (m) tell when a grain left the bed. Snapshot
/// indices in the result are into `frames`.
pub fn travels(frames: &[Frame], plan: &Plan, period: f64, diameters: &[f64]) -> Vec<Travel> {
    let Some(last) = frames.last() else {
        return Vec::new();
    };
    let halves = (last.time / (0.5 * period) + 1e-9).floor() as usize;
    let mut out = Vec::new();
    for h in 0..halves {
        let (t0, t1) = (h as f64 * 0.5 * period, (h + 1) as f64 * 0.5 * period);
        let span: Vec<usize> = (0..frames.len())
            .filter(|&k| frames[k].time >= t0 - 1e-9 && frames[k].time <= t1 + 1e-9)
            .collect();
        if span.len() < 2 {
            continue;
        }
        let start = &frames[span[0]];
        for grain in surface_grains(start, plan) {
            let mut moved = 0.0;
            for pair in span.windows(2) {
                let mut dx = frames[pair[1]].x[grain] - frames[pair[0]].x[grain];
                dx -= plan.length * (dx / plan.length).round();
                moved += dx;
            }
            let highest = span
                .iter()
                .map(|&k| frames[k].y[grain])
                .fold(f64::NEG_INFINITY, f64::max);
            let launched_after = span
                .windows(2)
                .find(|pair| frames[pair[1]].y[grain] > start.y[grain] + diameters[grain])
                .map(|pair| pair[0]);
            out.push(Travel {
                grain,
                half: h,
                distance: moved.abs(),
                highest,
                launched_after,
            });
        }
    }
    out
}

/// The value at fraction `p` (0–1) of sorted `values`, linear between neighbours; NaN when
/// empty.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n => {
            let at = p.clamp(0.0, 1.0) * (n - 1) as f64;
            let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
            sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
        }
    }
}

/// One class's half-period travels, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassTravel {
    /// How many (grain, half period) travels.
    pub count: usize,
    /// Median, m.
    pub median: f64,
    /// 90th percentile, m.
    pub p90: f64,
    /// 99th percentile, m.
    pub p99: f64,
    /// The largest, m.
    pub largest: f64,
}

/// Per class (by `class` of each grain, `classes` of them), the percentiles of `travels`.
pub fn by_class(travels: &[Travel], class: &[u16], classes: usize) -> Vec<ClassTravel> {
    (0..classes)
        .map(|c| {
            let mut d: Vec<f64> = travels
                .iter()
                .filter(|t| class[t.grain] as usize == c)
                .map(|t| t.distance)
                .collect();
            d.sort_by(f64::total_cmp);
            ClassTravel {
                count: d.len(),
                median: percentile(&d, 0.5),
                p90: percentile(&d, 0.9),
                p99: percentile(&d, 0.99),
                largest: d.last().copied().unwrap_or(f64::NAN),
            }
        })
        .collect()
}

/// The grains touching grain `i` in `frame` (centres closer than the sum of the radii plus
/// `gap`, m, with the shortest periodic image in x), nearest first.
pub fn touching(frame: &Frame, diameters: &[f64], i: usize, length: f64, gap: f64) -> Vec<usize> {
    let mut near: Vec<(f64, usize)> = (0..frame.x.len())
        .filter(|&j| j != i)
        .filter_map(|j| {
            let mut dx = frame.x[j] - frame.x[i];
            dx -= length * (dx / length).round();
            let (dy, dz) = (frame.y[j] - frame.y[i], frame.z[j] - frame.z[i]);
            let r = (dx * dx + dy * dy + dz * dz).sqrt();
            (r < 0.5 * (diameters[i] + diameters[j]) + gap).then_some((r, j))
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    near.into_iter().map(|(_, j)| j).collect()
}

/// A run's excursion check ([`travels`], [`by_class`]): per class, its surface grains'
/// half-period travels; and the furthest travel's story.
pub(super) struct Excursions {
    /// Per class, its surface grains' travels.
    pub(super) classes: Vec<ClassTravel>,
    /// The furthest travel, where a grain travelled.
    pub(super) furthest: Option<Furthest>,
}

/// The grain that travels furthest in a half period: its class, half period, travel (m),
/// highest centre above the surface at the half's start (in d), whether its centre left the
/// column (above its top), and the classes of the grains it touched in the last snapshot
/// before it left the bed (none where it never left it).
pub(super) struct Furthest {
    class: usize,
    half: usize,
    distance: f64,
    rise: f64,
    left_column: Option<bool>,
    touched: Option<Vec<usize>>,
}

/// The excursion check of one run ([`travels`] over its snapshots, the surface
/// squares of `coupling.surface_patch` d_m and a depth of one d_m).
fn excursions(r: &Run) -> Excursions {
    let fields: Vec<&[Vec<f64>; 3]> = r
        .snapshots
        .iter()
        .map(|s| s.field("position").expect("positions"))
        .collect();
    let frames: Vec<Frame> = r
        .snapshots
        .iter()
        .zip(&fields)
        .map(|(s, x)| Frame {
            time: s.header.time,
            x: &x[0],
            y: &x[1],
            z: &x[2],
        })
        .collect();
    let plan = Plan {
        length: r.case.domain.length,
        width: r.width(),
        patch: r.case.coupling.surface_patch * r.dm,
        depth: r.dm,
    };
    let class = &r.snapshots[0].class;
    let diameters: Vec<f64> = class.iter().map(|&c| r.diameters[c as usize]).collect();
    let travels = travels(&frames, &plan, r.period, &diameters);
    let classes = by_class(&travels, class, r.names.len());
    let furthest = travels
        .iter()
        .max_by(|a, b| a.distance.total_cmp(&b.distance))
        .map(|t| {
            let start = r
                .snapshots
                .iter()
                .position(|s| s.header.time >= t.half as f64 * 0.5 * r.period - 1e-9)
                .unwrap_or(0);
            let touched = t.launched_after.map(|k| {
                touching(&frames[k], &diameters, t.grain, plan.length, 0.05 * r.diameters[0])
                    .into_iter()
                    .map(|j| class[j] as usize)
                    .collect()
            });
            Furthest {
                class: class[t.grain] as usize,
                half: t.half,
                distance: t.distance,
                rise: (t.highest - r.surface_of(&r.snapshots[start])) / r.d,
                left_column: r.column_top.map(|top| t.highest > top),
                touched,
            }
        });
    Excursions { classes, furthest }
}

/// The excursion check of every run ([`excursions`]) and its table, excursion.csv.
pub(super) fn excursion_check(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Excursions>> {
    let all: Vec<Excursions> = runs.iter().map(excursions).collect();
    excursion_table(runs, &all).write(&out.join("excursion.csv"))?;
    files.push("excursion.csv".into());
    Ok(all)
}

/// The excursion table: per member and class, the count and the median, 90th and 99th
/// percentile and largest of the surface grains' half-period travels, m and in L.
fn excursion_table(runs: &[Run], all: &[Excursions]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "class",
        "travels",
        "median_m",
        "p90_m",
        "p99_m",
        "largest_m",
        "median_L",
        "p90_L",
        "p99_L",
        "largest_L",
    ]);
    for (r, e) in runs.iter().zip(all) {
        let l = r.case.domain.length;
        for (c, t) in e.classes.iter().enumerate() {
            let mut row = vec![r.label.clone(), r.names[c].clone(), t.count.to_string()];
            row.extend([t.median, t.p90, t.p99, t.largest].map(|v| format!("{v:.6e}")));
            row.extend([t.median, t.p90, t.p99, t.largest].map(|v| format!("{:.4}", v / l)));
            csv.row(row);
        }
    }
    csv
}

/// §3.4: the largest half-period excursion of a top-layer grain is shorter than the domain
/// length L (a sanity bound on the domain: every run must hold it; a wave's only, a steady
/// current carries grains on for ever), with each class's
/// percentiles and the story of the furthest grain; unreliable where the snapshots are too
/// far apart to follow a grain.
pub(super) fn excursions_within_the_domain(runs: &Runs, excursions: &[Excursions]) -> Option<Observation> {
    let first = &runs.0[0];
    if first.u_max <= 0.0 {
        return None;
    }
    let length = first.case.domain.length;
    let largest: Vec<f64> = excursions
        .iter()
        .map(|x| x.classes.iter().map(|c| c.largest).fold(f64::NAN, f64::max) / length)
        .collect();
    if largest.iter().all(|v| !v.is_finite()) {
        return None;
    }
    let spacing = first
        .snapshots
        .windows(2)
        .map(|p| p[1].header.time - p[0].header.time)
        .fold(0.0, f64::max);
    let mut shown = travel_percentiles(runs, excursions, length);
    let worst = (0..runs.0.len()).max_by(|&a, &b| largest[a].total_cmp(&largest[b]));
    if let Some((m, f)) = worst.and_then(|m| excursions[m].furthest.as_ref().map(|f| (m, f))) {
        shown.push_str(&furthest_story(&runs.0[m], f, length));
    }
    if first.u_max * spacing > 0.5 * length {
        let _ = write!(
            shown,
            "; unreliable: snapshots {spacing:.3} s apart let a grain at U_max move more than L/2 between them \
             (coupling.output_interval ≤ {:.3} s resolves it)",
            0.5 * length / first.u_max
        );
    }
    Some(judged(
        Group::Sanity,
        "The largest excursion of a top-layer grain in a half period is shorter than the domain length L (§3.4)",
        shown,
        &[Test {
            values: largest.iter().map(|v| 1.0 - v).collect(),
            rule: Rule::Every,
        }],
        "excursion.csv",
    ))
}

/// The excursion row's percentiles: per class, the surface grains' median, 90th and 99th
/// percentile and largest travel in a half period, in L (`length`, m), over the members.
fn travel_percentiles(runs: &Runs, excursions: &[Excursions], length: f64) -> String {
    let in_l = |f: &dyn Fn(&ClassTravel) -> f64, c: usize| runs.every(&|m| f(&excursions[m].classes[c]) / length);
    format!(
        "surface grains' travel in a half period, in L = {length} m: {}",
        runs.0[0]
            .names
            .iter()
            .enumerate()
            .map(|(c, n)| format!(
                "{n} median {}, p90 {}, p99 {}, largest {}",
                pm(&in_l(&|t| t.median, c), ""),
                pm(&in_l(&|t| t.p90, c), ""),
                pm(&in_l(&|t| t.p99, c), ""),
                pm(&in_l(&|t| t.largest, c), "")
            ))
            .collect::<Vec<_>>()
            .join("; ")
    )
}

/// The story of run `r`'s furthest travel `f` (in L, `length` m): its grain, half period and
/// rise, whether it left the column, and the grains it was thrown from among.
fn furthest_story(r: &Run, f: &Furthest, length: f64) -> String {
    format!(
        ". The furthest, {:.2} L, a {} grain of {} in half period {} (t/T {:.1}–{:.1}): its centre rose {:.1} d \
         above the surface{}{}",
        f.distance / length,
        r.names[f.class],
        r.label,
        f.half + 1,
        0.5 * f.half as f64,
        0.5 * (f.half + 1) as f64,
        f.rise,
        match f.left_column {
            Some(true) => ", above the column's top",
            Some(false) => ", inside the column",
            None => "",
        },
        match &f.touched {
            None => ", and it never left the bed".to_string(),
            Some(t) if t.is_empty() => ", touching no grain in the last snapshot before it left the bed".into(),
            Some(t) => format!(
                ", thrown from among {} in the last snapshot before it left the bed",
                r.names
                    .iter()
                    .enumerate()
                    .filter_map(|(c, n)| {
                        let k = t.iter().filter(|&&j| j == c).count();
                        (k > 0).then(|| format!("{k} {n}"))
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    )
}

#[cfg(test)]
mod tests {
    //! On constructed beds whose travels are known exactly (sums of a few displacements of
    //! order 0.1 m: 1e-12 m): the surface rule picks each square's top grains, not the grains
    //! near one thrown grain; the travel wraps through the periodic length; the percentiles
    //! tell a bed that moves a little from one grain that moves far.

    use super::*;

    /// A bed of `nx` × `nz` columns of two grains (centres 0.02 and 0.03 m) on squares of
    /// 0.01 m, and its plan.
    fn bed(nx: usize, nz: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Plan) {
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..nx {
            for k in 0..nz {
                for h in [0.02, 0.03] {
                    x.push((i as f64 + 0.5) * 0.01);
                    y.push(h);
                    z.push((k as f64 + 0.5) * 0.01);
                }
            }
        }
        let plan = Plan {
            length: nx as f64 * 0.01,
            width: nz as f64 * 0.01,
            patch: 0.01,
            depth: 0.005,
        };
        (x, y, z, plan)
    }

    /// Regression: the top layer was the grains within d₃ of the single highest centre, so one
    /// grain thrown 5 cm above the bed made itself alone the top layer. Per square, the bed's
    /// top grain of every other square is still a surface grain, and the thrown grain is its
    /// own square's.
    #[test]
    fn one_thrown_grain_does_not_become_the_whole_top_layer() {
        let (x, mut y, z, plan) = bed(4, 2);
        y[1] = 0.08;
        let frame = Frame {
            time: 0.0,
            x: &x,
            y: &y,
            z: &z,
        };
        let top = surface_grains(&frame, &plan);
        assert_eq!(top, vec![1, 3, 5, 7, 9, 11, 13, 15]);
        let single_highest: Vec<usize> = (0..y.len()).filter(|&i| y[i] > 0.08 - 0.0156).collect();
        assert_eq!(single_highest, vec![1], "the old rule's control");
    }

    /// Two snapshots a half period apart: each surface grain moves 0.01 m but one, which goes
    /// 0.015 m backwards through the periodic boundary (stored wrapped, as the engine keeps it) and rises 2 cm after the first
    /// snapshot; the lower grains move 0.5 m and are not counted.
    #[test]
    fn travel_wraps_through_the_length_and_percentiles_tell_the_bed_from_one_grain() {
        let (x0, y0, z, plan) = bed(4, 2);
        let mut x1: Vec<f64> = x0.iter().map(|v| v + 0.01).collect();
        let mut y1 = y0.clone();
        x1[1] = x0[1] - 0.015 + plan.length;
        y1[1] = 0.05;
        for i in (0..x0.len()).step_by(2) {
            x1[i] = x0[i] + 0.5;
        }
        let frames = [
            Frame {
                time: 0.0,
                x: &x0,
                y: &y0,
                z: &z,
            },
            Frame {
                time: 2.5,
                x: &x1,
                y: &y1,
                z: &z,
            },
        ];
        let diameters = vec![0.01; x0.len()];
        let t = travels(&frames, &plan, 5.0, &diameters);
        assert_eq!(t.len(), 8);
        let thrown = t.iter().find(|t| t.grain == 1).unwrap();
        assert!((thrown.distance - 0.015).abs() < 1e-12, "{thrown:?}");
        assert_eq!((thrown.highest, thrown.launched_after), (0.05, Some(0)));
        assert!(t
            .iter()
            .filter(|t| t.grain != 1)
            .all(|t| (t.distance - 0.01).abs() < 1e-12));
        let mut class = vec![0u16; x0.len()];
        class[1] = 1;
        let c = by_class(&t, &class, 2);
        assert_eq!(c[0].count, 7);
        assert!((c[0].median - 0.01).abs() < 1e-12 && (c[0].largest - 0.01).abs() < 1e-12);
        assert!((c[1].largest - 0.015).abs() < 1e-12 && c[1].count == 1);
        let all: Vec<f64> = {
            let mut d: Vec<f64> = t.iter().map(|t| t.distance).collect();
            d.sort_by(f64::total_cmp);
            d
        };
        assert!((percentile(&all, 0.5) - 0.01).abs() < 1e-12 && (all[7] - 0.015).abs() < 1e-12);
    }

    /// Over a half period of 2 s in four steps, a surface grain moving 0.3 m a step across the
    /// periodic end of a 1 m domain travels 1.2 m; a buried grain moving more does not count; a
    /// grain that goes and comes back travels nothing; one snapshot holds no half period.
    #[test]
    fn a_half_period_sums_its_steps_through_the_periodic_end() {
        let length = 1.0;
        let xs: Vec<Vec<f64>> = (0..5)
            .map(|k| {
                let k = k as f64;
                vec![
                    (0.5 + 0.3 * k).rem_euclid(length),
                    (0.6 + 0.4 * k).rem_euclid(length),
                    0.7 + 0.1 * (k % 2.0),
                ]
            })
            .collect();
        let (ys, zs) = (vec![0.05, 0.01, 0.05], vec![0.005; 3]);
        let frames: Vec<Frame> = xs
            .iter()
            .enumerate()
            .map(|(k, x)| Frame {
                time: 0.5 * k as f64,
                x,
                y: &ys,
                z: &zs,
            })
            .collect();
        let plan = Plan {
            length,
            width: 0.01,
            patch: 0.5,
            depth: 0.02,
        };
        let t = travels(&frames, &plan, 4.0, &[0.01; 3]);
        assert_eq!(t.iter().map(|t| t.grain).collect::<Vec<_>>(), vec![0, 2]);
        assert!(
            (t[0].distance - 1.2).abs() < 1e-12 && t[1].distance.abs() < 1e-12,
            "{t:?}"
        );
        assert!(travels(&frames[..1], &plan, 4.0, &[0.01; 3]).is_empty());
    }

    /// Percentiles interpolate between neighbours; an empty list has none.
    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert!((percentile(&v, 0.9) - 4.6).abs() < 1e-12);
        assert_eq!(percentile(&v, 1.0), 5.0);
        assert!(percentile(&[], 0.5).is_nan());
    }

    /// The grains touching one grain, across the periodic boundary, nearest first; a grain a
    /// millimetre beyond contact is not.
    #[test]
    fn touching_grains_cross_the_periodic_boundary() {
        let x = [0.001, 0.099, 0.011, 0.0125];
        let y = [0.01, 0.01, 0.01, 0.01];
        let z = [0.0; 4];
        let frame = Frame {
            time: 0.0,
            x: &x,
            y: &y,
            z: &z,
        };
        let d = [0.01, 0.01, 0.01, 0.01];
        assert_eq!(touching(&frame, &d, 0, 0.1, 1e-4), vec![1, 2]);
    }
}
