//! `sheetflow chart speed-accuracy`: cost against error for each choice that trades one for
//! the other, each measured on this machine in one run of the command, on a coupled case
//! (default cases/quick.toml). Every sweep runs the case once per setting from the same
//! settled bed and compares the classes' centroid rise at the end with the sweep's reference
//! (its most accurate setting): the error is the largest difference over the classes, in d_m,
//! the cost the run's wall time. The sweeps:
//!
//! - `dt`: the DEM time step as a fraction of the engine's stable step (at a fixed exchange
//!   interval); besides the bed error, the head-on impact of two small grains against the
//!   linear spring–dashpot closed forms (peak overlap, and restitution and contact time where
//!   the damping lets them part).
//! - `stiffness`: the grains' and walls' Young's modulus E (the paper's tuning constant)
//!   scaled from ¼ to 4 times the case's, each at its own largest allowed step; reference the
//!   stiffest. Softer springs allow larger steps but let grains overlap more (reported).
//! - `exchange`: the exchange interval, 1 … 100 DEM steps; reference 1 step.
//! - `contact`: the case's linear Voigt law against Hertz–Mindlin, each at its allowed step
//!   and a quarter of it; reference Hertz–Mindlin at the quarter step.
//! - `fluid`: the fluid grid and time step, built-in column and OpenFOAM, against the finest
//!   OpenFOAM run (`validate fluid --sweep`; needs OpenFOAM).
//!
//! Each sweep also reruns its reference with the next two seeds of the Monte Carlo
//! fluctuation (where the case draws one): the larger change they make is the noise floor,
//! the smallest error any setting can be told apart from, drawn on the chart. Each sweep writes `NAME.csv` and
//! `NAME.png` (error against wall time, log–log, the Pareto front marked) and recommends the
//! cheapest setting within the tolerance or the noise floor, whichever is larger.

use crate::bed::{self, bed_fingerprint};
use crate::case::{Case, FlowSpec, LawName};
use crate::charts::{self, Panel, Series, Style};
use crate::checkpoint::{write_atomically, Checkpoint};
use crate::coupled::{self, CoupledSummary};
use crate::progress::Progress;
use anyhow::{bail, Context, Result};
use dem::verification::{head_on_impact, linear_impact};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sweeps the command knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepName {
    /// The DEM time step.
    Dt,
    /// The contact stiffness (Young's modulus).
    Stiffness,
    /// The exchange interval between the fluid and the DEM.
    Exchange,
    /// Linear Voigt against Hertz–Mindlin contact.
    Contact,
    /// The fluid grid and time step (built-in and OpenFOAM).
    Fluid,
}

impl SweepName {
    /// Every sweep, in the order the command runs them.
    pub const ALL: [SweepName; 5] = [
        SweepName::Dt,
        SweepName::Stiffness,
        SweepName::Exchange,
        SweepName::Contact,
        SweepName::Fluid,
    ];

    fn file(self) -> &'static str {
        match self {
            SweepName::Dt => "dt",
            SweepName::Stiffness => "stiffness",
            SweepName::Exchange => "exchange_interval",
            SweepName::Contact => "contact_law",
            SweepName::Fluid => "fluid_grid",
        }
    }
}

/// One setting's cost and error.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The setting, in words.
    pub setting: String,
    /// The swept value (its unit is the sweep's).
    pub value: f64,
    /// Wall time of the run, s.
    pub seconds: f64,
    /// The error against the reference (d_m of centroid rise; for the fluid sweep, U_max).
    pub error: f64,
    /// Further measured quantities, named.
    pub detail: Vec<(String, f64)>,
    /// Whether this is the sweep's reference.
    pub reference: bool,
    /// On the Pareto front (no other setting both cheaper and more accurate).
    pub pareto: bool,
}

/// One sweep's result.
#[derive(Clone, Debug, Serialize)]
pub struct Sweep {
    /// Which.
    pub name: String,
    /// What the swept value is, with its unit.
    pub parameter: String,
    /// What the error measures.
    pub error_label: String,
    /// The tolerance of the recommendation, in the error's unit.
    pub tolerance: f64,
    /// The settings.
    pub rows: Vec<Row>,
    /// The noise floor (the reference against itself with two other fluctuation seeds), if any.
    pub floor: Option<f64>,
    /// What the recommendation allows: the tolerance or the noise floor, whichever is larger
    /// (a setting within the floor cannot be told apart from the reference).
    pub threshold: f64,
    /// The index of the recommended row: the cheapest within the threshold.
    pub recommended: Option<usize>,
    /// The CSV and PNG written.
    pub files: Vec<PathBuf>,
}

/// What a run of the case gives a sweep.
struct Outcome {
    seconds: f64,
    rises: Vec<f64>,
    /// Per class, the mean transport rate over the run's series rows, m²/s.
    transport: Vec<f64>,
    summary: CoupledSummary,
}

/// Runs settings of one case from one settled bed.
struct Runner<'a> {
    case: &'a Case,
    flow: &'a FlowSpec,
    progress: &'a Progress,
    /// The settled bed every setting starts from.
    bed: Checkpoint,
}

impl<'a> Runner<'a> {
    /// Settles (or reuses) the bed of `bed_case` in `out` for all settings of a sweep.
    fn new(case: &'a Case, bed_case: &Case, out: &Path, progress: &'a Progress) -> Result<Self> {
        let flow = case
            .flow
            .as_ref()
            .context("the speed-accuracy sweeps need a coupled case ([[classes]] and [flow])")?;
        if case.classes.is_empty() {
            bail!("the speed-accuracy sweeps need a coupled case with [[classes]]");
        }
        std::fs::create_dir_all(out)?;
        let path = out.join("bed.json");
        let config = bed_case.engine_config()?;
        bed::prepare(bed_case, &config, &path, progress)?;
        Ok(Runner {
            case,
            flow,
            progress,
            bed: Checkpoint::load(&path)?,
        })
    }

    /// Runs `case` (a changed copy of the sweep's case) in `dir`, from the sweep's bed.
    fn run(&self, case: &Case, dir: &Path, note: &str) -> Result<Outcome> {
        std::fs::create_dir_all(dir)?;
        let mut c = case.clone();
        c.coupling.output_interval = None;
        c.coupling.series_interval = None;
        c.coupling.checkpoint_interval = None;
        let config = c.engine_config()?;
        let schedule = coupled::schedule(&c, self.flow, config.dt)?;
        c.coupling.checkpoint_interval = Some(schedule.exchanges as f64 * schedule.interval);
        let names = c.classes.iter().map(|k| k.name.clone()).collect();
        Checkpoint::new(c.name(), &bed_fingerprint(&c, &config), names, &self.bed.snapshot())
            .save(&dir.join("bed.json"))?;
        // The folder's case.toml is the setting as run (the sweep's changes included).
        let text = format!(
            "# speed-accuracy sweep of {}: {note}\n{}",
            self.case.name(),
            toml::to_string(&c).context("cannot write the setting's case file")?
        );
        let s = coupled::run(&c, &text, self.flow, dir, false, self.progress)?;
        let st = &s.stage_seconds;
        let seconds = st.dem + st.fluid + st.exchange + st.output;
        self.progress.note(&format!("  {note}: {seconds:.2} s"));
        Ok(Outcome {
            seconds,
            rises: s.classes.iter().map(|(_, _, rise)| *rise).collect(),
            transport: mean_transport(&dir.join("series.csv"), &c)?,
            summary: s,
        })
    }

    /// What every bed sweep reports of a setting besides its error: the largest overlap at
    /// the end (over the smaller diameter), and the change of the transport rate against
    /// `reference`, the largest over the classes relative to the reference's largest.
    fn details(&self, o: &Outcome, reference: &Outcome) -> Vec<(String, f64)> {
        let scale = reference.transport.iter().map(|q| q.abs()).fold(0.0, f64::max);
        let change = o
            .transport
            .iter()
            .zip(&reference.transport)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        vec![
            ("max_overlap_fraction".into(), o.summary.max_overlap_fraction),
            ("transport_error".into(), change / scale.max(f64::MIN_POSITIVE)),
        ]
    }

    /// The error of `a` against `reference`: the largest |Δ rise| over the classes, in d_m.
    fn error(&self, a: &Outcome, reference: &Outcome) -> f64 {
        a.rises
            .iter()
            .zip(&reference.rises)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / self.case.mean_diameter()
    }

    /// The noise floor: the larger difference from `reference` of `reference_case` rerun
    /// with the next two fluctuation seeds (one rerun alone is a single sample of the noise,
    /// which can fall well below its usual size).
    fn floor(&self, reference_case: &Case, reference: &Outcome, dir: &Path) -> Result<Option<f64>> {
        if !reference_case.coupling.fluctuation {
            return Ok(None);
        }
        let mut worst = 0.0f64;
        for shift in 1..=FLOOR_SEEDS {
            let mut c = reference_case.clone();
            c.coupling.seed = c.coupling.seed.wrapping_add(shift);
            let note = format!("the reference with fluctuation seed +{shift} (noise floor)");
            let other = self.run(&c, &dir.join(format!("seed+{shift}")), &note)?;
            worst = worst.max(self.error(&other, reference));
        }
        Ok(Some(worst))
    }
}

/// Per class, the mean of series.csv's transport column `transport_<class>_m2_s` over its
/// rows, m²/s.
fn mean_transport(series: &Path, case: &Case) -> Result<Vec<f64>> {
    let text = std::fs::read_to_string(series).with_context(|| format!("cannot read {}", series.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let columns: Vec<usize> = case
        .classes
        .iter()
        .map(|c| {
            let name = format!("transport_{}_m2_s", c.name);
            header
                .iter()
                .position(|h| *h == name)
                .with_context(|| format!("{} has no column {name}", series.display()))
        })
        .collect::<Result<_>>()?;
    let (mut sum, mut rows) = (vec![0.0; columns.len()], 0usize);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        for (s, &k) in sum.iter_mut().zip(&columns) {
            *s += cells
                .get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .with_context(|| format!("{}: a row without a number in column {k}", series.display()))?;
        }
        rows += 1;
    }
    Ok(sum.into_iter().map(|s| s / rows.max(1) as f64).collect())
}

/// Reruns of a sweep's reference with other fluctuation seeds that make its noise floor.
const FLOOR_SEEDS: u64 = 2;

/// The largest step at most `allowed` that divides `interval` into whole steps.
fn step_dividing(interval: f64, allowed: f64) -> f64 {
    interval / (interval / allowed).ceil()
}

/// Runs the sweeps `which` of `case` into `out`; `tolerance` is the error
/// in d_m the recommendations must stay within (the fluid sweep uses the case's
/// `[crosscheck]` velocity tolerance, in U_max).
pub fn run(case: &Case, which: &[SweepName], out: &Path, tolerance: f64, progress: &Progress) -> Result<Vec<Sweep>> {
    if case.flow.is_none() || case.classes.is_empty() {
        bail!("the speed-accuracy sweeps need a coupled case ([[classes]] and [flow])");
    }
    let mut sweeps = Vec::new();
    for &name in which {
        progress.note(&format!("speed-accuracy sweep: {}", name.file()));
        let dir = out.join(name.file());
        let sweep = match name {
            SweepName::Dt => time_step(case, &dir, tolerance, progress)?,
            SweepName::Stiffness => stiffness(case, &dir, tolerance, progress)?,
            SweepName::Exchange => exchange_interval(case, &dir, tolerance, progress)?,
            SweepName::Contact => contact_law(case, &dir, tolerance, progress)?,
            SweepName::Fluid => fluid_grid(case, &dir, progress)?,
        };
        sweeps.push(finish(sweep, out, name.file())?);
    }
    let json = serde_json::to_vec_pretty(&serde_json::json!({ "case": case.name(), "sweeps": &sweeps }))?;
    write_atomically(&out.join("speed_accuracy.json"), &json)?;
    Ok(sweeps)
}

/// The DEM time step at fractions of the stable step, at the case's exchange interval.
fn time_step(case: &Case, out: &Path, tolerance: f64, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, progress)?;
    let mut base = case.clone();
    base.stability.safety_factor = 1.0;
    let config = case.engine_config()?;
    let probe = dem::World::new(config.clone(), case.particle_classes(), Default::default())?;
    let mode = probe.stability().limiting().clone();
    let limit = mode.dt_limit;
    let interval = coupled::schedule(case, runner.flow, config.dt)?.interval;
    base.coupling.exchange_interval = Some(interval);
    let mut steps: Vec<u64> = [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .map(|f| (interval / (f * limit)).ceil() as u64)
        .collect();
    steps.dedup();
    let smallest = case
        .classes
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.diameter.total_cmp(&b.1.diameter))
        .map_or(0, |(i, _)| i as u16);
    let classes = case.particle_classes();
    let name = &classes[smallest as usize].name;
    let pair_mode = probe
        .stability()
        .modes
        .iter()
        .find(|m| m.label == format!("{name}–{name} normal"))
        .context("no normal mode of the smallest class")?
        .clone();
    let speed = 0.1;
    let exact = linear_impact(pair_mode.omega, pair_mode.zeta, speed);
    let linear = case.contact.law == LawName::Voigt;
    let mut runs = Vec::new();
    for &m in &steps {
        let mut c = base.clone();
        let dt = interval / m as f64;
        c.time.dt = Some(dt);
        let note = format!("Δt = {dt:.3e} s = {:.3} of the stable step", dt / limit);
        let outcome = runner.run(&c, &out.join(format!("dt-{m}")), &note)?;
        let mut impact_config = config.clone();
        impact_config.dt = dt;
        let got = head_on_impact(&impact_config, &classes, smallest, speed);
        let mut impact = (got.peak_overlap / exact.peak_overlap - 1.0).abs();
        if let (Some(e), Some(tc), Some(ge), Some(gt)) =
            (exact.restitution, exact.contact_time, got.restitution, got.contact_time)
        {
            impact = impact.max((ge - e).abs() / e.max(1e-3)).max((gt / tc - 1.0).abs());
        }
        runs.push((c, dt, outcome, linear.then_some(impact)));
    }
    let (reference_case, _, reference, _) = runs.first().context("no time step fits the interval")?;
    let floor = runner.floor(reference_case, reference, &out.join("floor"))?;
    let rows = runs
        .iter()
        .enumerate()
        .map(|(i, (_, dt, o, impact))| {
            let mut detail = vec![("dt_s".to_string(), *dt)];
            detail.extend(runner.details(o, reference));
            if let Some(e) = impact {
                detail.push(("impact_error".into(), *e));
            }
            Row {
                setting: format!("Δt = {:.3} stable ({dt:.2e} s)", dt / limit),
                value: dt / limit,
                seconds: o.seconds,
                error: runner.error(o, reference),
                detail,
                reference: i == 0,
                pareto: false,
            }
        })
        .collect();
    Ok(Sweep {
        name: "dt".into(),
        parameter: format!("Δt / stable Δt ({} mode, {limit:.3e} s)", mode.label),
        error_label: "max |Δ centroid rise| / d_m against the smallest Δt".into(),
        tolerance,
        rows,
        floor,
        threshold: 0.0,
        recommended: None,
        files: Vec::new(),
    })
}

/// The Young's modulus of grains and walls scaled ¼ … 4 times, each at its allowed step.
fn stiffness(case: &Case, out: &Path, tolerance: f64, progress: &Progress) -> Result<Sweep> {
    let factors = [4.0, 2.0, 1.0, 0.5, 0.25];
    let interval = {
        let config = case.engine_config()?;
        coupled::schedule(case, case.flow.as_ref().context("a coupled case")?, config.dt)?.interval
    };
    let scaled = |f: f64| -> Result<Case> {
        let mut c = case.clone();
        c.grains.youngs_modulus *= f;
        c.walls.youngs_modulus *= f;
        c.time.dt = None;
        let allowed = c.engine_config()?.dt;
        c.time.dt = Some(step_dividing(interval, allowed));
        c.coupling.exchange_interval = Some(interval);
        Ok(c)
    };
    let stiffest = scaled(factors[0])?;
    let runner = Runner::new(case, &stiffest, out, progress)?;
    let mut runs = Vec::new();
    for &f in &factors {
        let c = scaled(f)?;
        let dt = c.time.dt.unwrap_or_default();
        let note = format!("E × {f} = {:.3e} Pa, Δt = {dt:.3e} s", c.grains.youngs_modulus);
        let o = runner.run(&c, &out.join(format!("stiffness-{f}")), &note)?;
        runs.push((c, f, dt, o));
    }
    let (reference_case, _, _, reference) = &runs[0];
    let floor = runner.floor(reference_case, reference, &out.join("floor"))?;
    let rows = runs
        .iter()
        .enumerate()
        .map(|(i, (c, f, dt, o))| Row {
            setting: format!("E × {f} ({:.2e} Pa, Δt {dt:.2e} s)", c.grains.youngs_modulus),
            value: c.grains.youngs_modulus,
            seconds: o.seconds,
            error: runner.error(o, reference),
            detail: [
                vec![
                    ("youngs_modulus_Pa".into(), c.grains.youngs_modulus),
                    ("dt_s".into(), *dt),
                ],
                runner.details(o, reference),
            ]
            .concat(),
            reference: i == 0,
            pareto: false,
        })
        .collect();
    Ok(Sweep {
        name: "stiffness".into(),
        parameter: "Young's modulus of grains and walls, Pa".into(),
        error_label: format!("max |Δ centroid rise| / d_m against E × {}", factors[0]),
        tolerance,
        rows,
        floor,
        threshold: 0.0,
        recommended: None,
        files: Vec::new(),
    })
}

/// The exchange interval, 1 … 100 DEM steps (at most T/20).
fn exchange_interval(case: &Case, out: &Path, tolerance: f64, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, progress)?;
    let dt = case.engine_config()?.dt;
    let max_steps = ((runner.flow.period / 20.0) / dt).floor() as u64;
    let mut runs = Vec::new();
    for m in [1, 2, 5, 10, 25, 50, 100].into_iter().filter(|&m| m <= max_steps) {
        let mut c = case.clone();
        c.coupling.exchange_interval = Some(m as f64 * dt);
        let note = format!("{m} DEM steps per exchange");
        let o = runner.run(&c, &out.join(format!("exchange-{m}")), &note)?;
        runs.push((c, m, o));
    }
    let (reference_case, _, reference) = runs.first().context("no setting fits the period")?;
    let floor = runner.floor(reference_case, reference, &out.join("floor"))?;
    let rows = runs
        .iter()
        .enumerate()
        .map(|(i, (_, m, o))| Row {
            setting: format!("{m} DEM steps per exchange ({:.2e} s)", *m as f64 * dt),
            value: *m as f64,
            seconds: o.seconds,
            error: runner.error(o, reference),
            detail: [
                vec![("interval_s".into(), *m as f64 * dt)],
                runner.details(o, reference),
            ]
            .concat(),
            reference: i == 0,
            pareto: false,
        })
        .collect();
    Ok(Sweep {
        name: "exchange_interval".into(),
        parameter: "DEM steps per exchange".into(),
        error_label: "max |Δ centroid rise| / d_m against 1 DEM step per exchange".into(),
        tolerance,
        rows,
        floor,
        threshold: 0.0,
        recommended: None,
        files: Vec::new(),
    })
}

/// The case's linear Voigt law against Hertz–Mindlin on the same bed.
fn contact_law(case: &Case, out: &Path, tolerance: f64, progress: &Progress) -> Result<Sweep> {
    let config = case.engine_config()?;
    let interval = coupled::schedule(case, case.flow.as_ref().context("a coupled case")?, config.dt)?.interval;
    let with_law = |law: LawName, fraction: f64| -> Result<Case> {
        let mut c = case.clone();
        c.contact.law = law;
        c.time.dt = None;
        let allowed = c.engine_config()?.dt;
        c.time.dt = Some(step_dividing(interval, allowed * fraction));
        c.coupling.exchange_interval = Some(interval);
        Ok(c)
    };
    let runner = Runner::new(case, case, out, progress)?;
    let settings = [
        (LawName::HertzMindlin, 0.25, "Hertz–Mindlin, ¼ of its allowed Δt"),
        (LawName::HertzMindlin, 1.0, "Hertz–Mindlin, its allowed Δt"),
        (LawName::Voigt, 0.25, "Voigt, ¼ of its allowed Δt"),
        (LawName::Voigt, 1.0, "Voigt, its allowed Δt"),
    ];
    let mut runs = Vec::new();
    for (i, &(law, fraction, label)) in settings.iter().enumerate() {
        let c = with_law(law, fraction)?;
        let dt = c.time.dt.unwrap_or_default();
        let o = runner.run(&c, &out.join(format!("contact-{i}")), &format!("{label} ({dt:.2e} s)"))?;
        runs.push((c, dt, label, o));
    }
    let (reference_case, _, _, reference) = &runs[0];
    let floor = runner.floor(reference_case, reference, &out.join("floor"))?;
    let rows = runs
        .iter()
        .enumerate()
        .map(|(i, (_, dt, label, o))| Row {
            setting: format!("{label} ({dt:.2e} s)"),
            value: *dt,
            seconds: o.seconds,
            error: runner.error(o, reference),
            detail: [vec![("dt_s".into(), *dt)], runner.details(o, reference)].concat(),
            reference: i == 0,
            pareto: false,
        })
        .collect();
    Ok(Sweep {
        name: "contact_law".into(),
        parameter: "contact law and Δt".into(),
        error_label: "max |Δ centroid rise| / d_m against Hertz–Mindlin at ¼ of its Δt".into(),
        tolerance,
        rows,
        floor,
        threshold: 0.0,
        recommended: None,
        files: Vec::new(),
    })
}

/// The fluid sweep of `validate fluid --sweep`, as a speed-accuracy sweep.
fn fluid_grid(case: &Case, out: &Path, progress: &Progress) -> Result<Sweep> {
    let flow = case.flow.as_ref().context("the fluid sweep needs a [flow]")?;
    let report = crate::fluid_check::run(case, flow, crate::fluid_check::Mode::Sweep, out, out, progress)?;
    let rows = report
        .sweep
        .iter()
        .map(|r| Row {
            setting: format!("{} {} cells, {} steps/period", r.model, r.cells, r.steps_per_period),
            value: r.cells as f64,
            seconds: r.seconds,
            error: r.velocity_error,
            detail: vec![
                ("steps_per_period".into(), r.steps_per_period as f64),
                ("friction_factor_error".into(), r.friction_factor_error),
            ],
            reference: false,
            pareto: false,
        })
        .collect();
    Ok(Sweep {
        name: "fluid_grid".into(),
        parameter: "fluid model, cells and steps per period".into(),
        error_label: "max |Δu| / U_max against the finest OpenFOAM run".into(),
        tolerance: case.crosscheck.velocity_tolerance,
        rows,
        floor: None,
        threshold: 0.0,
        recommended: None,
        files: Vec::new(),
    })
}

/// Marks the Pareto front and the recommendation, and writes the CSV and the chart.
fn finish(mut sweep: Sweep, out: &Path, file: &str) -> Result<Sweep> {
    let snapshot = sweep.rows.clone();
    for r in &mut sweep.rows {
        r.pareto = !snapshot.iter().any(|o| o.seconds < r.seconds && o.error < r.error);
    }
    sweep.threshold = sweep.tolerance.max(sweep.floor.unwrap_or(0.0));
    sweep.recommended = sweep
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.error <= sweep.threshold)
        .min_by(|a, b| a.1.seconds.total_cmp(&b.1.seconds))
        .map(|(i, _)| i);
    let mut header = String::from("setting,value,seconds,error,reference,pareto");
    for (name, _) in sweep.rows.first().map_or(&[][..], |r| &r.detail[..]) {
        let _ = write!(header, ",{name}");
    }
    let mut csv = header + "\n";
    for r in &sweep.rows {
        let _ = write!(
            csv,
            "\"{}\",{:.6e},{:.4},{:.6e},{},{}",
            r.setting, r.value, r.seconds, r.error, r.reference, r.pareto
        );
        for (_, v) in &r.detail {
            let _ = write!(csv, ",{v:.6e}");
        }
        csv.push('\n');
    }
    if let Some(f) = sweep.floor {
        let _ = writeln!(csv, "# noise floor (two other fluctuation seeds): {f:.6e}");
    }
    let csv_path = out.join(format!("{file}.csv"));
    write_atomically(&csv_path, csv.as_bytes())?;
    let floor_value = 1e-6;
    let point = |r: &Row, e: f64| (r.seconds, e.max(floor_value));
    let mut front: Vec<(f64, f64)> = sweep
        .rows
        .iter()
        .filter(|r| r.pareto && !r.reference)
        .map(|r| point(r, r.error))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (t_lo, t_hi) = sweep.rows.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(r.seconds), hi.max(r.seconds))
    });
    let mut series = vec![
        Series::new(
            "settings",
            sweep
                .rows
                .iter()
                .filter(|r| !r.reference)
                .map(|r| point(r, r.error))
                .collect(),
            Style::Points,
            0,
        ),
        Series::new("Pareto front", front, Style::Line, 3),
        Series::new(
            format!("tolerance {}", sweep.tolerance),
            vec![(t_lo, sweep.tolerance), (t_hi, sweep.tolerance)],
            Style::Line,
            1,
        ),
    ];
    if let Some(f) = sweep.floor {
        series.push(Series::new(
            "noise floor: two other fluctuation seeds",
            vec![(t_lo, f.max(floor_value)), (t_hi, f.max(floor_value))],
            Style::Line,
            2,
        ));
    }
    let impact: Vec<(f64, f64)> = sweep
        .rows
        .iter()
        .filter_map(|r| {
            r.detail
                .iter()
                .find(|(n, _)| n == "impact_error")
                .map(|(_, e)| point(r, *e))
        })
        .collect();
    if !impact.is_empty() {
        series.push(Series::new(
            "head-on impact against the closed form (relative)",
            impact,
            Style::Points,
            4,
        ));
    }
    let png = out.join(format!("{file}.png"));
    charts::draw(
        &png,
        &[Panel {
            title: format!("{}: error against wall time", sweep.parameter),
            x_label: "wall time of the run (s)".into(),
            y_label: sweep.error_label.clone(),
            series,
            log_x: true,
            log_y: true,
        }],
        1,
        (900, 600),
    )?;
    sweep.files = vec![csv_path, png];
    Ok(sweep)
}
