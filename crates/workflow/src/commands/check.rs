//! `sheetflow check`: the cheapest adequate model for a coupled case, each suggestion with
//! the number that justifies it.

use anyhow::Result;
use sheetflow::case::Case;
use sheetflow::progress::Progress;
use sheetflow::run;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `sheetflow check`.
#[derive(clap::Args)]
pub struct Args {
    /// The coupled case.
    case: PathBuf,
    /// A finished run of the case, for its force budget (default: its output folder).
    #[arg(long)]
    run: Option<PathBuf>,
}

/// Prints each suggestion and writes them to check.json in the case's output folder.
pub fn execute(args: Args, progress: &Progress) -> Result<ExitCode> {
    let case = Case::load(&args.case)?;
    let out = run::bed_only::default_out(&case);
    let run_dir = args.run.unwrap_or_else(|| out.clone());
    let suggestions = sheetflow::suggest::run(&case, &run_dir, &out, progress)?;
    for s in &suggestions {
        println!("{}: {} → {}\n    {}", s.topic, s.current, s.suggested, s.because);
    }
    println!("written to {}", out.join("check.json").display());
    Ok(ExitCode::SUCCESS)
}
