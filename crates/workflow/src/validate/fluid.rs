//! `sheetflow validate fluid`: the built-in column cross-checked against OpenFOAM on the same
//! column (same cells, closure, constants, forcing and start), with a report folder of
//! figures (report.json), a summary table (report.md) and charts (PNG).
//!
//! - default: the case's oscillatory flow, built-in against pimpleFoam over the last period:
//!   u and k at the compared phases, the bed shear of every step (f_w, phase lead); with
//!   `crosscheck.measurements`, both against Jensen et al.'s (1989) test 10 as well;
//! - `--laminar`: the same flow without turbulence model, both started from and compared
//!   with Stokes' second problem;
//! - `--steady`: the half channel at a bulk velocity, built-in against boundaryFoam;
//! - `--sweep`: both models over grids and time steps, error against the finest OpenFOAM run
//!   against wall time (the speed–accuracy chart); each setting's comparison is kept as
//!   `openfoam-CELLS-STEPS/comparison.json`, and with Slurm's options each setting is a task
//!   of one job array (`validate fluid --sweep --setting CELLSxSTEPS`), gathered from those
//!   files.

use crate::case::{Case, ClosureName, CrosscheckSpec, FlowSpec, WallName};
use crate::charts::{self, Panel, Series, Style};
use crate::executor::{self, Backend, Batch, Earlier, Task};
use crate::files::write_atomically;
use crate::progress::Progress;
use crate::table::Csv;
use anyhow::{bail, Context, Result};
use column::analytic::stokes_second_problem;
use column::{Closure, Column, Drive, Forcing, Grid, Wall};
use coupling::crosscheck::{self, Comparison, Setup};
use coupling::openfoam::case::{ChannelCase, ChannelResult};
use coupling::openfoam::Installation;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What `validate fluid` compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The case's flow, built-in against pimpleFoam.
    Oscillatory,
    /// The case's flow without turbulence model, both against Stokes.
    Laminar,
    /// The steady half channel, built-in against boundaryFoam.
    Steady,
    /// Both models over grids and time steps.
    Sweep,
    /// The case's flow over a bed held in place, as a fixed drag sink in the cells of the
    /// bed: the two-way terms OpenFOAM has (drag, fluid fraction 1), built-in against
    /// pimpleFoam with its porosity sources.
    TwoWay,
}

/// One figure held against its tolerance.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Check {
    /// What is compared.
    pub name: String,
    /// The figure.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub value: f64,
    /// The largest value allowed.
    pub tolerance: f64,
    /// value ≤ tolerance.
    pub passed: bool,
}

fn check(name: &str, value: f64, tolerance: f64) -> Check {
    Check {
        name: name.into(),
        value,
        tolerance,
        passed: value.abs() <= tolerance,
    }
}

/// What the command writes to report.json ([`Report::write`], read back by [`Report::read`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    /// The case.
    pub case: String,
    /// "oscillatory", "laminar", "steady" or "sweep".
    pub mode: String,
    /// Cells of the column.
    pub cells: usize,
    /// Every figure, by name.
    #[serde(deserialize_with = "crate::files::nan::named")]
    pub figures: Vec<(String, f64)>,
    /// The figures with tolerances.
    pub checks: Vec<Check>,
    /// The known differences between the two models' formulations and their measured size.
    pub notes: Vec<String>,
    /// Charts written, relative to the report folder.
    pub charts: Vec<String>,
    /// The sweep's runs (`--sweep` only).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub sweep: Vec<SweepRow>,
}

impl Report {
    /// The report's file in the folder `out`.
    pub fn path(out: &Path) -> PathBuf {
        out.join("report.json")
    }

    /// Writes the report into the folder `out`, atomically.
    pub fn write(&self, out: &Path) -> Result<()> {
        write_atomically(&Self::path(out), &serde_json::to_vec_pretty(self)?)
    }

    /// The report in the folder `out`, or none where there is none.
    pub fn read(out: &Path) -> Result<Option<Report>> {
        crate::files::read_json(&Self::path(out), "run `sheetflow validate fluid CASE` again")
    }

    /// The figure named `name`, NaN where the report has none.
    pub fn figure(&self, name: &str) -> f64 {
        self.figures
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |&(_, v)| v)
    }

    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// The report as a Markdown table.
    pub fn markdown(&self) -> String {
        let mut md = format!(
            "# Fluid cross-check: {} ({})\n\n{} cells.\n\n",
            self.case, self.mode, self.cells
        );
        if !self.checks.is_empty() {
            md.push_str("| check | value | tolerance | |\n| --- | ---: | ---: | --- |\n");
            for c in &self.checks {
                let _ = writeln!(
                    md,
                    "| {} | {:.4e} | {:.4e} | {} |",
                    c.name,
                    c.value,
                    c.tolerance,
                    if c.passed { "pass" } else { "FAIL" }
                );
            }
            md.push('\n');
        }
        md.push_str("| figure | value |\n| --- | ---: |\n");
        for (name, value) in &self.figures {
            let _ = writeln!(md, "| {name} | {value:.6} |");
        }
        if !self.notes.is_empty() {
            md.push_str("\n## Differences between the formulations\n\n");
            for n in &self.notes {
                let _ = writeln!(md, "- {n}");
            }
        }
        if !self.charts.is_empty() {
            md.push_str("\n## Charts\n\n");
            for c in &self.charts {
                let _ = writeln!(md, "![{c}]({c})");
            }
        }
        md
    }

    /// The table printed on the terminal.
    pub fn table(&self) -> String {
        let mut t = String::new();
        for c in &self.checks {
            let _ = writeln!(
                t,
                "{:<58} {:>12.4e}  (tolerance {:.2e})  {}",
                c.name,
                c.value,
                c.tolerance,
                if c.passed { "pass" } else { "FAIL" }
            );
        }
        for (name, value) in &self.figures {
            let _ = writeln!(t, "  {name:<56} {value:>12.6}");
        }
        let failed = self.checks.iter().filter(|c| !c.passed).count();
        let _ = writeln!(t, "{} passed, {failed} failed", self.checks.len() - failed);
        t
    }
}

/// Runs the cross-check of `mode` on the case's `[flow]` and writes the report into `out`.
/// `case_dir` is the case file's folder (measurements are relative to it).
pub fn run(
    case: &Case,
    flow: &FlowSpec,
    mode: Mode,
    out: &Path,
    case_dir: &Path,
    executor: &Backend,
    progress: &Progress,
) -> Result<Report> {
    if mode == Mode::Laminar && flow.shape != crate::case::ShapeName::Sine {
        bail!(
            "--laminar holds both models against Stokes' second problem, the sine's closed form; flow.shape = {:?} has \
             none: cross-check it without --laminar",
            flow.shape
        );
    }
    let departs = flow.mean_flow == crate::case::MeanFlowName::Held || flow.current != 0.0;
    if matches!(mode, Mode::Laminar | Mode::Sweep) && flow.u_max != 0.0 && departs {
        bail!(
            "--laminar and --sweep cross-check the wave alone, and this flow holds a mean gradient (flow.current or \
             flow.mean_flow = \"held\"): cross-check it without the flag, or set flow.current = 0 and flow.mean_flow = \
             \"free\""
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let foam = Installation::locate()?;
    let timeout = Duration::from_secs_f64(case.crosscheck.timeout);
    let job = Job {
        case,
        flow,
        out,
        foam: &foam,
        timeout,
        executor,
        progress,
    };
    let report = match mode {
        Mode::Oscillatory | Mode::Laminar | Mode::TwoWay => oscillatory(&job, mode, case_dir)?,
        Mode::Steady => steady(&job)?,
        Mode::Sweep => sweep(&job)?,
    };
    report.write(out)?;
    write_atomically(&out.join("report.md"), report.markdown().as_bytes())?;
    Ok(report)
}

/// The two-way cross-check's bed held in place: in the cells whose centre lies within
/// [`HELD_BED_DEPTH`] d_m of the column's bottom, the linear (Darcy) term of Ergun's drag of a
/// bed of d_m spheres at `coupling.packed_fluid_fraction` α_p, S = 150 ν (1 − α_p)²/(α_p³ d_m²)
/// (1/s), a sink −S u of the fluid's momentum; none above. Both models take the same sink.
fn held_bed_sinks(case: &Case, grid: &column::Grid) -> Vec<f64> {
    let (d, a, nu) = (
        case.mean_diameter(),
        case.coupling.packed_fluid_fraction,
        case.fluid.kinematic_viscosity,
    );
    let sink = 150.0 * nu * (1.0 - a).powi(2) / (a.powi(3) * d * d);
    grid.centres
        .iter()
        .map(|&y| if y < HELD_BED_DEPTH * d { sink } else { 0.0 })
        .collect()
}

/// The depth of the two-way cross-check's held bed, in d_m.
const HELD_BED_DEPTH: f64 = 3.0;

/// The laminar column of `--laminar`: the case's grid where the case is laminar, else 100
/// cells graded 200:1 towards the bed (the Stokes layer needs cells far below a wall
/// function's first cell), started from Stokes' profile at t = 0.
fn laminar_column(case: &Case, flow: &FlowSpec) -> Column {
    let built = crate::run::flow::build_column(case, flow);
    let grid = if flow.closure == ClosureName::Laminar {
        built.grid().clone()
    } else {
        Grid::stretched(flow.height, 100, 200f64.powf(1.0 / 99.0))
    };
    let forcing = Forcing::Oscillatory {
        u_max: flow.u_max,
        period: flow.period,
        wave: column::Wave::Sine,
        mean_gradient: column::MeanGradient::Constant(0.0),
    };
    let nu = case.fluid.kinematic_viscosity;
    let mut c = Column::new(grid, nu, Closure::Laminar, Drive::Pressure(forcing));
    let exact = stokes_second_problem(flow.u_max, flow.period, nu);
    c.set_state(0.0, |y| exact(y, 0.0));
    c
}

/// Jensen et al.'s test 10: profiles (y in m, u in m/s at 0°, 15°, …, 180°) and the bed
/// shear magnitude (phase in degrees, Pa).
struct Measurements {
    profiles: Vec<(f64, Vec<f64>)>,
    shear: Vec<(f64, f64)>,
}

fn read_table(path: &Path) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading measurements {}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| {
            l.split_whitespace()
                .map(|v| {
                    v.parse::<f64>()
                        .with_context(|| format!("{}, line {}: {v:?} is not a number", path.display(), n + 1))
                })
                .collect()
        })
        .collect()
}

fn measurements(folder: &Path) -> Result<Measurements> {
    let profiles = read_table(&folder.join("P10MEANU.DAT"))?
        .into_iter()
        .map(|r| (r[0] / 1000.0, r[1..].iter().map(|v| v / 1000.0).collect()))
        .collect();
    let shear = read_table(&folder.join("TAUMEAN.DAT"))?
        .into_iter()
        .map(|r| (r[0], r[9] / 1000.0))
        .collect();
    Ok(Measurements { profiles, shear })
}

impl Measurements {
    /// The measured u at height index `row` and phase (degrees, a multiple of 15), using
    /// u(φ + 180°) = −u(φ) past 180°.
    fn at(&self, row: usize, phase: f64) -> Option<f64> {
        let p = phase.rem_euclid(360.0);
        let (p, sign) = if p > 180.0 { (p - 180.0, -1.0) } else { (p, 1.0) };
        let j = (p / 15.0).round() as usize;
        ((p - 15.0 * j as f64).abs() < 1e-6).then(|| sign * self.profiles[row].1[j])
    }
}

/// Linear interpolation of cell values to height y ([`column::grid::bracket`]), clamped to
/// the end cells.
fn interpolate(centres: &[f64], values: &[f64], y: f64) -> f64 {
    column::grid::bracket(centres, y).map_or(values[0], |b| column::grid::lerp(values, b))
}

/// What every cross-check command shares: the case, its flow, the report's folder, OpenFOAM
/// and its time limit per utility, and the progress display.
struct Job<'a> {
    case: &'a Case,
    flow: &'a FlowSpec,
    out: &'a Path,
    foam: &'a Installation,
    timeout: Duration,
    /// Who runs the sweep's settings.
    executor: &'a Backend,
    progress: &'a Progress,
}

/// The oscillatory (`mode` Oscillatory, Laminar or TwoWay) cross-check: both models on one
/// setup, their comparison held against the case's tolerances, Stokes' solution where
/// laminar and the measurements where the case names them; `case_dir` is the case file's
/// folder.
fn oscillatory(job: &Job, mode: Mode, case_dir: &Path) -> Result<Report> {
    let (case, flow) = (job.case, job.flow);
    let x = &case.crosscheck;
    let setup = oscillatory_setup(case, flow, mode);
    let laminar = matches!(setup.column.closure(), Closure::Laminar);
    let cells = setup.column.grid().len();
    job.progress.note(&format!(
        "OpenFOAM pimpleFoam and the built-in column: {cells} cells, {} periods of {} steps",
        flow.periods, flow.steps_per_period
    ));
    let c = &crosscheck::run(&setup, job.foam, &job.out.join("openfoam"), job.timeout)?;
    let mut checks = comparison_checks(c, x, laminar);
    let halved = time_step_change(&setup, c);
    let mut figures = comparison_figures(c, case.fluid.density, halved);
    let nu = case.fluid.kinematic_viscosity;
    let exact = stokes_second_problem(flow.u_max, flow.period, nu);
    if laminar {
        let (stokes_checks, stokes_figures) = against_stokes(c, flow, nu, x.velocity_tolerance);
        checks.extend(stokes_checks);
        figures.extend(stokes_figures);
    }
    let data = match &x.measurements {
        Some(folder) if mode == Mode::Oscillatory => Some(measurements(&case_dir.join(folder))?),
        _ => None,
    };
    if let Some(m) = &data {
        figures.extend(against_measurements(c, m, flow, case.fluid.density));
    }
    let exact: &dyn Fn(f64, f64) -> f64 = &exact;
    let charts = draw_oscillatory(
        job.out,
        flow,
        c,
        laminar.then_some(exact),
        data.as_ref(),
        case.fluid.density,
    )?;
    Ok(Report {
        case: case.name().into(),
        mode: if mode == Mode::Laminar {
            "laminar"
        } else {
            "oscillatory"
        }
        .into(),
        cells,
        figures,
        checks,
        notes: oscillatory_notes(halved, c.velocity_error()),
        charts,
        sweep: Vec::new(),
    })
}

/// The column both models run in the oscillatory cross-check of `mode`: the case's (laminar
/// for `Mode::Laminar`; a current under a wave grown first and a held mean flow's gradients
/// found, as a coupled run starts, both models driven alike), over the held bed's sinks for `Mode::TwoWay`, for the flow's periods
/// and steps, compared at the case's phases.
fn oscillatory_setup(case: &Case, flow: &FlowSpec, mode: Mode) -> Setup {
    let column = if mode == Mode::Laminar {
        laminar_column(case, flow)
    } else {
        let mut column = crate::run::flow::build_column(case, flow);
        let dt = flow.period / flow.steps_per_period as f64;
        crate::run::flow::start_flow(&mut column, flow, dt, flow.periods);
        column
    };
    let sinks = if mode == Mode::TwoWay {
        held_bed_sinks(case, column.grid())
    } else {
        Vec::new()
    };
    Setup {
        column,
        periods: flow.periods,
        steps_per_period: flow.steps_per_period,
        phases: case.crosscheck.phases,
        sinks,
    }
}

/// The comparison's figures held against the cross-check's tolerances (k's only where the
/// column is turbulent).
fn comparison_checks(c: &Comparison, x: &CrosscheckSpec, laminar: bool) -> Vec<Check> {
    let mut checks = vec![
        check(
            "velocity: max |Δu|/U_max over the phases",
            c.velocity_error(),
            x.velocity_tolerance,
        ),
        check(
            "friction factor: f_w built-in / OpenFOAM − 1",
            c.friction_factor_error(),
            x.friction_factor_tolerance,
        ),
        check(
            "bed shear's crest peak: built-in / OpenFOAM − 1",
            c.crest_error(),
            x.friction_factor_tolerance,
        ),
        check(
            "bed shear's trough peak: built-in / OpenFOAM − 1",
            c.trough_error(),
            x.friction_factor_tolerance,
        ),
        check(
            "phase lead of τ_b: built-in − OpenFOAM, degrees",
            c.phase_lead_difference(),
            x.phase_lead_tolerance,
        ),
    ];
    if !laminar {
        checks.push(check("k: max |Δk|/max k over the phases", c.k_error(), x.k_tolerance));
    }
    checks
}

/// The comparison's figures: both models' f_w, phase lead, peak bed shear (Pa at fluid
/// density `density`) and wall times, and `halved`, the built-in's change at half its step.
fn comparison_figures(c: &Comparison, density: f64, halved: f64) -> Vec<(String, f64)> {
    let mut figures = vec![
        ("f_w built-in".to_string(), c.builtin.friction_factor),
        ("f_w OpenFOAM".to_string(), c.foam.friction_factor),
        ("phase lead built-in, degrees".to_string(), c.builtin.phase_lead_degrees),
        ("phase lead OpenFOAM, degrees".to_string(), c.foam.phase_lead_degrees),
        ("peak bed shear built-in, Pa".to_string(), density * c.builtin.peak),
        ("peak bed shear OpenFOAM, Pa".to_string(), density * c.foam.peak),
        ("built-in wall time, s".to_string(), c.builtin_seconds),
        ("OpenFOAM pimpleFoam wall time, s".to_string(), c.foam_seconds),
        ("OpenFOAM meshing and reading, s".to_string(), c.foam_other_seconds),
        (
            "speed-up of the built-in column".to_string(),
            c.foam_seconds / c.builtin_seconds.max(1e-9),
        ),
    ];
    figures.push(("built-in: max change of u at half the time step, /U_max".into(), halved));
    figures
}

/// Both models against Stokes' solution at viscosity `nu` (m²/s) over the compared phases of
/// the last period: the checks (max |Δu|/U_max within `tolerance`) and Stokes' f_w and
/// phase lead as figures.
fn against_stokes(c: &Comparison, flow: &FlowSpec, nu: f64, tolerance: f64) -> (Vec<Check>, Vec<(String, f64)>) {
    let exact = stokes_second_problem(flow.u_max, flow.period, nu);
    let exact = &exact;
    let last = (flow.periods - 1) as f64 * flow.period;
    let error = |pick: &dyn Fn(&crosscheck::PhaseProfiles) -> &Vec<f64>| {
        c.phases
            .iter()
            .flat_map(|p| {
                let t = last + p.phase_degrees / 360.0 * flow.period;
                c.centres
                    .iter()
                    .zip(pick(p))
                    .map(move |(&y, &u)| (u - exact(y, t)).abs())
            })
            .fold(0.0, f64::max)
            / flow.u_max
    };
    let checks = vec![
        check(
            "built-in against Stokes: max |Δu|/U_max",
            error(&|p| &p.builtin_u),
            tolerance,
        ),
        check(
            "OpenFOAM against Stokes: max |Δu|/U_max",
            error(&|p| &p.foam_u),
            tolerance,
        ),
    ];
    let delta = (2.0 * nu * flow.period / (2.0 * PI)).sqrt();
    let figures = vec![
        (
            "f_w Stokes (2√2 ν/(δ U_max))".into(),
            2.0 * 2f64.sqrt() * nu / (delta * flow.u_max),
        ),
        ("phase lead Stokes, degrees".into(), 45.0),
    ];
    (checks, figures)
}

/// Both models against Jensen et al.'s measured profiles (RMS and max |Δu|/U_max above the
/// models' first centre) and peak bed shear (ratio and phase), at fluid density `density`.
fn against_measurements(c: &Comparison, m: &Measurements, flow: &FlowSpec, density: f64) -> Vec<(String, f64)> {
    let mut figures = Vec::new();
    let a = flow.u_max * flow.period / (2.0 * PI);
    for (name, pick) in [("built-in", true), ("OpenFOAM", false)] {
        let (mut sum2, mut count, mut worst) = (0.0, 0usize, 0.0f64);
        for p in &c.phases {
            let u = if pick { &p.builtin_u } else { &p.foam_u };
            for (row, (y, _)) in m.profiles.iter().enumerate() {
                if *y / a <= 0.001 || *y < c.centres[0] {
                    continue;
                }
                if let Some(measured) = m.at(row, p.phase_degrees) {
                    let e = (interpolate(&c.centres, u, *y) - measured).abs() / flow.u_max;
                    sum2 += e * e;
                    count += 1;
                    worst = worst.max(e);
                }
            }
        }
        figures.push((
            format!("{name} against the measured profiles: RMS |Δu|/U_max"),
            (sum2 / count.max(1) as f64).sqrt(),
        ));
        figures.push((format!("{name} against the measured profiles: max |Δu|/U_max"), worst));
        let series = if pick { &c.shear.builtin } else { &c.shear.foam };
        let (peak, at) = series
            .iter()
            .zip(&c.shear.times)
            .map(|(tau, t)| (density * tau.abs(), (360.0 * t / flow.period) % 180.0))
            .fold((0.0, 0.0), |m, v| if v.0 > m.0 { v } else { m });
        let (measured, measured_at) = m
            .shear
            .iter()
            .fold((0.0, 0.0), |m, &(ph, tau)| if tau > m.0 { (tau, ph) } else { m });
        figures.push((format!("{name} peak bed shear / measured − 1"), peak / measured - 1.0));
        figures.push((
            format!("{name} phase of the peak − measured, degrees"),
            at - measured_at,
        ));
        figures.push(("measured peak bed shear, Pa".into(), measured));
    }
    figures.dedup_by(|a, b| a.0 == b.0);
    figures
}

/// The report's notes on what still differs between the models: `halved` is the built-in's
/// change at half its step, `velocity_error` the models' difference, both over U_max.
fn oscillatory_notes(halved: f64, velocity_error: f64) -> Vec<String> {
    vec![
        format!(
            "Time scheme: the built-in column steps momentum by Crank–Nicolson (pressure gradient at mid-step) and k, ε by \
             implicit Euler; the OpenFOAM case uses backward differences (BDF2) with the source at the new time. Both are run \
             at the same Δt. Halving the built-in's step changes its velocity by {:.2e} U_max, the size of the time-scheme \
             difference between the models ({:.2e} U_max here); `--sweep` shows each model's change with Δt.",
            halved, velocity_error
        ),
        "Wall treatment, interpolation, production and the order ε → k → ν_t follow OpenFOAM v1912's kEpsilon, \
         nutkWallFunction / nutkRoughWallFunction and epsilonWallFunction in the built-in column, so no formulation \
         difference is left there; the remaining differences are the time scheme and the linear solvers' tolerances (1e-13)."
            .to_string(),
        "OpenFOAM's bed shear is (ν + ν_w) u_P / y_P from the probes of the first cell and the wall's ν_t at every step, \
         which is what its wallShearStress function object computes."
            .to_string(),
    ]
}

/// The largest change of the built-in's velocity at the compared phases when its step is
/// halved, over U_max: the size of its time discretisation error.
fn time_step_change(setup: &Setup, c: &Comparison) -> f64 {
    let Some(&Forcing::Oscillatory { period, .. }) = setup.column.forcing() else {
        return 0.0;
    };
    let mut column = setup.builtin();
    let n = 2 * setup.steps_per_period;
    let (every, last) = (n / setup.phases, (setup.periods - 1) * n);
    let dt = period / n as f64;
    let mut phase = c.phases.iter();
    let mut worst = 0.0f64;
    for step in 1..=setup.periods * n {
        column.step(dt);
        if step > last && (step - last).is_multiple_of(every) {
            if let Some(p) = phase.next() {
                let d = column.velocity().iter().zip(&p.builtin_u).map(|(a, b)| (a - b).abs());
                worst = worst.max(d.fold(0.0, f64::max));
            }
        }
    }
    worst / c.u_max
}

fn draw_oscillatory(
    out: &Path,
    flow: &FlowSpec,
    c: &Comparison,
    exact: Option<&dyn Fn(f64, f64) -> f64>,
    data: Option<&Measurements>,
    rho: f64,
) -> Result<Vec<String>> {
    let (profile_panels, k_panels) = phase_panels(flow, c, exact, data);
    let mut written = Vec::new();
    charts::draw(&out.join("profiles.png"), &profile_panels, 4, (420, 380))?;
    written.push("profiles.png".to_string());
    if !k_panels.is_empty() {
        charts::draw(&out.join("k.png"), &k_panels, 4, (420, 380))?;
        written.push("k.png".to_string());
    }
    charts::draw(
        &out.join("shear.png"),
        &[shear_panel(flow, c, data, rho)],
        1,
        (900, 500),
    )?;
    written.push("shear.png".to_string());
    Ok(written)
}

/// Per compared phase of the last period, the panel of u (both models, Stokes' solution
/// where `exact` is given, the measurements where `data` has that phase) and, where
/// OpenFOAM solved k, the panel of k.
fn phase_panels(
    flow: &FlowSpec,
    c: &Comparison,
    exact: Option<&dyn Fn(f64, f64) -> f64>,
    data: Option<&Measurements>,
) -> (Vec<Panel>, Vec<Panel>) {
    let last = (flow.periods - 1) as f64 * flow.period;
    let mut profile_panels = Vec::new();
    let mut k_panels = Vec::new();
    for p in &c.phases {
        let pts = |u: &[f64]| c.centres.iter().zip(u).map(|(&y, &v)| (v, y)).collect::<Vec<_>>();
        let mut series = vec![
            Series::new("built-in", pts(&p.builtin_u), Style::Line, 0),
            Series::new("OpenFOAM", pts(&p.foam_u), Style::Points, 1),
        ];
        if let Some(f) = exact {
            let t = last + p.phase_degrees / 360.0 * flow.period;
            let top = *c.centres.last().unwrap();
            let ys = (0..=200).map(|i| top * (i as f64 / 200.0).powi(2));
            series.push(Series::new(
                "Stokes",
                ys.map(|y| (f(y, t), y)).collect(),
                Style::Line,
                3,
            ));
        }
        if let Some(m) = data {
            let pts = m
                .profiles
                .iter()
                .enumerate()
                .filter_map(|(row, (y, _))| m.at(row, p.phase_degrees).map(|u| (u, *y)))
                .collect();
            series.push(Series::new("measured", pts, Style::Points, 2));
        }
        profile_panels.push(Panel {
            title: format!("u at ωt = {:.0}°", p.phase_degrees),
            x_label: "u (m/s)".into(),
            y_label: "y (m)".into(),
            series,
            ..Panel::default()
        });
        if !p.foam_k.is_empty() {
            k_panels.push(Panel {
                title: format!("k at ωt = {:.0}°", p.phase_degrees),
                x_label: "k (m²/s²)".into(),
                y_label: "y (m)".into(),
                series: vec![
                    Series::new("built-in", pts(&p.builtin_k), Style::Line, 0),
                    Series::new("OpenFOAM", pts(&p.foam_k), Style::Points, 1),
                ],
                ..Panel::default()
            });
        }
    }
    (profile_panels, k_panels)
}

/// The bed shear stress over the last period (Pa; its magnitude where measurements, which
/// are magnitudes, are drawn beside it): both models and the measurements.
fn shear_panel(flow: &FlowSpec, c: &Comparison, data: Option<&Measurements>, rho: f64) -> Panel {
    let last = (flow.periods - 1) as f64 * flow.period;
    let phase = |t: f64| 360.0 * (t - last) / flow.period;
    let magnitude = data.is_some();
    let tau = |v: f64| if magnitude { rho * v.abs() } else { rho * v };
    let mut series = vec![
        Series::new(
            "built-in",
            c.shear
                .times
                .iter()
                .zip(&c.shear.builtin)
                .map(|(&t, &v)| (phase(t), tau(v)))
                .collect(),
            Style::Line,
            0,
        ),
        Series::new(
            "OpenFOAM",
            c.shear
                .times
                .iter()
                .zip(&c.shear.foam)
                .step_by((c.shear.times.len() / 90).max(1))
                .map(|(&t, &v)| (phase(t), tau(v)))
                .collect(),
            Style::Points,
            1,
        ),
    ];
    if let Some(m) = data {
        series.push(Series::new(
            "measured",
            m.shear.iter().map(|&(p, t)| (p, t)).collect(),
            Style::Points,
            2,
        ));
    }
    Panel {
        title: "bed shear stress over the last period".into(),
        x_label: "ωt (degrees)".into(),
        y_label: if magnitude { "|τ_b| (Pa)" } else { "τ_b (Pa)" }.into(),
        series,
        ..Panel::default()
    }
}

/// The built-in half channel at `bulk` (m/s), run to a steady state.
fn steady_column(grid: Grid, nu: f64, wall: Wall, bulk: f64) -> Column {
    let height = grid.faces[grid.len()];
    let mut c = Column::new(grid, nu, Closure::KEpsilon(wall), Drive::MeanVelocity(bulk));
    let dt = 0.02 * height / bulk;
    let mut previous = c.velocity().to_vec();
    for _ in 0..400 {
        for _ in 0..500 {
            c.step(dt);
        }
        let change = c
            .velocity()
            .iter()
            .zip(&previous)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if change < 1e-10 * bulk {
            break;
        }
        previous.copy_from_slice(c.velocity());
    }
    c
}

fn case_wall(case: &Case, flow: &FlowSpec) -> Wall {
    match flow.wall {
        WallName::Smooth => Wall::Smooth,
        WallName::Rough => Wall::Rough {
            roughness: flow.roughness.unwrap_or_else(|| case.mean_diameter()),
            constant: flow.roughness_constant,
        },
    }
}

/// The steady half channel (`--steady`): the built-in column and boundaryFoam at the same
/// bulk velocity, their profiles and friction velocities compared ([`steady_checks`]) and
/// drawn ([`steady_panel`]).
fn steady(job: &Job) -> Result<Report> {
    let (case, flow, out) = (job.case, job.flow, job.out);
    let x = &case.crosscheck;
    let bulk = x.bulk_velocity.unwrap_or(flow.u_max);
    let nu = case.fluid.kinematic_viscosity;
    let grid = crate::run::flow::build_column(case, flow).grid().clone();
    let wall = case_wall(case, flow);
    let started = Instant::now();
    let builtin = steady_column(grid.clone(), nu, wall, bulk);
    let builtin_seconds = started.elapsed().as_secs_f64();
    let channel = ChannelCase {
        grid: grid.clone(),
        viscosity: nu,
        wall,
        constants: *builtin.constants(),
        bulk_velocity: bulk,
        iterations: x.steady_iterations,
    };
    let dir = out.join("openfoam");
    channel.write(&dir)?;
    job.progress.note(&format!(
        "OpenFOAM boundaryFoam: {} cells, {} iterations",
        grid.len(),
        x.steady_iterations
    ));
    let result = channel.run(job.foam, &dir, job.timeout)?;
    let (checks, mut figures) = steady_checks(&builtin, &result, bulk, x);
    figures.extend([
        ("built-in wall time, s".to_string(), builtin_seconds),
        ("boundaryFoam wall time, s".to_string(), result.solver_seconds),
    ]);
    charts::draw(
        &out.join("steady.png"),
        &[steady_panel(&builtin, &result, bulk)],
        1,
        (600, 500),
    )?;
    Ok(Report {
        case: case.name().into(),
        mode: "steady".into(),
        cells: grid.len(),
        figures,
        checks,
        notes: vec![
            "The built-in column holds the bulk velocity by a uniform correction each step and relaxes the pressure \
             gradient towards the wall shear; boundaryFoam corrects U and the gradient from its momentum matrix. Both \
             converge to the same steady state, where the gradient balances τ_w/(ρh)."
                .into(),
        ],
        charts: vec!["steady.png".into()],
        sweep: Vec::new(),
    })
}

/// The steady channel's checks against the case's tolerances `x` (the largest velocity
/// difference over the bulk velocity `bulk`, and the wall shear's ratio), and its figures
/// (both friction velocities, the bulk velocity).
fn steady_checks(
    builtin: &Column,
    result: &ChannelResult,
    bulk: f64,
    x: &CrosscheckSpec,
) -> (Vec<Check>, Vec<(String, f64)>) {
    let du = builtin
        .velocity()
        .iter()
        .zip(&result.profile.u)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / bulk;
    let (ut_b, ut_f) = (builtin.friction_velocity(), result.friction_velocity);
    let checks = vec![
        check("velocity: max |Δu|/U_bulk", du, x.velocity_tolerance),
        check(
            "wall shear: (u_τ built-in / boundaryFoam)² − 1",
            (ut_b / ut_f).powi(2) - 1.0,
            x.friction_factor_tolerance,
        ),
    ];
    let figures = vec![
        ("u_τ built-in, m/s".to_string(), ut_b),
        ("u_τ boundaryFoam, m/s".to_string(), ut_f),
        ("bulk velocity, m/s".to_string(), bulk),
    ];
    (checks, figures)
}

/// The steady channel's panel: both models' u against y.
fn steady_panel(builtin: &Column, result: &ChannelResult, bulk: f64) -> Panel {
    let centres = &builtin.grid().centres;
    let pts = |u: &[f64]| centres.iter().zip(u).map(|(&y, &v)| (v, y)).collect::<Vec<_>>();
    Panel {
        title: format!("steady half channel, U_bulk = {bulk} m/s"),
        x_label: "u (m/s)".into(),
        y_label: "y (m)".into(),
        series: vec![
            Series::new("built-in", pts(builtin.velocity()), Style::Line, 0),
            Series::new("boundaryFoam", pts(&result.profile.u), Style::Points, 1),
        ],
        ..Panel::default()
    }
}

/// One run of the sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepRow {
    /// "built-in" or "OpenFOAM".
    pub model: String,
    /// Cells.
    pub cells: usize,
    /// Steps per period.
    pub steps_per_period: usize,
    /// Wall time, s (the solver alone).
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub seconds: f64,
    /// max |Δu|/U_max against the reference at the phases, over heights above every grid's
    /// first centre.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub velocity_error: f64,
    /// |f_w / f_w,ref − 1|.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub friction_factor_error: f64,
}

/// A grid of `cells` cells over `height` whose first cell is `first` thick, cells growing
/// (or shrinking) geometrically: the wall functions see the same first cell on every grid.
fn grid_with_first(height: f64, first: f64, cells: usize) -> Grid {
    let total = |r: f64| {
        if (r - 1.0).abs() < 1e-12 {
            first * cells as f64
        } else {
            first * (r.powi(cells as i32) - 1.0) / (r - 1.0)
        }
    };
    let (mut lo, mut hi) = (0.01f64, 10.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if total(mid) > height {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let r = 0.5 * (lo + hi);
    let mut faces = vec![0.0];
    for i in 0..cells {
        faces.push(faces[i] + first * r.powi(i as i32));
    }
    faces[cells] = height;
    Grid::from_faces(faces)
}

fn sweep(job: &Job) -> Result<Report> {
    let Job { case, flow, out, .. } = *job;
    let base = crate::run::flow::build_column(case, flow);
    let (n0, first) = (base.grid().len(), base.grid().first_width());
    let (settings, reference_setting) = sweep_settings(n0, flow.steps_per_period, case.crosscheck.phases);
    job.progress.note(&format!(
        "sweep: {} settings, each run by OpenFOAM and the built-in column",
        settings.len()
    ));
    let comparisons = sweep_tasks(job, &settings)?;
    let runs: Vec<((usize, usize), Comparison)> = settings.iter().copied().zip(comparisons).collect();
    let rows = sweep_rows(&runs, reference_setting, flow.u_max);
    let cost_error: Vec<(f64, f64)> = rows.iter().map(|r| (r.seconds, r.velocity_error)).collect();
    let on_front = crate::pareto::front(&cost_error);
    sweep_csv(&rows, &on_front).write(&out.join("sweep.csv"))?;
    draw_sweep(&out.join("sweep.png"), &rows, &on_front)?;
    let figures = sweep_figures(&rows, &cost_error, case.crosscheck.velocity_tolerance);
    Ok(Report {
        case: case.name().into(),
        mode: "sweep".into(),
        cells: n0,
        figures,
        checks: Vec::new(),
        notes: vec![format!(
            "Grids keep the case's first cell ({first:.3e} m: the wall functions' first cell) and change the growth of the \
             others; the reference is OpenFOAM with {} cells and {} steps per period.",
            reference_setting.0, reference_setting.1
        )],
        charts: vec!["sweep.png".into(), "sweep.csv".into()],
        sweep: rows,
    })
}

/// The folder of the sweep's setting of `cells` cells and `steps` steps per period.
fn setting_dir(out: &Path, cells: usize, steps: usize) -> PathBuf {
    out.join(format!("openfoam-{cells}-{steps}"))
}

/// One setting of the sweep: the case's column on `cells` cells (its first cell kept) at
/// `steps` steps per period, run by OpenFOAM and the built-in column; the comparison is
/// also written to the setting's folder as comparison.json.
fn sweep_setting(job: &Job, cells: usize, steps: usize) -> Result<Comparison> {
    let Job {
        case,
        flow,
        out,
        foam,
        timeout,
        ..
    } = *job;
    let base = crate::run::flow::build_column(case, flow);
    let grid = grid_with_first(flow.height, base.grid().first_width(), cells);
    let mut column = Column::new(
        grid,
        base.viscosity(),
        base.closure(),
        Drive::Pressure(base.forcing().expect("oscillatory").clone()),
    );
    if matches!(base.closure(), Closure::Laminar) {
        let exact = stokes_second_problem(flow.u_max, flow.period, base.viscosity());
        column.set_state(0.0, |y| exact(y, 0.0));
    }
    let setup = Setup {
        column,
        periods: flow.periods,
        steps_per_period: steps,
        phases: case.crosscheck.phases,
        sinks: Vec::new(),
    };
    let dir = setting_dir(out, cells, steps);
    let c = crosscheck::run(&setup, foam, &dir, timeout)?;
    write_atomically(&dir.join("comparison.json"), &serde_json::to_vec(&c)?)?;
    Ok(c)
}

/// `validate fluid --sweep --setting CELLSxSTEPS`: one setting of the sweep of `case` into
/// `out` ([`sweep_setting`]), the task a Slurm array of the sweep runs.
pub fn run_sweep_setting(
    case: &Case,
    flow: &FlowSpec,
    cells: usize,
    steps: usize,
    out: &Path,
    progress: &Progress,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let foam = Installation::locate()?;
    let job = Job {
        case,
        flow,
        out,
        foam: &foam,
        timeout: Duration::from_secs_f64(case.crosscheck.timeout),
        executor: &Backend::Local { jobs: 1 },
        progress,
    };
    let c = sweep_setting(&job, cells, steps)?;
    progress.note(&format!(
        "{cells} cells, {steps} steps per period: pimpleFoam {:.2} s, built-in {:.4} s",
        c.foam_seconds, c.builtin_seconds
    ));
    Ok(())
}

/// The sweep's settings as the executor's tasks in the report's folder: the case as run in
/// `sweep-case.toml`, task k the k-th setting (`validate fluid sweep-case.toml --sweep
/// --setting CELLSxSTEPS --out .`), one CPU each, logs in `slurm/logs`; gathered from each
/// setting's comparison.json. A setting whose comparison is there from a run of the same
/// case is kept, so the same command after a failure runs only what did not finish.
fn sweep_tasks(job: &Job, settings: &[(usize, usize)]) -> Result<Vec<Comparison>> {
    let mut batch = Batch::new(
        job.out,
        "slurm/logs",
        &format!("sheetflow-fluid-sweep-{}", job.case.name()),
        Earlier::Refuse,
    )?;
    let text = toml::to_string(job.case).context("cannot write the sweep's case file")?;
    let case_file = batch.folder.join("sweep-case.toml");
    let same_case = std::fs::read_to_string(&case_file).is_ok_and(|old| old == text);
    write_atomically(&case_file, text.as_bytes())?;
    for &(cells, steps) in settings {
        let setting = format!("{cells}x{steps}");
        let result = setting_dir(Path::new(""), cells, steps).join("comparison.json");
        batch.push(Task {
            name: format!("{cells} cells, {steps} steps per period"),
            args: [
                "validate",
                "fluid",
                "sweep-case.toml",
                "--sweep",
                "--setting",
                &setting,
                "--out",
                ".",
            ]
            .map(String::from)
            .to_vec(),
            result: result.to_string_lossy().into_owned(),
        });
    }
    let waiting: Vec<usize> = (1..=settings.len())
        .filter(|&k| !(same_case && batch.finished(k)))
        .collect();
    for &k in &waiting {
        let _ = std::fs::remove_file(batch.result(k));
    }
    let backend = match job.executor {
        Backend::Local { .. } => Backend::Local { jobs: 1 },
        Backend::Slurm(options) => Backend::Slurm(executor::slurm::Options {
            cpus_per_task: 1,
            ..options.clone()
        }),
    };
    executor::run_all(&batch, &backend, &waiting, job.progress)?;
    (1..=settings.len())
        .map(|k| {
            let path = batch.result(k);
            let bytes = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
            serde_json::from_slice(&bytes).with_context(|| format!("{} is not a comparison", path.display()))
        })
        .collect()
}

/// The sweep's settings (cells, steps per period) around the case's `n0` cells and `s0`
/// steps: 1, 2, 4 and 8 times the cells, a quarter, half and twice the steps, and the
/// reference (8 × the cells, 2 × the steps); only those whose steps the `phases` divide.
fn sweep_settings(n0: usize, s0: usize, phases: usize) -> (Vec<(usize, usize)>, (usize, usize)) {
    let mut settings: Vec<(usize, usize)> = [1, 2, 4, 8].iter().map(|m| (n0 * m, s0)).collect();
    for s in [s0 / 4, s0 / 2, 2 * s0] {
        settings.push((n0, s));
    }
    let reference_setting = (8 * n0, 2 * s0);
    settings.push(reference_setting);
    settings.retain(|&(_, s)| s >= phases && s.is_multiple_of(phases));
    (settings, reference_setting)
}

/// Each run's errors against the reference setting's OpenFOAM run: max |Δu|/U_max at the
/// phases above every grid's first centre, and |f_w/f_w,ref − 1|, per model (the reference's
/// own OpenFOAM run left out).
fn sweep_rows(runs: &[((usize, usize), Comparison)], reference_setting: (usize, usize), u_max: f64) -> Vec<SweepRow> {
    let reference = &runs
        .iter()
        .find(|(s, _)| *s == reference_setting)
        .expect("the reference run")
        .1;
    let floor = runs.iter().map(|(_, c)| c.centres[0]).fold(0.0, f64::max);
    let error = |c: &Comparison, foam: bool| -> (f64, f64) {
        let mut worst = 0.0f64;
        for (p, r) in c.phases.iter().zip(&reference.phases) {
            let u = if foam { &p.foam_u } else { &p.builtin_u };
            for (&y, &ur) in reference.centres.iter().zip(&r.foam_u) {
                if y >= floor {
                    worst = worst.max((interpolate(&c.centres, u, y) - ur).abs());
                }
            }
        }
        let fw = if foam {
            c.foam.friction_factor
        } else {
            c.builtin.friction_factor
        };
        (worst / u_max, (fw / reference.foam.friction_factor - 1.0).abs())
    };
    let mut rows = Vec::new();
    for ((cells, steps), c) in runs {
        for (model, foam_side) in [("built-in", false), ("OpenFOAM", true)] {
            if foam_side && (*cells, *steps) == reference_setting {
                continue;
            }
            let (velocity_error, friction_factor_error) = error(c, foam_side);
            rows.push(SweepRow {
                model: model.into(),
                cells: *cells,
                steps_per_period: *steps,
                seconds: if foam_side { c.foam_seconds } else { c.builtin_seconds },
                velocity_error,
                friction_factor_error,
            });
        }
    }
    rows
}

/// The sweep's rows as CSV, with whether each is on the Pareto front of wall time against
/// velocity error.
fn sweep_csv(rows: &[SweepRow], on_front: &[bool]) -> Csv {
    let mut csv = Csv::new([
        "model",
        "cells",
        "steps_per_period",
        "seconds",
        "velocity_error",
        "friction_factor_error",
        "pareto",
    ]);
    for (r, &pareto) in rows.iter().zip(on_front) {
        csv.row([
            r.model.to_string(),
            r.cells.to_string(),
            r.steps_per_period.to_string(),
            format!("{:.6e}", r.seconds),
            format!("{:.6e}", r.velocity_error),
            format!("{:.6e}", r.friction_factor_error),
            pareto.to_string(),
        ]);
    }
    csv
}

/// The sweep's chart: both errors against wall time per model, with the Pareto front.
fn draw_sweep(path: &Path, rows: &[SweepRow], on_front: &[bool]) -> Result<()> {
    let points = |model: &str, f: &dyn Fn(&SweepRow) -> f64| {
        rows.iter()
            .filter(|r| r.model == model)
            .map(|r| (r.seconds, f(r).max(1e-7)))
            .collect::<Vec<_>>()
    };
    let front: Vec<(f64, f64)> = {
        let mut f: Vec<&SweepRow> = rows
            .iter()
            .zip(on_front)
            .filter(|(_, &on)| on)
            .map(|(r, _)| r)
            .collect();
        f.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
        f.iter().map(|r| (r.seconds, r.velocity_error.max(1e-7))).collect()
    };
    let panels = vec![
        Panel {
            title: "velocity error against wall time".into(),
            x_label: "wall time (s)".into(),
            y_label: "max |Δu|/U_max against the finest OpenFOAM run".into(),
            series: vec![
                Series::new("built-in", points("built-in", &|r| r.velocity_error), Style::Points, 0),
                Series::new("OpenFOAM", points("OpenFOAM", &|r| r.velocity_error), Style::Points, 1),
                Series::new("Pareto front", front, Style::Line, 3),
            ],
            log_x: true,
            log_y: true,
        },
        Panel {
            title: "f_w error against wall time".into(),
            x_label: "wall time (s)".into(),
            y_label: "|f_w/f_w,ref − 1|".into(),
            series: vec![
                Series::new(
                    "built-in",
                    points("built-in", &|r| r.friction_factor_error),
                    Style::Points,
                    0,
                ),
                Series::new(
                    "OpenFOAM",
                    points("OpenFOAM", &|r| r.friction_factor_error),
                    Style::Points,
                    1,
                ),
            ],
            log_x: true,
            log_y: true,
        },
    ];
    charts::draw(path, &panels, 2, (650, 500))
}

/// The sweep's figures: the cheapest setting within `tolerance` (of U_max) and each row's
/// wall time and velocity error.
fn sweep_figures(rows: &[SweepRow], cost_error: &[(f64, f64)], tolerance: f64) -> Vec<(String, f64)> {
    let mut figures: Vec<(String, f64)> = Vec::new();
    if let Some(best) = crate::pareto::cheapest_within(cost_error, tolerance).map(|i| &rows[i]) {
        figures.push((
            format!(
                "cheapest within {:.0} % of U_max: {} with {} cells, {} steps per period, s",
                100.0 * tolerance,
                best.model,
                best.cells,
                best.steps_per_period
            ),
            best.seconds,
        ));
    }
    for r in rows {
        figures.push((
            format!(
                "{} {} cells {} steps: wall time, s",
                r.model, r.cells, r.steps_per_period
            ),
            r.seconds,
        ));
        figures.push((
            format!(
                "{} {} cells {} steps: velocity error",
                r.model, r.cells, r.steps_per_period
            ),
            r.velocity_error,
        ));
    }
    figures
}

/// The default report folder of a case and mode.
pub fn default_out(case: &Case, mode: Mode) -> PathBuf {
    let suffix = match mode {
        Mode::Oscillatory => "",
        Mode::Laminar => "-laminar",
        Mode::Steady => "-steady",
        Mode::Sweep => "-sweep",
        Mode::TwoWay => "-two-way",
    };
    PathBuf::from("output").join(format!("validate-fluid-{}{suffix}", case.name()))
}

#[cfg(test)]
mod tests {
    /// The sweep refines the grid 1, 2, 4, 8 times and the step ¼, ½, 2 times around the
    /// case, plus the reference (8 × cells, 2 × steps), and drops a step count the compared
    /// phases do not divide.
    #[test]
    fn sweep_settings_bracket_the_case_and_keep_steps_the_phases_divide() {
        let (settings, reference) = super::sweep_settings(20, 400, 4);
        assert_eq!(reference, (160, 800));
        assert_eq!(
            settings,
            vec![
                (20, 400),
                (40, 400),
                (80, 400),
                (160, 400),
                (20, 100),
                (20, 200),
                (20, 800),
                (160, 800)
            ]
        );
        let (odd, _) = super::sweep_settings(20, 12, 4);
        assert!(
            odd.iter().all(|&(_, s)| s % 4 == 0) && !odd.contains(&(20, 3)),
            "{odd:?}"
        );
    }
}
