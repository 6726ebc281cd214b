//! `sheetflow ensemble`: members of a coupled case that differ only in their seeds, side by
//! side, with each member's state, run here or as a Slurm job array.

use super::executor::ExecutorArgs;
use anyhow::Result;
use sheetflow::case::Case;
use sheetflow::ensemble::{self, Plan, State};
use sheetflow::executor::Backend;
use sheetflow::progress::Progress;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `sheetflow ensemble`.
#[derive(clap::Args)]
pub struct Args {
    /// The coupled case file (TOML); not needed with --resume.
    #[arg(required_unless_present = "resume")]
    case: Option<PathBuf>,
    /// How many members (with --resume, default: those of the folder).
    #[arg(long, required_unless_present = "resume")]
    members: Option<usize>,
    /// Output folder (default: output/<case name>-ensemble).
    #[arg(long, conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Resume the ensemble in this folder (its case.toml is the case): run again, or with
    /// Slurm resubmit, only the members that did not finish, and follow those still queued.
    #[arg(long, conflicts_with = "case")]
    resume: Option<PathBuf>,
    /// Threads of each member (default 1: members side by side beat one member on more
    /// threads; docs/performance.md).
    #[arg(long, default_value_t = 1)]
    threads_per_member: usize,
    /// Members run at once here (default: the cores over the threads per member).
    #[arg(long)]
    jobs: Option<usize>,
    #[command(flatten)]
    executor: ExecutorArgs,
}

/// Runs (or resumes) the members and prints each one's seeds, state and wall time; fails
/// when a member did, naming its error and its log.
pub fn execute(args: Args, progress: &Progress) -> Result<ExitCode> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = args.threads_per_member.max(1);
    let jobs = args.jobs.unwrap_or((cores / threads).max(1));
    let (executor, threads) = args.executor.backend(threads, jobs, threads)?;
    if args.jobs.is_some() && matches!(executor, Backend::Slurm(_)) {
        anyhow::bail!(
            "--jobs is the local executor's: with --executor slurm, Slurm decides how many members run at once"
        );
    }
    let (record, out) = match (args.resume, args.case) {
        (Some(dir), _) => {
            let plan = Plan {
                members: 0,
                threads,
                executor,
            };
            (ensemble::resume(&dir, args.members, &plan, progress)?, dir)
        }
        (None, Some(case)) => {
            let loaded = Case::load(&case)?;
            let out = args
                .out
                .unwrap_or_else(|| PathBuf::from("output").join(format!("{}-ensemble", loaded.name())));
            let plan = Plan {
                members: args.members.unwrap_or(0),
                threads,
                executor,
            };
            (ensemble::run(&case, &out, &plan, progress)?, out)
        }
        (None, None) => unreachable!("clap requires a case or --resume"),
    };
    print_record(&record, &out);
    Ok(if record.members.iter().any(|m| m.state == State::Failed) {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// Prints each member of the ensemble in `out` as `record` has it and, where some failed,
/// each failure with its log and what to do next.
fn print_record(record: &ensemble::Record, out: &Path) {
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
        return;
    }
    for m in failed {
        eprintln!(
            "member {:02} failed: {} (log: {})",
            m.number,
            m.error.as_deref().unwrap_or("(no error line)"),
            out.join(m.log()).display()
        );
    }
    eprintln!(
        "the other members are kept: `sheetflow post {}` uses the finished ones, and `sheetflow ensemble --resume \
         {} --executor {}` runs the failed ones again from their last checkpoints",
        out.display(),
        out.display(),
        record.executor
    );
}
