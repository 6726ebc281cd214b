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
    /// Per grain of the world, its place in `particles` plus one (0: not watched).
    lookup: Vec<u32>,
}

impl Trace {
    /// A trace of `particles`, empty so far.
    pub fn new(particles: Vec<usize>) -> Self {
        Trace {
            particles,
            rows: Vec::new(),
            lookup: Vec::new(),
        }
    }

    /// Records the watched grains after a step of `world` in `fluid`. The contacts are
    /// counted in one pass over the neighbour list, whatever the number of watched grains.
    pub fn record(&mut self, world: &World, fluid: &impl FluidField) {
        let state = world.state();
        let radius = |p: usize| world.class_constants()[state.class[p] as usize].radius;
        let period = world.config().domain.periodic_length;
        let walls = &world.config().domain.walls;
        let list = world.neighbours();
        if self.lookup.len() != state.len() {
            self.lookup = vec![0; state.len()];
            for (s, &p) in self.particles.iter().enumerate() {
                self.lookup[p] = s as u32 + 1;
            }
        }
        let lookup = &self.lookup;
        let slot = |p: usize| lookup[p].checked_sub(1).map(|s| s as usize);
        let mut contacts: Vec<usize> = self
            .particles
            .iter()
            .map(|&p| {
                walls
                    .iter()
                    .filter(|w| w.distance(&state.position[p]) < radius(p))
                    .count()
            })
            .collect();
        for k in 0..list.len() {
            let (i, j) = (list.owner[k] as usize, list.partner[k] as usize);
            let (si, sj) = (slot(i), slot(j));
            if (si.is_some() || sj.is_some())
                && minimum_image(state.position[j] - state.position[i], period).norm() < radius(i) + radius(j)
            {
                for s in [si, sj].into_iter().flatten() {
                    contacts[s] += 1;
                }
            }
        }
        let samples = self
            .particles
            .iter()
            .zip(contacts)
            .map(|(&p, contacts)| GrainSample {
                position: state.position[p],
                velocity: state.velocity[p],
                spin: state.angular_velocity[p],
                force: world.forces()[p],
                fluid: fluid.velocity(p, &state.position[p], world.time()),
                contacts,
            })
            .collect();
        self.rows.push((world.time(), samples));
    }
}
