//! `sheetflow bench`: the reference scene (a settled bed of the paper's three classes in the
//! LIGGGHTS/LAMMPS benchmark set-up), timed settled and with its top layer shaken, and the
//! peer codes' inputs for the same scene.

use crate::case::{Case, LawName, StiffnessName};
use crate::progress::Progress;
use crate::run::settled_bed;
use crate::table::Csv;
use anyhow::{bail, Result};
use dem::{Shaking, World};
use peer_inputs::PeerScene;
use std::path::Path;
use std::time::Instant;

pub mod lammps;
pub mod peer_inputs;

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
    /// The instruction set of the pair kernel (see `dem::LaneSet::describe`).
    pub pair_kernel: String,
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
    let mut rows = vec![time(crate::run::flow::build_column(case, flow))];
    for cells in [16, 64, 256, 1024] {
        let mut uniform = flow.clone();
        uniform.first_cell = Some(flow.height / cells as f64);
        uniform.grading = 1.0;
        rows.push(time(crate::run::flow::build_column(case, &uniform)));
    }
    rows
}

/// The height below which the top `depth` of the bed lies: 2⟨y⟩ − depth.
pub fn shake_cut(world: &World, depth: f64) -> f64 {
    let p = &world.state().position;
    2.0 * p.iter().map(|x| x.y).sum::<f64>() / p.len() as f64 - depth
}

pub(crate) fn time_phase(world: &mut World, phase: &str, steps: u64) -> Result<PhaseTiming> {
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
        pair_kernel: world.lanes().describe(),
    })
}

/// Runs the benchmark of `case` (its settled bed stored in `out`) with the pair kernel's
/// instruction set `lanes` (default: the best this processor has); call it inside the rayon
/// pool whose size is to be measured.
pub fn run(case: &Case, out: &Path, lanes: Option<dem::LaneSet>, progress: &Progress) -> Result<Vec<PhaseTiming>> {
    let config = case.engine_config()?;
    let (mut world, _) = settled_bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    if let Some(set) = lanes {
        world.set_lanes(set)?;
    }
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
    let (world, _) = settled_bed::prepare(case, &config, &out.join("bed.json"), progress)?;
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
    peer_inputs::write_lammps(&scene, dir)?;
    peer_inputs::write_liggghts(&scene, dir)?;
    Ok(())
}

/// The cost of one set of model terms in the benchmark scene.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TermTiming {
    /// The terms, in words.
    pub terms: String,
    /// The fastest round, ns per particle-step.
    pub ns_per_particle_step: f64,
    /// Over the first variant (every fluid term off).
    pub ratio: f64,
}

/// A variant of the scene: the fluid properties, the field and whether the two-way drag is
/// accounted each step.
struct Variant {
    label: &'static str,
    fluid: dem::FluidProperties,
    field: Field,
    two_way: bool,
}

/// Which fluid field a variant steps in.
#[derive(Clone, Copy, PartialEq)]
enum Field {
    Still,
    Column { fluctuating: bool },
}

/// `case` with its flume `k` times longer and `k` times the grains of each class, so that
/// the bed has the same depth and packing (`sheetflow bench --scale K`); `k` = 1 gives the
/// case unchanged. The scaled case is checked like any other.
pub fn scaled(mut case: Case, k: u32) -> Result<Case> {
    if k == 1 {
        return Ok(case);
    }
    case.domain.length *= f64::from(k);
    for class in &mut case.classes {
        class.count *= k as usize;
    }
    case.validate()?;
    Ok(case)
}

/// The term timings as CSV (terms, ns per particle-step, ratio to every term off), the
/// file `sheetflow bench --terms` writes.
pub fn terms_csv(rows: &[TermTiming]) -> Csv {
    let mut csv = Csv::new(["terms", "ns_per_particle_step", "ratio"]);
    for r in rows {
        csv.row([
            r.terms.clone(),
            format!("{:.3}", r.ns_per_particle_step),
            format!("{:.4}", r.ratio),
        ]);
    }
    csv
}

/// Times the model's optional terms on the benchmark scene: the settled bed stepped with
/// every fluid term off, then with each term switched on in turn (drag in still water and in
/// a column profile, the turbulent fluctuation, the fluid inertia force, Schiller–Naumann
/// drag, the per-step drag accounting of two-way coupling), and once more with water but
/// every term off, which must cost what the dry scene costs. Each variant restarts from the
/// same settled state; the variants are run in turn, `rounds` times, and the fastest round of
/// each is kept (the machines are shared and noisy).
pub fn terms(case: &Case, out: &Path, steps: u64, rounds: usize, progress: &Progress) -> Result<Vec<TermTiming>> {
    let config = case.engine_config()?;
    let (world, _) = settled_bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    let scene = Scene {
        case,
        config: &config,
        snapshot: world.snapshot(),
        bottom: shake_cut(&world, 0.02),
        profile: bench_profile(8),
    };
    let variants = term_variants(config.fluid);
    let mut best = vec![f64::INFINITY; variants.len()];
    let n = scene.snapshot.state.len();
    for round in 0..rounds {
        for (v, b) in variants.iter().zip(&mut best) {
            let seconds = scene.time(v, steps)?;
            *b = b.min(seconds * 1e9 / (steps as f64 * n as f64));
        }
        progress.note(&format!("  round {} of {rounds} done", round + 1));
    }
    Ok(variants
        .iter()
        .zip(&best)
        .map(|(v, &ns)| TermTiming {
            terms: v.label.into(),
            ns_per_particle_step: ns,
            ratio: ns / best[0],
        })
        .collect())
}

/// The column profile the term benchmark's grains step in: `cells` cells over 0.1 m, u
/// growing from 0.05 m/s, k = 1e-4 m²/s² and ε = 1e-3 m²/s³ (k/ε = 0.1 s: an eddy lives some
/// hundreds of steps, as near the paper's bed).
fn bench_profile(cells: usize) -> coupling::exchange::Profile {
    let faces: Vec<f64> = (0..=cells).map(|i| 0.1 * i as f64 / cells as f64).collect();
    coupling::exchange::Profile {
        stamp: coupling::protocol::Stamp { exchange: 0, time: 0.0 },
        centres: faces.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect(),
        faces,
        u: (0..cells).map(|i| 0.05 + 0.01 * i as f64).collect(),
        k: vec![1e-4; cells],
        epsilon: vec![1e-3; cells],
        bed_shear: None,
    }
}

/// The term benchmark's variants, the first the scene's own fluid (`given`).
fn term_variants(given: dem::FluidProperties) -> Vec<Variant> {
    use dem::{DragLaw, FluidProperties};
    let water = FluidProperties::water();
    let off = FluidProperties {
        drag: DragLaw::Off,
        ..water
    };
    let column = |fluctuating| Field::Column { fluctuating };
    let inertia = FluidProperties {
        inertia_force: true,
        ..water
    };
    let schiller_naumann = FluidProperties {
        drag: DragLaw::SchillerNaumann,
        ..water
    };
    let variant = |label, fluid, field, two_way| Variant {
        label,
        fluid,
        field,
        two_way,
    };
    vec![
        variant("every fluid term off (the scene as given)", given, Field::Still, false),
        variant("drag C_D = 0.4, still water", water, Field::Still, false),
        variant("drag in a column profile", water, column(false), false),
        variant("drag + turbulent fluctuation", water, column(true), false),
        variant("drag + fluid inertia force", inertia, column(false), false),
        variant("Schiller–Naumann drag", schiller_naumann, column(false), false),
        variant("drag + two-way accounting each step", water, column(false), true),
        variant("water, every fluid term off", off, column(false), false),
    ]
}

/// The settled bed the term benchmark restarts every variant from, the DEM elevation of the
/// profile's bottom (m) and the profile.
struct Scene<'a> {
    case: &'a Case,
    config: &'a dem::Config,
    snapshot: dem::Snapshot,
    bottom: f64,
    profile: coupling::exchange::Profile,
}

impl Scene<'_> {
    /// The wall time (s) of `steps` steps of the variant `v` from the settled bed.
    fn time(&self, v: &Variant, steps: u64) -> Result<f64> {
        use coupling::exchange::{eddy_lifetime, ColumnField, NearBed, Sources};
        let (case, config, bottom, profile) = (self.case, self.config, self.bottom, &self.profile);
        let (faces, cells) = (&profile.faces, profile.centres.len());
        let n = self.snapshot.state.len();
        let fluctuation = column::Fluctuation::new(1);
        let forcing = column::Forcing::Oscillatory {
            u_max: 0.85,
            period: 5.0,
            wave: column::Wave::Sine,
            mean_gradient: column::MeanGradient::Constant(0.0),
        };
        let snapshot = &self.snapshot;
        let mut cfg = config.clone();
        cfg.fluid = v.fluid;
        let mut w = World::resume(cfg, case.particle_classes(), snapshot.clone())?;
        let fluctuating = v.field == Field::Column { fluctuating: true };
        let mut eddies = column::Eddies::new(n);
        let mut drag = Vec::new();
        let mut sources = Sources::new(cells);
        let started = Instant::now();
        for _ in 0..steps {
            if fluctuating {
                let position = &w.state().position;
                eddies.renew(&fluctuation, w.time(), |p| {
                    eddy_lifetime(
                        profile,
                        NearBed::Still,
                        position[p].y - bottom,
                        case.coupling.eddy_lifetime,
                    )
                });
            }
            let field = ColumnField {
                bed: None,
                profile,
                bottom,
                near_bed: NearBed::Still,
                fluctuation: fluctuating.then_some(&eddies),
                forcing: Some(forcing.clone()),
            };
            if v.field == Field::Still {
                w.step(&dem::QuiescentFluid)?;
            } else {
                w.step(&field)?;
            }
            if v.two_way {
                w.drag(&field, &mut drag);
                let (s, k) = (w.state(), w.class_constants());
                let grains = s
                    .position
                    .iter()
                    .zip(&s.class)
                    .zip(&drag)
                    .map(|((x, &c), d)| (x.y - bottom, k[c as usize].radius, *d));
                sources.add_step(faces, coupling::exchange::Kernel::Volume, grains, config.dt);
            }
        }
        Ok(started.elapsed().as_secs_f64())
    }
}

/// One stage of an end-to-end run and its wall time.
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
pub struct StageTiming {
    /// The stage: settling, the run's DEM, fluid, exchange and output, the run's set-up
    /// (the rest of its wall time), and post-processing.
    pub stage: String,
    /// Wall time, s.
    pub seconds: f64,
}

/// What `sheetflow bench --periods P` measures of a coupled case: the time to a result, a
/// fresh bed settled, the run and its post-processing, per stage (written to
/// end_to_end.json in its folder).
#[derive(Clone, Debug, serde::Serialize)]
pub struct EndToEnd {
    /// The case's name.
    pub case: String,
    /// Flow periods run.
    pub periods: f64,
    /// Grains.
    pub particles: usize,
    /// Rayon threads.
    pub threads: usize,
    /// DEM steps of the run (settling not counted).
    pub steps: u64,
    /// The stages, in the order they ran.
    pub stages: Vec<StageTiming>,
    /// Wall time of the whole, s.
    pub total_seconds: f64,
    /// The run's DEM cost, ns per particle-step.
    pub ns_per_particle_step: f64,
}

/// The stages of an end-to-end run from its parts (s): `settle`, the run's wall time `run`
/// and its `stages` (dem, fluid, exchange, output) of which the rest is its set-up, and
/// `post`.
pub fn end_to_end_stages(
    settle: f64,
    run: f64,
    stages: &crate::run::run_dir::StageSeconds,
    post: f64,
) -> Vec<StageTiming> {
    let inside = stages.dem + stages.fluid + stages.exchange + stages.output;
    [
        ("settle", settle),
        ("run: DEM", stages.dem),
        ("run: fluid", stages.fluid),
        ("run: exchange", stages.exchange),
        ("run: output", stages.output),
        ("run: set-up", (run - inside).max(0.0)),
        ("post", post),
    ]
    .into_iter()
    .map(|(stage, seconds)| StageTiming {
        stage: stage.into(),
        seconds,
    })
    .collect()
}

/// Times the coupled `case` end to end in `out`, which must hold no run: settles its bed
/// there, runs it (`sheetflow run`) and post-processes it (`sheetflow post`), each stage
/// timed. Call it inside the rayon pool whose size is to be measured.
pub fn end_to_end(case: &Case, out: &Path, progress: &Progress) -> Result<EndToEnd> {
    let Some(flow) = &case.flow else {
        bail!("--periods times a coupled run: give a case with [[classes]] and [flow] (e.g. cases/paper-coupled.toml)");
    };
    if case.classes.is_empty() {
        bail!("--periods times a coupled run: the case has no [[classes]]");
    }
    if out.join("bed.json").exists() || out.join("checkpoint.json").exists() {
        bail!(
            "{} holds a run already; an end-to-end time settles a fresh bed: remove the folder or give another with --out",
            out.display()
        );
    }
    std::fs::create_dir_all(out)?;
    let config = case.engine_config()?;
    let started = Instant::now();
    let (_, report) = settled_bed::prepare(case, &config, &out.join("bed.json"), progress)?;
    let settle = started.elapsed().as_secs_f64();
    let text = toml::to_string(case)?;
    let run_started = Instant::now();
    let summary = crate::run::coupled::run(case, &text, flow, out, false, progress)?;
    let run = run_started.elapsed().as_secs_f64();
    let post_started = Instant::now();
    crate::post::run(out)?;
    let post = post_started.elapsed().as_secs_f64();
    let steps = summary.schedule.exchanges * summary.schedule.steps_per_exchange;
    progress.note(&format!("settled in {} steps, ran {steps} steps", report.settle_steps));
    Ok(EndToEnd {
        case: case.name().to_string(),
        periods: case.coupling.periods,
        particles: summary.particles,
        threads: rayon::current_num_threads(),
        steps,
        stages: end_to_end_stages(settle, run, &summary.stage_seconds, post),
        total_seconds: started.elapsed().as_secs_f64(),
        ns_per_particle_step: summary.ns_per_particle_step,
    })
}

#[cfg(test)]
mod tests {
    //! The benchmark's scene and sums on constructed data: a scaled scene's size and counts,
    //! and an end-to-end run's stages. Exact arithmetic on short decimals.

    use super::*;

    /// The stages of an end-to-end run: the run's set-up is its wall time less its four
    /// stages (never negative), and the stages sum to the whole. Short decimals: exact to a
    /// few ulps.
    #[test]
    fn the_end_to_end_stages_are_the_parts_and_the_set_up_is_the_rest_of_the_run() {
        let inside = crate::run::run_dir::StageSeconds {
            dem: 6.0,
            fluid: 1.0,
            exchange: 0.5,
            output: 0.25,
        };
        let stages = end_to_end_stages(2.0, 8.0, &inside, 1.5);
        let names: Vec<&str> = stages.iter().map(|s| s.stage.as_str()).collect();
        assert_eq!(
            names,
            [
                "settle",
                "run: DEM",
                "run: fluid",
                "run: exchange",
                "run: output",
                "run: set-up",
                "post"
            ]
        );
        assert_eq!(stages[5].seconds, 0.25);
        let total: f64 = stages.iter().map(|s| s.seconds).sum();
        assert!((total - (2.0 + 8.0 + 1.5)).abs() < 1e-12, "{total}");
        let clipped = end_to_end_stages(0.0, 7.0, &inside, 0.0);
        assert_eq!(clipped[5].seconds, 0.0, "timer jitter never makes the set-up negative");
    }

    /// A scene K times longer holds K times the grains of each class over the same plan
    /// width, and K = 1 is the case itself.
    #[test]
    fn a_scaled_scene_is_longer_with_as_many_more_grains() {
        let text =
            "[domain]\nlength = 0.31\nwidth = 0.1\n[[classes]]\nname = \"small\"\ndiameter = 5.15e-3\ncount = 100\n\
                    [[classes]]\nname = \"large\"\ndiameter = 15.6e-3\ncount = 10\n";
        let case = Case::parse(text).unwrap();
        let four = scaled(case.clone(), 4).unwrap();
        assert!((four.domain.length - 1.24).abs() < 1e-12, "{}", four.domain.length);
        assert_eq!(four.domain.width, case.domain.width);
        assert_eq!(four.classes.iter().map(|c| c.count).collect::<Vec<_>>(), vec![400, 40]);
        let one = scaled(case.clone(), 1).unwrap();
        assert_eq!(one.domain.length, case.domain.length);
        assert_eq!(one.classes[0].count, 100);
    }

    /// The terms' CSV holds one row per timing, in the given order and precision, a list of
    /// terms quoted for its comma.
    #[test]
    fn terms_csv_has_a_row_per_timing() {
        let rows = [
            TermTiming {
                terms: "none".into(),
                ns_per_particle_step: 101.23456,
                ratio: 1.0,
            },
            TermTiming {
                terms: "drag, fluctuation".into(),
                ns_per_particle_step: 120.5,
                ratio: 1.190_33,
            },
        ];
        assert_eq!(
            terms_csv(&rows).text(),
            "terms,ns_per_particle_step,ratio\nnone,101.235,1.0000\n\"drag, fluctuation\",120.500,1.1903\n"
        );
    }
}
