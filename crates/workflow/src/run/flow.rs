//! Column-only runs: `sheetflow run` on a case with a `[flow]` section and no grains runs the
//! built-in fluid column, writes its profiles and its per-period bed-shear summary, and
//! compares the last period with the closed form or formula that fits the case.

use crate::case::{
    BedMixingName, Case, ClosureName, DragTurbulenceName, FlowSpec, MeanFlowName, StratificationName, WallName,
};
use crate::files::write_atomically;
use crate::progress::Progress;
use crate::table::Csv;
use anyhow::Result;
use column::{BedMixing, Closure, Column, DragTurbulence, Drive, Forcing, Grid, MeanGradient, Stratification, Wall};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One period's bed shear.
#[derive(Clone, Debug, Serialize)]
pub struct PeriodRow {
    /// Period number, from 1.
    pub period: usize,
    /// Peak bed shear stress, Pa.
    pub peak_shear: f64,
    /// Wave friction factor f_w = 2 τ_max / (ρ U_max²).
    pub friction_factor: f64,
    /// Phase lead of τ_b over U∞, degrees.
    pub phase_lead_degrees: f64,
    /// Shields number of d_m, when d_m is known.
    pub shields: Option<f64>,
}

/// The reference the last period is compared with.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    /// What the reference is.
    pub source: String,
    /// Its friction factor.
    pub friction_factor: f64,
    /// The column's relative error against it.
    pub relative_error: f64,
}

/// What a column-only run writes to `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct FlowSummary {
    /// Case name.
    pub case: String,
    /// Output folder.
    pub out: PathBuf,
    /// Cells of the column.
    pub cells: usize,
    /// Thickness of the cell at the bed, m.
    pub first_cell: f64,
    /// Each period's bed shear.
    pub periods: Vec<PeriodRow>,
    /// The last period against its reference, where the case has one.
    pub reference: Option<Reference>,
    /// Wall time of the run, s.
    pub wall_seconds: f64,
    /// Wall time per period, ms.
    pub ms_per_period: f64,
}

/// The equivalent roughness k_s of the case's bed, m.
fn roughness(case: &Case, flow: &FlowSpec) -> f64 {
    flow.roughness.unwrap_or_else(|| case.mean_diameter())
}

/// The zero z₀ of the rough wall's log law above the column's bottom, m: C_s k_s/E, which
/// OpenFOAM's `nutkRoughWallFunction` gives in the fully rough regime (Nikuradse's k_s/30 at
/// the default C_s = E/30; docs/physics.md §5).
pub fn log_law_zero(case: &Case, flow: &FlowSpec) -> f64 {
    flow.roughness_constant * roughness(case, flow) / column::Constants::default().e
}

/// The column of a `[flow]` section.
pub fn build_column(case: &Case, flow: &FlowSpec) -> Column {
    let rough = flow.wall == WallName::Rough && flow.closure == ClosureName::KEpsilon;
    let first = flow.first_cell.unwrap_or(if rough {
        roughness(case, flow)
    } else {
        flow.height / 100.0
    });
    let grid = match flow.cells {
        Some(n) => Grid::stretched(flow.height, n, flow.grading),
        None => Grid::from_first_cell(flow.height, first, flow.grading),
    };
    let closure = match (flow.closure, flow.wall) {
        (ClosureName::Laminar, _) => Closure::Laminar,
        (ClosureName::KEpsilon, WallName::Smooth) => Closure::KEpsilon(Wall::Smooth),
        (ClosureName::KEpsilon, WallName::Rough) => Closure::KEpsilon(Wall::Rough {
            roughness: roughness(case, flow),
            constant: flow.roughness_constant,
        }),
    };
    let drive = if flow.current != 0.0 {
        Drive::MeanVelocity(flow.current)
    } else {
        Drive::Pressure(flow.forcing())
    };
    Column::new(grid, case.fluid.kinematic_viscosity, closure, drive)
}

/// Runs a one-way `column` alone for `seconds` (whole steps of `dt` s, the run's fluid step)
/// and sets its clock back to zero, where the grains start (`flow.spin_up`: a steady current
/// grown over the column before the grains feel it; docs/physics.md §5).
pub fn spin_up(column: &mut Column, seconds: f64, dt: f64) {
    if seconds <= 0.0 {
        return;
    }
    for _ in 0..(seconds / dt).round() as u64 {
        column.step(dt);
    }
    let mut state = column.state();
    state.time = 0.0;
    column.restore(state).expect("a column's own state fits it");
}

/// A fresh one-way column's start, at the fluid step `dt` (s), for a run of `periods`
/// periods: the current grown alone (`flow.spin_up`) and the wave started on its gradient,
/// or, with `flow.mean_flow = "held"`, on the held mean flow's gradients ([`held_gradients`]).
pub fn start_flow(column: &mut Column, flow: &FlowSpec, dt: f64, periods: usize) {
    spin_up(column, flow.spin_up, dt);
    if flow.u_max == 0.0 {
        return;
    }
    if flow.mean_flow == MeanFlowName::Held {
        let gradients = held_gradients(column, flow, dt, periods.max(1));
        column.drive_by(wave_forcing(flow, MeanGradient::PerPeriod(gradients.into())));
    } else if flow.current != 0.0 {
        column.ride_wave_on_current(flow.u_max, flow.period, flow.wave());
    }
}

/// The wave's forcing with the mean gradient `mean`.
fn wave_forcing(flow: &FlowSpec, mean: MeanGradient) -> Forcing {
    Forcing::Oscillatory {
        u_max: flow.u_max,
        period: flow.period,
        wave: flow.wave(),
        mean_gradient: mean,
    }
}

/// The held mean flow (`flow.mean_flow = "held"`, a U-tube tunnel's net flow held): for each
/// of `periods` periods in turn, the constant mean gradient G_n (m/s²) that, added to the
/// wave's dU∞/dt, makes the column's depth-mean velocity average to `flow.current` (0 for a
/// wave alone) over that period. Each G_n is found on copies of `column` at the period's
/// start (stepped at `dt`, s) by the secant method, from the period before's (a current's own
/// gradient, or 0, for the first), to 1e-5 of U_max (or the best of 20 tries).
pub fn held_gradients(column: &Column, flow: &FlowSpec, dt: f64, periods: usize) -> Vec<f64> {
    let steps = (flow.period / dt).round() as usize;
    let mut at = column.clone();
    let mut gradients: Vec<f64> = Vec::with_capacity(periods);
    let mut guess = column.state().gradient;
    for _ in 0..periods {
        let run = |gradient: f64| {
            let mut c = at.clone();
            let mut g = gradients.clone();
            g.push(gradient);
            c.drive_by(wave_forcing(flow, MeanGradient::PerPeriod(g.into())));
            let mut mean = 0.0;
            for _ in 0..steps {
                c.step(dt);
                mean += c.mean_velocity() / steps as f64;
            }
            (mean - flow.current, c)
        };
        let (mut g0, (mut f0, c0)) = (guess, run(guess));
        let mut best = (g0, f0, c0);
        // Without friction a gradient G adds G t to the velocity, G T/2 to a period's mean:
        // the first secant step's slope.
        let mut g1 = g0 - f0 / (0.5 * flow.period);
        for _ in 0..20 {
            if best.1.abs() <= 1e-5 * flow.u_max || !g1.is_finite() {
                break;
            }
            let (f1, c1) = run(g1);
            if f1.is_finite() && f1.abs() < best.1.abs() {
                best = (g1, f1, c1);
            }
            if f1 == f0 {
                break;
            }
            let next = g1 - f1 * (g1 - g0) / (f1 - f0);
            (g0, f0, g1) = (g1, f1, next);
        }
        let (g0, _, c0) = best;
        gradients.push(g0);
        at = c0;
        guess = g0;
    }
    gradients
}

/// The two-way column through the bed (docs/physics.md §5): from the bed wall at y = 0 to
/// `flow.height` above the bed surface `surface` (m, the surface grains' mean centre), in
/// uniform cells `coupling.bed_cell` d thick up to one d_m above the surface, then growing by
/// `flow.grading`. The bed wall is the flume's smooth floor: with k–ε, a smooth wall function
/// there; the bed's roughness is the grains' drag. Inside the bed, the mixing of
/// `coupling.bed_mixing`; the drag's sink on k and ε of `coupling.drag_turbulence`; the
/// suspension's buoyancy flux of `coupling.stratification`.
pub fn build_bed_column(case: &Case, flow: &FlowSpec, surface: f64) -> Column {
    let c = &case.coupling;
    let grid = Grid::through_bed(
        surface + case.mean_diameter(),
        c.bed_cell * case.reference_diameter(),
        surface + flow.height,
        flow.grading,
    );
    let closure = match flow.closure {
        ClosureName::Laminar => Closure::Laminar,
        ClosureName::KEpsilon => Closure::KEpsilon(Wall::Smooth),
    };
    let mut column = Column::new(
        grid,
        case.fluid.kinematic_viscosity,
        closure,
        Drive::Pressure(flow.forcing()),
    );
    column.set_bed_mixing(match c.bed_mixing {
        BedMixingName::Damped => BedMixing::Damped {
            packed: c.packed_fluid_fraction,
        },
        BedMixingName::Free => BedMixing::Free,
    });
    column.set_drag_turbulence(match c.drag_turbulence {
        DragTurbulenceName::Damped => DragTurbulence::Damped {
            inertia_ratio: case.grains.density / case.fluid.density + case.fluid.added_mass_coefficient,
        },
        DragTurbulenceName::Ignored => DragTurbulence::Ignored,
    });
    column.set_stratification(match c.stratification {
        StratificationName::Damped => Stratification::Damped {
            reduced_gravity: (case.grains.density / case.fluid.density - 1.0) * case.domain.gravity,
        },
        StratificationName::Ignored => Stratification::Ignored,
    });
    column
}

/// The friction factor the last period is held against: Stokes' closed form
/// f_w = 2√2 ν/(δ U_max) for a laminar column, Tanaka & Thu (1994) for a rough turbulent one.
fn reference(case: &Case, flow: &FlowSpec) -> Option<(String, f64)> {
    let nu = case.fluid.kinematic_viscosity;
    let sine =
        flow.shape == crate::case::ShapeName::Sine && flow.current == 0.0 && flow.mean_flow == MeanFlowName::Free;
    if !sine {
        return None;
    }
    match (flow.closure, flow.wall) {
        (ClosureName::Laminar, _) => Some((
            "Stokes' second problem".into(),
            column::analytic::stokes_friction_factor(flow.u_max, flow.period, nu),
        )),
        (ClosureName::KEpsilon, WallName::Rough) => Some((
            "Tanaka & Thu (1994)".into(),
            column::analytic::tanaka_thu(flow.u_max, flow.period, roughness(case, flow)),
        )),
        (ClosureName::KEpsilon, WallName::Smooth) => None,
    }
}

/// Runs the case's column and writes `profiles.csv`, `periods.json` and `summary.json` into
/// `out`.
pub fn run(case: &Case, flow: &FlowSpec, out: &Path, progress: &Progress) -> Result<FlowSummary> {
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    let mut column = build_column(case, flow);
    start_flow(
        &mut column,
        flow,
        flow.period / flow.steps_per_period as f64,
        flow.periods,
    );
    let mut csv = Csv::new(PROFILE_COLUMNS);
    let rows = run_periods(case, flow, &mut column, &mut csv, progress);
    let last = rows.last().expect("at least one period");
    let reference = reference(case, flow).map(|(source, f)| Reference {
        relative_error: last.friction_factor / f - 1.0,
        source,
        friction_factor: f,
    });
    let wall_seconds = started.elapsed().as_secs_f64();
    let summary = FlowSummary {
        case: case.name().into(),
        out: out.to_path_buf(),
        cells: column.grid().len(),
        first_cell: column.grid().first_width(),
        periods: rows,
        reference,
        wall_seconds,
        ms_per_period: 1000.0 * wall_seconds / flow.periods as f64,
    };
    csv.write(&out.join("profiles.csv"))?;
    write_atomically(&out.join("periods.json"), &serde_json::to_vec_pretty(&summary.periods)?)?;
    write_atomically(&out.join("summary.json"), &serde_json::to_vec_pretty(&summary)?)?;
    Ok(summary)
}

/// The columns of profiles.csv.
const PROFILE_COLUMNS: [&str; 8] = [
    "time_s",
    "phase_deg",
    "cell",
    "y_m",
    "u_m_s",
    "k_m2_s2",
    "epsilon_m2_s3",
    "nu_t_m2_s",
];

/// Runs `column` over the flow's periods, its profile into `csv` at each output, and
/// returns each period's statistics (peak bed shear in Pa, f_w, phase lead, and the Shields
/// number where the case gives a grain size).
fn run_periods(
    case: &Case,
    flow: &FlowSpec,
    column: &mut Column,
    csv: &mut Csv,
    progress: &Progress,
) -> Vec<PeriodRow> {
    let rho = case.fluid.density;
    let dm = case
        .grains
        .mean_diameter
        .or((!case.classes.is_empty()).then(|| case.mean_diameter()));
    let per_output = flow.steps_per_period / flow.outputs_per_period;
    let bar = progress.bar(
        &format!("column, {} cells", column.grid().len()),
        flow.period * flow.periods as f64,
    );
    let mut rows = Vec::new();
    for period in 1..=flow.periods {
        let stats = column
            .run_period_observed(flow.steps_per_period, |c, step| {
                if step.is_multiple_of(per_output) {
                    write_profile(csv, c, flow.period);
                }
            })
            .expect("a [flow] column is driven by an oscillatory forcing");
        bar.update(
            column.time(),
            &format!("period {period} of {}: f_w {:.4}", flow.periods, stats.friction_factor),
        );
        rows.push(PeriodRow {
            period,
            peak_shear: rho * stats.peak_shear,
            friction_factor: stats.friction_factor,
            phase_lead_degrees: stats.phase_lead.to_degrees(),
            shields: dm.map(|d| stats.shields(case.grains.density / rho, case.domain.gravity, d)),
        });
    }
    bar.finish("column done");
    rows
}

fn write_profile(csv: &mut Csv, column: &Column, period: f64) {
    let (u, k, eps) = column.fields();
    let nu_t = column.eddy_viscosity();
    let phase = 360.0 * (column.time() / period).fract();
    for (i, &y) in column.grid().centres.iter().enumerate() {
        let (ki, ei) = (k.get(i).copied().unwrap_or(0.0), eps.get(i).copied().unwrap_or(0.0));
        csv.row([
            format!("{:.6}", column.time()),
            format!("{phase:.1}"),
            i.to_string(),
            format!("{y:.6e}"),
            format!("{:.6e}", u[i]),
            format!("{ki:.6e}"),
            format!("{ei:.6e}"),
            format!("{:.6e}", nu_t[i]),
        ]);
    }
}

#[cfg(test)]
mod tests {
    //! The held mean flow against its definition: on the paper's column under the
    //! velocity-skewed wave (400 steps a period, four periods from rest), the gradients found
    //! make each period's mean of the depth-mean velocity vanish to 1e-4 of U_max (the search's
    //! 1e-5, and the half step at each period's end that meets the next period's gradient),
    //! while the free mean flow's is beyond 1e-2 of U_max in every period (the control: the
    //! drift the gradients remove).

    use super::*;

    /// Each period's mean of the depth-mean velocity, over U_max, for four periods.
    fn period_means(mean_flow: &str) -> Vec<f64> {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/column.toml")).unwrap();
        let keys = format!(
            "u_max = 0.85\nshape = \"skewed\"\nnonlinearity = 0.5\nskew_phase = -90.0\nmean_flow = \"{mean_flow}\"\n"
        );
        let case = Case::parse(&text.replacen("u_max = 0.85\n", &keys, 1)).unwrap();
        let flow = case.flow.clone().unwrap();
        let (steps, dt) = (400, flow.period / 400.0);
        let mut column = build_column(&case, &flow);
        start_flow(&mut column, &flow, dt, 4);
        (0..4)
            .map(|_| {
                (0..steps)
                    .map(|_| {
                        column.step(dt);
                        column.mean_velocity()
                    })
                    .sum::<f64>()
                    / (steps as f64 * flow.u_max)
            })
            .collect()
    }

    #[test]
    fn a_held_mean_flow_has_no_net_flow_in_any_period_and_a_free_one_drifts() {
        let held = period_means("held");
        let free = period_means("free");
        assert!(held.iter().all(|m| m.abs() < 1e-4), "held: {held:?}");
        assert!(free.iter().all(|m| *m < -1e-2), "free: {free:?}");
    }
}
