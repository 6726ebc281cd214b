//! `sheetflow bench`: the reference scene (a settled bed of the paper's three classes in the
//! LIGGGHTS/LAMMPS benchmark set-up), timed settled and with its top layer shaken, and the
//! peer codes' inputs for the same scene.

use crate::bed;
use crate::case::{Case, LawName, StiffnessName};
use crate::peers::{self, PeerScene};
use crate::progress::Progress;
use anyhow::{bail, Result};
use dem::{Shaking, World};
use std::path::Path;
use std::time::Instant;

/// The timing of one phase.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PhaseTiming {
    /// "settled" or "shaken".
    pub phase: String,
    /// Rayon threads.
    pub threads: usize,
    /// Grains.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall time, s.
    pub seconds: f64,
    /// Wall time per grain and step, ns.
    pub ns_per_particle_step: f64,
    /// Steps per second.
    pub steps_per_second: f64,
    /// Neighbour-list builds during the phase.
    pub neighbour_builds: u64,
    /// Grain–grain contacts per grain at the end.
    pub contacts_per_grain: f64,
    /// Listed neighbour pairs per grain at the end.
    pub pairs_per_grain: f64,
}

impl PhaseTiming {
    /// The machine-readable line `scripts/bench-peers.sh` parses.
    pub fn line(&self) -> String {
        format!(
            "BENCH phase={} threads={} particles={} steps={} ns_per_particle_step={:.2}",
            self.phase, self.threads, self.particles, self.steps, self.ns_per_particle_step
        )
    }
}

/// The cost of the fluid column on one grid.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ColumnTiming {
    /// Cells.
    pub cells: usize,
    /// Wall time per period, ms.
    pub ms_per_period: f64,
    /// Wall time per cell and step, ns.
    pub ns_per_cell_step: f64,
}

/// Times the case's column: first on its own grid, then on uniform grids of 16 to 1024 cells
/// (the cost, not the physics, of finer grids), three periods each after one to warm up.
pub fn column(case: &Case, flow: &crate::case::FlowSpec) -> Vec<ColumnTiming> {
    let time = |mut c: column::Column| {
        let cells = c.grid().len();
        c.run_period(flow.steps_per_period);
        let started = Instant::now();
        for _ in 0..3 {
            c.run_period(flow.steps_per_period);
        }
        let seconds = started.elapsed().as_secs_f64() / 3.0;
        ColumnTiming {
            cells,
            ms_per_period: 1000.0 * seconds,
            ns_per_cell_step: 1e9 * seconds / (cells * flow.steps_per_period) as f64,
        }
    };
    let mut rows = vec![time(crate::flow::build_column(case, flow))];
    for cells in [16, 64, 256, 1024] {
        let mut uniform = flow.clone();
        uniform.first_cell = Some(flow.height / cells as f64);
        uniform.grading = 1.0;
        rows.push(time(crate::flow::build_column(case, &uniform)));
    }
    rows
}

/// The height below which the top `depth` of the bed lies: 2⟨y⟩ − depth.
pub fn shake_cut(world: &World, depth: f64) -> f64 {
    let p = &world.state().position;
    2.0 * p.iter().map(|x| x.y).sum::<f64>() / p.len() as f64 - depth
}

fn time_phase(world: &mut World, phase: &str, steps: u64) -> Result<PhaseTiming> {
    let builds = world.neighbours().builds;
    let started = Instant::now();
    world.run(steps, &dem::QuiescentFluid)?;
    let seconds = started.elapsed().as_secs_f64();
    let particles = world.state().len();
    Ok(PhaseTiming {
        phase: phase.into(),
        threads: rayon::current_num_threads(),
        particles,
        steps,
        seconds,
        ns_per_particle_step: seconds * 1e9 / (steps as f64 * particles as f64),
        steps_per_second: steps as f64 / seconds,
        neighbour_builds: world.neighbours().builds - builds,
        contacts_per_grain: 2.0 * world.contact_count() as f64 / particles as f64,
        pairs_per_grain: world.neighbours().len() as f64 / particles as f64,
    })
}

/// Runs the benchmark of `case` (its settled bed stored in `out`); call it inside the rayon
/// pool whose size is to be measured.
pub fn run(case: &Case, out: &Path, progress: &Progress) -> Result<Vec<PhaseTiming>> {
    let config = case.engine_config()?;
    let (mut world, _) = bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    let shaking = case.shaking.as_ref();
    let cut = shaking.map(|s| shake_cut(&world, s.depth));
    let mut timings = vec![time_phase(&mut world, "settled", case.bench.settled_steps)?];
    if let (Some(s), Some(cut)) = (shaking, cut) {
        let members = world.state().position.iter().map(|p| p.y > cut).collect();
        world.set_shaking(Some(Shaking {
            amplitude: s.amplitude,
            period: s.period,
            start_time: world.time(),
            members,
        }));
        timings.push(time_phase(&mut world, "shaken", case.bench.shaken_steps)?);
    }
    Ok(timings)
}

/// Writes the LAMMPS and LIGGGHTS inputs of the benchmark scene into `dir`, from the same
/// settled bed sheetflow times. The case must use the explicit Voigt constants the peers
/// share (LIGGGHTS' hooke/stiffness), one grain density, and a dry scene.
pub fn write_peers(case: &Case, out: &Path, dir: &Path, progress: &Progress) -> Result<()> {
    let c = &case.contact;
    if c.law != LawName::Voigt || c.stiffness != StiffnessName::Explicit {
        bail!("the peer codes need contact.law = \"voigt\" with stiffness = \"explicit\" (kn, kt, gamma_n, gamma_t)");
    }
    if case.fluid.density != 0.0 {
        bail!("the peer inputs model a dry bed: set fluid.density = 0 and reduce domain.gravity for buoyancy");
    }
    if case
        .classes
        .iter()
        .any(|k| k.density.is_some_and(|d| d != case.grains.density))
    {
        bail!("the peer inputs use one grain density: remove classes[].density");
    }
    let Some(s) = &case.shaking else {
        bail!("the peer benchmark needs a [shaking] section");
    };
    let config = case.engine_config()?;
    let (world, _) = bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    let st = world.state();
    let diameters: Vec<f64> = st.class.iter().map(|&k| case.classes[k as usize].diameter).collect();
    let top = st.position.iter().map(|p| p.y).fold(0.0, f64::max);
    let scene = PeerScene {
        positions: st.position.iter().map(|p| [p.x, p.y, p.z]).collect(),
        diameters,
        density: case.grains.density,
        length: case.domain.length,
        width: case.domain.width,
        height: 2.0 * top + 0.05,
        gravity: case.domain.gravity,
        kn: c.kn.unwrap_or_default(),
        kt: c.kt.unwrap_or_default(),
        gamma_n: c.gamma_n.unwrap_or_default(),
        gamma_t: c.gamma_t.unwrap_or_default(),
        friction: c.friction,
        dt: config.dt,
        skin: config.skin,
        settled_steps: case.bench.settled_steps,
        shaken_steps: case.bench.shaken_steps,
        shake_amplitude: s.amplitude,
        shake_period: s.period,
        shake_y_min: shake_cut(&world, s.depth),
    };
    std::fs::create_dir_all(dir)?;
    peers::write_lammps(&scene, dir)?;
    peers::write_liggghts(&scene, dir)?;
    Ok(())
}
