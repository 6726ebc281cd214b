//! The force budget: how large each force term of eq. (1) and of the contacts is, per class,
//! so that a user sees which terms a scene needs. It is a diagnostic taken between steps,
//! from what the last force stage left (the pair forces, the torques, the totals and the
//! kinematics it used), and costs the time loop nothing.
//!
//! Each term is the magnitude of its net vector on a grain, averaged over the grains of a
//! class and the samples. A term the case switches off is still estimated where the engine
//! can (the fluid inertia force from the field's acceleration, the added-mass reaction from
//! C_M), and marked inactive, so that the budget also says what switching it on would add.

use super::{wall_contact, World};
use crate::contact::{ContactLaw, PairTable, TableTask};
use crate::fluid::FluidField;
use crate::neighbour::minimum_image;
use crate::Vec3;

/// One term of the budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Term {
    /// The buoyant weight (σ − ρ) A₃ d³ g (eq. 1), N.
    BuoyantWeight,
    /// The net contact force, grains and walls: what carries the weight and resists the flow
    /// (the sum of the next two terms), N.
    NetContact,
    /// The net normal contact force (springs and dashpots, eqs. 4, 7), grains and walls, N.
    /// In a settled bed it exceeds the weight: the normal and tangential parts of a locked
    /// frictional network cancel in part.
    NormalContact,
    /// The net tangential contact force (eqs. 5–6, 8–9: friction), grains and walls, N.
    TangentialContact,
    /// The drag ½ ρ A₂ d² C_D |u − v| (u − v) (eq. 1) in the fluid velocity the grain feels, N.
    Drag,
    /// The part of the drag due to the turbulent fluctuation (paper §3.3): the drag in the
    /// instantaneous velocity minus the drag in the mean velocity, N.
    Fluctuation,
    /// The added-mass reaction C_M ρ A₃ d³ dv/dt (the added mass of eq. 1 written as a
    /// force), N.
    AddedMass,
    /// The fluid inertia (pressure-gradient plus added-mass) force ρ (1 + C_M) A₃ d³ ∂u/∂t,
    /// which eq. (1) leaves out (docs/physics.md §2), N.
    FluidInertia,
    /// The contact torque r n × F_t (eq. 10); the model has no rolling resistance, so this
    /// is all the torque a grain feels, N·m.
    ContactTorque,
}

impl Term {
    /// Every term, in the order of the budget's columns.
    pub const ALL: [Term; 9] = [
        Term::BuoyantWeight,
        Term::NetContact,
        Term::NormalContact,
        Term::TangentialContact,
        Term::Drag,
        Term::Fluctuation,
        Term::AddedMass,
        Term::FluidInertia,
        Term::ContactTorque,
    ];

    /// A short name (for tables and CSV columns).
    pub fn name(self) -> &'static str {
        match self {
            Term::BuoyantWeight => "buoyant_weight",
            Term::NetContact => "net_contact",
            Term::NormalContact => "normal_contact",
            Term::TangentialContact => "tangential_friction",
            Term::Drag => "drag",
            Term::Fluctuation => "turbulent_fluctuation",
            Term::AddedMass => "added_mass",
            Term::FluidInertia => "fluid_inertia",
            Term::ContactTorque => "contact_torque",
        }
    }

    /// The unit of the term.
    pub fn unit(self) -> &'static str {
        match self {
            Term::ContactTorque => "N·m",
            _ => "N",
        }
    }
}

/// The budget of one class: sums over grains and samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClassBudget {
    /// Grain-samples summed (grains of the class times samples).
    pub count: u64,
    /// Σ |term| per [`Term::ALL`] entry.
    pub sum: [f64; 9],
}

/// The force budget of a run: per class, the mean magnitude of each term, and which terms
/// the case has switched on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceBudget {
    /// Per class.
    pub classes: Vec<ClassBudget>,
    /// Per [`Term::ALL`] entry: whether the term acts in the run (false: estimated only).
    pub active: [bool; 9],
    /// Samples taken.
    pub samples: u64,
}

impl ForceBudget {
    /// The mean magnitude of `term` on a grain of class `class` (N, or N·m for the torque).
    pub fn mean(&self, class: usize, term: Term) -> f64 {
        let c = &self.classes[class];
        c.sum[term as usize] / c.count.max(1) as f64
    }

    /// Whether `term` acts in the run.
    pub fn is_active(&self, term: Term) -> bool {
        self.active[term as usize]
    }
}

impl World {
    /// Adds one sample of the force budget to `budget` (an empty budget is sized on first
    /// use). `fluid` must be the field of the last step and `mean` the same field without
    /// its turbulent fluctuation, or `None` where the field has none.
    ///
    /// The grain–grain contact forces are those of the last force stage, split along the
    /// contact normal. The wall contacts are re-evaluated from their stored springs with no
    /// further spring increment; for a wall contact in gross sliding that can add its
    /// tangential dashpot, an over-estimate of at most c_t |v_t|.
    pub fn sample_budget<F: FluidField, M: FluidField>(&self, fluid: &F, mean: Option<&M>, budget: &mut ForceBudget) {
        self.start_sample(mean.is_some(), budget);
        let (mut normal, mut tangential) = self.pair_parts();
        self.contacts.run(WallParts {
            world: self,
            normal: &mut normal,
            tangential: &mut tangential,
        });
        for p in 0..self.state.len() {
            let c = self.state.class[p] as usize;
            let terms = self.grain_terms(p, fluid, mean, (normal[p], tangential[p]));
            let slot = &mut budget.classes[c];
            slot.count += 1;
            for (s, t) in slot.sum.iter_mut().zip(terms) {
                *s += t;
            }
        }
    }

    /// Readies `budget` for one more sample: sizes an empty (or differently sized) budget to
    /// the classes, marks which terms the case switches on (the fluctuation only where the
    /// field has a mean, `with_mean`) and counts the sample.
    fn start_sample(&self, with_mean: bool, budget: &mut ForceBudget) {
        let props = &self.config.fluid;
        if budget.classes.len() != self.classes.len() {
            *budget = ForceBudget {
                classes: vec![ClassBudget::default(); self.classes.len()],
                ..Default::default()
            };
        }
        budget.active = [
            true,
            true,
            true,
            true,
            props.drag != crate::DragLaw::Off,
            props.drag != crate::DragLaw::Off && with_mean,
            props.added_mass_coefficient > 0.0 && props.density > 0.0,
            props.inertia_force,
            true,
        ];
        budget.samples += 1;
    }

    /// Each grain's net grain–grain contact force (N) split into its part along the contact
    /// normals and the rest (the tangential part), from the last force stage's pair forces;
    /// each pair adds to its first grain and takes from its second.
    fn pair_parts(&self) -> (Vec<Vec3>, Vec<Vec3>) {
        let n = self.state.len();
        let (mut normal, mut tangential) = (vec![Vec3::zeros(); n], vec![Vec3::zeros(); n]);
        let nl = &self.neighbours;
        let period = self.config.domain.periodic_length;
        for k in 0..nl.len() {
            let f = self.buffers.pair[k].force();
            if f == Vec3::zeros() {
                continue;
            }
            let (i, j) = (nl.owner[k] as usize, nl.partner[k] as usize);
            let d = minimum_image(self.kinematics[j].position() - self.kinematics[i].position(), period);
            let u = d / d.norm();
            let fn_ = u * f.dot(&u);
            normal[i] += fn_;
            normal[j] -= fn_;
            tangential[i] += f - fn_;
            tangential[j] -= f - fn_;
        }
        (normal, tangential)
    }

    /// The magnitude of each [`Term::ALL`] entry on grain `p` (N, or N·m for the torque),
    /// given its net normal and tangential contact forces `contact` (N). The drag of eq. (1)
    /// is taken in `fluid` at the grain's fluid fraction, the fluctuation's part as its
    /// difference from the drag in `mean`, the added-mass reaction as (m − m_g)/m of the
    /// total force, and the fluid inertia force from the field's acceleration.
    fn grain_terms<F: FluidField, M: FluidField>(
        &self,
        p: usize,
        fluid: &F,
        mean: Option<&M>,
        (normal, tangential): (Vec3, Vec3),
    ) -> [f64; 9] {
        let props = &self.config.fluid;
        let body = &self.kinematics[p];
        let c = self.state.class[p] as usize;
        let k = &self.constants[c];
        let u = fluid.velocity(p, &body.position(), self.time);
        let alpha = fluid.fluid_fraction(p, &body.position(), self.time);
        let drag = props.drag_force(k, &u, &body.velocity(), alpha);
        let fluctuation = mean.map_or(0.0, |m| {
            let mean_drag = props.drag_force(k, &m.velocity(p, &body.position(), self.time), &body.velocity(), alpha);
            (drag - mean_drag).norm()
        });
        let added = (k.mass - k.grain_mass) * self.buffers.force[p].norm() * k.inv_mass;
        let inertia = fluid.acceleration(p, &body.position(), self.time).norm() * k.fluid_inertia_factor;
        [
            self.weight[c].norm(),
            (normal + tangential).norm(),
            normal.norm(),
            tangential.norm(),
            drag.norm(),
            fluctuation,
            added,
            inertia,
            self.buffers.torque[p].norm(),
        ]
    }

    /// Adds each grain's wall contacts, split into normal and tangential parts.
    fn wall_parts<L: ContactLaw>(&self, table: &PairTable<L::Pair<f64>>, normal: &mut [Vec3], tangential: &mut [Vec3]) {
        let walls = &self.config.domain.walls;
        let n_walls = walls.len().max(1);
        for (p, body) in self.kinematics.iter().enumerate() {
            let c = self.state.class[p];
            let r = self.constants[c as usize].radius;
            for (q, wall) in walls.iter().enumerate() {
                if self.near_walls[p] & (1 << q) == 0 {
                    continue;
                }
                let gap = wall.distance(&body.position());
                if gap >= r {
                    continue;
                }
                let mut spring = self.buffers.wall_spring[p * n_walls + q];
                let f = wall_contact::<L>(table.wall(c), body, r, wall, gap, &mut spring, 0.0);
                normal[p] += f.force - f.tangential;
                tangential[p] += f.tangential;
            }
        }
    }
}

/// The walls' normal and tangential forces on each grain, added to `normal` and
/// `tangential` (N), with the chosen law ([`World::wall_parts`]).
struct WallParts<'a> {
    world: &'a World,
    normal: &'a mut [Vec3],
    tangential: &'a mut [Vec3],
}

impl TableTask for WallParts<'_> {
    type Output = ();
    fn run<L: ContactLaw>(self, table: &PairTable<L::Pair<f64>>) {
        self.world.wall_parts::<L>(table, self.normal, self.tangential);
    }
}
