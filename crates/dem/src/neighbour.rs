//! Neighbour search for a polydisperse bed: a cell list sized for the largest pair, and a
//! Verlet list of the pairs closer than r_i + r_j + skin, rebuilt only when some particle has
//! moved more than half the skin since the last build. The tangential spring of every listed
//! pair lives beside the list and is carried over by a merge at each rebuild.
//!
//! The list is a half list (j > i) in compressed rows by i, with a second index of the pairs
//! by j, so that forces computed per pair can be summed per particle in a fixed order: the
//! result does not depend on the number of threads.

use crate::lanes;
use crate::Vec3;
use rayon::prelude::*;

/// Minimum-image difference along a periodic x of length `period` (if any), for two points
/// whose x lies in [0, L): the pair kernel's [`lanes::minimum_image`] of the x component, so
/// that the list, the checks and the kernel shift alike.
#[inline(always)]
pub fn minimum_image(mut d: Vec3, period: Option<f64>) -> Vec3 {
    if let Some(l) = period {
        d.x = lanes::minimum_image(d.x, l);
    }
    d
}

/// Grains per parallel task of the cell search, and rows per task of the rows' completion.
const SEARCH_CHUNK: usize = 256;

/// The Verlet list with its per-pair tangential springs.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// First particle i of each listed pair.
    pub owner: Vec<u32>,
    /// Second particle j > i of each listed pair.
    pub partner: Vec<u32>,
    /// The classes of each listed pair as one number, c_i × (number of classes) + c_j: the
    /// index of its constants in the pair table.
    pub kind: Vec<u32>,
    /// Row offsets: the pairs owned by i are `row[i]..row[i + 1]`, partners ascending.
    pub row: Vec<u32>,
    /// Pair indices grouped by partner: those with partner j are
    /// `by_partner[by_partner_row[j]..by_partner_row[j + 1]]`, ascending.
    pub by_partner: Vec<u32>,
    /// Row offsets of `by_partner`.
    pub by_partner_row: Vec<u32>,
    /// Tangential spring of each listed pair, m (zero while the pair does not touch).
    pub spring: Vec<Vec3>,
    /// Positions at the last build, m.
    pub reference: Vec<Vec3>,
    /// Verlet skin, m.
    pub skin: f64,
    /// Number of builds so far.
    pub builds: u64,
}

/// The cell grid of one build.
struct Grid {
    origin: Vec3,
    size: Vec3,
    dims: [usize; 3],
    periodic_x: bool,
}

impl Grid {
    fn new(positions: &[Vec3], cell: f64, period: Option<f64>) -> Self {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in positions {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if let Some(l) = period {
            lo.x = 0.0;
            hi.x = l;
        }
        let extent = hi - lo;
        let mut cell = cell;
        loop {
            let dims = [0, 1, 2].map(|k| {
                if k == 0 && period.is_some() {
                    ((extent.x / cell).floor() as usize).max(1)
                } else {
                    (extent[k] / cell).floor() as usize + 1
                }
            });
            // A particle flung far away must not blow the grid up: coarsen instead.
            if dims.iter().product::<usize>() <= 4 * positions.len() + 64 {
                let mut size = Vec3::repeat(cell);
                if period.is_some() {
                    size.x = extent.x / dims[0] as f64;
                }
                return Grid {
                    origin: lo,
                    size,
                    dims,
                    periodic_x: period.is_some(),
                };
            }
            cell *= 2.0;
        }
    }

    fn coords(&self, p: &Vec3) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let c = ((p[k] - self.origin[k]) / self.size[k]).floor();
            (c.max(0.0) as usize).min(self.dims[k] - 1)
        })
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The cells that hold a point within `reach` (m) of `p` along each axis, periodic in x
    /// where set, as runs of consecutive cell indices (a run spans z): each run's grains are
    /// one contiguous slice of the cell-sorted members.
    fn around(&self, p: &Vec3, reach: f64, out: &mut Vec<(usize, usize)>) {
        out.clear();
        let bound = |k: usize, x: f64| ((x - self.origin[k]) / self.size[k]).floor() as i64;
        let clamp = |k: usize, c: i64| c.clamp(0, self.dims[k] as i64 - 1) as usize;
        let nx = self.dims[0] as i64;
        let (x_lo, x_hi) = (bound(0, p.x - reach), bound(0, p.x + reach));
        let (x_lo, x_hi) = if !self.periodic_x {
            (clamp(0, x_lo) as i64, clamp(0, x_hi) as i64)
        } else if x_hi - x_lo + 1 >= nx {
            (0, nx - 1)
        } else {
            (x_lo, x_hi)
        };
        let (y_lo, y_hi) = (clamp(1, bound(1, p.y - reach)), clamp(1, bound(1, p.y + reach)));
        let (z_lo, z_hi) = (clamp(2, bound(2, p.z - reach)), clamp(2, bound(2, p.z + reach)));
        for x in x_lo..=x_hi {
            let x = x.rem_euclid(nx) as usize;
            for y in y_lo..=y_hi {
                out.push((self.index([x, y, z_lo]), self.index([x, y, z_hi])));
            }
        }
    }
}

impl NeighbourList {
    /// An empty list with skin `skin` (m); call [`NeighbourList::build`] before use.
    pub fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    /// Number of listed pairs.
    pub fn len(&self) -> usize {
        self.owner.len()
    }

    /// Whether no pair is listed.
    pub fn is_empty(&self) -> bool {
        self.owner.is_empty()
    }

    /// The slot of the pair (i, j), i < j, where it is listed.
    pub fn slot(&self, i: u32, j: u32) -> Option<usize> {
        let row = self.row.get(i as usize)?.to_owned() as usize..*self.row.get(i as usize + 1)? as usize;
        self.partner[row.clone()].binary_search(&j).ok().map(|k| row.start + k)
    }

    /// Calls `each(slot, other)` for every listed pair of particle `p`, `other` its partner:
    /// the pairs of which p is first, in row order, then those of which it is second.
    #[inline]
    pub fn each_pair_of(&self, p: usize, mut each: impl FnMut(usize, usize)) {
        for k in self.row[p] as usize..self.row[p + 1] as usize {
            each(k, self.partner[k] as usize);
        }
        for &e in &self.by_partner[self.by_partner_row[p] as usize..self.by_partner_row[p + 1] as usize] {
            each(e as usize, self.owner[e as usize] as usize);
        }
    }

    /// Whether some particle moved more than half the skin since the last build.
    pub fn is_stale(&self, max_displacement2: f64) -> bool {
        self.reference.is_empty() || 4.0 * max_displacement2 > self.skin * self.skin
    }

    /// Rebuilds the list for particles at `positions` with radii `radius[class[i]]`, keeping
    /// the tangential springs of pairs that stay listed.
    ///
    /// The cells are sized for the smallest pair (2 r_min + skin), and each pair is found by
    /// the search of its larger grain (of equal grains, the one earlier in cell order), which
    /// needs to look only as far as 2 r + skin: in a bed of mostly small grains with a few three
    /// times larger, the small grains' searches stay within their neighbouring cells, and
    /// read only the later half of them. The list does not depend on who found a pair: its
    /// rows are sorted.
    pub fn build(&mut self, positions: &[Vec3], class: &[u16], radius: &[f64], period: Option<f64>) {
        let n = positions.len();
        let found = self.search(positions, class, radius, period);
        let (row, mut partner) = rows(&found, n);
        let (owner, kind, spring) = self.carry_over(&row, &mut partner, class, radius.len() as u32);
        let partners: Vec<usize> = partner.iter().map(|&j| j as usize).collect();
        let (by_partner_row, by_partner) = counting_sort(&partners, n);
        self.owner = owner;
        self.kind = kind;
        self.partner = partner;
        self.row = row;
        self.by_partner = by_partner;
        self.by_partner_row = by_partner_row;
        self.spring = spring;
        self.reference = positions.to_vec();
        self.builds += 1;
    }

    /// The pairs closer than their radii plus the skin, as (i, j) with i < j, in chunks of
    /// searchers in cell order (see [`NeighbourList::build`]).
    fn search(&self, positions: &[Vec3], class: &[u16], radius: &[f64], period: Option<f64>) -> Vec<Vec<(u32, u32)>> {
        let r_min = radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let grid = Grid::new(positions, 2.0 * r_min + self.skin, period);
        let cells: Vec<usize> = positions.iter().map(|p| grid.index(grid.coords(p))).collect();
        let n_cells = grid.dims.iter().product::<usize>();
        let (cell_row, cell_members) = counting_sort(&cells, n_cells);
        let skin = self.skin;

        // The grains in cell order with their radii: a search reads the members of a run of
        // cells as one contiguous slice. The searches go in cell order too, so that
        // neighbouring searches read the same cells.
        let sorted: Vec<[f64; 4]> = cell_members
            .iter()
            .map(|&q| {
                let x = positions[q as usize];
                [x.x, x.y, x.z, radius[class[q as usize] as usize]]
            })
            .collect();
        cell_members
            .par_chunks(SEARCH_CHUNK)
            .enumerate()
            .map(|(chunk, searchers)| {
                // Each candidate is written at `kept`, which moves on only for a listed pair:
                // the tests are unpredictable, so they choose an index, not a branch.
                let (mut around, mut pairs, mut kept) = (Vec::new(), Vec::new(), 0);
                for (k, &p) in (chunk * SEARCH_CHUNK..).zip(searchers) {
                    let xp = positions[p as usize];
                    let rp = radius[class[p as usize] as usize];
                    // The smallest grains find only their equals, and only those later in cell
                    // order: the earlier half of the runs is skipped.
                    let from = if rp == r_min { k + 1 } else { 0 };
                    grid.around(&xp, 2.0 * rp + skin, &mut around);
                    for &(first, last) in around.iter() {
                        let run = (cell_row[first] as usize).max(from)..cell_row[last + 1] as usize;
                        if run.is_empty() {
                            continue;
                        }
                        if pairs.len() < kept + run.len() {
                            pairs.resize(2 * (kept + run.len()), (0, 0));
                        }
                        let start = run.start;
                        for (l, (&q, &[x, y, z, rq])) in cell_members[run.clone()].iter().zip(&sorted[run]).enumerate()
                        {
                            let cut = rp + rq + skin;
                            let near = minimum_image(Vec3::new(x, y, z) - xp, period).norm_squared() < cut * cut;
                            let searched_here = (rq < rp) | ((rq == rp) & (start + l > k));
                            pairs[kept] = (p.min(q), p.max(q));
                            kept += (near & searched_here) as usize;
                        }
                    }
                }
                pairs.truncate(kept);
                pairs
            })
            .collect()
    }

    /// Per row i of `row` (the pairs' partners, `partner`, sorted here), each pair's first
    /// particle, kind (class pair, `classes` classes) and tangential spring, carried over from
    /// the old list by a merge of the two sorted rows; in parallel over blocks of rows.
    fn carry_over(
        &self,
        row: &[u32],
        partner: &mut [u32],
        class: &[u16],
        classes: u32,
    ) -> (Vec<u32>, Vec<u32>, Vec<Vec3>) {
        let pairs = partner.len();
        let n = row.len() - 1;
        let (mut owner, mut kind, mut spring) = (vec![0u32; pairs], vec![0u32; pairs], vec![Vec3::zeros(); pairs]);
        let old_rows = if self.row.len() == n + 1 { n } else { 0 };
        let mut blocks = Vec::with_capacity(n / SEARCH_CHUNK + 1);
        let (mut p_rest, mut o_rest, mut k_rest, mut s_rest) =
            (&mut partner[..], &mut owner[..], &mut kind[..], &mut spring[..]);
        for first in (0..n).step_by(SEARCH_CHUNK) {
            let last = (first + SEARCH_CHUNK).min(n);
            let len = (row[last] - row[first]) as usize;
            let (p, pr) = std::mem::take(&mut p_rest).split_at_mut(len);
            let (o, or) = std::mem::take(&mut o_rest).split_at_mut(len);
            let (k, kr) = std::mem::take(&mut k_rest).split_at_mut(len);
            let (s, sr) = std::mem::take(&mut s_rest).split_at_mut(len);
            (p_rest, o_rest, k_rest, s_rest) = (pr, or, kr, sr);
            blocks.push((first..last, p, o, k, s));
        }
        blocks.into_par_iter().for_each(|(rows, partner, owner, kind, spring)| {
            let base = row[rows.start] as usize;
            for i in rows {
                let listed = row[i] as usize - base..row[i + 1] as usize - base;
                let partner = &mut partner[listed.clone()];
                partner.sort_unstable();
                let old = if i < old_rows {
                    self.row[i] as usize..self.row[i + 1] as usize
                } else {
                    0..0
                };
                let (old_partner, old_spring) = (&self.partner[old.clone()], &self.spring[old]);
                let mut m = 0;
                for ((&j, (o, k)), s) in partner
                    .iter()
                    .zip(owner[listed.clone()].iter_mut().zip(&mut kind[listed.clone()]))
                    .zip(&mut spring[listed])
                {
                    *o = i as u32;
                    *k = class[i] as u32 * classes + class[j as usize] as u32;
                    while m < old_partner.len() && old_partner[m] < j {
                        m += 1;
                    }
                    if m < old_partner.len() && old_partner[m] == j {
                        *s = old_spring[m];
                    }
                }
            }
        });
        (owner, kind, spring)
    }
}

/// The pairs `found` as rows by first particle i of `n` (offsets, and the partners in the
/// order found; [`NeighbourList::carry_over`] sorts them).
fn rows(found: &[Vec<(u32, u32)>], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut row = vec![0u32; n + 1];
    for &(i, _) in found.iter().flatten() {
        row[i as usize + 1] += 1;
    }
    for i in 0..n {
        row[i + 1] += row[i];
    }
    let mut fill = row.clone();
    let mut partner = vec![0u32; row[n] as usize];
    for &(i, j) in found.iter().flatten() {
        partner[fill[i as usize] as usize] = j;
        fill[i as usize] += 1;
    }
    (row, partner)
}

/// Groups item indices by key: returns (row offsets, items), items ascending within a key.
fn counting_sort(keys: &[usize], n_keys: usize) -> (Vec<u32>, Vec<u32>) {
    let mut row = vec![0u32; n_keys + 1];
    for &k in keys {
        row[k + 1] += 1;
    }
    for k in 0..n_keys {
        row[k + 1] += row[k];
    }
    let mut fill = row.clone();
    let mut items = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        items[fill[k] as usize] = i as u32;
        fill[k] += 1;
    }
    (row, items)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every pair within the cut-off is listed once and no other, against a brute-force
    /// search, in a periodic box whose x length holds fewer than three cells; with three sizes, so
    /// that equal grains are found both by the half search of the smallest and by the full one.
    #[test]
    fn cell_search_finds_exactly_the_brute_force_pairs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let radius = [0.5e-3, 1.5e-3, 1.0e-3];
        for &(period, n) in &[(Some(0.012), 60usize), (Some(0.05), 400), (None, 300)] {
            let positions: Vec<Vec3> = (0..n)
                .map(|_| {
                    Vec3::new(
                        rng.gen::<f64>() * 0.012,
                        rng.gen::<f64>() * 0.02,
                        rng.gen::<f64>() * 0.01,
                    )
                })
                .collect();
            let class: Vec<u16> = (0..n).map(|_| rng.gen_range(0..3)).collect();
            let mut list = NeighbourList::new(0.4e-3);
            list.build(&positions, &class, &radius, period);
            let mut expected = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let cut = radius[class[i] as usize] + radius[class[j] as usize] + 0.4e-3;
                    if minimum_image(positions[j] - positions[i], period).norm() < cut {
                        expected.push((i as u32, j as u32));
                    }
                }
            }
            let got: Vec<(u32, u32)> = list.owner.iter().cloned().zip(list.partner.iter().cloned()).collect();
            assert_eq!(got, expected, "period {period:?}");
        }
    }

    /// A spring survives a rebuild when its pair stays listed, and is dropped otherwise.
    #[test]
    fn springs_survive_rebuilds() {
        let radius = [1e-3];
        let class = vec![0u16; 3];
        let mut positions = vec![Vec3::zeros(), Vec3::new(1.9e-3, 0.0, 0.0), Vec3::new(3.8e-3, 0.0, 0.0)];
        let mut list = NeighbourList::new(0.5e-3);
        list.build(&positions, &class, &radius, None);
        assert_eq!(list.len(), 2);
        list.spring[0] = Vec3::new(0.0, 1.0, 0.0);
        list.spring[1] = Vec3::new(0.0, 2.0, 0.0);
        positions[2].x = 10e-3;
        list.build(&positions, &class, &radius, None);
        assert_eq!(list.len(), 1);
        assert_eq!(list.spring[0], Vec3::new(0.0, 1.0, 0.0));
    }
}
