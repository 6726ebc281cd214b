//! The laminar column: ∂u/∂t = −(1/ρ) ∂p/∂x + ∂/∂y (ν ∂u/∂y) with no slip at the bed (y = 0)
//! and symmetry (∂u/∂y = 0) at the top, by cell-centred finite volumes and Crank–Nicolson in
//! time: second order in space and time, unconditionally stable.

use crate::grid::Grid;
use crate::tridiagonal;
use std::f64::consts::PI;

/// The uniform pressure gradient that drives the column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Forcing {
    /// −(1/ρ) ∂p/∂x = dU∞/dt, so that the free stream follows U∞ = U_max sin(2πt/T)
    /// (model.md §5).
    Oscillatory {
        /// Velocity amplitude U_max, m/s.
        u_max: f64,
        /// Period T, s.
        period: f64,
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
        match *self {
            Forcing::Oscillatory { u_max, period } => {
                let omega = 2.0 * PI / period;
                u_max * omega * (omega * t).cos()
            }
            Forcing::Steady { gradient } => gradient,
        }
    }

    /// The free-stream velocity the forcing imposes, m/s (oscillatory forcing only).
    pub fn free_stream(&self, t: f64) -> Option<f64> {
        match *self {
            Forcing::Oscillatory { u_max, period } => Some(u_max * (2.0 * PI * t / period).sin()),
            Forcing::Steady { .. } => None,
        }
    }
}

/// A laminar column: grid, viscosity, forcing and the velocity of each cell.
#[derive(Clone, Debug)]
pub struct Column {
    grid: Grid,
    viscosity: f64,
    forcing: Forcing,
    velocity: Vec<f64>,
    time: f64,
    lower: Vec<f64>,
    diagonal: Vec<f64>,
    upper: Vec<f64>,
    scratch: Vec<f64>,
}

impl Column {
    /// A column on `grid` with kinematic viscosity `viscosity` (m²/s), driven by `forcing`,
    /// starting at time `start` (s) from the profile `initial(y)` (m/s).
    pub fn new(grid: Grid, viscosity: f64, forcing: Forcing, start: f64, initial: impl Fn(f64) -> f64) -> Self {
        let n = grid.len();
        let velocity = grid.centres.iter().map(|&y| initial(y)).collect();
        Column {
            grid,
            viscosity,
            forcing,
            velocity,
            time: start,
            lower: vec![0.0; n],
            diagonal: vec![0.0; n],
            upper: vec![0.0; n],
            scratch: vec![0.0; n],
        }
    }

    /// The conductances ν/Δy of the faces below and above cell `i`, m/s (the bed face uses
    /// the half-cell distance to the wall; the top face carries no flux).
    fn conductances(&self, i: usize) -> (f64, f64) {
        let y = &self.grid.centres;
        let below = if i == 0 {
            self.viscosity / y[0]
        } else {
            self.viscosity / (y[i] - y[i - 1])
        };
        let above = if i + 1 < y.len() {
            self.viscosity / (y[i + 1] - y[i])
        } else {
            0.0
        };
        (below, above)
    }

    /// Advances the column by `dt` (s) with Crank–Nicolson.
    pub fn step(&mut self, dt: f64) {
        let n = self.grid.len();
        let source = 0.5 * (self.forcing.acceleration(self.time) + self.forcing.acceleration(self.time + dt));
        let mut rhs = vec![0.0; n];
        for i in 0..n {
            let (below, above) = self.conductances(i);
            let scale = 0.5 * dt / self.grid.width(i);
            let u = &self.velocity;
            let down = if i > 0 { u[i - 1] } else { 0.0 };
            let up = if i + 1 < n { u[i + 1] } else { u[i] };
            rhs[i] = u[i] + scale * (above * (up - u[i]) - below * (u[i] - down)) + dt * source;
            self.lower[i] = if i > 0 { -scale * below } else { 0.0 };
            self.upper[i] = if i + 1 < n { -scale * above } else { 0.0 };
            self.diagonal[i] = 1.0 + scale * (below + above);
        }
        tridiagonal::solve(&self.lower, &self.diagonal, &self.upper, &mut rhs, &mut self.scratch);
        self.velocity = rhs;
        self.time += dt;
    }

    /// The velocity of each cell, m/s.
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The forcing.
    pub fn forcing(&self) -> &Forcing {
        &self.forcing
    }

    /// The kinematic wall shear stress τ_b/ρ = ν ∂u/∂y at the bed, m²/s², from the first
    /// cell (first order in its half height).
    pub fn wall_shear(&self) -> f64 {
        self.viscosity * self.velocity[0] / self.grid.centres[0]
    }
}
