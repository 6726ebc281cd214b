//! One module per subcommand of `sheetflow`: each owns its arguments (a clap `Args`
//! struct), does its work through the library and prints its summary. `main.rs` only parses
//! the command line and hands it to [`execute`].

pub mod bench;
pub mod chart;
pub mod check;
pub mod ensemble;
pub mod executor;
pub mod export;
pub mod lammps_rank;
pub mod post;
pub mod run;
pub mod validate;

use anyhow::Result;
use clap::Subcommand;
use sheetflow::progress::Progress;
use std::process::ExitCode;

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Run a case: generate and settle its bed (or reuse the stored one); with a [flow] as
    /// well, run the bed and the flow coupled; with only a [flow], run the column alone.
    Run(run::Args),
    /// Run a coupled case N times with different seeds (bed and fluctuation), as many at once
    /// as the cores allow or as one Slurm job array, into one folder; run it again (or
    /// --resume it) to resume member by member.
    Ensemble(ensemble::Args),
    /// Verify a part of the model against analytic and published results.
    Validate {
        #[command(subcommand)]
        what: validate::Validate,
    },
    /// The paper's quantities from a coupled run's folder: CSV and PNG per figure and a
    /// reproduction report, into RUN_DIR/post.
    Post(post::Args),
    /// Suggests the cheapest adequate model for a coupled case (coupling, fluid solver,
    /// contact law, force terms, time step), each with the number that justifies it.
    Check(check::Args),
    /// Charts that put cost, accuracy and stability side by side.
    Chart {
        #[command(subcommand)]
        what: chart::Chart,
    },
    /// Write a run folder as files for other tools.
    Export {
        #[command(subcommand)]
        what: export::Export,
    },
    /// Time the engine on the reference scene (or, with --column, the fluid column).
    Bench(bench::Args),
    /// One process of a run on the LAMMPS engine, started by the run through mpirun or srun.
    #[command(hide = true)]
    LammpsRank(lammps_rank::Args),
}

/// Runs `command`, reporting progress on standard error.
pub fn execute(command: Command) -> Result<ExitCode> {
    let progress = Progress::stderr();
    match command {
        Command::Run(args) => run::execute(args, &progress),
        Command::Ensemble(args) => ensemble::execute(args, &progress),
        Command::Validate { what } => validate::execute(what, &progress),
        Command::Post(args) => post::execute(args),
        Command::Check(args) => check::execute(args, &progress),
        Command::Chart { what } => chart::execute(what, &progress),
        Command::Export { what } => export::execute(what),
        Command::Bench(args) => bench::execute(args, &progress),
        Command::LammpsRank(args) => lammps_rank::execute(args),
    }
}
