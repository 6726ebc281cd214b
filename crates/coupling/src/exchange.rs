//! What the DEM and the fluid exchange (docs/physics.md §5, issue "coupled runs"):
//!
//! - fluid → DEM: the locally averaged velocity profile u(y) and k(y) of the column at the
//!   exchange ([`Profile`]), seen by the grains through [`ColumnField`] (one-way: linear
//!   between cell centres, zero below the first centre; two-way: by the [`Kernel`] from the
//!   cells of the column through the bed, with their fluid fraction and the [`ReturnFlow`];
//!   plus the paper's Monte Carlo fluctuation);
//! - DEM → fluid (two-way only): the drag (and added mass) of the grains per fluid cell as a
//!   semi-implicit source, handed to the cells by the [`Kernel`], and the solid volume per
//!   cell ([`Sources`]) by the volume of each sphere in each cell.
//!
//! Both directions carry the time and the exchange number ([`Stamp`], in
//! [`crate::protocol`]); a receiver rejects a stale or out-of-order message.

use crate::protocol::Stamp;
use column::grid::{bracket, lerp};
use column::{Eddies, Forcing};
use dem::{FluidField, Vec3};
use std::f64::consts::PI;

/// The fluid's side of an exchange: the column's profile at cell centres.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// When.
    pub stamp: Stamp,
    /// Cell centres above the column's bottom, m.
    pub centres: Vec<f64>,
    /// Cell faces above the column's bottom, m (n + 1).
    pub faces: Vec<f64>,
    /// Velocity per cell, m/s.
    pub u: Vec<f64>,
    /// k per cell, m²/s² (zeros when laminar).
    pub k: Vec<f64>,
    /// ε per cell, m²/s³ (zeros when laminar): with k, the eddies' lifetime.
    pub epsilon: Vec<f64>,
    /// The bed shear stress over density τ_b/ρ, m²/s², where the fluid reports it (the
    /// built-in column does; OpenFOAM's transports read profiles only).
    pub bed_shear: Option<f64>,
}

impl Profile {
    /// u and k at height `y` above the column's bottom: below the first centre as `near`
    /// says ([`NearBed`]), linear between centres, constant from the top centre to the top,
    /// and above the top those of the mirror height ([`mirrored`]).
    pub fn at(&self, y: f64, near: NearBed) -> (f64, f64) {
        let y = mirrored(&self.faces, y).0;
        match bracket(&self.centres, y) {
            Some(b) => (lerp(&self.u, b), lerp(&self.k, b)),
            None => match near.below(&self.centres, y) {
                Some((u_share, _)) => (u_share * self.u[0], self.k[0]),
                None => (0.0, 0.0),
            },
        }
    }

    /// k and ε at height `y`, by the same rule as [`Profile::at`].
    pub fn turbulence_at(&self, y: f64, near: NearBed) -> (f64, f64) {
        let y = mirrored(&self.faces, y).0;
        match bracket(&self.centres, y) {
            Some(b) => (lerp(&self.k, b), lerp(&self.epsilon, b)),
            None => match near.below(&self.centres, y) {
                Some((_, epsilon_share)) => (self.k[0], epsilon_share * self.epsilon[0]),
                None => (0.0, 0.0),
            },
        }
    }
}

/// What a grain below the profile's first cell centre feels: the two readings of the
/// paper's "first grid point of the calculated flow-velocity region" (§3.3; docs/physics.md
/// §5, `coupling.anchor`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NearBed {
    /// Still fluid: no velocity and no turbulence below the first centre (the first grid
    /// point read as the first point where a velocity is computed).
    Still,
    /// The wall function's log layer continued down from the first centre y_P to the log
    /// law's zero z₀ above the column's bottom (the first grid point read as the bottom of
    /// the flow region): u(y) = u_P ln(y/z₀)/ln(y_P/z₀), continuous at y_P; k = k_P, the log
    /// layer's constant u*²/√C_μ; ε = ε_P y_P/y, the log layer's u*³/(κ y). Still fluid
    /// below z₀.
    LogLayer {
        /// The log law's zero above the column's bottom, m (C_s k_s/E on a rough wall:
        /// Nikuradse's k_s/30 at OpenFOAM's C_s = 0.327 and E = 9.8).
        z0: f64,
    },
}

impl NearBed {
    /// Below the first centre (`centres[0]`) at height `y` (m above the column's bottom):
    /// the share of the first cell's velocity and of its ε a grain feels there, or none
    /// where it feels still fluid.
    fn below(self, centres: &[f64], y: f64) -> Option<(f64, f64)> {
        match self {
            NearBed::Still => None,
            NearBed::LogLayer { z0 } => {
                let y_p = centres[0];
                (y > z0 && y < y_p && y_p > z0).then(|| ((y / z0).ln() / (y_p / z0).ln(), y_p / y))
            }
        }
    }
}

/// A point `y` m above the column's bottom as the column holds it, and the sign of vertical
/// velocities and forces there. The column's top is the symmetry plane of the flow, the
/// centre of the tunnel (docs/physics.md §5): the fluid above it is the mirror image of the
/// fluid below, so a point above the top lies at its mirror height 2H − y, where vertical
/// quantities change sign. Without this rule a grain thrown above the top kept the top's k,
/// and with it the fluctuation that had thrown it, however high it went.
pub fn mirrored(faces: &[f64], y: f64) -> (f64, f64) {
    let top = faces[faces.len() - 1];
    if y > top {
        (2.0 * top - y, -1.0)
    } else {
        (y, 1.0)
    }
}

/// The eddy lifetime of the Monte Carlo fluctuation at height `y` above the column's bottom,
/// s: `constant` × k/ε there (docs/physics.md §5; below the first centre as `near` says), or
/// none where there is no turbulence.
pub fn eddy_lifetime(profile: &Profile, near: NearBed, y: f64, constant: f64) -> Option<f64> {
    let (k, epsilon) = profile.turbulence_at(y, near);
    (k > 0.0 && epsilon > 0.0).then(|| constant * k / epsilon)
}

/// The fluid velocity the grains feel between two exchanges: the profile in x, the column's
/// bottom at `bottom` in the DEM's y, plus the Monte Carlo fluctuation of √(2k/3) per
/// component times the standard normal numbers of the grain's current eddy, when switched
/// on. Its acceleration is the free
/// stream's dU∞/dt = −(1/ρ) ∂p/∂x of the column's forcing, the same at every grain: the
/// du∞/dt of the fluid inertia force (docs/physics.md §2).
pub struct ColumnField<'a> {
    /// The profile of the last exchange.
    pub profile: &'a Profile,
    /// The DEM elevation of the column's bottom, m.
    pub bottom: f64,
    /// What a grain below the first cell centre feels (one-way; a two-way grain sees the
    /// cells through the bed).
    pub near_bed: NearBed,
    /// The grains' eddies of the fluctuation (renewed by the caller before each step), or
    /// none.
    pub fluctuation: Option<&'a Eddies>,
    /// The column's forcing, whose dU∞/dt is the fluid acceleration; none for a column
    /// without one (the fluid inertia force is then zero).
    pub forcing: Option<Forcing>,
    /// Two-way runs: the column seen over each grain's own volume, with the cells' fluid
    /// fraction; none: the paper's rule at the grain's centre, in clear fluid.
    pub bed: Option<BedView<'a>>,
}

/// How a two-way run's grains and the cells of the column through the bed exchange: by
/// which weights a grain sees the cells' velocity, k and fluid fraction, and hands its drag
/// back to them. The fluid fraction itself always comes from the grains' volume in each cell
/// (slices, [`shares`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// The cell that holds the grain's centre, both ways (the particle centroid method,
    /// CFDEMcoupling's "centre"): each cell's fluid balances the grains centred in it, an
    /// exchange that damps every velocity pattern of the cells.
    Centre,
    /// The grain's volume in each cell, both ways (CFDEMcoupling's "divided" for the
    /// force): symmetric, but a velocity pattern no grain's volume average sees (a cell-to-
    /// cell swing under grains larger than a cell) is left undamped and undetermined.
    Volume,
}

impl Kernel {
    /// Calls `weight(cell, w)` for each cell between `faces` that a grain of radius `r`
    /// centred `y` (m above the column's bottom, mirrored above the top) exchanges with, the
    /// weights summing to one.
    pub fn weights(&self, faces: &[f64], y: f64, r: f64, mut weight: impl FnMut(usize, f64)) {
        match self {
            Kernel::Volume => shares(faces, y, r, weight),
            Kernel::Centre => {
                let (y, _) = mirrored(faces, y);
                let n = faces.len() - 1;
                weight(faces.partition_point(|&f| f <= y).saturating_sub(1).min(n - 1), 1.0);
            }
        }
    }
}

/// What a two-way run's grains see of the column through the bed: each cell's velocity, k
/// and fluid fraction averaged over the grain's volume, with the weights (the grain's volume
/// in each cell) by which its drag is handed back to the cells ([`shares`]). Sampling and
/// handing back with the same weights makes the exchange symmetric, so that it damps
/// every velocity pattern the grains can feel and excites none they cannot (a velocity
/// interpolated between cell centres but handed back by volume drove a cell-to-cell
/// oscillation inside the bed). The column's u is the fluid's own (interstitial) velocity of
/// the volume-averaged equation of form A, so the grains see it as it is, not divided by α
/// (docs/physics.md §5).
#[derive(Clone, Copy, Debug)]
pub struct BedView<'a> {
    /// The fluid fraction of each cell, from the grains' volume at the last exchange
    /// ([`Sources::fluid_fraction`]).
    pub fluid_fraction: &'a [f64],
    /// Each grain's radius, m.
    pub radii: &'a [f64],
    /// The fluid's vertical velocity per cell, m/s, and the vertical pressure gradient
    /// −∂p′/∂y per cell that carries the grains' vertical drag, N/m³ ([`ReturnFlow`]); both
    /// empty where the return flow is off.
    pub return_flow: (&'a [f64], &'a [f64]),
    /// The weights of the exchange.
    pub kernel: Kernel,
}

/// The fluid's vertical motion in a two-way column whose bottom is closed (docs/physics.md
/// §8): through every horizontal plane the fluid and the grains carry no net volume, so the
/// fluid of a cell moves at w = −(solid volume flux)/(α V), and its vertical momentum
/// (inertia neglected) balances the grains' vertical drag by a pressure gradient,
/// −∂p′/∂y = f_y/α with f_y the drag on the grains per unit volume. A grain then feels
/// −V ∂p′/∂y: in a uniform suspension its drag over α, which with Di Felice's law settles it
/// at Richardson & Zaki's speed (form A).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReturnFlow {
    /// The fluid's vertical velocity per cell, m/s.
    pub velocity: Vec<f64>,
    /// −∂p′/∂y per cell, N/m³.
    pub gradient: Vec<f64>,
}

impl ReturnFlow {
    /// The return flow of the grains `(height above the column's bottom m, radius m,
    /// vertical velocity m/s, vertical drag N)` in cells between `faces` of volume
    /// `cell_volume` (m³) and fluid fraction `alpha`.
    pub fn of_grains(
        faces: &[f64],
        cell_volume: &[f64],
        alpha: &[f64],
        kernel: Kernel,
        grains: impl Iterator<Item = (f64, f64, f64, f64)>,
    ) -> Self {
        let n = cell_volume.len();
        let (mut flux, mut drag) = (vec![0.0; n], vec![0.0; n]);
        for (y, r, w, f) in grains {
            let (_, sign) = mirrored(faces, y);
            let (w, f) = (sign * w, sign * f);
            let volume = 4.0 / 3.0 * PI * r * r * r;
            shares(faces, y, r, |i, share| flux[i] += share * volume * w);
            kernel.weights(faces, y, r, |i, share| drag[i] += share * f);
        }
        ReturnFlow {
            velocity: (0..n).map(|i| -flux[i] / (alpha[i] * cell_volume[i])).collect(),
            gradient: (0..n).map(|i| drag[i] / (cell_volume[i] * alpha[i])).collect(),
        }
    }
}

impl BedView<'_> {
    /// `values` (one per cell between `faces`) averaged over the volume of grain `particle`
    /// centred `y` (m) above the column's bottom.
    pub fn average(&self, faces: &[f64], values: &[f64], particle: usize, y: f64) -> f64 {
        let mut sum = 0.0;
        self.kernel
            .weights(faces, y, self.radii[particle], |i, w| sum += w * values[i]);
        sum
    }

    /// Two fields averaged as [`BedView::average`] averages one, in one pass over the cells.
    pub fn average_two(&self, faces: &[f64], (a, b): (&[f64], &[f64]), particle: usize, y: f64) -> (f64, f64) {
        let mut sum = (0.0, 0.0);
        self.kernel.weights(faces, y, self.radii[particle], |i, w| {
            sum.0 += w * a[i];
            sum.1 += w * b[i];
        });
        sum
    }
}

impl FluidField for ColumnField<'_> {
    fn velocity(&self, particle: usize, position: &Vec3, _time: f64) -> Vec3 {
        let y = position.y - self.bottom;
        let (u, k) = match &self.bed {
            None => self.profile.at(y, self.near_bed),
            Some(bed) => bed.average_two(&self.profile.faces, (&self.profile.u, &self.profile.k), particle, y),
        };
        let w = match &self.bed {
            Some(bed) if !bed.return_flow.0.is_empty() => {
                mirrored(&self.profile.faces, y).1 * bed.average(&self.profile.faces, bed.return_flow.0, particle, y)
            }
            _ => 0.0,
        };
        match self.fluctuation {
            Some(eddies) if k > 0.0 => {
                let sigma = (2.0 * k / 3.0).sqrt();
                let z = eddies.normals(particle);
                Vec3::new(u + sigma * z[0], w + sigma * z[1], sigma * z[2])
            }
            _ => Vec3::new(u, w, 0.0),
        }
    }

    fn acceleration(&self, _particle: usize, _position: &Vec3, time: f64) -> Vec3 {
        Vec3::new(self.forcing.as_ref().map_or(0.0, |f| f.acceleration(time)), 0.0, 0.0)
    }

    fn has_pressure_force(&self) -> bool {
        self.bed.is_some_and(|b| !b.return_flow.1.is_empty())
    }

    /// The return flow's vertical pressure gradient over the grain's volume, times its volume.
    fn pressure_force(&self, particle: usize, position: &Vec3, _time: f64) -> Vec3 {
        let Some(bed) = &self.bed else {
            return Vec3::zeros();
        };
        let r = bed.radii[particle];
        let y = position.y - self.bottom;
        let g = mirrored(&self.profile.faces, y).1 * bed.average(&self.profile.faces, bed.return_flow.1, particle, y);
        Vec3::new(0.0, 4.0 / 3.0 * PI * r * r * r * g, 0.0)
    }

    /// The cells' fluid fraction over the grain's volume (1 in clear fluid).
    fn fluid_fraction(&self, particle: usize, position: &Vec3, _time: f64) -> f64 {
        match &self.bed {
            None => 1.0,
            Some(bed) => bed.average(
                &self.profile.faces,
                bed.fluid_fraction,
                particle,
                position.y - self.bottom,
            ),
        }
    }
}

/// The volume (m³) of the part of a sphere of radius `r` centred at height `yc` that lies
/// between heights `a` < `b`.
pub fn slice_volume(yc: f64, r: f64, a: f64, b: f64) -> f64 {
    let lo = (a - yc).clamp(-r, r);
    let hi = (b - yc).clamp(-r, r);
    let cap = |z: f64| PI * (r * r * z - z * z * z / 3.0);
    cap(hi) - cap(lo)
}

/// The share of a grain of radius `r` at height `yc` (above the column's bottom) in each
/// cell between `faces`: its volume in the cell over its whole volume. A grain centred
/// above the top counts at its mirror height ([`mirrored`]). What lies above the
/// top goes to the last cell, and what lies below the bottom to the first, so the shares
/// sum to one and no momentum is lost; a two-way column reaches down to the bed wall, so
/// that below its bottom lies only the overlap of a grain with that wall. Calls `share(cell, fraction)` for each non-zero share.
pub fn shares(faces: &[f64], yc: f64, r: f64, mut share: impl FnMut(usize, f64)) {
    let (yc, _) = mirrored(faces, yc);
    let n = faces.len() - 1;
    let volume = 4.0 / 3.0 * PI * r * r * r;
    let first = faces.partition_point(|&f| f <= yc - r).saturating_sub(1).min(n - 1);
    for i in first..n {
        let a = if i == 0 { f64::NEG_INFINITY } else { faces[i] };
        let b = if i == n - 1 { f64::INFINITY } else { faces[i + 1] };
        if a >= yc + r {
            break;
        }
        let v = slice_volume(yc, r, a, b);
        if v > 0.0 {
            share(i, v / volume);
        }
    }
}

/// The DEM's side of a two-way exchange, accumulated over the DEM steps of one interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Sources {
    /// When (the end of the interval).
    pub stamp: Stamp,
    /// Σ_steps Σ_grains w F Δt per cell: the impulse of the fluid's interaction forces on
    /// the grains (drag, and the added-mass force when the fluid inertia force is on), N·s
    /// (x).
    pub impulse: Vec<f64>,
    /// Σ_steps Σ_grains w β Δt per cell, kg.
    pub beta_time: Vec<f64>,
    /// The grains' volume per cell at the end of the interval, m³.
    pub solid_volume: Vec<f64>,
    /// The interval's length, s.
    pub interval: f64,
}

impl Sources {
    /// Empty sources for `cells` cells.
    pub fn new(cells: usize) -> Self {
        Sources {
            stamp: Stamp { exchange: 0, time: 0.0 },
            impulse: vec![0.0; cells],
            beta_time: vec![0.0; cells],
            solid_volume: vec![0.0; cells],
            interval: 0.0,
        }
    }

    /// Clears the sums for a new interval.
    pub fn clear(&mut self) {
        self.impulse.fill(0.0);
        self.beta_time.fill(0.0);
        self.solid_volume.fill(0.0);
        self.interval = 0.0;
    }

    /// Adds one DEM step of length `dt`: each grain's drag coefficient β and interaction
    /// force F with its height above the column's bottom and radius, handed to the cells by
    /// `kernel`'s weights.
    pub fn add_step(
        &mut self,
        faces: &[f64],
        kernel: Kernel,
        grains: impl Iterator<Item = (f64, f64, (f64, Vec3))>,
        dt: f64,
    ) {
        for (y, r, (beta, force)) in grains {
            kernel.weights(faces, y, r, |i, w| {
                self.impulse[i] += w * force.x * dt;
                self.beta_time[i] += w * beta * dt;
            });
        }
        self.interval += dt;
    }

    /// Sets the solid volume per cell from the grains' heights and radii.
    pub fn set_solid_volume(&mut self, faces: &[f64], grains: impl Iterator<Item = (f64, f64)>) {
        self.solid_volume.fill(0.0);
        for (y, r) in grains {
            let v = 4.0 / 3.0 * PI * r * r * r;
            shares(faces, y, r, |i, w| self.solid_volume[i] += w * v);
        }
    }

    /// The column's semi-implicit source S = S_e − S_i u per unit volume and fluid density
    /// (m/s², 1/s) for cells of volume `cell_volume[i]` (m³) and fluid density `rho`, given the
    /// cell velocities `u_seen` the grains saw over the interval:
    /// S_i = Σβ Δt / (ρ V Δt_x), S_e = −Σ F Δt / (ρ V Δt_x) + S_i u_seen. At u = u_seen the
    /// source hands the fluid exactly minus the grains' drag impulse; the implicit part only
    /// damps the fluid's response to it (stable for any β Δt).
    pub fn column_source(&self, cell_volume: &[f64], rho: f64, u_seen: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let t = self.interval.max(1e-300);
        let implicit: Vec<f64> = self
            .beta_time
            .iter()
            .zip(cell_volume)
            .map(|(b, v)| b / (rho * v * t))
            .collect();
        let explicit = self
            .impulse
            .iter()
            .zip(cell_volume)
            .zip(implicit.iter().zip(u_seen))
            .map(|((j, v), (si, u))| -j / (rho * v * t) + si * u)
            .collect();
        (explicit, implicit)
    }

    /// The fluid fraction per cell, 1 − solid volume / cell volume, kept at least `floor`.
    pub fn fluid_fraction(&self, cell_volume: &[f64], floor: f64) -> Vec<f64> {
        self.solid_volume
            .iter()
            .zip(cell_volume)
            .map(|(s, v)| (1.0 - s / v).clamp(floor, 1.0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A profile of two cells of 0.02 m, centred at 0.01 and 0.03 m, with u, k and ε.
    fn two_cells(u: [f64; 2], k: [f64; 2], epsilon: [f64; 2]) -> Profile {
        Profile {
            stamp: Stamp { exchange: 0, time: 0.0 },
            centres: vec![0.01, 0.03],
            faces: vec![0.0, 0.02, 0.04],
            u: u.to_vec(),
            k: k.to_vec(),
            epsilon: epsilon.to_vec(),
            bed_shear: None,
        }
    }

    /// The grains' fluid acceleration is the forcing's dU∞/dt = U_max ω cos ωt at every
    /// height, in the bed too (the pressure gradient acts there as well); regression test
    /// for a field that returned zero, so that the fluid inertia force, when switched on,
    /// silently did nothing in coupled runs.
    #[test]
    fn fluid_acceleration_is_the_free_stream_forcing_everywhere() {
        let profile = two_cells([0.1, 0.2], [0.0, 0.0], [0.0, 0.0]);
        let (u_max, period) = (0.85, 5.0);
        let field = ColumnField {
            profile: &profile,
            bottom: 0.02,
            near_bed: NearBed::Still,
            fluctuation: None,
            forcing: Some(Forcing::Oscillatory {
                u_max,
                period,
                wave: column::Wave::Sine,
                mean_gradient: column::MeanGradient::Constant(0.0),
            }),
            bed: None,
        };
        let omega = 2.0 * PI / period;
        for (t, y) in [(0.0, 0.0), (0.7, 0.025), (1.3, 0.1)] {
            let a = field.acceleration(0, &Vec3::new(0.0, y, 0.0), t);
            assert!((a.x - u_max * omega * (omega * t).cos()).abs() < 1e-15 && a.y == 0.0 && a.z == 0.0);
        }
    }

    /// A sphere's slices over any set of cells sum to its volume; its shares to one.
    #[test]
    fn shares_of_a_grain_sum_to_one() {
        let faces = [0.0, 0.002, 0.005, 0.009, 0.014, 0.02];
        for yc in [-0.01, 0.0005, 0.003, 0.0049, 0.0131, 0.019, 0.05] {
            let mut sum = 0.0;
            shares(&faces, yc, 0.004, |_, w| sum += w);
            assert!((sum - 1.0).abs() < 1e-12, "yc {yc}: {sum}");
        }
        let r = 0.003;
        let whole = slice_volume(0.0, r, -1.0, 1.0);
        assert!((whole - 4.0 / 3.0 * PI * r.powi(3)).abs() < 1e-18);
        assert!((slice_volume(0.0, r, 0.0, 1.0) - whole / 2.0).abs() < 1e-18);
    }

    /// What a two-way grain sees: with the centre kernel the cell of its centre, with the
    /// volume kernel the cells by its volume in each (a grain centred on a face sees the mean
    /// of the two cells); the column's u as it is (form A's interstitial velocity, not u/α).
    #[test]
    fn a_two_way_grain_sees_the_cells_by_the_kernel() {
        let profile = Profile {
            stamp: Stamp { exchange: 0, time: 0.0 },
            centres: vec![0.005, 0.015, 0.025],
            faces: vec![0.0, 0.01, 0.02, 0.03],
            u: vec![0.1, 0.3, 0.5],
            k: vec![0.0; 3],
            epsilon: vec![0.0; 3],
            bed_shear: None,
        };
        let alpha = [0.4, 0.5, 0.9];
        let radii = [0.004];
        let field = |kernel| ColumnField {
            profile: &profile,
            bottom: 0.0,
            near_bed: NearBed::Still,
            fluctuation: None,
            forcing: None,
            bed: Some(BedView {
                fluid_fraction: &alpha,
                radii: &radii,
                return_flow: (&[], &[]),
                kernel,
            }),
        };
        let on_face = Vec3::new(0.0, 0.02, 0.0);
        let inside = Vec3::new(0.0, 0.013, 0.0);
        let centre = field(Kernel::Centre);
        assert_eq!(centre.velocity(0, &inside, 0.0).x, 0.3);
        assert_eq!(centre.fluid_fraction(0, &inside, 0.0), 0.5);
        let volume = field(Kernel::Volume);
        assert!((volume.velocity(0, &on_face, 0.0).x - 0.4).abs() < 1e-12);
        assert!((volume.fluid_fraction(0, &on_face, 0.0) - 0.7).abs() < 1e-12);
        let mut sum = 0.0;
        Kernel::Volume.weights(&profile.faces, 0.013, 0.004, |_, w| sum += w);
        assert!((sum - 1.0).abs() < 1e-12);
    }

    #[test]
    fn profile_is_zero_below_the_first_centre_and_linear_above() {
        let p = two_cells([1.0, 3.0], [0.1, 0.3], [0.5, 0.1]);
        let still = NearBed::Still;
        assert_eq!(p.at(0.005, still), (0.0, 0.0));
        let (u, k) = p.at(0.02, still);
        assert!((u - 2.0).abs() < 1e-12 && (k - 0.2).abs() < 1e-12);
        assert_eq!(p.at(0.035, still), (3.0, 0.3));
        let (k, epsilon) = p.turbulence_at(0.025, still);
        assert!((k - 0.25).abs() < 1e-12 && (epsilon - 0.2).abs() < 1e-12);
        assert_eq!(eddy_lifetime(&p, still, 0.005, 0.3), None);
        assert!((eddy_lifetime(&p, still, 0.04, 0.3).unwrap() - 0.9).abs() < 1e-12);
    }

    /// The log layer below the first centre (the paper's first grid point read as the flow
    /// region's bottom): u = u_P ln(y/z₀)/ln(y_P/z₀), equal to u_P at y_P and zero at z₀ (to
    /// round-off, 1e-12 of u_P), k = k_P, ε = ε_P y_P/y, so the eddy lifetime grows as y/y_P
    /// down to the bed; still fluid below z₀. Its control: the same profile with still fluid
    /// below the first centre gives zero there.
    #[test]
    fn the_log_layer_reaches_from_the_first_centre_down_to_z0() {
        let p = two_cells([1.0, 3.0], [0.1, 0.3], [0.5, 0.1]);
        let log = NearBed::LogLayer { z0: 0.001 };
        let (u, k) = p.at(0.005, log);
        assert!((u - (5.0f64).ln() / (10.0f64).ln()).abs() < 1e-12 && k == 0.1);
        assert!((p.at(0.01 - 1e-12, log).0 - 1.0).abs() < 1e-9);
        assert!(p.at(0.001 + 1e-12, log).0.abs() < 1e-9);
        assert_eq!(p.at(0.0005, log), (0.0, 0.0));
        let (k, epsilon) = p.turbulence_at(0.002, log);
        assert!(k == 0.1 && (epsilon - 0.5 * 5.0).abs() < 1e-12);
        assert!((eddy_lifetime(&p, log, 0.002, 0.3).unwrap() - 0.3 * 0.1 / 2.5).abs() < 1e-15);
        assert_eq!(p.at(0.02, log), p.at(0.02, NearBed::Still));
        assert_eq!(p.at(0.005, NearBed::Still), (0.0, 0.0));
    }

    /// Regression: grains thrown above the two-way column's top kept the top cell's k, and
    /// with it the fluctuation that had thrown them, and climbed to 0.9 m over a 0.15 m
    /// column. Above the top (the tunnel's centre plane) a grain sees the mirror image of
    /// the column, where vertical velocities and forces change sign, and beyond the mirror
    /// of the first centre no turbulence at all.
    #[test]
    fn a_grain_thrown_above_the_top_no_longer_keeps_the_top_turbulence() {
        let p = two_cells([1.0, 3.0], [0.1, 0.3], [0.5, 0.1]);
        assert_eq!(mirrored(&p.faces, 0.03), (0.03, 1.0));
        assert_eq!(mirrored(&p.faces, 0.05), (0.03, -1.0));
        let (u, k) = p.at(0.06, NearBed::Still);
        assert!((u - 2.0).abs() < 1e-12 && (k - 0.2).abs() < 1e-12);
        assert_eq!(p.at(0.075, NearBed::Still), (0.0, 0.0));
        assert_eq!(eddy_lifetime(&p, NearBed::Still, 0.9, 0.3), None);
        let (alpha, radii) = ([0.5, 0.8], [0.002]);
        let (w, gradient) = ([0.0, 0.01], [0.0, 20.0]);
        let field = ColumnField {
            profile: &p,
            bottom: 0.0,
            near_bed: NearBed::Still,
            fluctuation: None,
            forcing: None,
            bed: Some(BedView {
                fluid_fraction: &alpha,
                radii: &radii,
                return_flow: (&w, &gradient),
                kernel: Kernel::Centre,
            }),
        };
        let (below, above) = (Vec3::new(0.0, 0.035, 0.0), Vec3::new(0.0, 0.045, 0.0));
        assert_eq!(field.velocity(0, &above, 0.0), Vec3::new(3.0, -0.01, 0.0));
        assert_eq!(field.velocity(0, &below, 0.0), Vec3::new(3.0, 0.01, 0.0));
        assert_eq!(
            field.pressure_force(0, &above, 0.0),
            -field.pressure_force(0, &below, 0.0)
        );
        assert_eq!(field.fluid_fraction(0, &above, 0.0), 0.8);
        let flow = ReturnFlow::of_grains(
            &p.faces,
            &[1e-3, 1e-3],
            &alpha,
            Kernel::Centre,
            [(0.045, 0.002, 0.5, 1e-3), (0.035, 0.002, -0.5, -1e-3)].into_iter(),
        );
        let volume = 4.0 / 3.0 * PI * 0.002f64.powi(3);
        assert!((flow.velocity[1] - 2.0 * 0.5 * volume / (0.8 * 1e-3)).abs() < 1e-15);
        assert!((flow.gradient[1] + 2.0 * 1e-3 / (0.8 * 1e-3)).abs() < 1e-12);
        assert_eq!(flow.velocity[0], 0.0);
    }
}
