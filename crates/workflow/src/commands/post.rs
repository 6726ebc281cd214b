//! `sheetflow post`: the paper's quantities from a run folder or an ensemble, with the
//! report's verdicts printed.

use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `sheetflow post`.
#[derive(clap::Args)]
pub struct Args {
    /// The run folder.
    run: PathBuf,
}

/// Writes the figures and the report and prints each observation against the paper's.
pub fn execute(args: Args) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    let p = sheetflow::post::run(&args.run)?;
    println!("{:<70} {:<60} matches", "the paper observes", "this run shows");
    let mut group = None;
    for o in &p.observations {
        if group != Some(o.group) {
            group = Some(o.group);
            println!("-- {}", o.group.title());
        }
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
