//! `sheetflow ensemble`: members of a coupled case that differ only in their seeds, side by
//! side, with each member's state.

use anyhow::Result;
use sheetflow::case::Case;
use sheetflow::ensemble::{self, Plan, State};
use sheetflow::progress::Progress;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `sheetflow ensemble`.
#[derive(clap::Args)]
pub struct Args {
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
}

/// Runs (or resumes) the members and prints each one's seeds, state and wall time; fails
/// when a member did, naming its error.
pub fn execute(args: Args, progress: &Progress) -> Result<ExitCode> {
    let loaded = Case::load(&args.case)?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("output").join(format!("{}-ensemble", loaded.name())));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = args.threads_per_member.max(1);
    let plan = Plan {
        members: args.members,
        jobs: args.jobs.unwrap_or((cores / threads).max(1)),
        threads,
    };
    let record = ensemble::run(&args.case, &out, &plan, progress)?;
    let failed: Vec<_> = record.members.iter().filter(|m| m.state == State::Failed).collect();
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
