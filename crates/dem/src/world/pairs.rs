//! The pair stage of the force computation: every listed pair is tested for contact, and the
//! touching ones are computed [`LANES`] at a time by the contact law in lanes.
//!
//! The blocks of first particles are fixed ([`PAIR_CHUNK`]), and within a block the pairs
//! are taken in row order, whatever the thread count: a pair's lanes, and so every sum, are
//! the same on one thread or many. A contact computed in a lane gives the bits it gives
//! alone (see [`crate::lanes`]).

use super::{Config, ForceBuffers, PairForce, View};
use crate::contact::{ContactLaw, Geometry, PairTable};
use crate::integrate::Kinematics;
use crate::lanes::{self, F64x4, Real, LANES};
use crate::neighbour::NeighbourList;
use crate::Vec3;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Particles per parallel task of the pair kernel.
const PAIR_CHUNK: usize = 256;

/// Computes the force of every listed pair, in parallel over blocks of first particles i:
/// each pair's force is kept in a buffer indexed by pair (for its second particle j), and the
/// forces of i's own pairs are summed in row order. Returns the largest overlap ratio.
#[inline(never)]
pub(super) fn pair_forces<L: ContactLaw>(
    view: &View,
    table: &PairTable<L::Pair<f64>>,
    nl: &mut NeighbourList,
    out: &mut ForceBuffers,
) -> f64 {
    let n = view.state.len();
    let row = &nl.row;
    let mut blocks = Vec::with_capacity(n / PAIR_CHUNK + 1);
    let (mut springs, mut pairs, mut own) = (&mut nl.spring[..], &mut out.pair[..], &mut out.own[..]);
    let mut touched = &mut out.touched[..];
    for start in (0..n).step_by(PAIR_CHUNK) {
        let end = (start + PAIR_CHUNK).min(n);
        let len = (row[end] - row[start]) as usize;
        let (s, s_rest) = std::mem::take(&mut springs).split_at_mut(len);
        let (p, p_rest) = std::mem::take(&mut pairs).split_at_mut(len);
        let (t, t_rest) = std::mem::take(&mut touched).split_at_mut(len);
        touched = t_rest;
        let (o, o_rest) = std::mem::take(&mut own).split_at_mut(end - start);
        (springs, pairs, own) = (s_rest, p_rest, o_rest);
        blocks.push(Block {
            start,
            springs: s,
            pairs: p,
            touched: t,
            own: o,
        });
    }
    let (first, partner) = (&nl.owner, &nl.partner);
    out.touching.resize_with(blocks.len(), Touching::default);
    blocks
        .into_par_iter()
        .zip(&mut out.touching)
        .map(|(mut block, touching)| block.compute::<L>(view, table, (row, first, partner), touching))
        .reduce(|| 0.0, f64::max)
}

/// One block of first particles and its slices of the pair buffers: the springs, the pair
/// forces, whether each pair touched at the last evaluation, and the first particles' sums.
struct Block<'a> {
    start: usize,
    springs: &'a mut [Vec3],
    pairs: &'a mut [PairForce],
    touched: &'a mut [bool],
    own: &'a mut [PairForce],
}

/// The touching pairs of a block in row order, as two columns: the pair's index in the
/// neighbour list and the offset of its first particle in the block; also the slots of the
/// contacts that have just ended. One per block, kept from step to step so that the time loop
/// allocates nothing; only the first `len` entries (and the padding after them) are current.
#[derive(Debug, Default)]
pub(super) struct Touching {
    len: usize,
    pair: Vec<u32>,
    owner: Vec<u32>,
    apart: Vec<u32>,
}

impl Touching {
    /// Makes room for `pairs` pairs and the padding of the last lane batch.
    fn reserve(&mut self, pairs: usize) {
        let need = pairs + LANES;
        if self.pair.len() < need {
            for column in [&mut self.pair, &mut self.owner, &mut self.apart] {
                column.resize(need, 0);
            }
        }
    }

    /// Fills the entries after the last up to a whole lane batch with copies of the first.
    fn pad(&mut self) {
        for q in self.len..self.len.next_multiple_of(LANES) {
            self.pair[q] = self.pair[0];
            self.owner[q] = self.owner[0];
        }
    }
}

impl Block<'_> {
    /// Tests every pair of the block and computes the touching ones; returns the largest
    /// overlap ratio. Runs with AVX2 where the processor has it (the same bits either way).
    fn compute<L: ContactLaw>(
        &mut self,
        view: &View,
        table: &PairTable<L::Pair<f64>>,
        nl: (&[u32], &[u32], &[u32]),
        touching: &mut Touching,
    ) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if lanes::has_avx2() {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.compute_avx2::<L>(view, table, nl, touching) };
        }
        self.compute_portable::<L>(view, table, nl, touching)
    }

    /// [`Block::compute`] compiled for AVX2: the same code, which the compiler turns into
    /// 256-bit instructions (four lanes per instruction).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn compute_avx2<L: ContactLaw>(
        &mut self,
        view: &View,
        table: &PairTable<L::Pair<f64>>,
        nl: (&[u32], &[u32], &[u32]),
        touching: &mut Touching,
    ) -> f64 {
        self.compute_portable::<L>(view, table, nl, touching)
    }

    /// The two passes: the contact test of every listed pair, then the law in lanes over the
    /// touching ones.
    #[inline(always)]
    fn compute_portable<L: ContactLaw>(
        &mut self,
        view: &View,
        table: &PairTable<L::Pair<f64>>,
        (row, first, partner): (&[u32], &[u32], &[u32]),
        touching: &mut Touching,
    ) -> f64 {
        self.find_touching(view, (row, first, partner), touching);
        let mut worst = 0.0f64;
        let base = row[self.start] as usize;
        for batch in (0..touching.len).step_by(LANES) {
            worst = worst.max(self.compute_lanes::<L>(
                touching,
                batch,
                (base, partner),
                view.kinematics,
                table,
                view.config,
            ));
        }
        worst
    }

    /// The first pass: tests every listed pair of the block for contact without a branch,
    /// listing the touching ones in `touching`; clears the spring and the force of each
    /// contact that ended, and the sums of the block's particles.
    #[inline(always)]
    fn find_touching(&mut self, view: &View, (row, first, partner): (&[u32], &[u32], &[u32]), t: &mut Touching) {
        let kinematics = view.kinematics;
        let period = view.config.domain.periodic_length;
        let base = row[self.start] as usize;
        t.reserve(self.pairs.len());
        let (pair, owner, apart) = (&mut t.pair[..], &mut t.owner[..], &mut t.apart[..]);
        let (mut m, mut e) = (0, 0);
        // The minimum image without a branch: x − L where x > L/2, x + L where x < −L/2.
        let (length, half) = period.map_or((0.0, f64::INFINITY), |l| (l, 0.5 * l));
        self.own.fill(PairForce::default());
        let listed = base..row[self.start + self.own.len()] as usize;
        for ((k, &i), &j) in listed.clone().zip(&first[listed.clone()]).zip(&partner[listed]) {
            let (a, b) = (&kinematics[i as usize], &kinematics[j as usize]);
            let mut d = b.position - a.position;
            d.x = d.x - if d.x > half { length } else { 0.0 } + if d.x < -half { length } else { 0.0 };
            let reach = a.radius + b.radius;
            let slot = k - base;
            pair[m] = k as u32;
            owner[m] = i - self.start as u32;
            apart[e] = slot as u32;
            // A non-finite separation counts as apart; the closing kick reports the grain.
            let touches = d.dot(&d) < reach * reach;
            m += touches as usize;
            // Only a contact that ended has a spring and a force to clear.
            e += (!touches & self.touched[slot]) as usize;
            self.touched[slot] = touches;
        }
        for &slot in &apart[..e] {
            self.springs[slot as usize] = Vec3::zeros();
            self.pairs[slot as usize] = PairForce::default();
        }
        t.len = m;
        t.pad();
    }

    /// Computes the touching pairs `batch..batch + LANES` in lanes, stores their forces and
    /// springs, and adds them to the first particles' sums (the padding after the last pair
    /// is computed and dropped). Returns the largest overlap ratio (the padding repeats a
    /// pair's overlap, so it cannot raise it).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn compute_lanes<L: ContactLaw>(
        &mut self,
        t: &Touching,
        batch: usize,
        (base, partner): (usize, &[u32]),
        kinematics: &[Kinematics],
        table: &PairTable<L::Pair<f64>>,
        config: &Config,
    ) -> f64 {
        let pair: [usize; LANES] = std::array::from_fn(|l| t.pair[batch + l] as usize);
        let a: [&Kinematics; LANES] = std::array::from_fn(|l| &kinematics[self.start + t.owner[batch + l] as usize]);
        let b: [&Kinematics; LANES] = std::array::from_fn(|l| &kinematics[partner[pair[l]] as usize]);
        let (ra, rb) = (F64x4::from_fn(|l| a[l].radius), F64x4::from_fn(|l| b[l].radius));
        let d = lanes::gather(|l| b[l].position) - lanes::gather(|l| a[l].position);
        let separation = match config.domain.periodic_length {
            Some(length) => Vector3::new(lanes::minimum_image(d.x, length), d.y, d.z),
            None => d,
        };
        let dist = separation.dot(&separation).sqrt();
        let n = separation * (F64x4::splat(1.0) / dist);
        let overlap = ra + rb - dist;
        let spin = lanes::gather(|l| a[l].spin) * ra + lanes::gather(|l| b[l].spin) * rb;
        let rel = lanes::gather(|l| a[l].velocity) - lanes::gather(|l| b[l].velocity) + spin.cross(&n);
        let vn = rel.dot(&n);
        let g = Geometry {
            normal: n,
            overlap,
            normal_speed: vn,
            tangential_velocity: rel - n * vn,
        };
        let constants = L::lanes(std::array::from_fn(|l| table.particle(a[l].class, b[l].class)));
        let mut spring = lanes::gather(|l| self.springs[pair[l] - base]);
        let f = L::force(&constants, &g, &mut spring, F64x4::splat(config.dt));
        let lever = n.cross(&f.tangential);
        let ratio = overlap / (F64x4::splat(2.0) * ra.min(rb));
        let used = LANES.min(t.len - batch);
        for (l, &k) in pair.iter().enumerate().take(used) {
            let pf = PairForce {
                force: lanes::lane(&f.force, l),
                lever: lanes::lane(&lever, l),
            };
            let slot = k - base;
            self.springs[slot] = lanes::lane(&spring, l);
            self.pairs[slot] = pf;
            let own = &mut self.own[t.owner[batch + l] as usize];
            own.force += pf.force;
            own.lever += pf.lever;
        }
        ratio.0.into_iter().fold(0.0, f64::max)
    }
}
