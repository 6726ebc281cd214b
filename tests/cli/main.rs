//! The `sheetflow` program as a user meets it, a file per command (and `slurm.rs` for the
//! executor on Slurm), the set-up in `common.rs`: each test runs the real binary on a case file
//! written into a temporary folder and checks its exit status, its output files and what it
//! prints. A refused input must exit with status 1 (an error, not a panic's 101) and a message
//! that names what is wrong and where (the key, the value, the allowed range, the file), so
//! the checks are on those words and numbers. Output files are compared byte for byte: a
//! stored bed is reused unchanged, and the bed does not depend on the thread count.
//!
//! The cases are small (under 300 grains in a 0.06 m × 0.04 m flume) so that a bed settles in
//! a few seconds. The wet case is cases/paper.toml's physics, its safety factor 0.3 included,
//! plus a background damping of 2/s while settling: without it, one grain of an unlucky bed
//! can keep rocking in its pocket for good (seed 2 does at 0.3, whatever the step), and a
//! test of the program must not hang on that. The dry bench case is cases/bench.toml's, but
//! stops settling at an rms speed of 5e-3 m/s instead of 1e-3: its translation comes to rest,
//! but a few grains on the bed keep spinning about the vertical (nothing in the model damps
//! spin about a contact normal), and the rms speed counts that rotational energy.
//!
//! The slurm executor runs against a real Slurm (skipped with a printed reason where none
//! answers; scripts/test.sh starts a one-node cluster and requires it): an ensemble through
//! Slurm gives the local executor's folder byte for byte but the timings, a cancelled task is
//! named and `--resume` resubmits it alone, a failing task is named with its error and log,
//! and the speed–accuracy and fluid sweeps through Slurm give the local errors to the digit.
//!
//! `validate fluid` runs the paper's column against the real OpenFOAM (skipped with a printed
//! reason where it is not installed; scripts/test.sh requires it): a short run within the
//! default tolerances writes the whole report folder, a tolerance of 1e-9 fails it with
//! status 1, and a missing OpenFOAM or a case without [flow] is refused naming the fix.

mod bench;
mod chart;
mod check;
mod common;
mod coupled;
mod ensemble;
mod export;
mod flows;
mod lammps;
mod post;
mod run;
mod slurm;
mod validate;
