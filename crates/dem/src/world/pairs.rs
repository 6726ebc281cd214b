//! The pair stage of the force computation: every listed pair is computed by the contact law
//! in lanes, [`Lanes::N`] consecutive pairs at a time, and a pair found apart keeps a zero force
//! and a zero spring.
//!
//! In a bed nearly every listed pair touches (98 % of them in the settled reference scene,
//! 80 % while it is shaken), so testing the pairs first and computing only the touching ones
//! would cost a pass over the list for little saving: the lanes compute every pair and keep
//! the result of the touching ones.
//!
//! The blocks of first particles are fixed ([`PAIR_CHUNK`]), and within a block the pairs
//! are taken in row order, whatever the thread count: a pair's lanes, and so every sum, are
//! the same on one thread or many. A contact computed in a lane gives the bits it gives
//! alone (see [`crate::lanes`]).

use super::{Config, ForceBuffers, PairForce, Precision, View};
use crate::contact::{
    rotate_into_tangent_plane, sqrt_near_one, ContactLaw, Geometry, PairTable, ALONG_NORMAL, PAIR_NUMBERS,
};
use crate::integrate::Kinematics;
use crate::lanes::{self, LaneSet, LaneTask, Lanes, Real, MAX_LANES};
use crate::neighbour::NeighbourList;
use crate::Vec3;
use nalgebra::Vector3;
use rayon::prelude::*;

/// First particles per parallel task of the pair kernel, each block a task of its own, for the
/// reasons and with the size of the per-particle loops (see `BLOCK` in `world.rs`).
const PAIR_CHUNK: usize = 128;

/// How many batches ahead the pair kernel asks for the second grains' kinematics records.
const PREFETCH_AHEAD: usize = 2;

/// Computes the force of every listed pair, in parallel over blocks of first particles, into
/// a buffer indexed by pair, from which each particle's sum is taken in a fixed order.
/// Returns the largest overlap ratio.
#[inline(never)]
pub(super) fn pair_forces<L: ContactLaw>(
    view: &View,
    table: &PairTable<L::Pair<f64>>,
    nl: &mut NeighbourList,
    out: &mut ForceBuffers,
) -> f64 {
    let n = view.state.len();
    // The gathers' bounds: the list was built for these n particles and the table's classes
    // (`NeighbourList::build` indexes the radii by class), so every index and kind is in
    // range, and the offsets fit in 32 bits.
    assert!(
        view.kinematics.len() == n
            && nl.reference.len() == n
            && nl.kind.len() == nl.partner.len()
            && table.particle_numbers().len() == table.classes() * table.classes()
            && n < (i32::MAX as usize) / Kinematics::NUMBERS,
        "the pair kernel's gathers need one record per particle, the list built for them, and 32-bit offsets"
    );
    let row = &nl.row;
    let mut blocks = Vec::with_capacity(n / PAIR_CHUNK + 1);
    let (mut springs, mut pairs) = (&mut nl.spring[..], &mut out.pair[..]);
    for start in (0..n).step_by(PAIR_CHUNK) {
        let end = (start + PAIR_CHUNK).min(n);
        let listed = row[start] as usize..row[end] as usize;
        let (s, s_rest) = std::mem::take(&mut springs).split_at_mut(listed.len());
        let (p, p_rest) = std::mem::take(&mut pairs).split_at_mut(listed.len());
        (springs, pairs) = (s_rest, p_rest);
        blocks.push(Block {
            first: &nl.owner[listed.clone()],
            partner: &nl.partner[listed.clone()],
            kind: &nl.kind[listed],
            springs: s,
            pairs: p,
        });
    }
    let set = view.lanes;
    blocks
        .into_par_iter()
        .with_max_len(1)
        .map(|mut block| block.compute::<L>(view, table, set))
        .reduce(|| 0.0, f64::max)
}

/// Consecutive listed pairs, as slices of the neighbour list and the pair buffers: each
/// pair's first and second particle, its classes, its spring and its force. A block holds the
/// pairs of [`PAIR_CHUNK`] first particles; a batch, the [`Lanes::N`] pairs computed at once.
struct Block<'a> {
    first: &'a [u32],
    partner: &'a [u32],
    kind: &'a [u32],
    springs: &'a mut [Vec3],
    pairs: &'a mut [PairForce],
}

/// What every batch of the pair kernel reads: the grains' kinematics, the pair constants
/// (as rows of numbers, with a pair for the law's switches) and the set-up.
struct Scene<'a, P> {
    kinematics: &'a [Kinematics],
    numbers: &'a [[f64; PAIR_NUMBERS]],
    uniform: &'a [Option<f64>; PAIR_NUMBERS],
    like: &'a P,
    config: &'a Config,
    /// Which grains sleep, where sleeping is on: a pair of two sleepers keeps its force and
    /// spring ([`compute_batch_awake`]).
    asleep: Option<&'a [bool]>,
}

/// The pairs of one block with the contact law `L`, as a task for any lane type.
struct BlockTask<'a, 'b, L: ContactLaw, P> {
    block: &'b mut Block<'a>,
    view: &'b View<'b>,
    table: &'b PairTable<L::Pair<f64>>,
    precision: std::marker::PhantomData<P>,
}

impl<L: ContactLaw, P: LawNumbers> LaneTask for BlockTask<'_, '_, L, P> {
    type Output = f64;

    #[inline(always)]
    fn run<R: Lanes>(self) -> f64 {
        self.block.compute_in::<L, R, P>(self.view, self.table)
    }
}

impl Block<'_> {
    /// Computes every pair of the block with the lane set `set`; returns the largest
    /// overlap ratio (the same bits with any set).
    fn compute<L: ContactLaw>(&mut self, view: &View, table: &PairTable<L::Pair<f64>>, set: LaneSet) -> f64 {
        match view.config.precision {
            Precision::Double => set.run(BlockTask::<L, Double> {
                block: self,
                view,
                table,
                precision: std::marker::PhantomData,
            }),
            Precision::Mixed => set.run(BlockTask::<L, Mixed> {
                block: self,
                view,
                table,
                precision: std::marker::PhantomData,
            }),
        }
    }

    /// The block's pairs in batches of [`Lanes::N`], in row order; the last batch, if short,
    /// in padded copies.
    #[inline(always)]
    fn compute_in<L: ContactLaw, R: Lanes, P: LawNumbers>(
        &mut self,
        view: &View,
        table: &PairTable<L::Pair<f64>>,
    ) -> f64 {
        let scene = Scene {
            kinematics: view.kinematics,
            numbers: table.particle_numbers(),
            uniform: table.uniform_numbers(),
            like: table.particle(0, 0),
            config: view.config,
            asleep: view.asleep,
        };
        let n = self.first.len();
        let full = n - n % R::N;
        let mut worst = R::splat(0.0);
        let batches = self.first[..full]
            .chunks_exact(R::N)
            .zip(self.partner.chunks_exact(R::N))
            .zip(self.kind.chunks_exact(R::N))
            .zip(self.springs.chunks_exact_mut(R::N))
            .zip(self.pairs.chunks_exact_mut(R::N));
        let records = view.kinematics.as_ptr();
        for (m, ((((first, partner), kind), springs), pairs)) in batches.enumerate() {
            // The second grains of the batch after next, whose gathers would otherwise wait on
            // the cache at the start of that batch: 1–3 % (`sheetflow bench`).
            let ahead = (m + PREFETCH_AHEAD) * R::N;
            if ahead + R::N <= n {
                for &j in &self.partner[ahead..ahead + R::N] {
                    lanes::prefetch(records.wrapping_add(j as usize));
                }
            }
            let batch = Block {
                first,
                partner,
                kind,
                springs,
                pairs,
            };
            worst = match scene.asleep {
                None => compute_batch::<L, R, P>(&scene, batch, worst),
                Some(asleep) => compute_batch_awake::<L, R, P>(&scene, batch, worst, asleep),
            };
        }
        let used = n - full;
        if used > 0 {
            let copy = |l: usize| full + l.min(used - 1);
            let mut springs: [Vec3; MAX_LANES] = std::array::from_fn(|l| self.springs[copy(l)]);
            // The records too, not zeros: a sleeping pair keeps its record.
            let mut pairs: [PairForce; MAX_LANES] = std::array::from_fn(|l| self.pairs[copy(l)]);
            let batch = Block {
                first: &std::array::from_fn::<_, MAX_LANES, _>(|l| self.first[copy(l)])[..R::N],
                partner: &std::array::from_fn::<_, MAX_LANES, _>(|l| self.partner[copy(l)])[..R::N],
                kind: &std::array::from_fn::<_, MAX_LANES, _>(|l| self.kind[copy(l)])[..R::N],
                springs: &mut springs[..R::N],
                pairs: &mut pairs[..R::N],
            };
            worst = match scene.asleep {
                None => compute_batch::<L, R, P>(&scene, batch, worst),
                Some(asleep) => compute_batch_awake::<L, R, P>(&scene, batch, worst, asleep),
            };
            self.springs[full..].copy_from_slice(&springs[..used]);
            self.pairs[full..].copy_from_slice(&pairs[..used]);
        }
        worst.to_array().into_iter().fold(0.0, f64::max)
    }
}

/// The numbers of a [`PairForce`] record.
const PAIR_FORCE_NUMBERS: usize = 6;
const _: () = assert!(std::mem::size_of::<PairForce>() == 8 * PAIR_FORCE_NUMBERS);
const _: () = assert!(
    PAIR_NUMBERS == 8,
    "the kernel reads the pair constants as four rows of two"
);

/// `v` where `mask` is set, zero elsewhere.
#[inline(always)]
fn keep<R: Real>(mask: R::Mask, v: Vector3<R>) -> Vector3<R> {
    let zero = R::splat(0.0);
    Vector3::new(
        R::select(mask, v.x, zero),
        R::select(mask, v.y, zero),
        R::select(mask, v.z, zero),
    )
}

/// Each index times `by`: the offsets of the gathers (zero after the batch's). A loop, not
/// `array::map`, which the compiler does not always inline into the kernel.
#[inline(always)]
fn scaled(index: &[u32], by: usize) -> [u32; MAX_LANES] {
    let mut out = [0; MAX_LANES];
    for (o, i) in out.iter_mut().zip(index) {
        *o = i * by as u32;
    }
    out
}

/// The unit normal n = d/|d| of separation `d` (m, `dist2` = d · d) and the distance |d|
/// (m), with `spring` turned into the tangent plane of n as
/// [`rotate_into_tangent_plane`](crate::contact::rotate_into_tangent_plane) turns it, with
/// one division where that function and the normal take two.
///
/// The spring is projected with d instead of n: P = ξ (d · d) − d (ξ · d) is (d · d) times
/// the projection ξ_p, so |ξ|²/|ξ_p|² = |ξ|² (d · d)² / |P|². The two reciprocals, 1/(d · d)
/// and 1/|P|², come from the one division 1/((d · d) |P|²), and 1/|d| = |d| / (d · d); the
/// division waits for neither the square root nor the normal. (A zero spring, or one along d,
/// is not turned: the division is 1/(d · d) alone and the spring becomes zero.) Divisions and
/// square roots share one unit of the processor, the busiest in the kernel. In the reference
/// bed (d · d) |P|² is about 1e-27 m⁸, far inside the range of `f64`.
#[inline(always)]
fn turn_spring<R: Real>(d: &Vector3<R>, dist2: R, spring: &mut Vector3<R>) -> (Vector3<R>, R) {
    let dist = dist2.sqrt();
    let length2 = spring.dot(spring);
    let p = *spring * dist2 - d * spring.dot(d);
    let p2 = p.dot(&p);
    let length2_p = length2 * (dist2 * dist2);
    let turned = p2.gt(R::splat(ALONG_NORMAL) * length2_p);
    let both = R::splat(1.0) / R::select(turned, dist2 * p2, dist2);
    let inv_dist2 = R::select(turned, p2 * both, both);
    let q = R::select(turned, length2_p * (dist2 * both), R::splat(1.0));
    let scale = R::select(turned, sqrt_near_one(q) * inv_dist2, R::splat(0.0));
    *spring = p * scale;
    (d * (dist * inv_dist2), dist)
}

/// The numbers the pair kernel's law computes with, from the `f64` lanes it gathers: the
/// lanes themselves ([`Double`]), or their single-precision twins ([`Mixed`]); and how the
/// spring is turned with the normal in them.
trait LawNumbers {
    /// The law's numbers for the gathered lane type `R`.
    type Of<R: Lanes>: Real;

    /// A gathered number as the law's.
    fn narrow<R: Lanes>(x: R) -> Self::Of<R>;

    /// A law's number as `f64` lanes, to be stored.
    fn widen<R: Lanes>(x: Self::Of<R>) -> R;

    /// The unit normal and the distance of the separation `d` (`dist2` = d · d), with
    /// `spring` turned into the tangent plane.
    fn turn<R: Lanes>(
        d: &Vector3<Self::Of<R>>,
        dist2: Self::Of<R>,
        spring: &mut Vector3<Self::Of<R>>,
    ) -> (Vector3<Self::Of<R>>, Self::Of<R>);
}

/// The law in `f64`, the engine's default: every bit as before the choice existed.
struct Double;

impl LawNumbers for Double {
    type Of<R: Lanes> = R;

    #[inline(always)]
    fn narrow<R: Lanes>(x: R) -> R {
        x
    }

    #[inline(always)]
    fn widen<R: Lanes>(x: R) -> R {
        x
    }

    #[inline(always)]
    fn turn<R: Lanes>(d: &Vector3<R>, dist2: R, spring: &mut Vector3<R>) -> (Vector3<R>, R) {
        turn_spring(d, dist2, spring)
    }
}

/// The law in single precision from the separation on (`numerics.precision = "mixed"`):
/// positions, velocities, springs and sums stay `f64`. The spring is turned with the unit
/// normal ([`rotate_into_tangent_plane`]), not with the separation's one division: that
/// one's (d · d)|P|², about 1e-27 m⁸ in a bed, falls below single precision's normal range
/// (1.2e-38) for springs of a picometre, which a contact's first steps give.
struct Mixed;

impl LawNumbers for Mixed {
    type Of<R: Lanes> = R::Single;

    #[inline(always)]
    fn narrow<R: Lanes>(x: R) -> R::Single {
        x.narrow()
    }

    #[inline(always)]
    fn widen<R: Lanes>(x: R::Single) -> R {
        R::widen(x)
    }

    #[inline(always)]
    fn turn<R: Lanes>(
        d: &Vector3<R::Single>,
        dist2: R::Single,
        spring: &mut Vector3<R::Single>,
    ) -> (Vector3<R::Single>, R::Single) {
        let dist = dist2.sqrt();
        let n = d * (<R::Single as Real>::splat(1.0) / dist);
        rotate_into_tangent_plane(spring, &n);
        (n, dist)
    }
}

/// [`compute_batch`] where grains may sleep: a pair of two sleepers keeps its force and
/// spring, whichever other pairs share its batch, so the result does not depend on the
/// lane count. A batch of sleeping pairs alone is not computed at all; in a batch with some,
/// every lane is computed and the sleeping pairs' records are put back.
#[inline(always)]
fn compute_batch_awake<L: ContactLaw, R: Lanes, P: LawNumbers>(
    scene: &Scene<L::Pair<f64>>,
    batch: Block,
    worst: R,
    asleep: &[bool],
) -> R {
    let mut sleeping = [false; MAX_LANES];
    for (s, (&i, &j)) in sleeping.iter_mut().zip(batch.first.iter().zip(batch.partner)) {
        *s = asleep[i as usize] && asleep[j as usize];
    }
    let sleeping = &sleeping[..R::N];
    if !sleeping.contains(&true) {
        return compute_batch::<L, R, P>(scene, batch, worst);
    }
    if !sleeping.contains(&false) {
        return worst;
    }
    let Block {
        first,
        partner,
        kind,
        springs,
        pairs,
    } = batch;
    let kept: [(Vec3, PairForce); MAX_LANES] = std::array::from_fn(|l| {
        if l < R::N {
            (springs[l], pairs[l])
        } else {
            Default::default()
        }
    });
    let raised = compute_batch::<L, R, P>(
        scene,
        Block {
            first,
            partner,
            kind,
            springs: &mut *springs,
            pairs: &mut *pairs,
        },
        worst,
    );
    for (l, &s) in sleeping.iter().enumerate() {
        if s {
            (springs[l], pairs[l]) = kept[l];
        }
    }
    // A sleeping pair's overlap does not count, as in a batch of sleepers alone.
    let mut awake = [0.0; MAX_LANES];
    for (a, &s) in awake.iter_mut().zip(sleeping) {
        *a = if s { 0.0 } else { 1.0 };
    }
    R::select(R::from_array(awake).gt(R::splat(0.5)), raised, worst)
}

/// Computes a batch (a [`Block`] of [`Lanes::N`] pairs) in lanes and stores each pair's
/// force and spring (zero for a pair apart). Returns `worst`, the largest overlap ratio so
/// far in each lane, raised by the batch's touching pairs.
#[inline(always)]
fn compute_batch<L: ContactLaw, R: Lanes, P: LawNumbers>(scene: &Scene<L::Pair<f64>>, batch: Block, worst: R) -> R {
    // The records' numbers and the pair constants, gathered: each record is
    // `Kinematics::NUMBERS` numbers from the start of its slice, each row of constants
    // `PAIR_NUMBERS`.
    let base = scene.kinematics.as_ptr().cast::<f64>();
    let (first, second) = (
        scaled(batch.first, Kinematics::NUMBERS),
        scaled(batch.partner, Kinematics::NUMBERS),
    );
    let constants = scene.numbers.as_ptr().cast::<f64>();
    let rows = scaled(batch.kind, PAIR_NUMBERS);
    // A macro, not a closure: the gathers must be inlined into the kernel compiled for the
    // lane type's instruction set.
    macro_rules! fields {
        ($base:expr, $offsets:expr; $($k:expr),*) => {
            // SAFETY: `pair_forces` checked that the list was built for these particles and
            // classes, so every index and kind is in range and every offset plus a field's
            // place lies inside its slice.
            [$(unsafe { R::gather($base.add($k), $offsets) }),*]
        };
    }
    // Each row of a record is gathered where it is first needed, so that fewer numbers are
    // live at once: a lane vector is two registers, and the kernel has no registers to spare.
    // SAFETY (the rows): as for `fields`, and a record's rows of four from number 0 and
    // from number 4, and of two from number 8, lie inside it.
    let [xa, ya, za, ra] = unsafe { R::gather_row::<4>(base, &first) };
    let [xb, yb, zb, rb] = unsafe { R::gather_row::<4>(base, &second) };
    let d = Vector3::new(xb - xa, yb - ya, zb - za);
    let separation = match scene.config.domain.periodic_length {
        Some(length) => Vector3::new(lanes::minimum_image(d.x, length), d.y, d.z),
        None => d,
    };
    // From the separation on, the law's numbers (the gathered ones in `f64`). Macros, not
    // closures or `map`: a closure around an intrinsic is not always inlined.
    macro_rules! narrow3 {
        ($v:expr) => {{
            let v = $v;
            Vector3::new(P::narrow(v.x), P::narrow(v.y), P::narrow(v.z))
        }};
    }
    macro_rules! widen3 {
        ($v:expr) => {{
            let v = $v;
            Vector3::new(P::widen::<R>(v.x), P::widen::<R>(v.y), P::widen::<R>(v.z))
        }};
    }
    macro_rules! narrowed {
        ($($x:expr),*) => {
            [$(P::narrow($x)),*]
        };
    }
    let separation = narrow3!(separation);
    let (ra, rb) = (P::narrow(ra), P::narrow(rb));
    let dist2 = separation.dot(&separation);
    let reach = ra + rb;
    // A non-finite separation counts as apart; the closing kick reports the grain.
    let touching = dist2.lt(reach * reach);
    assert!(batch.springs.len() == R::N && batch.pairs.len() == R::N);
    // SAFETY: the batch's springs are `N` consecutive 3-vectors (asserted just above).
    let mut spring = narrow3!(unsafe { R::load_vec3s(batch.springs.as_ptr().cast()) });
    let (n, dist) = P::turn(&separation, dist2, &mut spring);
    let overlap = reach - dist;
    let [wya, wza] = unsafe { R::gather_row::<2>(base.add(8), &first) };
    let [wyb, wzb] = unsafe { R::gather_row::<2>(base.add(8), &second) };
    let [wya, wza, wyb, wzb] = narrowed!(wya, wza, wyb, wzb);
    let [vxa, vya, vza, wxa] = unsafe { R::gather_row::<4>(base.add(4), &first) };
    let [vxa, vya, vza, wxa] = narrowed!(vxa, vya, vza, wxa);
    let [vxb, vyb, vzb, wxb] = unsafe { R::gather_row::<4>(base.add(4), &second) };
    let [vxb, vyb, vzb, wxb] = narrowed!(vxb, vyb, vzb, wxb);
    // The rim speeds ω r of the two grains (see `Kinematics`).
    let spin = Vector3::new(wxa, wya, wza) + Vector3::new(wxb, wyb, wzb);
    let rel = Vector3::new(vxa, vya, vza) - Vector3::new(vxb, vyb, vzb) + lanes::cross(&spin, &n);
    let vn = rel.dot(&n);
    let g = Geometry {
        normal: n,
        overlap,
        normal_speed: vn,
        tangential_velocity: rel - n * vn,
    };
    // A constant that every pair shares is not gathered (in the benchmark scene k_n, k_t
    // and μ), and two neighbours that are both gathered are gathered as a row.
    macro_rules! constant {
        ($k:expr) => {
            match scene.uniform[$k] {
                Some(value) => <P::Of<R> as Real>::splat(value),
                None => P::narrow(fields!(constants, &rows; $k)[0]),
            }
        };
    }
    macro_rules! constants {
        ($($k:expr),*) => {
            [$(match (scene.uniform[$k], scene.uniform[$k + 1]) {
                // SAFETY: as for `fields`; a row of constants holds `PAIR_NUMBERS`, an even
                // number, so the row of two from an even place lies inside it.
                (None, None) => {
                    let [a, b] = unsafe { R::gather_row::<2>(constants.add($k), &rows) };
                    narrowed!(a, b)
                }
                _ => [constant!($k), constant!($k + 1)],
            }),*]
        };
    }
    let rows_of_two = constants!(0, 2, 4, 6);
    let numbers: [P::Of<R>; PAIR_NUMBERS] = std::array::from_fn(|k| rows_of_two[k / 2][k % 2]);
    let constants = L::from_numbers(&numbers, scene.like);
    let f = L::force(&constants, &g, &mut spring, <P::Of<R> as Real>::splat(scene.config.dt));
    // A pair apart keeps a zero force and spring; adding its zero to a sum that started at
    // +0 changes no bit of it.
    let (force, lever) = (keep(touching, f.force), keep(touching, lanes::cross(&n, &f.tangential)));
    let rows = batch.pairs.as_mut_ptr().cast::<f64>();
    // SAFETY: the batch's springs are `N` consecutive 3-vectors, and its pair forces `N`
    // consecutive records of six numbers (asserted above).
    let (force, lever) = (widen3!(force), widen3!(lever));
    unsafe {
        R::store_vec3s(&widen3!(keep(touching, spring)), batch.springs.as_mut_ptr().cast());
        R::store_rows(&[force.x, force.y, force.z, lever.x], rows, PAIR_FORCE_NUMBERS);
        R::store_pairs(&[lever.y, lever.z], rows.add(4), PAIR_FORCE_NUMBERS);
    }
    let zero = <P::Of<R> as Real>::splat(0.0);
    let ratio = P::widen::<R>(<P::Of<R> as Real>::select(
        touching,
        overlap / (<P::Of<R> as Real>::splat(2.0) * ra.min(rb)),
        zero,
    ));
    R::select(ratio.gt(worst), ratio, worst)
}

#[cfg(test)]
mod tests {
    //! The kernel's turn of the spring with the separation (one division) gives the normal, the
    //! distance and the turned spring of the turn with the unit normal
    //! ([`rotate_into_tangent_plane`](crate::contact::rotate_into_tangent_plane)) to eight units
    //! in the last place of the spring's length: the two take different roundings through about
    //! ten operations each. Seeded random separations of grain size and springs from 1 nm to
    //! 1 mm, turned by up to 0.02 rad.

    use super::*;
    use crate::contact::rotate_into_tangent_plane;
    use crate::contact::tests::{turned_contact, unit};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_turn_with_one_division_is_the_turn_with_the_unit_normal() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..10_000 {
            let (spring, normal) = turned_contact(&mut rng);
            let d = normal * rng.gen_range(2e-3..2e-2);
            let mut fused = spring;
            let (n, dist) = turn_spring(&d, d.dot(&d), &mut fused);
            let mut reference = spring;
            rotate_into_tangent_plane(&mut reference, &(d / d.norm()));
            assert_eq!(dist, d.dot(&d).sqrt());
            assert!((n - d / d.norm()).norm() <= 4.0 * f64::EPSILON);
            assert!((fused - reference).norm() <= 8.0 * f64::EPSILON * spring.norm());
        }
        let d = unit(&mut rng) * 7e-3;
        for (spring, what) in [
            (Vec3::zeros(), "a zero spring"),
            (d * 0.1, "a spring along the separation"),
        ] {
            let mut fused = spring;
            let (n, _) = turn_spring(&d, d.dot(&d), &mut fused);
            assert_eq!(fused, Vec3::zeros(), "{what} becomes zero");
            assert!((n - d / d.norm()).norm() <= 4.0 * f64::EPSILON, "{what}: the normal");
        }
    }
}
