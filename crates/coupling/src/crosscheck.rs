//! The cross-check of the built-in column against OpenFOAM on the same problem: the same
//! cells, closure, constants, forcing and initial state, run for the same steps, then
//! compared over the last period: velocity and k profiles at evenly spaced phases, and the
//! bed shear of every step (friction factor, phase lead).

use crate::openfoam::case::{cell_zones, implicit_sink, ColumnCase, ColumnResult, Extras, InitialState};
use crate::openfoam::{FoamError, Installation};
use column::{Closure, Column, Forcing};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;
use std::time::{Duration, Instant};

/// What to run.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The built-in column in its initial state (its forcing must be oscillatory).
    pub column: Column,
    /// Periods to run; the last is compared.
    pub periods: usize,
    /// Steps per period (both models).
    pub steps_per_period: usize,
    /// Phases compared in the last period (8: every 45°); must divide the steps.
    pub phases: usize,
    /// A fixed implicit momentum sink −S u per cell, S in 1/s, in both models (the two-way
    /// terms OpenFOAM has: a bed's linearised drag, fluid fraction 1); empty for none.
    pub sinks: Vec<f64>,
}

impl Setup {
    /// The built-in column as it starts, with the sinks in place.
    pub fn builtin(&self) -> Column {
        let mut column = self.column.clone();
        if !self.sinks.is_empty() {
            column.set_sources(&vec![0.0; self.sinks.len()], &self.sinks);
        }
        column
    }
}

/// The velocity and k of both models at one phase of the last period.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseProfiles {
    /// The phase ωt of the free stream, degrees (0 at its zero up-crossing).
    pub phase_degrees: f64,
    /// Velocity per cell, built-in, m/s.
    pub builtin_u: Vec<f64>,
    /// Velocity per cell, OpenFOAM, m/s.
    pub foam_u: Vec<f64>,
    /// k per cell, built-in, m²/s² (empty when laminar).
    pub builtin_k: Vec<f64>,
    /// k per cell, OpenFOAM (empty when laminar).
    pub foam_k: Vec<f64>,
}

impl PhaseProfiles {
    /// max |Δu| over the cells, m/s.
    pub fn max_velocity_difference(&self) -> f64 {
        max_difference(&self.builtin_u, &self.foam_u)
    }

    /// max |Δk| over the cells, m²/s².
    pub fn max_k_difference(&self) -> f64 {
        max_difference(&self.builtin_k, &self.foam_k)
    }
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The bed shear over a period: its peak and phase.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearStats {
    /// max |τ_b|/ρ, m²/s².
    pub peak: f64,
    /// f_w = 2 max|τ_b| / (ρ U_max²).
    pub friction_factor: f64,
    /// Phase lead of τ_b's first harmonic over U∞ = U_max sin ωt, degrees.
    pub phase_lead_degrees: f64,
    /// The crest's peak, max τ_b/ρ (onshore, positive), m²/s².
    #[serde(default)]
    pub crest: f64,
    /// The trough's peak, min τ_b/ρ (offshore, negative), m²/s².
    #[serde(default)]
    pub trough: f64,
}

/// f_w and the phase lead of a bed-shear series `shear` (τ_b/ρ, m²/s²) sampled at `times`
/// over whole periods of U∞ = U_max sin(2πt/T); the first harmonic by the rectangle rule
/// over the samples (exact for evenly spaced samples over whole periods).
pub fn shear_stats(times: &[f64], shear: &[f64], u_max: f64, period: f64) -> ShearStats {
    let omega = 2.0 * PI / period;
    let (mut peak, mut c, mut s) = (0.0f64, 0.0, 0.0);
    let (mut crest, mut trough) = (0.0f64, 0.0f64);
    for (&t, &tau) in times.iter().zip(shear) {
        peak = peak.max(tau.abs());
        crest = crest.max(tau);
        trough = trough.min(tau);
        c += tau * (omega * t).cos();
        s += tau * (omega * t).sin();
    }
    let lead = c.atan2(s);
    ShearStats {
        peak,
        friction_factor: 2.0 * peak / (u_max * u_max),
        phase_lead_degrees: ((lead + PI).rem_euclid(2.0 * PI) - PI).to_degrees(),
        crest,
        trough,
    }
}

/// The bed shear of both models over the last period.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShearSeries {
    /// Times, s.
    pub times: Vec<f64>,
    /// τ_b/ρ, built-in, m²/s².
    pub builtin: Vec<f64>,
    /// τ_b/ρ, OpenFOAM, m²/s².
    pub foam: Vec<f64>,
}

/// The outcome of a cross-check.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Comparison {
    /// U_max, m/s.
    pub u_max: f64,
    /// T, s.
    pub period: f64,
    /// Cell centres, m.
    pub centres: Vec<f64>,
    /// The profiles at each compared phase of the last period.
    pub phases: Vec<PhaseProfiles>,
    /// The bed shear over the last period.
    pub shear: ShearSeries,
    /// The built-in's f_w and phase lead.
    pub builtin: ShearStats,
    /// OpenFOAM's.
    pub foam: ShearStats,
    /// Wall time of the built-in column, s.
    pub builtin_seconds: f64,
    /// Wall time of pimpleFoam (meshing and reading excluded), s.
    pub foam_seconds: f64,
    /// Wall time of meshing and reading back, s.
    pub foam_other_seconds: f64,
}

impl Comparison {
    /// max over phases and cells of |Δu| / U_max.
    pub fn velocity_error(&self) -> f64 {
        self.phases
            .iter()
            .map(PhaseProfiles::max_velocity_difference)
            .fold(0.0, f64::max)
            / self.u_max
    }

    /// max over phases and cells of |Δk| over the largest k of OpenFOAM's profiles (0 when
    /// laminar).
    pub fn k_error(&self) -> f64 {
        let peak = self
            .phases
            .iter()
            .flat_map(|p| p.foam_k.iter())
            .fold(0.0f64, |m, &k| m.max(k));
        if peak == 0.0 {
            return 0.0;
        }
        self.phases
            .iter()
            .map(PhaseProfiles::max_k_difference)
            .fold(0.0, f64::max)
            / peak
    }

    /// The built-in's f_w relative to OpenFOAM's, minus one.
    pub fn friction_factor_error(&self) -> f64 {
        self.builtin.friction_factor / self.foam.friction_factor - 1.0
    }

    /// The built-in's crest peak of τ_b relative to OpenFOAM's, minus one (0 where neither
    /// model's shear is ever positive).
    pub fn crest_error(&self) -> f64 {
        peak_error(self.builtin.crest, self.foam.crest)
    }

    /// The built-in's trough peak of τ_b relative to OpenFOAM's, minus one (0 where neither
    /// model's shear is ever negative: a current that outruns the wave).
    pub fn trough_error(&self) -> f64 {
        peak_error(self.builtin.trough, self.foam.trough)
    }

    /// The built-in's phase lead minus OpenFOAM's, degrees.
    pub fn phase_lead_difference(&self) -> f64 {
        self.builtin.phase_lead_degrees - self.foam.phase_lead_degrees
    }
}

/// `builtin / foam − 1` of two peaks of the same sign, 0 where both are 0.
fn peak_error(builtin: f64, foam: f64) -> f64 {
    if builtin == 0.0 && foam == 0.0 {
        0.0
    } else {
        builtin / foam - 1.0
    }
}

/// The OpenFOAM case of the same problem as `setup`.
pub fn foam_case(setup: &Setup) -> ColumnCase {
    let c = &setup.column;
    let forcing = c
        .forcing()
        .cloned()
        .expect("the cross-check needs a pressure-driven column");
    let Forcing::Oscillatory { period, .. } = forcing else {
        panic!("the cross-check needs an oscillatory forcing");
    };
    let (u, k, epsilon) = c.fields();
    ColumnCase {
        grid: c.grid().clone(),
        viscosity: c.viscosity(),
        closure: c.closure(),
        constants: *c.constants(),
        forcing,
        dt: period / setup.steps_per_period as f64,
        steps: setup.periods * setup.steps_per_period,
        write_every: setup.steps_per_period / setup.phases,
        initial: InitialState {
            u: u.to_vec(),
            k: k.to_vec(),
            epsilon: epsilon.to_vec(),
        },
    }
}

/// Runs both models (OpenFOAM in the case folder `dir`) and compares them.
pub fn run(setup: &Setup, foam: &Installation, dir: &Path, timeout: Duration) -> Result<Comparison, FoamError> {
    assert!(
        setup.phases > 0 && setup.steps_per_period.is_multiple_of(setup.phases) && setup.periods > 0,
        "whole steps per phase and at least one period"
    );
    let case = foam_case(setup);
    let sources: String = setup
        .sinks
        .iter()
        .enumerate()
        .filter(|(_, &s)| s > 0.0)
        .map(|(i, &s)| implicit_sink(i, s))
        .collect::<Result<_, _>>()?;
    case.write_with(
        dir,
        &Extras {
            sources,
            ..Extras::default()
        },
    )?;
    let zones = dir.join("system/topoSetDict");
    if setup.sinks.is_empty() {
        let _ = std::fs::remove_file(&zones);
    } else {
        std::fs::write(&zones, cell_zones(&case.grid)?).map_err(|error| FoamError::Io {
            path: zones.clone(),
            error,
        })?;
    }
    let result = case.run(foam, dir, timeout)?;
    Ok(compare(setup, &case, &result))
}

/// Runs the built-in column of `setup` and compares it with OpenFOAM's `result` of `case`.
pub fn compare(setup: &Setup, case: &ColumnCase, result: &ColumnResult) -> Comparison {
    let Forcing::Oscillatory { u_max, period, .. } = case.forcing else {
        unreachable!("foam_case checked the forcing");
    };
    let turbulent = matches!(case.closure, Closure::KEpsilon(_));
    let started = Instant::now();
    let mut column = setup.builtin();
    let (n, last) = (setup.steps_per_period, setup.periods - 1);
    let every = n / setup.phases;
    let mut builtin_shear = Vec::with_capacity(n);
    let mut snapshots = Vec::new();
    for step in 1..=setup.periods * n {
        column.step(case.dt);
        if step > last * n {
            builtin_shear.push(column.wall_shear());
            if (step - last * n).is_multiple_of(every) {
                let (u, k, _) = column.fields();
                snapshots.push((u.to_vec(), k.to_vec()));
            }
        }
    }
    let builtin_seconds = started.elapsed().as_secs_f64();
    let times: Vec<f64> = (1..=n).map(|s| (last * n + s) as f64 * case.dt).collect();
    let foam_shear = result.wall.shear[last * n..last * n + n].to_vec();
    let phases = snapshots
        .into_iter()
        .enumerate()
        .map(|(j, (builtin_u, builtin_k))| {
            let step = last * n + (j + 1) * every;
            let foam = &result.profiles[step / case.write_every - 1];
            debug_assert!((foam.time - step as f64 * case.dt).abs() < 1e-6 * case.dt.max(1.0));
            PhaseProfiles {
                phase_degrees: 360.0 * ((j + 1) * every) as f64 / n as f64,
                builtin_u,
                foam_u: foam.u.clone(),
                builtin_k: if turbulent { builtin_k } else { Vec::new() },
                foam_k: foam.k.clone(),
            }
        })
        .collect();
    Comparison {
        u_max,
        period,
        centres: result.centres.clone(),
        phases,
        builtin: shear_stats(&times, &builtin_shear, u_max, period),
        foam: shear_stats(&times, &foam_shear, u_max, period),
        shear: ShearSeries {
            times,
            builtin: builtin_shear,
            foam: foam_shear,
        },
        builtin_seconds,
        foam_seconds: result.solver_seconds,
        foam_other_seconds: result.other_seconds,
    }
}
