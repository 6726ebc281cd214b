//! The `sheetflow` command-line program.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use sheetflow::case::Case;
use sheetflow::progress::Progress;
use sheetflow::{bench, run, validate, with_threads};
use std::path::PathBuf;
use std::process::ExitCode;

/// sheetflow: a 3-D DEM numerical movable bed (Harada & Gotoh) for graded sediment in
/// oscillatory sheet flow.
#[derive(Parser)]
#[command(name = "sheetflow", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case: generate and settle its bed (or reuse the stored one); with a [flow] as
    /// well, run the bed and the flow coupled; with only a [flow], run the column alone.
    Run {
        /// The case file (TOML); not needed with --resume.
        #[arg(required_unless_present = "resume")]
        case: Option<PathBuf>,
        /// Continue the coupled run in this output folder from its last checkpoint (its
        /// case.toml is the case).
        #[arg(long, conflicts_with_all = ["case", "out"])]
        resume: Option<PathBuf>,
        /// Output folder (default: output/<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run a coupled case N times with different seeds (bed and fluctuation), as many at once
    /// as the cores allow, into one folder; run it again to resume member by member.
    Ensemble {
        /// The coupled case file (TOML).
        case: PathBuf,
        /// How many members.
        #[arg(long)]
        members: usize,
        /// Output folder (default: output/<case name>-ensemble).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads of each member (default 1: members side by side beat one member on more
        /// threads; docs/performance.md).
        #[arg(long, default_value_t = 1)]
        threads_per_member: usize,
        /// Members run at once (default: the cores over the threads per member).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Verify a part of the model against analytic and published results.
    Validate {
        #[command(subcommand)]
        what: Validate,
    },
    /// The paper's quantities from a coupled run's folder: CSV and PNG per figure and a
    /// reproduction report, into RUN_DIR/post.
    Post {
        /// The run folder.
        run: PathBuf,
    },
    /// Suggests the cheapest adequate model for a coupled case (coupling, fluid solver,
    /// contact law, force terms, time step), each with the number that justifies it.
    Check {
        /// The coupled case.
        case: PathBuf,
        /// A finished run of the case, for its force budget (default: its output folder).
        #[arg(long)]
        run: Option<PathBuf>,
    },
    /// Charts that put cost, accuracy and stability side by side.
    Chart {
        #[command(subcommand)]
        what: Chart,
    },
    /// Write a run folder as files for other tools.
    Export {
        #[command(subcommand)]
        what: Export,
    },
    /// Time the engine on the reference scene (or, with --column, the fluid column).
    Bench {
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
        /// The pair kernel's instruction set: avx512, avx2 or portable (default: the best
        /// this processor has; the results are the same bits with any).
        #[arg(long, value_parser = parse_lanes)]
        lanes: Option<dem::LaneSet>,
    },
}

/// A lane set by its command-line name.
fn parse_lanes(name: &str) -> Result<dem::LaneSet, String> {
    dem::LaneSet::ALL
        .into_iter()
        .find(|set| set.name() == name)
        .ok_or_else(|| format!("unknown instruction set {name:?}: choose avx512, avx2 or portable"))
}

#[derive(Subcommand)]
enum Chart {
    /// Cost against error for each choice that trades one for the other (DEM time step,
    /// contact stiffness, exchange interval, contact law, fluid grid), on a coupled case;
    /// prints the cheapest setting of each within the tolerance.
    SpeedAccuracy {
        /// The coupled case (default: cases/quick.toml).
        #[arg(long)]
        case: Option<PathBuf>,
        /// The sweeps to run (repeat the option; default: all).
        #[arg(long, value_enum)]
        sweep: Vec<sheetflow::speed_chart::SweepName>,
        /// Run every setting for this many flow periods instead of the case's
        /// coupling.periods (longer runs lift the bed errors above the noise floor).
        #[arg(long)]
        periods: Option<f64>,
        /// The error allowed, in d_m of centroid rise (the fluid sweep uses the case's
        /// crosscheck.velocity_tolerance, in U_max).
        #[arg(long, default_value_t = 0.01)]
        tolerance: f64,
        /// Folder for the runs and each sweep's CSV and PNG (default: output/chart-speed-accuracy).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The stability map of the DEM integration: time step against damping ratio and mass
    /// ratio, stable or unstable from actual runs, with the engine's bound and eq. (16).
    Stability {
        /// Folder for stability.csv and stability.png (default: output/chart-stability).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum Export {
    /// ParaView files (XML VTK) of a coupled run's snapshots, fluid profiles and walls, with a
    /// .pvd time series, into RUN_DIR/vtk.
    Vtk {
        /// The run folder (it holds case.toml and snapshots/).
        run: PathBuf,
    },
}

#[derive(Subcommand)]
enum Validate {
    /// The DEM engine's verification suite.
    Dem {
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Folder for the report (report.json, report.md; default: output/validate-dem).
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
    Fluid {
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
    },
}

/// `sheetflow validate NAME`: runs the verification suite `suite` on `threads`, prints its
/// table and writes its report into `out` (default `output/validate-NAME`); fails when a
/// check does.
fn validate_suite(
    name: &str,
    suite: fn() -> Vec<dem::verification::Check>,
    threads: Option<usize>,
    out: Option<PathBuf>,
) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    let checks = with_threads(threads, suite)?;
    let table = validate::table(&checks);
    let out = out.unwrap_or_else(|| PathBuf::from(format!("output/validate-{name}")));
    validate::write_report(&out, name, &checks, &table, started.elapsed().as_secs_f64())?;
    eprintln!("report written to {}", out.join("report.json").display());
    print!("{table}");
    Ok(if checks.iter().all(|c| c.passed()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn main() -> ExitCode {
    match execute(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn execute(cli: Cli) -> Result<ExitCode> {
    let progress = Progress::stderr();
    match cli.command {
        Command::Run {
            case,
            resume,
            out,
            threads,
        } => {
            let path = match (&resume, case) {
                (Some(dir), _) => dir.join("case.toml"),
                (None, Some(path)) => path,
                (None, None) => unreachable!("clap requires a case or --resume"),
            };
            let text =
                std::fs::read_to_string(&path).with_context(|| format!("cannot read case file {}", path.display()))?;
            let case = Case::load(&path)?;
            let out = resume.clone().or(out).unwrap_or_else(|| run::default_out(&case));
            if let (Some(flow), false) = (&case.flow, case.classes.is_empty()) {
                let s = with_threads(threads, || {
                    sheetflow::coupled::run(&case, &text, flow, &out, resume.is_some(), &progress)
                })??;
                println!(
                    "case {}: {} grains coupled {} with the {} column of {} cells, {:.3} s simulated, results in {}",
                    s.case,
                    s.particles,
                    s.mode,
                    s.fluid,
                    s.cells,
                    s.time,
                    s.out.display()
                );
                let st = &s.stage_seconds;
                println!(
                    "wall time: DEM {:.2} s, fluid {:.3} s, exchange {:.3} s, output {:.3} s ({:.2} % outside the DEM); {:.1} ns per particle-step",
                    st.dem,
                    st.fluid,
                    st.exchange,
                    st.output,
                    100.0 * s.non_dem_fraction,
                    s.ns_per_particle_step
                );
                for (name, h, rise) in &s.classes {
                    println!("  {name:<8} mean centre {h:.4} m, risen {rise:+.2e} m");
                }
                if !s.fluid_terms_missing.is_empty() {
                    println!(
                        "the {} column leaves out: {}",
                        s.fluid,
                        s.fluid_terms_missing.join("; ")
                    );
                }
                print!("{}", sheetflow::budget::text(&s.force_budget));
                return Ok(ExitCode::SUCCESS);
            }
            if resume.is_some() {
                anyhow::bail!(
                    "--resume continues a coupled run (a case with [[classes]] and [flow]); {} is not one",
                    path.display()
                );
            }
            if let Some(flow) = &case.flow {
                let s = sheetflow::flow::run(&case, flow, &out, &progress)?;
                println!(
                    "case {}: column of {} cells (first {:.2e} m), results in {}",
                    s.case,
                    s.cells,
                    s.first_cell,
                    s.out.display()
                );
                for p in &s.periods {
                    let shields = p.shields.map(|v| format!(", Shields {v:.3}")).unwrap_or_default();
                    println!(
                        "  period {}: peak bed shear {:.3} Pa, f_w {:.4}, phase lead {:.1}°{shields}",
                        p.period, p.peak_shear, p.friction_factor, p.phase_lead_degrees
                    );
                }
                if let Some(r) = &s.reference {
                    println!(
                        "last period against {}: f_w {:.4}, error {:+.1} %",
                        r.source,
                        r.friction_factor,
                        100.0 * r.relative_error
                    );
                }
                println!(
                    "cost: {:.2} ms per period ({:.3} s wall)",
                    s.ms_per_period, s.wall_seconds
                );
                return Ok(ExitCode::SUCCESS);
            }
            let s = with_threads(threads, || run::run(&case, &out, &progress))??;
            let t = &s.time_step;
            println!(
                "case {}: {} grains, results in {}",
                s.case,
                s.stats.particles,
                s.out.display()
            );
            println!(
                "time step {:.3e} s = {:.2} of the stable step {:.3e} s ({}); eq. 16 gives {:.3e} s{}",
                t.dt,
                t.dt / t.stable_limit,
                t.stable_limit,
                t.limiting_mode,
                t.eq16,
                if t.eq16_unstable { ", unstable here" } else { "" }
            );
            if s.bed.reused {
                println!("bed: reused {}", s.bed_file.display());
            } else {
                println!(
                    "bed: settled in {:.2} s simulated ({} steps, rms speed {:.2e} m/s), saved to {}",
                    s.bed.settle_time,
                    s.bed.settle_steps,
                    s.bed.rms_speed,
                    s.bed_file.display()
                );
            }
            for c in &s.stats.classes {
                println!(
                    "  {:<8} {:>6} grains, mean centre height {:.4} m",
                    c.name, c.count, c.mean_height
                );
            }
            println!(
                "surface 2<y> = {:.4} m, solid fraction {:.3}, {:.2} contacts per grain, overlap mean {:.4} max {:.4} of d",
                s.stats.surface_height,
                s.stats.solid_fraction,
                s.stats.contacts_per_grain,
                s.stats.mean_overlap_fraction,
                s.stats.max_overlap_fraction
            );
            println!(
                "cost: {:.1} s wall, {:.1} ns per particle-step on {} threads",
                s.cost.wall_seconds, s.cost.ns_per_particle_step, s.cost.threads
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate {
            what: Validate::Dem { threads, out },
        } => validate_suite("dem", dem::verification::all, threads, out),
        Command::Validate {
            what: Validate::Coupling { threads, out },
        } => validate_suite("coupling", coupling::verification::all, threads, out),
        Command::Validate {
            what:
                Validate::Fluid {
                    case: path,
                    laminar,
                    steady,
                    sweep,
                    two_way,
                    out,
                },
        } => {
            use sheetflow::fluid_check::{self, Mode};
            let case = Case::load(&path)?;
            let Some(flow) = &case.flow else {
                anyhow::bail!(
                    "{} has no [flow] section: validate fluid needs the column to compare (see cases/column.toml)",
                    path.display()
                );
            };
            let mode = match (laminar, steady, sweep, two_way) {
                (true, ..) => Mode::Laminar,
                (_, true, ..) => Mode::Steady,
                (_, _, true, _) => Mode::Sweep,
                (.., true) => Mode::TwoWay,
                _ => Mode::Oscillatory,
            };
            let out = out.unwrap_or_else(|| fluid_check::default_out(&case, mode));
            let case_dir = path.parent().map(PathBuf::from).unwrap_or_default();
            let report = fluid_check::run(&case, flow, mode, &out, &case_dir, &progress)?;
            print!("{}", report.table());
            println!("report written to {}", out.join("report.md").display());
            Ok(if report.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Chart {
            what:
                Chart::SpeedAccuracy {
                    case,
                    sweep,
                    periods,
                    tolerance,
                    out,
                },
        } => {
            let path = case.unwrap_or_else(|| PathBuf::from("cases/quick.toml"));
            let mut case = Case::load(&path)?;
            if let Some(p) = periods {
                anyhow::ensure!(p > 0.0 && p.is_finite(), "--periods {p} must be positive");
                case.coupling.periods = p;
            }
            let out = out.unwrap_or_else(|| PathBuf::from("output/chart-speed-accuracy"));
            let which = if sweep.is_empty() {
                sheetflow::speed_chart::SweepName::ALL.to_vec()
            } else {
                sweep
            };
            let sweeps = sheetflow::speed_chart::run(&case, &which, &out, tolerance, &progress)?;
            for s in &sweeps {
                println!("\n{}: {}", s.name, s.parameter);
                println!("  {:<52} {:>9} {:>12} {:>7}", "setting", "wall s", "error", "pareto");
                for r in &s.rows {
                    let mark = if r.reference { " (reference)" } else { "" };
                    println!(
                        "  {:<52} {:>9.3} {:>12.3e} {:>7}",
                        format!("{}{mark}", r.setting),
                        r.seconds,
                        r.error,
                        r.pareto
                    );
                }
                if let Some(f) = s.floor {
                    println!("  noise floor (two other fluctuation seeds): {f:.3e}");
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
        Command::Check { case: path, run } => {
            let case = Case::load(&path)?;
            let out = run::default_out(&case);
            let run_dir = run.unwrap_or_else(|| out.clone());
            let suggestions = sheetflow::check::run(&case, &run_dir, &out, &progress)?;
            for s in &suggestions {
                println!("{}: {} → {}\n    {}", s.topic, s.current, s.suggested, s.because);
            }
            println!("written to {}", out.join("check.json").display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Chart {
            what: Chart::Stability { out },
        } => {
            let out = out.unwrap_or_else(|| PathBuf::from("output/chart-stability"));
            let sweeps = sheetflow::stability_chart::run(&out)?;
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
        Command::Ensemble {
            case,
            members,
            out,
            threads_per_member,
            jobs,
        } => {
            let loaded = Case::load(&case)?;
            let out = out.unwrap_or_else(|| PathBuf::from("output").join(format!("{}-ensemble", loaded.name())));
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            let threads = threads_per_member.max(1);
            let plan = sheetflow::ensemble::Plan {
                members,
                jobs: jobs.unwrap_or((cores / threads).max(1)),
                threads,
            };
            let record = sheetflow::ensemble::run(&case, &out, &plan, &progress)?;
            let failed: Vec<_> = record
                .members
                .iter()
                .filter(|m| m.state == sheetflow::ensemble::State::Failed)
                .collect();
            println!(
                "ensemble of {} members of {} in {}: {} finished, {} failed, {:.1} s",
                record.members.len(),
                record.case,
                out.display(),
                record.members.len() - failed.len(),
                failed.len(),
                record.wall_seconds
            );
            for m in &record.members {
                let wall = m
                    .wall_seconds
                    .map(|w| format!("{w:.1} s"))
                    .unwrap_or_else(|| "finished before".into());
                println!(
                    "  member {:02}: bed seed {}, fluctuation seed {}, {:?}, {wall}",
                    m.number, m.bed_seed, m.coupling_seed, m.state
                );
            }
            if failed.is_empty() {
                return Ok(ExitCode::SUCCESS);
            }
            for m in failed {
                eprintln!(
                    "member {:02} failed: {}",
                    m.number,
                    m.error.as_deref().unwrap_or("(no error line)")
                );
            }
            eprintln!(
                "the other members are kept: `sheetflow post {}` uses the finished ones, and the same ensemble                  command tries the failed ones again from their last checkpoints",
                out.display()
            );
            Ok(ExitCode::FAILURE)
        }
        Command::Post { run } => {
            let started = std::time::Instant::now();
            let p = sheetflow::post::run(&run)?;
            println!("{:<70} {:<60} matches", "the paper observes", "this run shows");
            for o in &p.observations {
                println!(
                    "{:<70} {:<60} {}",
                    o.paper,
                    o.shown,
                    if o.matches { "yes" } else { "no" }
                );
            }
            println!(
                "{} files written to {} in {:.2} s",
                p.files.len(),
                p.dir.display(),
                started.elapsed().as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Export {
            what: Export::Vtk { run },
        } => {
            let e = sheetflow::export::vtk(&run)?;
            println!(
                "{} snapshots exported to {}; open {} in ParaView",
                e.snapshots,
                e.dir.display(),
                e.series.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            case,
            column,
            threads,
            out,
            steps,
            write_peers,
            terms,
            lanes,
        } => {
            if column {
                let case = Case::load(&case.unwrap_or_else(|| PathBuf::from("cases/column.toml")))?;
                let Some(flow) = &case.flow else {
                    anyhow::bail!("--column needs a case with a [flow] section (e.g. cases/column.toml)");
                };
                let rows = bench::column(&case, flow);
                println!("{:>6} {:>14} {:>18}", "cells", "ms per period", "ns per cell-step");
                for r in &rows {
                    println!("{:>6} {:>14.3} {:>18.1}", r.cells, r.ms_per_period, r.ns_per_cell_step);
                }
                return Ok(ExitCode::SUCCESS);
            }
            let mut case = Case::load(&case.unwrap_or_else(|| PathBuf::from("cases/bench.toml")))?;
            if let Some(n) = steps {
                case.bench.settled_steps = n;
                case.bench.shaken_steps = n;
            }
            let out = out.unwrap_or_else(|| run::default_out(&case));
            if let Some(dir) = write_peers {
                with_threads(threads, || bench::write_peers(&case, &out, &dir, &progress))??;
                println!("peer inputs written to {}", dir.display());
                return Ok(ExitCode::SUCCESS);
            }
            if terms {
                let steps = steps.unwrap_or(1000);
                let rows = with_threads(threads, || bench::terms(&case, &out, steps, 3, &progress))??;
                println!("{:<44} {:>12} {:>14}", "terms", "ns/(p·step)", "÷ terms off");
                let mut csv = String::from("terms,ns_per_particle_step,ratio\n");
                for r in &rows {
                    println!("{:<44} {:>12.1} {:>14.3}", r.terms, r.ns_per_particle_step, r.ratio);
                    csv.push_str(&format!(
                        "\"{}\",{:.3},{:.4}\n",
                        r.terms, r.ns_per_particle_step, r.ratio
                    ));
                }
                let path = out.join("terms.csv");
                sheetflow::checkpoint::write_atomically(&path, csv.as_bytes())?;
                println!(
                    "fastest of 3 rounds of {steps} steps each, on {} threads; written to {}",
                    with_threads(threads, rayon::current_num_threads)?,
                    path.display()
                );
                return Ok(ExitCode::SUCCESS);
            }
            let timings = with_threads(threads, || bench::run(&case, &out, lanes, &progress))??;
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
            sheetflow::checkpoint::write_atomically(&report, &serde_json::to_vec_pretty(&timings)?)?;
            println!("timings written to {}", report.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
