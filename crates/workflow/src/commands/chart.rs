//! `sheetflow chart`: the speed–accuracy sweeps and the stability map, with their tables
//! printed.

use super::executor::ExecutorArgs;
use anyhow::Result;
use clap::Subcommand;
use sheetflow::case::Case;
use sheetflow::chart::speed_accuracy::{self, SweepName};
use sheetflow::progress::Progress;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which chart.
#[derive(Subcommand)]
pub enum Chart {
    /// Cost against error for each choice that trades one for the other (DEM time step,
    /// contact stiffness, exchange interval, contact law, sleeping grains, precision, fluid
    /// grid), on a coupled case;
    /// prints the cheapest setting of each within the tolerance.
    SpeedAccuracy(SpeedAccuracyArgs),
    /// The stability map of the DEM integration: time step against damping ratio and mass
    /// ratio, stable or unstable from actual runs, with the engine's bound and eq. (16).
    Stability {
        /// Folder for stability.csv and stability.png (default: output/chart-stability).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The arguments of `sheetflow chart speed-accuracy`.
#[derive(clap::Args)]
pub struct SpeedAccuracyArgs {
    /// The coupled case (default: cases/quick.toml).
    #[arg(long)]
    case: Option<PathBuf>,
    /// The sweeps to run (repeat the option; default: all).
    #[arg(long, value_enum)]
    sweep: Vec<SweepName>,
    /// Run every setting for this many flow periods instead of the case's
    /// coupling.periods (longer runs lift the bed errors above the noise floor).
    #[arg(long)]
    periods: Option<f64>,
    /// The error allowed, in d_m of centroid rise (the fluid sweep uses the case's
    /// crosscheck.velocity_tolerance, in U_max).
    #[arg(long, default_value_t = 0.01)]
    tolerance: f64,
    /// The members every setting of a bed sweep runs, each from its own bed and fluctuation
    /// seed as `sheetflow ensemble` numbers them: the error is the difference of the means,
    /// and the noise floor, the standard error of that difference, shrinks as 1/√members
    /// (1 gives no floor).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    members: u64,
    /// Folder for the runs and each sweep's CSV and PNG (default: output/chart-speed-accuracy).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Here (default), or each run of a bed sweep a task of one Slurm job array per sweep;
    /// a task's CPUs are 1 unless --cpus-per-task says otherwise.
    #[command(flatten)]
    executor: ExecutorArgs,
}

/// Draws the chart `what` names.
pub fn execute(what: Chart, progress: &Progress) -> Result<ExitCode> {
    match what {
        Chart::SpeedAccuracy(args) => speed_accuracy(args, progress),
        Chart::Stability { out } => stability(out),
    }
}

/// Each sweep's settings with cost, error and Pareto mark, and the cheapest within the
/// tolerance.
fn speed_accuracy(args: SpeedAccuracyArgs, progress: &Progress) -> Result<ExitCode> {
    let path = args.case.unwrap_or_else(|| PathBuf::from("cases/quick.toml"));
    let mut case = Case::load(&path)?;
    if let Some(p) = args.periods {
        anyhow::ensure!(p > 0.0 && p.is_finite(), "--periods {p} must be positive");
        case.coupling.periods = p;
    }
    let out = args.out.unwrap_or_else(|| PathBuf::from("output/chart-speed-accuracy"));
    let which = if args.sweep.is_empty() {
        SweepName::ALL.to_vec()
    } else {
        args.sweep
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (executor, threads) = args.executor.backend(cores, 1, 1)?;
    let plan = speed_accuracy::Plan {
        tolerance: args.tolerance,
        members: args.members as usize,
        executor,
        threads,
    };
    let sweeps = speed_accuracy::run(&case, &which, &out, &plan, progress)?;
    for s in &sweeps {
        println!("\n{}: {}", s.name, s.parameter);
        println!(
            "  {:<52} {:>9} {:>12} {:>12} {:>7} {:>7}",
            "setting", "wall s", "error", "± s.e.", "members", "pareto"
        );
        for r in &s.rows {
            let mark = if r.reference { " (reference)" } else { "" };
            println!(
                "  {:<52} {:>9.3} {:>12.3e} {:>12} {:>7} {:>7}",
                format!("{}{mark}", r.setting),
                r.seconds,
                r.error,
                r.standard_error.map_or("—".to_string(), |e| format!("{e:.3e}")),
                r.members,
                r.pareto
            );
        }
        if let Some(f) = s.floor {
            println!("  noise floor (standard error of a difference of two means of as many members): {f:.3e}");
        }
        match s.recommended.map(|i| &s.rows[i]) {
            Some(r) => println!(
                "  recommended: {} — {:.3} s, error {:.2e} ≤ {:.2e} (the larger of the tolerance and the noise floor)",
                r.setting, r.seconds, r.error, s.threshold
            ),
            None => println!("  no setting is within {:.2e}", s.threshold),
        }
    }
    println!("charts and data written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The stability map's measured and predicted bounds.
fn stability(out: Option<PathBuf>) -> Result<ExitCode> {
    let out = out.unwrap_or_else(|| PathBuf::from("output/chart-stability"));
    let sweeps = sheetflow::chart::stability::run(&out)?;
    for s in &sweeps {
        println!("{}:", s.variable);
        println!(
            "  {:>10} {:>16} {:>16} {:>28}",
            "x", "normal mode", "all modes", "measured (stable, unstable)"
        );
        for b in &s.bounds {
            println!(
                "  {:>10.3} {:>16.3} {:>16.3} {:>14.3} {:>13.3}",
                b.x, b.predicted_normal, b.predicted, b.measured.0, b.measured.1
            );
        }
    }
    println!("chart and data written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}
