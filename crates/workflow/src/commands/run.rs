//! `sheetflow run`: a case's bed alone, its column alone, or both coupled (or a coupled run
//! resumed from its checkpoint), with the summary each prints.

use anyhow::{Context, Result};
use sheetflow::case::{Case, FlowSpec};
use sheetflow::progress::Progress;
use sheetflow::{run, with_threads};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `sheetflow run`.
#[derive(clap::Args)]
pub struct Args {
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
    /// Where the output folder holds a checkpoint of a coupled run of this same case (its
    /// case.toml is this case, the name aside), continue from it as --resume does; start
    /// otherwise.
    /// A command that can be repeated until it has finished, as a Slurm task can.
    #[arg(long = "continue", conflicts_with = "resume", requires = "out")]
    continue_: bool,
    /// Settle the case's bed into the output folder's bed.json (or find it there) and stop:
    /// the task that settles a sweep's bed on a Slurm node.
    #[arg(long, conflicts_with_all = ["resume", "continue_"], requires = "out", hide = true)]
    settle_only: bool,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Runs the case as its sections say: coupled with both a bed and a flow, the column with a
/// flow only, the bed otherwise.
pub fn execute(args: Args, progress: &Progress) -> Result<ExitCode> {
    let path = match (&args.resume, args.case) {
        (Some(dir), _) => dir.join("case.toml"),
        (None, Some(path)) => path,
        (None, None) => unreachable!("clap requires a case or --resume"),
    };
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read case file {}", path.display()))?;
    let case = Case::load(&path)?;
    let text = case.portable_text(&text)?;
    let out = args
        .resume
        .clone()
        .or(args.out)
        .unwrap_or_else(|| run::bed_only::default_out(&case));
    if args.settle_only {
        std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
        let path = out.join("bed.json");
        let config = case.engine_config()?;
        with_threads(args.threads, || {
            sheetflow::run::settled_bed::prepare(&case, &config, &path, progress)
        })??;
        println!("bed of {} settled in {}", case.name(), path.display());
        return Ok(ExitCode::SUCCESS);
    }
    let resume = args.resume.is_some() || (args.continue_ && stopped_run_of(&out, &case)?);
    match (&case.flow, case.classes.is_empty()) {
        (Some(flow), false) => coupled(&case, &text, flow, &out, resume, args.threads, progress),
        _ if args.resume.is_some() => anyhow::bail!(
            "--resume continues a coupled run (a case with [[classes]] and [flow]); {} is not one",
            path.display()
        ),
        (Some(flow), true) => column(&case, flow, &out, progress),
        (None, _) => bed(&case, &out, args.threads, progress),
    }
}

/// Whether the folder `out` holds a coupled run of `case` stopped at a checkpoint
/// (`--continue`): its case.toml is this case, the name aside; a checkpoint of another case
/// there is refused, naming the fix.
fn stopped_run_of(out: &Path, case: &Case) -> Result<bool> {
    if !out.join("checkpoint.json").exists() {
        return Ok(false);
    }
    let stored = std::fs::read_to_string(out.join("case.toml"))
        .ok()
        .and_then(|text| Case::parse(&text).ok())
        .map(|mut c| {
            c.name = case.name.clone();
            c
        });
    anyhow::ensure!(
        stored.as_ref() == Some(case),
        "{} holds a checkpoint of another case (its case.toml differs): remove the folder, or choose another --out",
        out.display()
    );
    Ok(true)
}

/// A coupled run and its summary: stage times, the classes' rise, the fluid's missing terms
/// and the force budget.
fn coupled(
    case: &Case,
    text: &str,
    flow: &FlowSpec,
    out: &Path,
    resume: bool,
    threads: Option<usize>,
    progress: &Progress,
) -> Result<ExitCode> {
    let s = with_threads(threads, || {
        sheetflow::run::coupled::run(case, text, flow, out, resume, progress)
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
    if let Some(l) = &s.lammps {
        println!(
            "LAMMPS on {} processes: the bridge took {:.1} % of the DEM stage (callbacks {:.3} s, orchestrator {:.3} s; waiting for LAMMPS {:.2} s)",
            l.processes,
            100.0 * l.bridge_fraction,
            l.callbacks,
            l.orchestrator,
            l.waiting
        );
    }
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
    print!("{}", sheetflow::run::force_budget::text(&s.force_budget));
    Ok(ExitCode::SUCCESS)
}

/// The column alone and its summary: each period's bed shear, the last against its
/// reference, the cost.
fn column(case: &Case, flow: &FlowSpec, out: &Path, progress: &Progress) -> Result<ExitCode> {
    let s = sheetflow::run::flow::run(case, flow, out, progress)?;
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
    Ok(ExitCode::SUCCESS)
}

/// The bed alone (generated and settled, or reused) and its summary: the time step against
/// the stable one, the bed's statistics, the cost.
fn bed(case: &Case, out: &Path, threads: Option<usize>, progress: &Progress) -> Result<ExitCode> {
    let s = with_threads(threads, || run::bed_only::run(case, out, progress))??;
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
