//! `sheetflow post DIR`: the quantities of the paper (docs/physics.md §7) from a coupled run's
//! folder, or from an ensemble's (`sheetflow ensemble`), each as a CSV and a PNG chart under
//! `DIR/post/`, and `report.md`, which holds each of the paper's observations against what
//! the run shows.
//!
//! An ensemble's figures draw the members' mean as a line and the mean ± one standard error
//! as thin lines; its CSVs give every member's numbers. Each observation is a set of stated
//! inequalities computed per member; it holds when each holds by more than two standard
//! errors of the members' mean (with one run, by its sign alone, which cannot tell sorting
//! from noise: the report says so).
//!
//! Stages: the developing stage is t/T in (0, 1], the fully developed stage t/T in (1, 2]
//! (and later periods). Heights are y/d from the initial bed surface, d = d₁ the reference
//! diameter, as the paper plots them; the initial surface is the mean centre height of the
//! highest grain of each `coupling.surface_patch` × d_m square at t = 0, the rule that places
//! the fluid column. Choices where the paper is silent, each a key of the case's `[post]`
//! section (`case::PostSpec`; defaults in brackets):
//! - the wall layer is the layer `post.wall_layer` d₃ wide [1] next to either side wall (both
//!   walls pooled), and the wall slice of Figs. 10, 11 the grains within it of z = 0;
//! - the central region is W/2 ± `post.central_half_width` [0.0075 m: the paper's 0.0425 <
//!   z < 0.0575 m], and Fig. 14's cross-section is the plane z = W/2;
//! - height bins and layers are `post.bin` d thick [0.5], phase averages take the snapshots
//!   within `post.phase_window` degrees of the phase [1];
//! - the top layers of a snapshot are the grains whose centres lie above its own bed surface
//!   (the same rule) less `post.top_layers` d [1];
//! - the Shields number of a class is τ_b/((σ − ρ) g d_k) with the run's own peak bed shear
//!   (series.csv), or Tanaka & Thu's f_w for k_s = d_m where the run has none (docs/physics.md
//!   §1);
//! - settling velocities w_s = √(4 (s − 1) g d / (3 C_D)) with the case's C_D;
//! - Fig. 6: a class starts to move in an accelerating quarter period when the mean speed of
//!   its top-layer grains (series.csv) first exceeds `post.onset_speed` [0.1] × √((s − 1) g
//!   d_k); its critical bed shear is the column's |τ_b| then, averaged over the quarter
//!   periods where it started; the run follows Egiazaroff's curve when every class is within
//!   a factor `post.hiding_factor` [1.5] of it.
//!
//! Each figure's file holds its measure, its table, its chart and the report's rows that
//! judge it (rise.rs, velocity.rs, density.rs, …); observe.rs lists the rows in the report's
//! order and report.rs writes report.md.

use anyhow::Result;
use std::path::{Path, PathBuf};

mod bed_load;
mod calibration;
mod cross_section;
mod density;
mod excursion;
mod flow;
mod fluctuation;
mod fluid_fraction;
mod layers;
mod load;
mod net_transport;
mod observe;
mod onset;
mod profile_shape;
mod projection;
mod report;
mod rise;
#[cfg(test)]
mod row_tests;
mod sanity;
mod stats;
mod transport;
mod velocity;
mod verdict;
mod views;

pub use stats::{across, mean_se};
pub use verdict::{Group, Observation};

/// What `post` found, for the terminal.
#[derive(Clone, Debug)]
pub struct Posted {
    /// The folder written.
    pub dir: PathBuf,
    /// Files written, relative to it.
    pub files: Vec<String>,
    /// The report's table of observations.
    pub observations: Vec<Observation>,
    /// The runs the figures are made of.
    pub members: usize,
}

/// Post-processes the run, or the ensemble, in `dir`: each figure's table and chart into
/// `dir/post/`, in the order report.md lists them, then the report's rows and report.md.
pub fn run(dir: &Path) -> Result<Posted> {
    let (runs, record) = load::members(dir)?;
    let out = dir.join("post");
    std::fs::create_dir_all(&out)?;
    let mut files = Vec::new();
    let rises = rise::centroid_rise(&runs, &out, &mut files)?;
    let fastest = velocity::velocity_profiles(&runs, &out, &mut files)?;
    let (layers, surface): (Vec<_>, Vec<_>) = density::number_density(&runs, &out, &mut files)?.into_iter().unzip();
    fluid_fraction::fluid_fraction_profiles(&runs, &out, &mut files)?;
    let transport = transport::transport_rates(&runs, &out, &mut files)?;
    let onset = onset::onset_of_motion(&runs, &out, &mut files)?;
    let excursions = excursion::excursion_check(&runs, &out, &mut files)?;
    let nets = net_transport::net_transport_of(&runs, &out, &mut files)?;
    views::views(&runs[0], &out, &mut files)?;
    cross_section::cross_sections(&runs[0], &out, &mut files)?;
    let evidence = observe::Evidence {
        rises: &rises,
        fastest: &fastest,
        layers: &layers,
        surface: &surface,
        transport: &transport,
        onset: onset.as_deref(),
        excursions: &excursions,
    };
    let mut observations = observe::observe(&runs, &evidence);
    let paper_flow = net_transport::paper_flow(&runs[0]);
    if !paper_flow {
        observations.retain(|o| o.group == Group::Sanity);
    }
    let net = net_transport::section(&runs, &nets, paper_flow);
    report::write(&out, &runs, record.as_ref(), &observations, &net, &mut files)?;
    Ok(Posted {
        dir: out,
        files,
        observations,
        members: runs.len(),
    })
}
