//! Loading a run for `post`: its case, snapshots, series.csv, summary.json and the fluid's
//! profiles ([`Run::load`]), the runs of an ensemble folder ([`members`]), and what every
//! figure asks of a run: its stages, phases, wall layer, central region and height bins.

use crate::case::Case;
use crate::ensemble;
use crate::run::coupled::surface_elevation;
use crate::run::snapshots::{self, Snapshot};
use anyhow::{bail, Context, Result};
use dem::Vec3;
use std::path::{Path, PathBuf};

/// One run as the figures read it: its case, snapshots and series.csv, and what its
/// summary.json and fluid files hold.
pub(super) struct Run {
    /// The member's folder name ("members/01"), or "run".
    pub(super) label: String,
    /// The run's case (case.toml).
    pub(super) case: Case,
    /// The flow's period T, s.
    pub(super) period: f64,
    /// The free stream's peak velocity U_max, m/s (0 for a steady current).
    pub(super) u_max: f64,
    /// The snapshots, in time order from t = 0.
    pub(super) snapshots: Vec<Snapshot>,
    /// series.csv's rows, in the order of `header`.
    pub(super) series: Vec<Vec<f64>>,
    /// series.csv's column names.
    pub(super) header: Vec<String>,
    /// The classes' names, smallest first.
    pub(super) names: Vec<String>,
    /// The classes' diameters, m.
    pub(super) diameters: Vec<f64>,
    /// The mean diameter d_m, m.
    pub(super) dm: f64,
    /// The reference diameter d = d₁ that heights are counted in, m.
    pub(super) d: f64,
    /// The initial bed surface, m above the floor.
    pub(super) surface: f64,
    /// The force budget of the run's summary.json, where the run finished with one.
    pub(super) budget: Option<Vec<crate::run::force_budget::ClassRow>>,
    /// The fluid's profiles of fluid.csv: time (s) and, per cell, its elevation above the
    /// floor (m) and u (m/s); empty where the run has none.
    pub(super) fluid: FluidProfiles,
    /// A two-way run's column cells at the first output: elevation above the floor (m) and
    /// fluid fraction; empty one-way.
    pub(super) column_alpha: Vec<(f64, f64)>,
    /// The column's top (the tunnel's centre plane), m above the floor, where the run has a
    /// summary.
    pub(super) column_top: Option<f64>,
    /// The run's largest overlap over the smaller diameter, and the fluid's share of its
    /// wall time (the fluid over DEM, fluid, exchange and output), where it has a summary.
    pub(super) cost: Option<(f64, f64)>,
}

/// The fluid's profiles: per output, its time (s) and, per cell, its elevation above the
/// floor (m) and u (m/s).
type FluidProfiles = Vec<(f64, Vec<(f64, f64)>)>;

impl Run {
    /// Loads the run folder `dir` as member `label`: its case (which must have a `[flow]`),
    /// its snapshots, series.csv and, where it has them, summary.json, fluid.csv and the
    /// two-way column's fluid fraction.
    pub(super) fn load(dir: &Path, label: String) -> Result<Self> {
        let case =
            Case::load(&dir.join("case.toml")).with_context(|| format!("{} is not a run folder", dir.display()))?;
        let flow = case
            .flow
            .clone()
            .context("the run has no [flow]: post needs a coupled run")?;
        let snapshots = read_snapshots(dir)?;
        let Some(first) = snapshots.first() else {
            bail!("{} has no snapshots", dir.join("snapshots").display());
        };
        let (header, series) = read_series(dir)?;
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
        let fluid = read_fluid(dir, bottom)?;
        let column_alpha = read_column_alpha(dir, bottom)?;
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

    /// The index of series.csv's column `name`.
    pub(super) fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The phase of a time, degrees in [0, 360).
    pub(super) fn phase(&self, t: f64) -> f64 {
        (360.0 * t / self.period).rem_euclid(360.0)
    }

    /// The stage of a time: 0 developing (t/T ≤ 1), 1 fully developed.
    pub(super) fn stage(&self, t: f64) -> usize {
        usize::from(t / self.period > 1.0 + 1e-9)
    }

    /// The last stage the run reached.
    pub(super) fn last_stage(&self) -> usize {
        self.stage(self.snapshots.last().map_or(0.0, |s| s.header.time))
    }

    /// The periods the run reached.
    pub(super) fn reached(&self) -> f64 {
        self.snapshots.last().map_or(0.0, |s| s.header.time) / self.period
    }

    /// The flume's width W, m.
    pub(super) fn width(&self) -> f64 {
        self.case.domain.width
    }

    /// The largest class's diameter d₃, m.
    pub(super) fn d3(&self) -> f64 {
        self.diameters.iter().copied().fold(0.0, f64::max)
    }

    /// The width of the wall layer, m.
    pub(super) fn wall_width(&self) -> f64 {
        self.case.post.wall_layer * self.d3()
    }

    /// Whether a transverse position `z` (m) lies in the wall layer next to either side wall.
    pub(super) fn wall_layer(&self, z: f64) -> bool {
        z < self.wall_width() || z > self.width() - self.wall_width()
    }

    /// Whether a transverse position `z` (m) lies in the central region, W/2 ±
    /// `post.central_half_width`.
    pub(super) fn central(&self, z: f64) -> bool {
        (z - 0.5 * self.width()).abs() < self.case.post.central_half_width
    }

    /// Whether a time's phase is within the phase window of `phase` (degrees) in either half
    /// cycle ([`Run::phase_sign`]).
    pub(super) fn at_phase(&self, t: f64, phase: f64) -> bool {
        self.phase_sign(t, phase).is_some()
    }

    /// A phase average takes both half cycles: +1 where a time's phase is within the phase
    /// window of `phase` (degrees), −1 where it is within it of `phase` + 180° (the flow
    /// reversed: streamwise velocities count with their sign flipped), none elsewhere.
    pub(super) fn phase_sign(&self, t: f64, phase: f64) -> Option<f64> {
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
    pub(super) fn bin(&self) -> f64 {
        self.case.post.bin
    }

    /// The bed surface of a snapshot, m: the rule of the initial surface.
    pub(super) fn surface_of(&self, s: &Snapshot) -> f64 {
        surface_elevation(
            &positions(s),
            self.case.domain.length,
            self.case.domain.width,
            self.case.coupling.surface_patch * self.case.mean_diameter(),
        )
    }

    /// A height as y/d from the initial bed surface.
    pub(super) fn y_over_d(&self, y: f64) -> f64 {
        (y - self.surface) / self.d
    }

    /// The snapshots after t = 0 of `stage`.
    pub(super) fn in_stage(&self, stage: usize) -> Vec<&Snapshot> {
        self.snapshots
            .iter()
            .filter(|s| s.header.time > 0.0 && self.stage(s.header.time) == stage)
            .collect()
    }
}

/// The snapshots of the run folder `dir` (snapshots/*.bin), in the order of their names.
fn read_snapshots(dir: &Path) -> Result<Vec<Snapshot>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("snapshots"))
        .with_context(|| format!("{} has no snapshots", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "bin"))
        .collect();
    files.sort();
    files.iter().map(|f| snapshots::read(f)).collect()
}

/// The run's series.csv: its header and its rows of numbers.
fn read_series(dir: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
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
    Ok((header, series))
}

/// The fluid's profiles of fluid.csv, each output's time (s) and its cells' elevation above
/// the floor (m, from the column's `bottom`) and u (m/s); empty without a summary or the file.
fn read_fluid(dir: &Path, bottom: Option<f64>) -> Result<FluidProfiles> {
    Ok(match bottom {
        Some(bottom) if dir.join("fluid.csv").exists() => crate::export::fluid_profiles(&dir.join("fluid.csv"))?
            .into_iter()
            .filter_map(|(t, rows)| Some((t.parse::<f64>().ok()?, rows)))
            .map(|(t, rows)| (t, rows.iter().map(|&(y, u, _)| (bottom + y, u)).collect()))
            .collect(),
        _ => Vec::new(),
    })
}

/// A two-way run's column cells at the first output: elevation above the floor (m, from the
/// column's `bottom`) and fluid fraction; empty without a summary or the file.
fn read_column_alpha(dir: &Path, bottom: Option<f64>) -> Result<Vec<(f64, f64)>> {
    Ok(
        match (
            bottom,
            std::fs::read_to_string(dir.join(crate::run::coupled::FLUID_FRACTION_CSV)),
        ) {
            (Some(bottom), Ok(text)) => first_profile(&text)
                .with_context(|| format!("{}", dir.join(crate::run::coupled::FLUID_FRACTION_CSV).display()))?
                .into_iter()
                .map(|(y, a)| (bottom + y, a))
                .collect(),
            _ => Vec::new(),
        },
    )
}

/// The grain centres of a snapshot.
pub(super) fn positions(s: &Snapshot) -> Vec<Vec3> {
    let x = s.field("position").expect("snapshots hold positions");
    (0..s.header.particles)
        .map(|i| Vec3::new(x[0][i], x[1][i], x[2][i]))
        .collect()
}

/// The grains of a snapshot as (class, centre height, radius).
pub(super) fn grains_of<'a>(r: &'a Run, s: &'a Snapshot) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
    let x = s.field("position").expect("positions");
    s.class
        .iter()
        .enumerate()
        .map(move |(i, &c)| (c as usize, x[1][i], 0.5 * r.diameters[c as usize]))
}

/// The stages' names in titles and the report: developing, then fully developed.
pub(super) const STAGES: [&str; 2] = ["developing (t/T 0–1)", "fully developed (t/T 1–2)"];

/// The stages' names in file names.
pub(super) const STAGE_FILES: [&str; 2] = ["developing", "developed"];

/// The runs in `dir`: the finished members of an ensemble folder, or the run folder itself.
pub(super) fn members(dir: &Path) -> Result<(Vec<Run>, Option<ensemble::Record>)> {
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

#[cfg(test)]
mod tests {
    //! Reading a profile file: values parsed from text, so compared exactly; a malformed line
    //! is named.

    use super::*;

    /// The first output's rows of a profile file, and a malformed line named.
    #[test]
    fn first_profile_reads_the_first_output_only() {
        let text = "time_s,phase_deg,cell,y_above_bottom_m,fluid_fraction\n0.0,0.0,0,1e-3,0.4\n0.0,0.0,1,3e-3,0.9\n\
                    0.1,7.2,0,1e-3,0.5\n";
        assert_eq!(first_profile(text).unwrap(), vec![(1e-3, 0.4), (3e-3, 0.9)]);
        let err = first_profile("h\n0.0,0.0,0,1e-3\n").unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
    }
}
