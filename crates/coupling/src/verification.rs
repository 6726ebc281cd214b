//! The coupling's verification suite (`sheetflow validate coupling`): the two-way column
//! through a bed against the standard CFD–DEM cases with known answers. Each function returns
//! one [`Check`] per compared quantity; the tests and the command run the same functions.
//!
//! - [`ergun`]: steady flow through a settled bed of the paper's small grains held in place
//!   (CFDEMcoupling's ErgunTestMPI): the pressure gradient against the superficial velocity
//!   over particle Reynolds numbers from about 1 to 400, against Ergun's equation.
//! - [`settling_in_column`]: one grain settling through the two-way column
//!   (CFDEMcoupling's settlingTestMPI): its terminal speed against the drag law's closed form.
//! - [`hindered_settling`]: a uniform suspension settling through the two-way column with its
//!   return flow, at fluid fractions 0.6–0.9, against Richardson & Zaki's w_t αⁿ.

use crate::coupler::{BuiltinFluid, Coupler, FluidSolver, FluidSources, Mode, Settings};
use crate::exchange::{shares, BedView, ColumnField, Kernel, NearBed, Sources};
use crate::protocol::Stamp;
use column::{Closure, Column, Drive, Forcing, Grid};
use dem::bed::{grid_bed, settle, GridLayout, SettleCriteria};
use dem::verification::Check;
use dem::{ContactModel, Domain, DragLaw, FluidField, FluidProperties, Material, ParticleClass, Vec3, World};
use std::f64::consts::PI;

/// Every check of the suite.
pub fn all() -> Vec<Check> {
    [ergun(), settling_in_column(), hindered_settling()].concat()
}

/// The exchange of the coupled cases (`coupling.kernel`'s default).
const KERNEL: Kernel = Kernel::Centre;

const D: f64 = 5.15e-3;
const SIGMA: f64 = 1318.0;
const RHO: f64 = 1000.0;
const NU: f64 = 1.0e-6;

fn small_grains() -> Vec<ParticleClass> {
    vec![ParticleClass {
        name: "small".into(),
        diameter: D,
        density: SIGMA,
        material: Material {
            youngs_modulus: 5.0e5,
            poisson_ratio: 0.3,
        },
        rotates: true,
    }]
}

/// The engine's settings of the coupled cases (own-load Hertz contact, Di Felice drag), at
/// the stable time step.
fn config(domain: Domain) -> dem::Config {
    let mut config = dem::Config {
        dt: 1e-12,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        domain,
        fluid: FluidProperties {
            drag: DragLaw::DiFelice,
            ..FluidProperties::water()
        },
        contact: ContactModel::OwnLoad {
            damping_ratio: 1.0,
            friction: 0.4,
            clamp_tension: false,
        },
        wall_material: Material {
            youngs_modulus: 5.0e5,
            poisson_ratio: 0.3,
        },
        skin: 1e-3,
        safety_factor: 0.5,
        max_overlap_fraction: 0.25,
        velocity_prediction: 0.5,
        background_damping: 0.0,
        precision: dem::Precision::Double,
    };
    config.dt = World::new(config.clone(), small_grains(), Default::default())
        .expect("the grains' constants")
        .stability()
        .dt_allowed();
    config
}

/// Ergun's (1952) pressure gradient −dp/dx (Pa/m) through a packed bed of fluid fraction
/// `alpha` of spheres of diameter `d` (m) at superficial velocity `us` (m/s):
/// 150 μ (1 − α)² U/(α³ d²) + 1.75 ρ (1 − α) U²/(α³ d).
pub fn ergun_gradient(alpha: f64, d: f64, us: f64) -> f64 {
    let solid = 1.0 - alpha;
    150.0 * RHO * NU * solid * solid * us / (alpha.powi(3) * d * d) + 1.75 * RHO * solid * us * us / (alpha.powi(3) * d)
}

/// Steady flow through a packed bed held in place, as CFDEMcoupling's ErgunTestMPI runs it:
/// a bed of 1,200 grains of d₁ settled in still water, held still, and the column through it
/// from the bed wall to 70 % of the bed's depth (so that every cell lies in the bed), in
/// cells of d₁, laminar, driven by a steady kinematic pressure gradient G. At steady state
/// each cell's share α G of the gradient balances the Di Felice drag of the grains in it
/// (form A, docs/physics.md §5); Ergun's −dp/dx at the cells' superficial velocity α u is
/// compared with ρ G, pooled over the cells at least 2 d₁ above the bed wall (the wall
/// loosens the packing below) and a d₁ below the window's top (whose cells miss the part of
/// the grains centred above it, which lie outside the window).
///
/// Tolerance 0.2: Di Felice's fit and Ergun's correlation are two fits to packed-bed data,
/// and they differ by up to 16 % at α = 0.39–0.45 over these Reynolds numbers (evaluated
/// from both formulas by hand: the fit's α^−(χ+1) falls faster with α than Ergun's α^−3);
/// the settled bed's interior lies in that range.
pub fn ergun() -> Vec<Check> {
    let bed = HeldBed::settle();
    [0.005, 0.05, 0.5, 5.0, 30.0]
        .into_iter()
        .map(|gradient| {
            let u = bed.steady_flow(gradient);
            bed.ergun_check(&u, gradient)
        })
        .collect()
}

/// Ergun's packed bed: a settled bed of d₁ held in place (its grains keep the settled
/// positions and have no velocity), seen through a column that is a window of it, its top
/// at 0.7 of the bed's height; the grains centred above it lie outside the window (were they
/// counted, the top's mirror rule would fold them back into its cells).
struct HeldBed {
    grid: Grid,
    positions: Vec<Vec3>,
    radii: Vec<f64>,
    cell_volume: Vec<f64>,
    alpha: Vec<f64>,
    fluid: FluidProperties,
    grain: dem::particles::ClassConstants,
}

impl HeldBed {
    /// Settles 1,200 grains of d₁ in a 0.06 m × 0.04 m flume and keeps the window.
    fn settle() -> Self {
        let (length, width) = (0.06, 0.04);
        let classes = small_grains();
        let config = config(Domain::flume(length, width));
        let layout = GridLayout {
            counts: vec![1200],
            length,
            width,
            gap: 0.1 * D,
            jitter: 0.3,
            seed: 11,
        };
        let mut world = World::new(
            config.clone(),
            classes.clone(),
            grid_bed(&classes, &layout).expect("the bed fits"),
        )
        .expect("a valid scene");
        let criteria = SettleCriteria {
            rms_speed: 1e-3,
            max_time: 10.0,
            check_interval: 0.05,
        };
        settle(&mut world, &criteria, |_, _| {}).expect("the bed settles");
        let settled = &world.state().position;
        let top = settled.iter().map(|p| p.y).fold(0.0, f64::max);
        let height = 0.7 * top;
        let positions: Vec<Vec3> = settled.iter().filter(|p| p.y < height).copied().collect();
        let faces: Vec<f64> = {
            let n = (height / D).floor() as usize;
            (0..=n).map(|i| i as f64 * D).collect()
        };
        let grid = Grid::from_faces(faces);
        let cell_volume: Vec<f64> = (0..grid.len()).map(|i| grid.width(i) * length * width).collect();
        let mut sources = Sources::new(grid.len());
        sources.set_solid_volume(&grid.faces, positions.iter().map(|p| (p.y, 0.5 * D)));
        let alpha = sources.fluid_fraction(&cell_volume, 0.05);
        HeldBed {
            radii: vec![0.5 * D; positions.len()],
            grid,
            positions,
            cell_volume,
            alpha,
            fluid: config.fluid,
            grain: world.class_constants()[0],
        }
    }

    /// The laminar column's velocity through the held bed under the steady pressure
    /// `gradient` (m/s² of −(1/ρ)∂p/∂x) with the grains' drag, after 400 exchanges of 0.05 s
    /// (the coupler's fluid).
    fn steady_flow(&self, gradient: f64) -> Vec<f64> {
        let column = Column::new(
            self.grid.clone(),
            NU,
            Closure::Laminar,
            Drive::Pressure(Forcing::Steady { gradient }),
        );
        let mut fluid = BuiltinFluid::new(column, 1, 0.05);
        let stamp = Stamp { exchange: 0, time: 0.0 };
        let mut profile = fluid.profile(stamp);
        let mut sources = Sources::new(self.grid.len());
        for _ in 0..400 {
            let field = ColumnField {
                profile: &profile,
                bottom: 0.0,
                near_bed: NearBed::Still,
                fluctuation: None,
                forcing: None,
                bed: Some(BedView {
                    fluid_fraction: &self.alpha,
                    radii: &self.radii,
                    return_flow: (&[], &[]),
                    kernel: KERNEL,
                }),
            };
            let grains = self.positions.iter().enumerate().map(|(p, x)| {
                let u = field.velocity(p, x, 0.0);
                let beta = self
                    .fluid
                    .drag_coefficient(&self.grain, &u, field.fluid_fraction(p, x, 0.0));
                (x.y, 0.5 * D, (beta, u * beta))
            });
            sources.clear();
            sources.add_step(&self.grid.faces, KERNEL, grains, 1.0);
            let (explicit, implicit) = sources.column_source(&self.cell_volume, RHO, &profile.u);
            let inputs = FluidSources {
                explicit,
                implicit,
                fluid_fraction: self.alpha.clone(),
            };
            profile = fluid.advance(stamp, Some(&inputs)).expect("a steady flow stays finite");
        }
        profile.u
    }

    /// Ergun's −dp/dx at the superficial velocity of `u` against the imposed ρ `gradient`,
    /// pooled over the cells at least 2 d₁ above the bed wall and a d₁ below the window's top.
    fn ergun_check(&self, u: &[f64], gradient: f64) -> Check {
        let (grid, alpha) = (&self.grid, &self.alpha);
        let window_top = grid.faces[grid.len()];
        let cells: Vec<usize> = (0..grid.len())
            .filter(|&i| grid.faces[i] >= 2.0 * D && grid.faces[i + 1] <= window_top - D)
            .collect();
        let ergun = cells
            .iter()
            .map(|&i| ergun_gradient(alpha[i], D, alpha[i] * u[i]))
            .sum::<f64>()
            / cells.len() as f64;
        let us = cells.iter().map(|&i| alpha[i] * u[i]).sum::<f64>() / cells.len() as f64;
        let a = cells.iter().map(|&i| alpha[i]).sum::<f64>() / cells.len() as f64;
        Check::new(
            format!(
                "Ergun: packed bed of d₁ held in place, α = {a:.3}, Re_p = {:.3}",
                us * D / NU
            ),
            "−dp/dx at the superficial velocity (Pa/m)",
            ergun,
            RHO * gradient,
            0.2,
        )
    }
}

/// One grain of d₁ released at rest high in a two-way column through the bed (wide plan, so
/// that its own volume leaves the fluid fraction at least 0.9997: a hindrance below
/// 1e-3) reaches Di Felice's terminal speed in clear fluid, the root of
/// (σ − ρ) V g = ½ ρ A₂ d² C_D(Re) w² (the closed form of settlingTestMPI), within 2e-3: the
/// drag sees the half-step velocity (1e-3, as in `validate dem`) and the fluid fraction the
/// grain's own volume leaves.
pub fn settling_in_column() -> Vec<Check> {
    let (length, width) = (0.2, 0.2);
    let config = config(Domain::flume(length, width));
    let mut state = dem::ParticleState::default();
    state.push(0, Vec3::new(0.1, 0.25, 0.1));
    let world = World::new(config, small_grains(), state).expect("one grain");
    let grid = Grid::through_bed(0.01, D, 0.3, 1.0);
    let mut coupler = still_column(world, &grid, length * width, false);
    let w = terminal_speed();
    while coupler.world.time() < 1.0 {
        coupler.exchange_step().expect("a lone grain settles");
    }
    let mut lowest = 1.0f64;
    shares(&grid.faces, coupler.world.state().position[0].y, 0.5 * D, |i, _| {
        lowest = lowest.min(coupler.fluid_fraction()[i]);
    });
    vec![Check::new(
        format!("settling in the two-way column, Di Felice (α ≥ {lowest:.4} at the grain)"),
        "terminal speed (m/s)",
        w,
        -coupler.world.state().velocity[0].y,
        2e-3,
    )]
}

/// `world` coupled two-way to a laminar column of still water on `grid` (its bottom at the
/// bed wall) over a plan of `area` m², exchanging every 10 DEM steps, with or without the
/// return flow.
fn still_column(world: World, grid: &Grid, area: f64, return_flow: bool) -> Coupler<BuiltinFluid> {
    let interval = 10.0 * world.config().dt;
    let column = Column::new(
        grid.clone(),
        NU,
        Closure::Laminar,
        Drive::Pressure(Forcing::Steady { gradient: 0.0 }),
    );
    let settings = Settings {
        mode: Mode::TwoWay,
        steps_per_exchange: 10,
        bottom: 0.0,
        near_bed: NearBed::Still,
        fluctuation: None,
        eddy_lifetime: 0.3,
        density: RHO,
        cell_volume: (0..grid.len()).map(|i| grid.width(i) * area).collect(),
        fluid_fraction_floor: 0.05,
        return_flow,
        kernel: KERNEL,
        forcing: None,
    };
    Coupler::new(world, BuiltinFluid::new(column, 1, interval), settings, 0)
}

/// The terminal speed of a lone grain of d₁ in clear fluid under Di Felice's law, m/s: the
/// root of (σ − ρ) V g = ½ ρ A₂ d² C_D(Re) w², by bisection.
fn terminal_speed() -> f64 {
    let volume = PI / 6.0 * D.powi(3);
    let weight = (SIGMA - RHO) * volume * 9.81;
    let b = 0.5 * RHO * PI / 4.0 * D * D;
    let (mut lo, mut hi) = (1e-6, 10.0);
    for _ in 0..200 {
        let w = 0.5 * (lo + hi);
        if b * DragLaw::DiFelice.coefficient(w * D / NU, 1.0) * w * w > weight {
            hi = w
        } else {
            lo = w
        }
    }
    0.5 * (lo + hi)
}

/// A uniform suspension of grains of d₁ settling through the two-way column at fluid
/// fraction α = 0.6, 0.7, 0.8, 0.9: 30 layers of 6 × 6 grains on a square lattice of
/// spacing s, 1 − α = (π/6)(d/s)³, in a flume of 6 s × 6 s with its bed wall 0.1 m below,
/// and the column in cells of s (so that every cell holds one layer's volume and α is the
/// same in each while the layers move). With the return flow and its pressure gradient
/// (docs/physics.md §8), after 0.4 s the middle 15 layers settle at Richardson & Zaki's
/// w_t αⁿ, w_t the lone grain's terminal speed (Re_t ≈ 960) and n = 2.39 (their exponent above
/// Re_t = 500). Tolerance 0.05: Di Felice's fit in form A gives 1–3 % below that (evaluated
/// from both formulas by hand), and the lattice's fronts, which see clear fluid on one side,
/// stay outside the middle layers over the time.
pub fn hindered_settling() -> Vec<Check> {
    let w_t = terminal_speed();
    [0.6, 0.7, 0.8, 0.9]
        .into_iter()
        .map(|alpha: f64| {
            Check::new(
                format!("hindered settling, Di Felice with the return flow, α = {alpha}"),
                "settling speed (m/s)",
                w_t * alpha.powf(2.39),
                suspension_speed(alpha, true),
                0.05,
            )
        })
        .collect()
}

/// The mean settling speed (m/s) of the middle 15 layers of [`hindered_settling`]'s
/// suspension at fluid fraction `alpha` after 0.4 s, with or without the return flow.
pub fn suspension_speed(alpha: f64, return_flow: bool) -> f64 {
    let s = D * (PI / 6.0 / (1.0 - alpha)).cbrt();
    let (side, layers) = (6usize, 30usize);
    let plan = side as f64 * s;
    let config = config(Domain::flume(plan, plan));
    let base = (0.1 / s).round() * s;
    let mut state = dem::ParticleState::default();
    for j in 0..layers {
        for i in 0..side {
            for k in 0..side {
                let at = |m: usize| (m as f64 + 0.5) * s;
                state.push(0, Vec3::new(at(i), base + at(j), at(k)));
            }
        }
    }
    let world = World::new(config, small_grains(), state).expect("a suspension");
    let cells = ((base / s).round() as usize) + layers + 10;
    let grid = Grid::from_faces((0..=cells).map(|i| i as f64 * s).collect());
    let mut coupler = still_column(world, &grid, plan * plan, return_flow);
    while coupler.world.time() < 0.4 {
        coupler.exchange_step().expect("the suspension settles");
    }
    let per_layer = side * side;
    let middle = (layers / 4) * per_layer..(layers / 4 + layers / 2) * per_layer;
    let count = middle.len() as f64;
    -coupler.world.state().velocity[middle].iter().map(|v| v.y).sum::<f64>() / count
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ergun's equation by hand at one point: α = 0.4, d = 5 mm, U = 0.01 m/s gives
    /// 150·1e-3·0.36·0.01/(0.064·2.5e-5) + 1.75·1000·0.6·1e-4/(0.064·5e-3) = 337.5 + 328.125.
    #[test]
    fn ergun_gradient_matches_its_formula() {
        let got = ergun_gradient(0.4, 5e-3, 0.01);
        assert!((got - 665.625).abs() < 1e-9, "{got}");
    }
}
