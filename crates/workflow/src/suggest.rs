//! `sheetflow check CASE`: the cheapest adequate model for a coupled case, each suggestion
//! with the number that justifies it.
//!
//! - **Coupling**: the rate at which the grains would relax the fluid's velocity, per cell of
//!   the column, S = Σ β w/(ρ V) with each settled grain's drag coefficient β at the relative
//!   speed U_max and w the share of its volume inside the cell (grains below the column's
//!   bottom feel no flow), against the flow's angular frequency ω. Where
//!   S/ω is small everywhere, the grains cannot change the flow within a period: one-way
//!   coupling is adequate.
//! - **Fluid solver**: the built-in column where the cross-check against OpenFOAM
//!   (`validate fluid`) passes its tolerances, with the two wall times. The report of an
//!   earlier cross-check is reused; without one the check runs it where OpenFOAM is installed.
//! - **Contact law**: from the contact-law sweep of `chart speed-accuracy` where it has been
//!   run on this case (its default folder): the linear law where its difference from
//!   Hertz–Mindlin is within the noise floor.
//!   Without it, the head-on impact of two small grains under both laws.
//! - **Force terms**: from the force budget of a run of the case (`--run DIR`, or the case's
//!   default output folder): terms on that stay below 1 % of every class's buoyant weight can
//!   be switched off; terms off that would reach 10 % of it deserve switching on.
//! - **Time step**: the case's step against the largest the engine allows.

use crate::case::{Case, CouplingMode, FlowSpec, FluidName, LawName, StiffnessName};
use crate::files::write_atomically;
use crate::progress::Progress;
use crate::run::settled_bed;
use anyhow::{Context, Result};
use coupling::exchange::slice_volume;
use dem::verification::head_on_impact;
use dem::Vec3;
use serde::Serialize;
use std::path::Path;

/// One suggestion.
#[derive(Clone, Debug, Serialize)]
pub struct Suggestion {
    /// What it is about.
    pub topic: String,
    /// What the case has.
    pub current: String,
    /// The cheapest adequate choice.
    pub suggested: String,
    /// The number and what it means.
    pub because: String,
}

/// Below this S/ω everywhere, one-way coupling is adequate.
pub const ONE_WAY_RATIO: f64 = 0.05;
/// Terms on that stay below this fraction of every class's buoyant weight can be switched off.
pub const NEGLIGIBLE: f64 = 0.01;
/// Terms off that reach this fraction of some class's buoyant weight deserve switching on.
pub const SIGNIFICANT: f64 = 0.1;

/// Checks `case`; `run_dir` is a finished run of it (for the force budget), `out` the folder
/// where its settled bed is (or will be) and where check.json is written.
pub fn run(case: &Case, run_dir: &Path, out: &Path, progress: &Progress) -> Result<Vec<Suggestion>> {
    let flow = case
        .flow
        .as_ref()
        .context("check needs a coupled case ([[classes]] and [flow])")?;
    anyhow::ensure!(!case.classes.is_empty(), "check needs a coupled case with [[classes]]");
    std::fs::create_dir_all(out)?;
    let config = case.engine_config()?;
    let mut suggestions = vec![
        coupling_suggestion(case, flow, &config, out, progress)?,
        fluid_solver_suggestion(case, flow, progress)?,
        contact_law_suggestion(case, &config)?,
    ];
    suggestions.extend(force_term_suggestions(run_dir)?);
    suggestions.push(time_step_suggestion(case, &config)?);
    if case.coupling.mode == CouplingMode::TwoWay && case.coupling.fluid == FluidName::Openfoam {
        suggestions.push(Suggestion {
            topic: "two-way with OpenFOAM".into(),
            current: format!("{:?}", case.coupling.transport).to_lowercase(),
            suggested: "socket".into(),
            because: "the socket transport keeps one solver running instead of one per exchange".into(),
        });
    }
    write_atomically(&out.join("check.json"), &serde_json::to_vec_pretty(&suggestions)?)?;
    Ok(suggestions)
}

/// One-way or two-way, from the rate S/ω at which the settled grains would relax the fluid
/// in the column's worst cell.
fn coupling_suggestion(
    case: &Case,
    flow: &FlowSpec,
    config: &dem::Config,
    out: &Path,
    progress: &Progress,
) -> Result<Suggestion> {
    let (world, _) = settled_bed::prepare(case, config, &out.join("bed.json"), progress)?;
    let column = crate::run::flow::build_column(case, flow);
    let grid = column.grid();
    let bottom = crate::run::coupled::column_bottom(case, &world, grid.centres[0]);
    let state = world.state();
    let grains: Vec<(f64, f64, f64)> = state
        .position
        .iter()
        .zip(&state.class)
        .map(|(x, &c)| {
            let k = &world.class_constants()[c as usize];
            let beta = config.fluid.drag_coefficient(k, &Vec3::new(flow.u_max, 0.0, 0.0), 1.0);
            (x.y - bottom, k.radius, beta)
        })
        .collect();
    let area = case.domain.length * case.domain.width;
    let omega = 2.0 * std::f64::consts::PI / flow.period;
    let cells = relaxation(&grid.faces, &grains, case.fluid.density, area, omega);
    let (worst_cell, &(ratio, fraction)) =
        cells
            .iter()
            .enumerate()
            .fold((0, &(0.0, 0.0)), |a, b| if b.1 .0 > a.1 .0 { b } else { a });
    let current = match case.coupling.mode {
        CouplingMode::OneWay => "one-way",
        CouplingMode::TwoWay => "two-way",
    }
    .to_string();
    Ok(Suggestion {
        topic: "coupling".into(),
        current,
        suggested: if ratio < ONE_WAY_RATIO { "one-way" } else { "two-way" }.into(),
        because: format!(
            "the grains would relax the fluid at S/ω = {ratio:.3} in the column's cell {worst_cell} (solid fraction \
             {fraction:.3}), {} the {ONE_WAY_RATIO} below which they cannot change the flow within a period",
            if ratio < ONE_WAY_RATIO { "below" } else { "above" }
        ),
    })
}

/// Per cell between `faces` (m above the column's bottom), the rate S/ω at which grains
/// relax the fluid and their solid fraction: each grain (its centre's height above the
/// bottom, radius, m, and drag coefficient β, kg/s) adds β w/(ρ A Δy ω) and w/(A Δy), w its
/// share of volume inside the cell; ρ is `density` (kg/m³), A the bed's plan `area` (m²),
/// ω the flow's angular frequency `omega` (rad/s).
fn relaxation(faces: &[f64], grains: &[(f64, f64, f64)], density: f64, area: f64, omega: f64) -> Vec<(f64, f64)> {
    let cells = faces.len() - 1;
    let (mut beta, mut solid) = (vec![0.0; cells], vec![0.0; cells]);
    for &(y, radius, b) in grains {
        let volume = dem::particles::A3 * (2.0 * radius).powi(3);
        for i in 0..cells {
            let inside = slice_volume(y, radius, faces[i], faces[i + 1]);
            beta[i] += b * inside / volume;
            solid[i] += inside;
        }
    }
    (0..cells)
        .map(|i| {
            let volume = (faces[i + 1] - faces[i]) * area;
            (beta[i] / (density * volume) / omega, solid[i] / volume)
        })
        .collect()
}

/// The built-in column or OpenFOAM, from the cross-check's report (run here where there is
/// none and OpenFOAM is installed).
fn fluid_solver_suggestion(case: &Case, flow: &FlowSpec, progress: &Progress) -> Result<Suggestion> {
    let fluid_out = crate::validate::fluid::default_out(case, crate::validate::fluid::Mode::Oscillatory);
    let report_path = crate::validate::fluid::Report::path(&fluid_out);
    let report = match crate::validate::fluid::Report::read(&fluid_out)? {
        Some(r) => Some(r),
        None if coupling::openfoam::Installation::locate().is_ok() => {
            progress.note("cross-checking the built-in column against OpenFOAM");
            Some(crate::validate::fluid::run(
                case,
                flow,
                crate::validate::fluid::Mode::Oscillatory,
                &fluid_out,
                Path::new("."),
                &crate::executor::Backend::Local { jobs: 1 },
                progress,
            )?)
        }
        None => None,
    };
    let current = format!("{:?}", case.coupling.fluid).to_lowercase();
    Ok(match report {
        Some(r) => {
            let passed = !r.checks.is_empty() && r.passed();
            let velocity = r.checks.first().map_or(f64::NAN, |c| c.value);
            Suggestion {
                topic: "fluid solver".into(),
                current,
                suggested: if passed { "builtin" } else { "openfoam" }.into(),
                because: format!(
                    "the built-in column {} the cross-check against OpenFOAM ({}): velocity {velocity:.2e} U_max, in \
                     {:.3} s against OpenFOAM's {:.1} s",
                    if passed { "passes every tolerance of" } else { "fails" },
                    report_path.display(),
                    r.figure("built-in wall time, s"),
                    r.figure("OpenFOAM pimpleFoam wall time, s")
                ),
            }
        }
        None => Suggestion {
            topic: "fluid solver".into(),
            current,
            suggested: "builtin (unverified)".into(),
            because: "OpenFOAM is not installed, so the built-in column cannot be cross-checked here: run \
                      scripts/install-openfoam.sh, then `sheetflow validate fluid CASE`"
                .into(),
        },
    })
}

/// The contact law, from the contact-law sweep of `chart speed-accuracy` where it ran on this
/// case, else from a head-on impact under both laws.
fn contact_law_suggestion(case: &Case, config: &dem::Config) -> Result<Suggestion> {
    let sweep_dir = Path::new("output/chart-speed-accuracy");
    let sweep_path = sweep_dir.join(crate::chart::speed_accuracy::SpeedAccuracy::FILE);
    let sweep = crate::chart::speed_accuracy::SpeedAccuracy::read(sweep_dir)?
        .filter(|v| v.case == case.name())
        .and_then(|v| v.sweeps.into_iter().find(|s| s.name == "contact_law"));
    let current = format!("{:?}", case.contact.law).to_lowercase();
    Ok(match sweep {
        Some(s) => {
            let voigt = s
                .rows
                .iter()
                .filter(|r| r.setting.starts_with("Voigt"))
                .min_by(|a, b| a.error.total_cmp(&b.error));
            let threshold = s.threshold;
            match voigt.map(|v| v.error).filter(|e| !e.is_nan()) {
                Some(e) => Suggestion {
                    topic: "contact law".into(),
                    current,
                    suggested: if e <= threshold { "voigt" } else { "hertz-mindlin" }.into(),
                    because: format!(
                        "in {} the linear law's centroid rise differs from Hertz–Mindlin's by {e:.2e} d_m, {} the \
                         noise floor and tolerance {threshold:.2e} d_m",
                        sweep_path.display(),
                        if e <= threshold { "within" } else { "beyond" }
                    ),
                },
                None => impact_suggestion(case, config, current)?,
            }
        }
        None => impact_suggestion(case, config, current)?,
    })
}

/// Each force term on or off, from the force budget of a finished run of the case.
fn force_term_suggestions(run_dir: &Path) -> Result<Vec<Suggestion>> {
    let mut suggestions = Vec::new();
    let summary = crate::run::run_dir::read_summary(run_dir)?;
    match summary.map(|s| s.force_budget) {
        Some(classes) if !classes.is_empty() => {
            for (t, term) in classes[0].terms.iter().enumerate() {
                let name = term.term.as_str();
                if matches!(
                    name,
                    "buoyant_weight" | "net_contact" | "normal_contact" | "contact_torque"
                ) {
                    continue;
                }
                let of_weight: Vec<f64> = classes
                    .iter()
                    .map(|c| c.terms.get(t).map_or(0.0, |row| row.of_weight))
                    .collect();
                let largest = of_weight.iter().cloned().fold(0.0, f64::max);
                let active = term.active;
                let list = of_weight
                    .iter()
                    .map(|v| format!("{v:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let (suggested, verdict) = match (active, largest) {
                    (true, l) if l < NEGLIGIBLE => ("off", format!("below {NEGLIGIBLE} of every class's weight")),
                    (false, l) if l >= SIGNIFICANT => ("on", format!("at least {SIGNIFICANT} of a class's weight")),
                    _ => (if active { "on" } else { "off" }, "as the case has it".to_string()),
                };
                suggestions.push(Suggestion {
                    topic: format!("force term: {name}"),
                    current: if active { "on" } else { "off" }.into(),
                    suggested: suggested.into(),
                    because: format!(
                        "its mean over the buoyant weight per class is {list} in {}: {verdict}",
                        run_dir.join("summary.json").display()
                    ),
                });
            }
        }
        _ => suggestions.push(Suggestion {
            topic: "force terms".into(),
            current: "—".into(),
            suggested: "—".into(),
            because: format!(
                "no force budget in {}: run the case (`sheetflow run CASE`) and check again, or pass --run DIR",
                run_dir.join("summary.json").display()
            ),
        }),
    }
    Ok(suggestions)
}

/// The DEM time step against the largest the engine allows.
fn time_step_suggestion(case: &Case, config: &dem::Config) -> Result<Suggestion> {
    let probe = dem::World::new(config.clone(), case.particle_classes(), Default::default())?;
    let allowed = probe.stability().dt_allowed();
    let limit = probe.stability().limiting().dt_limit;
    Ok(Suggestion {
        topic: "DEM time step".into(),
        current: format!("{:.3e} s", config.dt),
        suggested: if config.dt < 0.5 * allowed {
            format!("{allowed:.3e} s")
        } else {
            format!("{:.3e} s", config.dt)
        },
        because: format!(
            "the engine's stable step is {limit:.3e} s ({} mode) and the safety factor {} allows {allowed:.3e} s; \
             `chart speed-accuracy --sweep dt` measures what a larger step costs in accuracy",
            probe.stability().limiting().label,
            case.stability.safety_factor
        ),
    })
}

/// The contact-law suggestion from the head-on impact of two grains of the smallest class at
/// U_max under both laws, each at its own allowed step.
fn impact_suggestion(case: &Case, config: &dem::Config, current: String) -> Result<Suggestion> {
    let smallest = case.smallest_class();
    let speed = case.flow.as_ref().map_or(0.1, |f| f.u_max);
    let measure = |law: LawName| -> Result<dem::verification::ImpactMeasure> {
        let mut c = case.clone();
        c.contact.law = law;
        c.time.dt = None;
        let mut cfg = c.engine_config()?;
        cfg.dt = cfg.dt.min(config.dt);
        Ok(head_on_impact(&cfg, &c.particle_classes(), smallest, speed))
    };
    let (linear, hertz) = (measure(LawName::Voigt)?, measure(LawName::HertzMindlin)?);
    let d = case.classes[smallest as usize].diameter;
    let e = |m: &dem::verification::ImpactMeasure| m.restitution.unwrap_or(0.0);
    Ok(Suggestion {
        topic: "contact law".into(),
        current,
        suggested: "run `sheetflow chart speed-accuracy --sweep contact` to decide".into(),
        because: format!(
            "two {} grains meeting at U_max = {speed} m/s overlap at most {:.3} d (Voigt, {}) against {:.3} d \
             (Hertz–Mindlin), restitution {:.3} against {:.3}; whether the bed feels that difference is measured by \
             the contact-law sweep",
            case.classes[smallest as usize].name,
            linear.peak_overlap / d,
            match case.contact.stiffness {
                StiffnessName::Paper => "stiffness at the reference load",
                StiffnessName::OwnLoad => "stiffness at the contact's own load",
                StiffnessName::Explicit => "given constants",
            },
            hertz.peak_overlap / d,
            e(&linear),
            e(&hertz)
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grain wholly inside a cell relaxes that cell alone at β/(ρ A Δy ω) and fills V/(A Δy)
    /// of it; one straddling a face splits both by its volume on either side (halves at its
    /// centre). Exact to round-off (1e-12 relative).
    #[test]
    fn relaxation_counts_each_grain_by_its_volume_in_each_cell() {
        let faces = [0.0, 0.01, 0.02, 0.04];
        let (density, area, omega, r, beta) = (1000.0, 0.05, 1.25, 2e-3, 0.3);
        let cells = relaxation(&faces, &[(0.005, r, beta)], density, area, omega);
        let volume = dem::particles::A3 * (2.0 * r).powi(3);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(cells[0].0, beta / (density * area * 0.01 * omega)), "{cells:?}");
        assert!(close(cells[0].1, volume / (area * 0.01)), "{cells:?}");
        assert_eq!((cells[1], cells[2]), ((0.0, 0.0), (0.0, 0.0)));
        let split = relaxation(&faces, &[(0.02, r, beta)], density, area, omega);
        assert!(close(split[1].0 * 0.01, split[2].0 * 0.02), "{split:?}");
        assert!(close(split[1].1 * 0.01 * area, 0.5 * volume), "{split:?}");
    }
}
