//! `sheetflow bench`: the engine timed on the reference scene, the optional terms against
//! every term off, the fluid column alone, the peers' inputs for the same scene, or a coupled
//! case end to end.

use anyhow::Result;
use sheetflow::case::Case;
use sheetflow::progress::Progress;
use sheetflow::{bench, run, with_threads};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `sheetflow bench`.
#[derive(clap::Args)]
pub struct Args {
    /// The benchmark case (default: cases/bench.toml, or cases/column.toml with --column).
    #[arg(long)]
    case: Option<PathBuf>,
    /// Time the fluid column of the case's [flow] instead: cost per period on its grid
    /// and how it grows with the number of cells.
    #[arg(long)]
    column: bool,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder for the settled bed (default: output/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the steps of each phase.
    #[arg(long)]
    steps: Option<u64>,
    /// Write the LAMMPS and LIGGGHTS inputs of the scene into this folder and exit.
    #[arg(long)]
    write_peers: Option<PathBuf>,
    /// Time the optional model terms instead (drag, fluctuation, fluid inertia,
    /// Schiller–Naumann, two-way accounting) against the scene with every term off.
    #[arg(long)]
    terms: bool,
    /// The scene K times longer, with K times the grains of each class at the same depth
    /// (its bed settled into output/<case name>-xK): how the cost per particle-step grows
    /// with the bed.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    scale: u32,
    /// The pair kernel's instruction set: avx512, avx2 or portable (default: the best
    /// this processor has; the results are the same bits with any).
    #[arg(long, value_parser = parse_lanes)]
    lanes: Option<dem::LaneSet>,
    /// Time a coupled case (--case, e.g. cases/paper-coupled.toml) end to end over this many
    /// flow periods instead: a fresh bed settled, the run and its post-processing, per stage
    /// (in output/<case name>-end-to-end, which must hold no run).
    #[arg(long, conflicts_with_all = ["column", "terms", "write_peers", "steps", "lanes"])]
    periods: Option<f64>,
    /// `lammps`: the settled phase on both engines side by side, the built-in engine on
    /// each count of --processes threads and LAMMPS on as many processes (LAMMPS installed
    /// by scripts/install-lammps.sh).
    #[arg(long, value_enum, conflicts_with_all = ["column", "terms", "write_peers", "periods", "lanes"])]
    engine: Option<EngineChoice>,
    /// With --engine lammps: the worker counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    processes: Vec<usize>,
}

/// The engines `bench --engine` sets beside the built-in one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineChoice {
    /// LAMMPS through the engine's bridge.
    Lammps,
}

/// A lane set by its command-line name.
fn parse_lanes(name: &str) -> Result<dem::LaneSet, String> {
    dem::LaneSet::ALL
        .into_iter()
        .find(|set| set.name() == name)
        .ok_or_else(|| format!("unknown instruction set {name:?}: choose avx512, avx2 or portable"))
}

/// Runs the benchmark the flags pick and prints its table.
pub fn execute(args: Args, progress: &Progress) -> Result<ExitCode> {
    if args.column {
        return column(args.case.unwrap_or_else(|| PathBuf::from("cases/column.toml")));
    }
    if let Some(periods) = args.periods {
        let Some(path) = args.case else {
            anyhow::bail!(
                "--periods times a coupled case end to end: give it with --case (e.g. cases/paper-coupled.toml)"
            );
        };
        return end_to_end(&path, periods, args.scale, args.out, args.threads, progress);
    }
    let mut case = bench::scaled(
        Case::load(&args.case.unwrap_or_else(|| PathBuf::from("cases/bench.toml")))?,
        args.scale,
    )?;
    if let Some(n) = args.steps {
        case.bench.settled_steps = n;
        case.bench.shaken_steps = n;
    }
    let out = args.out.unwrap_or_else(|| match args.scale {
        1 => run::bed_only::default_out(&case),
        k => run::bed_only::default_out(&case).with_file_name(format!("{}-x{k}", case.name())),
    });
    if let Some(dir) = args.write_peers {
        with_threads(args.threads, || bench::write_peers(&case, &out, &dir, progress))??;
        println!("peer inputs written to {}", dir.display());
        return Ok(ExitCode::SUCCESS);
    }
    if args.terms {
        return terms(&case, &out, args.steps.unwrap_or(1000), args.threads, progress);
    }
    if args.engine == Some(EngineChoice::Lammps) {
        return engines(&case, &out, &args.processes, progress);
    }
    engine(&case, &out, args.threads, args.lanes, progress)
}

/// A coupled case's time to a result over `periods` flow periods, per stage, written to
/// end_to_end.json in its folder.
fn end_to_end(
    path: &Path,
    periods: f64,
    scale: u32,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: &Progress,
) -> Result<ExitCode> {
    anyhow::ensure!(
        periods > 0.0 && periods.is_finite(),
        "--periods {periods} must be a positive number of flow periods"
    );
    anyhow::ensure!(
        scale == 1,
        "--periods times the case as given: --scale is for the reference scene"
    );
    let mut case = Case::load(path)?;
    case.coupling.periods = periods;
    let out =
        out.unwrap_or_else(|| run::bed_only::default_out(&case).with_file_name(format!("{}-end-to-end", case.name())));
    let e = with_threads(threads, || bench::end_to_end(&case, &out, progress))??;
    println!(
        "case {}: {} grains, {} flow periods ({} DEM steps), {} threads",
        e.case, e.particles, e.periods, e.steps, e.threads
    );
    println!("{:<16} {:>10} {:>8}", "stage", "seconds", "share");
    for s in &e.stages {
        println!(
            "{:<16} {:>10.2} {:>7.1}%",
            s.stage,
            s.seconds,
            100.0 * s.seconds / e.total_seconds
        );
    }
    println!("{:<16} {:>10.2}", "total", e.total_seconds);
    println!("DEM {:.1} ns per particle-step", e.ns_per_particle_step);
    let report = out.join("end_to_end.json");
    sheetflow::files::write_atomically(&report, &serde_json::to_vec_pretty(&e)?)?;
    println!("timings written to {}", report.display());
    Ok(ExitCode::SUCCESS)
}

/// The column's cost per period on its grid and as the cells grow.
fn column(path: PathBuf) -> Result<ExitCode> {
    let case = Case::load(&path)?;
    let Some(flow) = &case.flow else {
        anyhow::bail!("--column needs a case with a [flow] section (e.g. cases/column.toml)");
    };
    let rows = bench::column(&case, flow);
    println!("{:>6} {:>14} {:>18}", "cells", "ms per period", "ns per cell-step");
    for r in &rows {
        println!("{:>6} {:>14.3} {:>18.1}", r.cells, r.ms_per_period, r.ns_per_cell_step);
    }
    Ok(ExitCode::SUCCESS)
}

/// Each optional term's cost against every term off, written to terms.csv.
fn terms(case: &Case, out: &Path, steps: u64, threads: Option<usize>, progress: &Progress) -> Result<ExitCode> {
    let rows = with_threads(threads, || bench::terms(case, out, steps, 3, progress))??;
    println!("{:<44} {:>12} {:>14}", "terms", "ns/(p·step)", "÷ terms off");
    for r in &rows {
        println!("{:<44} {:>12.1} {:>14.3}", r.terms, r.ns_per_particle_step, r.ratio);
    }
    let path = out.join("terms.csv");
    bench::terms_csv(&rows).write(&path)?;
    println!(
        "fastest of 3 rounds of {steps} steps each, on {} threads; written to {}",
        with_threads(threads, rayon::current_num_threads)?,
        path.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The settled phase on both engines, written to bench-engines.json.
fn engines(case: &Case, out: &Path, workers: &[usize], progress: &Progress) -> Result<ExitCode> {
    let steps = case.bench.settled_steps;
    let rows = bench::lammps::run(case, out, workers, steps, progress)?;
    println!(
        "{:<8} {:>8} {:>9} {:>7} {:>12}",
        "engine", "workers", "particles", "steps", "ns/(p·step)"
    );
    for r in &rows {
        println!(
            "{:<8} {:>8} {:>9} {:>7} {:>12.1}",
            r.engine, r.workers, r.particles, r.steps, r.ns_per_particle_step
        );
    }
    let report = out.join("bench-engines.json");
    sheetflow::files::write_atomically(&report, &serde_json::to_vec_pretty(&rows)?)?;
    println!("timings written to {}", report.display());
    Ok(ExitCode::SUCCESS)
}

/// The engine's phases on the reference scene, written to bench.json.
fn engine(
    case: &Case,
    out: &Path,
    threads: Option<usize>,
    lanes: Option<dem::LaneSet>,
    progress: &Progress,
) -> Result<ExitCode> {
    let timings = with_threads(threads, || bench::run(case, out, lanes, progress))??;
    if let Some(t) = timings.first() {
        println!("pair kernel: {}", t.pair_kernel);
    }
    println!(
        "{:<8} {:>7} {:>9} {:>7} {:>9} {:>12} {:>10} {:>8} {:>9} {:>9}",
        "phase",
        "threads",
        "particles",
        "steps",
        "seconds",
        "ns/(p·step)",
        "steps/s",
        "builds",
        "pairs/p",
        "contacts/p"
    );
    for t in &timings {
        println!(
            "{:<8} {:>7} {:>9} {:>7} {:>9.3} {:>12.2} {:>10.1} {:>8} {:>9.2} {:>9.2}",
            t.phase,
            t.threads,
            t.particles,
            t.steps,
            t.seconds,
            t.ns_per_particle_step,
            t.steps_per_second,
            t.neighbour_builds,
            t.pairs_per_grain,
            t.contacts_per_grain
        );
    }
    for t in &timings {
        println!("{}", t.line());
    }
    let report = out.join("bench.json");
    sheetflow::files::write_atomically(&report, &serde_json::to_vec_pretty(&timings)?)?;
    println!("timings written to {}", report.display());
    Ok(ExitCode::SUCCESS)
}
