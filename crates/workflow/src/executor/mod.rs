//! Runs a folder's independent runs.

pub mod slurm;
