//! `sheetflow post DIR`: the quantities of the paper (docs/physics.md §7) from a coupled run's
//! folder, or from an ensemble's (`sheetflow ensemble`), each as a CSV and a PNG chart under
//! `DIR/post/`, and `report.md`, which holds each of the paper's observations against what
//! the run shows.
//!
//! An ensemble's figures draw the members' mean as a line and the mean ± one standard error
//! as thin lines; its CSVs give every member's numbers. Each observation is a set of stated
//! inequalities computed per member; it holds when each holds by more than two standard
//! errors of the members' mean (with one run, by its sign alone, which cannot tell sorting
//! from noise: the report says so).
//!
//! Stages: the developing stage is t/T in (0, 1], the fully developed stage t/T in (1, 2]
//! (and later periods). Heights are y/d from the initial bed surface, d = d₁ the reference
//! diameter, as the paper plots them; the initial surface is the mean centre height of the
//! highest grain of each `coupling.surface_patch` × d_m square at t = 0, the rule that places
//! the fluid column. Choices where the paper is silent, each a key of the case's `[post]`
//! section (`case::PostSpec`; defaults in brackets):
//! - the wall layer is the layer `post.wall_layer` d₃ wide [1] next to either side wall (both
//!   walls pooled), and the wall slice of Figs. 10, 11 the grains within it of z = 0;
//! - the central region is W/2 ± `post.central_half_width` [0.0075 m: the paper's 0.0425 <
//!   z < 0.0575 m], and Fig. 14's cross-section is the plane z = W/2;
//! - height bins and layers are `post.bin` d thick [0.5], phase averages take the snapshots
//!   within `post.phase_window` degrees of the phase [1];
//! - the top layers of a snapshot are the grains whose centres lie above its own bed surface
//!   (the same rule) less `post.top_layers` d [1];
//! - the Shields number of a class is τ_b/((σ − ρ) g d_k) with the run's own peak bed shear
//!   (series.csv), or Tanaka & Thu's f_w for k_s = d_m where the run has none (docs/physics.md
//!   §1);
//! - settling velocities w_s = √(4 (s − 1) g d / (3 C_D)) with the case's C_D;
//! - Fig. 6: a class starts to move in an accelerating quarter period when the mean speed of
//!   its top-layer grains (series.csv) first exceeds `post.onset_speed` [0.1] × √((s − 1) g
//!   d_k); its critical bed shear is the column's |τ_b| then, averaged over the quarter
//!   periods where it started; the run follows Egiazaroff's curve when every class is within
//!   a factor `post.hiding_factor` [1.5] of it.

use crate::case::Case;
use crate::charts::{self, Panel, Series, Style};
use crate::ensemble;
use crate::files::write_atomically;
use crate::run::coupled::surface_elevation;
use crate::run::snapshots::{self, Snapshot};
use crate::table::Csv;
use anyhow::{bail, Context, Result};
use coupling::exchange::slice_volume;
use dem::Vec3;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod calibration;
mod excursion;
mod fluctuation;
mod profile_shape;
#[cfg(test)]
mod row_tests;

/// The report's groups of rows (docs/physics.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// The paper's claims: sorting, velocities, densities, transport.
    Claims,
    /// The calibration: transport against the formulas the paper's tuning stands on, and the
    /// flow's Shields number against Tanaka & Thu's.
    Calibration,
    /// Sanity bounds: they bound the scene and the numerics and are no evidence of sorting.
    Sanity,
}

impl Group {
    /// The heading of the group's table in report.md.
    pub fn title(self) -> &'static str {
        match self {
            Group::Claims => "The paper's claims",
            Group::Calibration => "The calibration",
            Group::Sanity => "Sanity bounds",
        }
    }
}

/// One of the paper's observations against the run or the ensemble.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Which group of the report it belongs to.
    pub group: Group,
    /// What the paper observes.
    pub paper: String,
    /// What the run shows, with its numbers (mean ± standard error over an ensemble).
    pub shown: String,
    /// Whether the run matches the paper's statement.
    pub matches: bool,
    /// The chart that shows it, relative to the post folder.
    pub chart: &'static str,
}

/// What `post` found, for the terminal.
#[derive(Clone, Debug)]
pub struct Posted {
    /// The folder written.
    pub dir: PathBuf,
    /// Files written, relative to it.
    pub files: Vec<String>,
    /// The report's table of observations.
    pub observations: Vec<Observation>,
    /// The runs the figures are made of.
    pub members: usize,
}

struct Run {
    /// The member's folder name ("members/01"), or "run".
    label: String,
    case: Case,
    period: f64,
    u_max: f64,
    snapshots: Vec<Snapshot>,
    series: Vec<Vec<f64>>,
    header: Vec<String>,
    names: Vec<String>,
    diameters: Vec<f64>,
    dm: f64,
    /// The reference diameter d = d₁ that heights are counted in, m.
    d: f64,
    /// The initial bed surface, m above the floor.
    surface: f64,
    /// The force budget of the run's summary.json, where the run finished with one.
    budget: Option<Vec<crate::run::force_budget::ClassRow>>,
    /// The fluid's profiles of fluid.csv: time (s) and, per cell, its elevation above the
    /// floor (m) and u (m/s); empty where the run has none.
    fluid: Vec<(f64, Vec<(f64, f64)>)>,
    /// A two-way run's column cells at the first output: elevation above the floor (m) and
    /// fluid fraction; empty one-way.
    column_alpha: Vec<(f64, f64)>,
    /// The column's top (the tunnel's centre plane), m above the floor, where the run has a
    /// summary.
    column_top: Option<f64>,
    /// The run's largest overlap over the smaller diameter, and the fluid's share of its
    /// wall time (the fluid over DEM, fluid, exchange and output), where it has a summary.
    cost: Option<(f64, f64)>,
}

impl Run {
    fn load(dir: &Path, label: String) -> Result<Self> {
        let case =
            Case::load(&dir.join("case.toml")).with_context(|| format!("{} is not a run folder", dir.display()))?;
        let flow = case
            .flow
            .clone()
            .context("the run has no [flow]: post needs a coupled run")?;
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("snapshots"))
            .with_context(|| format!("{} has no snapshots", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "bin"))
            .collect();
        files.sort();
        let snapshots = files.iter().map(|f| snapshots::read(f)).collect::<Result<Vec<_>>>()?;
        let Some(first) = snapshots.first() else {
            bail!("{} has no snapshots", dir.join("snapshots").display());
        };
        let text = std::fs::read_to_string(dir.join("series.csv")).context("the run has no series.csv")?;
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap_or_default().split(',').map(String::from).collect();
        let series = lines
            .enumerate()
            .map(|(n, l)| {
                l.split(',')
                    .map(|v| {
                        v.parse::<f64>()
                            .with_context(|| format!("series.csv line {}: {v:?}", n + 2))
                    })
                    .collect()
            })
            .collect::<Result<Vec<Vec<f64>>>>()?;
        let summary = crate::run::run_dir::read_summary(dir)?;
        let budget = summary
            .as_ref()
            .map(|s| s.force_budget.clone())
            .filter(|b| !b.is_empty());
        let bottom = summary.as_ref().map(|s| s.column_bottom);
        let cost = summary.as_ref().map(|s| {
            let t = &s.stage_seconds;
            (
                s.peak_overlap_fraction,
                t.fluid / (t.dem + t.fluid + t.exchange + t.output),
            )
        });
        let fluid = match bottom {
            Some(bottom) if dir.join("fluid.csv").exists() => crate::export::fluid_profiles(&dir.join("fluid.csv"))?
                .into_iter()
                .filter_map(|(t, rows)| Some((t.parse::<f64>().ok()?, rows)))
                .map(|(t, rows)| (t, rows.iter().map(|&(y, u, _)| (bottom + y, u)).collect()))
                .collect(),
            _ => Vec::new(),
        };
        let column_alpha = match (
            bottom,
            std::fs::read_to_string(dir.join(crate::run::coupled::FLUID_FRACTION_CSV)),
        ) {
            (Some(bottom), Ok(text)) => first_profile(&text)
                .with_context(|| format!("{}", dir.join(crate::run::coupled::FLUID_FRACTION_CSV).display()))?
                .into_iter()
                .map(|(y, a)| (bottom + y, a))
                .collect(),
            _ => Vec::new(),
        };
        let surface = surface_elevation(
            &positions(first),
            case.domain.length,
            case.domain.width,
            case.coupling.surface_patch * case.mean_diameter(),
        );
        let column_top = bottom.map(|b| match case.coupling.mode {
            crate::case::CouplingMode::OneWay => b + flow.height,
            crate::case::CouplingMode::TwoWay => surface + flow.height,
        });
        Ok(Run {
            label,
            column_top,
            cost,
            budget,
            fluid,
            column_alpha,
            names: first.header.classes.clone(),
            diameters: first.header.diameters.clone(),
            dm: case.mean_diameter(),
            d: case.reference_diameter(),
            surface,
            period: flow.period,
            u_max: flow.u_max,
            case,
            snapshots,
            series,
            header,
        })
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The phase of a time, degrees in [0, 360).
    fn phase(&self, t: f64) -> f64 {
        (360.0 * t / self.period).rem_euclid(360.0)
    }

    /// The stage of a time: 0 developing (t/T ≤ 1), 1 fully developed.
    fn stage(&self, t: f64) -> usize {
        usize::from(t / self.period > 1.0 + 1e-9)
    }

    /// The last stage the run reached.
    fn last_stage(&self) -> usize {
        self.stage(self.snapshots.last().map_or(0.0, |s| s.header.time))
    }

    /// The periods the run reached.
    fn reached(&self) -> f64 {
        self.snapshots.last().map_or(0.0, |s| s.header.time) / self.period
    }

    fn width(&self) -> f64 {
        self.case.domain.width
    }

    fn d3(&self) -> f64 {
        self.diameters.iter().copied().fold(0.0, f64::max)
    }

    /// The width of the wall layer, m.
    fn wall_width(&self) -> f64 {
        self.case.post.wall_layer * self.d3()
    }

    fn wall_layer(&self, z: f64) -> bool {
        z < self.wall_width() || z > self.width() - self.wall_width()
    }

    fn central(&self, z: f64) -> bool {
        (z - 0.5 * self.width()).abs() < self.case.post.central_half_width
    }

    /// Whether a time's phase is within the phase window of `phase` (degrees) in either half
    /// cycle ([`Run::phase_sign`]).
    fn at_phase(&self, t: f64, phase: f64) -> bool {
        self.phase_sign(t, phase).is_some()
    }

    /// A phase average takes both half cycles: +1 where a time's phase is within the phase
    /// window of `phase` (degrees), −1 where it is within it of `phase` + 180° (the flow
    /// reversed: streamwise velocities count with their sign flipped), none elsewhere.
    fn phase_sign(&self, t: f64, phase: f64) -> Option<f64> {
        let near = |target: f64| {
            let gap = (self.phase(t) - target).rem_euclid(360.0);
            gap.min(360.0 - gap) < self.case.post.phase_window
        };
        if near(phase) {
            Some(1.0)
        } else if near(phase + 180.0) {
            Some(-1.0)
        } else {
            None
        }
    }

    /// The bins' and layers' thickness, in d.
    fn bin(&self) -> f64 {
        self.case.post.bin
    }

    /// The bed surface of a snapshot, m: the rule of the initial surface.
    fn surface_of(&self, s: &Snapshot) -> f64 {
        surface_elevation(
            &positions(s),
            self.case.domain.length,
            self.case.domain.width,
            self.case.coupling.surface_patch * self.case.mean_diameter(),
        )
    }

    /// A height as y/d from the initial bed surface.
    fn y_over_d(&self, y: f64) -> f64 {
        (y - self.surface) / self.d
    }

    /// The snapshots after t = 0 of `stage`.
    fn in_stage(&self, stage: usize) -> Vec<&Snapshot> {
        self.snapshots
            .iter()
            .filter(|s| s.header.time > 0.0 && self.stage(s.header.time) == stage)
            .collect()
    }
}

/// The grain centres of a snapshot.
fn positions(s: &Snapshot) -> Vec<Vec3> {
    let x = s.field("position").expect("snapshots hold positions");
    (0..s.header.particles)
        .map(|i| Vec3::new(x[0][i], x[1][i], x[2][i]))
        .collect()
}

/// Per member, (key, value) points: what [`across`] takes.
type Members = Vec<Vec<(f64, f64)>>;

/// Per class, each member's points.
type ClassMembers = Vec<Members>;

/// A member's fluid-fraction profiles: per moment (t = 0, then each stage), its label and
/// its (y/d, α) points.
type Moments = Vec<(String, Vec<(f64, f64)>)>;

/// A run's onset of motion: per class that moved, (class, d_k/d_m, τ*_ck/τ*_cm).
type OnsetRatios = Vec<(usize, f64, f64)>;

const STAGES: [&str; 2] = ["developing (t/T 0–1)", "fully developed (t/T 1–2)"];
const STAGE_FILES: [&str; 2] = ["developing", "developed"];

/// The runs in `dir`: the finished members of an ensemble folder, or the run folder itself.
fn members(dir: &Path) -> Result<(Vec<Run>, Option<ensemble::Record>)> {
    if !dir.join("ensemble.json").exists() {
        return Ok((vec![Run::load(dir, "run".into())?], None));
    }
    let record = ensemble::Record::load(dir)?;
    let runs = record
        .finished()
        .map(|m| Run::load(&dir.join(&m.folder), m.folder.clone()))
        .collect::<Result<Vec<_>>>()?;
    if runs.is_empty() {
        bail!(
            "no member of the ensemble in {} has finished: `sheetflow ensemble --resume {}` finishes them",
            dir.display(),
            dir.display()
        );
    }
    Ok((runs, Some(record)))
}

/// Post-processes the run, or the ensemble, in `dir`.
pub fn run(dir: &Path) -> Result<Posted> {
    let (runs, record) = members(dir)?;
    let out = dir.join("post");
    std::fs::create_dir_all(&out)?;
    let mut files = Vec::new();
    let rises = centroid_rise(&runs, &out, &mut files)?;
    let fastest = velocity_profiles(&runs, &out, &mut files)?;
    let (layers, surface): (Vec<Layering>, Vec<SurfaceDensity>) =
        number_density(&runs, &out, &mut files)?.into_iter().unzip();
    fluid_fraction_profiles(&runs, &out, &mut files)?;
    let transport = transport_rates(&runs, &out, &mut files)?;
    let onset = onset_of_motion(&runs, &out, &mut files)?;
    let excursions: Vec<Excursions> = runs.iter().map(excursions).collect();
    excursion_table(&runs, &excursions).write(&out.join("excursion.csv"))?;
    files.push("excursion.csv".into());
    views(&runs[0], &out, &mut files)?;
    cross_sections(&runs[0], &out, &mut files)?;
    let evidence = Evidence {
        rises: &rises,
        fastest: &fastest,
        layers: &layers,
        surface: &surface,
        transport: &transport,
        onset: onset.as_deref(),
        excursions: &excursions,
    };
    let observations = observe(&runs, &evidence);
    let report = report(&runs, record.as_ref(), &observations, &files);
    write_atomically(&out.join("report.md"), report.as_bytes())?;
    files.push("report.md".into());
    Ok(Posted {
        dir: out,
        files,
        observations,
        members: runs.len(),
    })
}

/// The mean of `values` and its standard error s/√n (NaN for fewer than two values);
/// non-finite values are left out.
pub fn mean_se(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Per key, the mean and standard error over the members that have it of each member's value
/// there: `members[m]` is member m's (key, value) pairs, keys equal to 1e-9.
pub fn across(members: &[Vec<(f64, f64)>]) -> Vec<(f64, f64, f64)> {
    let mut at: BTreeMap<i64, (f64, Vec<f64>)> = BTreeMap::new();
    for m in members {
        for &(k, v) in m {
            at.entry((k * 1e9).round() as i64).or_insert((k, Vec::new())).1.push(v);
        }
    }
    at.into_values()
        .map(|(k, v)| {
            let (mean, se) = mean_se(&v);
            (k, mean, se)
        })
        .collect()
}

/// The chart series of one class over the members: the mean as a line in the class's colour,
/// named, and, with more than one member, the mean ± one standard error as thin unnamed
/// lines. `profile` puts the key on the y axis (a profile against height).
fn band(name: &str, colour: usize, stats: &[(f64, f64, f64)], profile: bool, style: Style) -> Vec<Series> {
    let point = |k: f64, v: f64| if profile { (v, k) } else { (k, v) };
    let mut out = vec![Series::new(
        name,
        stats.iter().map(|&(k, m, _)| point(k, m)).collect(),
        style,
        colour,
    )];
    if stats.iter().any(|s| s.2.is_finite()) {
        for sign in [-1.0, 1.0] {
            out.push(Series::new(
                "",
                stats
                    .iter()
                    .filter(|s| s.2.is_finite())
                    .map(|&(k, m, se)| point(k, m + sign * se))
                    .collect(),
                Style::Thin,
                colour,
            ));
        }
    }
    out
}

/// "mean ± SE unit" (or the value alone for one member), the mean to the standard error's
/// second significant digit (four significant digits where the spread is nil).
fn pm(values: &[f64], unit: &str) -> String {
    let (m, se) = mean_se(values);
    let digits = |v: f64, significant: i32| (significant - 1 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    if se.is_finite() && se > 0.0 {
        let p = digits(se, 2);
        format!("{m:+.p$} ± {se:.p$}{unit}")
    } else {
        let p = if m.is_finite() && m != 0.0 { digits(m, 4) } else { 3 };
        let spread = if se == 0.0 { " ± 0" } else { "" };
        format!("{m:+.p$}{spread}{unit}")
    }
}

/// The members' line of a chart title.
fn of_members(runs: &[Run]) -> String {
    match runs.len() {
        1 => String::new(),
        n => format!(", mean ± SE of {n} members"),
    }
}

/// Fig. 5: each class's centroid rise against t/T (in d), whole width (series.csv) and wall
/// layer (snapshots). Returns, per member and class, the whole-width rise at t/T = 1 and at
/// the end, in d.
fn centroid_rise(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Vec<(f64, f64)>>> {
    let first = &runs[0];
    let mut csv = Csv::new(["member", "t_over_T", "class", "rise_whole_width_d", "rise_wall_layer_d"]);
    let mut result = Vec::new();
    let mut whole: Vec<Vec<Vec<(f64, f64)>>> = vec![Vec::new(); first.names.len()];
    let mut wall: Vec<Vec<Vec<(f64, f64)>>> = vec![Vec::new(); first.names.len()];
    for r in runs {
        let t_col = r.column("time_s").context("series.csv has no time column")?;
        let initial_wall = wall_heights(r, &r.snapshots[0]);
        let mut wall_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); r.names.len()];
        for s in &r.snapshots {
            let h = wall_heights(r, s);
            for c in 0..r.names.len() {
                wall_series[c].push((s.header.time / r.period, (h[c] - initial_wall[c]) / r.d));
            }
        }
        let mut per_class = Vec::new();
        for (c, name) in r.names.iter().enumerate() {
            let col = r
                .column(&format!("rise_{name}_m"))
                .context("series.csv has no rise column")?;
            let pts: Vec<(f64, f64)> = r
                .series
                .iter()
                .map(|row| (row[t_col] / r.period, row[col] / r.d))
                .collect();
            let at = |tt: f64| {
                pts.iter()
                    .min_by(|a, b| (a.0 - tt).abs().total_cmp(&(b.0 - tt).abs()))
                    .map_or(0.0, |p| p.1)
            };
            per_class.push((at(1.0), pts.last().map_or(0.0, |p| p.1)));
            for p in &pts {
                let w = wall_series[c]
                    .iter()
                    .find(|w| (w.0 - p.0).abs() < 1e-9)
                    .map(|w| format!("{:.6e}", w.1))
                    .unwrap_or_default();
                csv.row([
                    r.label.clone(),
                    format!("{:.6}", p.0),
                    name.clone(),
                    format!("{:.6e}", p.1),
                    w,
                ]);
            }
            whole[c].push(pts);
            wall[c].push(wall_series[c].clone());
        }
        result.push(per_class);
    }
    let panel = |title: &str, data: &[Vec<Vec<(f64, f64)>>], style: Style| Panel {
        title: format!("{title}{}", of_members(runs)),
        x_label: "t/T".into(),
        y_label: "centroid rise / d".into(),
        series: first
            .names
            .iter()
            .enumerate()
            .flat_map(|(c, n)| band(n, c, &across(&data[c]), false, style))
            .collect(),
        ..Panel::default()
    };
    csv.write(&out.join("fig5_centroid_rise.csv"))?;
    charts::draw(
        &out.join("fig5_centroid_rise.png"),
        &[
            panel("Fig. 5: centroid rise, whole width", &whole, Style::Line),
            panel(
                "centroid rise, wall layer (d₃ next to a side wall)",
                &wall,
                Style::LinePoints,
            ),
        ],
        2,
        (640, 480),
    )?;
    files.extend(["fig5_centroid_rise.csv".into(), "fig5_centroid_rise.png".into()]);
    Ok(result)
}

/// Mean centre height per class of the grains in the wall layer of a snapshot, m.
fn wall_heights(r: &Run, s: &Snapshot) -> Vec<f64> {
    let x = s.field("position").expect("snapshots hold positions");
    let mut sum = vec![0.0; r.names.len()];
    let mut count = vec![0usize; r.names.len()];
    for (i, &c) in s.class.iter().enumerate() {
        if r.wall_layer(x[2][i]) {
            sum[c as usize] += x[1][i];
            count[c as usize] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &n)| s / n.max(1) as f64).collect()
}

/// The height bins of the profiles: `bin` d thick, counted from the initial surface (bin 0
/// spans 0 ≤ y/d < bin). The bin of y/d, and a bin's centre in y/d.
fn bin_of(y_over_d: f64, bin: f64) -> i64 {
    (y_over_d / bin).floor() as i64
}

fn bin_centre(b: i64, bin: f64) -> f64 {
    (b as f64 + 0.5) * bin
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

/// Figs. 9 (wall layer) and 14 (central region): the phase-averaged streamwise velocity of
/// each class against y/d at φ = 45°, 90°, 135°, per stage. Returns, per member, the small
/// class's lead at the same heights in the wall layer at φ = 2π/8 in the developing stage
/// ([`small_lead`]).
fn velocity_profiles(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Option<f64>>> {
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

/// The layers of Figs. 10–12: `post.bin` d thick from the initial surface down to the floor and
/// up to the top of the highest grain of the run: (the floor of the lowest layer, m; its
/// index in [`bin_of`]'s numbering; the number of layers).
fn layers(r: &Run) -> (f64, i64, usize) {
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

/// A member's evidence of layering in its last stage against t = 0, per class: the change of
/// its share of the top layers ([`top_shares`]) and the rise of its mean centre height, in d.
#[derive(Clone, Debug)]
struct Layering {
    share_change: Vec<f64>,
    rise: Vec<f64>,
}

/// The grains of a snapshot as (class, centre height, radius).
fn grains_of<'a>(r: &'a Run, s: &'a Snapshot) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
    let x = s.field("position").expect("positions");
    s.class
        .iter()
        .enumerate()
        .map(move |(i, &c)| (c as usize, x[1][i], 0.5 * r.diameters[c as usize]))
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
    let w = r.bin() * r.d;
    let heights: Vec<f64> = (0..n).map(|j| bin_centre(lowest + j as i64, r.bin())).collect();
    let (l, width) = (r.case.domain.length, r.width());
    let pixel = 0.1 * r.diameters.iter().copied().fold(f64::INFINITY, f64::min);
    let stages = (0..=r.last_stage().min(1))
        .map(|stage| {
            let chosen = r.in_stage(stage);
            let concentration = (0..classes)
                .map(|c| {
                    let centres = chosen.iter().flat_map(|s| {
                        grains_of(r, s)
                            .filter(|g| g.0 == c)
                            .map(|g| g.1 - base)
                            .collect::<Vec<_>>()
                    });
                    layer_concentration(centres, 0.5 * r.diameters[c], w, n, l * width, chosen.len())
                })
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

/// Per class, the 3-D volume concentration of the wall slice (the grains whose centres lie
/// within the wall layer of z = 0) of member `r` in its layers (`n` of them from `base`),
/// over the slice's volume L × wall layer × layer, averaged over the snapshots `at`: what the
/// projection of the same slice would give with no grain hidden behind a void.
fn slice_concentration(r: &Run, at: &[&Snapshot], base: f64, n: usize) -> Vec<Vec<f64>> {
    let (w, wall) = (r.bin() * r.d, r.wall_width());
    let plan = r.case.domain.length * wall;
    (0..r.names.len())
        .map(|c| {
            let centres = at.iter().flat_map(|s| {
                let x = s.field("position").expect("positions");
                (0..s.header.particles)
                    .filter(|&i| s.class[i] as usize == c && x[2][i] < wall)
                    .map(|i| x[1][i] - base)
                    .collect::<Vec<_>>()
            });
            layer_concentration(centres, 0.5 * r.diameters[c], w, n, plan, at.len())
        })
        .collect()
}

/// Per class, the projected-area fraction of the wall slice of member `r` in its layers
/// (`n` of them from `base`), seen through the z = 0 wall at `pixel` m, averaged over the
/// snapshots `at`.
fn slice_projection(r: &Run, at: &[&Snapshot], base: f64, n: usize, pixel: f64) -> Vec<Vec<f64>> {
    let classes = r.names.len();
    let (l, w, wall) = (r.case.domain.length, r.bin() * r.d, r.wall_width());
    let mut sum = vec![vec![0.0; n]; classes];
    for s in at {
        let x = s.field("position").expect("positions");
        let slice: Vec<SliceGrain> = (0..s.header.particles)
            .filter(|&i| x[2][i] < wall)
            .map(|i| SliceGrain {
                x: x[0][i],
                y: x[1][i] - base,
                z: x[2][i],
                radius: 0.5 * r.diameters[s.class[i] as usize],
                class: s.class[i] as usize,
            })
            .collect();
        for (acc, f) in sum
            .iter_mut()
            .zip(projected_area_fractions(&slice, l, w, n, classes, pixel))
        {
            for (a, b) in acc.iter_mut().zip(f) {
                *a += b / at.len() as f64;
            }
        }
    }
    sum
}

/// Member `r`'s evidence of layering: its last stage against t = 0 ([`Layering`]).
fn layering(r: &Run) -> Layering {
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

/// Figs. 10–12: per class, the volume concentration in 3-D layers of half a d (Fig. 12, each
/// grain with the volume of its part inside each layer) per stage, and the projected-area
/// fraction of the wall slice as seen through the z = 0 wall (Figs. 10, 11) per stage at
/// φ = 45°, 90°, 135°: measured ([`member_density`]), tabled ([`density_table`]) and drawn
/// ([`draw_density`]). Returns each member's [`Layering`].
fn number_density(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<(Layering, SurfaceDensity)>> {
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

/// One member's surface layer (the layers whose centres lie within `post.top_layers` d of
/// the initial surface) per stage and phase (45°, 90°, 135°, NaN where the stage has no
/// snapshot there): per class the wall slice's projected-area fraction and its 3-D volume
/// concentration, each the mean over those layers.
#[derive(Clone, Debug, PartialEq)]
struct SurfaceDensity {
    projection: PerStagePhase,
    slice: PerStagePhase,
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

/// The charts of Figs. 10–12 from the members' profiles: per stage, each class's band over
/// the members.
fn draw_density(runs: &[Run], members: &[MemberDensity], out: &Path, files: &mut Vec<String>) -> Result<()> {
    let first = &runs[0];
    let classes = first.names.len();
    let points = |d: &StageDensity, values: &[f64]| -> Vec<(f64, f64)> {
        d.heights.iter().copied().zip(values.iter().copied()).collect()
    };
    let mut conc: [ClassMembers; 2] = [vec![Vec::new(); classes], vec![Vec::new(); classes]];
    let mut area: BTreeMap<(usize, i64), ClassMembers> = BTreeMap::new();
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
    let class_bands = |data: &[Vec<Vec<(f64, f64)>>]| -> Vec<Series> {
        first
            .names
            .iter()
            .enumerate()
            .flat_map(|(c, n)| band(n, c, &across(&data[c]), true, Style::Line))
            .collect()
    };
    let stages = first
        .last_stage()
        .max(runs.iter().map(Run::last_stage).max().unwrap_or(0));
    let fig12: Vec<Panel> = (0..=stages)
        .map(|stage| Panel {
            title: format!("Fig. 12: 3-D layers, {} stage{}", STAGES[stage], of_members(runs)),
            x_label: "volume concentration of the class".into(),
            y_label: "y / d from the initial surface".into(),
            series: class_bands(&conc[stage]),
            ..Panel::default()
        })
        .collect();
    charts::draw(&out.join("fig12_concentration.png"), &fig12, 2, (600, 560))?;
    files.push("fig12_concentration.png".into());
    for stage in 0..=stages {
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
                series: class_bands(data),
                ..Panel::default()
            })
            .collect();
        if panels.is_empty() {
            continue;
        }
        let name = format!("fig10_11_projection_{}.png", STAGE_FILES[stage]);
        charts::draw(&out.join(&name), &panels, 3, (520, 520))?;
        files.push(name);
    }
    Ok(())
}

/// The height (y/d) up to which the fluid fraction chart draws its (α, y/d) `points`:
/// `margin` d above the highest point where α < 0.99, the top of the bed and of the grains
/// above it in any profile.
fn chart_top(points: impl Iterator<Item = (f64, f64)>, margin: f64) -> f64 {
    points
        .filter(|&(a, _)| a < 0.99)
        .map(|(_, y)| y)
        .fold(f64::NEG_INFINITY, f64::max)
        + margin
}

/// The first output of a profile file written as time, phase, cell, height, value (the
/// two-way column's fluid fraction): its (height, value) rows.
fn first_profile(text: &str) -> Result<Vec<(f64, f64)>> {
    let mut rows = Vec::new();
    let mut first: Option<&str> = None;
    for (n, line) in text.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != 5 {
            bail!("line {}: expected time, phase, cell, height, value", n + 1);
        }
        if *first.get_or_insert(cols[0]) != cols[0] {
            break;
        }
        let num = |i: usize| {
            cols[i]
                .parse::<f64>()
                .with_context(|| format!("line {}: {:?}", n + 1, cols[i]))
        };
        rows.push((num(3)?, num(4)?));
    }
    Ok(rows)
}

/// The fluid's speed |u| (m/s) at elevation `y` (m) over the outputs within the time window
/// `(from, to)` (s) at the crests of the free stream (|sin 2πt/T| > 0.99 for period
/// `period`, s), averaged over them: `profiles` holds each output's time (s) and cells
/// (elevation m, u m/s), linear between cell centres. None without a crest output or where
/// `y` lies outside the cells.
fn crest_speed(profiles: &[(f64, Vec<(f64, f64)>)], y: f64, period: f64, (from, to): (f64, f64)) -> Option<f64> {
    let speeds: Vec<f64> = profiles
        .iter()
        .filter(|(t, _)| *t >= from && *t <= to && (2.0 * PI * t / period).sin().abs() > 0.99)
        .filter_map(|(_, cells)| {
            let j = cells.windows(2).position(|w| w[0].0 <= y && y <= w[1].0)?;
            let ((y0, u0), (y1, u1)) = (cells[j], cells[j + 1]);
            Some((u0 + (y - y0) / (y1 - y0) * (u1 - u0)).abs())
        })
        .collect();
    (!speeds.is_empty()).then(|| speeds.iter().sum::<f64>() / speeds.len() as f64)
}

/// The fluid fraction of layers `width` m thick whose lowest starts at `base` m (at or below
/// the floor y = 0), from the grains' volume concentration `solid` in each (its volume over
/// the whole layer's, [`layer_concentration`]): 1 − solid over the share of the layer above
/// the floor, so that a layer the floor cuts is not counted as fluid below it.
fn fluid_fractions(solid: &[f64], base: f64, width: f64) -> Vec<f64> {
    solid
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let (lo, hi) = (base + j as f64 * width, base + (j + 1) as f64 * width);
            let inside = ((hi - lo.max(0.0)) / width).clamp(0.0, 1.0);
            if inside > 0.0 {
                1.0 - c / inside
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The bed's fluid fraction against y/d, from the grains' volume in the layers of Fig. 12
/// ([`fluid_fractions`]), of the settled bed at t = 0 and per stage: what a two-way column
/// through the bed would see (0.4 or so inside a packed bed, 1 above it).
fn fluid_fraction_profiles(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<()> {
    let profiles: Vec<Moments> = runs.iter().map(member_fluid_fractions).collect();
    // The two-way column's own cells at the first output, where the runs have them.
    let cells: Vec<(&str, Vec<(f64, f64)>)> = runs
        .iter()
        .filter(|r| !r.column_alpha.is_empty())
        .map(|r| {
            let points = r
                .column_alpha
                .iter()
                .map(|&(y, a)| ((y - r.surface) / r.d, a))
                .collect();
            (r.label.as_str(), points)
        })
        .collect();
    fluid_fraction_table(runs, &profiles, &cells).write(&out.join("fluid_fraction.csv"))?;
    draw_fluid_fraction(runs, &profiles, &cells, &out.join("fluid_fraction.png"))?;
    files.extend(["fluid_fraction.csv".into(), "fluid_fraction.png".into()]);
    Ok(())
}

/// Member `r`'s fluid fraction against y/d per moment (t = 0, then each stage it reached):
/// the moment's label and its (y/d, α) points where α is defined.
fn member_fluid_fractions(r: &Run) -> Moments {
    let mut moments = Vec::new();
    let (base, lowest, n) = layers(r);
    let w = r.bin() * r.d;
    let plan = r.case.domain.length * r.width();
    let mut when: Vec<(String, Vec<&Snapshot>)> = vec![("t = 0 (the settled bed)".into(), vec![&r.snapshots[0]])];
    for (stage, name) in STAGES.iter().enumerate().take(r.last_stage() + 1) {
        when.push((format!("{name} stage"), r.in_stage(stage)));
    }
    for (label, chosen) in when {
        let mut solid = vec![0.0; n];
        for c in 0..r.names.len() {
            let centres = chosen.iter().flat_map(|s| {
                grains_of(r, s)
                    .filter(|g| g.0 == c)
                    .map(|g| g.1 - base)
                    .collect::<Vec<_>>()
            });
            let part = layer_concentration(centres, 0.5 * r.diameters[c], w, n, plan, chosen.len());
            for (a, b) in solid.iter_mut().zip(part) {
                *a += b;
            }
        }
        let alpha = fluid_fractions(&solid, base, w);
        let points: Vec<(f64, f64)> = alpha
            .iter()
            .enumerate()
            .filter(|(_, a)| a.is_finite())
            .map(|(j, &a)| (bin_centre(lowest + j as i64, r.bin()), a))
            .collect();
        moments.push((label, points));
    }
    moments
}

/// The fluid fraction's table: a row per member, moment and layer, then the two-way
/// column's own cells.
fn fluid_fraction_table(runs: &[Run], profiles: &[Moments], cells: &[(&str, Vec<(f64, f64)>)]) -> Csv {
    let mut csv = Csv::new(["member", "when", "y_over_d", "fluid_fraction"]);
    for (r, moments) in runs.iter().zip(profiles) {
        for (label, points) in moments {
            for (y, a) in points {
                csv.row([r.label.clone(), label.clone(), format!("{y:.3}"), format!("{a:.6e}")]);
            }
        }
    }
    for (label, points) in cells {
        for (y, a) in points {
            csv.row([
                label.to_string(),
                "two-way column's cells at t = 0".into(),
                format!("{y:.3}"),
                format!("{a:.6e}"),
            ]);
        }
    }
    csv
}

/// The fluid fraction's chart at `png`: each moment's band over the members, and the first
/// two-way run's own cells.
fn draw_fluid_fraction(
    runs: &[Run],
    profiles: &[Moments],
    cells: &[(&str, Vec<(f64, f64)>)],
    png: &Path,
) -> Result<()> {
    // Per moment (t = 0, then each stage): its label and each member's profile.
    let mut sets: Vec<(String, Members)> = Vec::new();
    for moments in profiles {
        for (k, (label, points)) in moments.iter().enumerate() {
            if sets.len() <= k {
                sets.push((label.clone(), Vec::new()));
            }
            sets[k].1.push(points.clone());
        }
    }
    let mut series: Vec<Series> = sets
        .iter()
        .enumerate()
        .flat_map(|(k, (label, data))| band(label, k + 3, &across(data), true, Style::Line))
        .collect();
    if let Some((_, first)) = cells.first() {
        series.push(Series::new(
            "the two-way column's cells at t = 0",
            first.iter().map(|&(y, a)| (a, y)).collect(),
            Style::Points,
            0,
        ));
    }
    // Clear fluid above the bed is drawn up to a few d only: a grain thrown far up would
    // otherwise stretch the height axis over empty layers (the CSV keeps them all).
    let top = chart_top(series.iter().flat_map(|s| s.points.iter().copied()), 5.0);
    for s in &mut series {
        s.points.retain(|&(_, y)| y <= top);
    }
    charts::draw(
        png,
        &[Panel {
            title: format!(
                "fluid fraction of the bed, from the grains' volume in layers{}",
                of_members(runs)
            ),
            x_label: "fluid fraction α".into(),
            y_label: "y / d from the initial surface".into(),
            series,
            ..Panel::default()
        }],
        1,
        (700, 600),
    )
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

/// The grains a plane z = `plane` cuts, seen in it: (x, y, the radius of the cut disc, class)
/// of each grain `(x, y, z, radius, class)` whose sphere the plane crosses.
fn cross_section(grains: &[SliceGrain], plane: f64) -> Vec<(f64, f64, f64, usize)> {
    grains
        .iter()
        .filter_map(|g| {
            let h = g.radius * g.radius - (g.z - plane).powi(2);
            (h > 0.0).then(|| (g.x, g.y, h.sqrt(), g.class))
        })
        .collect()
}

/// Fig. 14's cross-sections: the grains the plane z = W/2 cuts (the middle of the central
/// region), at t/T = 0, 1 and 2 where the run reached them, in one picture, with a class
/// legend and a 5 cm scale bar.
fn cross_sections(r: &Run, out: &Path, files: &mut Vec<String>) -> Result<()> {
    use plotters::prelude::*;
    charts::font()?;
    let (l, plane) = (r.case.domain.length, 0.5 * r.width());
    let chosen: Vec<&Snapshot> = [0.0, 1.0, 2.0]
        .iter()
        .filter_map(|k| r.snapshots.iter().find(|s| (s.header.time - k * r.period).abs() < 1e-6))
        .collect();
    let top = r
        .snapshots
        .iter()
        .flat_map(|s| s.field("position").expect("positions")[1].iter().copied())
        .fold(0.0, f64::max)
        + r.d3();
    let scale = 2400.0 / l;
    let (band_h, strip) = (44u32, (top * scale) as u32 + 20);
    let text = ("sans-serif", 26).into_font().color(&BLACK);
    let path = out.join("fig14_cross_section.png");
    let partial = path.with_extension("partial.png");
    {
        let root =
            BitMapBackend::new(&partial, (2400, (band_h + strip) * chosen.len().max(1) as u32)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut rest = root;
        for s in &chosen {
            let (head, below) = rest.split_vertically(band_h);
            let (picture, after) = below.split_vertically(strip);
            rest = after;
            head.draw(&Text::new(
                format!(
                    "Fig. 14: cross-section at z = {plane:.4} m (the middle of the central region), t/T = {}, {}",
                    s.header.time / r.period,
                    r.label
                ),
                (10, 8),
                text.clone(),
            ))?;
            let mut at = 1500;
            for (c, label) in r.names.iter().enumerate() {
                head.draw(&Circle::new((at, 22), 10, charts::PALETTE[c % 3].filled()))?;
                head.draw(&Text::new(label.as_str(), (at + 18, 8), text.clone()))?;
                at += 200;
            }
            let bar = (0.05 * scale) as i32;
            head.draw(&PathElement::new(
                vec![(2380 - bar, 22), (2380, 22)],
                BLACK.stroke_width(4),
            ))?;
            head.draw(&Text::new("5 cm", (2380 - bar - 80, 8), text.clone()))?;
            let x = s.field("position").context("positions")?;
            let grains: Vec<SliceGrain> = (0..s.header.particles)
                .map(|i| SliceGrain {
                    x: x[0][i],
                    y: x[1][i],
                    z: x[2][i],
                    radius: 0.5 * r.diameters[s.class[i] as usize],
                    class: s.class[i] as usize,
                })
                .collect();
            let surface = strip as i32 - 10 - (r.surface * scale) as i32;
            picture.draw(&PathElement::new(
                vec![(0, surface), (2400, surface)],
                BLACK.mix(0.4).stroke_width(1),
            ))?;
            for (gx, gy, radius, c) in cross_section(&grains, plane) {
                let p = ((gx * scale) as i32, strip as i32 - 10 - (gy * scale) as i32);
                picture.draw(&Circle::new(
                    p,
                    (radius * scale).max(1.0) as i32,
                    charts::PALETTE[c % 3].filled(),
                ))?;
            }
        }
        rest.present()?;
    }
    std::fs::rename(&partial, &path)?;
    files.push("fig14_cross_section.png".into());
    Ok(())
}

/// Fig. 12's measure: the volume concentration of grains of radius `radius` (m) with centres
/// at heights `centres` (m, gathered over `samples` snapshots) in `n` horizontal layers of
/// thickness `width` (m) from y = 0 over a bed plan of area `plan` (m²): each grain counts
/// with the volume of the part of it inside each layer, not whole at its centre's layer, so
/// that a layer thinner than a grain gets its true share. Volume outside the layers is left
/// out (the caller's layers cover the bed).
fn layer_concentration(
    centres: impl IntoIterator<Item = f64>,
    radius: f64,
    width: f64,
    n: usize,
    plan: f64,
    samples: usize,
) -> Vec<f64> {
    let mut volume = vec![0.0; n];
    for y in centres {
        let lo = ((y - radius) / width).floor().max(0.0) as usize;
        let hi = (((y + radius) / width).floor() as usize).min(n.saturating_sub(1));
        for (b, v) in volume.iter_mut().enumerate().take(hi + 1).skip(lo) {
            *v += slice_volume(y, radius, b as f64 * width, (b + 1) as f64 * width);
        }
    }
    volume
        .iter()
        .map(|v| v / (plan * width * samples.max(1) as f64))
        .collect()
}

/// A grain of the wall slice: centre (m), radius (m) and class.
#[derive(Clone, Copy, Debug)]
struct SliceGrain {
    x: f64,
    y: f64,
    z: f64,
    radius: f64,
    class: usize,
}

/// Figs. 10, 11's measure: the slice's grains projected onto the wall plane z = 0 (x periodic
/// over `length`, y from 0), as a picture of square pixels of side `pixel` (m): each pixel
/// belongs to the grain whose surface is nearest the wall there (the one a camera at the wall
/// sees), so grains behind others are hidden. Returns, per class and per layer of thickness
/// `width` (n layers from y = 0), the share of the layer's pixels that the class owns; the
/// classes' shares in a layer sum to at most one.
fn projected_area_fractions(
    grains: &[SliceGrain],
    length: f64,
    width: f64,
    n: usize,
    classes: usize,
    pixel: f64,
) -> Vec<Vec<f64>> {
    let columns = ((length / pixel).round() as usize).max(1);
    let px = length / columns as f64;
    let rows = ((n as f64 * width / pixel).round() as usize).max(1);
    let py = n as f64 * width / rows as f64;
    // The nearest surface seen so far in each pixel, and its grain's class.
    let mut depth = vec![f64::INFINITY; columns * rows];
    let mut owner = vec![usize::MAX; columns * rows];
    for g in grains {
        let (j0, j1) = (((g.y - g.radius) / py).floor(), ((g.y + g.radius) / py).ceil());
        let (i0, i1) = (((g.x - g.radius) / px).floor(), ((g.x + g.radius) / px).ceil());
        for j in (j0.max(0.0) as usize)..(j1.max(0.0) as usize).min(rows) {
            let dy = (j as f64 + 0.5) * py - g.y;
            for i in i0 as i64..i1 as i64 {
                let dx = (i as f64 + 0.5) * px - g.x;
                let h = g.radius * g.radius - dx * dx - dy * dy;
                if h <= 0.0 {
                    continue;
                }
                let cell = j * columns + i.rem_euclid(columns as i64) as usize;
                let front = g.z - h.sqrt();
                if front < depth[cell] {
                    depth[cell] = front;
                    owner[cell] = g.class;
                }
            }
        }
    }
    let mut owned = vec![vec![0.0; n]; classes];
    let mut total = vec![0.0; n];
    for j in 0..rows {
        let b = (((j as f64 + 0.5) * py / width) as usize).min(n - 1);
        total[b] += columns as f64;
        for &o in &owner[j * columns..(j + 1) * columns] {
            if o < classes {
                owned[o][b] += 1.0;
            }
        }
    }
    owned
        .iter()
        .map(|row| {
            row.iter()
                .zip(&total)
                .map(|(o, t)| if *t > 0.0 { o / t } else { 0.0 })
                .collect()
        })
        .collect()
}

/// Fig. 13's measure: the half-period mean transport rate, m²/s, from the rates `q` (m²/s)
/// at the series' times `times` (s) of a flow of period `period` (s). Each half period's
/// rows give the half's signed mean (a row at a half's end belongs to the half it ends);
/// the result is the mean of those means' magnitudes, with the number of half periods that
/// had rows. None without rows.
fn half_period_mean_rate(times: &[f64], q: &[f64], period: f64) -> Option<(f64, usize)> {
    let half = 0.5 * period;
    let mut sums: Vec<(i64, f64, usize)> = Vec::new();
    for (&t, &v) in times.iter().zip(q) {
        let k = ((t / half) * (1.0 - 1e-12)).floor() as i64;
        match sums.last_mut() {
            Some(last) if last.0 == k => {
                last.1 += v;
                last.2 += 1;
            }
            _ => sums.push((k, v, 1)),
        }
    }
    let means: Vec<f64> = sums.iter().map(|&(_, s, n)| (s / n as f64).abs()).collect();
    (!means.is_empty()).then(|| (means.iter().sum::<f64>() / means.len() as f64, means.len()))
}

/// The run's own peak bed shear, Pa: the largest |τ_b| of each half period of `period` (s)
/// among the series' rows (times `times`, s; shear `tau`, Pa), averaged over the half
/// periods, with their number. Only half periods the rows cover from start to end count
/// (the first row within a twentieth of a half period of its start, the last of its end), so
/// that a run's cut-off half does not lower the mean. Only rows within the time window
/// `(from, to)` (s) count, so that a half period reaching outside it is not whole. None
/// without such a half period.
fn peak_bed_shear(times: &[f64], tau: &[f64], period: f64, (from, to): (f64, f64)) -> Option<(f64, usize)> {
    let half = 0.5 * period;
    let mut halves: Vec<(i64, f64, f64, f64)> = Vec::new();
    for (&t, &v) in times.iter().zip(tau).filter(|(&t, _)| t >= from && t <= to) {
        let k = ((t / half) * (1.0 - 1e-12)).floor() as i64;
        match halves.last_mut() {
            Some(h) if h.0 == k => {
                h.1 = h.1.max(v.abs());
                h.3 = t;
            }
            _ => halves.push((k, v.abs(), t, t)),
        }
    }
    let whole: Vec<f64> = halves
        .iter()
        .filter(|&&(k, _, first, last)| {
            first - k as f64 * half <= 0.05 * half && (k + 1) as f64 * half - last <= 0.05 * half
        })
        .map(|h| h.1)
        .collect();
    (!whole.is_empty()).then(|| (whole.iter().sum::<f64>() / whole.len() as f64, whole.len()))
}

/// One class's transport in a stage.
#[derive(Clone, Copy, Debug, Default)]
struct Transport {
    /// Half-period mean |q|, m²/s, per stage (NaN where the stage was not reached).
    q: [f64; 2],
    /// The same as Madsen & Grant's Φ = q/(w_s d), per stage.
    phi: [f64; 2],
    /// The same as the unidirectional formulas' Φ = q/√((s − 1) g d³), per stage.
    phi_sqrt: [f64; 2],
    /// The class's Shields number the rates are held against ([`class_shields`]).
    shields: f64,
}

/// The run's Shields number of class `c`: from its own peak bed shear where series.csv has
/// it, else from Tanaka & Thu's f_w; with which it is.
fn class_shields(r: &Run, c: usize) -> (f64, &'static str) {
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let d = r.diameters[c];
    match own_peak_shear(r, (0.0, f64::INFINITY)) {
        Some((tau, _)) => (
            tau / ((s - 1.0) * g * r.case.fluid.density * d),
            "the run's own peak bed shear",
        ),
        None => {
            let fw = tanaka_thu(r);
            (0.5 * fw * r.u_max * r.u_max / ((s - 1.0) * g * d), "Tanaka & Thu's f_w")
        }
    }
}

/// Tanaka & Thu's (1994) rough-bed friction factor for k_s = d_m (docs/physics.md §1).
fn tanaka_thu(r: &Run) -> f64 {
    column::analytic::tanaka_thu(r.u_max, r.period, r.dm)
}

/// The run's peak bed shear from series.csv ([`peak_bed_shear`]).
fn own_peak_shear(r: &Run, window: (f64, f64)) -> Option<(f64, usize)> {
    let (t, b) = (r.column("time_s")?, r.column("bed_shear_Pa")?);
    let (times, tau): (Vec<f64>, Vec<f64>) = r.series.iter().map(|row| (row[t], row[b])).unzip();
    if tau.iter().all(|v| v.is_nan()) {
        return None;
    }
    peak_bed_shear(&times, &tau, r.period, window)
}

/// The stages the report's flow figures are given for, with their time windows (s): the
/// developing stage (t/T 0–1, docs/physics.md §7), and the fully developed stage (t/T ≥ 1)
/// when every run holds a whole half period of it. A two-way column starts from still,
/// nearly laminar fluid and develops its turbulence over the first period, so the two
/// stages differ.
fn flow_stages(runs: &[Run]) -> Vec<(&'static str, (f64, f64))> {
    let period = runs[0].period;
    let developed = runs.iter().all(|r| {
        let last = r.column("time_s").zip(r.series.last()).map(|(t, row)| row[t]);
        last.is_some_and(|t| t >= 1.5 * period * (1.0 - 1e-9))
    });
    let mut stages = vec![("the developing stage, t/T 0–1", (0.0, period * (1.0 + 1e-9)))];
    if developed {
        stages.push((
            "the fully developed stage, t/T ≥ 1",
            (period * (1.0 - 1e-9), f64::INFINITY),
        ));
    }
    stages
}

/// The report's sentences on the runs' own flow, stage by stage: the peak bed shear (with
/// its f_w and Ψ) and the fluid's speed d_m above the initial surface at the crests.
fn flow_figures(runs: &[Run]) -> String {
    let r = &runs[0];
    let s = r.case.grains.density / r.case.fluid.density;
    let rho = r.case.fluid.density;
    let mut text = String::new();
    for (stage, window) in flow_stages(runs) {
        let own: Vec<(f64, usize)> = runs.iter().filter_map(|r| own_peak_shear(r, window)).collect();
        if !own.is_empty() {
            let tau: Vec<f64> = own.iter().map(|o| o.0).collect();
            let f: Vec<f64> = tau.iter().map(|t| 2.0 * t / (rho * r.u_max * r.u_max)).collect();
            let psi: Vec<f64> = tau
                .iter()
                .map(|t| t / ((s - 1.0) * rho * r.case.domain.gravity * r.dm))
                .collect();
            let _ = write!(
                text,
                " From the runs' own bed shear (the built-in column's, series.csv; {} run(s), {} half periods each, in \
                 {stage}): peak |τ_b| {} Pa, so f_w = 2 τ_b/(ρ U_max²) = {} and Ψ = {}.",
                own.len(),
                own[0].1,
                pm(&tau, ""),
                pm(&f, ""),
                pm(&psi, "")
            );
        }
        let crest: Vec<f64> = runs
            .iter()
            .filter_map(|r| crest_speed(&r.fluid, r.surface + r.dm, r.period, window))
            .collect();
        if !crest.is_empty() {
            let _ = write!(
                text,
                " The fluid's speed d_m above the initial surface at the crests of the free stream (|sin ωt| > 0.99, \
                 fluid.csv, in {stage}): {} m/s over {} run(s), against U_max = {} m/s.",
                pm(&crest, ""),
                crest.len(),
                r.u_max
            );
        }
    }
    if r.case.coupling.mode == crate::case::CouplingMode::TwoWay {
        let g = r.case.domain.gravity;
        let theta = column::analytic::wilson_mobile_bed_shields(r.u_max, r.period, r.dm, s, g);
        let fixed = 0.5 * tanaka_thu(r) * r.u_max * r.u_max / ((s - 1.0) * g * r.dm);
        let tau = |psi: f64| psi * (s - 1.0) * rho * g * r.dm;
        let _ = write!(
            text,
            " A bed in sheet flow is rougher than its resting grains: Wilson's (1989) mobile-bed roughness k_s = 5Ψ d_m \
             in Tanaka & Thu's f_w gives Ψ = {theta:.3} (τ_b = {:.2} Pa), against Ψ = {fixed:.3} (τ_b = {:.2} Pa) for \
             the fixed bed's k_s = d_m of the one-way wall (docs/physics.md, \"Bed shear of a two-way run\").",
            tau(theta),
            tau(fixed)
        );
    }
    text
}

/// Fig. 13: half-period mean transport rate of each class against its Shields number, each
/// member's points, with Madsen & Grant's Φ = 12.5 Ψ³. Returns each member's rates.
fn transport_rates(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Vec<Vec<Transport>>> {
    let mut result = Vec::new();
    let mut rates = Vec::new();
    for r in runs {
        let (per_class, rows) = member_rates(r)?;
        result.push(per_class);
        rates.extend(rows);
    }
    transport_table(&rates).write(&out.join("fig13_transport.csv"))?;
    draw_transport(runs.len(), &rates, &out.join("fig13_transport.png"))?;
    files.extend(["fig13_transport.csv".into(), "fig13_transport.png".into()]);
    Ok(result)
}

/// One class's half-period mean transport rate in one stage of one member: q (m²/s) over
/// `halves` half periods, as Φ = q/(w_s d) and q/√((s − 1) g d³), against the class's
/// Shields number and where that came from.
struct Rate<'a> {
    member: &'a str,
    class: &'a str,
    stage: usize,
    halves: usize,
    q: f64,
    phi: f64,
    phi_sqrt: f64,
    shields: f64,
    from: &'static str,
}

/// Member `r`'s transport per class and stage ([`half_period_mean_rate`] of series.csv's
/// rates): its [`Transport`] per class and a [`Rate`] per class and stage reached.
fn member_rates(r: &Run) -> Result<(Vec<Transport>, Vec<Rate<'_>>)> {
    let t_col = r.column("time_s").context("series.csv has no time column")?;
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let cd = r.case.fluid.drag_coefficient;
    let mut per_class = Vec::new();
    let mut rates = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        let col = r
            .column(&format!("transport_{name}_m2_s"))
            .context("series.csv has no transport column")?;
        let d = r.diameters[c];
        let (shields, from) = class_shields(r, c);
        let ws = (4.0 * (s - 1.0) * g * d / (3.0 * cd)).sqrt();
        let mut t = Transport {
            q: [f64::NAN; 2],
            phi: [f64::NAN; 2],
            phi_sqrt: [f64::NAN; 2],
            shields,
        };
        for stage in 0..2 {
            let (times, values): (Vec<f64>, Vec<f64>) = r
                .series
                .iter()
                .filter(|row| row[t_col] > 0.0 && r.stage(row[t_col]) == stage)
                .map(|row| (row[t_col], row[col]))
                .unzip();
            let Some((q, halves)) = half_period_mean_rate(&times, &values, r.period) else {
                continue;
            };
            t.q[stage] = q;
            t.phi[stage] = q / (ws * d);
            t.phi_sqrt[stage] = q / ((s - 1.0) * g * d.powi(3)).sqrt();
            rates.push(Rate {
                member: &r.label,
                class: name,
                stage,
                halves,
                q,
                phi: q / (ws * d),
                phi_sqrt: q / ((s - 1.0) * g * d.powi(3)).sqrt(),
                shields,
                from,
            });
        }
        per_class.push(t);
    }
    Ok((per_class, rates))
}

/// Fig. 13's table: a row per [`Rate`].
fn transport_table(rates: &[Rate]) -> Csv {
    let mut csv = Csv::new([
        "member",
        "class",
        "stage",
        "half_periods",
        "q_m2_s",
        "phi_ws",
        "phi_sqrt",
        "shields",
        "shields_from",
    ]);
    for r in rates {
        csv.row([
            r.member.to_string(),
            r.class.to_string(),
            r.stage.to_string(),
            r.halves.to_string(),
            format!("{:.6e}", r.q),
            format!("{:.6e}", r.phi),
            format!("{:.6e}", r.phi_sqrt),
            format!("{:.4}", r.shields),
            r.from.to_string(),
        ]);
    }
    csv
}

/// Fig. 13's chart at `png`: Φ against Ψ per stage, one point per member, class and stage,
/// with Madsen & Grant's Φ = 12.5 Ψ³ over the points' range.
fn draw_transport(members: usize, rates: &[Rate], png: &Path) -> Result<()> {
    let points: Vec<(usize, (f64, f64))> = rates.iter().map(|r| (r.stage, (r.shields, r.phi.max(1e-9)))).collect();
    let mut series: Vec<Series> = (0..2)
        .map(|stage| {
            Series::new(
                STAGES[stage],
                points.iter().filter(|p| p.0 == stage).map(|p| p.1).collect(),
                Style::Points,
                stage,
            )
        })
        .collect();
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), p| (l.min(p.1 .0), h.max(p.1 .0)));
    if lo.is_finite() {
        series.push(Series::new(
            "Madsen & Grant Φ = 12.5 Ψ³",
            (0..=20)
                .map(|i| {
                    let psi = lo * 0.8 * (hi * 1.25 / (lo * 0.8)).powf(i as f64 / 20.0);
                    (psi, 12.5 * psi.powi(3))
                })
                .collect(),
            Style::Line,
            3,
        ));
    }
    charts::draw(
        png,
        &[Panel {
            title: format!(
                "Fig. 13: half-period mean transport rate per class and stage ({} run(s), one point each)",
                members
            ),
            x_label: "Shields number Ψ_k of the class".into(),
            y_label: "Φ = q / (w_s d_k)".into(),
            series,
            log_x: true,
            log_y: true,
        }],
        1,
        (800, 600),
    )
}

/// Egiazaroff's (1965) hiding function τ*_ck/τ*_cm = [log 19 / log(19 d_k/d_m)]².
fn egiazaroff(x: f64) -> f64 {
    (19f64.log10() / (19.0 * x).log10()).powi(2)
}

/// Fig. 6's onset of one class: in each accelerating quarter (the first half of each half
/// period of `period` s) among the series' rows (times `times` s, ascending), the bed shear
/// |τ_b| (`tau`, Pa) at the first row whose top-layer speed (`speed`, m/s) exceeds
/// `threshold` after a row at or below it: a class still moving from the last half period
/// has not started in this one. Their mean, or none where the class never started from rest.
fn onset_shear(times: &[f64], speed: &[f64], tau: &[f64], threshold: f64, period: f64) -> Option<f64> {
    let end = times.last().copied().unwrap_or(0.0);
    let quarters = (end / (0.5 * period)).floor() as usize;
    let found: Vec<f64> = (0..quarters)
        .filter_map(|h| {
            let (t0, t1) = (h as f64 * 0.5 * period, (h as f64 + 0.5) * 0.5 * period);
            (0..times.len())
                .filter(|&k| times[k] > t0 && times[k] <= t1)
                .skip_while(|&k| speed[k] > threshold)
                .find(|&k| speed[k] > threshold)
                .map(|k| tau[k].abs())
        })
        .collect();
    (!found.is_empty()).then(|| found.iter().sum::<f64>() / found.len() as f64)
}

/// Fig. 6's ratios: the critical Shields numbers `shields` of the classes that moved, as
/// (class, ln(d_k/d_m), τ*_ck) in ascending size, over d_m's, interpolated linearly in
/// ln d between the two classes around d_m (extrapolated from the nearest two): (class,
/// d_k/d_m, τ*_ck/τ*_cm). None for fewer than two classes.
fn hiding_ratios(shields: &[(usize, f64, f64)]) -> Option<OnsetRatios> {
    if shields.len() < 2 {
        return None;
    }
    let i = shields.partition_point(|p| p.1 < 0.0).clamp(1, shields.len() - 1);
    let (a, b) = (shields[i - 1], shields[i]);
    let at_dm = a.2 + (b.2 - a.2) * (0.0 - a.1) / (b.1 - a.1);
    Some(shields.iter().map(|&(c, x, v)| (c, x.exp(), v / at_dm)).collect())
}

/// Fig. 6's measure for one run: per class, (d_k/d_m, τ*_ck/τ*_cm), where the class started
/// to move ([`onset_shear`], [`hiding_ratios`]). None where the run lacks the bed shear or
/// fewer than two classes moved.
fn onset_ratios(r: &Run) -> Option<OnsetRatios> {
    let (t_col, tau_col) = (r.column("time_s")?, r.column("bed_shear_Pa")?);
    if r.series.iter().all(|row| row[tau_col].is_nan()) {
        return None;
    }
    let s = r.case.grains.density / r.case.fluid.density;
    let g = r.case.domain.gravity;
    let times: Vec<f64> = r.series.iter().map(|row| row[t_col]).collect();
    let tau: Vec<f64> = r.series.iter().map(|row| row[tau_col]).collect();
    let mut shields = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        let col = r.column(&format!("top_speed_{name}_m_s"))?;
        let speed: Vec<f64> = r.series.iter().map(|row| row[col]).collect();
        let threshold = r.case.post.onset_speed * ((s - 1.0) * g * r.diameters[c]).sqrt();
        if let Some(critical) = onset_shear(&times, &speed, &tau, threshold, r.period) {
            shields.push((
                c,
                (r.diameters[c] / r.dm).ln(),
                critical / ((s - 1.0) * g * r.case.fluid.density * r.diameters[c]),
            ));
        }
    }
    hiding_ratios(&shields)
}

/// One run's onset of motion as the report judges it: the largest factor off Egiazaroff's
/// curve over the classes, and ln(τ_c,large/τ_c,small), how much the critical bed shear
/// rises from the smallest to the largest class (NaN where either did not start from rest).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Onset {
    off_curve: f64,
    rise: f64,
}

/// ln(τ_c,large/τ_c,small) from a run's ratios τ*_ck/τ*_cm at d_k/d_m (`ratios`, of
/// `classes` classes): τ_ck = τ*_ck (σ − ρ) g d_k, so the ratio of two critical shears is
/// that of (τ*_ck/τ*_cm) d_k/d_m. NaN where the smallest or the largest class is missing.
fn critical_shear_rise(ratios: &[(usize, f64, f64)], classes: usize) -> f64 {
    let shear = |c: usize| ratios.iter().find(|r| r.0 == c).map(|&(_, x, y)| y * x);
    match (shear(0), shear(classes.saturating_sub(1))) {
        (Some(small), Some(large)) if classes > 1 => (large / small).ln(),
        _ => f64::NAN,
    }
}

/// Fig. 6: the critical bed shear for the onset of motion of each class against d_k/d_m, as
/// τ*_ck/τ*_cm, every member's points, with Egiazaroff's curve. Returns each member's
/// [`Onset`]; none where no member has the bed shear.
fn onset_of_motion(runs: &[Run], out: &Path, files: &mut Vec<String>) -> Result<Option<Vec<Onset>>> {
    let all: Vec<(usize, OnsetRatios)> = runs
        .iter()
        .enumerate()
        .filter_map(|(m, r)| onset_ratios(r).map(|o| (m, o)))
        .collect();
    if all.is_empty() {
        return Ok(None);
    }
    let mut csv = Csv::new([
        "member",
        "class",
        "d_over_dm",
        "shields_ratio_run",
        "shields_ratio_egiazaroff",
    ]);
    let mut points = Vec::new();
    let mut worst = Vec::new();
    for (m, ratios) in &all {
        let r = &runs[*m];
        for &(c, x, y) in ratios {
            csv.row([
                r.label.clone(),
                r.names[c].clone(),
                format!("{x:.4}"),
                format!("{y:.6e}"),
                format!("{:.6e}", egiazaroff(x)),
            ]);
            points.push((x, y));
        }
        worst.push(Onset {
            off_curve: ratios
                .iter()
                .map(|&(_, x, y)| (y / egiazaroff(x)).ln().abs())
                .fold(0.0, f64::max)
                .exp(),
            rise: critical_shear_rise(ratios, r.names.len()),
        });
    }
    csv.write(&out.join("fig6_onset.csv"))?;
    let curve: Vec<(f64, f64)> = (0..=40)
        .map(|i| 0.3 * (3.0f64 / 0.3).powf(i as f64 / 40.0))
        .map(|x| (x, egiazaroff(x)))
        .collect();
    charts::draw(
        &out.join("fig6_onset.png"),
        &[Panel {
            title: format!(
                "Fig. 6: critical bed shear for the onset of motion ({} run(s))",
                all.len()
            ),
            x_label: "d_k / d_m".into(),
            y_label: "τ*_ck / τ*_cm".into(),
            series: vec![
                Series::new("each run's classes", points, Style::Points, 1),
                Series::new("Egiazaroff (1965)", curve, Style::Line, 3),
            ],
            log_x: true,
            log_y: true,
        }],
        1,
        (700, 520),
    )?;
    files.extend(["fig6_onset.csv".into(), "fig6_onset.png".into()]);
    Ok(Some(worst))
}

/// A run's excursion check ([`excursion`]): per class, its surface grains' half-period
/// travels; and the furthest travel's story.
struct Excursions {
    classes: Vec<excursion::ClassTravel>,
    furthest: Option<Furthest>,
}

/// The grain that travels furthest in a half period: its class, half period, travel (m),
/// highest centre above the surface at the half's start (in d), whether its centre left the
/// column (above its top), and the classes of the grains it touched in the last snapshot
/// before it left the bed (none where it never left it).
struct Furthest {
    class: usize,
    half: usize,
    distance: f64,
    rise: f64,
    left_column: Option<bool>,
    touched: Option<Vec<usize>>,
}

/// The excursion check of one run ([`excursion::travels`] over its snapshots, the surface
/// squares of `coupling.surface_patch` d_m and a depth of one d_m).
fn excursions(r: &Run) -> Excursions {
    let fields: Vec<&[Vec<f64>; 3]> = r
        .snapshots
        .iter()
        .map(|s| s.field("position").expect("positions"))
        .collect();
    let frames: Vec<excursion::Frame> = r
        .snapshots
        .iter()
        .zip(&fields)
        .map(|(s, x)| excursion::Frame {
            time: s.header.time,
            x: &x[0],
            y: &x[1],
            z: &x[2],
        })
        .collect();
    let plan = excursion::Plan {
        length: r.case.domain.length,
        width: r.width(),
        patch: r.case.coupling.surface_patch * r.dm,
        depth: r.dm,
    };
    let class = &r.snapshots[0].class;
    let diameters: Vec<f64> = class.iter().map(|&c| r.diameters[c as usize]).collect();
    let travels = excursion::travels(&frames, &plan, r.period, &diameters);
    let classes = excursion::by_class(&travels, class, r.names.len());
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
                excursion::touching(&frames[k], &diameters, t.grain, plan.length, 0.05 * r.diameters[0])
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

/// Figs. 7, 8: side view (grains within d₃ of the z = 0 wall, in x–y, as seen through that
/// wall: the grains nearest it drawn last) and top view (the top layer, in x–z, as seen from
/// above: the highest drawn last) at the start and at the end of each stage the run reached;
/// each picture says which view is which, of which run, and at what t/T, with a class legend
/// and a 5 cm scale bar.
fn views(r: &Run, out: &Path, files: &mut Vec<String>) -> Result<()> {
    charts::font()?;
    for t in [0.0, 0.5, 1.0, 1.5, 2.0].map(|k| k * r.period) {
        let Some(s) = r.snapshots.iter().find(|s| (s.header.time - t).abs() < 1e-6) else {
            continue;
        };
        let name = format!("fig7_8_views_t{}T.png", t / r.period);
        draw_views(r, s, t / r.period, &out.join(&name))?;
        files.push(name);
    }
    Ok(())
}

/// The grains of a snapshot at positions `x` seen through the z = 0 wall (those within `d3`
/// of it, farthest first so that the nearest are drawn on top) and from above (those within
/// `d3` of the highest, `top`, lowest first).
fn visible_grains(x: &[Vec<f64>; 3], top: f64, d3: f64) -> (Vec<usize>, Vec<usize>) {
    let mut wall: Vec<usize> = (0..x[0].len()).filter(|&i| x[2][i] < d3).collect();
    wall.sort_by(|&a, &b| x[2][b].total_cmp(&x[2][a]));
    let mut layer: Vec<usize> = (0..x[0].len()).filter(|&i| x[1][i] > top - d3).collect();
    layer.sort_by(|&a, &b| x[1][a].total_cmp(&x[1][b]));
    (wall, layer)
}

/// Figs. 7 and 8 of snapshot `s` at t/T = `phase` into `path` (written atomically): a
/// heading with the classes' colours and a 5 cm bar, the side view and the top view, the
/// grains at true size.
fn draw_views(r: &Run, s: &Snapshot, phase: f64, path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let (l, w) = (r.case.domain.length, r.width());
    let d3 = r.d3();
    let colour = |c: usize| charts::PALETTE[c % 3];
    let text = ("sans-serif", 26).into_font().color(&BLACK);
    let x = s.field("position").context("positions")?;
    let top = x[1].iter().copied().fold(0.0, f64::max);
    let scale = 2400.0 / l;
    let band = 44u32;
    let (pw, side_h, top_h) = (2400u32, (top * 1.1 * scale) as u32 + 20, (w * scale) as u32 + 20);
    let partial = path.with_extension("partial.png");
    {
        let root = BitMapBackend::new(&partial, (pw, 2 * band + side_h + top_h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, rest) = root.split_vertically(band);
        let (side, rest) = rest.split_vertically(side_h);
        let (mid, topv) = rest.split_vertically(band);
        head.draw(&Text::new(
            format!(
                "Fig. 7: side view through the z = 0 wall (grains within d₃ of it), t/T = {phase}, {}",
                r.label
            ),
            (10, 8),
            text.clone(),
        ))?;
        mid.draw(&Text::new(
            format!("Fig. 8: top view from above (the grains within d₃ of the highest), t/T = {phase}"),
            (10, 8),
            text.clone(),
        ))?;
        let mut at = 1350;
        for (c, label) in r.names.iter().enumerate() {
            head.draw(&Circle::new((at, 22), 10, colour(c).filled()))?;
            head.draw(&Text::new(
                format!("{label} ({:.2} mm)", 1000.0 * r.diameters[c]),
                (at + 18, 8),
                text.clone(),
            ))?;
            at += 260;
        }
        let bar = (0.05 * scale) as i32;
        let end = pw as i32 - 20;
        head.draw(&PathElement::new(
            vec![(end - bar, 22), (end, 22)],
            BLACK.stroke_width(4),
        ))?;
        head.draw(&Text::new("5 cm", (end - bar - 80, 8), text.clone()))?;
        let (wall, layer) = visible_grains(x, top, d3);
        let radius = |i: usize| (0.5 * r.diameters[s.class[i] as usize] * scale) as i32;
        for i in wall {
            let p = ((x[0][i] * scale) as i32, side_h as i32 - 10 - (x[1][i] * scale) as i32);
            side.draw(&Circle::new(p, radius(i), colour(s.class[i] as usize).filled()))?;
        }
        for i in layer {
            let p = ((x[0][i] * scale) as i32, 10 + (x[2][i] * scale) as i32);
            topv.draw(&Circle::new(p, radius(i), colour(s.class[i] as usize).filled()))?;
        }
        root.present()?;
    }
    std::fs::rename(&partial, path)?;
    Ok(())
}

/// How a stated inequality is judged over the members.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rule {
    /// The members' mean is positive by more than two standard errors (with one member, the
    /// value is positive).
    Mean,
    /// Every member's value is positive (a bound, like the excursion check).
    Every,
}

/// One stated inequality of an observation: `values` (one per member) must be positive.
#[derive(Clone, Debug)]
struct Test {
    values: Vec<f64>,
    rule: Rule,
}

impl Test {
    fn mean(values: Vec<f64>) -> Self {
        Test {
            values,
            rule: Rule::Mean,
        }
    }

    /// Whether the inequality holds by its rule.
    fn holds(&self) -> bool {
        let finite: Vec<f64> = self.values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            return false;
        }
        match self.rule {
            Rule::Every => finite.iter().all(|&v| v > 0.0),
            Rule::Mean => {
                let (m, se) = mean_se(&finite);
                if se.is_finite() {
                    m > 2.0 * se
                } else {
                    m > 0.0
                }
            }
        }
    }
}

/// What the observations are judged on, per member.
struct Evidence<'a> {
    rises: &'a [Vec<(f64, f64)>],
    fastest: &'a [Option<f64>],
    layers: &'a [Layering],
    surface: &'a [SurfaceDensity],
    transport: &'a [Vec<Transport>],
    onset: Option<&'a [Onset]>,
    excursions: &'a [Excursions],
}

/// Member by member, `a − b`.
fn minus(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// "name mean ± SE unit" for each class, `values(c)` being class c's numbers over the members.
fn per_class(names: &[String], values: impl Fn(usize) -> Vec<f64>, unit: &str) -> String {
    names
        .iter()
        .enumerate()
        .map(|(c, n)| format!("{n} {}", pm(&values(c), unit)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An observation from its tests: it matches when every test holds.
fn judged(group: Group, paper: &str, shown: String, tests: &[Test], chart: &'static str) -> Observation {
    Observation {
        group,
        paper: paper.into(),
        shown,
        matches: tests.iter().all(Test::holds),
        chart,
    }
}

/// The paper's claims, each judged over the members by its own function, in the order of
/// the report; a claim that the runs cannot judge (too short, nothing measured) is left out.
fn observe(runs: &[Run], e: &Evidence) -> Vec<Observation> {
    let sorting: [fn(&Runs, &Evidence) -> Option<Observation>; 15] = [
        small_fall_and_large_rise,
        grading_levels_off,
        large_centroid_fluctuates_most,
        layers_from_the_top,
        sheet_reaches_five_diameters_down,
        transport_shifts_to_the_large,
        transport_slants_upward,
        small_grains_fastest,
        small_profile_stays_low,
        convex_profiles_when_developed,
        inflection_when_developing,
        surface_density_shifts_in_the_half_cycle,
        projection_overestimates_as_voids_open,
        wall_slows_the_large_grains,
        hiding_follows_egiazaroff,
    ];
    let always: [fn(&Runs, &Evidence) -> Option<Observation>; 5] = [
        shields_against_tanaka_thu,
        uniform_transport_against_formulas,
        excursions_within_the_domain,
        overlaps_within_the_guard,
        fluid_share_of_the_cost,
    ];
    let graded = runs[0].names.len() > 1;
    let claims = sorting.iter().filter(|_| graded).chain(&always);
    claims.filter_map(|claim| claim(&Runs(runs), e)).collect()
}

/// The members a claim is judged over, and what every claim asks of them.
struct Runs<'a>(&'a [Run]);

impl Runs<'_> {
    /// The class names, and the smallest and largest class.
    fn classes(&self) -> (&[String], usize, usize) {
        let names = &self.0[0].names;
        (names, 0, names.len() - 1)
    }

    /// `f` of each member.
    fn every(&self, f: &dyn Fn(usize) -> f64) -> Vec<f64> {
        (0..self.0.len()).map(f).collect()
    }

    /// Whether every member ran into the fully developed stage (t/T ≥ 1.5).
    fn developed(&self) -> bool {
        self.0.iter().all(|r| r.reached() > 1.5)
    }
}

/// Fig. 5: by t/T ≈ 1 the small grains' centroid has fallen and the large grains' risen.
fn small_fall_and_large_rise(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let rise1 = |c: usize| runs.every(&|m| e.rises[m][c].0);
    Some(judged(
        Group::Claims,
        "By t/T ≈ 1 the small grains' centroid has fallen and the large grains' risen",
        format!("rise at t/T = 1: {}", per_class(names, rise1, " d")),
        &[
            Test::mean(rise1(small).iter().map(|v| -v).collect()),
            Test::mean(rise1(large)),
        ],
        "fig5_centroid_rise.png",
    ))
}

/// Fig. 5: the grading develops within the first period, then levels off (runs into the
/// fully developed stage only).
fn grading_levels_off(runs: &Runs, e: &Evidence) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let (names, small, large) = runs.classes();
    let first_period = |c: usize| runs.every(&|m| e.rises[m][c].0.abs());
    let second_period = |c: usize| runs.every(&|m| (e.rises[m][c].1 - e.rises[m][c].0).abs());
    let diff = |c: usize| minus(&first_period(c), &second_period(c));
    Some(judged(
        Group::Claims,
        "The grading develops within the first period, then levels off",
        format!(
            "size of the rise in period 1 less that of its change in period 2: {} {}, {} {}",
            names[small],
            pm(&diff(small), " d"),
            names[large],
            pm(&diff(large), " d")
        ),
        &[Test::mean(diff(small)), Test::mean(diff(large))],
        "fig5_centroid_rise.png",
    ))
}

/// Fig. 12: in the fully developed stage the layers are, from the top, large, middle, small.
fn layers_from_the_top(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let share = |c: usize| runs.every(&|m| e.layers[m].share_change[c]);
    let centroid = |c: usize| runs.every(&|m| e.layers[m].rise[c]);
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

/// Fig. 13: the small class's transport rate falls from the developing to the fully
/// developed stage, the large class's rises (runs into the fully developed stage only).
fn transport_shifts_to_the_large(runs: &Runs, e: &Evidence) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let (names, small, large) = runs.classes();
    let q = |c: usize, stage: usize| runs.every(&|m| e.transport[m][c].q[stage]);
    let fall = minus(&q(small, 0), &q(small, 1));
    let rise = minus(&q(large, 1), &q(large, 0));
    Some(judged(
        Group::Claims,
        "The small class's transport rate falls from the developing to the fully developed stage, the large class's rises",
        format!(
            "half-period mean q, stage 1 less stage 2: {} {} m²/s; stage 2 less stage 1: {} {} m²/s",
            names[small],
            pm(&fall.iter().map(|v| v * 1e6).collect::<Vec<_>>(), " × 10⁻⁶"),
            names[large],
            pm(&rise.iter().map(|v| v * 1e6).collect::<Vec<_>>(), " × 10⁻⁶")
        ),
        &[Test::mean(fall), Test::mean(rise)],
        "fig13_transport.png",
    ))
}

/// Fig. 9: the small grains move fastest in the accelerating phase.
fn small_grains_fastest(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let lead: Vec<f64> = e.fastest.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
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

/// Fig. 6: "Both the results of the experiment and the numerical simulation show an
/// increased tendency of critical bottom shear with an increase in normalized particle
/// diameter", as Egiazaroff's curve: the critical bed shear rises from the small to the large
/// class (by more than two standard errors), and every class lies within `post.hiding_factor`
/// of the curve (where the runs' onsets could be measured; an onset counts only from rest).
fn hiding_follows_egiazaroff(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let onset = e.onset.as_ref()?;
    let worst: Vec<f64> = onset.iter().map(|o| o.off_curve).collect();
    let rise: Vec<f64> = onset.iter().map(|o| o.rise).collect();
    let (names, small, large) = runs.classes();
    Some(judged(
        Group::Claims,
        "The critical bed shear rises with the grain size, following Egiazaroff's hiding curve (Fig. 6)",
        format!(
            "ln(τ_c {} / τ_c {}) {} ({} of {} run(s) with both onsets from rest); largest factor off Egiazaroff's \
             curve over the classes {}",
            names[large],
            names[small],
            pm(&rise, ""),
            rise.iter().filter(|v| v.is_finite()).count(),
            onset.len(),
            pm(&worst, "")
        ),
        &[
            Test::mean(rise.clone()),
            Test::mean(worst.iter().map(|w| runs.0[0].case.post.hiding_factor - w).collect()),
        ],
        "fig6_onset.png",
    ))
}

/// Whether any member measured a value: a row whose every value is NaN (a run too short, a
/// phase with no snapshot) is left out of the report rather than judged.
fn measured(values: &[f64]) -> bool {
    values.iter().any(|v| v.is_finite())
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

/// Fig. 5 (§4.1): "the fluctuation of the concentration centroid of large particles is
/// clearly visible in comparison with the small and middle particles": each class's mean
/// centre height (series.csv) about its straight trend in each stage
/// ([`fluctuation::detrended_std`]), averaged over the stages; the large class's exceeds
/// each other class's.
fn large_centroid_fluctuates_most(runs: &Runs, _: &Evidence) -> Option<Observation> {
    let (names, _, large) = runs.classes();
    let spread = |c: usize| {
        runs.every(&|m| {
            let r = &runs.0[m];
            let (Some(t), Some(h)) = (r.column("time_s"), r.column(&format!("height_{}_m", r.names[c]))) else {
                return f64::NAN;
            };
            let (times, heights): (Vec<f64>, Vec<f64>) = r.series.iter().map(|row| (row[t], row[h])).unzip();
            let stages: Vec<f64> = (0..=r.last_stage().min(1))
                .map(|k| fluctuation::detrended_std(&times, &heights, (k as f64 * r.period, (k + 1) as f64 * r.period)))
                .filter(|v| v.is_finite())
                .collect();
            stages.iter().sum::<f64>() / stages.len() as f64 / r.d
        })
    };
    if !measured(&spread(large)) {
        return None;
    }
    let tests: Vec<Test> = (0..large)
        .map(|c| Test::mean(minus(&spread(large), &spread(c))))
        .collect();
    Some(judged(
        Group::Claims,
        "Fig. 5: the large class's centroid fluctuates more than the small and middle classes'",
        format!(
            "standard deviation of each class's centroid about its trend in each stage: {}",
            per_class(names, spread, " d")
        ),
        &tests,
        "fig5_centroid_rise.png",
    ))
}

/// §4.2: "the layer occupied by small particles at the bottom of the sheetflow layer (−5.0 <
/// y/d < 0.0)": the sheet flow reaches down to about y/d = −5 at the crests. The moving
/// layer's bottom is the lowest height bin of the wall layer's phase-averaged profile of all
/// classes at φ = 4π/8 (both crests) in the fully developed stage from which every bin above
/// moves faster than `post.onset_speed` √((s − 1) g d) ([`profile_shape::moving_bottom`]);
/// it must lie below y/d = −4, within a diameter of −5.
fn sheet_reaches_five_diameters_down(runs: &Runs, _: &Evidence) -> Option<Observation> {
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
fn small_profile_stays_low(runs: &Runs, _: &Evidence) -> Option<Observation> {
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
fn convex_profiles_when_developed(runs: &Runs, _: &Evidence) -> Option<Observation> {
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
fn inflection_when_developing(runs: &Runs, _: &Evidence) -> Option<Observation> {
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

/// Fig. 10, developing stage: in the surface layer (within `post.top_layers` d of the initial
/// surface) of the wall slice's projection, the small class's share falls and the large
/// class's rises from φ = 2π/8 to 6π/8.
fn surface_density_shifts_in_the_half_cycle(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let (names, small, large) = runs.classes();
    let change = |c: usize| runs.every(&|m| e.surface[m].projection[0][2][c] - e.surface[m].projection[0][0][c]);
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
fn projection_overestimates_as_voids_open(runs: &Runs, e: &Evidence) -> Option<Observation> {
    if !runs.developed() {
        return None;
    }
    let over = |stage: usize| {
        runs.every(&|m| {
            let d = &e.surface[m];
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

/// Fig. 14 (§4.4), φ = 2π/8: "The velocities of large and middle particles in the wall
/// neighborhood are smaller than those in the central region, in the developing stage", and
/// "the difference [...] is smaller in the fully-developed stage". Per class, the mean over
/// the height bins both regions have of u_central − u_wall; positive for the middle and the
/// large class in the developing stage, and their mean smaller in the fully developed stage.
fn wall_slows_the_large_grains(runs: &Runs, _: &Evidence) -> Option<Observation> {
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

/// Fig. 13, developing stage: "the trend of the upward slant to the right found in the
/// experiment is well reproduced by the numerical simulation": Φ rises with the class's
/// Shields number Ψ_k, which is largest for the small class: ln Φ_small − ln Φ_middle and
/// ln Φ_middle − ln Φ_large both positive (each class's factor against Madsen & Grant shown).
fn transport_slants_upward(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let (names, _, _) = runs.classes();
    let phi = |c: usize| runs.every(&|m| e.transport[m][c].phi[0]);
    let step = |a: usize, b: usize| -> Vec<f64> { phi(a).iter().zip(phi(b)).map(|(x, y)| x.ln() - y.ln()).collect() };
    if !measured(&phi(0)) {
        return None;
    }
    let tests: Vec<Test> = (1..names.len()).map(|c| Test::mean(step(c - 1, c))).collect();
    let against = |c: usize| {
        runs.every(&|m| {
            let t = &e.transport[m][c];
            t.phi[0] / calibration::madsen_grant(t.shields)
        })
    };
    Some(judged(
        Group::Claims,
        "Fig. 13, developing stage: the transport rate slants upward to the right (Φ rises with Ψ_k across the classes)",
        format!(
            "developing stage, Φ = q/(w_s d): {}; Ψ_k {}; Φ over Madsen & Grant's 12.5 Ψ_k³: {}",
            per_class(names, phi, ""),
            per_class(names, |c| runs.every(&|m| e.transport[m][c].shields), ""),
            per_class(names, against, "")
        ),
        &tests,
        "fig13_transport.png",
    ))
}

/// The flow's Shields number (§2: "Ψ = 0.27 in Shields number for mean diameter, in which
/// frictional coefficient is estimated following Tanaka and Thu"): each run's own, from its
/// peak bed shear for d_m, within `post.shields_tolerance` of Tanaka & Thu's estimate (an
/// oscillatory run with the built-in column's bed shear only).
fn shields_against_tanaka_thu(runs: &Runs, _: &Evidence) -> Option<Observation> {
    let first = &runs.0[0];
    if first.u_max <= 0.0 {
        return None;
    }
    let own: Vec<f64> = runs.every(&|m| {
        let r = &runs.0[m];
        let s = r.case.grains.density / r.case.fluid.density;
        own_peak_shear(r, (0.0, f64::INFINITY)).map_or(f64::NAN, |(tau, _)| {
            tau / ((s - 1.0) * r.case.domain.gravity * r.case.fluid.density * r.dm)
        })
    });
    if own.iter().all(|v| !v.is_finite()) {
        return None;
    }
    let s = first.case.grains.density / first.case.fluid.density;
    let estimate =
        0.5 * tanaka_thu(first) * first.u_max * first.u_max / ((s - 1.0) * first.case.domain.gravity * first.dm);
    let tolerance = first.case.post.shields_tolerance;
    Some(judged(
        Group::Calibration,
        "The flow's Shields number for d_m is the paper's, Ψ = 0.27 with Tanaka & Thu's f_w (§2)",
        format!(
            "the runs' own Ψ from their peak bed shear {} against Tanaka & Thu's {estimate:.3} (within {:.0} %)",
            pm(&own, ""),
            100.0 * tolerance
        ),
        &[Test::mean(
            own.iter().map(|v| tolerance - (v / estimate - 1.0).abs()).collect(),
        )],
        "fig13_transport.csv",
    ))
}

/// A transport formula: Φ of the Shields number.
type Formula = fn(f64) -> f64;

/// §3.2's calibration on a bed of one class (cases/uniform-dm.toml): E was tuned "to
/// reproduce the sediment transport rate of uniform sediment, the diameter of which is the
/// mean diameter d_m". In oscillatory flow, each stage's half-period Φ = q/(w_s d) against
/// Madsen & Grant's 12.5 Ψ³ at the run's own Ψ; in a steady flow, Φ = q/√((s − 1) g d³)
/// against Meyer-Peter & Müller, Einstein–Brown and Ashida & Michiue. Each within
/// `post.calibration_factor` (the unidirectional one: of the nearest formula).
fn uniform_transport_against_formulas(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let first = &runs.0[0];
    if first.names.len() != 1 {
        return None;
    }
    let factor = first.case.post.calibration_factor;
    let within = |off: Vec<f64>| Test::mean(off.iter().map(|f| factor.ln() - f.ln()).collect());
    let stages: Vec<usize> = (0..2)
        .filter(|&k| e.transport.iter().any(|t| t[0].phi[k].is_finite()))
        .collect();
    if stages.is_empty() {
        return None;
    }
    let shields = runs.every(&|m| e.transport[m][0].shields);
    if first.u_max > 0.0 {
        let ratio = |k: usize| runs.every(&|m| e.transport[m][0].phi[k] / calibration::madsen_grant(shields[m]));
        let shown = stages
            .iter()
            .map(|&k| {
                format!(
                    "{} stage Φ/(12.5 Ψ³) {}",
                    ["developing", "developed"][k],
                    pm(&ratio(k), "")
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let tests: Vec<Test> = stages
            .iter()
            .map(|&k| within(ratio(k).iter().map(|&r| calibration::factor_off(r, 1.0)).collect()))
            .collect();
        return Some(judged(
            Group::Calibration,
            "Uniform d_m grains carry Madsen & Grant's oscillatory rate Φ = 12.5 Ψ³ (E tuned to it, §3.2; Fig. 13)",
            format!(
                "at the runs' own Ψ {}: {shown} (within a factor {factor})",
                pm(&shields, "")
            ),
            &tests,
            "fig13_transport.png",
        ));
    }
    let formulas: [(&str, Formula); 3] = [
        ("Meyer-Peter & Müller", calibration::meyer_peter_muller),
        ("Einstein–Brown", calibration::einstein_brown),
        ("Ashida & Michiue", calibration::ashida_michiue),
    ];
    let k = *stages.last().expect("a stage");
    let ratio = |f: Formula| runs.every(&|m| e.transport[m][0].phi_sqrt[k] / f(shields[m]));
    let nearest: Vec<f64> = runs.every(&|m| {
        formulas
            .iter()
            .map(|(_, f)| calibration::factor_off(e.transport[m][0].phi_sqrt[k], f(shields[m])))
            .fold(f64::INFINITY, f64::min)
    });
    Some(judged(
        Group::Calibration,
        "Uniform d_m grains carry the unidirectional bed-load rate the paper's tuning used (§3.2)",
        format!(
            "at the runs' own Ψ {}, Φ = q/√((s − 1) g d³) over {} (within a factor {factor} of the nearest)",
            pm(&shields, ""),
            formulas
                .iter()
                .map(|(name, f)| format!("{name} {}", pm(&ratio(*f), "")))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        &[within(nearest)],
        "fig13_transport.csv",
    ))
}

/// §3.4: the largest half-period excursion of a top-layer grain is shorter than the domain
/// length L (a sanity bound on the domain: every run must hold it; a wave's only, a steady
/// current carries grains on for ever), with each class's
/// percentiles and the story of the furthest grain; unreliable where the snapshots are too
/// far apart to follow a grain.
fn excursions_within_the_domain(runs: &Runs, e: &Evidence) -> Option<Observation> {
    let first = &runs.0[0];
    if first.u_max <= 0.0 {
        return None;
    }
    let length = first.case.domain.length;
    let largest: Vec<f64> = e
        .excursions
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
    let in_l =
        |f: &dyn Fn(&excursion::ClassTravel) -> f64, c: usize| runs.every(&|m| f(&e.excursions[m].classes[c]) / length);
    let mut shown = format!(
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
    );
    let worst = (0..runs.0.len()).max_by(|&a, &b| largest[a].total_cmp(&largest[b]));
    if let Some(f) = worst.and_then(|m| e.excursions[m].furthest.as_ref().map(|f| (m, f))) {
        let (m, f) = f;
        let r = &runs.0[m];
        let _ = write!(
            shown,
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
        );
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

/// Sanity: the runs' largest overlap, over the smaller diameter of the pair, stays below the
/// guard `stability.max_overlap_fraction` in every run (a run that passes it stops; the row
/// gives the margin).
fn overlap_margin(r: &Run) -> Option<f64> {
    r.cost.map(|(peak, _)| r.case.stability.max_overlap_fraction - peak)
}

/// Sanity: the largest overlap of every run below the guard.
fn overlaps_within_the_guard(runs: &Runs, _: &Evidence) -> Option<Observation> {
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
fn fluid_share_of_the_cost(runs: &Runs, _: &Evidence) -> Option<Observation> {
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

/// The reproduction report (report.md): who ran, the scene and its flow, the paper's
/// observations against the runs', what the runs could not judge, the force budget and the
/// files, each section its own function.
fn report(runs: &[Run], record: Option<&ensemble::Record>, observations: &[Observation], files: &[String]) -> String {
    [
        scene(runs, record),
        observations_table(observations),
        caveats(runs),
        runs[0]
            .budget
            .as_deref()
            .map_or(String::new(), |b| budget_table(&runs[0].label, b)),
        file_list(files),
    ]
    .concat()
}

/// Who made the figures: an ensemble's members (and those that stopped, with their error),
/// or one run, with what one run can tell.
fn who_ran(runs: &[Run], record: Option<&ensemble::Record>) -> String {
    let Some(rec) = record else {
        return "One run: a verdict below is the sign of one sample of a chaotic bed, which cannot tell sorting from \
                noise; `sheetflow ensemble CASE --members N` gives the spread to judge against."
            .to_string();
    };
    let mut text = format!(
        "An ensemble of {} members that differ only in their seeds (bed and fluctuation); {} finished and \
         make every figure and number below.",
        rec.members.len(),
        runs.len()
    );
    for m in rec.members.iter().filter(|m| m.state == ensemble::State::Failed) {
        let _ = write!(
            text,
            " Member {:02} (bed seed {}, fluctuation seed {}) stopped: {}.",
            m.number,
            m.bed_seed,
            m.coupling_seed,
            m.error.as_deref().unwrap_or("no error line in its log")
        );
    }
    text
}

/// The report's title and its first paragraphs: who ran, the grains, flume and flow, and
/// the flow's Shields number and own figures ([`flow_figures`]).
fn scene(runs: &[Run], record: Option<&ensemble::Record>) -> String {
    let r = &runs[0];
    let s = r.case.grains.density / r.case.fluid.density;
    let grains = r.snapshots[0].header.particles;
    let flow = match r.case.flow.as_ref().map_or(0.0, |f| f.current) {
        current if current != 0.0 => format!(
            "a steady current of {current} m/s (depth-mean), run in units of T = {} s",
            r.period
        ),
        _ => {
            let fw = tanaka_thu(r);
            let shields = 0.5 * fw * r.u_max * r.u_max / ((s - 1.0) * r.case.domain.gravity * r.dm);
            format!(
                "T = {} s, U_max = {} m/s; Shields number of the flow (Tanaka & Thu's f_w = {fw:.4} for k_s = d_m = {} \
                 m): Ψ = {shields:.3}, against the paper's 0.27",
                r.period, r.u_max, r.dm
            )
        }
    };
    format!(
        "# Reproduction report: {}\n\n{}\n\n{grains} grains ({}), flume L = {} m × W = {} m, {:.2} periods run, {} \
         snapshots a run; heights are y/d from the initial bed surface, d = d₁ = {} mm.\n\n{flow}.{}\n\n",
        record.map_or(r.case.name(), |rec| rec.case.as_str()),
        who_ran(runs, record),
        r.names
            .iter()
            .zip(&r.diameters)
            .map(|(n, d)| format!("{n} {:.2} mm", d * 1000.0))
            .collect::<Vec<_>>()
            .join(", "),
        r.case.domain.length,
        r.width(),
        r.reached(),
        r.snapshots.len(),
        r.d * 1000.0,
        flow_figures(runs),
    )
}

/// The table of the paper's observations against the runs', with how a match is judged.
fn observations_table(observations: &[Observation]) -> String {
    let mut md = String::from(
        "Each row is a set of inequalities computed per run. With several runs it matches when each holds by more \
         than two standard errors of the runs' mean (the numbers are mean ± standard error); a sanity bound must hold \
         in every run.\n",
    );
    for group in [Group::Claims, Group::Calibration, Group::Sanity] {
        let rows: Vec<&Observation> = observations.iter().filter(|o| o.group == group).collect();
        if !rows.is_empty() {
            let _ = write!(md, "\n## {}\n\n", group.title());
            md.push_str(&rows_table(&rows));
        }
    }
    md
}

/// One group's rows as a table.
fn rows_table(observations: &[&Observation]) -> String {
    let mut md = String::from("| the paper observes | the runs show | matches | chart |\n| --- | --- | --- | --- |\n");
    for o in observations {
        let _ = writeln!(
            md,
            "| {} | {} | {} | [{c}]({c}) |",
            o.paper.replace('|', "\\|"),
            o.shown.replace('|', "\\|"),
            if o.matches { "yes" } else { "**no**" },
            c = o.chart
        );
    }
    md
}

/// What the runs could not judge: stages not reached, the onset of motion without the data
/// it needs.
fn caveats(runs: &[Run]) -> String {
    let mut md = String::new();
    if runs.iter().any(|r| r.reached() < 1.5) {
        md.push_str(
            "\nNot every run reached the fully developed stage (t/T > 1): the layering is judged on the last stage \
             reached, and the stage comparisons are left out.\n",
        );
    }
    if runs.iter().all(|r| onset_ratios(r).is_none()) {
        md.push_str(
            "\nFig. 6 needs the bed shear of the built-in column and the top-layer speeds in series.csv (runs of \
             this version with coupling.fluid = \"builtin\"); these runs have no onset of motion to show.\n",
        );
    }
    md
}

/// The force budget of the run `label`: each term's mean magnitude per grain over the
/// class's buoyant weight, a column per class.
fn budget_table(label: &str, classes: &[crate::run::force_budget::ClassRow]) -> String {
    let mut md = format!(
        "\n## Force budget ({label})\n\nMean magnitude of each force term per grain over the run's series samples, over \
         the class's buoyant weight (the torque over weight × radius); terms the case has off are estimated and \
         marked (off).\n\n| term |"
    );
    for c in classes {
        let _ = write!(md, " {} |", c.class);
    }
    md.push_str("\n| --- |");
    md.push_str(&" ---: |".repeat(classes.len()));
    md.push('\n');
    for (t, term) in classes[0].terms.iter().enumerate() {
        let off = if term.active { "" } else { " (off)" };
        let _ = write!(md, "| {}{off} |", term.term);
        for c in classes {
            let _ = write!(md, " {:.3} |", c.terms.get(t).map_or(f64::NAN, |row| row.of_weight));
        }
        md.push('\n');
    }
    md
}

/// The report's charts (shown) and data files (linked).
fn file_list(files: &[String]) -> String {
    let mut md = String::from("\n## Charts and data\n\n");
    for f in files {
        if f.ends_with(".png") {
            let _ = writeln!(md, "![{f}]({f})");
        } else {
            let _ = writeln!(md, "- [{f}]({f})");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    //! The measures of `post` on constructed grains whose answer is known to round-off
    //! (1e-12 relative: a few sphere-cap volumes).

    use super::*;

    /// Regression: Fig. 12 counted each grain whole in its centre's layer. A grain centred on
    /// a layer boundary now puts half its volume in each of the two layers, none in the
    /// others, and the layers hold its whole volume.
    #[test]
    fn a_grain_counts_in_each_layer_with_the_volume_inside_it() {
        let (r, width, plan) = (0.004, 0.005, 0.02);
        let c = layer_concentration([0.01], r, width, 4, plan, 1);
        let half = 0.5 * 4.0 / 3.0 * PI * r.powi(3) / (plan * width);
        assert_eq!(c[0], 0.0);
        assert!(
            (c[1] / half - 1.0).abs() < 1e-12 && (c[2] / half - 1.0).abs() < 1e-12,
            "{c:?}"
        );
        assert_eq!(c[3], 0.0);
    }

    fn grain(x: f64, y: f64, z: f64, radius: f64, class: usize) -> SliceGrain {
        SliceGrain { x, y, z, radius, class }
    }

    /// One grain seen alone owns its disc: πr² of the picture, to the pixels' resolution
    /// (1 %: a disc 40 or more pixels across, sampled at pixel centres), within the layers it
    /// spans.
    #[test]
    fn a_lone_grain_owns_its_disc() {
        let (r, width, length) = (0.004, 0.008, 0.1);
        let f = projected_area_fractions(&[grain(0.05, 0.008, 0.005, r, 0)], length, width, 2, 1, 2e-4);
        let area: f64 = f[0].iter().map(|s| s * length * width).sum();
        assert!((area / (PI * r * r) - 1.0).abs() < 1e-2, "{f:?}");
        assert!(
            (f[0][0] - f[0][1]).abs() < 1e-3,
            "symmetric about the layer boundary: {f:?}"
        );
    }

    /// Regression: the chords of every grain in the slice were summed, so grains behind
    /// others counted too and a layer could be more than full. A small grain in front of a
    /// large one hides its share of it, and a layer packed with overlapping discs is at most
    /// full; a grain across the periodic end shows on both sides.
    #[test]
    fn grains_behind_others_are_hidden_and_no_layer_is_more_than_full() {
        let (width, length, pixel) = (0.02, 0.1, 1e-4);
        let (rs, rl) = (0.0025, 0.0075);
        let pair = [grain(0.05, 0.01, 0.010, rl, 1), grain(0.05, 0.01, 0.003, rs, 0)];
        let f = projected_area_fractions(&pair, length, width, 1, 2, pixel);
        let plane = length * width;
        assert!((f[0][0] * plane / (PI * rs * rs) - 1.0).abs() < 1e-2, "{f:?}");
        assert!(
            (f[1][0] * plane / (PI * (rl * rl - rs * rs)) - 1.0).abs() < 1e-2,
            "{f:?}"
        );
        let crowd: Vec<SliceGrain> = (0..200)
            .map(|k| grain(0.0005 * k as f64, 0.01, 0.001 * (k % 7) as f64, rl, k % 2))
            .collect();
        let full = projected_area_fractions(&crowd, length, width, 1, 2, pixel);
        assert!(full[0][0] + full[1][0] <= 1.0 + 1e-12, "{full:?}");
        let wrapped = projected_area_fractions(&[grain(0.001, 0.01, 0.005, rs, 0)], length, width, 1, 1, pixel);
        assert!(
            (wrapped[0][0] * plane / (PI * rs * rs) - 1.0).abs() < 1e-2,
            "{wrapped:?}"
        );
    }

    /// Regression: Fig. 13 averaged |q| row by row and counted half periods as if the series
    /// were written every T/100. A rate sin(ωt) + 0.5 sampled every T/40 over two periods
    /// has half-period means 2/π ± 0.5 (to 3e-3: 20 samples a half period, right-endpoint
    /// rule, give 0.2 % less than 2/π), so its half-period mean
    /// magnitude is 2/π, from 4 half periods; its row-by-row mean |q| is 13 % larger.
    #[test]
    fn transport_is_the_mean_of_the_half_periods_signed_means() {
        let period = 5.0;
        let times: Vec<f64> = (1..=80).map(|i| i as f64 * period / 40.0).collect();
        let q: Vec<f64> = times.iter().map(|t| (2.0 * PI * t / period).sin() + 0.5).collect();
        let (mean, halves) = half_period_mean_rate(&times, &q, period).unwrap();
        assert_eq!(halves, 4);
        assert!((mean - 2.0 / PI).abs() < 3e-3 * 2.0 / PI, "{mean}");
        let row_by_row = q.iter().map(|v| v.abs()).sum::<f64>() / q.len() as f64;
        assert!(row_by_row > 1.05 * mean, "{row_by_row} {mean}");
        assert_eq!(half_period_mean_rate(&[], &[], period), None);
    }

    /// The peak bed shear of a shear 2 |sin(ωt + 0.3)| Pa sampled every T/200 over two and a
    /// quarter periods is 2 Pa (to the sampling's 1e-3) over the 4 whole half periods; the
    /// cut-off last quarter is left out; five times that shear before t = T counts in the
    /// window (0, T) alone, from t = T two half periods of 2 Pa do.
    #[test]
    fn peak_bed_shear_averages_the_whole_half_periods() {
        let period = 5.0;
        let times: Vec<f64> = (1..=450).map(|i| i as f64 * period / 200.0).collect();
        let tau: Vec<f64> = times
            .iter()
            .map(|t| 2.0 * (2.0 * PI * t / period + 0.3).sin())
            .collect();
        let (peak, halves) = peak_bed_shear(&times, &tau, period, (0.0, f64::INFINITY)).unwrap();
        assert_eq!(halves, 4);
        assert!((peak / 2.0 - 1.0).abs() < 1e-3, "{peak}");
        assert_eq!(
            peak_bed_shear(&times[..50], &tau[..50], period, (0.0, f64::INFINITY)),
            None
        );
        let scaled: Vec<f64> = times
            .iter()
            .zip(&tau)
            .map(|(t, v)| if *t < period { 5.0 * v } else { *v })
            .collect();
        let (peak, halves) = peak_bed_shear(&times, &scaled, period, (period, f64::INFINITY)).unwrap();
        assert_eq!(halves, 2);
        assert!((peak / 2.0 - 1.0).abs() < 1e-3, "{peak}");
        let (peak, halves) = peak_bed_shear(&times, &scaled, period, (0.0, period)).unwrap();
        assert_eq!(halves, 2);
        assert!((peak / 10.0 - 1.0).abs() < 1e-3, "{peak}");
    }

    /// A grain straddling three layers: the shares follow the sphere's slices, sum to its
    /// volume, and two snapshots of it average to one.
    #[test]
    fn layer_shares_sum_to_the_grain_and_average_over_snapshots() {
        let (r, width, plan) = (0.004, 0.003, 0.01);
        let one = layer_concentration([0.0045], r, width, 5, plan, 1);
        let total: f64 = one.iter().map(|c| c * plan * width).sum();
        assert!((total / (4.0 / 3.0 * PI * r.powi(3)) - 1.0).abs() < 1e-12, "{one:?}");
        assert!((one[1] * plan * width - slice_volume(0.0045, r, 0.003, 0.006)).abs() < 1e-18);
        let two = layer_concentration([0.0045, 0.0045], r, width, 5, plan, 2);
        for (a, b) in one.iter().zip(&two) {
            assert!((a - b).abs() <= 1e-12 * a.abs(), "{one:?} {two:?}");
        }
    }

    /// The members' statistics on numbers whose mean and standard error are known exactly:
    /// 1, 2, 3, 4 have mean 2.5 and standard error √(5/3)/2.
    #[test]
    fn mean_and_standard_error_of_the_members() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-15 && (se - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-15);
        let (one, none) = mean_se(&[7.0, f64::NAN]);
        assert_eq!(one, 7.0);
        assert!(none.is_nan());
        let a = across(&[vec![(0.25, 1.0), (0.75, 2.0)], vec![(0.25, 3.0)]]);
        assert_eq!(a.len(), 2);
        assert_eq!((a[0].0, a[0].1), (0.25, 2.0));
        assert!((a[0].2 - 1.0).abs() < 1e-15);
        assert_eq!((a[1].0, a[1].1), (0.75, 2.0));
        assert!(a[1].2.is_nan());
    }

    /// The verdict rule can fail: members that scatter about zero do not show the stated
    /// sign, members that agree do, one member is judged by its sign, and a bound must hold
    /// in every member.
    #[test]
    fn an_observation_holds_only_beyond_two_standard_errors() {
        assert!(!Test::mean(vec![0.1, -0.1, 0.05, -0.04]).holds());
        assert!(Test::mean(vec![1.0, 1.1, 0.9, 1.0]).holds());
        assert!(
            !Test::mean(vec![0.3, 0.01, 0.02, 0.01]).holds(),
            "mean 0.085, 2 SE 0.143"
        );
        assert!(Test::mean(vec![0.2]).holds() && !Test::mean(vec![-0.2]).holds());
        assert!(!Test::mean(vec![f64::NAN]).holds());
        let bound = |values| Test {
            values,
            rule: Rule::Every,
        };
        assert!(bound(vec![0.1, 0.2]).holds() && !bound(vec![0.5, -0.01]).holds());
    }

    /// The top layers' composition counts the volume of the grains above the floor only:
    /// two small grains (r = 1) and one large (r = 2) above it give the large 8/10.
    #[test]
    fn the_top_layers_share_is_by_volume_above_the_floor() {
        let g = [(0, 5.0, 1.0), (0, 6.0, 1.0), (1, 5.5, 2.0), (1, 1.0, 2.0)];
        let s = top_shares(g, 2.0, 2);
        assert!((s[0] - 0.2).abs() < 1e-15 && (s[1] - 0.8).abs() < 1e-15, "{s:?}");
        assert_eq!(top_shares([(0, 1.0, 1.0)], 2.0, 2), vec![0.0, 0.0]);
    }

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

    /// A plane through a sphere's centre cuts its full radius; one 3/5 of the radius off it
    /// cuts 4/5 of it; one beyond it cuts nothing.
    #[test]
    fn a_cross_section_cuts_discs_of_the_right_radius() {
        let g = [
            grain(0.01, 0.02, 0.05, 0.005, 0),
            grain(0.03, 0.02, 0.053, 0.005, 1),
            grain(0.05, 0.02, 0.056, 0.005, 2),
        ];
        let cut = cross_section(&g, 0.05);
        assert_eq!(cut.len(), 2);
        assert!((cut[0].2 - 0.005).abs() < 1e-15);
        assert!((cut[1].2 - 0.004).abs() < 1e-12 && cut[1].3 == 1, "{cut:?}");
    }

    /// The onset of motion with T = 4 s: the accelerating quarters are (0, 1] and (2, 3] s.
    /// The class first exceeds the threshold at t = 0.75 s (3 Pa) and at t = 2.5 s (−5 Pa),
    /// so its critical shear is 4 Pa; its fast rows in the decelerating quarter (1, 2] do not
    /// count, and a class that never exceeds it has none.
    #[test]
    fn the_onset_is_the_shear_where_the_class_first_moves_in_each_accelerating_quarter() {
        let period = 4.0;
        let times: Vec<f64> = (1..=16).map(|k| 0.25 * k as f64).collect();
        let tau: Vec<f64> = times
            .iter()
            .map(|&t| match t {
                0.75 => 3.0,
                2.5 => -5.0,
                _ => 100.0,
            })
            .collect();
        let speed: Vec<f64> = times
            .iter()
            .map(|&t| {
                if (0.75..=2.0).contains(&t) || t >= 2.5 {
                    0.5
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(onset_shear(&times, &speed, &tau, 0.1, period), Some(4.0));
        assert_eq!(onset_shear(&times, &[0.05; 16], &tau, 0.1, period), None);
    }

    /// The critical shears' rise from the small to the large class: equal onsets for every
    /// class (the same τ_c) give τ*_ck/τ*_cm = d_m/d_k and no rise; Egiazaroff's own ratios
    /// give a rise of ln of (its ratio × d/d_m) between the ends; a missing end gives NaN.
    #[test]
    fn equal_onsets_do_not_rise_and_egiazaroff_does() {
        let x = [0.505, 0.969, 1.529];
        let equal: Vec<(usize, f64, f64)> = x.iter().enumerate().map(|(c, &x)| (c, x, 1.0 / x)).collect();
        assert!(critical_shear_rise(&equal, 3).abs() < 1e-12);
        let curve: Vec<(usize, f64, f64)> = x.iter().enumerate().map(|(c, &x)| (c, x, egiazaroff(x))).collect();
        let rise = critical_shear_rise(&curve, 3);
        assert!((rise - (egiazaroff(x[2]) * x[2] / (egiazaroff(x[0]) * x[0])).ln()).abs() < 1e-12 && rise > 0.3);
        assert!(critical_shear_rise(&curve[1..], 3).is_nan());
    }

    /// Regression: an onset was the first row above the threshold in each accelerating
    /// quarter, with no check that the class had been at rest, so a class that never stops
    /// had an onset at the quarter's first row, whatever the shear: every class the same
    /// factor off Egiazaroff's curve on any bed. A class always moving has none; one that
    /// stops at t = 2.25 s and starts at 2.5 s has that one.
    #[test]
    fn a_class_that_never_rests_has_no_onset() {
        let period = 4.0;
        let times: Vec<f64> = (1..=16).map(|k| 0.25 * k as f64).collect();
        let tau: Vec<f64> = times.iter().map(|&t| if t == 2.5 { 6.0 } else { 1.0 }).collect();
        assert_eq!(onset_shear(&times, &[0.5; 16], &tau, 0.1, period), None);
        let speed: Vec<f64> = times.iter().map(|&t| if t == 2.25 { 0.0 } else { 0.5 }).collect();
        assert_eq!(onset_shear(&times, &speed, &tau, 0.1, period), Some(6.0));
    }

    /// The hiding ratios of Shields numbers 0.06, 0.04, 0.03 at d/d_m = 0.5, 1, 1.5 are
    /// 1.5, 1, 0.75 (d_m itself a class, so no interpolation error).
    #[test]
    fn hiding_ratios_are_over_the_interpolated_shields_number_of_d_m() {
        let shields = [(0, 0.5f64.ln(), 0.06), (1, 0.0, 0.04), (2, 1.5f64.ln(), 0.03)];
        let r = hiding_ratios(&shields).unwrap();
        for (got, want) in r.iter().zip([(0usize, 0.5, 1.5), (1, 1.0, 1.0), (2, 1.5, 0.75)]) {
            assert_eq!(got.0, want.0);
            assert!(
                (got.1 - want.1).abs() < 1e-12 && (got.2 - want.2).abs() < 1e-12,
                "{got:?}"
            );
        }
        assert_eq!(hiding_ratios(&shields[..1]), None);
    }

    /// The fluid fraction of layers 2 mm thick from 1 mm below the floor: a solid
    /// concentration 0.3 of the first layer, half of which lies above the floor, leaves 0.4
    /// of fluid there; 0.6 of a whole layer leaves 0.4; a layer without grains is all fluid.
    /// The crest speed interpolates between cells and keeps only the outputs at the crests:
    /// at t = T/4 and 3T/4 the profile u = ±(10 y) read at y = 0.015 m gives 0.15 m/s, the
    /// output at t = T/8 (|sin| = 0.71) is left out, and so is each output outside the window.
    #[test]
    fn crest_speed_reads_the_crests_only_between_cells() {
        let cells = |sign: f64| vec![(0.01, sign * 0.1), (0.02, sign * 0.2)];
        let profiles = vec![
            (0.625, vec![(0.01, 9.0), (0.02, 9.0)]),
            (1.25, cells(1.0)),
            (3.75, cells(-1.0)),
        ];
        let got = crest_speed(&profiles, 0.015, 5.0, (0.0, f64::INFINITY)).unwrap();
        assert!((got - 0.15).abs() < 1e-12, "{got}");
        assert_eq!(crest_speed(&profiles, 0.05, 5.0, (0.0, f64::INFINITY)), None);
        assert_eq!(crest_speed(&profiles, 0.015, 5.0, (3.0, 5.0)), Some(0.15));
        assert_eq!(crest_speed(&profiles, 0.015, 5.0, (1.3, 3.7)), None);
    }

    /// The chart's top lies the margin above the highest layer that holds grains, whatever
    /// lies above it in clear fluid.
    #[test]
    fn the_fluid_fraction_chart_stops_a_few_d_above_the_grains() {
        let points = [(0.4, -3.0), (0.7, 0.5), (0.995, 2.0), (1.0, 150.0)];
        assert_eq!(chart_top(points.into_iter(), 5.0), 5.5);
    }

    /// The first output's rows of a profile file, and a malformed line named.
    #[test]
    fn first_profile_reads_the_first_output_only() {
        let text = "time_s,phase_deg,cell,y_above_bottom_m,fluid_fraction\n0.0,0.0,0,1e-3,0.4\n0.0,0.0,1,3e-3,0.9\n\
                    0.1,7.2,0,1e-3,0.5\n";
        assert_eq!(first_profile(text).unwrap(), vec![(1e-3, 0.4), (3e-3, 0.9)]);
        let err = first_profile("h\n0.0,0.0,0,1e-3\n").unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
    }

    #[test]
    fn the_fluid_fraction_counts_only_the_layer_above_the_floor() {
        let a = fluid_fractions(&[0.3, 0.6, 0.0], -1e-3, 2e-3);
        assert!(
            (a[0] - 0.4).abs() < 1e-12 && (a[1] - 0.4).abs() < 1e-12 && a[2] == 1.0,
            "{a:?}"
        );
    }
}
