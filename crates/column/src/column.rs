//! The column: the unsteady 1-D momentum equation
//! ∂u/∂t = −(1/ρ) ∂p/∂x + ∂/∂y ((ν + ν_t) ∂u/∂y) + S, by cell-centred finite volumes, with
//! either no turbulence model (laminar: no slip at the bed, second order in space and time by
//! Crank–Nicolson) or the standard k–ε model (Launder & Spalding 1974; C_μ 0.09, C₁ 1.44,
//! C₂ 1.92, σ_k 1.0, σ_ε 1.3), the paper's closure for the oscillatory boundary layer
//! (Harada & Gotoh §3.3, docs/physics.md §5). S is an optional per-cell momentum source of the
//! coupling, semi-implicit: S = S_e − S_i u.
//!
//! The discretisation follows OpenFOAM's `kEpsilon` with wall functions (v1912), so that the
//! cross-check against it (`sheetflow validate fluid`) compares the same equations:
//! - bed: the wall viscosity ν_w of `nutkWallFunction` (smooth: ν(y⁺κ/ln(E y⁺) − 1) above
//!   OpenFOAM's y⁺_lam ≈ 11.53, else 0) or `nutkRoughWallFunction` (E divided by the roughness
//!   function of k_s⁺ and C_s, limited to between half and twice its previous value), with
//!   y⁺ = C_μ^¼ √k_P y_P/ν; τ_w/ρ = (ν + ν_w) u_P/y_P. `epsilonWallFunction`: the first
//!   cell's ε is fixed at C_μ^¾ k_P^(3/2)/(κ y_P) and its production is τ_w C_μ^¼ √k_P/(κ y_P).
//! - interior: linear interpolation of the diffusivities to the faces, production
//!   ν_t (∂u/∂y)² with the Gauss-linear cell gradient (symmetry at the top);
//! - order within a step: momentum, then ε, then k with the new ε, then ν_t and ν_w;
//! - top: symmetry.
//!
//! Time: momentum by Crank–Nicolson with ν_t lagged, k and ε by implicit Euler with their
//! sinks implicit (source linearisation), which keeps both positive by construction (the
//! matrices are M-matrices and the right-hand sides positive). OpenFOAM's case uses backward
//! differences; the cross-check reports what that difference amounts to.

use crate::grid::{lerp, Grid};
use crate::tridiagonal;
use crate::wave::Wave;
use std::f64::consts::PI;
use std::sync::Arc;

/// The uniform pressure gradient that drives the column.
#[derive(Clone, Debug, PartialEq)]
pub enum Forcing {
    /// −(1/ρ) ∂p/∂x = dU∞/dt + G_c, so that the free stream follows the wave's U∞(t), U_max
    /// sin(2πt/T) for the paper's, on the current that the constant G_c drives (docs/physics.md
    /// §5).
    Oscillatory {
        /// Velocity amplitude U_max (U_w of a skewed wave), m/s.
        u_max: f64,
        /// Period T, s.
        period: f64,
        /// The free stream's shape.
        wave: Wave,
        /// The mean pressure gradient G added to the wave's, m/s²: a current's own (the
        /// gradient that held its depth-mean velocity when it ran alone), or the held mean
        /// flow's, period by period.
        mean_gradient: MeanGradient,
    },
    /// A constant −(1/ρ) ∂p/∂x, m/s² (channel checks).
    Steady {
        /// The kinematic pressure gradient, m/s².
        gradient: f64,
    },
}

impl Forcing {
    /// The kinematic pressure gradient −(1/ρ) ∂p/∂x at time `t`, m/s².
    pub fn acceleration(&self, t: f64) -> f64 {
        match self {
            Forcing::Oscillatory {
                u_max,
                period,
                wave,
                mean_gradient,
            } => wave.acceleration(*u_max, *period, t) + mean_gradient.at(t, *period),
            Forcing::Steady { gradient } => *gradient,
        }
    }

    /// The wave's free-stream velocity U∞(t), m/s (oscillatory forcing only; without the
    /// current the mean gradient drives, which is not given in closed form).
    pub fn free_stream(&self, t: f64) -> Option<f64> {
        match self {
            Forcing::Oscillatory {
                u_max, period, wave, ..
            } => Some(wave.velocity(*u_max, *period, t)),
            Forcing::Steady { .. } => None,
        }
    }
}

/// The mean pressure gradient G under a wave, m/s².
#[derive(Clone, Debug, PartialEq)]
pub enum MeanGradient {
    /// The same G throughout (0 for the paper's wave; a current's own gradient).
    Constant(f64),
    /// G of each period in turn, from t = 0 (the last held after the schedule's end): the
    /// held mean flow, each period's G the one that makes that period's depth-mean velocity
    /// average to the target.
    PerPeriod(Arc<[f64]>),
}

impl MeanGradient {
    /// G at time `t` (s) of a wave of period `period` (s), m/s².
    pub fn at(&self, t: f64, period: f64) -> f64 {
        match self {
            MeanGradient::Constant(g) => *g,
            MeanGradient::PerPeriod(g) => {
                let n = ((t / period).max(0.0).floor() as usize).min(g.len() - 1);
                g[n]
            }
        }
    }
}

/// The turbulence closure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Closure {
    /// No turbulence model: molecular viscosity and no slip at the bed.
    Laminar,
    /// The standard k–ε model with wall functions at the bed.
    KEpsilon(Wall),
}

/// The model constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constants {
    /// C_μ.
    pub c_mu: f64,
    /// C₁.
    pub c1: f64,
    /// C₂.
    pub c2: f64,
    /// σ_k.
    pub sigma_k: f64,
    /// σ_ε.
    pub sigma_eps: f64,
    /// von Kármán's κ.
    pub kappa: f64,
    /// The smooth-wall log-law constant E.
    pub e: f64,
}

impl Constants {
    /// The y⁺ where the viscous sublayer u⁺ = y⁺ meets the log law u⁺ = ln(E y⁺)/κ,
    /// found as OpenFOAM's `nutWallFunction::yPlusLam` finds it: ten fixed-point iterations
    /// from 11 (≈ 11.53 with the default κ and E).
    pub fn y_plus_lam(&self) -> f64 {
        let mut y = 11.0f64;
        for _ in 0..10 {
            y = (self.e * y).max(1.0).ln() / self.kappa;
        }
        y
    }
}

impl Default for Constants {
    fn default() -> Self {
        Constants {
            c_mu: 0.09,
            c1: 1.44,
            c2: 1.92,
            sigma_k: 1.0,
            sigma_eps: 1.3,
            kappa: 0.41,
            e: 9.8,
        }
    }
}

/// The bed as the wall functions see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wall {
    /// A hydraulically smooth wall.
    Smooth,
    /// A rough wall of equivalent sand roughness k_s, m, with OpenFOAM's
    /// `nutkRoughWallFunction` roughness function (Cebeci & Bradshaw's fit).
    Rough {
        /// k_s, m.
        roughness: f64,
        /// The roughness constant C_s. In the fully rough regime the wall law is
        /// u/u* = ln(E y / (C_s k_s))/κ: C_s = E/30 gives Nikuradse's z₀ = k_s/30
        /// ([`Wall::NIKURADSE`]), OpenFOAM's usual 0.5 gives z₀ = k_s/19.6.
        constant: f64,
    },
}

impl Wall {
    /// C_s = E/30 with E = 9.8: the fully rough log law u/u* = ln(30 y/k_s)/κ
    /// (Nikuradse, z₀ = k_s/30), the roughness length of Tanaka & Thu's friction factor.
    pub const NIKURADSE: f64 = 9.8 / 30.0;

    /// A rough wall of roughness `roughness` (m) with Nikuradse's z₀ = k_s/30.
    pub fn nikuradse(roughness: f64) -> Self {
        Wall::Rough {
            roughness,
            constant: Self::NIKURADSE,
        }
    }
}

/// How the k–ε closure treats the fluid inside a bed, where a two-way column reaches through
/// the grains to the bed wall (docs/physics.md §5). Both keep the fluid fraction α in the
/// k and ε equations as in the momentum equation,
/// α ∂k/∂t = ∂/∂y (α (ν + ν_t/σ_k) ∂k/∂y) + α (P − ε), and likewise for ε; they differ in
/// what limits the eddies in the pores.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BedMixing {
    /// Nothing else: the eddies the model computes mix the pores as they mix clear fluid.
    Free,
    /// The eddy viscosity damped as the pores close, ν_t D(α) with
    /// D = clamp((α − α_p)/(1 − α_p), 0, 1): no turbulent mixing in a bed packed to α_p,
    /// full mixing in clear fluid. The pores are smaller than the eddies of the flow above;
    /// this is the damping of the mixing by the solid fraction that Yade's HydroForceEngine
    /// (Maurin et al. 2015, after Li & Sawamoto 1995) applies to its mixing length, here
    /// applied to ν_t.
    Damped {
        /// The fluid fraction α_p of the packed bed, where the mixing stops.
        packed: f64,
    },
}

impl BedMixing {
    /// The factor D(α) on the eddy viscosity at fluid fraction `alpha`.
    pub fn damping(&self, alpha: f64) -> f64 {
        match *self {
            BedMixing::Free => 1.0,
            BedMixing::Damped { packed } => ((alpha - packed) / (1.0 - packed)).clamp(0.0, 1.0),
        }
    }
}

/// How the grains' drag acts on the turbulence of a two-way column. Grains that do not
/// follow the eddies drag the fluid's fluctuations down, as they drag its mean motion: the
/// two-phase k–ε of sheet-flow models (Hsu et al. 2004; Cheng et al. 2017, SedFoam 2.0,
/// eqs. 10–11) carries a sink 2 K (1 − t_mf) k in the k equation and C₃ε times the same
/// rate on ε. Here the rate, per unit mixture volume, is r = 2 (1 − t_mf) S_i with S_i the
/// coupling's implicit drag source (Σβ/(ρV), 1/s), so that
/// α ∂k/∂t = … − r k and α ∂ε/∂t = … − C₃ε r ε, consistent with the drag's α S_i u sink on the
/// momentum of form A. t_mf = exp(−B St) is how far the grains follow the eddies, with
/// St = t_p/t_l the ratio of the grains' response time t_p = φ (σ + C_M ρ)/(ρ S_i) (φ the
/// solid fraction) to the eddies' time t_l = k/(6ε).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DragTurbulence {
    /// The drag acts on the mean flow only (the clear-fluid k–ε).
    Ignored,
    /// The sink above, with SedFoam's constants B = 0.25 and C₃ε = 1.2.
    Damped {
        /// (σ + C_M ρ)/ρ: the grains' density with their added mass over the fluid's.
        inertia_ratio: f64,
    },
}

impl DragTurbulence {
    /// Cheng et al.'s (2017) B in t_mf = exp(−B St).
    pub const B: f64 = 0.25;
    /// Cheng et al.'s (2017) C₃ε on the ε sink.
    pub const C3: f64 = 1.2;

    /// The sink rate r (1/s, per unit mixture volume) of a cell of fluid fraction `alpha`
    /// with k, ε and the drag's implicit source `s_i` (1/s).
    pub fn rate(&self, alpha: f64, k: f64, eps: f64, s_i: f64) -> f64 {
        match *self {
            DragTurbulence::Ignored => 0.0,
            _ if s_i <= 0.0 || k <= 0.0 || eps <= 0.0 => 0.0,
            DragTurbulence::Damped { inertia_ratio } => {
                let response = (1.0 - alpha) * inertia_ratio / s_i;
                let eddy = k / (6.0 * eps);
                2.0 * (1.0 - (-Self::B * response / eddy).exp()) * s_i
            }
        }
    }
}

/// How a suspension's density gradient acts on the turbulence of a two-way column. Eddies
/// that carry grains up against gravity spend their energy on it: the two-phase k–ε of
/// sheet-flow models (Hsu et al. 2004; Cheng et al. 2017, SedFoam 2.0, eq. 10) carries the
/// buoyancy flux of the turbulent suspension, (σ/ρ − 1) g (ν_t/σ_c) ∂φ/∂y per unit fluid
/// mass (φ = 1 − α the solid fraction), in the k equation, and C₄ε ε/k times it in the ε
/// equation. In the α-weighted form of this column,
/// α ∂k/∂t = … − b and α ∂ε/∂t = … − C₄ε (ε/k) b with b = g′ (ν_t/σ_c) ∂α/∂y (m²/s³ per unit
/// mixture volume), g′ = (σ/ρ − 1) g: a sink where the grains thin out upwards (a stable
/// suspension, the bed's surface), a source where they lie over clearer fluid. The grains'
/// fluctuations lift them in a coupled run, but the energy for it left the column's k only
/// through this term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stratification {
    /// The suspension's density gradient does not act on k and ε (the clear-fluid k–ε).
    Ignored,
    /// The buoyancy flux above, with σ_c = 1 and SedFoam's C₄ε = 1.
    Damped {
        /// g′ = (σ/ρ − 1) g, the grains' reduced gravity, m/s².
        reduced_gravity: f64,
    },
}

impl Stratification {
    /// The turbulent Schmidt number σ_c of the grains' turbulent suspension: 1, the grains
    /// mixed as the fluid's momentum is (a choice; the sheet-flow models use values near 1).
    pub const SCHMIDT: f64 = 1.0;
    /// C₄ε on the ε term (SedFoam's default `C4ep`).
    pub const C4: f64 = 1.0;

    /// The buoyancy flux b (m²/s³, per unit mixture volume) at eddy viscosity `nu_t` (m²/s)
    /// and fluid-fraction gradient `dalpha_dy` (1/m): positive (a sink of k) where the fluid
    /// fraction grows upwards.
    pub fn flux(&self, nu_t: f64, dalpha_dy: f64) -> f64 {
        match *self {
            Stratification::Ignored => 0.0,
            Stratification::Damped { reduced_gravity } => reduced_gravity * nu_t / Self::SCHMIDT * dalpha_dy,
        }
    }
}

/// How the column is driven.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// A pressure gradient given in time.
    Pressure(Forcing),
    /// The pressure gradient that holds the depth-mean velocity at this value, m/s (a steady
    /// channel of half-height equal to the column's height).
    MeanVelocity(f64),
}

/// The bed shear over one period of an oscillatory forcing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodStats {
    /// The largest |τ_b|/ρ over the period, m²/s².
    pub peak_shear: f64,
    /// The wave friction factor f_w = 2 τ_max / (ρ U_max²).
    pub friction_factor: f64,
    /// The phase lead of τ_b over U∞ from their first harmonics, rad (positive: the shear
    /// peaks first).
    pub phase_lead: f64,
}

impl PeriodStats {
    /// The Shields number Ψ = τ_max / ((σ − ρ) g d) of a grain of relative density
    /// `specific_gravity` σ/ρ and diameter `diameter` (m) under gravity `g` (m/s²).
    pub fn shields(&self, specific_gravity: f64, g: f64, diameter: f64) -> f64 {
        self.peak_shear / ((specific_gravity - 1.0) * g * diameter)
    }
}

/// Everything that evolves in a column: what a checkpoint stores so that a resumed column
/// continues bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnState {
    /// Simulated time, s.
    pub time: f64,
    /// Velocity per cell, m/s.
    pub u: Vec<f64>,
    /// k per cell, m²/s² (empty when laminar).
    pub k: Vec<f64>,
    /// ε per cell, m²/s³ (empty when laminar).
    pub epsilon: Vec<f64>,
    /// The wall viscosity ν_w, m²/s (it depends on its own past through the rough wall
    /// function's limiter).
    pub wall_viscosity: f64,
    /// The pressure gradient of a held mean velocity, m/s².
    pub gradient: f64,
}

/// The column.
#[derive(Clone, Debug)]
pub struct Column {
    grid: Grid,
    viscosity: f64,
    constants: Constants,
    closure: Closure,
    drive: Drive,
    source_explicit: Vec<f64>,
    source_implicit: Vec<f64>,
    fluid_fraction: Vec<f64>,
    bed_mixing: BedMixing,
    drag_turbulence: DragTurbulence,
    stratification: Stratification,
    u: Vec<f64>,
    k: Vec<f64>,
    eps: Vec<f64>,
    wall_nut: f64,
    time: f64,
    gradient: f64,
    work: Work,
}

/// Buffers reused by every step, so that the time loop allocates nothing.
#[derive(Clone, Debug)]
struct Work {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    scratch: Vec<f64>,
    rhs: Vec<f64>,
    next: Vec<f64>,
    production: Vec<f64>,
    drag_sink: Vec<f64>,
    buoyancy: Vec<f64>,
    nu_t: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Work {
            a: vec![0.0; n],
            b: vec![0.0; n],
            c: vec![0.0; n],
            scratch: vec![0.0; n],
            rhs: vec![0.0; n],
            next: vec![0.0; n],
            production: vec![0.0; n],
            drag_sink: vec![0.0; n],
            buoyancy: vec![0.0; n],
            nu_t: vec![0.0; n],
        }
    }

    /// Solves the system in (a, b, c) for the right-hand side `rhs`, in place.
    fn solve(&mut self) {
        tridiagonal::solve(&self.a, &self.b, &self.c, &mut self.rhs, &mut self.scratch);
    }
}

impl Column {
    /// A column with kinematic viscosity `viscosity` (m²/s) at rest (or at the mean velocity
    /// of a [`Drive::MeanVelocity`]), with a small seed of turbulence for k–ε (k = 1e-6 m²/s²,
    /// ε in equilibrium with it at each height).
    ///
    /// # Panics
    /// On an empty grid.
    pub fn new(grid: Grid, viscosity: f64, closure: Closure, drive: Drive) -> Self {
        let n = grid.len();
        assert!(n > 0, "a column needs at least one cell");
        let constants = Constants::default();
        let k0: f64 = 1e-6;
        let eps = grid
            .centres
            .iter()
            .map(|&y| constants.c_mu.powf(0.75) * k0.powf(1.5) / (constants.kappa * y))
            .collect();
        let turbulent = matches!(closure, Closure::KEpsilon(_));
        let u = match drive {
            Drive::MeanVelocity(ub) => vec![ub; n],
            Drive::Pressure(_) => vec![0.0; n],
        };
        Column {
            source_explicit: vec![0.0; n],
            source_implicit: vec![0.0; n],
            fluid_fraction: vec![1.0; n],
            bed_mixing: BedMixing::Free,
            drag_turbulence: DragTurbulence::Ignored,
            stratification: Stratification::Ignored,
            grid,
            viscosity,
            constants,
            closure,
            drive,
            u,
            k: if turbulent { vec![k0; n] } else { Vec::new() },
            eps: if turbulent { eps } else { Vec::new() },
            wall_nut: 0.0,
            time: 0.0,
            gradient: 0.0,
            work: Work::new(n),
        }
        .with_wall_viscosity()
    }

    /// Sets the wall viscosity from the initial k, as OpenFOAM's model does when it is built.
    fn with_wall_viscosity(mut self) -> Self {
        self.update_wall_nut();
        self
    }

    /// Sets the velocity profile to `u(y)` at time `time` (s), e.g. an analytic start.
    pub fn set_state(&mut self, time: f64, u: impl Fn(f64) -> f64) {
        self.time = time;
        self.u = self.grid.centres.iter().map(|&y| u(y)).collect();
    }

    /// Sets the coupling's momentum source S = S_e − S_i u of each cell: `explicit` S_e in
    /// m/s², `implicit` S_i ≥ 0 in 1/s (particle drag, semi-implicit). Both stay until set
    /// again.
    pub fn set_sources(&mut self, explicit: &[f64], implicit: &[f64]) {
        assert!(
            explicit.len() == self.grid.len() && implicit.len() == self.grid.len(),
            "one source per cell"
        );
        self.source_explicit.copy_from_slice(explicit);
        self.source_implicit.copy_from_slice(implicit);
    }

    /// Sets the fluid volume fraction α of each cell (1 without grains). The momentum
    /// equation becomes the volume-averaged one of form A (Zhou et al. 2010: the fluid
    /// carries its share α of the pressure gradient),
    /// α ∂u/∂t = α (−(1/ρ) ∂p/∂x) + ∂/∂y (α (ν + ν_t) ∂u/∂y) + S, with u the fluid's own
    /// (interstitial) velocity and the
    /// coupling's source S per unit total volume; the k–ε equations carry α in the same
    /// places ([`BedMixing`]).
    ///
    /// # Panics
    /// Unless there is one fraction per cell, each in (0, 1].
    pub fn set_fluid_fraction(&mut self, fraction: &[f64]) {
        assert!(
            fraction.len() == self.grid.len() && fraction.iter().all(|&a| a > 0.0 && a <= 1.0),
            "one fluid fraction in (0, 1] per cell"
        );
        self.fluid_fraction.copy_from_slice(fraction);
    }

    /// Sets how the k–ε closure treats the fluid inside a bed (default [`BedMixing::Free`]).
    pub fn set_bed_mixing(&mut self, mixing: BedMixing) {
        self.bed_mixing = mixing;
    }

    /// Sets how the grains' drag acts on k and ε (default [`DragTurbulence::Ignored`]).
    pub fn set_drag_turbulence(&mut self, drag_turbulence: DragTurbulence) {
        self.drag_turbulence = drag_turbulence;
    }

    /// Sets how a suspension's density gradient acts on k and ε (default
    /// [`Stratification::Ignored`]).
    pub fn set_stratification(&mut self, stratification: Stratification) {
        self.stratification = stratification;
        self.work.buoyancy.fill(0.0);
    }

    /// The fluid fraction of each cell.
    pub fn fluid_fraction(&self) -> &[f64] {
        &self.fluid_fraction
    }

    /// The eddy viscosity ν_t = C_μ k²/ε of each cell, m²/s (zero for a laminar column),
    /// damped inside a bed where [`BedMixing::Damped`] says so.
    pub fn eddy_viscosity(&self) -> Vec<f64> {
        let mut nu_t = vec![0.0; self.grid.len()];
        self.fill_eddy_viscosity(&mut nu_t);
        nu_t
    }

    fn fill_eddy_viscosity(&self, nu_t: &mut [f64]) {
        match self.closure {
            Closure::Laminar => nu_t.fill(0.0),
            Closure::KEpsilon(_) => {
                for ((nu, k), e) in nu_t.iter_mut().zip(&self.k).zip(&self.eps) {
                    *nu = self.constants.c_mu * k * k / e;
                }
                if self.bed_mixing != BedMixing::Free {
                    for (nu, &a) in nu_t.iter_mut().zip(&self.fluid_fraction) {
                        *nu *= self.bed_mixing.damping(a);
                    }
                }
            }
        }
    }

    /// The friction velocity the wall function gives from the first cell, m/s
    /// (u* = C_μ^¼ √k_P).
    fn u_star(&self) -> f64 {
        self.constants.c_mu.powf(0.25) * self.k[0].max(0.0).sqrt()
    }

    /// The wall coefficient C_w with τ_w/ρ = C_w u_P: (ν + ν_w)/y_P, ν_w = 0 when laminar, m/s.
    fn wall_coefficient(&self) -> f64 {
        (self.viscosity + self.wall_nut) / self.grid.centres[0]
    }

    /// The eddy viscosity at the bed, ν_w, m²/s (zero for a laminar column).
    pub fn wall_viscosity(&self) -> f64 {
        self.wall_nut
    }

    /// Updates ν_w from the first cell's k: OpenFOAM's `nutkWallFunction` or
    /// `nutkRoughWallFunction` (v1912), see the module documentation.
    fn update_wall_nut(&mut self) {
        let Closure::KEpsilon(wall) = self.closure else {
            return;
        };
        let (nu, c) = (self.viscosity, self.constants);
        let us = self.u_star();
        let y_plus = us * self.grid.centres[0] / nu;
        self.wall_nut = match wall {
            Wall::Smooth => {
                if y_plus > c.y_plus_lam() {
                    nu * (y_plus * c.kappa / (c.e * y_plus).ln() - 1.0)
                } else {
                    0.0
                }
            }
            Wall::Rough { roughness, constant } => {
                let ks_plus = us * roughness / nu;
                let mut e = c.e;
                if ks_plus > 2.25 {
                    let f = if ks_plus < 90.0 {
                        ((ks_plus - 2.25) / 87.75 + constant * ks_plus).powf((0.4258 * (ks_plus.ln() - 0.811)).sin())
                    } else {
                        1.0 + constant * ks_plus
                    };
                    e /= f;
                }
                let raw = nu * (y_plus * c.kappa / (e * y_plus).max(1.0 + 1e-4).ln() - 1.0);
                let limit = self.wall_nut.max(nu);
                raw.min(2.0 * limit).max(0.5 * limit)
            }
        };
    }

    /// The wall shear stress over density τ_b/ρ, m²/s² (signed with the near-bed flow).
    pub fn wall_shear(&self) -> f64 {
        self.wall_coefficient() * self.u[0]
    }

    /// The shear stress over density (m²/s², signed with the flow) that the fluid above the
    /// face nearest `y` (m above the column's bottom) exerts on the fluid and grains below it:
    /// α (ν + ν_t) ∂u/∂y at that face, α and ν_t (damped as [`BedMixing`] says) linear
    /// between the cells; the wall shear at the bottom face. Two-way, the bed shear on a
    /// plane inside the column.
    pub fn shear_stress(&self, y: f64) -> f64 {
        let g = &self.grid;
        let n = g.len();
        let f = self.nearest_face(y);
        if f == 0 {
            return self.wall_shear();
        }
        if f >= n {
            return 0.0;
        }
        let nu_t = self.eddy_viscosity();
        let w = g.face_weight(f - 1);
        let lerp = |v: &[f64]| w * v[f - 1] + (1.0 - w) * v[f];
        let alpha = lerp(&self.fluid_fraction);
        alpha * (self.viscosity + lerp(&nu_t)) * (self.u[f] - self.u[f - 1]) / (g.centres[f] - g.centres[f - 1])
    }

    /// The force per unit bed area over density (m²/s², signed with the flow) that the fluid
    /// above the face nearest `y` hands to what lies below that face and to the grains above
    /// it: [`Self::shear_stress`] at the face plus the coupling's drag on the grains of every
    /// cell above it, Σ w_i (S_i u_i − E_i) for the implicit and explicit sources S_i and E_i.
    /// By the fluid's momentum balance it is ∫ α (−(1/ρ) ∂p/∂x − ∂u/∂t) dy over the fluid
    /// above the face, the momentum deficit that a one-way column's wall takes alone. In a
    /// two-way run the grains above the plane take their share of it by drag, which the
    /// fluid's stress at the plane leaves out.
    pub fn stress_above(&self, y: f64) -> f64 {
        let g = &self.grid;
        let face = self.nearest_face(y);
        let drag: f64 = (face..g.len())
            .map(|i| g.width(i) * (self.source_implicit[i] * self.u[i] - self.source_explicit[i]))
            .sum();
        self.shear_stress(y) + drag
    }

    /// The index of the face nearest `y` (m above the column's bottom).
    fn nearest_face(&self, y: f64) -> usize {
        let faces = &self.grid.faces;
        let f = faces.partition_point(|&face| face < y);
        if f > 0 && (f >= faces.len() || y - faces[f - 1] < faces[f] - y) {
            f - 1
        } else {
            f
        }
    }

    /// The friction velocity √|τ_b/ρ|, m/s.
    pub fn friction_velocity(&self) -> f64 {
        self.wall_shear().abs().sqrt()
    }

    /// The velocity of each cell, m/s.
    pub fn velocity(&self) -> &[f64] {
        &self.u
    }

    /// The mean velocity (m/s) and turbulent kinetic energy (m²/s²) at height `y` (m above
    /// the column's bottom), linear between cell centres and constant above the top centre;
    /// both zero below the first cell centre, the paper's rule for grains inside the bed.
    pub fn at(&self, y: f64) -> (f64, f64) {
        match crate::grid::bracket(&self.grid.centres, y) {
            None => (0.0, 0.0),
            Some(b) if self.k.is_empty() => (lerp(&self.u, b), 0.0),
            Some(b) => (lerp(&self.u, b), lerp(&self.k, b)),
        }
    }

    /// Velocity, k and ε of each cell (k and ε empty for a laminar column).
    pub fn fields(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.u, &self.k, &self.eps)
    }

    /// The evolving state, for a checkpoint.
    pub fn state(&self) -> ColumnState {
        ColumnState {
            time: self.time,
            u: self.u.clone(),
            k: self.k.clone(),
            epsilon: self.eps.clone(),
            wall_viscosity: self.wall_nut,
            gradient: self.gradient,
        }
    }

    /// Restores a state taken by [`Column::state`] from a column of the same grid and
    /// closure.
    ///
    /// # Errors
    /// When the arrays do not fit the grid and closure (a checkpoint of another column).
    pub fn restore(&mut self, state: ColumnState) -> Result<(), String> {
        let n = self.grid.len();
        let turbulent = matches!(self.closure, Closure::KEpsilon(_));
        let fits = |v: &Vec<f64>| if turbulent { v.len() == n } else { v.is_empty() };
        if state.u.len() != n || !fits(&state.k) || !fits(&state.epsilon) {
            return Err(format!(
                "the stored column has {} cells ({} k values) but this one has {n} cells{}",
                state.u.len(),
                state.k.len(),
                if turbulent { " with k–ε" } else { ", laminar" }
            ));
        }
        self.time = state.time;
        self.u = state.u;
        self.k = state.k;
        self.eps = state.epsilon;
        self.wall_nut = state.wall_viscosity;
        self.gradient = state.gradient;
        Ok(())
    }

    /// The kinematic viscosity, m²/s.
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }

    /// The model constants.
    pub fn constants(&self) -> &Constants {
        &self.constants
    }

    /// The closure.
    pub fn closure(&self) -> Closure {
        self.closure
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The depth-mean velocity, m/s.
    pub fn mean_velocity(&self) -> f64 {
        let g = &self.grid;
        (0..g.len()).map(|i| self.u[i] * g.width(i)).sum::<f64>() / g.faces[g.len()]
    }

    /// Advances the column by `dt` (s).
    pub fn step(&mut self, dt: f64) {
        let mut work = std::mem::replace(&mut self.work, Work::new(0));
        self.fill_eddy_viscosity(&mut work.nu_t);
        self.step_momentum(dt, &mut work);
        if let Closure::KEpsilon(_) = self.closure {
            self.step_k_epsilon(dt, &mut work);
        }
        self.work = work;
        self.time += dt;
    }

    /// Runs one period of the oscillatory forcing in `steps` steps and returns its bed-shear
    /// statistics; `None` when the column is not driven by an oscillatory forcing.
    pub fn run_period(&mut self, steps: usize) -> Option<PeriodStats> {
        self.run_period_observed(steps, |_, _| {})
    }

    /// [`Column::run_period`], calling `observe(column, step)` after each step (from 1).
    pub fn run_period_observed(
        &mut self,
        steps: usize,
        mut observe: impl FnMut(&Column, usize),
    ) -> Option<PeriodStats> {
        let Some(&Forcing::Oscillatory { u_max, period, .. }) = self.forcing() else {
            return None;
        };
        let dt = period / steps as f64;
        let omega = 2.0 * PI / period;
        let (mut peak, mut tau_cos, mut tau_sin, mut u_cos, mut u_sin) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
        for step in 1..=steps {
            self.step(dt);
            observe(self, step);
            let (tau, phase) = (self.wall_shear(), omega * self.time);
            let u = u_max * phase.sin();
            peak = peak.max(tau.abs());
            tau_cos += tau * phase.cos();
            tau_sin += tau * phase.sin();
            u_cos += u * phase.cos();
            u_sin += u * phase.sin();
        }
        let lead = tau_cos.atan2(tau_sin) - u_cos.atan2(u_sin);
        Some(PeriodStats {
            peak_shear: peak,
            friction_factor: 2.0 * peak / (u_max * u_max),
            phase_lead: (lead + PI).rem_euclid(2.0 * PI) - PI,
        })
    }

    /// Drives the column by `forcing` from here on.
    pub fn drive_by(&mut self, forcing: Forcing) {
        self.drive = Drive::Pressure(forcing);
    }

    /// Starts a wave on the current this column has held: the drive becomes the pressure
    /// gradient dU∞/dt of `wave` (amplitude `u_max`, m/s, period `period`, s) plus the gradient
    /// G_c that held the current's depth-mean velocity at the last step (its state's
    /// `gradient`, so a resumed column takes it back), kept constant from here on
    /// (docs/physics.md §5, a wave on a current).
    ///
    /// # Panics
    /// When the column is not driven by its mean velocity.
    pub fn ride_wave_on_current(&mut self, u_max: f64, period: f64, wave: Wave) {
        assert!(
            matches!(self.drive, Drive::MeanVelocity(_)),
            "a wave rides on a current the column has held"
        );
        self.drive_by(Forcing::Oscillatory {
            u_max,
            period,
            wave,
            mean_gradient: MeanGradient::Constant(self.gradient),
        });
    }

    /// The forcing, when the column is driven by a given pressure gradient.
    pub fn forcing(&self) -> Option<&Forcing> {
        match &self.drive {
            Drive::Pressure(f) => Some(f),
            Drive::MeanVelocity(_) => None,
        }
    }

    /// Crank–Nicolson for u with the lagged total viscosity; the wall shear is implicit in the
    /// first cell's velocity, and the coupling's implicit source fully implicit.
    fn step_momentum(&mut self, dt: f64, w: &mut Work) {
        let nu_t = &w.nu_t;
        let n = self.grid.len();
        let y = &self.grid.centres;
        let alpha = &self.fluid_fraction;
        let face_nu = |i: usize| {
            let w = self.grid.face_weight(i);
            (self.viscosity + w * nu_t[i] + (1.0 - w) * nu_t[i + 1]) * (w * alpha[i] + (1.0 - w) * alpha[i + 1])
        };
        let wall = self.wall_coefficient() * alpha[0];
        let source = match &self.drive {
            Drive::Pressure(f) => 0.5 * (f.acceleration(self.time) + f.acceleration(self.time + dt)),
            Drive::MeanVelocity(_) => self.gradient,
        };
        for i in 0..n {
            let below = if i == 0 {
                wall
            } else {
                face_nu(i - 1) / (y[i] - y[i - 1])
            };
            let above = if i + 1 < n { face_nu(i) / (y[i + 1] - y[i]) } else { 0.0 };
            let s = 0.5 * dt / (alpha[i] * self.grid.width(i));
            let down = if i > 0 { self.u[i - 1] } else { 0.0 };
            let up = if i + 1 < n { self.u[i + 1] } else { self.u[i] };
            w.rhs[i] = self.u[i]
                + s * (above * (up - self.u[i]) - below * (self.u[i] - down))
                + dt * (source + self.source_explicit[i] / alpha[i]);
            w.a[i] = if i > 0 { -s * below } else { 0.0 };
            w.c[i] = if i + 1 < n { -s * above } else { 0.0 };
            w.b[i] = 1.0 + s * (below + above) + dt * self.source_implicit[i] / alpha[i];
        }
        w.solve();
        std::mem::swap(&mut self.u, &mut w.rhs);
        if let Drive::MeanVelocity(target) = self.drive {
            // A uniform impulse restores the mean velocity exactly; a tenth of it joins the
            // pressure gradient of the following steps (a relaxation, as in boundaryFoam's
            // flow-rate control), which at steady state balances the wall shear, G = τ_w/(ρ h).
            let correction = target - self.mean_velocity();
            for u in &mut self.u {
                *u += correction;
            }
            self.gradient += 0.1 * correction / dt;
        }
    }

    /// Implicit Euler for ε and then k (with the new ε), production explicit, sinks
    /// implicit; then the wall viscosity from the new k (OpenFOAM's `kEpsilon::correct`).
    fn step_k_epsilon(&mut self, dt: f64, w: &mut Work) {
        self.production(w);
        let nu_t = std::mem::take(&mut w.nu_t);
        self.grain_sources(&nu_t, w);
        self.assemble_epsilon(dt, &nu_t, w);
        w.solve();
        std::mem::swap(&mut w.next, &mut w.rhs);
        self.assemble_k(dt, &nu_t, w);
        w.solve();
        w.nu_t = nu_t;
        std::mem::swap(&mut self.eps, &mut w.next);
        std::mem::swap(&mut self.k, &mut w.rhs);
        self.update_wall_nut();
    }

    /// The production of k in each cell into `w.production`: the wall function's τ u*/(κ y)
    /// in the first cell, ν_t (∂u/∂y)² above it with Gauss-linear cell gradients (face values
    /// by linear interpolation, no slip at the bed, the cell's own value at the symmetry top).
    fn production(&self, w: &mut Work) {
        let n = self.grid.len();
        let g = &self.grid;
        let us = self.u_star();
        let tau = self.wall_shear().abs();
        let face_u = |f: usize| -> f64 {
            if f == 0 {
                0.0
            } else if f == n {
                self.u[n - 1]
            } else {
                let wt = g.face_weight(f - 1);
                wt * self.u[f - 1] + (1.0 - wt) * self.u[f]
            }
        };
        for i in 0..n {
            w.production[i] = if i == 0 {
                tau * us / (self.constants.kappa * g.centres[0])
            } else {
                let dudy = (face_u(i + 1) - face_u(i)) / g.width(i);
                w.nu_t[i] * dudy * dudy
            };
        }
    }

    /// The fluid fraction at face `j` (between cells j and j + 1), linear between the cells
    /// (exactly 1 without grains).
    fn face_alpha(&self, j: usize) -> f64 {
        let alpha = &self.fluid_fraction;
        alpha[j + 1] + self.grid.face_weight(j) * (alpha[j] - alpha[j + 1])
    }

    /// The diffusivity α(ν + ν_t/σ) at face `j`, with the eddy viscosity `nu_t` of the cells.
    fn face_diffusivity(&self, nu_t: &[f64], j: usize, sigma: f64) -> f64 {
        let wt = self.grid.face_weight(j);
        (self.viscosity + (wt * nu_t[j] + (1.0 - wt) * nu_t[j + 1]) / sigma) * self.face_alpha(j)
    }

    /// What the grains do to the turbulence, per unit fluid volume, from the current k and ε:
    /// their drag's sink into `w.drag_sink`, and (unless the stratification is ignored, where
    /// it is left at zero and not computed) the suspension's buoyancy flux into `w.buoyancy`,
    /// from each cell's face fractions (the cell's own at the bed wall and at the top).
    fn grain_sources(&self, nu_t: &[f64], w: &mut Work) {
        let n = self.grid.len();
        let alpha = &self.fluid_fraction;
        let drag = self.drag_turbulence;
        for (i, sink) in w.drag_sink.iter_mut().enumerate() {
            *sink = drag.rate(alpha[i], self.k[i], self.eps[i], self.source_implicit[i]) / alpha[i];
        }
        let face_fraction = |f: usize| {
            if f == 0 || f == n {
                alpha[f.min(n - 1)]
            } else {
                self.face_alpha(f - 1)
            }
        };
        if self.stratification != Stratification::Ignored {
            for (i, b) in w.buoyancy.iter_mut().enumerate() {
                let gradient = (face_fraction(i + 1) - face_fraction(i)) / self.grid.width(i);
                *b = self.stratification.flux(nu_t[i], gradient) / alpha[i];
            }
        }
    }

    /// The implicit system of ε over `dt` into `w`'s tridiagonal (the first cell fixed by the
    /// wall function from the current k); the buoyancy flux implicit where it is a sink,
    /// explicit where a source.
    fn assemble_epsilon(&self, dt: f64, nu_t: &[f64], w: &mut Work) {
        let n = self.grid.len();
        let (cst, g, y, alpha) = (self.constants, &self.grid, &self.grid.centres, &self.fluid_fraction);
        for i in 0..n {
            if i == 0 {
                w.a[0] = 0.0;
                w.c[0] = 0.0;
                w.b[0] = 1.0;
                w.rhs[0] = cst.c_mu.powf(0.75) * self.k[0].powf(1.5) / (cst.kappa * y[0]);
                continue;
            }
            let below = self.face_diffusivity(nu_t, i - 1, cst.sigma_eps) / (y[i] - y[i - 1]);
            let above = if i + 1 < n {
                self.face_diffusivity(nu_t, i, cst.sigma_eps) / (y[i + 1] - y[i])
            } else {
                0.0
            };
            let s = dt / (alpha[i] * g.width(i));
            let ratio = self.eps[i] / self.k[i];
            w.a[i] = -s * below;
            w.c[i] = -s * above;
            let (sink_b, source_b) = (w.buoyancy[i].max(0.0), (-w.buoyancy[i]).max(0.0));
            w.b[i] = 1.0
                + s * (below + above)
                + dt * (cst.c2 * ratio + DragTurbulence::C3 * w.drag_sink[i] + Stratification::C4 * sink_b / self.k[i]);
            w.rhs[i] = self.eps[i] + dt * cst.c1 * ratio * w.production[i] + dt * ratio * Stratification::C4 * source_b;
        }
    }

    /// The implicit system of k over `dt` into `w`'s tridiagonal, its dissipation sink with
    /// the new ε (in `w.next`); the buoyancy flux implicit where a sink, explicit where a
    /// source.
    fn assemble_k(&self, dt: f64, nu_t: &[f64], w: &mut Work) {
        let n = self.grid.len();
        let (cst, g, y, alpha) = (self.constants, &self.grid, &self.grid.centres, &self.fluid_fraction);
        for i in 0..n {
            let below = if i == 0 {
                0.0
            } else {
                self.face_diffusivity(nu_t, i - 1, cst.sigma_k) / (y[i] - y[i - 1])
            };
            let above = if i + 1 < n {
                self.face_diffusivity(nu_t, i, cst.sigma_k) / (y[i + 1] - y[i])
            } else {
                0.0
            };
            let s = dt / (alpha[i] * g.width(i));
            let sink = w.next[i] / self.k[i];
            w.a[i] = -s * below;
            w.c[i] = -s * above;
            let (sink_b, source_b) = (w.buoyancy[i].max(0.0), (-w.buoyancy[i]).max(0.0));
            w.b[i] = 1.0 + s * (below + above) + dt * (sink + w.drag_sink[i] + sink_b / self.k[i]);
            w.rhs[i] = self.k[i] + dt * (w.production[i] + source_b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stress on a plane inside a laminar column with u = 2 y and α = 0.5: α ν ∂u/∂y =
    /// 0.5 × 1e-6 × 2 at every interior face; the wall shear at the bottom face; zero at
    /// the symmetric top.
    #[test]
    fn shear_stress_on_a_plane_is_the_viscous_flux_through_the_nearest_face() {
        let mut c = Column::new(
            Grid::stretched(1.0, 10, 1.0),
            1e-6,
            Closure::Laminar,
            Drive::MeanVelocity(0.0),
        );
        c.set_state(0.0, |y| 2.0 * y);
        c.set_fluid_fraction(&[0.5; 10]);
        for y in [0.12, 0.29, 0.51, 0.88] {
            assert!((c.shear_stress(y) - 1e-6).abs() < 1e-18, "{y}: {}", c.shear_stress(y));
        }
        assert_eq!(c.shear_stress(0.01), c.wall_shear());
        assert_eq!(c.shear_stress(0.99), 0.0);
    }

    /// The drag's sink on the turbulence in its limits: nothing without drag or when
    /// ignored; 2 S_i when the grains cannot follow the eddies (St → ∞); 2 S_i B St when they
    /// nearly do (St → 0); exactly 2 (1 − e^(−B St)) S_i between.
    #[test]
    fn drag_damps_the_turbulence_by_how_far_the_grains_lag_the_eddies() {
        let damped = DragTurbulence::Damped { inertia_ratio: 1.8 };
        assert_eq!(DragTurbulence::Ignored.rate(0.6, 0.01, 0.01, 5.0), 0.0);
        assert_eq!(damped.rate(0.6, 0.01, 0.01, 0.0), 0.0);
        // t_p = 0.4 × 1.8 / 5 = 0.144 s, t_l = 0.01/(6 × 0.01) = 1/6 s: St = 0.864
        let st: f64 = 0.144 * 6.0;
        let exact = 2.0 * (1.0 - (-DragTurbulence::B * st).exp()) * 5.0;
        assert!((damped.rate(0.6, 0.01, 0.01, 5.0) - exact).abs() < 1e-12 * exact);
        assert!((damped.rate(0.6, 1e-6, 10.0, 5.0) / 10.0 - 1.0).abs() < 1e-12);
        let small = damped.rate(0.999_999, 0.01, 0.01, 5.0);
        let linear = 2.0 * DragTurbulence::B * (1e-6 * 1.8 / 5.0) * 6.0 * 5.0;
        assert!((small / linear - 1.0).abs() < 1e-6, "{small} against {linear}");
    }

    /// One implicit step of uniform, shear-free turbulence in a bed of α = 0.6 with a drag
    /// source S_i = 2/s, far from the wall: ε′ = ε/(1 + Δt (C₂ ε/k + C₃ r/α)) and
    /// k′ = k/(1 + Δt (ε′/k + r/α)), to round-off (the wall cell's influence decays by
    /// ~1e-3 a cell and is below 1e-40 twenty cells up).
    #[test]
    fn drag_sinks_k_and_epsilon_of_a_shear_free_column() {
        let n = 40;
        let (k, eps, alpha, s_i, dt) = (1e-2, 1e-2, 0.6, 2.0, 1e-3);
        let damped = DragTurbulence::Damped { inertia_ratio: 1.8 };
        let mut c = Column::new(
            Grid::stretched(1.0, n, 1.0),
            1e-6,
            Closure::KEpsilon(Wall::Smooth),
            Drive::MeanVelocity(0.0),
        );
        c.restore(ColumnState {
            time: 0.0,
            u: vec![0.0; n],
            k: vec![k; n],
            epsilon: vec![eps; n],
            wall_viscosity: 0.0,
            gradient: 0.0,
        })
        .unwrap();
        c.set_fluid_fraction(&vec![alpha; n]);
        c.set_sources(&vec![0.0; n], &vec![s_i; n]);
        c.set_drag_turbulence(damped);
        c.step(dt);
        let r = damped.rate(alpha, k, eps, s_i) / alpha;
        let eps_new = eps / (1.0 + dt * (Constants::default().c2 * eps / k + DragTurbulence::C3 * r));
        let k_new = k / (1.0 + dt * (eps_new / k + r));
        let (_, ks, es) = c.fields();
        assert!((es[20] / eps_new - 1.0).abs() < 1e-12, "{} against {eps_new}", es[20]);
        assert!((ks[20] / k_new - 1.0).abs() < 1e-12, "{} against {k_new}", ks[20]);
    }

    /// A suspension thinning out upwards (α growing linearly with y) spends the eddies'
    /// energy on lifting the grains: one implicit step of a shear-free column with uniform
    /// k and ε removes b/k of k and C₄ε b/k of ε per unit time, b = g′ ν_t ∂α/∂y / α, and the
    /// same gradient reversed (grains over clearer fluid) feeds them by b explicitly. The
    /// closed forms of the step hold to 1e-8: b/α differs from cell to cell by about 1e-6 of
    /// k over the step, and the implicit diffusion (ν_t Δt/Δy² ≈ 1e-3) hands a share of that
    /// difference to the cell checked.
    #[test]
    fn a_stable_suspension_spends_the_eddies_energy_and_an_unstable_one_feeds_them() {
        let n = 40;
        let (k, eps, dt, g_reduced) = (1e-2, 1e-2, 1e-3, 3.12);
        let strat = Stratification::Damped {
            reduced_gravity: g_reduced,
        };
        assert_eq!(Stratification::Ignored.flux(1e-3, 5.0), 0.0);
        assert!((strat.flux(1e-3, 5.0) - g_reduced * 1e-3 * 5.0).abs() < 1e-18);
        let c2 = Constants::default().c2;
        let nu_t = Constants::default().c_mu * k * k / eps;
        let i = 20;
        for slope in [0.4, -0.4] {
            let grid = Grid::stretched(1.0, n, 1.0);
            let alpha: Vec<f64> = grid.centres.iter().map(|y| 0.7 + slope * (y - 0.5)).collect();
            let mut c = Column::new(grid, 1e-6, Closure::KEpsilon(Wall::Smooth), Drive::MeanVelocity(0.0));
            c.restore(ColumnState {
                time: 0.0,
                u: vec![0.0; n],
                k: vec![k; n],
                epsilon: vec![eps; n],
                wall_viscosity: 0.0,
                gradient: 0.0,
            })
            .unwrap();
            c.set_fluid_fraction(&alpha);
            c.set_stratification(strat);
            c.step(dt);
            let b = strat.flux(nu_t, slope) / alpha[i];
            let (eps_new, k_new) = if b > 0.0 {
                let e = eps / (1.0 + dt * (c2 * eps / k + Stratification::C4 * b / k));
                (e, k / (1.0 + dt * (e / k + b / k)))
            } else {
                let e = (eps + dt * (eps / k) * Stratification::C4 * -b) / (1.0 + dt * c2 * eps / k);
                (e, (k + dt * -b) / (1.0 + dt * e / k))
            };
            let (_, ks, es) = c.fields();
            assert!(
                (es[i] / eps_new - 1.0).abs() < 1e-8,
                "slope {slope}: ε {} against {eps_new}",
                es[i]
            );
            assert!(
                (ks[i] / k_new - 1.0).abs() < 1e-8,
                "slope {slope}: k {} against {k_new}",
                ks[i]
            );
            let eps_plain = eps / (1.0 + dt * c2 * eps / k);
            let k_plain = k / (1.0 + dt * eps_plain / k);
            assert_eq!(
                ks[i] < k_plain,
                slope > 0.0,
                "slope {slope}: k {} against {k_plain} unstratified",
                ks[i]
            );
        }
    }

    /// What the fluid above a plane hands down is what it loses: over one short step of a
    /// laminar column with grains (α 0.5 and a drag source in the lower cells), the stress
    /// above a plane inside the grains, averaged over the step, equals
    /// ∫ α (−(1/ρ) ∂p/∂x − ∂u/∂t) dy above it to 1e-4 of its size: the step's Crank–Nicolson
    /// stress and implicit drag are taken at slightly different times (Δt = 1e-5 s of a
    /// 1 s flow). Without the drag term the fluid's stress at the plane falls short by the
    /// drag above it, which the test checks is more than a tenth of the balance.
    #[test]
    fn the_stress_above_a_plane_in_the_grains_is_the_momentum_the_fluid_above_loses() {
        let n = 30;
        let forcing = Forcing::Oscillatory {
            u_max: 0.5,
            period: 1.0,
            wave: Wave::Sine,
            mean_gradient: MeanGradient::Constant(0.0),
        };
        let mut c = Column::new(
            Grid::stretched(0.05, n, 1.0),
            1e-4,
            Closure::Laminar,
            Drive::Pressure(forcing.clone()),
        );
        let alpha: Vec<f64> = (0..n).map(|i| if i < 12 { 0.5 } else { 1.0 }).collect();
        let implicit: Vec<f64> = (0..n).map(|i| if i < 15 { 20.0 } else { 0.0 }).collect();
        let explicit: Vec<f64> = (0..n).map(|i| if i < 15 { -0.3 } else { 0.0 }).collect();
        c.set_fluid_fraction(&alpha);
        c.set_sources(&explicit, &implicit);
        for _ in 0..2000 {
            c.step(1e-4);
        }
        let plane = c.grid().faces[10];
        let above = |c: &Column| -> f64 { (10..n).map(|i| alpha[i] * c.grid().width(i) * c.velocity()[i]).sum() };
        let (t0, m0, s0) = (c.time(), above(&c), c.stress_above(plane));
        let dt = 1e-5;
        c.step(dt);
        let (m1, s1) = (above(&c), c.stress_above(plane));
        let pushed: f64 =
            (10..n).map(|i| alpha[i] * c.grid().width(i)).sum::<f64>() * forcing.acceleration(t0 + 0.5 * dt);
        let lost = pushed - (m1 - m0) / dt;
        let stress = 0.5 * (s0 + s1);
        assert!(
            (stress / lost - 1.0).abs() < 1e-4,
            "stress above {stress} against the momentum lost {lost}"
        );
        let fluid_alone = c.shear_stress(plane);
        assert!(
            (lost - fluid_alone).abs() > 0.1 * lost.abs(),
            "the drag above is {} of {lost}",
            lost - fluid_alone
        );
    }

    /// The profile seen by a grain: zero below the first centre, linear between centres,
    /// constant above the top one.
    #[test]
    fn profile_at_a_height_interpolates_and_is_zero_in_the_bed() {
        let mut c = Column::new(
            Grid::stretched(1.0, 4, 1.0),
            1e-6,
            Closure::Laminar,
            Drive::MeanVelocity(0.0),
        );
        c.set_state(0.0, |y| 2.0 * y);
        assert_eq!(c.at(0.1), (0.0, 0.0));
        let (u, k) = c.at(0.5);
        assert!((u - 1.0).abs() < 1e-15 && k == 0.0);
        assert!((c.at(0.99).0 - 1.75).abs() < 1e-15);
    }
}
