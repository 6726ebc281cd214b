//! `sheetflow run`'s library: a case run to its end in its own folder. A case with only a bed
//! settles it ([`bed_only`]), one with only a flow runs the column alone ([`flow`]), one with
//! both runs them coupled ([`coupled`]). The other modules are the pieces these runs share:
//! the settled bed and its checkpoint, the time schedule, the run folder's typed files, the
//! snapshots, the force budget and the overlap replay.

pub mod bed_only;
pub mod bed_stats;
pub mod checkpoint;
pub mod coupled;
pub mod flow;
pub mod force_budget;
pub mod overlap;
pub mod run_dir;
pub mod schedule;
pub mod settled_bed;
pub mod snapshots;
