//! The world: particles, walls, contacts and the time step.

use crate::contact::{
    rotate_into_tangent_plane, ContactForce, ContactLaw, ContactModel, Contacts, Geometry, PairTable, Side, TableTask,
};
use crate::fluid::{FluidField, FluidProperties, FluidTerms};
use crate::integrate;
use crate::lanes::LaneSet;
use crate::neighbour::{minimum_image, NeighbourList};
use crate::particles::{ClassConstants, Material, ParticleClass, ParticleState};
use crate::sleep::{Sleep, SleepState, Turn};
use crate::stability::StabilityReport;
use crate::walls::Wall;
use crate::Vec3;
use rayon::prelude::*;

mod budget;
mod pairs;
mod sleepers;
pub use budget::{ClassBudget, ForceBudget, Term};
use pairs::pair_forces;
use sleepers::{restore_kept, sleep_turns, SleepScene};

/// Particles per parallel task of the per-particle loops.
///
/// Each block is a task of its own (`with_max_len(1)`), so that a thread that runs out of
/// work takes the other's next block: rayon's default halves would leave one thread waiting
/// for the other's rest, and the cost of a block varies (the grains at the walls, the pairs
/// of a row). On two threads this gave about 4 % (`sheetflow bench --threads 2`), and
/// blocks of 128 grains rather than 256 (a shorter wait for the last) another 7 %.
const BLOCK: usize = 128;

/// The computational domain: an optional periodic x and a set of flat walls.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Length L in m of the periodic streamwise direction; `None` for an open x.
    pub periodic_length: Option<f64>,
    /// The flat walls.
    pub walls: Vec<Wall>,
}

impl Domain {
    /// The paper's flume section: periodic x of length `length`, the bed y = 0 and side walls
    /// at z = 0 and z = `width`.
    pub fn flume(length: f64, width: f64) -> Self {
        let [a, b] = Wall::sides(width);
        Domain {
            periodic_length: Some(length),
            walls: vec![Wall::bed(), a, b],
        }
    }
}

/// Everything the engine needs besides the particles.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Time step Δt in s.
    pub dt: f64,
    /// Gravitational acceleration in m/s² (the paper: (0, −9.81, 0)).
    pub gravity: Vec3,
    /// Periodicity and walls.
    pub domain: Domain,
    /// The fluid's properties and which fluid forces act.
    pub fluid: FluidProperties,
    /// The contact law and its parameters.
    pub contact: ContactModel,
    /// The walls' material (the paper: acrylic, E = 5.0e5 Pa, ν = 0.3).
    pub wall_material: Material,
    /// Verlet skin in m.
    pub skin: f64,
    /// The fraction of the scheme's stable step that a run may use.
    pub safety_factor: f64,
    /// The largest overlap allowed, as a fraction of the smaller diameter of a pair; beyond
    /// it the run stops with an error.
    pub max_overlap_fraction: f64,
    /// Velocity prediction λ ∈ [1/2, 1] of the dashpot and drag forces (see
    /// [`crate::integrate`]): 1/2 as in LAMMPS, 1 for second-order damped contacts.
    pub velocity_prediction: f64,
    /// Rate γ in 1/s of a background damping force −γ m v on every grain: a packing aid for
    /// settling a dry bed, zero in a physical run.
    pub background_damping: f64,
    /// The precision of the contact law in the pair kernel.
    pub precision: Precision,
}

/// The precision the pair kernel computes the contact law in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// Everything in `f64`.
    #[default]
    Double,
    /// Positions, velocities, springs and every sum in `f64`; the pair's geometry relative to
    /// the pair and its contact law in `f32`, from the separation on (`world/pairs.rs`). The
    /// walls, the fluid and the integration stay `f64`.
    Mixed,
}

/// A horizontal oscillating body force on a group of particles: a = A sin(2π (t − t₀)/T) x̂,
/// applied as m a. The reference benchmark shakes the top of a bed with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Shaking {
    /// Amplitude A in m/s².
    pub amplitude: f64,
    /// Period T in s.
    pub period: f64,
    /// Start time t₀ in s.
    pub start_time: f64,
    /// Which particles are shaken.
    pub members: Vec<bool>,
}

/// A set-up the engine refuses.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SetupError {
    /// The time step exceeds the stable step times the safety factor.
    #[error(
        "time step {dt:.3e} s is too large: the {mode} contact mode (ω = {omega:.1} rad/s, damping ratio {zeta:.2}) \
         is stable only below {limit:.3e} s with this integrator, and the safety factor {safety} allows at most \
         {allowed:.3e} s. Set the time step to {allowed:.3e} s or less, or soften the contact. (The paper's eq. 16 \
         would allow {eq16:.3e} s{eq16_note}.)"
    )]
    UnstableTimeStep {
        /// The requested step, s.
        dt: f64,
        /// The limiting mode.
        mode: String,
        /// Its natural frequency, rad/s.
        omega: f64,
        /// Its damping ratio.
        zeta: f64,
        /// The mode's stable step, s.
        limit: f64,
        /// The safety factor.
        safety: f64,
        /// The largest step allowed, s.
        allowed: f64,
        /// The paper's bound, s.
        eq16: f64,
        /// Whether eq. 16 is itself unstable here, as words.
        eq16_note: String,
    },
    /// A parameter is out of its range.
    #[error("{0}")]
    Invalid(String),
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StepError {
    /// A position or velocity became NaN or infinite.
    #[error("at t = {time:.6} s (step {step}) particle {particle} has a non-finite position or velocity: the integration blew up; reduce the time step")]
    NonFinite {
        /// Simulated time, s.
        time: f64,
        /// Step number.
        step: u64,
        /// The first particle found.
        particle: usize,
    },
    /// Two grains (or a grain and a wall) overlap more than allowed.
    #[error("at t = {time:.6} s (step {step}) {what} overlap by {fraction:.3} of the smaller diameter, beyond the limit {limit}: the contacts are too soft or the time step too large (or grains were placed overlapping)")]
    Overlap {
        /// Simulated time, s.
        time: f64,
        /// Step number.
        step: u64,
        /// Which grains, in words.
        what: String,
        /// Which grains, by index: what a caller needs to follow them.
        contact: Touching,
        /// The overlap as a fraction of the smaller diameter.
        fraction: f64,
        /// The allowed fraction.
        limit: f64,
    },
}

/// The contact an overlap stop names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Touching {
    /// Two grains, by index.
    Particles(usize, usize),
    /// A grain and a wall, by their indices (the wall's in [`Domain::walls`]).
    Wall {
        /// The grain.
        particle: usize,
        /// The wall.
        wall: usize,
    },
}

/// The force F (N) of one listed pair on its first particle and the lever n × F_t (N) of its
/// moment, as one row of numbers for the pair kernel's lane stores: (F_x, F_y, F_z, L_x,
/// L_y, L_z).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
struct PairForce {
    numbers: [f64; 6],
}

impl PairForce {
    /// The force on the first particle, N.
    #[inline(always)]
    fn force(&self) -> Vec3 {
        Vec3::new(self.numbers[0], self.numbers[1], self.numbers[2])
    }

    /// The lever n × F_t, N.
    #[inline(always)]
    fn lever(&self) -> Vec3 {
        Vec3::new(self.numbers[3], self.numbers[4], self.numbers[5])
    }
}

/// Everything needed to continue a run exactly where it stopped: the particle state, the
/// forces of the last step, and the tangential springs of the contacts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    /// Positions, velocities, angular velocities and classes.
    pub state: ParticleState,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Total force on each particle at `time`, N.
    pub force: Vec<Vec3>,
    /// Total torque on each particle at `time`, N·m.
    pub torque: Vec<Vec3>,
    /// (i, j, spring) of each particle pair with a non-zero tangential spring, m.
    pub pair_springs: Vec<(u32, u32, Vec3)>,
    /// The wall springs, one per particle and wall (particle-major), m.
    pub wall_springs: Vec<Vec3>,
    /// Each grain's sleep (empty where sleeping is off, see [`crate::sleep`]).
    pub sleep: SleepState,
    /// (i, j, force on i (N), lever n × F_t (N)) of each touching pair of two sleepers: the
    /// force it keeps until one of them wakes.
    pub kept_pairs: Vec<(u32, u32, [f64; 6])>,
}

impl Snapshot {
    /// The same snapshot with the particles numbered anew: particle k of the result is
    /// particle `order[k]` of this one (see [`ParticleState::renumbered`]). Each pair spring
    /// moves to its pair's new numbers, negated where the pair's first and second particle
    /// change places: the spring is the first particle's tangential displacement relative to
    /// the second's. A world resumed from it has the same contacts and springs; only the order
    /// of its sums, and so the last bits of its forces, differ.
    ///
    /// # Panics
    /// If `order` is not a permutation of the particles.
    pub fn renumbered(&self, order: &[usize]) -> Snapshot {
        let n = self.state.len();
        let state = self.state.renumbered(order);
        let mut number = vec![0u32; n];
        for (k, &p) in order.iter().enumerate() {
            number[p] = k as u32;
        }
        let n_walls = self.wall_springs.len().checked_div(n).unwrap_or(0);
        Snapshot {
            state,
            time: self.time,
            steps: self.steps,
            force: order.iter().map(|&p| self.force[p]).collect(),
            torque: order.iter().map(|&p| self.torque[p]).collect(),
            pair_springs: self
                .pair_springs
                .iter()
                .map(|&(i, j, spring)| {
                    let (a, b) = (number[i as usize], number[j as usize]);
                    if a < b {
                        (a, b, spring)
                    } else {
                        (b, a, -spring)
                    }
                })
                .collect(),
            wall_springs: order
                .iter()
                .flat_map(|&p| &self.wall_springs[p * n_walls..(p + 1) * n_walls])
                .cloned()
                .collect(),
            sleep: match self.sleep.asleep.len() {
                0 => SleepState::default(),
                _ => SleepState {
                    asleep: order.iter().map(|&p| self.sleep.asleep[p]).collect(),
                    quiet_steps: order.iter().map(|&p| self.sleep.quiet_steps[p]).collect(),
                },
            },
            // The force on the pair's new first grain is the negated force on its old first
            // grain where the two change places; the lever n × F_t is the same for both.
            kept_pairs: self
                .kept_pairs
                .iter()
                .map(|&(i, j, numbers)| {
                    let (a, b) = (number[i as usize], number[j as usize]);
                    if a < b {
                        (a, b, numbers)
                    } else {
                        let [fx, fy, fz, lx, ly, lz] = numbers;
                        (b, a, [-fx, -fy, -fz, lx, ly, lz])
                    }
                })
                .collect(),
        }
    }
}

/// The simulated world.
pub struct World {
    config: Config,
    classes: Vec<ParticleClass>,
    constants: Vec<ClassConstants>,
    radius: Vec<f64>,
    weight: Vec<Vec3>,
    contacts: Contacts,
    stability: StabilityReport,
    state: ParticleState,
    neighbours: NeighbourList,
    kinematics: Vec<integrate::Kinematics>,
    near_walls: Vec<u8>,
    buffers: ForceBuffers,
    shaking: Option<Shaking>,
    sleep: Option<Sleep>,
    sleep_state: SleepState,
    lanes: LaneSet,
    time: f64,
    steps: u64,
    max_overlap: f64,
    non_finite: Option<usize>,
}

impl World {
    /// Builds a world, checking the set-up and the time step, and computes the forces of the
    /// initial state (contacts, walls, weight; the fluid forces join from the first step on,
    /// with the field passed to [`World::step`]).
    pub fn new(config: Config, classes: Vec<ParticleClass>, state: ParticleState) -> Result<Self, SetupError> {
        let mut world = Self::assemble(config, classes, state, true)?;
        world.compute_forces(&crate::fluid::QuiescentFluid);
        Ok(world)
    }

    /// [`World::new`] without the refusal of a time step beyond the stable one: for stability
    /// studies that must run past the bound to see where a scheme fails. The run-time guards
    /// still stop a blow-up (a NaN or an excessive overlap) with a [`StepError`].
    pub fn new_unchecked(
        config: Config,
        classes: Vec<ParticleClass>,
        state: ParticleState,
    ) -> Result<Self, SetupError> {
        let mut world = Self::assemble(config, classes, state, false)?;
        world.compute_forces(&crate::fluid::QuiescentFluid);
        Ok(world)
    }

    /// Continues a run from a snapshot; stepping on gives the same numbers, bit for bit, as
    /// the run that took it.
    pub fn resume(config: Config, classes: Vec<ParticleClass>, snapshot: Snapshot) -> Result<Self, SetupError> {
        let n = snapshot.state.len();
        let n_walls = config.domain.walls.len().max(1);
        if snapshot.force.len() != n || snapshot.torque.len() != n || snapshot.wall_springs.len() != n * n_walls {
            return Err(SetupError::Invalid(format!(
                "snapshot arrays do not match its {n} particles and {n_walls} wall slots"
            )));
        }
        let mut world = Self::assemble(config, classes, snapshot.state, true)?;
        world.time = snapshot.time;
        world.steps = snapshot.steps;
        world.buffers.force = snapshot.force;
        world.buffers.torque = snapshot.torque;
        world.buffers.wall_spring = snapshot.wall_springs;
        if !snapshot.sleep.asleep.is_empty() {
            if snapshot.sleep.asleep.len() != n || snapshot.sleep.quiet_steps.len() != n {
                return Err(SetupError::Invalid(format!(
                    "snapshot's sleep state does not match its {n} particles"
                )));
            }
            world.sleep_state = snapshot.sleep;
        }
        let nl = &mut world.neighbours;
        for (i, j, spring) in snapshot.pair_springs {
            match nl.slot(i, j) {
                Some(k) => nl.spring[k] = spring,
                None => {
                    return Err(SetupError::Invalid(format!(
                        "snapshot has a spring between particles {i} and {j}, which are not neighbours"
                    )))
                }
            }
        }
        restore_kept(&world.neighbours, &mut world.buffers.pair, &snapshot.kept_pairs)?;
        Ok(world)
    }

    /// The snapshot to resume from.
    pub fn snapshot(&self) -> Snapshot {
        let nl = &self.neighbours;
        Snapshot {
            state: self.state.clone(),
            time: self.time,
            steps: self.steps,
            force: self.buffers.force.clone(),
            torque: self.buffers.torque.clone(),
            pair_springs: (0..nl.len())
                .filter(|&k| nl.spring[k] != Vec3::zeros())
                .map(|k| (nl.owner[k], nl.partner[k], nl.spring[k]))
                .collect(),
            wall_springs: self.buffers.wall_spring.clone(),
            sleep: self.sleep_state.clone(),
            kept_pairs: self.kept_pairs(),
        }
    }

    /// The touching pairs of two sleepers with the force each keeps, as
    /// [`Snapshot::kept_pairs`] holds them (none where sleeping is off).
    fn kept_pairs(&self) -> Vec<(u32, u32, [f64; 6])> {
        let (nl, asleep) = (&self.neighbours, &self.sleep_state.asleep);
        if asleep.is_empty() {
            return Vec::new();
        }
        (0..nl.len())
            .filter(|&k| {
                let pf = &self.buffers.pair[k];
                asleep[nl.owner[k] as usize] && asleep[nl.partner[k] as usize] && pf.numbers != [0.0; 6]
            })
            .map(|k| (nl.owner[k], nl.partner[k], self.buffers.pair[k].numbers))
            .collect()
    }

    /// Lets grains sleep from now on as `sleep` says (see [`crate::sleep`]), or wakes them
    /// all and stops with `None`. A world resumed from a snapshot with sleepers keeps them
    /// asleep when given sleep again; otherwise every grain starts awake.
    pub fn set_sleep(&mut self, sleep: Option<Sleep>) {
        match sleep {
            Some(_) if self.sleep_state.asleep.len() == self.state.len() => {}
            Some(_) => self.sleep_state = SleepState::awake(self.state.len()),
            None => self.sleep_state = SleepState::default(),
        }
        self.sleep = sleep;
    }

    /// Each grain's sleep (empty where sleeping is off).
    pub fn sleep_state(&self) -> &SleepState {
        &self.sleep_state
    }

    /// The stability analysis of `config` with particle `classes`, without building a world
    /// (no particles): what [`World::new`] checks the time step against; with `check` true,
    /// the refusal of a `config.dt` beyond the stable step too. A case that only needs its
    /// stable step asks this.
    pub fn stability_of(
        config: &Config,
        classes: &[ParticleClass],
        check: bool,
    ) -> Result<StabilityReport, SetupError> {
        validate(config, classes, &ParticleState::default())?;
        let (constants, contacts) = pair_setup(config, classes);
        let stability = contacts.run(Analyse {
            classes,
            constants: &constants,
            config,
        });
        if check {
            check_time_step(config.dt, &stability)?;
        }
        Ok(stability)
    }

    fn assemble(
        config: Config,
        classes: Vec<ParticleClass>,
        mut state: ParticleState,
        check_step: bool,
    ) -> Result<Self, SetupError> {
        validate(&config, &classes, &state)?;
        let (constants, contacts) = pair_setup(&config, &classes);
        let stability = contacts.run(Analyse {
            classes: &classes,
            constants: &constants,
            config: &config,
        });
        if check_step {
            check_time_step(config.dt, &stability)?;
        }
        if let Some(l) = config.domain.periodic_length {
            for x in &mut state.position {
                x.x = x.x.rem_euclid(l);
            }
        }
        let n = state.len();
        let g = config.gravity.norm();
        let g_hat = if g > 0.0 { config.gravity / g } else { Vec3::zeros() };
        let mut world = World {
            radius: constants.iter().map(|c| c.radius).collect(),
            weight: constants.iter().map(|c| g_hat * c.buoyant_weight).collect(),
            neighbours: NeighbourList::new(config.skin),
            kinematics: integrate::pack(&state, &constants),
            near_walls: Vec::new(),
            buffers: ForceBuffers {
                pair: Vec::new(),
                force: vec![Vec3::zeros(); n],
                torque: vec![Vec3::zeros(); n],
                wall_spring: vec![Vec3::zeros(); n * config.domain.walls.len().max(1)],
            },
            shaking: None,
            sleep: None,
            sleep_state: SleepState::default(),
            lanes: LaneSet::detect(),
            time: 0.0,
            steps: 0,
            max_overlap: 0.0,
            non_finite: None,
            config,
            classes,
            constants,
            contacts,
            stability,
            state,
        };
        world.refresh_neighbours(f64::INFINITY);
        Ok(world)
    }

    /// Advances the world by one time step in the order of LAMMPS's Verlet::run: the first
    /// half kick and the drift, the neighbours, the forces, the sleep stage (grains falling
    /// asleep or waking, only where sleeping is on), the second half kick, then the checks.
    pub fn step(&mut self, fluid: &impl FluidField) -> Result<(), StepError> {
        let moved = self.kick_and_drift();
        self.refresh_neighbours(moved);
        self.compute_forces(fluid);
        self.sleep_and_wake();
        self.kick();
        self.check()
    }

    /// Runs `steps` steps.
    pub fn run(&mut self, steps: u64, fluid: &impl FluidField) -> Result<(), StepError> {
        for _ in 0..steps {
            self.step(fluid)?;
        }
        Ok(())
    }

    /// The first half of the integration; returns the largest squared displacement since
    /// the last neighbour build, m².
    fn kick_and_drift(&mut self) -> f64 {
        let scheme = integrate::Scheme {
            dt: self.config.dt,
            lambda: self.config.velocity_prediction,
            period: self.config.domain.periodic_length,
            lanes: self.lanes,
        };
        let moved = integrate::kick_drift(
            &mut self.state,
            &self.buffers.force,
            &self.buffers.torque,
            &self.constants,
            scheme,
            &mut self.kinematics,
            &self.neighbours.reference,
        );
        self.time = (self.steps + 1) as f64 * self.config.dt;
        moved
    }

    fn refresh_neighbours(&mut self, max_displacement2: f64) {
        let period = self.config.domain.periodic_length;
        if self.neighbours.is_stale(max_displacement2) {
            let kept = self.kept_pairs();
            self.neighbours
                .build(&self.state.position, &self.state.class, &self.radius, period);
            let pairs = self.neighbours.len();
            // The pair slots now belong to other pairs; the next force stage rewrites each,
            // but for the pairs of two sleepers, which keep their force in their new slots.
            self.buffers.pair.clear();
            self.buffers.pair.resize(pairs, PairForce::default());
            restore_kept(&self.neighbours, &mut self.buffers.pair, &kept)
                .expect("two sleepers, which do not move, stay neighbours");
            self.find_wall_candidates();
        }
    }

    /// The sleep stage (see [`crate::sleep`]), after the forces and before the closing kick:
    /// each grain's quiet count, who falls asleep and who wakes, decided from the state at
    /// the step's start; then every grain that slept at the start or falls asleep now gets a
    /// zero force and torque, so the kick leaves it at rest. Where sleeping is off, every
    /// grain is awake.
    fn sleep_and_wake(&mut self) {
        let Some(sleep) = self.sleep else {
            // A world resumed with sleepers but not given sleep integrates every grain.
            self.sleep_state = SleepState::default();
            return;
        };
        let turns = sleep_turns(
            &sleep,
            &SleepScene {
                state: &self.state,
                radius: &self.radius,
                constants: &self.constants,
                force: &self.buffers.force,
                pairs: &self.buffers.pair,
                neighbours: &self.neighbours,
                sleep: &self.sleep_state,
            },
            sleep.window_steps(self.config.dt),
            BLOCK,
        );
        let zero = Vec3::zeros();
        let s = &mut self.sleep_state;
        for (p, (turn, count)) in turns.into_iter().enumerate() {
            let was_asleep = s.asleep[p];
            s.quiet_steps[p] = count;
            match turn {
                Turn::FallAsleep => {
                    s.asleep[p] = true;
                    self.state.velocity[p] = zero;
                    self.state.angular_velocity[p] = zero;
                }
                Turn::Wake => s.asleep[p] = false,
                Turn::Stay => {}
            }
            if was_asleep || s.asleep[p] {
                self.buffers.force[p] = zero;
                self.buffers.torque[p] = zero;
            }
        }
    }

    /// Marks, for each grain, the walls it may touch before the next neighbour build (those
    /// closer than its radius plus the skin), and drops the springs of the others: a grain
    /// that may touch no wall costs no wall test in the force stage.
    fn find_wall_candidates(&mut self) {
        let walls = &self.config.domain.walls;
        let n_walls = walls.len().max(1);
        let skin = self.config.skin;
        self.near_walls.resize(self.state.len(), 0);
        for (p, (mask, x)) in self.near_walls.iter_mut().zip(&self.state.position).enumerate() {
            let r = self.radius[self.state.class[p] as usize];
            *mask = 0;
            for (q, wall) in walls.iter().enumerate() {
                if wall.distance(x) < r + skin {
                    *mask |= 1 << q;
                } else {
                    self.buffers.wall_spring[p * n_walls + q] = Vec3::zeros();
                }
            }
        }
    }

    fn compute_forces(&mut self, fluid: &impl FluidField) {
        let view = View {
            state: &self.state,
            kinematics: &self.kinematics,
            near_walls: &self.near_walls,
            constants: &self.constants,
            weight: &self.weight,
            config: &self.config,
            shaking: self.shaking.as_ref(),
            asleep: self.sleep.map(|_| &self.sleep_state.asleep[..]),
            lanes: self.lanes,
            time: self.time,
        };
        self.max_overlap = self.contacts.run(Forces {
            view: &view,
            fluid,
            neighbours: &mut self.neighbours,
            out: &mut self.buffers,
        });
    }

    fn kick(&mut self) {
        self.non_finite = integrate::kick(
            &mut self.state,
            &self.buffers.force,
            &self.buffers.torque,
            &self.constants,
            self.config.dt,
            self.lanes,
        );
        self.steps += 1;
    }

    fn check(&self) -> Result<(), StepError> {
        if let Some(particle) = self.non_finite {
            return Err(StepError::NonFinite {
                time: self.time,
                step: self.steps,
                particle,
            });
        }
        let limit = self.config.max_overlap_fraction;
        if self.max_overlap > limit || self.max_overlap.is_nan() {
            let (what, contact) = self.worst_overlap();
            return Err(StepError::Overlap {
                time: self.time,
                step: self.steps,
                what,
                contact,
                fraction: self.max_overlap,
                limit,
            });
        }
        Ok(())
    }

    /// Names the pair or wall contact with the largest overlap (for error messages), in
    /// words and by index.
    fn worst_overlap(&self) -> (String, Touching) {
        let period = self.config.domain.periodic_length;
        let (x, class) = (&self.state.position, &self.state.class);
        let mut worst = (f64::NEG_INFINITY, String::new(), Touching::Particles(0, 0));
        for k in 0..self.neighbours.len() {
            let (i, j) = (self.neighbours.owner[k] as usize, self.neighbours.partner[k] as usize);
            let (ri, rj) = (self.radius[class[i] as usize], self.radius[class[j] as usize]);
            let ratio = (ri + rj - minimum_image(x[j] - x[i], period).norm()) / (2.0 * ri.min(rj));
            if ratio > worst.0 {
                worst = (
                    ratio,
                    format!(
                        "particles {i} ({}) and {j} ({})",
                        self.classes[class[i] as usize].name, self.classes[class[j] as usize].name
                    ),
                    Touching::Particles(i, j),
                );
            }
        }
        for (p, xp) in x.iter().enumerate() {
            let r = self.radius[class[p] as usize];
            for (q, wall) in self.config.domain.walls.iter().enumerate() {
                let ratio = (r - wall.distance(xp)) / (2.0 * r);
                if ratio > worst.0 {
                    worst = (
                        ratio,
                        format!(
                            "particle {p} ({}) and wall {}",
                            self.classes[class[p] as usize].name, wall.name
                        ),
                        Touching::Wall { particle: p, wall: q },
                    );
                }
            }
        }
        (worst.1, worst.2)
    }

    /// The drag of eq. (1) on each particle at the last force evaluation, recomputed from the
    /// same kinematics, time and field (so equal to the drag in the forces, bit for bit):
    /// `out[p]` = (β, F) with F = β (u − v), β in kg/s, F in N. Only a two-way coupling
    /// asks for it; a run without costs nothing. `fluid` must be the field of the last step.
    pub fn drag(&self, fluid: &impl FluidField, out: &mut Vec<(f64, Vec3)>) {
        let props = &self.config.fluid;
        out.resize(self.state.len(), (0.0, Vec3::zeros()));
        if props.drag == crate::fluid::DragLaw::Off {
            out.fill((0.0, Vec3::zeros()));
            return;
        }
        let time = self.time;
        out.par_iter_mut().enumerate().for_each(|(p, slot)| {
            let body = &self.kinematics[p];
            let k = &self.constants[self.state.class[p] as usize];
            let rel = fluid.velocity(p, &body.position(), time) - body.velocity();
            let beta = props.drag_coefficient(k, &rel, fluid.fluid_fraction(p, &body.position(), time));
            *slot = (beta, rel * beta);
        });
    }

    /// Shakes a group of particles from now on (or stops shaking with `None`).
    ///
    /// # Panics
    /// If the member list does not have one entry per particle.
    pub fn set_shaking(&mut self, shaking: Option<Shaking>) {
        if let Some(s) = &shaking {
            assert_eq!(
                s.members.len(),
                self.state.len(),
                "shaking needs one member flag per particle"
            );
        }
        self.shaking = shaking;
    }

    /// Runs the pair kernel with the instruction set `set` from now on (the default is the
    /// best this processor has, [`LaneSet::detect`]); the results are the same bits with any
    /// set, so this is for benchmarks and tests. Refuses a set the processor lacks.
    pub fn set_lanes(&mut self, set: LaneSet) -> Result<(), SetupError> {
        if !set.available() {
            return Err(SetupError::Invalid(format!(
                "this processor cannot run the pair kernel with {}; choose one of: {}",
                set.name(),
                LaneSet::ALL
                    .into_iter()
                    .filter(|s| s.available())
                    .map(LaneSet::name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        self.lanes = set;
        Ok(())
    }

    /// The instruction set the pair kernel runs with.
    pub fn lanes(&self) -> LaneSet {
        self.lanes
    }

    /// The particle state.
    pub fn state(&self) -> &ParticleState {
        &self.state
    }

    /// The set-up.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The particle classes.
    pub fn classes(&self) -> &[ParticleClass] {
        &self.classes
    }

    /// The derived constants of each class.
    pub fn class_constants(&self) -> &[ClassConstants] {
        &self.constants
    }

    /// The contact law's constants per class pair and per class at a wall: what another
    /// engine of the same scene is given (`coupling::lammps`).
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// Takes the grains' positions, velocities and angular velocities as another engine
    /// integrated them (`coupling::lammps`) after `steps` steps of Δt: this world then
    /// mirrors that engine's bed, for the outputs, statistics and checkpoints that read a
    /// world. It is never stepped: its tangential springs are cleared (the other engine holds
    /// its own, and a checkpoint of the mirror stores none), and its forces and neighbours are
    /// left as they were.
    ///
    /// # Panics
    ///
    /// Where `state` has another number of grains or other classes than this world's.
    pub fn mirror(&mut self, state: ParticleState, steps: u64) {
        assert!(
            state.len() == self.state.len() && state.class == self.state.class,
            "a mirrored state has this world's grains and classes"
        );
        self.state = state;
        self.steps = steps;
        self.time = steps as f64 * self.config.dt;
        self.neighbours.spring.fill(Vec3::zeros());
        self.buffers.wall_spring.fill(Vec3::zeros());
    }

    /// Moves a mirror's clock to `steps` steps of Δt, its grains as they were (the other engine
    /// has stepped on without sending them): see [`World::mirror`].
    pub fn mirror_clock(&mut self, steps: u64) {
        self.steps = steps;
        self.time = steps as f64 * self.config.dt;
    }

    /// The stable-step analysis of the set-up.
    pub fn stability(&self) -> &StabilityReport {
        &self.stability
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The total force on each particle at the current time, N.
    pub fn forces(&self) -> &[Vec3] {
        &self.buffers.force
    }

    /// The total torque on each particle about its centre at the current time, N·m.
    pub fn torques(&self) -> &[Vec3] {
        &self.buffers.torque
    }

    /// The largest overlap ratio seen at the last force evaluation.
    pub fn max_overlap(&self) -> f64 {
        self.max_overlap
    }

    /// The neighbour list (pairs, springs, build count).
    pub fn neighbours(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// Number of particle pairs in contact.
    pub fn contact_count(&self) -> usize {
        self.buffers.pair.iter().filter(|p| p.force() != Vec3::zeros()).count()
    }

    /// Kinetic energy of translation (with added mass) and rotation, J.
    pub fn kinetic_energy(&self) -> f64 {
        let s = &self.state;
        (0..s.len())
            .map(|p| {
                let k = &self.constants[s.class[p] as usize];
                let rot = if k.inv_inertia > 0.0 {
                    s.angular_velocity[p].norm_squared() / k.inv_inertia
                } else {
                    0.0
                };
                0.5 * (k.mass * s.velocity[p].norm_squared() + rot)
            })
            .sum()
    }

    /// Elastic energy stored in all contacts (particle pairs and walls), J.
    pub fn elastic_energy(&self) -> f64 {
        self.contacts.run(ElasticEnergy(self))
    }

    fn elastic_energy_of<L: ContactLaw>(&self, table: &PairTable<L::Pair<f64>>) -> f64 {
        let (x, class, period) = (
            &self.state.position,
            &self.state.class,
            self.config.domain.periodic_length,
        );
        let nl = &self.neighbours;
        let mut e = 0.0;
        for k in 0..nl.len() {
            let (i, j) = (nl.owner[k] as usize, nl.partner[k] as usize);
            let overlap = self.radius[class[i] as usize] + self.radius[class[j] as usize]
                - minimum_image(x[j] - x[i], period).norm();
            if overlap > 0.0 {
                e += L::elastic_energy(table.particle(class[i], class[j]), overlap, &nl.spring[k]);
            }
        }
        let n_walls = self.config.domain.walls.len().max(1);
        for (p, xp) in x.iter().enumerate() {
            for (q, wall) in self.config.domain.walls.iter().enumerate() {
                let overlap = self.radius[class[p] as usize] - wall.distance(xp);
                if overlap > 0.0 {
                    e += L::elastic_energy(
                        table.wall(class[p]),
                        overlap,
                        &self.buffers.wall_spring[p * n_walls + q],
                    );
                }
            }
        }
        e
    }

    /// Total linear momentum Σ m v, kg·m/s.
    pub fn momentum(&self) -> Vec3 {
        let s = &self.state;
        (0..s.len())
            .map(|p| s.velocity[p] * self.constants[s.class[p] as usize].mass)
            .sum()
    }
}

/// The stable time step of the chosen law's pair table ([`StabilityReport::analyse`]).
struct Analyse<'a> {
    classes: &'a [ParticleClass],
    constants: &'a [ClassConstants],
    config: &'a Config,
}

impl TableTask for Analyse<'_> {
    type Output = StabilityReport;
    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) -> StabilityReport {
        let Analyse {
            classes,
            constants,
            config,
        } = self;
        analyse::<L>(table, classes, constants, config)
    }
}

/// The force stage's contact part: the particle pairs' forces, then each particle's walls,
/// fluid and gravity; gives the largest overlap over the particles' diameters.
struct Forces<'a, 'v, F> {
    view: &'a View<'v>,
    fluid: &'a F,
    neighbours: &'a mut NeighbourList,
    out: &'a mut ForceBuffers,
}

impl<F: FluidField> TableTask for Forces<'_, '_, F> {
    type Output = f64;
    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) -> f64 {
        let Forces {
            view,
            fluid,
            neighbours,
            out,
        } = self;
        pair_forces::<L>(view, table, neighbours, out).max(particle_forces::<L>(view, table, fluid, neighbours, out))
    }
}

/// The elastic energy of every contact of a world, J ([`World::elastic_energy`]).
struct ElasticEnergy<'a>(&'a World);

impl TableTask for ElasticEnergy<'_> {
    type Output = f64;
    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) -> f64 {
        self.0.elastic_energy_of::<L>(table)
    }
}

fn analyse<L: ContactLaw>(
    table: &PairTable<L::Pair<f64>>,
    classes: &[ParticleClass],
    constants: &[ClassConstants],
    config: &Config,
) -> StabilityReport {
    StabilityReport::analyse::<L>(
        table,
        classes,
        constants,
        config.max_overlap_fraction,
        config.safety_factor,
        config.velocity_prediction,
    )
}

/// The classes' derived constants and the chosen law's pair table of `config`.
fn pair_setup(config: &Config, classes: &[ParticleClass]) -> (Vec<ClassConstants>, Contacts) {
    let g = config.gravity.norm();
    let constants: Vec<ClassConstants> = classes.iter().map(|c| config.fluid.class_constants(c, g)).collect();
    let sides: Vec<Side> = classes.iter().zip(&constants).map(|(c, k)| Side::of(c, k)).collect();
    let contacts = config.contact.pair_table(&sides, config.wall_material);
    (constants, contacts)
}

fn check_time_step(dt: f64, report: &StabilityReport) -> Result<(), SetupError> {
    let allowed = report.dt_allowed();
    if dt <= allowed {
        return Ok(());
    }
    let mode = report.limiting();
    let eq16 = report.eq16();
    Err(SetupError::UnstableTimeStep {
        dt,
        mode: mode.label.clone(),
        omega: mode.omega,
        zeta: mode.zeta,
        limit: mode.dt_limit,
        safety: report.safety_factor,
        allowed,
        eq16,
        eq16_note: if eq16 > mode.dt_limit {
            ", which is itself unstable with this damping".into()
        } else {
            String::new()
        },
    })
}

/// Checks a set-up before the engine takes it: the time step, the classes, the numerical
/// settings, the periodic length and the particle arrays, in that order (the first fault
/// found is the one reported).
fn validate(config: &Config, classes: &[ParticleClass], state: &ParticleState) -> Result<(), SetupError> {
    validate_time_step(config.dt)?;
    validate_classes(classes)?;
    validate_settings(config)?;
    validate_periodic_length(config, classes)?;
    validate_particles(classes, state)
}

/// The refusal of an invalid set-up, saying why in `message`.
fn invalid(message: String) -> Result<(), SetupError> {
    Err(SetupError::Invalid(message))
}

/// The time step `dt` (s) must be positive and finite.
fn validate_time_step(dt: f64) -> Result<(), SetupError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return invalid(format!("time step {dt} s must be positive"));
    }
    Ok(())
}

/// There must be a class, and each must have a positive diameter (m) and density (kg/m³).
fn validate_classes(classes: &[ParticleClass]) -> Result<(), SetupError> {
    if classes.is_empty() {
        return invalid("at least one particle class is needed".into());
    }
    for c in classes {
        if !(c.diameter > 0.0 && c.density > 0.0) {
            return invalid(format!(
                "class {}: diameter {} m and density {} kg/m³ must be positive",
                c.name, c.diameter, c.density
            ));
        }
    }
    Ok(())
}

/// The engine's numerical settings: at most 8 walls (a grain's wall flags are a byte), a
/// positive neighbour skin (m), a safety factor in (0, 1], the velocity prediction λ in
/// [0.5, 1] and a maximum overlap fraction in (0, 1).
fn validate_settings(config: &Config) -> Result<(), SetupError> {
    if config.domain.walls.len() > 8 {
        return invalid(format!(
            "{} walls given; the engine handles at most 8",
            config.domain.walls.len()
        ));
    }
    if config.skin.is_nan() || config.skin <= 0.0 {
        return invalid(format!("neighbour skin {} m must be positive", config.skin));
    }
    if !(config.safety_factor > 0.0 && config.safety_factor <= 1.0) {
        return invalid(format!("safety factor {} must be in (0, 1]", config.safety_factor));
    }
    if !(0.5..=1.0).contains(&config.velocity_prediction) {
        return invalid(format!(
            "velocity prediction λ = {} must be in [0.5, 1]",
            config.velocity_prediction
        ));
    }
    if !(config.max_overlap_fraction > 0.0 && config.max_overlap_fraction < 1.0) {
        return invalid(format!(
            "maximum overlap fraction {} must be in (0, 1)",
            config.max_overlap_fraction
        ));
    }
    Ok(())
}

/// A periodic length L (m) must exceed 2 (d_max + skin), so that the minimum image of
/// each pair within the neighbour cutoff is unique.
fn validate_periodic_length(config: &Config, classes: &[ParticleClass]) -> Result<(), SetupError> {
    let d_max = classes.iter().map(|c| c.diameter).fold(0.0, f64::max);
    if let Some(l) = config.domain.periodic_length {
        if l.is_nan() || l <= 2.0 * (d_max + config.skin) {
            return invalid(format!(
                "periodic length {l} m must exceed twice the largest diameter plus the skin ({} m)",
                2.0 * (d_max + config.skin)
            ));
        }
    }
    Ok(())
}

/// The particle arrays must have one entry per particle, each class index must name one of
/// `classes`, and every position (m) and velocity (m/s) must be finite.
fn validate_particles(classes: &[ParticleClass], state: &ParticleState) -> Result<(), SetupError> {
    if state.velocity.len() != state.len()
        || state.angular_velocity.len() != state.len()
        || state.class.len() != state.len()
    {
        return invalid("particle arrays have different lengths".into());
    }
    if let Some(p) = state.class.iter().position(|&c| c as usize >= classes.len()) {
        return invalid(format!(
            "particle {p} has class {} but only {} classes exist",
            state.class[p],
            classes.len()
        ));
    }
    if let Some(p) = (0..state.len()).find(|&p| {
        !(state.position[p]
            .iter()
            .chain(state.velocity[p].iter())
            .all(|q| q.is_finite()))
    }) {
        return invalid(format!("particle {p} has a non-finite position or velocity"));
    }
    Ok(())
}

/// The contact of a grain (its record `body` and radius `radius`, m) with `wall` at `gap`
/// (m) below the radius: the geometry along the wall's inward normal, the grain's wall spring
/// turned into the wall's plane, and the law's force on the grain (`spring` advanced over
/// `dt`, s). Shared by the force stage and the force budget, so that both see one contact.
pub(super) fn wall_contact<L: ContactLaw>(
    pair: &L::Pair<f64>,
    body: &integrate::Kinematics,
    radius: f64,
    wall: &Wall,
    gap: f64,
    spring: &mut Vec3,
    dt: f64,
) -> ContactForce {
    let n = -wall.normal;
    let rel = body.velocity() + body.rim_speed().cross(&n);
    let vn = rel.dot(&n);
    let g = Geometry {
        normal: n,
        overlap: radius - gap,
        normal_speed: vn,
        tangential_velocity: rel - n * vn,
    };
    rotate_into_tangent_plane(spring, &n);
    L::force(pair, &g, spring, dt)
}

/// What the force kernels read.
struct View<'a> {
    state: &'a ParticleState,
    kinematics: &'a [integrate::Kinematics],
    near_walls: &'a [u8],
    constants: &'a [ClassConstants],
    weight: &'a [Vec3],
    config: &'a Config,
    shaking: Option<&'a Shaking>,
    /// Which grains sleep, where sleeping is on.
    asleep: Option<&'a [bool]>,
    lanes: LaneSet,
    time: f64,
}

/// What the force kernels write: the per-pair buffer (zero for a pair apart), the
/// per-particle totals, and the wall springs (one slot per particle and wall).
#[derive(Default)]
struct ForceBuffers {
    pair: Vec<PairForce>,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    wall_spring: Vec<Vec3>,
}

/// The weight `weight` of particle `p` plus its pair forces and their levers, in a fixed
/// order: the pairs of which p is the first particle, in row order, then those of which it
/// is the second.
#[inline(always)]
fn pair_sums(p: usize, pairs: &[PairForce], nl: &NeighbourList, weight: Vec3) -> (Vec3, Vec3) {
    let (mut own, mut own_lever) = (Vec3::zeros(), Vec3::zeros());
    for pf in &pairs[nl.row[p] as usize..nl.row[p + 1] as usize] {
        own += pf.force();
        own_lever += pf.lever();
    }
    let mut f = weight + own;
    let mut lever = own_lever;
    for &e in &nl.by_partner[nl.by_partner_row[p] as usize..nl.by_partner_row[p + 1] as usize] {
        let pf = &pairs[e as usize];
        f -= pf.force();
        lever += pf.lever();
    }
    (f, lever)
}

/// One grain as the per-particle terms see it: its index, kinematics and radius (m).
struct Grain<'a> {
    p: usize,
    body: &'a integrate::Kinematics,
    radius: f64,
}

/// Adds to `f` and `lever` the contacts of `grain` with the walls it may touch (the bits of
/// `near`, in their order: most grains have none), with the law's wall constants and the
/// step (s) in `law`; a wall it no longer touches drops its spring. Returns the deepest
/// overlap over the grain's diameter (zero where it touches none).
#[inline(always)]
fn add_walls<L: ContactLaw>(
    f: &mut Vec3,
    lever: &mut Vec3,
    grain: &Grain,
    mut near: u8,
    walls: &[Wall],
    springs: &mut [Vec3],
    (pair, dt): (&L::Pair<f64>, f64),
) -> f64 {
    let mut worst = 0.0f64;
    while near != 0 {
        let q = near.trailing_zeros() as usize;
        near &= near - 1;
        let (wall, spring) = (&walls[q], &mut springs[q]);
        let gap = wall.distance(&grain.body.position());
        if gap >= grain.radius {
            *spring = Vec3::zeros();
            continue;
        }
        let cf = wall_contact::<L>(pair, grain.body, grain.radius, wall, gap, spring, dt);
        *f += cf.force;
        *lever += (-wall.normal).cross(&cf.tangential);
        worst = worst.max((grain.radius - gap) / (2.0 * grain.radius));
    }
    worst
}

/// The per-step constants of the per-particle force sum, read once per force stage.
struct StepTerms<'a> {
    /// The time step Δt, s (the wall springs' increment).
    dt: f64,
    /// The time t of the step, s (where the fluid field is evaluated).
    time: f64,
    /// The fluid forces of eq. (1) the field is asked for.
    fluid: FluidTerms,
    /// Whether any fluid force of eq. (1) needs the field.
    needs_fluid: bool,
    /// The background damping rate, 1/s (zero for none).
    damping: f64,
    /// The shaken grains and the shaking acceleration at `time` (m/s²), where shaking is on.
    shake: Option<(&'a [bool], Vec3)>,
}

impl<'a> StepTerms<'a> {
    /// The constants of the step `view` describes in the field `fluid`; the shaking
    /// acceleration is A sin(2π (t − t₀)/T) along x.
    fn new(view: &View<'a>, fluid: &impl FluidField) -> Self {
        let config = view.config;
        let (dt, time, props) = (config.dt, view.time, config.fluid);
        let needs_fluid = props.needs_field();
        let shake = view.shaking.map(|s| {
            let phase = 2.0 * std::f64::consts::PI * (time - s.start_time) / s.period;
            (s.members.as_slice(), Vec3::x() * (s.amplitude * phase.sin()))
        });
        StepTerms {
            dt,
            time,
            fluid: FluidTerms::new(props, fluid),
            needs_fluid,
            damping: config.background_damping,
            shake,
        }
    }
}

/// What one block of the per-particle force sum reads: the kernels' view, the law's pair
/// table, the fluid field, the neighbour list with its pair forces, and the step's constants.
struct SumInputs<'a, P, F> {
    /// The state, constants and set-up the force kernels read.
    view: &'a View<'a>,
    /// The law's constants per class pair and per class at a wall.
    table: &'a PairTable<P>,
    /// The fluid field of the step.
    fluid: &'a F,
    /// The neighbour list whose rows order each grain's pair sum.
    nl: &'a NeighbourList,
    /// The pair forces of this step, one per neighbour pair (zero for a pair apart).
    pairs: &'a [PairForce],
    /// The step's constants.
    terms: StepTerms<'a>,
    /// Wall spring slots per particle (the number of walls, at least one).
    n_walls: usize,
}

impl<P, F: FluidField> SumInputs<'_, P, F> {
    /// Adds to `f` the fluid forces of eq. (1) on `grain` (class constants `k`), where the
    /// step has any ([`FluidTerms::force`]).
    #[inline(always)]
    fn add_fluid(&self, f: &mut Vec3, k: &ClassConstants, grain: &Grain) {
        let t = &self.terms;
        if t.needs_fluid {
            let body = grain.body;
            *f += t
                .fluid
                .force(self.fluid, k, grain.p, &body.position(), &body.velocity(), t.time);
        }
    }
}

/// Sums, for each particle in parallel, its pair forces in a fixed order, its wall contacts,
/// the fluid forces of eq. (1), its buoyant weight and any body force; returns the largest
/// wall overlap ratio.
#[inline(never)]
fn particle_forces<L: ContactLaw>(
    view: &View,
    table: &PairTable<L::Pair<f64>>,
    fluid: &impl FluidField,
    nl: &NeighbourList,
    out: &mut ForceBuffers,
) -> f64 {
    let inputs = SumInputs {
        view,
        table,
        fluid,
        nl,
        pairs: &out.pair,
        terms: StepTerms::new(view, fluid),
        n_walls: view.config.domain.walls.len().max(1),
    };
    let n_walls = inputs.n_walls;
    out.force
        .par_chunks_mut(BLOCK)
        .zip(out.torque.par_chunks_mut(BLOCK))
        .zip(out.wall_spring.par_chunks_mut(BLOCK * n_walls))
        .enumerate()
        .with_max_len(1)
        .map(|(b, ((forces, torques), wall_springs))| block_forces::<L, _>(&inputs, b, forces, torques, wall_springs))
        .reduce(|| 0.0, f64::max)
}

/// The force sum over block `b` of [`BLOCK`] grains: writes each grain's force (N) and
/// torque (N·m) into `forces` and `torques`, and advances its wall springs in
/// `wall_springs`; returns the block's largest wall overlap ratio.
#[inline(always)]
fn block_forces<L: ContactLaw, F: FluidField>(
    inputs: &SumInputs<L::Pair<f64>, F>,
    b: usize,
    forces: &mut [Vec3],
    torques: &mut [Vec3],
    wall_springs: &mut [Vec3],
) -> f64 {
    let (view, n_walls) = (inputs.view, inputs.n_walls);
    let mut worst = 0.0f64;
    for (q, (force, torque)) in forces.iter_mut().zip(torques.iter_mut()).enumerate() {
        let p = b * BLOCK + q;
        let springs = &mut wall_springs[q * n_walls..(q + 1) * n_walls];
        // The kinematics record is read only by the terms that need it (walls, fluid,
        // damping); most grains touch only their forces here.
        let body = &view.kinematics[p];
        let c = view.state.class[p];
        let k = &view.constants[c as usize];
        let grain = Grain {
            p,
            body,
            radius: k.radius,
        };
        if view.asleep.is_some_and(|asleep| asleep[p]) {
            (*force, *torque) = (sleeper_force(inputs, k, &grain), Vec3::zeros());
            continue;
        }
        let (f, lever, deepest) = awake_force::<L, F>(inputs, c, k, &grain, springs);
        worst = worst.max(deepest);
        *force = f;
        *torque = lever * k.radius;
    }
    worst
}

/// The force on a sleeping grain (N): the fluid force alone, for the sleep stage's wake
/// test; its contacts and wall springs are kept (see `crate::sleep`).
#[inline(always)]
fn sleeper_force<P, F: FluidField>(inputs: &SumInputs<P, F>, k: &ClassConstants, grain: &Grain) -> Vec3 {
    let mut f = Vec3::zeros();
    inputs.add_fluid(&mut f, k, grain);
    f
}

/// The force (N) and the lever sum (N, the torque over the radius) on an awake grain of
/// class `c`: its weight and pair forces, its wall contacts (advancing `springs`), the fluid
/// forces of eq. (1), the background damping −c m v and the shaking m a. Returns them with
/// the grain's deepest wall overlap over its diameter.
#[inline(always)]
fn awake_force<L: ContactLaw, F: FluidField>(
    inputs: &SumInputs<L::Pair<f64>, F>,
    c: u16,
    k: &ClassConstants,
    grain: &Grain,
    springs: &mut [Vec3],
) -> (Vec3, Vec3, f64) {
    let (view, t) = (inputs.view, &inputs.terms);
    let p = grain.p;
    let (mut f, mut lever) = pair_sums(p, inputs.pairs, inputs.nl, view.weight[c as usize]);
    let deepest = add_walls::<L>(
        &mut f,
        &mut lever,
        grain,
        view.near_walls[p],
        &view.config.domain.walls,
        springs,
        (inputs.table.wall(c), t.dt),
    );
    inputs.add_fluid(&mut f, k, grain);
    if t.damping > 0.0 {
        f -= grain.body.velocity() * (t.damping * k.mass);
    }
    if let Some((members, a)) = &t.shake {
        if members[p] {
            f += a * k.mass;
        }
    }
    (f, lever, deepest)
}
