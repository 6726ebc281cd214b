//! `sheetflow validate`: the verification suites (the engine's, the coupling's) and the
//! built-in column against OpenFOAM, each failing when a check does.

use super::executor::ExecutorArgs;
use anyhow::Result;
use clap::Subcommand;
use sheetflow::case::{Case, PrecisionName};
use sheetflow::executor::Backend;
use sheetflow::progress::Progress;
use sheetflow::validate::fluid::{self, Mode};
use sheetflow::{validate, with_threads};
use std::path::PathBuf;
use std::process::ExitCode;

/// What `sheetflow validate` verifies.
#[derive(Subcommand)]
pub enum Validate {
    /// The DEM engine's verification suite.
    Dem {
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// The pair kernel's precision to verify (numerics.precision): the walls, the
        /// integration and the fluid forces are double in both.
        #[arg(long, value_enum, default_value_t = PrecisionName::Double)]
        precision: PrecisionName,
        /// Instead of the suite, the LAMMPS engine against the built-in engine on deterministic
        /// scenes (LAMMPS installed by scripts/install-lammps.sh).
        #[arg(long, value_enum)]
        against: Option<Peer>,
        /// With --against lammps: the coupled case run as an ensemble under each engine.
        #[arg(long, default_value = "cases/quick.toml")]
        case: PathBuf,
        /// With --against lammps: the members of each engine's ensemble (0: the
        /// deterministic scenes only).
        #[arg(long, default_value_t = 4)]
        members: usize,
        /// Folder for the report (report.json, report.md; default: output/validate-dem, or
        /// output/validate-dem-mixed with --precision mixed, or output/validate-dem-lammps).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The two-way column through a bed on the standard CFD–DEM cases: Ergun's packed bed
    /// and a grain settling through the column.
    Coupling {
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Folder for the report (report.json, report.md; default: output/validate-coupling).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The built-in fluid column against OpenFOAM on the case's [flow] (same cells, closure,
    /// forcing and start): profiles, k and bed shear of the last period. Exits non-zero when a
    /// difference exceeds the case's [crosscheck] tolerances.
    Fluid(FluidArgs),
}

/// Another DEM engine `validate dem` compares the built-in engine with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Peer {
    /// LAMMPS's GRANULAR package, through the engine's bridge (`engine.kind = "lammps"`).
    Lammps,
}

/// The arguments of `sheetflow validate fluid`.
#[derive(clap::Args)]
pub struct FluidArgs {
    /// The case file with a [flow] section (e.g. cases/column.toml).
    case: PathBuf,
    /// The same flow without turbulence model; both models also against Stokes' solution.
    #[arg(long, conflicts_with_all = ["steady", "sweep"])]
    laminar: bool,
    /// The steady half channel at crosscheck.bulk_velocity, against boundaryFoam.
    #[arg(long, conflicts_with = "sweep")]
    steady: bool,
    /// Both models over grids and time steps: error against the finest OpenFOAM run
    /// against wall time.
    #[arg(long)]
    sweep: bool,
    /// The flow over a bed held in place (a fixed drag sink in its cells, fluid fraction
    /// 1): the two-way terms OpenFOAM has, built-in against pimpleFoam.
    #[arg(long, conflicts_with_all = ["laminar", "steady", "sweep"])]
    two_way: bool,
    /// Folder for the report (default: output/validate-fluid-<case>[-mode]).
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --sweep: run only the setting CELLSxSTEPS into the report's folder (the task a
    /// Slurm array of the sweep runs).
    #[arg(long, requires = "sweep", hide = true)]
    setting: Option<String>,
    /// With --sweep: here (default), or each setting a task of one Slurm job array.
    #[command(flatten)]
    executor: ExecutorArgs,
}

/// Runs what `what` names.
pub fn execute(what: Validate, progress: &Progress) -> Result<ExitCode> {
    match what {
        Validate::Dem {
            against: Some(Peer::Lammps),
            out,
            case,
            members,
            ..
        } => {
            let out = out.unwrap_or_else(|| PathBuf::from("output/validate-dem-lammps"));
            let scenes = out.join("scenes");
            let (mut checks, mut note) = validate::lammps::deterministic(&scenes)?;
            if members > 0 {
                let (rows, section) =
                    validate::lammps_ensemble::compare(&case, &out.join("ensembles"), members, 2, progress)?;
                checks.extend(rows);
                note.push_str(&section);
                note.push_str(
                    "
The two ensembles side by side: ensembles/ensemble-comparison.png (and .csv).
",
                );
            }
            let code = suite("dem-lammps", || checks, Some(1), Some(out.clone()))?;
            print!("{note}");
            let report = out.join("report.md");
            let text = std::fs::read_to_string(&report)?;
            sheetflow::files::write_atomically(&report, format!("{text}{note}").as_bytes())?;
            Ok(code)
        }
        Validate::Dem {
            threads,
            precision,
            out,
            against: None,
            ..
        } => {
            let (name, precision) = match precision {
                PrecisionName::Double => ("dem", dem::Precision::Double),
                PrecisionName::Mixed => ("dem-mixed", dem::Precision::Mixed),
            };
            suite(name, || dem::verification::all(precision), threads, out)
        }
        Validate::Coupling { threads, out } => suite("coupling", coupling::verification::all, threads, out),
        Validate::Fluid(args) => fluid(args, progress),
    }
}

/// `sheetflow validate NAME`: runs the verification suite `checks` on `threads`, prints its
/// table and writes its report into `out` (default `output/validate-NAME`); fails when a
/// check does.
fn suite(
    name: &str,
    checks: impl FnOnce() -> Vec<dem::verification::Check> + Send,
    threads: Option<usize>,
    out: Option<PathBuf>,
) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    let checks = with_threads(threads, checks)?;
    let table = validate::report::table(&checks);
    let out = out.unwrap_or_else(|| PathBuf::from(format!("output/validate-{name}")));
    validate::report::write_report(&out, name, &checks, &table, started.elapsed().as_secs_f64())?;
    eprintln!("report written to {}", out.join("report.json").display());
    print!("{table}");
    Ok(passed(checks.iter().all(|c| c.passed())))
}

/// The built-in column against OpenFOAM in the mode the flags pick.
fn fluid(args: FluidArgs, progress: &Progress) -> Result<ExitCode> {
    let case = Case::load(&args.case)?;
    let Some(flow) = &case.flow else {
        anyhow::bail!(
            "{} has no [flow] section: validate fluid needs the column to compare (see cases/column.toml)",
            args.case.display()
        );
    };
    let mode = match (args.laminar, args.steady, args.sweep, args.two_way) {
        (true, ..) => Mode::Laminar,
        (_, true, ..) => Mode::Steady,
        (_, _, true, _) => Mode::Sweep,
        (.., true) => Mode::TwoWay,
        _ => Mode::Oscillatory,
    };
    let out = args.out.unwrap_or_else(|| fluid::default_out(&case, mode));
    if let Some(setting) = &args.setting {
        let parsed = setting
            .split_once('x')
            .and_then(|(c, s)| Some((c.parse().ok()?, s.parse().ok()?)));
        let Some((cells, steps)) = parsed else {
            anyhow::bail!("--setting {setting} is not CELLSxSTEPS (e.g. 40x400)");
        };
        fluid::run_sweep_setting(&case, flow, cells, steps, &out, progress)?;
        return Ok(ExitCode::SUCCESS);
    }
    let (executor, _) = args.executor.backend(1, 1, 1)?;
    if matches!(executor, Backend::Slurm(_)) && mode != Mode::Sweep {
        anyhow::bail!("--executor slurm runs the settings of --sweep; the other cross-checks are one run each");
    }
    let case_dir = args.case.parent().map(PathBuf::from).unwrap_or_default();
    let report = fluid::run(&case, flow, mode, &out, &case_dir, &executor, progress)?;
    print!("{}", report.table());
    println!("report written to {}", out.join("report.md").display());
    Ok(passed(report.passed()))
}

/// The exit code of a verification: success when it passed.
fn passed(ok: bool) -> ExitCode {
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
