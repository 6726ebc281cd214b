//! `sheetflow chart speed-accuracy`: cost against error for each choice that trades one for
//! the other, each measured on this machine in one run of the command, on a coupled case
//! (default cases/quick.toml). Every sweep runs the case at each setting and compares the
//! classes' centroid rise at the end with the sweep's reference (its most accurate setting):
//! the error is the largest difference over the classes, in d_m, the cost a run's wall time.
//! The sweeps:
//!
//! - `dt`: the DEM time step as a fraction of the engine's stable step (at a fixed exchange
//!   interval); besides the bed error, the head-on impact of two small grains against the
//!   linear spring–dashpot closed forms (peak overlap, and restitution and contact time where
//!   the damping lets them part), or for a nonlinear law against its own impact at the
//!   sweep's smallest step.
//! - `stiffness`: the grains' and walls' Young's modulus E (the paper's tuning constant)
//!   scaled from ¼ to 4 times the case's, each at its own largest allowed step; reference the
//!   stiffest. Softer springs allow larger steps but let grains overlap more (reported).
//! - `exchange`: the exchange interval, 1 … 100 DEM steps; reference 1 step.
//! - `contact`: the paper's Voigt law at the reference load and at each contact's own load
//!   against Hertz–Mindlin, each at its allowed step and a quarter of it; reference
//!   Hertz–Mindlin at the quarter step.
//! - `sleep`: sleeping grains off (the reference) and on below speeds from 1e-4 to 1e-2 m/s,
//!   at the case's `[sleep]` window and depth (or the defaults); each setting reports the
//!   share of grain-steps asleep.
//! - `precision`: the pair kernel's law in double precision (the reference) and in mixed
//!   precision (`numerics.precision = "mixed"`), from the same beds.
//! - `fluid`: the fluid grid and time step, built-in column and OpenFOAM, against the finest
//!   OpenFOAM run (`validate fluid --sweep`; needs OpenFOAM).
//!
//! Every setting of a bed sweep runs as the same members (`--members`, default 3): member k
//! from its own settled bed and fluctuation seed, the case's seeds plus k − 1, as `sheetflow
//! ensemble` numbers them. A setting's error is the difference of its members' mean from the
//! reference's, with the standard error of that difference; the noise floor is the standard
//! error of a difference of two means of as many members with the reference's spread, the
//! smallest error any setting can be told apart from, drawn on the chart. It shrinks as
//! 1/√members, so more members resolve a smaller tolerance. Each sweep writes `NAME.csv` and
//! `NAME.png` (error against wall time, log–log, the Pareto front marked) and recommends the
//! cheapest setting within the tolerance or the noise floor, whichever is larger.
//!
//! The runs of a bed sweep are the tasks of the executor ([`crate::executor`]) that the
//! [`Plan`] names, here one after another or as Slurm job arrays alike: first the members'
//! beds that are not settled yet (`settle_beds`), then the sweep's runs, each member of each
//! setting a case file `SETTING/NN.toml` with its bed in `SETTING/NN/`, run there by
//! `sheetflow run` and gathered from its summary and series, so the errors are the same to
//! the digit whichever ran them. A run that finished before with the same case text is kept.

use crate::case::{Case, FlowSpec, LawName, PrecisionName, StiffnessName};
use crate::charts::{self, Panel, Series, Style};
use crate::ensemble;
use crate::executor::{self, slurm, Backend, Batch, Earlier, Task};
use crate::files::write_atomically;
use crate::pareto;
use crate::progress::Progress;
use crate::run::checkpoint::Checkpoint;
use crate::run::run_dir::{read_summary, CoupledSummary};
use crate::run::schedule;
use crate::run::settled_bed::bed_fingerprint;
use crate::table::Csv;
use anyhow::{bail, Context, Result};
use dem::verification::{head_on_impact, linear_impact};
use serde::{Deserialize, Serialize};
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
    /// The Voigt law at the reference load and at the own load against Hertz–Mindlin.
    Contact,
    /// The fluid grid and time step (built-in and OpenFOAM).
    Fluid,
    /// Sleeping grains: off, and speed thresholds from strict to loose.
    Sleep,
    /// The pair kernel's precision: double against mixed.
    Precision,
}

impl SweepName {
    /// Every sweep, in the order the command runs them.
    pub const ALL: [SweepName; 7] = [
        SweepName::Dt,
        SweepName::Stiffness,
        SweepName::Exchange,
        SweepName::Contact,
        SweepName::Sleep,
        SweepName::Precision,
        SweepName::Fluid,
    ];

    fn file(self) -> &'static str {
        match self {
            SweepName::Dt => "dt",
            SweepName::Stiffness => "stiffness",
            SweepName::Exchange => "exchange_interval",
            SweepName::Contact => "contact_law",
            SweepName::Fluid => "fluid_grid",
            SweepName::Sleep => "sleep",
            SweepName::Precision => "precision",
        }
    }
}

/// One setting's cost and error.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// The setting, in words.
    pub setting: String,
    /// The swept value (its unit is the sweep's).
    pub value: f64,
    /// Wall time of the run, s.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub seconds: f64,
    /// The error against the reference: for a bed sweep the difference of the members'
    /// mean centroid rise from the reference's, in d_m; for the fluid sweep, in U_max.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub error: f64,
    /// The runs the point rests on: the members of a bed sweep's setting (each from its own
    /// bed and fluctuation seed, as `sheetflow ensemble` numbers them), 1 for the fluid sweep.
    pub members: usize,
    /// The standard error of the error's difference of means, in its unit, where both this
    /// setting and the reference have two members or more (none for the reference itself).
    pub standard_error: Option<f64>,
    /// Further measured quantities, named.
    #[serde(deserialize_with = "crate::files::nan::named")]
    pub detail: Vec<(String, f64)>,
    /// Whether this is the sweep's reference.
    pub reference: bool,
    /// On the Pareto front (no other setting both cheaper and more accurate).
    pub pareto: bool,
}

/// One sweep's result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sweep {
    /// Which.
    pub name: String,
    /// What the swept value is, with its unit.
    pub parameter: String,
    /// What the error measures.
    pub error_label: String,
    /// The tolerance of the recommendation, in the error's unit.
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub tolerance: f64,
    /// The settings.
    pub rows: Vec<Row>,
    /// The noise floor, where the reference has two members or more: the standard error of
    /// the difference of two means of as many members as the reference's, with its spread
    /// ([`difference_standard_error`]). It shrinks as 1/√members.
    pub floor: Option<f64>,
    /// What the recommendation allows: the tolerance or the noise floor, whichever is larger
    /// (a setting within the floor cannot be told apart from the reference).
    #[serde(deserialize_with = "crate::files::nan::figure")]
    pub threshold: f64,
    /// The index of the recommended row: the cheapest within the threshold.
    pub recommended: Option<usize>,
    /// The CSV and PNG written.
    pub files: Vec<PathBuf>,
}

/// What `chart speed-accuracy` writes to speed_accuracy.json ([`SpeedAccuracy::write`],
/// read back by [`SpeedAccuracy::read`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpeedAccuracy {
    /// The case swept.
    pub case: String,
    /// Its sweeps.
    pub sweeps: Vec<Sweep>,
}

impl SpeedAccuracy {
    /// The file's name in the chart's folder.
    pub const FILE: &str = "speed_accuracy.json";

    /// Writes the sweeps into the folder `out`, atomically.
    pub fn write(&self, out: &Path) -> Result<()> {
        write_atomically(&out.join(Self::FILE), &serde_json::to_vec_pretty(self)?)
    }

    /// The sweeps in the folder `out`, or none where there are none.
    pub fn read(out: &Path) -> Result<Option<SpeedAccuracy>> {
        crate::files::read_json(&out.join(Self::FILE), "run `sheetflow chart speed-accuracy CASE` again")
    }
}

/// What one run of the case gives a sweep.
struct Outcome {
    seconds: f64,
    rises: Vec<f64>,
    /// Per class, the mean transport rate over the run's series rows, m²/s.
    transport: Vec<f64>,
    /// The mean share of grains asleep over the run's series rows (0 without `[sleep]`).
    asleep: f64,
    summary: CoupledSummary,
}

/// What the members of one setting give a sweep: each member's run.
struct Members {
    runs: Vec<Outcome>,
}

impl Members {
    /// The wall time of one run, the mean over the members, s.
    fn seconds(&self) -> f64 {
        self.runs.iter().map(|o| o.seconds).sum::<f64>() / self.runs.len() as f64
    }

    /// Each member's centroid rise per class, m.
    fn rises(&self) -> Vec<Vec<f64>> {
        self.runs.iter().map(|o| o.rises.clone()).collect()
    }

    /// Per class, the members' mean transport rate, m²/s.
    fn transport(&self) -> Vec<f64> {
        mean_over_members(&self.runs.iter().map(|o| o.transport.clone()).collect::<Vec<_>>())
    }

    /// The members' mean share of grains asleep.
    fn asleep(&self) -> f64 {
        self.runs.iter().map(|o| o.asleep).sum::<f64>() / self.runs.len() as f64
    }

    /// The largest overlap at the end over the smaller diameter, the largest over the members.
    fn max_overlap(&self) -> f64 {
        self.runs
            .iter()
            .map(|o| o.summary.max_overlap_fraction)
            .fold(0.0, f64::max)
    }
}

/// Runs settings of one case, each as the same members, from one settled bed per member.
struct Runner<'a> {
    case: &'a Case,
    flow: &'a FlowSpec,
    progress: &'a Progress,
    /// The settled bed each member starts from, member 1 first.
    beds: Vec<Checkpoint>,
    /// Who runs the runs.
    executor: Backend,
    /// Threads of each run.
    threads: usize,
}

impl<'a> Runner<'a> {
    /// Settles (or reuses) the beds of `bed_case`'s `members` members in `out`/beds for all
    /// settings of a sweep.
    fn new(case: &'a Case, bed_case: &Case, out: &Path, plan: &Plan, progress: &'a Progress) -> Result<Self> {
        let flow = case
            .flow
            .as_ref()
            .context("the speed-accuracy sweeps need a coupled case ([[classes]] and [flow])")?;
        if case.classes.is_empty() {
            bail!("the speed-accuracy sweeps need a coupled case with [[classes]]");
        }
        std::fs::create_dir_all(out.join("beds"))?;
        settle_beds(bed_case, out, plan, progress)?;
        let beds = (1..=plan.members)
            .map(|number| Checkpoint::load(&out.join("beds").join(format!("{number:02}.json"))))
            .collect::<Result<_>>()?;
        Ok(Runner {
            case,
            flow,
            progress,
            beds,
            executor: plan.executor.clone(),
            threads: plan.threads,
        })
    }

    /// Member `number` of the setting `case` as it runs: the member's seeds, one checkpoint
    /// at the end and no snapshots; and its case text, whose first line says which setting
    /// and member it is.
    fn member(&self, case: &Case, number: usize, note: &str) -> Result<(Case, String)> {
        let mut c = ensemble::with_member_seeds(case, number);
        c.coupling.output_interval = None;
        c.coupling.series_interval = None;
        c.coupling.checkpoint_interval = None;
        let config = c.engine_config()?;
        let schedule = schedule::schedule(&c, self.flow, config.dt)?;
        c.coupling.checkpoint_interval = Some(schedule.exchanges as f64 * schedule.interval);
        let text = format!(
            "# speed-accuracy sweep of {}: {note}, member {number}\n{}",
            self.case.name(),
            toml::to_string(&c).context("cannot write the setting's case file")?
        );
        Ok((c, text))
    }

    /// Puts member `number`'s settled bed into the run folder `dir` as bed.json, under the
    /// fingerprint of the member's case `c`, so that its run starts from it.
    fn place_bed(&self, c: &Case, number: usize, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir)?;
        let config = c.engine_config()?;
        let names = c.classes.iter().map(|k| k.name.clone()).collect();
        let bed = &self.beds[number - 1];
        Checkpoint::new(c.name(), &bed_fingerprint(c, &config), names, &bed.snapshot()).save(&dir.join("bed.json"))?;
        Ok(())
    }

    /// Runs every member of every setting as the executor's tasks in the sweep's folder
    /// `out`: setting S's member NN is the case file `S/NN.toml` run into `S/NN/`, logs in
    /// `slurm/logs/`. A run that finished before with the same case text is kept, so the
    /// same command after a failure runs only what did not finish.
    fn run_settings(&self, settings: &[Setting], out: &Path) -> Result<Vec<Members>> {
        let mut batch = Batch::new(
            out,
            "slurm/logs",
            &format!("sheetflow-sweep-{}", self.case.name()),
            Earlier::Refuse,
        )?;
        let folder = batch.folder.clone();
        let (mut cases, mut dirs) = (Vec::new(), Vec::new());
        let mut waiting = Vec::new();
        for s in settings {
            for number in 1..=self.beds.len() {
                let run = format!("{}/{number:02}", s.folder);
                let (c, text) = self.member(&s.case, number, &s.label)?;
                if self.prepare_run(&c, &text, number, &folder, &run)? {
                    waiting.push(batch.tasks.len() + 1);
                }
                cases.push(c);
                dirs.push(run.clone());
                batch.push(Task {
                    name: run.clone(),
                    args: slurm::run_task(&format!("{run}.toml"), &run, self.threads),
                    result: format!("{run}/summary.json"),
                });
            }
        }
        executor::run_all(&batch, &self.executor, &waiting, self.progress)?;
        settings
            .iter()
            .enumerate()
            .map(|(i, _)| {
                let runs = (0..self.beds.len())
                    .map(|m| {
                        let k = i * self.beds.len() + m;
                        let dir = folder.join(&dirs[k]);
                        let summary =
                            read_summary(&dir)?.with_context(|| format!("{} holds no summary.json", dir.display()))?;
                        outcome(&cases[k], &dir, summary)
                    })
                    .collect::<Result<_>>()?;
                Ok(Members { runs })
            })
            .collect()
    }

    /// Makes the run folder `run` of `folder` ready for member `number`'s case `c` (text
    /// `text`) and says whether it must run: a run that finished with the same text is kept;
    /// one of another setting, or not finished, starts afresh from the member's bed.
    fn prepare_run(&self, c: &Case, text: &str, number: usize, folder: &Path, run: &str) -> Result<bool> {
        let file = folder.join(format!("{run}.toml"));
        let run_dir = folder.join(run);
        let same = std::fs::read_to_string(&file).is_ok_and(|old| old == text);
        if same && run_dir.join("summary.json").exists() {
            return Ok(false);
        }
        if run_dir.exists() {
            std::fs::remove_dir_all(&run_dir).with_context(|| format!("cannot clear {}", run_dir.display()))?;
        }
        self.place_bed(c, number, &run_dir)?;
        write_atomically(&file, text.as_bytes())?;
        Ok(true)
    }

    /// What every bed sweep reports of a setting besides its error: the largest overlap at
    /// the end (over the smaller diameter), the change of the members' mean transport rate
    /// against `reference`'s, the largest over the classes relative to the reference's
    /// largest, and, in a sweep with sleeping grains (`sleeping`), the share asleep.
    fn details(&self, o: &Members, reference: &Members, sleeping: bool) -> Vec<(String, f64)> {
        let mut details = vec![
            ("max_overlap_fraction".into(), o.max_overlap()),
            (
                "transport_error".into(),
                transport_change(&o.transport(), &reference.transport()),
            ),
        ];
        if sleeping {
            details.push(("asleep_fraction".into(), o.asleep()));
        }
        details
    }
}

/// Settles the beds of `bed_case`'s members that `out`/beds lacks (or holds for other
/// parameters) as the executor's tasks: member NN's case `beds/NN.toml`, settled by
/// `sheetflow run beds/NN.toml --out beds/NN --settle-only` into `beds/NN/bed.json` (log
/// `beds/NN.log`), then moved to `beds/NN.json`, where the sweep reads every bed. On a
/// cluster the login node thus settles none.
fn settle_beds(bed_case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<()> {
    let mut batch = Batch::new(
        out,
        "beds",
        &format!("sheetflow-beds-{}", bed_case.name()),
        Earlier::Refuse,
    )?;
    let mut waiting = Vec::new();
    for number in 1..=plan.members {
        let member = ensemble::with_member_seeds(bed_case, number);
        let print = bed_fingerprint(&member, &member.engine_config()?);
        let name = format!("beds/{number:02}");
        let settled =
            Checkpoint::load(&batch.folder.join(format!("{name}.json"))).is_ok_and(|c| c.fingerprint == print);
        if !settled {
            let text = toml::to_string(&member).context("cannot write a member's bed case")?;
            write_atomically(&batch.folder.join(format!("{name}.toml")), text.as_bytes())?;
            waiting.push(number);
        }
        let mut args = slurm::run_task(&format!("{name}.toml"), &name, plan.threads);
        args.retain(|a| a != "--continue");
        args.push("--settle-only".into());
        batch.push(Task {
            name: format!("bed of member {number}"),
            args,
            result: format!("{name}/bed.json"),
        });
    }
    executor::run_all(&batch, &plan.executor, &waiting, progress)?;
    for k in waiting {
        let to = batch.folder.join(format!("beds/{k:02}.json"));
        std::fs::rename(batch.result(k), &to)
            .with_context(|| format!("cannot move the settled bed to {}", to.display()))?;
    }
    Ok(())
}

/// What the member run `c` in `dir` gives a sweep, from its summary `s` and its series:
/// the wall time of its stages (DEM, fluid, exchange, output), the classes' rise, their
/// mean transport rate and the share asleep.
fn outcome(c: &Case, dir: &Path, s: CoupledSummary) -> Result<Outcome> {
    let st = &s.stage_seconds;
    let series = dir.join("series.csv");
    Ok(Outcome {
        seconds: st.dem + st.fluid + st.exchange + st.output,
        rises: s.classes.iter().map(|(_, _, rise)| *rise).collect(),
        transport: mean_transport(&series, c)?,
        asleep: match c.sleep {
            None => 0.0,
            Some(_) => series_means(&series, &["asleep_fraction".to_string()])?[0],
        },
        summary: s,
    })
}

/// Per class, the mean over the members of `values` (a row per member, a value per class).
fn mean_over_members(values: &[Vec<f64>]) -> Vec<f64> {
    let n = values.len().max(1) as f64;
    let classes = values.first().map_or(0, Vec::len);
    (0..classes)
        .map(|k| values.iter().map(|v| v[k]).sum::<f64>() / n)
        .collect()
}

/// A sweep's error of a setting whose members' classes rose by `rises` (a row per member,
/// m) against the reference's members `reference`: the largest |Δ mean rise| over the
/// classes, in units of `d_m` (m).
fn rise_error(rises: &[Vec<f64>], reference: &[Vec<f64>], d_m: f64) -> f64 {
    mean_over_members(rises)
        .iter()
        .zip(mean_over_members(reference))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / d_m
}

/// The standard error of [`rise_error`]'s difference of means, in `d_m`: over the classes,
/// the largest √(s_a²/n_a + s_b²/n_b) with s² each side's sample variance of the members'
/// rises. None with fewer than two members on a side (no spread to measure). Against
/// itself (`a` = `b`) it is the sweep's noise floor: the standard error of the difference
/// of two means of as many members with the reference's spread, √2 times the standard
/// error of the reference's mean, which shrinks as 1/√n.
fn difference_standard_error(a: &[Vec<f64>], b: &[Vec<f64>], d_m: f64) -> Option<f64> {
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let variance_of_mean = |rows: &[Vec<f64>], k: usize| {
        let n = rows.len() as f64;
        let mean = rows.iter().map(|r| r[k]).sum::<f64>() / n;
        rows.iter().map(|r| (r[k] - mean).powi(2)).sum::<f64>() / (n - 1.0) / n
    };
    let classes = a.first().map_or(0, Vec::len);
    let worst = (0..classes)
        .map(|k| (variance_of_mean(a, k) + variance_of_mean(b, k)).sqrt())
        .fold(0.0, f64::max);
    Some(worst / d_m)
}

/// The change of the classes' transport rates `rates` against the reference's `reference`
/// (m²/s): the largest |Δq| over the classes over the reference's largest |q|.
fn transport_change(rates: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().map(|q| q.abs()).fold(0.0, f64::max);
    let change = rates
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    change / scale.max(f64::MIN_POSITIVE)
}

/// Per class, the mean of series.csv's transport column `transport_<class>_m2_s` over its
/// rows, m²/s ([`column_means`]).
fn mean_transport(series: &Path, case: &Case) -> Result<Vec<f64>> {
    let names: Vec<String> = case
        .classes
        .iter()
        .map(|c| format!("transport_{}_m2_s", c.name))
        .collect();
    series_means(series, &names)
}

/// The means of the columns `names` of the series file `series` ([`column_means`]).
fn series_means(series: &Path, names: &[String]) -> Result<Vec<f64>> {
    let text = std::fs::read_to_string(series).with_context(|| format!("cannot read {}", series.display()))?;
    column_means(&text, names).with_context(|| format!("in {}", series.display()))
}

/// The mean over the rows of a CSV `text` of each column named in `names`; an error names a
/// missing column or a row without a number.
fn column_means(text: &str, names: &[String]) -> Result<Vec<f64>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let columns: Vec<usize> = names
        .iter()
        .map(|name| {
            header
                .iter()
                .position(|h| h == name)
                .with_context(|| format!("no column {name}"))
        })
        .collect::<Result<_>>()?;
    let (mut sum, mut rows) = (vec![0.0; columns.len()], 0usize);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        for (s, &k) in sum.iter_mut().zip(&columns) {
            *s += cells
                .get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .with_context(|| format!("a row without a number in column {k}"))?;
        }
        rows += 1;
    }
    Ok(sum.into_iter().map(|s| s / rows.max(1) as f64).collect())
}

/// The largest step at most `allowed` that divides `interval` into whole steps.
fn step_dividing(interval: f64, allowed: f64) -> f64 {
    interval / (interval / allowed).ceil()
}

/// How the bed sweeps judge and run their settings.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The error in d_m the recommendations must stay within (the fluid sweep uses the
    /// case's `[crosscheck]` velocity tolerance, in U_max).
    pub tolerance: f64,
    /// The members every setting runs (at least 1; with 2 or more the sweep has a noise
    /// floor, the standard error of a difference of means, which shrinks as 1/√members).
    pub members: usize,
    /// Who runs the beds and the runs of a bed sweep: this machine, one at a time, or Slurm,
    /// an array of the beds and one of the runs per sweep.
    pub executor: Backend,
    /// Threads of each run.
    pub threads: usize,
}

/// Runs the sweeps `which` of `case` into `out` as `plan` says.
pub fn run(case: &Case, which: &[SweepName], out: &Path, plan: &Plan, progress: &Progress) -> Result<Vec<Sweep>> {
    if plan.members == 0 {
        bail!("a sweep needs at least one member per setting (--members 1 or more)");
    }
    if case.flow.is_none() || case.classes.is_empty() {
        bail!("the speed-accuracy sweeps need a coupled case ([[classes]] and [flow])");
    }
    let mut sweeps = Vec::new();
    for &name in which {
        progress.note(&format!("speed-accuracy sweep: {}", name.file()));
        let dir = out.join(name.file());
        let sweep = match name {
            SweepName::Dt => time_step(case, &dir, plan, progress)?,
            SweepName::Stiffness => stiffness(case, &dir, plan, progress)?,
            SweepName::Exchange => exchange_interval(case, &dir, plan, progress)?,
            SweepName::Contact => contact_law(case, &dir, plan, progress)?,
            SweepName::Sleep => sleep(case, &dir, plan, progress)?,
            SweepName::Precision => precision(case, &dir, plan, progress)?,
            SweepName::Fluid => fluid_grid(case, &dir, plan, progress)?,
        };
        sweeps.push(finish(sweep, out, name.file())?);
    }
    let all = SpeedAccuracy {
        case: case.name().to_string(),
        sweeps,
    };
    all.write(out)?;
    Ok(all.sweeps)
}

/// One setting of a bed sweep: the changed case, its label and swept value, what it reports
/// besides the run's own figures, and its folder's name.
struct Setting {
    case: Case,
    label: String,
    value: f64,
    detail: Vec<(String, f64)>,
    folder: String,
}

impl Runner<'_> {
    /// Runs `settings` (the first is the reference), each as every member; returns the rows
    /// and the noise floor ([`difference_standard_error`] of the reference against itself).
    fn sweep(&self, settings: Vec<Setting>, out: &Path) -> Result<(Vec<Row>, Option<f64>)> {
        let members = self.run_settings(&settings, out)?;
        let runs: Vec<(Setting, Members)> = settings.into_iter().zip(members).collect();
        let d_m = self.case.mean_diameter();
        let sleeping = runs.iter().any(|(s, _)| s.case.sleep.is_some());
        let (_, reference) = runs.first().context("no setting to run")?;
        let floor = difference_standard_error(&reference.rises(), &reference.rises(), d_m);
        let rows = runs
            .iter()
            .enumerate()
            .map(|(i, (s, o))| Row {
                setting: s.label.clone(),
                value: s.value,
                seconds: o.seconds(),
                error: rise_error(&o.rises(), &reference.rises(), d_m),
                members: o.runs.len(),
                standard_error: if i == 0 {
                    None
                } else {
                    difference_standard_error(&o.rises(), &reference.rises(), d_m)
                },
                detail: [s.detail.clone(), self.details(o, reference, sleeping)].concat(),
                reference: i == 0,
                pareto: false,
            })
            .collect();
        Ok((rows, floor))
    }
}

impl Sweep {
    /// A sweep's result before [`finish`] marks it.
    fn new(
        name: &str,
        parameter: String,
        error_label: String,
        tolerance: f64,
        rows: Vec<Row>,
        floor: Option<f64>,
    ) -> Self {
        Sweep {
            name: name.into(),
            parameter,
            error_label,
            tolerance,
            rows,
            floor,
            threshold: 0.0,
            recommended: None,
            files: Vec::new(),
        }
    }
}

/// The DEM time step at fractions of the stable step, at the case's exchange interval.
fn time_step(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, plan, progress)?;
    let mut base = case.clone();
    base.stability.safety_factor = 1.0;
    let config = case.engine_config()?;
    let probe = dem::World::new(config.clone(), case.particle_classes(), Default::default())?;
    let mode = probe.stability().limiting().clone();
    let limit = mode.dt_limit;
    let interval = schedule::schedule(case, runner.flow, config.dt)?.interval;
    base.coupling.exchange_interval = Some(interval);
    let mut steps: Vec<u64> = [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .map(|f| (interval / (f * limit)).ceil() as u64)
        .collect();
    steps.dedup();
    let impact = ImpactCheck::new(case, &probe, interval / steps[0] as f64)?;
    let settings = steps
        .iter()
        .map(|&m| {
            let mut c = base.clone();
            let dt = interval / m as f64;
            c.time.dt = Some(dt);
            Setting {
                case: c,
                label: format!("Δt = {:.3} stable ({dt:.2e} s)", dt / limit),
                value: dt / limit,
                detail: vec![("dt_s".to_string(), dt), ("impact_error".into(), impact.error_at(dt))],
                folder: format!("dt-{m}"),
            }
        })
        .collect();
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "dt",
        format!("Δt / stable Δt ({} mode, {limit:.3e} s)", mode.label),
        "max |Δ centroid rise| / d_m against the smallest Δt".into(),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// The time-step sweep's impact check: a head-on impact of two grains of the smallest class
/// at 0.1 m/s, held against the linear law's closed form or, for a nonlinear law, against its
/// own impact at the sweep's smallest step.
struct ImpactCheck {
    config: dem::Config,
    classes: Vec<dem::ParticleClass>,
    smallest: u16,
    speed: f64,
    exact: dem::verification::ImpactMeasure,
}

impl ImpactCheck {
    /// The check of `case`, whose stable modes `probe` holds; `finest` is the sweep's
    /// smallest step, s.
    fn new(case: &Case, probe: &dem::World, finest: f64) -> Result<Self> {
        let smallest = case.smallest_class();
        let classes = case.particle_classes();
        let name = &classes[smallest as usize].name;
        let pair_mode = probe
            .stability()
            .modes
            .iter()
            .find(|m| m.label == format!("{name}–{name} normal"))
            .context("no normal mode of the smallest class")?
            .clone();
        let mut check = ImpactCheck {
            config: case.engine_config()?,
            classes,
            smallest,
            speed: 0.1,
            exact: linear_impact(pair_mode.omega, pair_mode.zeta, 0.1),
        };
        if !case.linear_contact() {
            check.exact = check.impact_at(finest);
        }
        Ok(check)
    }

    /// The impact at the step `dt`, s.
    fn impact_at(&self, dt: f64) -> dem::verification::ImpactMeasure {
        let mut config = self.config.clone();
        config.dt = dt;
        head_on_impact(&config, &self.classes, self.smallest, self.speed)
    }

    /// The impact's error at the step `dt`: the largest relative error of its peak overlap,
    /// restitution (over e, at least 1e-3) and contact time against the exact impact.
    fn error_at(&self, dt: f64) -> f64 {
        let (exact, got) = (&self.exact, self.impact_at(dt));
        let mut error = (got.peak_overlap / exact.peak_overlap - 1.0).abs();
        if let (Some(e), Some(tc), Some(ge), Some(gt)) =
            (exact.restitution, exact.contact_time, got.restitution, got.contact_time)
        {
            error = error.max((ge - e).abs() / e.max(1e-3)).max((gt / tc - 1.0).abs());
        }
        error
    }
}

/// The Young's modulus of grains and walls scaled ¼ … 4 times, each at its allowed step.
fn stiffness(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let factors = [4.0, 2.0, 1.0, 0.5, 0.25];
    let interval = case_interval(case)?;
    let scaled = |f: f64| -> Result<Case> {
        let mut c = case.clone();
        c.grains.youngs_modulus *= f;
        c.walls.youngs_modulus *= f;
        at_allowed_step(c, interval, 1.0)
    };
    let runner = Runner::new(case, &scaled(factors[0])?, out, plan, progress)?;
    let settings = factors
        .iter()
        .map(|&f| {
            let c = scaled(f)?;
            let (e, dt) = (c.grains.youngs_modulus, c.time.dt.unwrap_or_default());
            Ok(Setting {
                label: format!("E × {f} ({e:.2e} Pa, Δt {dt:.2e} s)"),
                value: e,
                detail: vec![("youngs_modulus_Pa".into(), e), ("dt_s".into(), dt)],
                folder: format!("stiffness-{f}"),
                case: c,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "stiffness",
        "Young's modulus of grains and walls, Pa".into(),
        format!("max |Δ centroid rise| / d_m against E × {}", factors[0]),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// The exchange interval, 1 … 100 DEM steps (at most T/20).
fn exchange_interval(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, plan, progress)?;
    let dt = case.engine_config()?.dt;
    let max_steps = ((runner.flow.period / 20.0) / dt).floor() as u64;
    let settings = [1, 2, 5, 10, 25, 50, 100]
        .into_iter()
        .filter(|&m| m <= max_steps)
        .map(|m| {
            let mut c = case.clone();
            let interval = m as f64 * dt;
            c.coupling.exchange_interval = Some(interval);
            Setting {
                case: c,
                label: format!("{m} DEM steps per exchange ({interval:.2e} s)"),
                value: m as f64,
                detail: vec![("interval_s".into(), interval)],
                folder: format!("exchange-{m}"),
            }
        })
        .collect();
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "exchange_interval",
        "DEM steps per exchange".into(),
        "max |Δ centroid rise| / d_m against 1 DEM step per exchange".into(),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// The paper's Voigt law with its stiffness at a fixed reference load and at each contact's
/// own load, against Hertz–Mindlin, on the same bed, each at its allowed step and at a
/// quarter of it.
fn contact_law(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let interval = case_interval(case)?;
    let runner = Runner::new(case, case, out, plan, progress)?;
    let laws = [
        (LawName::HertzMindlin, StiffnessName::Paper, "Hertz–Mindlin"),
        (LawName::Voigt, StiffnessName::OwnLoad, "Voigt at the own load"),
        (LawName::Voigt, StiffnessName::Paper, "Voigt at the reference load"),
    ];
    let settings = laws
        .iter()
        .flat_map(|&law| [(law, 0.25, "¼ of its allowed Δt"), (law, 1.0, "its allowed Δt")])
        .enumerate()
        .map(|(i, ((law, stiffness, name), fraction, step))| {
            let mut c = case.clone();
            c.contact.law = law;
            c.contact.stiffness = stiffness;
            if (law, stiffness) != (LawName::Voigt, StiffnessName::Paper) {
                c.contact.reference_load = None;
            }
            let c = at_allowed_step(c, interval, fraction)?;
            let dt = c.time.dt.unwrap_or_default();
            Ok(Setting {
                case: c,
                label: format!("{name}, {step} ({dt:.2e} s)"),
                value: dt,
                detail: vec![("dt_s".into(), dt)],
                folder: format!("contact-{i}"),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "contact_law",
        "contact law and Δt".into(),
        "max |Δ centroid rise| / d_m against Hertz–Mindlin at ¼ of its Δt".into(),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// Sleeping grains off (the reference) and on at speed thresholds from strict to loose, with
/// the case's `[sleep]` window and depth (or their defaults).
fn sleep(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, plan, progress)?;
    let base = case.sleep.clone().unwrap_or_default();
    let mut off = case.clone();
    off.sleep = None;
    let mut settings = vec![Setting {
        case: off,
        label: "sleep off".into(),
        value: 0.0,
        detail: vec![("speed_m_s".into(), 0.0)],
        folder: "sleep-off".into(),
    }];
    for speed in [1e-4, 3e-4, 1e-3, 3e-3, 1e-2] {
        let mut c = case.clone();
        c.sleep = Some(crate::case::SleepSpec { speed, ..base.clone() });
        settings.push(Setting {
            case: c,
            label: format!(
                "sleep below {speed:.0e} m/s ({} s, {} d_m deep)",
                base.window, base.depth
            ),
            value: speed,
            detail: vec![("speed_m_s".into(), speed)],
            folder: format!("sleep-{speed:.0e}"),
        });
    }
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "sleep",
        "sleep speed threshold, m/s (0: off)".into(),
        "max |Δ centroid rise| / d_m against sleep off".into(),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// The pair kernel's law in double precision (the reference) and in mixed precision, from
/// the same beds at the case's step.
fn precision(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let runner = Runner::new(case, case, out, plan, progress)?;
    let settings = [(PrecisionName::Double, "double"), (PrecisionName::Mixed, "mixed")]
        .into_iter()
        .enumerate()
        .map(|(i, (precision, name))| {
            let mut c = case.clone();
            c.numerics.precision = precision;
            Setting {
                case: c,
                label: format!("{name} precision"),
                value: i as f64,
                detail: Vec::new(),
                folder: format!("precision-{name}"),
            }
        })
        .collect();
    let (rows, floor) = runner.sweep(settings, out)?;
    Ok(Sweep::new(
        "precision",
        "pair kernel precision (0 double, 1 mixed)".into(),
        "max |Δ centroid rise| / d_m against double precision".into(),
        plan.tolerance,
        rows,
        floor,
    ))
}

/// The case's exchange interval, s.
fn case_interval(case: &Case) -> Result<f64> {
    let flow = case.flow.as_ref().context("a coupled case")?;
    Ok(schedule::schedule(case, flow, case.engine_config()?.dt)?.interval)
}

/// `c` at `fraction` of the largest step its contacts allow (rounded down to divide
/// `interval`), exchanging every `interval`.
fn at_allowed_step(mut c: Case, interval: f64, fraction: f64) -> Result<Case> {
    c.time.dt = None;
    let allowed = c.engine_config()?.dt;
    c.time.dt = Some(step_dividing(interval, allowed * fraction));
    c.coupling.exchange_interval = Some(interval);
    Ok(c)
}

/// The fluid sweep of `validate fluid --sweep`, as a speed-accuracy sweep.
fn fluid_grid(case: &Case, out: &Path, plan: &Plan, progress: &Progress) -> Result<Sweep> {
    let flow = case.flow.as_ref().context("the fluid sweep needs a [flow]")?;
    let mode = crate::validate::fluid::Mode::Sweep;
    let report = crate::validate::fluid::run(case, flow, mode, out, out, &plan.executor, progress)?;
    let rows = report
        .sweep
        .iter()
        .map(|r| Row {
            setting: format!("{} {} cells, {} steps/period", r.model, r.cells, r.steps_per_period),
            value: r.cells as f64,
            seconds: r.seconds,
            error: r.velocity_error,
            members: 1,
            standard_error: None,
            detail: vec![
                ("steps_per_period".into(), r.steps_per_period as f64),
                ("friction_factor_error".into(), r.friction_factor_error),
            ],
            reference: false,
            pareto: false,
        })
        .collect();
    Ok(Sweep::new(
        "fluid_grid",
        "fluid model, cells and steps per period".into(),
        "max |Δu| / U_max against the finest OpenFOAM run".into(),
        case.crosscheck.velocity_tolerance,
        rows,
        None,
    ))
}

/// Judges `sweep` ([`judge`]), writes its table and chart into `out` as `file`.csv and
/// `file`.png, and returns it with their paths.
fn finish(mut sweep: Sweep, out: &Path, file: &str) -> Result<Sweep> {
    judge(&mut sweep);
    let csv_path = out.join(format!("{file}.csv"));
    sweep_table(&sweep).write(&csv_path)?;
    let png = out.join(format!("{file}.png"));
    draw(&sweep, &png)?;
    sweep.files = vec![csv_path, png];
    Ok(sweep)
}

/// Marks the settings of `sweep` on the Pareto front of wall time against error, sets its
/// threshold (the tolerance or the noise floor, whichever is larger) and recommends the
/// cheapest setting within it.
fn judge(sweep: &mut Sweep) {
    let points: Vec<(f64, f64)> = sweep.rows.iter().map(|r| (r.seconds, r.error)).collect();
    for (r, on) in sweep.rows.iter_mut().zip(pareto::front(&points)) {
        r.pareto = on;
    }
    sweep.threshold = sweep.tolerance.max(sweep.floor.unwrap_or(0.0));
    sweep.recommended = pareto::cheapest_within(&points, sweep.threshold);
}

/// The sweep's table: a row per setting (its value, wall time, error, members and the
/// error's standard error, whether reference and on the front, and its named details), and
/// the noise floor as a comment.
fn sweep_table(sweep: &Sweep) -> Csv {
    let details = sweep.rows.first().map_or(&[][..], |r| &r.detail[..]);
    let mut csv = Csv::new(
        [
            "setting",
            "value",
            "seconds",
            "error",
            "members",
            "standard_error",
            "reference",
            "pareto",
        ]
        .into_iter()
        .map(String::from)
        .chain(details.iter().map(|(name, _)| name.clone())),
    );
    for r in &sweep.rows {
        csv.row(
            [
                r.setting.clone(),
                format!("{:.6e}", r.value),
                format!("{:.4}", r.seconds),
                format!("{:.6e}", r.error),
                r.members.to_string(),
                r.standard_error.map_or(String::new(), |e| format!("{e:.6e}")),
                r.reference.to_string(),
                r.pareto.to_string(),
            ]
            .into_iter()
            .chain(r.detail.iter().map(|(_, v)| format!("{v:.6e}"))),
        );
    }
    if let Some(f) = sweep.floor {
        csv.comment(&format!("noise floor ({}): {f:.6e}", floor_words(sweep)));
    }
    csv
}

/// What the noise floor of `sweep` is, in words, with the members it rests on.
fn floor_words(sweep: &Sweep) -> String {
    let members = sweep.rows.iter().find(|r| r.reference).map_or(0, |r| r.members);
    format!("standard error of the difference of two {members}-member means")
}

/// The sweep's chart at `png`: each setting's error against its wall time (log–log), with
/// its standard error as a bar and the members it rests on in the legend, the Pareto front,
/// the tolerance, the noise floor, and the head-on impact's error where the sweep measured
/// it.
fn draw(sweep: &Sweep, png: &Path) -> Result<()> {
    let settings: Vec<&Row> = sweep.rows.iter().filter(|r| !r.reference).collect();
    let span = sweep.rows.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(r.seconds), hi.max(r.seconds))
    });
    let mut series = setting_series(sweep, &settings, span);
    series.extend(settings.iter().filter_map(|r| {
        let e = r.standard_error?;
        Some(Series::new(
            "",
            vec![chart_point(r, r.error - e), chart_point(r, r.error + e)],
            Style::Thin,
            0,
        ))
    }));
    series.extend(reference_lines(sweep, span));
    charts::draw(
        png,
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
    )
}

/// The smallest error a log chart shows; a smaller one is drawn there.
const CHART_FLOOR: f64 = 1e-6;

/// A row's point on the chart at error `e`: its wall time (s) and the error, at least
/// [`CHART_FLOOR`].
fn chart_point(r: &Row, e: f64) -> (f64, f64) {
    (r.seconds, e.max(CHART_FLOOR))
}

/// The settings' points (labelled, as the mean of their members), the Pareto front through
/// them and the tolerance across the wall-time span `(t_lo, t_hi)` (s).
fn setting_series(sweep: &Sweep, settings: &[&Row], (t_lo, t_hi): (f64, f64)) -> Vec<Series> {
    let mut front: Vec<(f64, f64)> = settings
        .iter()
        .filter(|r| r.pareto)
        .map(|r| chart_point(r, r.error))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let name = match settings.iter().map(|r| r.members).max().unwrap_or(1) {
        1 => "settings (one run each)".to_string(),
        n => format!("settings (mean of {n} members each, bar ± its standard error)"),
    };
    vec![
        Series::new(
            name,
            settings.iter().map(|r| chart_point(r, r.error)).collect(),
            Style::Points,
            0,
        )
        .labelled(settings.iter().map(|r| r.setting.clone()).collect()),
        Series::new("Pareto front", front, Style::Line, 3),
        Series::new(
            format!("tolerance {}", sweep.tolerance),
            vec![(t_lo, sweep.tolerance), (t_hi, sweep.tolerance)],
            Style::Line,
            1,
        ),
    ]
}

/// The noise floor across the wall-time span `(t_lo, t_hi)` (s), where the sweep has one, and
/// the time-step sweep's head-on impact errors, where it has them.
fn reference_lines(sweep: &Sweep, (t_lo, t_hi): (f64, f64)) -> Vec<Series> {
    let mut series = Vec::new();
    if let Some(f) = sweep.floor {
        series.push(Series::new(
            format!("noise floor: {}", floor_words(sweep)),
            vec![(t_lo, f.max(CHART_FLOOR)), (t_hi, f.max(CHART_FLOOR))],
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
                .map(|(_, e)| chart_point(r, *e))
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
    series
}

#[cfg(test)]
mod tests {
    //! The sweep's measures on constructed numbers: the error is the largest class's change
    //! of the members' mean over d_m, its standard error and the noise floor are those of a
    //! difference of means, the transport change is relative to the reference's largest
    //! rate, the column means of a small series, and the judgement that marks the front and
    //! recommends the cheapest setting within the larger of the tolerance and the noise
    //! floor. Exact arithmetic on short decimals: tolerances of a few ulps.

    use super::*;

    #[test]
    fn the_error_is_the_largest_class_change_in_mean_diameters() {
        let e = rise_error(&[vec![0.011, -0.002, 0.004]], &[vec![0.010, 0.001, 0.004]], 0.01);
        assert!((e - 0.3).abs() < 1e-12, "{e}");
        // Two members a side: the means are 0.012 and 0.010 in the first class.
        let e = rise_error(
            &[vec![0.011, 0.0], vec![0.013, 0.0]],
            &[vec![0.009, 0.0], vec![0.011, 0.0]],
            0.01,
        );
        assert!((e - 0.2).abs() < 1e-12, "{e}");
        let t = transport_change(&[1.0e-5, 3.0e-5], &[2.0e-5, 4.0e-5]);
        assert!((t - 0.25).abs() < 1e-12, "{t}");
        assert_eq!(transport_change(&[0.0], &[0.0]), 0.0, "no transport, no change");
    }

    /// Members 1, 2, 3 and 2, 4, 6 (in units of d_m) have sample variances 1 and 4, so the
    /// standard error of the difference of their means is √(1/3 + 4/3); the floor of the
    /// first against itself is √(2/3), and quadrupling the members (same spread) halves it.
    #[test]
    fn the_standard_error_is_that_of_a_difference_of_means_and_shrinks_with_members() {
        let d_m = 0.01;
        let rows = |values: &[f64]| values.iter().map(|v| vec![v * d_m, 0.0]).collect::<Vec<_>>();
        let a = rows(&[1.0, 2.0, 3.0]);
        let b = rows(&[2.0, 4.0, 6.0]);
        let e = difference_standard_error(&a, &b, d_m).unwrap();
        assert!((e - (5.0f64 / 3.0).sqrt()).abs() < 1e-12, "{e}");
        let floor = difference_standard_error(&a, &a, d_m).unwrap();
        assert!((floor - (2.0f64 / 3.0).sqrt()).abs() < 1e-12, "{floor}");
        // 12 members with the same mean and sample variance as 1, 2, 3: ten at 2 and two at
        // 2 ± k, s² = 2k²/11 = 1 for k = √(11/2).
        let k = (11.0f64 / 2.0).sqrt();
        let many: Vec<f64> = [2.0 - k, 2.0 + k].into_iter().chain([2.0; 10]).collect();
        let more = difference_standard_error(&rows(&many), &rows(&many), d_m).unwrap();
        assert!((more - floor / 2.0).abs() < 1e-12, "{more} against {floor}");
        assert_eq!(
            difference_standard_error(&a[..1], &b, d_m),
            None,
            "one member has no spread"
        );
    }

    #[test]
    fn column_means_average_the_named_columns_and_name_a_missing_one() {
        let text = "time_s,transport_small_m2_s,transport_large_m2_s\n0.1,1.0,4.0\n0.2,3.0,8.0\n";
        let names = ["transport_large_m2_s".to_string(), "transport_small_m2_s".to_string()];
        assert_eq!(column_means(text, &names).unwrap(), vec![6.0, 2.0]);
        let e = column_means(text, &["transport_middle_m2_s".to_string()]).unwrap_err();
        assert!(e.to_string().contains("no column transport_middle_m2_s"), "{e}");
        let e = column_means("a\n0.1\nx\n", &["a".to_string()]).unwrap_err();
        assert!(e.to_string().contains("a row without a number"), "{e}");
    }

    fn row(setting: &str, seconds: f64, error: f64) -> Row {
        Row {
            setting: setting.into(),
            value: seconds,
            seconds,
            error,
            members: 3,
            standard_error: (error != 0.0).then_some(0.002),
            detail: vec![("max_overlap_fraction".into(), 0.01)],
            reference: error == 0.0,
            pareto: false,
        }
    }

    /// Four settings and a reference: the noise floor 0.05 is above the tolerance 0.01, so
    /// the cheapest within 0.05 is recommended, not the cheapest within 0.01; the table has a
    /// row per setting, its detail column, and the floor as a comment.
    #[test]
    fn the_judgement_recommends_the_cheapest_within_the_floor_and_the_table_says_so() {
        let mut sweep = Sweep {
            name: "dt".into(),
            parameter: "Δt".into(),
            error_label: "error (d_m)".into(),
            tolerance: 0.01,
            rows: vec![
                row("Δt/stable 1.0", 1.0, 0.2),
                row("Δt/stable 0.5", 2.0, 0.04),
                row("Δt/stable 0.3", 3.0, 0.008),
                row("Δt/stable 0.2", 4.0, 0.009),
                row("Δt/stable 0.1", 8.0, 0.0),
            ],
            floor: Some(0.05),
            threshold: f64::NAN,
            recommended: None,
            files: Vec::new(),
        };
        judge(&mut sweep);
        assert_eq!(sweep.threshold, 0.05);
        assert_eq!(sweep.recommended, Some(1));
        let front: Vec<bool> = sweep.rows.iter().map(|r| r.pareto).collect();
        assert_eq!(front, vec![true, true, true, false, true]);
        let table = sweep_table(&sweep);
        let lines: Vec<&str> = table.text().lines().collect();
        assert_eq!(
            lines[0],
            "setting,value,seconds,error,members,standard_error,reference,pareto,max_overlap_fraction"
        );
        assert_eq!(
            lines[2],
            "Δt/stable 0.5,2.000000e0,2.0000,4.000000e-2,3,2.000000e-3,false,true,1.000000e-2"
        );
        assert_eq!(
            lines[5],
            "Δt/stable 0.1,8.000000e0,8.0000,0.000000e0,3,,true,true,1.000000e-2"
        );
        assert_eq!(lines.len(), 1 + 5 + 1);
        assert_eq!(
            lines[6],
            "# noise floor (standard error of the difference of two 3-member means): 5.000000e-2"
        );
    }
}
