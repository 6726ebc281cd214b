//! The step-by-step history of a few grains: what a run that stopped on an overlap is
//! replayed with (from its last checkpoint, bit for bit), so that the report can say how the
//! contact came about — a fast approach, a slow squeeze, a pinch against a wall — and not only
//! where it ended.

use dem::neighbour::minimum_image;
use dem::{FluidField, Vec3, World};

/// One grain at the end of one DEM step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainSample {
    /// Centre, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub spin: Vec3,
    /// The total force of the step (contacts, walls, weight, fluid), N.
    pub force: Vec3,
    /// The fluid velocity the grain saw, fluctuation included, m/s.
    pub fluid: Vec3,
    /// How many grains and walls it touches.
    pub contacts: usize,
}

/// The history of the watched grains, one row per DEM step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// The watched grains, by index.
    pub particles: Vec<usize>,
    /// Per step: the simulated time (s) and each watched grain, in the order of `particles`.
    pub rows: Vec<(f64, Vec<GrainSample>)>,
}

impl Trace {
    /// A trace of `particles`, empty so far.
    pub fn new(particles: Vec<usize>) -> Self {
        Trace {
            particles,
            rows: Vec::new(),
        }
    }

    /// Records the watched grains after a step of `world` in `fluid`.
    pub fn record(&mut self, world: &World, fluid: &impl FluidField) {
        let state = world.state();
        let radius = |p: usize| world.class_constants()[state.class[p] as usize].radius;
        let period = world.config().domain.periodic_length;
        let walls = &world.config().domain.walls;
        let list = world.neighbours();
        let samples = self
            .particles
            .iter()
            .map(|&p| {
                let touching_grains = (0..list.len())
                    .filter(|&k| {
                        let (i, j) = (list.owner[k] as usize, list.partner[k] as usize);
                        (i == p || j == p)
                            && minimum_image(state.position[j] - state.position[i], period).norm()
                                < radius(i) + radius(j)
                    })
                    .count();
                let touching_walls = walls
                    .iter()
                    .filter(|w| w.distance(&state.position[p]) < radius(p))
                    .count();
                GrainSample {
                    position: state.position[p],
                    velocity: state.velocity[p],
                    spin: state.angular_velocity[p],
                    force: world.forces()[p],
                    fluid: fluid.velocity(p, &state.position[p], world.time()),
                    contacts: touching_grains + touching_walls,
                }
            })
            .collect();
        self.rows.push((world.time(), samples));
    }
}
